//! `whitted bench --spheres`: from how many spheres on the BVH beats the flat sphere list on
//! this adapter (`Tuning::bvh_spheres_from`). For each count, a generated grid of spheres on a
//! plane, lit with shadows and partly mirrored, rendered by two renderers on one device that
//! differ only in where the spheres go, in interleaved rounds. The two images must be equal bit
//! for bit (the sphere test is the same function on the same data); a row says so.

use std::sync::Arc;

use glam::DVec3;

use crate::gpu::{Kernel, Renderer, Tuning};
use crate::scene::{
    Camera, Light, LightKind, Material, MaterialKind, Plane, Projection, RenderSettings, Scene, Sphere,
};

use super::{BenchError, median};

/// The sphere counts timed by default: around the register path's limit (16) and the
/// small-scene block's (64), and on to the sizes of real scenes.
pub const DEFAULT_COUNTS: [usize; 10] = [4, 8, 16, 17, 20, 24, 32, 64, 256, 4096];

#[derive(Clone, Debug, serde::Serialize)]
pub struct SpheresRow {
    pub spheres: usize,
    pub width: u32,
    pub height: u32,
    /// Median GPU ms with the spheres in the flat list and in the BVH.
    pub flat_ms: f64,
    pub bvh_ms: f64,
    /// Whether the two renders gave the same image bit for bit.
    pub identical: bool,
}

/// `n` unit-spaced spheres of radius 0.4 in a square grid on a matte floor, every third one a
/// mirror, under one shadow-casting point light, seen from above at an angle so that the far
/// rows reflect the near ones: a scene whose cost is the sphere tests.
pub fn grid_scene(n: usize, size: u32) -> Scene {
    let side = (n as f64).sqrt().ceil() as usize;
    let half = side as f64 / 2.0;
    let eye = DVec3::new(0.0, 0.8 * side as f64 + 2.0, 1.1 * side as f64 + 3.0);
    let render = RenderSettings { width: size, height: size, max_depth: 3, ..RenderSettings::default() };
    let view_distance = 0.5 * size as f64 / (0.5 * 50f64.to_radians()).tan();
    let camera = Camera::new(Projection::Pinhole { view_distance }, eye, DVec3::ZERO, DVec3::Y, 1.0)
        .expect("the eye is above the grid");
    let mut s = Scene::new(render, camera);
    s.ambient = DVec3::splat(0.3);
    s.lights.push(Light {
        kind: LightKind::Point { position: DVec3::new(side as f64, 3.0 * side as f64, side as f64) },
        radiance: DVec3::splat(3.0),
        shadows: true,
    });
    let matte = s.add_material(Material {
        ka: 0.25,
        kd: 0.75,
        cd: DVec3::new(0.8, 0.7, 0.5),
        ..Material::unlit(MaterialKind::Matte)
    });
    let phong = s.add_material(Material {
        ka: 0.25,
        kd: 0.6,
        cd: DVec3::new(0.2, 0.4, 0.9),
        ks: 0.3,
        exp: 20.0,
        ..Material::unlit(MaterialKind::Phong)
    });
    let mirror = s.add_material(Material {
        ka: 0.1,
        kd: 0.2,
        cd: DVec3::ONE,
        ks: 0.2,
        exp: 50.0,
        kr: 0.7,
        ..Material::unlit(MaterialKind::Reflective)
    });
    s.planes.push(Plane { point: DVec3::ZERO, normal: DVec3::Y, material: matte, casts_shadows: true });
    for i in 0..n {
        let (x, z) = ((i % side) as f64 - half + 0.5, (i / side) as f64 - half + 0.5);
        let material = if i % 3 == 2 { mirror } else { phong };
        s.spheres.push(Sphere { center: DVec3::new(x, 0.4, z), radius: 0.4, material, casts_shadows: true });
    }
    s
}

/// Times `grid_scene(n)` for each of `counts` at `size` x `size`, the flat list against the
/// BVH, `runs` interleaved rounds after a warm-up round.
pub fn run(renderer: &Renderer, counts: &[usize], size: u32, runs: usize) -> Result<Vec<SpheresRow>, BenchError> {
    let ctx = Arc::clone(renderer.context());
    let with = |from| Renderer::with_tuning(Arc::clone(&ctx), Tuning { bvh_spheres_from: from, ..*renderer.tuning() });
    let (flat, bvh) = (with(usize::MAX), with(1));
    let mut rows = Vec::new();
    for &n in counts {
        let s = grid_scene(n, size);
        let (mut flat_ms, mut bvh_ms) = (Vec::new(), Vec::new());
        let mut identical = true;
        for round in 0..=runs.max(1) {
            let a = flat.render_with(&s, Kernel::Specialised, &mut |_, _| {})?;
            let b = bvh.render_with(&s, Kernel::Specialised, &mut |_, _| {})?;
            identical &= a.film.pixels == b.film.pixels;
            if round > 0 {
                flat_ms.push(a.gpu_ms.unwrap_or(a.wall_ms));
                bvh_ms.push(b.gpu_ms.unwrap_or(b.wall_ms));
            }
        }
        rows.push(SpheresRow {
            spheres: n,
            width: size,
            height: size,
            flat_ms: median(flat_ms),
            bvh_ms: median(bvh_ms),
            identical,
        });
    }
    Ok(rows)
}

pub fn markdown(adapter: &str, runs: usize, rows: &[SpheresRow]) -> String {
    let mut s = format!(
        "Adapter: {adapter}. Median GPU ms of {runs} interleaved rounds; spheres on a grid (`bench::spheres::grid_scene`), depth 3, shadows.\n\n"
    );
    s.push_str("| spheres | size | flat ms | BVH ms | BVH / flat | same image |\n|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {}x{} | {:.2} | {:.2} | {:.2} | {} |\n",
            r.spheres,
            r.width,
            r.height,
            r.flat_ms,
            r.bvh_ms,
            r.bvh_ms / r.flat_ms,
            if r.identical { "yes" } else { "NO" }
        ));
    }
    s
}
