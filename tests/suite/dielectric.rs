//! The book's Dielectric (Suffern ch. 28) against closed forms, on both back ends, each with the
//! formula it checks and a negative control: a slab at normal incidence (Fresnel's series and
//! its partial sums by depth), its colour filters inside and outside, Fresnel's equations below
//! the critical angle and total internal reflection above it, and a filtered glass sphere held
//! to the reference pixel by pixel.

use crate::common;

use crate::refraction::{N, half_space_of, slab_of};
use common::*;
use glam::DVec3;
use whitted::scene::Scene;

/// `refraction::slab_of` a dielectric of relative index `ior` and filters `cf_in`, `cf_out`,
/// with an emitter of radiance 1 behind it.
fn slab(ior: f64, cf_in: DVec3, cf_out: DVec3, max_depth: u32) -> Scene {
    slab_of(dielectric(ior, cf_in, cf_out), DVec3::ONE, max_depth)
}

/// At normal incidence each face reflects R = ((n - 1) / (n + 1))^2 and transmits 1 - R, and
/// the 1/eta^2 of the way in cancels the eta^2 of the way out. Straight through weighs
/// (1 - R)^2; each round trip between the faces inside adds R^2; the reflections toward the
/// camera leave into the black background. So with an emitter of 1 behind,
///     L_K = (1 - R)^2 sum_{k=0..K} R^(2k)  ->  (1 - R) / (1 + R),
/// with K = (max_depth - 2) / 2 round trips within the depth (front face at depth 0, back at
/// 1, the emitter at 2). An index of 2.5 (R = 0.18) keeps each term up to depth 8 above the
/// tolerance, so one term short is rejected. Controls: the series one term short, and the
/// limit against its first term.
#[test]
fn a_dielectric_slab_transmits_fresnel_s_series_by_depth() {
    let n = 2.5f64;
    let r = ((n - 1.0) / (n + 1.0)).powi(2);
    let partial = |k: i32| DVec3::splat((1.0 - r).powi(2) * (0..=k).map(|i| r.powi(2 * i)).sum::<f64>());
    for b in backends() {
        for depth in [2u32, 4, 6, 8] {
            let k = (depth as i32 - 2) / 2;
            let (film, counts) = render(b, &slab(n, DVec3::ONE, DVec3::ONE, depth));
            check_uniform(&film, partial(k), b.rel_tol()).unwrap_or_else(|e| panic!("{} depth {depth}: {e}", b.name()));
            if k > 0 {
                assert!(check_uniform(&film, partial(k - 1), b.rel_tol()).is_err(), "control: one round trip short");
            }
            assert_eq!(counts.dropped, 0, "{}", b.name());
        }
        // Deep enough that R^(2K) is far below the tolerance: the series' limit.
        let (film, counts) = render(b, &slab(n, DVec3::ONE, DVec3::ONE, 24));
        check_uniform(&film, DVec3::splat((1.0 - r) / (1.0 + r)), b.rel_tol())
            .unwrap_or_else(|e| panic!("{}: {e}", b.name()));
        assert!(check_uniform(&film, partial(0), 1e-6).is_err(), "control: the limit is not the first term");
        // Per pixel at depth 24: 23 face hits before the limit, each reflecting and
        // transmitting (the front face's first reflection and every transmission but the ones
        // into the emitter end their branch), and the one at depth 24 cut.
        let pixels = (N * N) as u64;
        assert_eq!(
            (counts.refracted, counts.reflected, counts.cut, counts.dropped),
            (24 * pixels, 24 * pixels, pixels, 0),
            "{}",
            b.name()
        );
    }
}

