//! `whitted bench --accels`: triangle hits through our BVH against the driver's acceleration
//! structures (`--accel bvh` and `--accel driver`), in interleaved rounds on one device, with
//! whether the two images are the same bit for bit. What `--accel auto` picks per adapter type
//! comes from this table (src/gpu/accel.rs says which adapters it has been run on).

use std::path::PathBuf;

use super::{BenchError, bench_scene, gpu_frame, median};
use whitted::Kernel;
use whitted::gpu::{Accel, AccelChoice, GpuError, Renderer};

#[derive(Clone, Debug, serde::Serialize)]
pub struct AccelsRow {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub triangles: usize,
    pub bvh_ms: f64,
    pub driver_ms: f64,
    /// driver_ms / bvh_ms: above 1 when our BVH is faster.
    pub driver_over_bvh: f64,
    /// Whether the two renders' pixels are equal bit for bit.
    pub same_image: bool,
}

/// Median GPU ms of `runs` renders on each path, alternating after one warm-up of each (which
/// builds both pipelines). Scenes whose triangles never reach the driver's structures (none, or
/// few enough for the register path of a CPU adapter) are left out. An error where the adapter
/// has no ray queries.
pub fn run(renderer: &Renderer, scenes: &[PathBuf], size: u32, runs: usize) -> Result<Vec<AccelsRow>, BenchError> {
    let ctx = renderer.context();
    if !ctx.ray_query {
        return Err(GpuError::NoRayQuery { adapter: ctx.adapter.name.clone() }.into());
    }
    let with = |accel| Renderer::with_tuning(ctx.clone(), *renderer.tuning()).with_accel(accel);
    let (bvh, driver) = (with(AccelChoice::Bvh), with(AccelChoice::Driver));
    let mut rows = Vec::new();
    for path in scenes {
        let s = bench_scene(path, size)?;
        let first = gpu_frame(&driver, &s, Kernel::Specialised)?;
        if first.stats.gpu.as_ref().is_none_or(|g| g.variant.accel != Accel::Driver) {
            continue;
        }
        let reference = gpu_frame(&bvh, &s, Kernel::Specialised)?;
        let same = first
            .film
            .pixels
            .iter()
            .zip(&reference.film.pixels)
            .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits));
        let time = |r: &Renderer| -> Result<f64, BenchError> { Ok(gpu_frame(r, &s, Kernel::Specialised)?.stats.ms) };
        let (mut b, mut d) = (Vec::new(), Vec::new());
        for _ in 0..runs.max(1) {
            b.push(time(&bvh)?);
            d.push(time(&driver)?);
        }
        let (bvh_ms, driver_ms) = (median(b), median(d));
        rows.push(AccelsRow {
            scene: path.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
            width: s.render.width,
            height: s.render.height,
            triangles: s.triangles.len(),
            bvh_ms,
            driver_ms,
            driver_over_bvh: driver_ms / bvh_ms,
            same_image: same,
        });
    }
    Ok(rows)
}

pub fn markdown(adapter: &str, runs: usize, rows: &[AccelsRow]) -> String {
    let mut s = format!("Adapter: {adapter}; median of {runs} interleaved runs each\n\n");
    s.push_str("| scene | size | triangles | BVH ms | driver ms | driver / BVH | same image |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {}x{} | {} | {:.1} | {:.1} | {:.2}x | {} |\n",
            r.scene,
            r.width,
            r.height,
            r.triangles,
            r.bvh_ms,
            r.driver_ms,
            r.driver_over_bvh,
            if r.same_image { "yes" } else { "no" }
        ));
    }
    s
}
