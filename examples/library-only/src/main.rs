//! Loads a scene and renders it on the f64 CPU reference with whitted as a library only
//! (`default-features = false`), writing a PNG: what a user's crate can do without the command
//! line.
//!
//! ```sh
//! cargo run --manifest-path examples/library-only/Cargo.toml -- scenes/four_orbs.toml /tmp/four_orbs.png
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use whitted::Backend;

fn main() -> ExitCode {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut args = std::env::args_os().skip(1).map(PathBuf::from);
    let scene_path = args.next().unwrap_or_else(|| root.join("scenes/four_orbs.toml"));
    let output = args.next().unwrap_or_else(|| std::env::temp_dir().join("library-only.png"));
    let mut scene = match whitted::load_file(&scene_path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    // 32 pixels high: the same picture, small enough to render in a moment.
    scene.resize(scene.width_for_height(32), 32);
    let render = Backend::Cpu.render(&scene).expect("the CPU reference cannot fail");
    if let Err(e) = render.film.save(&output, &scene.render) {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    println!(
        "{}: {}x{}, {} rays on the CPU reference -> {}",
        scene_path.display(),
        scene.render.width,
        scene.render.height,
        render.counts.total(),
        output.display()
    );
    ExitCode::SUCCESS
}
