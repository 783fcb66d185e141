//! Parity: every scene in scenes/ rendered by the GPU kernel and by the f64 CPU reference at
//! 96x96 with 1 and 4 samples, through `whitted::parity::check`, the same check `whitted
//! parity` runs (its docs give the criteria, the mask and the negative controls); each scene
//! prints how many pixels it masked. Also here: the specialised kernel against the general one,
//! and the CPU-adapter kernel against the GPU-adapter one, bit for bit.

use crate::common;

use std::path::{Path, PathBuf};

use whitted::gpu::Renderer;
use whitted::parity;
use whitted::scene::{self, Scene};
use whitted::{Frame, Kernel, Request};

const SIZE: u32 = 96;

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

fn check_scene(ctx: &Renderer, path: &Path, samples: u32) -> Result<String, String> {
    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
    check(ctx, &stem, &format!("{stem}-{samples}spp"), &test_scene(path, samples))
}

/// `parity::check` with the chaotic scenes' larger mask allowance and failure images in the
/// test's failure directory.
fn check(ctx: &Renderer, stem: &str, name: &str, s: &Scene) -> Result<String, String> {
    parity::check(ctx, name, s, parity::max_masked_for(stem), Some(&common::failure_dir()))
}

fn parity(samples: u32) {
    let Some(ctx) = common::gpu() else { return };
    parity_on(ctx, samples);
}

fn parity_on(ctx: &Renderer, samples: u32) {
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

/// The same parity check with triangle hits found through the driver's acceleration structures
/// (`--accel driver`, register copies off so every triangle scene uses them), where the adapter
/// has ray queries. The scenes with triangles must report that path, so the check cannot pass
/// by running the BVH.
#[test]
fn parity_through_the_drivers_structures() {
    let Some(driver) = common::driver() else { return };
    let s = test_scene(Path::new("scenes/sierpinski.toml"), 1);
    let r = common::on(driver, &s).unwrap();
    assert_eq!(
        common::gpu_stats(&r).variant.accel,
        whitted::gpu::Accel::Driver,
        "{:?}",
        common::gpu_stats(&r).variant.triangles
    );
    parity_on(driver, 1);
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
        let (_, counts) = common::cpu(&s);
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
        let special = common::on_with(ctx, &s, Kernel::Specialised).unwrap();
        let general = common::on_with(ctx, &s, Kernel::General).unwrap();
        let differing = special
            .film
            .pixels
            .iter()
            .zip(&general.film.pixels)
            .filter(|(a, b)| a.map(f32::to_bits) != b.map(f32::to_bits))
            .count();
        assert_eq!(differing, 0, "{}: {differing} pixels differ between the kernels", path.display());
        assert_eq!(special.stats.counts, general.stats.counts, "{}", path.display());
        assert!(special.census == general.census, "{}: the pixel censuses differ", path.display());
    }
}

/// A render's pixels as bits, each with its census, for exact comparisons.
fn bits(r: &Frame) -> Vec<[u32; 4]> {
    r.film.pixels.iter().zip(&r.census).map(|(p, &c)| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), c]).collect()
}

/// Negative control for the bit-for-bit comparisons: `s` rendered at depth 0 differs from
/// `full`, its render at the scene's depth, so a comparison that passed was able to fail.
fn assert_depth_zero_differs(ctx: &Renderer, s: &Scene, full: &[[u32; 4]], name: &str) {
    let mut shallow = s.clone();
    shallow.render.max_depth = 0;
    let c = common::on(ctx, &shallow).unwrap();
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
            let a = common::on(&several, &s).unwrap();
            let b = common::on(&single, &s).unwrap();
            assert!(bits(&a) == bits(&b), "{name}, {samples} spp: the CPU- and GPU-adapter kernels differ");
            assert_eq!(a.stats.counts, b.stats.counts, "{name}, {samples} spp");
            assert_depth_zero_differs(ctx, &s, &bits(&a), name);
        }
    }
}

