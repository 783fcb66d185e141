//! `whitted bench`: GPU time against the CPU reference, the kernels against each other, the
//! certified bail-out against the exact render, or the f64 kernel against the f32 one.

use std::path::PathBuf;

use anyhow::bail;
use whitted::gpu::Renderer;

use super::{KernelArg, default_scenes};

/// What `whitted bench` times instead of the GPU against the CPU (at most one is set).
pub struct Modes {
    pub kernels: bool,
    pub bailout: bool,
    /// The bail-out threshold for `bailout`.
    pub eps: f64,
    pub precision: bool,
    pub spheres: bool,
}

pub fn run(
    scenes: Vec<PathBuf>,
    size: u32,
    runs: usize,
    cpu_runs: usize,
    json: bool,
    kernel: KernelArg,
    modes: Modes,
) -> anyhow::Result<()> {
    let Modes { kernels, bailout, eps, precision, spheres } = modes;
    let explicit = !scenes.is_empty();
    let mut scenes = if explicit { scenes } else { default_scenes()? };
    // Every scene loads before anything is timed, so a bad last file costs no minutes of runs.
    for path in &scenes {
        whitted::scene::load_file(path)?;
    }
    let gpu = Renderer::new()?;
    if spheres {
        let rows = whitted::bench::spheres::run(&gpu, &whitted::bench::spheres::DEFAULT_COUNTS, size, runs)?;
        if json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", whitted::bench::spheres::markdown(&gpu.context().adapter.name, runs, &rows));
        }
        return Ok(());
    }
    if bailout {
        if !(eps.is_finite() && eps > 0.0) {
            bail!("--eps {eps}: must be a finite number above 0");
        }
        if !explicit {
            scenes.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/parallel_mirrors.toml"));
        }
        let rows = whitted::bench::bailout::run(&gpu, &scenes, size, runs, eps)?;
        if json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", whitted::bench::bailout::markdown(&gpu.context().adapter.name, runs, &rows));
        }
        return Ok(());
    }
    if precision {
        if !explicit {
            scenes.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/far_from_the_eye.toml"));
        }
        let rows = whitted::bench::precision::run(&gpu, &scenes, size, runs)?;
        if json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", whitted::bench::precision::markdown(&gpu.context().adapter.name, runs, &rows));
        }
        return Ok(());
    }
    if kernels {
        let rows = whitted::bench::kernels::run(&gpu, &scenes, size, runs)?;
        if json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", whitted::bench::kernels::markdown(&gpu.context().adapter.name, runs, &rows));
        }
        return Ok(());
    }
    let rows = whitted::bench::run(&gpu, kernel.kernel(), &scenes, size, runs, cpu_runs)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", whitted::bench::markdown(&gpu.context().adapter.name, &rows));
    }
    Ok(())
}
