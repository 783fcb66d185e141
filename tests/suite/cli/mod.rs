//! The `whitted` binary end to end: what a user types and what they get back. `render` holds
//! the render command's cases; `tools` the other subcommands (info, diff, parity, accuracy, merge).

use std::path::PathBuf;
use std::process::Command;

mod render;
mod tools;

pub(crate) fn whitted() -> Command {
    Command::new(env!("CARGO_BIN_EXE_whitted"))
}

pub(crate) fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

pub(crate) fn out_dir(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether this machine has no GPU adapter and the suite was told to run without one
/// (`WHITTED_SKIP_GPU=1`): then the calling test's GPU half is a `common::skip` (which fails
/// under CI=true unless .ci/run declared it) and the caller returns.
pub(crate) fn no_gpu(half: &str) -> bool {
    if std::env::var(crate::common::SKIP_GPU_VAR).is_ok_and(|v| v == "1")
        && let Err(e) = whitted::gpu::GpuContext::new()
    {
        crate::common::skip(crate::common::Reason::NoAdapter, half, &e.to_string());
        return true;
    }
    false
}
