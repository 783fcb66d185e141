//! The configurations `whitted accuracy` measures, and measuring them: one knob at a time away
//! from the scene's own settings, the knobs that interact swept together (f64 x samples, a
//! samples x depth grid), depth past the scene's own to 1000, and the bail-out's threshold
//! there; each rendered and compared with the reference, then timed in interleaved rounds.

use std::path::Path;

use super::csv::{Knob, Precision, Row};
use super::metrics::{ImageError, MetricsError, image_error_with_map};
use super::sheet::Tile;
use strum::VariantArray;
use whitted::film::Film;
use whitted::scene::{LoadOptions, RayOffset, SamplerKind, Scene, SceneError};
use whitted::{Backend, Frame, Request};

/// Samples per pixel of the samples sweep (every sampler) and of the grid.
pub const SAMPLES: [u32; 4] = [1, 4, 16, 64];
/// Segments of the tessellation sweep, for scenes with disks or cylinders.
pub const SEGMENTS: [u32; 3] = [24, 96, 384];
/// The depth sweep covers every depth up to this, then the scene's own, then doubles to 1000.
const DEPTH_STEPS: u32 = 12;
/// The bail-out thresholds swept at depth 1000, beside `auto`'s display-space one.
pub const BAILOUTS: [f64; 5] = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5];

/// One configuration: the knob it moves and every setting it renders with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    pub knob: Knob,
    pub samples: u32,
    pub max_depth: u32,
    /// The bail-out's threshold (`render.bailout`); 0 is the exact render.
    pub bailout: f64,
    pub sampler: SamplerKind,
    pub ray_offset: RayOffset,
    pub precision: Precision,
    /// `Some(n)`: every disk and cylinder with `n` segments (`LoadOptions::segments`).
    pub segments: Option<u32>,
}

impl Config {
    /// A short label for the contact sheet and the report's table.
    pub fn label(&self) -> String {
        let sampler = match self.sampler {
            SamplerKind::Regular => "reg",
            SamplerKind::Jittered => "jit",
            SamplerKind::MultiJittered => "mj",
        };
        let mut s = format!("{}spp {sampler} d{}", self.samples, self.max_depth);
        if self.bailout > 0.0 {
            s.push_str(&format!(" b{:.0e}", self.bailout));
        }
        if self.ray_offset == RayOffset::BookEpsilon {
            s.push_str(" eps");
        }
        if self.precision == Precision::F64 {
            s.push_str(" f64");
        }
        if let Some(n) = self.segments {
            s.push_str(&format!(" seg{n}"));
        }
        s
    }

    /// The settings this configuration changes, applied to `base` (which already has the
    /// segments of `self.segments`, when set).
    pub fn apply(&self, base: &Scene) -> Scene {
        let mut s = base.clone();
        s.render.samples = self.samples;
        s.render.max_depth = self.max_depth;
        s.render.bailout = self.bailout;
        s.render.depth_auto = false;
        s.render.sampler = self.sampler;
        s.render.ray_offset = self.ray_offset;
        s.render.precision = self.precision;
        s
    }

    fn same_render(&self, o: &Config) -> bool {
        (self.samples, self.max_depth, self.bailout, self.sampler, self.ray_offset, self.precision, self.segments)
            == (o.samples, o.max_depth, o.bailout, o.sampler, o.ray_offset, o.precision, o.segments)
    }
}

/// The depths of the depth sweep: every one up to `DEPTH_STEPS`, then `depth` itself, then
/// doubling past it to `top` (`reference::deepest`: 1000, or a glass scene's `GLASS_DEPTH`), so
/// that the sweep reaches the depth where no path is cut any more (`rays.cut`, the CSV's `cut`)
/// wherever that is at most `top`.
pub fn depths(depth: u32, top: u32) -> Vec<u32> {
    let mut v: Vec<u32> = (0..=depth.min(DEPTH_STEPS)).collect();
    if depth > DEPTH_STEPS {
        v.push(depth);
    }
    let mut d = depth.max(1);
    while d < top {
        d = (2 * d).min(top);
        v.push(d);
    }
    v
}

