//! Test halves that cannot run on this machine, said out loud: each skip names its test, what it
//! leaves out and why, on stderr and in the log `.ci/run` prints at the end. Under `CI=true` a
//! skip fails its test unless `.ci/run` declared the reason beforehand, so CI cannot go green
//! by testing less than it says.

use std::io::Write;

/// Why a half of a test cannot run. Each has the key `.ci/run` declares it by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    /// No GPU adapter (`WHITTED_SKIP_GPU=1`).
    NoAdapter,
    /// The adapter has no ray queries, so the driver's acceleration structures cannot be used
    /// (Mesa 22.3.6's lavapipe has none).
    NoRayQueries,
    /// The adapter has no f64 shaders.
    NoF64,
    /// The adapter has no subgroup operations, so the lane-counting kernel cannot run.
    NoSubgroups,
}

impl Reason {
    /// The word `.ci/run` lists in `WHITTED_DECLARED_SKIPS` to allow skips for this reason.
    pub fn key(self) -> &'static str {
        match self {
            Reason::NoAdapter => "no-adapter",
            Reason::NoRayQueries => "no-ray-queries",
            Reason::NoF64 => "no-f64",
            Reason::NoSubgroups => "no-subgroups",
        }
    }
}

/// Where `.ci/run` collects the skips (one line each); unset, they go to stderr only.
pub const SKIP_LOG_VAR: &str = "WHITTED_SKIP_LOG";
/// The reasons `.ci/run` declared, as `key: why` lines (`why` is for the reader of the log).
pub const DECLARED_VAR: &str = "WHITTED_DECLARED_SKIPS";

/// Whether `reason` was declared in `declared` (the value of `WHITTED_DECLARED_SKIPS`).
pub fn declared_in(declared: &str, reason: Reason) -> bool {
    declared.lines().filter_map(|l| l.split(':').next()).any(|k| k.trim() == reason.key())
}

/// Records that the calling test leaves out `half` for `reason` (`why` says what this machine
/// lacks). Under `CI=true` it panics unless the reason was declared: the caller's test fails.
pub fn skip(reason: Reason, half: &str, why: &str) {
    let test = std::thread::current().name().unwrap_or("?").to_string();
    let line = format!("{test}: {half} skipped ({}: {why})", reason.key());
    eprintln!("{line}");
    if let Ok(path) = std::env::var(SKIP_LOG_VAR)
        && let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(&path)
    {
        // One write per line: lines from tests running at once do not interleave.
        let _ = f.write_all(format!("{line}\n").as_bytes());
    }
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    let declared = std::env::var(DECLARED_VAR).unwrap_or_default();
    assert!(
        !ci || declared_in(&declared, reason),
        "CI=true and .ci/run declared no reason to skip this ({}): {line}",
        reason.key()
    );
}

/// The declaration parser finds keys only where a line starts with them; a reason that is not
/// listed, or only mentioned in another's text, is not declared.
#[test]
fn only_declared_reasons_allow_a_skip() {
    let declared = "no-ray-queries: Mesa 22.3.6 has no VK_KHR_ray_query\n";
    assert!(declared_in(declared, Reason::NoRayQueries));
    assert!(!declared_in(declared, Reason::NoF64));
    assert!(!declared_in("no-f64-ish: x\nnote: no-adapter", Reason::NoAdapter));
    assert!(!declared_in("", Reason::NoRayQueries));
}
