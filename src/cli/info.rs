//! `whitted info`: what a scene holds and which effects it uses, and why (also `render
//! --explain`).

use std::path::{Path, PathBuf};

use indicatif::BinaryBytes;
use whitted::gpu::KernelVariant;
use whitted::scene::{Features, Scene};

/// Object, light and material counts, bounds, the BVH, and the effects a scene uses and why.
#[derive(clap::Args)]
#[command(after_help = "Example: whitted info scenes/*.toml")]
pub struct Args {
    /// Scene files (.toml or .nff), described one after another.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    for (i, scene) in a.scenes.iter().enumerate() {
        if i > 0 {
            println!();
        }
        let started = std::time::Instant::now();
        let s = super::load(scene)?;
        print_info(scene, &s, started.elapsed().as_secs_f64() * 1e3);
    }
    Ok(())
}

/// Prints what `path` resolved to, how long it took to load (`load_ms`), and what the GPU back
/// end would build from it, without opening a device.
pub fn print_info(path: &Path, s: &Scene, load_ms: f64) {
    let f = Features::of(s);
    println!("scene:      {}", path.display());
    println!("loaded in:  {load_ms:.1} ms");
    println!(
        "image:      {}x{}, {} spp ({}), max depth {}{}",
        s.render.width,
        s.render.height,
        s.render.samples,
        s.render.sampler,
        s.render.max_depth,
        depth_note(&s.render)
    );
    println!(
        "objects:    {} ({} spheres, {} planes, {} quadrics, {} triangles)",
        s.object_count(),
        s.spheres.len(),
        s.planes.len(),
        s.quadrics.len(),
        s.triangles.len()
    );
    println!("lights:     {} (+ ambient {:?})", s.lights.len(), s.ambient.to_array());
    println!("materials:  {}", s.materials.len());
    match s.bounds() {
        Some((lo, hi)) => println!("bounds:     {:?} .. {:?} (planes excluded)", lo.to_array(), hi.to_array()),
        None => println!("bounds:     unbounded (planes only)"),
    }
    println!("effects:    {}", f.effect_names().join(", "));
    println!("depth used: {}", f.effective_depth);
    print!("{}", gpu_scene_text(s));
    print!("{}", explain_text(s, None));
}

/// The BVH and the buffers the GPU back end packs from `s` (with the default tuning), built on
/// the host as `render` would build them.
pub fn gpu_scene_text(s: &Scene) -> String {
    let started = std::time::Instant::now();
    let p = whitted::gpu::pack::pack(s);
    let pack_ms = started.elapsed().as_secs_f64() * 1e3;
    let n = &p.settings;
    let in_tree = if n.flat_triangles != 0 { 0 } else { n.num_triangles };
    let kinds = [(in_tree, "triangles"), (n.num_bvh_spheres, "spheres"), (n.num_bvh_quadrics, "quadrics")];
    let mut t = String::new();
    let held = counted(&kinds, "");
    if held.is_empty() {
        t.push_str("BVH:        none (no triangles; spheres and quadrics in the flat lists)\n");
    } else {
        let over = match held.as_slice() {
            [one] => one.clone(),
            [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
            [] => unreachable!("held is not empty"),
        };
        let bytes = std::mem::size_of_val(&p.bvh[..]) as u64;
        t.push_str(&format!(
            "BVH:        {} nodes over {over}, depth {}, {}, built in {:.1} ms\n",
            p.bvh.len(),
            p.bvh_depth,
            BinaryBytes(bytes),
            p.bvh_build_ms
        ));
    }
    let total: usize = p.buffers().iter().map(|(_, b)| b).sum();
    let largest = p.buffers().into_iter().max_by_key(|(_, b)| *b).expect("seven buffers");
    t.push_str(&format!(
        "GPU scene:  {} in all, the largest the {} buffer ({}); packed in {pack_ms:.1} ms\n",
        BinaryBytes(total as u64),
        largest.0,
        BinaryBytes(largest.1 as u64)
    ));
    t
}

/// "30 spheres" for each kind of which there are some, after `article`.
fn counted(kinds: &[(u32, &str)], article: &str) -> Vec<String> {
    kinds.iter().filter(|(n, _)| *n > 0).map(|(n, what)| format!("{article}{n} {what}")).collect()
}

/// " (auto, bail-out 0.0039)", " (bail-out 0.01)" or nothing.
pub fn depth_note(r: &whitted::scene::RenderSettings) -> String {
    match (r.depth_auto, r.bailout > 0.0) {
        (true, _) => format!(" (auto, bail-out {})", r.bailout),
        (false, true) => format!(" (bail-out {})", r.bailout),
        (false, false) => String::new(),
    }
}

/// Each effect on or off with its reason, and the kernel variant that ran (when one did).
pub fn explain_text(s: &Scene, variant: Option<&KernelVariant>) -> String {
    use std::fmt::Write as _;
    let mut t = String::from("effects the kernel simulates:\n");
    for e in whitted::scene::explain::explain(s) {
        let _ = writeln!(t, "  {:<19} {:<4} {}", format!("{}:", e.name), if e.on { "on" } else { "off" }, e.reason);
    }
    if let Some(v) = variant {
        let triangles = match v.triangles {
            whitted::gpu::TrianglePath::None => "none".to_string(),
            whitted::gpu::TrianglePath::Registers { triangles } => {
                format!("{triangles}, brute force from registers (at most {})", whitted::gpu::shader::UNROLL_LIMIT)
            }
            whitted::gpu::TrianglePath::Bvh { triangles, flat: true, spheres, quadrics, nodes } => {
                format!(
                    "{triangles}, one by one beside a BVH of {nodes} nodes over the {spheres} spheres and {quadrics} \
                     quadrics (a triangle in the walk would cost lavapipe before Mesa 23 a masked triangle test for \
                     each of them)"
                )
            }
            whitted::gpu::TrianglePath::Bvh { triangles, spheres, quadrics, nodes, .. } => {
                let with = counted(&[(spheres, "spheres"), (quadrics, "quadrics")], "the ");
                if with.is_empty() {
                    format!("{triangles}, BVH of {nodes} nodes")
                } else {
                    format!("{triangles}, BVH of {nodes} nodes with {}", with.join(" and "))
                }
            }
            whitted::gpu::TrianglePath::Driver { triangles } => {
                format!("{triangles}, the driver's acceleration structures (ray queries)")
            }
        };
        let constants: Vec<String> = v.constants.iter().map(|(n, x)| format!("{n}={x}")).collect();
        let _ = writeln!(t, "triangles:            {triangles}");
        if matches!(v.triangles, whitted::gpu::TrianglePath::Bvh { .. }) {
            let _ = writeln!(t, "bvh loads:            {}: {}", v.bvh_loads.form, v.bvh_loads.reason);
        }
        let _ = writeln!(
            t,
            "kernel:               {}, {} geometry ({}), {}",
            v.kernel,
            v.precision,
            if v.cached { "from the pipeline cache" } else { "built for this render" },
            constants.join(" ")
        );
    }
    t
}
