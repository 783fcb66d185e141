//! `whitted diff`: two images by the parity tests' comparator (`whitted::diff`).

use std::path::PathBuf;

use anyhow::{Context, bail};
use whitted::scene::Tonemap;

use super::spelled;

/// Two images compared by the parity tests' comparator.
///
/// EXR with EXR as linear radiance, PNG with PNG as display values. Exit status: 0 within
/// the bounds, 1 beyond them, 2 when the images cannot be compared.
///
/// Example: whitted diff golden.exr new.exr --within 1/255 --flip -o diff.png
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The expected image.
    a: PathBuf,
    /// The image to check.
    b: PathBuf,
    /// Largest per-channel difference after tone mapping, in display units (0..1).
    #[arg(long, default_value = "1/255", value_parser = parse_amount)]
    within: f64,
    /// Smallest share of pixels that must be within --within.
    #[arg(long, default_value_t = 0.995)]
    frac: f64,
    /// Largest mean |difference| of linear values.
    #[arg(long, default_value = "1e-3", value_parser = parse_amount)]
    mean: f64,
    /// Tone mapping of EXR images for the display bound (PNGs are already display values).
    #[arg(long, value_parser = spelled::<Tonemap>(), default_value = "max_to_one")]
    tonemap: Tonemap,
    /// Also print the FLIP mean (and write FLIP's error map with -o).
    #[arg(long)]
    flip: bool,
    /// Write a difference image (PNG): |a - b| scaled so the largest is white, or FLIP's
    /// error map with --flip.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Print the statistics as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Exit status 0 within the bounds, 1 beyond them, and 2 (with the error) when the images
/// cannot be compared.
pub fn run(a: Args) -> anyhow::Result<()> {
    match compare(&a) {
        Ok(true) => Ok(()),
        Ok(false) => std::process::exit(1),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(2);
        }
    }
}

/// Prints the comparison and returns whether it is within the bounds.
fn compare(args: &Args) -> anyhow::Result<bool> {
    use whitted::compare::{Criteria, Tolerance};
    use whitted::diff;
    let Args { ref a, ref b, within, frac, mean, tonemap, flip, ref output, json } = *args;
    let output = output.as_deref();
    if !(0.0..=1.0).contains(&frac) {
        bail!("--frac {frac}: must lie in 0..=1");
    }
    if let Some(o) = output {
        whitted::film::output_format(o)?;
    }
    let pair = diff::read_pair(a, b)?;
    let criteria = Criteria { tolerance: Tolerance::display(within as f32), min_within: frac, max_mean_abs: mean };
    let c = diff::diff(&pair, &criteria, tonemap);
    let settings = diff::display_settings(pair.encoding, tonemap, pair.a.width, pair.a.height);
    let flip_map =
        if flip { Some(crate::accuracy::metrics::image_error_with_map(&pair.a, &pair.b, &settings)?) } else { None };
    let pass = c.passes(&criteria);
    if let Some(o) = output {
        match &flip_map {
            Some((_, map)) => map
                .to_rgb_image()
                .save_with_format(o, image::ImageFormat::Png)
                .with_context(|| format!("writing {}", o.display()))?,
            None => {
                let scaled = whitted::compare::scaled_to_one(&whitted::compare::abs_diff(&pair.a, &pair.b));
                let linear = diff::display_settings(diff::Encoding::Display, tonemap, pair.a.width, pair.a.height);
                scaled.save(o, &linear)?;
            }
        }
    }
    if json {
        let stats = serde_json::json!({
            "pass": pass,
            "pixels": c.pixels,
            "within": c.within,
            "fraction_within": c.fraction_within(),
            "mean_abs": c.mean_abs,
            "max_abs": c.max_abs,
            "max_display": c.max_display,
            "worst": c.worst,
            "nonfinite": c.nonfinite,
            "flip_mean": flip_map.as_ref().map(|(e, _)| e.flip_mean),
        });
        println!("{stats}");
    } else {
        let flip_text = flip_map.as_ref().map_or(String::new(), |(e, _)| format!(", FLIP mean {:.4}", e.flip_mean));
        println!(
            "{}: {c}{flip_text} (bounds: {:.3}% within {within:.3e}, mean below {mean:.1e})",
            if pass { "within" } else { "BEYOND" },
            100.0 * frac
        );
    }
    Ok(pass)
}

/// `--within`, `--mean`: "1/255", "0.004" or "4e-3" as a number.
fn parse_amount(s: &str) -> Result<f64, String> {
    let v = match s.split_once('/') {
        Some((n, d)) => {
            let (n, d): (f64, f64) = (n.trim().parse().map_err(|_| bad(s))?, d.trim().parse().map_err(|_| bad(s))?);
            n / d
        }
        None => s.trim().parse().map_err(|_| bad(s))?,
    };
    if v.is_finite() && v >= 0.0 { Ok(v) } else { Err(bad(s)) }
}

fn bad(s: &str) -> String {
    format!("\"{s}\" is not a number >= 0 (write 1/255, 0.004 or 4e-3)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn amounts_parse_as_fractions_or_decimals() {
        assert_eq!(parse_amount("1/255"), Ok(1.0 / 255.0));
        assert_eq!(parse_amount("4e-3"), Ok(0.004));
        assert!(parse_amount("1/0").is_err());
        assert!(parse_amount("-1").is_err());
        assert!(parse_amount("one").is_err());
    }
}
