//! Renders whose radiance has a closed form in the shading model of docs/design.md, checked against
//! that formula (computed here, never from an earlier run). Every check has a negative control:
//! the same checker must reject a plausible wrong answer, so each test can fail.
//!
//! Images are small and odd-sized with one sample per pixel: the centre pixel's ray then goes
//! exactly along the view axis (`xv = s (px + 0.5 - W/2) = 0`), so "head-on" is exact.

use crate::common;

use std::f64::consts::PI;

use common::*;
use glam::DVec3;

const N: u32 = 9;
const MID: u32 = N / 2;

/// A matte sphere seen and lit head-on by a point light behind the camera. At the centre pixel
/// the hit is (0, 0, 1) with n = wi = +z, so n.wi = 1 and
///     L = ka * cd * La + kd * cd / pi * ls.
#[test]
fn matte_sphere_lit_head_on() {
    let (ka, kd, cd) = (0.25, 0.6, DVec3::new(0.9, 0.5, 0.2));
    let la = DVec3::new(0.5, 0.4, 0.3);
    let ls = DVec3::new(2.0, 3.0, 1.5);
    let mut s = scene(N, N, pinhole_down_z(DVec3::new(0.0, 0.0, 5.0), 5.0, 0.05));
    s.ambient = la;
    s.lights.push(point_light(DVec3::new(0.0, 0.0, 10.0), ls, true));
    let m = s.add_material(matte(ka, kd, cd));
    s.spheres.push(sphere(DVec3::ZERO, 1.0, m));

    let expected = ka * cd * la + kd * cd / PI * ls;
    let without_pi = ka * cd * la + kd * cd * ls;
    let without_ambient = kd * cd / PI * ls;
    for b in backends() {
        let (film, counts) = render(b, &s);
        let px = film.get(MID, MID);
        check_rgb(px, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{}: {e}", b.name()));
        assert!(check_rgb(px, without_pi, b.rel_tol()).is_err(), "negative control: the 1/pi factor");
        assert!(check_rgb(px, without_ambient, b.rel_tol()).is_err(), "negative control: the ambient term");
        assert_eq!(counts.eye, (N * N) as u64);
    }
}

/// A pure mirror (ka = kd = ks = 0) filling the view in front of a uniform background: every
/// eye ray reflects off the plane z = 0 into the empty half-space and misses, so every pixel is
///     L = kr * cr * background
/// whatever the ambient and lights (they are multiplied by zero).
#[test]
fn mirror_shows_the_background_times_kr_cr() {
    let (kr, cr) = (0.7, DVec3::new(1.0, 0.8, 0.6));
    let bg = DVec3::new(0.2, 0.5, 0.8);
    let mut s = scene(N, N, pinhole_down_z(DVec3::new(0.0, 0.0, 5.0), 5.0, 0.1));
    s.render.background = bg;
    s.render.max_depth = 1;
    s.ambient = DVec3::splat(0.7);
    s.lights.push(point_light(DVec3::new(1.0, 2.0, 3.0), DVec3::splat(4.0), true));
    let m = s.add_material(mirror(kr, cr));
    s.planes.push(plane(DVec3::ZERO, DVec3::Z, m));

    let expected = kr * cr * bg;
    for b in backends() {
        let (film, counts) = render(b, &s);
        check_uniform(&film, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{}: {e}", b.name()));
        assert_eq!(counts.reflected, (N * N) as u64, "one reflected ray per pixel");
        assert!(check_uniform(&film, bg, b.rel_tol()).is_err(), "negative control: kr * cr left out");
        assert!(check_uniform(&film, kr * cr * kr * cr * bg, b.rel_tol()).is_err(), "negative control: two bounces");
    }
}

/// Two parallel mirrors. Each hit adds L_local and reflects onto the other mirror; the hit at
/// depth D = max_depth spawns no reflection, so
///     L(0) = sum_{i=0..D} kr^i L_local = L_local (1 - kr^(D+1)) / (1 - kr).
/// The local term is ambient only (independent of angle) and every ray, head-on at the centre
/// or oblique elsewhere, bounces between the planes forever, so the whole image is that value.
#[test]
fn two_parallel_mirrors() {
    let (ka, cd, la, kr) = (0.4, DVec3::new(1.0, 0.7, 0.3), DVec3::new(0.5, 0.6, 0.8), 0.5_f64);
    let local = ka * cd * la;
    let series = |d: u32| local * (1.0 - kr.powi(d as i32 + 1)) / (1.0 - kr);
    for b in backends() {
        for depth in [0, 1, 2, 3, 7] {
            let s = parallel_mirrors(N, ka, cd, la, kr, depth);
            let (film, counts) = render(b, &s);
            check_uniform(&film, series(depth), b.rel_tol()).unwrap_or_else(|e| panic!("{} D={depth}: {e}", b.name()));
            assert_eq!(counts.reflected, (N * N * depth) as u64);
            // Negative control: one bounce too many (D + 1 in place of D).
            assert!(check_uniform(&film, series(depth + 1), b.rel_tol()).is_err(), "negative control D={depth}");
        }
        // D = 0 is the local term alone.
        assert_eq!(series(0), local);
    }
}

/// The shadow scene: a matte plane y = 0 lit from (0, 10, 0), a sphere at (0, 5, 0) between the
/// light and the point the centre pixel sees (the origin), the camera off to the side.
fn shadow_scene(occluder_casts_shadows: bool, light_shadows: bool) -> whitted::scene::Scene {
    let eye = DVec3::new(0.0, 2.0, 6.0);
    let cam = camera(whitted::scene::Projection::Pinhole { view_distance: 2.0 }, eye, DVec3::ZERO, DVec3::Y, 0.01);
    let mut s = scene(N, N, cam);
    s.ambient = DVec3::splat(0.5);
    s.lights.push(point_light(DVec3::new(0.0, 10.0, 0.0), DVec3::splat(1.5), light_shadows));
    let floor = s.add_material(matte(0.3, 0.7, DVec3::new(0.8, 0.6, 0.4)));
    let ball = s.add_material(matte(0.3, 0.7, DVec3::ONE));
    s.planes.push(plane(DVec3::ZERO, DVec3::Y, floor));
    s.spheres.push(whitted::scene::Sphere {
        casts_shadows: occluder_casts_shadows,
        ..sphere(DVec3::new(0.0, 5.0, 0.0), 1.0, ball)
    });
    s
}

/// A point in shadow gets ambient only:  L = ka * cd * La.
/// The same point with the occluder's `casts_shadows = false` (or the light's shadows off) is
/// lit; there n = +y and wi = +y up to rounding of the hit point (~1e-15), so n.wi = 1 and
///     L = ka * cd * La + kd * cd / pi * ls.
#[test]
fn shadowed_point_gets_ambient_only() {
    let (ka, kd, cd, la, ls) = (0.3, 0.7, DVec3::new(0.8, 0.6, 0.4), DVec3::splat(0.5), DVec3::splat(1.5));
    let ambient_only = ka * cd * la;
    let lit = ambient_only + kd * cd / PI * ls;
    for b in backends() {
        let tol = b.rel_tol();
        let (film, _) = render(b, &shadow_scene(true, true));
        let px = film.get(MID, MID);
        check_rgb(px, ambient_only, tol).unwrap_or_else(|e| panic!("{} in shadow: {e}", b.name()));
        assert!(check_rgb(px, lit, tol).is_err(), "negative control: lit value where shadow is expected");

        for (what, s) in [
            ("occluder casts no shadow", shadow_scene(false, true)),
            ("light casts no shadow", shadow_scene(true, false)),
        ] {
            let (film, _) = render(b, &s);
            let px = film.get(MID, MID);
            check_rgb(px, lit, tol).unwrap_or_else(|e| panic!("{} {what}: {e}", b.name()));
            assert!(check_rgb(px, ambient_only, tol).is_err(), "negative control: shadow where lit is expected");
        }
    }
}

/// A reflective sphere seen and lit head-on (light behind the camera) in front of a coloured
/// background. At the centre n = wi = wo = +z, so r = -wi + 2 (n.wi) n = wi and r.wo = 1:
///     direct = ka cd La + (kd cd / pi + ks cs 1^exp) ls.
/// With max_depth 0 no reflected ray is spawned: L = direct. With max_depth 1 the reflected ray
/// goes back along +z and misses: L = direct + kr cr background.
#[test]
fn max_depth_zero_shows_no_reflection() {
    let (ka, kd, cd, ks, cs, exp) = (0.2, 0.5, DVec3::new(0.9, 0.4, 0.1), 0.3, DVec3::new(1.0, 0.9, 0.8), 20.0);
    let (kr, cr) = (0.8, DVec3::new(0.5, 1.0, 0.75));
    let (la, ls, bg) = (DVec3::splat(0.4), DVec3::new(1.0, 1.5, 2.0), DVec3::new(0.3, 0.6, 0.9));
    let build = |max_depth| {
        let mut s = scene(N, N, pinhole_down_z(DVec3::new(0.0, 0.0, 5.0), 5.0, 0.05));
        s.render.max_depth = max_depth;
        s.render.background = bg;
        s.ambient = la;
        s.lights.push(point_light(DVec3::new(0.0, 0.0, 10.0), ls, true));
        let m = s.add_material(reflective(phong(ka, kd, cd, ks, cs, exp), kr, cr));
        s.spheres.push(sphere(DVec3::ZERO, 1.0, m));
        s
    };
    let direct = ka * cd * la + (kd * cd / PI + ks * cs) * ls;
    let with_reflection = direct + kr * cr * bg;
    for b in backends() {
        let tol = b.rel_tol();
        let (film, counts) = render(b, &build(0));
        let px = film.get(MID, MID);
        check_rgb(px, direct, tol).unwrap_or_else(|e| panic!("{} max_depth 0: {e}", b.name()));
        assert_eq!(counts.reflected, 0, "max_depth 0 spawns no reflected rays");
        assert!(check_rgb(px, with_reflection, tol).is_err(), "negative control: reflection at max_depth 0");

        let (film, counts) = render(b, &build(1));
        let px = film.get(MID, MID);
        check_rgb(px, with_reflection, tol).unwrap_or_else(|e| panic!("{} max_depth 1: {e}", b.name()));
        assert!(counts.reflected > 0);
        assert!(check_rgb(px, direct, tol).is_err(), "negative control: no reflection at max_depth 1");
    }
}
