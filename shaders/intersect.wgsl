// Robust ray/primitive intersection in `real` (f32, or f64 in the f64 kernel): the twin of
// src/cpu/intersect.rs (same algorithms; see there for references and reasoning). Functions return t, or -1 for a miss, so the closest-hit
// loop stays small; `hit_record` (scene.wgsl) then rebuilds the full record for the one primitive
// that won. The closest-hit and shadow queries over the whole scene are in scene.wgsl.
// The scene's data are f32 (pack.wgsl) and each test converts what it reads to `real` first.
// Needs: camera.wgsl.

// The farthest hit any ray accepts (twin: `T_MAX`): large and finite, since WGSL may assume
// finite math.
// 1e18 rather than the CPU twin's 1e30: the triangle and plane tests compare t_scaled with
// t_max * det, and |det| grows with the square of coordinates, so this keeps the product finite
// in f32 (below 3.4e38) for coordinates up to 1e10.
const T_MAX: real = 1e18;
// The unit roundoff of `real`, and the same generous multiplier as the CPU's. Twin: `EPS`, `ERR_K`.
const EPS: real = UNIT_ROUNDOFF;
const ERR_K: real = 64.0;

// The ray-offset strategy (scene::RayOffset), set by the host. false: error-bound offsets and
// t > 0; true: the book's kEpsilon (no offset; t above 1e-3 for spheres and planes, 1e-4 for
// triangles). Twin: `TMin`.
override BOOK_EPSILON: bool = false;
const BOOK_EPSILON_SPHERE: real = 1e-3;
const BOOK_EPSILON_PLANE: real = 1e-3;
const BOOK_EPSILON_TRIANGLE: real = 1e-4;
const BOOK_EPSILON_QUADRIC: real = 1e-3;

struct Hit {
    t: real,
    p: vec3<real>,   // re-projected onto the surface
    ng: vec3<real>,  // geometric unit normal, as stored
    ns: vec3<real>,  // shading unit normal
    err: real,       // absolute error bound on each component of p
    material: u32,
}

fn max_abs(v: vec3<real>) -> real {
    let a = abs(v);
    return max(a.x, max(a.y, a.z));
}

// The origin for a ray leaving h toward `dir`: pushed by the error bound along the geometric
// normal, to the side `dir` points to (pbrt-v4 OffsetRayOrigin). The book starts at the point.
// Twin: `offset_origin`.
fn offset_origin(h: Hit, dir: vec3<real>) -> vec3<real> {
    if BOOK_EPSILON {
        return h.p;
    }
    let d = dot(abs(h.ng), vec3<real>(h.err));
    let side = select(real(1.0), real(-1.0), dot(h.ng, dir) < 0.0);
    return h.p + side * d * h.ng;
}

// Ray Tracing Gems ch. 7: b = f.d, discriminant r^2 - |f - b d|^2, roots q and c/q.
// Twin: `sphere_beyond`.
fn sphere_t(s: Sphere, ray: Ray, t_max: real) -> real {
    let f = ray.o - vec3<real>(s.center);
    let b = dot(f, ray.d);
    let l = f - b * ray.d;
    let r = real(s.radius);
    let r2 = r * r;
    let disc = r2 - dot(l, l);
    if disc < 0.0 {
        return -1.0;
    }
    let c = dot(f, f) - r2;
    let root = sqrt(disc);
    let q = -b - select(root, -root, b < 0.0);
    if q == 0.0 {
        return -1.0;
    }
    let t_min = select(real(0.0), BOOK_EPSILON_SPHERE, BOOK_EPSILON);
    let t0 = min(c / q, q);
    let t1 = max(c / q, q);
    let t = select(t1, t0, t0 > t_min);
    return select(real(-1.0), t, t > t_min && t > 0.0 && t < t_max);
}

