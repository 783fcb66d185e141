//! The certified bail-out (src/bailout.rs): with `render.bailout = EPS`, every pixel is within
//! EPS of the exact render at the same depth, on both back ends; the bound is close to what the
//! rule skips where mirrors face each other; and a rule without the geometric series breaks it.
//!
//! "Within EPS" allows the f32 film's own rounding on top: the skipped terms, added in f32, move a
//! pixel by their sum and an ulp or so of its value (src/bailout.rs, "Rounding"), so the bound
//! checked is EPS plus 4 ulps of the largest radiance in the image. The check is one-sided: the
//! certified render can only lack radiance, never add any.

use crate::common;

use std::path::Path;

use common::{Backend, backends, parallel_mirrors, reflective};
use glam::DVec3;
use whitted::Request;
use whitted::bailout::Bailout;
use whitted::compare::{Tolerance, compare};
use whitted::film::Film;
use whitted::scene::{self, Scene, Tonemap};
use whitted::stats::RayCounts;

const EPS: f64 = 1.0 / 255.0;

fn render_with(backend: Backend, s: &Scene, bailout: &Bailout) -> (Film, RayCounts) {
    common::render_request(backend, &Request::new(s).bailout(bailout.clone()))
}

/// How far below `exact` the certified film lies: `Ok(max)` when every pixel of `certified` is
/// within [exact - eps - slack, exact + slack], where slack is 4 ulps of the image's largest
/// radiance; else the first pixel outside. One comparator call: the expected film is `exact`
/// lowered by half the interval, the tolerance is half its width.
fn below_by(exact: &Film, certified: &Film, eps: f64) -> Result<f64, String> {
    let top = exact.pixels.iter().flatten().fold(0f32, |a, &b| a.max(b.abs()));
    let slack = 4.0 * (top.next_up() - top) as f64;
    let mid = Film {
        pixels: exact.pixels.iter().map(|p| p.map(|c| (c as f64 - eps / 2.0) as f32)).collect(),
        ..exact.clone()
    };
    // The lowered film's own f32 rounding (half an ulp of its values) is within the slack.
    let half = Tolerance { linear: Some(eps / 2.0 + slack), ..Default::default() };
    compare(&mid, certified, None, Tonemap::Clamp, &half).require_all_within()?;
    let max = exact.pixels.iter().zip(&certified.pixels).flat_map(|(e, c)| (0..3).map(move |k| (e[k] - c[k]) as f64));
    Ok(max.fold(0.0, f64::max))
}

/// Two facing kr = 0.9 mirrors whose local term is 0.25 (ambient only, black background): every
/// ray bounces forever, so a path that stops at throughput T skips exactly T * 0.25 * (1 + 0.9 +
/// ...), which is the bound itself: the rule's margin is only its SLACK and what the last
/// bounce's throughput fell below EPS by.
fn mirrors(depth: u32) -> Scene {
    let mut s = parallel_mirrors(32, 0.25, DVec3::ONE, DVec3::ONE, 0.9, depth);
    s.render.background = DVec3::ZERO;
    s
}

#[test]
fn facing_mirrors_stop_where_the_bound_says_and_lose_just_under_eps() {
    for b in backends() {
        let exact = mirrors(1000);
        let mut certified = exact.clone();
        certified.render.bailout = EPS;
        let rule = Bailout::of(&certified);
        let (e, ec) = render_with(b, &exact, &Bailout::of(&exact));
        let (c, cc) = render_with(b, &certified, &rule);
        let below = below_by(&e, &c, EPS).unwrap_or_else(|m| panic!("{}: {m}", b.name()));
        eprintln!("{}: exact {ec:?}\n  certified {cc:?}\n  max below exact {below:.3e} (EPS {EPS:.3e})", b.name());
        let pixels = (exact.render.width * exact.render.height) as u64;
        // Every path stops, each by the bounce the bound predicts for a kr = 0.9 path.
        assert_eq!(cc.bailouts, pixels, "{}", b.name());
        assert_eq!(Some(cc.deepest as u32), rule.latest_stop(&certified), "{}", b.name());
        assert_eq!(ec.deepest, 1000);
        assert!(cc.reflected * 10 < ec.reflected, "{}: {cc:?} vs {ec:?}", b.name());
        // The bound is tight here: each path lost more than 90% of EPS.
        assert!(below > 0.9 * EPS, "{}: lost only {below:e}", b.name());
    }
}

