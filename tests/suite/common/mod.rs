//! Shared helpers for the integration tests: scene builders (struct literals of the resolved
//! `Scene`, no TOML), a render entry point per back end, and comparators with stated tolerances.
//!
//! Every test that could run on more than one back end loops over `BACKENDS` and takes its
//! tolerance from the `Backend`, so adding the GPU is one enum variant, one match arm in
//! `render` and one entry in `BACKENDS`.

// Each test crate uses a different subset of these helpers.
#![allow(dead_code)]

use glam::DVec3;
use whitted::compare::{Tolerance, compare, compare_uniform, write_diff_images};
use whitted::film::Film;
use whitted::scene::{
    Camera, Light, LightKind, Material, MaterialKind, Plane, Projection, RenderSettings, Rgb, SamplerKind, Scene,
    Sphere, Tonemap, Triangle,
};
use whitted::stats::RayCounts;
use whitted::{Frame, Kernel, Renderer, Request};

mod skip;
pub use skip::{Reason, skip};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The f64 reference tracer (`whitted::Backend::Cpu`).
    Cpu,
    /// The WGSL kernel on the adapter wgpu finds (`whitted::gpu`), lavapipe in CI.
    Gpu,
    /// The same kernel finding triangle hits through the driver's acceleration structures
    /// (`--accel driver`), where the adapter has ray queries (Mesa 25 lavapipe in CI).
    Driver,
}

/// The back ends every multi-back-end test runs on: the CPU always, the GPU where `gpu()` has
/// one (it fails the test when there is none, unless `WHITTED_SKIP_GPU=1`), and the driver's
/// structures where `driver()` has them.
pub fn backends() -> Vec<Backend> {
    let mut v = vec![Backend::Cpu];
    if gpu().is_some() {
        v.push(Backend::Gpu);
    }
    if driver().is_some() {
        v.push(Backend::Driver);
    }
    v
}

static DRIVER: std::sync::OnceLock<Option<whitted::gpu::Renderer>> = std::sync::OnceLock::new();

/// A renderer on the shared device that finds triangle hits through the driver's acceleration
/// structures, with the register copies off so that a mesh of a few triangles goes through them
/// too; `None` where the adapter has no ray queries, as Mesa 22's lavapipe has none (a `skip`
/// for each test that asks, which fails under CI=true unless .ci/run declared it).
pub fn driver() -> Option<&'static whitted::gpu::Renderer> {
    DRIVER
        .get_or_init(|| {
            let shared = gpu()?;
            if !shared.context().ray_query {
                return None;
            }
            let mut t = *shared.tuning();
            t.register_copies = false;
            Some(
                whitted::gpu::Renderer::with_tuning(shared.context().clone(), t)
                    .with_accel(whitted::gpu::AccelChoice::Driver),
            )
        })
        .as_ref()
        .or_else(|| {
            if let Some(g) = gpu() {
                let a = &g.context().adapter;
                skip(
                    Reason::NoRayQueries,
                    "the driver-structure half",
                    &format!("{} ({}) has no ray queries", a.name, a.driver),
                );
            }
            None
        })
}

static GPU: std::sync::OnceLock<Result<whitted::gpu::Renderer, String>> = std::sync::OnceLock::new();

/// Set to 1 to run the suite without a GPU adapter: the GPU halves of the tests are then
/// skipped, each saying so (`skip`; under CI=true only where .ci/run declared `no-adapter`).
/// Without it, a missing adapter fails every GPU test, so a machine without Vulkan cannot pass
/// the suite by testing nothing.
pub const SKIP_GPU_VAR: &str = "WHITTED_SKIP_GPU";

/// The renderer this test binary shares, on the adapter wgpu finds (lavapipe in CI). `None` only
/// when there is no adapter and `WHITTED_SKIP_GPU=1` is set (a `skip`, which fails under CI=true
/// unless declared); with no adapter otherwise the calling test fails with the reason.
pub fn gpu() -> Option<&'static whitted::gpu::Renderer> {
    let r = GPU.get_or_init(|| {
        whitted::gpu::Renderer::new()
            .inspect(|r| {
                let a = &r.context().adapter;
                eprintln!("GPU tests run on {} ({}, {})", a.name, a.backend, a.driver);
            })
            .map_err(|e| e.to_string())
    });
    match r {
        Ok(r) => Some(r),
        Err(e) => {
            if std::env::var(SKIP_GPU_VAR).is_ok_and(|v| v == "1") {
                skip(Reason::NoAdapter, "the GPU half", &format!("{SKIP_GPU_VAR}=1 and no adapter: {e}"));
                return None;
            }
            panic!("no GPU adapter for the GPU tests: {e}. To run only the CPU tests, set {SKIP_GPU_VAR}=1.")
        }
    }
}

