//! Twins tested as twins (issue 14, item 4): each WGSL function that has a Rust twin runs on the
//! GPU over a batch of inputs and is compared with its twin case by case, so that a drift in one
//! function fails the test named after it instead of moving a few pixels of a whole image.
//!
//! A test module is `shader::module_source(&[the files it needs])` plus one small file of
//! test-only entry points from tests/twins/, which read cases from a storage buffer and write
//! results to another (`Kernel`). Every comparator also runs on a deliberately changed shader (a
//! `variant`, made by string replacement) or input, and must reject it (`must_fail`).
//!
//! Integer functions (sample positions, the 64-bit counters) must agree bit for bit. Floating-
//! point ones are held to bounds derived from the operations the shader performs, by running
//! error analysis (`E`): the twin's value is carried along the shader's formula in f64 with a
//! bound on how far the shader's f32 result can be from it, each operation adding the error WGSL
//! allows it. Both sides get the same inputs (f32 values, widened exactly for the twin) wherever
//! the twin's interface allows; where it takes f64 values that the kernel sees rounded (the
//! shading inputs), the rounding is part of the bound. Where a decision on the way (hit or miss,
//! which root, lit or not) is within its bound of its threshold, the two may legitimately decide
//! differently: those cases are counted, and only they may flip.

mod common;

use std::cmp::Ordering;

use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use wgpu::util::DeviceExt;
use whitted::camera::Ray;
use whitted::cpu::intersect::{self as cpu, T_MAX, TMin, occluded, spawn_origin};
use whitted::gpu::pack::{GpuSettings, GpuSphere, GpuTriangle, NO_NORMALS};
use whitted::gpu::shader;
use whitted::sampling;
use whitted::scene::{Camera, Light, LightKind, Plane, Projection, RayOffset, Scene, Sphere, Triangle};

use common::Rng;

const SAMPLING: &str = include_str!("twins/sampling.wgsl");
const INTERSECT: &str = include_str!("twins/intersect.wgsl");
const CAMERA: &str = include_str!("twins/camera.wgsl");
const SHADE: &str = include_str!("twins/shade.wgsl");
const COUNTERS: &str = include_str!("twins/counters.wgsl");

// ---------------------------------------------------------------------------------------------
// The harness

/// The kernel's files `roots` and what they need, plus a harness file of entry points.
fn module(roots: &[&str], harness: &str) -> String {
    format!("{}// ---- harness ----\n{harness}", shader::module_source(roots))
}

/// `source` with `from` replaced by `to`, for a negative control. `from` must occur exactly once:
/// a control whose replacement found nothing would pass for the wrong reason.
fn variant(source: &str, from: &str, to: &str) -> String {
    assert_eq!(source.matches(from).count(), 1, "negative control: {from:?} should occur once in the module");
    source.replacen(from, to, 1)
}

/// A negative control: the comparator must reject the altered run (`what` says how it was
/// altered). The rejection is printed, to show that it failed for the intended reason.
fn must_fail<T>(result: Result<T, String>, what: &str) {
    match result {
        Ok(_) => panic!("negative control: {what} went unnoticed"),
        Err(e) => eprintln!("negative control ({what}) rejected: {}", e.chars().take(400).collect::<String>()),
    }
}

/// A buffer bound in group 0.
enum Data<'a> {
    Uniform(&'a [u8]),
    Read(&'a [u8]),
    /// Starts with these bytes; read back after the dispatch.
    ReadWrite(&'a [u8]),
}

const WORKGROUP: u32 = 64;

/// One harness entry point, built: its pipeline under an explicit layout of exactly the
/// bindings it is given (all in group 0), for dispatching on several sets of buffers of those
/// kinds (building is what costs on lavapipe: over a second for the shading module).
struct Kernel {
    entry: String,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

fn binding_type(data: &Data) -> wgpu::BufferBindingType {
    match data {
        Data::Uniform(_) => wgpu::BufferBindingType::Uniform,
        Data::Read(_) => wgpu::BufferBindingType::Storage { read_only: true },
        Data::ReadWrite(_) => wgpu::BufferBindingType::Storage { read_only: false },
    }
}

impl Kernel {
    /// Builds `entry` of the WGSL module `source` with the override `constants`, for bindings
    /// like `bindings`. A shader or pipeline error panics with wgpu's message.
    fn new(source: &str, entry: &str, constants: &[(&str, f64)], bindings: &[(u32, Data)]) -> Kernel {
        let device = &common::gpu().expect("a kernel needs a GPU").context().device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(entry),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
            .iter()
            .map(|(binding, data)| wgpu::BindGroupLayoutEntry {
                binding: *binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: binding_type(data),
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(entry), entries: &entries });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(entry),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions { constants, zero_initialize_workgroup_memory: true },
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            panic!("{entry}: {e}");
        }
        Kernel { entry: entry.to_string(), layout, pipeline }
    }

    /// Runs over `cases` invocations (workgroups of 64 in x) with `bindings` and returns what
    /// each read-write buffer holds afterwards, in binding-list order.
    fn dispatch(&self, bindings: &[(u32, Data)], cases: usize) -> Vec<Vec<u8>> {
        let ctx = common::gpu().expect("a kernel needs a GPU").context();
        let (device, entry) = (&ctx.device, Some(self.entry.as_str()));
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let buffers: Vec<wgpu::Buffer> = bindings
            .iter()
            .map(|(_, data)| {
                let (contents, usage) = match data {
                    Data::Uniform(b) => (*b, wgpu::BufferUsages::UNIFORM),
                    Data::Read(b) => (*b, wgpu::BufferUsages::STORAGE),
                    Data::ReadWrite(b) => (*b, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC),
                };
                assert!(!contents.is_empty(), "{}: empty binding", self.entry);
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: entry, contents, usage })
            })
            .collect();
        let entries: Vec<wgpu::BindGroupEntry> = bindings
            .iter()
            .zip(&buffers)
            .map(|((binding, _), buffer)| wgpu::BindGroupEntry {
                binding: *binding,
                resource: buffer.as_entire_binding(),
            })
            .collect();
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: entry,
            layout: &self.layout,
            entries: &entries,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups((cases as u32).div_ceil(WORKGROUP), 1, 1);
        }
        let staging: Vec<wgpu::Buffer> = bindings
            .iter()
            .zip(&buffers)
            .filter(|((_, data), _)| matches!(data, Data::ReadWrite(_)))
            .map(|(_, buffer)| {
                let s = device.create_buffer(&wgpu::BufferDescriptor {
                    label: entry,
                    size: buffer.size(),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                encoder.copy_buffer_to_buffer(buffer, 0, &s, 0, buffer.size());
                s
            })
            .collect();
        let submission = ctx.queue.submit([encoder.finish()]);
        for s in &staging {
            s.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        }
        device.poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: None }).expect("GPU wait");
        if let Some(e) = pollster::block_on(scope.pop()) {
            panic!("{}: {e}", self.entry);
        }
        staging.iter().map(|s| s.slice(..).get_mapped_range().expect("mapped readback").to_vec()).collect()
    }
}

/// Builds `entry` of `source` and runs it once (`Kernel::new`, `Kernel::dispatch`).
fn run(source: &str, entry: &str, constants: &[(&str, f64)], bindings: &[(u32, Data)], cases: usize) -> Vec<Vec<u8>> {
    Kernel::new(source, entry, constants, bindings).dispatch(bindings, cases)
}

/// `run` with one read-only case buffer at binding 20 and an output of `out_stride` bytes per
/// case at binding 21, returned as `T`s.
fn run_cases<T: Pod>(source: &str, entry: &str, constants: &[(&str, f64)], cases: &[u8], n: usize) -> Vec<T> {
    let out = vec![0u8; n * std::mem::size_of::<T>()];
    let bufs = run(source, entry, constants, &[(20, Data::Read(cases)), (21, Data::ReadWrite(&out))], n);
    bytemuck::pod_collect_to_vec(&bufs[0])
}

fn f3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

