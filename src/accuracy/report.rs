//! What `whitted accuracy` writes: per scene `accuracy.csv`, three plots, a contact sheet, a
//! strip of depths and `accuracy.md`, which embeds them and says what they show; over several
//! scenes, a summary. Every number in them is one the sweep measured.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::csv::{self, CsvError, Knob, Row};
use super::metrics::{Metric, MetricsError, image_error};
use super::pareto::{FLIP_TARGET, FRAC_OVER_TARGET, RMSE_TARGET, compare_times, recommend};
use super::peers::{PeerPoint, Peers, display_name};
use super::plot::{self, PlotError};
use super::sheet::{Tile, contact_sheet};
use super::sweep::Point;
use strum::VariantArray;
use whitted::scene::{Precision, RayOffset, RenderSettings, SamplerKind};

/// Whether the sweep has an f64 row, and why not where it has none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum F64Kernel {
    /// The adapter has f64 shaders: the precision knob renders the f64 kernel.
    Swept,
    /// The adapter has none, so there is no f64 row.
    NotOnAdapter,
    /// The sweep ran on the CPU reference, f64 throughout: every row is f64.
    CpuReference,
}

/// The reference's own sampling error: below these a configuration cannot be told from one
/// that is exactly right. `rmse` is the estimate of the reference's RMSE (`reference::floor_rmse`);
/// `flip_mean` and `frac_over_1_255` are those of the floor reference against the main one,
/// upper bounds of the main one's (which has four times its samples).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Floor {
    pub rmse: f64,
    pub flip_mean: f64,
    pub frac_over_1_255: f64,
}

