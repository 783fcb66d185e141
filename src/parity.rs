//! Parity between the GPU kernel and the f64 CPU reference, as the parity tests and `whitted
//! parity` run it: one scene rendered on both, compared on linear radiance with the project's
//! comparator outside the pixels the reference itself shows to be unstable, every ray count
//! compared pixel by pixel, and negative controls that show the comparison could have failed.
//!
//! Pass: all pixels finite, at least 99.5% of unmasked pixels within 1/255 of the reference
//! after tone mapping, mean absolute linear difference below 1e-3 (`Criteria::default`). The
//! mask holds the pixels the CPU reference shows to be unstable (`cpu::sensitivity_masks`:
//! moving the samples by `MASK_DELTA` pixel changes them by more than 1/255): silhouettes and
//! chaotic mirror paths, where f32 and f64 legitimately part ways. Why 2^-10: an f32 unit
//! direction is off by ~6e-8 rad, and the book's telephoto cameras span only ~1e-3 rad per pixel
//! at 96 px (four orbs: d = 5500), so the kernel's primary rays already differ from the
//! reference's by ~1e-4 pixel; the probe must move rays by about ten times that to find every
//! pixel where that difference shows. The mask may cover at most `max_masked` of the image, so
//! it cannot hide a real difference.
//!
//! Negative controls: the same comparator must fail against the reference shifted by one pixel
//! and against a reference in which the material seen at the image centre has its colours
//! changed; the count check must fail against the census shifted by a pixel and against the
//! counts of the scene at depth 0 without shadows. A control that cannot differ from the real
//! check for a scene (the scene is already at depth 0 without shadows, or its image is uniform)
//! is skipped and named in the report; a scene that fails any check writes its images.

use std::path::Path;

use crate::compare::{Criteria, Tolerance, compare, shifted_by_one_pixel, write_diff_images};
use crate::cpu;
use crate::gpu::Renderer;
use crate::render::{Backend, Frame, Request};
use crate::scene::Scene;
use crate::stats::{RayCounts, census_counts};

/// The chaotic scenes of docs/design.md ("Chaotic scenes"), by file stem, with the share of the
/// image their mask may cover: their kr = 1 mirrors make most paths depend on rounding.
pub const CHAOTIC: [(&str, f64); 1] = [("four_orbs_inside", 0.20)];

/// The share of the image the mask of the scene whose file stem is `stem` may cover.
pub fn max_masked_for(stem: &str) -> f64 {
    CHAOTIC.iter().find(|(n, _)| *n == stem).map_or(MAX_MASKED, |(_, m)| *m)
}

/// How far the sensitivity probe moves every sample, in pixels (module docs).
pub const MASK_DELTA: f64 = 1.0 / 1024.0;
/// The share of the image the mask may cover, except in the chaotic scenes.
pub const MAX_MASKED: f64 = 0.05;
/// Where |n.wi| is below this, the kernel may cast a shadow ray the reference does not, or the
/// other way round. The kernel's n and wi are unit vectors rounded in f32 from eye-relative
/// positions: each is off by a few ulps (|error| <~ 8 * 2^-24 ~ 5e-7 in n.wi), and a point
/// light's direction moves by the hit point's error over the light's distance (the error bound
/// is ERR_K * 2^-24 * |p| ~ 4e-6 |p|, over distances comparable to |p| in the book's scenes).
/// 1e-4 leaves a factor of about 20 over their sum.
pub const COUNT_MARGIN: f64 = 1e-4;
/// The scene with the colours changed of the material that the pixel nearest the image centre
/// whose primary ray hits something sees; an error when no pixel's ray hits anything.
fn recoloured(s: &Scene) -> Result<Scene, String> {
    let (w, h) = (s.render.width, s.render.height);
    let mut pixels: Vec<(u32, u32)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).collect();
    let d2 = |&(x, y): &(u32, u32)| (x as i64 - (w / 2) as i64).pow(2) + (y as i64 - (h / 2) as i64).pow(2);
    pixels.sort_by_key(d2);
    let hit = pixels
        .iter()
        .find_map(|&(x, y)| cpu::scene::closest_hit(s, &crate::camera::primary_ray(&s.camera, w, h, x, y, 0.5, 0.5)))
        .ok_or("no pixel's primary ray hits anything: the recoloured control cannot run")?;
    let mut out = s.clone();
    let m = &mut out.materials[hit.material as usize];
    let swap = |c: glam::DVec3| glam::DVec3::new(c.z, c.x, c.y) * 0.5 + 0.25;
    m.cd = swap(m.cd);
    m.cr = swap(m.cr);
    m.cs = swap(m.cs);
    m.emission = swap(m.emission);
    // A clear dielectric shows its filters more than its highlight.
    m.cf_in = swap(m.cf_in);
    m.cf_out = swap(m.cf_out);
    Ok(out)
}

