//! The two ray-offset strategies side by side (`scene::RayOffset`), on both back ends: the
//! error-bound offset is right at every scale; the book's fixed kEpsilon is not, which is why
//! it is kept only as a named strategy for comparison.

use crate::common;

use std::f64::consts::PI;

use common::*;
use glam::DVec3;
use whitted::scene::RayOffset;

/// A camera at the centre of a mirror sphere of radius `radius`, light at the centre:
/// every hit is head-on, so (as in stability.rs) every pixel is
///     L = direct * (1 - (kr cr)^(D+1)) / (1 - kr cr),  direct = ka cd La + kd cd / pi * ls.
fn inside_mirror(radius: f64, offset: RayOffset) -> (whitted::scene::Scene, DVec3) {
    let (ka, kd, cd, kr) = (0.2, 0.5, DVec3::new(0.9, 0.6, 0.3), 0.5);
    let (la, ls) = (DVec3::splat(0.3), DVec3::splat(2.0));
    let centre = DVec3::new(0.25, -0.5, 0.125) * radius;
    let mut s = scene(16, 16, pinhole_down_z(centre, 1.0, 2.0 / 16.0));
    s.render.max_depth = 3;
    s.render.ray_offset = offset;
    s.render.background = DVec3::new(0.0, 0.0, 7.0);
    s.ambient = la;
    s.lights.push(point_light(centre, ls, true));
    let m = s.add_material(reflective(matte(ka, kd, cd), kr, DVec3::ONE));
    s.spheres.push(sphere(centre, radius, m));
    let direct = ka * cd * la + kd * cd / PI * ls;
    (s, direct * (1.0 - kr.powi(4)) / (1.0 - kr))
}

#[test]
fn error_bound_offsets_hold_at_every_scale() {
    for b in backends() {
        for radius in [1e-4, 1e-2, 1.0, 1e2, 1e4] {
            let (s, expected) = inside_mirror(radius, RayOffset::ErrorBound);
            let (film, _) = render(b, &s);
            check_uniform(&film, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{} r={radius:e}: {e}", b.name()));
        }
    }
}

/// A sphere smaller than kEpsilon = 1e-3 is invisible from inside under the book's strategy:
/// every hit has t = r < 1e-3 and is discarded, so the image is the background. This is the
/// documented failure the strategy is kept to demonstrate; at r = 1 both strategies agree.
#[test]
fn book_epsilon_loses_geometry_smaller_than_epsilon() {
    for b in backends() {
        let (s, _) = inside_mirror(1e-4, RayOffset::BookEpsilon);
        let (film, _) = render(b, &s);
        check_uniform(&film, s.render.background, b.rel_tol()).unwrap_or_else(|e| panic!("{}: {e}", b.name()));

        let (s, expected) = inside_mirror(1.0, RayOffset::BookEpsilon);
        let (film, _) = render(b, &s);
        check_uniform(&film, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{} r=1: {e}", b.name()));
    }
}
