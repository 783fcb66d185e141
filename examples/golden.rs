//! A golden-image check as a user would write it in their own crate: render a scene (the GPU
//! kernel where wgpu finds an adapter, the f64 CPU reference otherwise), compare it with a
//! stored EXR by the comparator whitted's own parity tests use, and on a mismatch write the
//! expected, actual and diff images next to the golden one.
//!
//! ```sh
//! cargo run --release --example golden -- scenes/four_orbs.toml /tmp/four_orbs.golden.exr
//! ```
//!
//! The first run writes the golden image; later runs compare with it and exit with status 1
//! when the render has changed beyond the tolerance.

use std::path::Path;
use std::process::ExitCode;

use whitted::compare::write_diff_images;
use whitted::{Backend, Criteria, Film, Renderer, Request, Scene, compare};

type Error = Box<dyn std::error::Error>;

/// The scene's image: the GPU kernel where wgpu finds an adapter, the CPU reference otherwise.
fn render(scene: &Scene) -> Result<Film, Error> {
    let gpu = Renderer::new();
    let backend = match &gpu {
        Ok(r) => Backend::Gpu(r),
        Err(e) => {
            eprintln!("note: {e}; rendering with the CPU reference");
            Backend::Cpu
        }
    };
    Ok(backend.render(&Request::new(scene))?.film)
}

fn run(scene_path: &Path, golden: &Path) -> Result<bool, Error> {
    let mut scene = whitted::load_file(scene_path)?;
    // 64 pixels high: small enough for a test, the same picture.
    let aspect = scene.render.width as f64 / scene.render.height as f64;
    scene.resize((64.0 * aspect).round() as u32, 64);
    let actual = render(&scene)?;
    if !golden.exists() {
        actual.save(golden, &scene.render)?;
        println!("wrote the golden image {}", golden.display());
        return Ok(true);
    }
    let (expected, _) = whitted::diff::read_image(golden)?;
    if (expected.width, expected.height) != (actual.width, actual.height) {
        return Err(format!(
            "{} is {}x{}, the render {}x{}",
            golden.display(),
            expected.width,
            expected.height,
            actual.width,
            actual.height
        )
        .into());
    }
    // 99.5% of pixels within 1/255 after tone mapping, and a mean linear difference below 1e-3:
    // what the parity tests ask of the GPU against the f64 reference, so an image from another
    // adapter passes too.
    let criteria = Criteria::default();
    let c = compare(&expected, &actual, None, scene.render.tonemap, &criteria.tolerance);
    println!("{}: {c}", if c.passes(&criteria) { "same" } else { "CHANGED" });
    if !c.passes(&criteria) {
        let dir = golden.parent().unwrap_or(Path::new("."));
        let name = golden.file_stem().unwrap_or_default().to_string_lossy();
        write_diff_images(dir, &name, &expected, &actual, &scene.render)?;
        println!("expected, actual and diff images are in {}", dir.display());
    }
    Ok(c.passes(&criteria))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, golden] = args.as_slice() else {
        eprintln!("usage: golden SCENE.toml GOLDEN.exr");
        return ExitCode::from(2);
    };
    match run(Path::new(scene), Path::new(golden)) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
