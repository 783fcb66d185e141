//! The converged image every configuration of `whitted accuracy` is measured against: the CPU
//! f64 tracer, multi-jittered, `REFERENCE_SAMPLES` per pixel, at a depth past which the
//! remaining bounces cannot add `TAIL`, cached on disk by the scene's content and the size.
//!
//! The depth bound. A ray at depth `D + 1` carries at most `kr_max^(D + 1)` per channel (the
//! largest `kr cr` of a material in use, once per reflection) and returns at most `X`, where
//! `X = max(background, emission, D_m / (1 - kr_m cr_m))` over the materials in use (`D_m` the
//! largest direct term, as in `whitted::bailout`): `X` bounds every `R(k)` of the bail-out's
//! recursion, since `D_m + kr_m cr_m X <= X` exactly when `X >= D_m / (1 - kr_m cr_m)`. So
//! the bounces beyond `D` add at most `max_c kr_max_c^(D + 1) X_c`. Where that never falls below
//! `TAIL` within `CAP_FACTOR` times the scene's depth (a lossless mirror keeps `kr_max = 1`),
//! the reference stops at the cap and the report says so.

use std::path::{Path, PathBuf};

use glam::DVec3;

use whitted::bailout::direct_bounds;
use whitted::film::Film;
use whitted::scene::{MAX_DEPTH, SamplerKind, Scene};

/// Samples per pixel of the reference.
pub const REFERENCE_SAMPLES: u32 = 256;
/// The most radiance the bounces past the reference's depth may add.
pub const TAIL: f64 = 1e-6;
/// The reference's depth is at most this many times the scene's own.
pub const CAP_FACTOR: u32 = 4;
/// Segments of the finer tessellation that stands in for the true curve.
pub const REFERENCE_SEGMENTS: u32 = 4096;

/// The depth the reference is traced to, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceDepth {
    pub depth: u32,
    /// The bound on what the bounces past `depth` add (infinite where no bound exists).
    pub tail: f64,
    /// `depth` is the cap (`CAP_FACTOR` times the scene's depth), not where `tail < TAIL`.
    pub capped: bool,
}

/// The most the bounces beyond `depth` can add to any pixel of `scene` (module docs); infinite
/// where a mirror in use reflects fully in some channel.
pub fn tail_bound(scene: &Scene, depth: u32) -> f64 {
    let mut x = scene.render.background;
    let mut kr_max = DVec3::ZERO;
    for (direct, reflect) in direct_bounds(scene) {
        if reflect.max_element() >= 1.0 && direct.max_element() > 0.0 {
            return f64::INFINITY;
        }
        x = x.max(direct / (DVec3::ONE - reflect).max(DVec3::splat(f64::MIN_POSITIVE)));
        kr_max = kr_max.max(reflect);
    }
    (kr_max.powf(depth as f64 + 1.0) * x).max_element()
}

/// The reference depth of `scene` (module docs).
pub fn reference_depth(scene: &Scene) -> ReferenceDepth {
    let cap = (scene.render.max_depth * CAP_FACTOR).min(MAX_DEPTH as u32);
    let found = (0..=cap).find(|&d| tail_bound(scene, d) < TAIL);
    match found {
        Some(depth) => ReferenceDepth { depth, tail: tail_bound(scene, depth), capped: false },
        None => ReferenceDepth { depth: cap, tail: tail_bound(scene, cap), capped: true },
    }
}

/// `scene` as the reference renders it: multi-jittered, `REFERENCE_SAMPLES`, at its reference
/// depth, exact (no bail-out).
pub fn reference_scene(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.render.samples = REFERENCE_SAMPLES;
    s.render.sampler = SamplerKind::MultiJittered;
    s.render.max_depth = reference_depth(scene).depth;
    s.render.bailout = 0.0;
    s.render.depth_auto = false;
    s
}

/// FNV-1a, 64-bit: a stable hash (unlike std's), so a cache key means the same in every build.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325, |h, &b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

/// The cache file of a reference: the scene file's text, the resolved scene it renders (every
/// setting of `reference_scene`, and the geometry after any tessellation option) and the
/// crate version.
pub fn cache_path(dir: &Path, scene_text: &str, reference: &Scene) -> PathBuf {
    let key = format!("{scene_text}\n{reference:?}\n{}", env!("CARGO_PKG_VERSION"));
    dir.join(format!("reference-{:016x}.exr", fnv1a(key.as_bytes())))
}

