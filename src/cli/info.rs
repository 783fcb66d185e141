//! `whitted info`: what a scene holds and which effects it uses, and why (also `render
//! --explain`).

use std::path::Path;

use whitted::gpu::{Kernel, KernelVariant};
use whitted::scene::{Features, Scene};

pub fn print_info(path: &Path, s: &Scene) {
    let f = Features::of(s);
    println!("scene:      {}", path.display());
    println!(
        "image:      {}x{}, {} spp ({:?}), max depth {}{}",
        s.render.width,
        s.render.height,
        s.render.samples,
        s.render.sampler,
        s.render.max_depth,
        depth_note(&s.render)
    );
    println!(
        "objects:    {} ({} spheres, {} planes, {} triangles)",
        s.object_count(),
        s.spheres.len(),
        s.planes.len(),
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
    print!("{}", explain_text(s, None));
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
            whitted::gpu::TrianglePath::Bvh { triangles, spheres: 0, nodes } => {
                format!("{triangles}, BVH of {nodes} nodes")
            }
            whitted::gpu::TrianglePath::Bvh { triangles, spheres, nodes } => {
                format!("{triangles}, BVH of {nodes} nodes with the {spheres} spheres")
            }
        };
        let constants: Vec<String> = v.constants.iter().map(|(n, x)| format!("{n}={x}")).collect();
        let _ = writeln!(t, "triangles:            {triangles}");
        let _ = writeln!(
            t,
            "kernel:               {}, {} geometry ({}), {}",
            if v.kernel == Kernel::General { "general" } else { "specialised" },
            if v.precision == whitted::scene::Precision::F64 { "f64" } else { "f32" },
            if v.cached { "from the pipeline cache" } else { "built for this render" },
            constants.join(" ")
        );
    }
    t
}