#[test]
fn without_the_geometric_series_the_rule_breaks_its_bound() {
    for b in backends() {
        let exact = mirrors(1000);
        let mut certified = exact.clone();
        certified.render.bailout = EPS;
        let (e, _) = render_with(b, &exact, &Bailout::of(&exact));
        // The right rule passes (the test above), the one-hit rule stops ~20 bounces early.
        let (wrong, counts) = render_with(b, &certified, &Bailout::without_series(&certified));
        let result = below_by(&e, &wrong, EPS);
        assert!(result.is_err(), "{}: the one-hit rule stayed within EPS ({result:?}, {counts:?})", b.name());
    }
}

/// Where paths split, the branches of one sample share the threshold. A clear slab (a
/// Transparent of ior 1 between z = 0 and z = 1, kr = kt = 0.5, no lights) in front of a white
/// background: every branch ends in the background, so each ray returns at most 1 (R(k) = 1)
/// and the exact render is 1 less what the depth limit cuts. With EPS = 0.6 the first hit's two
/// children each could add 0.5: the followed one (the transmitted, on the tie) is skipped and
/// takes 0.5 of the budget, so the other, with 0.1 left, is traced and returns 0.5:
///     certified L = 0.5,  within 0.6 of the exact render.
/// Negative control (CPU): with each branch given the whole of EPS both are skipped, L = 0, and
/// the render is 1 below the exact one.
#[test]
fn the_branches_of_a_sample_share_the_threshold() {
    use common::{camera, glass, plane, scene};
    let cam = camera(whitted::scene::Projection::Orthographic, DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y, 0.01);
    let mut exact = scene(8, 8, cam);
    exact.render.max_depth = 10;
    exact.render.background = DVec3::ONE;
    let g = exact.add_material(glass(0.5, 0.5, 1.0));
    exact.planes.push(plane(DVec3::Z, DVec3::Z, g));
    exact.planes.push(plane(DVec3::ZERO, -DVec3::Z, g));
    let mut certified = exact.clone();
    let eps = 0.6;
    certified.render.bailout = eps;
    for b in backends() {
        let (e, _) = render_with(b, &exact, &Bailout::of(&exact));
        let (c, counts) = render_with(b, &certified, &Bailout::of(&certified));
        below_by(&e, &c, eps).unwrap_or_else(|m| panic!("{}: {m}", b.name()));
        common::check_uniform(&c, DVec3::splat(0.5), b.rel_tol()).unwrap_or_else(|m| panic!("{}: {m}", b.name()));
        let pixels = 64;
        assert_eq!((counts.bailouts, counts.reflected, counts.refracted), (pixels, pixels, 0), "{}", b.name());
    }
    let (e, _) = render_with(Backend::Cpu, &exact, &Bailout::of(&exact));
    let (wrong, counts) = render_with(Backend::Cpu, &certified, &Bailout::unshared(&certified));
    common::check_uniform(&wrong, DVec3::ZERO, 1e-9).unwrap();
    assert!(below_by(&e, &wrong, eps).is_err(), "control: unshared budgets stayed within EPS ({counts:?})");
}

