//! `whitted render`: one scene to a PNG or EXR, with its statistics.

use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use whitted::gpu::{AccelChoice, GpuError, Renderer};
use whitted::output::{ImageWriter, RowSink, Window};
use whitted::{FrameStats, Kernel, Request, Timer};

use super::info::{depth_note, explain_text};
use super::{Backend, Overrides, apply_overrides, load_with, parse_crop, parse_tile, spelled};

/// Render a scene to a PNG (tone-mapped, 8-bit) or EXR (linear radiance).
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  whitted render scenes/four_orbs.toml -o four_orbs.png
  whitted render scenes/hall_of_mirrors.toml -o h.exr --max-depth auto --json
  whitted render scene.nff -o scene.png --backend cpu --width 128")]
pub struct Args {
    /// The scene: a whitted .toml file (docs/scene-format.md) or an NFF file (.nff).
    scene: PathBuf,
    /// Output image: .png or .exr.
    #[arg(short, long)]
    output: PathBuf,
    /// Which back end renders.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    #[command(flatten)]
    overrides: Overrides,
    /// Print the render statistics as one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Say which effects the kernel simulates and why, and which kernel variant ran (on
    /// stderr; with --json also as a `features` object).
    #[arg(long)]
    explain: bool,
    /// The GPU kernel to run: specialised to the scene's effects, or general (every effect
    /// compiled in, no counts baked in). Both render the same image bit for bit.
    #[arg(long, value_parser = spelled::<Kernel>(), default_value = "specialised")]
    kernel: Kernel,
    /// How the GPU kernel finds triangle hits: our BVH, or the driver's acceleration
    /// structures through ray queries (Vulkan ray query; lavapipe has them from Mesa 25).
    /// auto takes the driver's on GPUs that have them, unless our tree would also hold the
    /// scene's spheres or quadrics (which the driver's structures cannot), and our BVH on CPU
    /// adapters, where it measured faster (docs/lavapipe.md). The driver path agrees with the
    /// BVH path within the parity tolerance, not bit for bit.
    #[arg(long, value_parser = spelled::<AccelChoice>(), default_value = "auto")]
    accel: AccelChoice,
    /// No progress bar and no summary line (warnings and errors still go to stderr).
    #[arg(short, long)]
    quiet: bool,
    /// Tessellate every disk, cylinder and cone with this many segments around, instead of
    /// each object's own (`segments`, or for NFF cones the count that keeps silhouettes
    /// within half a pixel): to see what tessellation moves.
    #[arg(long, value_parser = clap::value_parser!(u32).range(3..=4096))]
    segments: Option<u32>,
    /// NFF: spawn the reflected ray at every transmitting surface, also where Ks is 0 (weighted
    /// 2^-40, so the image does not change), as the tracer behind the SPD's published ray counts
    /// does: to compare `rays` with Haines' table (docs/spd.md).
    #[arg(long)]
    spd_rays: bool,
    /// Render only columns X0..X1 and rows Y0..Y1 of the frame (ends exclusive, after
    /// --width/--height): a part that records its place in the frame (the EXR data window, a
    /// PNG text chunk) for `whitted merge`. Its pixels are the whole render's, bit for bit.
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_crop, conflicts_with = "tile")]
    crop: Option<[u32; 4]>,
    /// Render the I-th of N bands of whole rows (I from 1; heights differ by at most a row):
    /// one task of a job array, joined afterwards by `whitted merge`.
    #[arg(long, value_name = "I/N", value_parser = parse_tile)]
    tile: Option<(u32, u32)>,
}

