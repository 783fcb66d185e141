//! `whitted bench`: GPU time against the CPU reference, the kernels against each other, our BVH
//! against the driver's structures, the certified bail-out against the exact render, or the
//! f64 kernel against the f32 one.

use std::path::PathBuf;

use anyhow::bail;
use whitted::gpu::Renderer;

use whitted::Kernel;

use super::{default_scenes, spelled};

/// GPU ms per frame (median) and rays per second against the CPU reference, as markdown.
#[derive(clap::Args)]
pub struct Args {
    /// Scenes to time (default: every scene in scenes/).
    scenes: Vec<PathBuf>,
    /// Image height; the width follows each scene's aspect ratio.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=16384))]
    size: u32,
    /// Timed GPU runs per scene (after one warm-up, alternating with the CPU runs); the
    /// median is reported.
    #[arg(long, default_value_t = 7)]
    runs: usize,
    /// Timed CPU reference runs per scene (after one warm-up, alternating with the GPU runs);
    /// the median is reported.
    #[arg(long, default_value_t = 3)]
    cpu_runs: usize,
    /// Print the rows as JSON instead of a markdown table.
    #[arg(long)]
    json: bool,
    /// The GPU kernel to time (see `render --kernel`).
    #[arg(long, value_parser = spelled::<Kernel>(), default_value = "specialised")]
    kernel: Kernel,
    /// Time the general kernel against the specialised one instead, in interleaved runs
    /// (--runs of each), with the effects the specialised one leaves out.
    #[arg(long)]
    kernels: bool,
    /// Time triangle hits through our BVH against the driver's acceleration structures
    /// instead (`render --accel bvh` and `--accel driver`), in interleaved runs, with
    /// whether the images are the same bit for bit; scenes whose triangles never reach the
    /// driver's structures are left out. Needs ray queries.
    #[arg(long, conflicts_with_all = ["kernels", "bailout"])]
    accels: bool,
    /// Time the certified bail-out instead: each scene at its own depth, at depth 1000
    /// exact, and at depth 1000 with the bail-out (--max-depth auto), in interleaved rounds
    /// (--runs of each), with the rays saved and each image's distance from the exact
    /// depth-1000 one. Default scenes: scenes/ and benches/scenes/parallel_mirrors.toml.
    #[arg(long)]
    bailout: bool,
    /// The bail-out threshold for --bailout (default: each scene's --max-depth auto threshold,
    /// one display step under its gamma: whitted::scene::auto_bailout).
    #[arg(long)]
    eps: Option<f64>,
    /// Time the f64 kernel against the f32 one instead, in interleaved rounds (--runs of
    /// each), with each image's RMSE and largest difference against the CPU reference.
    /// Default scenes: scenes/ and benches/scenes/far_from_the_eye.toml.
    #[arg(long, conflicts_with_all = ["bailout", "kernels", "accels"])]
    precision: bool,
    /// Time the spheres in the flat list against the spheres in the BVH instead, on
    /// generated grids of 4 to 4096 spheres (--runs interleaved rounds), to see from how many
    /// the BVH is faster on this adapter (WHITTED_BVH_SPHERES sets the count a render uses).
    #[arg(long, conflicts_with_all = ["bailout", "kernels", "accels", "precision", "scenes"])]
    spheres: bool,
    /// Count where the lanes go instead (issue 26): each scene rendered once (--kernel, 1
    /// sample) by the kernel instrumented to count, per subgroup, the turns of its bounce,
    /// BVH-walk and light loops and the lanes active in each, with the share of each loop's
    /// lane-slots that did work. Counts, not time. Needs subgroup operations.
    #[arg(long, conflicts_with_all = ["bailout", "kernels", "accels", "precision", "spheres"])]
    lanes: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let Args { scenes, size, runs, cpu_runs, json, kernel, kernels, accels, bailout, eps, precision, spheres, lanes } =
        a;
    let explicit = !scenes.is_empty();
    let mut scenes = if explicit { scenes } else { default_scenes()? };
    // Every scene loads before anything is timed, so a bad last file costs no minutes of runs.
    for path in &scenes {
        whitted::scene::load_file(path)?;
    }
    if lanes {
        use crate::bench::lanes;
        use whitted::gpu::{GpuContext, GpuError, Tuning, lanes::Loops};
        let ctx = std::sync::Arc::new(GpuContext::with_subgroups()?);
        if !ctx.subgroups {
            return Err(GpuError::NoSubgroups { adapter: ctx.adapter.name.clone() }.into());
        }
        let adapter = format!("{} ({})", ctx.adapter.name, ctx.adapter.driver);
        let tuning = Tuning::for_adapter(ctx.device_type);
        let plain = Renderer::with_tuning(ctx.clone(), tuning);
        let counting = Renderer::with_tuning(ctx, tuning).with_lane_stats(Loops::ALL);
        return table(
            &scenes,
            json,
            |p| lanes::run(&counting, &plain, kernel, std::slice::from_ref(p), size),
            |rows| lanes::markdown(&adapter, kernel, rows),
        );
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
        if let Some(eps) = eps.filter(|e| !(e.is_finite() && *e > 0.0)) {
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
