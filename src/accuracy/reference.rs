//! The image every configuration of `whitted accuracy` is measured against: the CPU f64 tracer,
//! multi-jittered, `REFERENCE_SAMPLES` per pixel, to depth `MAX_DEPTH` (1000; `GLASS_DEPTH` where
//! glass splits paths: `deepest`) under the certified bail-out at `REFERENCE_EPS`, cached on disk
//! by the scene's content and the size.
//!
//! Converged by certificate, not by a cap. The bail-out puts every pixel within `REFERENCE_EPS`
//! of the exact render at depth 1000 (`whitted::bailout`). A path the depth limit cut while it
//! could still add light is counted in `rays.cut`: where none was, the exact render at depth
//! 1000 is the converged one, and so the reference is within `REFERENCE_EPS` of it. Where some
//! were (lossless mirrors, `kr cr = 1`, keep paths alive for ever, and the bail-out can never
//! stop them), the report says how many and the bound on what the bounces past 1000 could add
//! (`tail_bound`, infinite where a mirror in use loses nothing).
//!
//! Its own sampling error. A second reference at `FLOOR_SAMPLES` (another multi-jittered pattern)
//! is rendered beside it; if each estimate's squared error falls as 1/samples, the RMSE of the
//! main reference is `rmse(A, B) / sqrt(1 + REFERENCE_SAMPLES / FLOOR_SAMPLES)`. That is the
//! floor: a configuration closer to the reference than it cannot be told from one exactly
//! right, and a target below it is reported as below what the reference resolves.
//!
//! The tail bound. A ray at depth `D + 1` carries at most `kr_max^(D + 1)` per channel (the
//! largest `kr cr` of a material in use, once per reflection) and returns at most `X`, where
//! `X = max(background, emission, D_m / (1 - kr_m cr_m))` over the materials in use (`D_m` the
//! largest direct term, as in `whitted::bailout`): `X` bounds every `R(k)` of the bail-out's
//! recursion, since `D_m + kr_m cr_m X <= X` exactly when `X >= D_m / (1 - kr_m cr_m)`. So
//! the bounces beyond `D` add at most `max_c kr_max_c^(D + 1) X_c`. No such `X` exists in a
//! channel where some mirror in use reflects fully or more (`kr cr >= 1`, a pure mirror
//! included) while anything in the scene gives light in that channel: the bound is then infinite.

use std::path::{Path, PathBuf};

use glam::DVec3;

use whitted::bailout::direct_bounds;
use whitted::film::Film;
use whitted::scene::{MAX_DEPTH, SamplerKind, Scene};
use whitted::stats::RayCounts;

/// Samples per pixel of the reference.
pub const REFERENCE_SAMPLES: u32 = 256;
/// Samples per pixel of the second, independent reference that estimates the first one's
/// sampling error (module docs).
pub const FLOOR_SAMPLES: u32 = 64;
/// The reference's bail-out threshold, in linear radiance: a tenth of the smallest error any
/// target resolves is 1/2550 (a tenth of one display step); this is 40 times below that.
pub const REFERENCE_EPS: f64 = 1e-5;
/// Segments of the finer tessellation that stands in for the true curve.
pub const REFERENCE_SEGMENTS: u32 = 4096;

/// The most the bounces beyond `depth` can add to any pixel of `scene` (module docs); infinite
/// where a mirror in use reflects fully (or more) in a channel that has light.
pub fn tail_bound(scene: &Scene, depth: u32) -> f64 {
    let bounds = direct_bounds(scene);
    let kr_max = bounds.iter().fold(DVec3::ZERO, |k, (_, reflect)| k.max(*reflect));
    let light = bounds.iter().fold(scene.render.background, |l, (direct, _)| l.max(*direct));
    if (0..3).any(|c| kr_max[c] >= 1.0 && light[c] > 0.0) {
        return f64::INFINITY;
    }
    let mut x = scene.render.background;
    for (direct, reflect) in &bounds {
        x = x.max(*direct / (DVec3::ONE - *reflect).max(DVec3::splat(f64::MIN_POSITIVE)));
    }
    (kr_max.powf(depth as f64 + 1.0) * x).max_element()
}

