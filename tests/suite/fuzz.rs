//! Fuzzing on the stable toolchain (issue 13 item 2): a mutation loop over the files the
//! repository ships (scenes, NFF, OBJ and PLY), fed to the TOML loader, the NFF importer and the
//! two mesh readers. An input may be rejected, with an error, but must never panic. Each
//! execution is timed, and the slowest is reported, so a near-hang shows.
//!
//! `cargo test --release --test fuzz` runs a short pass (`SHORT` executions per format). The
//! long run is the same test with more: `WHITTED_FUZZ_EXECS=1000000 cargo test --release
//! --test fuzz -- --nocapture` (that many per format). `WHITTED_FUZZ_SEED` changes the seed.
//! An input that panics is written to target/fuzz-failures/ and named in the failure; once fixed, it
//! belongs in the bad-input corpus of its format as a regression test.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const SHORT: u64 = 3000;

/// Values that have broken parsers before: NaN and infinities, zeros and signs, the edges of
/// the integer types, huge exponents, and empty or odd tokens.
const INTERESTING: [&str; 18] = [
    "nan",
    "inf",
    "-inf",
    "0",
    "-0",
    "-1",
    "1e309",
    "-1e309",
    "1e-320",
    "4294967295",
    "4294967296",
    "-2147483649",
    "18446744073709551616",
    "99999999999999999999999",
    "0x10",
    "",
    "\"\"",
    "[]",
];

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One to four mutations of `seed`: a byte changed, a range deleted, a range duplicated, a run
/// of digits replaced by an interesting value, a line repeated, or the end cut off.
fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(v.len() + 1);
        match rng.below(6) {
            0 if !v.is_empty() => {
                let i = at.min(v.len() - 1);
                v[i] = rng.next() as u8;
            }
            1 => {
                let end = (at + 1 + rng.below(16)).min(v.len());
                v.drain(at.min(end)..end);
            }
            2 => {
                let end = (at + 1 + rng.below(64)).min(v.len());
                let chunk = v[at.min(end)..end].to_vec();
                let to = rng.below(v.len() + 1);
                v.splice(to..to, chunk);
            }
            3 => {
                // The next number at or after `at`.
                let start = (at..v.len()).find(|&i| v[i].is_ascii_digit());
                if let Some(s) = start {
                    let end = (s..v.len()).find(|&i| !(v[i].is_ascii_digit() || v[i] == b'.')).unwrap_or(v.len());
                    let value = INTERESTING[rng.below(INTERESTING.len())].as_bytes().to_vec();
                    v.splice(s..end, value);
                }
            }
            4 => {
                let start = v[..at].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
                let end = v[at..].iter().position(|&b| b == b'\n').map_or(v.len(), |i| at + i + 1);
                let line = v[start..end].to_vec();
                for _ in 0..1 + rng.below(3) {
                    v.splice(end..end, line.iter().copied());
                }
            }
            _ => v.truncate(at),
        }
    }
    v
}

fn files(dir: &str, ext: &[&str]) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| ext.iter().any(|x| e.eq_ignore_ascii_case(x))))
        .collect();
    v.sort();
    v
}

/// Runs `execs` mutated inputs from `seeds` through `parse`, and prints the slowest execution.
fn fuzz(name: &str, seeds: &[PathBuf], execs: u64, seed: u64, parse: impl Fn(&[u8], &Path)) {
    assert!(!seeds.is_empty(), "{name}: no seed files");
    let seeds: Vec<(Vec<u8>, &PathBuf)> = seeds.iter().map(|p| (std::fs::read(p).unwrap(), p)).collect();
    let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut slowest = Duration::ZERO;
    // The first few executions are unmutated seeds, so the readers' accepting paths run too.
    for i in 0..execs {
        let (bytes, path) = &seeds[rng.below(seeds.len())];
        let input = if i < seeds.len() as u64 { bytes.clone() } else { mutate(bytes, &mut rng) };
        let t = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| parse(&input, path)));
        slowest = slowest.max(t.elapsed());
        if result.is_err() {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
            std::fs::create_dir_all(&dir).unwrap();
            let out = dir.join(format!("{name}-{i}.{}", path.extension().unwrap().to_string_lossy()));
            std::fs::write(&out, &input).unwrap();
            panic!("{name}: execution {i} (from {}) panicked; the input is {}", path.display(), out.display());
        }
    }
    eprintln!("{name}: {execs} executions, none panicked; slowest {slowest:?}");
}

fn execs() -> u64 {
    std::env::var("WHITTED_FUZZ_EXECS").ok().and_then(|v| v.parse().ok()).unwrap_or(SHORT)
}

fn seed() -> u64 {
    std::env::var("WHITTED_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(1)
}

#[test]
fn the_toml_loader_never_panics() {
    let mut seeds = files("scenes", &["toml"]);
    seeds.extend(files("benches/scenes", &["toml"]));
    fuzz("toml", &seeds, execs(), seed(), |bytes, path| {
        let _ = whitted::load_str(&String::from_utf8_lossy(bytes), path);
    });
}

#[test]
fn the_nff_importer_never_panics() {
    let mut seeds = files("tests/data/spd", &["nff"]);
    seeds.extend(files("tests/data/nff", &["nff"]));
    fuzz("nff", &seeds, execs(), seed(), |bytes, path| {
        let _ = whitted::load_str(&String::from_utf8_lossy(bytes), path);
    });
}

#[test]
fn the_obj_reader_never_panics() {
    let seeds = files("tests/data/mesh", &["obj"]);
    fuzz("obj", &seeds, execs(), seed(), |bytes, path| {
        let _ = whitted::scene::mesh::parse(bytes, path, whitted::scene::mesh::Format::Obj);
    });
}

#[test]
fn the_ply_reader_never_panics() {
    let seeds = files("tests/data/mesh", &["ply"]);
    fuzz("ply", &seeds, execs(), seed(), |bytes, path| {
        let _ = whitted::scene::mesh::parse(bytes, path, whitted::scene::mesh::Format::Ply);
    });
}

/// The harness catches a panic and names its input (a parser that panics on every `!`).
#[test]
fn the_harness_reports_a_panic() {
    let seeds = files("tests/data/mesh", &["obj"]);
    let caught = catch_unwind(|| {
        fuzz("control", &seeds, 500, 7, |bytes, _| assert!(!bytes.contains(&b'!') || bytes.len() > 1 << 30));
    });
    let msg = caught.expect_err("the panic was not reported");
    let text = msg.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(text.contains("control: execution") && text.contains("fuzz-failures"), "{text}");
}
