//! Robust ray/primitive intersection in f64 for the reference tracer.
//!
//! Same algorithms as the kernel (`shaders/intersect.wgsl`), chosen for stability rather than
//! speed, so that the reference is trustworthy on the hard cases of `tests/suite/stability/`:
//! - spheres: Ray Tracing Gems ch. 7 ("Precision Improvements for Ray/Sphere Intersection"):
//!   the discriminant as `r^2 - |f - (f.d) d|^2` and the root pair `q`, `c/q`;
//! - triangles: watertight (Woop, Benthin, Wald 2013, as in pbrt-v4): no ray slips between two
//!   triangles that share an edge;
//! - planes: no division unless the quotient is known to be finite and below `T_MAX`;
//! - cylinders (`quadric`): the sphere's root pair in the plane across the axis, with the
//!   discriminant as `A (r^2 - |l|^2)`, `l` the ray's closest approach to the axis there; disks:
//!   the plane test, then the distance from the centre.
//!
//! Every hit point is re-projected onto its surface and carries an absolute error bound `err`;
//! secondary rays start at `p + err * n` on the side they leave toward (`offset_origin`), the
//! error-bound offset of pbrt-v4 (Pharr, Jakob, Humphreys, 4th ed., sec. 6.8). That replaces the
//! book's fixed `kEpsilon` (1e-3, 1e-4), which is too large near the origin and, in f32, smaller
//! than one ulp beyond |x| = 2048.

use glam::DVec3;

use crate::camera::Ray;
use crate::scene::{Plane, Quadric, QuadricKind, RayOffset, Sphere, Triangle};

/// The farthest hit any ray accepts: large, finite (the kernel may assume finite math).
pub const T_MAX: f64 = 1e30;

/// Unit roundoff of f64.
const EPS: f64 = f64::EPSILON * 0.5;
/// Error-bound multiplier: generous over the few operations each re-projection takes, so the
/// offset origin is certainly on the intended side of the surface.
const ERR_K: f64 = 64.0;

/// Where a ray meets a primitive, with what the shading and the next ray's offset need.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Distance along the ray (its direction is unit length).
    pub t: f64,
    /// Re-projected onto the surface.
    pub p: DVec3,
    /// Geometric unit normal (as stored, not yet flipped toward the ray).
    pub ng: DVec3,
    /// Shading unit normal: interpolated vertex normals on smooth triangles, else `ng`.
    pub ns: DVec3,
    /// Absolute error bound on each component of `p`.
    pub err: f64,
    /// Index into `Scene::materials`.
    pub material: u32,
}

fn max_abs(v: DVec3) -> f64 {
    v.abs().max_element()
}

/// The smallest t each kind of primitive accepts: 0 with error-bound offsets (the origin is
/// already off the surface), the book's `kEpsilon` otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TMin {
    /// For spheres.
    pub sphere: f64,
    /// For planes.
    pub plane: f64,
    /// For triangles.
    pub triangle: f64,
    /// For cylinders and disks.
    pub quadric: f64,
}

impl TMin {
    /// The smallest t under `offset`.
    pub fn of(offset: RayOffset) -> TMin {
        match offset {
            RayOffset::ErrorBound => TMin { sphere: 0.0, plane: 0.0, triangle: 0.0, quadric: 0.0 },
            // Suffern's kEpsilon: 0.001 in Sphere, Plane, OpenCylinder and Disk, 0.0001 in
            // Triangle (BOOK_EPSILON_* in shaders/intersect.wgsl).
            RayOffset::BookEpsilon => TMin { sphere: 1e-3, plane: 1e-3, triangle: 1e-4, quadric: 1e-3 },
        }
    }
}

/// Where a secondary ray leaving `h` toward `dir` starts, under the scene's strategy.
pub fn spawn_origin(offset: RayOffset, h: &Hit, dir: DVec3) -> DVec3 {
    match offset {
        RayOffset::ErrorBound => offset_origin(h, dir),
        RayOffset::BookEpsilon => h.p,
    }
}

