//! The knobs that change how the kernel is dispatched but never what it renders: workgroup
//! shape, image rows per invocation, the register copies of small scenes, the tile size, and
//! from how many spheres on they go into the BVH.
//! tests/suite/parity.rs renders the same scenes under different tunings and compares them bit for bit.

/// How a `Renderer` dispatches the kernel. `Tuning::for_adapter` picks the defaults for an
/// adapter; tests and benchmarks build their own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tuning {
    /// Workgroup shape (`WG_X`, `WG_Y` in shaders/render.wgsl).
    pub workgroup: (u32, u32),
    /// Image rows each invocation renders (`ROWS_PER_INVOCATION` in shaders/render.wgsl). On a
    /// CPU adapter (lavapipe) each group of SIMD lanes pays the kernel's prologue (copying the
    /// settings and small scene out of uniform buffers) and its counter atomics once per
    /// invocation, so each invocation renders several rows; GPUs want the parallelism instead.
    pub rows_per_invocation: u32,
    /// Whether a small scene is copied into registers (`REGISTER_COPIES` in
    /// shaders/scene.wgsl): on CPU adapters only, where uniform loads inside control flow are
    /// per lane. On a GPU those loads are cheap and the copies would only add register pressure.
    pub register_copies: bool,
    /// Primary samples per tile dispatch the tile size aims at (`tiles::TilePlan`).
    pub samples_per_tile: u64,
    /// The most samples one invocation traces in one dispatch, over all its rows: a render
    /// with more samples per pixel takes each tile in passes of `pass_samples` (`render.rs`),
    /// each continuing the running sums the last left in the film, so the image is the
    /// one-pass image bit for bit. `CPU_SAMPLES_PER_INVOCATION` on CPU adapters, unbounded
    /// (one pass) on GPUs.
    pub samples_per_invocation: u32,
    /// A scene with at least this many spheres has them in the BVH with its triangles; with
    /// fewer they stay in the flat list, tested by every ray (from registers or the small-scene
    /// block where they fit), which is faster for a handful. The sphere test is the same either
    /// way, so the image is too (tests/suite/parity.rs).
    pub bvh_spheres_from: usize,
}

/// Spheres from which they go into the BVH by default (`Tuning::bvh_spheres_from`), measured
/// on lavapipe by `whitted bench --spheres` (docs/lavapipe.md).
pub const BVH_SPHERES_FROM: usize = 17;

/// Primary samples per dispatch by default: small enough that a dispatch finishes in well under
/// a second on a real GPU even at depth 12, large enough to amortise a submit.
pub const SAMPLES_PER_TILE: u64 = 1 << 20;

/// Rows per invocation on CPU adapters (see `Tuning::rows_per_invocation`).
pub const CPU_ROWS_PER_INVOCATION: u32 = 4;

/// Samples per invocation and dispatch on CPU adapters (`Tuning::samples_per_invocation`).
///
/// Mesa 22.3.6's gallivm (llvmpipe, lavapipe) gives each group of eight lanes one loop counter
/// for the whole kernel, 65535 (`LP_MAX_TGSI_LOOP_ITERATIONS`, "shared between every loop"),
/// takes one off at the end of every turn of every loop (rows, samples, bounces, each BVH walk
/// and its primitive loop), and once it is spent ends each loop at its next turn, silently: the
/// invocation's later rows are never rendered, and the pixel it was on keeps the samples it had
/// (in an invocation's last row the eye ray count cannot see that). Mesa 25.0.7 has no counter.
/// Bounding the samples an invocation traces per dispatch bounds its turns: the 4096-segment,
/// 256-sample, depth-12 tessellation reference `whitted accuracy` renders of
/// tests/data/cylinder_drops.toml's scene stays whole on Mesa 22.3.6 at 48 samples per
/// invocation and is cut at 64 (some 1000-1300 turns per sample), so 16 leave a factor of three.
pub const CPU_SAMPLES_PER_INVOCATION: u32 = 16;

impl Tuning {
    /// The defaults for an adapter of this type, with four overrides for tuning experiments:
    /// `WHITTED_WORKGROUP=16x8` (the workgroup shape), `WHITTED_ROWS=N` (rows per invocation),
    /// `WHITTED_INVOCATION_SAMPLES=N` (`samples_per_invocation`) and `WHITTED_BVH_SPHERES=N`
    /// (`bvh_spheres_from`). Values that do not parse are ignored.
    pub fn for_adapter(device_type: wgpu::DeviceType) -> Tuning {
        let cpu = device_type == wgpu::DeviceType::Cpu;
        let mut t = Tuning {
            workgroup: (8, 8),
            rows_per_invocation: if cpu { CPU_ROWS_PER_INVOCATION } else { 1 },
            register_copies: cpu,
            samples_per_tile: SAMPLES_PER_TILE,
            samples_per_invocation: if cpu { CPU_SAMPLES_PER_INVOCATION } else { u32::MAX },
            bvh_spheres_from: BVH_SPHERES_FROM,
        };
        if let Ok(v) = std::env::var("WHITTED_WORKGROUP")
            && let Some((x, y)) = v.split_once('x')
            && let (Ok(x), Ok(y)) = (x.parse::<u32>(), y.parse::<u32>())
            && x > 0
            && y > 0
        {
            t.workgroup = (x, y);
        }
        if let Ok(v) = std::env::var("WHITTED_ROWS")
            && let Ok(n) = v.parse::<u32>()
            && n > 0
        {
            t.rows_per_invocation = n;
        }
        if let Ok(v) = std::env::var("WHITTED_INVOCATION_SAMPLES")
            && let Ok(n) = v.parse::<u32>()
            && n > 0
        {
            t.samples_per_invocation = n;
        }
        if let Ok(v) = std::env::var("WHITTED_BVH_SPHERES")
            && let Ok(n) = v.parse::<usize>()
        {
            t.bvh_spheres_from = n.max(1);
        }
        t
    }

    /// Samples of each pixel one dispatch traces in a render of `samples` per pixel: as many as
    /// keep an invocation's rows within `samples_per_invocation`, at least one.
    pub fn pass_samples(&self, samples: u32) -> u32 {
        (self.samples_per_invocation / self.rows_per_invocation).clamp(1, samples.max(1))
    }

    /// The pixels one workgroup covers in x and in y.
    pub fn workgroup_pixels(&self) -> (u32, u32) {
        (self.workgroup.0, self.workgroup.1 * self.rows_per_invocation)
    }
}