// t = num / denom only when it lies in (t_min, t_max), checked before dividing; else -1.
// Twin: `plane_quotient`.
fn plane_quotient(num: real, denom: real, t_min: real, t_max: real) -> real {
    let n = abs(num);
    let d = abs(denom);
    if denom == 0.0 || num * denom <= 0.0 || n >= t_max * d || n <= t_min * d {
        return -1.0;
    }
    return num / denom;
}

// Twin: `plane_beyond`.
fn plane_t(pl: Plane, ray: Ray, t_max: real) -> real {
    let t_min = select(real(0.0), BOOK_EPSILON_PLANE, BOOK_EPSILON);
    let normal = vec3<real>(pl.normal);
    return plane_quotient(dot(vec3<real>(pl.point) - ray.o, normal), dot(ray.d, normal), t_min, t_max);
}

// A cylinder's side or a disk. Cylinder: the sphere's root pair in the plane across the axis,
// the discriminant as A (r^2 - |l|^2) (see the twin for the derivation); a root counts where its
// point lies between the ends. Disk: the plane test, then the distance from the centre. Ends
// and rims are widened by their error so that a solid cylinder is closed (twin: `rim_slack`).
// Twin: `quadric_beyond` (`cylinder_beyond`, `disk_beyond`).
fn rim_slack(base: vec3<real>, f: vec3<real>, t: real) -> real {
    return ERR_K * EPS * (max_abs(base) + max_abs(f) + abs(t));
}

fn quadric_t(q: Quadric, ray: Ray, t_max: real) -> real {
    let t_min = select(real(0.0), BOOK_EPSILON_QUADRIC, BOOK_EPSILON);
    let base = vec3<real>(q.base);
    let axis = vec3<real>(q.axis);
    let f = ray.o - base;
    if q.kind == 1u {
        let t = plane_quotient(-dot(f, axis), dot(ray.d, axis), t_min, t_max);
        if t < 0.0 {
            return -1.0;
        }
        let raw = f + t * ray.d;
        let on = raw - dot(raw, axis) * axis;
        let reach = real(q.radius) + rim_slack(base, f, t);
        return select(real(-1.0), t, dot(on, on) <= reach * reach);
    }
    let fz = dot(f, axis);
    let dz = dot(ray.d, axis);
    let fq = f - fz * axis;
    let dq = ray.d - dz * axis;
    let a = dot(dq, dq);
    if a == 0.0 {
        return -1.0;
    }
    let b = dot(fq, dq);
    let l = fq - (b / a) * dq;
    let r = real(q.radius);
    let rr = r * r;
    let disc = a * (rr - dot(l, l));
    if disc < 0.0 {
        return -1.0;
    }
    let c = dot(fq, fq) - rr;
    let root = sqrt(disc);
    let qq = -b - select(root, -root, b < 0.0);
    if qq == 0.0 {
        return -1.0;
    }
    let t0 = min(qq / a, c / qq);
    let t1 = max(qq / a, c / qq);
    let h = real(q.height);
    let z0 = fz + t0 * dz;
    let z1 = fz + t1 * dz;
    let s0 = rim_slack(base, f, t0);
    let s1 = rim_slack(base, f, t1);
    let in0 = t0 > t_min && t0 > 0.0 && t0 < t_max && z0 >= -s0 && z0 <= h + s0;
    let in1 = t1 > t_min && t1 > 0.0 && t1 < t_max && z1 >= -s1 && z1 <= h + s1;
    return select(select(real(-1.0), t1, in1), t0, in0);
}

// Per-ray part of the watertight test (Woop, Benthin, Wald 2013): the permutation that makes
// the direction's largest component z, and the shear that aligns the ray with +z. Twin:
// `max_dim`, for the permutation.
struct RayShear {
    kx: u32,
    ky: u32,
    kz: u32,
    s: vec3<real>,  // (-dx/dz, -dy/dz, 1/dz) after permutation
}

