//! Hard cases for numerical robustness: deep recursion, rays that start inside a mirror, tiny
//! far objects, whole scenes moved and scaled, self-shadowing, spawned rays re-hitting their own
//! surface, cracks in closed meshes, zero-area and sliver triangles, chaotic mirror paths (four
//! orbs). Written over `common::backends()` with each back end's tolerance, so the GPU joins by
//! being listed there. Every render goes through `common::render`, which also requires
//! `counts.nonfinite == 0` and finite pixels.

mod common;

use std::f64::consts::PI;

use common::*;
use glam::DVec3;
use whitted::compare::{Tolerance, compare};
use whitted::film::Film;
use whitted::scene::{Light, LightKind, Projection, Scene};

// ---------------------------------------------------------------------------------------------
// Parallel mirrors

/// Two parallel mirrors (see `common::parallel_mirrors`), recursion to depth 64. With local term
/// L_local at every hit and the last hit (depth D = max_depth) spawning no reflection,
///     L = sum_{i=0..D} kr^i L_local = L_local (1 - kr^(D+1)) / (1 - kr).
/// kr = 0.95 keeps one more bounce (kr^(D+1) L_local, >= 1.8e-3 of L at D = 64) far above every
/// back end's tolerance, so the D + 1 negative control is meaningful at every depth.
#[test]
fn parallel_mirrors_to_depth_64() {
    let (ka, cd, la, kr) = (0.5, DVec3::new(1.0, 0.6, 0.2), DVec3::new(0.8, 0.9, 1.0), 0.95_f64);
    let local = ka * cd * la;
    let series = |d: u32| local * (1.0 - kr.powi(d as i32 + 1)) / (1.0 - kr);
    for b in backends() {
        for depth in [0, 1, 2, 5, 16, 33, 63, 64] {
            let (film, counts) = render(b, &parallel_mirrors(16, ka, cd, la, kr, depth));
            check_uniform(&film, series(depth), b.rel_tol()).unwrap_or_else(|e| panic!("{} D={depth}: {e}", b.name()));
            assert_eq!(counts.reflected, 256 * depth as u64);
            assert!(check_uniform(&film, series(depth + 1), b.rel_tol()).is_err(), "negative control D={depth}");
        }
    }
}

