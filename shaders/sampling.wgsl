// Deterministic sample positions: the twin of src/sampling.rs, function for function (twin:
// `FIXED_ONE`, `lowbias32`, `pixel_seed`, `permute`, `jitter_hash`, `sample_fixed`, `sample_unit`).
// Only u32 arithmetic (wrapping multiply, xor, shifts, integer division), which WGSL defines
// exactly, so positions are bit-identical to the CPU reference's.
// Needs: nothing.

const FIXED_ONE: u32 = 16777216u; // 2^24: positions are fixed / 2^24 in [0, 1)

fn lowbias32(x_in: u32) -> u32 {
    var x = x_in;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

fn pixel_seed(px: u32, py: u32) -> u32 {
    return lowbias32(px ^ lowbias32(py ^ 0x9e3779b9u));
}

// Kensler's hashed permutation of 0..l (cycle-walking keeps the result below l).
fn permute(i_in: u32, l: u32, p: u32) -> u32 {
    var w = l - 1u;
    w |= w >> 1u;
    w |= w >> 2u;
    w |= w >> 4u;
    w |= w >> 8u;
    w |= w >> 16u;
    var i = i_in;
    loop {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16u;
        i ^= (i & w) >> 4u;
        i ^= p >> 8u;
        i *= 0x0929eb3fu;
        i ^= p >> 23u;
        i ^= (i & w) >> 1u;
        i *= 1u | (p >> 27u);
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11u;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2u;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2u;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5u;
        if i < l {
            break;
        }
    }
    return (i + p) % l;
}

fn jitter_hash(s: u32, p: u32, salt: u32) -> u32 {
    return lowbias32(s ^ lowbias32(p ^ salt));
}

// Sample s of `samples` in pixel (px, py) as 24-bit fixed point; (m, n) = grid(samples), which
// the host computes (src/sampling.rs `grid`) and passes in Settings.
fn sample_fixed(sampler: u32, samples: u32, m: u32, n: u32, s: u32, px: u32, py: u32) -> vec2<u32> {
    if samples == 1u {
        return vec2<u32>(FIXED_ONE / 2u, FIXED_ONE / 2u);
    }
    let col = s % m;
    let row = s / m;
    let p = pixel_seed(px, py);
    if sampler == 0u {
        let wx = FIXED_ONE / m;
        let wy = FIXED_ONE / n;
        return vec2<u32>(col * wx + wx / 2u, row * wy + wy / 2u);
    }
    if sampler == 1u {
        let wx = FIXED_ONE / m;
        let wy = FIXED_ONE / n;
        let jx = jitter_hash(s, p, 0xa399d265u) % wx;
        let jy = jitter_hash(s, p, 0x711ad6a5u) % wy;
        return vec2<u32>(col * wx + jx, row * wy + jy);
    }
    let sx = permute(col, m, p * 0xa511e9b3u);
    let sy = permute(row, n, p * 0x63d83595u);
    let w = FIXED_ONE / (m * n);
    let jx = jitter_hash(s, p, 0xa399d265u) % w;
    let jy = jitter_hash(s, p, 0x711ad6a5u) % w;
    return vec2<u32>((col * n + sy) * w + jx, (row * m + sx) * w + jy);
}

// Exact: 24-bit integers convert to f32 without rounding, and 2^-24 is a power of two.
fn sample_unit(sampler: u32, samples: u32, m: u32, n: u32, s: u32, px: u32, py: u32) -> vec2<f32> {
    return vec2<f32>(sample_fixed(sampler, samples, m, n, s, px, py)) * (1.0 / 16777216.0);
}
