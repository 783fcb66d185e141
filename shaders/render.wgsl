// The kernel's entry point: one invocation per pixel column and ROWS_PER_INVOCATION rows, every
// sample of each pixel, the film and the ray counters. CPU twin: `render_bands` in
// src/cpu/render.rs. Host side: src/gpu/render.rs (tiles, dispatch, readback).
// Needs: sampling.wgsl, shade.wgsl.

// One sample per pixel: the host sets it so the sample loop and the sampler vanish. The general
// kernel computes the same centre through sample_unit.
override ONE_SAMPLE: bool = false;

// The film: the rows of this tile's band of the window (src/gpu/render.rs reads each band back
// before the next is rendered into the same buffer), each `settings.film_row` texels long, padded
// to 256 bytes as a readback copy needs. A storage
// buffer rather than a storage texture, because lavapipe's textureStore costs far more than a
// buffer store (docs/lavapipe.md).
@group(0) @binding(7) var<storage, read_write> film: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> counters: array<atomic<u32>>;

// Non-finite without comparing x != x (which finite-math compilers may fold to false): the
// exponent bits are all ones exactly for inf and NaN.
fn is_nonfinite(v: vec3<f32>) -> bool {
    let e = bitcast<vec3<u32>>(v) & vec3<u32>(0x7f800000u);
    return any(e == vec3<u32>(0x7f800000u));
}

// One invocation's ray counts. Reflected and shadow rays and saved bounces are 64-bit, as (low,
// high) words: an invocation renders ROWS_PER_INVOCATION pixels of up to 4096 samples, each with
// up to 1000 bounces and a shadow ray per light at each, which can pass 2^32. Eye rays, eye
// hits, non-finite samples, bail-outs and cut paths number at most ROWS_PER_INVOCATION x 4096
// (cut branches and dropped ones, with transmission, at most 1001 times that); refracted rays
// are 64-bit like reflected ones; `deepest` is the largest of its paths' depths.
struct Totals {
    eye: u32,
    eye_hits: u32,
    reflected: vec2<u32>,
    shadow: vec2<u32>,
    nonfinite: u32,
    bailouts: u32,
    saved: vec2<u32>,
    deepest: u32,
    cut: u32,
    refracted: vec2<u32>,
    dropped: u32,
}

// The 64-bit count `a` (low, high) plus `b`.
fn add64(a: vec2<u32>, b: u32) -> vec2<u32> {
    let lo = a.x + b;
    return vec2<u32>(lo, a.y + select(0u, 1u, lo < b));
}