/// kr = 1: nothing is lost per bounce, so L = L_local (D + 1): finite, and linear in D.
#[test]
fn lossless_parallel_mirrors_grow_linearly() {
    let (ka, cd, la) = (0.5, DVec3::new(1.0, 0.6, 0.2), DVec3::new(0.8, 0.9, 1.0));
    let local = ka * cd * la;
    for b in backends() {
        let mut previous: Option<DVec3> = None;
        for depth in 0..=64 {
            // Every depth is rendered small (4x4) to see the increments; a few also at 16x16.
            let size = if depth % 16 == 0 { 16 } else { 4 };
            let (film, _) = render(b, &parallel_mirrors(size, ka, cd, la, 1.0, depth));
            let expected = local * (depth + 1) as f64;
            check_uniform(&film, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{} D={depth}: {e}", b.name()));
            assert!(check_uniform(&film, local * depth as f64, b.rel_tol()).is_err(), "negative control D={depth}");
            // Linear growth: each extra level adds exactly L_local.
            let l = rgb(film.get(0, 0));
            if let Some(p) = previous {
                check_rgb(film.get(0, 0), p + local, b.rel_tol())
                    .unwrap_or_else(|e| panic!("increment at D={depth}: {e}"));
            }
            previous = Some(l);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Inside a mirror sphere

/// The camera and a point light at the centre of a reflective sphere (seen from inside: the
/// surfaces are two-sided). Every eye ray meets the sphere head-on: n (turned toward the viewer)
/// = wi = wo = -radial, so n.wi = 1 and r = -wi + 2 (n.wi) n = wi, r.wo = 1. The shadow ray runs
/// from the hit back to the centre, shorter than the chord to the far side (2R), so it is not
/// occluded. The reflected ray goes back through the centre to the antipode, again head-on. So
///     direct = ka cd La + (kd cd / pi + ks cs 1^exp) ls   at every hit, and
///     L = direct * sum_{i=0..D} (kr cr)^i = direct (1 - (kr cr)^(D+1)) / (1 - kr cr)
/// per channel, the same at every pixel.
#[test]
fn inside_a_mirror_sphere_the_image_is_uniform() {
    let (ka, kd, cd, ks, cs, exp) = (0.2, 0.5, DVec3::new(0.9, 0.6, 0.3), 0.25, DVec3::new(1.0, 0.9, 0.7), 10.0);
    let (kr, cr) = (0.6, DVec3::new(1.0, 0.8, 0.5));
    let (la, ls) = (DVec3::splat(0.3), DVec3::new(2.0, 1.5, 1.0));
    let centre = DVec3::new(1.5, -2.0, 0.5);
    let radius = 3.0;
    let build = |max_depth| {
        // 90 degrees across: the view plane is 2 wide at distance 1.
        let mut s = scene(16, 16, pinhole_down_z(centre, 1.0, 2.0 / 16.0));
        s.render.max_depth = max_depth;
        s.render.background = DVec3::splat(50.0); // never seen
        s.ambient = la;
        s.lights.push(point_light(centre, ls, true));
        let m = s.add_material(reflective(phong(ka, kd, cd, ks, cs, exp), kr, cr));
        s.spheres.push(sphere(centre, radius, m));
        s
    };
    let direct = ka * cd * la + (kd * cd / PI + ks * cs) * ls;
    let k = kr * cr;
    let series = |d: u32| direct * (DVec3::ONE - k.powf(d as f64 + 1.0)) / (DVec3::ONE - k);
    for b in backends() {
        for depth in [0, 1, 3, 12] {
            let (film, counts) = render(b, &build(depth));
            check_uniform(&film, series(depth), b.rel_tol()).unwrap_or_else(|e| panic!("{} D={depth}: {e}", b.name()));
            assert_eq!(counts.shadow, 256 * (depth as u64 + 1), "one shadow ray per hit");
            assert!(check_uniform(&film, series(depth + 1), b.rel_tol()).is_err(), "negative control: D + 1");
            let no_specular =
                (ka * cd * la + kd * cd / PI * ls) * (DVec3::ONE - k.powf(depth as f64 + 1.0)) / (DVec3::ONE - k);
            assert!(check_uniform(&film, no_specular, b.rel_tol()).is_err(), "negative control: no specular");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Far small spheres

/// The number of pixel centres of a `size` x `size` image (pixel size 1 on a view plane at
/// `view_distance`) whose rays hit a sphere of radius `r` centred on the view axis at distance
/// `dist`. The rays that touch the sphere form a cone of half-angle asin(r / dist), which cuts
/// the view plane in a disc of radius
///     rho = view_distance * tan(asin(r / dist)) = view_distance * r / sqrt(dist^2 - r^2);
/// pixel centre (xv, yv) = (px + 0.5 - size/2, size/2 - py - 0.5) is covered when
/// xv^2 + yv^2 < rho^2.
fn covered_pixel_centres(size: u32, view_distance: f64, r: f64, dist: f64) -> usize {
    let rho = view_distance * r / (dist * dist - r * r).sqrt();
    let half = size as f64 / 2.0;
    (0..size)
        .flat_map(|py| (0..size).map(move |px| (px as f64 + 0.5 - half, half - py as f64 - 0.5)))
        .filter(|(x, y)| x * x + y * y < rho * rho)
        .count()
}

/// The pixel centres of a `size` x `size` orthographic image from `cam` that lie inside the
/// triangle `v` projected along the view direction, counted in f64: the triangle's outline.
fn covered_by_triangle(cam: &whitted::scene::Camera, size: u32, v: [DVec3; 3]) -> usize {
    let p = v.map(|x| ((x - cam.eye).dot(cam.u) / cam.pixel_size, (x - cam.eye).dot(cam.v) / cam.pixel_size));
    let edge = |a: (f64, f64), b: (f64, f64), q: (f64, f64)| (b.0 - a.0) * (q.1 - a.1) - (b.1 - a.1) * (q.0 - a.0);
    let half = size as f64 / 2.0;
    (0..size)
        .flat_map(|py| (0..size).map(move |px| (px as f64 + 0.5 - half, half - py as f64 - 0.5)))
        .filter(|&q| {
            let e = [edge(p[0], p[1], q), edge(p[1], p[2], q), edge(p[2], p[0], q)];
            e.iter().all(|&x| x > 0.0) || e.iter().all(|&x| x < 0.0)
        })
        .count()
}

/// `Ok` when `hits` is within 1% of `expected` (and at most one pixel off for tiny discs).
fn check_coverage(hits: usize, expected: usize) -> Result<(), String> {
    let tol = (0.01 * expected as f64).max(1.0);
    if (hits as f64 - expected as f64).abs() <= tol {
        Ok(())
    } else {
        Err(format!("{hits} pixels hit, expected {expected} (tolerance {tol})"))
    }
}

/// A radius-1 sphere at 1e6 and a radius-1e-3 sphere at 1e5, each alone on the view axis and
/// emissive, in a 64x64 image whose view distance makes the disc cover ~30% of it. The number of
/// pixels hit must match the analytic count of covered pixel centres within 1%. A naive
/// discriminant b^2 - c (b^2 ~ dist^2) keeps only ~4 of r^2's 16 digits for r = 1 at 1e6 and
/// none for r = 1e-3 at 1e5 (r^2 / b^2 = 1e-16), where the disc then comes out a third too
/// small; the stable form r^2 - |f - b d|^2 keeps them.
#[test]
fn far_small_spheres_cover_their_projected_disc() {
    const SIZE: u32 = 64;
    for &(r, dist) in &[(1.0_f64, 1e6_f64), (1e-3, 1e5)] {
        // Disc radius for 30% of the image: rho = sqrt(0.3 * 64^2 / pi) ~ 19.8 pixels.
        let rho = (0.3 * (SIZE * SIZE) as f64 / PI).sqrt();
        let view_distance = rho * (dist * dist - r * r).sqrt() / r;
        let mut s = scene(SIZE, SIZE, pinhole_down_z(DVec3::ZERO, view_distance, 1.0));
        let m = s.add_material(emissive(DVec3::ONE));
        s.spheres.push(sphere(DVec3::new(0.0, 0.0, -dist), r, m));
        let expected = covered_pixel_centres(SIZE, view_distance, r, dist);
        let fraction = expected as f64 / (SIZE * SIZE) as f64;
        assert!((0.2..=0.4).contains(&fraction), "covered fraction {fraction}");
        for b in backends() {
            let (film, counts) = render(b, &s);
            let hits = film.pixels.iter().filter(|p| p[0] > 0.5).count();
            assert_eq!(hits as u64, counts.eye_hits);
            check_coverage(hits, expected).unwrap_or_else(|e| panic!("{} r {r} at {dist}: {e}", b.name()));
            // Negative control: a sphere 3% larger (6% more area) is told apart.
            let wrong = covered_pixel_centres(SIZE, view_distance, 1.03 * r, dist);
            assert!(check_coverage(hits, wrong).is_err(), "negative control: {wrong} vs {hits}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Scale and translation invariance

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
        let (rel, outliers) = b.invariance_tol();
        let base = invariance_scene(1.0, DVec3::ZERO, red);
        let (original, counts) = render(b, &base);
        // The scene exercises what it claims: reflections and shadow rays.
        assert!(counts.reflected > 0 && counts.shadow > 0, "{counts:?}");

        // Negative control: the matte sphere's colour changed by 5% in one channel must fail.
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

// ---------------------------------------------------------------------------------------------
// Shadow acne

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

// ---------------------------------------------------------------------------------------------
// Self-intersection, observable in the image

/// The lone objects of `no_self_intersection_in_the_image`.
#[derive(Clone, Copy, Debug)]
enum Lone {
    Sphere,
    Triangle,
    Plane,
}

const SELF_SIZE: u32 = 64;
const SELF_KD: f64 = 0.8;
const SELF_LS: f64 = 3.0;
const SELF_KR: f64 = 0.5;
/// The background: pure blue, so the reflected ray's contribution (kr * 1) lands in the one
/// channel the red diffuse colour never touches.
const SELF_BACKGROUND: [f32; 3] = [0.0, 0.0, 1.0];

/// An orthographic camera's orientation. Lavapipe specialises the kernel on the uniform
/// orthographic ray direction and basis (it inlines uniforms that feed control flow, here the
/// watertight test's axis choice) and compiles it anew, ~0.25 s, for each new one it has not
/// cached; so the cases share three random bases and get their variety from the objects'
/// random orientations relative to them.
struct CameraBasis {
    u: DVec3,
    v: DVec3,
    w: DVec3,
}

impl CameraBasis {
    fn random(rng: &mut Rng) -> CameraBasis {
        let w = rng.unit_vector();
        let u = rng.perpendicular(w);
        CameraBasis { u, v: w.cross(u), w }
    }
}

/// One configuration: the scene, and what its image must show.
struct SelfCase {
    name: String,
    scene: Scene,
    /// Red of every pixel that sees the object, where n.wi is the same everywhere (triangle,
    /// plane): kd * 1 / pi * ls * |n.w|.
    red: Option<f64>,
    /// Pixel centres inside the object's outline where that is easy to count (the sphere's disc).
    outline: Option<usize>,
}

/// A lone `shape` of size `scale` centred `offset` from the origin in a random direction, seen
/// by a 64x64 orthographic camera with basis `view` (looking along -w) from `eye_distance *
/// scale` (farther for grazing views of the plane), lit by one directional light along `w`
/// (back toward the camera: n.wi = n.w > 0 at every visible point, n turned toward the viewer)
/// with shadows. Material: Reflective with ka = 0, kd = 0.8,
/// red cd, ks = 0, kr = 0.5, cr = 1; max_depth 1; background pure blue; ambient 0. A pixel that
/// sees the object is therefore exactly (kd / pi * ls * n.w, 0, kr): red 0 means its shadow ray
/// hit the object itself, blue other than kr means its reflected ray did.
fn self_intersection_case(
    shape: Lone,
    scale: f64,
    offset: f64,
    eye_distance: f64,
    view: &CameraBasis,
    rng: &mut Rng,
) -> SelfCase {
    let centre = if offset == 0.0 { DVec3::ZERO } else { offset * rng.unit_vector() };
    let w = view.w;
    // A normal at angle acos(cos) to w, of random sign (so the stored normal faces either way).
    let normal_at = |cos: f64, rng: &mut Rng| {
        let n = cos * w + (1.0 - cos * cos).sqrt() * rng.perpendicular(w);
        if rng.f64() < 0.5 { -n } else { n }
    };
    let width = match shape {
        Lone::Sphere => 2.4,
        Lone::Triangle => 2.1,
        Lone::Plane => 2.0,
    };
    // Grazing views of the plane need the eye farther away, or the view plane (the rays' start)
    // would cut through the object plane.
    let cos = match shape {
        Lone::Sphere => 1.0,
        Lone::Triangle => rng.range(0.3, 1.0),
        Lone::Plane => rng.log_uniform(-1.5, 0.0), // |n.w| from 0.03 to 1
    };
    let eye = centre + eye_distance.max(2.0 / cos) * scale * w;
    let cam = whitted::scene::Camera {
        projection: Projection::Orthographic,
        eye,
        u: view.u,
        v: view.v,
        w,
        pixel_size: width * scale / 64.0,
    };
    let mut s = scene(SELF_SIZE, SELF_SIZE, cam);
    s.render.max_depth = 1;
    s.render.background = rgb(SELF_BACKGROUND);
    s.lights.push(Light {
        kind: LightKind::Directional { direction: w },
        radiance: DVec3::splat(SELF_LS),
        shadows: true,
    });
    let red = DVec3::new(1.0, 0.0, 0.0);
    let m = s.add_material(reflective(phong(0.0, SELF_KD, red, 0.0, DVec3::ONE, 1.0), SELF_KR, DVec3::ONE));
    let diffuse = |cos: f64| SELF_KD / PI * SELF_LS * cos;
    let (red, outline) = match shape {
        Lone::Sphere => {
            s.spheres.push(sphere(centre, scale, m));
            // Orthographic pixel centres (xv, yv) = ps (px + 0.5 - 32, 32 - py - 0.5) inside r.
            let half = SELF_SIZE as f64 / 2.0;
            let r = 64.0 / width;
            let inside = (0..SELF_SIZE)
                .flat_map(|py| (0..SELF_SIZE).map(move |px| (px as f64 + 0.5 - half, half - py as f64 - 0.5)))
                .filter(|(x, y)| x * x + y * y < r * r)
                .count();
            (None, Some(inside))
        }
        Lone::Triangle => {
            // A random near-equilateral triangle inscribed in the circle of radius `scale`.
            let n = normal_at(cos, rng);
            let a1 = rng.perpendicular(n);
            let a2 = n.cross(a1);
            let t0 = rng.range(0.0, 2.0 * PI);
            let angles = [t0, t0 + 2.0 * PI / 3.0 + rng.range(-0.3, 0.3), t0 + 4.0 * PI / 3.0 + rng.range(-0.3, 0.3)];
            let v = angles.map(|a| centre + scale * (a.cos() * a1 + a.sin() * a2));
            s.triangles.push(triangle(v, m));
            (Some(diffuse(cos)), Some(covered_by_triangle(&s.camera, SELF_SIZE, v)))
        }
        Lone::Plane => {
            s.planes.push(plane(centre, normal_at(cos, rng), m));
            (Some(diffuse(cos)), None)
        }
    };
    let name = format!("{shape:?} x{scale:e} at {offset:e}, eye {eye_distance:e} away");
    SelfCase { name, scene: s, red, outline }
}

/// What `check_self_hits` found in one image.
#[derive(Debug, Default)]
struct SelfReport {
    /// Pixels that show the object (anything but the exact background).
    seen: usize,
    /// Seen pixels with red <= 0: the shadow ray hit something.
    shadowed: usize,
    /// Seen pixels whose blue is not kr: the reflected ray hit something.
    reflected_back: usize,
    /// Seen pixels with green != 0 or red off its closed form.
    wrong: usize,
    first: Option<String>,
}

impl SelfReport {
    fn failures(&self) -> usize {
        self.shadowed + self.reflected_back + self.wrong
    }
}

/// Checks every pixel of a `self_intersection_case` image: the exact background, or
/// (red > 0, green == 0, blue == kr within `rel`), with red equal to `red` within `rel` where
/// that is given.
fn check_self_hits(film: &Film, red: Option<f64>, rel: f64) -> SelfReport {
    let mut r = SelfReport::default();
    // One channel against its expected value, through the one comparator.
    let close = |a: f32, e: f64| check_rgb([a; 3], DVec3::splat(e), rel).is_ok();
    for (i, &p) in film.pixels.iter().enumerate() {
        if p == SELF_BACKGROUND {
            continue;
        }
        r.seen += 1;
        let (shadowed, reflected_back) = (p[0] <= 0.0, !close(p[2], SELF_KR));
        let wrong = p[1] != 0.0 || red.is_some_and(|e| !close(p[0], e));
        r.shadowed += shadowed as usize;
        r.reflected_back += reflected_back as usize;
        r.wrong += (wrong && !shadowed) as usize;
        if shadowed || reflected_back || wrong {
            r.first.get_or_insert_with(|| {
                format!(
                    "pixel ({}, {}) = {p:?}, expected ({red:?} > 0, 0, {SELF_KR})",
                    i as u32 % film.width,
                    i as u32 / film.width
                )
            });
        }
    }
    r
}

/// A sphere, a triangle and a plane, each alone, at scales 1e-4..1e4, 1e5 from the origin, seen
/// from 3 and 1e3 times their size (the GPU packs positions relative to the eye in f32, so the
/// eye distance is what sets its rounding; the world offset is what sets the CPU's), with every
/// visible point spawning one shadow ray and one reflected ray from `offset_origin`. None may
/// find the surface it left: every pixel that sees the object must show red > 0, green = 0 and
/// blue = kr (see `self_intersection_case`). The ray counts say each seen pixel spawned both
/// rays, and the pixels seen are the object's outline (a plane fills the image; a sphere or
/// triangle covers the pixel centres inside its projection, counted in f64, within 1%).
#[test]
fn no_self_intersection_in_the_image() {
    for b in backends() {
        let mut rng = Rng(11);
        let views: Vec<CameraBasis> = (0..3).map(|_| CameraBasis::random(&mut rng)).collect();
        let mut spawned = 0u64;
        let mut cases = 0;
        for shape in [Lone::Sphere, Lone::Triangle, Lone::Plane] {
            for scale in [1e-4, 1e-2, 1.0, 1e2, 1e4] {
                for offset in [0.0, 1e3, 1e5] {
                    for eye_distance in [3.0, 1e3] {
                        cases += 1;
                        let view = &views[cases % views.len()];
                        let case = self_intersection_case(shape, scale, offset, eye_distance, view, &mut rng);
                        let (film, counts) = render(b, &case.scene);
                        let what = format!("{}: {}", b.name(), case.name);
                        let report = check_self_hits(&film, case.red, b.rel_tol());
                        assert_eq!(
                            report.failures(),
                            0,
                            "{what}: {} shadow-ray and {} reflected-ray re-hits, {} wrong, of {} pixels seen; first {}",
                            report.shadowed,
                            report.reflected_back,
                            report.wrong,
                            report.seen,
                            report.first.unwrap()
                        );
                        assert_eq!(counts.eye_hits, report.seen as u64, "{what}: {counts:?}");
                        assert_eq!((counts.shadow, counts.reflected), (counts.eye_hits, counts.eye_hits), "{what}");
                        match (shape, case.outline) {
                            (Lone::Plane, _) => assert_eq!(report.seen, (SELF_SIZE * SELF_SIZE) as usize, "{what}"),
                            (_, Some(inside)) => {
                                check_coverage(report.seen, inside).unwrap_or_else(|e| panic!("{what}: {e}"))
                            }
                            (_, None) => unreachable!("spheres and triangles have outlines"),
                        }
                        spawned += counts.shadow + counts.reflected;
                    }
                }
            }
        }
        // Every seen pixel spawned one shadow and one reflected ray (asserted per case).
        eprintln!("{}: {spawned} shadow and reflected rays spawned", b.name());

        // Negative controls. (1) One seen pixel's red set to 0, another's blue: both reported.
        let case = self_intersection_case(Lone::Sphere, 1.0, 1e3, 3.0, &views[0], &mut rng);
        let (film, _) = render(b, &case.scene);
        assert_eq!(check_self_hits(&film, None, b.rel_tol()).failures(), 0);
        let seen: Vec<usize> = (0..film.pixels.len()).filter(|&i| film.pixels[i] != SELF_BACKGROUND).collect();
        let mut flipped = film.clone();
        flipped.pixels[seen[seen.len() / 2]][0] = 0.0;
        flipped.pixels[seen[seen.len() / 3]][2] = 0.0;
        let report = check_self_hits(&flipped, None, b.rel_tol());
        assert_eq!((report.shadowed, report.reflected_back), (1, 1), "negative control: flipped pixels {report:?}");
        // (2) A second sphere behind the camera's view plane (no eye ray reaches it) shadows the
        // middle of the first and catches the reflected rays from there.
        let mut s = case.scene.clone();
        let cam = s.camera;
        s.spheres.push(sphere(cam.eye + 1.6 * cam.w + 0.6 * cam.u, 1.5, s.spheres[0].material));
        let (film, counts) = render(b, &s);
        let report = check_self_hits(&film, None, b.rel_tol());
        assert_eq!(report.seen as u64, counts.eye_hits, "the occluder is not seen");
        assert!(
            report.shadowed > 0 && report.reflected_back > 0,
            "negative control: an occluder behind the camera was not noticed: {report:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Watertight meshes

const MESH_EMISSION: DVec3 = DVec3::new(0.2, 0.6, 0.9);
const MESH_BACKGROUND: DVec3 = DVec3::new(1.0, 0.0, 0.0);

/// A closed mesh of the watertightness tests and the interior points it is seen from.
struct ClosedMesh {
    name: &'static str,
    verts: Vec<DVec3>,
    faces: Vec<[usize; 3]>,
    eyes: Vec<DVec3>,
}

fn closed_meshes() -> Vec<ClosedMesh> {
    let (ico, ico_faces) = icosphere(3);
    let (jit, jit_faces) = jittered_icosphere(2, &mut Rng(4));
    // The jittered mesh again, moved and scaled as in the CPU unit test: other f32 roundings.
    let moved: Vec<DVec3> = jit.iter().map(|&v| DVec3::splat(4096.5) + 10.0 * v).collect();
    let mesh = |name, verts, faces, eyes| ClosedMesh { name, verts, faces, eyes };
    vec![
        mesh("icosphere", ico, ico_faces, vec![DVec3::ZERO, DVec3::new(0.1, -0.2, 0.3)]),
        mesh("jittered icosphere", jit, jit_faces.clone(), vec![DVec3::ZERO, DVec3::new(0.2, 0.1, -0.15)]),
        mesh("jittered icosphere, moved", moved, jit_faces, vec![DVec3::splat(4096.5) + DVec3::new(-3.0, -3.0, 0.5)]),
    ]
}

/// A scene holding only the mesh, emissive `MESH_EMISSION`, on the `MESH_BACKGROUND`.
fn mesh_scene(width: u32, height: u32, cam: whitted::scene::Camera, tris: &[whitted::scene::Triangle]) -> Scene {
    let mut s = scene(width, height, cam);
    s.render.background = MESH_BACKGROUND;
    let m = s.add_material(emissive(MESH_EMISSION));
    s.triangles.extend(tris.iter().map(|t| whitted::scene::Triangle { material: m, ..*t }));
    s
}

/// Six 64x64 pinhole views with a 90-degree field, along +-x, +-y, +-z from `eye`: together
/// every direction. Returns (pixels showing the background, pixels showing anything else but
/// the mesh's emission), summed over the views.
fn background_pixels_seen_from(b: Backend, eye: DVec3, tris: &[whitted::scene::Triangle]) -> (usize, usize) {
    let (mut background, mut other) = (0, 0);
    for w in [DVec3::X, -DVec3::X, DVec3::Y, -DVec3::Y, DVec3::Z, -DVec3::Z] {
        let cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, eye - w, up_for(w), 2.0 / 64.0);
        let (film, counts) = render(b, &mesh_scene(64, 64, cam, tris));
        let bg = film.pixels.iter().filter(|&&p| rgb(p) == MESH_BACKGROUND).count();
        assert_eq!(counts.eye_hits as usize, film.pixels.len() - bg);
        background += bg;
        other += film.pixels.iter().filter(|&&p| check_rgb(p, MESH_EMISSION, b.rel_tol()).is_err()).count() - bg;
    }
    (background, other)
}

/// Whether a 3x3, 1-sample image from `eye` with `look_at = target` shows the mesh in every
/// pixel. The centre pixel's ray runs along -w, exactly toward the target; the pixel size is
/// 1e-6 of the view distance, so the other eight pass within ~1e-6 radians of it.
fn mesh_seen_toward(b: Backend, eye: DVec3, target: DVec3, tris: &[whitted::scene::Triangle]) -> bool {
    let w = (eye - target).normalize();
    let cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, target, up_for(w), 1e-6);
    let (film, _) = render(b, &mesh_scene(3, 3, cam, tris));
    film.pixels.iter().all(|&p| check_rgb(p, MESH_EMISSION, b.rel_tol()).is_ok())
}

/// A closed icosphere (1280 triangles), a closed jittered icosphere (320) and the latter moved
/// to 4096.5 and scaled by 10, emissive, seen from inside on a background of another colour:
/// (a) six 90-degree views covering every direction show no background pixel; (b) 3x3 images
/// whose centre ray is aimed exactly at an edge midpoint or a vertex (where a test that is not
/// watertight lets rays slip between neighbours), ~150 edges and ~80 vertices spread over each
/// mesh, show the mesh in every pixel. Negative control: the icosphere with one triangle removed
/// shows background pixels in (a), and a ray aimed at that triangle's centroid finds the hole.
#[test]
fn closed_meshes_are_watertight_from_inside() {
    for b in backends() {
        for ClosedMesh { name, verts, faces, eyes } in closed_meshes() {
            let tris = mesh_triangles(&verts, &faces, 0);
            for &eye in &eyes {
                let (background, other) = background_pixels_seen_from(b, eye, &tris);
                assert_eq!((background, other), (0, 0), "{}: {name} from {eye:?}: background / wrong pixels", b.name());
            }
            let edges = edges(&faces);
            let mut targets: Vec<(&str, DVec3)> = edges
                .iter()
                .step_by(edges.len() / 150)
                .map(|&(i, j)| ("edge midpoint", 0.5 * (verts[i] + verts[j])))
                .collect();
            targets.extend(verts.iter().step_by(verts.len() / 80).map(|&v| ("vertex", v)));
            assert!(targets.len() >= 225, "{name}: {} targets", targets.len());
            let eye = *eyes.last().unwrap();
            let missed: Vec<_> = targets.iter().filter(|(_, t)| !mesh_seen_toward(b, eye, *t, &tris)).collect();
            assert!(
                missed.is_empty(),
                "{}: {name}: {} of {} rays slipped through, first toward {:?}",
                b.name(),
                missed.len(),
                targets.len(),
                missed[0]
            );
        }

        // Negative control: one triangle fewer.
        let ClosedMesh { verts, faces, eyes, .. } = closed_meshes().swap_remove(0);
        let mut tris = mesh_triangles(&verts, &faces, 0);
        let removed = tris.remove(tris.len() / 3);
        let (background, _) = background_pixels_seen_from(b, eyes[0], &tris);
        assert!(background > 0, "{}: negative control: a mesh with a hole showed no background", b.name());
        let centroid = (removed.v[0] + removed.v[1] + removed.v[2]) / 3.0;
        assert!(
            !mesh_seen_toward(b, eyes[1], centroid, &tris),
            "{}: negative control: the hole was not found",
            b.name()
        );
        eprintln!("{}: the mesh with a hole shows {background} background pixels", b.name());
    }
}

// ---------------------------------------------------------------------------------------------
// Degenerate and sliver triangles

/// A 65x33 pinhole camera at `eye` whose centre row (py = 16, where yv = 0 exactly) holds rays in
/// the plane through `eye`, `p` and `q`: each crosses the line pq, and those of the middle ~41
/// columns cross it between p and q. So one image aims 41 rays exactly (to rounding) at points
/// of the segment. With p = q it is aimed at the point only (centre pixel).
fn row_camera(eye: DVec3, p: DVec3, q: DVec3) -> whitted::scene::Camera {
    let mid = 0.5 * (p + q);
    let w = (eye - mid).normalize();
    let n = (p - eye).cross(q - eye);
    let up = if n.length_squared() > 0.0 { n.normalize() } else { up_for(w) };
    let mut cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, mid, up, 1.0);
    let xv = |x: DVec3| (x - eye).dot(cam.u) / -(x - eye).dot(cam.w);
    let span = xv(p).abs().max(xv(q).abs());
    cam.pixel_size = if span > 0.0 { span / 20.0 } else { 1e-6 };
    cam
}

/// The images that aim rays at triangle `v`: from two random eyes around it, a row across its
/// longest edge and a row across its medial segment parallel to that edge (halfway inside a
/// sliver); and a 3x3 image whose centre ray runs along the longest edge's own line, from
/// beyond one end. Each is (camera, width, height).
fn cameras_at(v: [DVec3; 3], rng: &mut Rng) -> Vec<(whitted::scene::Camera, u32, u32)> {
    let (i, j) = [(0, 1), (1, 2), (2, 0)]
        .into_iter()
        .max_by(|a, b| (v[a.1] - v[a.0]).length_squared().total_cmp(&(v[b.1] - v[b.0]).length_squared()))
        .unwrap();
    let k = 3 - i - j;
    let (mi, mj) = (0.5 * (v[i] + v[k]), 0.5 * (v[j] + v[k]));
    let len = (v[j] - v[i]).length().max(1e-3);
    let centre = (v[0] + v[1] + v[2]) / 3.0;
    let mut out = Vec::new();
    for _ in 0..2 {
        let eye = centre + 2.0 * len * rng.unit_vector();
        out.push((row_camera(eye, v[i], v[j]), 65, 33));
        out.push((row_camera(eye, mi, mj), 65, 33));
    }
    if v[i] != v[j] {
        let eye = v[i] - (v[j] - v[i]);
        let w = (eye - v[j]).normalize();
        out.push((camera(Projection::Pinhole { view_distance: 1.0 }, eye, v[j], up_for(w), 1e-6), 3, 3));
    }
    out
}

const DEGENERATE_BACKGROUND: [f32; 3] = [0.1, 0.2, 0.3];

/// A scene of the given triangles, lit and shaded so that any hit shows (or comes out NaN,
/// which `render` rejects): matte green with ambient 1, a point light with shadows.
fn lit_triangles(cam: whitted::scene::Camera, width: u32, height: u32, tris: &[[DVec3; 3]]) -> Scene {
    let mut s = scene(width, height, cam);
    s.render.background = rgb(DEGENERATE_BACKGROUND);
    s.ambient = DVec3::ONE;
    s.lights.push(point_light(DVec3::new(5.0, 5.0, 5.0), DVec3::ONE, true));
    let m = s.add_material(matte(0.5, 0.5, DVec3::new(0.0, 1.0, 0.0)));
    s.triangles.extend(tris.iter().map(|&v| triangle(v, m)));
    s
}

/// Zero-area triangles, built in code (the loader drops them), rendered on both back ends with
/// rays aimed exactly at them: rows of rays across every one and rays along their own lines
/// (`cameras_at`). They are never hit: every pixel is the background, exactly, and no eye ray
/// counts a hit; the packer leaves them out. (Before it did, lavapipe hit them in these images:
/// once rounded to f32 relative to the eye their vertices are not exactly collinear, and the
/// NaN normal packed for them gave 1 to 50 NaN samples per image.) Negative control: a triangle
/// made from one of them by moving a vertex off the line by 5% of its length shows in the same
/// kind of image.
#[test]
fn zero_area_triangles_are_never_visible() {
    let zero = zero_area_triangles();
    for v in &zero {
        assert_eq!(
            whitted::scene::Triangle { v: *v, normals: None, material: 0, casts_shadows: true }.double_area(),
            0.0
        );
    }
    // The packer leaves them out (their f64 normal is NaN) and packs the rest.
    let fat = [DVec3::ZERO, DVec3::X, DVec3::Y];
    let mut tris = zero.clone();
    tris.insert(5, fat);
    let packed = whitted::gpu::pack::pack(&lit_triangles(row_camera(DVec3::Z, DVec3::X, DVec3::Y), 4, 4, &tris));
    assert_eq!(packed.settings.num_triangles, 1, "only the one triangle with an area is packed");
    assert_eq!(packed.triangles[0].ng, [0.0, 0.0, 1.0]);
    for b in backends() {
        let mut rng = Rng(21);
        let mut images = 0;
        for &v in &zero {
            for (cam, width, height) in cameras_at(v, &mut rng) {
                let s = lit_triangles(cam, width, height, &zero);
                let (film, counts) = render(b, &s);
                images += 1;
                let shown = film.pixels.iter().position(|&p| p != DEGENERATE_BACKGROUND);
                assert!(
                    shown.is_none() && counts.eye_hits == 0,
                    "{}: aimed at {v:?}: pixel {shown:?} = {:?}, {counts:?}",
                    b.name(),
                    shown.map(|i| film.pixels[i])
                );
            }
        }
        eprintln!("{}: {images} images aimed at zero-area triangles", b.name());

        // Negative control.
        let [p, q, r] = zero[4];
        let fat = [p, q, r + 0.05 * (r - p).length() * (r - p).any_orthonormal_vector()];
        let (cam, width, height) = cameras_at(fat, &mut rng)[1];
        let (film, counts) = render(b, &lit_triangles(cam, width, height, &[fat]));
        let shown = film.pixels.iter().filter(|&&p| p != DEGENERATE_BACKGROUND).count();
        assert!(shown > 20 && counts.eye_hits == shown as u64, "{}: negative control: {shown} pixels", b.name());
    }
}

/// Whether the f32 kernel must hit triangle `v` where a medial row from `eye` aims: those rays
/// cross it halfway between its long edge and the opposite vertex, d = (its height over the
/// long edge) / 2 from either, while the kernel's eye-relative f32 vertices and rays are off by
/// about r 2^-24 per coordinate (r the farthest vertex from the eye) and the watertight test's
/// edge functions by a few roundings more. With d above 8 r 2^-24 the sign of every edge
/// function along the row is certain.
fn medial_row_is_robust(v: [DVec3; 3], eye: DVec3) -> bool {
    let edge = [(0, 1), (1, 2), (2, 0)].into_iter().map(|(a, b)| (v[b] - v[a]).length()).fold(0.0, f64::max);
    let height = (v[1] - v[0]).cross(v[2] - v[0]).length() / edge;
    let r = v.iter().map(|p| (*p - eye).length()).fold(0.0, f64::max);
    height / 2.0 > 8.0 * r * f32::EPSILON as f64 / 2.0
}

/// The rays of the centre row of `s`'s image that hit its triangle in f64 with both neighbours
/// hitting too: at least a pixel from either end of the segment the row crosses.
fn interior_row_hits(s: &Scene) -> u64 {
    let (w, h) = (s.render.width, s.render.height);
    let hit = |px: u32| {
        let ray = whitted::camera::primary_ray(&s.camera, w, h, px, h / 2, 0.5, 0.5);
        whitted::cpu::intersect::triangle(&s.triangles[0], &ray, whitted::cpu::intersect::T_MAX).is_some()
    };
    let row: Vec<bool> = (0..w).map(hit).collect();
    row.windows(3).filter(|n| n.iter().all(|&x| x)).count() as u64
}

/// Slivers (long and thin, needles, nearly collinear off every axis; heights 1e-4 down to
/// 1e-20, at the origin and 1e4 away), each alone, reflective and glossy, lit by a point and a
/// directional light with shadows, depth 2, hit by the rays of `cameras_at` (rows across the
/// longest edge and halfway inside the sliver, and along the edge's line): every pixel finite
/// (`render` checks samples and pixels), on both back ends, and where the medial row is robust
/// (`medial_row_is_robust`) it hits the sliver. Negative control: with the sliver gone, that
/// check fails.
#[test]
fn sliver_triangles_render_finite() {
    for b in backends() {
        let mut rng = Rng(22);
        let (mut images, mut hits, mut packed, mut with_area, mut thickest) = (0, 0, 0, 0, Vec::new());
        for height in [1e-4, 1e-6, 1e-10, 1e-14, 1e-16, 1e-20] {
            for offset in [DVec3::ZERO, DVec3::new(1e4, -2e3, 5e2)] {
                for v in whitted::fixtures::sliver_triangles(height) {
                    let v = v.map(|p| p + offset);
                    for (i, (cam, w, h)) in cameras_at(v, &mut rng).into_iter().enumerate() {
                        let mut s = scene(w, h, cam);
                        s.render.max_depth = 2;
                        s.render.background = DVec3::new(0.1, 0.2, 0.3);
                        s.ambient = DVec3::splat(0.5);
                        s.lights.push(point_light(v[0] + DVec3::new(1.0, 3.0, 2.0), DVec3::ONE, true));
                        s.lights.push(Light {
                            kind: LightKind::Directional { direction: DVec3::new(0.2, 1.0, -0.4).normalize() },
                            radiance: DVec3::ONE,
                            shadows: true,
                        });
                        let m = s.add_material(reflective(
                            phong(0.2, 0.6, DVec3::new(0.9, 0.5, 0.1), 0.3, DVec3::ONE, 10.0),
                            0.5,
                            DVec3::ONE,
                        ));
                        s.triangles.push(triangle(v, m));
                        packed += whitted::gpu::pack::pack(&s).settings.num_triangles;
                        // Moved 1e4 away, the thinnest become exactly collinear in f64 too.
                        with_area += (s.triangles[0].double_area() > 0.0) as u32;
                        let (_, counts) = render(b, &s);
                        images += 1;
                        hits += counts.eye_hits;
                        // Images 1 and 3 aim the row across the sliver's medial segment.
                        if (i == 1 || i == 3) && medial_row_is_robust(v, s.camera.eye) {
                            let interior = interior_row_hits(&s);
                            thickest.push((counts.eye_hits, interior));
                            if thickest.len() == 1 {
                                let mut gone = s.clone();
                                gone.triangles.clear();
                                assert!(render(b, &gone).1.eye_hits < interior, "negative control: no sliver");
                            }
                        }
                    }
                }
            }
        }
        eprintln!("{}: {hits} eye rays hit slivers in {images} images ({with_area} with an area in f64)", b.name());
        assert_eq!(packed, with_area, "every sliver with an f64 normal is packed");
        assert!(with_area >= images / 2, "{with_area} of {images} slivers have an area in f64");
        // Where the medial row is robust (`medial_row_is_robust`), every ray of the row that is a
        // whole pixel (1/20 of the segment) from both of its ends hits, on both back ends.
        // Thinner slivers may vanish in f32; for them the test asks only that every hit that is
        // made shades to a finite value.
        assert!(thickest.len() >= 4, "only {} robust medial rows", thickest.len());
        for &(hits, interior) in &thickest {
            assert!(interior >= 30, "the medial row aims only {interior} rays well inside the sliver");
            assert!(hits >= interior, "{}: a medial row across a 1e-6 sliver: {thickest:?} (hits, interior)", b.name());
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Chaos: four touching mirror spheres

fn four_orbs(max_depth: u32) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/four_orbs.toml");
    let mut s = whitted::scene::load_file(&path).unwrap();
    s.resize(96, 96);
    s.render.max_depth = max_depth;
    s
}

/// The largest radiance one hit can add, per channel, before the throughput: ambient plus, per
/// light, the diffuse and specular maxima (n.wi <= 1, (r.wo)^exp <= 1), or the emission.
fn max_direct(s: &Scene) -> DVec3 {
    let light_sum: DVec3 = s.lights.iter().map(|l| l.radiance).sum();
    s.materials
        .iter()
        .map(|m| match m.kind {
            whitted::scene::MaterialKind::Emissive => m.emission,
            _ => m.ka * m.cd * s.ambient + (m.kd * m.cd / PI + m.ks * m.cs) * light_sum,
        })
        .fold(DVec3::ZERO, DVec3::max)
}

/// Bound on any pixel for mirror weights kr cr <= 1: each of the at most D + 1 hits of a path
/// adds at most `max_direct` times a throughput <= 1, and a path that escapes adds at most the
/// background: (D + 1) max_direct + background.
fn radiance_bound(s: &Scene) -> DVec3 {
    let k = s.materials.iter().filter(|m| m.is_reflective()).map(|m| (m.kr * m.cr).max_element()).fold(0.0, f64::max);
    assert!(k <= 1.0, "the bound assumes kr cr <= 1, got {k}");
    (s.render.max_depth + 1) as f64 * max_direct(s) + s.render.background
}

/// Pixels above `bound` in some channel: (x, y, value).
fn above_bound(film: &Film, bound: DVec3) -> Vec<(u32, u32, [f32; 3])> {
    let mut out = Vec::new();
    for (i, &p) in film.pixels.iter().enumerate() {
        if (0..3).any(|c| p[c] as f64 > bound[c]) {
            out.push((i as u32 % film.width, i as u32 / film.width, p));
        }
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum PathKind {
    /// The eye ray misses everything.
    Background,
    /// At most 12 reflections, every hit well separated, and a stable function of the ray.
    Tame,
    /// Some hit has |n.d| <= 0.1 (grazing: the hit point and the reflected direction depend
    /// strongly on rounding, and a neighbouring silhouette is near).
    Grazing,
    /// Some hit lies within 1e-3 of the scene's size of the ray's origin.
    Close,
    /// More than 12 reflections.
    Long,
    /// Hits well separated, but moving the sample by 2^-8 pixel changes the f64 radiance by
    /// more than 1e-3: errors of f32's size are amplified along the path (four touching convex
    /// mirrors multiply them at every bounce) beyond the comparison's tolerance.
    Sensitive,
}

const TAME_MAX_BOUNCES: u32 = 12;
/// The sample move of the sensitivity probe, in pixels, and the largest radiance change it may
/// cause. The kernel's own errors act like a move of ~1e-3 pixel here (four orbs' primary rays
/// at 96 px span 1.1e-3 rad per pixel; eye-relative f32 positions ~55 from the eye are good to
/// ~4e-6, and `offset_origin` moves each new ray ~1.4e-4), so a path that passes the probe
/// (|grad L| < 1e-3 / (2^-8 sqrt 2) ~ 0.18 per pixel) stays well inside 1e-3 in f32.
const PROBE_MOVE: f64 = 1.0 / 256.0;
const PROBE_CHANGE: f64 = 1e-3;

/// Classifies pixel (px, py) of a 1-sample image by its centre ray (which 1-sample renders use)
/// and its reflections, followed with the f64 reference intersector as the tracer does
/// (`offset_origin` for every new ray); a path that passes every geometric test is then probed
/// for sensitivity (`PathKind::Sensitive`) with the f64 tracer.
fn classify_path(s: &Scene, px: u32, py: u32) -> PathKind {
    use whitted::camera::{Ray, primary_ray};
    use whitted::cpu::intersect::{closest_hit, offset_origin};
    let (lo, hi) = s.bounds().unwrap();
    let min_t = 1e-3 * (hi - lo).length();
    let (w, h) = (s.render.width, s.render.height);
    let mut ray = primary_ray(&s.camera, w, h, px, py, 0.5, 0.5);
    for depth in 0..=s.render.max_depth {
        let Some(hit) = closest_hit(s, &ray) else {
            if depth == 0 {
                return PathKind::Background;
            }
            break;
        };
        if hit.ns.dot(ray.d).abs() <= 0.1 {
            return PathKind::Grazing;
        }
        if hit.t <= min_t {
            return PathKind::Close;
        }
        if depth == s.render.max_depth || !s.materials[hit.material as usize].is_reflective() {
            break;
        }
        if depth + 1 > TAME_MAX_BOUNCES {
            return PathKind::Long;
        }
        let n = if hit.ns.dot(ray.d) > 0.0 { -hit.ns } else { hit.ns };
        let wr = ray.d - 2.0 * ray.d.dot(n) * n;
        ray = Ray { o: offset_origin(&hit, wr), d: wr };
    }
    let radiance = |dx: f64, dy: f64| {
        let ray = primary_ray(&s.camera, w, h, px, py, 0.5 + dx, 0.5 + dy);
        whitted::cpu::shade::trace_ray(s, &ray, 0, &mut Default::default())
    };
    let centre = radiance(0.0, 0.0);
    let d = PROBE_MOVE;
    for (dx, dy) in [(d, d), (-d, d), (d, -d), (-d, -d)] {
        if (radiance(dx, dy) - centre).abs().max_element() > PROBE_CHANGE {
            return PathKind::Sensitive;
        }
    }
    PathKind::Tame
}

/// Compares `gpu` with `cpu` on the pixels where `include` holds: within 1/255 after tone
/// mapping and 1e-3 in linear radiance, every channel (`whitted::compare`). Returns the worst
/// (display, linear) differences, or the first pixel outside.
fn agree_on(gpu: &Film, cpu: &Film, s: &Scene, include: &[bool]) -> Result<(f32, f32), String> {
    let tolerance = Tolerance { display: Some(1.0 / 255.0), linear: Some(1e-3), relative: None };
    let exclude: Vec<bool> = include.iter().map(|i| !i).collect();
    let c = compare(cpu, gpu, Some(&exclude), s.render.tonemap, &tolerance);
    c.require_all_within()?;
    Ok((c.max_display, c.max_abs as f32))
}

/// Four touching kr = 1 mirror spheres (Suffern fig. 24.20a) at 96x96, depth 12 and 40, where
/// rays trapped between the spheres make the image depend chaotically on rounding:
/// (a) every pixel is finite (`render`) and below (D + 1) max_direct + background on both back
/// ends, where max_direct = ka cd La + (kd cd / pi + ks cs) ls = 0.28125 + 0.89525 + 0.5
/// = 1.6765 per channel (no emission; background black);
/// (b) each back end renders the same image twice, bit for bit;
/// (c) on the pixels whose path is tame (`classify_path`), which with the background must be at
/// least half the image, GPU f32 and CPU f64 agree within 1/255 after tone mapping and 1e-3
/// linear. The geometric tests alone (at most 12 reflections, |n.d| > 0.1, t > 1e-3 of the
/// scene's size) do not make a path tame here: on lavapipe 51 of the 1845 pixels that pass
/// them at D = 12 differed by more than 1e-3 (worst 2.48 at (48, 51), an 8-hit path), and the
/// disagreement grows with the number of hits (1 hit: <= 1.6e-5; 2: <= 7.1e-4; 7 or more: all
/// failed), so `classify_path` also probes each path's sensitivity in f64.
/// Negative controls: the bound for D = 0 is exceeded; a one-ulp change is not bit identical;
/// the CPU image at depth 1, and one tame pixel moved by 2/255, both fail (c).
#[test]
fn four_orbs_stay_bounded_deterministic_and_tame_paths_agree() {
    for depth in [12, 40] {
        let s = four_orbs(depth);
        let md = max_direct(&s);
        assert!((md - DVec3::splat(0.28125 + 0.75 * 0.75 / PI * 5.0 + 0.5)).abs().max_element() < 1e-12, "{md:?}");
        let bound = radiance_bound(&s);
        let mut films = Vec::new();
        for b in backends() {
            let (film, _) = render(b, &s);
            let over = above_bound(&film, bound);
            assert!(
                over.is_empty(),
                "{} D={depth}: {} pixels above {bound:?}, first {:?}",
                b.name(),
                over.len(),
                over[0]
            );
            // Negative control: the bound with D = 0 (one hit's worth) is exceeded.
            assert!(!above_bound(&film, md + s.render.background).is_empty(), "negative control: bound for D = 0");
            films.push((b, film));
        }
        let cpu = films[0].1.clone();

        let (w, h) = (s.render.width, s.render.height);
        let kinds: Vec<PathKind> =
            (0..h).flat_map(|py| (0..w).map(move |px| (px, py))).map(|(px, py)| classify_path(&s, px, py)).collect();
        let mut census = std::collections::BTreeMap::new();
        for &k in &kinds {
            *census.entry(k).or_insert(0usize) += 1;
        }
        eprintln!("four orbs D={depth}: paths of the {} pixels: {census:?}", kinds.len());
        let (tame, background) = (census.get(&PathKind::Tame).copied().unwrap_or(0), census[&PathKind::Background]);
        assert!(2 * (tame + background) >= kinds.len(), "D={depth}: fewer than half the pixels are tame or background");
        // (c) is meant to compare a real share of the image, not a handful of pixels: a tenth.
        assert!(10 * tame >= kinds.len(), "D={depth}: only {tame} tame pixels");
        let is_tame: Vec<bool> = kinds.iter().map(|&k| k == PathKind::Tame).collect();

        // (b) Deterministic, on every back end: a second run is bit-identical.
        let bits = |f: &Film| f.pixels.iter().flat_map(|p| p.map(f32::to_bits)).collect::<Vec<u32>>();
        for (b, film) in &films {
            let (again, _) = render(*b, &s);
            assert!(bits(&again) == bits(film), "{} D={depth}: two runs differ", b.name());
            let mut nudged = again.clone();
            let i = w as usize * 48 + 48;
            nudged.pixels[i][1] = f32::from_bits(nudged.pixels[i][1].to_bits() ^ 1);
            assert!(bits(&nudged) != bits(film), "negative control: a one-ulp change");
        }

        // (c) needs the GPU; without one (WHITTED_SKIP_GPU=1 only) common::gpu said so.
        let Some((_, gpu)) = films.iter().find(|(b, _)| *b == Backend::Gpu) else { continue };
        // (c) Tame paths agree.
        let (display, linear) = agree_on(gpu, &cpu, &s, &is_tame).unwrap_or_else(|e| {
            write_failure_images(&format!("four-orbs-d{depth}"), gpu, &cpu, &s.render);
            panic!("D={depth}: a tame pixel differs: {e}")
        });
        eprintln!("four orbs D={depth}: tame pixels agree to {display:.2e} displayed, {linear:.2e} linear");
        // For the record: how many of the paths the probe rejected do differ.
        let sensitive: Vec<bool> = kinds.iter().map(|&k| k == PathKind::Sensitive).collect();
        let differ = (0..kinds.len())
            .filter(|&i| sensitive[i])
            .filter(|&i| {
                let mut one = vec![false; kinds.len()];
                one[i] = true;
                agree_on(gpu, &cpu, &s, &one).is_err()
            })
            .count();
        eprintln!(
            "four orbs D={depth}: {differ} of {} sensitive pixels differ beyond the tolerance",
            census[&PathKind::Sensitive]
        );
        let (shallow, _) = render(Backend::Cpu, &four_orbs(1));
        assert!(agree_on(gpu, &shallow, &s, &is_tame).is_err(), "negative control: the CPU image at depth 1");
        let first_tame = is_tame.iter().position(|&t| t).unwrap();
        let mut moved = cpu.clone();
        moved.pixels[first_tame] = moved.pixels[first_tame].map(|x| x + 2.0 / 255.0);
        assert!(agree_on(gpu, &moved, &s, &is_tame).is_err(), "negative control: one tame pixel moved by 2/255");
    }
}

// ---------------------------------------------------------------------------------------------
// Grazing and tangent rays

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
