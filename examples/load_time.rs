//! How long `whitted::load_file` takes for each scene given: the fastest and the median of
//! several loads (the first, which finds the mesh files outside the page cache, included).
//! For the mesh loader's timings (docs/scene-format.md, "Meshes").
//!
//! ```sh
//! cargo run --release --example make_mesh -- --triangles 1000000 /tmp/grid_1m.ply
//! printf '[camera]\neye = [0, 3, 3]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.m]\ntype = "matte"\n[[objects]]\ntype = "mesh"\nfile = "grid_1m.ply"\nmaterial = "m"\n' > /tmp/grid_1m.toml
//! cargo run --release --example load_time -- /tmp/grid_1m.toml
//! ```

use std::path::Path;
use std::time::Instant;

fn main() {
    let runs = 7;
    for arg in std::env::args().skip(1) {
        let mut times = Vec::new();
        let mut triangles = 0;
        for _ in 0..runs {
            let start = Instant::now();
            let scene = whitted::load_file(Path::new(&arg)).unwrap_or_else(|e| {
                eprintln!("error: {e}");
                std::process::exit(1)
            });
            times.push(start.elapsed().as_secs_f64() * 1e3);
            triangles = scene.triangles.len();
            drop(scene);
        }
        let first = times[0];
        times.sort_by(f64::total_cmp);
        println!(
            "{arg}: {triangles} triangles: min {:.1} ms, median {:.1} ms, first {first:.1} ms ({runs} loads)",
            times[0],
            times[runs / 2]
        );
    }
}
