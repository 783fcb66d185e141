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