/// The origin for a ray leaving hit point `p` in direction `dir`: pushed by the error bound
/// along the geometric normal to the side `dir` points to.
pub fn offset_origin(h: &Hit, dir: DVec3) -> DVec3 {
    let d = h.ng.abs().dot(DVec3::splat(h.err));
    let side = if h.ng.dot(dir) < 0.0 { -1.0 } else { 1.0 };
    h.p + side * d * h.ng
}

/// The first hit with `0 < t < t_max`.
pub fn sphere(s: &Sphere, ray: &Ray, t_max: f64) -> Option<Hit> {
    sphere_beyond(s, ray, 0.0, t_max)
}

/// The first hit with `t_min < t < t_max`.
pub fn sphere_beyond(s: &Sphere, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
    // Ray Tracing Gems ch. 7: with unit d, b = f.d and the discriminant r^2 - |f - b d|^2 does
    // not cancel catastrophically when the sphere is small and far away.
    let f = ray.o - s.center;
    let b = f.dot(ray.d);
    let l = f - b * ray.d;
    let disc = s.radius * s.radius - l.dot(l);
    if disc < 0.0 {
        return None;
    }
    let c = f.dot(f) - s.radius * s.radius;
    let q = -b - disc.sqrt().copysign(b);
    // Roots c/q and q (a = 1); q = 0 only when b = 0 and disc = 0 (tangent through the centre
    // plane), where both roots are 0.
    let (mut t0, mut t1) = if q != 0.0 { (c / q, q) } else { (0.0, 0.0) };
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    let t = if t0 > t_min { t0 } else { t1 };
    if !(t > t_min && t > 0.0 && t < t_max) {
        return None;
    }
    let raw = ray.o + t * ray.d;
    let n = (raw - s.center) / s.radius;
    let n = if n.length_squared() > 0.0 { n.normalize() } else { DVec3::Y };
    let p = s.center + s.radius * n;
    let err = ERR_K * EPS * (max_abs(s.center) + s.radius);
    Some(Hit { t, p, ng: n, ns: n, err, material: s.material })
}

/// The hit with `0 < t < t_max`.
pub fn plane(pl: &Plane, ray: &Ray, t_max: f64) -> Option<Hit> {
    plane_beyond(pl, ray, 0.0, t_max)
}

/// The hit with `t_min < t < t_max`.
pub fn plane_beyond(pl: &Plane, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
    let t = plane_quotient((pl.point - ray.o).dot(pl.normal), ray.d.dot(pl.normal), t_min, t_max)?;
    let raw = ray.o + t * ray.d;
    let p = raw - (raw - pl.point).dot(pl.normal) * pl.normal;
    let err = ERR_K * EPS * (max_abs(p) + max_abs(pl.point));
    Some(Hit { t, p, ng: pl.normal, ns: pl.normal, err, material: pl.material })
}

/// The hit with `0 < t < t_max`.
pub fn quadric(q: &Quadric, ray: &Ray, t_max: f64) -> Option<Hit> {
    quadric_beyond(q, ray, 0.0, t_max)
}

/// The hit with `t_min < t < t_max` on a cylinder's side or a disk.
pub fn quadric_beyond(q: &Quadric, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
    match q.kind {
        QuadricKind::Cylinder => cylinder_beyond(q, ray, t_min, t_max),
        QuadricKind::Disk => disk_beyond(q, ray, t_min, t_max),
    }
}