/// The depth of a glass scene's reference and the deepest render of its sweep: the GPU
/// kernel's most pending rays (`scene::STACK_SIZE`), so that no branch is dropped (a path of
/// depth D pushes at most D). Deeper would not help the reference: the bail-out's bound grows
/// by the branch weight (kr + kt / eta^2 leaving glass, above 1) at every split and stops no
/// branch, while a path inside glass loses its mirror part (or 1 - F) at every bounce; whether
/// the depth limit still cut something that could add light, the reference's `rays.cut` says.
pub const GLASS_DEPTH: u32 = whitted::scene::STACK_SIZE;

/// The depth the reference traces to and the sweep's deepest renders reach: `MAX_DEPTH` (1000),
/// or `GLASS_DEPTH` where paths split.
pub fn deepest(scene: &Scene) -> u32 {
    if scene.has_transmission() { GLASS_DEPTH } else { MAX_DEPTH as u32 }
}

/// `scene` as the reference renders it: multi-jittered, `samples` per pixel, to depth
/// `deepest` under the bail-out at `REFERENCE_EPS`.
pub fn reference_scene_with(scene: &Scene, samples: u32) -> Scene {
    let mut s = scene.clone();
    s.render.samples = samples;
    s.render.sampler = SamplerKind::MultiJittered;
    s.render.max_depth = deepest(scene);
    s.render.bailout = REFERENCE_EPS;
    s.render.depth_auto = false;
    s
}

