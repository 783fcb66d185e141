//! The CPU reference tracer: f64, recursive, brute force over every object, rows in parallel.
//! Deliberately unlike the kernel (recursion instead of a throughput loop, f64 instead of f32,
//! world coordinates instead of eye-relative ones), so agreement between them means something.

pub mod intersect;
mod render;
pub mod scene;
pub mod shade;

pub use render::BAND_PIXELS;
pub(crate) use render::render_into;

use rayon::prelude::*;

use crate::bailout::Bailout;
use crate::camera::primary_ray;
use crate::sampling::{sample_unit, sampler_code};
use crate::scene::Scene;
use render::render_rows;

/// Which pixels of the reference are not a stable function of the ray, and so may legitimately
/// differ in an f32 tracer (`sensitivity_masks`).
pub struct SensitivityMasks {
    /// Moving every sample by `delta` pixels (in each of four diagonal directions) changes some
    /// channel by more than `tolerance`, in linear radiance or after tone mapping (which can
    /// hide a jump between two saturated values). There, hit/miss flips at silhouettes or
    /// chaotic multi-bounce paths make the result depend on rounding, so an f32 renderer cannot
    /// be expected to agree; parity tests mask them out and report how many.
    pub image: Vec<bool>,
    /// The pixel's ray counts (its census, `stats::pixel_census`) change under the same moves,
    /// or `count_margin_mask` holds: one sample's path may then take another bounce or cast
    /// another shadow ray in f32 without a visible change to the pixel.
    pub counts: Vec<bool>,
}

/// The masks of `SensitivityMasks`, from one render and four moved ones. `delta` should exceed
/// f32's direction error (~1e-5 pixel at test sizes) by a margin; `margin` is the |n.wi| of
/// `count_margin_mask`.
pub fn sensitivity_masks(scene: &Scene, delta: f64, tolerance: f32, margin: f64) -> SensitivityMasks {
    let bailout = Bailout::of(scene);
    let (base, base_census) = render_rows(scene, &bailout, (0.0, 0.0));
    let same = crate::compare::Tolerance { display: Some(tolerance), linear: Some(tolerance as f64), relative: None };
    let mut image = vec![false; base.pixels.len()];
    let mut counts = count_margin_mask(scene, margin);
    for (dx, dy) in [(delta, delta), (-delta, delta), (delta, -delta), (-delta, -delta)] {
        let (moved, moved_census) = render_rows(scene, &bailout, (dx, dy));
        for (i, (a, b)) in base.pixels.iter().zip(&moved.pixels).enumerate() {
            image[i] |= same.check(a.map(f64::from), *b, scene.render.tonemap).is_err();
            counts[i] |= base_census[i] != moved_census[i];
        }
    }
    SensitivityMasks { image, counts }
}

/// Pixels whose ray counts may legitimately differ between the reference and an f32 tracer that
/// renders the same image: some sample's path meets a shadow-casting light at |n.wi| below
/// `margin`, where the sign of n.wi (whether a shadow ray is cast) depends on rounding while the
/// light's term is near zero either way. It walks the paths `shade::trace_ray` takes (every
/// sample, every reflection) with the same intersector and the same functions of `shade`. A
/// silhouette's hit or miss
/// also changes the counts; the moved renders of `sensitivity_masks` find those.
pub fn count_margin_mask(scene: &Scene, margin: f64) -> Vec<bool> {
    use crate::scene::MaterialKind;
    use shade::{facing, light_direction, mirror_ray, reflects_at};
    let (w, h) = (scene.render.width, scene.render.height);
    let spp = scene.render.samples;
    let sampler = sampler_code(scene.render.sampler);
    let casters = scene.has_shadow_casters();
    let marginal = |px: u32, py: u32| {
        (0..spp).any(|s| {
            let (sx, sy) = sample_unit(sampler, spp, s, px, py);
            let mut ray = primary_ray(&scene.camera, w, h, px, py, sx, sy);
            for depth in 0..=scene.render.max_depth {
                let Some(hit) = scene::closest_hit(scene, &ray) else { return false };
                let m = &scene.materials[hit.material as usize];
                if m.kind == MaterialKind::Emissive {
                    return false;
                }
                let wo = -ray.d;
                let n = facing(hit.ns, wo);
                let lights = scene.lights.iter().filter(|l| l.shadows && casters);
                if lights.map(|l| n.dot(light_direction(l, hit.p))).any(|c| c.abs() < margin) {
                    return true;
                }
                if !reflects_at(m, depth, scene.render.max_depth) {
                    return false;
                }
                ray = mirror_ray(scene, &hit, wo, n);
            }
            false
        })
    };
    (0..h).into_par_iter().flat_map_iter(|py| (0..w).map(move |px| (px, py))).map(|(px, py)| marginal(px, py)).collect()
}
