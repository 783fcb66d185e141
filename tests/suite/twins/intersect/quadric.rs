//! The cylinder and disk test of shaders/intersect.wgsl (`quadric_t`) against
//! `cpu::intersect::quadric_beyond`: the cases, and the test with its negative controls.

use glam::DVec3;
use whitted::cpu::intersect as cpu;
use whitted::gpu::pack::GpuQuadric;
use whitted::scene::{Quadric, QuadricKind};

use super::expect::{Tally, check_hit, quadric_expect, t_min};
use super::{
    FAR, INTERSECT, QuadricCase, intersect_twin, ray_in, scale_and_centre, t_max_near, wider_bounds_exceed_the_cap,
};
use crate::common::{self, Rng};
use crate::twins::harness::{d3, f3, module, must_fail, round_dir, variant};

/// The cap on undecided cases (see the others' in intersect.rs): what the bounds leave
/// undecided today (15.1% under either offset; the generator aims many rays at silhouettes, rims,
/// ends and t's limits on purpose, and is seeded) with a quarter more as margin. Bounds 10 times
/// wider exceed it (the negative control).
pub(super) const MAX_UNDECIDED_QUADRICS: f64 = 0.19;

fn cpu_quadric(c: &QuadricCase) -> Quadric {
    Quadric {
        kind: if c.q.kind == 1 { QuadricKind::Disk } else { QuadricKind::Cylinder },
        base: d3(c.q.base),
        axis: d3(c.q.axis),
        height: c.q.height as f64,
        radius: c.q.radius as f64,
        material: 0,
        casts_shadows: true,
    }
}

/// Rays at random cylinders (odd cases) and disks (even): aimed inside, within 1e-8..1e-2 radii
/// of the silhouette or rim (either side), near a cylinder's ends, from inside a cylinder or
/// nearly parallel to a disk, at random, and from just off the surface (t around the book's
/// 1e-3).
fn quadric_cases() -> Vec<QuadricCase> {
    let mut rng = Rng(24);
    let mut cases = Vec::new();
    for i in 0..12_000 {
        let (mut r, mut base) = scale_and_centre(&mut rng);
        let axis = DVec3::from(round_dir(rng.unit_vector()).map(f64::from));
        let disk = i % 2 == 0;
        let h = if disk { 0.0 } else { r * rng.log_uniform(-1.0, 1.0) };
        let sign = |rng: &mut Rng| if rng.f64() < 0.5 { 1.0 } else { -1.0 };
        // A point of the surface at axial height z (0 for a disk) and radial distance k r.
        let at = |rng: &mut Rng, z: f64, k: f64, base: DVec3, r: f64| base + z * axis + k * r * rng.perpendicular(axis);
        let (o, d) = match (i / 2) % 5 {
            0 => {
                let o = base + r * rng.log_uniform(0.2, 1.5) * rng.unit_vector();
                {
                    let (z, k) = (rng.f64() * h, 0.9 * rng.f64());
                    (o, at(&mut rng, z, k, base, r) - o)
                }
            }
            1 => {
                // Across the axis, passing 1 +- eps radii from it (the silhouette), or at a rim.
                let eps = rng.log_uniform(-8.0, -2.0) * sign(&mut rng);
                let z = rng.f64() * h;
                let p = at(&mut rng, z, 1.0 + eps, base, r);
                let d = if disk { -axis + 0.7 * rng.perpendicular(axis) } else { rng.perpendicular(axis) };
                let d = (d + 0.3 * rng.f64() * axis).normalize();
                (p - r * rng.log_uniform(-0.7, 0.3) * d, d)
            }
            2 => {
                if disk {
                    // Nearly parallel to the disk, from just off its plane.
                    let o = base
                        + sign(&mut rng) * r * rng.log_uniform(-6.0, -1.0) * axis
                        + 2.0 * r * rng.perpendicular(axis);
                    (o, (base - o).normalize() + rng.log_uniform(-7.0, -1.0) * sign(&mut rng) * axis)
                } else {
                    // Toward a point 1e-7..1e-2 of the height beyond or before an end.
                    let z = if rng.f64() < 0.5 { 0.0 } else { h } + h * rng.log_uniform(-7.0, -2.0) * sign(&mut rng);
                    let p = at(&mut rng, z, 1.0, base, r);
                    let o = p + r * rng.log_uniform(0.0, 1.0) * rng.unit_vector();
                    (o, p - o)
                }
            }
            3 => {
                if disk {
                    (base + r * rng.log_uniform(0.1, 2.0) * rng.unit_vector(), rng.unit_vector())
                } else {
                    let (z, k) = (rng.f64() * h, 0.8 * rng.f64());
                    (at(&mut rng, z, k, base, r), rng.unit_vector())
                }
            }
            _ => {
                r = rng.range(0.5, 5.0);
                base = rng.unit_vector() * rng.range(0.0, 10.0);
                let z = rng.f64() * h;
                let p = at(&mut rng, z, if disk { 0.5 } else { 1.0 }, base, r);
                let n = if disk { axis * sign(&mut rng) } else { (p - base - (p - base).dot(axis) * axis) / r };
                let off = rng.log_uniform(-4.5, -1.5);
                (p + off * n, -n + 0.5 * rng.perpendicular(n))
            }
        };
        let q = GpuQuadric {
            base: f3(base),
            radius: r as f32,
            axis: round_dir(axis),
            height: h as f32,
            kind: disk as u32,
            material: 0,
            casts_shadows: 1,
            _pad0: 0,
        };
        let mut case = QuadricCase { ray: ray_in(o, d), q };
        let t = cpu::quadric(&cpu_quadric(&case), &case.ray.ray(), FAR as f64).map(|h| h.t);
        case.ray.t_max = t_max_near(&mut rng, t);
        cases.push(case);
    }
    cases
}