/// One scene's measurements, as the sweep made them.
pub struct SceneReport {
    pub name: String,
    /// The scene file, as given (the picks' commands render it).
    pub path: PathBuf,
    pub adapter: String,
    pub f64_kernel: F64Kernel,
    pub size: (u32, u32),
    pub reps: usize,
    /// How the reference was made (`reference::describe`), and whether it came from the cache.
    pub reference: String,
    pub reference_converged: bool,
    /// What the reference's own sampling error leaves unresolved (`reference` module docs).
    pub floor: Floor,
    pub reference_cached: bool,
    /// How the tessellation sweep's reference was made, for scenes with curved shapes.
    pub segments_reference: Option<String>,
    /// The scene's own render settings (tone mapping for the comparisons between depths).
    pub settings: RenderSettings,
    pub points: Vec<Point>,
    /// POV-Ray's and Mitsuba's renders of the scene against the same reference, where measured.
    pub peers: Peers,
    pub seconds: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Metrics(#[from] MetricsError),
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn write_text(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|source| ReportError::Write { path: path.into(), source })
}

/// What the measurements say, in numbers a sentence can carry.
pub struct Findings {
    /// The smallest depth from which every deeper one of the depth sweep differs from the
    /// scene's own depth on at most `FRAC_OVER_TARGET` of the pixels (by more than 1/255
    /// displayed): past it the image stops changing visibly.
    pub visible_depth: Option<u32>,
    /// The rows with the robust offset and with the book's epsilon.
    pub offsets: Option<(Row, Row)>,
    /// Per sampler, the slope of log RMSE against log samples (-0.5 is Monte Carlo's rate).
    pub sample_slopes: Vec<(SamplerKind, f64)>,
    pub cheapest_flip: Option<usize>,
    pub cheapest_pixels: Option<usize>,
    /// The rows of the scene's own f32 render and of the same in f64, where the sweep has both.
    pub precision: Option<(Row, Row)>,
    /// Paths the scene's own depth cuts (`rays.cut`), and the first depth of the depth sweep
    /// (exact renders) at which none is cut, if any up to `deepest`.
    pub own_cut: u64,
    pub converged_depth: Option<u32>,
    /// The deepest exact render of the sweep (`reference::deepest`: 1000, or 32 for glass).
    pub deepest: u32,
    /// The exact render at `deepest` and the bail-out's rows there, by threshold.
    pub bailouts: Option<(Row, Vec<Row>)>,
}

pub fn findings(r: &SceneReport) -> Result<Findings, ReportError> {
    // The scene's own depth is the base row (the sweep lists a render once).
    let depth_points: Vec<&Point> =
        r.points.iter().filter(|p| matches!(p.config.knob, Knob::MaxDepth | Knob::Base)).collect();
    let mut visible_depth = None;
    if let Some(deepest) = depth_points.iter().max_by_key(|p| p.config.max_depth) {
        let mut shallowest = deepest.config.max_depth;
        let mut by_depth = depth_points.clone();
        by_depth.sort_by_key(|p| std::cmp::Reverse(p.config.max_depth));
        for p in by_depth {
            if image_error(&deepest.film, &p.film, &r.settings)?.frac_over_1_255 > FRAC_OVER_TARGET {
                break;
            }
            shallowest = p.config.max_depth;
        }
        visible_depth = Some(shallowest);
    }
    let offset = |o: RayOffset| {
        r.points
            .iter()
            .find(|p| matches!(p.config.knob, Knob::RayOffset | Knob::Base) && p.config.ray_offset == o)
            .map(|p| p.row.clone())
    };
    let offsets = offset(RayOffset::ErrorBound).zip(offset(RayOffset::BookEpsilon));
    let in_precision = |q: Precision| {
        r.points
            .iter()
            .find(|p| matches!(p.config.knob, Knob::Precision | Knob::Base) && p.config.precision == q)
            .map(|p| p.row.clone())
    };
    let precision = in_precision(Precision::F32).zip(in_precision(Precision::F64));
    let base = r.points.first().map(|p| p.config);
    let mut sample_slopes = Vec::new();
    for &sampler in <SamplerKind as VariantArray>::VARIANTS {
        let pts: Vec<(f64, f64)> = r
            .points
            .iter()
            .filter(|p| {
                let c = p.config;
                c.sampler == sampler
                    && c.segments.is_none()
                    && Some(c.precision) == base.map(|b| b.precision)
                    && Some((c.max_depth, c.ray_offset)) == base.map(|b| (b.max_depth, b.ray_offset))
                    && p.row.error.rmse > 0.0
            })
            .map(|p| ((p.config.samples as f64).ln(), p.row.error.rmse.ln()))
            .collect();
        if pts.len() >= 2 {
            sample_slopes.push((sampler, least_squares_slope(&pts)));
        }
    }
    let rows: Vec<Row> = r.points.iter().map(|p| p.row.clone()).collect();
    let rec = recommend(&rows);
    let own_cut = r.points[0].row.cut;
    let exact_depths: Vec<&Row> = depth_points.iter().map(|p| &p.row).filter(|x| x.bailout == 0.0).collect();
    let converged_depth = exact_depths.iter().filter(|x| x.cut == 0).map(|x| x.max_depth).min();
    let top = exact_depths.iter().map(|x| x.max_depth).max().unwrap_or(0);
    let bailouts = exact_depths.iter().find(|x| x.max_depth == top).map(|exact| {
        let mut b: Vec<Row> = rows.iter().filter(|x| x.knob == Knob::Bailout).cloned().collect();
        b.sort_by(|x, y| y.bailout.total_cmp(&x.bailout));
        ((*exact).clone(), b)
    });
    Ok(Findings {
        own_cut,
        deepest: top,
        converged_depth,
        bailouts,
        visible_depth,
        offsets,
        sample_slopes,
        cheapest_flip: rec.flip,
        cheapest_pixels: rec.pixels,
        precision,
    })
}

fn least_squares_slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// The depth strip: the scene at depths 0, 1, 2 and its own, each labelled with its FLIP mean
/// and time, as the book shows the hall of mirrors.
fn depth_strip(r: &SceneReport, path: &Path) -> Result<(), ReportError> {
    let own = r.settings.max_depth;
    let mut picks: Vec<u32> = vec![0, 1, 2, own];
    picks.retain(|&d| d <= own);
    picks.dedup();
    let tiles: Vec<Tile> = picks
        .iter()
        .filter_map(|&d| {
            r.points.iter().find(|p| matches!(p.config.knob, Knob::MaxDepth | Knob::Base) && p.config.max_depth == d)
        })
        .map(|p| Tile {
            label: format!("depth {}: FLIP {:.3}, {:.1} ms", p.config.max_depth, p.row.error.flip_mean, p.row.gpu_ms),
            image: p.tile.image.clone(),
            error_map: p.tile.error_map.clone(),
        })
        .collect();
    contact_sheet(&tiles, path)?;
    Ok(())
}

fn describe_row(r: &Row) -> String {
    let mut s = format!("{} spp, {}, depth {}", r.samples, r.sampler, r.max_depth);
    if r.ray_offset == RayOffset::BookEpsilon {
        s.push_str(", the book's epsilon");
    }
    if r.precision == Precision::F64 && !r.adapter.starts_with("cpu") {
        s.push_str(", f64");
    }
    if let Some(n) = r.segments {
        s.push_str(&format!(", {n} segments"));
    }
    format!(
        "{s}: {} ms, FLIP {:.4}, {:.3}% of pixels over 1/255",
        ms_range(r),
        r.error.flip_mean,
        100.0 * r.error.frac_over_1_255
    )
}

/// What timed the report's rows: "the GPU's timestamp queries", "the wall clock", or both
/// where rows differ (never one silently standing in for the other).
fn timers(r: &SceneReport) -> String {
    let has = |t: whitted::Timer| r.points.iter().any(|p| p.row.timer == t);
    match (has(whitted::Timer::Timestamps), has(whitted::Timer::Wall)) {
        (true, false) => "the GPU's timestamp queries".into(),
        (false, true) => "the wall clock (no timestamp queries here)".into(),
        _ => "timestamp queries or the wall clock, row by row (the `timer` column)".into(),
    }
}

/// A row's time as its median with the range of its samples: `1.23 (1.20-1.31)`.
fn ms_range(r: &Row) -> String {
    format!("{:.2} ({:.2}-{:.2})", r.gpu_ms, r.gpu_ms_min, r.gpu_ms_max)
}

/// How `a` compares in time with `b`, as a phrase: a ratio only where their ranges do not
/// overlap (`pareto::compare_times`), else that no difference is measurable on `adapter`.
fn cost_phrase(what: &str, a: &Row, than: &str, b: &Row, adapter: &str) -> String {
    match compare_times(a, b) {
        Some(_) => format!(
            "{what} costs {:.2}x {than} ({} against {} ms, ranges apart)",
            a.gpu_ms / b.gpu_ms,
            ms_range(a),
            ms_range(b)
        ),
        None => format!(
            "no difference in time between {what} and {than} is measurable on {adapter} ({} against {} ms: the ranges overlap)",
            ms_range(a),
            ms_range(b)
        ),
    }
}

/// The findings as sentences (also the summary's per-scene paragraph).
pub fn findings_text(r: &SceneReport, f: &Findings) -> String {
    let rows: Vec<&Row> = r.points.iter().map(|p| &p.row).collect();
    let mut t = String::new();
    let floor = &r.floor;
    // A target the reference's own sampling error already misses cannot be met by anything
    // measured against it: that is said, never "none of the configurations".
    let pick = |i: Option<usize>, floor_value: f64, target: f64| match i {
        Some(i) => describe_row(rows[i]),
        None if floor_value >= target => format!(
            "below what the reference can resolve (its own sampling error reaches {floor_value:.4} on this measure)"
        ),
        None => "none of the configurations".to_string(),
    };
    let _ = writeln!(
        t,
        "- The reference's own sampling error, against a second reference at {} samples per pixel: RMSE about {:.2e}; FLIP mean at most {:.4}, and at most {:.3}% of pixels over 1/255. Differences below these are not resolved.",
        super::reference::FLOOR_SAMPLES,
        floor.rmse,
        floor.flip_mean,
        100.0 * floor.frac_over_1_255
    );
    let _ = writeln!(
        t,
        "- Cheapest with a FLIP mean under {FLIP_TARGET}: {}.",
        pick(f.cheapest_flip, floor.flip_mean, FLIP_TARGET)
    );
    let _ = writeln!(
        t,
        "- Cheapest with at most {}% of pixels more than 1/255 off: {}.",
        100.0 * FRAC_OVER_TARGET,
        pick(f.cheapest_pixels, floor.frac_over_1_255, FRAC_OVER_TARGET)
    );
    if let Some(d) = f.visible_depth {
        let _ = writeln!(
            t,
            "- Past depth {d} the image stops changing visibly: every deeper render of the depth sweep differs from depth {} on at most {}% of pixels by more than 1/255.",
            r.settings.max_depth,
            100.0 * FRAC_OVER_TARGET
        );
    }
    let own = r.settings.max_depth;
    let _ = match (f.own_cut, f.converged_depth) {
        (0, _) => writeln!(
            t,
            "- Depth: the scene's own depth {own} cuts no path that could still add light (rays.cut = 0): it is converged in depth."
        ),
        (n, Some(d)) => writeln!(
            t,
            "- Depth: the scene's own depth {own} cuts {n} paths that could still add light; from depth {d} on none is cut (the `cut` column), so only there is the exact render converged."
        ),
        (n, None) => writeln!(
            t,
            "- Depth: the scene's own depth {own} cuts {n} paths that could still add light, and every depth swept up to {} still cuts some: no depth converges it (a mirror that loses nothing, or glass that reflects a path inside it totally or nearly so, keeps paths alive).",
            f.deepest
        ),
    };
    if let Some((exact, rows)) = &f.bailouts {
        let each: Vec<String> = rows
            .iter()
            .map(|x| {
                let vs = match compare_times(x, exact) {
                    Some(std::cmp::Ordering::Less) => format!("{:.2}x the exact time", x.gpu_ms / exact.gpu_ms),
                    Some(_) => "slower than exact".into(),
                    None => "no measurable saving".into(),
                };
                format!("EPS {:.1e}: {} ms, {vs}, FLIP {:.4}, cut {}", x.bailout, ms_range(x), x.error.flip_mean, x.cut)
            })
            .collect();
        let _ = writeln!(
            t,
            "- The bail-out at depth {}, against the exact render there ({} ms, cut {}): {}.",
            f.deepest,
            ms_range(exact),
            exact.cut,
            each.join("; ")
        );
    }
    // What to run for each target and budget: the exact command (`whitted accuracy --pick`).
    let _ = writeln!(t, "- What to run, at this report's size ({}x{}):", r.size.0, r.size.1);
    let owned: Vec<Row> = rows.iter().map(|x| (*x).clone()).collect();
    for (what, pick) in [
        ("a FLIP mean under 0.01", "flip<0.01"),
        ("an RMSE under 1e-2 (EXR)", "rmse<0.01"),
        ("99.9% of pixels within 1/255", "over<0.001"),
        ("the most accurate within 10 ms", "ms<10"),
        ("the most accurate within 100 ms", "ms<100"),
    ] {
        let conditions = super::pick::parse(pick).expect("the report's own picks parse").0;
        let line = match super::pick::choose(&owned, &conditions) {
            Some(i) => format!("`{}`", super::pick::command(&r.path, r.size, rows[i])),
            None => super::pick::none_met(&conditions, floor, rows.len()),
        };
        let _ = writeln!(t, "  - {what} (`--pick \"{pick}\"`): {line}");
    }
    if let Some((robust, book)) = &f.offsets {
        let _ = writeln!(
            t,
            "- Ray offsets: {}; FLIP mean {:.4} against {:.4}.",
            cost_phrase("the robust offset", robust, "the book's epsilon", book, &r.adapter),
            robust.error.flip_mean,
            book.error.flip_mean
        );
    }
    if !f.sample_slopes.is_empty() {
        let slopes: Vec<String> =
            f.sample_slopes.iter().map(|(s, slope)| format!("{s} as samples^{slope:.2}")).collect();
        let _ = writeln!(
            t,
            "- At the scene's own depth, RMSE against the reference falls {} (-0.5 is plain Monte Carlo's rate; a flatter slope means the error that is left is the depth's, not the sampling's).",
            slopes.join(", ")
        );
    }
    t.push_str(&peers_text(r, &rows));
    match (r.f64_kernel, &f.precision) {
        (F64Kernel::Swept, Some((single, double))) => {
            let (f32_rmse, f64_rmse) = (single.error.rmse, double.error.rmse);
            let change = f64_rmse / f32_rmse - 1.0;
            let effect = if change.abs() < 0.01 {
                "the same to within 1%: the error left is the sampling's and the depth's, not the arithmetic's"
                    .to_string()
            } else if f64_rmse * 2.0 < f32_rmse {
                format!("{:.3}x lower: here the f32 arithmetic is what the error is made of", f32_rmse / f64_rmse)
            } else {
                format!("{:.1}% {}", 100.0 * change.abs(), if change < 0.0 { "lower" } else { "higher" })
            };
            let _ = writeln!(
                t,
                "- Precision at the scene's own settings: {}; RMSE {f64_rmse:.3e} against {f32_rmse:.3e}, {effect}.",
                cost_phrase("the f64 kernel", double, "the f32 one", single, &r.adapter)
            );
        }
        (F64Kernel::NotOnAdapter, _) | (F64Kernel::Swept, None) => {
            let _ =
                writeln!(t, "- {} has no f64 shaders, so there is no f64 row: every row is the f32 kernel.", r.adapter);
        }
        (F64Kernel::CpuReference, _) => {
            let _ =
                writeln!(t, "- Every row is the CPU reference, which is f64 throughout, so precision is no knob here.");
        }
    }
    t
}

/// What the peers' renders say beside whitted's: for each, its time and FLIP, and whitted's
/// fastest configuration at least as close to the reference in FLIP, with the ratio of their
/// times only where the ranges are apart.
fn peers_text(r: &SceneReport, rows: &[&Row]) -> String {
    let mut t = String::new();
    let points = match &r.peers {
        Peers::Absent(table) => {
            let _ = writeln!(
                t,
                "- Peers: not measured here (no {}; `benches/accuracy_peers.sh` writes it where POV-Ray and Mitsuba are installed), so the plots show whitted alone.",
                table.display()
            );
            return t;
        }
        Peers::Measured { points, .. } => points,
    };
    let _ = writeln!(
        t,
        "- Peers, at this size and the scene's own depth, against the same reference (their shading differs from the book's in known small ways, so their error has a floor of its own; times are POV-Ray's trace time and Mitsuba's warm render call, 2 threads):"
    );
    for p in points {
        let PeerPoint { row: peer, error } = p;
        let name = display_name(&peer.renderer);
        let faster = rows
            .iter()
            .filter(|x| x.error.flip_mean <= error.flip_mean)
            .min_by(|a, b| a.gpu_ms_max.total_cmp(&b.gpu_ms_max));
        let vs = match faster {
            None => "no whitted configuration is as close in FLIP".to_string(),
            Some(w) => {
                let range =
                    format!("{} spp d{}, {} ms, FLIP {:.4}", w.samples, w.max_depth, ms_range(w), w.error.flip_mean);
                if w.gpu_ms_max < peer.ms_min {
                    format!(
                        "whitted's fastest as close ({range}) takes {:.2}x less time, ranges apart",
                        peer.ms / w.gpu_ms
                    )
                } else if w.gpu_ms_min > peer.ms_max {
                    format!(
                        "whitted's fastest as close ({range}) takes {:.2}x more time, ranges apart",
                        w.gpu_ms / peer.ms
                    )
                } else {
                    format!(
                        "whitted's fastest as close ({range}): no difference in time is measurable, the ranges overlap"
                    )
                }
            }
        };
        let _ = writeln!(
            t,
            "  - {name} at {} spp{}: {:.2} ({:.2}-{:.2}) ms, RMSE {:.3e}, FLIP {:.4}, {:.3}% of pixels over 1/255; {vs}.",
            peer.samples,
            if peer.note.is_empty() { String::new() } else { format!(" ({})", peer.note) },
            peer.ms,
            peer.ms_min,
            peer.ms_max,
            error.rmse,
            error.flip_mean,
            100.0 * error.frac_over_1_255
        );
    }
    t
}

/// The peers as the time plots draw them, in `metric`: one series per renderer, each point
/// tagged with its samples per pixel.
fn peer_series(peers: &Peers, metric: Metric) -> Vec<plot::PeerSeries> {
    let mut series: Vec<plot::PeerSeries> = Vec::new();
    for p in peers.points() {
        // "Mitsuba 3.9.1 (drjit 1.5.0, llvm_ad_rgb)": the legend keeps the name and version.
        let label = p.row.version.split(" (").next().unwrap_or(&p.row.version).trim().to_string();
        let i = match series.iter().position(|s| s.label == label) {
            Some(i) => i,
            None => {
                series.push(plot::PeerSeries { label, ..Default::default() });
                series.len() - 1
            }
        };
        series[i].points.push((p.row.ms, p.error.get(metric)));
        series[i].tags.push(format!("{}spp", p.row.samples));
    }
    series
}

/// Writes one scene's report into `dir`.
pub fn write_scene(dir: &Path, r: &SceneReport) -> Result<Findings, ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Write { path: dir.into(), source })?;
    let rows: Vec<Row> = r.points.iter().map(|p| p.row.clone()).collect();
    csv::write_file(&dir.join("accuracy.csv"), &rows)?;
    let title = |what: &str| format!("{}: {what}", r.name);
    let flip_marks = plot::Marks { floor: Some(r.floor.flip_mean), target: Some(FLIP_TARGET) };
    let rmse_marks = plot::Marks { floor: Some(r.floor.rmse), target: Some(RMSE_TARGET) };
    let (flip_peers, rmse_peers) = (peer_series(&r.peers, Metric::FlipMean), peer_series(&r.peers, Metric::Rmse));
    let flip_title = title(if flip_peers.is_empty() { "FLIP mean vs GPU time" } else { "FLIP mean vs time" });
    plot::error_vs_time(&rows, Metric::FlipMean, &flip_title, flip_marks, &flip_peers, &dir.join("time.png"))?;
    let rmse_title = title(if rmse_peers.is_empty() { "RMSE vs GPU time" } else { "RMSE vs time" });
    plot::error_vs_time(&rows, Metric::Rmse, &rmse_title, rmse_marks, &rmse_peers, &dir.join("time_rmse.png"))?;
    // Each plot takes every row that differs from the scene's own settings only in what the
    // plot varies, whatever knob listed it first.
    let base = r.points[0].config;
    let plain =
        |x: &&Row| x.ray_offset == base.ray_offset && x.precision == r.points[0].row.precision && x.segments.is_none();
    let depth_rows: Vec<Row> = rows.iter().filter(plain).filter(|x| x.sampler == base.sampler).cloned().collect();
    plot::error_vs_depth(&depth_rows, Metric::Rmse, &title("RMSE vs max depth"), rmse_marks, &dir.join("depth.png"))?;
    let sample_rows: Vec<Row> = rows.iter().filter(plain).filter(|x| x.max_depth == base.max_depth).cloned().collect();
    let samples_title = title("RMSE vs samples per pixel");
    plot::error_vs_samples(&sample_rows, Metric::Rmse, &samples_title, rmse_marks, &dir.join("samples.png"))?;
    // Thumbnails at most THUMB pixels high: the sheet is an overview (the depth strip and the
    // EXR-quality numbers are full size), and it stays small enough to keep in a repository.
    const THUMB: u32 = 64;
    let thumb = |img: &image::RgbImage| {
        let (w, h) = img.dimensions();
        if h <= THUMB {
            return img.clone();
        }
        let tw = (w * THUMB).div_ceil(h);
        image::imageops::resize(img, tw, THUMB, image::imageops::FilterType::Triangle)
    };
    let tiles: Vec<Tile> = r
        .points
        .iter()
        .map(|p| Tile { label: p.tile.label.clone(), image: thumb(&p.tile.image), error_map: thumb(&p.tile.error_map) })
        .collect();
    contact_sheet(&tiles, &dir.join("contact.png"))?;
    depth_strip(r, &dir.join("depths.png"))?;

    let f = findings(r)?;
    let mut md = format!("# Accuracy and time: {}\n\n", r.name);
    let _ = writeln!(
        md,
        "{}x{} pixels on {}; each configuration rendered once (its pipeline built, its error measured), then timed in \
         {} rounds interleaved with every other configuration's, each sample at least {} ms of renders back to back \
         (the `repeats` column), timed by {}; each time is the median with the range of its samples, and a difference \
         is stated only where the ranges are apart; {} ({}).{}\n",
        r.size.0,
        r.size.1,
        r.adapter,
        r.reps,
        super::sweep::MIN_SAMPLE_MS,
        timers(r),
        r.reference,
        if r.reference_cached { "from the cache" } else { "rendered for this report" },
        r.segments_reference
            .as_ref()
            .map_or(String::new(), |s| format!(" The tessellation rows are measured against {s}."))
    );
    md.push_str(&findings_text(r, &f));
    md.push_str("\nIn every plot the pale blue band is the reference's own error (nothing inside it is resolved) and the dashed line the target; the time plots ring and label the Pareto front, with a point dominated only by one that beats it beyond both spreads, and show the peers, where measured, as triangles and crosses tagged with their samples per pixel.\n\n![FLIP against time](time.png)\n\n![RMSE against time](time_rmse.png)\n\n![error against depth](depth.png)\n\n![error against samples](samples.png)\n\n");
    md.push_str("Depths 0, 1, 2 and the scene's own, each beside its FLIP error map:\n\n![depths](depths.png)\n\n");
    md.push_str("Every configuration beside its FLIP error map (labels: samples, sampler (reg, jit, mj), depth, `eps` for the book's epsilon, `f64` for the f64 kernel, `seg` for the tessellation):\n\n![contact sheet](contact.png)\n\n");
    md.push_str("| knob | samples | sampler | depth | offset | precision | segments | ms (range) | repeats | Mrays/s | RMSE | rel. MSE | max abs | FLIP mean | over 1/255 |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for x in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.3e} | {:.3e} | {:.3e} | {:.4} | {:.3}% |",
            x.knob,
            x.samples,
            x.sampler,
            x.max_depth,
            x.ray_offset,
            x.precision,
            x.segments.map_or("own".into(), |n| n.to_string()),
            ms_range(x),
            x.repeats,
            x.mrays_per_s,
            x.error.rmse,
            x.error.rel_mse,
            x.error.max_abs,
            x.error.flip_mean,
            100.0 * x.error.frac_over_1_255
        );
    }
    let _ = writeln!(md, "\nThe sweep took {:.0} s. The same numbers are in [accuracy.csv](accuracy.csv).", r.seconds);
    write_text(&dir.join("accuracy.md"), &md)?;
    Ok(f)
}

