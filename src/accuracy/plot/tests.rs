//! The plots' tests: each reads the PNG back and looks for a known colour in a known place,
//! with a negative control that shows the check can fail.

use super::*;
use crate::accuracy::metrics::ImageError;
use image::{Rgb, RgbImage};
use whitted::scene::SamplerKind;

fn row(knob: Knob, samples: u32, max_depth: u32, sampler: SamplerKind, gpu_ms: f64, err: f64) -> Row {
    let error = ImageError { rmse: err, max_abs: 2.0 * err, flip_mean: err, frac_over_1_255: 0.0, rel_mse: 0.0 };
    Row { sampler, ..Row::for_test(knob, samples, max_depth, gpu_ms, error) }
}

/// The `i`th series' colour, as the PNG holds it.
fn series(i: usize) -> Rgb<u8> {
    let RGBColor(r, g, b) = COLOURS[i];
    Rgb([r, g, b])
}

/// Writes `plot` as the report does and reads the PNG back, so that the tests look at what
/// a reader gets, the encoder included.
fn png(plot: Plot, name: &str) -> (RgbImage, Frame) {
    let path = std::env::temp_dir().join(format!("whitted-plot-{}-{name}.png", std::process::id()));
    plot.save(&path).unwrap();
    let img = image::open(&path).unwrap().into_rgb8();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(img.dimensions(), SIZE, "{name}");
    (img, plot.frame)
}

/// The pixel where the axes put axis coordinates `(x, y)` (log10 of a time, say), worked
/// out from the frame without plotters: a range's ends fall on the area's first and last
/// pixels, and y grows upwards. Plotters truncates to whole pixels, so its dot may sit up to
/// a pixel from this.
fn pixel(f: &Frame, (x, y): (f64, f64)) -> (f64, f64) {
    let (cols, rows) = (&f.area.0, &f.area.1);
    let tx = (x - f.x.start) / (f.x.end - f.x.start);
    let ty = (y - f.y.start) / (f.y.end - f.y.start);
    (
        f64::from(cols.start) + tx * f64::from(cols.end - 1 - cols.start),
        f64::from(rows.end - 1) - ty * f64::from(rows.end - 1 - rows.start),
    )
}

/// The pixels of `img` within `radius` of `at` that pass `keep`.
fn pixels_near(img: &RgbImage, at: (f64, f64), radius: f64, keep: impl Fn(Rgb<u8>) -> bool) -> Vec<(f64, f64)> {
    let r = radius.ceil() as i64;
    let (cx, cy) = (at.0.round() as i64, at.1.round() as i64);
    (cy - r..=cy + r)
        .flat_map(|y| (cx - r..=cx + r).map(move |x| (x, y)))
        .filter(|&(x, y)| (0..i64::from(img.width())).contains(&x) && (0..i64::from(img.height())).contains(&y))
        .map(|(x, y)| (x as f64, y as f64))
        .filter(|&(x, y)| (x - at.0).hypot(y - at.1) <= radius && keep(*img.get_pixel(x as u32, y as u32)))
        .collect()
}

/// The centre of the dot of `colour` around pixel `at`, if one is there: the mean place of
/// that colour's pixels within 4 of `at`, when there are at least 30. A point is a filled
/// disc of radius 4 (49 pixels, some covered where the Pareto line crosses it or blended at
/// its rim: 33 at the fewest in these tests), while a 2-pixel line passing through leaves
/// under 20 (17 measured). The window is the dot's own size, so this finds a dot up to about
/// 3 pixels off: coarse beside plotters' one-pixel rounding, fine beside a misplaced point,
/// which lands tens of pixels away.
fn dot(img: &RgbImage, colour: Rgb<u8>, at: (f64, f64)) -> Option<(f64, f64)> {
    let ink = pixels_near(img, at, 4.0, |p| p == colour);
    let n = ink.len() as f64;
    (ink.len() >= 30).then(|| (ink.iter().map(|p| p.0).sum::<f64>() / n, ink.iter().map(|p| p.1).sum::<f64>() / n))
}

