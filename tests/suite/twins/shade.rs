//! The local (direct) term of one hit: `direct` and `light_term` of shaders/shade.wgsl against
//! src/cpu/shade.rs, through tests/suite/twins/shade.wgsl.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use whitted::camera::Ray;
use whitted::cpu::intersect::{self as cpu, T_MAX, spawn_origin};
use whitted::cpu::scene::{closest_hit, occluded};
use whitted::scene::{Light, LightKind, RayOffset, Scene, Sphere};

use crate::common::{self, Rng};
use crate::twins::bounds::{
    E, V, ZERO, and, bounds, dot, gt, normalize, pow, rounded3, vadd, values, vneg, vscale, vsub,
};
use crate::twins::harness::{Data, Kernel, f3, module, must_fail};

pub(crate) const SHADE: &str = include_str!("shade.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct ShadeCase {
    p: [f32; 3],
    err: f32,
    ng: [f32; 3],
    material: u32,
    ns: [f32; 3],
    t: f32,
    wo: [f32; 3],
    _pad0: u32,
    n: [f32; 3],
    _pad1: u32,
}

/// How far the shadow-ray origins may move before a shadow decision counts as undecided: the
/// shader's origin is offset by its f32 error bound (at most `SHADOW_BAND / 3` in this scene,
/// asserted below) and the twin's by its f64 one, and the shader's f32 occlusion tests add
/// perturbations of order 1e-6, so a decision that holds for origins moved by this much along
/// the surface (both ways, two tangents) and away from it holds for both sides.
const SHADOW_BAND: f64 = 1e-3;

/// A scene with every kind of object and light, the eye at the origin (so the packed,
/// eye-relative positions are the world ones rounded to f32): a ground plane, Phong spheres of
/// exponents 1 to 100, one sphere that casts no shadow, a reflective one, a floating quad and a
/// jittered icosphere (triangles, so the shadow rays walk the BVH), three point lights (one
/// without shadows) and a directional light.
fn shade_scene() -> Scene {
    use common::*;
    let mut s = scene(64, 64, pinhole_down_z(DVec3::ZERO, 1.0, 1.0 / 64.0));
    s.ambient = DVec3::new(0.05, 0.05, 0.06);
    let ground = s.add_material(matte(0.2, 0.7, DVec3::new(0.8, 0.8, 0.75)));
    let red = s.add_material(phong(0.1, 0.6, DVec3::new(0.9, 0.3, 0.2), 0.4, DVec3::ONE, 20.0));
    let blue = s.add_material(phong(0.15, 0.5, DVec3::new(0.2, 0.3, 0.9), 0.3, DVec3::new(1.0, 0.9, 0.8), 1.0));
    let shiny = s.add_material(phong(0.1, 0.4, DVec3::new(0.9, 0.9, 0.2), 0.6, DVec3::ONE, 100.0));
    let dull = s.add_material(matte(0.3, 0.5, DVec3::new(0.3, 0.9, 0.3)));
    let mirror_ish =
        s.add_material(reflective(phong(0.1, 0.3, DVec3::new(0.7, 0.7, 0.7), 0.5, DVec3::ONE, 5.0), 0.5, DVec3::ONE));
    let mesh = s.add_material(phong(0.1, 0.6, DVec3::new(0.6, 0.4, 0.8), 0.3, DVec3::ONE, 10.0));
    s.planes.push(plane(DVec3::new(0.0, -1.0, 0.0), DVec3::Y, ground));
    s.spheres.push(sphere(DVec3::new(0.0, 0.0, -5.0), 1.0, red));
    s.spheres.push(sphere(DVec3::new(-2.2, -0.3, -6.0), 0.7, blue));
    s.spheres.push(sphere(DVec3::new(2.0, 0.5, -4.5), 0.5, shiny));
    s.spheres.push(Sphere { casts_shadows: false, ..sphere(DVec3::new(0.8, 1.6, -6.5), 0.4, dull) });
    s.spheres.push(sphere(DVec3::new(-0.9, 1.2, -4.0), 0.35, mirror_ish));
    s.triangles.extend(rectangle(
        DVec3::new(-3.0, 2.5, -7.0),
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 1.5),
        dull,
    ));
    let mut rng = Rng(41);
    let (verts, faces) = jittered_icosphere(1, &mut rng);
    let verts: Vec<DVec3> = verts.iter().map(|&v| DVec3::new(1.8, -0.4, -7.0) + 0.6 * v).collect();
    s.triangles.extend(mesh_triangles(&verts, &faces, mesh));
    s.lights.push(point_light(DVec3::new(0.0, 6.0, -3.0), DVec3::splat(3.0), true));
    s.lights.push(point_light(DVec3::new(-4.0, 3.0, 0.0), DVec3::new(1.0, 0.8, 0.6), true));
    s.lights.push(point_light(DVec3::new(3.0, 2.0, -2.0), DVec3::splat(1.5), false));
    s.lights.push(Light {
        kind: LightKind::Directional { direction: DVec3::new(1.0, 2.0, 1.0).normalize() },
        radiance: DVec3::splat(0.8),
        shadows: true,
    });
    s
}

