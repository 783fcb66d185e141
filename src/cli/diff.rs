//! `whitted diff`: two images by the parity tests' comparator (`whitted::diff`).

use std::path::Path;

use anyhow::{Context, bail};

/// `whitted diff`: prints the comparison and returns whether it is within the bounds.
#[allow(clippy::too_many_arguments)]
pub fn run(
    a: &Path,
    b: &Path,
    within: f64,
    frac: f64,
    mean: f64,
    tonemap: whitted::scene::Tonemap,
    flip: bool,
    output: Option<&Path>,
    json: bool,
) -> anyhow::Result<bool> {
    use whitted::compare::{Criteria, Tolerance};
    use whitted::diff;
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
