//! Shadow acne: a lit plane shows no self-shadowed pixel.

use super::*;

/// Pixels (x, y) whose radiance is not strictly above `ambient_only` in every channel.
fn unlit_pixels(film: &Film, ambient_only: DVec3) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for y in 0..film.height {
        for x in 0..film.width {
            let p = rgb(film.get(x, y));
            if !(p.x > ambient_only.x && p.y > ambient_only.y && p.z > ambient_only.z) {
                out.push((x, y));
            }
        }
    }
    out
}

/// A matte plane (through `point`, normal `n`) lit by a point light with shadows, nothing else;
/// the camera above it sees only the plane. The light is above the plane, so n.wi > 0 at every
/// visible point and, with nothing to cast a shadow, every pixel must be strictly brighter than
/// ambient alone (ka cd La): a point that shadows itself ("acne") shows exactly ambient.
fn acne_scene(point: DVec3, n: DVec3, scale: f64) -> Scene {
    let t1 = n.any_orthonormal_vector();
    let t2 = n.cross(t1);
    let eye = point + scale * (5.0 * n + 2.0 * t1);
    let cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, point, t2, 0.6 / 32.0);
    let mut s = scene(32, 32, cam);
    s.render.background = DVec3::splat(10.0);
    s.ambient = DVec3::splat(0.5);
    s.lights.push(point_light(point + scale * (2.0 * n - 3.0 * t2 + 1.0 * t1), DVec3::splat(1.5), true));
    let m = s.add_material(matte(0.3, 0.7, DVec3::new(0.8, 0.7, 0.6)));
    s.planes.push(plane(point, n, m));
    s
}

#[test]
fn lit_plane_shows_no_acne() {
    let ambient_only = 0.3 * DVec3::new(0.8, 0.7, 0.6) * 0.5;
    let tilted = DVec3::new(0.3, 1.0, -0.2).normalize();
    let odd = DVec3::new(-0.7, 0.2, 0.68).normalize();
    let cases = [
        (DVec3::ZERO, DVec3::Y, 1.0),
        (DVec3::ZERO, tilted, 1.0),
        (DVec3::new(1e3, -2e3, 5e2), tilted, 1.0),
        (DVec3::new(1e5, 3e4, -7e4), tilted, 1.0),
        (DVec3::new(-6e4, 1e5, 2e4), odd, 1.0),
        (DVec3::new(1e5, 3e4, -7e4), odd, 1e-3),
        (DVec3::new(0.5, 0.25, -0.125), odd, 1e3),
    ];
    for b in backends() {
        for (point, n, scale) in cases {
            let s = acne_scene(point, n, scale);
            let (film, counts) = render(b, &s);
            assert_eq!(counts.eye_hits, 32 * 32, "every pixel sees the plane");
            assert_eq!(counts.shadow, 32 * 32, "one shadow ray per pixel");
            let bad = unlit_pixels(&film, ambient_only);
            assert!(
                bad.is_empty(),
                "{}: plane at {point:?} n {n:?} x{scale}: {} acne pixels, first {:?}",
                b.name(),
                bad.len(),
                bad[0]
            );
        }
        // Negative control: a sphere between the light and part of the plane leaves pixels at
        // ambient only, and the checker finds them.
        let mut s = acne_scene(DVec3::ZERO, tilted, 1.0);
        let LightKind::Point { position } = s.lights[0].kind else { unreachable!() };
        let m = s.planes[0].material;
        s.spheres.push(sphere(0.5 * position, 0.3, m));
        let (film, _) = render(b, &s);
        let bad = unlit_pixels(&film, ambient_only);
        assert!(bad.len() > 10, "negative control: the shadowed pixels were not flagged ({})", bad.len());
    }
}
