//! The recursive Whitted tracer, exactly as the book writes it (`Whitted::trace_ray` and the
//! materials' `shade`), in f64. The kernel's iterative form must sum the same terms.

use std::f64::consts::FRAC_1_PI;

use glam::DVec3;

use super::intersect::{Hit, T_MAX, spawn_origin};
use super::scene::{closest_hit, occluded};
use super::transmit::{absorbed, split};
use crate::bailout::Bailout;
use crate::camera::Ray;
use crate::scene::{Light, LightKind, Material, MaterialKind, Rgb, Scene};
use crate::stats::RayCounts;

/// `Whitted::trace_ray` from `depth` with throughput 1: black beyond max_depth, background on a
/// miss, else the hit's shade. Builds the scene's `Tracer` for one ray; renders build it once.
pub fn trace_ray(scene: &Scene, ray: &Ray, depth: u32, counts: &mut RayCounts) -> Rgb {
    Tracer::new(scene).trace(ray, depth, DVec3::ONE, counts)
}

/// What stays fixed over a render: the scene, whether shadow-casting lights cast shadow rays
/// (only where some object could block one: the counting rule in `crate::stats`), and the
/// certified bail-out rule (`crate::bailout`).
pub struct Tracer<'a> {
    scene: &'a Scene,
    shadow_rays: bool,
    bailout: Bailout,
}

