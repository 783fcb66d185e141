//! Certified bail-out: a path stops reflecting where the most its remaining bounces could still
//! add to the pixel is below `render.bailout`, so every pixel stays within that much of the exact
//! render at the same `max_depth`, by construction.
//!
//! The bound. A ray that may still reflect `k` more times returns at most `R(k)` per channel:
//! - a miss returns the background;
//! - an emissive hit returns its emission;
//! - any other hit returns its direct term plus `kr cr` times what its reflection returns. The
//!   direct term is at most `D_m = ka cd La + sum over lights of (kd cd / pi + ks cs) Ls`: every
//!   light unshadowed at `n.wi = 1` with its highlight at its peak (`r.wo = 1`), which is the
//!   book's shading with every cosine at its largest.
//!
//! so `R(0) = max(bg, E_m, D_m)` and `R(k) = max(bg, E_m, D_m + kr_m cr_m R(k - 1))`, the maxima
//! over the materials some object uses, per channel. This is tighter than the issue's
//! `B * sum kr_max^k` (the largest single return times a geometric series), which it never
//! exceeds: the material with the brightest direct term is seldom the most reflective one.
//!
//! The rule. At a reflective hit at depth `d < D`, the reflected ray would carry the throughput
//! `T' = T kr cr` and could still reflect `D - d - 1` times, so it adds at most
//! `T' R(D - d - 1)`. When that is below `eps` in every channel, the path stops there instead.
//! A sample's skipped radiance is then below `eps`, and so is the mean of a pixel's samples.
//!
//! Rounding. The kernel runs the rule in f32: its throughput is a product of up to 1000 rounded
//! factors (relative error below 1000 * 2^-24 ~ 6e-5), its material and light values are f32
//! roundings of the f64 products, and in f32 `r.wo` can exceed 1 by a few ulps, which a highlight
//! raises to the power `exp`. The table therefore carries `SLACK` on top of `R` and each
//! highlight term a factor `(1 + 2^-21)^exp`, and the kernel's copy is rounded up to f32. The CPU
//! reference applies the same table in f64, so both back ends run one rule. What remains
//! uncounted is the rounding of the pixel sum itself: adding the skipped terms in f32 moves a
//! pixel by at most twice their sum and in practice by their sum and an ulp of the pixel
//! (tests/suite/bailout.rs allows that ulp).

use glam::DVec3;

use crate::scene::{MaterialKind, Scene};

/// Relative slack on every bound, for the kernel's f32 throughput and material values (above).
pub const SLACK: f64 = 1.0 / 1024.0;

/// The least light a path cut by `max_depth` must still be able to add to count as cut
/// (`RayCounts::cut`): 2^-100, about 8e-31 in linear radiance, some 28 orders of magnitude below
/// one display step, so a path under it adds nothing any output shows. Not 0, because a long
/// path's f32 throughput underflows to 0 (0.5^150 is below f32's least subnormal) where the CPU
/// reference's f64 one does not: above 2^-100 both back ends' throughputs are normal numbers
/// within 1000 roundings (6e-5 relative) of each other, so they count the same paths unless one
/// lands within that of the threshold.
pub const MIN_LIGHT: f64 = 7.888609052210118e-31;

/// Whether a path cut by the depth limit, whose reflection would carry throughput `next`,
/// could still add light (`RayCounts::cut`), under the bound `b`.
pub fn cut_could_add_light(b: &Bailout, next: DVec3) -> bool {
    (next * b.remaining[0]).max_element() >= MIN_LIGHT
}

/// The bail-out of one render: its threshold and the bound table the rule reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Bailout {
    /// The threshold in linear radiance; 0 turns the rule off (no path ever stops early, so the
    /// render is the exact one).
    pub eps: f64,
    /// `remaining[k]`: the most radiance, per channel, that a ray which may still reflect `k`
    /// more times can return (`R(k)` above, with `SLACK`); `max_depth + 1` entries.
    pub remaining: Vec<DVec3>,
    /// Whether the branches of a sample's tree share `eps` (`skips`); only the CPU's negative
    /// control (`Bailout::unshared`) turns it off.
    pub shared: bool,
}

impl Bailout {
    /// The scene's bail-out: `render.bailout` and the bound of the module docs.
    pub fn of(scene: &Scene) -> Bailout {
        Bailout { eps: effective_eps(scene), remaining: remaining_bounds(scene), shared: true }
    }

