//! The 64-bit ray counters: `add_count` and `add64` of shaders/render.wgsl against u64
//! arithmetic, through tests/suite/twins/counters.wgsl.

use crate::common::{self, Rng};
use crate::twins::harness::{Data, module, must_fail, run, run_cases, variant};

pub(crate) const COUNTERS: &str = include_str!("counters.wgsl");

/// Amounts to add: zero (which must add nothing), small, around and beyond 2^32, high word only.
fn amounts(rng: &mut Rng) -> Vec<u64> {
    let mut a = vec![
        0,
        1,
        0xf,
        0x10,
        0x11,
        0xffff_fff0,
        0xffff_ffff,
        0x1_0000_0000,
        0x1_0000_000f,
        0x1_0000_0010,
        0x2_ffff_ffff,
        0x5_0000_0000,
    ];
    for _ in 0..500 {
        a.push(match rng.next_u64() % 3 {
            0 => rng.next_u64() % 0x100,
            1 => rng.next_u64() & 0xffff_ffff,
            _ => rng.next_u64() % (1 << 36),
        });
    }
    a
}

fn split(x: u64) -> [u32; 2] {
    [x as u32, (x >> 32) as u32]
}

fn join(w: [u32; 2]) -> u64 {
    w[0] as u64 | (w[1] as u64) << 32
}

/// Each case's own counter starts just below 2^32 (or 2^64, or elsewhere) and gets one amount;
/// the shared counter, last, starts at 0xffff_fff0 and gets every amount. Returns the starting
/// words, the cases and the expected final values (u64, wrapping).
fn add_count_cases() -> (Vec<u32>, Vec<[u32; 4]>, Vec<u64>) {
    let mut rng = Rng(51);
    let amounts = amounts(&mut rng);
    let shared = amounts.len() as u32;
    let mut starts: Vec<u64> = (0..amounts.len())
        .map(|i| match i % 4 {
            0 | 1 => 0xffff_fff0,
            2 => 0xffff_ffff_ffff_fff0,
            _ => rng.next_u64(),
        })
        .collect();
    starts.push(0xffff_fff0);
    let cases: Vec<[u32; 4]> =
        amounts.iter().enumerate().map(|(i, &a)| [2 * i as u32, split(a)[0], split(a)[1], 2 * shared]).collect();
    let mut expected: Vec<u64> = starts.iter().zip(&amounts).map(|(s, a)| s.wrapping_add(*a)).collect();
    expected.push(amounts.iter().fold(starts[shared as usize], |s, a| s.wrapping_add(*a)));
    (starts.iter().flat_map(|&s| split(s)).collect(), cases, expected)
}

fn check_counters(expected: &[u64], words: &[u32]) -> Result<String, String> {
    for (i, &want) in expected.iter().enumerate() {
        let got = join([words[2 * i], words[2 * i + 1]]);
        if got != want {
            let which = if i + 1 == expected.len() { "the shared counter" } else { "counter" };
            return Err(format!("{which} {i}: {got:#x}, u64 arithmetic gives {want:#x}"));
        }
    }
    Ok(format!("{} counters match u64 arithmetic", expected.len()))
}

/// `add_count` of render.wgsl: one atomic add per word with the carry taken from the returned
/// old value, against u64 wrapping addition; each case alone on its counter, and every case on
/// one shared counter at once (atomics in any order must give the same sum).
#[test]
fn add_count_carries_like_u64() {
    if common::gpu().is_none() {
        return;
    }
    let (starts, cases, expected) = add_count_cases();
    let source = module(&["render.wgsl"], COUNTERS);
    let gpu = |s: &str| {
        let bytes = bytemuck::cast_slice(&cases);
        let bufs = run(
            s,
            "twin_add_count",
            &[],
            &[(8, Data::ReadWrite(bytemuck::cast_slice(&starts))), (20, Data::Read(bytes))],
            cases.len(),
        );
        bytemuck::pod_collect_to_vec::<u8, u32>(&bufs[0])
    };
    match check_counters(&expected, &gpu(&source)) {
        Ok(summary) => eprintln!("add_count: {summary}"),
        Err(e) => panic!("add_count (shaders/render.wgsl) is not 64-bit addition: {e}"),
    }
    // Negative control: a carry also when the low word is unchanged (adding only a high word).
    let changed = variant(&source, "old + v.x < old", "old + v.x <= old");
    must_fail(check_counters(&expected, &gpu(&changed)), "a carry also when old + v.x == old");
}

/// `add64` of render.wgsl (a sample's u32 count into the invocation's 64-bit total), applied k
/// times with amount x from just below 2^32 (and 2^64, and elsewhere), against u64 wrapping
/// addition.
#[test]
fn add64_carries_like_u64() {
    if common::gpu().is_none() {
        return;
    }
    let mut rng = Rng(52);
    let mut cases = Vec::new();
    for k in 0..40u32 {
        for start in [0xffff_fff0u64, 0xffff_ffff_ffff_fff0, 0xffff_ffff, 0, rng.next_u64()] {
            for x in [1u32, 7, 0xffff_ffff, rng.next_u64() as u32] {
                let [lo, hi] = split(start);
                cases.push([lo, hi, k, x]);
            }
        }
    }
    let expected: Vec<u64> = cases.iter().map(|c| join([c[0], c[1]]).wrapping_add(c[2] as u64 * c[3] as u64)).collect();
    let source = module(&["render.wgsl"], COUNTERS);
    let gpu = |s: &str| -> Vec<u32> {
        let words = run_cases::<[u32; 2]>(s, "twin_add64", &[], bytemuck::cast_slice(&cases), cases.len());
        words.into_iter().flatten().collect()
    };
    match check_counters(&expected, &gpu(&source)) {
        Ok(summary) => eprintln!("add64: {summary}"),
        Err(e) => panic!("add64 (shaders/render.wgsl) is not 64-bit addition: {e}"),
    }
    // Negative control: the carry tested against the old low word's wrap only when it became 0.
    let changed = variant(&source, "select(0u, 1u, lo < b)", "select(0u, 1u, lo == 0u)");
    must_fail(check_counters(&expected, &gpu(&changed)), "add64 carrying only through zero");
}