/// Every configuration measured for `scene`, the scene's own first; a render that two knobs
/// would repeat is listed once, under the first. `precisions`: those the engine can render
/// (`Backend::precisions`).
pub fn configurations(scene: &Scene, precisions: &[Precision]) -> Vec<Config> {
    let r = &scene.render;
    let base = Config {
        knob: Knob::Base,
        samples: r.samples,
        max_depth: r.max_depth,
        sampler: r.sampler,
        bailout: r.bailout,
        ray_offset: r.ray_offset,
        precision: r.precision,
        segments: None,
    };
    let mut v = vec![base];
    for n in SAMPLES {
        v.push(Config { knob: Knob::Samples, samples: n, ..base });
    }
    // One sample is the pixel centre for every sampler, so the others start at 4.
    for sampler in <SamplerKind as VariantArray>::VARIANTS.iter().copied().filter(|&k| k != r.sampler) {
        for n in SAMPLES.into_iter().filter(|&n| n > 1) {
            v.push(Config { knob: Knob::Sampler, samples: n, sampler, ..base });
        }
    }
    let top = super::reference::deepest(scene);
    for d in depths(r.max_depth, top) {
        v.push(Config { knob: Knob::MaxDepth, max_depth: d, ..base });
    }
    for offset in [RayOffset::ErrorBound, RayOffset::BookEpsilon] {
        v.push(Config { knob: Knob::RayOffset, ray_offset: offset, ..base });
    }
    // Precision and samples interact (an f32 floor shows only once sampling error is below
    // it): every precision at every sample count.
    for &precision in precisions {
        v.push(Config { knob: Knob::Precision, precision, ..base });
        for n in SAMPLES {
            v.push(Config { knob: Knob::Precision, precision, samples: n, ..base });
        }
    }
    // The bail-out at the deepest depth: `auto`'s display-space threshold, and a sweep of
    // thresholds.
    let auto = whitted::scene::auto_bailout(r.gamma);
    for eps in std::iter::once(auto).chain(BAILOUTS) {
        v.push(Config { knob: Knob::Bailout, max_depth: top, bailout: eps, ..base });
    }
    if scene.curved_shapes > 0 {
        for n in SEGMENTS {
            v.push(Config { knob: Knob::Segments, segments: Some(n), ..base });
        }
    }
    let mut grid_depths = vec![1.min(r.max_depth), r.max_depth / 2, r.max_depth, (2 * r.max_depth).min(top)];
    grid_depths.dedup();
    for n in SAMPLES {
        for &d in &grid_depths {
            v.push(Config { knob: Knob::Grid, samples: n, max_depth: d, ..base });
        }
    }
    let mut unique: Vec<Config> = Vec::new();
    for c in v {
        if !unique.iter().any(|u| u.same_render(&c)) {
            unique.push(c);
        }
    }
    unique
}

/// The least time one timed sample of a configuration lasts, in milliseconds: a render faster
/// than this is repeated back to back within the sample (`repeats_for`), so that what is timed
/// stays well above the timer's resolution and the per-dispatch overhead's jitter.
pub const MIN_SAMPLE_MS: f64 = 20.0;

/// Renders per timed sample for a configuration whose render takes `ms`.
pub fn repeats_for(ms: f64) -> u32 {
    (MIN_SAMPLE_MS / ms.max(1e-3)).ceil().clamp(1.0, 10_000.0) as u32
}

/// A configuration's spread of render times: the fastest, median and slowest of its timed
/// samples, each `repeats` renders back to back over `repeats`, and what timed them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    pub min: f64,
    pub median: f64,
    pub max: f64,
    pub timer: whitted::Timer,
    pub repeats: u32,
}