#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    #[error("{}: cannot read the cached reference: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
    #[error(transparent)]
    Write(#[from] whitted::film::FilmError),
    #[error(transparent)]
    Render(#[from] whitted::Error),
    #[error("{}: the cached reference is {got:?}, not {want:?} pixels; delete it", path.display())]
    Size { path: PathBuf, got: (u32, u32), want: (u32, u32) },
}

/// The reference film of `reference` (from `reference_scene`), read from `path` when it is there,
/// else rendered by `render` and written there (EXR, f32, exactly what was rendered).
pub fn cached(
    path: &Path,
    reference: &Scene,
    render: impl FnOnce(&Scene) -> Result<Film, whitted::Error>,
) -> Result<(Film, bool), ReferenceError> {
    let want = (reference.render.width, reference.render.height);
    if path.is_file() {
        let img = image::open(path).map_err(|source| ReferenceError::Read { path: path.into(), source })?.to_rgb32f();
        if img.dimensions() != want {
            return Err(ReferenceError::Size { path: path.into(), got: img.dimensions(), want });
        }
        let pixels = img.pixels().map(|p| p.0).collect();
        return Ok((Film { width: want.0, height: want.1, pixels }, true));
    }
    let film = render(reference)?;
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    film.save(path, &reference.render)?;
    Ok((film, false))
}

/// One line for the report: the reference's samples, depth and why.
pub fn describe(scene: &Scene) -> String {
    let d = reference_depth(scene);
    let mut s = format!("CPU f64 reference, {REFERENCE_SAMPLES} multi-jittered samples per pixel, depth {}", d.depth);
    if d.capped {
        s.push_str(&format!(
            " (the cap, {CAP_FACTOR} x the scene's {}: the bounces past it may still add up to {})",
            scene.render.max_depth,
            if d.tail.is_finite() {
                format!("{:.2e}", d.tail)
            } else {
                "an unbounded amount (a mirror in use reflects fully)".into()
            }
        ));
    } else {
        s.push_str(&format!(" (past it the bounces add at most {:.2e}, below {TAIL:e})", d.tail));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Facing mirrors with local term 0.25 and kr = 0.9: past depth d a ray adds exactly
    /// 0.9^(d+1) * 0.25 / (1 - 0.9), which is the bound.
    fn mirrors(kr: f64, depth: u32) -> Scene {
        let text = format!(
            "[render]\nmax_depth = {depth}\n[camera]\neye = [0, 0, 0]\nlook_at = [0, 0, -1]\nfov = 40\n\
             [ambient]\nls = 1\n[materials.m]\ntype = \"reflective\"\nka = 1\nkd = 0\nks = 0\ncd = [0.25, 0.25, 0.25]\nkr = {kr}\n\
             [[objects]]\ntype = \"plane\"\npoint = [0, 0, -1]\nnormal = [0, 0, 1]\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"plane\"\npoint = [0, 0, 1]\nnormal = [0, 0, -1]\nmaterial = \"m\"\n"
        );
        whitted::scene::load_str(&text, Path::new("m.toml")).unwrap()
    }

    #[test]
    fn the_tail_of_facing_mirrors_is_their_geometric_series() {
        let s = mirrors(0.9, 10);
        for d in [0, 5, 40] {
            let exact = 0.9f64.powi(d as i32 + 1) * 0.25 / 0.1;
            let got = tail_bound(&s, d);
            assert!((got - exact).abs() < 1e-12 * exact, "depth {d}: {got} vs {exact}");
        }
        // The first depth whose tail is below 1e-6: 0.9^(d+1) * 2.5 < 1e-6 from d = 139, over
        // the cap of 4 x 10.
        let r = reference_depth(&s);
        assert_eq!((r.depth, r.capped), (40, true));
        let r = reference_depth(&mirrors(0.9, 100));
        assert_eq!((r.depth, r.capped), (139, false));
        assert!(r.tail < TAIL && tail_bound(&mirrors(0.9, 100), 138) >= TAIL);
    }

    #[test]
    fn a_lossless_mirror_has_no_tail_bound_and_no_reflection_needs_no_depth() {
        assert_eq!(tail_bound(&mirrors(1.0, 10), 1000), f64::INFINITY);
        let r = reference_depth(&mirrors(1.0, 10));
        assert!(r.capped && r.depth == 40);
        let r = reference_depth(&mirrors(0.0, 10));
        assert_eq!((r.depth, r.capped), (0, false));
    }

    #[test]
    fn the_cache_returns_what_was_rendered_and_keys_on_content() {
        let dir = std::env::temp_dir().join(format!("whitted-ref-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut s = mirrors(0.5, 2);
        s.resize(5, 4);
        let path = cache_path(&dir, "text", &s);
        assert_ne!(path, cache_path(&dir, "other text", &s));
        let film = Film { width: 5, height: 4, pixels: (0..20).map(|i| [i as f32 * 0.1, 1e-3, 7.0]).collect() };
        let (a, hit) = cached(&path, &s, |_| Ok(film.clone())).unwrap();
        assert!(!hit && a == film);
        let (b, hit) = cached(&path, &s, |_| panic!("rendered although cached")).unwrap();
        assert!(hit);
        assert_eq!(b, film, "the EXR holds the f32 values exactly");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