/// A renderer on the shared device with another tuning (rows per invocation, register copies,
/// tile size): the way tests show that tuning never changes an image.
pub fn gpu_with(tune: impl FnOnce(&mut whitted::gpu::Tuning)) -> Option<whitted::gpu::Renderer> {
    let shared = gpu()?;
    let mut t = *shared.tuning();
    tune(&mut t);
    Some(whitted::gpu::Renderer::with_tuning(shared.context().clone(), t))
}

/// Relative tolerance of the f64 CPU tracer against a closed form. Its arithmetic is good to
/// ~1e-15 here; what limits it is the f32 film (rounding 2^-24 ~ 6e-8), so 1e-6 is tight.
pub const CPU_REL_TOL: f64 = 1e-6;
/// Relative tolerance for the f32 GPU kernel against a closed form. On lavapipe the worst error
/// seen in these tests is ~6e-8 relative (a few f32 roundings, even after 64 mirror bounces);
/// 1e-5 leaves room for adapters with less accurate division and pow.
pub const GPU_REL_TOL: f64 = 1e-5;

/// f32's unit roundoff, 2^-24.
pub const F32_U: f64 = f32::EPSILON as f64 / 2.0;

/// Scale/translation invariance on the GPU, for a scene whose largest Phong exponent is
/// `max_exp`. The host subtracts the eye in f64 before packing f32, so a translated scene packs
/// to the same f32 values (measured: 0 difference); a scaled one differs by the f32 rounding of
/// the scaled coordinates, which moves each unit direction and normal by a few ulps and so a
/// cosine by up to about 4 U. A highlight (r.wo)^exp multiplies that relative error by exp, so
/// the expected relative error is exp * 4 U (exp 50: 1.2e-5, as measured: 1.02e-5 scaled by
/// 1e-3, 1.22e-5 by 1e3); the tolerance is twice that. No pixel may be outside it.
pub fn gpu_invariance_rel_tol(max_exp: f64) -> f64 {
    2.0 * max_exp.max(1.0) * 4.0 * F32_U
}
pub const GPU_INVARIANCE_OUTLIER_FRACTION: f64 = 0.0;

impl Backend {
    /// The library's back end this one renders on (the GPU ones on this binary's shared
    /// renderers).
    pub fn library(self) -> whitted::Backend<'static> {
        match self {
            Backend::Cpu => whitted::Backend::Cpu,
            Backend::Gpu => whitted::Backend::Gpu(gpu().expect("GPU backend without a renderer")),
            Backend::Driver => whitted::Backend::Gpu(driver().expect("driver backend without a renderer")),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
            Backend::Driver => "gpu, driver structures",
        }
    }

    /// Relative tolerance against a closed-form value.
    pub fn rel_tol(self) -> f64 {
        match self {
            Backend::Cpu => CPU_REL_TOL,
            Backend::Gpu | Backend::Driver => GPU_REL_TOL,
        }
    }

    /// (relative tolerance, fraction of pixels allowed outside it) for comparing two renders of
    /// the same scene moved or scaled. The CPU traces in f64 in world coordinates: moving a
    /// scene of size ~10 by 1e5 perturbs positions by ~1e-11 relative, far below the f32 film's
    /// rounding, and no pixel centre of a 64x64 image lies that close to an edge, so every pixel
    /// must match to the closed-form tolerance.
    /// `max_exp` is the scene's largest Phong exponent (`gpu_invariance_rel_tol`).
    pub fn invariance_tol(self, max_exp: f64) -> (f64, f64) {
        match self {
            Backend::Cpu => (CPU_REL_TOL, 0.0),
            Backend::Gpu | Backend::Driver => (gpu_invariance_rel_tol(max_exp), GPU_INVARIANCE_OUTLIER_FRACTION),
        }
    }
}