/// The book's OpenCylinder about any axis. In the plane across the axis the ray is `fq + t dq`
/// (`f` the origin relative to the base, `dq` the direction less its axial part) and the side is
/// the circle of radius r: `A t^2 + 2 B t + C = 0` with `A = dq.dq`, `B = fq.dq`, `C = fq.fq - r^2`.
/// As for the sphere, the discriminant `B^2 - A C` is formed as `A (r^2 - |l|^2)`, `l = fq - (B/A)
/// dq` the ray's closest approach to the axis in that plane, which does not cancel when the
/// cylinder is thin and far; the roots are `q / A` and `C / q` with `q = -B - sign(B) sqrt(disc)`.
/// A root counts where its point lies between the cylinder's ends, each widened by `rim_slack`.
/// A ray along the axis (`A = 0`) never meets the side.
fn cylinder_beyond(q: &Quadric, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
    let f = ray.o - q.base;
    let (fz, dz) = (f.dot(q.axis), ray.d.dot(q.axis));
    let fq = f - fz * q.axis;
    let dq = ray.d - dz * q.axis;
    let a = dq.dot(dq);
    if a == 0.0 {
        return None;
    }
    let b = fq.dot(dq);
    let l = fq - (b / a) * dq;
    let r2 = q.radius * q.radius;
    let disc = a * (r2 - l.dot(l));
    if disc < 0.0 {
        return None;
    }
    let c = fq.dot(fq) - r2;
    let root = -b - disc.sqrt().copysign(b);
    let (mut t0, mut t1) = if root != 0.0 { (root / a, c / root) } else { (0.0, 0.0) };
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    let within = |t: f64| {
        let z = fz + t * dz;
        let slack = rim_slack(q.base, f, t);
        t > t_min && t > 0.0 && t < t_max && z >= -slack && z <= q.height + slack
    };
    let t = if within(t0) {
        t0
    } else if within(t1) {
        t1
    } else {
        return None;
    };
    // Re-projected: the axial position of the raw point, and the unit radial direction there.
    let raw = f + t * ray.d;
    let z = raw.dot(q.axis);
    let radial = raw - z * q.axis;
    let n = if radial.length_squared() > 0.0 { radial.normalize() } else { q.axis.any_orthonormal_vector() };
    let p = q.base + z * q.axis + q.radius * n;
    let err = ERR_K * EPS * (max_abs(q.base) + z.abs() + q.radius);
    Some(Hit { t, p, ng: n, ns: n, err, material: q.material })
}

/// Where a solid cylinder's side meets a cap, a ray toward the rim must hit one of them: each
/// decides with its own rounding (the side by the axial position z of its hit, the cap by the
/// distance from its centre), so each is widened by its error there, and the two overlap by a
/// few ulps instead of leaving a crack. The errors are a few roundings of the ray's origin
/// offset `f` and of `t` (|d| = 1), and the rounding of the cap's centre, which is stored on its
/// own (`base + height * axis` rounded where the side's end is exact in its frame), so `ERR_K`
/// roundings of their sum bound them generously: the side reaches that far past its ends, a disk
/// that far past its radius.
fn rim_slack(base: DVec3, f: DVec3, t: f64) -> f64 {
    ERR_K * EPS * (max_abs(base) + max_abs(f) + t.abs())
}

/// The book's Disk: the plane test (no division unless the quotient lies in range), then the
/// hit point's distance from the centre, up to `rim_slack` beyond the radius.
fn disk_beyond(q: &Quadric, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
    let n = q.axis;
    let t = plane_quotient((q.base - ray.o).dot(n), ray.d.dot(n), t_min, t_max)?;
    // Relative to the centre, where the rim test's rounding is that of f and t (`rim_slack`).
    let f = ray.o - q.base;
    let raw = f + t * ray.d;
    let on = raw - raw.dot(n) * n;
    let reach = q.radius + rim_slack(q.base, f, t);
    if on.length_squared() > reach * reach {
        return None;
    }
    let p = q.base + on;
    let err = ERR_K * EPS * (max_abs(p) + max_abs(q.base));
    Some(Hit { t, p, ng: n, ns: n, err, material: q.material })
}

