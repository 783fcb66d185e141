//! How long `whitted::gpu::bvh::build` takes on a scene's triangles (relative to its eye, as the
//! renderer builds it), and a hash of what it built: the fastest and the median of several
//! builds in one process, wall time and the process's CPU time (all threads: on a machine busy
//! with other work the wall time says little about a parallel build, the CPU time says what it
//! cost), for profiling the build apart from loading and rendering. The hash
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
        let (mut times, mut cpu) = (Vec::new(), Vec::new());
        let mut hash = 0;
        for _ in 0..runs {
            let (start, cpu_start) = (Instant::now(), cpu_ms());
            let bvh = whitted::gpu::bvh::build(&scene.triangles, scene.camera.eye);
            times.push(start.elapsed().as_secs_f64() * 1e3);
            cpu.push(cpu_ms() - cpu_start);
            let mut h = DefaultHasher::new();
            bytemuck::cast_slice::<_, u8>(&bvh.nodes).hash(&mut h);
            bvh.order.hash(&mut h);
            hash = h.finish();
        }
        times.sort_by(f64::total_cmp);
        cpu.sort_by(f64::total_cmp);
        println!(
            "{arg}: {} triangles: min {:.1} ms, median {:.1} ms, CPU median {:.1} ms ({runs} builds), tree {hash:016x}",
            scene.triangles.len(),
            times[0],
            times[runs / 2],
            cpu[runs / 2]
        );
    }
}

/// CPU time of the whole process so far, in milliseconds.
fn cpu_ms() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid timespec for the call to write.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 * 1e-6
}