/// The filters: a ray a Dielectric spawns is scaled by cf^t over the distance t to its next
/// hit, `cf_in` inside and `cf_out` outside (the book's `cf.powc(t)`). Inside, each crossing
/// of the slab is 1 long; the way out of the back face to the emitter is 5 long, outside:
///     L = (1 - R)^2 cf_in cf_out^5 sum_k (R^2 cf_in^2)^k.
/// The primary ray was not spawned by the slab, so it is not filtered. The f32 kernel measures
/// each distance from its spawn origin, which `offset_origin` pushes off the surface by the
/// hit's error bound (here about 3.5e-5 at each end, the slab being 9-10 units from the eye),
/// so cf^t is off by |ln cf| times that, 5e-5 relative for cf 0.5 over the 1-unit crossing:
/// the GPU is held to 2e-4. Control: the filters swapped.
#[test]
fn a_dielectric_filters_by_distance_on_each_side() {
    let n = 1.5f64;
    let r = ((n - 1.0) / (n + 1.0)).powi(2);
    let (cf_in, cf_out) = (DVec3::new(0.5, 0.8, 1.0), DVec3::new(0.9, 1.0, 0.95));
    let expected = |cf_in: DVec3, cf_out: DVec3| {
        let series = (0..=5).map(|i| (r * r * cf_in * cf_in).powf(i as f64)).fold(DVec3::ZERO, |a, b| a + b);
        (1.0 - r).powi(2) * cf_in * cf_out.powf(5.0) * series
    };
    for b in backends() {
        let tol = if b.name() == "cpu" { b.rel_tol() } else { 2e-4 };
        let (film, counts) = render(b, &slab(n, cf_in, cf_out, 12));
        check_uniform(&film, expected(cf_in, cf_out), tol).unwrap_or_else(|e| panic!("{}: {e}", b.name()));
        assert!(check_uniform(&film, expected(cf_out, cf_in), tol).is_err(), "control: filters swapped");
        assert_eq!(counts.dropped, 0);
    }
}

/// A camera inside a dielectric half-space (`refraction::half_space_of`), looking up at the
/// plane at `angle` degrees from its normal, the background `bg` above and an emitter `le` below.
/// Leaving glass of index 1.5 (eta = 1 / 1.5), Fresnel's equations for the unpolarised
/// reflectance, written from the indices n_i = 1.5, n_t = 1 with Snell's n_i sin_i = n_t sin_t,
///     r_s = (n_i cos_i - n_t cos_t) / (n_i cos_i + n_t cos_t)
///     r_p = (n_t cos_i - n_i cos_t) / (n_t cos_i + n_i cos_t),   F = (r_s^2 + r_p^2) / 2,
/// give L = F le + (1 - F) n_i^2 bg below the critical angle asin(1 / 1.5) = 41.81 degrees, and
/// above it the whole reflected ray, L = le.
fn inside(angle: f64) -> Scene {
    half_space_of(dielectric(1.5, DVec3::ONE, DVec3::ONE), angle)
}

