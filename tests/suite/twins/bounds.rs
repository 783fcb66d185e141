//! Running error analysis: a value along the shader's formula with a bound on the shader's
//! distance from the twin (`E`, and `V` for vectors), the error each WGSL operation may add, and
//! comparisons that say when the two sides may decide differently.

use std::cmp::Ordering;

use glam::DVec3;

/// f32's unit roundoff (the shader's) plus f64's (the twin's). The twin evaluates the same
/// formula in f64 (or one with as many operations), with an error 2^29 times smaller than the
/// shader's; adding its roundoff to every step makes each bound below cover both, so the bound
/// is on |shader - twin| rather than on |shader - exact|.
const U_BOTH: f64 = f32::EPSILON as f64 / 2.0 + f64::EPSILON / 2.0;

thread_local! {
    /// The factor `widened` multiplies every bound's unit by (1 outside it): per thread, so a
    /// test's negative control does not widen the bounds of another test running beside it.
    static WIDEN: std::cell::Cell<f64> = const { std::cell::Cell::new(1.0) };
}

/// The unit roundoff the bounds are made of (`U_BOTH`, times `widened`'s factor).
#[allow(non_snake_case)]
fn U() -> f64 {
    U_BOTH * WIDEN.with(|w| w.get())
}

/// Runs `f` with every bound `factor` times wider, as a bound analysis that is too loose would
/// be: the negative control of the caps on undecided cases (a wider bound decides less).
pub(crate) fn widened<R>(factor: f64, f: impl FnOnce() -> R) -> R {
    WIDEN.with(|w| w.set(factor));
    let r = f();
    WIDEN.with(|w| w.set(1.0));
    r
}
/// WGSL's accuracy for f32 (WGSL spec, "Floating Point Accuracy"), in units of U of the result;
/// one ULP of x is at most 2 U |x|. `+`, `-`, `*`: correctly rounded, 1 (a fused multiply-add
/// rounds once, within the same bound). `x / y`: 2.5 ULP, so 5. `sqrt`: 1 / inverseSqrt(x), 2 ULP
/// then 2.5 ULP, 9 and second-order terms, so 10. `dot(a, b)` is the sum of products (each
/// product and each addition rounded), `length(a)` is sqrt(dot(a, a)), `normalize(a)` is
/// a / length(a). pow is in `pow`.
const K_DIV: f64 = 5.0;
const K_SQRT: f64 = 10.0;

/// A value along the shader's formula: `v` as the twin computes it (f64), `e` a bound on how far
/// the shader's f32 result can be from the twin's.
#[derive(Clone, Copy, Debug)]
pub(crate) struct E {
    pub(crate) v: f64,
    pub(crate) e: f64,
}

pub(crate) const ZERO: E = E { v: 0.0, e: 0.0 };

impl E {
    /// An input both sides see exactly (an f32, widened for the twin).
    pub(crate) fn exact(v: f64) -> E {
        E { v, e: 0.0 }
    }
    /// An input the twin has as `v` and the shader as f32(v).
    pub(crate) fn rounded(v: f64) -> E {
        E { v, e: U() * v.abs() }
    }
    /// The result `v` of an operation whose inputs' errors propagate to at most `prop`, rounded
    /// with `k` units of roundoff of its (perturbed) result.
    fn op(v: f64, prop: f64, k: f64) -> E {
        E { v, e: prop + k * U() * (v.abs() + prop) }
    }
    pub(crate) fn neg(self) -> E {
        E { v: -self.v, e: self.e }
    }
    pub(crate) fn abs(self) -> E {
        E { v: self.v.abs(), e: self.e }
    }
    /// 2 x: exact in binary floating point.
    pub(crate) fn twice(self) -> E {
        E { v: 2.0 * self.v, e: 2.0 * self.e }
    }
    pub(crate) fn add(self, o: E) -> E {
        E::op(self.v + o.v, self.e + o.e, 1.0)
    }
    pub(crate) fn sub(self, o: E) -> E {
        E::op(self.v - o.v, self.e + o.e, 1.0)
    }
    pub(crate) fn mul(self, o: E) -> E {
        E::op(self.v * o.v, self.v.abs() * o.e + o.v.abs() * self.e + self.e * o.e, 1.0)
    }
    /// |a'/b' - a/b| <= (e_a + |a/b| e_b) / (|b| - e_b) when |b| > e_b; unbounded otherwise.
    pub(crate) fn div(self, o: E) -> E {
        let v = self.v / o.v;
        let room = o.v.abs() - o.e;
        let prop = if room > 0.0 { (self.e + v.abs() * o.e) / room } else { f64::INFINITY };
        E::op(v, prop, K_DIV)
    }
    /// |sqrt(a) - sqrt(b)| <= min(sqrt(|a - b|), |a - b| / sqrt(b)); a negative value (possible
    /// only within its bound of zero here) is taken as zero.
    pub(crate) fn sqrt(self) -> E {
        let v = self.v.max(0.0).sqrt();
        let prop = if v > 0.0 { self.e.sqrt().min(self.e / v) } else { (self.e + (-self.v).max(0.0)).sqrt() };
        E::op(v, prop, K_SQRT)
    }
    pub(crate) fn min(self, o: E) -> E {
        E { v: self.v.min(o.v), e: self.e.max(o.e) }
    }
    pub(crate) fn max(self, o: E) -> E {
        E { v: self.v.max(o.v), e: self.e.max(o.e) }
    }
    /// Either this value or zero, as a decision within its bound may give: the midpoint, with a
    /// bound that covers both.
    pub(crate) fn or_zero(self) -> E {
        E { v: 0.5 * self.v, e: 0.5 * self.v.abs() + self.e }
    }
}

