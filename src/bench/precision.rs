//! `whitted bench --precision`: what the f64 kernel costs and buys on this adapter. Per scene,
//! the f32 and the f64 kernel in interleaved rounds on one renderer, their median GPU times, and
//! each image's RMSE and largest difference against the CPU f64 reference at the same settings
//! (the arithmetic's share of the error; sampling and depth are the same for all three).

use std::path::PathBuf;

use super::{BenchError, bench_scene, cpu_frame, interleaved};
use whitted::compare::linear_error;
use whitted::gpu::{GpuError, Renderer};
use whitted::scene::Precision;

#[derive(Clone, Debug, serde::Serialize)]
pub struct PrecisionRow {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    /// Median GPU ms of the f32 and the f64 kernel.
    pub f32_ms: f64,
    pub f64_ms: f64,
    /// RMSE of linear radiance against the CPU reference, over every pixel and channel.
    pub f32_rmse: f64,
    pub f64_rmse: f64,
    /// The largest per-channel |difference| from the CPU reference.
    pub f32_max_diff: f64,
    pub f64_max_diff: f64,
    /// Pixels with some channel more than 1/255 from the CPU reference, in linear radiance: a
    /// few paths that part ways (a grazing hit, a shadow ray along an edge) can carry the RMSE
    /// and the max, so this says how many there are.
    pub f32_pixels_off: usize,
    pub f64_pixels_off: usize,
}

/// Median GPU ms of `runs` rounds of the two renders, after one warm-up round that builds the
/// pipelines. An adapter without f64 shaders is an error before anything renders.
pub fn run(renderer: &Renderer, scenes: &[PathBuf], size: u32, runs: usize) -> Result<Vec<PrecisionRow>, BenchError> {
    if !renderer.context().shader_f64 {
        return Err(GpuError::NoF64 { adapter: renderer.context().adapter.name.clone() }.into());
    }
    let mut rows = Vec::new();
    for path in scenes {
        let mut single = bench_scene(path, size)?;
        single.render.precision = Precision::F32;
        let mut double = single.clone();
        double.render.precision = Precision::F64;
        let ([f32_ms, f64_ms], last) = interleaved(renderer, [&single, &double], runs)?;
        let reference = cpu_frame(&single)?.film;
        let [e32, e64] = [&last[0].film, &last[1].film].map(|film| linear_error(&reference, film));
        rows.push(PrecisionRow {
            scene: path.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
            width: single.render.width,
            height: single.render.height,
            f32_ms,
            f64_ms,
            f32_rmse: e32.rmse,
            f64_rmse: e64.rmse,
            f32_max_diff: e32.max_abs,
            f64_max_diff: e64.max_abs,
            f32_pixels_off: e32.pixels_over_1_255,
            f64_pixels_off: e64.pixels_over_1_255,
        });
    }
    Ok(rows)
}

pub fn markdown(adapter: &str, runs: usize, rows: &[PrecisionRow]) -> String {
    let mut s = format!(
        "Adapter: {adapter}; median GPU ms of {runs} interleaved rounds; errors against the CPU f64 reference \
         at the same settings\n\n"
    );
    s.push_str(
        "| scene | size | f32 ms | f64 ms | f64 / f32 | f32 RMSE | f64 RMSE | f32 max diff | f64 max diff | \
         pixels over 1/255 f32 -> f64 |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {}x{} | {:.1} | {:.1} | {:.2}x | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {} -> {} |\n",
            r.scene,
            r.width,
            r.height,
            r.f32_ms,
            r.f64_ms,
            r.f64_ms / r.f32_ms,
            r.f32_rmse,
            r.f64_rmse,
            r.f32_max_diff,
            r.f64_max_diff,
            r.f32_pixels_off,
            r.f64_pixels_off,
        ));
    }
    s
}
