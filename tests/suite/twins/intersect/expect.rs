//! What intersect.wgsl must return for one case, by the bounds (`Expect`, following the shader's
//! branches with `Path`), and the check of the shader's result and the twin's against it
//! (`check_hit`, counted in a `Tally`).

use whitted::cpu::intersect::TMin;
use whitted::scene::RayOffset;

use super::{PlaneCase, QuadricCase, SphereCase, TriangleCase};
use crate::twins::bounds::{E, ZERO, and, dot, eq, exact3, ge, gt, le, lt, or_all, order, vadd, vscale, vsub, within};
use crate::twins::harness::d3;

/// What the shader must return for one case, by the bounds.
#[derive(Clone, Copy, Debug)]
pub(super) struct Expect {
    /// Some(hit?) when decided; None when some decision on the way is within its bound of its
    /// threshold, and then `why` names the first.
    hit: Option<bool>,
    why: &'static str,
    /// t, with its bound, for comparing when both sides hit; None when an undecided choice (of
    /// root, say) can give the two sides different hits.
    pub(super) t: Option<E>,
    /// For a ray undecided at a sphere's silhouette or a triangle's edge: how far it passes from
    /// it, and the half-width of the undecided band there, in radii or in the triangle's longest
    /// (sheared) edge, to first order.
    edge: Option<(f64, f64)>,
}

/// Follows the shader's branches, noting the first one that is undecided.
struct Path {
    why: Option<&'static str>,
    t_comparable: bool,
    edge: Option<(f64, f64)>,
}

impl Path {
    fn new() -> Path {
        Path { why: None, t_comparable: true, edge: None }
    }
    /// The branch the shader takes on `c`: its decided value, or the twin's (`guess`) noting why.
    fn take(&mut self, c: Option<bool>, guess: bool, why: &'static str) -> bool {
        c.unwrap_or_else(|| {
            self.why.get_or_insert(why);
            guess
        })
    }
    /// As `take`, for a choice after which the two sides' t may differ by more than its bound.
    fn choose(&mut self, c: Option<bool>, guess: bool, why: &'static str) -> bool {
        if c.is_none() {
            self.t_comparable = false;
        }
        self.take(c, guess, why)
    }
    fn end(&self, hit: bool, t: Option<E>) -> Expect {
        Expect {
            hit: if self.why.is_some() { None } else { Some(hit) },
            why: self.why.unwrap_or(""),
            t: if self.t_comparable { t } else { None },
            edge: self.edge,
        }
    }
}

