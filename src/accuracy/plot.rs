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

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use super::csv::{Knob, Row};
use super::metrics::Metric;
use super::pareto::row_front;
use strum::VariantArray;

/// Width and height of every plot, in pixels: the chart, and the legend in a strip of
/// `LEGEND_WIDTH` to its right, where it can hide no point.
pub const SIZE: (u32, u32) = (840, 400);
const LEGEND_WIDTH: u32 = 200;

const FONT: &[u8] = include_bytes!("../../assets/fonts/Go-Regular.ttf");
pub(super) const FAMILY: &str = "sans-serif";

/// Okabe and Ito's palette, which stays distinguishable under the common colour blindnesses,
/// with a mid grey in place of its eighth, black, which is the Pareto front's, and a dark
/// purple for a ninth knob (the bail-out's). One per knob, so that the time plot's series never
/// share one (with seven, the grid's points were drawn in the base's blue).
const COLOURS: [RGBColor; 9] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(240, 228, 66),
    RGBColor(120, 120, 120),
    RGBColor(90, 40, 120),
];
/// The reference's floor band: a pale blue that no mesh line, series or mark uses.
const FLOOR_BAND: RGBColor = RGBColor(210, 225, 245);
const _: () = assert!(COLOURS.len() >= <Knob as VariantArray>::VARIANTS.len(), "a knob without a colour of its own");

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

/// What a plot marks beside its points: the reference's own error in the plotted metric (a grey
/// band up to it: below it nothing is resolved) and the report's target (a dashed line).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Marks {
    pub floor: Option<f64>,
    pub target: Option<f64>,
}

/// A peer renderer's points on the time plots, (time in ms, error), each with a tag (its samples
/// per pixel) written beside it. Drawn in a marker shape no knob uses, apart from the front.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PeerSeries {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub tags: Vec<String>,
}

/// The peers' colours: a dark brown and a dark teal, neither in `COLOURS` nor the front's black.
const PEER_COLOURS: [RGBColor; 2] = [RGBColor(120, 60, 0), RGBColor(0, 80, 80)];

/// Every row as a point of (`gpu_ms`, `metric`), coloured by the knob it moves; the Pareto front
/// (`pareto::row_front`, with `marks.floor` as its error floor) joined by a black line through
/// ringed points, each labelled with its samples and depth; `marks` drawn as `Marks` says; each
/// of `peers` as triangles (the first) or crosses (the second), tagged. The front is
/// whitted's alone.
pub fn error_vs_time(
    rows: &[Row],
    metric: Metric,
    title: &str,
    marks: Marks,
    peers: &[PeerSeries],
    path: &Path,
) -> Result<(), PlotError> {
    time_plot_marked(rows, metric, title, marks, peers)?.save(path)
}

#[cfg(test)]
fn time_plot(rows: &[Row], metric: Metric, title: &str) -> Result<Plot, PlotError> {
    time_plot_marked(rows, metric, title, Marks::default(), &[])
}

fn time_plot_marked(
    rows: &[Row],
    metric: Metric,
    title: &str,
    marks: Marks,
    peers: &[PeerSeries],
) -> Result<Plot, PlotError> {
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
    let on_front = row_front(rows, metric, marks.floor.unwrap_or(0.0));
    let front: Vec<(f64, f64)> = on_front.iter().map(|&i| (rows[i].gpu_ms, rows[i].error.get(metric))).collect();
    let labels: Vec<String> =
        on_front.iter().map(|&i| format!("{}spp d{}", rows[i].samples, rows[i].max_depth)).collect();
    let spec = Spec {
        title,
        x_label: if peers.is_empty() {
            "GPU time (ms)"
        } else {
            "time (ms): whitted's kernel, the peers' render calls"
        },
        x: Scale::Log10,
        metric,
        lines: false,
        front: Some(Front { points: front, labels }),
        marks,
        peers,
    };
    draw("error vs time", &spec, &groups)
}

/// (`max_depth`, `metric`), one line per samples-per-pixel count. Pass the rows of the depth
/// sweep (and the grid); rows that differ in other knobs at the same depth would share a line.
pub fn error_vs_depth(rows: &[Row], metric: Metric, title: &str, marks: Marks, path: &Path) -> Result<(), PlotError> {
    depth_plot_marked(rows, metric, title, marks)?.save(path)
}

#[cfg(test)]
fn depth_plot(rows: &[Row], metric: Metric, title: &str) -> Result<Plot, PlotError> {
    depth_plot_marked(rows, metric, title, Marks::default())
}

fn depth_plot_marked(rows: &[Row], metric: Metric, title: &str, marks: Marks) -> Result<Plot, PlotError> {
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
    let spec =
        Spec { title, x_label: "max depth", x: Scale::Depth, metric, lines: true, front: None, marks, peers: &[] };
    draw("error vs depth", &spec, &groups)
}

