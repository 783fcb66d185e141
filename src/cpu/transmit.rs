//! The book's perfect transmitter (Suffern ch. 27, `PerfectTransmitter::tir` and `sample_f`):
//! which way a ray refracts at a transparent surface, and when it cannot; its Fresnel
//! reflectance (ch. 28, `FresnelReflector::fresnel`); and what a transmitting hit hands its two
//! children (`split`). GPU twins: `refraction`, `fresnel` and `split` in shaders/shade.wgsl.
//!
//! Inside and outside. The shading normal `ns` points outside: a ray arriving from the side it
//! points to (`ns.wo > 0`) enters, with `eta = ior`; one arriving from the other side leaves,
//! with `eta = 1 / ior`, and the normal is turned to face it. Snell's law then gives
//! `cos_t^2 = 1 - (1 - cos_i^2) / eta^2`; below zero there is no transmitted ray (total
//! internal reflection), and the book returns the whole of the reflected ray.
//!
//! Floating point. `cos_t^2` is formed from `cos_i^2`, which is within a few ulps of the exact
//! value for unit vectors; exactly at the critical angle it is 0 and `cos_t` is 0, a ray that
//! grazes along the surface (counted as transmitted, as the book's `<` test has it). Its origin
//! is offset through the surface by the hit's error bound like every other spawned ray
//! (`intersect::spawn_origin`), so a grazing transmitted ray starts on the far side.

use glam::DVec3;

use crate::scene::{Material, MaterialKind, Rgb};

/// What a transparent surface does with the ray that reached it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refraction {
    /// The transmitted direction (unit), or zero at total internal reflection.
    pub wt: DVec3,
    /// The relative index across the surface in the ray's direction: `ior` entering, `1 / ior`
    /// leaving. The transmitted radiance is scaled by `kt / eta^2`.
    pub eta: f64,
    /// Total internal reflection: no transmitted ray.
    pub tir: bool,
}

/// The refraction of the ray arriving along `-wo` at a surface of index `ior` whose (outward)
/// shading normal is `ns`; `wo` and `ns` unit.
pub fn refraction(wo: DVec3, ns: DVec3, ior: f64) -> Refraction {
    let mut cos_i = ns.dot(wo);
    let mut n = ns;
    let mut eta = ior;
    if cos_i < 0.0 {
        cos_i = -cos_i;
        n = -n;
        eta = 1.0 / eta;
    }
    let cos_t2 = 1.0 - (1.0 - cos_i * cos_i) / (eta * eta);
    if cos_t2 < 0.0 {
        return Refraction { wt: DVec3::ZERO, eta, tir: true };
    }
    let wt = -wo / eta - (cos_t2.sqrt() - cos_i / eta) * n;
    Refraction { wt, eta, tir: false }
}

/// The unpolarised Fresnel reflectance of a dielectric interface for the ray arriving along
/// `-wo` at a surface of relative index `ior` (inside over outside) whose outward shading normal
/// is `ns`: the mean of the squared parallel and perpendicular amplitude ratios, as the book's
/// `FresnelReflector::fresnel` writes them. At normal incidence it is `((ior - 1) / (ior + 1))^2`
/// (0.04 for glass); call it only where `refraction` finds no total internal reflection.
///
/// Floating point: with `cos_t` from the same `cos_t^2` as `refraction`, both ratios' numerators
/// and denominators are sums of non-negative terms except the one difference each, so the
/// relative error stays a few ulps except near `r = 0` (Brewster's angle for `r_parallel`),
/// where the squared ratio is itself near 0 and its absolute error is what matters.
pub fn fresnel(wo: DVec3, ns: DVec3, ior: f64) -> f64 {
    let mut cos_i = ns.dot(wo);
    let mut eta = ior;
    if cos_i < 0.0 {
        cos_i = -cos_i;
        eta = 1.0 / eta;
    }
    let cos_t = (1.0 - (1.0 - cos_i * cos_i) / (eta * eta)).max(0.0).sqrt();
    let r_parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (r_parallel * r_parallel + r_perpendicular * r_perpendicular)
}

