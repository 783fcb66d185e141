// Test entry point for `refraction` in shaders/shade.wgsl (twin: `refraction` in
// src/cpu/transmit.rs), run by tests/suite/twins/refraction.rs. Appended to
// shader::module_source(&["shade.wgsl"]); it reads no scene.

struct RefractionCase {
    wo: vec3<f32>,
    ior: f32,
    ns: vec3<f32>,
    _pad0: u32,
}

@group(0) @binding(20) var<storage, read> refraction_cases: array<RefractionCase>;
// One per case: the transmitted direction, and eta (negated at total internal reflection).
@group(0) @binding(21) var<storage, read_write> twin_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn twin_refraction(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&refraction_cases) {
        return;
    }
    let c = refraction_cases[i];
    let r = refraction(vec3<real>(c.wo), vec3<real>(c.ns), real(c.ior));
    twin_out[i] = vec4<f32>(vec3<f32>(r.wt), select(f32(r.eta), -f32(r.eta), r.tir));
}

// `fresnel` of each case, in `twin_out`'s x (the caller skips those past the critical angle).

@compute @workgroup_size(64)
fn twin_fresnel(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&refraction_cases) {
        return;
    }
    let c = refraction_cases[i];
    twin_out[i] = vec4<f32>(f32(fresnel(vec3<real>(c.wo), vec3<real>(c.ns), real(c.ior))), 0.0, 0.0, 0.0);
}