    /// A rule without the geometric series: it bounds what the reflected ray adds by the most a
    /// single hit returns (`T' * B`), as if no bounce followed it. Wrong wherever mirrors face
    /// each other; tests/suite/bailout.rs uses it as the negative control that shows the series is
    /// needed.
    pub fn without_series(scene: &Scene) -> Bailout {
        let one_hit = one_hit_bound(scene);
        let depth = scene.render.max_depth as usize;
        Bailout { eps: scene.render.bailout, remaining: vec![one_hit; depth + 1], shared: true }
    }

    /// The rule with each branch given the whole of `eps`, as if no other branch of its
    /// sample had skipped any: wrong wherever a tree skips more than one branch.
    /// tests/suite/bailout.rs uses it (on the CPU) as the negative control that shows the budget
    /// must be shared.
    pub fn unshared(scene: &Scene) -> Bailout {
        Bailout { shared: false, ..Bailout::of(scene) }
    }

    /// Whether a path stops instead of spawning a reflected ray with throughput `t` that could
    /// still reflect `k` more times.
    pub fn stops(&self, t: DVec3, k: u32) -> bool {
        (t * self.remaining[k as usize]).max_element() < self.eps
    }

    /// The rule where paths split: whether a branch with throughput `t` that could still
    /// reflect `k` more times is not traced, because the most it adds fits in what is left of
    /// `eps` after the branches the sample has already skipped (`spent`), which it then adds
    /// to `spent`. A sample's tree so skips less than `eps` in all; on a path that never splits
    /// (`spent` 0 at its one stop) it is `stops`. GPU twin: `skips_branch` in
    /// shaders/shade.wgsl, asked in the same order (the followed branch, then the other).
    pub fn skips(&self, t: DVec3, k: u32, spent: &mut f64) -> bool {
        let most = (t * self.remaining[k as usize]).max_element();
        let left = if self.shared { self.eps - *spent } else { self.eps };
        if most < left {
            *spent += most;
            return true;
        }
        false
    }

    /// The most a path can reflect before the rule stops it, whatever it hits: the first depth
    /// at which even the most reflective material's throughput (`kr_max^d` per channel) is
    /// stopped. `None` when the rule is off, or no path is certain to stop before `max_depth`
    /// (for instance with a `kr cr = 1` mirror).
    pub fn latest_stop(&self, scene: &Scene) -> Option<u32> {
        if self.eps <= 0.0 {
            return None;
        }
        let kr_max = in_use(scene).filter(|m| m.is_reflective()).map(|m| m.kr * m.cr).fold(DVec3::ZERO, DVec3::max);
        let depth = scene.render.max_depth;
        let mut t = DVec3::ONE;
        (0..depth).find(|&d| {
            t *= kr_max;
            self.stops(t, depth - d - 1)
        })
    }
}

/// The threshold the scene's renders apply: `render.bailout`. Where paths split (a
/// transmitting material), the branches a sample's tree skips share it (`Bailout::skips`).
pub fn effective_eps(scene: &Scene) -> f64 {
    scene.render.bailout
}

/// Whether the rule can stop any path of `scene` at all. Not when every mirror in use reflects
/// fully (`kr cr >= 1` in every channel, as the book's four orbs do) and a single hit can
/// return `bailout` or more: a path's throughput then never falls below 1, the bound never below
/// `R(0)`, and the kernel can leave the rule out (`Features::bailout`).
pub fn may_stop_a_path(scene: &Scene) -> bool {
    let eps = effective_eps(scene);
    if eps <= 0.0 {
        return false;
    }
    let lossless = in_use(scene).filter(|m| m.is_reflective()).all(|m| (m.kr * m.cr).min_element() >= 1.0);
    // A transmitting hit's children carry less than it (kt / eta^2, kr, F) on one side or the other.
    scene.has_transmission() || !(lossless && one_hit_bound(scene).max_element() >= eps)
}

/// The materials that some object uses.
fn in_use(scene: &Scene) -> impl Iterator<Item = &crate::scene::Material> {
    scene.materials.iter().zip(scene.materials_in_use()).filter(|(_, u)| *u).map(|(m, _)| m)
}

