//! In the style of pbrt-v4's `shapes_test.cpp`: random rays against primitives at many scales
//! and offsets, rays spawned from every hit must not find the same surface again; closed
//! meshes must have no cracks; degenerate input must never hit or produce NaN.

use crate::fixtures::{Rng, sliver_triangles, zero_area_triangles};
use crate::scene::shapes::{edges, icosphere};

use super::*;

fn hit_is_finite(h: &Hit) -> bool {
    h.t.is_finite() && h.p.is_finite() && h.ng.is_finite() && h.ns.is_finite() && h.err.is_finite()
}

#[derive(Default)]
struct Spawned {
    rays: usize,
    rehits: usize,
    /// Spawned origins farther from the hit point than `MAX_OFFSET_ULPS` allows.
    too_far: usize,
    first: Option<String>,
}

/// The largest offset a spawned origin may have from its hit point, in units of f64's
/// roundoff times the magnitude of the coordinates the hit was computed from (`magnitude`
/// in `spawn_from`: the sphere's |centre| + r, the plane's |p| + |point|, the triangle's
/// largest vertex coordinate, each the scale of its own error bound). The error bound is
/// ERR_K = 64 of those units, and `offset_origin` moves by at most sqrt(3) times it along
/// the normal, so 111 units; 1024 leaves a factor of 9. An offset beyond what rounding can
/// explain would step over real geometry (a thin gap, a nearby occluder), which is what the
/// book's fixed kEpsilon does at small scales.
const MAX_OFFSET_ULPS: f64 = 1024.0;

/// Where a spawned ray starts: `offset_origin`, or (the negative control) the hit point.
type Origin = fn(&Hit, DVec3) -> DVec3;

/// From hit `h` of a ray travelling along `d_in`, spawns the mirror reflection and
/// `shadow_rays` rays toward random points on the side the ray came from (a segment of
/// random length `scale * 10^U(-2, 2)`), each from `origin`; none may hit `hit_fn`, and none
/// may start farther from `h.p` than `MAX_OFFSET_ULPS` allows.
#[allow(clippy::too_many_arguments)]
fn spawn_from(
    h: &Hit,
    d_in: DVec3,
    scale: f64,
    magnitude: f64,
    rng: &mut Rng,
    hit_fn: &dyn Fn(&Ray, f64) -> Option<Hit>,
    origin: Origin,
    out: &mut Spawned,
    what: &str,
) {
    let n = if h.ng.dot(d_in) < 0.0 { h.ng } else { -h.ng };
    let wr = d_in - 2.0 * d_in.dot(n) * n;
    let mut rays = vec![(Ray { o: origin(h, wr), d: wr }, T_MAX)];
    for _ in 0..2 {
        let w = rng.hemisphere(n);
        rays.push((Ray { o: origin(h, w), d: w }, scale * rng.log_uniform(-2.0, 2.0)));
    }
    let max_offset = MAX_OFFSET_ULPS * EPS * magnitude;
    for (ray, t_max) in rays {
        out.rays += 1;
        if max_abs(ray.o - h.p) > max_offset {
            out.too_far += 1;
            out.first
                .get_or_insert_with(|| format!("{what}: origin moved {:e} from {:?}", (ray.o - h.p).length(), h.p));
        }
        if let Some(again) = hit_fn(&ray, t_max) {
            out.rehits += 1;
            out.first.get_or_insert_with(|| {
                format!("{what}: hit at {:?} err {:e}, ray {ray:?} re-hit at t {:e}", h.p, h.err, again.t)
            });
        }
    }
}

fn from_hit_point(h: &Hit, _: DVec3) -> DVec3 {
    h.p
}

/// A tenfold-thousand error bound: the offset `MAX_OFFSET_ULPS` must refuse.
fn far_offset(h: &Hit, dir: DVec3) -> DVec3 {
    offset_origin(&Hit { err: 1e4 * h.err, ..*h }, dir)
}

