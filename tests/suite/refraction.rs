//! The book's Transparent (Suffern ch. 27) against closed forms, on both back ends, each with
//! the formula it checks and a negative control: a slab at normal incidence in front of an
//! emitter, its depth limit, total internal reflection on either side of the critical angle,
//! a camera inside the glass, and the stack's overflow rule.

use crate::common;

use common::*;
use glam::DVec3;
use whitted::scene::{Material, Projection, Scene};

pub(crate) const N: u32 = 9;

/// An orthographic camera at z = 10 looking down -z at a slab of `m` between the planes z = 1
/// (normal +z, facing the camera) and z = 0 (normal -z: its outside is below), with an emissive
/// plane of radiance `le` at z = -5 behind it; no lights, no ambient, a black background.
/// tests/suite/dielectric.rs uses it too.
pub(crate) fn slab_of(m: Material, le: DVec3, max_depth: u32) -> Scene {
    let cam = camera(Projection::Orthographic, DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y, 0.01);
    let mut s = scene(N, N, cam);
    s.render.max_depth = max_depth;
    let g = s.add_material(m);
    let e = s.add_material(emissive(le));
    s.planes.push(plane(DVec3::Z, DVec3::Z, g));
    s.planes.push(plane(DVec3::ZERO, -DVec3::Z, g));
    s.planes.push(plane(DVec3::new(0.0, 0.0, -5.0), DVec3::Z, e));
    s
}

/// `slab_of` the book's Transparent.
fn slab(kr: f64, kt: f64, ior: f64, le: DVec3, max_depth: u32) -> Scene {
    slab_of(glass(kr, kt, ior), le, max_depth)
}

