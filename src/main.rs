//! The `whitted` command line: render a scene, describe it, time it, measure its accuracy.

mod accuracy;
mod bench;
mod cli;

use clap::{Parser, Subcommand};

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

/// The subcommands, each in its file under src/cli/ with its arguments, their help, and its
/// `run`.
#[derive(Subcommand)]
enum Command {
    Render(cli::render::Args),
    Merge(cli::merge::Args),
    Info(cli::info::Args),
    Parity(cli::parity::Args),
    Diff(cli::diff::Args),
    Accuracy(cli::accuracy::Args),
    Bench(cli::bench::Args),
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
        Err(e) if e.downcast_ref::<whitted::Error>().is_some_and(|g| matches!(g, whitted::Error::Interrupted)) => {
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
/// A second Ctrl-C ends the process at once, with status 130.
fn stop_on_ctrl_c() {
    use signal_hook::consts::SIGINT;
    let flag = whitted::interrupt::flag();
    // In this order: the first Ctrl-C finds the flag clear and does not exit, then sets it; the
    // second finds it set and exits.
    let registered = signal_hook::flag::register_conditional_shutdown(SIGINT, 130, std::sync::Arc::clone(&flag))
        .and_then(|_| signal_hook::flag::register(SIGINT, flag));
    if let Err(e) = registered {
        eprintln!("warning: Ctrl-C will end the process without stopping the render: {e}");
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
        Command::Render(a) => cli::render::run(a),
        Command::Merge(a) => cli::merge::run(a),
        Command::Info(a) => cli::info::run(a),
        Command::Parity(a) => cli::parity::run(a),
        Command::Diff(a) => cli::diff::run(a),
        Command::Accuracy(a) => cli::accuracy::run(a),
        Command::Bench(a) => cli::bench::run(a),
    }
}