/// Whether a dot of `colour` is drawn where the frame puts `at`: found there, its centre
/// within 1.5 pixels.
fn drawn_at(img: &RgbImage, frame: &Frame, colour: Rgb<u8>, at: (f64, f64)) -> bool {
    let want = pixel(frame, at);
    dot(img, colour, want).is_some_and(|d| (d.0 - want.0).hypot(d.1 - want.1) <= 1.5)
}

/// The indices of the points in `want` (a colour, and axis coordinates) that have no dot of
/// their colour where the frame puts them.
fn missing(img: &RgbImage, frame: &Frame, want: &[(Rgb<u8>, (f64, f64))]) -> Vec<usize> {
    (0..want.len()).filter(|&i| !drawn_at(img, frame, want[i].0, want[i].1)).collect()
}

/// Whether a line of `colour` runs from `a` to `b` (axis coordinates): its colour within
/// 1.5 pixels of the points a quarter, half and three quarters of the way along.
fn segment(img: &RgbImage, frame: &Frame, colour: Rgb<u8>, a: (f64, f64), b: (f64, f64)) -> bool {
    let (pa, pb) = (pixel(frame, a), pixel(frame, b));
    [0.25, 0.5, 0.75].iter().all(|t| {
        let at = (pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1));
        !pixels_near(img, at, 1.5, |p| p == colour).is_empty()
    })
}

/// Whether `pts` (axis coordinates) are dots of `colour`, each joined to the next.
fn joined(img: &RgbImage, frame: &Frame, colour: Rgb<u8>, pts: &[(f64, f64)]) -> bool {
    pts.iter().all(|&p| drawn_at(img, frame, colour, p))
        && pts.windows(2).all(|w| segment(img, frame, colour, w[0], w[1]))
}

/// `img` and `frame` turned upside down together: each dot is still where the flipped frame
/// puts it, but the frame's y range now runs from the top down, as a plot drawn with a
/// reversed range would be.
fn upside_down(img: &RgbImage, frame: &Frame) -> (RgbImage, Frame) {
    let h = img.height() as i32;
    let rows = &frame.area.1;
    let flipped = Frame {
        area: (frame.area.0.clone(), h - rows.end..h - rows.start),
        x: frame.x.clone(),
        y: frame.y.end..frame.y.start,
    };
    (image::imageops::flip_vertical(img), flipped)
}

/// `img` and `frame` mirrored left to right together, as `upside_down` is top to bottom.
fn mirrored(img: &RgbImage, frame: &Frame) -> (RgbImage, Frame) {
    let w = img.width() as i32;
    let cols = &frame.area.0;
    let flipped = Frame {
        area: (w - cols.end..w - cols.start, frame.area.1.clone()),
        x: frame.x.end..frame.x.start,
        y: frame.y.clone(),
    };
    (image::imageops::flip_horizontal(img), flipped)
}

/// Four configurations far apart on both (log) axes: A and B move the samples, so they take
/// the first series' colour, C and D the depth, the second's. A, C and B are the Pareto
/// front; D, slower than C and worse, is not. The upper right, where the legend goes, is
/// empty.
fn spread() -> Vec<Row> {
    vec![
        row(Knob::Samples, 1, 5, SamplerKind::Regular, 1.0, 1e-1),
        row(Knob::MaxDepth, 16, 2, SamplerKind::MultiJittered, 10.0, 1e-2),
        row(Knob::MaxDepth, 16, 3, SamplerKind::MultiJittered, 30.0, 5e-2),
        row(Knob::Samples, 64, 5, SamplerKind::Regular, 100.0, 1e-3),
    ]
}
/// `spread`'s rows, by name.
const A: usize = 0;
const C: usize = 1;
const D: usize = 2;
const B: usize = 3;

/// Where the time plot must draw each of `spread`'s rows: its knob's colour, at
/// (log10 of the time, log10 of the error).
fn on_time_axes(rows: &[Row]) -> Vec<(Rgb<u8>, (f64, f64))> {
    let colour = |k: Knob| series(if k == Knob::Samples { 0 } else { 1 });
    rows.iter().map(|r| (colour(r.knob), (r.gpu_ms.log10(), r.error.rmse.log10()))).collect()
}

