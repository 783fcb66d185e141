//! The report's three plots, as small PNGs: error against time with the Pareto front marked,
//! error against depth, and error against samples per pixel with one line per sampler.
//!
//! Drawn with `plotters` into an RGB buffer and encoded with the `image` crate (which the
//! comparisons use to read images). Text comes from the Go font embedded in the binary (`assets/fonts/`, BSD-licensed) and
//! rendered by `ab_glyph`, pure Rust: no fontconfig, FreeType or system font is needed, so the
//! plots come out the same on a bare CI machine as on a desktop.
//!
//! Errors span decades (an RMSE of 1e-1 at depth 0 and 1e-6 at full depth), so the error axis is
//! logarithmic; a zero error, which a logarithm cannot place, is drawn on the axis' bottom edge.
//! Times and sample counts are logarithmic too, since the sweep doubles or quadruples them.
//! A point no axis can place (an infinite error, a NaN or zero time) is left out, and a plot
//! left with none is an error rather than an empty frame.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use super::csv::{Knob, Row};
use super::metrics::Metric;
use super::pareto::row_front;
use strum::VariantArray;

/// Width and height of every plot, in pixels.
pub const SIZE: (u32, u32) = (640, 400);

const FONT: &[u8] = include_bytes!("../../assets/fonts/Go-Regular.ttf");
pub(super) const FAMILY: &str = "sans-serif";

/// Okabe and Ito's palette, which stays distinguishable under the common colour blindnesses.
const COLOURS: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(240, 228, 66),
];

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("the embedded plot font does not parse")]
    Font,
    #[error("{plot}: no configuration has a finite time and {metric} to plot")]
    NoData { plot: &'static str, metric: &'static str },
    #[error("cannot draw the plot: {0}")]
    Draw(String),
    #[error("{}: cannot write the plot: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
}

/// Every row as a point of (`gpu_ms`, `metric`), coloured by the knob it moves; the Pareto front
/// (`pareto::row_front`) joined by a black line through ringed points.
pub fn error_vs_time(rows: &[Row], metric: Metric, title: &str, path: &Path) -> Result<(), PlotError> {
    let mut knobs: Vec<Knob> = Vec::new();
    for r in rows {
        if !knobs.contains(&r.knob) {
            knobs.push(r.knob);
        }
    }
    let groups: Vec<Group> = knobs
        .iter()
        .map(|&k| Group {
            label: k.to_string(),
            points: rows.iter().filter(|r| r.knob == k).map(|r| (r.gpu_ms, r.error.get(metric))).collect(),
        })
        .collect();
    let front: Vec<(f64, f64)> =
        row_front(rows, metric, 0.0).iter().map(|&i| (rows[i].gpu_ms, rows[i].error.get(metric))).collect();
    let spec = Spec { title, x_label: "GPU time (ms)", x: Scale::Log10, metric, lines: false, front: Some(front) };
    draw(path, "error vs time", &spec, &groups)
}

/// (`max_depth`, `metric`), one line per samples-per-pixel count. Pass the rows of the depth
/// sweep (and the grid); rows that differ in other knobs at the same depth would share a line.
pub fn error_vs_depth(rows: &[Row], metric: Metric, title: &str, path: &Path) -> Result<(), PlotError> {
    let mut counts: Vec<u32> = rows.iter().map(|r| r.samples).collect();
    counts.sort_unstable();
    counts.dedup();
    let groups: Vec<Group> = counts
        .iter()
        .map(|&n| Group {
            label: format!("{n} spp"),
            points: rows
                .iter()
                .filter(|r| r.samples == n)
                .map(|r| (f64::from(r.max_depth), r.error.get(metric)))
                .collect(),
        })
        .collect();
    let spec = Spec { title, x_label: "max depth", x: Scale::Integer, metric, lines: true, front: None };
    draw(path, "error vs depth", &spec, &groups)
}

/// (`samples`, `metric`), one line per sampler. Pass the rows of the samples sweep and the
/// sampler sweep.
pub fn error_vs_samples(rows: &[Row], metric: Metric, title: &str, path: &Path) -> Result<(), PlotError> {
    let groups: Vec<Group> = <whitted::scene::SamplerKind as VariantArray>::VARIANTS
        .iter()
        .map(|&s| Group {
            label: s.to_string(),
            points: rows
                .iter()
                .filter(|r| r.sampler == s)
                .map(|r| (f64::from(r.samples), r.error.get(metric)))
                .collect(),
        })
        .filter(|g| !g.points.is_empty())
        .collect();
    let spec = Spec { title, x_label: "samples per pixel", x: Scale::Log2, metric, lines: true, front: None };
    draw(path, "error vs samples", &spec, &groups)
}

struct Group {
    label: String,
    points: Vec<(f64, f64)>,
}

#[derive(Clone, Copy, PartialEq)]
enum Scale {
    Log10,
    Log2,
    Integer,
}