/// The ray counts of both back ends, all four kinds: eye rays equal in total, and eye hits,
/// reflected and shadow rays equal pixel by pixel on every unmasked pixel (each film texel's
/// census, `stats::pixel_census`). Each side's census must add up to its totals, which shows
/// that no pixel's counts wrapped a census field; so the totals differ exactly by what the
/// masked pixels, whose paths legitimately part ways between f32 and f64, differ by. Returns a
/// summary of that difference.
fn check_counts(gpu: &Frame, cpu_counts: &RayCounts, cpu_census: &[u32], mask: &[bool]) -> Result<String, String> {
    let gpu_counts = &gpu.stats.counts;
    if gpu_counts.eye != cpu_counts.eye || gpu_counts.nonfinite != 0 {
        return Err(format!(
            "eye rays {} against {}, {} non-finite",
            gpu_counts.eye, cpu_counts.eye, gpu_counts.nonfinite
        ));
    }
    if gpu_counts.dropped != 0 {
        return Err(format!(
            "the kernel's stack dropped {} branches (the reference recurses and drops none)",
            gpu_counts.dropped
        ));
    }
    let kinds = |c: &RayCounts| (c.eye_hits, c.reflected, c.shadow);
    let sum = |census: &[u32]| {
        census.iter().fold(RayCounts::default(), |mut acc, &c| {
            acc.add(&census_counts(c));
            acc
        })
    };
    for (side, census, totals) in [("gpu", &gpu.census[..], gpu_counts), ("cpu", cpu_census, cpu_counts)] {
        if kinds(&sum(census)) != kinds(totals) {
            return Err(format!(
                "the {side} census adds up to {:?}, its totals are {:?}",
                kinds(&sum(census)),
                kinds(totals)
            ));
        }
    }
    let width = gpu.film.width as usize;
    let (mut masked_gpu, mut masked_cpu) = (RayCounts::default(), RayCounts::default());
    for (i, (&g, &c)) in gpu.census.iter().zip(cpu_census).enumerate() {
        if mask[i] {
            masked_gpu.add(&census_counts(g));
            masked_cpu.add(&census_counts(c));
        } else if g != c {
            return Err(format!(
                "pixel ({}, {}): gpu counts {:?}, cpu {:?} (eye hits, reflected, shadow)",
                i % width,
                i / width,
                kinds(&census_counts(g)),
                kinds(&census_counts(c))
            ));
        }
    }
    // Refracted rays are not in the census; their totals are shown, and held equal exactly by
    // tests/suite/refraction.rs's closed forms.
    let refracted = if gpu_counts.refracted + cpu_counts.refracted > 0 {
        format!("; refracted rays gpu {} cpu {}", gpu_counts.refracted, cpu_counts.refracted)
    } else {
        String::new()
    };
    Ok(format!(
        "counts equal on {} unmasked pixels; the {} masked ones: gpu {:?} cpu {:?}{refracted}",
        mask.iter().filter(|m| !**m).count(),
        mask.iter().filter(|m| **m).count(),
        kinds(&masked_gpu),
        kinds(&masked_cpu)
    ))
}

/// The census moved one pixel right and one down, as `shifted_by_one_pixel` moves a film.
fn shifted_census(census: &[u32], width: u32) -> Vec<u32> {
    let w = width as usize;
    (0..census.len()).map(|i| census[(i / w).saturating_sub(1) * w + (i % w).saturating_sub(1)]).collect()
}

