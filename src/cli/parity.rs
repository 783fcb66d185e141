//! `whitted parity`: `whitted::parity::check` on each scene, one line each.

use std::path::{Path, PathBuf};
use std::time::Instant;

use whitted::gpu::Renderer;

use super::{apply_overrides, load};

/// `whitted parity`: one line per scene; whether every scene passed.
pub fn run(
    scenes: &[PathBuf],
    width: Option<u32>,
    height: u32,
    samples: Option<u32>,
    out: &Path,
    max_masked: Option<f64>,
    json: bool,
) -> anyhow::Result<bool> {
    let gpu = Renderer::new()?;
    let adapter = gpu.context().adapter.clone();
    if !json {
        println!("{} ({}, {})", adapter.name, adapter.backend, adapter.driver);
    }
    let mut all = true;
    for path in scenes {
        let mut s = load(path)?;
        let (w, h) = whitted::accuracy::run::report_size(&s, width, height);
        apply_overrides(&mut s, Some(w), Some(h), samples, None, None)?;
        let name = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let start = Instant::now();
        let allowed = max_masked.unwrap_or_else(|| whitted::parity::max_masked_for(&name));
        let result = whitted::parity::check(&gpu, &name, &s, allowed, Some(out));
        let seconds = start.elapsed().as_secs_f64();
        all &= result.is_ok();
        if json {
            let (pass, report) = match &result {
                Ok(r) => (true, r),
                Err(e) => (false, e),
            };
            println!(
                "{}",
                serde_json::json!({ "scene": name, "pass": pass, "report": report, "seconds": seconds, "adapter": adapter.name })
            );
        } else {
            match result {
                Ok(r) => println!("pass {r} ({seconds:.1} s)"),
                Err(e) => println!("FAIL {e} ({seconds:.1} s)"),
            }
        }
    }
    Ok(all)
}
