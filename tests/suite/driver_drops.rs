//! A render heavier per invocation than Mesa 22.3.6's llvmpipe lets a kernel loop. That driver
//! gives each group of eight lanes one counter of 65535 turns for all the loops of an invocation
//! together and, once it runs out, ends every loop at its next turn without a word
//! (`tuning::CPU_SAMPLES_PER_INVOCATION` has the details). The 4096-segment cylinder of
//! tests/data/cylinder_drops.toml at 64 samples, four rows per invocation (the CPU-adapter
//! default), ran out: 15872 of its 16384 eye rays were traced, and `whitted accuracy` of such a
//! scene failed on its 256-sample tessellation reference. Mesa 25.0.7 has no such counter, so
//! there this test passes either way; on Mesa 22.3.6 it fails without the passes of samples
//! (`Tuning::samples_per_invocation`).

use crate::common;

use std::path::Path;

use whitted::Frame;
use whitted::gpu::{Renderer, Tuning};

const SCENE: &str = "tests/data/cylinder_drops.toml";

fn bits(r: &Frame) -> Vec<u32> {
    r.film.pixels.iter().flatten().map(|v| v.to_bits()).collect()
}

/// The default tuning traces every eye ray of the heavy scene, and its image, census and counts
/// are those of one row per invocation, the tuning that stayed within the old driver's budget
/// (64 samples per invocation) before the passes.
#[test]
fn a_render_past_the_drivers_loop_budget_traces_every_eye_ray() {
    let Some(gpu) = common::gpu() else { return };
    let s = whitted::load_file(Path::new(SCENE)).unwrap();
    let r = &s.render;
    let expected = r.width as u64 * r.height as u64 * r.samples as u64;
    let adapter = &gpu.context().adapter;
    let t = gpu.tuning();
    eprintln!("{} ({}): {:?}", adapter.name, adapter.driver, t);
    let default = common::on(gpu, &s).unwrap_or_else(|e| {
        panic!(
            "{} ({}), {:?} with {} rows per invocation: {e}",
            adapter.name, adapter.driver, t.workgroup, t.rows_per_invocation
        )
    });
    assert_eq!(default.stats.counts.eye, expected, "{} ({})", adapter.name, adapter.driver);

    let one_row = Renderer::with_tuning(gpu.context().clone(), Tuning { rows_per_invocation: 1, ..*t });
    let worked = common::on(&one_row, &s).unwrap();
    assert_eq!(worked.stats.counts.eye, expected);
    assert!(bits(&default) == bits(&worked), "the image differs from the one-row render's");
    assert!(default.census == worked.census, "the per-pixel ray counts differ from the one-row render's");
    assert_eq!(default.stats.counts, worked.stats.counts);
}
