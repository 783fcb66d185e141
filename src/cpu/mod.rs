//! The CPU reference tracer: f64, recursive, brute force over every object, rows in parallel.
//! Deliberately unlike the kernel (recursion instead of a throughput loop, f64 instead of f32,
//! world coordinates instead of eye-relative ones), so agreement between them means something.

pub mod intersect;
mod render;
pub mod scene;
pub mod shade;
pub mod transmit;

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
/// sample, every reflection, both branches of every transparent hit) with the same intersector and the same functions of `shade`. A
/// silhouette's hit or miss
/// also changes the counts; the moved renders of `sensitivity_masks` find those.
pub fn count_margin_mask(scene: &Scene, margin: f64) -> Vec<bool> {
    let (w, h) = (scene.render.width, scene.render.height);
    let spp = scene.render.samples;
    let sampler = sampler_code(scene.render.sampler);
    let marginal = |px: u32, py: u32| {
        (0..spp).any(|s| {
            let (sx, sy) = sample_unit(sampler, spp, s, px, py);
            marginal_path(scene, &primary_ray(&scene.camera, w, h, px, py, sx, sy), 0, margin)
        })
    };
    (0..h).into_par_iter().flat_map_iter(|py| (0..w).map(move |px| (px, py))).map(|(px, py)| marginal(px, py)).collect()
}

/// Whether the path of `ray` from `depth`, with every branch a transparent hit spawns, meets a
/// hit within `margin` (doubled past each transparent hit) of a light's `n.wi = 0`, or a
/// transparent hit within `margin` of the
/// critical angle (`cos_t^2` near 0, where refraction against total internal reflection depends
/// on rounding): `count_margin_mask` per sample.
fn marginal_path(scene: &Scene, ray: &crate::camera::Ray, depth: u32, margin: f64) -> bool {
    use crate::scene::MaterialKind;
    use shade::{facing, light_direction, mirror_ray, reflects_at};
    let Some(hit) = scene::closest_hit(scene, ray) else { return false };
    let m = &scene.materials[hit.material as usize];
    if m.kind == MaterialKind::Emissive {
        return false;
    }
    let wo = -ray.d;
    let n = facing(hit.ns, wo);
    let casters = scene.has_shadow_casters();
    let mut lights = scene.lights.iter().filter(|l| l.shadows && casters);
    if lights.any(|l| n.dot(light_direction(l, hit.p)).abs() < margin) {
        return true;
    }
    if depth >= scene.render.max_depth {
        return false;
    }
    if m.transmits() {
        let cos_i = hit.ns.dot(wo).abs();
        let eta = if hit.ns.dot(wo) < 0.0 { 1.0 / m.ior } else { m.ior };
        if (1.0 - (1.0 - cos_i * cos_i) / (eta * eta)).abs() < margin {
            return true;
        }
        // The f32 kernel's directions drift from the reference's at every bounce inside a
        // transparent object: at 128x96, pixel (77, 33) of scenes/transparent_sphere.toml
        // reaches its eighth hit (after seven inner reflections) at n.wi = -8.2e-4 in the
        // reference and above 0 in the kernel. So the margin doubles with each transparent hit.
        let (s, margin) = (transmit::split(m, wo, hit.ns), 2.0 * margin);
        let r = s.refraction;
        let reflected =
            s.kr.max_element() > 0.0 && marginal_path(scene, &mirror_ray(scene, &hit, wo, n), depth + 1, margin);
        let transmitted = !r.tir && {
            let o = intersect::spawn_origin(scene.render.ray_offset, &hit, r.wt);
            marginal_path(scene, &crate::camera::Ray { o, d: r.wt }, depth + 1, margin)
        };
        return reflected || transmitted;
    }
    reflects_at(m, depth, scene.render.max_depth)
        && marginal_path(scene, &mirror_ray(scene, &hit, wo, n), depth + 1, margin)
}
