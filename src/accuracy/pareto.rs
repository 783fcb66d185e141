//! Which configurations are worth their time: the Pareto front of (time, error), and the
//! cheapest configuration that meets each of the report's two targets.

use super::csv::Row;
use super::metrics::Metric;

/// The report's visual target: a FLIP mean below this is hard to tell apart side by side.
pub const FLIP_TARGET: f64 = 0.01;

/// The report's pixel target: at most this fraction (0.1%) of pixels more than 1/255 off after
/// tone mapping, a stricter form of the parity tests' 99.5% within 1/255.
pub const FRAC_OVER_TARGET: f64 = 0.001;

/// The indices of the points that no other point beats: `q` dominates `p` when `q` is no slower
/// and no worse, and strictly better in one of the two. Returned by increasing time (then
/// error, then index).
///
/// Ties: two points with the same time and the same error do not dominate each other, so both
/// are on the front when either is (the caller sees every configuration that is equally good,
/// and the choice between them is the user's). A point with the same time as another but more
/// error, or the same error but more time, is dominated. Points with a NaN or infinite
/// coordinate are never on the front: they have no measured cost or error to trade.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> =
        (0..points.len()).filter(|&i| points[i].0.is_finite() && points[i].1.is_finite()).collect();
    order.sort_by(|&a, &b| {
        points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)).then(a.cmp(&b))
    });
    let mut front: Vec<usize> = Vec::new();
    // Sweeping by time, a point is on the front when its error is below every faster (or
    // equally fast) point's, or when it exactly repeats the last point taken.
    for i in order {
        let p = points[i];
        match front.last() {
            Some(&last) if points[last] == p => front.push(i),
            Some(&last) if p.1 >= points[last].1 => {}
            _ => front.push(i),
        }
    }
    front
}

/// `pareto_front` of rows, by `gpu_ms` and `metric`.
pub fn row_front(rows: &[Row], metric: Metric) -> Vec<usize> {
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.gpu_ms, r.error.get(metric))).collect();
    pareto_front(&points)
}

/// The index of the fastest row that `meets` the target; among equally fast ones the one with
/// the lower FLIP mean, then the first. `None` when none meets it, which the report must say
/// rather than recommend the least bad. Rows with a non-finite time are never chosen.
pub fn cheapest(rows: &[Row], meets: impl Fn(&Row) -> bool) -> Option<usize> {
    (0..rows.len()).filter(|&i| rows[i].gpu_ms.is_finite() && meets(&rows[i])).min_by(|&a, &b| {
        let (ra, rb) = (&rows[a], &rows[b]);
        ra.gpu_ms.total_cmp(&rb.gpu_ms).then(ra.error.flip_mean.total_cmp(&rb.error.flip_mean)).then(a.cmp(&b))
    })
}

/// The two configurations the report recommends, as indices into the rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recommendation {
    /// The cheapest with a FLIP mean strictly below `FLIP_TARGET`.
    pub flip: Option<usize>,
    /// The cheapest with at most `FRAC_OVER_TARGET` of its pixels over 1/255.
    pub pixels: Option<usize>,
}

pub fn recommend(rows: &[Row]) -> Recommendation {
    Recommendation {
        flip: cheapest(rows, |r| r.error.flip_mean < FLIP_TARGET),
        pixels: cheapest(rows, |r| r.error.frac_over_1_255 <= FRAC_OVER_TARGET),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::csv::{Knob, Precision};
    use crate::accuracy::metrics::ImageError;
    use whitted::scene::{RayOffset, SamplerKind};

    /// Point 2 is dominated by 1 (slower and worse); 4 repeats 3 exactly and both stay; 5 has
    /// 0's time but more error, 6 has 3's error but more time, 7 is NaN: all off the front.
    #[test]
    fn the_front_drops_dominated_points_and_keeps_exact_ties() {
        let points = [
            (1.0, 0.5),
            (2.0, 0.2),
            (3.0, 0.3),
            (4.0, 0.1),
            (4.0, 0.1),
            (1.0, 0.6),
            (5.0, 0.1),
            (f64::NAN, 0.0),
            (8.0, 0.05),
        ];
        assert_eq!(pareto_front(&points), vec![0, 1, 3, 4, 8]);
        assert_eq!(pareto_front(&[]), Vec::<usize>::new());
        assert_eq!(pareto_front(&[(2.0, 1.0)]), vec![0]);
    }

    fn row(gpu_ms: f64, flip_mean: f64, frac_over_1_255: f64) -> Row {
        Row {
            scene: "s".into(),
            knob: Knob::Samples,
            samples: 1,
            max_depth: 1,
            sampler: SamplerKind::Regular,
            ray_offset: RayOffset::ErrorBound,
            precision: Precision::F32,
            segments: None,
            gpu_ms,
            mrays_per_s: 1.0,
            error: ImageError { rmse: flip_mean, max_abs: flip_mean, flip_mean, frac_over_1_255 },
            adapter: "a".into(),
        }
    }

    #[test]
    fn the_cheapest_configuration_under_each_target_is_chosen() {
        let rows = [
            row(1.0, 0.05, 0.2),
            row(2.0, 0.01, 0.01),    // FLIP exactly at the target: not under it
            row(3.0, 0.009, 0.002),  // the first under the FLIP target
            row(3.0, 0.008, 0.0005), // as fast and lower FLIP: preferred
            row(9.0, 0.001, 0.001),  // pixels exactly at 0.1%: meets "at most"
            row(f64::NAN, 0.0, 0.0),
        ];
        assert_eq!(recommend(&rows), Recommendation { flip: Some(3), pixels: Some(3) });
        assert_eq!(cheapest(&rows[..3], |r| r.error.frac_over_1_255 <= FRAC_OVER_TARGET), None);
        assert_eq!(
            cheapest(&[row(9.0, 0.001, 0.001), row(4.0, 0.5, 0.001)], |r| r.error.frac_over_1_255 <= FRAC_OVER_TARGET),
            Some(1)
        );
        assert_eq!(row_front(&rows, Metric::FlipMean), vec![0, 1, 3, 4]);
    }
}
