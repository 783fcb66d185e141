//! The GPU context GPU tests share. With `CI=true` a missing adapter fails the test (CI installs
//! lavapipe, so it must find one); elsewhere the test prints why it is skipped and passes.

use std::sync::OnceLock;

use whitted::gpu::GpuContext;

static CONTEXT: OnceLock<Option<GpuContext>> = OnceLock::new();

pub fn gpu() -> Option<&'static GpuContext> {
    CONTEXT
        .get_or_init(|| match GpuContext::new() {
            Ok(ctx) => {
                eprintln!("GPU tests run on {} ({}, {})", ctx.adapter.name, ctx.adapter.backend, ctx.adapter.driver);
                Some(ctx)
            }
            Err(e) => {
                if std::env::var("CI").is_ok_and(|v| v == "true") {
                    panic!("CI=true and no GPU adapter: {e}");
                }
                eprintln!("skipping GPU tests: {e}");
                None
            }
        })
        .as_ref()
}

/// Where failed comparisons leave expected/actual/diff PNGs.
#[allow(dead_code)]
pub fn failure_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("failures")
}
