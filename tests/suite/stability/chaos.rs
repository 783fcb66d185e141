//! Chaos: four touching mirror spheres.

use super::*;

fn four_orbs(max_depth: u32) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/four_orbs.toml");
    let mut s = whitted::scene::load_file(&path).unwrap();
    s.resize(96, 96);
    s.render.max_depth = max_depth;
    s
}

/// The largest radiance one hit can add, per channel, before the throughput: ambient plus, per
/// light, the diffuse and specular maxima (n.wi <= 1, (r.wo)^exp <= 1), or the emission.
fn max_direct(s: &Scene) -> DVec3 {
    let light_sum: DVec3 = s.lights.iter().map(|l| l.radiance).sum();
    s.materials
        .iter()
        .map(|m| match m.kind {
            whitted::scene::MaterialKind::Emissive => m.emission,
            _ => m.ka * m.cd * s.ambient + (m.kd * m.cd / PI + m.ks * m.cs) * light_sum,
        })
        .fold(DVec3::ZERO, DVec3::max)
}

/// Bound on any pixel for mirror weights kr cr <= 1: each of the at most D + 1 hits of a path
/// adds at most `max_direct` times a throughput <= 1, and a path that escapes adds at most the
/// background: (D + 1) max_direct + background.
fn radiance_bound(s: &Scene) -> DVec3 {
    let k = s.materials.iter().filter(|m| m.is_reflective()).map(|m| (m.kr * m.cr).max_element()).fold(0.0, f64::max);
    assert!(k <= 1.0, "the bound assumes kr cr <= 1, got {k}");
    (s.render.max_depth + 1) as f64 * max_direct(s) + s.render.background
}

