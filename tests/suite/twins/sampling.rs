//! Sample positions, bit for bit: shaders/sampling.wgsl against src/sampling.rs, through
//! tests/suite/twins/sampling.wgsl.

use whitted::sampling;

use crate::common::{self, Rng};
use crate::twins::harness::{module, must_fail, run_cases, variant};

pub(crate) const SAMPLING: &str = include_str!("sampling.wgsl");

/// Pixels: the corners of the largest image, powers of two and beyond (the seed hashes any u32),
/// and random ones, small and full-range.
fn sample_pixels(rng: &mut Rng) -> Vec<(u32, u32)> {
    let mut p = vec![
        (0, 0),
        (1, 0),
        (0, 1),
        (7, 9),
        (16383, 16383),
        (16383, 0),
        (65535, 65535),
        (1 << 31, 12345),
        (12345, (1 << 31) - 1),
        (u32::MAX, u32::MAX),
        (u32::MAX, 0),
    ];
    for _ in 0..40 {
        p.push(((rng.next_u64() % 16384) as u32, (rng.next_u64() % 16384) as u32));
        p.push((rng.next_u64() as u32, (rng.next_u64() >> 32) as u32));
    }
    p
}

/// Every sample of every count in `counts` for each pixel and sampler: (sampler, samples, m, n)
/// and (s, px, py, 0), m x n = grid(samples) as the host packs it.
fn sample_cases() -> Vec<[u32; 8]> {
    let mut rng = Rng(11);
    let pixels = sample_pixels(&mut rng);
    // Square, full non-square grids (2 = 1x2, 3 = 1x3, 6 = 2x3, 12 = 3x4) and grids with an
    // unfilled last row (5, 7).
    let counts = [1u32, 2, 3, 4, 5, 6, 7, 12, 16, 64];
    let mut cases = Vec::new();
    for sampler in 0..3 {
        for (k, &(px, py)) in pixels.iter().enumerate() {
            let mut these = counts.to_vec();
            if k < 3 {
                these.push(4096); // the most a scene may ask for, in a few pixels
            }
            for samples in these {
                let (m, n) = sampling::grid(samples);
                for s in 0..samples {
                    cases.push([sampler, samples, m, n, s, px, py, 0]);
                }
            }
        }
    }
    cases
}

/// The shader's (sample_fixed, sample_unit bits) against src/sampling.rs, bit for bit.
fn check_samples(cases: &[[u32; 8]], out: &[[u32; 4]]) -> Result<String, String> {
    assert_eq!(cases.len(), out.len());
    let mut bad = 0;
    let mut first = None;
    for (c, o) in cases.iter().zip(out) {
        let [sampler, samples, _, _, s, px, py, _] = *c;
        let fixed = sampling::sample_fixed(sampler, samples, s, px, py);
        let unit = sampling::sample_unit(sampler, samples, s, px, py);
        let want = [fixed.0, fixed.1, (unit.0 as f32).to_bits(), (unit.1 as f32).to_bits()];
        if *o != want {
            bad += 1;
            first.get_or_insert_with(|| {
                format!(
                    "sampler {sampler}, {samples} samples, s {s}, pixel ({px}, {py}): shader {o:x?}, twin {want:x?}"
                )
            });
        }
    }
    match first {
        None => Ok(format!("{} sample positions identical", cases.len())),
        Some(f) => Err(format!("{bad} of {} sample positions differ; first: {f}", cases.len())),
    }
}

fn gpu_samples(source: &str, cases: &[[u32; 8]]) -> Vec<[u32; 4]> {
    run_cases(source, "twin_samples", &[], bytemuck::cast_slice(cases), cases.len())
}

#[test]
fn sample_fixed_and_sample_unit_bit_for_bit() {
    if common::gpu().is_none() {
        return;
    }
    let cases = sample_cases();
    let source = module(&["sampling.wgsl"], SAMPLING);
    match check_samples(&cases, &gpu_samples(&source, &cases)) {
        Ok(summary) => eprintln!("sample_fixed/sample_unit: {summary}"),
        Err(e) => panic!("sample_fixed/sample_unit (shaders/sampling.wgsl) drifted from src/sampling.rs: {e}"),
    }
    // Negative control: one of the jitter salts changed by one bit.
    let changed = variant(&source, "jitter_hash(s, p, 0x711ad6a5u) % w;", "jitter_hash(s, p, 0x711ad6a4u) % w;");
    must_fail(check_samples(&cases, &gpu_samples(&changed, &cases)), "a jitter salt changed by one bit");
}

