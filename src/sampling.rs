//! Deterministic sample positions inside a pixel, from an integer hash of (pixel, sample index).
//!
//! GPU twin: `FIXED_ONE`, `lowbias32`, `pixel_seed`, `permute`, `jitter_hash`, `sample_fixed`,
//! `sample_unit` in shaders/sampling.wgsl, function for function, same names. Everything here is u32
//! arithmetic (wrapping multiply, xor, shifts, integer division), which WGSL defines exactly, and
//! the result is a 24-bit fixed-point fraction that converts to f32 and f64 without rounding, so
//! both back ends start every ray from bit-identical sample positions.
//!
//! The multi-jittered pattern is Kensler's correlated multi-jittered sampling ("Correlated
//! Multi-Jittered Sampling", Pixar tech memo 13-01, 2013): an m x n grid of cells in which every
//! row and column of the fine N = m*n grid holds one sample, with per-pixel permutations from a
//! hash instead of a stored shuffle table (Suffern's MultiJittered needs one per sample set).

use crate::scene::{MAX_SAMPLES, SamplerKind};

/// One in fixed point: positions are `fixed / 2^24` in [0, 1).
pub const FIXED_ONE: u32 = 1 << 24;

/// Chris Wellons' lowbias32 integer hash.
pub fn lowbias32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The per-pixel pattern seed all of a pixel's samples share.
pub fn pixel_seed(px: u32, py: u32) -> u32 {
    lowbias32(px ^ lowbias32(py ^ 0x9e37_79b9))
}

/// Kensler's hashed permutation of `0..l`: a bijection chosen by `p` (cycle-walking keeps the
/// result below `l`).
pub fn permute(mut i: u32, l: u32, p: u32) -> u32 {
    let mut w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | (p >> 27));
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < l {
            break;
        }
    }
    (i.wrapping_add(p)) % l
}

/// A hash of (sample, pattern, salt) for jitter inside a cell.
pub fn jitter_hash(s: u32, p: u32, salt: u32) -> u32 {
    lowbias32(s ^ lowbias32(p ^ salt))
}

/// The m x n grid for `samples` samples: m = floor(sqrt(N)) columns, n = ceil(N / m) rows.
pub fn grid(samples: u32) -> (u32, u32) {
    let mut m = (samples as f64).sqrt() as u32;
    while m * m > samples {
        m -= 1;
    }
    while (m + 1) * (m + 1) <= samples {
        m += 1;
    }
    (m, samples.div_ceil(m))
}

/// `Ok` if `samples` lies in 1..=`MAX_SAMPLES` and fills its sampling grid; else a message that
/// names the two nearest counts that do, for the loader (`render.samples`) and the command line
/// (`--samples`) to report.
///
/// The regular, jittered and multi-jittered samplers place sample `s` in cell `(s % m, s / m)` of
/// the `m x n` grid of `grid` (m = floor(sqrt N) columns, n = ceil(N / m) rows). Where
/// `m * n > N` the last cells stay empty, so part of every pixel is never sampled and the pixel's
/// mean is biased toward the rest. The grid is full exactly when m divides N: N = m^2, m (m + 1)
/// or m (m + 2), that is 1, 2, 3, 4, 6, 8, 9, 12, 15, 16, 20, 24, 25, ...
pub fn check_samples(samples: u32) -> Result<(), String> {
    if samples == 0 || i64::from(samples) > MAX_SAMPLES {
        return Err(format!("samples = {samples} must lie in 1..={MAX_SAMPLES}"));
    }
    if fills_grid(samples) {
        return Ok(());
    }
    let (m, n) = grid(samples);
    let empty = m * n - samples;
    let cells = if empty == 1 { "a cell".to_string() } else { format!("{empty} cells") };
    // 1 and MAX_SAMPLES (a square) fill their grids, so both searches end inside the range.
    let below = (1..samples).rev().find(|&k| fills_grid(k)).expect("1 fills its grid");
    let above = (samples + 1..).find(|&k| fills_grid(k)).expect("a square fills its grid");
    Err(format!(
        "samples = {samples} leaves {cells} of the {m}x{n} sampling grid empty, which biases every sampler; \
         use {below} or {above}"
    ))
}

fn fills_grid(samples: u32) -> bool {
    let (m, n) = grid(samples);
    m * n == samples
}

/// Sampler kind as the integer the kernel sees (`Settings.sampler` in `shaders/pack.wgsl`).
pub fn sampler_code(kind: SamplerKind) -> u32 {
    match kind {
        SamplerKind::Regular => 0,
        SamplerKind::Jittered => 1,
        SamplerKind::MultiJittered => 2,
    }
}

