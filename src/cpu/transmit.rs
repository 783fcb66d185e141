//! The book's perfect transmitter (Suffern ch. 27, `PerfectTransmitter::tir` and `sample_f`):
//! which way a ray refracts at a transparent surface, and when it cannot. GPU twin:
//! `refraction` in shaders/shade.wgsl.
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

#[cfg(test)]
mod tests {
    use super::*;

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
