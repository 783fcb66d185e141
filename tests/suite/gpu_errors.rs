//! What the GPU back end says when it cannot run: an adapter that is too small for a render.
//! (A WGPU_ADAPTER_NAME that matches nothing changes the environment, so `cli::render` runs it
//! in a child process.)

use crate::common;

use whitted::gpu::{GpuError, pack::pack, tiles::TilePlan};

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
    // More tiles than the counters buffer may hold: the error names the limit and both numbers.
    let rows = (ctx.limits.max_storage_buffer_binding_size / 40 + 1) as u32;
    let many = TilePlan { height: rows, tiles_x: 1, tiles_y: rows, side: 1, ..plan };
    match gpu.check_limits(&packed, &many) {
        Err(e @ GpuError::TooSmall { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("max_storage_buffer_binding_size") && msg.contains(&ctx.adapter.name), "{msg}");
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