/// The reference scene (`REFERENCE_SAMPLES`).
pub fn reference_scene(scene: &Scene) -> Scene {
    reference_scene_with(scene, REFERENCE_SAMPLES)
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

/// A reference as rendered or read back from the cache: its film, its ray counts (for `cut`),
/// and whether it came from the cache.
pub struct Rendered {
    pub film: Film,
    pub counts: RayCounts,
    pub cached: bool,
}

/// The reference `reference` (from `reference_scene`), read from `path` (and its counts from
/// `path` with the extension `json`) when both are there, else rendered by `render` and written
/// there (EXR, f32, exactly what was rendered).
pub fn cached(
    path: &Path,
    reference: &Scene,
    render: impl FnOnce(&Scene) -> Result<(Film, RayCounts), whitted::Error>,
) -> Result<Rendered, ReferenceError> {
    let want = (reference.render.width, reference.render.height);
    let counts_path = path.with_extension("json");
    let stored = std::fs::read_to_string(&counts_path).ok().and_then(|t| serde_json::from_str::<RayCounts>(&t).ok());
    if let (true, Some(counts)) = (path.is_file(), stored) {
        let img = image::open(path).map_err(|source| ReferenceError::Read { path: path.into(), source })?.to_rgb32f();
        if img.dimensions() != want {
            return Err(ReferenceError::Size { path: path.into(), got: img.dimensions(), want });
        }
        let pixels = img.pixels().map(|p| p.0).collect();
        return Ok(Rendered { film: Film { width: want.0, height: want.1, pixels }, counts, cached: true });
    }
    let (film, counts) = render(reference)?;
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    film.save(path, &reference.render)?;
    let text = serde_json::to_string(&counts).expect("ray counts serialise");
    std::fs::write(&counts_path, text)
        .map_err(|source| whitted::film::FilmError::Write { path: counts_path.clone(), source })?;
    Ok(Rendered { film, counts, cached: false })
}

/// Whether a reference with these counts is converged in depth: no path was cut by the depth
/// limit while it could still add light.
pub fn converged(counts: &RayCounts) -> bool {
    counts.cut == 0
}

/// The RMSE of the main reference's own sampling error, from its RMSE against the floor
/// reference (module docs).
pub fn floor_rmse(rmse_between: f64) -> f64 {
    rmse_between / (1.0 + REFERENCE_SAMPLES as f64 / FLOOR_SAMPLES as f64).sqrt()
}

/// One line for the report: the reference's samples, depth, bail-out, and whether it is
/// converged, from its ray counts.
pub fn describe(scene: &Scene, counts: &RayCounts) -> String {
    let depth = deepest(scene);
    let mut s = format!(
        "CPU f64 reference, {REFERENCE_SAMPLES} multi-jittered samples per pixel, to depth {depth} under the \
         certified bail-out at {REFERENCE_EPS:e}"
    );
    if converged(counts) {
        s.push_str(&format!(
            ": converged (no path was cut by the depth limit while it could still add light: rays.cut = 0), \
             so every pixel is within {REFERENCE_EPS:e} of the converged image"
        ));
    } else {
        let tail = tail_bound(scene, depth);
        s.push_str(&format!(
            ": NOT converged: the depth limit cut {} of its {} paths while they could still add light (rays.cut), \
             and the bounces past depth {depth} may add up to {}",
            counts.cut,
            counts.eye,
            if tail.is_finite() {
                format!("{tail:.2e}")
            } else {
                "an unbounded amount (a mirror in use loses nothing, or glass, whose children can together carry more than its hit: total internal reflection, kt / eta^2 leaving)".into()
            }
        ));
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
    }

    /// A mirror that loses nothing, or gains, has no tail bound wherever the scene has light,
    /// a pure mirror (no direct term of its own) included; a scene without reflection has none
    /// past depth 0. Negative control: the same pure mirror at kr 0.9 has a finite bound.
    #[test]
    fn a_lossless_or_gaining_mirror_has_no_tail_bound() {
        assert_eq!(tail_bound(&mirrors(1.0, 10), 1000), f64::INFINITY);
        assert_eq!(tail_bound(&mirrors(0.0, 10), 0), 0.0);
        // A pure mirror (ka = kd = ks = 0) with kr cr = 1.2 beside a lit matte plane: the old
        // bound skipped it because its own direct term is 0 and reported a finite tail.
        let pure = |kr: f64| {
            let text = format!(
                "[camera]\neye = [0, 0, 0]\nlook_at = [0, 0, -1]\nfov = 40\n[ambient]\nls = 1\n\
                 [materials.mirror]\ntype = \"reflective\"\nka = 0\nkd = 0\nks = 0\nkr = {kr}\ncr = [1.2, 1.2, 1.2]\n\
                 [materials.wall]\ntype = \"matte\"\nka = 1\nkd = 0\ncd = [0.5, 0.5, 0.5]\n\
                 [[objects]]\ntype = \"plane\"\npoint = [0, 0, -1]\nnormal = [0, 0, 1]\nmaterial = \"mirror\"\n\
                 [[objects]]\ntype = \"plane\"\npoint = [0, 0, 1]\nnormal = [0, 0, -1]\nmaterial = \"wall\"\n"
            );
            whitted::scene::load_str(&text, Path::new("pure.toml")).unwrap()
        };
        assert_eq!(tail_bound(&pure(1.0), 1000), f64::INFINITY);
        assert!(tail_bound(&pure(0.75), 10).is_finite(), "kr cr = 0.9: a geometric series");
    }

    #[test]
    fn the_floor_is_the_rmse_between_the_two_references_scaled_by_their_samples() {
        // Squared errors e^2 / 256 and e^2 / 64: their difference has 5 e^2 / 256, so the main
        // one's RMSE is the difference's over sqrt(5).
        assert!((floor_rmse(5f64.sqrt()) - 1.0).abs() < 1e-12);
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
        let counts = RayCounts { eye: 20, cut: 3, ..Default::default() };
        let a = cached(&path, &s, |_| Ok((film.clone(), counts))).unwrap();
        assert!(!a.cached && a.film == film && a.counts == counts);
        let b = cached(&path, &s, |_| panic!("rendered although cached")).unwrap();
        assert!(b.cached && b.counts == counts);
        assert_eq!(b.film, film, "the EXR holds the f32 values exactly");
        // Without its counts (a cache from before they were kept) it is rendered again.
        std::fs::remove_file(path.with_extension("json")).unwrap();
        assert!(!cached(&path, &s, |_| Ok((film.clone(), counts))).unwrap().cached);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