/// What a transmitting hit spawns: the transmitted direction (unless total internal
/// reflection), each child's weight, and the filter colour of the side each child travels on
/// (raised to the distance it goes before its next hit: `absorbed`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Split {
    /// The refraction: transmitted direction, relative index, total internal reflection.
    pub refraction: Refraction,
    /// The reflected child's weight: the whole ray (1) at total internal reflection, else a
    /// Transparent's `kr cr` or a Dielectric's Fresnel reflectance `F`.
    pub kr: Rgb,
    /// The transmitted child's weight: `kt / eta^2` (Transparent) or `(1 - F) / eta^2`
    /// (Dielectric); zero at total internal reflection.
    pub kt: Rgb,
    /// The filter on the reflected child's side (the side `wo` is on): white but for a
    /// Dielectric, whose `cf_out` applies entering and `cf_in` leaving.
    pub cf_reflected: Rgb,
    /// The filter on the transmitted child's side, the other one.
    pub cf_transmitted: Rgb,
}

/// The book's `Transparent::shade` and `Dielectric::shade` up to the two `trace_ray` calls: for
/// the ray arriving along `-wo` at a hit on `m` (which `transmits`) with outward shading normal
/// `ns`. GPU twin: `split` in shaders/shade.wgsl.
pub fn split(m: &Material, wo: DVec3, ns: DVec3) -> Split {
    let refraction = refraction(wo, ns, m.ior);
    let entering = ns.dot(wo) >= 0.0;
    let (cf_reflected, cf_transmitted) = match (m.kind, entering) {
        (MaterialKind::Dielectric, true) => (m.cf_out, m.cf_in),
        (MaterialKind::Dielectric, false) => (m.cf_in, m.cf_out),
        _ => (DVec3::ONE, DVec3::ONE),
    };
    let (kr, kt) = if refraction.tir {
        (DVec3::ONE, DVec3::ZERO)
    } else {
        let eta2 = refraction.eta * refraction.eta;
        if m.kind == MaterialKind::Dielectric {
            let f = fresnel(wo, ns, m.ior);
            (DVec3::splat(f), DVec3::splat((1.0 - f) / eta2))
        } else {
            (m.kr * m.cr, DVec3::splat(m.kt / eta2))
        }
    };
    Split { refraction, kr, kt, cf_reflected, cf_transmitted }
}

