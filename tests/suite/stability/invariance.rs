//! Scale and translation invariance of whole scenes.

use super::*;

/// A small scene (units of ~1): a matte floor plane, a matte and a Phong sphere, a mirror
/// sphere and a mirror rectangle (two triangles), a point light with shadows and a directional
/// one, seen from (0, 2.5, 8). Every position, radius, light position and the camera eye and
/// look_at are mapped by p -> offset + scale * p; the view distance and pixel size stay.
/// Radiance has no distance fall-off in this model, so the image is unchanged.
fn invariance_scene(scale: f64, offset: DVec3, red: DVec3) -> Scene {
    let at = |p: DVec3| offset + scale * p;
    let cam = camera(
        Projection::Pinhole { view_distance: 2.0 },
        at(DVec3::new(0.0, 2.5, 8.0)),
        at(DVec3::new(0.0, 0.8, 0.0)),
        DVec3::Y,
        0.03,
    );
    let mut s = scene(64, 64, cam);
    s.render.max_depth = 4;
    s.render.background = DVec3::new(0.1, 0.15, 0.2);
    s.ambient = DVec3::splat(0.4);
    s.lights.push(point_light(at(DVec3::new(4.0, 8.0, 5.0)), DVec3::splat(2.5), true));
    s.lights.push(Light {
        kind: LightKind::Directional { direction: DVec3::new(-0.3, 1.0, 0.2).normalize() },
        radiance: DVec3::splat(0.5),
        shadows: true,
    });
    let floor = s.add_material(matte(0.25, 0.75, DVec3::new(0.8, 0.8, 0.7)));
    let matte_ball = s.add_material(matte(0.25, 0.65, red));
    let shiny = s.add_material(phong(0.2, 0.6, DVec3::new(0.2, 0.4, 0.9), 0.4, DVec3::ONE, 30.0));
    let orb = s.add_material(reflective(phong(0.1, 0.2, DVec3::ONE, 0.2, DVec3::ONE, 50.0), 0.75, DVec3::ONE));
    let glass = s.add_material(reflective(matte(0.05, 0.1, DVec3::ONE), 0.8, DVec3::new(0.9, 1.0, 0.9)));
    s.planes.push(plane(at(DVec3::ZERO), DVec3::Y, floor));
    s.spheres.push(sphere(at(DVec3::new(-1.2, 1.0, 0.0)), scale * 1.0, matte_ball));
    s.spheres.push(sphere(at(DVec3::new(1.3, 0.7, 0.6)), scale * 0.7, shiny));
    s.spheres.push(sphere(at(DVec3::new(0.2, 0.5, 1.8)), scale * 0.5, orb));
    s.triangles.extend(rectangle(
        at(DVec3::new(-3.0, 0.0, -2.5)),
        scale * DVec3::new(6.0, 0.0, 0.0),
        scale * DVec3::new(0.0, 3.0, 0.0),
        glass,
    ));
    s
}

#[test]
fn scale_and_translation_invariance() {
    let red = DVec3::new(0.9, 0.2, 0.1);
    let dir = DVec3::new(1.0, -0.7, 0.4);
    let variants = [
        ("scaled 1e-3", 1e-3, DVec3::ZERO),
        ("scaled 1e3", 1e3, DVec3::ZERO),
        ("moved 1e3", 1.0, 1e3 * dir),
        ("moved 1e4", 1.0, 1e4 * dir),
        ("moved 1e5", 1.0, 1e5 * dir),
    ];
    for b in backends() {
        let base = invariance_scene(1.0, DVec3::ZERO, red);
        let max_exp = base.materials.iter().map(|m| m.exp).fold(0.0, f64::max);
        let (rel, outliers) = b.invariance_tol(max_exp);
        let (original, counts) = render(b, &base);
        // The scene exercises what it claims: reflections and shadow rays.
        assert!(counts.reflected > 0 && counts.shadow > 0, "{counts:?}");

        // Negative controls: the matte sphere's colour (every term of its radiance, and of its
        // reflections, is proportional to it) made 1.5 times the tolerance brighter must fail,
        // and so must 5% in one channel.
        let (just_above, _) = render(b, &invariance_scene(1.0, DVec3::ZERO, red * (1.0 + 1.5 * rel)));
        let moved = max_relative_error(&just_above, &original);
        assert!(moved > rel, "{}: the control moved pixels by {moved:e} only (tolerance {rel:e})", b.name());
        assert!(compare_images(&just_above, &original, rel, outliers).is_err(), "negative control: 1.5x the tolerance");
        let (recoloured, _) = render(b, &invariance_scene(1.0, DVec3::ZERO, DVec3::new(0.855, 0.2, 0.1)));
        assert!(compare_images(&recoloured, &original, rel, outliers).is_err(), "negative control: recoloured sphere");

        for (name, scale, offset) in variants {
            let (film, _) = render(b, &invariance_scene(scale, offset, red));
            assert_images_match(
                &format!("invariance-{}-{}", b.name(), name.replace(' ', "-")),
                &film,
                &original,
                rel,
                outliers,
                &base.render,
            );
        }
    }
}