fn d3(a: [f32; 3]) -> DVec3 {
    DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

/// Rounds a direction to f32 (no longer exactly unit; both sides get the same one).
fn round_dir(d: DVec3) -> [f32; 3] {
    f3(d.normalize())
}

// ---------------------------------------------------------------------------------------------
// Running error analysis

/// f32's unit roundoff (the shader's) plus f64's (the twin's). The twin evaluates the same
/// formula in f64 (or one with as many operations), with an error 2^29 times smaller than the
/// shader's; adding its roundoff to every step makes each bound below cover both, so the bound
/// is on |shader - twin| rather than on |shader - exact|.
const U: f64 = f32::EPSILON as f64 / 2.0 + f64::EPSILON / 2.0;
/// WGSL's accuracy for f32 (WGSL spec, "Floating Point Accuracy"), in units of U of the result;
/// one ULP of x is at most 2 U |x|. `+`, `-`, `*`: correctly rounded, 1 (a fused multiply-add
/// rounds once, within the same bound). `x / y`: 2.5 ULP, so 5. `sqrt`: 1 / inverseSqrt(x), 2 ULP
/// then 2.5 ULP, 9 and second-order terms, so 10. `dot(a, b)` is the sum of products (each
/// product and each addition rounded), `length(a)` is sqrt(dot(a, a)), `normalize(a)` is
/// a / length(a). pow is in `pow`.
const K_DIV: f64 = 5.0;
const K_SQRT: f64 = 10.0;

/// A value along the shader's formula: `v` as the twin computes it (f64), `e` a bound on how far
/// the shader's f32 result can be from the twin's.
#[derive(Clone, Copy, Debug)]
struct E {
    v: f64,
    e: f64,
}

const ZERO: E = E { v: 0.0, e: 0.0 };

impl E {
    /// An input both sides see exactly (an f32, widened for the twin).
    fn exact(v: f64) -> E {
        E { v, e: 0.0 }
    }
    /// An input the twin has as `v` and the shader as f32(v).
    fn rounded(v: f64) -> E {
        E { v, e: U * v.abs() }
    }
    /// The result `v` of an operation whose inputs' errors propagate to at most `prop`, rounded
    /// with `k` units of roundoff of its (perturbed) result.
    fn op(v: f64, prop: f64, k: f64) -> E {
        E { v, e: prop + k * U * (v.abs() + prop) }
    }
    fn neg(self) -> E {
        E { v: -self.v, e: self.e }
    }
    fn abs(self) -> E {
        E { v: self.v.abs(), e: self.e }
    }
    /// 2 x: exact in binary floating point.
    fn twice(self) -> E {
        E { v: 2.0 * self.v, e: 2.0 * self.e }
    }
    fn add(self, o: E) -> E {
        E::op(self.v + o.v, self.e + o.e, 1.0)
    }
    fn sub(self, o: E) -> E {
        E::op(self.v - o.v, self.e + o.e, 1.0)
    }
    fn mul(self, o: E) -> E {
        E::op(self.v * o.v, self.v.abs() * o.e + o.v.abs() * self.e + self.e * o.e, 1.0)
    }
    /// |a'/b' - a/b| <= (e_a + |a/b| e_b) / (|b| - e_b) when |b| > e_b; unbounded otherwise.
    fn div(self, o: E) -> E {
        let v = self.v / o.v;
        let room = o.v.abs() - o.e;
        let prop = if room > 0.0 { (self.e + v.abs() * o.e) / room } else { f64::INFINITY };
        E::op(v, prop, K_DIV)
    }
    /// |sqrt(a) - sqrt(b)| <= min(sqrt(|a - b|), |a - b| / sqrt(b)); a negative value (possible
    /// only within its bound of zero here) is taken as zero.
    fn sqrt(self) -> E {
        let v = self.v.max(0.0).sqrt();
        let prop = if v > 0.0 { self.e.sqrt().min(self.e / v) } else { (self.e + (-self.v).max(0.0)).sqrt() };
        E::op(v, prop, K_SQRT)
    }
    fn min(self, o: E) -> E {
        E { v: self.v.min(o.v), e: self.e.max(o.e) }
    }
    fn max(self, o: E) -> E {
        E { v: self.v.max(o.v), e: self.e.max(o.e) }
    }
    /// Either this value or zero, as a decision within its bound may give: the midpoint, with a
    /// bound that covers both.
    fn or_zero(self) -> E {
        E { v: 0.5 * self.v, e: 0.5 * self.v.abs() + self.e }
    }
}

/// How `a` compares with `b` where the shader and the twin must agree on it: `None` when their
/// values are within their bounds of each other (either side of the comparison may then win).
fn order(a: E, b: E) -> Option<Ordering> {
    let slack = a.e + b.e;
    if slack == 0.0 || (a.v - b.v).abs() > slack { a.v.partial_cmp(&b.v) } else { None }
}
fn lt(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o == Ordering::Less)
}
fn gt(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o == Ordering::Greater)
}
fn le(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o != Ordering::Greater)
}
fn ge(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o != Ordering::Less)
}
fn eq(a: E, b: E) -> Option<bool> {
    order(a, b).map(|o| o == Ordering::Equal)
}

/// Kleene's three-valued `or` and `and` (None: undecided).
fn or(a: Option<bool>, b: Option<bool>) -> Option<bool> {
    match (a, b) {
        (Some(true), _) | (_, Some(true)) => Some(true),
        (Some(false), Some(false)) => Some(false),
        _ => None,
    }
}
fn and(a: Option<bool>, b: Option<bool>) -> Option<bool> {
    match (a, b) {
        (Some(false), _) | (_, Some(false)) => Some(false),
        (Some(true), Some(true)) => Some(true),
        _ => None,
    }
}

/// `a || b || ...` over three-valued conditions.
fn or_all(conds: impl Iterator<Item = Option<bool>>) -> Option<bool> {
    let mut acc = Some(false);
    for c in conds {
        acc = or(acc, c);
    }
    acc
}

/// `err <= bound`, false for NaN.
fn within(err: f64, bound: f64) -> bool {
    err <= bound
}

type V = [E; 3];

fn exact3(a: [f32; 3]) -> V {
    a.map(|x| E::exact(x as f64))
}
fn rounded3(a: DVec3) -> V {
    a.to_array().map(E::rounded)
}
fn vadd(a: V, b: V) -> V {
    [0, 1, 2].map(|i| a[i].add(b[i]))
}
fn vsub(a: V, b: V) -> V {
    [0, 1, 2].map(|i| a[i].sub(b[i]))
}
fn vscale(s: E, a: V) -> V {
    a.map(|x| s.mul(x))
}
fn vneg(a: V) -> V {
    a.map(E::neg)
}
/// The sum of three products in any order: gamma(3) = 3U / (1 - 3U) of the sum of magnitudes.
fn dot(a: V, b: V) -> E {
    let (mut v, mut prop, mut mag) = (0.0, 0.0, 0.0);
    for i in 0..3 {
        let p = a[i].v.abs() * b[i].e + b[i].v.abs() * a[i].e + a[i].e * b[i].e;
        v += a[i].v * b[i].v;
        prop += p;
        mag += (a[i].v * b[i].v).abs() + p;
    }
    E { v, e: prop + 3.0 * U / (1.0 - 3.0 * U) * mag }
}
fn normalize(a: V) -> V {
    let len = dot(a, a).sqrt();
    a.map(|x| x.div(len))
}
fn values(a: V) -> DVec3 {
    DVec3::new(a[0].v, a[1].v, a[2].v)
}
fn bounds(a: V) -> DVec3 {
    DVec3::new(a[0].e, a[1].e, a[2].e)
}

/// pow(x, y) for x > 0 as WGSL allows it: exp2(y * log2(x)), log2 within 2^-21 absolute on
/// [0.5, 2] and 3 ULP elsewhere, the product rounded once, exp2 within 3 + 2 |z| ULP; plus the
/// inputs' errors, through the corners of their box (pow is monotonic in each argument).
fn pow(x: E, y: E) -> E {
    let v = x.v.powf(y.v);
    let (lo, hi) = ((x.v - x.e).max(0.0), x.v + x.e);
    let corners = [lo.powf(y.v - y.e), lo.powf(y.v + y.e), hi.powf(y.v - y.e), hi.powf(y.v + y.e)];
    let top = corners.iter().fold(v, |m, &c| m.max(c));
    let prop = corners.iter().fold(0.0f64, |m, &c| m.max((c - v).abs()));
    let rel = if lo > 0.0 {
        let lg = lo.log2().abs().max(hi.log2().abs());
        let z = (y.v.abs() + y.e) * lg;
        let e_log = 2f64.powi(-21).max(6.0 * U * lg);
        let e_z = (y.v.abs() + y.e) * e_log + U * z;
        let ulps = (6.0 + 4.0 * z) * U;
        (2f64.powf(e_z) - 1.0) * (1.0 + ulps) + ulps
    } else {
        // x may be 0 or tiny: the result lies in [0, top], up to exp2's error, which for any
        // |z| < 2^10 is under (6 + 4 * 2^10) U < 3e-4.
        3e-4
    };
    E { v, e: prop + top * rel }
}

// ---------------------------------------------------------------------------------------------
// 1. Sample positions, bit for bit

/// Pixels: the corners of the largest image, powers of two and beyond (the seed hashes any u32),
/// and random ones, small and full-range.
fn sample_pixels(rng: &mut Rng) -> Vec<(u32, u32)> {
    let mut p = vec![
        (0, 0),
        (1, 0),
        (0, 1),
        (7, 9),
        (16383, 16383),
        (16383, 0),
        (65535, 65535),
        (1 << 31, 12345),
        (12345, (1 << 31) - 1),
        (u32::MAX, u32::MAX),
        (u32::MAX, 0),
    ];
    for _ in 0..40 {
        p.push(((rng.next_u64() % 16384) as u32, (rng.next_u64() % 16384) as u32));
        p.push((rng.next_u64() as u32, (rng.next_u64() >> 32) as u32));
    }
    p
}

/// Every sample of every count in `counts` for each pixel and sampler: (sampler, samples, m, n)
/// and (s, px, py, 0), m x n = grid(samples) as the host packs it.
fn sample_cases() -> Vec<[u32; 8]> {
    let mut rng = Rng(11);
    let pixels = sample_pixels(&mut rng);
    // Square, full non-square grids (2 = 1x2, 3 = 1x3, 6 = 2x3, 12 = 3x4) and grids with an
    // unfilled last row (5, 7).
    let counts = [1u32, 2, 3, 4, 5, 6, 7, 12, 16, 64];
    let mut cases = Vec::new();
    for sampler in 0..3 {
        for (k, &(px, py)) in pixels.iter().enumerate() {
            let mut these = counts.to_vec();
            if k < 3 {
                these.push(4096); // the most a scene may ask for, in a few pixels
            }
            for samples in these {
                let (m, n) = sampling::grid(samples);
                for s in 0..samples {
                    cases.push([sampler, samples, m, n, s, px, py, 0]);
                }
            }
        }
    }
    cases
}