/// Per material in use: the most a hit on it returns without reflection (`D_m`, or the emission),
/// and what its children carry in all (`Material::branch_weight`: `kr cr` for a mirror, zero for
/// a material that neither reflects nor transmits).
pub fn direct_bounds(scene: &Scene) -> Vec<(DVec3, DVec3)> {
    let light_sum: DVec3 = scene.lights.iter().map(|l| l.radiance).sum();
    in_use(scene)
        .map(|m| match m.kind {
            MaterialKind::Emissive => (m.emission, DVec3::ZERO),
            _ => {
                let mut f = m.kd * m.cd * std::f64::consts::FRAC_1_PI;
                if m.ks > 0.0 {
                    // In f32, r.wo may exceed 1 by a few ulps (module docs).
                    f += m.ks * m.cs * (1.0 + 2f64.powi(-21)).powf(m.exp);
                }
                let direct = m.ka * m.cd * scene.ambient + f * light_sum;
                // A transparent hit's children together: `Material::branch_weight`.
                (direct, m.branch_weight())
            }
        })
        .collect()
}

/// `R(0)`, with `SLACK`: the most a single hit or the background returns, without building the
/// whole table (the kernel's specialisation asks for it on every render).
pub fn one_hit_bound(scene: &Scene) -> DVec3 {
    let most = direct_bounds(scene).into_iter().fold(scene.render.background, |r, (direct, _)| r.max(direct));
    most * (1.0 + SLACK)
}

/// `R(k)` for `k = 0..=max_depth`, per channel, with `SLACK` (module docs).
pub fn remaining_bounds(scene: &Scene) -> Vec<DVec3> {
    let terms = direct_bounds(scene);
    let mut r = Vec::with_capacity(scene.render.max_depth as usize + 1);
    let mut prev = DVec3::ZERO;
    for k in 0..=scene.render.max_depth {
        let mut next = scene.render.background;
        for (direct, reflect) in &terms {
            let more = if k > 0 { *reflect * prev } else { DVec3::ZERO };
            next = next.max(*direct + more);
        }
        r.push(next);
        prev = next;
    }
    r.into_iter().map(|v| v * (1.0 + SLACK)).collect()
}