fn check_quadrics(cases: &[QuadricCase], out: &[[f32; 4]], book: bool) -> Result<Tally, String> {
    let (tmin_twin, tmin) = t_min(book, |t| t.quadric);
    let mut tally = Tally::default();
    for (c, o) in cases.iter().zip(out) {
        let twin = cpu::quadric_beyond(&cpu_quadric(c), &c.ray.ray(), tmin_twin, c.ray.t_max as f64).map(|h| h.t);
        check_hit(&mut tally, &quadric_expect(c, tmin), o[0], twin, c)?;
    }
    Ok(tally)
}

/// The cylinder and disk test of intersect.wgsl against `cpu::intersect::quadric_beyond`, hit
/// or miss and t.
///
/// Bound on t: `quadric_expect` carries each step through `E`. A disk is the plane test (t to
/// about 12 U relative) and then |on|^2 against r^2 at the rim. A cylinder is the sphere's
/// algorithm in the plane across the axis, with a = |dq|^2 in place of 1: fq, dq to a few U of
/// |f| and 1; l = fq - (b/a) dq to about 8 U |f|; disc = a (r^2 - l.l), whose bound over
/// 2 sqrt(disc) is the root's sensitivity, growing toward the silhouette; the two ends compare
/// z = fz + t dz with 0 and the height, each to U (|fz| + |t dz|).
///
/// Band: hit and miss may differ only where disc is within its bound of zero (the silhouette),
/// a disk hit's |on|^2 within its bound of r^2 (the rim), z within its bound of an end, or t
/// within its bound of t_min or t_max.
#[test]
fn quadric_t_against_cpu_quadric() {
    if common::gpu().is_none() {
        return;
    }
    let cases = quadric_cases();
    let source = module(&["intersect.wgsl"], INTERSECT);
    wider_bounds_exceed_the_cap("quadric_t", &source, "twin_quadric", 24, &cases, check_quadrics);
    match intersect_twin("quadric_t", &source, "twin_quadric", 24, &cases, check_quadrics) {
        Ok(report) => eprintln!("quadric_t:\n  {report}"),
        Err(e) => panic!("quadric_t (shaders/intersect.wgsl) drifted from cpu::intersect::quadric: {e}"),
    }
    // Negative controls: the radius squared 1e-4 too large, which moves the silhouette and the
    // rim by 5e-5 radii, far outside the band; and the far end of every cylinder dropped (a
    // root past the end counts), which the end cases see.
    let wide = variant(&source, "let rr = r * r;", "let rr = r * r * 1.0001;");
    must_fail(intersect_twin("quadric_t", &wide, "twin_quadric", 24, &cases, check_quadrics), "r^2 1e-4 too large");
    let endless = variant(&source, "z0 >= -s0 && z0 <= h + s0;", "z0 >= -s0;");
    must_fail(intersect_twin("quadric_t", &endless, "twin_quadric", 24, &cases, check_quadrics), "no far end");
}