pub fn run(o: Args) -> anyhow::Result<()> {
    let (output, backend, quiet, kernel) = (o.output.as_path(), o.backend, o.quiet, o.kernel);
    let started = Instant::now();
    let mut s = load_with(&o.scene, &whitted::scene::LoadOptions { segments: o.segments, spd_rays: o.spd_rays })?;
    let load_ms = started.elapsed().as_secs_f64() * 1e3;
    apply_overrides(&mut s, o.overrides)?;
    let (fw, fh) = (s.render.width, s.render.height);
    let window = match (o.crop, o.tile) {
        (Some([x0, y0, x1, y1]), _) => {
            Window::crop(x0, y0, x1, y1, fw, fh).map_err(|e| anyhow::anyhow!("--crop {e}"))?
        }
        (None, Some((i, n))) => Window::band(i, n, fw, fh).map_err(|e| anyhow::anyhow!("--tile {e}"))?,
        (None, None) => Window::full(fw, fh),
    };
    // Checked (and the temporary file beside the output created) before the render starts, so
    // a typo or a directory we cannot write to costs nothing.
    let mut writer = ImageWriter::create(output, window, &s.render)?;
    let request = Request::new(&s).window(window).kernel(kernel);
    let out = match backend {
        Backend::Cpu => render_on(&whitted::Backend::Cpu, None, &request, &mut writer, quiet)?,
        Backend::Gpu => {
            let (gpu, open_ms) = open_gpu(o.accel)?;
            render_on(&whitted::Backend::Gpu(&gpu), Some(open_ms), &request, &mut writer, quiet)?
        }
        // The CPU reference stands in where there is no adapter, or the adapter cannot hold
        // this render; a mistake of the user's (a bad WGPU_BACKEND) stays an error. Both fail
        // before any row reaches the writer.
        Backend::Auto => match open_gpu(o.accel).and_then(|(gpu, open_ms)| {
            render_on(&whitted::Backend::Gpu(&gpu), Some(open_ms), &request, &mut writer, quiet)
        }) {
            Ok(out) => out,
            Err(
                e @ whitted::Error::Gpu(
                    GpuError::NoAdapter { .. } | GpuError::RequestDevice { .. } | GpuError::TooSmall { .. },
                ),
            ) => {
                eprintln!("note: {e}\nnote: rendering with the CPU reference instead (--backend cpu)");
                render_on(&whitted::Backend::Cpu, None, &request, &mut writer, quiet)?
            }
            Err(e) => return Err(e.into()),
        },
    };
    // Interrupted (Ctrl-C) after the last row: the image may be whole, but the user asked for
    // nothing to be written; dropping the writer removes its temporary file, and any existing
    // output stays as it was.
    if whitted::interrupt::requested() {
        return Err(whitted::Error::Interrupted.into());
    }
    // FilmError names the output file itself.
    writer.finish()?;
    let variant = out.stats.gpu.as_ref().map(|g| &g.variant);
    if o.explain {
        eprint!("{}", explain_text(&s, variant));
        eprintln!("{}", depth_verdict(&s.render, &out.stats.counts));
    }
    let r = &s.render;
    let counts = &out.stats.counts;
    if o.json {
        let mut stats = serde_json::json!({
            "adapter": out.adapter,
            "backend": out.backend,
            "width": r.width,
            "height": r.height,
            "window": window,
            "samples": r.samples,
            "max_depth": r.max_depth,
            "depth_auto": r.depth_auto,
            "bailout": r.bailout,
            "precision": if variant.is_some() { r.precision } else { whitted::scene::Precision::F64 },
            "bounces_saved": counts.bounces_saved,
            "deepest_bounce": counts.deepest,
            "load_ms": load_ms,
            "bvh_build_ms": out.stats.gpu.as_ref().map(|g| g.bvh_build_ms),
            "startup_ms": out.startup_ms(),
            "gpu_ms": (out.stats.timer == Timer::Timestamps).then_some(out.stats.ms),
            "wall_ms": out.stats.wall_ms,
            "timer": out.stats.timer,
            "converged": counts.cut == 0 && counts.dropped == 0,
            "rays": counts,
        });
        if o.explain {
            stats["features"] = serde_json::json!({
                "effects": whitted::scene::explain::explain(&s),
                "kernel": variant,
            });
        }
        println!("{stats}");
    } else if !quiet {
        let ms = out.stats.ms;
        let bailouts = if r.bailout > 0.0 {
            format!(
                ", {} paths bailed out (deepest bounce {}, at most {} bounces saved)",
                counts.bailouts, counts.deepest, counts.bounces_saved
            )
        } else {
            String::new()
        };
        let cut = if counts.cut > 0 { format!(", {} paths cut by max_depth", counts.cut) } else { String::new() };
        let part = if window.is_full() { String::new() } else { format!(" (window {})", window.text()) };
        eprintln!(
            "{} ({}): {}x{}{part}, {} spp, depth {}{}: {:.1} ms {}, {} rays ({:.2} M rays/s, {:.2} M primary/s), \
                     {} non-finite samples{bailouts}{cut} -> {}",
            out.adapter,
            out.backend,
            r.width,
            r.height,
            r.samples,
            r.max_depth,
            depth_note(r),
            ms,
            match out.stats.timer {
                Timer::Timestamps => "GPU",
                Timer::Wall => "wall",
            },
            counts.total(),
            counts.total() as f64 / ms / 1e3,
            counts.eye as f64 / ms / 1e3,
            counts.nonfinite,
            output.display()
        );
    }
    Ok(())
}

