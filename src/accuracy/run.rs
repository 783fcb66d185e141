//! One scene through `whitted accuracy`: load it at the report's size, make (or read) the
//! reference, measure every configuration of the sweep, and hand the report its numbers.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::reference::{self, REFERENCE_SEGMENTS, ReferenceError};
use super::report::{F64Kernel, SceneReport};
use super::sweep::{SweepError, configurations, point, prepare, repeats_for, time_rounds};
use whitted::film::Film;
use whitted::scene::{self, LoadOptions, Precision, Scene, SceneError};
use whitted::{Backend, Request};

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error(transparent)]
    Metrics(#[from] super::metrics::MetricsError),
    #[error(transparent)]
    Gpu(#[from] whitted::gpu::GpuError),
    #[error(transparent)]
    Render(#[from] whitted::Error),
    #[error(transparent)]
    Peers(#[from] super::peers::PeersError),
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// The size a scene is measured at: `height` rows, and `width` columns or as many as keep the
/// scene's aspect ratio.
pub fn report_size(s: &Scene, width: Option<u32>, height: u32) -> (u32, u32) {
    (width.unwrap_or_else(|| s.width_for_height(height)), height)
}

/// Measures the scene at `path`; `progress(done, total)` after each configuration. The
/// references are cached under `cache`; the peers' images, where `benches/accuracy_peers.sh`
/// made them, are in `peers` (`super::peers`).
#[allow(clippy::too_many_arguments)]
pub fn run_scene(
    engine: &Backend,
    path: &Path,
    width: Option<u32>,
    height: u32,
    reps: usize,
    cache: &Path,
    peers: &Path,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<SceneReport, RunError> {
    let start = Instant::now();
    let name = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
    let text = std::fs::read_to_string(path).map_err(|source| RunError::Read { path: path.into(), source })?;
    let mut base = scene::load_str(&text, path)?;
    let size = report_size(&base, width, height);
    base.resize(size.0, size.1);
    let configs = configurations(&base, &engine.precisions());
    // Exact disks and cylinders are in the reference itself, so their tessellations are
    // measured against it; curves the scene tessellates (NFF cones) need a finer tessellation
    // as their reference.
    let fine_curves = base.curved_shapes > 0 && base.quadrics.is_empty();
    let total = configs.len() + 1 + fine_curves as usize;

    progress(0, total, "reference (CPU f64)");
    let cpu = |s: &Scene| Backend::Cpu.render(&Request::new(s)).map(|f| (f.film, f.stats.counts));
    let ref_scene = reference::reference_scene(&base);
    let main = reference::cached(&reference::cache_path(cache, &text, &ref_scene), &ref_scene, cpu)?;
    // The second, independent reference that estimates the main one's sampling error.
    let floor_scene = reference::reference_scene_with(&base, reference::FLOOR_SAMPLES);
    let second = reference::cached(&reference::cache_path(cache, &text, &floor_scene), &floor_scene, cpu)?;
    let between = super::metrics::image_error(&main.film, &second.film, &base.render)?;
    let floor = super::report::Floor {
        rmse: reference::floor_rmse(between.rmse),
        flip_mean: between.flip_mean,
        frac_over_1_255: between.frac_over_1_255,
    };
    let (reference, reference_cached) = (main.film, main.cached && second.cached);
    let peers = super::peers::read(peers, &reference, &base.render)?;
    let mut done = 1;

    // Tessellated curves' rows are judged against the same scene with far finer curves. The CPU
    // reference tests every triangle of every ray, which at 4096 segments (8192 triangles and
    // more) would take hours, so this one is the sweep's own engine.
    let mut segments_reference: Option<(Film, String)> = None;
    if fine_curves {
        progress(done, total, "tessellation reference");
        let mut fine =
            scene::load_file_with(path, &LoadOptions { segments: Some(REFERENCE_SEGMENTS), ..Default::default() })?;
        fine.resize(size.0, size.1);
        let fine_ref = reference::reference_scene(&fine);
        let key = format!("{text}\nsegments {REFERENCE_SEGMENTS}\n{}", engine.name());
        let fine = reference::cached(&reference::cache_path(cache, &key, &fine_ref), &fine_ref, |s| {
            engine.render(&Request::new(s)).map(|f| (f.film, f.stats.counts))
        })?;
        let film = fine.film;
        let how = format!(
            "the same engine ({}) at {REFERENCE_SEGMENTS} segments, {} samples per pixel, depth {}",
            engine.name(),
            fine_ref.render.samples,
            fine_ref.render.max_depth
        );
        segments_reference = Some((film, how));
        done += 1;
    }

    // Each configuration rendered once (its pipeline built, its error measured), then timed in
    // interleaved rounds.
    let mut prepared = Vec::with_capacity(configs.len());
    for c in &configs {
        progress(done, total, &c.label());
        let against = match (&segments_reference, c.segments) {
            (Some((film, _)), Some(_)) => film,
            _ => &reference,
        };
        prepared.push(prepare(engine, path, &base, size, c, against)?);
        done += 1;
    }
    let scenes: Vec<Scene> = prepared.iter().map(|p| p.scene.clone()).collect();
    let repeats: Vec<u32> = prepared.iter().map(|p| repeats_for(p.frame.stats.ms)).collect();
    let timings = time_rounds(engine, &scenes, &repeats, reps, &mut |round| {
        progress(done, total, &format!("timing, round {round} of {reps}"));
    })?;
    let points: Vec<_> = prepared.into_iter().zip(timings).map(|(p, t)| point(engine, &name, p, t)).collect();
    progress(total, total, "done");
    Ok(SceneReport {
        name,
        path: path.to_path_buf(),
        adapter: engine.name(),
        f64_kernel: match engine {
            Backend::Cpu => F64Kernel::CpuReference,
            _ if engine.precisions().contains(&Precision::F64) => F64Kernel::Swept,
            _ => F64Kernel::NotOnAdapter,
        },
        size,
        reps,
        reference: reference::describe(&base, &main.counts),
        reference_converged: reference::converged(&main.counts),
        floor,
        reference_cached,
        segments_reference: segments_reference.map(|(_, how)| how),
        settings: base.render.clone(),
        points,
        peers,
        seconds: start.elapsed().as_secs_f64(),
    })
}