/// Each configuration is a dot in its knob's colour at the pixel where the plotting area and
/// the axes' ranges put its (log time, log error), and the other knob's colour is not there:
/// a point misplaced, dropped, clipped or given another series' colour fails it, and so
/// does one on the plotting area's edge, over an axis. Controls:
/// on the plot of the same rows with A's and B's errors swapped, A and B are not found where
/// the rows say, and with B made a hundred times slower, B alone is not at its old place.
#[test]
fn each_point_is_a_dot_of_its_series_colour_where_the_axes_put_it() {
    let rows = spread();
    let want = on_time_axes(&rows);
    let (img, frame) = png(time_plot(&rows, Metric::Rmse, "t").unwrap(), "time");
    assert_eq!(missing(&img, &frame, &want), [0usize; 0]);
    let swap_colour = |c: Rgb<u8>| if c == series(0) { series(1) } else { series(0) };
    let other: Vec<_> = want.iter().map(|&(c, p)| (swap_colour(c), p)).collect();
    assert_eq!(missing(&img, &frame, &other), [A, C, D, B]);
    // The ranges leave room round the data: no dot, nor its ring, crosses an axis.
    let (xs, ys) = (&frame.area.0, &frame.area.1);
    for (x, y) in want.iter().map(|w| pixel(&frame, w.1)) {
        assert!(x - 8.0 > f64::from(xs.start) && x + 8.0 < f64::from(xs.end), "{x} is on a y axis");
        assert!(y - 8.0 > f64::from(ys.start) && y + 8.0 < f64::from(ys.end), "{y} is on an x axis");
    }

    let mut swapped = rows.clone();
    (swapped[A].error, swapped[B].error) = (rows[B].error, rows[A].error);
    let (img, frame) = png(time_plot(&swapped, Metric::Rmse, "t").unwrap(), "swapped");
    assert_eq!(missing(&img, &frame, &want), [A, B]);

    let mut moved = rows.clone();
    moved[B].gpu_ms *= 100.0;
    let (img, frame) = png(time_plot(&moved, Metric::Rmse, "t").unwrap(), "moved");
    assert_eq!(missing(&img, &frame, &want), [B]);
}

/// For every two points of `want`, whether the dot of the one with the larger y is drawn
/// higher, and whether the dot of the one with the larger x is drawn further right; each
/// dot is looked for where the frame puts it.
fn reads_in_order(img: &RgbImage, frame: &Frame, want: &[(Rgb<u8>, (f64, f64))]) -> (bool, bool) {
    let dots: Vec<(f64, f64)> =
        want.iter().map(|&(c, p)| dot(img, c, pixel(frame, p)).expect("each point drawn")).collect();
    let pairs = || (0..want.len()).flat_map(|i| (0..want.len()).map(move |j| (i, j)));
    let higher = pairs().filter(|&(i, j)| want[i].1.1 > want[j].1.1).all(|(i, j)| dots[i].1 < dots[j].1);
    let right = pairs().filter(|&(i, j)| want[i].1.0 > want[j].1.0).all(|(i, j)| dots[i].0 > dots[j].0);
    (higher, right)
}

/// Read as a reader reads it, the time plot draws a larger error higher and a longer time
/// further right, on log axes: C (10 ms, 1e-2) sits midway between A (1 ms, 1e-1) and
/// B (100 ms, 1e-3) both ways, where linear axes would put it a tenth of the way along x and
/// nine tenths down y. A frame whose range ran backwards would still place every dot (the
/// check above), so the controls are the plot and its frame turned upside down, which
/// fails the error order only, and mirrored, which fails the time order only.
#[test]
fn larger_errors_are_drawn_higher_and_longer_times_further_right() {
    let want = on_time_axes(&spread());
    let (img, frame) = png(time_plot(&spread(), Metric::Rmse, "t").unwrap(), "order");
    assert_eq!(reads_in_order(&img, &frame, &want), (true, true));
    let at = |i: usize| dot(&img, want[i].0, pixel(&frame, want[i].1)).unwrap();
    let (a, b, c) = (at(A), at(B), at(C));
    assert!((c.0 - (a.0 + b.0) / 2.0).abs() < 1.5, "time is not on a log axis: {a:?} {c:?} {b:?}");
    assert!((c.1 - (a.1 + b.1) / 2.0).abs() < 1.5, "error is not on a log axis: {a:?} {c:?} {b:?}");

    let (flipped, flipped_frame) = upside_down(&img, &frame);
    assert_eq!(missing(&flipped, &flipped_frame, &want), [0usize; 0]);
    assert_eq!(reads_in_order(&flipped, &flipped_frame, &want), (false, true));
    let (mirror, mirror_frame) = mirrored(&img, &frame);
    assert_eq!(missing(&mirror, &mirror_frame, &want), [0usize; 0]);
    assert_eq!(reads_in_order(&mirror, &mirror_frame, &want), (true, false));
}