/// `scene` rendered whole on `renderer`, or why not.
pub fn on(renderer: &Renderer, scene: &Scene) -> Result<Frame, whitted::Error> {
    whitted::Backend::Gpu(renderer).render(&Request::new(scene))
}

/// `scene` rendered whole on `renderer` with `kernel`, or why not.
pub fn on_with(renderer: &Renderer, scene: &Scene, kernel: Kernel) -> Result<Frame, whitted::Error> {
    whitted::Backend::Gpu(renderer).render(&Request::new(scene).kernel(kernel))
}

/// What only the GPU reports of `frame`, which a GPU back end rendered.
pub fn gpu_stats(frame: &Frame) -> &whitted::render::GpuStats {
    frame.stats.gpu.as_ref().expect("a frame the GPU rendered")
}

/// `scene` rendered whole by the CPU reference.
pub fn on_cpu(scene: &Scene) -> Frame {
    whitted::Backend::Cpu.render(&Request::new(scene)).unwrap_or_else(|e| panic!("the CPU reference: {e}"))
}

/// `scene`'s film and ray counts from the CPU reference, unchecked (a test of non-finite
/// samples needs them as they are).
pub fn cpu(scene: &Scene) -> (Film, RayCounts) {
    let f = on_cpu(scene);
    (f.film, f.stats.counts)
}

/// Renders `request` on `backend` and checks the result is finite: no sample came out NaN/inf
/// (`counts.nonfinite == 0`) and every film pixel is finite.
pub fn render_request(backend: Backend, request: &Request) -> (Film, RayCounts) {
    let scene = request.scene;
    let frame = backend.library().render(request).unwrap_or_else(|e| panic!("{}: {e}", backend.name()));
    let (film, counts) = (frame.film, frame.stats.counts);
    assert_eq!(counts.nonfinite, 0, "{}: {} non-finite samples", backend.name(), counts.nonfinite);
    assert_eq!((film.width, film.height), (scene.render.width, scene.render.height));
    assert_eq!(film.pixels.len(), (film.width * film.height) as usize);
    if let Some((i, p)) = film.pixels.iter().enumerate().find(|(_, p)| !p.iter().all(|c| c.is_finite())) {
        panic!("{}: pixel {i} is not finite: {p:?}", backend.name());
    }
    (film, counts)
}

/// Renders `scene` whole on `backend`, checked as `render_request` checks it.
pub fn render(backend: Backend, scene: &Scene) -> (Film, RayCounts) {
    render_request(backend, &Request::new(scene))
}

// ---------------------------------------------------------------------------------------------
// Scene builders

/// A camera at `eye` looking at `look_at`, with the book's basis (`Camera::new`).
pub fn camera(projection: Projection, eye: DVec3, look_at: DVec3, up: DVec3, pixel_size: f64) -> Camera {
    Camera::new(projection, eye, look_at, up, pixel_size).expect("a camera with a view direction and an up")
}

/// A pinhole at `eye` looking down `-z` (u = +x, v = +y, w = +z), exactly axis-aligned.
pub fn pinhole_down_z(eye: DVec3, view_distance: f64, pixel_size: f64) -> Camera {
    Camera { projection: Projection::Pinhole { view_distance }, eye, u: DVec3::X, v: DVec3::Y, w: DVec3::Z, pixel_size }
}

/// An empty `width` x `height` scene: one sample per pixel (the pixel centre), max_depth 0,
/// black background and no ambient light.
pub fn scene(width: u32, height: u32, camera: Camera) -> Scene {
    let render = RenderSettings { width, height, sampler: SamplerKind::Regular, max_depth: 0, ..Default::default() };
    Scene::new(render, camera)
}

pub fn matte(ka: f64, kd: f64, cd: Rgb) -> Material {
    Material { ka, kd, cd, ..Material::unlit(MaterialKind::Matte) }
}

pub fn phong(ka: f64, kd: f64, cd: Rgb, ks: f64, cs: Rgb, exp: f64) -> Material {
    Material { kind: MaterialKind::Phong, ks, cs, exp, ..matte(ka, kd, cd) }
}

/// Suffern's Reflective: a Phong part plus a perfect mirror `kr * cr`.
pub fn reflective(phong_part: Material, kr: f64, cr: Rgb) -> Material {
    Material { kind: MaterialKind::Reflective, kr, cr, ..phong_part }
}