/// t = num / denom, only when that lies in (t_min, t_max): checked without dividing, so a ray
/// parallel to a plane (denom = 0, or tiny) never produces inf or garbage.
fn plane_quotient(num: f64, denom: f64, t_min: f64, t_max: f64) -> Option<f64> {
    let (n, d) = (num.abs(), denom.abs());
    if denom == 0.0 || num * denom <= 0.0 || n >= t_max * d || n <= t_min * d {
        return None;
    }
    Some(num / denom)
}

/// The permutation that makes the ray direction's largest component z (Woop et al. sec. 3).
pub fn max_dim(d: DVec3) -> usize {
    let a = d.abs();
    if a.x > a.y {
        if a.x > a.z { 0 } else { 2 }
    } else if a.y > a.z {
        1
    } else {
        2
    }
}

/// The hit with `0 < t < t_max`; none for a triangle of zero area.
pub fn triangle(tri: &Triangle, ray: &Ray, t_max: f64) -> Option<Hit> {
    triangle_beyond(tri, ray, 0.0, t_max)
}

/// The hit with `t_min < t < t_max`.
pub fn triangle_beyond(tri: &Triangle, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
    // Watertight ray/triangle (Woop, Benthin, Wald 2013; pbrt-v4 Triangle::Intersect).
    let kz = max_dim(ray.d);
    let kx = (kz + 1) % 3;
    let ky = (kx + 1) % 3;
    let perm = |v: DVec3| DVec3::new(v[kx], v[ky], v[kz]);
    let d = perm(ray.d);
    let (sx, sy, sz) = (-d.x / d.z, -d.y / d.z, 1.0 / d.z);
    let shear = |v: DVec3| {
        let v = perm(v - ray.o);
        DVec3::new(v.x + sx * v.z, v.y + sy * v.z, v.z)
    };
    let (p0, p1, p2) = (shear(tri.v[0]), shear(tri.v[1]), shear(tri.v[2]));
    let e0 = p1.x * p2.y - p1.y * p2.x;
    let e1 = p2.x * p0.y - p2.y * p0.x;
    let e2 = p0.x * p1.y - p0.y * p1.x;
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return None;
    }
    // A triangle of zero area in f64 (repeated or collinear vertices) has no normal, yet after
    // the translation and shear above its edge functions can round to a nonzero det and pass
    // the tests, which would return a NaN normal. It is never hit.
    let cross = (tri.v[1] - tri.v[0]).cross(tri.v[2] - tri.v[0]);
    let cross_len2 = cross.length_squared();
    if !(cross_len2 > 0.0 && cross_len2 < f64::INFINITY) {
        return None;
    }
    let (z0, z1, z2) = (p0.z * sz, p1.z * sz, p2.z * sz);
    let t_scaled = e0 * z0 + e1 * z1 + e2 * z2;
    // t = t_scaled / det must lie in (t_min, t_max): compare before dividing, with det's sign.
    if det < 0.0 && (t_scaled >= t_min * det || t_scaled <= t_max * det) {
        return None;
    }
    if det > 0.0 && (t_scaled <= t_min * det || t_scaled >= t_max * det) {
        return None;
    }
    let inv = 1.0 / det;
    let (b0, b1, b2) = (e0 * inv, e1 * inv, e2 * inv);
    let t = t_scaled * inv;
    let p = b0 * tri.v[0] + b1 * tri.v[1] + b2 * tri.v[2];
    let ng = cross / cross_len2.sqrt();
    let ns = match tri.normals {
        Some(n) => {
            let s = b0 * n[0] + b1 * n[1] + b2 * n[2];
            if s.length_squared() > 0.0 { s.normalize() } else { ng }
        }
        None => ng,
    };
    let scale = b0.abs() * max_abs(tri.v[0]) + b1.abs() * max_abs(tri.v[1]) + b2.abs() * max_abs(tri.v[2]);
    let err = ERR_K * EPS * scale;
    Some(Hit { t, p, ng, ns, err, material: tri.material })
}

#[cfg(test)]
mod tests;
