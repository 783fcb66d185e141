//! The `whitted` command line: render a scene, describe it, time it, measure its accuracy.

mod accuracy;
mod bench;
mod cli;

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use cli::{Backend, Depth, Overrides, parse_crop, parse_depth, parse_tile, spelled};
use whitted::gpu::{AccelChoice, Kernel};
use whitted::scene::{self, Precision, Tonemap};

/// Examples and exit statuses, at the end of `whitted --help`.
const AFTER_HELP: &str = "\
Examples:
  whitted render scenes/four_orbs.toml -o four_orbs.png
  whitted render scenes/sierpinski.toml -o s.exr --width 256 --samples 16 --json
  whitted render ../shared/spd/balls.nff -o balls.png --max-depth 4
  whitted info scenes/*.toml
  whitted parity scenes/*.toml --height 64
  whitted bench scenes/hall_of_mirrors.toml --size 256
  whitted render scenes/four_orbs.toml -o part-2.png --tile 2/4   (then: whitted merge part-*.png -o all.png)

Exit status: 0 success; 1 an error in a scene, an input or a render (one line on stderr,
`error: ...`), or a failed comparison (parity, diff); 2 a command line that does not parse
(and, for diff, images that cannot be compared); 130 a render stopped by Ctrl-C, which writes
nothing.";

#[derive(Parser)]
#[command(
    name = "whitted",
    version,
    about = "A Whitted ray tracer: one WGSL compute kernel, an f64 CPU reference",
    after_help = AFTER_HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG (tone-mapped, 8-bit) or EXR (linear radiance).
    #[command(after_help = "\
Examples:
  whitted render scenes/four_orbs.toml -o four_orbs.png
  whitted render scenes/hall_of_mirrors.toml -o h.exr --max-depth auto --json
  whitted render scene.nff -o scene.png --backend cpu --width 128")]
    Render {
        /// The scene: a whitted .toml file (docs/scene-format.md) or an NFF file (.nff).
        scene: PathBuf,
        /// Output image: .png or .exr.
        #[arg(short, long)]
        output: PathBuf,
        /// Which back end renders.
        #[arg(long, value_enum, default_value = "auto")]
        backend: Backend,
        /// Image width; alone, the height follows the scene's aspect ratio. The camera keeps
        /// its field of view.
        #[arg(long)]
        width: Option<u32>,
        /// Image height; alone, the width follows the scene's aspect ratio.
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
        /// Precision of the GPU kernel's geometry (rays, intersections, hit points, offsets);
        /// shading stays f32. f64 needs an adapter with f64 shaders. The CPU reference is f64
        /// throughout either way.
        #[arg(long, value_parser = spelled::<Precision>())]
        precision: Option<Precision>,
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
        /// auto takes the driver's on GPUs that have them and our BVH on CPU adapters, where it
        /// measured faster (docs/lavapipe.md). The driver path agrees with the BVH path within
        /// the parity tolerance, not bit for bit.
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
        /// Render only columns X0..X1 and rows Y0..Y1 of the frame (ends exclusive, after
        /// --width/--height): a part that records its place in the frame (the EXR data window, a
        /// PNG text chunk) for `whitted merge`. Its pixels are the whole render's, bit for bit.
        #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_crop, conflicts_with = "tile")]
        crop: Option<[u32; 4]>,
        /// Render the I-th of N bands of whole rows (I from 1; heights differ by at most a row):
        /// one task of a job array, joined afterwards by `whitted merge`.
        #[arg(long, value_name = "I/N", value_parser = parse_tile)]
        tile: Option<(u32, u32)>,
    },
    /// Join parts rendered with --crop or --tile into the whole image, bit for bit the image a
    /// whole-frame render writes. The parts must cover the frame exactly once, in one format.
    #[command(after_help = "\
Examples:
  whitted merge part-*.png -o frame.png
  parallel whitted render scene.toml --tile {}/8 -o part-{}.exr ::: $(seq 8) && whitted merge part-*.exr -o frame.exr")]
    Merge {
        /// The parts (.png or .exr, as the output).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// The merged image: .png for PNG parts, .exr for EXR parts.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Object, light and material counts, bounds, the BVH, and the effects a scene uses and why.
    #[command(after_help = "Example: whitted info scenes/*.toml")]
    Info {
        /// Scene files (.toml or .nff), described one after another.
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
    /// Each scene on the GPU adapter against the f64 CPU reference, as the parity tests do.
    ///
    /// The sensitivity mask, 1/255 after tone mapping on 99.5% of pixels, a mean below 1e-3,
    /// every ray count pixel by pixel, and negative controls. One line per scene; exit status
    /// 1 if any scene fails, with expected, actual and diff images under --out.
    ///
    /// Example: whitted parity scenes/*.toml --height 64
    #[command(verbatim_doc_comment)]
    Parity {
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Image width (default: from the height and the scene's aspect ratio).
        #[arg(long)]
        width: Option<u32>,
        /// Image height; the scene's camera keeps its field of view.
        #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=16384))]
        height: u32,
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
    },
    /// Two images compared by the parity tests' comparator.
    ///
    /// EXR with EXR as linear radiance, PNG with PNG as display values. Exit status: 0 within
    /// the bounds, 1 beyond them, 2 when the images cannot be compared.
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
        #[arg(long, value_parser = spelled::<Tonemap>(), default_value = "max_to_one")]
        tonemap: Tonemap,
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
    /// What accuracy costs in time: error against a converged reference, per configuration.
    ///
    /// Each scene rendered in many configurations (samples, depth, sampler, ray offset,
    /// tessellation, a samples x depth grid), timed, and compared with a converged CPU f64
    /// reference; writes accuracy.csv, plots, a contact sheet and accuracy.md per scene.
    ///
    /// Example: whitted accuracy scenes/hall_of_mirrors.toml --out accuracy
    #[command(verbatim_doc_comment)]
    Accuracy {
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Image width (default: from the height and the scene's aspect ratio).
        #[arg(long)]
        width: Option<u32>,
        /// Image height; the scene's camera keeps its field of view.
        #[arg(long, default_value_t = 128, value_parser = clap::value_parser!(u32).range(1..=16384))]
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
        /// The bail-out threshold for --bailout.
        #[arg(long, default_value_t = scene::AUTO_BAILOUT)]
        eps: f64,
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
    },
}

/// Exit status 1 with one line, `error: what: why`, for every error: never a backtrace, whatever
/// RUST_BACKTRACE says (anyhow's own report would add one when it is set). `diff` and `parity`
/// exit themselves with their documented statuses.
fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so a closed pipe (`whitted parity ... | head -1`) would make the
    // next print panic; the default action ends the process quietly, as a Unix tool should.
    #[cfg(unix)]
    // SAFETY: at the start of main, before any thread exists; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    quiet_runtime_dir();
    stop_on_ctrl_c();
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e)
            if e.downcast_ref::<whitted::GpuError>().is_some_and(|g| matches!(g, whitted::GpuError::Interrupted)) =>
        {
            eprintln!("error: interrupted; no output written");
            // 128 + SIGINT, as shells report a process that Ctrl-C ended.
            std::process::ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and its causes as one line, `what: why: why`, leaving out a cause whose text the
/// line already holds (our errors name their source in their own message, so anyhow's `{:#}`
/// would say "Is a directory" twice).
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Ctrl-C (SIGINT) asks the render to stop at its next tile (GPU) or row (CPU); the command
/// then exits with status 130 without writing its output, so an existing file stays untouched.
/// A second Ctrl-C ends the process at once.
fn stop_on_ctrl_c() {
    #[cfg(unix)]
    {
        extern "C" fn on_sigint(_: libc::c_int) {
            if whitted::interrupt::requested() {
                // SAFETY: _exit is async-signal-safe.
                unsafe { libc::_exit(130) };
            }
            whitted::interrupt::request();
        }
        // SAFETY: the handler only touches an atomic and calls _exit, both async-signal-safe.
        unsafe {
            libc::signal(libc::SIGINT, on_sigint as *const () as libc::sighandler_t);
        }
    }
}

/// Mesa's Vulkan drivers print `error: XDG_RUNTIME_DIR is invalid or not set` (twice) when the
/// variable is unset, as it is in containers and CI jobs; that reads like whitted failing. Where
/// it is unset, point it at a private directory of our own (mode 0700, as the XDG spec asks)
/// for this process; where that cannot be made, leave it, and Mesa's message, as they are.
fn quiet_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|v| !v.is_empty()) {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
        // SAFETY: getuid cannot fail and touches no memory.
        let uid = unsafe { libc::getuid() };
        let dir = std::env::temp_dir().join(format!("whitted-runtime-{uid}"));
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        // Only a directory that is ours and private will do (another user could have made it).
        let ok = std::fs::symlink_metadata(&dir)
            .is_ok_and(|m| m.is_dir() && m.uid() == uid && m.permissions().mode() & 0o077 == 0);
        if ok {
            // SAFETY: called at the start of main, before any thread exists.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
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
            precision,
            json,
            explain,
            kernel,
            accel,
            quiet,
            segments,
            crop,
            tile,
        } => {
            let overrides = Overrides { width, height, samples, max_depth, bailout, precision };
            let options = cli::render::Options {
                output,
                backend,
                overrides,
                json,
                explain,
                kernel,
                accel,
                quiet,
                segments,
                crop,
                tile,
            };
            cli::render::run(&scene, options)?;
        }
        Command::Merge { parts, output } => {
            let m = whitted::output::merge::merge(&parts, &output)?;
            eprintln!("{} parts -> {} ({}x{})", m.parts, output.display(), m.width, m.height);
        }
        Command::Bench {
            scenes,
            size,
            runs,
            cpu_runs,
            json,
            kernel,
            kernels,
            accels,
            bailout,
            eps,
            precision,
            spheres,
        } => {
            let modes = cli::bench::Modes { kernels, accels, bailout, eps, precision, spheres };
            cli::bench::run(scenes, size, runs, cpu_runs, json, kernel, modes)?;
        }
        Command::Accuracy { scenes, width, height, out, reps, summary } => {
            cli::accuracy::run(&scenes, width, height, &out, reps, summary.as_deref())?;
        }
        Command::Parity { scenes, width, height, samples, precision, out, max_masked, json, all_adapters } => {
            let options =
                cli::parity::Options { width, height, samples, precision, out, max_masked, json, all_adapters };
            if !cli::parity::run(&scenes, &options)? {
                std::process::exit(1);
            }
        }
        Command::Diff { a, b, within, frac, mean, tonemap, flip, output, json } => {
            match cli::diff::run(&a, &b, within, frac, mean, tonemap, flip, output.as_deref(), json) {
                Ok(true) => {}
                Ok(false) => std::process::exit(1),
                Err(e) => {
                    eprintln!("error: {e:#}");
                    std::process::exit(2);
                }
            }
        }
        Command::Info { scenes } => {
            for (i, scene) in scenes.iter().enumerate() {
                if i > 0 {
                    println!();
                }
                let started = std::time::Instant::now();
                let s = cli::load(scene)?;
                cli::info::print_info(scene, &s, started.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    Ok(())
}
