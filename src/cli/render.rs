//! `whitted render`: one scene to a PNG or EXR, with its statistics.

use std::path::Path;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use whitted::gpu::{GpuError, Kernel, KernelVariant, Renderer};
use whitted::scene::Scene;

use super::info::{depth_note, explain_text};
use super::{Backend, KernelArg, Overrides, apply_overrides, load_with};

#[allow(clippy::too_many_arguments)]
pub fn run(
    scene: &Path,
    output: &Path,
    backend: Backend,
    overrides: Overrides,
    json: bool,
    explain: bool,
    kernel: KernelArg,
    quiet: bool,
    segments: Option<u32>,
) -> anyhow::Result<()> {
    let kernel = kernel.kernel();
    let started = Instant::now();
    let mut s = load_with(scene, &whitted::scene::LoadOptions { segments })?;
    let load_ms = started.elapsed().as_secs_f64() * 1e3;
    apply_overrides(&mut s, overrides)?;
    whitted::film::output_format(output)?;
    let out = match backend {
        Backend::Cpu => render_cpu(&s, quiet),
        Backend::Gpu => render_gpu(&s, &Renderer::new()?, kernel, quiet)?,
        // The CPU reference stands in where there is no adapter, or the adapter cannot hold
        // this render; a mistake of the user's (a bad WGPU_BACKEND) stays an error.
        Backend::Auto => {
            match Renderer::new().map_err(anyhow::Error::from).and_then(|gpu| render_gpu(&s, &gpu, kernel, quiet)) {
                Ok(out) => out,
                Err(e) => match e.downcast_ref::<GpuError>() {
                    Some(GpuError::NoAdapter { .. } | GpuError::RequestDevice { .. } | GpuError::TooSmall { .. }) => {
                        eprintln!("note: {e}\nnote: rendering with the CPU reference instead (--backend cpu)");
                        render_cpu(&s, quiet)
                    }
                    _ => return Err(e),
                },
            }
        }
    };
    // FilmError names the output file itself.
    // Interrupted (Ctrl-C): the image is incomplete, and any existing output stays as it was.
    if whitted::interrupt::requested() {
        return Err(GpuError::Interrupted.into());
    }
    out.film.save(output, &s.render)?;
    if explain {
        eprint!("{}", explain_text(&s, out.variant.as_ref()));
    }
    let r = &s.render;
    if json {
        let mut stats = serde_json::json!({
            "adapter": out.adapter,
            "backend": out.backend,
            "width": r.width,
            "height": r.height,
            "samples": r.samples,
            "max_depth": r.max_depth,
            "depth_auto": r.depth_auto,
            "bailout": r.bailout,
            "precision": if out.variant.is_some() { r.precision } else { whitted::scene::Precision::F64 },
            "bounces_saved": out.counts.bounces_saved,
            "deepest_bounce": out.counts.deepest,
            "load_ms": load_ms,
            "bvh_build_ms": out.bvh_build_ms,
            "gpu_ms": out.gpu_ms,
            "wall_ms": out.wall_ms,
            "rays": out.counts,
        });
        if explain {
            stats["features"] = serde_json::json!({
                "effects": whitted::scene::explain::explain(&s),
                "kernel": out.variant,
            });
        }
        println!("{stats}");
    } else if !quiet {
        let ms = out.gpu_ms.unwrap_or(out.wall_ms);
        let bailouts = if r.bailout > 0.0 {
            format!(
                ", {} paths bailed out (deepest bounce {}, at most {} bounces saved)",
                out.counts.bailouts, out.counts.deepest, out.counts.bounces_saved
            )
        } else {
            String::new()
        };
        eprintln!(
            "{} ({}): {}x{}, {} spp, depth {}{}: {:.1} ms {}, {} rays ({:.2} M rays/s, {:.2} M primary/s), \
                     {} non-finite samples{bailouts} -> {}",
            out.adapter,
            out.backend,
            r.width,
            r.height,
            r.samples,
            r.max_depth,
            depth_note(r),
            ms,
            if out.gpu_ms.is_some() { "GPU" } else { "wall" },
            out.counts.total(),
            out.counts.total() as f64 / ms / 1e3,
            out.counts.eye as f64 / ms / 1e3,
            out.counts.nonfinite,
            output.display()
        );
    }
    Ok(())
}

/// What either back end hands back, for saving and reporting.
struct Output {
    film: whitted::film::Film,
    counts: whitted::stats::RayCounts,
    adapter: String,
    backend: String,
    gpu_ms: Option<f64>,
    wall_ms: f64,
    /// Host time building the GPU's BVH; `None` on the CPU, which has none.
    bvh_build_ms: Option<f64>,
    /// The GPU kernel that ran; `None` on the CPU.
    variant: Option<KernelVariant>,
}

fn render_cpu(s: &Scene, quiet: bool) -> Output {
    let start = Instant::now();
    let bar = Progress::new("cpu reference (f64)", "rows", quiet);
    let (film, counts) = whitted::cpu::render_with_progress(s, &|done, total| bar.update(done, total));
    bar.finish();
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    Output {
        film,
        counts,
        adapter: "cpu reference (f64)".into(),
        backend: "cpu".into(),
        gpu_ms: None,
        wall_ms,
        bvh_build_ms: None,
        variant: None,
    }
}

/// A progress bar on stderr for renders that take more than about a second, and only where
/// stderr is a terminal (indicatif draws nothing otherwise) and `--quiet` is not given.
struct Progress {
    bar: ProgressBar,
    start: Instant,
    quiet: bool,
}

impl Progress {
    fn new(what: &str, unit: &str, quiet: bool) -> Progress {
        let bar = ProgressBar::hidden();
        let template = format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{eta}} left");
        bar.set_style(ProgressStyle::with_template(&template).expect("a valid template"));
        bar.set_message(what.to_string());
        Progress { bar, start: Instant::now(), quiet }
    }

    /// Safe to call from several threads (indicatif's bar is).
    fn update(&self, done: u32, total: u32) {
        self.bar.set_length(total as u64);
        self.bar.set_position(done as u64);
        if !self.quiet && self.bar.is_hidden() && done < total && self.start.elapsed().as_secs_f64() > 1.0 {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

fn render_gpu(s: &Scene, gpu: &Renderer, kernel: Kernel, quiet: bool) -> anyhow::Result<Output> {
    let adapter = &gpu.context().adapter;
    let bar = Progress::new(&adapter.name, "tiles", quiet);
    let r = gpu.render_with(s, kernel, &mut |done, total| bar.update(done, total))?;
    bar.finish();
    Ok(Output {
        film: r.film,
        counts: r.counts,
        adapter: adapter.name.clone(),
        backend: adapter.backend.clone(),
        gpu_ms: r.gpu_ms,
        wall_ms: r.wall_ms,
        bvh_build_ms: Some(r.bvh_build_ms),
        variant: Some(r.variant),
    })
}
