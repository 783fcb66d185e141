//! `whitted bench --bailout`: what the certified bail-out saves and what `max_depth = "auto"`
//! costs. Per scene, three renders in interleaved rounds on one renderer: the scene at its own
//! depth (exact), at depth 1000 exact, and at depth 1000 with the bail-out (`--max-depth auto`).
//! Each row gives their median GPU times, the reflected rays the bail-out saved against the
//! exact depth-1000 render, the deepest bounce it traced, and how far each image lies from the
//! exact depth-1000 one (the bail-out's must be within EPS; the scene's own depth has no such
//! promise).

use std::path::PathBuf;

use super::{BenchError, bench_scene, interleaved};
use whitted::compare::linear_error;
use whitted::gpu::Renderer;
use whitted::scene::MAX_DEPTH;

#[derive(Clone, Debug, serde::Serialize)]
pub struct BailoutRow {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    /// The scene's own `max_depth`.
    pub own_depth: u32,
    pub eps: f64,
    /// Median GPU ms at the scene's own depth, exact.
    pub own_ms: f64,
    /// Median GPU ms at depth 1000, exact.
    pub exact_ms: f64,
    /// Median GPU ms at depth 1000 with the bail-out.
    pub bailout_ms: f64,
    /// Reflected rays of the exact and the bailed-out depth-1000 renders.
    pub exact_reflected: u64,
    pub bailout_reflected: u64,
    /// Paths the bail-out stopped.
    pub bailouts: u64,
    /// The bailed-out render's deepest bounce.
    pub deepest: u64,
    /// The largest per-channel |difference| in linear radiance from the exact depth-1000 image:
    /// of the bailed-out one (at most `eps`), and of the scene's own depth.
    pub bailout_max_diff: f64,
    pub own_max_diff: f64,
}

/// Median GPU ms of `runs` rounds of the three renders, after one warm-up round that builds the
/// pipelines.
pub fn run(
    renderer: &Renderer,
    scenes: &[PathBuf],
    size: u32,
    runs: usize,
    eps: Option<f64>,
) -> Result<Vec<BailoutRow>, BenchError> {
    let mut rows = Vec::new();
    for path in scenes {
        let own = bench_scene(path, size)?;
        let mut exact = own.clone();
        exact.render.max_depth = MAX_DEPTH as u32;
        exact.render.bailout = 0.0;
        let mut auto = exact.clone();
        let eps = eps.unwrap_or_else(|| whitted::scene::auto_bailout(own.render.gamma));
        auto.render.bailout = eps;
        auto.render.depth_auto = true;
        let ([own_ms, exact_ms, bailout_ms], last) = interleaved(renderer, [&own, &exact, &auto], runs)?;
        let (o, e, a) = (&last[0], &last[1], &last[2]);
        rows.push(BailoutRow {
            scene: path.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
            width: own.render.width,
            height: own.render.height,
            own_depth: own.render.max_depth,
            eps,
            own_ms,
            exact_ms,
            bailout_ms,
            exact_reflected: e.stats.counts.reflected,
            bailout_reflected: a.stats.counts.reflected,
            bailouts: a.stats.counts.bailouts,
            deepest: a.stats.counts.deepest,
            bailout_max_diff: linear_error(&e.film, &a.film).max_abs,
            own_max_diff: linear_error(&e.film, &o.film).max_abs,
        });
    }
    Ok(rows)
}

pub fn markdown(adapter: &str, runs: usize, rows: &[BailoutRow]) -> String {
    let mut epss: Vec<String> = rows.iter().map(|r| format!("{:.3e}", r.eps)).collect();
    epss.dedup();
    let mut s = format!(
        "Adapter: {adapter}; median GPU ms of {runs} interleaved rounds; bail-out EPS = {} (linear radiance)\n\n",
        epss.join(", ")
    );
    s.push_str(
        "| scene | size | own depth ms | depth 1000 ms | auto ms | auto speed-up | auto / own depth | \
         reflected rays exact -> auto | deepest | max diff auto | max diff own depth |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {}x{} | {:.1} (depth {}) | {:.1} | {:.1} | {:.2}x | {:.2}x | {} -> {} | {} | {:.2e} | {:.2e} |\n",
            r.scene,
            r.width,
            r.height,
            r.own_ms,
            r.own_depth,
            r.exact_ms,
            r.bailout_ms,
            r.exact_ms / r.bailout_ms,
            r.bailout_ms / r.own_ms,
            r.exact_reflected,
            r.bailout_reflected,
            r.deepest,
            r.bailout_max_diff,
            r.own_max_diff,
        ));
    }
    s
}
