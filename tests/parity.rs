//! Parity: every scene in scenes/ rendered by the GPU kernel and by the f64 CPU reference at
//! 96x96 with 1 and 4 samples, compared on linear radiance (`whitted::compare`).
//!
//! Pass: all pixels finite, at least 99.5% of unmasked pixels within 1/255 of the reference
//! after tone mapping, mean absolute linear difference below 1e-3. The mask holds the pixels the
//! CPU reference itself shows to be unstable (`cpu::sensitivity_masks`: moving the samples by
//! 2^-10 pixel changes them by more than 1/255): silhouettes and chaotic mirror paths, where
//! f32 and f64 legitimately part ways. Why 2^-10: an f32 unit direction is off by ~6e-8 rad,
//! and the book's telephoto cameras span only ~1e-3 rad per pixel at 96 px (four orbs: d = 5500),
//! so the kernel's primary rays already differ from the reference's by ~1e-4 pixel; the probe
//! must move rays by about ten times that to find every pixel where that difference shows. Each scene prints how many pixels it masked, and the mask
//! may cover at most 5% of the image, so it cannot hide a real difference.
//!
//! Negative controls, for every scene: the same comparator must fail against the reference
//! shifted by one pixel, and against a reference in which the material seen at the image centre
//! has its colours changed.

mod common;

use std::path::{Path, PathBuf};

use whitted::compare::{Criteria, Tolerance, compare, shifted_by_one_pixel, write_diff_images};
use whitted::cpu;
use whitted::gpu::{GpuRender, Renderer};
use whitted::scene::{self, Scene};
use whitted::stats::{RayCounts, census_counts};

const SIZE: u32 = 96;
const MASK_DELTA: f64 = 1.0 / 1024.0;
const MAX_MASKED: f64 = 0.05;
/// Where |n.wi| is below this, the kernel may cast a shadow ray the reference does not, or the
/// other way round. The kernel's n and wi are unit vectors rounded in f32 from eye-relative
/// positions: each is off by a few ulps (|error| <~ 8 * 2^-24 ~ 5e-7 in n.wi), and a point
/// light's direction moves by the hit point's error over the light's distance (the error bound
/// is ERR_K * 2^-24 * |p| ~ 4e-6 |p|, over distances comparable to |p| in the book's scenes).
/// 1e-4 leaves a factor of about 20 over their sum.
const COUNT_MARGIN: f64 = 1e-4;
/// The chaotic scenes of docs/design.md, with the share of the image their mask may cover.
const CHAOTIC: [(&str, f64); 1] = [("four_orbs_inside", 0.20)];

fn scene_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let v = whitted::scene::scene_files(&dir).unwrap();
    assert!(!v.is_empty(), "no scenes found");
    v
}

fn test_scene(path: &Path, samples: u32) -> Scene {
    let mut s = scene::load_file(path).unwrap();
    let aspect = s.render.width as f64 / s.render.height as f64;
    s.resize(((SIZE as f64 * aspect).round() as u32).max(1), SIZE);
    s.render.samples = samples;
    s
}

/// The scene with the colours changed of the material that the pixel nearest the image centre
/// whose primary ray hits something sees; an error when no pixel's ray hits anything.
fn recoloured(s: &Scene) -> Result<Scene, String> {
    let (w, h) = (s.render.width, s.render.height);
    let mut pixels: Vec<(u32, u32)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).collect();
    let d2 = |&(x, y): &(u32, u32)| (x as i64 - (w / 2) as i64).pow(2) + (y as i64 - (h / 2) as i64).pow(2);
    pixels.sort_by_key(d2);
    let hit = pixels
        .iter()
        .find_map(|&(x, y)| {
            cpu::intersect::closest_hit(s, &whitted::camera::primary_ray(&s.camera, w, h, x, y, 0.5, 0.5))
        })
        .ok_or("no pixel's primary ray hits anything: the recoloured control cannot run")?;
    let mut out = s.clone();
    let m = &mut out.materials[hit.material as usize];
    let swap = |c: glam::DVec3| glam::DVec3::new(c.z, c.x, c.y) * 0.5 + 0.25;
    m.cd = swap(m.cd);
    m.cr = swap(m.cr);
    m.cs = swap(m.cs);
    m.emission = swap(m.emission);
    Ok(out)
}

