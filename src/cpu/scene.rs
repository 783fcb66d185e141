//! Queries over the whole scene in f64, brute force over every object: the closest hit and
//! shadow-ray occlusion. GPU twin: `closest_hit` and `occluded` in shaders/scene.wgsl (which
//! walks a BVH where the scene has one); the per-primitive tests are in `intersect`.

use super::intersect::{Hit, T_MAX, TMin, plane_beyond, quadric_beyond, sphere_beyond, triangle_beyond};
use crate::camera::Ray;
use crate::scene::Scene;

/// The closest hit along `ray` before `t_max`, over every object (brute force).
pub fn closest_hit(scene: &Scene, ray: &Ray) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    let mut t_max = T_MAX;
    let mut take = |h: Option<Hit>, t_max: &mut f64| {
        if let Some(h) = h {
            *t_max = h.t;
            best = Some(h);
        }
    };
    let e = TMin::of(scene.render.ray_offset);
    for s in &scene.spheres {
        take(sphere_beyond(s, ray, e.sphere, t_max), &mut t_max);
    }
    for p in &scene.planes {
        take(plane_beyond(p, ray, e.plane, t_max), &mut t_max);
    }
    for q in &scene.quadrics {
        take(quadric_beyond(q, ray, e.quadric, t_max), &mut t_max);
    }
    for t in &scene.triangles {
        take(triangle_beyond(t, ray, e.triangle, t_max), &mut t_max);
    }
    best
}

/// Whether any shadow-casting object lies along `ray` before `t_max`.
pub fn occluded(scene: &Scene, ray: &Ray, t_max: f64) -> bool {
    let e = TMin::of(scene.render.ray_offset);
    scene.spheres.iter().any(|s| s.casts_shadows && sphere_beyond(s, ray, e.sphere, t_max).is_some())
        || scene.planes.iter().any(|p| p.casts_shadows && plane_beyond(p, ray, e.plane, t_max).is_some())
        || scene.quadrics.iter().any(|q| q.casts_shadows && quadric_beyond(q, ray, e.quadric, t_max).is_some())
        || scene.triangles.iter().any(|t| t.casts_shadows && triangle_beyond(t, ray, e.triangle, t_max).is_some())
}