/// A small random scene for the property test: three to six spheres over a floor between two
/// facing mirror walls, mirrors with
/// coloured cr and kr up to 0.6, or in a third of the scenes up to 1.3 (where the bound grows
/// with depth and the rule seldom fires), Phong exponents up to 1e4, an emissive sphere, one to
/// three point lights with ls up to 3 (`radiance` up to 3), and a grey background.
fn random_scene(rng: &mut whitted::fixtures::Rng, depth: u32) -> Scene {
    let kr_max = if rng.f64() < 1.0 / 3.0 { 1.3 } else { 0.6 };
    let cam = common::pinhole_down_z(DVec3::new(0.0, 0.0, 6.0), 1.0, 0.05);
    let mut s = common::scene(24, 24, cam);
    s.ambient = DVec3::splat(rng.range(0.0, 0.5));
    s.render.background = DVec3::splat(rng.range(0.0, 0.3));
    s.render.max_depth = depth;
    let colour = |rng: &mut whitted::fixtures::Rng| DVec3::new(rng.f64(), rng.f64(), rng.f64());
    let floor = s.add_material(common::matte(0.3, 0.6, colour(rng)));
    s.planes.push(common::plane(DVec3::new(0.0, -1.5, 0.0), DVec3::Y, floor));
    // Two facing mirror walls, in front of the eye and behind it, keep paths alive for long.
    let walls = common::reflective(common::matte(0.2, 0.2, colour(rng)), rng.range(0.3, kr_max), colour(rng));
    let walls = s.add_material(walls);
    s.planes.push(common::plane(DVec3::new(0.0, 0.0, -3.0), DVec3::Z, walls));
    s.planes.push(common::plane(DVec3::new(0.0, 0.0, 7.0), -DVec3::Z, walls));
    for i in 0..3 + (rng.f64() * 4.0) as usize {
        let phong = common::phong(rng.f64(), rng.f64(), colour(rng), rng.f64(), colour(rng), rng.log_uniform(0.0, 4.0));
        let m = match i {
            0 => common::emissive(colour(rng) * 2.0),
            _ if rng.f64() < 0.7 => common::reflective(phong, rng.range(0.1, kr_max), colour(rng)),
            _ => phong,
        };
        let m = s.add_material(m);
        let c = DVec3::new(rng.range(-2.0, 2.0), rng.range(-1.0, 1.5), rng.range(-2.0, 1.0));
        s.spheres.push(common::sphere(c, rng.range(0.3, 1.0), m));
    }
    for _ in 0..1 + (rng.f64() * 3.0) as usize {
        let p = DVec3::new(rng.range(-4.0, 4.0), rng.range(1.0, 5.0), rng.range(-1.0, 5.0));
        s.lights.push(common::point_light(p, colour(rng) * rng.range(0.5, 3.0), true));
    }
    s
}

/// The property the bail-out certifies, on random scenes (`random_scene`): with the rule at
/// EPS, every pixel lies within EPS below the exact render at the same depth, on both back
/// ends. Negative control: the rule at 4 x EPS leaves some of the same scenes more than EPS
/// below, so the scenes are ones where a rule four times too lax would be caught.
#[test]
fn random_scenes_stay_within_eps_of_their_exact_render() {
    let mut rng = whitted::fixtures::Rng(2412);
    let scenes: Vec<Scene> = (0..12).map(|_| random_scene(&mut rng, 40)).collect();
    // The general kernel: one pipeline for every random scene, where each would build a
    // specialised one of its own (tests/suite/parity.rs holds the two kernels bit for bit equal).
    let render = |b: Backend, s: &Scene| common::render_request(b, &Request::new(s).kernel(whitted::Kernel::General));
    for b in backends() {
        let (mut fired, mut broken) = (0, 0);
        for (i, exact) in scenes.iter().enumerate() {
            let (e, _) = render(b, exact);
            for eps in [1e-3, EPS, 1.0 / 32.0] {
                let mut certified = exact.clone();
                certified.render.bailout = eps;
                let (c, counts) = render(b, &certified);
                below_by(&e, &c, eps).unwrap_or_else(|m| panic!("{}: scene {i}, EPS {eps:e}: {m}", b.name()));
                fired += (counts.bailouts > 0) as usize;
                let mut lax = exact.clone();
                lax.render.bailout = 4.0 * eps;
                broken += below_by(&e, &render(b, &lax).0, eps).is_err() as usize;
            }
        }
        eprintln!("{}: the rule fired in {fired} of 36 renders; at 4 x EPS it broke {broken}", b.name());
        assert!(fired >= 12, "{}: the rule fired in only {fired} renders: the scenes test little", b.name());
        assert!(broken > 0, "{}: a rule at 4 x EPS never broke the bound on these scenes", b.name());
    }
}