/// The first decided-true or, failing that, undecided condition of an `a || b || ...`.
fn any(conds: &[(Option<bool>, bool, &'static str)], path: &mut Path) -> bool {
    let v = or_all(conds.iter().map(|c| c.0));
    let guess = conds.iter().any(|c| c.1);
    let why = conds.iter().find(|c| c.0.is_none()).map_or("", |c| c.2);
    path.take(v, guess, why)
}

/// The twin's t_min under each strategy, and the shader's (the f32 of the book's constants).
pub(super) fn t_min(book: bool, pick: fn(&TMin) -> f64) -> (f64, E) {
    let t = pick(&TMin::of(if book { RayOffset::BookEpsilon } else { RayOffset::ErrorBound }));
    (t, E::rounded(t))
}

/// `sphere_t` by the bounds. Ray Tracing Gems ch. 7, as in intersect.wgsl, step by step.
pub(super) fn sphere_expect(c: &SphereCase, t_min: E) -> Expect {
    let (o, d, ctr) = (exact3(c.ray.o), exact3(c.ray.d), exact3(c.s.center));
    let r = E::exact(c.s.radius as f64);
    let t_max = E::exact(c.ray.t_max as f64);
    let f = vsub(o, ctr);
    let b = dot(f, d);
    let l = vsub(f, vscale(b, d));
    let r2 = r.mul(r);
    let disc = r2.sub(dot(l, l));
    let mut path = Path::new();
    // The silhouette: the discriminant within its bound of zero. disc = r^2 - |l|^2, so the ray
    // passes |disc| / 2r from it and the band is disc's bound over 2r (first order).
    let r2v = 2.0 * r.v * r.v;
    if lt(disc, ZERO).is_none() {
        path.edge = Some((disc.v.abs() / r2v, disc.e / r2v));
    }
    if path.take(lt(disc, ZERO), disc.v < 0.0, "silhouette") {
        return path.end(false, None);
    }
    let cc = dot(f, f).sub(r2);
    let root = disc.sqrt();
    // q = -b - sign(b) root. With b's sign undecided the shader may take either branch; both give
    // the same two roots, along different formulas, so both are followed and their bounds merged.
    let roots = |negative_b: bool, path: &mut Path| -> Option<E> {
        let q = if negative_b { b.neg().sub(root.neg()) } else { b.neg().sub(root) };
        if path.take(eq(q, ZERO), q.v == 0.0, "q = 0") {
            return None;
        }
        let cq = cc.div(q);
        let (t0, t1) = (cq.min(q), cq.max(q));
        let near = path.choose(gt(t0, t_min), t0.v > t_min.v, "root near t_min");
        Some(if near { t0 } else { t1 })
    };
    let t = match lt(b, ZERO) {
        Some(neg) => roots(neg, &mut path),
        None => match (roots(false, &mut path), roots(true, &mut path)) {
            (Some(a), Some(b)) => Some(E { v: a.v, e: a.e.max(b.e + (b.v - a.v).abs()) }),
            _ => {
                path.choose(None, false, "b = 0");
                None
            }
        },
    };
    let Some(t) = t else { return path.end(false, None) };
    let ok = and(and(gt(t, t_min), gt(t, ZERO)), lt(t, t_max));
    let hit = path.take(ok, t.v > t_min.v && t.v > 0.0 && t.v < t_max.v, "t near t_min or t_max");
    path.end(hit, Some(t))
}

/// `plane_t` by the bounds.
pub(super) fn plane_expect(c: &PlaneCase, t_min: E) -> Expect {
    let (o, d, pt, n) = (exact3(c.ray.o), exact3(c.ray.d), exact3(c.pl.point), exact3(c.pl.normal));
    let t_max = E::exact(c.ray.t_max as f64);
    let mut path = Path::new();
    let (miss, t) = quotient_misses(dot(vsub(pt, o), n), dot(d, n), t_min, t_max, &mut path);
    path.end(!miss, Some(t))
}

/// `plane_quotient` by the bounds: whether it misses, and t.
fn quotient_misses(num: E, denom: E, t_min: E, t_max: E, path: &mut Path) -> (bool, E) {
    let (na, da) = (num.abs(), denom.abs());
    let prod = num.mul(denom);
    let (tmd, tnd) = (t_max.mul(da), t_min.mul(da));
    let miss = any(
        &[
            (eq(denom, ZERO), denom.v == 0.0, "parallel"),
            (le(prod, ZERO), prod.v <= 0.0, "origin in the plane"),
            (ge(na, tmd), na.v >= tmd.v, "t near t_max"),
            (le(na, tnd), na.v <= tnd.v, "t near t_min"),
        ],
        path,
    );
    (miss, num.div(denom))
}

/// The shader's `rim_slack`: ERR_K roundings of f32 of (max |base_i| + max |f_i| + |t|). The twin's, in f64, is
/// 2^29 times smaller, so where a value lies between the two widened limits the two sides
/// differ by design: `within_slack` leaves that band undecided.
fn rim_slack(base: crate::twins::bounds::V, f: crate::twins::bounds::V, t: E) -> E {
    let max_abs = |v: crate::twins::bounds::V| v[0].abs().max(v[1].abs()).max(v[2].abs());
    E::exact(64.0 * 2f64.powi(-24)).mul(max_abs(base).add(max_abs(f)).add(t.abs()))
}

/// `lo - slack <= x`, decided only where the twin agrees (`x >= lo`, or `x < lo - slack`).
fn within_slack(x: E, lo: E, slack: E) -> (Option<bool>, bool) {
    let widened = lo.sub(slack);
    let decided = match (ge(x, lo), lt(x, widened)) {
        (Some(true), _) => Some(true),
        (_, Some(true)) => Some(false),
        _ => None,
    };
    (decided, x.v >= widened.v)
}

/// `quadric_t` by the bounds, step by step as intersect.wgsl takes them: a disk as `plane_t`
/// and the rim test; a cylinder as `sphere_t` in the plane across its axis, then the ends.
pub(super) fn quadric_expect(c: &QuadricCase, t_min: E) -> Expect {
    let (o, d, base, axis) = (exact3(c.ray.o), exact3(c.ray.d), exact3(c.q.base), exact3(c.q.axis));
    let r = E::exact(c.q.radius as f64);
    let t_max = E::exact(c.ray.t_max as f64);
    let f = vsub(o, base);
    let rr = r.mul(r);
    let mut path = Path::new();
    if c.q.kind == 1 {
        let (miss, t) = quotient_misses(dot(f, axis).neg(), dot(d, axis), t_min, t_max, &mut path);
        if miss {
            return path.end(false, Some(t));
        }
        let raw = vadd(f, vscale(t, d));
        let on = vsub(raw, vscale(dot(raw, axis), axis));
        let on2 = dot(on, on);
        let reach = r.add(rim_slack(base, f, t));
        let reach2 = reach.mul(reach);
        // The rim: -|on|^2 >= -reach^2, decided where the twin agrees; |on| - r is about
        // (|on|^2 - r^2) / 2r.
        let (inside, guess) = within_slack(on2.neg(), rr.neg(), reach2.sub(rr));
        let r2v = 2.0 * r.v * r.v;
        if inside.is_none() {
            path.edge = Some(((on2.v - rr.v).abs() / r2v, (on2.e + reach2.v - rr.v) / r2v));
        }
        let inside = path.take(inside, guess, "rim");
        return path.end(inside, Some(t));
    }
    let (fz, dz) = (dot(f, axis), dot(d, axis));
    let fq = vsub(f, vscale(fz, axis));
    let dq = vsub(d, vscale(dz, axis));
    let a = dot(dq, dq);
    if path.take(eq(a, ZERO), a.v == 0.0, "along the axis") {
        return path.end(false, None);
    }
    let b = dot(fq, dq);
    let l = vsub(fq, vscale(b.div(a), dq));
    let disc = a.mul(rr.sub(dot(l, l)));
    // The silhouette, as the sphere's: disc = a (r^2 - |l|^2), so the ray passes about
    // |disc| / 2ar from it; in radii, over 2ar^2.
    let band = 2.0 * a.v * r.v * r.v;
    if lt(disc, ZERO).is_none() {
        path.edge = Some((disc.v.abs() / band, disc.e / band));
    }
    if path.take(lt(disc, ZERO), disc.v < 0.0, "silhouette") {
        return path.end(false, None);
    }
    let cc = dot(fq, fq).sub(rr);
    let root = disc.sqrt();
    let h = E::exact(c.q.height as f64);
    // The root pair for one sign of b (as the sphere's, both followed where b's sign is
    // undecided), then the nearer root whose point lies between the ends.
    let pair = |negative_b: bool, path: &mut Path| -> Option<(E, E)> {
        let q = if negative_b { b.neg().sub(root.neg()) } else { b.neg().sub(root) };
        if path.take(eq(q, ZERO), q.v == 0.0, "q = 0") {
            return None;
        }
        let (qa, cq) = (q.div(a), cc.div(q));
        Some((qa.min(cq), qa.max(cq)))
    };
    let merged = |x: E, y: E| E { v: x.v, e: x.e.max(y.e + (y.v - x.v).abs()) };
    let roots = match lt(b, ZERO) {
        Some(neg) => pair(neg, &mut path),
        None => match (pair(false, &mut path), pair(true, &mut path)) {
            (Some(x), Some(y)) => Some((merged(x.0, y.0), merged(x.1, y.1))),
            _ => {
                path.choose(None, false, "b = 0");
                None
            }
        },
    };
    let Some((t0, t1)) = roots else { return path.end(false, None) };
    let counts = |t: E| {
        let z = fz.add(t.mul(dz));
        let slack = rim_slack(base, f, t);
        // The ends: z >= -slack and -z >= -h - slack, each decided where the twin agrees.
        let (above, g0) = within_slack(z, ZERO, slack);
        let (below, g1) = within_slack(z.neg(), h.neg(), slack);
        let ok = and(and(and(gt(t, t_min), gt(t, ZERO)), lt(t, t_max)), and(above, below));
        let guess = t.v > t_min.v && t.v > 0.0 && t.v < t_max.v && g0 && g1;
        (ok, guess)
    };
    let (ok0, guess0) = counts(t0);
    if path.choose(ok0, guess0, "near root at t's limits or an end") {
        return path.end(true, Some(t0));
    }
    let (ok1, guess1) = counts(t1);
    let hit = path.take(ok1, guess1, "far root at t's limits or an end");
    path.end(hit, Some(t1))
}

/// `triangle_tb` by the bounds: (t, barycentrics).
pub(super) fn triangle_expect(c: &TriangleCase, t_min: E) -> (Expect, [E; 3]) {
    let (o, d) = (exact3(c.ray.o), exact3(c.ray.d));
    let v = [exact3(c.tri.v0), exact3(c.tri.v1), exact3(c.tri.v2)];
    let t_max = E::exact(c.ray.t_max as f64);
    // ray_shear: the same exact comparisons on both sides, so the same permutation.
    let a = d3(c.ray.d).abs();
    let kz = if a.x > a.y {
        if a.x > a.z { 0 } else { 2 }
    } else if a.y > a.z {
        1
    } else {
        2
    };
    let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
    let dz = d[kz];
    let s = [d[kx].neg().div(dz), d[ky].neg().div(dz), E::exact(1.0).div(dz)];
    let p = v.map(|vi| {
        let r = vsub(vi, o);
        let z = r[kz];
        [r[kx].add(s[0].mul(z)), r[ky].add(s[1].mul(z)), z]
    });
    let edge = |i: usize, j: usize| p[i][0].mul(p[j][1]).sub(p[i][1].mul(p[j][0]));
    let e = [edge(1, 2), edge(2, 0), edge(0, 1)];
    let mut path = Path::new();
    let no_bary = [ZERO; 3];
    let neg = or_all(e.iter().map(|x| lt(*x, ZERO)));
    let pos = or_all(e.iter().map(|x| gt(*x, ZERO)));
    let mixed_guess = e.iter().any(|x| x.v < 0.0) && e.iter().any(|x| x.v > 0.0);
    // An edge function is twice the area of (ray, edge) in the sheared plane: over the edge's
    // length it is the ray's distance from the edge, and its bound over the length the band's.
    let length = |i: usize, j: usize| (p[j][0].v - p[i][0].v).hypot(p[j][1].v - p[i][1].v);
    let lengths = [length(1, 2), length(2, 0), length(0, 1)];
    let longest = lengths.iter().fold(0.0f64, |m, &l| m.max(l));
    for k in 0..3 {
        if order(e[k], ZERO).is_none() {
            let (dist, band) = (e[k].v.abs() / lengths[k] / longest, e[k].e / lengths[k] / longest);
            let (d0, b0) = path.edge.unwrap_or((f64::INFINITY, 0.0));
            path.edge = Some((d0.min(dist), b0.max(band)));
        }
    }
    if path.take(and(neg, pos), mixed_guess, "edge") {
        return (path.end(false, None), no_bary);
    }
    let det = e[0].add(e[1]).add(e[2]);
    if path.take(eq(det, ZERO), det.v == 0.0, "det = 0") {
        return (path.end(false, None), no_bary);
    }
    let t_scaled = e[0].mul(p[0][2]).add(e[1].mul(p[1][2])).add(e[2].mul(p[2][2])).mul(s[2]);
    let (tnd, tmd) = (t_min.mul(det), t_max.mul(det));
    let negative = path.take(lt(det, ZERO), det.v < 0.0, "det = 0");
    let miss = if negative {
        any(
            &[
                (ge(t_scaled, tnd), t_scaled.v >= tnd.v, "t near t_min"),
                (le(t_scaled, tmd), t_scaled.v <= tmd.v, "t near t_max"),
            ],
            &mut path,
        )
    } else {
        any(
            &[
                (le(t_scaled, tnd), t_scaled.v <= tnd.v, "t near t_min"),
                (ge(t_scaled, tmd), t_scaled.v >= tmd.v, "t near t_max"),
            ],
            &mut path,
        )
    };
    let inv = E::exact(1.0).div(det);
    let bary = e.map(|x| x.mul(inv));
    (path.end(!miss, Some(t_scaled.mul(inv))), bary)
}

/// What one comparison found, for the report and for the negative controls.
#[derive(Default, Debug)]
pub(super) struct Tally {
    cases: usize,
    hits: usize,
    undecided: std::collections::BTreeMap<&'static str, usize>,
    flips: std::collections::BTreeMap<&'static str, usize>,
    /// The largest |shader - twin| / bound over compared t.
    worst: f64,
    /// The widest undecided band at a silhouette or edge, and the farthest from it that a ray
    /// flipped (`Expect::edge`).
    band: f64,
    flip_distance: f64,
}

impl Tally {
    /// The share of cases the bounds left undecided (those that may flip).
    pub(super) fn undecided_fraction(&self) -> f64 {
        self.undecided.values().sum::<usize>() as f64 / self.cases.max(1) as f64
    }

    pub(super) fn summary(&self) -> String {
        format!(
            "{} cases, {} hits; undecided (may flip): {:?}; flipped: {:?}; silhouette/edge band up to {:.1e}, \
             flips up to {:.1e} from it; worst |dt| / bound {:.3}",
            self.cases, self.hits, self.undecided, self.flips, self.band, self.flip_distance, self.worst
        )
    }
}

/// One case: the shader's t (<= 0: miss) against the twin's hit, by the expectation. The twin
/// must agree with the expectation where it is decided too (its formula is the same).
pub(super) fn check_hit(
    tally: &mut Tally,
    x: &Expect,
    gpu_t: f32,
    twin: Option<f64>,
    case: &dyn std::fmt::Debug,
) -> Result<(), String> {
    tally.cases += 1;
    let gpu_hit = gpu_t > 0.0;
    let what = || format!("case {case:?}: shader t {gpu_t:e}, twin {twin:?}, expected {x:?}");
    if let Some(hit) = x.hit {
        if twin.is_some() != hit {
            return Err(format!("the twin disagrees with the bound analysis: {}", what()));
        }
        if gpu_hit != hit {
            return Err(format!("{} where the bounds decide it: {}", if hit { "missed" } else { "hit" }, what()));
        }
    } else {
        *tally.undecided.entry(x.why).or_default() += 1;
        let (distance, band) = x.edge.unwrap_or((0.0, 0.0));
        tally.band = tally.band.max(band);
        if gpu_hit != twin.is_some() {
            *tally.flips.entry(x.why).or_default() += 1;
            tally.flip_distance = tally.flip_distance.max(distance);
        }
    }
    if let (true, Some(tc), Some(te)) = (gpu_hit, twin, x.t) {
        tally.hits += 1;
        let err = (gpu_t as f64 - tc).abs();
        if !within(err, te.e) || !within((tc - te.v).abs(), te.e) {
            return Err(format!("t off by {err:e} > bound {:e}: {}", te.e, what()));
        }
        if te.e > 0.0 {
            tally.worst = tally.worst.max(err / te.e);
        }
    }
    Ok(())
}
