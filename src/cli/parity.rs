//! `whitted parity`: `whitted::parity::check` on each scene, one line each, on the adapter wgpu
//! finds or on every one (`--all-adapters`).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::bail;
use whitted::gpu::{GpuContext, Renderer, Tuning};

use super::{Overrides, apply_overrides, load};

pub struct Options {
    pub width: Option<u32>,
    pub height: u32,
    pub samples: Option<u32>,
    pub precision: Option<whitted::scene::Precision>,
    pub out: PathBuf,
    pub max_masked: Option<f64>,
    pub json: bool,
    pub all_adapters: bool,
}

/// One line per scene and adapter; whether every scene passed on every adapter. An adapter that
/// cannot be opened fails the run, with its error.
pub fn run(scenes: &[PathBuf], o: &Options) -> anyhow::Result<bool> {
    let renderers: Vec<anyhow::Result<Renderer>> = if o.all_adapters {
        let all = GpuContext::all();
        if all.is_empty() {
            bail!("no GPU adapter found");
        }
        all.into_iter()
            .map(|c| {
                let ctx = Arc::new(c?);
                let tuning = Tuning::for_adapter(ctx.device_type);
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
        all &= run_on(&gpu, scenes, o)?;
    }
    Ok(all)
}

fn run_on(gpu: &Renderer, scenes: &[PathBuf], o: &Options) -> anyhow::Result<bool> {
    let adapter = gpu.context().adapter.clone();
    if !o.json {
        let precision = o.precision.map_or(String::new(), |p| format!(", {p} kernel"));
        println!("{} ({}, {}){precision}", adapter.name, adapter.backend, adapter.driver);
    }
    let mut all = true;
    for path in scenes {
        let mut s = load(path)?;
        let (w, h) = crate::accuracy::run::report_size(&s, o.width, o.height);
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