/// (`samples`, `metric`), one line per sampler. Pass the rows of the samples sweep and the
/// sampler sweep.
pub fn error_vs_samples(rows: &[Row], metric: Metric, title: &str, marks: Marks, path: &Path) -> Result<(), PlotError> {
    samples_plot_marked(rows, metric, title, marks)?.save(path)
}

#[cfg(test)]
fn samples_plot(rows: &[Row], metric: Metric, title: &str) -> Result<Plot, PlotError> {
    samples_plot_marked(rows, metric, title, Marks::default())
}

fn samples_plot_marked(rows: &[Row], metric: Metric, title: &str, marks: Marks) -> Result<Plot, PlotError> {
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
    let spec = Spec {
        title,
        x_label: "samples per pixel",
        x: Scale::Log2,
        metric,
        lines: true,
        front: None,
        marks,
        peers: &[],
    };
    draw("error vs samples", &spec, &groups)
}

/// A drawn plot, before it is written: the picture and where on it the data went.
struct Plot {
    image: image::RgbImage,
    #[cfg_attr(not(test), allow(dead_code))]
    frame: Frame,
}

/// Where a plot put its data. Only the tests read it: from it they work out, without plotters,
/// the pixel where each point must be, and look for it in the PNG.
#[cfg_attr(not(test), allow(dead_code))]
struct Frame {
    /// The plotting area inside the axes, in pixels (end-exclusive, as plotters reports it):
    /// the x range runs left to right, the y range top to bottom.
    area: (Range<i32>, Range<i32>),
    /// The drawn ranges that area spans, in axis units: log10 or log2 of the data on a
    /// logarithmic axis, so log10 of the error on y.
    x: Range<f64>,
    y: Range<f64>,
}

impl Plot {
    fn save(&self, path: &Path) -> Result<(), PlotError> {
        self.image
            .save_with_format(path, image::ImageFormat::Png)
            .map_err(|source| PlotError::Write { path: path.to_path_buf(), source })
    }
}

struct Group {
    label: String,
    points: Vec<(f64, f64)>,
}

#[derive(Clone, Copy, PartialEq)]
enum Scale {
    Log10,
    Log2,
    /// Depths from 0 to 1000: log2(depth + 1), so that 0 has a place and the doubling sweep past
    /// the scene's own depth does not squash depths 0 to 12 into the axis' first pixels.
    Depth,
}

/// The Pareto front's points and a label for each.
struct Front {
    points: Vec<(f64, f64)>,
    labels: Vec<String>,
}

struct Spec<'a> {
    title: &'a str,
    x_label: &'a str,
    x: Scale,
    metric: Metric,
    /// Join each group's points in x order.
    lines: bool,
    front: Option<Front>,
    marks: Marks,
    peers: &'a [PeerSeries],
}

impl Scale {
    /// Where `v` goes on the drawn (linear) axis; `None` for what this scale cannot place.
    fn place(self, v: f64) -> Option<f64> {
        match self {
            Scale::Log10 if v > 0.0 => Some(v.log10()),
            Scale::Log2 if v > 0.0 => Some(v.log2()),
            Scale::Depth if v >= 0.0 => Some((v + 1.0).log2()),
            _ => None,
        }
    }

