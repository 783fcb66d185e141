//! Ray/primitive intersection: the sphere, plane, quadric and triangle tests of shaders/intersect.wgsl
//! against src/cpu/intersect.rs, through tests/suite/twins/intersect.wgsl. What the bounds expect of
//! each case, and the check of one case against it, are in `expect`.

mod expect;
mod quadric;

use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use whitted::camera::Ray;
use whitted::cpu::intersect as cpu;
use whitted::gpu::pack::{GpuSphere, GpuTriangle, NO_NORMALS};
use whitted::scene::{Plane, Sphere, Triangle};

use crate::common::{self, Rng};
use crate::twins::bounds::{self, within};
use crate::twins::harness::{Data, d3, f3, module, must_fail, round_dir, run, variant};
use expect::{Tally, check_hit, plane_expect, sphere_expect, t_min, triangle_expect};

pub(crate) const INTERSECT: &str = include_str!("intersect.wgsl");

/// One ray with its t_max, in the harness's layout (tests/suite/twins/intersect.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct RayIn {
    o: [f32; 3],
    t_max: f32,
    d: [f32; 3],
    _pad: u32,
}

impl RayIn {
    fn ray(&self) -> Ray {
        Ray { o: d3(self.o), d: d3(self.d) }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct SphereCase {
    ray: RayIn,
    s: GpuSphere,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct PlaneCase {
    ray: RayIn,
    pl: whitted::gpu::pack::GpuPlane,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct QuadricCase {
    ray: RayIn,
    q: whitted::gpu::pack::GpuQuadric,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct TriangleCase {
    ray: RayIn,
    tri: GpuTriangle,
}

const FAR: f32 = 1e18; // intersect.wgsl T_MAX

/// Random scale (1e-2..1e3) and a centre up to ~30 scales from the origin.
fn scale_and_centre(rng: &mut Rng) -> (f64, DVec3) {
    let scale = rng.log_uniform(-2.0, 3.0);
    let centre = if rng.f64() < 0.1 { DVec3::ZERO } else { rng.unit_vector() * scale * rng.log_uniform(-1.0, 1.5) };
    (scale, centre)
}

/// A t_max that cuts the hit at `t` close (1e-8..1e-3 relative, either side), or the far
/// default.
fn t_max_near(rng: &mut Rng, t: Option<f64>) -> f32 {
    match t {
        Some(t) if rng.f64() < 0.15 => {
            let k = rng.log_uniform(-8.0, -3.0);
            (t * if rng.f64() < 0.5 { 1.0 + k } else { 1.0 - k }) as f32
        }
        _ => FAR,
    }
}

fn ray_in(o: DVec3, d: DVec3) -> RayIn {
    RayIn { o: f3(o), t_max: FAR, d: round_dir(d), _pad: 0 }
}

fn cpu_sphere(c: &SphereCase) -> Sphere {
    Sphere { center: d3(c.s.center), radius: c.s.radius as f64, material: 0, casts_shadows: true }
}

/// Rays at random spheres: aimed inside, within 1e-8..1e-2 radii of the silhouette (either
/// side), from inside, at random, and from just off the surface (t around the book's 1e-3).
fn sphere_cases() -> Vec<SphereCase> {
    let mut rng = Rng(21);
    let mut cases = Vec::new();
    for i in 0..12_000 {
        let (mut r, mut c) = scale_and_centre(&mut rng);
        let (o, d) = match i % 5 {
            0 => {
                let o = c + r * rng.log_uniform(0.1, 1.5) * rng.unit_vector();
                (o, c + 0.9 * r * rng.in_ball() - o)
            }
            1 => {
                let d = rng.unit_vector();
                let eps = rng.log_uniform(-8.0, -2.0) * if rng.f64() < 0.5 { 1.0 } else { -1.0 };
                let p = c + r * (1.0 + eps) * rng.perpendicular(d);
                (p - r * rng.log_uniform(-0.7, 0.3) * d, d)
            }
            2 => (c + 0.8 * r * rng.in_ball(), rng.unit_vector()),
            3 => (c + r * rng.log_uniform(0.1, 2.0) * rng.unit_vector(), rng.unit_vector()),
            _ => {
                r = rng.range(0.5, 5.0);
                c = rng.unit_vector() * rng.range(0.0, 10.0);
                let n = rng.unit_vector();
                let h = rng.log_uniform(-4.5, -1.5);
                (c + (r + h) * n, -n + 0.5 * rng.perpendicular(n))
            }
        };
        let s = GpuSphere { center: f3(c), radius: r as f32, material: 0, casts_shadows: 1, _pad0: 0, _pad1: 0 };
        let mut case = SphereCase { ray: ray_in(o, d), s };
        let t = cpu::sphere(&cpu_sphere(&case), &case.ray.ray(), FAR as f64).map(|h| h.t);
        case.ray.t_max = t_max_near(&mut rng, t);
        cases.push(case);
    }
    cases
}

fn check_spheres(cases: &[SphereCase], out: &[[f32; 4]], book: bool) -> Result<Tally, String> {
    let (tmin_twin, tmin) = t_min(book, |t| t.sphere);
    let mut tally = Tally::default();
    for (c, o) in cases.iter().zip(out) {
        let twin = cpu::sphere_beyond(&cpu_sphere(c), &c.ray.ray(), tmin_twin, c.ray.t_max as f64).map(|h| h.t);
        check_hit(&mut tally, &sphere_expect(c, tmin), o[0], twin, c)?;
    }
    Ok(tally)
}

fn book_constants(book: bool) -> Vec<(&'static str, f64)> {
    vec![("BOOK_EPSILON", if book { 1.0 } else { 0.0 })]
}

/// A comparator of shader results (one vec4 per case) with the twin, under BOOK_EPSILON or not.
type Check<T> = fn(&[T], &[[f32; 4]], bool) -> Result<Tally, String>;

// The caps on undecided cases: what the bounds leave undecided today (spheres 11.2%, planes
// 7.2%, triangles 33.5%: the case generators aim many rays at silhouettes, edges and t's
// limits on purpose, and the cases are seeded, so these are exact) with a quarter more as
// margin, a tenth for triangles, where bounds 10 times wider leave 40.7% undecided. Bounds 10
// times wider exceed every cap (the tests' negative controls).
const MAX_UNDECIDED_SPHERES: f64 = 0.14;
const MAX_UNDECIDED_PLANES: f64 = 0.09;
const MAX_UNDECIDED_TRIANGLES: f64 = 0.37;

/// Negative control of the cap: the same check with every bound `factor` times wider must fail
/// on the cap.
fn wider_bounds_exceed_the_cap<T: Pod + std::fmt::Debug>(
    name: &str,
    source: &str,
    entry: &str,
    binding: u32,
    cases: &[T],
    check: Check<T>,
) {
    let r = bounds::widened(10.0, || intersect_twin(name, source, entry, binding, cases, check));
    match r {
        Err(e) if e.contains("over the cap") => {}
        other => panic!("{name}: negative control: bounds 10x wider stayed within the cap: {other:?}"),
    }
}

/// Runs `entry` over `cases` at `binding` under both ray-offset strategies and checks each. At
/// most `max_undecided` of the cases may be left undecided by the bounds (near a silhouette,
/// an edge or t's limits, where the two sides may legitimately differ): a bound that grew wider
/// would decide less and so test less, and fails here instead.
fn intersect_twin<T: Pod + std::fmt::Debug>(
    name: &str,
    source: &str,
    entry: &str,
    binding: u32,
    cases: &[T],
    check: Check<T>,
) -> Result<String, String> {
    let max_undecided = match name {
        "sphere_t" => MAX_UNDECIDED_SPHERES,
        "plane_t" => MAX_UNDECIDED_PLANES,
        "quadric_t" => quadric::MAX_UNDECIDED_QUADRICS,
        _ => MAX_UNDECIDED_TRIANGLES,
    };
    let mut report = Vec::new();
    for book in [false, true] {
        let out = vec![0u8; cases.len() * 16];
        let bytes = bytemuck::cast_slice(cases);
        let bufs = run(
            source,
            entry,
            &book_constants(book),
            &[(binding, Data::Read(bytes)), (21, Data::ReadWrite(&out))],
            cases.len(),
        );
        let tally = check(cases, &bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bufs[0]), book)
            .map_err(|e| format!("{name} (BOOK_EPSILON = {book}): {e}"))?;
        if tally.undecided_fraction() > max_undecided {
            return Err(format!(
                "{name} (BOOK_EPSILON = {book}): {:.1}% of the cases undecided, over the cap of {:.1}%: {}",
                100.0 * tally.undecided_fraction(),
                100.0 * max_undecided,
                tally.summary()
            ));
        }
        report.push(format!("BOOK_EPSILON = {book}: {}", tally.summary()));
    }
    Ok(report.join("\n  "))
}

/// The sphere test of intersect.wgsl against `cpu::intersect::sphere_beyond`, hit or miss and t.
///
/// Bound on t: `sphere_expect` carries the algorithm's steps (f = o - c, b = f.d, l = f - b d,
/// disc = r^2 - l.l, c = f.f - r^2, q = -b - sign(b) sqrt(disc), t = c/q or q) through `E`:
/// f to U |f| per component, b to 4 U |f|, l to about 8 U |f|, so near the silhouette (|l| ~ r)
/// disc = r^2 - l.l to about 16 U r |f| + 5 U r^2; t to a small count of U (|f| + |t|) plus the
/// square root's sensitivity, disc's bound over 2 sqrt(disc), which grows toward the silhouette
/// (there t is ill-conditioned in any precision).
///
/// Band: hit and miss may differ only where disc is within its bound of zero. As disc =
/// r^2 - |l|^2, that is where the ray passes within about 8 U |f| / r radii of the silhouette
/// (under 1e-6 radii for the origins here, a few radii from the centre), or where t is within its
/// bound of t_min or t_max.
#[test]
fn sphere_t_against_cpu_sphere() {
    if common::gpu().is_none() {
        return;
    }
    let cases = sphere_cases();
    let source = module(&["intersect.wgsl"], INTERSECT);
    wider_bounds_exceed_the_cap("sphere_t", &source, "twin_sphere", 20, &cases, check_spheres);
    match intersect_twin("sphere_t", &source, "twin_sphere", 20, &cases, check_spheres) {
        Ok(report) => eprintln!("sphere_t:\n  {report}"),
        Err(e) => panic!("sphere_t (shaders/intersect.wgsl) drifted from cpu::intersect::sphere: {e}"),
    }
    // Negative control: the radius squared 1e-4 too large, which moves the silhouette by 5e-5
    // radii, far outside the band, and every t a little.
    let changed = variant(&source, "let r2 = r * r;", "let r2 = r * r * 1.0001;");
    must_fail(intersect_twin("sphere_t", &changed, "twin_sphere", 20, &cases, check_spheres), "r^2 1e-4 too large");
}

fn cpu_plane(c: &PlaneCase) -> Plane {
    Plane { point: d3(c.pl.point), normal: d3(c.pl.normal), material: 0, casts_shadows: true }
}

/// Rays at random planes: at random, toward the plane, nearly parallel (d.n 1e-7..1e-1 either
/// way), and from just off it (t around the book's 1e-3).
fn plane_cases() -> Vec<PlaneCase> {
    let mut rng = Rng(22);
    let mut cases = Vec::new();
    for i in 0..8_000 {
        let (mut scale, point) = scale_and_centre(&mut rng);
        let n = rng.unit_vector();
        let side = if rng.f64() < 0.5 { 1.0 } else { -1.0 };
        if i % 4 == 3 {
            scale = 1.0;
        }
        let h = if i % 4 == 3 { rng.log_uniform(-4.5, -1.5) } else { scale * rng.log_uniform(-2.0, 1.0) };
        let o = point + side * h * n + scale * rng.range(0.0, 3.0) * rng.perpendicular(n);
        let d = match i % 4 {
            0 => rng.unit_vector(),
            1 => -side * n + rng.range(0.0, 2.0) * rng.perpendicular(n),
            2 => {
                rng.perpendicular(n) + side * rng.log_uniform(-7.0, -1.0) * n * if rng.f64() < 0.5 { 1.0 } else { -1.0 }
            }
            _ => -side * n + 0.5 * rng.perpendicular(n),
        };
        let pl = whitted::gpu::pack::GpuPlane { point: f3(point), material: 0, normal: round_dir(n), casts_shadows: 1 };
        let mut case = PlaneCase { ray: ray_in(o, d), pl };
        let t = cpu::plane(&cpu_plane(&case), &case.ray.ray(), FAR as f64).map(|h| h.t);
        case.ray.t_max = t_max_near(&mut rng, t);
        cases.push(case);
    }
    cases
}

fn check_planes(cases: &[PlaneCase], out: &[[f32; 4]], book: bool) -> Result<Tally, String> {
    let (tmin_twin, tmin) = t_min(book, |t| t.plane);
    let mut tally = Tally::default();
    for (c, o) in cases.iter().zip(out) {
        let twin = cpu::plane_beyond(&cpu_plane(c), &c.ray.ray(), tmin_twin, c.ray.t_max as f64).map(|h| h.t);
        check_hit(&mut tally, &plane_expect(c, tmin), o[0], twin, c)?;
    }
    Ok(tally)
}

/// The plane test of intersect.wgsl against `cpu::intersect::plane_beyond`.
///
/// Bound on t: t = num / denom with num = (point - o).n and denom = d.n, each a rounded
/// difference and a three-term dot product (gamma(3) plus U on the differences, relative to the
/// sums of magnitudes), and a division (5 U): so t's relative bound is about 12 U when neither
/// dot product cancels, more as the ray turns parallel (denom's bound over |denom|).
///
/// Band: hit and miss may differ only where denom is within its bound of zero (parallel), num
/// within its bound (origin in the plane), or t within its bound of t_min or t_max.
#[test]
fn plane_t_against_cpu_plane() {
    if common::gpu().is_none() {
        return;
    }
    let cases = plane_cases();
    let source = module(&["intersect.wgsl"], INTERSECT);
    wider_bounds_exceed_the_cap("plane_t", &source, "twin_plane", 22, &cases, check_planes);
    match intersect_twin("plane_t", &source, "twin_plane", 22, &cases, check_planes) {
        Ok(report) => eprintln!("plane_t:\n  {report}"),
        Err(e) => panic!("plane_t (shaders/intersect.wgsl) drifted from cpu::intersect::plane: {e}"),
    }
    // Negative control: t 1e-5 too large, some fifteen times the bound.
    let changed = variant(&source, "return num / denom;", "return num / denom * 1.00001;");
    must_fail(intersect_twin("plane_t", &changed, "twin_plane", 22, &cases, check_planes), "plane t 1e-5 too large");
}

fn cpu_triangle(c: &TriangleCase) -> Triangle {
    Triangle { v: [d3(c.tri.v0), d3(c.tri.v1), d3(c.tri.v2)], normals: None, material: 0, casts_shadows: true }
}

/// Rays at random well-shaped triangles: aimed inside, within 1e-9..1e-3 scales of an edge
/// (either side), at a vertex exactly, at random, and from just off the surface (t around the
/// book's 1e-4).
fn triangle_cases() -> Vec<TriangleCase> {
    let mut rng = Rng(23);
    let mut cases = Vec::new();
    while cases.len() < 12_000 {
        let i = cases.len();
        let (mut scale, mut centre) = scale_and_centre(&mut rng);
        if i % 5 == 4 {
            scale = rng.range(0.5, 5.0);
            centre = rng.unit_vector() * rng.range(0.0, 10.0);
        }
        let v = [0, 1, 2].map(|_| d3(f3(centre + scale * rng.in_ball())));
        let longest = (0..3).map(|k| (v[(k + 1) % 3] - v[k]).length_squared()).fold(0.0, f64::max);
        let cross = (v[1] - v[0]).cross(v[2] - v[0]);
        if cross.length() < 1e-2 * longest {
            continue;
        }
        let ng = cross.normalize();
        let target = match i % 5 {
            0 | 4 => {
                let w = [0, 1, 2].map(|_| rng.range(0.05, 1.0));
                (w[0] * v[0] + w[1] * v[1] + w[2] * v[2]) / (w[0] + w[1] + w[2])
            }
            1 => {
                let k = (rng.next_u64() % 3) as usize;
                let (a, b, opposite) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
                let on_edge = a + rng.range(0.05, 0.95) * (b - a);
                let inward = (opposite - on_edge).reject_from((b - a).normalize()).normalize();
                let eps = scale * rng.log_uniform(-9.0, -3.0) * if rng.f64() < 0.5 { 1.0 } else { -1.0 };
                on_edge + eps * inward
            }
            2 => v[(rng.next_u64() % 3) as usize],
            _ => centre + scale * rng.in_ball(),
        };
        let (o, d) = match i % 5 {
            3 => (centre + scale * rng.log_uniform(-1.0, 1.0) * rng.unit_vector(), rng.unit_vector()),
            4 => {
                let side = if rng.f64() < 0.5 { 1.0 } else { -1.0 };
                let h = rng.log_uniform(-5.5, -2.5);
                let o = target + h * (side * ng + 0.5 * rng.in_ball());
                (o, target - o)
            }
            _ => {
                let o = target + scale * rng.log_uniform(-1.0, 2.0) * rng.unit_vector();
                (o, target - o)
            }
        };
        let tri = GpuTriangle {
            v0: f3(v[0]),
            material: 0,
            v1: f3(v[1]),
            casts_shadows: 1,
            v2: f3(v[2]),
            normals: NO_NORMALS,
            ng: f3(ng),
            _pad0: 0,
        };
        let mut case = TriangleCase { ray: ray_in(o, d), tri };
        let t = cpu::triangle(&cpu_triangle(&case), &case.ray.ray(), FAR as f64).map(|h| h.t);
        case.ray.t_max = t_max_near(&mut rng, t);
        cases.push(case);
    }
    cases
}

fn check_triangles(cases: &[TriangleCase], out: &[[f32; 4]], book: bool) -> Result<Tally, String> {
    let (tmin_twin, tmin) = t_min(book, |t| t.triangle);
    let mut tally = Tally::default();
    for (c, o) in cases.iter().zip(out) {
        let twin = cpu::triangle_beyond(&cpu_triangle(c), &c.ray.ray(), tmin_twin, c.ray.t_max as f64);
        let (x, bary) = triangle_expect(c, tmin);
        check_hit(&mut tally, &x, o[0], twin.map(|h| h.t), c)?;
        // The barycentrics, through the point they give: each within its bound.
        if let (true, Some(h), Some(_)) = (o[0] > 0.0, twin, x.t) {
            let v = [d3(c.tri.v0), d3(c.tri.v1), d3(c.tri.v2)];
            let p = o[1] as f64 * v[0] + o[2] as f64 * v[1] + o[3] as f64 * v[2];
            let bound: f64 = (0..3).map(|k| bary[k].e * v[k].abs().max_element()).sum::<f64>()
                + 8.0 * f64::EPSILON * (0..3).map(|k| bary[k].v.abs() * v[k].abs().max_element()).sum::<f64>();
            let err = (p - h.p).abs().max_element();
            if !within(err, bound) {
                return Err(format!(
                    "barycentrics {:?} give a point {err:e} from the twin's (bound {bound:e}): case {c:?}",
                    &o[1..]
                ));
            }
        }
    }
    Ok(tally)
}

/// The watertight triangle test of intersect.wgsl (`ray_shear`, `shear_vertex`, `triangle_tb`)
/// against `cpu::intersect::triangle_beyond`: hit or miss, t, and the barycentrics.
///
/// Bound on t: `triangle_expect` carries the shear (three divisions, 5 U each), the sheared
/// vertices (a difference, a product and a sum each), the edge functions (two products and a
/// difference), det (two sums) and t = t_scaled / det through `E`. Near an edge the edge
/// function cancels and its bound is relatively large; t's bound is some tens of U relative,
/// growing with the origin's distance over the triangle's size (the sheared vertices are
/// differences v - o) and as det cancels (a ray grazing the triangle's plane).
///
/// Band: hit and miss may differ only where an edge function is within its bound of zero (the
/// ray within about that bound over the edge's length of the edge, in the sheared plane), det is
/// within its bound of zero, or t within its bound of t_min or t_max.
#[test]
fn triangle_tb_against_cpu_triangle() {
    if common::gpu().is_none() {
        return;
    }
    let cases = triangle_cases();
    let source = module(&["intersect.wgsl"], INTERSECT);
    wider_bounds_exceed_the_cap("triangle_tb", &source, "twin_triangle", 23, &cases, check_triangles);
    match intersect_twin("triangle_tb", &source, "twin_triangle", 23, &cases, check_triangles) {
        Ok(report) => eprintln!("triangle_tb:\n  {report}"),
        Err(e) => panic!("triangle_tb (shaders/intersect.wgsl) drifted from cpu::intersect::triangle: {e}"),
    }
    // Negative control: one edge function 1e-4 off, which moves that edge and every t.
    let changed =
        variant(&source, "let e2 = p0.x * p1.y - p0.y * p1.x;", "let e2 = p0.x * p1.y - p0.y * p1.x * 1.0001;");
    must_fail(
        intersect_twin("triangle_tb", &changed, "twin_triangle", 23, &cases, check_triangles),
        "edge function e2 1e-4 off",
    );
}