/// How much of a black ring of radius 7 (the Pareto front's mark) is drawn round `at`: the
/// dark pixels between 6 and 8.5 pixels out, of about 44 on a whole ring.
fn ring(img: &RgbImage, at: (f64, f64)) -> usize {
    pixels_near(img, at, 8.5, |p| p.0.iter().all(|&c| c < 100))
        .iter()
        .filter(|p| (p.0 - at.0).hypot(p.1 - at.1) >= 6.0)
        .count()
}

/// The marks are where their values put them: the reference's floor (3e-2 here) a pale
/// band from the bottom of the plotting area up to its row and no higher, the target (5e-2)
/// a red dashed line along its row. Controls: without marks neither colour is anywhere in
/// the plotting area; the floor raised to 7e-2 greys the target's row too.
#[test]
fn the_floor_is_a_band_below_its_value_and_the_target_a_red_line() {
    let rows = spread();
    let marks = Marks { floor: Some(3e-2), target: Some(5e-2) };
    let RGBColor(r, g, b) = FLOOR_BAND;
    let grey = |p: Rgb<u8>| p.0 == [r, g, b];
    let red = |p: Rgb<u8>| p.0[0] > 150 && p.0[1] < 80 && p.0[2] < 80;
    let count = |img: &RgbImage, frame: &Frame, x: f64, y: f64, keep: &dyn Fn(Rgb<u8>) -> bool| {
        pixels_near(img, pixel(frame, (x, y)), 3.0, keep).len()
    };
    let (img, frame) = png(time_plot_marked(&rows, Metric::Rmse, "t", marks, &[]).unwrap(), "marks");
    // Between points, where no dot lies: at log10 time 0.5 (3 ms).
    let (below, above) = (2e-2f64.log10(), 4e-2f64.log10());
    assert!(count(&img, &frame, 0.5, below, &grey) > 20, "no band below the floor");
    assert!(count(&img, &frame, 0.5, above, &grey) == 0, "band above the floor");
    let target = 5e-2f64.log10();
    let reds: usize = (1..10).map(|k| count(&img, &frame, 0.2 * k as f64, target, &red)).sum();
    assert!(reds > 20, "no red dashes along the target's row ({reds})");
    let (bare, frame) = png(time_plot(&rows, Metric::Rmse, "t").unwrap(), "no-marks");
    assert!(count(&bare, &frame, 0.5, below, &grey) == 0, "band without a floor");
    let reds: usize = (1..10).map(|k| count(&bare, &frame, 0.2 * k as f64, target, &red)).sum();
    assert_eq!(reds, 0, "red without a target");
    let high = Marks { floor: Some(7e-2), ..marks };
    let (img, frame) = png(time_plot_marked(&rows, Metric::Rmse, "t", high, &[]).unwrap(), "marks-high");
    assert!(count(&img, &frame, 0.5, above, &grey) > 20, "a floor of 7e-2 does not cover 4e-2");
}

