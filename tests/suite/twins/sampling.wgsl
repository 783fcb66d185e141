// Test entry points for shaders/sampling.wgsl (twin: src/sampling.rs), run by
// tests/suite/twins/sampling.rs. Appended to shader::module_source(&["sampling.wgsl"]). Every case is
// one invocation.

@group(0) @binding(20) var<storage, read> twin_in: array<vec4<u32>>;
@group(0) @binding(21) var<storage, read_write> twin_out: array<vec4<u32>>;

// Case (x, y, z, _): (lowbias32(x), pixel_seed(x, y), jitter_hash(x, y, z), 0).
@compute @workgroup_size(64)
fn twin_hashes(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&twin_in) {
        return;
    }
    let c = twin_in[i];
    twin_out[i] = vec4<u32>(lowbias32(c.x), pixel_seed(c.x, c.y), jitter_hash(c.x, c.y, c.z), 0u);
}

// Case (i, l, p, _), i < l: (permute(i, l, p), 0, 0, 0).
@compute @workgroup_size(64)
fn twin_permute(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&twin_in) {
        return;
    }
    let c = twin_in[i];
    twin_out[i] = vec4<u32>(permute(c.x, c.y, c.z), 0u, 0u, 0u);
}

// Case k is two words: (sampler, samples, m, n) and (s, px, py, _); the result is
// sample_fixed's (x, y) and sample_unit's (x, y) as bits.
@compute @workgroup_size(64)
fn twin_samples(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&twin_in) / 2u {
        return;
    }
    let a = twin_in[2u * i];
    let b = twin_in[2u * i + 1u];
    let fixed = sample_fixed(a.x, a.y, a.z, a.w, b.x, b.y, b.z);
    let unit = sample_unit(a.x, a.y, a.z, a.w, b.x, b.y, b.z);
    twin_out[i] = vec4<u32>(fixed, bitcast<vec2<u32>>(unit));
}
