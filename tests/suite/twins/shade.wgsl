// Test entry point for `direct` (and through it `light_term`) in shaders/shade.wgsl (twin:
// `direct` in src/cpu/shade.rs), run by tests/suite/twins/shade.rs. Appended to
// shader::module_source(&["shade.wgsl"]); the scene is bound where the kernel binds it
// (scene.wgsl), as src/gpu/pack.rs packs it, every override at its default (the general kernel).

// One hit record as `hit_record` would give it, the direction back along the ray and the
// shading normal turned toward it (what `trace` passes to `direct`).
struct ShadeCase {
    p: vec3<f32>,
    err: f32,
    ng: vec3<f32>,
    material: u32,
    ns: vec3<f32>,
    t: f32,
    wo: vec3<f32>,
    _pad0: u32,
    n: vec3<f32>,
    _pad1: u32,
}

struct ShadeOut {
    l: vec3<f32>,
    shadow_rays: u32,   // the low word of the 64-bit shadow count
}

@group(0) @binding(20) var<storage, read> shade_cases: array<ShadeCase>;
@group(0) @binding(21) var<storage, read_write> shade_out: array<ShadeOut>;

@compute @workgroup_size(64)
fn twin_direct(@builtin(global_invocation_id) gid: vec3<u32>) {
    // At the top level, as `render` does.
    settings = settings_ubo;
    let i = gid.x;
    if i >= arrayLength(&shade_cases) {
        return;
    }
    let c = shade_cases[i];
    let h = Hit(c.t, c.p, c.ng, c.ns, c.err, c.material);
    var counts = Counts(0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
    let l = direct(Surface(h, c.wo, c.n, get_material(c.material)), &counts);
    shade_out[i] = ShadeOut(l, counts.shadow);
}