/// The Pareto front is what the time plot rings: A, C and B, and not D, which C beats on
/// both time and error, so D is this check's control. A second control: made faster than
/// C (3 ms), D joins the front and gets its ring.
#[test]
fn the_pareto_front_rings_the_points_on_it_and_no_other() {
    let rows = spread();
    let (img, frame) = png(time_plot(&rows, Metric::Rmse, "t").unwrap(), "front");
    let rings: Vec<usize> = on_time_axes(&rows).iter().map(|w| ring(&img, pixel(&frame, w.1))).collect();
    assert!([A, C, B].iter().all(|&i| rings[i] >= 25) && rings[D] < 5, "rings round A, C, D, B: {rings:?}");

    let mut faster = rows.clone();
    (faster[D].gpu_ms_min, faster[D].gpu_ms, faster[D].gpu_ms_max) = (3.0, 3.0, 3.0);
    let (img, frame) = png(time_plot(&faster, Metric::Rmse, "t").unwrap(), "front-d");
    let d = on_time_axes(&faster)[D].1;
    assert!(ring(&img, pixel(&frame, d)) >= 25, "D on the front has no ring");
}

/// Each peer's points are markers of its own colour where the axes put them (the axes grow to
/// take them in), and the Pareto front stays whitted's: a peer faster and closer than every row
/// rings nothing and takes no ring away. Control: the plot without peers has neither peer
/// colour anywhere.
#[test]
fn the_peers_are_markers_of_their_own_beside_whitted_s_front() {
    let rows = spread();
    let peers = [
        PeerSeries {
            label: "POV-Ray".into(),
            points: vec![(0.5, 1e-3), (40.0, 2e-2)],
            tags: vec!["1spp".into(), "4spp".into()],
        },
        PeerSeries { label: "Mitsuba".into(), points: vec![(20.0, 5e-2)], tags: vec!["16spp".into()] },
    ];
    let ink = |i: usize| {
        let RGBColor(r, g, b) = PEER_COLOURS[i];
        move |p: Rgb<u8>| p == Rgb([r, g, b])
    };
    let (img, frame) = png(time_plot_marked(&rows, Metric::Rmse, "t", Marks::default(), &peers).unwrap(), "peers");
    for (i, peer) in peers.iter().enumerate() {
        for &(ms, err) in &peer.points {
            let at = pixel(&frame, (ms.log10(), err.log10()));
            let n = pixels_near(&img, at, 8.0, ink(i)).len();
            assert!(n >= 8, "{} at ({ms} ms, {err}): {n} pixels of its colour", peer.label);
        }
    }
    let rings: Vec<usize> = on_time_axes(&rows).iter().map(|w| ring(&img, pixel(&frame, w.1))).collect();
    assert!([A, C, B].iter().all(|&i| rings[i] >= 25) && rings[D] < 5, "the front moved: {rings:?}");
    // The legend lies in its strip right of the plotting area, where it hides no point (the
    // first peer point sits in the lower left corner, where a legend inside the chart went).
    let strip = SIZE.0 - LEGEND_WIDTH;
    assert!(frame.area.0.end as u32 <= strip, "the plotting area runs into the legend strip");
    for i in 0..peers.len() {
        let keys = (0..SIZE.1).flat_map(|y| (strip..SIZE.0).map(move |x| (x, y)));
        assert!(keys.filter(|&(x, y)| ink(i)(*img.get_pixel(x, y))).count() >= 8, "no legend key for peer {i}");
    }
    let (bare, _) = png(time_plot(&rows, Metric::Rmse, "t").unwrap(), "no-peers");
    for i in 0..PEER_COLOURS.len() {
        assert!(bare.pixels().all(|&p| !ink(i)(p)), "peer colour {i} without peers");
    }
}

