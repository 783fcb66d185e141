//! Loads a scene and renders it on the f64 CPU reference with whitted as a library only
//! (`default-features = false`), writing a PNG: what a user's crate can do without the command
//! line. Loading, rendering and writing fail with the one `whitted::Error`, so `?` serves all
//! three.
//!
//! ```sh
//! cargo run --manifest-path examples/library-only/Cargo.toml -- scenes/four_orbs.toml /tmp/four_orbs.png
//! ```

use std::path::PathBuf;

use whitted::{Backend, Request};

fn main() -> Result<(), whitted::Error> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut args = std::env::args_os().skip(1).map(PathBuf::from);
    let scene_path = args.next().unwrap_or_else(|| root.join("scenes/four_orbs.toml"));
    let output = args.next().unwrap_or_else(|| std::env::temp_dir().join("library-only.png"));
    let mut scene = whitted::load_file(&scene_path)?;
    // 32 pixels high: the same picture, small enough to render in a moment.
    scene.resize(scene.width_for_height(32), 32);
    let frame = Backend::Cpu.render(&Request::new(&scene))?;
    frame.film.save(&output, &scene.render)?;
    println!(
        "{}: {}x{}, {} rays on the CPU reference in {:.0} ms -> {}",
        scene_path.display(),
        scene.render.width,
        scene.render.height,
        frame.stats.counts.total(),
        frame.stats.ms,
        output.display()
    );
    Ok(())
}