/// Through the slab at normal incidence with no mirror part (kr = 0): entering, the book
/// scales the transmitted ray by kt / ior^2; leaving (eta = 1 / ior), by kt * ior^2; so
///     L = kt^2 * Le
/// once the depth reaches 2 (front face at depth 0, back at 1, the emitter at 2). At depth 1
/// the back face may spawn nothing: black, and every pixel's path is counted as cut. Controls:
/// one crossing's weight (kt / ior^2 * Le) and no 1/eta^2 scaling at all are both rejected only
/// where they differ, so ior = 1.5 makes them differ.
#[test]
fn a_slab_at_normal_incidence_transmits_kt_squared() {
    let (kt, ior, le) = (0.8, 1.5, DVec3::new(1.0, 0.5, 0.25));
    let expected = kt * kt * le;
    for b in backends() {
        let (film, counts) = render(b, &slab(0.0, kt, ior, le, 2));
        check_uniform(&film, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{}: {e}", b.name()));
        assert!(check_uniform(&film, kt / (ior * ior) * le, b.rel_tol()).is_err(), "control: one crossing");
        assert!(
            check_uniform(&film, kt / (ior * ior) * kt / (ior * ior) * le, b.rel_tol()).is_err(),
            "control: 1/eta^2 both ways"
        );
        let pixels = (N * N) as u64;
        assert_eq!(
            (counts.refracted, counts.reflected, counts.cut, counts.dropped),
            (2 * pixels, 0, 0, 0),
            "{}",
            b.name()
        );

        let (film, counts) = render(b, &slab(0.0, kt, ior, le, 1));
        check_uniform(&film, DVec3::ZERO, b.rel_tol()).unwrap_or_else(|e| panic!("{} at depth 1: {e}", b.name()));
        assert_eq!((counts.refracted, counts.cut), (pixels, pixels), "{} at depth 1", b.name());
    }
}

/// With a mirror part, the slab's two faces reflect into each other: each round trip inside
/// weighs kr^2 (the inside reflection off each face) and the way out adds nothing new, so with
/// an emitter behind and a black background in front
///     L = kt^2 Le * sum_{k=0..K} kr^(2k),
/// where K round trips fit the depth: the first path takes depth 2, each round trip 2 more,
/// so K = (max_depth - 2) / 2. The reflections toward the camera leave through the front face
/// into the black background and add nothing. Control: the sum one term short.
#[test]
fn a_slab_with_a_mirror_part_adds_its_inside_round_trips_by_depth() {
    let (kr, kt, ior, le) = (0.3f64, 0.7, 1.5, DVec3::splat(1.0));
    let partial = |k: i32| kt * kt * le * (0..=k).map(|i| kr.powi(2 * i)).sum::<f64>();
    for b in backends() {
        for depth in [2u32, 4, 6, 9] {
            let k = (depth as i32 - 2) / 2;
            let (film, counts) = render(b, &slab(kr, kt, ior, le, depth));
            check_uniform(&film, partial(k), b.rel_tol()).unwrap_or_else(|e| panic!("{} depth {depth}: {e}", b.name()));
            if k > 0 {
                assert!(
                    check_uniform(&film, partial(k - 1), b.rel_tol()).is_err(),
                    "control: one round trip short at {depth}"
                );
            }
            assert_eq!(counts.dropped, 0);
        }
    }
}

/// A camera inside a glass half-space (below the plane y = 0, normal +y: its outside is above),
/// looking up at the plane at `angle` degrees from its normal, with the background `bg` above
/// and an emitter of radiance `le` far below. Leaving glass of index 1.5 the critical angle is
/// asin(1 / 1.5) = 41.81 degrees: below it the ray leaves with weight kt * ior^2 (kr = 0) and
/// sees the background; above it the book returns the whole reflected ray, which goes down to
/// the emitter:
///     L = kt ior^2 bg  (angle < 41.81),   L = le  (angle > 41.81).
fn inside(angle: f64) -> Scene {
    half_space_of(glass(0.0, 0.5, 1.5), angle)
}

/// A camera inside a half-space of `m` (below y = 0, normal +y) looking up at the plane at
/// `angle` degrees from its normal, the background (0.2, 0.4, 0.6) above and an emitter of
/// (1, 0.9, 0.8) 50 units below; depth 3. tests/suite/dielectric.rs uses it too.
pub(crate) fn half_space_of(m: Material, angle: f64) -> Scene {
    let a = angle.to_radians();
    let eye = DVec3::new(0.0, -1.0, 0.0);
    let cam = camera(Projection::Orthographic, eye, eye + DVec3::new(a.sin(), a.cos(), 0.0), DVec3::Z, 1e-4);
    let mut s = scene(N, N, cam);
    s.render.background = DVec3::new(0.2, 0.4, 0.6);
    s.render.max_depth = 3;
    let g = s.add_material(m);
    let e = s.add_material(emissive(DVec3::new(1.0, 0.9, 0.8)));
    s.planes.push(plane(DVec3::ZERO, DVec3::Y, g));
    s.planes.push(plane(DVec3::new(0.0, -50.0, 0.0), DVec3::Y, e));
    s
}

#[test]
fn total_internal_reflection_past_the_critical_angle_returns_the_whole_reflection() {
    let leaves = 0.5 * 1.5 * 1.5 * DVec3::new(0.2, 0.4, 0.6);
    let reflects = DVec3::new(1.0, 0.9, 0.8);
    for b in backends() {
        for angle in [20.0, 41.0, 41.7] {
            let (film, counts) = render(b, &inside(angle));
            check_uniform(&film, leaves, b.rel_tol()).unwrap_or_else(|e| panic!("{} at {angle}: {e}", b.name()));
            assert_eq!((counts.refracted, counts.reflected), ((N * N) as u64, 0), "{} at {angle}", b.name());
        }
        for angle in [41.9, 45.0, 70.0] {
            let (film, counts) = render(b, &inside(angle));
            check_uniform(&film, reflects, b.rel_tol()).unwrap_or_else(|e| panic!("{} at {angle}: {e}", b.name()));
            assert!(check_uniform(&film, 0.0 * reflects, b.rel_tol()).is_err(), "control: TIR returning nothing");
            assert_eq!((counts.refracted, counts.reflected), (0, (N * N) as u64), "{} at {angle}", b.name());
        }
    }
}

/// Two glass half-spaces facing each other across a gap (z < -1 and z > 1, their surfaces'
/// normals pointing into the gap), the pinhole camera between them: every eye ray bounces
/// between the two surfaces. With kr = 0.9 against kt / ior^2 = 0.1 / 1.44 the kernel follows
/// the reflection and pushes the transmitted ray, which enters its half-space, meets nothing more
/// and returns the background `bg`. Each hit below max_depth D pushes one, so D pushes in all:
///     reference (recursion)  L = sum_{d=0..D-1} kr^d * w * bg,   w = kt / ior^2,
///     GPU, D > S             the first S terms only, and D - S branches dropped a pixel,
/// where S = 32 (`STACK_SIZE`) is the most a kernel specialised to the scene keeps (it keeps
/// `max_depth` entries up to that). Control: at D = 12 nothing is dropped and the two agree; the
/// GPU's image at D = 40 is not the full sum (the check tells the two apart).
#[test]
fn a_stack_too_shallow_drops_branches_and_counts_them() {
    let (kr, kt, ior, bg) = (0.9f64, 0.1, 1.2, DVec3::splat(0.5));
    let w = kt / (ior * ior);
    let sum = |terms: i32| (0..terms).map(|d| kr.powi(d) * w).sum::<f64>() * bg;
    let facing = |max_depth: u32| {
        let mut s = scene(N, N, pinhole_down_z(DVec3::ZERO, 1.0, 0.2));
        s.render.max_depth = max_depth;
        s.render.background = bg;
        let g = s.add_material(glass(kr, kt, ior));
        s.planes.push(plane(DVec3::new(0.0, 0.0, -1.0), DVec3::Z, g));
        s.planes.push(plane(DVec3::new(0.0, 0.0, 1.0), -DVec3::Z, g));
        s
    };
    let pixels = (N * N) as u64;
    let stack = whitted::scene::STACK_SIZE;
    for b in backends() {
        let (film, counts) = render(b, &facing(40));
        let want = if matches!(b, Backend::Cpu) { sum(40) } else { sum(stack as i32) };
        check_uniform(&film, want, b.rel_tol()).unwrap_or_else(|e| panic!("{} at depth 40: {e}", b.name()));
        let dropped = if matches!(b, Backend::Cpu) { 0 } else { (40 - stack as u64) * pixels };
        assert_eq!((counts.dropped, counts.refracted), (dropped, 40 * pixels), "{}", b.name());
        if !matches!(b, Backend::Cpu) {
            assert!(check_uniform(&film, sum(40), b.rel_tol()).is_err(), "control: the dropped terms are missing");
        }
        let (film, counts) = render(b, &facing(12));
        check_uniform(&film, sum(12), b.rel_tol()).unwrap_or_else(|e| panic!("{} at depth 12: {e}", b.name()));
        assert_eq!(counts.dropped, 0, "{}", b.name());
    }
}

/// The loader: a transparent object that is not closed (a rectangle) is warned about, naming
/// the object and the material, and a closed one (a box, a solid cylinder) is not. An `ior` of
/// 0 is one error naming the key and its line.
#[test]
fn the_loader_warns_of_open_transparent_objects_and_rejects_a_zero_index() {
    let head = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.glass]\ntype = \"transparent\"\n";
    let load = |objects: &str| whitted::load_str(&format!("{head}{objects}"), std::path::Path::new("t.toml"));
    let open =
        load("[[objects]]\ntype = \"rectangle\"\np0 = [0, 0, 0]\na = [1, 0, 0]\nb = [0, 1, 0]\nmaterial = \"glass\"\n")
            .unwrap();
    assert!(
        open.warnings
            .iter()
            .any(|w| w.contains("objects[0]") && w.contains("glass") && w.contains("not closed (4 edge(s)")),
        "{:?}",
        open.warnings
    );
    for closed in [
        "[[objects]]\ntype = \"box\"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\nmaterial = \"glass\"\n",
        "[[objects]]\ntype = \"cylinder\"\ny0 = 0\ny1 = 1\nradius = 1\nsolid = true\nmaterial = \"glass\"\ntransform = { rotate_x = 30 }\n",
    ] {
        let s = load(closed).unwrap();
        assert!(s.warnings.iter().all(|w| !w.contains("not closed")), "{closed}: {:?}", s.warnings);
    }
    let e = whitted::load_str(&format!("{head}ior = 0.0\n"), std::path::Path::new("t.toml")).unwrap_err().to_string();
    assert!(e.contains("t.toml:7") && e.contains("materials.glass.ior") && e.contains("positive"), "{e}");
}