/// The ray counts of both back ends, all four kinds: eye rays equal in total, and eye hits,
/// reflected and shadow rays equal pixel by pixel on every unmasked pixel (each film texel's
/// census, `stats::pixel_census`). Each side's census must add up to its totals, which shows
/// that no pixel's counts wrapped a census field; so the totals differ exactly by what the
/// masked pixels, whose paths legitimately part ways between f32 and f64, differ by. Returns a
/// summary of that difference.
fn check_counts(gpu: &GpuRender, cpu_counts: &RayCounts, cpu_census: &[u32], mask: &[bool]) -> Result<String, String> {
    if gpu.counts.eye != cpu_counts.eye || gpu.counts.nonfinite != 0 {
        return Err(format!(
            "eye rays {} against {}, {} non-finite",
            gpu.counts.eye, cpu_counts.eye, gpu.counts.nonfinite
        ));
    }
    let kinds = |c: &RayCounts| (c.eye_hits, c.reflected, c.shadow);
    let sum = |census: &[u32]| {
        census.iter().fold(RayCounts::default(), |mut acc, &c| {
            acc.add(&census_counts(c));
            acc
        })
    };
    for (side, census, totals) in [("gpu", &gpu.census[..], &gpu.counts), ("cpu", cpu_census, cpu_counts)] {
        if kinds(&sum(census)) != kinds(totals) {
            return Err(format!(
                "the {side} census adds up to {:?}, its totals are {:?}",
                kinds(&sum(census)),
                kinds(totals)
            ));
        }
    }
    let width = gpu.film.width as usize;
    let (mut masked_gpu, mut masked_cpu) = (RayCounts::default(), RayCounts::default());
    for (i, (&g, &c)) in gpu.census.iter().zip(cpu_census).enumerate() {
        if mask[i] {
            masked_gpu.add(&census_counts(g));
            masked_cpu.add(&census_counts(c));
        } else if g != c {
            return Err(format!(
                "pixel ({}, {}): gpu counts {:?}, cpu {:?} (eye hits, reflected, shadow)",
                i % width,
                i / width,
                kinds(&census_counts(g)),
                kinds(&census_counts(c))
            ));
        }
    }
    Ok(format!(
        "counts equal on {} unmasked pixels; the {} masked ones: gpu {:?} cpu {:?}",
        mask.iter().filter(|m| !**m).count(),
        mask.iter().filter(|m| **m).count(),
        kinds(&masked_gpu),
        kinds(&masked_cpu)
    ))
}

/// The census moved one pixel right and one down, as `shifted_by_one_pixel` moves a film.
fn shifted_census(census: &[u32], width: u32) -> Vec<u32> {
    let w = width as usize;
    (0..census.len()).map(|i| census[(i / w).saturating_sub(1) * w + (i % w).saturating_sub(1)]).collect()
}

fn check_scene(ctx: &Renderer, path: &Path, samples: u32) -> Result<String, String> {
    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
    check(ctx, &stem, &format!("{stem}-{samples}spp"), &test_scene(path, samples))
}

