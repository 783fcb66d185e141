//! Parity: every scene in scenes/ rendered by the GPU kernel and by the f64 CPU reference at
//! 96x96 with 1 and 4 samples, compared on linear radiance (`whitted::compare`).
//!
//! Pass: all pixels finite, at least 99.5% of unmasked pixels within 1/255 of the reference
//! after tone mapping, mean absolute linear difference below 1e-3. The mask holds the pixels the
//! CPU reference itself shows to be unstable (`cpu::sensitivity_mask`: moving the samples by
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

use whitted::compare::{Criteria, compare, shifted_by_one_pixel, write_diff_images};
use whitted::cpu;
use whitted::gpu::GpuContext;
use whitted::scene::{self, Scene};

const SIZE: u32 = 96;
const MASK_DELTA: f64 = 1.0 / 1024.0;
const MAX_MASKED: f64 = 0.05;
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

/// The material of whatever the centre pixel's primary ray hits, with its colours changed.
fn recoloured(s: &Scene) -> Option<Scene> {
    let (w, h) = (s.render.width, s.render.height);
    let ray = whitted::camera::primary_ray(&s.camera, w, h, w / 2, h / 2, 0.5, 0.5);
    let hit = cpu::intersect::closest_hit(s, &ray)?;
    let mut out = s.clone();
    let m = &mut out.materials[hit.material as usize];
    let swap = |c: glam::DVec3| glam::DVec3::new(c.z, c.x, c.y) * 0.5 + 0.25;
    m.cd = swap(m.cd);
    m.cr = swap(m.cr);
    m.emission = swap(m.emission);
    Some(out)
}

fn check_scene(ctx: &GpuContext, path: &Path, samples: u32) -> Result<String, String> {
    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
    let name = format!("{stem}-{samples}spp");
    let max_masked = CHAOTIC.iter().find(|(n, _)| *n == stem).map_or(MAX_MASKED, |(_, m)| *m);
    let s = test_scene(path, samples);
    let gpu = ctx.render(&s, &mut |_, _| {}).map_err(|e| format!("{name}: {e}"))?;
    let (reference, ref_counts) = cpu::render(&s);
    let criteria = Criteria::default();
    let mask = cpu::sensitivity_mask(&s, MASK_DELTA, criteria.display_tolerance);
    let masked = mask.iter().filter(|m| **m).count();
    let c = compare(&reference, &gpu.film, Some(&mask), s.render.tonemap, criteria.display_tolerance);
    let report = format!("{name}: {c}; rays gpu {:?} cpu {:?}", gpu.counts, ref_counts);
    if masked as f64 > max_masked * mask.len() as f64 {
        return Err(format!("{report}: the sensitivity mask covers {masked} pixels, over {max_masked}"));
    }
    if gpu.counts.nonfinite != 0 || gpu.counts.eye != ref_counts.eye {
        return Err(format!("{report}: non-finite samples or eye-ray count differ"));
    }
    if !c.passes(&criteria) {
        let _ = write_diff_images(&common::failure_dir(), &name, &reference, &gpu.film, &s.render);
        return Err(format!("{report}: FAILED (images in {})", common::failure_dir().display()));
    }
    // Negative controls through the very same comparator and mask.
    let shifted = compare(
        &shifted_by_one_pixel(&reference),
        &gpu.film,
        Some(&mask),
        s.render.tonemap,
        criteria.display_tolerance,
    );
    if shifted.passes(&criteria) {
        return Err(format!("{report}: negative control passed: reference shifted by one pixel: {shifted}"));
    }
    if let Some(other) = recoloured(&s) {
        let (wrong, _) = cpu::render(&other);
        let recol = compare(&wrong, &gpu.film, Some(&mask), s.render.tonemap, criteria.display_tolerance);
        if recol.passes(&criteria) {
            return Err(format!("{report}: negative control passed: centre material recoloured: {recol}"));
        }
    }
    Ok(report)
}

fn parity(samples: u32) {
    let Some(ctx) = common::gpu_context() else { return };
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

/// "A specialised kernel renders the same image as the general one, bit for bit": every scene,
/// both kernels, compared exactly (and the ray counts too, except shadow rays toward lights that
/// no object can block, which only the general kernel traces).
#[test]
fn specialised_kernels_match_the_general_kernel_bit_for_bit() {
    let Some(ctx) = common::gpu_context() else { return };
    for path in scene_files() {
        let s = test_scene(&path, 1);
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
        let (a, b) = (special.counts, general.counts);
        assert_eq!((a.eye, a.eye_hits, a.reflected), (b.eye, b.eye_hits, b.reflected), "{}", path.display());
    }
}

/// A render's pixels as bits, for exact comparisons.
fn bits(r: &whitted::gpu::GpuRender) -> Vec<[u32; 3]> {
    r.film.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
}

/// Negative control for the bit-for-bit comparisons: `s` rendered at depth 0 differs from
/// `full`, its render at the scene's depth, so a comparison that passed was able to fail.
fn assert_depth_zero_differs(ctx: &GpuContext, s: &Scene, full: &[[u32; 3]], name: &str) {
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
    let Some(ctx) = common::gpu_context() else { return };
    let mut single = GpuContext::new().unwrap();
    single.rows_per_invocation = 1;
    single.register_copies = false;
    let mut several = GpuContext::new().unwrap();
    several.rows_per_invocation = 4;
    several.register_copies = true;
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
/// bit for bit. Negative control: the same comparison tells a depth-0 render from the full one.
#[test]
fn tiled_renders_match_the_one_tile_render() {
    let Some(ctx) = common::gpu_context() else { return };
    let mut tiny_tiles = GpuContext::new().unwrap();
    tiny_tiles.samples_per_tile = 64;
    for name in ["four_orbs.toml", "sierpinski.toml"] {
        let mut s = scene::load_file(&Path::new("scenes").join(name)).unwrap();
        s.resize(67, 45);
        s.render.samples = 2;
        let tiled = tiny_tiles.render(&s, &mut |_, _| {}).unwrap();
        let whole = ctx.render(&s, &mut |_, _| {}).unwrap();
        assert!(tiled.tiles >= 4 && whole.tiles == 1, "{name}: {} and {} tiles", tiled.tiles, whole.tiles);
        assert!(bits(&tiled) == bits(&whole), "{name}: the tiled render differs");
        assert_eq!(tiled.counts, whole.counts, "{name}");
        assert_depth_zero_differs(ctx, &s, &bits(&whole), name);
    }
}

/// Two scenes whose baked-in counts have the same values under different names (3 spheres and
/// 20 planes; 20 spheres and 3 planes) get different kernels from one context's pipeline cache:
/// the second renders as it does on a fresh context.
#[test]
fn pipeline_cache_keeps_kernels_with_equal_counts_apart() {
    use glam::DVec3;
    if common::gpu_context().is_none() {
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
    let shared = GpuContext::new().unwrap();
    shared.render(&a, &mut |_, _| {}).unwrap();
    let after_a = shared.render(&b, &mut |_, _| {}).unwrap();
    let fresh = GpuContext::new().unwrap().render(&b, &mut |_, _| {}).unwrap();
    assert!(bits(&after_a) == bits(&fresh), "the second scene reused the first one's kernel");
    // Negative control: the two scenes' images differ, so a reused kernel would show.
    let a_alone = GpuContext::new().unwrap().render(&a, &mut |_, _| {}).unwrap();
    assert!(bits(&a_alone) != bits(&fresh), "the two test scenes render alike");
}