/// Pixels above `bound` in some channel: (x, y, value).
fn above_bound(film: &Film, bound: DVec3) -> Vec<(u32, u32, [f32; 3])> {
    let mut out = Vec::new();
    for (i, &p) in film.pixels.iter().enumerate() {
        if (0..3).any(|c| p[c] as f64 > bound[c]) {
            out.push((i as u32 % film.width, i as u32 / film.width, p));
        }
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum PathKind {
    /// The eye ray misses everything.
    Background,
    /// At most 12 reflections, every hit well separated, and a stable function of the ray.
    Tame,
    /// Some hit has |n.d| <= 0.1 (grazing: the hit point and the reflected direction depend
    /// strongly on rounding, and a neighbouring silhouette is near).
    Grazing,
    /// Some hit lies within 1e-3 of the scene's size of the ray's origin.
    Close,
    /// More than 12 reflections.
    Long,
    /// Hits well separated, but moving the sample by 2^-8 pixel changes the f64 radiance by
    /// more than 1e-3: errors of f32's size are amplified along the path (four touching convex
    /// mirrors multiply them at every bounce) beyond the comparison's tolerance.
    Sensitive,
}

const TAME_MAX_BOUNCES: u32 = 12;
/// The sample move of the sensitivity probe, in pixels, and the largest radiance change it may
/// cause. The kernel's own errors act like a move of ~1e-3 pixel here (four orbs' primary rays
/// at 96 px span 1.1e-3 rad per pixel; eye-relative f32 positions ~55 from the eye are good to
/// ~4e-6, and `offset_origin` moves each new ray ~1.4e-4), so a path that passes the probe
/// (|grad L| < 1e-3 / (2^-8 sqrt 2) ~ 0.18 per pixel) stays well inside 1e-3 in f32.
const PROBE_MOVE: f64 = 1.0 / 256.0;
const PROBE_CHANGE: f64 = 1e-3;

/// Classifies pixel (px, py) of a 1-sample image by its centre ray (which 1-sample renders use)
/// and its reflections, followed with the f64 reference intersector as the tracer does
/// (`offset_origin` for every new ray); a path that passes every geometric test is then probed
/// for sensitivity (`PathKind::Sensitive`) with the f64 tracer.
fn classify_path(s: &Scene, px: u32, py: u32) -> PathKind {
    use whitted::camera::{Ray, primary_ray};
    use whitted::cpu::intersect::offset_origin;
    use whitted::cpu::scene::closest_hit;
    let (lo, hi) = s.bounds().unwrap();
    let min_t = 1e-3 * (hi - lo).length();
    let (w, h) = (s.render.width, s.render.height);
    let mut ray = primary_ray(&s.camera, w, h, px, py, 0.5, 0.5);
    for depth in 0..=s.render.max_depth {
        let Some(hit) = closest_hit(s, &ray) else {
            if depth == 0 {
                return PathKind::Background;
            }
            break;
        };
        if hit.ns.dot(ray.d).abs() <= 0.1 {
            return PathKind::Grazing;
        }
        if hit.t <= min_t {
            return PathKind::Close;
        }
        if depth == s.render.max_depth || !s.materials[hit.material as usize].is_reflective() {
            break;
        }
        if depth + 1 > TAME_MAX_BOUNCES {
            return PathKind::Long;
        }
        let n = if hit.ns.dot(ray.d) > 0.0 { -hit.ns } else { hit.ns };
        let wr = ray.d - 2.0 * ray.d.dot(n) * n;
        ray = Ray { o: offset_origin(&hit, wr), d: wr };
    }
    let radiance = |dx: f64, dy: f64| {
        let ray = primary_ray(&s.camera, w, h, px, py, 0.5 + dx, 0.5 + dy);
        whitted::cpu::shade::trace_ray(s, &ray, 0, &mut Default::default())
    };
    let centre = radiance(0.0, 0.0);
    let d = PROBE_MOVE;
    for (dx, dy) in [(d, d), (-d, d), (d, -d), (-d, -d)] {
        if (radiance(dx, dy) - centre).abs().max_element() > PROBE_CHANGE {
            return PathKind::Sensitive;
        }
    }
    PathKind::Tame
}

/// Compares `gpu` with `cpu` on the pixels where `include` holds: within 1/255 after tone
/// mapping and 1e-3 in linear radiance, every channel (`whitted::compare`). Returns the worst
/// (display, linear) differences, or the first pixel outside.
fn agree_on(gpu: &Film, cpu: &Film, s: &Scene, include: &[bool]) -> Result<(f32, f32), String> {
    let tolerance = Tolerance { display: Some(1.0 / 255.0), linear: Some(1e-3), relative: None };
    let exclude: Vec<bool> = include.iter().map(|i| !i).collect();
    let c = compare(cpu, gpu, Some(&exclude), s.render.tonemap, &tolerance);
    c.require_all_within()?;
    Ok((c.max_display, c.max_abs as f32))
}

/// Four touching kr = 1 mirror spheres (Suffern fig. 24.20a) at 96x96, depth 12 and 40, where
/// rays trapped between the spheres make the image depend chaotically on rounding:
/// (a) every pixel is finite (`render`) and below (D + 1) max_direct + background on both back
/// ends, where max_direct = ka cd La + (kd cd / pi + ks cs) ls = 0.28125 + 0.89525 + 0.5
/// = 1.6765 per channel (no emission; background black);
/// (b) each back end renders the same image twice, bit for bit;
/// (c) on the pixels whose path is tame (`classify_path`), which with the background must be at
/// least half the image, GPU f32 and CPU f64 agree within 1/255 after tone mapping and 1e-3
/// linear. The geometric tests alone (at most 12 reflections, |n.d| > 0.1, t > 1e-3 of the
/// scene's size) do not make a path tame here: on lavapipe 51 of the 1845 pixels that pass
/// them at D = 12 differed by more than 1e-3 (worst 2.48 at (48, 51), an 8-hit path), and the
/// disagreement grows with the number of hits (1 hit: <= 1.6e-5; 2: <= 7.1e-4; 7 or more: all
/// failed), so `classify_path` also probes each path's sensitivity in f64.
/// Negative controls: the bound for D = 0 is exceeded; a one-ulp change is not bit identical;
/// the CPU image at depth 1, and one tame pixel moved by 2/255, both fail (c).
#[test]
fn four_orbs_stay_bounded_deterministic_and_tame_paths_agree() {
    for depth in [12, 40] {
        let s = four_orbs(depth);
        let md = max_direct(&s);
        assert!((md - DVec3::splat(0.28125 + 0.75 * 0.75 / PI * 5.0 + 0.5)).abs().max_element() < 1e-12, "{md:?}");
        let bound = radiance_bound(&s);
        let mut films = Vec::new();
        for b in backends() {
            let (film, _) = render(b, &s);
            let over = above_bound(&film, bound);
            assert!(
                over.is_empty(),
                "{} D={depth}: {} pixels above {bound:?}, first {:?}",
                b.name(),
                over.len(),
                over[0]
            );
            // Negative control: the bound with D = 0 (one hit's worth) is exceeded.
            assert!(!above_bound(&film, md + s.render.background).is_empty(), "negative control: bound for D = 0");
            films.push((b, film));
        }
        let cpu = films[0].1.clone();

        let (w, h) = (s.render.width, s.render.height);
        let kinds: Vec<PathKind> =
            (0..h).flat_map(|py| (0..w).map(move |px| (px, py))).map(|(px, py)| classify_path(&s, px, py)).collect();
        let mut census = std::collections::BTreeMap::new();
        for &k in &kinds {
            *census.entry(k).or_insert(0usize) += 1;
        }
        eprintln!("four orbs D={depth}: paths of the {} pixels: {census:?}", kinds.len());
        let (tame, background) = (census.get(&PathKind::Tame).copied().unwrap_or(0), census[&PathKind::Background]);
        assert!(2 * (tame + background) >= kinds.len(), "D={depth}: fewer than half the pixels are tame or background");
        // (c) is meant to compare a real share of the image, not a handful of pixels: a tenth.
        assert!(10 * tame >= kinds.len(), "D={depth}: only {tame} tame pixels");
        let is_tame: Vec<bool> = kinds.iter().map(|&k| k == PathKind::Tame).collect();

        // (b) Deterministic, on every back end: a second run is bit-identical.
        let bits = |f: &Film| f.pixels.iter().flat_map(|p| p.map(f32::to_bits)).collect::<Vec<u32>>();
        for (b, film) in &films {
            let (again, _) = render(*b, &s);
            assert!(bits(&again) == bits(film), "{} D={depth}: two runs differ", b.name());
            // Negative control: the eye moved by an f32 ulp of its distance (2^-24 |eye|) is a
            // different render on each back end, so bitwise equality above is a claim about the
            // render, not a comparison that cannot fail.
            let mut nudged = s.clone();
            nudged.camera.eye.x += nudged.camera.eye.length() * f32::EPSILON as f64 / 2.0;
            let (moved, _) = render(*b, &nudged);
            assert!(
                bits(&moved) != bits(film),
                "{} D={depth}: negative control: the eye moved by an f32 ulp",
                b.name()
            );
        }

        // (c) needs the GPU; without one (WHITTED_SKIP_GPU=1 only) common::gpu said so.
        let Some((_, gpu)) = films.iter().find(|(b, _)| *b == Backend::Gpu) else { continue };
        // (c) Tame paths agree.
        let (display, linear) = agree_on(gpu, &cpu, &s, &is_tame).unwrap_or_else(|e| {
            write_failure_images(&format!("four-orbs-d{depth}"), gpu, &cpu, &s.render);
            panic!("D={depth}: a tame pixel differs: {e}")
        });
        eprintln!("four orbs D={depth}: tame pixels agree to {display:.2e} displayed, {linear:.2e} linear");
        // For the record: how many of the paths the probe rejected do differ.
        let sensitive: Vec<bool> = kinds.iter().map(|&k| k == PathKind::Sensitive).collect();
        let differ = (0..kinds.len())
            .filter(|&i| sensitive[i])
            .filter(|&i| {
                let mut one = vec![false; kinds.len()];
                one[i] = true;
                agree_on(gpu, &cpu, &s, &one).is_err()
            })
            .count();
        eprintln!(
            "four orbs D={depth}: {differ} of {} sensitive pixels differ beyond the tolerance",
            census[&PathKind::Sensitive]
        );
        let (shallow, _) = render(Backend::Cpu, &four_orbs(1));
        assert!(agree_on(gpu, &shallow, &s, &is_tame).is_err(), "negative control: the CPU image at depth 1");
        let first_tame = is_tame.iter().position(|&t| t).unwrap();
        let mut moved = cpu.clone();
        moved.pixels[first_tame] = moved.pixels[first_tame].map(|x| x + 2.0 / 255.0);
        assert!(agree_on(gpu, &moved, &s, &is_tame).is_err(), "negative control: one tame pixel moved by 2/255");
    }
}