/// Hits of rays from the eye across the view and from above onto the ground and the objects'
/// tops; each with wo and n as `trace` makes them.
fn shade_hits(scene: &Scene) -> Vec<(cpu::Hit, DVec3, DVec3)> {
    let mut rng = Rng(42);
    let mut hits = Vec::new();
    for i in 0..5_000 {
        let ray = if i % 4 == 3 {
            let o = DVec3::new(0.0, 4.0, 0.0);
            let target = DVec3::new(rng.range(-3.5, 3.5), -1.0, rng.range(-8.0, -3.0));
            Ray { o, d: (target - o).normalize() }
        } else {
            Ray { o: DVec3::ZERO, d: DVec3::new(rng.range(-0.7, 0.7), rng.range(-0.5, 0.6), -1.0).normalize() }
        };
        // Near enough that the shader's offsets stay well inside SHADOW_BAND (asserted).
        if let Some(h) = closest_hit(scene, &ray).filter(|h| h.p.abs().max_element() < 12.0) {
            let wo = -ray.d;
            let n = if h.ns.dot(wo) < 0.0 { -h.ns } else { h.ns };
            hits.push((h, wo, n));
        }
    }
    hits
}

/// The hit record the kernel would hold: f32 positions and normals, and an error bound at least
/// the one `hit_record` computes for this scene's primitives (ERR_K EPS times the magnitudes of
/// the primitive's data, which here are at most 3 |p| + 3).
fn gpu_err(p: DVec3) -> f32 {
    (64.0 * f32::EPSILON as f64 / 2.0 * (3.0 * p.abs().max_element() + 3.0)) as f32
}

fn shade_case(h: &cpu::Hit, wo: DVec3, n: DVec3) -> ShadeCase {
    ShadeCase {
        p: f3(h.p),
        err: gpu_err(h.p),
        ng: f3(h.ng),
        material: h.material,
        ns: f3(h.ns),
        t: h.t as f32,
        wo: f3(wo),
        _pad0: 0,
        n: f3(n),
        _pad1: 0,
    }
}

/// Whether the twin's shadow ray toward `light` is blocked, when that holds for every origin
/// within `SHADOW_BAND` along the surface and away from it; None (undecided) otherwise.
fn shadow_decided(scene: &Scene, h: &cpu::Hit, light: &Light, wi: DVec3) -> Option<bool> {
    let blocked = |o: DVec3, d: DVec3| {
        let (d, t_max) = match light.kind {
            LightKind::Point { position } => ((position - o).normalize(), (position - o).length()),
            LightKind::Directional { .. } => (d, T_MAX),
        };
        occluded(scene, &Ray { o, d }, t_max)
    };
    // Exactly as cpu::shade::direct casts it.
    let o = spawn_origin(RayOffset::ErrorBound, h, wi);
    let t_max = match light.kind {
        LightKind::Point { position } => (position - o).length(),
        LightKind::Directional { .. } => T_MAX,
    };
    let base = occluded(scene, &Ray { o, d: wi }, t_max);
    let side = if h.ng.dot(wi) < 0.0 { -h.ng } else { h.ng };
    let t1 = h.ng.any_orthonormal_vector();
    let t2 = h.ng.cross(t1);
    for m in [t1, -t1, t2, -t2, side] {
        if blocked(o + SHADOW_BAND * m, wi) != base {
            return None;
        }
    }
    Some(base)
}

