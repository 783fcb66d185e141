//! The CPU reference tracer: f64, recursive, brute force over every object, rows in parallel.
//! Deliberately unlike the kernel (recursion instead of a throughput loop, f64 instead of f32,
//! world coordinates instead of eye-relative ones), so agreement between them means something.

pub mod intersect;
pub mod shade;

use rayon::prelude::*;

use crate::camera::primary_ray;
use crate::film::Film;
use crate::sampling::{sample_unit, sampler_code};
use crate::scene::Scene;
use crate::stats::RayCounts;

/// Renders `scene`; the film holds the mean linear radiance of each pixel's samples.
pub fn render(scene: &Scene) -> (Film, RayCounts) {
    render_offset(scene, (0.0, 0.0))
}

/// Like `render`, with every sample position moved by `offset` pixels: the sensitivity probe of
/// `sensitivity_mask`.
pub fn render_offset(scene: &Scene, offset: (f64, f64)) -> (Film, RayCounts) {
    let (w, h) = (scene.render.width, scene.render.height);
    let spp = scene.render.samples;
    let sampler = sampler_code(scene.render.sampler);
    let rows: Vec<(Vec<[f32; 3]>, RayCounts)> = (0..h)
        .into_par_iter()
        .map(|py| {
            let mut counts = RayCounts::default();
            let row = (0..w)
                .map(|px| {
                    let mut sum = glam::DVec3::ZERO;
                    for s in 0..spp {
                        let (sx, sy) = sample_unit(sampler, spp, s, px, py);
                        let ray = primary_ray(&scene.camera, w, h, px, py, sx + offset.0, sy + offset.1);
                        counts.eye += 1;
                        let l = shade::trace_ray(scene, &ray, 0, &mut counts);
                        if l.is_finite() {
                            sum += l;
                        } else {
                            counts.nonfinite += 1;
                        }
                    }
                    let mean = sum / spp as f64;
                    [mean.x as f32, mean.y as f32, mean.z as f32]
                })
                .collect();
            (row, counts)
        })
        .collect();
    let mut counts = RayCounts::default();
    let mut pixels = Vec::with_capacity((w * h) as usize);
    for (row, c) in rows {
        pixels.extend(row);
        counts.add(&c);
    }
    (Film { width: w, height: h, pixels }, counts)
}

/// Pixels whose f64 radiance is not a stable function of the ray: moving every sample by
/// `delta` pixels (in each of four diagonal directions) changes some channel by more than
/// `tolerance`, in linear radiance or after tone mapping (which can hide a jump between two
/// saturated values). There, hit/miss flips at silhouettes or chaotic multi-bounce paths make the
/// result depend on rounding, so an f32 renderer cannot be expected to agree; parity tests mask
/// them out and report how many. `delta` should exceed f32's direction error (~1e-5 pixel at
/// test sizes) by a margin.
pub fn sensitivity_mask(scene: &Scene, delta: f64, tolerance: f32) -> Vec<bool> {
    let tm = scene.render.tonemap;
    let (base, _) = render(scene);
    let mut mask = vec![false; base.pixels.len()];
    for (dx, dy) in [(delta, delta), (-delta, delta), (delta, -delta), (-delta, -delta)] {
        let (moved, _) = render_offset(scene, (dx, dy));
        for (i, (a, b)) in base.pixels.iter().zip(&moved.pixels).enumerate() {
            let (ta, tb) = (crate::film::tone_map(*a, tm), crate::film::tone_map(*b, tm));
            if (0..3).any(|k| (ta[k] - tb[k]).abs() > tolerance || (a[k] - b[k]).abs() > tolerance) {
                mask[i] = true;
            }
        }
    }
    mask
}