/// The three checks of a re-intersection test: `offset_origin` spawns `3 * trials` rays,
/// none of which re-hits or starts too far; and the negative controls, run on the same
/// hits: from the hit point itself some rays do re-hit, and with the error bound 1e4 times
/// larger every origin is too far.
fn assert_spawns(offset: &Spawned, at_point: &Spawned, far: &Spawned, trials: usize) {
    assert_eq!(offset.rays, 3 * trials);
    assert_eq!(
        (offset.rehits, offset.too_far),
        (0, 0),
        "{} of {} spawned rays re-hit, {} started too far; first: {}",
        offset.rehits,
        offset.rays,
        offset.too_far,
        offset.first.as_deref().unwrap_or("")
    );
    assert!(at_point.rehits > 0, "negative control: no ray spawned at the hit point re-hit");
    assert_eq!(far.too_far, far.rays, "negative control: a 1e4-times offset passed the bound");
}

/// Hits per shape; each spawns three rays, so the three shapes spawn 180000 rays in all.
const TRIALS: usize = 20_000;
const _: () = assert!(3 * 3 * TRIALS >= 100_000);

#[test]
fn spheres_are_not_reintersected() {
    let mut rng = Rng(1);
    let (mut out, mut at_point, mut far) = (Spawned::default(), Spawned::default(), Spawned::default());
    for _ in 0..TRIALS {
        let (r, c) = rng.scale_and_offset();
        let s = Sphere { center: c, radius: r, material: 0, casts_shadows: true };
        // From outside, aimed at a point well inside: certainly a hit.
        let o = c + r * rng.log_uniform(0.2, 2.0) * rng.unit_vector();
        let target = c + 0.9 * r * rng.in_ball();
        let d = (target - o).normalize();
        let h =
            sphere(&s, &Ray { o, d }, T_MAX).unwrap_or_else(|| panic!("missed sphere {s:?} from {o:?} along {d:?}"));
        assert!(hit_is_finite(&h));
        assert!((h.p - c).length() <= r * (1.0 + 1e-12) + 1e-9 * c.abs().max_element());
        let hit_fn = |ray: &Ray, t| sphere(&s, ray, t);
        let m = max_abs(c) + r;
        spawn_from(&h, d, r, m, &mut rng, &hit_fn, offset_origin, &mut out, "sphere");
        spawn_from(&h, d, r, m, &mut rng, &hit_fn, from_hit_point, &mut at_point, "sphere");
        spawn_from(&h, d, r, m, &mut rng, &hit_fn, far_offset, &mut far, "sphere");
    }
    assert_spawns(&out, &at_point, &far, TRIALS);
}

#[test]
fn planes_are_not_reintersected() {
    let mut rng = Rng(2);
    let (mut out, mut at_point, mut far) = (Spawned::default(), Spawned::default(), Spawned::default());
    for _ in 0..TRIALS {
        let (scale, point) = rng.scale_and_offset();
        let normal = rng.unit_vector();
        let pl = Plane { point, normal, material: 0, casts_shadows: true };
        // A target on the plane near `point`, and an origin off the plane on either side.
        let along = rng.in_ball();
        let target = point + scale * (along - along.dot(normal) * normal);
        let side = if rng.f64() < 0.5 { normal } else { -normal };
        let o = target + scale * rng.log_uniform(-1.0, 2.0) * rng.hemisphere(side);
        let d = (target - o).normalize();
        let Some(h) = plane(&pl, &Ray { o, d }, T_MAX) else {
            // Only a ray within rounding of parallel may miss; none is drawn that close.
            panic!("missed plane {pl:?} from {o:?} along {d:?}");
        };
        assert!(hit_is_finite(&h));
        let hit_fn = |ray: &Ray, t| plane(&pl, ray, t);
        let m = max_abs(h.p) + max_abs(point);
        spawn_from(&h, d, scale, m, &mut rng, &hit_fn, offset_origin, &mut out, "plane");
        spawn_from(&h, d, scale, m, &mut rng, &hit_fn, from_hit_point, &mut at_point, "plane");
        spawn_from(&h, d, scale, m, &mut rng, &hit_fn, far_offset, &mut far, "plane");
    }
    assert_spawns(&out, &at_point, &far, TRIALS);
}