/// Parity of one scene: `Ok` with a one-line report, or `Err` saying what failed. `name` names
/// the report and, when `failures` is given, the expected, actual and diff images written there
/// on a failure; `max_masked` is the share of the image the mask may cover.
pub fn check(
    ctx: &Renderer,
    name: &str,
    s: &Scene,
    max_masked: f64,
    failures: Option<&Path>,
) -> Result<String, String> {
    let s = s.clone();
    let gpu = Backend::Gpu(ctx).render(&Request::new(&s)).map_err(|e| format!("{name}: {e}"))?;
    let Frame { film: reference, census: ref_census, stats } = cpu_render(&s)?;
    let ref_counts = stats.counts;
    let criteria = Criteria::default();
    let masks = cpu::sensitivity_masks(&s, MASK_DELTA, 1.0 / 255.0, COUNT_MARGIN);
    let mask = masks.image;
    let masked = mask.iter().filter(|m| **m).count();
    let c = compare(&reference, &gpu.film, Some(&mask), s.render.tonemap, &criteria.tolerance);
    let report = format!("{name}: {c}; rays gpu {:?} cpu {:?}", gpu.stats.counts, ref_counts);
    // Every failure of a rendered scene writes its expected, actual and diff images, whichever
    // check failed.
    let fail = |why: String| -> Result<String, String> {
        match failures {
            Some(dir) => {
                let _ = write_diff_images(dir, name, &reference, &gpu.film, &s.render);
                Err(format!("{report}: {why} (images in {})", dir.display()))
            }
            None => Err(format!("{report}: {why}")),
        }
    };
    if !c.passes(&criteria) {
        return fail("FAILED".into());
    }
    if masked as f64 > max_masked * mask.len() as f64 {
        return fail(format!("the sensitivity mask covers {masked} pixels, over {max_masked}"));
    }
    // The counts are compared where the images agree closely (outside the image's mask, within
    // 1/255 displayed and 1e-3 linear, the stability suite's agreement on tame paths: the
    // criteria allow 0.5% of pixels outside, and a sample whose path parted ways shows there)
    // and where the reference's counts are stable (`masks.counts`).
    let close = Tolerance { linear: Some(1e-3), ..criteria.tolerance };
    let count_mask: Vec<bool> = (0..mask.len())
        .map(|i| {
            let (e, a) = (reference.pixels[i].map(f64::from), gpu.film.pixels[i]);
            mask[i] || masks.counts[i] || close.check(e, a, s.render.tonemap).is_err()
        })
        .collect();
    let counts = match check_counts(&gpu, &ref_counts, &ref_census, &count_mask) {
        Ok(counts) => counts,
        Err(e) => return fail(e),
    };
    // Negative controls: each must fail where the real check passed. A control whose input is
    // the real input for this scene (a uniform census or image, a scene already at depth 0
    // without shadows) cannot differ from the real check, so it is skipped and the report says
    // so, rather than failing a scene that passed.
    let mut skipped = Vec::new();
    let moved = shifted_census(&ref_census, s.render.width);
    if moved == ref_census {
        skipped.push("census shifted by one pixel (the census is uniform)");
    } else if check_counts(&gpu, &ref_counts, &moved, &count_mask).is_ok() {
        return fail("negative control passed: census shifted by one pixel".into());
    }
    let mut bare = s.clone();
    bare.render.max_depth = 0;
    bare.lights.iter_mut().for_each(|l| l.shadows = false);
    let Frame { census: bare_census, stats: bare_stats, .. } = cpu_render(&bare)?;
    let bare_counts = bare_stats.counts;
    if bare_census == ref_census {
        skipped.push("counts of depth 0 without shadows (the scene traces no other rays)");
    } else if check_counts(&gpu, &bare_counts, &bare_census, &count_mask).is_ok() {
        return fail("negative control passed: counts of depth 0 without shadows".into());
    }
    // Through the very same comparator and mask.
    let moved_film = shifted_by_one_pixel(&reference);
    if moved_film.pixels == reference.pixels {
        skipped.push("reference shifted by one pixel (the image is uniform)");
    } else {
        let shifted = compare(&moved_film, &gpu.film, Some(&mask), s.render.tonemap, &criteria.tolerance);
        if shifted.passes(&criteria) {
            return fail(format!("negative control passed: reference shifted by one pixel: {shifted}"));
        }
    }
    let other = match recoloured(&s) {
        Ok(other) => Some(other),
        Err(_) => {
            skipped.push("a seen material recoloured (no primary ray hits anything)");
            None
        }
    };
    if let Some(other) = other {
        let wrong = cpu_render(&other)?.film;
        if wrong.pixels == reference.pixels {
            skipped.push("a seen material recoloured (the recolouring changes no pixel)");
        } else {
            let recol = compare(&wrong, &gpu.film, Some(&mask), s.render.tonemap, &criteria.tolerance);
            if recol.passes(&criteria) {
                return fail(format!("negative control passed: a seen material recoloured: {recol}"));
            }
        }
    }
    let mut report = format!("{report}; {counts}");
    if !skipped.is_empty() {
        report += &format!("; negative controls that cannot differ here, skipped: {}", skipped.join(", "));
    }
    Ok(report)
}

/// `s` rendered whole by the CPU reference (which fails only where the film cannot be held).
fn cpu_render(s: &Scene) -> Result<Frame, String> {
    Backend::Cpu.render(&Request::new(s)).map_err(|e| format!("the CPU reference: {e}"))
}
