//! `whitted accuracy SCENE --pick "flip<0.01"`: the cheapest configuration of the sweep that
//! meets a target, or the most accurate one within a time budget, as the exact `whitted render`
//! command that renders it.
//!
//! A pick is one or more conditions joined by commas, each `KEY<VALUE`: an error target
//! (`flip`, the FLIP mean; `rmse`; `max`, the largest absolute error; `relmse`, the relative
//! MSE; `over`, the fraction of
//! pixels more than 1/255 off, as a number in 0..1) or a time budget (`ms`, the median time at
//! the report's size). With an error target the cheapest row that meets every condition wins;
//! with only a budget, the one with the lowest FLIP mean. Ties go to the lower FLIP mean, then
//! to the row listed first.

use std::path::Path;

use super::csv::Row;
use super::metrics::Metric;
use super::report::Floor;

/// What a condition constrains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Key {
    Error(Metric),
    Ms,
}

/// One condition of a pick: `key` strictly below `below`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition {
    pub key: Key,
    pub below: f64,
}

/// The keys a pick may name, in the order the error message lists them.
const KEYS: [(&str, Key); 6] = [
    ("flip", Key::Error(Metric::FlipMean)),
    ("rmse", Key::Error(Metric::Rmse)),
    ("max", Key::Error(Metric::MaxAbs)),
    ("relmse", Key::Error(Metric::RelMse)),
    ("over", Key::Error(Metric::FracOver1_255)),
    ("ms", Key::Ms),
];

/// A whole pick: every condition must hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Pick(pub Vec<Condition>);

/// Parses a pick such as `flip<0.01` or `rmse<1e-2,ms<100`; the error names the condition and
/// what it should look like.
pub fn parse(text: &str) -> Result<Pick, String> {
    parse_conditions(text).map(Pick)
}

fn parse_conditions(text: &str) -> Result<Vec<Condition>, String> {
    let names: Vec<&str> = KEYS.iter().map(|(n, _)| *n).collect();
    text.split(',')
        .map(|c| {
            let c = c.trim();
            let (name, value) =
                c.split_once('<').ok_or(format!("\"{c}\": expected KEY<VALUE, KEY one of {}", names.join(", ")))?;
            let key = KEYS.iter().find(|(n, _)| *n == name.trim()).map(|(_, k)| *k).ok_or(format!(
                "\"{c}\": unknown key \"{}\" (one of {})",
                name.trim(),
                names.join(", ")
            ))?;
            let below: f64 =
                value.trim().parse().map_err(|_| format!("\"{c}\": \"{}\" is not a number", value.trim()))?;
            if !(below.is_finite() && below > 0.0) {
                return Err(format!("\"{c}\": the bound must be a finite number above 0"));
            }
            Ok(Condition { key, below })
        })
        .collect()
}

fn value(r: &Row, key: Key) -> f64 {
    match key {
        Key::Error(m) => r.error.get(m),
        Key::Ms => r.gpu_ms,
    }
}

/// The index of the row the pick chooses, or `None` when no row meets every condition.
pub fn choose(rows: &[Row], conditions: &[Condition]) -> Option<usize> {
    let meets = |r: &Row| conditions.iter().all(|c| value(r, c.key) < c.below) && r.gpu_ms.is_finite();
    let by_time = conditions.iter().any(|c| c.key != Key::Ms);
    (0..rows.len()).filter(|&i| meets(&rows[i])).min_by(|&a, &b| {
        let (ra, rb) = (&rows[a], &rows[b]);
        let first = if by_time { ra.gpu_ms.total_cmp(&rb.gpu_ms) } else { std::cmp::Ordering::Equal };
        first.then(ra.error.flip_mean.total_cmp(&rb.error.flip_mean)).then(a.cmp(&b))
    })
}