/// A camera inside a closed glass box (ior 1.5, kr = 0, kt = 0.5) looking at one face, with a
/// field of view narrow enough that no ray meets a face past the critical angle (41.8 degrees):
/// every ray leaves through that face with weight kt * ior^2 and sees the background, so
///     L = kt ior^2 bg = 1.125 bg
/// on every pixel; the ray starts inside, which the kernel learns only from the normal it meets.
/// Control: the weight of a ray entering (kt / ior^2) is rejected.
#[test]
fn a_camera_inside_a_closed_glass_box_sees_out_through_it() {
    let bg = DVec3::new(0.2, 0.3, 0.4);
    let mut s = scene(N, N, pinhole_down_z(DVec3::ZERO, 1.0, 0.05));
    s.render.background = bg;
    s.render.max_depth = 2;
    let g = s.add_material(glass(0.0, 0.5, 1.5));
    let mut tris = Vec::new();
    whitted::scene::shapes::aabox(DVec3::splat(-1.0), DVec3::splat(1.0), &mut tris);
    s.triangles.extend(tris.into_iter().map(|(v, _)| triangle(v, g)));
    for b in backends() {
        let (film, counts) = render(b, &s);
        check_uniform(&film, 1.125 * bg, b.rel_tol()).unwrap_or_else(|e| panic!("{}: {e}", b.name()));
        assert!(check_uniform(&film, 0.5 / 2.25 * bg, b.rel_tol()).is_err(), "control: the entering weight");
        assert_eq!((counts.refracted, counts.reflected), ((N * N) as u64, 0), "{}", b.name());
    }
}

