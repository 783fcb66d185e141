//! Grazing and tangent rays.

use super::*;

/// An orthographic camera looking down -z: pixel centre (px, py) of a W x H image with pixel
/// size 1 starts at x = px + 0.5 - W/2, y = H/2 - py - 0.5 (exact in f32 and f64).
fn ortho_down_z(width: u32, height: u32, eye: DVec3) -> whitted::scene::Scene {
    let cam = camera(Projection::Orthographic, eye, eye - DVec3::Z, DVec3::Y, 1.0);
    scene(width, height, cam)
}

/// Rays parallel to a plane, in it (the middle row) and above and below it: the plane is seen
/// edge-on, a set of measure zero, so every ray misses and every pixel is the background.
/// Rays through a sphere's centre and tangent to it: a 5 x 1 image whose centres lie at
/// x = -2, -1, 0, 1, 2 against a sphere of radius 1 at the origin: the centre ray hits head-on
/// (radiance kd cd / pi * ls with the light behind the camera), the rays at |x| = 2 miss, and
/// the exactly tangent rays at |x| = 1 may go either way but must be finite. Rays at 0.999 and
/// 1.001 of the radius (a sphere of radius 1/0.999 and 1/1.001) hit and miss.
#[test]
fn grazing_and_tangent_rays() {
    let bg = DVec3::new(0.0, 0.0, 3.0);
    for b in backends() {
        // In and beside the plane y = 0, parallel to it.
        let mut s = ortho_down_z(8, 7, DVec3::new(0.0, 0.0, 10.0));
        s.render.background = bg;
        s.lights.push(point_light(DVec3::new(0.0, 5.0, 10.0), DVec3::ONE, true));
        let m = s.add_material(matte(0.2, 0.7, DVec3::X));
        s.ambient = DVec3::ONE;
        s.planes.push(plane(DVec3::ZERO, DVec3::Y, m));
        let (film, _) = render(b, &s);
        check_uniform(&film, bg, b.rel_tol()).unwrap_or_else(|e| panic!("{} parallel to the plane: {e}", b.name()));
        // Negative control: tilt the plane by 1e-3 and it is seen.
        s.planes[0].normal = DVec3::new(0.0, 1.0, 1e-3).normalize();
        let (film, _) = render(b, &s);
        assert!(check_uniform(&film, bg, b.rel_tol()).is_err(), "{}: tilted plane not seen", b.name());

        for (radius, centre_hits, edge_hits) in
            [(1.0, true, None), (1.0 / 0.999, true, Some(true)), (1.0 / 1.001, true, Some(false))]
        {
            let mut s = ortho_down_z(5, 1, DVec3::new(0.0, 0.0, 10.0));
            s.render.background = bg;
            s.lights.push(point_light(DVec3::new(0.0, 0.0, 1e4), DVec3::ONE, true));
            let m = s.add_material(matte(0.0, 0.7, DVec3::X));
            s.spheres.push(sphere(DVec3::ZERO, radius, m));
            let (film, _) = render(b, &s);
            let head_on = DVec3::X * 0.7 / PI;
            if centre_hits {
                check_rgb(film.get(2, 0), head_on, 1e-3)
                    .unwrap_or_else(|e| panic!("{} centre r={radius}: {e}", b.name()));
            }
            for x in [0, 4] {
                check_rgb(film.get(x, 0), bg, b.rel_tol()).unwrap_or_else(|e| panic!("{} |x| = 2: {e}", b.name()));
            }
            for x in [1, 3] {
                let p = rgb(film.get(x, 0));
                match edge_hits {
                    Some(true) => {
                        assert!(p.z == 0.0 && p.x > 0.0, "{} r={radius}: ray at 0.999 r missed: {p:?}", b.name())
                    }
                    Some(false) => check_rgb(film.get(x, 0), bg, b.rel_tol())
                        .unwrap_or_else(|e| panic!("{} 1.001 r: {e}", b.name())),
                    // Exactly tangent: a hit (the matte red surface, lit at n.wi ~ 0) or a miss
                    // (the blue background), nothing in between.
                    None => assert!(
                        p == bg || (p.y == 0.0 && p.z == 0.0 && p.x >= 0.0),
                        "{}: tangent ray gave {p:?}, neither a hit nor the background",
                        b.name()
                    ),
                }
            }
        }
    }
}
