//! The f64 kernel (`scene::Precision::F64`, shaders/precision.wgsl): parity with the CPU
//! reference on every scene, agreement with the f32 kernel, closer agreement with the reference
//! than the f32 kernel where f32 runs out of digits (a small object far from the eye), and the
//! error an adapter without f64 shaders gives.
//!
//! naga validates the f64 kernel without a GPU in tests/suite/shaders.rs.

use crate::common;

use std::path::Path;
use std::sync::Arc;

use common::*;
use whitted::compare::{Criteria, compare, linear_error};
use whitted::gpu::{GpuError, Renderer};
use whitted::parity;
use whitted::scene::{self, Precision, Scene};

/// The shared renderer when its adapter runs f64 shaders. An adapter without them skips these
/// tests (`common::skip`: under CI=true only where .ci/run declared it; lavapipe has them).
fn f64_gpu() -> Option<&'static Renderer> {
    let gpu = gpu()?;
    if gpu.context().shader_f64 {
        return Some(gpu);
    }
    let adapter = &gpu.context().adapter.name;
    common::skip(common::Reason::NoF64, "the f64 kernel's GPU half", &format!("{adapter} has no SHADER_F64"));
    None
}

fn in_f64(mut s: Scene) -> Scene {
    s.render.precision = Precision::F64;
    s
}

/// Every scene in scenes/, in f64, through the parity check `whitted parity --precision f64`
/// runs (64 px high, one sample), and against the f32 kernel's image under the parity
/// tolerance and the same sensitivity mask.
#[test]
fn f64_kernel_passes_parity_and_agrees_with_f32_on_every_scene() {
    let Some(gpu) = f64_gpu() else { return };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut failures = Vec::new();
    for path in scene::scene_files(&dir).unwrap() {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let mut s = scene::load_file(&path).unwrap();
        s.resize(s.width_for_height(64), 64);
        s.render.samples = 1;
        let f32_film = common::on(gpu, &s).unwrap().film;
        let s = in_f64(s);
        let r = common::on(gpu, &s).unwrap();
        assert_eq!(
            common::gpu_stats(&r).variant.precision,
            Precision::F64,
            "{stem}: the f64 render ran {:?}",
            common::gpu_stats(&r).variant.precision
        );
        match parity::check(gpu, &format!("{stem}-f64"), &s, parity::max_masked_for(&stem), Some(&failure_dir())) {
            Ok(report) => eprintln!("{report}"),
            Err(e) => failures.push(e),
        }
        let mask = whitted::cpu::sensitivity_masks(&s, parity::MASK_DELTA, 1.0 / 255.0, parity::COUNT_MARGIN).image;
        let criteria = Criteria::default();
        let c = compare(&f32_film, &r.film, Some(&mask), s.render.tonemap, &criteria.tolerance);
        if !c.passes(&criteria) {
            failures.push(format!("{stem}: f64 against f32: {c}"));
        }
    }
    assert!(failures.is_empty(), "{} scene(s) failed parity in f64:\n{}", failures.len(), failures.join("\n"));
}

/// benches/scenes/far_from_the_eye.toml: a Phong sphere of radius 1 seen through a narrow
/// pinhole from 2^16 away, over a plane that catches its shadow, every coordinate exact in f32
/// (its header says why f32 falls short there).
fn small_sphere_far_away(size: u32) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/far_from_the_eye.toml");
    let mut s = scene::load_file(&path).unwrap();
    s.resize(size, size);
    s
}

/// On a scene far from the eye the f64 kernel agrees with the CPU reference at least as closely
/// as the f32 kernel does, by RMSE and by max error; here markedly more closely. The scene does
/// tell f32 from f64: the f32 kernel misses parity with the reference there (shadow edges and
/// silhouettes move), while the f64 kernel passes it.
#[test]
fn f64_kernel_is_closer_to_the_reference_far_from_the_eye() {
    let Some(gpu) = f64_gpu() else { return };
    let s32 = small_sphere_far_away(96);
    let s64 = in_f64(s32.clone());
    let (reference, _) = crate::common::cpu(&s32);
    let f32_film = common::on(gpu, &s32).unwrap().film;
    let f64_film = common::on(gpu, &s64).unwrap().film;
    let e32 = linear_error(&reference, &f32_film);
    let e64 = linear_error(&reference, &f64_film);
    eprintln!("far from the eye, against the CPU reference: f32 {e32:?}\nf64 {e64:?}");

    assert!(e64.rmse <= e32.rmse && e64.max_abs <= e32.max_abs, "f64 {e64:?} is no closer than f32 {e32:?}");
    assert!(e32.rmse > 100.0 * e64.rmse, "f32 rmse {} is not well above f64's {}", e32.rmse, e64.rmse);
    let criteria = Criteria::default();
    let tol = &criteria.tolerance;
    let c64 = compare(&reference, &f64_film, None, s32.render.tonemap, tol);
    assert!(c64.passes(&criteria), "f64 against the reference, unmasked: {c64}");
    let c32 = compare(&reference, &f32_film, None, s32.render.tonemap, tol);
    assert!(!c32.passes(&criteria), "f32 passed unmasked parity far from the eye, so the scene tests nothing: {c32}");
}

/// On an adapter without f64 shaders an f64 render is one clear error naming the adapter, before
/// anything is built or uploaded.
#[test]
fn f64_without_shader_f64_is_a_clear_error() {
    let Some(gpu) = gpu() else { return };
    let c = gpu.context();
    let without = c.restricted(c.limits.clone(), c.timestamps, false);
    let renderer = Renderer::with_tuning(Arc::new(without), *gpu.tuning());
    let s = in_f64(small_sphere_far_away(8));
    match common::on(&renderer, &s) {
        Err(e @ whitted::Error::Gpu(GpuError::NoF64 { .. })) => {
            let text = e.to_string();
            assert!(text.contains(&c.adapter.name) && text.contains("f64"), "{text}");
        }
        other => {
            panic!("an f64 render without SHADER_F64 gave {:?}", other.map(|r| common::gpu_stats(&r).variant.clone()))
        }
    }
    // The same renderer still renders in f32.
    common::on(&renderer, &small_sphere_far_away(8)).unwrap();
}
