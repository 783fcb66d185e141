//! Refraction: `refraction` and `fresnel` of shaders/shade.wgsl against src/cpu/transmit.rs,
//! through tests/suite/twins/refraction.wgsl.

use bytemuck::{Pod, Zeroable};
use whitted::cpu::transmit;
use whitted::fixtures::Rng;

use crate::common;
use crate::twins::bounds::{E, V, bounds, dot, exact3, lt, values, vneg, vscale, vsub};
use crate::twins::harness::{d3, f3, module, must_fail, run_cases, variant};

pub(crate) const REFRACTION: &str = include_str!("refraction.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct RefractionCase {
    wo: [f32; 3],
    ior: f32,
    ns: [f32; 3],
    _pad0: u32,
}

/// Random unit directions and normals (rounded to f32; both sides get the same ones), indices
/// of refraction from 1/2.5 to 2.5, from both sides of the surface, a third of them within a
/// degree of the critical angle where there is one.
fn cases() -> Vec<RefractionCase> {
    let mut rng = Rng(47);
    let mut v = Vec::new();
    for i in 0..6_000 {
        let ns = rng.unit_vector();
        let ior = rng.log_uniform(-0.4, 0.4);
        let wo = if i % 3 == 0 {
            // Leaving the denser side near its critical angle: sin = 1 / max(ior, 1 / ior).
            let eta = if ior > 1.0 { ior } else { 1.0 / ior };
            let critical = (1.0 / eta).asin() + rng.range(-1.0, 1.0).to_radians();
            let t = rng.perpendicular(ns);
            let side = if ior > 1.0 { -1.0 } else { 1.0 };
            (critical.sin() * t + side * critical.cos() * ns).normalize()
        } else {
            rng.unit_vector()
        };
        v.push(RefractionCase { wo: f3(wo), ior: ior as f32, ns: f3(ns), _pad0: 0 });
    }
    v
}

/// The shader's `refraction` carried along in f64 with its error bound (`bounds::E`): whether it
/// totally reflects (`None` where the test `cos_t2 < 0` is within its bound of 0, so either
/// answer is right), eta, and the transmitted direction.
fn expect(c: &RefractionCase) -> (Option<bool>, E, V) {
    let (wo, ns) = (exact3(c.wo), exact3(c.ns));
    let mut cos_i = dot(ns, wo);
    let mut n = ns;
    let mut eta = E::exact(c.ior as f64);
    // The side is decided on the exact sign of the same f32 products where the bound allows;
    // a case within its bound of 0 grazes the surface and is skipped by the caller.
    if cos_i.v < 0.0 {
        cos_i = cos_i.neg();
        n = vneg(n);
        eta = E::exact(1.0).div(eta);
    }
    let one = E::exact(1.0);
    let cos_t2 = one.sub(one.sub(cos_i.mul(cos_i)).div(eta.mul(eta)));
    let tir = lt(cos_t2, E::exact(0.0));
    let wt = vsub(vscale(one.div(eta), vneg(wo)), vscale(cos_t2.sqrt().sub(cos_i.div(eta)), n));
    (tir, eta, wt)
}

fn check(cases: &[RefractionCase], out: &[[f32; 4]]) -> Result<String, String> {
    let (mut undecided, mut worst) = (0, 0.0f64);
    for (k, c) in cases.iter().enumerate() {
        let (tir, eta, wt) = expect(c);
        if dot(exact3(c.ns), exact3(c.wo)).v.abs() <= dot(exact3(c.ns), exact3(c.wo)).e {
            continue;
        }
        let twin = transmit::refraction(d3(c.wo), d3(c.ns), c.ior as f64);
        let (gpu_tir, gpu_eta) = (out[k][3] < 0.0, out[k][3].abs() as f64);
        if (gpu_eta - eta.v).abs() > eta.e || (twin.eta - eta.v).abs() > eta.e {
            return Err(format!("case {k}: eta shader {gpu_eta}, twin {}, bound {eta:?}; {c:?}", twin.eta));
        }
        match tir {
            None => {
                undecided += 1;
                continue;
            }
            Some(t) if t != gpu_tir || t != twin.tir => {
                return Err(format!(
                    "case {k}: total internal reflection: shader {gpu_tir}, twin {}, bound {t}; {c:?}",
                    twin.tir
                ));
            }
            Some(true) => continue,
            Some(false) => {}
        }
        let gpu_wt = d3([out[k][0], out[k][1], out[k][2]]);
        let (err, bound) = ((gpu_wt - twin.wt).abs(), bounds(wt));
        if err.cmpgt(bound).any() {
            return Err(format!(
                "case {k}: wt shader {gpu_wt:?}, twin {:?}, |error| {err:?} over {bound:?}; {c:?}",
                twin.wt
            ));
        }
        if (values(wt) - twin.wt).abs().cmpgt(bound).any() {
            return Err(format!(
                "case {k}: the twin disagrees with the bound analysis: {:?} vs {:?}",
                twin.wt,
                values(wt)
            ));
        }
        for i in 0..3 {
            if bound[i] > 0.0 && bound[i].is_finite() {
                worst = worst.max(err[i] / bound[i]);
            }
        }
    }
    Ok(format!(
        "{} cases within bounds ({undecided} within their bound of the critical angle); worst |error| / bound {worst:.3}",
        cases.len()
    ))
}