/// What either back end hands back, for reporting.
struct Output {
    stats: FrameStats,
    adapter: String,
    backend: String,
    /// Milliseconds opening the adapter and device; `None` on the CPU.
    open_ms: Option<f64>,
}

impl Output {
    /// Opening the adapter and device and building the kernel's pipeline: the time before the
    /// first tile. `None` on the CPU.
    fn startup_ms(&self) -> Option<f64> {
        Some(self.open_ms? + self.stats.gpu.as_ref()?.pipeline_ms)
    }
}

/// Renders `request` on `backend` into `sink`, with a progress bar; `open_ms` is the time the
/// GPU took to open.
fn render_on(
    backend: &whitted::Backend,
    open_ms: Option<f64>,
    request: &Request,
    sink: &mut dyn RowSink,
    quiet: bool,
) -> Result<Output, whitted::Error> {
    let (adapter, api, unit) = match backend {
        whitted::Backend::Gpu(gpu) => {
            let a = &gpu.context().adapter;
            (a.name.clone(), a.backend.clone(), "tiles")
        }
        whitted::Backend::Cpu => (backend.name(), "cpu".to_string(), "rows"),
    };
    let bar = Progress::new(&adapter, unit, quiet);
    let update = |done, total| bar.update(done, total);
    let stats = backend.render_into(&request.clone().progress(&update), sink)?;
    bar.finish();
    Ok(Output { stats, adapter, backend: api, open_ms })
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

/// A renderer on the adapter wgpu finds, and the milliseconds opening it took.
fn open_gpu(accel: AccelChoice) -> Result<(Renderer, f64), whitted::Error> {
    let start = Instant::now();
    let r = Renderer::new()?.with_accel(accel);
    Ok((r, start.elapsed().as_secs_f64() * 1e3))
}

/// What the render's cut paths say about its depth (`RayCounts::cut`): converged (within the
/// bail-out's EPS of the converged image, where it is on) only when no path was cut while it
/// could still add light; otherwise exact (or within EPS) at the depth limit only.
fn depth_verdict(r: &whitted::scene::RenderSettings, counts: &whitted::stats::RayCounts) -> String {
    let within = if r.bailout > 0.0 { format!("within {} of ", r.bailout) } else { String::new() };
    if counts.dropped > 0 {
        return format!(
            "depth: not converged: the kernel's stack of pending rays (max_depth entries, at most {}) had no room for {} branches, which were not traced (rays.dropped); the CPU reference (--backend cpu) recurses and drops none",
            whitted::scene::STACK_SIZE,
            counts.dropped
        );
    }
    if counts.cut == 0 {
        format!(
            "depth: converged: no path was cut by max_depth {} while it could still add light, so the image is {within}the converged one",
            r.max_depth
        )
    } else {
        format!(
            "depth: not converged: max_depth {} cut {} paths that could still add light; the image is {within}the exact render at that depth, not the converged one (raise max_depth until rays.cut is 0)",
            r.max_depth, counts.cut
        )
    }
}
