//! `whitted bench`: GPU time against the CPU reference, the kernels against each other, our BVH
//! against the driver's structures, the certified bail-out against the exact render, or the
//! f64 kernel against the f32 one.

use std::path::PathBuf;

use anyhow::bail;
use whitted::gpu::Renderer;

use super::default_scenes;

/// What `whitted bench` times instead of the GPU against the CPU (at most one is set).
pub struct Modes {
    pub kernels: bool,
    pub accels: bool,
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
    kernel: whitted::gpu::Kernel,
    modes: Modes,
) -> anyhow::Result<()> {
    let Modes { kernels, accels, bailout, eps, precision, spheres } = modes;
    let explicit = !scenes.is_empty();
    let mut scenes = if explicit { scenes } else { default_scenes()? };
    // Every scene loads before anything is timed, so a bad last file costs no minutes of runs.
    for path in &scenes {
        whitted::scene::load_file(path)?;
    }
    let gpu = Renderer::new()?;
    let adapter = gpu.context().adapter.name.clone();
    let one = |p: &PathBuf| std::slice::from_ref(p).to_vec();
    if spheres {
        use crate::bench::spheres;
        return table(
            &spheres::DEFAULT_COUNTS,
            json,
            |&n| spheres::run(&gpu, &[n], size, runs),
            |rows| spheres::markdown(&adapter, runs, rows),
        );
    }
    if bailout {
        if !(eps.is_finite() && eps > 0.0) {
            bail!("--eps {eps}: must be a finite number above 0");
        }
        if !explicit {
            scenes.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/parallel_mirrors.toml"));
        }
        use crate::bench::bailout;
        return table(
            &scenes,
            json,
            |p| bailout::run(&gpu, &one(p), size, runs, eps),
            |rows| bailout::markdown(&adapter, runs, rows),
        );
    }
    if precision {
        if !explicit {
            scenes.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/far_from_the_eye.toml"));
        }
        use crate::bench::precision;
        return table(
            &scenes,
            json,
            |p| precision::run(&gpu, &one(p), size, runs),
            |rows| precision::markdown(&adapter, runs, rows),
        );
    }
    if accels {
        use crate::bench::accels;
        return table(
            &scenes,
            json,
            |p| accels::run(&gpu, &one(p), size, runs),
            |rows| accels::markdown(&adapter, runs, rows),
        );
    }
    if kernels {
        use crate::bench::kernels;
        return table(
            &scenes,
            json,
            |p| kernels::run(&gpu, &one(p), size, runs),
            |rows| kernels::markdown(&adapter, runs, rows),
        );
    }
    table(
        &scenes,
        json,
        |p| crate::bench::run(&gpu, kernel, &one(p), size, runs, cpu_runs),
        |rows| crate::bench::markdown(&adapter, rows),
    )
}

/// Times each of `items` with `time` and prints the markdown table (`markdown`) as it grows:
/// the header with the first row, then each row as it finishes, so a long run shows its results
/// at once and an error keeps the rows before it on screen. With `json`, one JSON array of every
/// row at the end.
fn table<I, R: serde::Serialize>(
    items: &[I],
    json: bool,
    mut time: impl FnMut(&I) -> Result<Vec<R>, crate::bench::BenchError>,
    markdown: impl Fn(&[R]) -> String,
) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut all = Vec::new();
    for item in items {
        let rows = time(item)?;
        if !json {
            let text = markdown(&rows);
            // After the first row, print only the rows: skip the header, every line up to and
            // including the `|---` rule.
            let skip = if all.is_empty() { 0 } else { text.lines().take_while(|l| !l.starts_with("|---")).count() + 1 };
            for line in text.lines().skip(skip) {
                println!("{line}");
            }
            std::io::stdout().flush()?;
        }
        all.extend(rows);
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&all)?);
    }
    Ok(())
}