/// Parity of one scene (`stem` names its entry in `CHAOTIC`, `name` the report and the
/// failure images).
fn check(ctx: &Renderer, stem: &str, name: &str, s: &Scene) -> Result<String, String> {
    let max_masked = CHAOTIC.iter().find(|(n, _)| *n == stem).map_or(MAX_MASKED, |(_, m)| *m);
    let s = s.clone();
    let gpu = ctx.render(&s, &mut |_, _| {}).map_err(|e| format!("{name}: {e}"))?;
    let (reference, ref_counts, ref_census) = cpu::render_with_census(&s);
    let criteria = Criteria::default();
    let masks = cpu::sensitivity_masks(&s, MASK_DELTA, 1.0 / 255.0, COUNT_MARGIN);
    let mask = masks.image;
    let masked = mask.iter().filter(|m| **m).count();
    let c = compare(&reference, &gpu.film, Some(&mask), s.render.tonemap, &criteria.tolerance);
    let report = format!("{name}: {c}; rays gpu {:?} cpu {:?}", gpu.counts, ref_counts);
    if masked as f64 > max_masked * mask.len() as f64 {
        return Err(format!("{report}: the sensitivity mask covers {masked} pixels, over {max_masked}"));
    }
    // The counts are compared where the images agree closely (outside the image's mask, within
    // 1/255 displayed and 1e-3 linear, the stability suite's agreement on tame paths: the
    // criteria allow 0.5% of pixels outside, and a sample whose path parted ways shows there)
    // and where the reference's counts are stable (`masks.counts`).
    let close = Tolerance { linear: Some(1e-3), ..criteria.tolerance };
    let count_mask: Vec<bool> = (0..mask.len())
        .map(|i| {
            let (e, a) = (reference.pixels[i].map(f64::from), gpu.film.pixels[i]);
            mask[i] || masks.counts[i] || close.check(e, a, s.render.tonemap).is_err()
        })
        .collect();
    let counts = check_counts(&gpu, &ref_counts, &ref_census, &count_mask).map_err(|e| format!("{report}: {e}"))?;
    // Negative controls of the count check: the reference's census moved by one pixel, and the
    // census of the scene at depth 0 with every light's shadows off.
    let moved = shifted_census(&ref_census, s.render.width);
    if check_counts(&gpu, &ref_counts, &moved, &count_mask).is_ok() {
        return Err(format!("{report}: negative control passed: census shifted by one pixel"));
    }
    let mut bare = s.clone();
    bare.render.max_depth = 0;
    bare.lights.iter_mut().for_each(|l| l.shadows = false);
    let (_, bare_counts, bare_census) = cpu::render_with_census(&bare);
    if check_counts(&gpu, &bare_counts, &bare_census, &count_mask).is_ok() {
        return Err(format!("{report}: negative control passed: counts of depth 0 without shadows"));
    }
    let report = format!("{report}; {counts}");
    if !c.passes(&criteria) {
        let _ = write_diff_images(&common::failure_dir(), name, &reference, &gpu.film, &s.render);
        return Err(format!("{report}: FAILED (images in {})", common::failure_dir().display()));
    }
    // Negative controls through the very same comparator and mask.
    let shifted =
        compare(&shifted_by_one_pixel(&reference), &gpu.film, Some(&mask), s.render.tonemap, &criteria.tolerance);
    if shifted.passes(&criteria) {
        return Err(format!("{report}: negative control passed: reference shifted by one pixel: {shifted}"));
    }
    let other = recoloured(&s).map_err(|e| format!("{report}: {e}"))?;
    let (wrong, _) = cpu::render(&other);
    let recol = compare(&wrong, &gpu.film, Some(&mask), s.render.tonemap, &criteria.tolerance);
    if recol.passes(&criteria) {
        return Err(format!("{report}: negative control passed: a seen material recoloured: {recol}"));
    }
    Ok(report)
}