#[test]
fn a_dielectric_reflects_by_fresnel_and_totally_past_the_critical_angle() {
    let (bg, le) = (DVec3::new(0.2, 0.4, 0.6), DVec3::new(1.0, 0.9, 0.8));
    let (ni, nt) = (1.5f64, 1.0f64);
    let fresnel = |angle: f64| {
        let (ci, si) = (angle.to_radians().cos(), angle.to_radians().sin());
        let ct = (1.0 - (ni * si / nt).powi(2)).sqrt();
        let rs = (ni * ci - nt * ct) / (ni * ci + nt * ct);
        let rp = (nt * ci - ni * ct) / (nt * ci + ni * ct);
        0.5 * (rs * rs + rp * rp)
    };
    for b in backends() {
        for angle in [0.0, 20.0, 35.0, 40.0] {
            let f = fresnel(angle);
            let expected = f * le + (1.0 - f) * ni * ni * bg;
            let (film, counts) = render(b, &inside(angle));
            check_uniform(&film, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{} at {angle}: {e}", b.name()));
            let wrong = 0.04 * le + 0.96 * ni * ni * bg;
            if angle > 30.0 {
                assert!(check_uniform(&film, wrong, b.rel_tol()).is_err(), "control: normal-incidence F at {angle}");
            }
            assert_eq!(
                (counts.refracted, counts.reflected),
                ((N * N) as u64, (N * N) as u64),
                "{} at {angle}",
                b.name()
            );
        }
        for angle in [42.0, 60.0] {
            let (film, counts) = render(b, &inside(angle));
            check_uniform(&film, le, b.rel_tol()).unwrap_or_else(|e| panic!("{} at {angle}: {e}", b.name()));
            assert_eq!((counts.refracted, counts.reflected), (0, (N * N) as u64), "{} at {angle}", b.name());
        }
    }
}

/// A filtered dielectric sphere over a lit floor, seen from outside (scenes/dielectric_sphere.toml
/// in small): no closed form, but the kernel must match the recursive reference pixel by pixel
/// and count for count (`whitted::parity::check`, with its own controls), and drop nothing.
#[test]
fn a_filtered_dielectric_sphere_matches_the_reference() {
    let Some(gpu) = gpu() else { return };
    let mut s = scene(48, 48, pinhole_down_z(DVec3::new(0.2, 0.5, 5.0), 1.0, 0.02));
    s.render.max_depth = 8;
    s.render.background = DVec3::new(0.5, 0.6, 0.8);
    s.ambient = DVec3::splat(0.2);
    s.lights.push(point_light(DVec3::new(3.0, 6.0, 5.0), DVec3::splat(2.0), true));
    let mut d = dielectric(1.5, DVec3::new(0.6, 0.85, 1.0), DVec3::ONE);
    (d.ks, d.exp) = (0.2, 2000.0);
    let glass = s.add_material(d);
    let floor = s.add_material(matte(0.3, 0.7, DVec3::new(0.8, 0.3, 0.2)));
    s.spheres.push(sphere(DVec3::new(0.0, 0.0, 0.0), 1.0, glass));
    s.planes.push(plane(DVec3::new(0.0, -1.0, 0.0), DVec3::Y, floor));
    let report = whitted::parity::check(gpu, "dielectric-sphere", &s, whitted::parity::MAX_MASKED, None)
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{report}");
    assert!(report.contains("refracted rays gpu"), "{report}");
}

/// The loader: a Dielectric takes the book's ch. 28 defaults (ks 0.2, exp 2000, eta_in 1.5,
/// eta_out 1, white filters) and stores `eta_in / eta_out`; an `eta` of 0 or a filter above 1
/// is one error naming the key and its line; a Transparent's key on a Dielectric is refused.
#[test]
fn the_loader_reads_a_dielectric_and_rejects_bad_indices_and_filters() {
    let head = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.glass]\ntype = \"dielectric\"\n";
    let tail = "[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"glass\"\n";
    let load = |keys: &str| whitted::load_str(&format!("{head}{keys}{tail}"), std::path::Path::new("t.toml"));
    let s = load("").unwrap();
    let m = s.materials[0];
    assert_eq!((m.ka, m.kd, m.ks, m.exp, m.ior), (0.0, 0.0, 0.2, 2000.0, 1.5));
    assert_eq!((m.cf_in, m.cf_out), (DVec3::ONE, DVec3::ONE));
    assert!(s.has_transmission() && !m.filters());
    let water = load("eta_in = 1.33\neta_out = 1.5\ncf_in = [0.5, 1, 1]\n").unwrap().materials[0];
    assert!((water.ior - 1.33 / 1.5).abs() < 1e-15 && water.filters(), "{water:?}");
    for (keys, key, what) in [
        ("eta_in = 0.0\n", "materials.glass.eta_in", "positive"),
        ("eta_out = -1.0\n", "materials.glass.eta_out", "positive"),
        ("cf_in = [0.5, 1.2, 1]\n", "materials.glass.cf_in", "[0, 1]"),
        ("cf_out = [0.5, -1, 1]\n", "materials.glass.cf_out", "negative"),
    ] {
        let e = load(keys).unwrap_err().to_string();
        assert!(e.contains("t.toml:7") && e.contains(key) && e.contains(what), "{keys}: {e}");
    }
    let e = load("kt = 0.5\n").unwrap_err().to_string();
    assert!(e.contains("materials.glass") && e.contains("kt"), "{e}");
}