/// A pure mirror: ka = kd = ks = 0, so only `kr * cr * (reflected radiance)` is seen.
pub fn mirror(kr: f64, cr: Rgb) -> Material {
    reflective(phong(0.0, 0.0, DVec3::ONE, 0.0, DVec3::ONE, 1.0), kr, cr)
}

pub fn emissive(emission: Rgb) -> Material {
    Material { kind: MaterialKind::Emissive, emission, ..matte(0.0, 0.0, DVec3::ZERO) }
}

pub fn point_light(position: DVec3, radiance: Rgb, shadows: bool) -> Light {
    Light { kind: LightKind::Point { position }, radiance, shadows }
}

pub fn sphere(center: DVec3, radius: f64, material: u32) -> Sphere {
    Sphere { center, radius, material, casts_shadows: true }
}

pub fn plane(point: DVec3, normal: DVec3, material: u32) -> Plane {
    Plane { point, normal: normal.normalize(), material, casts_shadows: true }
}

pub fn triangle(v: [DVec3; 3], material: u32) -> Triangle {
    Triangle { v, normals: None, material, casts_shadows: true }
}

/// The two triangles of the parallelogram `p0`, `p0 + a`, `p0 + a + b`, `p0 + b`.
pub fn rectangle(p0: DVec3, a: DVec3, b: DVec3, material: u32) -> [Triangle; 2] {
    [triangle([p0, p0 + a, p0 + a + b], material), triangle([p0, p0 + a + b, p0 + b], material)]
}

/// Two parallel mirrors z = -1 and z = +1 with the pinhole camera at the origin between them
/// looking down -z. Each mirror has the local term `L_local = ka * cd * La` (kd = ks = 0, no
/// lights) and mirror weight `kr` (cr = 1). Every eye ray, head-on at the centre or oblique,
/// bounces between the planes until max_depth; the background is never seen.
pub fn parallel_mirrors(size: u32, ka: f64, cd: Rgb, la: Rgb, kr: f64, max_depth: u32) -> Scene {
    let mut s = scene(size, size, pinhole_down_z(DVec3::ZERO, 1.0, 0.4 / size as f64));
    s.render.max_depth = max_depth;
    s.render.background = DVec3::splat(100.0);
    s.ambient = la;
    let m = s.add_material(reflective(matte(ka, 0.0, cd), kr, DVec3::ONE));
    s.planes.push(plane(DVec3::new(0.0, 0.0, -1.0), DVec3::Z, m));
    s.planes.push(plane(DVec3::new(0.0, 0.0, 1.0), -DVec3::Z, m));
    s
}

// ---------------------------------------------------------------------------------------------
// Comparisons, all through `whitted::compare` (each has a negative control in the tests that
// use it)

pub fn rgb(p: [f32; 3]) -> DVec3 {
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

/// `Ok` when every channel of `actual` is within `rel * max(|expected|, REL_FLOOR)` of
/// `expected`; otherwise a message naming the first channel outside.
pub fn check_rgb(actual: [f32; 3], expected: Rgb, rel: f64) -> Result<(), String> {
    Tolerance::relative(rel).check(expected.to_array(), actual, Tonemap::Clamp)
}

/// `check_rgb` over every pixel of `film` against one uniform expected value.
pub fn check_uniform(film: &Film, expected: Rgb, rel: f64) -> Result<(), String> {
    compare_uniform(expected.to_array(), film, Tonemap::Clamp, &Tolerance::relative(rel)).require_all_within()
}

/// Compares two images of the same size on linear radiance: a pixel is an outlier when some
/// channel differs by more than `rel * max(|expected|, REL_FLOOR)`; `Ok` when outliers are at
/// most `max_outlier_fraction` of the pixels.
pub fn compare_images(actual: &Film, expected: &Film, rel: f64, max_outlier_fraction: f64) -> Result<(), String> {
    if (actual.width, actual.height) != (expected.width, expected.height) {
        return Err(format!(
            "size {}x{} differs from {}x{}",
            actual.width, actual.height, expected.width, expected.height
        ));
    }
    let c = compare(expected, actual, None, Tonemap::Clamp, &Tolerance::relative(rel));
    let outliers = c.pixels - c.within;
    let allowed = (max_outlier_fraction * c.pixels as f64).floor() as usize;
    if outliers > allowed {
        let ((x, y), why) = c.first_outside.unwrap_or(((0, 0), String::new()));
        return Err(format!(
            "{outliers} of {} pixels differ (allowed {allowed}); first: pixel ({x}, {y}): {why}",
            c.pixels
        ));
    }
    Ok(())
}

/// The largest relative difference of any channel, relative as `Tolerance::relative` measures
/// it (to the expected value, floored at `compare::REL_FLOOR`).
pub fn max_relative_error(actual: &Film, expected: &Film) -> f64 {
    actual
        .pixels
        .iter()
        .zip(&expected.pixels)
        .flat_map(|(a, e)| {
            (0..3)
                .map(move |k| (a[k] as f64 - e[k] as f64).abs() / (e[k] as f64).abs().max(whitted::compare::REL_FLOOR))
        })
        .fold(0.0, f64::max)
}

/// Where failed comparisons leave their images.
pub fn failure_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("failures")
}