#[test]
fn triangles_are_not_reintersected() {
    let mut rng = Rng(3);
    let (mut out, mut at_point, mut far) = (Spawned::default(), Spawned::default(), Spawned::default());
    let mut trials = 0;
    while trials < TRIALS {
        let (scale, offset) = rng.scale_and_offset();
        let v = [0, 1, 2].map(|_| offset + scale * rng.in_ball());
        let tri = Triangle { v, normals: None, material: 0, casts_shadows: true };
        // Keep reasonably shaped triangles here (slivers have their own test).
        let longest = (0..3).map(|i| (v[(i + 1) % 3] - v[i]).length_squared()).fold(0.0, f64::max);
        if tri.double_area() < 1e-2 * longest {
            continue;
        }
        trials += 1;
        // A target well inside (every barycentric >= 0.05 / 3), an origin anywhere around.
        let w = [0, 1, 2].map(|_| rng.range(0.05, 1.0));
        let sum = w[0] + w[1] + w[2];
        let target = (w[0] * v[0] + w[1] * v[1] + w[2] * v[2]) / sum;
        let o = target + scale * rng.log_uniform(-1.0, 2.0) * rng.unit_vector();
        let d = (target - o).normalize();
        let h = triangle(&tri, &Ray { o, d }, T_MAX)
            .unwrap_or_else(|| panic!("missed triangle {tri:?} from {o:?} along {d:?}"));
        assert!(hit_is_finite(&h));
        let hit_fn = |ray: &Ray, t| triangle(&tri, ray, t);
        let m = v.iter().map(|&x| max_abs(x)).fold(0.0, f64::max);
        spawn_from(&h, d, scale, m, &mut rng, &hit_fn, offset_origin, &mut out, "triangle");
        spawn_from(&h, d, scale, m, &mut rng, &hit_fn, from_hit_point, &mut at_point, "triangle");
        spawn_from(&h, d, scale, m, &mut rng, &hit_fn, far_offset, &mut far, "triangle");
    }
    assert_spawns(&out, &at_point, &far, TRIALS);
}

