//! How long `whitted::gpu::bvh::build` takes on a scene's triangles (relative to its eye, as the
//! renderer builds it), and a hash of what it built: the fastest and the median of several
//! builds in one process, for profiling the build apart from loading and rendering. The hash
//! (of the packed nodes and the slot order) shows whether a change to the build kept the tree.
//!
//! ```sh
//! cargo run --release --example make_mesh -- --triangles 1000000 /tmp/grid_1m.ply
//! printf '[camera]\neye = [0, 1, 3.2]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.m]\ntype = "matte"\n[[objects]]\ntype = "mesh"\nfile = "grid_1m.ply"\nmaterial = "m"\n' > /tmp/grid_1m.toml
//! cargo run --release --example bvh_time -- /tmp/grid_1m.toml
//! ```

use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::Path;
use std::time::Instant;

fn main() {
    let runs = 5;
    for arg in std::env::args().skip(1) {
        let scene = whitted::load_file(Path::new(&arg)).unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(1)
        });
        let mut times = Vec::new();
        let mut hash = 0;
        for _ in 0..runs {
            let start = Instant::now();
            let bvh = whitted::gpu::bvh::build(&scene.triangles, scene.camera.eye);
            times.push(start.elapsed().as_secs_f64() * 1e3);
            let mut h = DefaultHasher::new();
            bytemuck::cast_slice::<_, u8>(&bvh.nodes).hash(&mut h);
            bvh.order.hash(&mut h);
            hash = h.finish();
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{arg}: {} triangles: min {:.1} ms, median {:.1} ms ({runs} builds), tree {hash:016x}",
            scene.triangles.len(),
            times[0],
            times[runs / 2]
        );
    }
}