/// Writes expected / actual / |difference| (`whitted::compare::write_diff_images`) under the
/// test temp dir, for a failed comparison, and returns where they went.
pub fn write_failure_images(name: &str, actual: &Film, expected: &Film, settings: &RenderSettings) -> String {
    let dir = failure_dir();
    if let Err(e) = write_diff_images(&dir, name, expected, actual, settings) {
        eprintln!("could not write the images of {name}: {e}");
    }
    dir.display().to_string()
}

/// `compare_images`, panicking with the message (and writing the images) on failure.
pub fn assert_images_match(
    name: &str,
    actual: &Film,
    expected: &Film,
    rel: f64,
    outliers: f64,
    settings: &RenderSettings,
) {
    if let Err(msg) = compare_images(actual, expected, rel, outliers) {
        let dir = write_failure_images(name, actual, expected, settings);
        panic!("{name}: {msg} (images in {dir})");
    }
}

// ---------------------------------------------------------------------------------------------
// Random inputs and closed meshes

#[allow(unused_imports)]
pub use whitted::fixtures::{Rng, zero_area_triangles};

/// The icosphere of `level` with every vertex moved radially (0.75..1.25) and sideways (up to
/// 0.05, about a third of a level-2 edge): irregular triangles, but neighbours still share
/// bit-identical vertices, so the mesh stays closed around the origin.
#[allow(unused_imports)]
pub use whitted::scene::shapes::{edges, icosphere};

pub fn jittered_icosphere(level: u32, rng: &mut Rng) -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let (verts, faces) = icosphere(level);
    let jittered = verts.iter().map(|&v| v * rng.range(0.75, 1.25) + 0.05 * rng.in_ball()).collect();
    (jittered, faces)
}

/// The mesh as flat-shaded triangles of one material.
pub fn mesh_triangles(verts: &[DVec3], faces: &[[usize; 3]], material: u32) -> Vec<Triangle> {
    faces.iter().map(|f| triangle(f.map(|i| verts[i]), material)).collect()
}

/// An `up` vector for a camera looking along `w`: the coordinate axis least aligned with it.
pub fn up_for(w: DVec3) -> DVec3 {
    let a = w.abs();
    if a.x <= a.y && a.x <= a.z {
        DVec3::X
    } else if a.y <= a.z {
        DVec3::Y
    } else {
        DVec3::Z
    }
}

/// The book's Transparent with no local term (ka = kd = ks = 0): only its mirror part `kr`
/// (white) and its transmitted ray `kt / eta^2` are seen.
/// The book's Dielectric (ch. 28) of relative index `ior` (eta_in / eta_out) with filters
/// `cf_in` and `cf_out`, and no Phong part: only its Fresnel children return light.
pub fn dielectric(ior: f64, cf_in: DVec3, cf_out: DVec3) -> Material {
    Material { kind: MaterialKind::Dielectric, ior, cf_in, cf_out, ..phong(0.0, 0.0, DVec3::ONE, 0.0, DVec3::ONE, 1.0) }
}

pub fn glass(kr: f64, kt: f64, ior: f64) -> Material {
    Material {
        kind: MaterialKind::Transparent,
        kr,
        cr: DVec3::ONE,
        kt,
        ior,
        ..phong(0.0, 0.0, DVec3::ONE, 0.0, DVec3::ONE, 1.0)
    }
}