/// `refraction` of shade.wgsl against `whitted::cpu::transmit::refraction`: the same side, the
/// same eta, the same decision on total internal reflection wherever it is decided beyond its
/// bound, and the transmitted direction within the bound of `expect`.
#[test]
fn refraction_against_cpu_refraction() {
    if common::gpu().is_none() {
        return;
    }
    let cases = cases();
    let source = module(&["shade.wgsl"], REFRACTION);
    let gpu = |s: &str| run_cases::<[f32; 4]>(s, "twin_refraction", &[], bytemuck::cast_slice(&cases), cases.len());
    match check(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("refraction: {summary}"),
        Err(e) => panic!("refraction (shaders/shade.wgsl) drifted from whitted::cpu::transmit::refraction: {e}"),
    }
    // Negative controls: Snell's ratio the wrong way up, and the critical test moved.
    let inverted = variant(
        &source,
        "let wt = -wo / eta - (sqrt(cos_t2) - cos_i / eta) * n;",
        "let wt = -wo * eta - (sqrt(cos_t2) - cos_i * eta) * n;",
    );
    must_fail(check(&cases, &gpu(&inverted)), "eta inverted in the transmitted direction");
    let moved = variant(&source, "if cos_t2 < 0.0 {", "if cos_t2 < 1e-3 {");
    must_fail(check(&cases, &gpu(&moved)), "total internal reflection from cos_t^2 < 1e-3");
}

/// The shader's `fresnel` along in f64 with its error bound, or `None` where the case is past
/// (or within its bound of) the critical angle, where the caller never asks for it.
fn expect_fresnel(c: &RefractionCase) -> Option<E> {
    let (wo, ns) = (exact3(c.wo), exact3(c.ns));
    let mut cos_i = dot(ns, wo);
    let mut eta = E::exact(c.ior as f64);
    if cos_i.v < 0.0 {
        cos_i = cos_i.neg();
        eta = E::exact(1.0).div(eta);
    }
    let one = E::exact(1.0);
    let cos_t2 = one.sub(one.sub(cos_i.mul(cos_i)).div(eta.mul(eta)));
    if lt(cos_t2, E::exact(0.0)) != Some(false) {
        return None;
    }
    let cos_t = cos_t2.sqrt();
    let (ec, et) = (eta.mul(cos_i), eta.mul(cos_t));
    let r_parallel = ec.sub(cos_t).div(ec.add(cos_t));
    let r_perpendicular = cos_i.sub(et).div(cos_i.add(et));
    Some(E::exact(0.5).mul(r_parallel.mul(r_parallel).add(r_perpendicular.mul(r_perpendicular))))
}

fn check_fresnel(cases: &[RefractionCase], out: &[[f32; 4]]) -> Result<String, String> {
    let (mut skipped, mut worst) = (0, 0.0f64);
    for (k, c) in cases.iter().enumerate() {
        let side = dot(exact3(c.ns), exact3(c.wo));
        let Some(f) = expect_fresnel(c).filter(|_| side.v.abs() > side.e) else {
            skipped += 1;
            continue;
        };
        let twin = transmit::fresnel(d3(c.wo), d3(c.ns), c.ior as f64);
        let gpu = out[k][0] as f64;
        if (twin - f.v).abs() > f.e {
            return Err(format!("case {k}: the twin's {twin} disagrees with the bound analysis {f:?}; {c:?}"));
        }
        if (gpu - twin).abs() > f.e {
            return Err(format!("case {k}: fresnel shader {gpu}, twin {twin}, |error| over {}; {c:?}", f.e));
        }
        if f.e > 0.0 {
            worst = worst.max((gpu - twin).abs() / f.e);
        }
    }
    Ok(format!(
        "{} cases within bounds ({skipped} at or past the critical angle); worst |error| / bound {worst:.3}",
        cases.len()
    ))
}

/// `fresnel` of shade.wgsl against `whitted::cpu::transmit::fresnel`, within the bound of
/// `expect_fresnel`, wherever the ray is not past the critical angle.
#[test]
fn fresnel_against_cpu_fresnel() {
    if common::gpu().is_none() {
        return;
    }
    let cases = cases();
    let source = module(&["shade.wgsl"], REFRACTION);
    let gpu = |s: &str| run_cases::<[f32; 4]>(s, "twin_fresnel", &[], bytemuck::cast_slice(&cases), cases.len());
    match check_fresnel(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("fresnel: {summary}"),
        Err(e) => panic!("fresnel (shaders/shade.wgsl) drifted from whitted::cpu::transmit::fresnel: {e}"),
    }
    // Negative control: the perpendicular ratio with eta on the wrong cosine.
    let swapped = variant(
        &source,
        "let r_perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);",
        "let r_perpendicular = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);",
    );
    must_fail(check_fresnel(&cases, &gpu(&swapped)), "the perpendicular ratio written as the parallel one");
}