/// The summary over several scenes: each scene's findings and depth strip, linked to its report
/// (`dirs[i]`, relative to the summary's folder where it can be).
pub fn write_summary(
    path: &Path,
    command: &str,
    reports: &[(SceneReport, Findings, PathBuf)],
) -> Result<(), ReportError> {
    let base = path.parent().unwrap_or(Path::new("."));
    let mut md = String::from("# What accuracy costs in time\n\n");
    let converged = reports.iter().filter(|(r, _, _)| r.reference_converged).count();
    let _ = writeln!(
        md,
        "Generated by `{command}`. Each scene is rendered on the GPU kernel in many configurations (one knob at a \
         time away from the scene's own settings, and a small samples x depth grid) and compared with a CPU f64 \
         reference traced to depth 1000 (32 where glass splits paths) under the certified bail-out; {converged} of the {} references are converged \
         (no path cut by the depth limit), and each scene below says whether its is. The per-scene reports hold the \
         tables, plots and contact sheets.\n",
        reports.len()
    );
    let total: f64 = reports.iter().map(|(r, _, _)| r.seconds).sum();
    let _ = write!(md, "The {} scenes took {total:.0} s in all.", reports.len());
    // Only the scenes where the two kernels' time ranges are apart say anything about the cost.
    let f64_costs: Vec<f64> = reports
        .iter()
        .filter_map(|(_, f, _)| f.precision.as_ref())
        .filter(|(single, double)| compare_times(double, single).is_some())
        .map(|(single, double)| double.gpu_ms / single.gpu_ms)
        .collect();
    if let (Some(lo), Some(hi)) =
        (f64_costs.iter().copied().reduce(f64::min), f64_costs.iter().copied().reduce(f64::max))
    {
        let _ = write!(
            md,
            " At each scene's own settings where the two kernels' time ranges are apart ({} of the scenes), the f64 kernel costs {lo:.2}x to {hi:.2}x the f32 one on {}.",
            f64_costs.len(),
            reports[0].0.adapter
        );
    }
    md.push_str("\n\n");
    for (r, f, dir) in reports {
        let rel = dir.strip_prefix(base).unwrap_or(dir);
        let _ = writeln!(md, "## {}\n", r.name);
        let _ = writeln!(
            md,
            "[Report]({}/accuracy.md): {}x{} on {}, {} ({}); the sweep took {:.0} s.\n",
            rel.display(),
            r.size.0,
            r.size.1,
            r.adapter,
            r.reference,
            if r.reference_cached { "from the cache" } else { "rendered for this run" },
            r.seconds
        );
        md.push_str(&findings_text(r, f));
        let own = r.settings.max_depth;
        let depths = if own > 2 { format!("0, 1, 2 and {own}") } else { format!("0 to {own}") };
        let _ = writeln!(md, "\n![{} at depths {depths}]({}/depths.png)\n", r.name, rel.display());
    }
    write_text(path, &md)
}