/// `reps` rounds over every scene of `scenes`, each round rendering each scene one timed
/// sample's worth (`repeats[i]` renders) in turn, as `whitted bench` interleaves its rows: a slow
/// spell of a shared machine then slows every configuration alike instead of the ones that
/// happened to run in it. A first round, not counted, warms every pipeline and cache again after
/// the others' (on lavapipe its samples ran far slower than the rest). `progress(round)` after each
/// round.
pub fn time_rounds(
    backend: &Backend,
    scenes: &[Scene],
    repeats: &[u32],
    reps: usize,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<Timing>, whitted::Error> {
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); scenes.len()];
    let mut timers = vec![whitted::Timer::Timestamps; scenes.len()];
    for round in 0..=reps.max(1) {
        for (i, s) in scenes.iter().enumerate() {
            let request = Request::new(s);
            let mut total = 0.0;
            for _ in 0..repeats[i] {
                let f = backend.render(&request)?;
                total += f.stats.ms;
                timers[i] = f.stats.timer;
            }
            if round > 0 {
                samples[i].push(total / repeats[i] as f64);
            }
        }
        progress(round);
    }
    Ok(samples
        .into_iter()
        .zip(timers)
        .zip(repeats)
        .map(|((mut v, timer), &repeats)| {
            v.sort_by(f64::total_cmp);
            Timing { min: v[0], median: v[v.len() / 2], max: v[v.len() - 1], timer, repeats }
        })
        .collect())
}

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Render(#[from] whitted::Error),
    #[error(transparent)]
    Metrics(#[from] MetricsError),
}

/// One measured configuration: its row for the CSV, and its image and error map.
pub struct Point {
    pub config: Config,
    pub row: Row,
    pub film: Film,
    pub tile: Tile,
}

/// A configuration rendered once and compared with the reference, ready to be timed: its scene,
/// its first render (which built its pipeline), and what that render missed.
pub struct Prepared {
    pub config: Config,
    pub scene: Scene,
    pub frame: Frame,
    pub error: ImageError,
    pub tile: Tile,
}

/// Renders `config` of the scene at `path` (resized to `size`) once and compares it with
/// `reference`. `base` is the scene as loaded; a segments configuration reloads it. The image
/// is the same on every render of the configuration, so this one serves for the error.
pub fn prepare(
    engine: &Backend,
    path: &Path,
    base: &Scene,
    size: (u32, u32),
    config: &Config,
    reference: &Film,
) -> Result<Prepared, SweepError> {
    let loaded = match config.segments {
        Some(n) => {
            let mut s = whitted::scene::load_file_with(path, &LoadOptions { segments: Some(n), ..Default::default() })?;
            s.resize(size.0, size.1);
            s
        }
        None => base.clone(),
    };
    let scene = config.apply(&loaded);
    // The first render builds the pipeline (and on lavapipe its first dispatch is slow too);
    // the second's time decides how many renders a timed sample takes.
    engine.render(&Request::new(&scene))?;
    let frame = engine.render(&Request::new(&scene))?;
    let (error, map): (ImageError, _) = image_error_with_map(reference, &frame.film, &scene.render)?;
    let rgb = frame.film.to_rgb8(scene.render.tonemap, scene.render.gamma);
    let image = image::RgbImage::from_raw(frame.film.width, frame.film.height, rgb).expect("width * height RGB pixels");
    let tile = Tile { label: config.label(), image, error_map: map.to_rgb_image() };
    Ok(Prepared { config: *config, scene, frame, error, tile })
}

/// The measured point of a prepared configuration, with its timing.
pub fn point(engine: &Backend, name: &str, p: Prepared, t: Timing) -> Point {
    let config = p.config;
    let row = Row {
        scene: name.to_string(),
        knob: config.knob,
        samples: config.samples,
        max_depth: config.max_depth,
        sampler: config.sampler,
        ray_offset: config.ray_offset,
        // The CPU reference computes everything in f64, whatever the configuration says.
        precision: if matches!(engine, Backend::Cpu) { Precision::F64 } else { config.precision },
        segments: config.segments,
        bailout: config.bailout,
        cut: p.frame.stats.counts.cut,
        gpu_ms_min: t.min,
        gpu_ms: t.median,
        gpu_ms_max: t.max,
        timer: t.timer,
        repeats: t.repeats,
        mrays_per_s: p.frame.stats.counts.total() as f64 / t.median / 1e3,
        error: p.error,
        adapter: engine.name(),
    };
    Point { config, row, film: p.frame.film, tile: p.tile }
}