/// The depth plot joins a series' points in depth order, whatever the rows' order: a dot at
/// each depth, a line from each to the next, and no line along the chords that would skip
/// one (the errors zigzag, so those chords cross empty space). A zero error is a dot on the
/// axis' floor, a decade below the smallest positive error (1e-4). Controls: the same
/// picture read as if joined in the order 0, 2, 1, 3 fails, and so does the plot whose
/// depth-1 and depth-2 errors are swapped.
#[test]
fn a_line_joins_its_points_in_depth_order() {
    let at = |d: u32, err: f64| row(Knob::MaxDepth, 4, d, SamplerKind::Regular, 1.0, err);
    let rows = [at(2, 1e-2), at(0, 1e-1), at(3, 0.0), at(1, 1e-4)];
    let depth = |d: f64| Scale::Depth.place(d).unwrap();
    let pts = [(depth(0.0), -1.0), (depth(1.0), -4.0), (depth(2.0), -2.0), (depth(3.0), -5.0)];
    let blue = series(0);
    let (img, frame) = png(depth_plot(&rows, Metric::Rmse, "d").unwrap(), "depth");
    assert!(joined(&img, &frame, blue, &pts), "the points are not joined in depth order");
    for (a, b) in [(pts[0], pts[2]), (pts[1], pts[3])] {
        let mid = pixel(&frame, ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0));
        assert!(pixels_near(&img, mid, 3.0, |p| p == blue).is_empty(), "a line skips a depth near {mid:?}");
    }
    assert!(!joined(&img, &frame, blue, &[pts[0], pts[2], pts[1], pts[3]]));

    let mut swapped = rows.clone();
    (swapped[0].error, swapped[3].error) = (rows[3].error, rows[0].error);
    let (img, frame) = png(depth_plot(&swapped, Metric::Rmse, "d").unwrap(), "depth-swapped");
    assert!(!joined(&img, &frame, blue, &pts));
}

/// The samples plot draws one line per sampler in that sampler's colour (the samplers'
/// order: regular first, jittered second), on a log2 axis where 1, 4, 16 and 64 samples are
/// evenly spaced. Control: the plot of the same rows with the two samplers' names swapped
/// has neither line in its colour.
#[test]
fn one_line_per_sampler_on_a_log2_axis() {
    let at = |s: SamplerKind, n: u32, scale: f64| {
        row(Knob::Samples, n, 5, s, f64::from(n), scale * 0.1 / f64::from(n).sqrt())
    };
    let (regular, jittered) = (SamplerKind::Regular, SamplerKind::Jittered);
    let mut rows: Vec<Row> = [64, 1, 16, 4].iter().map(|&n| at(regular, n, 1.0)).collect();
    rows.extend([4, 64, 1, 16].iter().map(|&n| at(jittered, n, 4.0)));
    let line = |scale: f64| -> Vec<(f64, f64)> {
        [1u32, 4, 16, 64].iter().map(|&n| (f64::from(n).log2(), (scale * 0.1 / f64::from(n).sqrt()).log10())).collect()
    };
    let (img, frame) = png(samples_plot(&rows, Metric::Rmse, "s").unwrap(), "samples");
    assert!(joined(&img, &frame, series(0), &line(1.0)), "no regular line");
    assert!(joined(&img, &frame, series(1), &line(4.0)), "no jittered line");
    let xs: Vec<f64> = line(1.0).iter().map(|&p| dot(&img, series(0), pixel(&frame, p)).unwrap().0).collect();
    let steps: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(steps.iter().all(|s| (s - steps[0]).abs() < 1.5 && *s > 50.0), "not a log2 axis: {xs:?}");

    let renamed: Vec<Row> = rows
        .iter()
        .map(|r| Row { sampler: if r.sampler == regular { jittered } else { regular }, ..r.clone() })
        .collect();
    let (img, frame) = png(samples_plot(&renamed, Metric::Rmse, "s").unwrap(), "samples-renamed");
    assert!(!joined(&img, &frame, series(0), &line(1.0)) && !joined(&img, &frame, series(1), &line(4.0)));
}

/// The colour most of the pixels within 3 of `at` have: a dot's, where one is drawn.
fn colour_at(img: &RgbImage, at: (f64, f64)) -> Rgb<u8> {
    let mut seen: Vec<(Rgb<u8>, usize)> = Vec::new();
    for p in pixels_near(img, at, 3.0, |_| true) {
        let c = *img.get_pixel(p.0 as u32, p.1 as u32);
        match seen.iter_mut().find(|s| s.0 == c) {
            Some(s) => s.1 += 1,
            None => seen.push((c, 1)),
        }
    }
    seen.into_iter().max_by_key(|s| s.1).expect("a pixel near").0
}