/// What a filter `cf` leaves of the light that travels a distance `t` through it, `cf^t` per
/// channel (the book's `cf.powc(t)`); a channel at 1 (no filter) stays exactly 1, so an
/// unfiltered path's throughput is unchanged bit for bit. A ray that meets nothing travels
/// forever (`t` infinite; the book's `kHugeValue`): every filtered channel goes to 0.
pub fn absorbed(cf: Rgb, t: f64) -> Rgb {
    let one = |c: f64| if c >= 1.0 { 1.0 } else { c.powf(t) };
    DVec3::new(one(cf.x), one(cf.y), one(cf.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At normal incidence Fresnel's equations give `((n - 1) / (n + 1))^2` from either side;
    /// at grazing incidence everything reflects; and below the critical angle, leaving, the
    /// reflectance rises to 1 as the angle reaches it. Control: the reflectance at 60 degrees is
    /// not the normal-incidence value.
    #[test]
    fn fresnel_reflectance_has_the_textbook_values() {
        let n = DVec3::Z;
        let r0 = ((1.5f64 - 1.0) / (1.5 + 1.0)).powi(2);
        assert!((fresnel(DVec3::Z, n, 1.5) - r0).abs() < 1e-15);
        assert!((fresnel(-DVec3::Z, n, 1.5) - r0).abs() < 1e-15);
        let grazing = DVec3::new(1.0, 0.0, 1e-12).normalize();
        assert!(fresnel(grazing, n, 1.5) > 1.0 - 1e-9);
        let critical = (1.0f64 / 1.5).asin() - 1e-9;
        let inside = DVec3::new(critical.sin(), 0.0, -critical.cos());
        assert!(fresnel(inside, n, 1.5) > 0.999, "{}", fresnel(inside, n, 1.5));
        let a = 60f64.to_radians();
        assert!((fresnel(DVec3::new(a.sin(), 0.0, a.cos()), n, 1.5) - r0).abs() > 0.03);
    }

    /// A dielectric's children: `F` and `(1 - F) / eta^2`, and the filter of the side each goes
    /// to (entering: reflected outside, transmitted inside; leaving the other way round).
    #[test]
    fn a_dielectric_splits_by_fresnel_and_filters_by_side() {
        let mut m = Material::unlit(MaterialKind::Dielectric);
        (m.ior, m.cf_in, m.cf_out) = (1.5, DVec3::new(0.5, 0.6, 0.7), DVec3::new(0.9, 1.0, 1.0));
        let enter = split(&m, DVec3::Z, DVec3::Z);
        let f = 0.04;
        assert!((enter.kr - DVec3::splat(f)).abs().max_element() < 1e-15, "{enter:?}");
        assert!((enter.kt - DVec3::splat((1.0 - f) / 2.25)).abs().max_element() < 1e-15, "{enter:?}");
        assert_eq!((enter.cf_reflected, enter.cf_transmitted), (m.cf_out, m.cf_in));
        let leave = split(&m, -DVec3::Z, DVec3::Z);
        assert!((leave.kt - DVec3::splat((1.0 - f) * 2.25)).abs().max_element() < 1e-14, "{leave:?}");
        assert_eq!((leave.cf_reflected, leave.cf_transmitted), (m.cf_in, m.cf_out));
        let a = 60f64.to_radians();
        let tir = split(&m, DVec3::new(a.sin(), 0.0, -a.cos()), DVec3::Z);
        assert!(tir.refraction.tir && tir.kr == DVec3::ONE && tir.kt == DVec3::ZERO, "{tir:?}");
    }

    /// `cf^t`, white exactly 1 at every distance (also infinite), and a filtered channel 0 at
    /// infinity. Control: a filter of 0.5 over distance 2 is not 0.5.
    #[test]
    fn filters_absorb_by_distance() {
        let cf = DVec3::new(0.5, 1.0, 0.0);
        assert_eq!(absorbed(cf, 2.0), DVec3::new(0.25, 1.0, 0.0));
        assert_eq!(absorbed(cf, f64::INFINITY), DVec3::new(0.0, 1.0, 0.0));
        assert_eq!(absorbed(DVec3::ONE, f64::INFINITY), DVec3::ONE);
        assert_ne!(absorbed(cf, 2.0).x, 0.5);
    }

    /// At normal incidence the ray goes straight through, entering (eta = ior) and leaving
    /// (eta = 1 / ior).
    #[test]
    fn normal_incidence_goes_straight_through() {
        let n = DVec3::Z;
        let enter = refraction(DVec3::Z, n, 1.5);
        assert_eq!((enter.tir, enter.eta), (false, 1.5));
        assert!((enter.wt - -DVec3::Z).length() < 1e-15, "{:?}", enter.wt);
        let leave = refraction(-DVec3::Z, n, 1.5);
        assert_eq!((leave.tir, leave.eta), (false, 1.0 / 1.5));
        assert!((leave.wt - DVec3::Z).length() < 1e-15, "{:?}", leave.wt);
    }

    /// Snell's law: sin_t = sin_i / eta, the transmitted ray unit and on the far side, in the
    /// plane of incidence. Control: the same check with eta inverted fails.
    #[test]
    fn the_transmitted_ray_obeys_snell_s_law() {
        let n = DVec3::Y;
        for deg in [10.0f64, 30.0, 45.0, 60.0, 80.0] {
            let a = deg.to_radians();
            let wo = DVec3::new(a.sin(), a.cos(), 0.0);
            let r = refraction(wo, n, 1.33);
            assert!(!r.tir);
            assert!((r.wt.length() - 1.0).abs() < 1e-14, "{deg}: |wt| = {}", r.wt.length());
            assert!(r.wt.y < 0.0 && r.wt.z.abs() < 1e-15, "{deg}: {:?}", r.wt);
            let sin_t = (-r.wt.x).clamp(-1.0, 1.0);
            assert!((sin_t - a.sin() / 1.33).abs() < 1e-14, "{deg}: sin_t {sin_t}");
            assert!((sin_t - a.sin() * 1.33).abs() > 1e-3, "control: inverted eta also fits at {deg}");
        }
    }

    /// Leaving glass (ior 1.5) the critical angle is asin(1 / 1.5): a hundredth of a degree
    /// below it the ray still transmits, nearly grazing; a hundredth above, it totally
    /// reflects. Entering, nothing totally reflects, even at grazing incidence.
    #[test]
    fn total_internal_reflection_begins_at_the_critical_angle() {
        let n = DVec3::Y;
        let critical = (1.0f64 / 1.5).asin();
        let inside = |a: f64| DVec3::new(a.sin(), -a.cos(), 0.0);
        let below = refraction(inside(critical - 1e-2_f64.to_radians()), n, 1.5);
        assert!(!below.tir && below.wt.y > 0.0 && below.wt.y < 0.03, "{below:?}");
        let above = refraction(inside(critical + 1e-2_f64.to_radians()), n, 1.5);
        assert!(above.tir && above.wt == DVec3::ZERO, "{above:?}");
        let grazing = refraction(DVec3::new(1.0, 1e-9, 0.0).normalize(), n, 1.5);
        assert!(!grazing.tir && grazing.wt.y < 0.0, "{grazing:?}");
    }
}