/// How `a` compares with `b` where the shader and the twin must agree on it: `None` when their
/// values are within their bounds of each other (either side of the comparison may then win).
pub(crate) fn order(a: E, b: E) -> Option<Ordering> {
    let slack = a.e + b.e;
    if slack == 0.0 || (a.v - b.v).abs() > slack { a.v.partial_cmp(&b.v) } else { None }
}
pub(crate) fn lt(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o == Ordering::Less)
}
pub(crate) fn gt(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o == Ordering::Greater)
}
pub(crate) fn le(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o != Ordering::Greater)
}
pub(crate) fn ge(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o != Ordering::Less)
}
pub(crate) fn eq(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o == Ordering::Equal)
}

/// Kleene's three-valued `or` and `and` (None: undecided).
fn or(a: Option<bool>, b: Option<bool>) -> Option<bool> {
    match (a, b) {
        (Some(true), _) | (_, Some(true)) => Some(true),
        (Some(false), Some(false)) => Some(false),
        _ => None,
    }
}
pub(crate) fn and(a: Option<bool>, b: Option<bool>) -> Option<bool> {
    match (a, b) {
        (Some(false), _) | (_, Some(false)) => Some(false),
        (Some(true), Some(true)) => Some(true),
        _ => None,
    }
}

/// `a || b || ...` over three-valued conditions.
pub(crate) fn or_all(conds: impl Iterator<Item = Option<bool>>) -> Option<bool> {
    let mut acc = Some(false);
    for c in conds {
        acc = or(acc, c);
    }
    acc
}

/// `err <= bound`, false for NaN.
pub(crate) fn within(err: f64, bound: f64) -> bool {
    err <= bound
}

pub(crate) type V = [E; 3];

pub(crate) fn exact3(a: [f32; 3]) -> V {
    a.map(|x| E::exact(x as f64))
}
pub(crate) fn rounded3(a: DVec3) -> V {
    a.to_array().map(E::rounded)
}
pub(crate) fn vadd(a: V, b: V) -> V {
    [0, 1, 2].map(|i| a[i].add(b[i]))
}
pub(crate) fn vsub(a: V, b: V) -> V {
    [0, 1, 2].map(|i| a[i].sub(b[i]))
}
pub(crate) fn vscale(s: E, a: V) -> V {
    a.map(|x| s.mul(x))
}
pub(crate) fn vneg(a: V) -> V {
    a.map(E::neg)
}
/// The sum of three products in any order: gamma(3) = 3U / (1 - 3U) of the sum of magnitudes.
pub(crate) fn dot(a: V, b: V) -> E {
    let (mut v, mut prop, mut mag) = (0.0, 0.0, 0.0);
    for i in 0..3 {
        let p = a[i].v.abs() * b[i].e + b[i].v.abs() * a[i].e + a[i].e * b[i].e;
        v += a[i].v * b[i].v;
        prop += p;
        mag += (a[i].v * b[i].v).abs() + p;
    }
    E { v, e: prop + 3.0 * U() / (1.0 - 3.0 * U()) * mag }
}
pub(crate) fn normalize(a: V) -> V {
    let len = dot(a, a).sqrt();
    a.map(|x| x.div(len))
}
pub(crate) fn values(a: V) -> DVec3 {
    DVec3::new(a[0].v, a[1].v, a[2].v)
}
pub(crate) fn bounds(a: V) -> DVec3 {
    DVec3::new(a[0].e, a[1].e, a[2].e)
}

/// pow(x, y) for x > 0 as WGSL allows it: exp2(y * log2(x)), log2 within 2^-21 absolute on
/// [0.5, 2] and 3 ULP elsewhere, the product rounded once, exp2 within 3 + 2 |z| ULP; plus the
/// inputs' errors, through the corners of their box (pow is monotonic in each argument).
pub(crate) fn pow(x: E, y: E) -> E {
    let v = x.v.powf(y.v);
    let (lo, hi) = ((x.v - x.e).max(0.0), x.v + x.e);
    let corners = [lo.powf(y.v - y.e), lo.powf(y.v + y.e), hi.powf(y.v - y.e), hi.powf(y.v + y.e)];
    let top = corners.iter().fold(v, |m, &c| m.max(c));
    let prop = corners.iter().fold(0.0f64, |m, &c| m.max((c - v).abs()));
    let rel = if lo > 0.0 {
        let lg = lo.log2().abs().max(hi.log2().abs());
        let z = (y.v.abs() + y.e) * lg;
        let e_log = 2f64.powi(-21).max(6.0 * U() * lg);
        let e_z = (y.v.abs() + y.e) * e_log + U() * z;
        let ulps = (6.0 + 4.0 * z) * U();
        (2f64.powf(e_z) - 1.0) * (1.0 + ulps) + ulps
    } else {
        // x may be 0 or tiny: the result lies in [0, top], up to exp2's error, which for any
        // |z| < 2^10 is under (6 + 4 * 2^10) U < 3e-4.
        3e-4
    };
    E { v, e: prop + top * rel }
}
