//! `whitted accuracy`: each scene's sweep, report and the summary (`whitted::accuracy`).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use whitted::gpu::Renderer;
use whitted::scene;

pub fn run(
    scenes: &[PathBuf],
    width: Option<u32>,
    height: u32,
    out: &Path,
    reps: usize,
    summary: Option<&Path>,
) -> anyhow::Result<()> {
    use whitted::Backend;
    use whitted::accuracy::{report, run};
    let side = 1..=scene::MAX_IMAGE_SIDE as u32;
    if !side.contains(&height) || width.is_some_and(|w| !side.contains(&w)) {
        bail!("--width/--height: must lie in 1..={}", scene::MAX_IMAGE_SIDE);
    }
    let gpu = match Renderer::new() {
        Ok(r) => Some(r),
        Err(e) => {
            eprintln!(
                "note: {e}
note: no GPU adapter, so the sweep runs on the CPU reference: its times are the f64 tracer's wall clock"
            );
            None
        }
    };
    let engine = match &gpu {
        Some(r) => Backend::Gpu(r),
        None => Backend::Cpu,
    };
    let mut reports = Vec::new();
    for path in scenes {
        let name = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let bar = ProgressBar::new(1);
        bar.set_draw_target(ProgressDrawTarget::stderr());
        bar.set_style(ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed})").unwrap());
        bar.set_prefix(name.clone());
        let r = run::run_scene(&engine, path, width, height, reps, &out.join("cache"), &mut |done, total, what| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            bar.set_message(what.to_string());
        })
        .with_context(|| format!("measuring {}", path.display()))?;
        bar.finish_and_clear();
        let dir = out.join(&name);
        let f = report::write_scene(&dir, &r).with_context(|| format!("writing the report in {}", dir.display()))?;
        eprintln!(
            "{name}: {} configurations in {:.0} s -> {}",
            r.points.len(),
            r.seconds,
            dir.join("accuracy.md").display()
        );
        reports.push((r, f, dir));
    }
    if let Some(path) = summary {
        let args: Vec<String> = std::env::args().skip(1).collect();
        report::write_summary(path, &format!("whitted {}", args.join(" ")), &reports)
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!("summary -> {}", path.display());
    }
    Ok(())
}