/// `rays.cut` counts the paths the depth limit stopped while they could still add light, the
/// same on both back ends. Between the facing mirrors (kr = 0.9, every path reflects for ever) a
/// path at the limit D carries 0.9^(D+1) into the reflection it is denied; it counts while that
/// times R(0) reaches `MIN_LIGHT` (2^-100). So every path is cut two bounces below the depth
/// where 0.9^(D+1) R(0) crosses 2^-100, none two bounces above it, none at depth 1000, and none
/// where the bail-out stops every path first. Negative control: the count is not the reflected
/// rays' (the shallow render reflects D rays a path and cuts one).
#[test]
fn the_depth_limit_cuts_what_could_still_add_light_and_no_more() {
    use whitted::bailout::MIN_LIGHT;
    let r0 = Bailout::of(&mirrors(1)).remaining[0].max_element();
    // The depth at which 0.9^(D+1) r0 falls below MIN_LIGHT.
    let crossing = ((MIN_LIGHT / r0).ln() / 0.9f64.ln() - 1.0).ceil() as u32;
    assert!((100..1000).contains(&crossing), "{crossing}");
    for b in backends() {
        let pixels = 32 * 32;
        let cut = |depth: u32, eps: f64| {
            let mut s = mirrors(depth);
            s.render.bailout = eps;
            let (_, c) = render_with(b, &s, &Bailout::of(&s));
            c
        };
        // At depth 0 the kernel traces no reflection (no HAS_REFLECTION), yet every path is cut.
        assert_eq!(cut(0, 0.0).cut, pixels, "{}: depth 0", b.name());
        let shallow = cut(10, 0.0);
        assert_eq!((shallow.cut, shallow.reflected), (pixels, 10 * pixels), "{}: {shallow:?}", b.name());
        assert_eq!(cut(crossing - 2, 0.0).cut, pixels, "{}: two below the crossing {crossing}", b.name());
        assert_eq!(cut(crossing + 2, 0.0).cut, 0, "{}: two above the crossing {crossing}", b.name());
        assert_eq!(cut(1000, 0.0).cut, 0, "{}", b.name());
        let certified = cut(1000, EPS);
        assert_eq!((certified.cut, certified.bailouts), (0, pixels), "{}: {certified:?}", b.name());
    }
}

/// Every scene in scenes/, small, at its own depth with EPS = 1/255 and at depth 40 with the
/// coarser EPS = 1/32 (where the rule fires on more of them): within EPS of the exact render on
/// both back ends. At the book's depths the rule seldom fires (docs/design.md says why); the test
/// prints how often it did and how close to EPS each scene came.
#[test]
fn every_scene_stays_within_eps_of_its_exact_render() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut fired = 0;
    for path in scene::scene_files(&dir).unwrap() {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        for (depth, eps) in [(None, EPS), (Some(40), 1.0 / 32.0)] {
            let mut exact = scene::load_file(&path).unwrap();
            let aspect = exact.render.width as f64 / exact.render.height as f64;
            exact.resize(((48.0 * aspect).round() as u32).max(1), 48);
            if let Some(d) = depth {
                exact.render.max_depth = d;
            }
            let mut certified = exact.clone();
            certified.render.bailout = eps;
            for b in backends() {
                let (e, _) = render_with(b, &exact, &Bailout::of(&exact));
                let (c, counts) = render_with(b, &certified, &Bailout::of(&certified));
                let depth = exact.render.max_depth;
                let below = below_by(&e, &c, eps)
                    .unwrap_or_else(|m| panic!("{name} depth {depth} eps {eps}, {}: {m}", b.name()));
                eprintln!(
                    "{name:<20} depth {depth:>3} eps {eps:.4} {}: {:>5} bail-outs, max below exact {below:.2e} ({:.0}% of eps)",
                    b.name(),
                    counts.bailouts,
                    100.0 * below / eps
                );
                fired += (counts.bailouts > 0) as u32;
            }
        }
    }
    assert!(fired > 0, "the rule never fired, so nothing was tested");
}

/// A scene without reflection is untouched by any threshold, and the specialised kernel leaves
/// the rule out entirely.
#[test]
fn a_scene_that_does_not_reflect_renders_the_same_at_any_threshold() {
    let mut s = mirrors(1000);
    s.materials[0].kr = 0.0;
    let mut certified = s.clone();
    certified.render.bailout = 0.5;
    for b in backends() {
        let (e, ec) = common::render(b, &s);
        let (c, cc) = common::render(b, &certified);
        assert_eq!(e, c, "{}", b.name());
        assert_eq!((ec, cc.bailouts), (cc, 0), "{}", b.name());
    }
    // Negative control: with reflection the same threshold changes the image.
    let mut reflecting = certified.clone();
    reflecting.materials[0] = reflective(common::matte(0.25, 0.0, DVec3::ONE), 0.9, DVec3::ONE);
    let mut exact = reflecting.clone();
    exact.render.bailout = 0.0;
    assert_ne!(common::render(Backend::Cpu, &reflecting).0, common::render(Backend::Cpu, &exact).0);
}