/// Sample `s` of `samples` in pixel (px, py), as 24-bit fixed-point (x, y); y grows downward.
pub fn sample_fixed(sampler: u32, samples: u32, s: u32, px: u32, py: u32) -> (u32, u32) {
    if samples == 1 {
        return (FIXED_ONE / 2, FIXED_ONE / 2);
    }
    let (m, n) = grid(samples);
    let (col, row) = (s % m, s / m);
    let p = pixel_seed(px, py);
    match sampler {
        0 => {
            let (wx, wy) = (FIXED_ONE / m, FIXED_ONE / n);
            (col * wx + wx / 2, row * wy + wy / 2)
        }
        1 => {
            let (wx, wy) = (FIXED_ONE / m, FIXED_ONE / n);
            let jx = jitter_hash(s, p, 0xa399_d265) % wx;
            let jy = jitter_hash(s, p, 0x711a_d6a5) % wy;
            (col * wx + jx, row * wy + jy)
        }
        _ => {
            // Cell (col, row) of the m x n grid; inside it, sub-cell sy of n across and sx of m
            // down, so each of the N fine columns and N fine rows gets one sample.
            let sx = permute(col, m, p.wrapping_mul(0xa511_e9b3));
            let sy = permute(row, n, p.wrapping_mul(0x63d8_3595));
            let w = FIXED_ONE / (m * n);
            let jx = jitter_hash(s, p, 0xa399_d265) % w;
            let jy = jitter_hash(s, p, 0x711a_d6a5) % w;
            ((col * n + sy) * w + jx, (row * m + sx) * w + jy)
        }
    }
}

/// The same position as fractions in [0, 1) (exact: 24-bit values fit f64 and f32).
pub fn sample_unit(sampler: u32, samples: u32, s: u32, px: u32, py: u32) -> (f64, f64) {
    let (x, y) = sample_fixed(sampler, samples, s, px, py);
    let k = 1.0 / FIXED_ONE as f64;
    (x as f64 * k, y as f64 * k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_sample_is_the_pixel_centre() {
        for sampler in 0..3 {
            assert_eq!(sample_unit(sampler, 1, 0, 7, 9), (0.5, 0.5));
        }
    }

    #[test]
    fn grid_covers_the_samples() {
        for n in 1..300 {
            let (a, b) = grid(n);
            assert!(a * b >= n && a * (b - 1) < n && a <= b, "{n}: {a}x{b}");
        }
        assert_eq!(grid(16), (4, 4));
        assert_eq!(grid(2), (1, 2));
    }

    #[test]
    fn permute_is_a_bijection() {
        for l in [1, 2, 3, 5, 8, 13, 64] {
            for p in [0u32, 1, 0xdead_beef, 12345] {
                let mut seen = vec![false; l as usize];
                for i in 0..l {
                    let j = permute(i, l, p) as usize;
                    assert!(!seen[j], "l={l} p={p}: {j} twice");
                    seen[j] = true;
                }
            }
        }
    }

    /// Strata are measured in fixed point: with N not a power of two a cell is
    /// `floor(2^24 / N)` units wide, so the last few 2^-24 of the pixel are never sampled.
    #[test]
    fn positions_lie_in_their_pixel_and_strata() {
        for sampler in 0..3 {
            for samples in [1u32, 2, 4, 5, 9, 16, 25] {
                let (m, n) = grid(samples);
                for (px, py) in [(0, 0), (3, 17), (511, 511)] {
                    let fine = FIXED_ONE / (m * n);
                    let mut fine_cols = vec![0; (m * n) as usize];
                    let mut fine_rows = vec![0; (m * n) as usize];
                    for s in 0..samples {
                        let (x, y) = sample_fixed(sampler, samples, s, px, py);
                        assert!(x < FIXED_ONE && y < FIXED_ONE);
                        if samples == 1 {
                            continue;
                        }
                        // Coarse stratum: cell (s % m, s / m) of the m x n grid.
                        let (cw, ch) = if sampler == 2 { (fine * n, fine * m) } else { (FIXED_ONE / m, FIXED_ONE / n) };
                        assert_eq!(x / cw, s % m, "sampler {sampler} N {samples} s {s}");
                        assert_eq!(y / ch, s / m, "sampler {sampler} N {samples} s {s}");
                        fine_cols[(x / fine) as usize] += 1;
                        fine_rows[(y / fine) as usize] += 1;
                    }
                    if sampler == 2 && samples == m * n && samples > 1 {
                        // Multi-jittered: exactly one sample in each fine column and row.
                        assert!(fine_cols.iter().all(|&c| c == 1), "{fine_cols:?}");
                        assert!(fine_rows.iter().all(|&c| c == 1), "{fine_rows:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn positions_are_identical_on_every_call_and_differ_between_pixels() {
        let a: Vec<_> = (0..16).map(|s| sample_fixed(2, 16, s, 10, 20)).collect();
        let b: Vec<_> = (0..16).map(|s| sample_fixed(2, 16, s, 10, 20)).collect();
        let c: Vec<_> = (0..16).map(|s| sample_fixed(2, 16, s, 11, 20)).collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
