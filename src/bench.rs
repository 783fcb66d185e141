//! `whitted bench`: GPU time per frame (median of several runs after a warm-up) against the CPU
//! reference on the same machine, as a markdown table. Timing lives here, never in tests.

use std::path::{Path, PathBuf};
use std::time::Instant;

pub mod accels;
pub mod bailout;
pub mod kernels;
pub mod lanes;
pub mod precision;
pub mod spheres;

use whitted::gpu::{GpuError, Renderer};
use whitted::scene::{self, Scene, SceneError};
use whitted::{Backend, Frame, Kernel, Request};

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Render(#[from] whitted::Error),
}

/// `s` rendered whole on `renderer` with `kernel`.
pub fn gpu_frame(renderer: &Renderer, s: &Scene, kernel: Kernel) -> Result<Frame, whitted::Error> {
    Backend::Gpu(renderer).render(&Request::new(s).kernel(kernel))
}

/// `s` rendered whole by the CPU reference.
pub fn cpu_frame(s: &Scene) -> Result<Frame, whitted::Error> {
    Backend::Cpu.render(&Request::new(s))
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchRow {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub max_depth: u32,
    pub objects: usize,
    pub gpu_ms: f64,
    pub wall_ms: f64,
    pub cpu_ms: f64,
    pub primary_mrays_per_s: f64,
    pub total_mrays_per_s: f64,
    pub speedup: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `runs` interleaved rounds of renders of `scenes` with the specialised kernel, after one
/// warm-up round that builds their pipelines: each scene's median GPU ms (wall ms where the
/// adapter has no timestamps), and the last round's renders, in the order of `scenes`.
fn interleaved<const N: usize>(
    renderer: &Renderer,
    scenes: [&Scene; N],
    runs: usize,
) -> Result<([f64; N], Vec<Frame>), BenchError> {
    let mut times: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
    let mut last = Vec::new();
    for round in 0..=runs.max(1) {
        last.clear();
        for (k, s) in scenes.iter().enumerate() {
            let r = gpu_frame(renderer, s, Kernel::Specialised)?;
            if round > 0 {
                times[k].push(r.stats.ms);
            }
            last.push(r);
        }
    }
    Ok((times.map(median), last))
}

/// Loads `path` at `size` x `size` (keeping the camera's view), 1 sample, the file's depth.
pub fn bench_scene(path: &Path, size: u32) -> Result<Scene, SceneError> {
    let mut s = scene::load_file(path)?;
    let aspect = s.render.width as f64 / s.render.height as f64;
    let w = ((size as f64 * aspect).round() as u32).max(1);
    s.resize(w, size);
    s.render.samples = 1;
    Ok(s)
}

pub fn run(
    renderer: &Renderer,
    kernel: Kernel,
    scenes: &[PathBuf],
    size: u32,
    runs: usize,
    cpu_runs: usize,
) -> Result<Vec<BenchRow>, BenchError> {
    let mut rows = Vec::new();
    for path in scenes {
        let s = bench_scene(path, size)?;
        gpu_frame(renderer, &s, kernel)?; // warm-up: pipeline build and shader JIT
        cpu_frame(&s)?; // warm-up: rayon's thread pool
        // GPU and CPU runs alternate, so that a slow spell of a shared machine slows both.
        let (mut gpu, mut wall, mut cpu) = (Vec::new(), Vec::new(), Vec::new());
        let mut counts = Default::default();
        for i in 0..runs.max(cpu_runs).max(1) {
            if i < runs.max(1) {
                let r = gpu_frame(renderer, &s, kernel)?;
                gpu.push(r.stats.ms);
                wall.push(r.stats.wall_ms);
                counts = r.stats.counts;
            }
            if i < cpu_runs.max(1) {
                let t = Instant::now();
                cpu_frame(&s)?;
                cpu.push(t.elapsed().as_secs_f64() * 1e3);
            }
        }
        let (gpu_ms, cpu_ms) = (median(gpu), median(cpu));
        let c: whitted::stats::RayCounts = counts;
        rows.push(BenchRow {
            scene: path.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
            width: s.render.width,
            height: s.render.height,
            max_depth: s.render.max_depth,
            objects: s.object_count(),
            gpu_ms,
            wall_ms: median(wall),
            cpu_ms,
            primary_mrays_per_s: c.eye as f64 / gpu_ms / 1e3,
            total_mrays_per_s: c.total() as f64 / gpu_ms / 1e3,
            speedup: cpu_ms / gpu_ms,
        });
    }
    Ok(rows)
}

pub fn markdown(adapter: &str, rows: &[BenchRow]) -> String {
    let mut s = format!("Adapter: {adapter}\n\n");
    s.push_str("| scene | size | depth | objects | GPU ms | wall ms | primary Mray/s | total Mray/s | CPU ref ms | GPU speed-up |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {}x{} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1}x |\n",
            r.scene,
            r.width,
            r.height,
            r.max_depth,
            r.objects,
            r.gpu_ms,
            r.wall_ms,
            r.primary_mrays_per_s,
            r.total_mrays_per_s,
            r.cpu_ms,
            r.speedup
        ));
    }
    s
}