/// The shader's (sample_fixed, sample_unit bits) against src/sampling.rs, bit for bit.
fn check_samples(cases: &[[u32; 8]], out: &[[u32; 4]]) -> Result<String, String> {
    assert_eq!(cases.len(), out.len());
    let mut bad = 0;
    let mut first = None;
    for (c, o) in cases.iter().zip(out) {
        let [sampler, samples, _, _, s, px, py, _] = *c;
        let fixed = sampling::sample_fixed(sampler, samples, s, px, py);
        let unit = sampling::sample_unit(sampler, samples, s, px, py);
        let want = [fixed.0, fixed.1, (unit.0 as f32).to_bits(), (unit.1 as f32).to_bits()];
        if *o != want {
            bad += 1;
            first.get_or_insert_with(|| {
                format!(
                    "sampler {sampler}, {samples} samples, s {s}, pixel ({px}, {py}): shader {o:x?}, twin {want:x?}"
                )
            });
        }
    }
    match first {
        None => Ok(format!("{} sample positions identical", cases.len())),
        Some(f) => Err(format!("{bad} of {} sample positions differ; first: {f}", cases.len())),
    }
}

fn gpu_samples(source: &str, cases: &[[u32; 8]]) -> Vec<[u32; 4]> {
    run_cases(source, "twin_samples", &[], bytemuck::cast_slice(cases), cases.len())
}

#[test]
fn sample_fixed_and_sample_unit_bit_for_bit() {
    if common::gpu().is_none() {
        return;
    }
    let cases = sample_cases();
    let source = module(&["sampling.wgsl"], SAMPLING);
    match check_samples(&cases, &gpu_samples(&source, &cases)) {
        Ok(summary) => eprintln!("sample_fixed/sample_unit: {summary}"),
        Err(e) => panic!("sample_fixed/sample_unit (shaders/sampling.wgsl) drifted from src/sampling.rs: {e}"),
    }
    // Negative control: one of the jitter salts changed by one bit.
    let changed = variant(&source, "jitter_hash(s, p, 0x711ad6a5u) % w;", "jitter_hash(s, p, 0x711ad6a4u) % w;");
    must_fail(check_samples(&cases, &gpu_samples(&changed, &cases)), "a jitter salt changed by one bit");
}

/// (x, y, z): edge values, then random words.
fn hash_cases() -> Vec<[u32; 4]> {
    let mut rng = Rng(12);
    let mut cases: Vec<[u32; 4]> =
        [0, 1, 2, 0x7fff_ffff, 0x8000_0000, 0x9e37_79b9, u32::MAX].iter().map(|&x| [x, x ^ 1, !x, 0]).collect();
    for _ in 0..20_000 {
        let w = rng.next_u64();
        cases.push([w as u32, (w >> 32) as u32, rng.next_u64() as u32, 0]);
    }
    cases
}

fn check_hashes(cases: &[[u32; 4]], out: &[[u32; 4]]) -> Result<String, String> {
    for (c, o) in cases.iter().zip(out) {
        let want =
            [sampling::lowbias32(c[0]), sampling::pixel_seed(c[0], c[1]), sampling::jitter_hash(c[0], c[1], c[2]), 0];
        if *o != want {
            return Err(format!(
                "input {c:x?}: shader (lowbias32, pixel_seed, jitter_hash) {:x?}, twin {:x?}",
                &o[..3],
                &want[..3]
            ));
        }
    }
    Ok(format!("{} inputs identical", cases.len()))
}

#[test]
fn lowbias32_pixel_seed_and_jitter_hash_bit_for_bit() {
    if common::gpu().is_none() {
        return;
    }
    let cases = hash_cases();
    let source = module(&["sampling.wgsl"], SAMPLING);
    let gpu = |s: &str| run_cases::<[u32; 4]>(s, "twin_hashes", &[], bytemuck::cast_slice(&cases), cases.len());
    match check_hashes(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("lowbias32/pixel_seed/jitter_hash: {summary}"),
        Err(e) => panic!("the hashes in shaders/sampling.wgsl drifted from src/sampling.rs: {e}"),
    }
    // Negative control: lowbias32's second multiplier changed in its last bit.
    let changed = variant(&source, "x *= 0x846ca68bu;", "x *= 0x846ca68au;");
    must_fail(check_hashes(&cases, &gpu(&changed)), "lowbias32 multiplier changed by one bit");
}

/// (i, l, p): lengths from 1 (where the permutation is trivial) through the grid sizes a
/// sampler uses to large ones, every index of the small ones.
fn permute_cases() -> Vec<[u32; 4]> {
    let mut rng = Rng(13);
    let mut cases = Vec::new();
    let seeds = [0u32, 1, 0xdead_beef, u32::MAX, 0x8000_0000];
    for l in [1u32, 2, 3, 4, 5, 6, 7, 8, 12, 16, 63, 64, 65] {
        for &p in &seeds {
            for i in 0..l {
                cases.push([i, l, p, 0]);
            }
        }
        for _ in 0..50 {
            let p = rng.next_u64() as u32;
            for i in 0..l {
                cases.push([i, l, p, 0]);
            }
        }
    }
    for l in [4096u32, 65_536, 1 << 20, 1_000_003, 1 << 31, u32::MAX] {
        for _ in 0..500 {
            cases.push([(rng.next_u64() % l as u64) as u32, l, rng.next_u64() as u32, 0]);
        }
    }
    cases
}

fn check_permute(cases: &[[u32; 4]], out: &[[u32; 4]]) -> Result<String, String> {
    for (c, o) in cases.iter().zip(out) {
        let want = sampling::permute(c[0], c[1], c[2]);
        if o[0] != want {
            return Err(format!("permute({}, {}, {:#x}): shader {}, twin {want}", c[0], c[1], c[2], o[0]));
        }
    }
    Ok(format!("{} permutations identical", cases.len()))
}

#[test]
fn permute_bit_for_bit() {
    if common::gpu().is_none() {
        return;
    }
    let cases = permute_cases();
    let source = module(&["sampling.wgsl"], SAMPLING);
    let gpu = |s: &str| run_cases::<[u32; 4]>(s, "twin_permute", &[], bytemuck::cast_slice(&cases), cases.len());
    match check_permute(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("permute: {summary}"),
        Err(e) => panic!("permute (shaders/sampling.wgsl) drifted from src/sampling.rs: {e}"),
    }
    // Negative control: the last multiplier of the hash changed.
    let changed = variant(&source, "i *= 0xc860a3dfu;", "i *= 0xc860a3dbu;");
    must_fail(check_permute(&cases, &gpu(&changed)), "permute multiplier changed");
}

// ---------------------------------------------------------------------------------------------
// 2. Ray/primitive intersection

/// What the shader must return for one case, by the bounds.
#[derive(Clone, Copy, Debug)]
struct Expect {
    /// Some(hit?) when decided; None when some decision on the way is within its bound of its
    /// threshold, and then `why` names the first.
    hit: Option<bool>,
    why: &'static str,
    /// t, with its bound, for comparing when both sides hit; None when an undecided choice (of
    /// root, say) can give the two sides different hits.
    t: Option<E>,
    /// For a ray undecided at a sphere's silhouette or a triangle's edge: how far it passes from
    /// it, and the half-width of the undecided band there, in radii or in the triangle's longest
    /// (sheared) edge, to first order.
    edge: Option<(f64, f64)>,
}

/// Follows the shader's branches, noting the first one that is undecided.
struct Path {
    why: Option<&'static str>,
    t_comparable: bool,
    edge: Option<(f64, f64)>,
}

impl Path {
    fn new() -> Path {
        Path { why: None, t_comparable: true, edge: None }
    }
    /// The branch the shader takes on `c`: its decided value, or the twin's (`guess`) noting why.
    fn take(&mut self, c: Option<bool>, guess: bool, why: &'static str) -> bool {
        c.unwrap_or_else(|| {
            self.why.get_or_insert(why);
            guess
        })
    }
    /// As `take`, for a choice after which the two sides' t may differ by more than its bound.
    fn choose(&mut self, c: Option<bool>, guess: bool, why: &'static str) -> bool {
        if c.is_none() {
            self.t_comparable = false;
        }
        self.take(c, guess, why)
    }
    fn end(&self, hit: bool, t: Option<E>) -> Expect {
        Expect {
            hit: if self.why.is_some() { None } else { Some(hit) },
            why: self.why.unwrap_or(""),
            t: if self.t_comparable { t } else { None },
            edge: self.edge,
        }
    }
}