/// Möller-Trumbore (1997), the usual fast test, which is not watertight: the edge tests of
/// two neighbours round independently, so a ray through a shared edge can fail both. Only a
/// negative control for `count_misses`.
fn moller_trumbore(tri: &Triangle, ray: &Ray, t_max: f64) -> Option<Hit> {
    let (e1, e2) = (tri.v[1] - tri.v[0], tri.v[2] - tri.v[0]);
    let p = ray.d.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.o - tri.v[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    let ng = e1.cross(e2).normalize();
    (t > 0.0 && t < t_max).then(|| Hit { t, p: ray.o + t * ray.d, ng, ns: ng, err: 0.0, material: 0 })
}

type Intersector = fn(&Triangle, &Ray, f64) -> Option<Hit>;

/// Rays from interior points aimed exactly at every vertex and every edge midpoint (where a
/// non-watertight test lets rays slip between neighbours): (rays cast, targets missed).
fn count_misses(
    verts: &[DVec3],
    faces: &[[usize; 3]],
    origins: &[DVec3],
    intersect: Intersector,
) -> (usize, Vec<DVec3>) {
    let tris: Vec<Triangle> = faces
        .iter()
        .map(|f| Triangle { v: f.map(|i| verts[i]), normals: None, material: 0, casts_shadows: true })
        .collect();
    let mut targets: Vec<DVec3> = verts.to_vec();
    targets.extend(edges(faces).iter().map(|&(a, b)| 0.5 * (verts[a] + verts[b])));
    let (mut rays, mut misses) = (0, Vec::new());
    for &o in origins {
        for &target in &targets {
            let ray = Ray { o, d: (target - o).normalize() };
            rays += 1;
            let mut hit = false;
            for t in &tris {
                if let Some(h) = intersect(t, &ray, T_MAX) {
                    assert!(hit_is_finite(&h), "non-finite hit {h:?}");
                    hit = true;
                }
            }
            if !hit {
                misses.push(target);
            }
        }
    }
    (rays, misses)
}

/// Every ray from inside the closed mesh must hit some triangle.
fn assert_watertight(verts: &[DVec3], faces: &[[usize; 3]], origins: &[DVec3], what: &str) {
    let (rays, misses) = count_misses(verts, faces, origins, triangle);
    assert!(misses.is_empty(), "{what}: {} of {rays} rays slipped through, first toward {:?}", misses.len(), misses[0]);
}

/// Negative control: the same rays find cracks in the same mesh with Möller-Trumbore.
#[test]
fn watertightness_check_catches_a_leaky_intersector() {
    let (verts, faces) = icosphere(3);
    let origins = [DVec3::ZERO, DVec3::new(0.1, -0.2, 0.3), DVec3::new(-0.5, 0.25, 0.125)];
    let (rays, misses) = count_misses(&verts, &faces, &origins, moller_trumbore);
    assert!(!misses.is_empty(), "Möller-Trumbore found no crack in {rays} rays");
}

#[test]
fn icosphere_is_watertight() {
    let (verts, faces) = icosphere(3);
    assert_eq!(faces.len(), 1280);
    assert_eq!(edges(&faces).len(), 1920);
    let origins = [DVec3::ZERO, DVec3::new(0.1, -0.2, 0.3), DVec3::new(-0.5, 0.25, 0.125)];
    assert_watertight(&verts, &faces, &origins, "unit icosphere");
    // The same mesh scaled and moved far from the origin.
    for (scale, offset) in [(1e-3, DVec3::new(1.0, 2.0, 3.0)), (1e3, DVec3::new(-1e5, 3e4, 7e4))] {
        let moved: Vec<DVec3> = verts.iter().map(|&v| offset + scale * v).collect();
        let origins: Vec<DVec3> = origins.iter().map(|&o| offset + scale * o).collect();
        assert_watertight(&moved, &faces, &origins, &format!("icosphere x{scale:e} at {offset:?}"));
    }
}

#[test]
fn jittered_closed_mesh_is_watertight() {
    let mut rng = Rng(4);
    let (verts, faces) = icosphere(2);
    // Every vertex moved radially (0.75..1.25) and sideways (up to 0.05, about a third of an
    // edge): triangles become irregular but neighbours still share bit-identical vertices, so
    // the mesh stays closed around the origin.
    let jittered: Vec<DVec3> = verts.iter().map(|&v| v * rng.range(0.75, 1.25) + 0.05 * rng.in_ball()).collect();
    let origins = [DVec3::ZERO, DVec3::new(0.2, 0.1, -0.15), DVec3::new(-0.3, -0.3, 0.05)];
    assert_watertight(&jittered, &faces, &origins, "jittered icosphere");
    let moved: Vec<DVec3> = jittered.iter().map(|&v| DVec3::splat(4096.5) + 10.0 * v).collect();
    let origins: Vec<DVec3> = origins.iter().map(|&o| DVec3::splat(4096.5) + 10.0 * o).collect();
    assert_watertight(&moved, &faces, &origins, "jittered icosphere, moved");
}

/// Rays aimed at the vertices, edge midpoints and random points of a triangle, from random
/// origins around it, plus rays along its own line.
fn rays_at(v: [DVec3; 3], rng: &mut Rng, n: usize) -> Vec<Ray> {
    let scale = (v[1] - v[0]).length().max((v[2] - v[0]).length()).max(1e-3);
    let centre = (v[0] + v[1] + v[2]) / 3.0;
    let mut targets: Vec<DVec3> = v.to_vec();
    targets.extend((0..3).map(|i| 0.5 * (v[i] + v[(i + 1) % 3])));
    let mut rays = Vec::new();
    for i in 0..n {
        let target = if i < targets.len() * 8 {
            targets[i % targets.len()]
        } else {
            let (a, b) = (rng.f64(), rng.f64());
            v[0] + a * (v[1] - v[0]) + b * (v[2] - v[0])
        };
        let o = centre + scale * rng.log_uniform(-1.0, 1.0) * rng.unit_vector();
        if target != o {
            rays.push(Ray { o, d: (target - o).normalize() });
        }
    }
    // In the triangle's own line (or plane), from beyond each vertex.
    for i in 0..3 {
        let (a, b) = (v[i], v[(i + 1) % 3]);
        if a != b {
            let d = (b - a).normalize();
            rays.push(Ray { o: a - scale * d, d });
        }
    }
    rays
}

#[test]
fn zero_area_triangles_are_never_hit() {
    let mut rng = Rng(5);
    let degenerate = zero_area_triangles();
    let mut rays_cast = 0;
    for v in degenerate {
        let tri = Triangle { v, normals: None, material: 0, casts_shadows: true };
        assert_eq!(tri.double_area(), 0.0, "{v:?} is meant to have zero area");
        for ray in rays_at(v, &mut rng, 2000) {
            rays_cast += 1;
            let h = triangle(&tri, &ray, T_MAX);
            assert!(h.is_none(), "zero-area triangle {v:?} hit by {ray:?}: {h:?}");
        }
    }
    assert!(rays_cast > 30_000);
}

#[test]
fn sliver_triangles_give_finite_results() {
    let mut rng = Rng(6);
    let mut hits = 0;
    for height in [1e-6, 1e-10, 1e-14, 1e-16, 1e-20] {
        for offset in [DVec3::ZERO, DVec3::new(1e4, -2e3, 5e2)] {
            for v in sliver_triangles(height) {
                let v = v.map(|p| p + offset);
                let tri = Triangle { v, normals: None, material: 0, casts_shadows: true };
                for ray in rays_at(v, &mut rng, 1000) {
                    if let Some(h) = triangle(&tri, &ray, T_MAX) {
                        hits += 1;
                        assert!(hit_is_finite(&h), "sliver {v:?}: {h:?}");
                        assert!((h.ng.length() - 1.0).abs() < 1e-9, "sliver {v:?}: normal {:?}", h.ng);
                        assert!(h.t > 0.0 && h.err >= 0.0);
                    }
                }
            }
        }
    }
    assert!(hits > 1000, "the slivers were hit {hits} times");
}

#[test]
fn rays_parallel_to_a_plane_miss() {
    let pl = |point, normal| Plane { point, normal, material: 0, casts_shadows: true };
    let y = pl(DVec3::new(0.0, 0.0, 0.0), DVec3::Y);
    for o in [DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 1e-300, 0.0), DVec3::new(5.0, -1.0, 0.0)] {
        for d in [DVec3::X, DVec3::Z, DVec3::new(1.0, 0.0, 1.0).normalize()] {
            assert!(plane(&y, &Ray { o, d }, T_MAX).is_none(), "above/below y=0: {o:?} {d:?}");
        }
    }
    // In the plane.
    for o in [DVec3::ZERO, DVec3::new(3.0, 0.0, -7.0), DVec3::new(1e5, 0.0, 1e5)] {
        assert!(plane(&y, &Ray { o, d: DVec3::X }, T_MAX).is_none(), "in y=0: {o:?}");
    }
    // A tilted plane and a direction parallel to it up to rounding: d.n is ~1e-17, of
    // either sign, so the ray may "hit" far away; the result must still be finite and far.
    let mut rng = Rng(7);
    for _ in 0..10_000 {
        let n = rng.unit_vector();
        let p0 = rng.in_ball() * 100.0;
        let tilted = pl(p0, n);
        let d = n.cross(rng.unit_vector()).normalize();
        for height in [0.0, 1.0, -1.0] {
            let o = p0 + height * n + 10.0 * rng.in_ball().cross(n);
            if let Some(h) = plane(&tilted, &Ray { o, d }, T_MAX) {
                assert!(hit_is_finite(&h), "{h:?}");
                assert!(h.t < T_MAX);
                if height != 0.0 {
                    assert!(h.t > 1e10, "a ray 1 above the plane and parallel to it hit at t {}", h.t);
                }
            }
        }
    }
}

