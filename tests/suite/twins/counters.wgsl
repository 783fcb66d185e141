// Test entry points for the 64-bit ray counts: `add_count` and `add64` in shaders/render.wgsl
// (twin: u64 arithmetic, crate::stats::RayCounts), run by
// tests/suite/twins/counters.rs. Appended to shader::module_source(&["render.wgsl"]); `counters` is
// the kernel's binding 8.

@group(0) @binding(20) var<storage, read> twin_in: array<vec4<u32>>;
@group(0) @binding(21) var<storage, read_write> twin_out: array<vec2<u32>>;

// Case (own, lo, hi, shared): adds (lo, hi) to the counter whose low word is `own` and again to
// the one at `shared`, which every invocation adds to.
@compute @workgroup_size(64)
fn twin_add_count(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&twin_in) {
        return;
    }
    let c = twin_in[i];
    add_count(c.x, c.yz);
    add_count(c.w, c.yz);
}

// Case (lo, hi, k, x): add64 of x applied k times to (lo, hi).
@compute @workgroup_size(64)
fn twin_add64(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&twin_in) {
        return;
    }
    let c = twin_in[i];
    var v = c.xy;
    for (var k = 0u; k < c.z; k++) {
        v = add64(v, c.w);
    }
    twin_out[i] = v;
}