// One pixel, this dispatch's samples of it; the ray counts add up in `totals`.
fn render_pixel(px: u32, py: u32, totals: ptr<function, Totals>) {
    // Tiles at the window's right and bottom edges cut workgroups short.
    if px >= settings.window_x1 || py >= settings.window_y1 {
        return;
    }
    var pixel = Counts(0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
    var sum = vec3<f32>(0.0);
    let samples = select(settings.samples, 1u, ONE_SAMPLE);
    // Samples begin..end of `samples`: a render with more than an invocation may trace in one
    // dispatch (src/gpu/tuning.rs `Tuning::samples_per_invocation`) takes several passes. A pass
    // after the first picks up the f32 sum and the census the last one stored, and adds its
    // samples to them in the same order, so the sum is the one-pass sum bit for bit; the
    // census' fields are counts modulo 2^6, 2^8 and 2^10, which the wrapping sums continue.
    let begin = select(settings.sample_begin, 0u, ONE_SAMPLE);
    let end = select(settings.sample_end, 1u, ONE_SAMPLE);
    let texel = (py - settings.tile_y) * settings.film_row + px - settings.window_x0;
    if begin != 0u {
        let carried = film[texel];
        sum = carried.xyz;
        let census = u32(carried.w);
        pixel.eye_hits = census & 63u;
        pixel.reflected = (census >> 6u) & 255u;
        pixel.shadow = census >> 14u;
    }
    var s = begin;
    loop {
        // One sample is the pixel centre, exactly what sample_unit returns for it.
        var uv = vec2<f32>(0.5);
        if !ONE_SAMPLE {
            uv = sample_unit(settings.sampler, settings.samples, settings.grid_m, settings.grid_n, s, px, py);
        }
        var counts = Counts(0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
        let l = trace(primary_ray(settings, px, py, uv.x, uv.y), &counts);
        if is_nonfinite(l) {
            (*totals).nonfinite += 1u;
        } else {
            sum += l;
        }
        (*totals).eye_hits += counts.eye_hits;
        (*totals).reflected = add64((*totals).reflected, counts.reflected);
        (*totals).shadow = add64((*totals).shadow, counts.shadow);
        if HAS_TRANSMISSION && settings.transmits != 0u {
            (*totals).deepest = max((*totals).deepest, counts.deepest);
            (*totals).refracted = add64((*totals).refracted, counts.refracted);
            (*totals).dropped += counts.dropped;
        } else if HAS_REFLECTION {
            (*totals).deepest = max((*totals).deepest, counts.reflected);
        }
        if HAS_BAILOUT {
            (*totals).bailouts += counts.bailouts;
            (*totals).saved = add64((*totals).saved, counts.saved);
        }
        if HAS_MIRRORS || HAS_TRANSMISSION {
            (*totals).cut += counts.cut;
        }
        // Wrapping sums, exact modulo 2^32, more than `pixel_census` keeps.
        pixel.eye_hits += counts.eye_hits;
        pixel.reflected += counts.reflected;
        pixel.shadow += counts.shadow;
        // At the end of the body, as for the row loop in `render`.
        s++;
        if s >= end {
            break;
        }
    }
    (*totals).eye += end - begin;
    let census = pixel_census(pixel.eye_hits, pixel.reflected, pixel.shadow);
    // The mean once the last pass is in; until then the running sum.
    film[texel] = vec4<f32>(select(sum, sum / f32(samples), end == samples), census);
}

// The pixel's own ray counts, in the film's alpha channel: its eye hits, reflected rays and
// shadow rays modulo 2^6, 2^8 and 2^10, packed into an integer below 2^24, which f32 holds
// exactly. Twin: `pixel_census` in src/stats.rs. tests/suite/parity.rs compares them pixel by pixel
// with the CPU reference's, so a count that differs is found where it differs, and the totals' difference
// is accounted for by the pixels whose paths legitimately part ways.
fn pixel_census(eye_hits: u32, reflected: u32, shadow: u32) -> f32 {
    return f32((eye_hits & 63u) | ((reflected & 255u) << 6u) | ((shadow & 1023u) << 14u));
}

// Workgroup shape, set by the host (src/gpu/tuning.rs `Tuning::workgroup`).
override WG_X: u32 = 8u;
override WG_Y: u32 = 8u;
// Image rows per invocation (src/gpu/tuning.rs `Tuning::rows_per_invocation`): several on CPU
// adapters, which pay the prologue and the counter atomics below once per invocation
// (docs/lavapipe.md, item 4). Invocation (x, y) renders rows y * ROWS_PER_INVOCATION + k of
// column x.
override ROWS_PER_INVOCATION: u32 = 1u;

@compute @workgroup_size(WG_X, WG_Y, 1)
fn render(@builtin(global_invocation_id) gid: vec3<u32>) {
    // At the top level, outside all control flow (see `settings` above).
    settings = settings_ubo;
    if IN_REGISTERS {
        reg_copy_scene();
    }
    var totals = Totals(0u, 0u, vec2<u32>(0u), vec2<u32>(0u), 0u, 0u, vec2<u32>(0u), 0u, 0u, vec2<u32>(0u), 0u);
    let px = settings.tile_x + gid.x;
    // The loop tests its condition at the end of its body: lavapipe does not branch around
    // masked-off code, so a loop that fails its test at the top (a `for`, or `break if` in a
    // `continuing` block, which naga and Mesa move to the top) runs its whole body once more
    // with every lane off (docs/lavapipe.md, item 3).
    var row = 0u;
    loop {
        render_pixel(px, settings.tile_y + gid.y * ROWS_PER_INVOCATION + row, &totals);
        row++;
        if row >= ROWS_PER_INVOCATION {
            break;
        }
    }
    // One global atomic add per counter and invocation, not a workgroup reduction: on lavapipe
    // the reduction's workgroup atomics and barrier cost more (docs/lavapipe.md), and GPU
    // compilers aggregate same-address atomics across a subgroup themselves.
    let base = settings.tile_index * COUNTER_STRIDE;
    add_count(base + C_EYE, vec2<u32>(totals.eye, 0u));
    add_count(base + C_EYE_HITS, vec2<u32>(totals.eye_hits, 0u));
    add_count(base + C_REFLECTED, totals.reflected);
    add_count(base + C_SHADOW, totals.shadow);
    add_count(base + C_NONFINITE, vec2<u32>(totals.nonfinite, 0u));
    add_count(base + C_BAILOUTS, vec2<u32>(totals.bailouts, 0u));
    add_count(base + C_SAVED, totals.saved);
    add_count(base + C_CUT, vec2<u32>(totals.cut, 0u));
    if HAS_TRANSMISSION {
        add_count(base + C_REFRACTED, totals.refracted);
        add_count(base + C_DROPPED, vec2<u32>(totals.dropped, 0u));
    }
    if totals.deepest != 0u {
        atomicMax(&counters[base + C_DEEPEST], totals.deepest);
    }
    // lanes: lanes_flush();
}

// Adds the 64-bit count `v` (low, high) to the counter whose low word is `counters[word]` and
// high word the next: WGSL has no 64-bit atomics, so the carry out of the low word is detected
// from the value the atomic add returns (the sum wrapped exactly when it is below that value).
// Zero adds nothing and costs no atomic.
fn add_count(word: u32, v: vec2<u32>) {
    if (v.x | v.y) == 0u {
        return;
    }
    let old = atomicAdd(&counters[word], v.x);
    let high = v.y + select(0u, 1u, old + v.x < old);
    if high != 0u {
        atomicAdd(&counters[word + 1u], high);
    }
}
