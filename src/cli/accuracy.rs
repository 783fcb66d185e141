//! `whitted accuracy`: each scene's sweep, report and the summary (`crate::accuracy`).

use std::path::PathBuf;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use whitted::Backend;
use whitted::gpu::Renderer;
use whitted::scene;

use super::ScenesAt;
use crate::accuracy::report;
use crate::accuracy::run::run_scene;

/// What accuracy costs in time: error against a CPU f64 reference, per configuration.
///
/// Each scene rendered in many configurations (samples, depth to 1000, the bail-out's EPS,
/// sampler, ray offset, precision x samples, tessellation, a samples x depth grid), timed in
/// interleaved rounds, and compared with a CPU f64 reference traced under the certified
/// bail-out (converged where no path is cut); writes accuracy.csv, plots, a contact sheet and
/// accuracy.md per scene. Where benches/accuracy_peers.sh has rendered the scene with POV-Ray
/// and Mitsuba into OUT/<scene>/peers/, their times and errors join the time plots.
///
/// Examples:
///   whitted accuracy scenes/hall_of_mirrors.toml --out accuracy
///   whitted accuracy scenes/four_orbs.toml --pick "flip<0.01"       # the command that meets it
///   whitted accuracy scenes/four_orbs.toml --pick "rmse<1e-2,ms<100"
#[derive(clap::Args)]
#[command(verbatim_doc_comment, mut_arg("height", |a| a.default_value("128")))]
pub struct Args {
    #[command(flatten)]
    pub(super) at: ScenesAt,
    /// Each scene's report goes to OUT/<scene>/; the references are cached in OUT/cache/.
    #[arg(long, default_value = "accuracy")]
    out: PathBuf,
    /// Timed renders per configuration, after a warm-up; the median is reported.
    #[arg(long, default_value_t = 5)]
    reps: usize,
    /// Also write a summary over every scene to this markdown file.
    #[arg(long)]
    summary: Option<PathBuf>,
    /// Print only the `whitted render` command of the configuration that meets PICK: the
    /// cheapest that meets every error target (flip, rmse, relmse, max, over: KEY<VALUE, comma-joined),
    /// or with only a time budget (ms<VALUE) the most accurate within it. Exit status 1 when
    /// none does, saying why. One scene only.
    #[arg(long, value_name = "PICK", value_parser = crate::accuracy::pick::parse)]
    pick: Option<crate::accuracy::pick::Pick>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let Args { at: ScenesAt { scenes, width, height }, out, reps, summary, pick } = a;
    if pick.is_some() && scenes.len() != 1 {
        bail!("--pick takes one scene ({} given)", scenes.len());
    }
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
    for path in &scenes {
        let name = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let bar = ProgressBar::new(1);
        bar.set_draw_target(ProgressDrawTarget::stderr());
        bar.set_style(ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed})").unwrap());
        bar.set_prefix(name.clone());
        let peers = out.join(&name).join(crate::accuracy::peers::FOLDER);
        let r = run_scene(&engine, path, width, height, reps, &out.join("cache"), &peers, &mut |done, total, what| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            bar.set_message(what.to_string());
        })
        .with_context(|| format!("measuring {}", path.display()))?;
        bar.finish_and_clear();
        if let Some(crate::accuracy::pick::Pick(conditions)) = &pick {
            let rows: Vec<_> = r.points.iter().map(|p| p.row.clone()).collect();
            match crate::accuracy::pick::choose(&rows, conditions) {
                Some(i) => println!("{}", crate::accuracy::pick::command(path, r.size, &rows[i])),
                None => {
                    bail!("{}: {}", path.display(), crate::accuracy::pick::none_met(conditions, &r.floor, rows.len()))
                }
            }
            return Ok(());
        }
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
        report::write_summary(&path, &format!("whitted {}", args.join(" ")), &reports)
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!("summary -> {}", path.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::ScenesAt;
    use crate::accuracy::{csv, run::report_size, sweep};
    use whitted::scene::Precision;

    /// `whitted accuracy` on a scene with a curved shape, tiny: every configuration the sweep
    /// promises has its row in accuracy.csv (which reads back), the plots and the report are
    /// written, and a second run takes the reference from the cache.
    #[test]
    fn accuracy_writes_a_row_per_configuration_and_caches_its_reference() {
        let dir = std::env::temp_dir().join(format!("whitted-accuracy-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/concave_mirror.toml");
        // A glass scene is measured too: its reference and deepest renders go to depth 32.
        let glass = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/transparent_sphere.toml");
        let run = || {
            let args = super::Args {
                at: ScenesAt { scenes: vec![glass.clone(), path.clone()], width: None, height: 12 },
                out: dir.clone(),
                reps: 1,
                summary: Some(dir.join("summary.md")),
                pick: None,
            };
            super::run(args).unwrap();
            std::fs::read_to_string(dir.join("concave_mirror/accuracy.md")).unwrap()
        };
        let report = run();
        assert!(report.contains("rendered for this report"), "{report}");
        let glass_report = std::fs::read_to_string(dir.join("transparent_sphere/accuracy.md")).unwrap();
        assert!(glass_report.contains("to depth 32 under the"), "{glass_report}");
        assert!(report.contains("to depth 1000 under the"), "{report}");
        let rows = csv::read_file(&dir.join("concave_mirror/accuracy.csv")).unwrap();
        let mut s = whitted::scene::load_file(&path).unwrap();
        let (w, h) = report_size(&s, None, 12);
        s.resize(w, h);
        // The sweep ran on the adapter wgpu finds, with an f64 row where it has f64 shaders (and
        // on the CPU reference, with no precision knob, where there is no adapter).
        let precisions = match whitted::gpu::Renderer::new() {
            Ok(r) if r.context().shader_f64 => vec![Precision::F32, Precision::F64],
            Ok(_) => vec![Precision::F32],
            Err(_) => vec![],
        };
        let configs = sweep::configurations(&s, &precisions);
        assert!(configs.iter().any(|c| c.segments.is_some()), "the cylinder is tessellated: a segments sweep");
        assert_eq!(rows.len(), configs.len());
        for c in &configs {
            let found = rows.iter().any(|r| {
                let precision = if r.adapter.starts_with("cpu") { c.precision } else { r.precision };
                (r.knob, r.samples, r.max_depth, r.sampler, r.ray_offset, precision, r.segments)
                    == (c.knob, c.samples, c.max_depth, c.sampler, c.ray_offset, c.precision, c.segments)
            });
            assert!(found, "no row for {c:?}");
        }
        assert!(rows.iter().all(|r| r.error.rmse.is_finite() && r.gpu_ms > 0.0));
        for f in ["time.png", "depth.png", "samples.png", "contact.png", "depths.png"] {
            assert!(image::open(dir.join("concave_mirror").join(f)).is_ok(), "{f}");
        }
        assert!(run().contains("from the cache"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