/// Every knob the sweep can move is a series of its own colour in the time plot, so no two
/// read as one: one row per knob, each a dot in a colour no other dot has. Control: the same
/// reading of two rows of one knob finds one colour.
#[test]
fn every_knob_has_a_colour_of_its_own() {
    let one =
        |i: usize, knob: Knob| row(knob, 1, 5, SamplerKind::Regular, 2f64.powi(i as i32), 0.1 * 0.5f64.powi(i as i32));
    let rows: Vec<Row> = Knob::VARIANTS.iter().enumerate().map(|(i, &k)| one(i, k)).collect();
    let (img, frame) = png(time_plot(&rows, Metric::Rmse, "t").unwrap(), "knobs");
    let colours: Vec<Rgb<u8>> =
        rows.iter().map(|r| colour_at(&img, pixel(&frame, (r.gpu_ms.log10(), r.error.rmse.log10())))).collect();
    for (i, c) in colours.iter().enumerate() {
        let knob = Knob::VARIANTS[i];
        assert!(COLOURS.iter().any(|&RGBColor(r, g, b)| c.0 == [r, g, b]), "{knob}'s dot is not a series': {c:?}");
        assert!(!colours[..i].contains(c), "{knob} has the colour of another knob: {colours:?}");
    }

    let twice = [one(0, Knob::Samples), one(3, Knob::Samples)];
    let (img, frame) = png(time_plot(&twice, Metric::Rmse, "t").unwrap(), "knobs-twice");
    let [a, b] = twice.map(|r| colour_at(&img, pixel(&frame, (r.gpu_ms.log10(), r.error.rmse.log10()))));
    assert_eq!(a, b);
}

/// Dark grey pixels (black text and its anti-aliased edge, not a series' colour) in the
/// strip above the plotting area, where the caption goes, less the 8 pixels next to the
/// area that a point's ring on the range's edge reaches.
fn caption_ink(img: &RgbImage, frame: &Frame) -> usize {
    let top = frame.area.1.start as u32 - 8;
    let text = |p: &Rgb<u8>| p.0[0] < 128 && p.0.iter().all(|&c| c == p.0[0]);
    (0..top).flat_map(|y| (0..img.width()).map(move |x| (x, y))).filter(|&(x, y)| text(img.get_pixel(x, y))).count()
}

/// The title is written above the plotting area in the embedded font (a font that failed
/// to load or draw would leave the strip blank). Control: a plot with an empty title has
/// no ink there.
#[test]
fn the_title_is_written_above_the_plot() {
    let (img, frame) = png(time_plot(&spread(), Metric::Rmse, "test: FLIP vs time").unwrap(), "title");
    assert!(caption_ink(&img, &frame) > 100, "no caption ({} dark pixels)", caption_ink(&img, &frame));
    let (img, frame) = png(time_plot(&spread(), Metric::Rmse, "").unwrap(), "untitled");
    assert_eq!(caption_ink(&img, &frame), 0);
}

#[test]
fn tick_labels_are_short_and_say_what_they_stand_for() {
    let labels: Vec<String> = [1.0, 1.6, 25.0, 100.0, 0.032, 0.001, 2.5e-5, 3.2e5].map(short).into();
    assert_eq!(labels, ["1", "1.6", "25", "100", "0.032", "0.001", "2.5e-5", "3.2e5"]);
    assert_eq!(Scale::Log2.label(4.0), "16");
    assert_eq!(Scale::Log2.label(4.5), "");
    assert_eq!(Scale::Depth.label(2.0), "3");
    assert_eq!(Scale::Depth.label(0.0), "0");
    assert_eq!(Scale::Depth.label(1.5), "");
    let with_zero = ErrorAxis { floor: -4.0, has_zero: true };
    assert_eq!((with_zero.label(-4.0), with_zero.label(-3.0)), ("0".to_string(), "0.001".to_string()));
    assert_eq!(ErrorAxis { floor: -4.0, has_zero: false }.label(-4.0), "1e-4");
}

#[test]
fn a_plot_without_finite_points_is_an_error() {
    let dir = std::env::temp_dir();
    let nan = [row(Knob::Base, 1, 1, SamplerKind::Regular, f64::NAN, f64::INFINITY)];
    let err = error_vs_time(&nan, Metric::Rmse, "t", Marks::default(), &[], &dir.join("never.png")).unwrap_err();
    assert!(matches!(err, PlotError::NoData { metric: "rmse", .. }), "{err}");
    assert!(!dir.join("never.png").exists());
}