/// Ties between triangles are settled by their index, not by the order a path meets them in:
/// the register path meets triangles in index order, the BVH walk in an order set by the ray's
/// octant (and, within a leaf, from the last slot down). In tests/data/tie_on_a_shared_edge.toml
/// two triangles of different colours share an edge that 64 eye rays pass through exactly; both
/// paths give the same image. Negative control: the same scene with the two triangles listed the
/// other way round differs on that edge, so those pixels are real ties, which a path that kept
/// the first triangle it met would give to the other colour (40 of them did, before the rule).
#[test]
fn a_tie_on_a_shared_edge_goes_the_same_way_on_both_paths() {
    let Some(registers) = common::gpu_with(|t| t.register_copies = true) else { return };
    let walk = common::gpu_with(|t| t.register_copies = false).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tie_on_a_shared_edge.toml");
    let s = scene::load_file(&path).unwrap();
    let a = common::on(&registers, &s).unwrap();
    let b = common::on(&walk, &s).unwrap();
    assert!(bits(&a) == bits(&b), "the register path and the BVH walk settle the ties differently");
    let mut swapped = s.clone();
    swapped.triangles.reverse();
    let c = common::on(&walk, &swapped).unwrap();
    let moved = bits(&b).iter().zip(bits(&c)).filter(|(x, y)| **x != *y).count();
    assert!(moved >= 32, "only {moved} pixels changed with the triangles' order: no ties to settle");
}

/// Tiles and film bands change nothing: a render cut into many small tiles (each dispatch binding
/// its own band of film rows, partial tiles at the right and bottom) equals the one-tile render
/// bit for bit, with the same counts, also with an 8x12 workgroup of one row per invocation,
/// which makes the tile side a multiple of 24 (as a multiple of the larger dimension alone, the
/// 36 these tiles aim at, each tile's last column of workgroups rendered 4 columns of the next
/// tile over again). An x side that is not a multiple of lavapipe's 8 lanes would show the
/// rule as well, but made the BVH walk of the time run to Mesa 22.3.6's loop limit and drop
/// pixels (docs/lavapipe.md).
/// Run to run, too: the same render again on the same renderer (its pipeline from the cache) and
/// on a fresh one (a new device, a pipeline built anew) is the same bits.
/// Negative control: the same comparison tells a depth-0 render from the full one.
#[test]
fn tiled_renders_match_the_one_tile_render() {
    let Some(ctx) = common::gpu() else { return };
    let fresh = common::gpu_with(|_| {}).unwrap();
    let tiny_tiles = common::gpu_with(|t| t.samples_per_tile = 64).unwrap();
    let odd_groups =
        common::gpu_with(|t| (t.workgroup, t.rows_per_invocation, t.samples_per_tile) = ((8, 12), 1, 36 * 36 * 2))
            .unwrap();
    for name in ["four_orbs.toml", "sierpinski.toml"] {
        let mut s = scene::load_file(&Path::new("scenes").join(name)).unwrap();
        s.resize(203, 101);
        s.render.samples = 2;
        let whole = common::on(ctx, &s).unwrap();
        assert_eq!(whole.stats.counts.eye, 203 * 101 * 2, "{name}");
        for (what, r) in [("again", ctx), ("on a fresh renderer", &fresh)] {
            let again = common::on(r, &s).unwrap();
            assert!(
                bits(&again) == bits(&whole) && again.stats.counts == whole.stats.counts,
                "{name}: rendered {what}, it differs"
            );
        }
        for (what, r) in [("small tiles", &tiny_tiles), ("8x12 workgroups", &odd_groups)] {
            let tiled = common::on(r, &s).unwrap();
            assert!(
                common::gpu_stats(&tiled).tiles >= 4 && common::gpu_stats(&whole).tiles == 1,
                "{name}, {what}: {} and {} tiles",
                common::gpu_stats(&tiled).tiles,
                common::gpu_stats(&whole).tiles
            );
            assert!(bits(&tiled) == bits(&whole), "{name}, {what}: the tiled render differs");
            assert_eq!(tiled.stats.counts, whole.stats.counts, "{name}, {what}");
        }
        assert_depth_zero_differs(ctx, &s, &bits(&whole), name);
    }
}