    /// A tick label at drawn position `t`: the value it stands for. Log2 and depth axes label
    /// only whole steps (depths 0, 1, 3, 7, ...), since 2^1.5 samples or depth 1.8 mean nothing.
    fn label(self, t: f64) -> String {
        let whole = (t - t.round()).abs() < 1e-9;
        match self {
            Scale::Log10 => short(10f64.powf(t)),
            Scale::Log2 if whole => format!("{}", 2f64.powf(t.round())),
            Scale::Depth if whole => format!("{}", 2f64.powf(t.round()) - 1.0),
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

fn draw(plot: &'static str, spec: &Spec, groups: &[Group]) -> Result<Plot, PlotError> {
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
    // Each peer with its placed points, each point with its tag.
    type Tagged<'t> = Vec<((f64, f64), &'t str)>;
    let peers: Vec<(&PeerSeries, Tagged)> = spec
        .peers
        .iter()
        .map(|p| {
            let tags = p.tags.iter().map(String::as_str).chain(std::iter::repeat(""));
            (p, p.points.iter().zip(tags).filter_map(|(q, t)| Some((placed(q)?, t))).collect())
        })
        .collect();
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.1.iter().copied())
        .chain(peers.iter().flat_map(|(_, pts)| pts.iter().map(|p| p.0)))
        .collect();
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
    let area = {
        let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (chart_area, legend_area) = root.split_horizontally(w - LEGEND_WIDTH);
        let mut legend: Vec<(String, Key)> = Vec::new();
        let mut chart = ChartBuilder::on(&chart_area)
            .caption(spec.title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x_range.clone(), y_range.clone())
            .map_err(draw_err)?;
        let area = chart.plotting_area().get_pixel_range();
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
        // The reference's floor, a pale band from the axis' bottom up to it: errors inside it
        // are not resolved. Drawn over the mesh, before the points.
        if let Some(floor) = spec.marks.floor.and_then(|f| y_axis.place(f)) {
            let top = floor.min(y_range.end);
            if top > y_range.start {
                let band = Rectangle::new([(x_range.start, y_range.start), (x_range.end, top)], FLOOR_BAND.filled());
                chart.draw_series(std::iter::once(band)).map_err(draw_err)?;
                legend.push(("reference's own error".into(), Key::Band));
            }
        }
        for (i, (label, pts)) in series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            if spec.lines {
                chart.draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2))).map_err(draw_err)?;
            }
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled()))).map_err(draw_err)?;
            legend.push((label.clone(), Key::Dot(colour)));
        }
        for (i, (peer, pts)) in peers.iter().enumerate() {
            let colour = PEER_COLOURS[i % PEER_COLOURS.len()];
            let style = colour.stroke_width(2);
            if i % 2 == 0 {
                chart.draw_series(pts.iter().map(|&(p, _)| TriangleMarker::new(p, 7, style))).map_err(draw_err)?;
                legend.push((peer.label.clone(), Key::Triangle(colour)));
            } else {
                chart.draw_series(pts.iter().map(|&(p, _)| Cross::new(p, 6, style))).map_err(draw_err)?;
                legend.push((peer.label.clone(), Key::Cross(colour)));
            }
            let font = (FAMILY, 11).into_font().color(&colour);
            chart
                .draw_series(
                    pts.iter().map(|&(p, tag)| EmptyElement::at(p) + Text::new(tag.to_string(), (9, 2), font.clone())),
                )
                .map_err(draw_err)?;
        }
        if let Some(target) = spec.marks.target.and_then(|t| y_axis.place(t)).filter(|t| y_range.contains(t)) {
            let dashes = (0..40).map(|k| {
                let a = x_range.start + (x_range.end - x_range.start) * k as f64 / 40.0;
                let b = a + (x_range.end - x_range.start) / 80.0;
                PathElement::new(vec![(a, target), (b, target)], RGBColor(200, 0, 0).stroke_width(1))
            });
            chart.draw_series(dashes).map_err(draw_err)?;
            legend.push(("target".into(), Key::Dashes));
        }
        if let Some(Front { points: front, labels }) = &spec.front {
            let pts: Vec<(f64, f64)> = front.iter().filter_map(placed).collect();
            chart.draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(1))).map_err(draw_err)?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 7, BLACK.stroke_width(1)))).map_err(draw_err)?;
            legend.push(("Pareto front".into(), Key::Ring));
            let named = front.iter().zip(labels).filter_map(|(p, l)| Some((placed(p)?, l)));
            chart
                .draw_series(named.map(|(p, l)| {
                    EmptyElement::at(p) + Text::new(l.clone(), (9, -14), (FAMILY, 11).into_font().color(&BLACK))
                }))
                .map_err(draw_err)?;
        }
        draw_legend(&legend_area, &legend)?;
        root.present().map_err(draw_err)?;
        area
    };
    let image = image::RgbImage::from_raw(w, h, buffer).expect("the buffer is width * height RGB pixels");
    Ok(Plot { image, frame: Frame { area, x: x_range, y: y_range } })
}

/// What a legend entry shows beside its label: the mark the plot draws for it.
enum Key {
    Band,
    Dot(RGBColor),
    Triangle(RGBColor),
    Cross(RGBColor),
    Dashes,
    Ring,
}

/// The legend, one entry a line from the top of `area` (the strip right of the chart), each its
/// mark drawn as the chart draws it, then its label.
fn draw_legend(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    entries: &[(String, Key)],
) -> Result<(), PlotError> {
    let font = (FAMILY, 13).into_font().color(&BLACK);
    for (k, (label, key)) in entries.iter().enumerate() {
        let (x, y) = (10, 40 + 20 * k as i32);
        match *key {
            Key::Band => area.draw(&Rectangle::new([(x - 6, y - 5), (x + 6, y + 5)], FLOOR_BAND.filled())),
            Key::Dot(c) => area.draw(&Circle::new((x, y), 4, c.filled())),
            Key::Triangle(c) => area.draw(&TriangleMarker::new((x, y), 7, c.stroke_width(2))),
            Key::Cross(c) => area.draw(&Cross::new((x, y), 6, c.stroke_width(2))),
            Key::Dashes => area.draw(&PathElement::new(vec![(x - 8, y), (x + 8, y)], RGBColor(200, 0, 0))),
            Key::Ring => area.draw(&Circle::new((x, y), 6, BLACK.stroke_width(1))),
        }
        .map_err(draw_err)?;
        area.draw(&Text::new(label.clone(), (x + 14, y - 7), font.clone())).map_err(draw_err)?;
    }
    Ok(())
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
mod tests;