fn ray_shear(d: vec3<real>) -> RayShear {
    let a = abs(d);
    var kz = 2u;
    if a.x > a.y {
        if a.x > a.z { kz = 0u; }
    } else if a.y > a.z {
        kz = 1u;
    }
    let kx = (kz + 1u) % 3u;
    let ky = (kx + 1u) % 3u;
    let dz = axis_of(d, kz);
    return RayShear(kx, ky, kz, vec3<real>(-axis_of(d, kx) / dz, -axis_of(d, ky) / dz, 1.0 / dz));
}

// v[k], by selects. The axes differ per lane, and Mesa 22.3.6 indexes a vector by a per-lane
// value through memory, lane by lane; the selects pick the same value in a few vector
// instructions on both drivers (docs/lavapipe.md, "Keeping the lanes busy": fewer instructions,
// no time measurably saved).
fn axis_of(v: vec3<real>, k: u32) -> real {
    return select(select(v.z, v.y, k == 1u), v.x, k == 0u);
}

fn shear_vertex(v: vec3<f32>, ray: Ray, sh: RayShear) -> vec3<real> {
    let r = vec3<real>(v) - ray.o;
    let z = axis_of(r, sh.kz);
    return vec3<real>(axis_of(r, sh.kx) + sh.s.x * z, axis_of(r, sh.ky) + sh.s.y * z, z);
}

// Edge functions and t, or barycentrics for the hit record. Returns (t, b0, b1, b2), t < 0 on miss.
// Twin: `triangle_beyond`.
fn triangle_tb(tri: Triangle, ray: Ray, sh: RayShear, t_max: real) -> vec4<real> {
    let p0 = shear_vertex(tri.v0, ray, sh);
    let p1 = shear_vertex(tri.v1, ray, sh);
    let p2 = shear_vertex(tri.v2, ray, sh);
    let e0 = p1.x * p2.y - p1.y * p2.x;
    let e1 = p2.x * p0.y - p2.y * p0.x;
    let e2 = p0.x * p1.y - p0.y * p1.x;
    let miss = vec4<real>(-1.0, 0.0, 0.0, 0.0);
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return miss;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return miss;
    }
    let t_scaled = (e0 * p0.z + e1 * p1.z + e2 * p2.z) * sh.s.z;
    let t_min = select(real(0.0), BOOK_EPSILON_TRIANGLE, BOOK_EPSILON);
    if det < 0.0 && (t_scaled >= t_min * det || t_scaled <= t_max * det) {
        return miss;
    }
    if det > 0.0 && (t_scaled <= t_min * det || t_scaled >= t_max * det) {
        return miss;
    }
    let inv = 1.0 / det;
    return vec4<real>(t_scaled * inv, e0 * inv, e1 * inv, e2 * inv);
}

// Slab test against a BVH node (Kay & Kajiya), conservative in f32: t_far is widened by
// 1 + 2 gamma(3) as pbrt-v4 does, so rounding never culls a box the ray touches (in the f64
// kernel the same factor is far wider than f64 rounding needs). `inv` is the
// reciprocal direction with components clamped away from zero (`safe_inverse`), which keeps
// every product finite.
const BOX_WIDEN: real = 1.0000004;

fn safe_inverse(d: vec3<real>) -> vec3<real> {
    let tiny = vec3<real>(1e-18);
    let sign = select(vec3<real>(1.0), vec3<real>(-1.0), d < vec3<real>(0.0));
    return 1.0 / select(d, sign * tiny, abs(d) < tiny);
}

fn box_hit(lo: vec3<f32>, hi: vec3<f32>, o: vec3<real>, inv: vec3<real>, t_max: real) -> bool {
    let t0 = (vec3<real>(lo) - o) * inv;
    let t1 = (vec3<real>(hi) - o) * inv;
    let tn = min(t0, t1);
    let tf = max(t0, t1);
    let t_near = max(max(tn.x, tn.y), max(tn.z, 0.0));
    let t_far = min(min(tf.x, tf.y), min(tf.z, t_max)) * BOX_WIDEN;
    return t_near <= t_far;
}