/// Why nothing met the pick: a target below the reference's own error is below what the
/// reference can resolve, which no configuration can be shown to meet.
pub fn none_met(conditions: &[Condition], floor: &Floor, rows: usize) -> String {
    for c in conditions {
        let floor_value = match c.key {
            Key::Error(Metric::FlipMean) => floor.flip_mean,
            Key::Error(Metric::Rmse) => floor.rmse,
            Key::Error(Metric::FracOver1_255) => floor.frac_over_1_255,
            _ => continue,
        };
        if floor_value >= c.below {
            return format!(
                "the target {}<{} is below what the reference can resolve: its own sampling error reaches {floor_value:.4} there",
                KEYS.iter().find(|(_, k)| *k == c.key).map_or("?", |(n, _)| n),
                c.below
            );
        }
    }
    format!("none of the {rows} configurations of the sweep meets every condition")
}

/// The `whitted render` command that renders `row` of the scene at `scene`, at the report's
/// `size`, into `<stem>.png`.
pub fn command(scene: &Path, size: (u32, u32), row: &Row) -> String {
    let stem = scene.file_stem().unwrap_or_default().to_string_lossy();
    let mut c = format!(
        "whitted render {} -o {stem}.png --width {} --height {} --samples {} --max-depth {} --bailout {} --sampler {} --ray-offset {} --precision {}",
        scene.display(),
        size.0,
        size.1,
        row.samples,
        row.max_depth,
        row.bailout,
        row.sampler,
        row.ray_offset,
        row.precision
    );
    if let Some(n) = row.segments {
        c.push_str(&format!(" --segments {n}"));
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::csv::Knob;
    use crate::accuracy::metrics::ImageError;
    use whitted::scene::SamplerKind;

    fn row(ms: f64, flip: f64, rmse: f64) -> Row {
        let error = ImageError { rmse, max_abs: rmse, flip_mean: flip, frac_over_1_255: flip, rel_mse: 0.0 };
        Row { sampler: SamplerKind::Jittered, ..Row::for_test(Knob::Samples, 4, 3, ms, error) }
    }

    #[test]
    fn a_pick_parses_and_bad_ones_say_what_is_wrong() {
        assert_eq!(
            parse_conditions("flip<0.01").unwrap(),
            vec![Condition { key: Key::Error(Metric::FlipMean), below: 0.01 }]
        );
        let two = parse_conditions("rmse<1e-2, ms<100").unwrap();
        assert_eq!(two[1], Condition { key: Key::Ms, below: 100.0 });
        assert!(parse_conditions("flip>0.01").unwrap_err().contains("expected KEY<VALUE"));
        assert!(parse_conditions("psnr<30").unwrap_err().contains("unknown key \"psnr\""));
        assert!(parse_conditions("flip<fast").unwrap_err().contains("is not a number"));
        assert!(parse_conditions("ms<0").unwrap_err().contains("above 0"));
    }

    /// The cheapest row under an error target; with only a budget, the most accurate within it;
    /// nothing when no row meets every condition. Negative control: a target no row meets.
    #[test]
    fn the_cheapest_that_meets_the_target_or_the_best_within_the_budget() {
        let rows = [row(1.0, 0.05, 0.1), row(4.0, 0.009, 0.02), row(9.0, 0.002, 0.005), row(30.0, 0.001, 0.001)];
        assert_eq!(choose(&rows, &parse_conditions("flip<0.01").unwrap()), Some(1));
        assert_eq!(choose(&rows, &parse_conditions("rmse<0.01").unwrap()), Some(2));
        assert_eq!(choose(&rows, &parse_conditions("ms<10").unwrap()), Some(2));
        assert_eq!(choose(&rows, &parse_conditions("flip<0.01,ms<3").unwrap()), None);
        assert_eq!(choose(&rows, &parse_conditions("flip<0.0001").unwrap()), None);
        let floor = Floor { rmse: 1e-3, flip_mean: 0.003, frac_over_1_255: 0.1 };
        assert!(
            none_met(&parse_conditions("flip<0.002").unwrap(), &floor, 4)
                .contains("below what the reference can resolve")
        );
        assert!(none_met(&parse_conditions("flip<0.01,ms<3").unwrap(), &floor, 4).starts_with("none of the 4"));
        let c = command(Path::new("scenes/four_orbs.toml"), (128, 128), &rows[1]);
        assert_eq!(
            c,
            "whitted render scenes/four_orbs.toml -o four_orbs.png --width 128 --height 128 --samples 4 --max-depth 3 \
             --bailout 0 --sampler jittered --ray-offset error_bound --precision f32"
        );
    }
}
