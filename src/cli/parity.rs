//! `whitted parity`: `whitted::parity::check` on each scene, one line each, on the adapter wgpu
//! finds or on every one (`--all-adapters`).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::bail;
use whitted::gpu::{GpuContext, Renderer, Tuning};

use super::{Overrides, ScenesAt, apply_overrides, load, spelled};
use whitted::scene::Precision;

/// Each scene on the GPU adapter against the f64 CPU reference, as the parity tests do.
///
/// The sensitivity mask, 1/255 after tone mapping on 99.5% of pixels, a mean below 1e-3,
/// every ray count pixel by pixel, and negative controls. One line per scene; exit status
/// 1 if any scene fails, with expected, actual and diff images under --out.
///
/// Example: whitted parity scenes/*.toml --height 64
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    #[command(flatten)]
    pub(super) at: ScenesAt,
    /// Samples per pixel (default: the scene's).
    #[arg(long)]
    samples: Option<u32>,
    /// Precision of the GPU kernel's geometry (default: the scene's).
    #[arg(long, value_parser = spelled::<Precision>())]
    precision: Option<Precision>,
    /// Where the images of a failing scene go.
    #[arg(long, default_value = "parity-failures")]
    out: PathBuf,
    /// The largest share of the image the sensitivity mask may cover (default 0.05, and
    /// 0.20 for the chaotic four_orbs_inside: `whitted::parity::CHAOTIC`).
    #[arg(long)]
    max_masked: Option<f64>,
    /// Print one JSON object per scene on stdout instead.
    #[arg(long)]
    json: bool,
    /// Run on every adapter wgpu finds, one after another (a GPU and lavapipe side by
    /// side), each named with its driver.
    #[arg(long)]
    all_adapters: bool,
}

/// Exit status 1 when a scene fails on an adapter.
pub fn run(a: Args) -> anyhow::Result<()> {
    if !run_all(&a)? {
        std::process::exit(1);
    }
    Ok(())
}

/// One line per scene and adapter; whether every scene passed on every adapter. An adapter that
/// cannot be opened fails the run, with its error.
fn run_all(o: &Args) -> anyhow::Result<bool> {
    let renderers: Vec<anyhow::Result<Renderer>> = if o.all_adapters {
        let all = GpuContext::all();
        if all.is_empty() {
            bail!("no GPU adapter found");
        }
        all.into_iter()
            .map(|c| {
                let ctx = Arc::new(c?);
                let tuning = Tuning::for_driver(ctx.device_type, &ctx.adapter.driver);
                Ok(Renderer::with_tuning(ctx, tuning))
            })
            .collect()
    } else {
        vec![Ok(Renderer::new()?)]
    };
    let mut all = true;
    for gpu in renderers {
        let gpu = match gpu {
            Ok(g) => g,
            Err(e) => {
                println!("FAIL adapter: {e:#}");
                all = false;
                continue;
            }
        };
        all &= run_on(&gpu, o)?;
    }
    Ok(all)
}

fn run_on(gpu: &Renderer, o: &Args) -> anyhow::Result<bool> {
    let adapter = gpu.context().adapter.clone();
    if !o.json {
        let precision = o.precision.map_or(String::new(), |p| format!(", {p} kernel"));
        println!("{} ({}, {}){precision}", adapter.name, adapter.backend, adapter.driver);
    }
    let mut all = true;
    for path in &o.at.scenes {
        let mut s = load(path)?;
        let (w, h) = crate::accuracy::run::report_size(&s, o.at.width, o.at.height);
        let overrides = Overrides {
            width: Some(w),
            height: Some(h),
            samples: o.samples,
            precision: o.precision,
            ..Default::default()
        };
        apply_overrides(&mut s, overrides)?;
        let name = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let start = Instant::now();
        let allowed = o.max_masked.unwrap_or_else(|| whitted::parity::max_masked_for(&name));
        let result = whitted::parity::check(gpu, &name, &s, allowed, Some(&o.out));
        let seconds = start.elapsed().as_secs_f64();
        all &= result.is_ok();
        if o.json {
            let (pass, report) = match &result {
                Ok(r) => (true, r),
                Err(e) => (false, e),
            };
            let line = serde_json::json!({
                "scene": name, "pass": pass, "report": report, "seconds": seconds, "precision": s.render.precision,
                "adapter": adapter.name, "driver": adapter.driver,
            });
            println!("{line}");
        } else {
            match result {
                Ok(r) => println!("pass {r} ({seconds:.1} s)"),
                Err(e) => println!("FAIL {e} ({seconds:.1} s)"),
            }
        }
    }
    Ok(all)
}
