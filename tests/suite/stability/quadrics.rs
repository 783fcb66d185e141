//! Exact cylinders and disks: a solid cylinder (its side and two caps, three quadrics) is closed,
//! so no ray slips out where the side meets a cap; and a thin far cylinder keeps its silhouette.

use super::*;
use whitted::scene::{Quadric, QuadricKind};

const EMISSION: DVec3 = DVec3::new(0.2, 0.6, 0.9);
const BACKGROUND: DVec3 = DVec3::new(1.0, 0.0, 0.0);

/// A solid cylinder of `radius` and `height` from `base` along unit `axis`: its side and its two
/// caps facing out, as the loader makes one (`solid = true`).
fn solid_cylinder(base: DVec3, axis: DVec3, radius: f64, height: f64, material: u32) -> Vec<Quadric> {
    let q = |kind, base, axis, height| Quadric { kind, base, axis, height, radius, material, casts_shadows: true };
    vec![
        q(QuadricKind::Cylinder, base, axis, height),
        q(QuadricKind::Disk, base, -axis, 0.0),
        q(QuadricKind::Disk, base + height * axis, axis, 0.0),
    ]
}

/// A scene holding only `quadrics`, emissive `EMISSION`, on the `BACKGROUND`.
fn quadric_scene(width: u32, height: u32, cam: whitted::scene::Camera, quadrics: &[Quadric]) -> Scene {
    let mut s = scene(width, height, cam);
    s.render.background = BACKGROUND;
    let m = s.add_material(emissive(EMISSION));
    s.quadrics.extend(quadrics.iter().map(|q| Quadric { material: m, ..*q }));
    s
}

/// Background pixels in six 64x64 90-degree views from `eye` along +-x, +-y, +-z.
fn background_seen_from(b: Backend, eye: DVec3, quadrics: &[Quadric]) -> usize {
    let mut background = 0;
    for w in [DVec3::X, -DVec3::X, DVec3::Y, -DVec3::Y, DVec3::Z, -DVec3::Z] {
        let cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, eye - w, up_for(w), 2.0 / 64.0);
        let (film, _) = render(b, &quadric_scene(64, 64, cam, quadrics));
        background += film.pixels.iter().filter(|&&p| rgb(p) == BACKGROUND).count();
    }
    background
}

/// Whether a 3x3 image from `eye` whose centre ray runs exactly toward `target` (the others
/// within ~1e-6 radians of it) shows the shape in every pixel.
fn seen_toward(b: Backend, eye: DVec3, target: DVec3, quadrics: &[Quadric]) -> bool {
    let w = (eye - target).normalize();
    let cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, target, up_for(w), 1e-6);
    let (film, _) = render(b, &quadric_scene(3, 3, cam, quadrics));
    film.pixels.iter().all(|&p| check_rgb(p, EMISSION, b.rel_tol()).is_ok())
}

/// Solid cylinders seen from inside, on a background of another colour: at the origin along y,
/// tilted about a random axis, and moved to 4096.5 and scaled by 10 (other f32 roundings). (a)
/// Six views covering every direction show no background; (b) rays aimed exactly at 96 points
/// of each rim, where side and cap meet and a test that is not closed lets rays out, and at 1e-7
/// of the height inside and outside the rim, all see the cylinder. Negative control: without
/// its top cap the cylinder shows background in (a), and a ray toward the missing cap's centre
/// finds the hole.
#[test]
fn solid_cylinders_are_closed_from_inside() {
    let tilt = DVec3::new(0.3, 1.0, -0.45).normalize();
    let cases = [
        ("along y", DVec3::ZERO, DVec3::Y, 1.0, 2.0, DVec3::new(0.1, 0.7, -0.2)),
        ("tilted", DVec3::new(0.5, -1.0, 0.25), tilt, 0.75, 3.0, DVec3::new(0.5, -1.0, 0.25) + 1.2 * tilt),
        (
            "moved",
            DVec3::splat(4096.5),
            tilt,
            10.0,
            20.0,
            DVec3::splat(4096.5) + 7.0 * tilt + DVec3::new(2.0, 0.0, 1.0),
        ),
    ];
    for b in backends() {
        for (name, base, axis, radius, height, eye) in cases {
            let shape = solid_cylinder(base, axis, radius, height, 0);
            assert_eq!(background_seen_from(b, eye, &shape), 0, "{}: {name}: background seen from inside", b.name());
            let (u, v) = (axis.any_orthonormal_vector(), axis.cross(axis.any_orthonormal_vector()));
            let mut targets = Vec::new();
            for k in 0..96 {
                let phi = 2.0 * PI * k as f64 / 96.0;
                let out = phi.cos() * u + phi.sin() * v;
                for z in [0.0, height] {
                    for shift in [0.0, 1e-7, -1e-7] {
                        targets.push(base + (z + shift * height) * axis + radius * (1.0 + shift) * out);
                    }
                }
            }
            let missed: Vec<_> = targets.iter().filter(|&&t| !seen_toward(b, eye, t, &shape)).collect();
            assert!(
                missed.is_empty(),
                "{}: {name}: {} of {} rays toward the rims slipped out, first toward {:?}",
                b.name(),
                missed.len(),
                targets.len(),
                missed[0]
            );
        }
        let (_, base, axis, radius, height, eye) = cases[0];
        let open = &solid_cylinder(base, axis, radius, height, 0)[..2];
        assert!(background_seen_from(b, eye, open) > 0, "{}: negative control: no hole seen", b.name());
        assert!(!seen_toward(b, eye, base + height * axis, open), "{}: negative control: hole not found", b.name());
    }
}