/// The first decided-true or, failing that, undecided condition of an `a || b || ...`.
fn any(conds: &[(Option<bool>, bool, &'static str)], path: &mut Path) -> bool {
    let v = or_all(conds.iter().map(|c| c.0));
    let guess = conds.iter().any(|c| c.1);
    let why = conds.iter().find(|c| c.0.is_none()).map_or("", |c| c.2);
    path.take(v, guess, why)
}

/// One ray with its t_max, in the harness's layout (tests/twins/intersect.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct RayIn {
    o: [f32; 3],
    t_max: f32,
    d: [f32; 3],
    _pad: u32,
}

impl RayIn {
    fn ray(&self) -> Ray {
        Ray { o: d3(self.o), d: d3(self.d) }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct SphereCase {
    ray: RayIn,
    s: GpuSphere,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct PlaneCase {
    ray: RayIn,
    pl: whitted::gpu::pack::GpuPlane,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct TriangleCase {
    ray: RayIn,
    tri: GpuTriangle,
}

const FAR: f32 = 1e18; // intersect.wgsl T_MAX

/// The twin's t_min under each strategy, and the shader's (the f32 of the book's constants).
fn t_min(book: bool, pick: fn(&TMin) -> f64) -> (f64, E) {
    let t = pick(&TMin::of(if book { RayOffset::BookEpsilon } else { RayOffset::ErrorBound }));
    (t, E::rounded(t))
}

/// `sphere_t` by the bounds. Ray Tracing Gems ch. 7, as in intersect.wgsl, step by step.
fn sphere_expect(c: &SphereCase, t_min: E) -> Expect {
    let (o, d, ctr) = (exact3(c.ray.o), exact3(c.ray.d), exact3(c.s.center));
    let r = E::exact(c.s.radius as f64);
    let t_max = E::exact(c.ray.t_max as f64);
    let f = vsub(o, ctr);
    let b = dot(f, d);
    let l = vsub(f, vscale(b, d));
    let r2 = r.mul(r);
    let disc = r2.sub(dot(l, l));
    let mut path = Path::new();
    // The silhouette: the discriminant within its bound of zero. disc = r^2 - |l|^2, so the ray
    // passes |disc| / 2r from it and the band is disc's bound over 2r (first order).
    let r2v = 2.0 * r.v * r.v;
    if lt(disc, ZERO).is_none() {
        path.edge = Some((disc.v.abs() / r2v, disc.e / r2v));
    }
    if path.take(lt(disc, ZERO), disc.v < 0.0, "silhouette") {
        return path.end(false, None);
    }
    let cc = dot(f, f).sub(r2);
    let root = disc.sqrt();
    // q = -b - sign(b) root. With b's sign undecided the shader may take either branch; both give
    // the same two roots, along different formulas, so both are followed and their bounds merged.
    let roots = |negative_b: bool, path: &mut Path| -> Option<E> {
        let q = if negative_b { b.neg().sub(root.neg()) } else { b.neg().sub(root) };
        if path.take(eq(q, ZERO), q.v == 0.0, "q = 0") {
            return None;
        }
        let cq = cc.div(q);
        let (t0, t1) = (cq.min(q), cq.max(q));
        let near = path.choose(gt(t0, t_min), t0.v > t_min.v, "root near t_min");
        Some(if near { t0 } else { t1 })
    };
    let t = match lt(b, ZERO) {
        Some(neg) => roots(neg, &mut path),
        None => match (roots(false, &mut path), roots(true, &mut path)) {
            (Some(a), Some(b)) => Some(E { v: a.v, e: a.e.max(b.e + (b.v - a.v).abs()) }),
            _ => {
                path.choose(None, false, "b = 0");
                None
            }
        },
    };
    let Some(t) = t else { return path.end(false, None) };
    let ok = and(and(gt(t, t_min), gt(t, ZERO)), lt(t, t_max));
    let hit = path.take(ok, t.v > t_min.v && t.v > 0.0 && t.v < t_max.v, "t near t_min or t_max");
    path.end(hit, Some(t))
}

/// `plane_t` by the bounds.
fn plane_expect(c: &PlaneCase, t_min: E) -> Expect {
    let (o, d, pt, n) = (exact3(c.ray.o), exact3(c.ray.d), exact3(c.pl.point), exact3(c.pl.normal));
    let t_max = E::exact(c.ray.t_max as f64);
    let denom = dot(d, n);
    let num = dot(vsub(pt, o), n);
    let (na, da) = (num.abs(), denom.abs());
    let prod = num.mul(denom);
    let (tmd, tnd) = (t_max.mul(da), t_min.mul(da));
    let mut path = Path::new();
    let miss = any(
        &[
            (eq(denom, ZERO), denom.v == 0.0, "parallel"),
            (le(prod, ZERO), prod.v <= 0.0, "origin in the plane"),
            (ge(na, tmd), na.v >= tmd.v, "t near t_max"),
            (le(na, tnd), na.v <= tnd.v, "t near t_min"),
        ],
        &mut path,
    );
    if miss {
        return path.end(false, Some(num.div(denom)));
    }
    path.end(true, Some(num.div(denom)))
}

/// `triangle_tb` by the bounds: (t, barycentrics).
fn triangle_expect(c: &TriangleCase, t_min: E) -> (Expect, [E; 3]) {
    let (o, d) = (exact3(c.ray.o), exact3(c.ray.d));
    let v = [exact3(c.tri.v0), exact3(c.tri.v1), exact3(c.tri.v2)];
    let t_max = E::exact(c.ray.t_max as f64);
    // ray_shear: the same exact comparisons on both sides, so the same permutation.
    let a = d3(c.ray.d).abs();
    let kz = if a.x > a.y {
        if a.x > a.z { 0 } else { 2 }
    } else if a.y > a.z {
        1
    } else {
        2
    };
    let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
    let dz = d[kz];
    let s = [d[kx].neg().div(dz), d[ky].neg().div(dz), E::exact(1.0).div(dz)];
    let p = v.map(|vi| {
        let r = vsub(vi, o);
        let z = r[kz];
        [r[kx].add(s[0].mul(z)), r[ky].add(s[1].mul(z)), z]
    });
    let edge = |i: usize, j: usize| p[i][0].mul(p[j][1]).sub(p[i][1].mul(p[j][0]));
    let e = [edge(1, 2), edge(2, 0), edge(0, 1)];
    let mut path = Path::new();
    let no_bary = [ZERO; 3];
    let neg = or_all(e.iter().map(|x| lt(*x, ZERO)));
    let pos = or_all(e.iter().map(|x| gt(*x, ZERO)));
    let mixed_guess = e.iter().any(|x| x.v < 0.0) && e.iter().any(|x| x.v > 0.0);
    // An edge function is twice the area of (ray, edge) in the sheared plane: over the edge's
    // length it is the ray's distance from the edge, and its bound over the length the band's.
    let length = |i: usize, j: usize| (p[j][0].v - p[i][0].v).hypot(p[j][1].v - p[i][1].v);
    let lengths = [length(1, 2), length(2, 0), length(0, 1)];
    let longest = lengths.iter().fold(0.0f64, |m, &l| m.max(l));
    for k in 0..3 {
        if order(e[k], ZERO).is_none() {
            let (dist, band) = (e[k].v.abs() / lengths[k] / longest, e[k].e / lengths[k] / longest);
            let (d0, b0) = path.edge.unwrap_or((f64::INFINITY, 0.0));
            path.edge = Some((d0.min(dist), b0.max(band)));
        }
    }
    if path.take(and(neg, pos), mixed_guess, "edge") {
        return (path.end(false, None), no_bary);
    }
    let det = e[0].add(e[1]).add(e[2]);
    if path.take(eq(det, ZERO), det.v == 0.0, "det = 0") {
        return (path.end(false, None), no_bary);
    }
    let t_scaled = e[0].mul(p[0][2]).add(e[1].mul(p[1][2])).add(e[2].mul(p[2][2])).mul(s[2]);
    let (tnd, tmd) = (t_min.mul(det), t_max.mul(det));
    let negative = path.take(lt(det, ZERO), det.v < 0.0, "det = 0");
    let miss = if negative {
        any(
            &[
                (ge(t_scaled, tnd), t_scaled.v >= tnd.v, "t near t_min"),
                (le(t_scaled, tmd), t_scaled.v <= tmd.v, "t near t_max"),
            ],
            &mut path,
        )
    } else {
        any(
            &[
                (le(t_scaled, tnd), t_scaled.v <= tnd.v, "t near t_min"),
                (ge(t_scaled, tmd), t_scaled.v >= tmd.v, "t near t_max"),
            ],
            &mut path,
        )
    };
    let inv = E::exact(1.0).div(det);
    let bary = e.map(|x| x.mul(inv));
    (path.end(!miss, Some(t_scaled.mul(inv))), bary)
}

/// What one comparison found, for the report and for the negative controls.
#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    hits: usize,
    undecided: std::collections::BTreeMap<&'static str, usize>,
    flips: std::collections::BTreeMap<&'static str, usize>,
    /// The largest |shader - twin| / bound over compared t.
    worst: f64,
    /// The widest undecided band at a silhouette or edge, and the farthest from it that a ray
    /// flipped (`Expect::edge`).
    band: f64,
    flip_distance: f64,
}

impl Tally {
    fn summary(&self) -> String {
        format!(
            "{} cases, {} hits; undecided (may flip): {:?}; flipped: {:?}; silhouette/edge band up to {:.1e}, \
             flips up to {:.1e} from it; worst |dt| / bound {:.3}",
            self.cases, self.hits, self.undecided, self.flips, self.band, self.flip_distance, self.worst
        )
    }
}

/// One case: the shader's t (<= 0: miss) against the twin's hit, by the expectation. The twin
/// must agree with the expectation where it is decided too (its formula is the same).
fn check_hit(
    tally: &mut Tally,
    x: &Expect,
    gpu_t: f32,
    twin: Option<f64>,
    case: &dyn std::fmt::Debug,
) -> Result<(), String> {
    tally.cases += 1;
    let gpu_hit = gpu_t > 0.0;
    let what = || format!("case {case:?}: shader t {gpu_t:e}, twin {twin:?}, expected {x:?}");
    if let Some(hit) = x.hit {
        if twin.is_some() != hit {
            return Err(format!("the twin disagrees with the bound analysis: {}", what()));
        }
        if gpu_hit != hit {
            return Err(format!("{} where the bounds decide it: {}", if hit { "missed" } else { "hit" }, what()));
        }
    } else {
        *tally.undecided.entry(x.why).or_default() += 1;
        let (distance, band) = x.edge.unwrap_or((0.0, 0.0));
        tally.band = tally.band.max(band);
        if gpu_hit != twin.is_some() {
            *tally.flips.entry(x.why).or_default() += 1;
            tally.flip_distance = tally.flip_distance.max(distance);
        }
    }
    if let (true, Some(tc), Some(te)) = (gpu_hit, twin, x.t) {
        tally.hits += 1;
        let err = (gpu_t as f64 - tc).abs();
        if !within(err, te.e) || !within((tc - te.v).abs(), te.e) {
            return Err(format!("t off by {err:e} > bound {:e}: {}", te.e, what()));
        }
        if te.e > 0.0 {
            tally.worst = tally.worst.max(err / te.e);
        }
    }
    Ok(())
}

/// Random scale (1e-2..1e3) and a centre up to ~30 scales from the origin.
fn scale_and_centre(rng: &mut Rng) -> (f64, DVec3) {
    let scale = rng.log_uniform(-2.0, 3.0);
    let centre = if rng.f64() < 0.1 { DVec3::ZERO } else { rng.unit_vector() * scale * rng.log_uniform(-1.0, 1.5) };
    (scale, centre)
}

/// A t_max that cuts the hit at `t` close (1e-8..1e-3 relative, either side), or the far
/// default.
fn t_max_near(rng: &mut Rng, t: Option<f64>) -> f32 {
    match t {
        Some(t) if rng.f64() < 0.15 => {
            let k = rng.log_uniform(-8.0, -3.0);
            (t * if rng.f64() < 0.5 { 1.0 + k } else { 1.0 - k }) as f32
        }
        _ => FAR,
    }
}

fn ray_in(o: DVec3, d: DVec3) -> RayIn {
    RayIn { o: f3(o), t_max: FAR, d: round_dir(d), _pad: 0 }
}

fn cpu_sphere(c: &SphereCase) -> Sphere {
    Sphere { center: d3(c.s.center), radius: c.s.radius as f64, material: 0, casts_shadows: true }
}

/// Rays at random spheres: aimed inside, within 1e-8..1e-2 radii of the silhouette (either
/// side), from inside, at random, and from just off the surface (t around the book's 1e-3).
fn sphere_cases() -> Vec<SphereCase> {
    let mut rng = Rng(21);
    let mut cases = Vec::new();
    for i in 0..12_000 {
        let (mut r, mut c) = scale_and_centre(&mut rng);
        let (o, d) = match i % 5 {
            0 => {
                let o = c + r * rng.log_uniform(0.1, 1.5) * rng.unit_vector();
                (o, c + 0.9 * r * rng.in_ball() - o)
            }
            1 => {
                let d = rng.unit_vector();
                let eps = rng.log_uniform(-8.0, -2.0) * if rng.f64() < 0.5 { 1.0 } else { -1.0 };
                let p = c + r * (1.0 + eps) * rng.perpendicular(d);
                (p - r * rng.log_uniform(-0.7, 0.3) * d, d)
            }
            2 => (c + 0.8 * r * rng.in_ball(), rng.unit_vector()),
            3 => (c + r * rng.log_uniform(0.1, 2.0) * rng.unit_vector(), rng.unit_vector()),
            _ => {
                r = rng.range(0.5, 5.0);
                c = rng.unit_vector() * rng.range(0.0, 10.0);
                let n = rng.unit_vector();
                let h = rng.log_uniform(-4.5, -1.5);
                (c + (r + h) * n, -n + 0.5 * rng.perpendicular(n))
            }
        };
        let s = GpuSphere { center: f3(c), radius: r as f32, material: 0, casts_shadows: 1, _pad0: 0, _pad1: 0 };
        let mut case = SphereCase { ray: ray_in(o, d), s };
        let t = cpu::sphere(&cpu_sphere(&case), &case.ray.ray(), FAR as f64).map(|h| h.t);
        case.ray.t_max = t_max_near(&mut rng, t);
        cases.push(case);
    }
    cases
}

fn check_spheres(cases: &[SphereCase], out: &[[f32; 4]], book: bool) -> Result<Tally, String> {
    let (tmin_twin, tmin) = t_min(book, |t| t.sphere);
    let mut tally = Tally::default();
    for (c, o) in cases.iter().zip(out) {
        let twin = cpu::sphere_beyond(&cpu_sphere(c), &c.ray.ray(), tmin_twin, c.ray.t_max as f64).map(|h| h.t);
        check_hit(&mut tally, &sphere_expect(c, tmin), o[0], twin, c)?;
    }
    Ok(tally)
}

fn book_constants(book: bool) -> Vec<(&'static str, f64)> {
    vec![("BOOK_EPSILON", if book { 1.0 } else { 0.0 })]
}

/// A comparator of shader results (one vec4 per case) with the twin, under BOOK_EPSILON or not.
type Check<T> = fn(&[T], &[[f32; 4]], bool) -> Result<Tally, String>;

/// Runs `entry` over `cases` at `binding` under both ray-offset strategies and checks each.
fn intersect_twin<T: Pod + std::fmt::Debug>(
    name: &str,
    source: &str,
    entry: &str,
    binding: u32,
    cases: &[T],
    check: Check<T>,
) -> Result<String, String> {
    let mut report = Vec::new();
    for book in [false, true] {
        let out = vec![0u8; cases.len() * 16];
        let bytes = bytemuck::cast_slice(cases);
        let bufs = run(
            source,
            entry,
            &book_constants(book),
            &[(binding, Data::Read(bytes)), (21, Data::ReadWrite(&out))],
            cases.len(),
        );
        let tally = check(cases, &bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bufs[0]), book)
            .map_err(|e| format!("{name} (BOOK_EPSILON = {book}): {e}"))?;
        report.push(format!("BOOK_EPSILON = {book}: {}", tally.summary()));
    }
    Ok(report.join("\n  "))
}

/// The sphere test of intersect.wgsl against `cpu::intersect::sphere_beyond`, hit or miss and t.
///
/// Bound on t: `sphere_expect` carries the algorithm's steps (f = o - c, b = f.d, l = f - b d,
/// disc = r^2 - l.l, c = f.f - r^2, q = -b - sign(b) sqrt(disc), t = c/q or q) through `E`:
/// f to U |f| per component, b to 4 U |f|, l to about 8 U |f|, so near the silhouette (|l| ~ r)
/// disc = r^2 - l.l to about 16 U r |f| + 5 U r^2; t to a small count of U (|f| + |t|) plus the
/// square root's sensitivity, disc's bound over 2 sqrt(disc), which grows toward the silhouette
/// (there t is ill-conditioned in any precision).
///
/// Band: hit and miss may differ only where disc is within its bound of zero. As disc =
/// r^2 - |l|^2, that is where the ray passes within about 8 U |f| / r radii of the silhouette
/// (under 1e-6 radii for the origins here, a few radii from the centre), or where t is within its
/// bound of t_min or t_max.
#[test]
fn sphere_t_against_cpu_sphere() {
    if common::gpu().is_none() {
        return;
    }
    let cases = sphere_cases();
    let source = module(&["intersect.wgsl"], INTERSECT);
    match intersect_twin("sphere_t", &source, "twin_sphere", 20, &cases, check_spheres) {
        Ok(report) => eprintln!("sphere_t:\n  {report}"),
        Err(e) => panic!("sphere_t (shaders/intersect.wgsl) drifted from cpu::intersect::sphere: {e}"),
    }
    // Negative control: the radius squared 1e-4 too large, which moves the silhouette by 5e-5
    // radii, far outside the band, and every t a little.
    let changed = variant(&source, "let r2 = s.radius * s.radius;", "let r2 = s.radius * s.radius * 1.0001;");
    must_fail(intersect_twin("sphere_t", &changed, "twin_sphere", 20, &cases, check_spheres), "r^2 1e-4 too large");
}

fn cpu_plane(c: &PlaneCase) -> Plane {
    Plane { point: d3(c.pl.point), normal: d3(c.pl.normal), material: 0, casts_shadows: true }
}

/// Rays at random planes: at random, toward the plane, nearly parallel (d.n 1e-7..1e-1 either
/// way), and from just off it (t around the book's 1e-3).
fn plane_cases() -> Vec<PlaneCase> {
    let mut rng = Rng(22);
    let mut cases = Vec::new();
    for i in 0..8_000 {
        let (mut scale, point) = scale_and_centre(&mut rng);
        let n = rng.unit_vector();
        let side = if rng.f64() < 0.5 { 1.0 } else { -1.0 };
        if i % 4 == 3 {
            scale = 1.0;
        }
        let h = if i % 4 == 3 { rng.log_uniform(-4.5, -1.5) } else { scale * rng.log_uniform(-2.0, 1.0) };
        let o = point + side * h * n + scale * rng.range(0.0, 3.0) * rng.perpendicular(n);
        let d = match i % 4 {
            0 => rng.unit_vector(),
            1 => -side * n + rng.range(0.0, 2.0) * rng.perpendicular(n),
            2 => {
                rng.perpendicular(n) + side * rng.log_uniform(-7.0, -1.0) * n * if rng.f64() < 0.5 { 1.0 } else { -1.0 }
            }
            _ => -side * n + 0.5 * rng.perpendicular(n),
        };
        let pl = whitted::gpu::pack::GpuPlane { point: f3(point), material: 0, normal: round_dir(n), casts_shadows: 1 };
        let mut case = PlaneCase { ray: ray_in(o, d), pl };
        let t = cpu::plane(&cpu_plane(&case), &case.ray.ray(), FAR as f64).map(|h| h.t);
        case.ray.t_max = t_max_near(&mut rng, t);
        cases.push(case);
    }
    cases
}

fn check_planes(cases: &[PlaneCase], out: &[[f32; 4]], book: bool) -> Result<Tally, String> {
    let (tmin_twin, tmin) = t_min(book, |t| t.plane);
    let mut tally = Tally::default();
    for (c, o) in cases.iter().zip(out) {
        let twin = cpu::plane_beyond(&cpu_plane(c), &c.ray.ray(), tmin_twin, c.ray.t_max as f64).map(|h| h.t);
        check_hit(&mut tally, &plane_expect(c, tmin), o[0], twin, c)?;
    }
    Ok(tally)
}

/// The plane test of intersect.wgsl against `cpu::intersect::plane_beyond`.
///
/// Bound on t: t = num / denom with num = (point - o).n and denom = d.n, each a rounded
/// difference and a three-term dot product (gamma(3) plus U on the differences, relative to the
/// sums of magnitudes), and a division (5 U): so t's relative bound is about 12 U when neither
/// dot product cancels, more as the ray turns parallel (denom's bound over |denom|).
///
/// Band: hit and miss may differ only where denom is within its bound of zero (parallel), num
/// within its bound (origin in the plane), or t within its bound of t_min or t_max.
#[test]
fn plane_t_against_cpu_plane() {
    if common::gpu().is_none() {
        return;
    }
    let cases = plane_cases();
    let source = module(&["intersect.wgsl"], INTERSECT);
    match intersect_twin("plane_t", &source, "twin_plane", 22, &cases, check_planes) {
        Ok(report) => eprintln!("plane_t:\n  {report}"),
        Err(e) => panic!("plane_t (shaders/intersect.wgsl) drifted from cpu::intersect::plane: {e}"),
    }
    // Negative control: t 1e-5 too large, some fifteen times the bound.
    let changed = variant(&source, "return num / denom;", "return num / denom * 1.00001;");
    must_fail(intersect_twin("plane_t", &changed, "twin_plane", 22, &cases, check_planes), "plane t 1e-5 too large");
}

fn cpu_triangle(c: &TriangleCase) -> Triangle {
    Triangle { v: [d3(c.tri.v0), d3(c.tri.v1), d3(c.tri.v2)], normals: None, material: 0, casts_shadows: true }
}

/// Rays at random well-shaped triangles: aimed inside, within 1e-9..1e-3 scales of an edge
/// (either side), at a vertex exactly, at random, and from just off the surface (t around the
/// book's 1e-4).
fn triangle_cases() -> Vec<TriangleCase> {
    let mut rng = Rng(23);
    let mut cases = Vec::new();
    while cases.len() < 12_000 {
        let i = cases.len();
        let (mut scale, mut centre) = scale_and_centre(&mut rng);
        if i % 5 == 4 {
            scale = rng.range(0.5, 5.0);
            centre = rng.unit_vector() * rng.range(0.0, 10.0);
        }
        let v = [0, 1, 2].map(|_| d3(f3(centre + scale * rng.in_ball())));
        let longest = (0..3).map(|k| (v[(k + 1) % 3] - v[k]).length_squared()).fold(0.0, f64::max);
        let cross = (v[1] - v[0]).cross(v[2] - v[0]);
        if cross.length() < 1e-2 * longest {
            continue;
        }
        let ng = cross.normalize();
        let target = match i % 5 {
            0 | 4 => {
                let w = [0, 1, 2].map(|_| rng.range(0.05, 1.0));
                (w[0] * v[0] + w[1] * v[1] + w[2] * v[2]) / (w[0] + w[1] + w[2])
            }
            1 => {
                let k = (rng.next_u64() % 3) as usize;
                let (a, b, opposite) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
                let on_edge = a + rng.range(0.05, 0.95) * (b - a);
                let inward = (opposite - on_edge).reject_from((b - a).normalize()).normalize();
                let eps = scale * rng.log_uniform(-9.0, -3.0) * if rng.f64() < 0.5 { 1.0 } else { -1.0 };
                on_edge + eps * inward
            }
            2 => v[(rng.next_u64() % 3) as usize],
            _ => centre + scale * rng.in_ball(),
        };
        let (o, d) = match i % 5 {
            3 => (centre + scale * rng.log_uniform(-1.0, 1.0) * rng.unit_vector(), rng.unit_vector()),
            4 => {
                let side = if rng.f64() < 0.5 { 1.0 } else { -1.0 };
                let h = rng.log_uniform(-5.5, -2.5);
                let o = target + h * (side * ng + 0.5 * rng.in_ball());
                (o, target - o)
            }
            _ => {
                let o = target + scale * rng.log_uniform(-1.0, 2.0) * rng.unit_vector();
                (o, target - o)
            }
        };
        let tri = GpuTriangle {
            v0: f3(v[0]),
            material: 0,
            v1: f3(v[1]),
            casts_shadows: 1,
            v2: f3(v[2]),
            normals: NO_NORMALS,
            ng: f3(ng),
            _pad0: 0,
        };
        let mut case = TriangleCase { ray: ray_in(o, d), tri };
        let t = cpu::triangle(&cpu_triangle(&case), &case.ray.ray(), FAR as f64).map(|h| h.t);
        case.ray.t_max = t_max_near(&mut rng, t);
        cases.push(case);
    }
    cases
}

fn check_triangles(cases: &[TriangleCase], out: &[[f32; 4]], book: bool) -> Result<Tally, String> {
    let (tmin_twin, tmin) = t_min(book, |t| t.triangle);
    let mut tally = Tally::default();
    for (c, o) in cases.iter().zip(out) {
        let twin = cpu::triangle_beyond(&cpu_triangle(c), &c.ray.ray(), tmin_twin, c.ray.t_max as f64);
        let (x, bary) = triangle_expect(c, tmin);
        check_hit(&mut tally, &x, o[0], twin.map(|h| h.t), c)?;
        // The barycentrics, through the point they give: each within its bound.
        if let (true, Some(h), Some(_)) = (o[0] > 0.0, twin, x.t) {
            let v = [d3(c.tri.v0), d3(c.tri.v1), d3(c.tri.v2)];
            let p = o[1] as f64 * v[0] + o[2] as f64 * v[1] + o[3] as f64 * v[2];
            let bound: f64 = (0..3).map(|k| bary[k].e * v[k].abs().max_element()).sum::<f64>()
                + 8.0 * f64::EPSILON * (0..3).map(|k| bary[k].v.abs() * v[k].abs().max_element()).sum::<f64>();
            let err = (p - h.p).abs().max_element();
            if !within(err, bound) {
                return Err(format!(
                    "barycentrics {:?} give a point {err:e} from the twin's (bound {bound:e}): case {c:?}",
                    &o[1..]
                ));
            }
        }
    }
    Ok(tally)
}

/// The watertight triangle test of intersect.wgsl (`ray_shear`, `shear_vertex`, `triangle_tb`)
/// against `cpu::intersect::triangle_beyond`: hit or miss, t, and the barycentrics.
///
/// Bound on t: `triangle_expect` carries the shear (three divisions, 5 U each), the sheared
/// vertices (a difference, a product and a sum each), the edge functions (two products and a
/// difference), det (two sums) and t = t_scaled / det through `E`. Near an edge the edge
/// function cancels and its bound is relatively large; t's bound is some tens of U relative,
/// growing with the origin's distance over the triangle's size (the sheared vertices are
/// differences v - o) and as det cancels (a ray grazing the triangle's plane).
///
/// Band: hit and miss may differ only where an edge function is within its bound of zero (the
/// ray within about that bound over the edge's length of the edge, in the sheared plane), det is
/// within its bound of zero, or t within its bound of t_min or t_max.
#[test]
fn triangle_tb_against_cpu_triangle() {
    if common::gpu().is_none() {
        return;
    }
    let cases = triangle_cases();
    let source = module(&["intersect.wgsl"], INTERSECT);
    match intersect_twin("triangle_tb", &source, "twin_triangle", 23, &cases, check_triangles) {
        Ok(report) => eprintln!("triangle_tb:\n  {report}"),
        Err(e) => panic!("triangle_tb (shaders/intersect.wgsl) drifted from cpu::intersect::triangle: {e}"),
    }
    // Negative control: one edge function 1e-4 off, which moves that edge and every t.
    let changed =
        variant(&source, "let e2 = p0.x * p1.y - p0.y * p1.x;", "let e2 = p0.x * p1.y - p0.y * p1.x * 1.0001;");
    must_fail(
        intersect_twin("triangle_tb", &changed, "twin_triangle", 23, &cases, check_triangles),
        "edge function e2 1e-4 off",
    );
}

// ---------------------------------------------------------------------------------------------
// 3. Primary rays

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct CameraCase {
    cam: GpuSettings,
    px: u32,
    py: u32,
    sx: f32,
    sy: f32,
}

/// Random cameras (orthonormal bases rounded to f32, pixel sizes 1e-4..1, view distances
/// 0.1..100), image sizes from 1 to the largest, pixels anywhere in them including the last,
/// and sample positions from the samplers. Pinhole and orthographic alternate.
fn camera_cases() -> Vec<(CameraCase, Camera)> {
    let mut rng = Rng(31);
    let sizes = [1u32, 2, 3, 64, 600, 1023, 16384];
    let mut cases = Vec::new();
    for i in 0..6_000 {
        let w = rng.unit_vector();
        let u = rng.perpendicular(w);
        let (u, v, w) = (f3(u), f3(w.cross(u)), f3(w));
        let pixel_size = rng.log_uniform(-4.0, 0.0) as f32;
        let view_distance = rng.log_uniform(-1.0, 2.0) as f32;
        let pick = |rng: &mut Rng| {
            if rng.f64() < 0.5 { sizes[(rng.next_u64() % 7) as usize] } else { 1 + (rng.next_u64() % 16384) as u32 }
        };
        let (width, height) = (pick(&mut rng), pick(&mut rng));
        let corner = |rng: &mut Rng, n: u32| match rng.next_u64() % 4 {
            0 => 0,
            1 => n - 1,
            _ => (rng.next_u64() % n as u64) as u32,
        };
        let (px, py) = (corner(&mut rng, width), corner(&mut rng, height));
        let samples = 1 + (rng.next_u64() % 64) as u32;
        let s = (rng.next_u64() % samples as u64) as u32;
        let (sx, sy) = sampling::sample_unit((rng.next_u64() % 3) as u32, samples, s, px, py);
        let pinhole = i % 2 == 0;
        let mut settings = GpuSettings::zeroed();
        settings.cam_u = u;
        settings.cam_v = v;
        settings.cam_w = w;
        settings.pixel_size = pixel_size;
        settings.view_distance = if pinhole { view_distance } else { 0.0 };
        settings.projection = if pinhole { 0 } else { 1 };
        settings.width = width;
        settings.height = height;
        let camera = Camera {
            projection: if pinhole {
                Projection::Pinhole { view_distance: view_distance as f64 }
            } else {
                Projection::Orthographic
            },
            eye: rng.in_ball() * 100.0,
            u: d3(u),
            v: d3(v),
            w: d3(w),
            pixel_size: pixel_size as f64,
        };
        cases.push((CameraCase { cam: settings, px, py, sx: sx as f32, sy: sy as f32 }, camera));
    }
    cases
}

/// `primary_ray` by the bounds: (origin, direction), eye-relative.
///
/// xv = s (0.5 (2 px - W) + sx) and yv = s (0.5 (H - 2 py) - sy): the integer parts and halves
/// are exact, then one sum and one product (2 U relative). The point on the view plane is
/// xv u + yv v, two products and a sum per component; the pinhole subtracts d w (a product and a
/// difference) and normalizes (a dot product, sqrt, a division per component). In all, a
/// pinhole direction is within some 25 U of the twin's per component (|d| = 1), an orthographic
/// origin within about 3 U of |xv| + |yv| per component, and its direction, -w, is exact.
fn camera_expect(c: &CameraCase) -> (V, V) {
    let s = E::exact(c.cam.pixel_size as f64);
    let a = 0.5 * (2.0 * c.px as f64 - c.cam.width as f64);
    let b = 0.5 * (c.cam.height as f64 - 2.0 * c.py as f64);
    let xv = s.mul(E::exact(a).add(E::exact(c.sx as f64)));
    let yv = s.mul(E::exact(b).sub(E::exact(c.sy as f64)));
    let (u, v, w) = (exact3(c.cam.cam_u), exact3(c.cam.cam_v), exact3(c.cam.cam_w));
    let on_plane = vadd(vscale(xv, u), vscale(yv, v));
    if c.cam.projection == 0 {
        let dir = normalize(vsub(on_plane, vscale(E::exact(c.cam.view_distance as f64), w)));
        ([ZERO; 3], dir)
    } else {
        (on_plane, vneg(w))
    }
}

fn check_rays(cases: &[(CameraCase, Camera)], out: &[[f32; 4]]) -> Result<String, String> {
    let mut worst = 0.0f64;
    for (k, (c, cam)) in cases.iter().enumerate() {
        let twin = whitted::camera::primary_ray(cam, c.cam.width, c.cam.height, c.px, c.py, c.sx as f64, c.sy as f64);
        let (o, d) = camera_expect(c);
        let gpu_o = DVec3::new(out[2 * k][0] as f64, out[2 * k][1] as f64, out[2 * k][2] as f64);
        let gpu_d = DVec3::new(out[2 * k + 1][0] as f64, out[2 * k + 1][1] as f64, out[2 * k + 1][2] as f64);
        // The twin's origin is in world space: made eye-relative in f64 (its own rounding in
        // forming eye + xv u + yv v, and this difference, a few f64 ulps of |eye| + |o|).
        let twin_o = twin.o - cam.eye;
        let o_bound = bounds(o) + 4.0 * f64::EPSILON * (cam.eye.abs() + twin.o.abs());
        let (o_err, d_err) = ((gpu_o - twin_o).abs(), (gpu_d - twin.d).abs());
        let what = if c.cam.projection == 0 { "pinhole" } else { "orthographic" };
        if o_err.cmpgt(o_bound).any() || d_err.cmpgt(bounds(d)).any() {
            return Err(format!(
                "{what} ray {k}: shader o {gpu_o:?} d {gpu_d:?}, twin (eye-relative) o {twin_o:?} d {:?}; \
                 |error| o {o_err:?} d {d_err:?}, bounds o {o_bound:?} d {:?}; case {c:?}",
                twin.d,
                bounds(d)
            ));
        }
        if (values(d) - twin.d).abs().cmpgt(bounds(d)).any() {
            return Err(format!("ray {k}: the twin disagrees with the bound analysis: {:?} vs {:?}", twin.d, d));
        }
        for i in 0..3 {
            if d[i].e > 0.0 {
                worst = worst.max(d_err[i] / d[i].e);
            }
            if o_bound[i] > 0.0 {
                worst = worst.max(o_err[i] / o_bound[i]);
            }
        }
    }
    Ok(format!("{} rays within bounds; worst |error| / bound {worst:.3}", cases.len()))
}

/// `primary_ray` of camera.wgsl against `whitted::camera::primary_ray`, pinhole and
/// orthographic: directions (and orthographic origins) within the bounds of `camera_expect`;
/// pinhole origins exactly at the eye (0, eye-relative).
#[test]
fn primary_ray_against_cpu_primary_ray() {
    if common::gpu().is_none() {
        return;
    }
    let cases = camera_cases();
    let gpu_cases: Vec<CameraCase> = cases.iter().map(|c| c.0).collect();
    let source = module(&["camera.wgsl"], CAMERA);
    let gpu = |s: &str| {
        let out = vec![0u8; gpu_cases.len() * 32];
        let bytes = bytemuck::cast_slice(&gpu_cases);
        let bufs =
            run(s, "twin_primary_ray", &[], &[(20, Data::Read(bytes)), (21, Data::ReadWrite(&out))], gpu_cases.len());
        bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bufs[0])
    };
    match check_rays(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("primary_ray: {summary}"),
        Err(e) => panic!("primary_ray (shaders/camera.wgsl) drifted from whitted::camera::primary_ray: {e}"),
    }
    // Negative control: the pixel size 1e-4 too large.
    let changed = variant(&source, "let s = cam.pixel_size;", "let s = cam.pixel_size * 1.0001;");
    must_fail(check_rays(&cases, &gpu(&changed)), "pixel size 1e-4 too large");
}

// ---------------------------------------------------------------------------------------------
// 4. The local (direct) term of one hit

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct ShadeCase {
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
    let ground = add_material(&mut s, matte(0.2, 0.7, DVec3::new(0.8, 0.8, 0.75)));
    let red = add_material(&mut s, phong(0.1, 0.6, DVec3::new(0.9, 0.3, 0.2), 0.4, DVec3::ONE, 20.0));
    let blue = add_material(&mut s, phong(0.15, 0.5, DVec3::new(0.2, 0.3, 0.9), 0.3, DVec3::new(1.0, 0.9, 0.8), 1.0));
    let shiny = add_material(&mut s, phong(0.1, 0.4, DVec3::new(0.9, 0.9, 0.2), 0.6, DVec3::ONE, 100.0));
    let dull = add_material(&mut s, matte(0.3, 0.5, DVec3::new(0.3, 0.9, 0.3)));
    let mirror_ish = add_material(
        &mut s,
        reflective(phong(0.1, 0.3, DVec3::new(0.7, 0.7, 0.7), 0.5, DVec3::ONE, 5.0), 0.5, DVec3::ONE),
    );
    let mesh = add_material(&mut s, phong(0.1, 0.6, DVec3::new(0.6, 0.4, 0.8), 0.3, DVec3::ONE, 10.0));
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
        if let Some(h) = cpu::closest_hit(scene, &ray).filter(|h| h.p.abs().max_element() < 12.0) {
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
struct ShadeOut {
    l: [f32; 3],
    shadow_rays: u32,
}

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
    Ok(format!(
        "{} hits within bounds; undecided: {undecided:?} (of those hits, {flipped} differ by over 1e-4 relative); \
         worst |error| / bound where decided {worst:.3}",
        hits.len()
    ))
}

/// The scene as the kernel binds it (scene.wgsl), with `materials` in place of the packed
/// ones, and the harness's cases and output.
fn shade_bindings<'a>(
    packed: &'a whitted::gpu::pack::Packed,
    materials: &'a [u8],
    cases: &'a [u8],
    out: &'a [u8],
) -> [(u32, Data<'a>); 11] {
    [
        (0, Data::Uniform(bytemuck::bytes_of(&packed.settings))),
        (1, Data::Read(bytemuck::cast_slice(&packed.spheres))),
        (2, Data::Read(bytemuck::cast_slice(&packed.planes))),
        (3, Data::Read(bytemuck::cast_slice(&packed.triangles))),
        (4, Data::Read(bytemuck::cast_slice(&packed.tri_normals))),
        (5, Data::Read(materials)),
        (6, Data::Read(bytemuck::cast_slice(&packed.lights))),
        (9, Data::Read(bytemuck::cast_slice(&packed.bvh))),
        (10, Data::Uniform(bytemuck::bytes_of(packed.small.as_ref()))),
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
    assert_eq!(scene.camera.eye, DVec3::ZERO);
    let source = module(&["shade.wgsl"], SHADE);
    let out = vec![0u8; cases.len() * std::mem::size_of::<ShadeOut>()];
    let materials: &[u8] = bytemuck::cast_slice(&packed.materials);
    let kernel = Kernel::new(
        &source,
        "twin_direct",
        &[],
        &shade_bindings(&packed, materials, bytemuck::cast_slice(&cases), &out),
    );
    let gpu = |materials: &[u8], cases: &[ShadeCase]| {
        let bindings = shade_bindings(&packed, materials, bytemuck::cast_slice(cases), &out);
        bytemuck::pod_collect_to_vec::<u8, ShadeOut>(&kernel.dispatch(&bindings, cases.len())[0])
    };
    match check_direct(&scene, &hits, &gpu(materials, &cases)) {
        Ok(summary) => eprintln!("direct/light_term: {summary} ({lit} lit, {shadowed} shadowed pairs)"),
        Err(e) => panic!("direct/light_term (shaders/shade.wgsl) drifted from cpu::shade::direct: {e}"),
    }
    // Negative controls, altered inputs on the same kernel (building it again would cost more
    // than the rest of this file): every diffuse coefficient 1e-4 too large (the value
    // comparison), and hit records without an error bound, so that shadow rays start at the
    // hit point itself and their self-hits shadow lit points far outside the band (the shadow
    // decisions).
    let mut brighter = packed.materials.clone();
    for m in &mut brighter {
        m.diffuse = m.diffuse.map(|c| c * 1.0001);
    }
    let out = gpu(bytemuck::cast_slice(&brighter), &cases);
    must_fail(check_direct(&scene, &hits, &out), "every diffuse coefficient 1e-4 too large");
    let no_offset: Vec<ShadeCase> = cases.iter().map(|c| ShadeCase { err: 0.0, ..*c }).collect();
    let out = gpu(materials, &no_offset);
    must_fail(check_direct(&scene, &hits, &out), "hit records with err = 0: shadow rays without an offset");
}

// ---------------------------------------------------------------------------------------------
// 5. The 64-bit ray counters

/// Amounts to add: zero (which must add nothing), small, around and beyond 2^32, high word only.
fn amounts(rng: &mut Rng) -> Vec<u64> {
    let mut a = vec![
        0,
        1,
        0xf,
        0x10,
        0x11,
        0xffff_fff0,
        0xffff_ffff,
        0x1_0000_0000,
        0x1_0000_000f,
        0x1_0000_0010,
        0x2_ffff_ffff,
        0x5_0000_0000,
    ];
    for _ in 0..500 {
        a.push(match rng.next_u64() % 3 {
            0 => rng.next_u64() % 0x100,
            1 => rng.next_u64() & 0xffff_ffff,
            _ => rng.next_u64() % (1 << 36),
        });
    }
    a
}

fn split(x: u64) -> [u32; 2] {
    [x as u32, (x >> 32) as u32]
}

fn join(w: [u32; 2]) -> u64 {
    w[0] as u64 | (w[1] as u64) << 32
}

/// Each case's own counter starts just below 2^32 (or 2^64, or elsewhere) and gets one amount;
/// the shared counter, last, starts at 0xffff_fff0 and gets every amount. Returns the starting
/// words, the cases and the expected final values (u64, wrapping).
fn add_count_cases() -> (Vec<u32>, Vec<[u32; 4]>, Vec<u64>) {
    let mut rng = Rng(51);
    let amounts = amounts(&mut rng);
    let shared = amounts.len() as u32;
    let mut starts: Vec<u64> = (0..amounts.len())
        .map(|i| match i % 4 {
            0 | 1 => 0xffff_fff0,
            2 => 0xffff_ffff_ffff_fff0,
            _ => rng.next_u64(),
        })
        .collect();
    starts.push(0xffff_fff0);
    let cases: Vec<[u32; 4]> =
        amounts.iter().enumerate().map(|(i, &a)| [2 * i as u32, split(a)[0], split(a)[1], 2 * shared]).collect();
    let mut expected: Vec<u64> = starts.iter().zip(&amounts).map(|(s, a)| s.wrapping_add(*a)).collect();
    expected.push(amounts.iter().fold(starts[shared as usize], |s, a| s.wrapping_add(*a)));
    (starts.iter().flat_map(|&s| split(s)).collect(), cases, expected)
}

fn check_counters(expected: &[u64], words: &[u32]) -> Result<String, String> {
    for (i, &want) in expected.iter().enumerate() {
        let got = join([words[2 * i], words[2 * i + 1]]);
        if got != want {
            let which = if i + 1 == expected.len() { "the shared counter" } else { "counter" };
            return Err(format!("{which} {i}: {got:#x}, u64 arithmetic gives {want:#x}"));
        }
    }
    Ok(format!("{} counters match u64 arithmetic", expected.len()))
}

/// `add_count` of render.wgsl: one atomic add per word with the carry taken from the returned
/// old value, against u64 wrapping addition; each case alone on its counter, and every case on
/// one shared counter at once (atomics in any order must give the same sum).
#[test]
fn add_count_carries_like_u64() {
    if common::gpu().is_none() {
        return;
    }
    let (starts, cases, expected) = add_count_cases();
    let source = module(&["render.wgsl"], COUNTERS);
    let gpu = |s: &str| {
        let bytes = bytemuck::cast_slice(&cases);
        let bufs = run(
            s,
            "twin_add_count",
            &[],
            &[(8, Data::ReadWrite(bytemuck::cast_slice(&starts))), (20, Data::Read(bytes))],
            cases.len(),
        );
        bytemuck::pod_collect_to_vec::<u8, u32>(&bufs[0])
    };
    match check_counters(&expected, &gpu(&source)) {
        Ok(summary) => eprintln!("add_count: {summary}"),
        Err(e) => panic!("add_count (shaders/render.wgsl) is not 64-bit addition: {e}"),
    }
    // Negative control: a carry also when the low word is unchanged (adding only a high word).
    let changed = variant(&source, "old + v.x < old", "old + v.x <= old");
    must_fail(check_counters(&expected, &gpu(&changed)), "a carry also when old + v.x == old");
}

/// `count_one` of shade.wgsl, applied k times from just below 2^32 (and 2^64, and elsewhere),
/// against u64 wrapping addition.
#[test]
fn count_one_carries_like_u64() {
    if common::gpu().is_none() {
        return;
    }
    let mut rng = Rng(52);
    let mut cases = Vec::new();
    for k in 0..40u32 {
        for start in [0xffff_fff0u64, 0xffff_ffff_ffff_fff0, 0xffff_ffff, 0, rng.next_u64()] {
            let [lo, hi] = split(start);
            cases.push([lo, hi, k, 0]);
        }
    }
    let expected: Vec<u64> = cases.iter().map(|c| join([c[0], c[1]]).wrapping_add(c[2] as u64)).collect();
    let source = module(&["render.wgsl"], COUNTERS);
    let gpu = |s: &str| -> Vec<u32> {
        let words = run_cases::<[u32; 2]>(s, "twin_count_one", &[], bytemuck::cast_slice(&cases), cases.len());
        words.into_iter().flatten().collect()
    };
    match check_counters(&expected, &gpu(&source)) {
        Ok(summary) => eprintln!("count_one: {summary}"),
        Err(e) => panic!("count_one (shaders/shade.wgsl) is not a 64-bit increment: {e}"),
    }
    // Negative control: the carry taken from the old low word instead of the new one.
    let changed = variant(&source, "select(0u, 1u, lo == 0u)", "select(0u, 1u, lo == 0xffffffffu)");
    must_fail(check_counters(&expected, &gpu(&changed)), "count_one carrying one step early");
}

// ---------------------------------------------------------------------------------------------
// Without a GPU: the harness modules validate and their structs match the Rust ones.

fn struct_size(module: &naga::Module, name: &str) -> usize {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    layouter[handle].size as usize
}

#[test]
fn harness_modules_validate_and_match_the_rust_layouts() {
    use std::mem::size_of;
    let modules = [
        (vec!["sampling.wgsl"], SAMPLING, vec![]),
        (
            vec!["intersect.wgsl"],
            INTERSECT,
            vec![
                ("SphereCase", size_of::<SphereCase>()),
                ("PlaneCase", size_of::<PlaneCase>()),
                ("TriangleCase", size_of::<TriangleCase>()),
            ],
        ),
        (vec!["camera.wgsl"], CAMERA, vec![("CameraCase", size_of::<CameraCase>())]),
        (vec!["shade.wgsl"], SHADE, vec![("ShadeCase", size_of::<ShadeCase>()), ("ShadeOut", size_of::<ShadeOut>())]),
        (vec!["render.wgsl"], COUNTERS, vec![]),
    ];
    for (roots, harness, structs) in modules {
        let source = module(&roots, harness);
        let (m, _) = shader::validate(&source).unwrap_or_else(|e| panic!("harness for {roots:?}: {e}"));
        for (name, size) in structs {
            assert_eq!(struct_size(&m, name), size, "{name}: WGSL and Rust sizes differ");
        }
    }
}
