//! `whitted bench --lanes`: where the lanes go (issue 26). Each scene rendered once by the kernel
//! instrumented to count, per subgroup, the turns of its loops and the lanes active in each
//! (src/gpu/lanes.rs), with the share of each loop's lane-slots that did work. Counts, not time:
//! they do not depend on the machine's load, and are the same on every run of the same build and
//! adapter.

use std::path::PathBuf;

use super::{BenchError, bench_scene, gpu_frame};
use whitted::Kernel;
use whitted::gpu::lanes::{LaneCounts, Loop, LoopCounts};
use whitted::gpu::{GpuError, Renderer};

#[derive(Clone, Debug, serde::Serialize)]
pub struct LanesRow {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub max_depth: u32,
    /// Lanes per subgroup (8 on lavapipe with AVX2).
    pub subgroup: u32,
    /// Per loop: its counts and `activity`, active / slots (null where it never turned).
    pub loops: Vec<LoopRow>,
    /// Shadow rays cast per lane-slot of the light loop: the share of the shadow-ray block's
    /// lanes that work, since lavapipe runs that block in every turn of the loop (null where the
    /// kernel casts none, and so has no such block: shadows off).
    pub shadow_rays_per_light_slot: Option<f64>,
    /// Whether the instrumented render's pixels equal the uninstrumented kernel's bit for bit.
    pub same_image: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct LoopRow {
    #[serde(rename = "loop")]
    pub name: Loop,
    #[serde(flatten)]
    pub counts: LoopCounts,
    pub activity: Option<f64>,
}

/// One instrumented render of each scene, and one plain render of it to compare the images.
/// `renderer` must count lanes (`Renderer::with_lane_stats`), `plain` is the same device's
/// renderer without.
pub fn run(
    renderer: &Renderer,
    plain: &Renderer,
    kernel: Kernel,
    scenes: &[PathBuf],
    size: u32,
) -> Result<Vec<LanesRow>, BenchError> {
    let mut rows = Vec::new();
    for path in scenes {
        let s = bench_scene(path, size)?;
        let counted = gpu_frame(renderer, &s, kernel)?;
        let reference = gpu_frame(plain, &s, kernel)?;
        let same_image = counted
            .film
            .pixels
            .iter()
            .zip(&reference.film.pixels)
            .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits));
        let lanes: LaneCounts = counted.stats.gpu.and_then(|g| g.lanes).ok_or_else(|| GpuError::Device {
            stage: "counting lanes",
            message: "the render reported no lane counts".into(),
        })?;
        let loops =
            lanes.loops.iter().map(|&(name, counts)| LoopRow { name, counts, activity: counts.activity() }).collect();
        let (rays, lights) = (lanes.get(Loop::ShadowRays), lanes.get(Loop::Lights));
        rows.push(LanesRow {
            scene: path.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
            width: s.render.width,
            height: s.render.height,
            max_depth: s.render.max_depth,
            subgroup: lanes.subgroup,
            loops,
            shadow_rays_per_light_slot: (rays.turns > 0).then(|| rays.active as f64 / lights.slots as f64),
            same_image,
        });
    }
    Ok(rows)
}

/// The columns of the table: the loop, and its heading.
const COLUMNS: [(Loop, &str); 8] = [
    (Loop::Bounce, "bounce"),
    (Loop::WalkCalls, "walk calls"),
    (Loop::Walk, "walk"),
    (Loop::Leaf, "leaf"),
    (Loop::ShadowCalls, "shadow calls"),
    (Loop::ShadowWalk, "shadow walk"),
    (Loop::ShadowLeaf, "shadow leaf"),
    (Loop::Lights, "lights"),
];

pub fn markdown(adapter: &str, kernel: Kernel, rows: &[LanesRow]) -> String {
    let mut s = format!(
        "Adapter: {adapter}; {} kernel, 1 sample. Active lanes / (lanes x turns) per loop; - where it never turned.\n\n",
        kernel
    );
    s.push_str("| scene | size | depth | lanes |");
    for (_, h) in COLUMNS {
        s.push_str(&format!(" {h} |"));
    }
    s.push_str(" shadow rays / light slot | same image |\n|---|---|---|---|");
    s.push_str(&"---|".repeat(COLUMNS.len() + 2));
    s.push('\n');
    let pct = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{:.1}%", 100.0 * v));
    for r in rows {
        s.push_str(&format!("| {} | {}x{} | {} | {} |", r.scene, r.width, r.height, r.max_depth, r.subgroup));
        for (l, _) in COLUMNS {
            let row = r.loops.iter().find(|x| x.name == l);
            let mut cell = pct(row.and_then(|x| x.activity));
            // Transparent scenes bounce in the branching loop.
            if l == Loop::Bounce
                && row.is_none_or(|x| x.activity.is_none())
                && let Some(b) = r.loops.iter().find(|x| x.name == Loop::Branching).and_then(|x| x.activity)
            {
                cell = format!("{} (branching)", pct(Some(b)));
            }
            s.push_str(&format!(" {cell} |"));
        }
        s.push_str(&format!(
            " {} | {} |\n",
            pct(r.shadow_rays_per_light_slot),
            if r.same_image { "yes" } else { "no" }
        ));
    }
    s
}
