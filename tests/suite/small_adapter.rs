//! Adapters smaller than the one the tests run on (`GpuContext::restricted`: the same device,
//! held to smaller limits and fewer features): a render either adapts and gives the same image
//! bit for bit, or fails with one error naming the limit. Storage bindings too small for the
//! scene are in tests/suite/gpu_errors.rs, an adapter without f64 in tests/suite/precision.rs.

use crate::common;

use std::sync::Arc;

use whitted::Timer;
use whitted::gpu::{GpuError, Renderer};

fn scene() -> whitted::Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/reflective_shapes.toml");
    let mut s = whitted::load_file(&path).unwrap();
    s.resize(48, 40);
    s
}

/// No timestamp queries: the render runs and says it has no GPU time, rather than reporting 0 ms.
/// At most two workgroups per dispatch dimension: the tiles shrink to fit and the image is the
/// same. Negative control for both: the full adapter's render has GPU time and fewer tiles.
#[test]
fn a_smaller_adapter_renders_the_same_image() {
    let Some(gpu) = common::gpu() else { return };
    let c = gpu.context();
    let s = scene();
    let full = common::on(gpu, &s).unwrap();
    assert_eq!(full.stats.timer, Timer::Timestamps, "the test adapter has timestamps ({})", c.adapter.name);

    let untimed = Renderer::with_tuning(Arc::new(c.restricted(c.limits.clone(), false, c.shader_f64)), *gpu.tuning());
    let r = common::on(&untimed, &s).unwrap();
    assert_eq!(r.stats.timer, Timer::Wall);
    assert!(r.film == full.film);

    let limits = wgpu::Limits { max_compute_workgroups_per_dimension: 2, ..c.limits.clone() };
    let narrow = Renderer::with_tuning(Arc::new(c.restricted(limits, c.timestamps, c.shader_f64)), *gpu.tuning());
    let r = common::on(&narrow, &s).unwrap();
    assert!(
        common::gpu_stats(&r).tiles > common::gpu_stats(&full).tiles,
        "{} tiles against {}",
        common::gpu_stats(&r).tiles,
        common::gpu_stats(&full).tiles
    );
    assert!(r.film == full.film, "smaller dispatches changed the image");
    assert_eq!(r.stats.counts, full.stats.counts);
}

/// A workgroup larger than the adapter runs (what `WHITTED_WORKGROUP` can ask for) is one error
/// naming the limit and the shape, before anything is built. Negative control: the same renderer
/// with the adapter's own limits renders.
#[test]
fn a_workgroup_beyond_the_adapter_is_a_clear_error() {
    let Some(gpu) = common::gpu() else { return };
    let c = gpu.context();
    let (x, y) = gpu.tuning().workgroup;
    let limits = wgpu::Limits { max_compute_invocations_per_workgroup: x * y - 1, ..c.limits.clone() };
    let small = Renderer::with_tuning(Arc::new(c.restricted(limits, c.timestamps, c.shader_f64)), *gpu.tuning());
    match common::on(&small, &scene()) {
        Err(e @ whitted::Error::Gpu(GpuError::WorkgroupTooLarge { .. })) => {
            let text = e.to_string();
            assert!(
                text.contains(&format!("cannot run a {x}x{y} workgroup"))
                    && text.contains(&format!("max_compute_invocations_per_workgroup is {}", x * y - 1))
                    && text.contains("WHITTED_WORKGROUP"),
                "{text}"
            );
        }
        other => panic!("expected WorkgroupTooLarge, got {:?}", other.map(|r| common::gpu_stats(&r).tiles)),
    }
    let wide = wgpu::Limits { max_compute_workgroup_size_x: x - 1, ..c.limits.clone() };
    let small = Renderer::with_tuning(Arc::new(c.restricted(wide, c.timestamps, c.shader_f64)), *gpu.tuning());
    let e = common::on(&small, &scene()).map(|r| common::gpu_stats(&r).tiles).unwrap_err();
    assert!(e.to_string().contains("max_compute_workgroup_size_x"), "{e}");
    let same =
        Renderer::with_tuning(Arc::new(c.restricted(c.limits.clone(), c.timestamps, c.shader_f64)), *gpu.tuning());
    common::on(&same, &scene()).unwrap();
}