struct Spec<'a> {
    title: &'a str,
    x_label: &'a str,
    x: Scale,
    metric: Metric,
    /// Join each group's points in x order.
    lines: bool,
    front: Option<Vec<(f64, f64)>>,
}

impl Scale {
    /// Where `v` goes on the drawn (linear) axis; `None` for what this scale cannot place.
    fn place(self, v: f64) -> Option<f64> {
        match self {
            Scale::Log10 if v > 0.0 => Some(v.log10()),
            Scale::Log2 if v > 0.0 => Some(v.log2()),
            Scale::Integer => Some(v),
            _ => None,
        }
    }

    /// A tick label at drawn position `t`: the value it stands for. Log2 and integer axes
    /// label only whole steps, since 2^1.5 samples or depth 2.5 mean nothing.
    fn label(self, t: f64) -> String {
        let whole = (t - t.round()).abs() < 1e-9;
        match self {
            Scale::Log10 => short(10f64.powf(t)),
            Scale::Log2 if whole => format!("{}", 2f64.powf(t.round())),
            Scale::Integer if whole => format!("{}", t.round()),
            _ => String::new(),
        }
    }
}

/// Two significant digits, without an exponent where that stays short: "0.032", "16", "2.5e-5".
fn short(v: f64) -> String {
    if v == 0.0 || !(1e-3..1e5).contains(&v.abs()) {
        return format!("{v:.1e}").replace(".0e", "e");
    }
    let decimals = (1 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// The error axis: log10 of the error. Zeros, when there are any, are placed at `floor`, a
/// whole decade below the smallest positive error, where the tick reads "0".
struct ErrorAxis {
    floor: f64,
    has_zero: bool,
}

impl ErrorAxis {
    fn new(groups: &[Group]) -> ErrorAxis {
        let errors = || groups.iter().flat_map(|g| &g.points).map(|p| p.1);
        let min = errors().filter(|&e| e > 0.0 && e.is_finite()).fold(f64::INFINITY, f64::min);
        let floor = if min.is_finite() { min.log10().floor() - 1.0 } else { -6.0 };
        ErrorAxis { floor, has_zero: errors().any(|e| e == 0.0) }
    }

    fn label(&self, t: f64) -> String {
        if self.has_zero && (t - self.floor).abs() < 1e-9 { "0".into() } else { Scale::Log10.label(t) }
    }

    fn place(&self, e: f64) -> Option<f64> {
        if e == 0.0 {
            Some(self.floor)
        } else if e > 0.0 && e.is_finite() {
            Some(e.log10())
        } else {
            None
        }
    }
}

fn draw(path: &Path, plot: &'static str, spec: &Spec, groups: &[Group]) -> Result<(), PlotError> {
    register_font()?;
    let y_axis = ErrorAxis::new(groups);
    let placed = |p: &(f64, f64)| Some((spec.x.place(p.0)?, y_axis.place(p.1)?)).filter(|(x, _)| x.is_finite());
    let series: Vec<(String, Vec<(f64, f64)>)> = groups
        .iter()
        .map(|g| {
            let mut pts: Vec<(f64, f64)> = g.points.iter().filter_map(placed).collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            (g.label.clone(), pts)
        })
        .collect();
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    if all.is_empty() {
        return Err(PlotError::NoData { plot, metric: spec.metric.column() });
    }
    let range = |v: &mut dyn Iterator<Item = f64>, pad: f64| {
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
        // One point (or all at one value) still needs an axis of some length.
        let pad = if hi > lo { pad * (hi - lo) } else { 0.5 };
        (lo - pad)..(hi + pad)
    };
    let x_range = range(&mut all.iter().map(|p| p.0), 0.05);
    let y_range = range(&mut all.iter().map(|p| p.1), 0.05);

    let (w, h) = SIZE;
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(spec.title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x_range, y_range)
            .map_err(draw_err)?;
        let x_fmt = |t: &f64| spec.x.label(*t);
        let y_fmt = |t: &f64| y_axis.label(*t);
        chart
            .configure_mesh()
            .x_desc(spec.x_label)
            .y_desc(spec.metric.label())
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((FAMILY, 13))
            .axis_desc_style((FAMILY, 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        for (i, (label, pts)) in series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            if spec.lines {
                chart.draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2))).map_err(draw_err)?;
            }
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(draw_err)?
                .label(label.as_str())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, colour.filled()));
        }
        if let Some(front) = &spec.front {
            let pts: Vec<(f64, f64)> = front.iter().filter_map(placed).collect();
            chart.draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(1))).map_err(draw_err)?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 7, BLACK.stroke_width(1))))
                .map_err(draw_err)?
                .label("Pareto front")
                .legend(|(x, y)| Circle::new((x + 8, y), 6, BLACK.stroke_width(1)));
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    let img = image::RgbImage::from_raw(w, h, buffer).expect("the buffer is width * height RGB pixels");
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|source| PlotError::Write { path: path.to_path_buf(), source })
}