fn parity(samples: u32) {
    let Some(ctx) = common::gpu() else { return };
    let mut failures = Vec::new();
    for path in scene_files() {
        match check_scene(ctx, &path, samples) {
            Ok(r) => eprintln!("{r}"),
            Err(e) => {
                eprintln!("{e}");
                failures.push(e);
            }
        }
    }
    assert!(failures.is_empty(), "{} scene(s) failed parity:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn parity_one_sample() {
    parity(1);
}

#[test]
fn parity_four_samples() {
    parity(4);
}

/// With the certified bail-out on, both back ends stop the same paths: parity holds, census and
/// all, on the bail-out's benchmark (facing mirrors at depth 1000, where every path that misses
/// the ball stops) and on fractal reflections at depth 40 with a coarse threshold.
#[test]
fn parity_with_the_bail_out_on() {
    let Some(ctx) = common::gpu() else { return };
    let bench = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/parallel_mirrors.toml");
    let mut mirrors = test_scene(&bench, 1);
    mirrors.render.bailout = 1.0 / 255.0;
    let mut fractal = test_scene(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fractal_reflections.toml"), 1);
    fractal.render.max_depth = 40;
    fractal.render.bailout = 1.0 / 32.0;
    for (stem, s) in [("parallel_mirrors", mirrors), ("fractal_reflections", fractal)] {
        let report = check(ctx, stem, &format!("{stem}-bailout"), &s).unwrap_or_else(|e| panic!("{e}"));
        eprintln!("{report}");
        let (_, counts) = cpu::render(&s);
        assert!(counts.bailouts > 0, "{stem}: the rule never fired, so parity did not test it");
    }
}

/// "A specialised kernel renders the same image as the general one, bit for bit": every scene,
/// both kernels, compared exactly, with every ray count and every pixel's census; and the
/// bail-out's benchmark with the bail-out on, which the general kernel runs from the threshold
/// in its settings.
#[test]
fn specialised_kernels_match_the_general_kernel_bit_for_bit() {
    let Some(ctx) = common::gpu() else { return };
    let bench = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/parallel_mirrors.toml");
    let mut mirrors = test_scene(&bench, 1);
    mirrors.render.bailout = 1.0 / 255.0;
    let scenes = scene_files().into_iter().map(|p| (test_scene(&p, 1), p));
    for (s, path) in scenes.chain([(mirrors, bench.clone())]) {
        let special = ctx.render_with(&s, whitted::gpu::Kernel::Specialised, &mut |_, _| {}).unwrap();
        let general = ctx.render_with(&s, whitted::gpu::Kernel::General, &mut |_, _| {}).unwrap();
        let differing = special
            .film
            .pixels
            .iter()
            .zip(&general.film.pixels)
            .filter(|(a, b)| a.map(f32::to_bits) != b.map(f32::to_bits))
            .count();
        assert_eq!(differing, 0, "{}: {differing} pixels differ between the kernels", path.display());
        assert_eq!(special.counts, general.counts, "{}", path.display());
        assert!(special.census == general.census, "{}: the pixel censuses differ", path.display());
    }
}

/// A render's pixels as bits, each with its census, for exact comparisons.
fn bits(r: &GpuRender) -> Vec<[u32; 4]> {
    r.film.pixels.iter().zip(&r.census).map(|(p, &c)| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), c]).collect()
}

/// Negative control for the bit-for-bit comparisons: `s` rendered at depth 0 differs from
/// `full`, its render at the scene's depth, so a comparison that passed was able to fail.
fn assert_depth_zero_differs(ctx: &Renderer, s: &Scene, full: &[[u32; 4]], name: &str) {
    let mut shallow = s.clone();
    shallow.render.max_depth = 0;
    let c = ctx.render(&shallow, &mut |_, _| {}).unwrap();
    assert!(bits(&c) != full, "{name}: the comparison cannot tell depth 0 from depth {}", s.render.max_depth);
}

/// The CPU-adapter kernel (four image rows per invocation, the scene copied into registers)
/// renders what the GPU-adapter kernel (one row, uniform reads) does, bit for bit, at a size that
/// leaves partial workgroups and partial row groups on both axes, with one and four samples. The
/// negative control: the same comparison tells a render at depth 0 from the full one.
#[test]
fn cpu_and_gpu_adapter_kernels_render_the_same_image() {
    let Some(ctx) = common::gpu() else { return };
    let single = common::gpu_with(|t| (t.rows_per_invocation, t.register_copies) = (1, false)).unwrap();
    let several = common::gpu_with(|t| (t.rows_per_invocation, t.register_copies) = (4, true)).unwrap();
    for name in ["four_orbs.toml", "hall_of_mirrors.toml", "sierpinski.toml"] {
        for samples in [1, 4] {
            let mut s = scene::load_file(&Path::new("scenes").join(name)).unwrap();
            s.resize(67, 45);
            s.render.samples = samples;
            let a = several.render(&s, &mut |_, _| {}).unwrap();
            let b = single.render(&s, &mut |_, _| {}).unwrap();
            assert!(bits(&a) == bits(&b), "{name}, {samples} spp: the CPU- and GPU-adapter kernels differ");
            assert_eq!(a.counts, b.counts, "{name}, {samples} spp");
            assert_depth_zero_differs(ctx, &s, &bits(&a), name);
        }
    }
}

