//! Which configurations are worth their time: the Pareto front of (time, error), and the
//! cheapest configuration that meets each of the report's two targets.

use super::csv::Row;
use super::metrics::Metric;

/// The report's visual target: a FLIP mean below this is hard to tell apart side by side.
pub const FLIP_TARGET: f64 = 0.01;

/// The report's HDR target: an RMSE in linear radiance below this (1e-2), for a user who keeps
/// the EXR rather than the 8-bit picture.
pub const RMSE_TARGET: f64 = 1e-2;

/// The report's pixel target: at most this fraction (0.1%) of pixels more than 1/255 off after
/// tone mapping, a stricter form of the parity tests' 99.5% within 1/255.
pub const FRAC_OVER_TARGET: f64 = 0.001;

/// A configuration as the front weighs it: its fastest, median and slowest time and its error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub min: f64,
    pub median: f64,
    pub max: f64,
    pub error: f64,
}

/// Whether `q` beats `p` beyond both spreads: never measurably slower (its fastest sample no
/// slower than `p`'s slowest) nor worse (its error at most `floor` above `p`'s), and measurably
/// better in one: faster beyond the spreads (its slowest sample faster than `p`'s fastest) or
/// better beyond the floor (its error more than `floor` below). So a difference smaller than the
/// timing spread or the reference's own error decides nothing.
pub fn dominates(q: &Spread, p: &Spread, floor: f64) -> bool {
    let not_slower = q.min <= p.max;
    let not_worse = q.error <= p.error + floor;
    let faster = q.max < p.min;
    let better = q.error + floor < p.error;
    not_slower && not_worse && (faster || better)
}

/// The indices of the points that no other point dominates (`dominates`, with the error
/// `floor`), by increasing median time (then error, then index). Two points that tie within the
/// spreads both stay: the choice between them is the user's. Points with a NaN or infinite
/// coordinate are never on the front: they have no measured cost or error to trade.
pub fn pareto_front(points: &[Spread], floor: f64) -> Vec<usize> {
    let finite = |p: &Spread| [p.min, p.median, p.max, p.error].iter().all(|x| x.is_finite());
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| finite(&points[i]))
        .filter(|&i| {
            !(0..points.len()).any(|j| j != i && finite(&points[j]) && dominates(&points[j], &points[i], floor))
        })
        .collect();
    front.sort_by(|&a, &b| {
        let (p, q) = (&points[a], &points[b]);
        p.median.total_cmp(&q.median).then(p.error.total_cmp(&q.error)).then(a.cmp(&b))
    });
    front
}

/// `pareto_front` of rows, by their time spread and `metric`, with the reference's own error in
/// that metric as the floor (0 where it has none).
pub fn row_front(rows: &[Row], metric: Metric, floor: f64) -> Vec<usize> {
    let points: Vec<Spread> = rows
        .iter()
        .map(|r| Spread { min: r.gpu_ms_min, median: r.gpu_ms, max: r.gpu_ms_max, error: r.error.get(metric) })
        .collect();
    pareto_front(&points, floor)
}

/// How two rows' times compare: `Some(Less)` when `a` is measurably faster (its slowest sample
/// beats `b`'s fastest), `Some(Greater)` when measurably slower, `None` when their ranges
/// overlap and no difference is measurable.
pub fn compare_times(a: &Row, b: &Row) -> Option<std::cmp::Ordering> {
    if a.gpu_ms_max < b.gpu_ms_min {
        Some(std::cmp::Ordering::Less)
    } else if a.gpu_ms_min > b.gpu_ms_max {
        Some(std::cmp::Ordering::Greater)
    } else {
        None
    }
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
    use crate::accuracy::csv::Knob;
    use crate::accuracy::metrics::ImageError;

    fn exact(points: &[(f64, f64)]) -> Vec<Spread> {
        points.iter().map(|&(t, e)| Spread { min: t, median: t, max: t, error: e }).collect()
    }

    /// Without spreads: point 2 is dominated by 1 (slower and worse); 4 repeats 3 exactly and
    /// both stay; 5 has 0's time but more error, 6 has 3's error but more time, 7 is NaN: all
    /// off the front.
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
        assert_eq!(pareto_front(&exact(&points), 0.0), vec![0, 1, 3, 4, 8]);
        assert_eq!(pareto_front(&[], 0.0), Vec::<usize>::new());
        assert_eq!(pareto_front(&exact(&[(2.0, 1.0)]), 0.0), vec![0]);
    }

    /// A point is beaten only beyond both spreads: 1 ms faster inside overlapping time ranges, or
    /// 4e-6 less error under a floor of 1e-4, beats nothing; the same differences beyond the
    /// spreads do. Negative control: with the spreads shrunk to nothing both are dominated.
    #[test]
    fn a_difference_inside_the_spreads_dominates_nothing() {
        let a = Spread { min: 9.0, median: 10.0, max: 12.0, error: 0.5 };
        let b = Spread { min: 10.0, median: 11.0, max: 13.0, error: 0.5 + 4e-6 };
        assert_eq!(pareto_front(&[a, b], 1e-4), vec![0, 1]);
        let apart = Spread { min: 20.0, median: 21.0, max: 22.0, error: 0.5 };
        assert_eq!(pareto_front(&[a, apart], 1e-4), vec![0], "slower beyond the spreads, no better");
        let point = |s: Spread| Spread { min: s.median, max: s.median, ..s };
        assert_eq!(pareto_front(&[point(a), point(b)], 0.0), vec![0]);
    }

    fn row(gpu_ms: f64, flip_mean: f64, frac_over_1_255: f64) -> Row {
        let error = ImageError { rmse: flip_mean, max_abs: flip_mean, flip_mean, frac_over_1_255, rel_mse: 0.0 };
        Row::for_test(Knob::Samples, 1, 1, gpu_ms, error)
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
        assert_eq!(row_front(&rows, Metric::FlipMean, 0.0), vec![0, 1, 3, 4]);
    }
}