/// What `direct` must give for one hit, by the bounds, following shade.wgsl's `light_term`:
/// wi = normalize(position - p) (or the light's direction), n.wi, the shadow test, then
/// f = diffuse + specular pow(r.wo, exp) with r = -wi + 2 (n.wi) n, and f * radiance * n.wi,
/// summed after the ambient term in light order. The kernel's inputs are the twin's f64 values
/// rounded to f32 (positions, normals, wo, and the material and light products the host packs),
/// so each starts with U of itself. A light whose n.wi, r.wo or shadow decision is undecided
/// contributes "its term or zero" (`E::or_zero`), and may add a shadow ray or not.
struct ShadeExpect {
    l: V,
    shadow_rays: (u64, u64),
    undecided: Vec<&'static str>,
}

fn shade_expect(scene: &Scene, shadow_rays: bool, h: &cpu::Hit, wo: DVec3, n: DVec3) -> ShadeExpect {
    let m = &scene.materials[h.material as usize];
    let (p, nn, wwo) = (rounded3(h.p), rounded3(n), rounded3(wo));
    let mut l = rounded3(m.ka * m.cd * scene.ambient);
    let mut rays = (0, 0);
    let mut undecided = Vec::new();
    for light in &scene.lights {
        let (wi, wi_twin) = match light.kind {
            LightKind::Point { position } => (normalize(vsub(rounded3(position), p)), (position - h.p).normalize()),
            LightKind::Directional { direction } => (rounded3(direction), direction),
        };
        let ndotwi = dot(nn, wi);
        let facing = gt(ndotwi, ZERO);
        let casts = light.shadows && shadow_rays;
        let blocked = match (facing, casts) {
            (_, false) | (Some(false), _) => Some(false),
            _ => shadow_decided(scene, h, light, wi_twin),
        };
        if casts {
            match facing {
                Some(true) => rays = (rays.0 + 1, rays.1 + 1),
                None => rays.1 += 1,
                Some(false) => {}
            }
        }
        let lit = and(facing, blocked.map(|b| !b));
        if lit == Some(false) {
            continue;
        }
        let mut f = rounded3(m.kd * m.cd * std::f64::consts::FRAC_1_PI);
        if m.ks > 0.0 {
            let r = vadd(vneg(wi), vscale(ndotwi.twice(), nn));
            let rdotwo = dot(r, wwo);
            let on = gt(rdotwo, ZERO);
            if on != Some(false) {
                let spec = pow(rdotwo.max(ZERO), E::rounded(m.exp));
                let term = vscale(spec, rounded3(m.ks * m.cs));
                let term = if on.is_none() {
                    undecided.push("specular edge");
                    term.map(E::or_zero)
                } else {
                    term
                };
                f = vadd(f, term);
            }
        }
        let mut term = [0, 1, 2].map(|i| f[i].mul(E::rounded(light.radiance[i])).mul(ndotwi));
        if lit.is_none() {
            undecided.push(if facing.is_none() { "grazing light" } else { "shadow edge" });
            term = term.map(E::or_zero);
        }
        l = vadd(l, term);
    }
    ShadeExpect { l, shadow_rays: rays, undecided }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct ShadeOut {
    l: [f32; 3],
    shadow_rays: u32,
}

/// How close to its bound the largest error must come where the lights are decided: 0.797 today
/// (seeded cases, so exact); bounds 10 times wider give 0.080 and fail (the negative control).
/// The shadow decisions' undecided band is `SHADOW_BAND`, not the bounds, so a cap on undecided
/// hits would not notice a wider bound here.
const MIN_WORST: f64 = 0.25;

fn check_direct(scene: &Scene, hits: &[(cpu::Hit, DVec3, DVec3)], out: &[ShadeOut]) -> Result<String, String> {
    let shadow_rays = scene.has_shadow_casters();
    let mut undecided = std::collections::BTreeMap::<&str, usize>::new();
    let (mut worst, mut flipped) = (0.0f64, 0);
    for (k, ((h, wo, n), o)) in hits.iter().zip(out).enumerate() {
        let m = &scene.materials[h.material as usize];
        let mut counts = whitted::stats::RayCounts::default();
        let twin = whitted::cpu::shade::direct(scene, shadow_rays, h, m, *wo, *n, &mut counts);
        let x = shade_expect(scene, shadow_rays, h, *wo, *n);
        for u in &x.undecided {
            *undecided.entry(u).or_default() += 1;
        }
        let gpu = DVec3::new(o.l[0] as f64, o.l[1] as f64, o.l[2] as f64);
        let (err, bound) = ((gpu - twin).abs(), bounds(x.l));
        let what = || {
            format!(
                "hit {k} at {:?} (material {}, n {n:?}, wo {wo:?}): shader {gpu:?}, twin {twin:?}, |error| {err:?}, \
                 bound {bound:?}, undecided {:?}",
                h.p, h.material, x.undecided
            )
        };
        if err.cmpgt(bound).any() {
            return Err(format!("the direct term is off: {}", what()));
        }
        if (values(x.l) - twin).abs().cmpgt(bound).any() {
            return Err(format!("the twin disagrees with the bound analysis ({:?}): {}", values(x.l), what()));
        }
        if !(x.shadow_rays.0..=x.shadow_rays.1).contains(&counts.shadow) {
            return Err(format!(
                "the twin cast {} shadow rays, expected {:?}: {}",
                counts.shadow,
                x.shadow_rays,
                what()
            ));
        }
        let cast = o.shadow_rays as u64;
        if !(x.shadow_rays.0..=x.shadow_rays.1).contains(&cast) {
            return Err(format!("the shader cast {cast} shadow rays, the twin {}: {}", counts.shadow, what()));
        }
        if err.cmpgt(DVec3::splat(1e-4) * twin.abs().max(DVec3::splat(1e-3))).any() {
            flipped += 1;
        }
        for i in 0..3 {
            if !x.undecided.is_empty() {
                continue;
            }
            if bound[i] > 0.0 {
                worst = worst.max(err[i] / bound[i]);
            }
        }
    }
    let summary = format!(
        "{} hits within bounds; undecided: {undecided:?} (of those hits, {flipped} differ by over 1e-4 relative); \
         worst |error| / bound where decided {worst:.3}",
        hits.len()
    );
    // A bound that grew wider would test less: the largest error seen where decided must come
    // within MIN_WORST of its bound.
    if worst < MIN_WORST {
        return Err(format!(
            "the bound is loose: the worst |error| / bound {worst:.3} is under {MIN_WORST}: {summary}"
        ));
    }
    Ok(summary)
}

/// The scene as the kernel binds it (scene.wgsl), with `materials` in place of the packed
/// ones, and the harness's cases and output.
fn shade_bindings<'a>(
    packed: &'a whitted::gpu::pack::Packed,
    bvh: &'a [u8],
    materials: &'a [u8],
    cases: &'a [u8],
    out: &'a [u8],
) -> [(u32, Data<'a>); 14] {
    [
        (0, Data::Uniform(bytemuck::bytes_of(&packed.settings))),
        (1, Data::Read(bytemuck::cast_slice(&packed.spheres))),
        (2, Data::Read(bytemuck::cast_slice(&packed.planes))),
        (3, Data::Read(bytemuck::cast_slice(&packed.triangles))),
        (4, Data::Read(bytemuck::cast_slice(&packed.tri_normals))),
        (5, Data::Read(materials)),
        (6, Data::Read(bytemuck::cast_slice(&packed.lights))),
        (9, Data::Read(bvh)),
        (10, Data::Uniform(bytemuck::bytes_of(packed.small.as_ref()))),
        (13, Data::Read(bytemuck::cast_slice(&packed.quadrics))),
        (15, Data::UnreadTexels),
        (16, Data::UnreadTexels),
        (20, Data::Read(cases)),
        (21, Data::ReadWrite(out)),
    ]
}

/// `direct` (and `light_term`) of shade.wgsl against `cpu::shade::direct`, one hit record at a
/// time, with the scene bound as the kernel binds it, and the shadow rays each casts.
///
/// Bound: `shade_expect`, carrying the inputs' f32 rounding and each operation through `E`. pow
/// is the loosest part: WGSL lets log2 be off by 2^-21 absolute near 1, so a specular term of
/// exponent e may be off by e 2^-21 ln 2 relative (3e-5 at e = 100) plus exp2's ULPs; diffuse
/// terms are good to some 30 U.
///
/// Band: a light's term may be present on one side and not the other only where n.wi or r.wo is
/// within its bound of zero, or the twin's shadow decision changes within `SHADOW_BAND` of its
/// origin.
#[test]
fn direct_and_light_term_against_cpu_direct() {
    if common::gpu().is_none() {
        return;
    }
    let scene = shade_scene();
    let hits = shade_hits(&scene);
    assert!(hits.len() > 2500, "{} hits", hits.len());
    let max_offset = hits.iter().map(|(h, _, _)| 3f64.sqrt() * gpu_err(h.p) as f64).fold(0.0, f64::max);
    assert!(
        max_offset * 3.0 <= SHADOW_BAND,
        "the shader's shadow-ray offset {max_offset:e} is not well inside the band"
    );
    // The inputs cover what they should: lit and shadowed terms, and speculars.
    let (mut lit, mut shadowed) = (0, 0);
    for (h, wo, _) in &hits {
        for light in scene.lights.iter().filter(|l| l.shadows) {
            let wi = match light.kind {
                LightKind::Point { position } => (position - h.p).normalize(),
                LightKind::Directional { direction } => direction,
            };
            if h.ng.dot(wi) * h.ng.dot(*wo) > 0.0 {
                match shadow_decided(&scene, h, light, wi) {
                    Some(true) => shadowed += 1,
                    Some(false) => lit += 1,
                    None => {}
                }
            }
        }
    }
    assert!(lit > 1000 && shadowed > 300, "{lit} lit and {shadowed} shadowed light-hit pairs");

    let cases: Vec<ShadeCase> = hits.iter().map(|(h, wo, n)| shade_case(h, *wo, *n)).collect();
    let packed = whitted::gpu::pack::pack(&scene);
    let bvh = packed.bvh_bytes();
    assert_eq!(scene.camera.eye, DVec3::ZERO);
    let source = module(&["shade.wgsl"], SHADE);
    let out = vec![0u8; cases.len() * std::mem::size_of::<ShadeOut>()];
    let materials: &[u8] = bytemuck::cast_slice(&packed.materials);
    let kernel = Kernel::new(
        &source,
        "twin_direct",
        &[],
        &shade_bindings(&packed, &bvh, materials, bytemuck::cast_slice(&cases), &out),
    );
    let gpu = |materials: &[u8], cases: &[ShadeCase]| {
        let bindings = shade_bindings(&packed, &bvh, materials, bytemuck::cast_slice(cases), &out);
        bytemuck::pod_collect_to_vec::<u8, ShadeOut>(&kernel.dispatch(&bindings, cases.len())[0])
    };
    match check_direct(&scene, &hits, &gpu(materials, &cases)) {
        Ok(summary) => eprintln!("direct/light_term: {summary} ({lit} lit, {shadowed} shadowed pairs)"),
        Err(e) => panic!("direct/light_term (shaders/shade.wgsl) drifted from cpu::shade::direct: {e}"),
    }
    // Negative controls, altered inputs on the same kernel (building it again would cost more
    // than the rest of the twins tests): every diffuse coefficient 1e-4 too large (the value
    // comparison), and hit records without an error bound, so that shadow rays start at the
    // hit point itself and their self-hits shadow lit points far outside the band (the shadow
    // decisions).
    let mut brighter = packed.materials.clone();
    for m in &mut brighter {
        m.diffuse = m.diffuse.map(|c| c * 1.0001);
    }
    let out = gpu(materials, &cases);
    match crate::twins::bounds::widened(10.0, || check_direct(&scene, &hits, &out)) {
        Err(e) if e.contains("the bound is loose") => {}
        other => panic!("negative control: bounds 10x wider passed as tight: {other:?}"),
    }
    let out = gpu(bytemuck::cast_slice(&brighter), &cases);
    must_fail(check_direct(&scene, &hits, &out), "every diffuse coefficient 1e-4 too large");
    let no_offset: Vec<ShadeCase> = cases.iter().map(|c| ShadeCase { err: 0.0, ..*c }).collect();
    let out = gpu(materials, &no_offset);
    must_fail(check_direct(&scene, &hits, &out), "hit records with err = 0: shadow rays without an offset");
}
