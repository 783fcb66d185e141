//! Deep recursion between mirrors: parallel mirrors to depth 64, and the inside of a mirror sphere.

use super::*;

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