/// (x, y, z): edge values, then random words.
fn hash_cases() -> Vec<[u32; 4]> {
    let mut rng = Rng(12);
    let mut cases: Vec<[u32; 4]> =
        [0, 1, 2, 0x7fff_ffff, 0x8000_0000, 0x9e37_79b9, u32::MAX].iter().map(|&x| [x, x ^ 1, !x, 0]).collect();
    for _ in 0..20_000 {
        let w = rng.next_u64();
        cases.push([w as u32, (w >> 32) as u32, rng.next_u64() as u32, 0]);
    }
    cases
}

fn check_hashes(cases: &[[u32; 4]], out: &[[u32; 4]]) -> Result<String, String> {
    for (c, o) in cases.iter().zip(out) {
        let want =
            [sampling::lowbias32(c[0]), sampling::pixel_seed(c[0], c[1]), sampling::jitter_hash(c[0], c[1], c[2]), 0];
        if *o != want {
            return Err(format!(
                "input {c:x?}: shader (lowbias32, pixel_seed, jitter_hash) {:x?}, twin {:x?}",
                &o[..3],
                &want[..3]
            ));
        }
    }
    Ok(format!("{} inputs identical", cases.len()))
}

#[test]
fn lowbias32_pixel_seed_and_jitter_hash_bit_for_bit() {
    if common::gpu().is_none() {
        return;
    }
    let cases = hash_cases();
    let source = module(&["sampling.wgsl"], SAMPLING);
    let gpu = |s: &str| run_cases::<[u32; 4]>(s, "twin_hashes", &[], bytemuck::cast_slice(&cases), cases.len());
    match check_hashes(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("lowbias32/pixel_seed/jitter_hash: {summary}"),
        Err(e) => panic!("the hashes in shaders/sampling.wgsl drifted from src/sampling.rs: {e}"),
    }
    // Negative control: lowbias32's second multiplier changed in its last bit.
    let changed = variant(&source, "x *= 0x846ca68bu;", "x *= 0x846ca68au;");
    must_fail(check_hashes(&cases, &gpu(&changed)), "lowbias32 multiplier changed by one bit");
}

/// (i, l, p): lengths from 1 (where the permutation is trivial) through the grid sizes a
/// sampler uses to large ones, every index of the small ones.
fn permute_cases() -> Vec<[u32; 4]> {
    let mut rng = Rng(13);
    let mut cases = Vec::new();
    let seeds = [0u32, 1, 0xdead_beef, u32::MAX, 0x8000_0000];
    for l in [1u32, 2, 3, 4, 5, 6, 7, 8, 12, 16, 63, 64, 65] {
        for &p in &seeds {
            for i in 0..l {
                cases.push([i, l, p, 0]);
            }
        }
        for _ in 0..50 {
            let p = rng.next_u64() as u32;
            for i in 0..l {
                cases.push([i, l, p, 0]);
            }
        }
    }
    for l in [4096u32, 65_536, 1 << 20, 1_000_003, 1 << 31, u32::MAX] {
        for _ in 0..500 {
            cases.push([(rng.next_u64() % l as u64) as u32, l, rng.next_u64() as u32, 0]);
        }
    }
    cases
}

fn check_permute(cases: &[[u32; 4]], out: &[[u32; 4]]) -> Result<String, String> {
    for (c, o) in cases.iter().zip(out) {
        let want = sampling::permute(c[0], c[1], c[2]);
        if o[0] != want {
            return Err(format!("permute({}, {}, {:#x}): shader {}, twin {want}", c[0], c[1], c[2], o[0]));
        }
    }
    Ok(format!("{} permutations identical", cases.len()))
}

#[test]
fn permute_bit_for_bit() {
    if common::gpu().is_none() {
        return;
    }
    let cases = permute_cases();
    let source = module(&["sampling.wgsl"], SAMPLING);
    let gpu = |s: &str| run_cases::<[u32; 4]>(s, "twin_permute", &[], bytemuck::cast_slice(&cases), cases.len());
    match check_permute(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("permute: {summary}"),
        Err(e) => panic!("permute (shaders/sampling.wgsl) drifted from src/sampling.rs: {e}"),
    }
    // Negative control: the last multiplier of the hash changed.
    let changed = variant(&source, "i *= 0xc860a3dfu;", "i *= 0xc860a3dbu;");
    must_fail(check_permute(&cases, &gpu(&changed)), "permute multiplier changed");
}