/// Tiles and film bands change nothing: a render cut into many small tiles (each dispatch binding
/// its own band of film rows, partial tiles at the right and bottom) equals the one-tile render
/// bit for bit, with the same counts, also with an 8x12 workgroup of one row per invocation,
/// which makes the tile side a multiple of 24 (as a multiple of the larger dimension alone, the
/// 36 these tiles aim at, each tile's last column of workgroups rendered 4 columns of the next
/// tile over again). An x side that is not a multiple of lavapipe's 8 lanes would show the
/// rule as well, but Mesa 22.3.6 drops pixels with those in BVH scenes (docs/lavapipe.md).
/// Negative control: the same comparison tells a depth-0 render from the full one.
#[test]
fn tiled_renders_match_the_one_tile_render() {
    let Some(ctx) = common::gpu() else { return };
    let tiny_tiles = common::gpu_with(|t| t.samples_per_tile = 64).unwrap();
    let odd_groups =
        common::gpu_with(|t| (t.workgroup, t.rows_per_invocation, t.samples_per_tile) = ((8, 12), 1, 36 * 36 * 2))
            .unwrap();
    for name in ["four_orbs.toml", "sierpinski.toml"] {
        let mut s = scene::load_file(&Path::new("scenes").join(name)).unwrap();
        s.resize(203, 101);
        s.render.samples = 2;
        let whole = ctx.render(&s, &mut |_, _| {}).unwrap();
        assert_eq!(whole.counts.eye, 203 * 101 * 2, "{name}");
        for (what, r) in [("small tiles", &tiny_tiles), ("8x12 workgroups", &odd_groups)] {
            let tiled = r.render(&s, &mut |_, _| {}).unwrap();
            assert!(tiled.tiles >= 4 && whole.tiles == 1, "{name}, {what}: {} and {} tiles", tiled.tiles, whole.tiles);
            assert!(bits(&tiled) == bits(&whole), "{name}, {what}: the tiled render differs");
            assert_eq!(tiled.counts, whole.counts, "{name}, {what}");
        }
        assert_depth_zero_differs(ctx, &s, &bits(&whole), name);
    }
}

/// Two scenes whose baked-in counts have the same values under different names (3 spheres and
/// 20 planes; 20 spheres and 3 planes) get different kernels from one context's pipeline cache:
/// the second renders as it does on a fresh context.
#[test]
fn pipeline_cache_keeps_kernels_with_equal_counts_apart() {
    use glam::DVec3;
    if common::gpu().is_none() {
        return;
    }
    let make = |spheres: usize, planes: usize| {
        let cam = common::pinhole_down_z(DVec3::new(0.0, 0.0, 10.0), 1.0, 0.02);
        let mut s = common::scene(32, 32, cam);
        s.ambient = DVec3::ONE;
        let m = common::add_material(&mut s, common::matte(1.0, 0.0, DVec3::new(0.2, 0.6, 0.9)));
        // A row of spheres across the middle (the image is 6.4 wide at z = 0), floors below it.
        for i in 0..spheres {
            s.spheres.push(common::sphere(DVec3::new(i as f64 * 0.3 - 3.0, 0.0, 0.0), 0.15, m));
        }
        for i in 0..planes {
            s.planes.push(common::plane(DVec3::new(0.0, -1.0 - 0.1 * i as f64, 0.0), DVec3::Y, m));
        }
        s
    };
    let (a, b) = (make(3, 20), make(20, 3));
    let fresh_renderer = || common::gpu_with(|_| {}).unwrap();
    let shared = fresh_renderer();
    shared.render(&a, &mut |_, _| {}).unwrap();
    let after_a = shared.render(&b, &mut |_, _| {}).unwrap();
    let fresh = fresh_renderer().render(&b, &mut |_, _| {}).unwrap();
    assert!(bits(&after_a) == bits(&fresh), "the second scene reused the first one's kernel");
    // Negative control: the two scenes' images differ, so a reused kernel would show.
    let a_alone = fresh_renderer().render(&a, &mut |_, _| {}).unwrap();
    assert!(bits(&a_alone) != bits(&fresh), "the two test scenes render alike");
}
