// Test entry point for primary_ray in shaders/camera.wgsl (twin: src/camera.rs), run by
// tests/suite/twins/camera.rs. Appended to shader::module_source(&["camera.wgsl"]).

struct CameraCase {
    cam: Settings,
    px: u32,
    py: u32,
    sx: f32,
    sy: f32,
}

@group(0) @binding(20) var<storage, read> camera_cases: array<CameraCase>;
// Two per case: the ray's origin and its direction (w = 0).
@group(0) @binding(21) var<storage, read_write> twin_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn twin_primary_ray(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&camera_cases) {
        return;
    }
    let c = camera_cases[i];
    let ray = primary_ray(c.cam, c.px, c.py, c.sx, c.sy);
    twin_out[2u * i] = vec4<f32>(ray.o, 0.0);
    twin_out[2u * i + 1u] = vec4<f32>(ray.d, 0.0);
}