#[test]
fn tangent_and_central_rays_on_a_sphere() {
    let s = |center, radius| Sphere { center, radius, material: 0, casts_shadows: true };
    let unit = s(DVec3::ZERO, 1.0);
    // Tangent at (0, 1, 0): the discriminant is exactly 0, a double root at t = 5.
    let h = sphere(&unit, &Ray { o: DVec3::new(-5.0, 1.0, 0.0), d: DVec3::X }, T_MAX).expect("tangent ray hits");
    assert_eq!(h.t, 5.0);
    assert!((h.p - DVec3::Y).length() < 1e-15 && (h.ng - DVec3::Y).length() < 1e-15);
    // Just outside the tangent: a miss.
    assert!(sphere(&unit, &Ray { o: DVec3::new(-5.0, 1.0 + 1e-12, 0.0), d: DVec3::X }, T_MAX).is_none());
    // Starting at the tangent point itself, along the tangent: both roots are 0, a miss.
    assert!(sphere(&unit, &Ray { o: DVec3::Y, d: DVec3::X }, T_MAX).is_none());
    // Through the centre from outside: t = 5 - 1; from the centre: t = r; past it: a miss.
    assert_eq!(sphere(&unit, &Ray { o: DVec3::new(-5.0, 0.0, 0.0), d: DVec3::X }, T_MAX).unwrap().t, 4.0);
    assert_eq!(sphere(&unit, &Ray { o: DVec3::ZERO, d: DVec3::Z }, T_MAX).unwrap().t, 1.0);
    assert!(sphere(&unit, &Ray { o: DVec3::new(5.0, 0.0, 0.0), d: DVec3::X }, T_MAX).is_none());
    // t_max bounds the hit.
    assert!(sphere(&unit, &Ray { o: DVec3::new(-5.0, 0.0, 0.0), d: DVec3::X }, 4.0).is_none());
    // Small and far: r = 1e-3 at 1e5 and r = 1 at 1e6, through the centre; the naive
    // b^2 - c discriminant would cancel completely here.
    for (c, r) in [(1e5, 1e-3), (1e6, 1.0), (1e8, 1e-4)] {
        let far = s(DVec3::new(0.0, 0.0, -c), r);
        let h = sphere(&far, &Ray { o: DVec3::ZERO, d: -DVec3::Z }, T_MAX).expect("central ray hits");
        assert!((h.t - (c - r)).abs() <= 4.0 * f64::EPSILON * c, "t {} expected {}", h.t, c - r);
        // Tangent rays at 0.999 and 1.001 of the angular radius hit and miss.
        let sin = r / c;
        for (k, hits) in [(0.999, true), (1.001, false)] {
            let a = k * sin.asin();
            let d = DVec3::new(a.sin(), 0.0, -a.cos());
            let h = sphere(&far, &Ray { o: DVec3::ZERO, d }, T_MAX);
            assert_eq!(h.is_some(), hits, "c {c} r {r} k {k}");
            if let Some(h) = h {
                assert!(hit_is_finite(&h));
            }
        }
    }
}
