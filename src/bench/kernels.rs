//! `whitted bench --kernels`: the general kernel (every effect compiled in, no counts baked in)
//! against the kernel specialised to each scene, in interleaved rounds on one renderer, so that
//! a slow spell of a shared machine slows both alike.

use std::path::PathBuf;

use super::{BenchError, bench_scene, gpu_frame, median};
use whitted::Kernel;
use whitted::gpu::Renderer;
use whitted::scene::explain::explain;

#[derive(Clone, Debug, serde::Serialize)]
pub struct KernelsRow {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub general_ms: f64,
    pub specialised_ms: f64,
    /// general_ms / specialised_ms: above 1 when specialising pays.
    pub speedup: f64,
    /// The effects the specialised kernel leaves out (the general kernel runs them all): those
    /// off in the scene that have a kernel constant.
    pub left_out: Vec<&'static str>,
}

/// Median GPU ms of `runs` renders with each kernel, alternating general and specialised after
/// one warm-up of each (which builds both pipelines).
pub fn run(renderer: &Renderer, scenes: &[PathBuf], size: u32, runs: usize) -> Result<Vec<KernelsRow>, BenchError> {
    let mut rows = Vec::new();
    for path in scenes {
        let s = bench_scene(path, size)?;
        let time = |kernel| -> Result<f64, BenchError> { Ok(gpu_frame(renderer, &s, kernel)?.stats.ms) };
        time(Kernel::General)?;
        time(Kernel::Specialised)?;
        let (mut general, mut special) = (Vec::new(), Vec::new());
        for _ in 0..runs.max(1) {
            general.push(time(Kernel::General)?);
            special.push(time(Kernel::Specialised)?);
        }
        let (general_ms, specialised_ms) = (median(general), median(special));
        rows.push(KernelsRow {
            scene: path.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
            width: s.render.width,
            height: s.render.height,
            general_ms,
            specialised_ms,
            speedup: general_ms / specialised_ms,
            left_out: explain(&s).into_iter().filter(|e| !e.on && e.constant.is_some()).map(|e| e.name).collect(),
        });
    }
    Ok(rows)
}

pub fn markdown(adapter: &str, runs: usize, rows: &[KernelsRow]) -> String {
    let mut s = format!("Adapter: {adapter}; median of {runs} interleaved runs each\n\n");
    s.push_str("| scene | size | general ms | specialised ms | speed-up | effects left out |\n");
    s.push_str("|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {}x{} | {:.1} | {:.1} | {:.2}x | {} |\n",
            r.scene,
            r.width,
            r.height,
            r.general_ms,
            r.specialised_ms,
            r.speedup,
            if r.left_out.is_empty() { "none".to_string() } else { r.left_out.join(", ") }
        ));
    }
    s
}
