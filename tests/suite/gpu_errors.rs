//! What the GPU back end says when it cannot run: an adapter that is too small for a render.
//! (A WGPU_ADAPTER_NAME that matches nothing changes the environment, so `cli::render` runs it
//! in a child process.)

use crate::common;

use whitted::gpu::tiles::{COUNTER_STRIDE, TilePlan};
use whitted::gpu::{GpuError, pack::pack};

#[test]
fn gpu_errors_name_the_limit_or_the_adapter() {
    let Some(gpu) = common::gpu() else { return };
    let ctx = gpu.context();
    let text = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.m]\ntype = \"matte\"\n\
                [[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n";
    let s = whitted::scene::load_str(text, std::path::Path::new("tiny.toml")).unwrap();
    let packed = pack(&s);
    let plan = gpu.tile_plan(&s);
    gpu.check_limits(&packed, &plan).unwrap();
    // One tile more than the counters buffer may hold (COUNTER_STRIDE words of 4 bytes a tile):
    // the error names the buffer, the limit and the adapter. Control: exactly as many as fit pass.
    let fit = (ctx.limits.max_storage_buffer_binding_size / (COUNTER_STRIDE * 4)) as u32;
    let tiles = |n: u32| TilePlan { height: n, tiles_x: 1, tiles_y: n, side: 1, ..plan };
    gpu.check_limits(&packed, &tiles(fit)).unwrap();
    match gpu.check_limits(&packed, &tiles(fit + 1)) {
        Err(e @ GpuError::TooSmall { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("the counters buffer (max_storage_buffer_binding_size)")
                    && msg.contains(&ctx.adapter.name),
                "{msg}"
            );
        }
        other => panic!("expected TooSmall, got {other:?}"),
    }
    // A scene larger than one storage binding: the error names the buffer, the limit, and the
    // scene's size in bytes, before anything is uploaded. 300 triangles of 64 bytes each against
    // a 16 KiB binding.
    let mut big = s.clone();
    big.resize(8, 8);
    for i in 0..300 {
        let x = i as f64;
        let v = [glam::DVec3::new(x, 0.0, 0.0), glam::DVec3::new(x + 0.5, 0.0, 0.0), glam::DVec3::new(x, 0.5, 0.0)];
        big.triangles.push(whitted::scene::Triangle { v, normals: None, material: 0, casts_shadows: true });
    }
    let small = wgpu::Limits { max_storage_buffer_binding_size: 16 << 10, ..ctx.limits.clone() };
    let big_packed = pack(&big);
    let big_plan = gpu.tile_plan(&big);
    let e = whitted::gpu::tiles::check_limits("a small adapter", &small, &big_packed, &big_plan).unwrap_err();
    let msg = e.to_string();
    let needed = (300 * size_of::<whitted::gpu::pack::GpuTriangle>()).to_string();
    assert!(
        msg.contains("the triangle buffer (max_storage_buffer_binding_size)")
            && msg.contains(&format!("{needed} bytes"))
            && msg.contains("16384 bytes"),
        "{msg}"
    );
    // Negative control: the same scene fits the real adapter's binding.
    gpu.check_limits(&big_packed, &big_plan).unwrap();
}