impl<'a> Tracer<'a> {
    /// The tracer of `scene` under its own bail-out.
    pub fn new(scene: &'a Scene) -> Tracer<'a> {
        Tracer::with_bailout(scene, Bailout::of(scene))
    }

    /// The tracer of `scene` under the bail-out rule `bailout` (tests give a wrong one).
    pub fn with_bailout(scene: &'a Scene, bailout: Bailout) -> Tracer<'a> {
        Tracer { scene, shadow_rays: scene.has_shadow_casters(), bailout }
    }

    /// The radiance along `ray` at `depth`, for a path whose throughput so far is `throughput`
    /// (the product of the `kr cr` it reflected off; only the bail-out reads it).
    /// One sample's tree shares one bail-out budget (`Bailout::skips`), which starts here.
    pub fn trace(&self, ray: &Ray, depth: u32, throughput: Rgb, counts: &mut RayCounts) -> Rgb {
        let mut spent = 0.0;
        self.trace_through(ray, depth, throughput, DVec3::ONE, &mut spent, counts)
    }

    /// `trace` for a ray that a Dielectric sent into a medium of filter colour `cf`: what it
    /// returns is scaled by `cf^t` for the distance `t` to its hit (`transmit::absorbed`; the
    /// book's `cf.powc(t)` after `trace_ray(ray, t, depth)`), and so is the throughput its hit
    /// sees. White (every other ray) changes nothing. `spent` is what the bail-out has skipped
    /// of this sample's tree so far.
    fn trace_through(
        &self,
        ray: &Ray,
        depth: u32,
        throughput: Rgb,
        cf: Rgb,
        spent: &mut f64,
        counts: &mut RayCounts,
    ) -> Rgb {
        let scene = self.scene;
        if depth > scene.render.max_depth {
            return DVec3::ZERO;
        }
        counts.deepest = counts.deepest.max(depth as u64);
        match closest_hit(scene, ray) {
            None => absorbed(cf, f64::INFINITY) * scene.render.background,
            Some(hit) => {
                if depth == 0 {
                    counts.eye_hits += 1;
                }
                let a = absorbed(cf, hit.t);
                a * self.shade(ray, &hit, depth, throughput * a, spent, counts)
            }
        }
    }

    fn shade(&self, ray: &Ray, hit: &Hit, depth: u32, throughput: Rgb, spent: &mut f64, counts: &mut RayCounts) -> Rgb {
        let scene = self.scene;
        let m = &scene.materials[hit.material as usize];
        if m.kind == MaterialKind::Emissive {
            return m.emission;
        }
        let wo = -ray.d;
        let n = facing(hit.ns, wo);

        let mut l = direct(scene, self.shadow_rays, hit, m, wo, n, counts);

        if m.transmits() {
            return l + self.transmit(hit, m, wo, n, depth, throughput, spent, counts);
        }

        // Reflective: perfect mirror, fr = kr cr / (n.wi) times (n.wi).
        if reflects_at(m, depth, scene.render.max_depth) {
            let max_depth = scene.render.max_depth;
            let next = throughput * m.kr * m.cr;
            // GPU twin: `bails_out` in shaders/shade.wgsl (`skips_branch` where paths split), on
            // the same table. On a path that never splits `spent` is 0 here, and this is
            // `Bailout::stops`.
            if self.bailout.skips(next, max_depth - depth - 1, spent) {
                counts.bailouts += 1;
                counts.bounces_saved += (max_depth - depth) as u64;
                return l;
            }
            counts.reflected += 1;
            let reflected = mirror_ray(scene, hit, wo, n);
            l += m.kr * m.cr * self.trace_through(&reflected, depth + 1, next, DVec3::ONE, spent, counts);
        } else if m.is_reflective() {
            // A mirror at the depth limit: the path is cut, and counted where what it would
            // have reflected could still add light. GPU twin: `trace` in shaders/shade.wgsl (the
            // same test).
            let next = throughput * m.kr * m.cr;
            if crate::bailout::cut_could_add_light(&self.bailout, next) {
                counts.cut += 1;
            }
        }
        l
    }
}

impl Tracer<'_> {
    /// What the book's Transparent and Dielectric add to the direct term (ch. 27-28,
    /// `Transparent::shade`, `Dielectric::shade`): at total internal reflection the whole
    /// reflected ray; otherwise the reflected ray times its weight (where that is not zero) and
    /// the transmitted one times its own (`transmit::split`), the reflected one traced first,
    /// each filtered by the side it travels on. At the depth limit neither is traced, and the
    /// path counts as cut where either could still add light. GPU twin: `trace_branching` in
    /// shaders/shade.wgsl (a stack in place of the recursion).
    #[allow(clippy::too_many_arguments)]
    fn transmit(
        &self,
        hit: &Hit,
        m: &Material,
        wo: DVec3,
        n: DVec3,
        depth: u32,
        throughput: Rgb,
        spent: &mut f64,
        counts: &mut RayCounts,
    ) -> Rgb {
        let scene = self.scene;
        let s = split(m, wo, hit.ns);
        if depth >= scene.render.max_depth {
            let most = s.kr.max(s.kt);
            if crate::bailout::cut_could_add_light(&self.bailout, throughput * most) {
                counts.cut += 1;
            }
            return DVec3::ZERO;
        }
        // The children in the kernel's order: the brighter first (the transmitted one on a tie),
        // so the bail-out's budget is spent in the same order on both back ends.
        let reflected = s.kr.max_element() > 0.0;
        let transmitted = !s.refraction.tir;
        let reflection_first = !transmitted || (reflected && s.kr.max_element() > s.kt.max_element());
        let order = if reflection_first { [true, false] } else { [false, true] };
        let k = scene.render.max_depth - depth - 1;
        let mut traced = [false; 2];
        for (i, is_reflection) in order.into_iter().enumerate() {
            let (spawns, weight) = if is_reflection { (reflected, s.kr) } else { (transmitted, s.kt) };
            if spawns && self.bailout.skips(throughput * weight, k, spent) {
                counts.bailouts += 1;
                counts.bounces_saved += (k + 1) as u64;
            } else {
                traced[i] = spawns;
            }
        }
        let mut l = DVec3::ZERO;
        for (i, is_reflection) in order.into_iter().enumerate() {
            if !traced[i] {
                continue;
            }
            if is_reflection {
                counts.reflected += 1;
                let ray = mirror_ray(scene, hit, wo, n);
                l += s.kr * self.trace_through(&ray, depth + 1, throughput * s.kr, s.cf_reflected, spent, counts);
            } else {
                counts.refracted += 1;
                let wt = s.refraction.wt;
                let ray = Ray { o: spawn_origin(scene.render.ray_offset, hit, wt), d: wt };
                l += s.kt * self.trace_through(&ray, depth + 1, throughput * s.kt, s.cf_transmitted, spent, counts);
            }
        }
        l
    }
}

/// Two-sided surfaces: the shading normal `ns` turned to face `wo`, the direction back along
/// the ray.
pub fn facing(ns: DVec3, wo: DVec3) -> DVec3 {
    if ns.dot(wo) < 0.0 { -ns } else { ns }
}

/// Whether a hit on `m` at `depth` spawns a mirror reflection.
pub fn reflects_at(m: &Material, depth: u32, max_depth: u32) -> bool {
    m.kind == MaterialKind::Reflective && depth < max_depth && m.is_reflective()
}

/// The mirror reflection of the ray that reached `hit` (`wo` back along it, `n` facing it),
/// from the scene's spawn origin.
pub fn mirror_ray(scene: &Scene, hit: &Hit, wo: DVec3, n: DVec3) -> Ray {
    let wr = -wo + 2.0 * n.dot(wo) * n;
    Ray { o: spawn_origin(scene.render.ray_offset, hit, wr), d: wr }
}

/// The unit direction from `p` toward `light`.
pub fn light_direction(light: &Light, p: DVec3) -> DVec3 {
    match light.kind {
        LightKind::Point { position } => (position - p).normalize(),
        LightKind::Directional { direction } => direction,
    }
}

/// One hit's local (direct) term: ambient plus, per light, diffuse and glossy specular, each
/// light tested for shadow (Matte / Phong `shade` in the book). `wo` points back along the ray
/// and `n` is the shading normal turned toward it. GPU twin: `direct` and `light_term` in
/// shaders/shade.wgsl (tests/suite/twins/shade.rs compares them hit by hit).
pub fn direct(
    scene: &Scene,
    shadow_rays: bool,
    hit: &Hit,
    m: &Material,
    wo: DVec3,
    n: DVec3,
    counts: &mut RayCounts,
) -> Rgb {
    let mut l = m.ka * m.cd * scene.ambient;
    for light in &scene.lights {
        let wi = light_direction(light, hit.p);
        let ndotwi = n.dot(wi);
        if ndotwi <= 0.0 {
            continue;
        }
        if light.shadows && shadow_rays {
            counts.shadow += 1;
            let o = spawn_origin(scene.render.ray_offset, hit, wi);
            let t_max = match light.kind {
                LightKind::Point { position } => (position - o).length(),
                LightKind::Directional { .. } => T_MAX,
            };
            if occluded(scene, &Ray { o, d: wi }, t_max) {
                continue;
            }
        }
        let mut f = m.kd * m.cd * FRAC_1_PI;
        if m.ks > 0.0 {
            let r = -wi + 2.0 * ndotwi * n;
            let rdotwo = r.dot(wo);
            if rdotwo > 0.0 {
                f += m.ks * m.cs * rdotwo.powf(m.exp);
            }
        }
        l += f * light.radiance * ndotwi;
    }
    l
}
