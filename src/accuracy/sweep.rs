//! The configurations `whitted accuracy` measures, and measuring them: one knob at a time away
//! from the scene's own settings, plus a small samples x depth grid; each rendered `reps` times
//! after a warm-up (which builds its pipeline), timed, and compared with the reference.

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
/// The depth sweep covers every depth up to this, then the scene's own.
const DEPTH_STEPS: u32 = 12;

/// One configuration: the knob it moves and every setting it renders with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Config {
    pub knob: Knob,
    pub samples: u32,
    pub max_depth: u32,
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
        s.render.sampler = self.sampler;
        s.render.ray_offset = self.ray_offset;
        s.render.precision = self.precision;
        s
    }

    fn same_render(&self, o: &Config) -> bool {
        (self.samples, self.max_depth, self.sampler, self.ray_offset, self.precision, self.segments)
            == (o.samples, o.max_depth, o.sampler, o.ray_offset, o.precision, o.segments)
    }
}

/// The depths of the depth sweep: every one up to `DEPTH_STEPS`, then `depth` itself.
pub fn depths(depth: u32) -> Vec<u32> {
    let mut v: Vec<u32> = (0..=depth.min(DEPTH_STEPS)).collect();
    if depth > DEPTH_STEPS {
        v.push(depth);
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
    for d in depths(r.max_depth) {
        v.push(Config { knob: Knob::MaxDepth, max_depth: d, ..base });
    }
    for offset in [RayOffset::ErrorBound, RayOffset::BookEpsilon] {
        v.push(Config { knob: Knob::RayOffset, ray_offset: offset, ..base });
    }
    for &precision in precisions {
        v.push(Config { knob: Knob::Precision, precision, ..base });
    }
    if scene.curved_shapes > 0 {
        for n in SEGMENTS {
            v.push(Config { knob: Knob::Segments, segments: Some(n), ..base });
        }
    }
    let mut grid_depths = vec![1.min(r.max_depth), r.max_depth / 2, r.max_depth];
    grid_depths.dedup();
    for n in [1, 4, 16] {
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

/// A warm-up render on `backend` (which builds the pipeline), then the median time of `reps`
/// more; the film and counts are the last render's.
pub fn measure_median(backend: &Backend, s: &Scene, reps: usize) -> Result<Frame, whitted::Error> {
    let request = Request::new(s);
    backend.render(&request)?;
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps.max(1) {
        let m = backend.render(&request)?;
        times.push(m.stats.ms);
        last = Some(m);
    }
    times.sort_by(f64::total_cmp);
    let mut last = last.expect("at least one render");
    last.stats.ms = times[times.len() / 2];
    Ok(last)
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

/// Renders and measures `config` of the scene at `path` (resized to `size`), against
/// `reference`. `base` is the scene as loaded; a segments configuration reloads it.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    engine: &Backend,
    name: &str,
    path: &Path,
    base: &Scene,
    size: (u32, u32),
    config: &Config,
    reference: &Film,
    reps: usize,
) -> Result<Point, SweepError> {
    let loaded = match config.segments {
        Some(n) => {
            let mut s = whitted::scene::load_file_with(path, &LoadOptions { segments: Some(n) })?;
            s.resize(size.0, size.1);
            s
        }
        None => base.clone(),
    };
    let s = config.apply(&loaded);
    let m = measure_median(engine, &s, reps)?;
    let (error, map): (ImageError, _) = image_error_with_map(reference, &m.film, &s.render)?;
    let rgb = m.film.to_rgb8(s.render.tonemap, s.render.gamma);
    let image = image::RgbImage::from_raw(m.film.width, m.film.height, rgb).expect("width * height RGB pixels");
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
        gpu_ms: m.stats.ms,
        mrays_per_s: m.stats.counts.total() as f64 / m.stats.ms / 1e3,
        error,
        adapter: engine.name(),
    };
    let tile = Tile { label: config.label(), image, error_map: map.to_rgb_image() };
    Ok(Point { config: *config, row, film: m.film, tile })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(depth: u32, curved: bool) -> Scene {
        let mut s = whitted::scene::load_str(
            &format!("[render]\nmax_depth = {depth}\n[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n"),
            Path::new("t.toml"),
        )
        .unwrap();
        s.curved_shapes = curved as usize;
        s
    }

    #[test]
    fn the_sweep_has_every_promised_configuration_once() {
        let c = configurations(&scene(10, true), &[Precision::F32, Precision::F64]);
        let has = |f: &dyn Fn(&Config) -> bool| c.iter().any(f);
        assert_eq!(c[0].knob, Knob::Base);
        for n in SAMPLES {
            // At 1 spp every sampler takes the pixel centre: only the scene's own is rendered.
            for k in
                <SamplerKind as VariantArray>::VARIANTS.iter().filter(|&&k| n > 1 || k == SamplerKind::MultiJittered)
            {
                assert!(has(&|x| x.samples == n && x.sampler == *k && x.max_depth == 10), "{n} spp {k:?}");
            }
        }
        for d in 0..=10 {
            // The scene's own depth is the base configuration.
            let depth_row = |x: &Config| matches!(x.knob, Knob::MaxDepth | Knob::Base);
            assert!(has(&|x| depth_row(x) && x.max_depth == d && x.samples == 1), "depth {d}");
        }
        assert!(has(&|x| x.ray_offset == RayOffset::BookEpsilon));
        assert!(has(&|x| x.precision == Precision::F64 && x.knob == Knob::Precision));
        assert_eq!(c.iter().filter(|x| x.precision == Precision::F64).count(), 1, "one f64 row");
        for n in SEGMENTS {
            assert!(has(&|x| x.segments == Some(n)));
        }
        for n in [1, 4, 16] {
            for d in [1, 5, 10] {
                assert!(has(&|x| x.samples == n && x.max_depth == d && x.sampler == SamplerKind::MultiJittered));
            }
        }
        for (i, a) in c.iter().enumerate() {
            assert!(!c[i + 1..].iter().any(|b| a.same_render(b)), "{a:?} twice");
        }
        // No tessellation sweep without curved shapes; a deep scene's depths are sampled.
        assert!(!configurations(&scene(10, false), &[Precision::F32]).iter().any(|x| x.segments.is_some()));
        // No f64 row where the engine has no f64 kernel.
        assert!(!configurations(&scene(10, false), &[Precision::F32]).iter().any(|x| x.precision == Precision::F64));
        assert_eq!(depths(40), (0..=12).chain([40]).collect::<Vec<_>>());
    }
}