/// Nested and touching transparent objects: a glass sphere (ior 1.5) inside a glass box of
/// another index (1.2), the sphere touching the box's bottom face from inside, over a matte
/// floor with a light, seen from outside. Each surface's own normal says which side is inside, so a ray
/// crosses the box into "outside" (of the sphere) glass and then the sphere: no closed form,
/// but the kernel must match the recursive reference pixel by pixel and count for count
/// (`whitted::parity::check`, with its own controls), and drop nothing.
#[test]
fn nested_and_touching_glass_matches_the_reference() {
    let Some(gpu) = gpu() else { return };
    let mut s = scene(48, 48, pinhole_down_z(DVec3::new(0.3, 0.6, 6.0), 1.0, 0.02));
    s.render.max_depth = 8;
    s.render.background = DVec3::new(0.5, 0.6, 0.8);
    s.ambient = DVec3::splat(0.2);
    s.lights.push(point_light(DVec3::new(3.0, 6.0, 5.0), DVec3::splat(2.0), true));
    let sphere_glass = s.add_material(glass(0.1, 0.9, 1.5));
    let box_glass = s.add_material(glass(0.1, 0.9, 1.2));
    let floor = s.add_material(matte(0.3, 0.7, DVec3::new(0.8, 0.3, 0.2)));
    let mut tris = Vec::new();
    whitted::scene::shapes::aabox(DVec3::new(-1.0, -1.0, -1.0), DVec3::new(1.0, 1.0, 1.0), &mut tris);
    s.triangles.extend(tris.into_iter().map(|(v, _)| triangle(v, box_glass)));
    s.spheres.push(sphere(DVec3::new(0.0, -0.4, 0.0), 0.6, sphere_glass));
    // Below the box, not at its bottom face: coplanar surfaces would make which is hit first a
    // matter of rounding.
    s.planes.push(plane(DVec3::new(0.0, -1.25, 0.0), DVec3::Y, floor));
    let report = whitted::parity::check(gpu, "nested-glass", &s, whitted::parity::MAX_MASKED, None)
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{report}");
    assert!(report.contains("refracted rays gpu"), "{report}");
}
