//! Refraction far from the eye: a transmitted ray must start on the far side of the surface it
//! crossed, at every distance, or it meets that surface again from inside and the slab's two
//! crossings no longer cancel.

use super::*;

/// An orthographic camera `distance` in front of a tilted glass slab (1 thick, its normal
/// (0.2, 0.3, 1) normalised, so that its hits are not exact in binary; kr 0, kt 0.8, ior 1.5)
/// with an emitter of radiance 1 at z = -5 behind it, no lights. Through parallel faces the
/// ray leaves at the angle it entered, so every pixel sees
///     L = kt^2 = 0.64
/// (in at kt / ior^2, out at kt ior^2), whatever the distance, as
/// tests/suite/refraction.rs's slab does at distance 9.
fn far_slab(distance: f64) -> Scene {
    let eye = DVec3::new(0.0, 0.0, 1.0 + distance);
    let cam = camera(Projection::Orthographic, eye, DVec3::ZERO, DVec3::Y, 0.01);
    let mut s = scene(8, 8, cam);
    s.render.max_depth = 3;
    let g = s.add_material(glass(0.0, 0.8, 1.5));
    let e = s.add_material(emissive(DVec3::ONE));
    let n = DVec3::new(0.2, 0.3, 1.0).normalize();
    s.planes.push(plane(n, n, g));
    s.planes.push(plane(DVec3::ZERO, -n, g));
    s.planes.push(plane(DVec3::new(0.0, 0.0, -5.0), DVec3::Z, e));
    s
}

/// The error-bound offset (the default `ray_offset`) keeps kt^2 from 10 to 1e4 units away on
/// every back end. At 1e5 one f32 ulp of the hit is 0.0078 and the f32 kernel's error bound on
/// the hit (src/cpu/intersect.rs) no longer leaves room for a slab 1 thick: the back face falls
/// inside it, so the f32 kernel is held to 1e4 and the f64 kernel (`precision = "f64"`) to 1e5.
/// Control on the GPU: f32 at 1e5 is not kt^2 (the limit is real, and f64 is what lifts it).
#[test]
fn refraction_stays_exact_far_from_the_eye() {
    let expected = DVec3::splat(0.64);
    for b in backends() {
        for distance in [10.0, 1e2, 1e3, 1e4] {
            let (film, counts) = render(b, &far_slab(distance));
            check_uniform(&film, expected, b.rel_tol()).unwrap_or_else(|e| panic!("{} at {distance}: {e}", b.name()));
            assert_eq!((counts.refracted, counts.reflected), (128, 0), "{} at {distance}", b.name());
        }
    }
    let Some(gpu) = backends().into_iter().find(|b| b.name() == "gpu") else { return };
    let mut f64_far = far_slab(1e5);
    f64_far.render.precision = whitted::scene::Precision::F64;
    let (film, _) = render(gpu, &f64_far);
    check_uniform(&film, expected, gpu.rel_tol()).unwrap_or_else(|e| panic!("gpu f64 at 1e5: {e}"));
    let (film, _) = render(gpu, &far_slab(1e5));
    assert!(check_uniform(&film, expected, gpu.rel_tol()).is_err(), "control: f32 resolved the slab at 1e5");
}