pub(super) fn draw_err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Registers the embedded font once per process, under the family name the plots ask for.
pub(super) fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::csv::Precision;
    use crate::accuracy::metrics::ImageError;
    use whitted::scene::{RayOffset, SamplerKind};

    fn row(knob: Knob, samples: u32, max_depth: u32, sampler: SamplerKind, gpu_ms: f64, err: f64) -> Row {
        Row {
            scene: "test".into(),
            knob,
            samples,
            max_depth,
            bailout: 0.0,
            sampler,
            ray_offset: RayOffset::ErrorBound,
            precision: Precision::F32,
            segments: None,
            gpu_ms_min: gpu_ms,
            gpu_ms,
            gpu_ms_max: gpu_ms,
            timer: whitted::Timer::Timestamps,
            repeats: 1,
            cut: 0,
            mrays_per_s: 1.0,
            error: ImageError { rmse: err, max_abs: 2.0 * err, flip_mean: err, frac_over_1_255: 0.0 },
            adapter: "test".into(),
        }
    }

    fn rows() -> Vec<Row> {
        let mut rows = Vec::new();
        for (i, s) in [SamplerKind::Regular, SamplerKind::Jittered, SamplerKind::MultiJittered].into_iter().enumerate()
        {
            for (j, n) in [1u32, 4, 16, 64].into_iter().enumerate() {
                let err = 0.1 / f64::from(n).sqrt() * (1.0 - 0.2 * i as f64);
                rows.push(row(Knob::Samples, n, 5, s, f64::from(n) * (1.0 + 0.1 * j as f64), err));
            }
        }
        for d in 0..=5 {
            // Depth 5 reaches the reference: a zero error, drawn on the axis' edge.
            let err = if d == 5 { 0.0 } else { 0.5f64.powi(d as i32 + 1) };
            rows.push(row(Knob::MaxDepth, 16, d, SamplerKind::MultiJittered, 10.0 + f64::from(d), err));
        }
        rows
    }

    #[test]
    fn the_three_plots_are_pictures_of_the_stated_size() {
        let dir = std::env::temp_dir().join(format!("whitted-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rows = rows();
        let depth: Vec<Row> = rows.iter().filter(|r| r.knob == Knob::MaxDepth).cloned().collect();
        let samples: Vec<Row> = rows.iter().filter(|r| r.knob == Knob::Samples).cloned().collect();
        error_vs_time(&rows, Metric::FlipMean, "test: FLIP vs time", &dir.join("time.png")).unwrap();
        error_vs_depth(&depth, Metric::Rmse, "test: RMSE vs depth", &dir.join("depth.png")).unwrap();
        error_vs_samples(&samples, Metric::MaxAbs, "test: max vs samples", &dir.join("samples.png")).unwrap();
        for name in ["time.png", "depth.png", "samples.png"] {
            let img = image::open(dir.join(name)).unwrap().into_rgb8();
            assert_eq!(img.dimensions(), SIZE, "{name}");
            let first = *img.get_pixel(0, 0);
            assert!(img.pixels().any(|p| *p != first), "{name} is one colour");
            // The caption is drawn in the top strip, so the embedded font rendered.
            let caption_ink = (0..30)
                .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
                .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 128))
                .count();
            assert!(caption_ink > 50, "{name}: no caption text ({caption_ink} dark pixels)");
            // Some colour from the palette, not only black text on white.
            assert!(img.pixels().any(|p| p.0[0].abs_diff(p.0[2]) > 60), "{name} has no coloured series");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tick_labels_are_short_and_say_what_they_stand_for() {
        let labels: Vec<String> = [1.0, 1.6, 25.0, 100.0, 0.032, 0.001, 2.5e-5, 3.2e5].map(short).into();
        assert_eq!(labels, ["1", "1.6", "25", "100", "0.032", "0.001", "2.5e-5", "3.2e5"]);
        assert_eq!(Scale::Log2.label(4.0), "16");
        assert_eq!(Scale::Log2.label(4.5), "");
        assert_eq!(Scale::Integer.label(3.0), "3");
        let with_zero = ErrorAxis { floor: -4.0, has_zero: true };
        assert_eq!((with_zero.label(-4.0), with_zero.label(-3.0)), ("0".to_string(), "0.001".to_string()));
        assert_eq!(ErrorAxis { floor: -4.0, has_zero: false }.label(-4.0), "1e-4");
    }

    #[test]
    fn a_plot_without_finite_points_is_an_error() {
        let dir = std::env::temp_dir();
        let nan = [row(Knob::Base, 1, 1, SamplerKind::Regular, f64::NAN, f64::INFINITY)];
        let err = error_vs_time(&nan, Metric::Rmse, "t", &dir.join("never.png")).unwrap_err();
        assert!(matches!(err, PlotError::NoData { metric: "rmse", .. }), "{err}");
        assert!(!dir.join("never.png").exists());
    }
}
