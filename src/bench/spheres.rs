//! `whitted bench --spheres`: from how many spheres on the BVH beats the flat sphere list on
//! this adapter (`Tuning::bvh_spheres_from`). For each count, a generated grid of spheres on a
//! plane, lit with shadows and partly mirrored, rendered by two renderers on one device that
//! differ only in where the spheres go, in interleaved rounds. The two images must be equal bit
//! for bit (the sphere test is the same function on the same data); a row says so.

use std::sync::Arc;

use whitted::Kernel;
use whitted::fixtures::grid_scene;
use whitted::gpu::{Renderer, Tuning};

use super::{BenchError, gpu_frame, median};

/// The sphere counts timed by default: around the register path's limit (16) and the
/// small-scene block's (64), and on to the sizes of real scenes.
pub const DEFAULT_COUNTS: [usize; 10] = [4, 8, 16, 17, 20, 24, 32, 64, 256, 4096];

#[derive(Clone, Debug, serde::Serialize)]
pub struct SpheresRow {
    pub spheres: usize,
    pub width: u32,
    pub height: u32,
    /// Median GPU ms with the spheres in the flat list and in the BVH.
    pub flat_ms: f64,
    pub bvh_ms: f64,
    /// Whether the two renders gave the same image bit for bit.
    pub identical: bool,
}

/// Times `grid_scene(n)` for each of `counts` at `size` x `size`, the flat list against the
/// BVH, `runs` interleaved rounds after a warm-up round.
pub fn run(renderer: &Renderer, counts: &[usize], size: u32, runs: usize) -> Result<Vec<SpheresRow>, BenchError> {
    let ctx = Arc::clone(renderer.context());
    let with = |from| Renderer::with_tuning(Arc::clone(&ctx), Tuning { bvh_spheres_from: from, ..*renderer.tuning() });
    let (flat, bvh) = (with(usize::MAX), with(1));
    let mut rows = Vec::new();
    for &n in counts {
        let s = grid_scene(n, size);
        let (mut flat_ms, mut bvh_ms) = (Vec::new(), Vec::new());
        let mut identical = true;
        for round in 0..=runs.max(1) {
            let a = gpu_frame(&flat, &s, Kernel::Specialised)?;
            let b = gpu_frame(&bvh, &s, Kernel::Specialised)?;
            identical &= a.film.pixels == b.film.pixels;
            if round > 0 {
                flat_ms.push(a.stats.ms);
                bvh_ms.push(b.stats.ms);
            }
        }
        rows.push(SpheresRow {
            spheres: n,
            width: size,
            height: size,
            flat_ms: median(flat_ms),
            bvh_ms: median(bvh_ms),
            identical,
        });
    }
    Ok(rows)
}

pub fn markdown(adapter: &str, runs: usize, rows: &[SpheresRow]) -> String {
    let mut s = format!(
        "Adapter: {adapter}. Median GPU ms of {runs} interleaved rounds; spheres on a grid (`whitted::fixtures::grid_scene`), depth 3, shadows.\n\n"
    );
    s.push_str("| spheres | size | flat ms | BVH ms | BVH / flat | same image |\n|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {}x{} | {:.2} | {:.2} | {:.2} | {} |\n",
            r.spheres,
            r.width,
            r.height,
            r.flat_ms,
            r.bvh_ms,
            r.bvh_ms / r.flat_ms,
            if r.identical { "yes" } else { "NO" }
        ));
    }
    s
}
