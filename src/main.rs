//! The `whitted` command line: render a scene, describe it, time it, measure its accuracy.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use whitted::gpu::{Kernel, KernelVariant, Renderer};
use whitted::scene::{self, Features, Scene};

#[derive(Parser)]
#[command(name = "whitted", version, about = "A Whitted ray tracer: one WGSL compute kernel, an f64 CPU reference")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Backend {
    /// The GPU kernel when wgpu finds an adapter, else the CPU reference (with a notice).
    Auto,
    /// The f64 CPU reference tracer.
    Cpu,
    /// The WGSL kernel; an error if there is no adapter.
    Gpu,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG (tone-mapped, 8-bit) or EXR (linear radiance).
    Render {
        scene: PathBuf,
        /// Output image: .png or .exr.
        #[arg(short, long)]
        output: PathBuf,
        #[arg(long, value_enum, default_value = "auto")]
        backend: Backend,
        /// Image width; the camera keeps its field of view.
        #[arg(long)]
        width: Option<u32>,
        #[arg(long)]
        height: Option<u32>,
        /// Samples per pixel.
        #[arg(long)]
        samples: Option<u32>,
        /// Reflection depth, or `auto`: depth 1000 with the certified bail-out (1/255 unless
        /// --bailout or the scene gives another), so each path stops where it can no longer
        /// change its pixel by more than that.
        #[arg(long, value_parser = parse_depth)]
        max_depth: Option<Depth>,
        /// Certified bail-out threshold in linear radiance: a path stops where the most its
        /// remaining bounces could add is below it, so every pixel stays within it of the exact
        /// render (0: off, the exact render).
        #[arg(long, allow_negative_numbers = true)]
        bailout: Option<f64>,
        /// Print the render statistics as one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Say which effects the kernel simulates and why, and which kernel variant ran (on
        /// stderr; with --json also as a `features` object).
        #[arg(long)]
        explain: bool,
        /// The GPU kernel to run: specialised to the scene's effects, or general (every effect
        /// compiled in, no counts baked in). Both render the same image bit for bit.
        #[arg(long, value_enum, default_value = "specialised")]
        kernel: KernelArg,
    },
    /// Object, light and material counts, bounds, and the effects a scene uses and why.
    Info { scene: PathBuf },
    /// Render each scene on the GPU adapter and on the f64 CPU reference and compare them as the
    /// parity tests do (sensitivity mask, 1/255 after tone mapping on 99.5% of pixels, mean
    /// below 1e-3, every ray count pixel by pixel, negative controls). One line per scene; exit
    /// status 1 if any scene fails, with expected, actual and diff images under --out.
    ///
    /// Example: whitted parity scenes/*.toml --height 64
    #[command(verbatim_doc_comment)]
    Parity {
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Image width (default: from the height and the scene's aspect ratio).
        #[arg(long)]
        width: Option<u32>,
        #[arg(long, default_value_t = 64)]
        height: u32,
        /// Samples per pixel (default: the scene's).
        #[arg(long)]
        samples: Option<u32>,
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
    },
    /// Compare two images (EXR with EXR as linear radiance, PNG with PNG as display values) with
    /// the comparator the parity tests use. Exit status: 0 within the bounds, 1 beyond them,
    /// 2 when the images cannot be compared.
    ///
    /// Example: whitted diff golden.exr new.exr --within 1/255 --flip -o diff.png
    #[command(verbatim_doc_comment)]
    Diff {
        /// The expected image.
        a: PathBuf,
        /// The image to check.
        b: PathBuf,
        /// Largest per-channel difference after tone mapping, in display units (0..1).
        #[arg(long, default_value = "1/255", value_parser = whitted::diff::parse_amount)]
        within: f64,
        /// Smallest share of pixels that must be within --within.
        #[arg(long, default_value_t = 0.995)]
        frac: f64,
        /// Largest mean |difference| of linear values.
        #[arg(long, default_value = "1e-3", value_parser = whitted::diff::parse_amount)]
        mean: f64,
        /// Tone mapping of EXR images for the display bound (PNGs are already display values).
        #[arg(long, value_enum, default_value = "max-to-one")]
        tonemap: TonemapArg,
        /// Also print the FLIP mean (and write FLIP's error map with -o).
        #[arg(long)]
        flip: bool,
        /// Write a difference image (PNG): |a - b| scaled so the largest is white, or FLIP's
        /// error map with --flip.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print the statistics as one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// What accuracy costs in time: each scene rendered in many configurations (samples, depth,
    /// sampler, ray offset, tessellation, a samples x depth grid), timed, and compared with a
    /// converged CPU f64 reference; writes accuracy.csv, plots, a contact sheet and accuracy.md
    /// per scene.
    ///
    /// Example: whitted accuracy scenes/hall_of_mirrors.toml --out accuracy
    #[command(verbatim_doc_comment)]
    Accuracy {
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Image width (default: from the height and the scene's aspect ratio).
        #[arg(long)]
        width: Option<u32>,
        #[arg(long, default_value_t = 128)]
        height: u32,
        /// Each scene's report goes to OUT/<scene>/; the references are cached in OUT/cache/.
        #[arg(long, default_value = "accuracy")]
        out: PathBuf,
        /// Timed renders per configuration, after a warm-up; the median is reported.
        #[arg(long, default_value_t = 5)]
        reps: usize,
        /// Also write a summary over every scene to this markdown file.
        #[arg(long)]
        summary: Option<PathBuf>,
    },
    /// GPU ms per frame (median) and rays per second against the CPU reference, as markdown.
    Bench {
        /// Scenes to time (default: every scene in scenes/).
        scenes: Vec<PathBuf>,
        /// Image height; the width follows each scene's aspect ratio.
        #[arg(long, default_value_t = 512)]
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
        #[arg(long, value_enum, default_value = "specialised")]
        kernel: KernelArg,
        /// Time the general kernel against the specialised one instead, in interleaved runs
        /// (--runs of each), with the effects the specialised one leaves out.
        #[arg(long)]
        kernels: bool,
        /// Time the certified bail-out instead: each scene at its own depth, at depth 1000
        /// exact, and at depth 1000 with the bail-out (--max-depth auto), in interleaved rounds
        /// (--runs of each), with the rays saved and each image's distance from the exact
        /// depth-1000 one. Default scenes: scenes/ and benches/scenes/parallel_mirrors.toml.
        #[arg(long)]
        bailout: bool,
        /// The bail-out threshold for --bailout.
        #[arg(long, default_value_t = scene::AUTO_BAILOUT)]
        eps: f64,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TonemapArg {
    MaxToOne,
    Clamp,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum KernelArg {
    Specialised,
    General,
}

impl KernelArg {
    fn kernel(self) -> Kernel {
        match self {
            KernelArg::Specialised => Kernel::Specialised,
            KernelArg::General => Kernel::General,
        }
    }
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Render {
            scene,
            output,
            backend,
            width,
            height,
            samples,
            max_depth,
            bailout,
            json,
            explain,
            kernel,
        } => {
            let kernel = kernel.kernel();
            let mut s = load(&scene)?;
            apply_overrides(&mut s, width, height, samples, max_depth, bailout)?;
            whitted::film::output_format(&output)?;
            let out = match backend {
                Backend::Cpu => render_cpu(&s),
                Backend::Gpu => render_gpu(&s, &Renderer::new()?, kernel)?,
                Backend::Auto => match Renderer::new() {
                    Ok(gpu) => render_gpu(&s, &gpu, kernel)?,
                    Err(e) => {
                        eprintln!("note: {e}\nnote: rendering with the CPU reference instead");
                        render_cpu(&s)
                    }
                },
            };
            out.film.save(&output, &s.render).with_context(|| format!("writing {}", output.display()))?;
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
                    "bounces_saved": out.counts.bounces_saved,
                    "deepest_bounce": out.counts.deepest,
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
            } else {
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
        }
        Command::Bench { scenes, size, runs, cpu_runs, json, kernel, kernels, bailout, eps } => {
            let explicit = !scenes.is_empty();
            let mut scenes = if explicit { scenes } else { default_scenes()? };
            let gpu = Renderer::new()?;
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
        }
        Command::Accuracy { scenes, width, height, out, reps, summary } => {
            accuracy(&scenes, width, height, &out, reps, summary.as_deref())?;
        }
        Command::Parity { scenes, width, height, samples, out, max_masked, json } => {
            if !parity(&scenes, width, height, samples, &out, max_masked, json)? {
                std::process::exit(1);
            }
        }
        Command::Diff { a, b, within, frac, mean, tonemap, flip, output, json } => {
            let tonemap = match tonemap {
                TonemapArg::MaxToOne => whitted::scene::Tonemap::MaxToOne,
                TonemapArg::Clamp => whitted::scene::Tonemap::Clamp,
            };
            match diff_images(&a, &b, within, frac, mean, tonemap, flip, output.as_deref(), json) {
                Ok(true) => {}
                Ok(false) => std::process::exit(1),
                Err(e) => {
                    eprintln!("Error: {e:#}");
                    std::process::exit(2);
                }
            }
        }
        Command::Info { scene } => {
            let s = load(&scene)?;
            print_info(&scene, &s);
        }
    }
    Ok(())
}

/// `whitted parity`: one line per scene; whether every scene passed.
fn parity(
    scenes: &[PathBuf],
    width: Option<u32>,
    height: u32,
    samples: Option<u32>,
    out: &std::path::Path,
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

/// `whitted diff`: prints the comparison and returns whether it is within the bounds.
#[allow(clippy::too_many_arguments)]
fn diff_images(
    a: &std::path::Path,
    b: &std::path::Path,
    within: f64,
    frac: f64,
    mean: f64,
    tonemap: whitted::scene::Tonemap,
    flip: bool,
    output: Option<&std::path::Path>,
    json: bool,
) -> anyhow::Result<bool> {
    use whitted::compare::{Criteria, Tolerance};
    use whitted::diff;
    if !(0.0..=1.0).contains(&frac) {
        bail!("--frac {frac}: must lie in 0..=1");
    }
    if let Some(o) = output {
        whitted::film::output_format(o)?;
    }
    let pair = diff::read_pair(a, b)?;
    let criteria = Criteria { tolerance: Tolerance::display(within as f32), min_within: frac, max_mean_abs: mean };
    let c = diff::diff(&pair, &criteria, tonemap);
    let settings = diff::display_settings(pair.encoding, tonemap, pair.a.width, pair.a.height);
    let flip_map =
        if flip { Some(whitted::accuracy::image_error_with_map(&pair.a, &pair.b, &settings)?) } else { None };
    let pass = c.passes(&criteria);
    if let Some(o) = output {
        match &flip_map {
            Some((_, map)) => map
                .to_rgb_image()
                .save_with_format(o, image::ImageFormat::Png)
                .with_context(|| format!("writing {}", o.display()))?,
            None => {
                let scaled = whitted::compare::scaled_to_one(&whitted::compare::abs_diff(&pair.a, &pair.b));
                let linear = diff::display_settings(diff::Encoding::Display, tonemap, pair.a.width, pair.a.height);
                scaled.save(o, &linear)?;
            }
        }
    }
    if json {
        let stats = serde_json::json!({
            "pass": pass,
            "pixels": c.pixels,
            "within": c.within,
            "fraction_within": c.fraction_within(),
            "mean_abs": c.mean_abs,
            "max_abs": c.max_abs,
            "max_display": c.max_display,
            "worst": c.worst,
            "nonfinite": c.nonfinite,
            "flip_mean": flip_map.as_ref().map(|(e, _)| e.flip_mean),
        });
        println!("{stats}");
    } else {
        let flip_text = flip_map.as_ref().map_or(String::new(), |(e, _)| format!(", FLIP mean {:.4}", e.flip_mean));
        println!(
            "{}: {c}{flip_text} (bounds: {:.3}% within {within:.3e}, mean below {mean:.1e})",
            if pass { "within" } else { "BEYOND" },
            100.0 * frac
        );
    }
    Ok(pass)
}

fn accuracy(
    scenes: &[PathBuf],
    width: Option<u32>,
    height: u32,
    out: &std::path::Path,
    reps: usize,
    summary: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    use whitted::accuracy::{report, run, sweep::Engine};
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
        Some(r) => Engine::Gpu(r),
        None => Engine::Cpu,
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

/// What either back end hands back, for saving and reporting.
struct Output {
    film: whitted::film::Film,
    counts: whitted::stats::RayCounts,
    adapter: String,
    backend: String,
    gpu_ms: Option<f64>,
    wall_ms: f64,
    /// The GPU kernel that ran; `None` on the CPU.
    variant: Option<KernelVariant>,
}

fn render_cpu(s: &Scene) -> Output {
    let start = Instant::now();
    let (film, counts) = whitted::cpu::render(s);
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    Output {
        film,
        counts,
        adapter: "cpu reference (f64)".into(),
        backend: "cpu".into(),
        gpu_ms: None,
        wall_ms,
        variant: None,
    }
}

fn render_gpu(s: &Scene, gpu: &Renderer, kernel: Kernel) -> anyhow::Result<Output> {
    let adapter = &gpu.context().adapter;
    // A bar only for renders that take more than about a second.
    let start = Instant::now();
    let bar = ProgressBar::hidden();
    bar.set_style(ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} tiles, {eta} left").unwrap());
    bar.set_message(adapter.name.clone());
    let r = gpu.render_with(s, kernel, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if bar.is_hidden() && done < total && start.elapsed().as_secs_f64() > 1.0 {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    })?;
    bar.finish_and_clear();
    Ok(Output {
        film: r.film,
        counts: r.counts,
        adapter: adapter.name.clone(),
        backend: adapter.backend.clone(),
        gpu_ms: r.gpu_ms,
        wall_ms: r.wall_ms,
        variant: Some(r.variant),
    })
}

fn default_scenes() -> anyhow::Result<Vec<PathBuf>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes");
    scene::scene_files(&dir).with_context(|| format!("listing {}", dir.display()))
}

fn load(path: &std::path::Path) -> anyhow::Result<Scene> {
    let s = scene::load_file(path)?;
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    Ok(s)
}

/// `--max-depth`: a depth, or `auto`.
#[derive(Clone, Copy)]
enum Depth {
    Fixed(u32),
    Auto,
}

fn parse_depth(arg: &str) -> Result<Depth, String> {
    if arg == "auto" {
        return Ok(Depth::Auto);
    }
    match arg.parse::<u32>() {
        Ok(d) if d as i64 <= scene::MAX_DEPTH => Ok(Depth::Fixed(d)),
        _ => Err(format!("must be an integer in 0..={} or \"auto\"", scene::MAX_DEPTH)),
    }
}

fn apply_overrides(
    s: &mut Scene,
    width: Option<u32>,
    height: Option<u32>,
    samples: Option<u32>,
    max_depth: Option<Depth>,
    bailout: Option<f64>,
) -> anyhow::Result<()> {
    let side = 1..=scene::MAX_IMAGE_SIDE as u32;
    for (name, v) in [("--width", width), ("--height", height)] {
        if let Some(v) = v
            && !side.contains(&v)
        {
            bail!("{name} {v}: must lie in 1..={}", scene::MAX_IMAGE_SIDE);
        }
    }
    if width.is_some() || height.is_some() {
        let w = width.unwrap_or(s.render.width);
        let h = height.unwrap_or(s.render.height);
        s.resize(w, h);
    }
    if let Some(n) = samples {
        scene::check_samples(n).map_err(|e| anyhow::anyhow!("--samples: {e}"))?;
        s.render.samples = n;
    }
    match max_depth {
        Some(Depth::Fixed(d)) => {
            s.render.max_depth = d;
            s.render.depth_auto = false;
        }
        Some(Depth::Auto) => {
            s.render.max_depth = scene::MAX_DEPTH as u32;
            // The scene's own bail-out where it gives one, else the auto default.
            if !s.render.depth_auto && s.render.bailout == 0.0 {
                s.render.bailout = scene::AUTO_BAILOUT;
            }
            s.render.depth_auto = true;
        }
        None => {}
    }
    if let Some(b) = bailout {
        if !(b.is_finite() && b >= 0.0) {
            bail!("--bailout {b}: must be a finite number >= 0");
        }
        if b == 0.0 && s.render.depth_auto {
            bail!("--bailout 0 with max_depth auto would trace every path to depth {}; give a depth", scene::MAX_DEPTH);
        }
        s.render.bailout = b;
    }
    Ok(())
}

fn print_info(path: &std::path::Path, s: &Scene) {
    let f = Features::of(s);
    println!("scene:      {}", path.display());
    println!(
        "image:      {}x{}, {} spp ({:?}), max depth {}{}",
        s.render.width,
        s.render.height,
        s.render.samples,
        s.render.sampler,
        s.render.max_depth,
        depth_note(&s.render)
    );
    println!(
        "objects:    {} ({} spheres, {} planes, {} triangles)",
        s.object_count(),
        s.spheres.len(),
        s.planes.len(),
        s.triangles.len()
    );
    println!("lights:     {} (+ ambient {:?})", s.lights.len(), s.ambient.to_array());
    println!("materials:  {}", s.materials.len());
    match s.bounds() {
        Some((lo, hi)) => println!("bounds:     {:?} .. {:?} (planes excluded)", lo.to_array(), hi.to_array()),
        None => println!("bounds:     unbounded (planes only)"),
    }
    println!("effects:    {}", f.effect_names().join(", "));
    println!("depth used: {}", f.effective_depth);
    print!("{}", explain_text(s, None));
}

/// " (auto, bail-out 0.0039)", " (bail-out 0.01)" or nothing.
fn depth_note(r: &whitted::scene::RenderSettings) -> String {
    match (r.depth_auto, r.bailout > 0.0) {
        (true, _) => format!(" (auto, bail-out {})", r.bailout),
        (false, true) => format!(" (bail-out {})", r.bailout),
        (false, false) => String::new(),
    }
}

/// Each effect on or off with its reason, and the kernel variant that ran (when one did).
fn explain_text(s: &Scene, variant: Option<&KernelVariant>) -> String {
    use std::fmt::Write as _;
    let mut t = String::from("effects the kernel simulates:\n");
    for e in whitted::scene::explain::explain(s) {
        let _ = writeln!(t, "  {:<19} {:<4} {}", format!("{}:", e.name), if e.on { "on" } else { "off" }, e.reason);
    }
    if let Some(v) = variant {
        let triangles = match v.triangles {
            whitted::gpu::TrianglePath::None => "none".to_string(),
            whitted::gpu::TrianglePath::Registers { triangles } => {
                format!("{triangles}, brute force from registers (at most {})", whitted::gpu::shader::UNROLL_LIMIT)
            }
            whitted::gpu::TrianglePath::Bvh { triangles, nodes } => format!("{triangles}, BVH of {nodes} nodes"),
        };
        let constants: Vec<String> = v.constants.iter().map(|(n, x)| format!("{n}={x}")).collect();
        let _ = writeln!(t, "triangles:            {triangles}");
        let _ = writeln!(
            t,
            "kernel:               {} ({}), {}",
            if v.kernel == Kernel::General { "general" } else { "specialised" },
            if v.cached { "from the pipeline cache" } else { "built for this render" },
            constants.join(" ")
        );
    }
    t
}