/// Passes of samples change nothing: a render whose tiles take several dispatches, each tracing
/// some of every pixel's samples and continuing the sums the last left in the film
/// (`Tuning::samples_per_invocation`), equals the render of every sample in one dispatch bit
/// for bit, census and counts included: passes of one sample, of three (the last one short) and
/// of the adapter's own tuning (on CPU adapters four over four rows), also in a window that cuts
/// tiles short. Negative control: the same comparison tells a depth-0 render from the full one.
#[test]
fn renders_in_passes_match_the_one_pass_render() {
    use whitted::output::Window;
    let Some(ctx) = common::gpu() else { return };
    let one_pass = common::gpu_with(|t| (t.rows_per_invocation, t.samples_per_invocation) = (1, u32::MAX)).unwrap();
    let of = |n| common::gpu_with(|t| (t.rows_per_invocation, t.samples_per_invocation) = (1, n)).unwrap();
    let (ones, threes) = (of(1), of(3));
    for name in ["four_orbs.toml", "sierpinski.toml"] {
        let mut s = scene::load_file(&Path::new("scenes").join(name)).unwrap();
        s.resize(67, 45);
        s.render.samples = 8;
        let whole = common::on(&one_pass, &s).unwrap();
        assert_eq!(whole.stats.counts.eye, 67 * 45 * 8, "{name}");
        for (what, r) in [("passes of 1", &ones), ("passes of 3", &threes), ("the adapter's tuning", ctx)] {
            let passes = common::on(r, &s).unwrap();
            assert!(bits(&passes) == bits(&whole), "{name}, {what}: the render in passes differs");
            assert_eq!(passes.stats.counts, whole.stats.counts, "{name}, {what}");
            let window = Window::crop(5, 3, 50, 41, 67, 45).unwrap();
            let part = whitted::Backend::Gpu(r).render(&Request::new(&s).window(window)).unwrap();
            assert_eq!(part.stats.counts.eye, 45 * 38 * 8, "{name}, {what}: the window");
            for y in 0..38 {
                for x in 0..45 {
                    let (i, j) = ((y * 45 + x) as usize, ((y + 3) * 67 + x + 5) as usize);
                    assert!(
                        part.film.pixels[i].map(f32::to_bits) == whole.film.pixels[j].map(f32::to_bits)
                            && part.census[i] == whole.census[j],
                        "{name}, {what}: the window's pixel ({x}, {y}) differs"
                    );
                }
            }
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
        let m = s.add_material(common::matte(1.0, 0.0, DVec3::new(0.2, 0.6, 0.9)));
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
    common::on(&shared, &a).unwrap();
    let after_a = common::on(&shared, &b).unwrap();
    let fresh = common::on(&fresh_renderer(), &b).unwrap();
    assert!(bits(&after_a) == bits(&fresh), "the second scene reused the first one's kernel");
    // Negative control: the two scenes' images differ, so a reused kernel would show.
    let a_alone = common::on(&fresh_renderer(), &a).unwrap();
    assert!(bits(&a_alone) != bits(&fresh), "the two test scenes render alike");
}

/// Spheres in the BVH (`Tuning::bvh_spheres_from`) render what the flat sphere list does, bit
/// for bit, with the general and the specialised kernel: the same sphere test on the same data,
/// met in another order. The grids have shadows (the any-hit walk) and mirrors, and sizes on
/// both sides of the register path's limit and the small-scene block's. Each also passes parity
/// against the CPU reference with the default tuning. Negative control: depth 0 differs.
#[test]
fn spheres_in_the_bvh_match_the_flat_list_bit_for_bit() {
    use whitted::gpu::TrianglePath;
    let Some(ctx) = common::gpu() else { return };
    let flat = common::gpu_with(|t| t.bvh_spheres_from = usize::MAX).unwrap();
    let in_bvh = common::gpu_with(|t| t.bvh_spheres_from = 1).unwrap();
    for n in [5, 40, 100] {
        let s = whitted::fixtures::grid_scene(n, 64);
        let name = format!("grid of {n} spheres");
        for kernel in [Kernel::General, Kernel::Specialised] {
            let a = common::on_with(&flat, &s, kernel).unwrap();
            let b = common::on_with(&in_bvh, &s, kernel).unwrap();
            assert!(
                matches!(common::gpu_stats(&a).variant.triangles, TrianglePath::None),
                "{name}: {:?}",
                common::gpu_stats(&a).variant.triangles
            );
            assert!(
                matches!(common::gpu_stats(&b).variant.triangles, TrianglePath::Bvh { spheres, .. } if spheres as usize == n),
                "{name}: {:?}",
                common::gpu_stats(&b).variant.triangles
            );
            assert!(b.stats.counts.shadow > 0 && b.stats.counts.reflected > 0, "{name}: {:?}", b.stats.counts);
            assert!(bits(&a) == bits(&b), "{name}, {kernel:?} kernel: the BVH render differs from the flat one");
            assert_eq!(a.stats.counts, b.stats.counts, "{name}");
            if kernel == Kernel::Specialised {
                assert_depth_zero_differs(&in_bvh, &s, &bits(&b), &name);
            }
        }
        match check(ctx, "sphere_grid", &name, &s) {
            Ok(r) => eprintln!("{r}"),
            Err(e) => panic!("{e}"),
        }
    }
}

/// More exact cylinders and disks than the register path holds (8 solid cylinders, 24 quadrics,
/// tilted, some mirrors, on a plane under a shadowing light, with a mirror rectangle behind):
/// by default they are in the BVH (24 is past `Tuning::bvh_spheres_from`, which quadrics share)
/// and the rectangle's two triangles are tested one by one beside it (`FLAT_TRIANGLES`), and
/// they match the CPU reference (`parity::check`). With the quadrics in the flat list instead
/// (read from storage) the triangles are in the BVH; both ways, with the specialised and the
/// general kernel, all four render the same image bit for bit with the same counts: the same
/// tests on the same data, met in another order. Negative control: depth 0 differs.
#[test]
fn quadrics_beyond_the_registers_keep_parity() {
    use whitted::gpu::TrianglePath;
    let Some(ctx) = common::gpu() else { return };
    let mut objects = String::new();
    for k in 0..8 {
        let (x, z) = ((k % 4) as f64 * 2.5 - 3.75, (k / 4) as f64 * 3.0 - 6.0);
        let material = if k % 3 == 0 { "mirror" } else { "red" };
        objects.push_str(&format!(
            "[[objects]]\ntype = \"cylinder\"\ny0 = 0.0\ny1 = {}\nradius = 0.8\nsolid = true\nmaterial = \"{material}\"\n\
             transform = {{ rotate_x = {}, rotate_z = {}, translate = [{x}, 0.5, {z}] }}\n\n",
            1.0 + 0.3 * k as f64,
            10.0 * k as f64,
            7.0 * k as f64 - 20.0
        ));
    }
    let text = format!(
        "[render]\nwidth = {SIZE}\nheight = {SIZE}\nmax_depth = 3\n\n[camera]\neye = [0.0, 6.0, 9.0]\nlook_at = [0.0, 0.5, -4.0]\nfov = 60.0\n\n\
         [[lights]]\ntype = \"point\"\nposition = [4.0, 10.0, 6.0]\nls = 3.0\nshadows = true\n\n\
         [materials.red]\ntype = \"phong\"\nka = 0.2\nkd = 0.7\ncd = [0.9, 0.2, 0.1]\nks = 0.3\nexp = 20.0\n\n\
         [materials.mirror]\ntype = \"reflective\"\nka = 0.1\nkd = 0.2\ncd = [0.5, 0.5, 0.5]\nkr = 0.7\n\n\
         [materials.floor]\ntype = \"matte\"\nka = 0.3\nkd = 0.6\ncd = [0.8, 0.8, 0.8]\n\n\
         [[objects]]\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nmaterial = \"floor\"\n\n\
         [[objects]]\ntype = \"rectangle\"\np0 = [-6.0, 0.0, -9.0]\na = [12.0, 0.0, 0.0]\nb = [0.0, 5.0, 0.0]\nmaterial = \"mirror\"\n\n{objects}"
    );
    let s = scene::load_str(&text, Path::new("cylinders.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((s.quadrics.len(), s.triangles.len()), (24, 2));
    match check(ctx, "quadrics", "24 quadrics", &s) {
        Ok(r) => eprintln!("{r}"),
        Err(e) => panic!("{e}"),
    }
    let flat = common::gpu_with(|t| t.bvh_spheres_from = usize::MAX).unwrap();
    let special = common::on_with(ctx, &s, Kernel::Specialised).unwrap();
    let path = common::gpu_stats(&special).variant.triangles;
    assert!(matches!(path, TrianglePath::Bvh { quadrics: 24, flat: true, .. }), "24 quadrics: {path:?}");
    assert!(special.stats.counts.shadow > 0 && special.stats.counts.reflected > 0, "{:?}", special.stats.counts);
    for (renderer, tree) in [(ctx, "in the BVH"), (&flat, "in the flat list")] {
        for kernel in [Kernel::Specialised, Kernel::General] {
            let r = common::on_with(renderer, &s, kernel).unwrap();
            assert!(bits(&r) == bits(&special), "24 quadrics {tree}, {kernel:?} kernel: the image differs");
            assert_eq!(r.stats.counts, special.stats.counts, "24 quadrics {tree}, {kernel:?} kernel");
        }
    }
    let path = common::gpu_stats(&common::on(&flat, &s).unwrap()).variant.triangles;
    let tree_of_two = TrianglePath::Bvh { triangles: 2, flat: false, spheres: 0, quadrics: 0, nodes: 1 };
    assert_eq!(path, tree_of_two, "24 quadrics in the flat list");
    assert_depth_zero_differs(ctx, &s, &bits(&special), "24 quadrics");
}

/// The BVH walk's two forms of load (`Tuning::bvh_texels`: storage buffers, or textures, which
/// lavapipe before Mesa 23 runs faster) read the same words, so they render the same image bit
/// for bit with the same counts: triangles in the BVH (Sierpinski), and spheres in it (the
/// slot references), with the general and the specialised kernel, both walks (shadows). Each
/// render reports the form it ran. Negative control: depth 0 differs.
#[test]
fn texel_loads_match_buffer_loads_bit_for_bit() {
    use whitted::gpu::TrianglePath;
    if common::gpu().is_none() {
        return;
    }
    let sierpinski = test_scene(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/sierpinski.toml")), 1);
    let grid = whitted::fixtures::grid_scene(40, 64);
    for (name, s, spheres_from) in [("sierpinski", &sierpinski, usize::MAX), ("grid of 40 spheres", &grid, 1)] {
        let with = |texels| {
            common::gpu_with(|t| {
                t.bvh_texels = texels;
                t.bvh_spheres_from = spheres_from.min(t.bvh_spheres_from);
            })
            .unwrap()
        };
        let (buffers, texels) = (with(false), with(true));
        for kernel in [Kernel::General, Kernel::Specialised] {
            let a = common::on_with(&buffers, s, kernel).unwrap();
            let b = common::on_with(&texels, s, kernel).unwrap();
            let (va, vb) = (&common::gpu_stats(&a).variant, &common::gpu_stats(&b).variant);
            assert!(matches!(vb.triangles, TrianglePath::Bvh { .. }), "{name}: {:?}", vb.triangles);
            assert_eq!((va.bvh_loads.form, vb.bvh_loads.form), ("buffers", "texels"), "{name}");
            assert!(b.stats.counts.shadow > 0, "{name}: {:?}", b.stats.counts);
            assert!(bits(&a) == bits(&b), "{name}, {kernel:?} kernel: the texel render differs from the buffer one");
            assert_eq!(a.stats.counts, b.stats.counts, "{name}");
            if kernel == Kernel::Specialised {
                assert_depth_zero_differs(&texels, s, &bits(&b), name);
            }
        }
    }
}