/// The table as the kernel reads it (`BailoutTable` in shaders/pack.wgsl): `remaining` rounded up
/// to f32, one vec4 per entry, padded with the last entry to `len` entries.
pub fn kernel_table(b: &Bailout, len: usize) -> Vec<[f32; 4]> {
    let up = |x: f64| {
        let f = x as f32;
        if (f as f64) < x { f.next_up() } else { f }
    };
    let last = *b.remaining.last().expect("max_depth + 1 >= 1 entries");
    (0..len)
        .map(|k| {
            let v = b.remaining.get(k).copied().unwrap_or(last);
            [up(v.x), up(v.y), up(v.z), 0.0]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Light, LightKind, Material, Plane};

    /// Two facing mirrors (ka cd La = `local`, kr = `kr`, cr = 1), a black background, no
    /// lights: every ray bounces between them, so a ray with `k` reflections left returns
    /// exactly `local * (1 + kr + ... + kr^k)`, and the bound must be that.
    fn mirrors(local: f64, kr: f64, depth: u32) -> Scene {
        let mut s = crate::scene::load_str(
            "[camera]\neye = [0, 0, 0]\nlook_at = [0, 0, -1]\nfov = 40\n",
            std::path::Path::new("t"),
        )
        .unwrap();
        s.render.max_depth = depth;
        s.ambient = DVec3::ONE;
        let mut m = Material::unlit(MaterialKind::Reflective);
        (m.ka, m.cd, m.kr) = (1.0, DVec3::splat(local), kr);
        s.materials = vec![m];
        let plane =
            |z: f64, n: DVec3| Plane { point: DVec3::new(0.0, 0.0, z), normal: n, material: 0, casts_shadows: true };
        s.planes = vec![plane(-1.0, DVec3::Z), plane(1.0, -DVec3::Z)];
        s
    }

    #[test]
    fn facing_mirrors_are_bounded_by_their_geometric_series_exactly() {
        let s = mirrors(0.25, 0.9, 40);
        let r = remaining_bounds(&s);
        assert_eq!(r.len(), 41);
        assert_eq!(one_hit_bound(&s), r[0]);
        for (k, v) in r.iter().enumerate() {
            let exact = 0.25 * (1.0 - 0.9f64.powi(k as i32 + 1)) / (1.0 - 0.9) * (1.0 + SLACK);
            assert!((v.x - exact).abs() <= 1e-12 * exact, "k = {k}: {} vs {exact}", v.x);
        }
    }

    #[test]
    fn the_rule_stops_where_the_series_falls_below_eps_and_not_before() {
        let mut s = mirrors(0.25, 0.9, 1000);
        s.render.bailout = 1.0 / 255.0;
        let b = Bailout::of(&s);
        // After d + 1 reflections T = 0.9^(d+1); the rest adds at most 0.25 * 10 (1 - 0.9^k) T.
        let d = b.latest_stop(&s).unwrap();
        let tail = |d: u32| 0.9f64.powi(d as i32 + 1) * 2.5 * (1.0 + SLACK);
        assert!(tail(d) < s.render.bailout && tail(d - 1) >= s.render.bailout * 0.999, "stopped at {d}");
        // Off at eps = 0, and for a lossless mirror.
        assert!(may_stop_a_path(&s));
        s.render.bailout = 0.0;
        assert_eq!(Bailout::of(&s).latest_stop(&s), None);
        assert!(!Bailout::of(&s).stops(DVec3::splat(1e-30), 0));
        assert!(!may_stop_a_path(&s));
        let mut lossless = mirrors(0.25, 1.0, 1000);
        lossless.render.bailout = 1.0 / 255.0;
        assert_eq!(Bailout::of(&lossless).latest_stop(&lossless), None);
        assert!(!may_stop_a_path(&lossless), "kr = 1 keeps every throughput at 1");
        // ... unless one hit returns less than the threshold: then the last bounce, whose ray
        // returns at most 0.25 (one hit, no reflection left), is stopped.
        lossless.render.bailout = 0.3;
        assert!(may_stop_a_path(&lossless));
        assert_eq!(Bailout::of(&lossless).latest_stop(&lossless), Some(999));
    }

    #[test]
    fn each_term_of_a_hit_is_in_the_bound() {
        let mut s = mirrors(0.0, 0.5, 2);
        s.render.background = DVec3::new(0.1, 0.0, 0.0);
        let mut m = Material::unlit(MaterialKind::Phong);
        (m.ka, m.kd, m.cd, m.ks, m.cs, m.exp) = (0.5, 0.6, DVec3::ONE, 0.2, DVec3::new(0.0, 1.0, 0.0), 10.0);
        s.materials.push(m);
        s.planes[1].material = 1;
        s.lights = vec![Light {
            kind: LightKind::Directional { direction: DVec3::Y },
            radiance: DVec3::splat(2.0),
            shadows: true,
        }];
        let r = remaining_bounds(&s);
        let pi = std::f64::consts::PI;
        let phong = DVec3::new(0.5 + 2.0 * 0.6 / pi, 0.5 + 2.0 * (0.6 / pi + 0.2), 0.5 + 2.0 * 0.6 / pi);
        let rel = |a: DVec3, b: DVec3| ((a - b).abs() / b.max(DVec3::splat(1e-30))).max_element();
        // The Phong plane dominates at k = 0 in every channel but none in the mirror, whose
        // direct term is zero: the mirror's return is 0.5 * the Phong return at k = 1.
        assert!(rel(r[0], phong * (1.0 + SLACK)) < 1e-5, "{:?}", r[0]);
        assert!(rel(r[1], phong.max(0.5 * phong) * (1.0 + SLACK)) < 1e-5);
        // A material no object uses does not count.
        let mut bright = Material::unlit(MaterialKind::Emissive);
        bright.emission = DVec3::splat(100.0);
        s.materials.push(bright);
        assert_eq!(remaining_bounds(&s), r);
        // An emissive object does.
        s.spheres.push(crate::scene::Sphere { center: DVec3::ZERO, radius: 0.1, material: 2, casts_shadows: true });
        assert!(remaining_bounds(&s)[0].min_element() >= 100.0);
    }

    #[test]
    fn the_kernel_table_rounds_up_and_pads() {
        let mut s = mirrors(0.1, 0.3, 3);
        s.render.bailout = 0.01;
        let b = Bailout::of(&s);
        let t = kernel_table(&b, 8);
        assert_eq!(t.len(), 8);
        for (k, e) in t.iter().enumerate() {
            let want = b.remaining[k.min(3)];
            assert!(e[0] as f64 >= want.x && (e[0] as f64) < want.x * (1.0 + 1e-6), "{k}");
        }
    }
}
