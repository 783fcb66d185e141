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
    /// Whether the BVH walk reads the BVH's nodes and the triangles it tests from 2D textures
    /// (`BVH_TEXELS` in shaders/bvh.wgsl) rather than from storage buffers; the same words
    /// either way, so the same image. `bvh_texels_for` says when, and `BvhLoads` why.
    pub bvh_texels: bool,
}

/// Which form of load the BVH walk ran (`Tuning::bvh_texels`), and why: `--explain` and
/// `features.kernel.bvh_loads` in the JSON say it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct BvhLoads {
    /// `texels` (textureLoad from 2D textures) or `buffers` (storage-buffer loads).
    pub form: &'static str,
    /// Why this adapter takes that form.
    pub reason: &'static str,
}

/// Whether the BVH walk on this adapter should read textures (`Tuning::bvh_texels`), and why.
///
/// Mesa 22.3.6's lavapipe loads a storage buffer at a per-lane address in a loop over the
/// eight lanes that inserts each lane's word into a vector through the stack, one word at a
/// time (a store-forwarding stall each), with a bounds check per word; Mesa 25.0.7 loads the
/// same words in straight-line code. A texel fetch is straight-line code on both. On Sierpinski
/// and glass_slab (docs/lavapipe.md, "Why Mesa 22.3.6 is slow on the triangle path") texels cut
/// 22.3.6's time by a third to a half, its instruction count hardly changing, and cost 25.0.7
/// 17% more instructions with no change in its time beyond the noise; so lavapipe takes texels
/// before Mesa 23 (the releases between 22.3.6 and 25.0.7 were not measured) and buffers from
/// then on. GPUs keep buffers: no GPU measured the texel form.
pub fn bvh_texels_for(device_type: wgpu::DeviceType, driver: &str) -> BvhLoads {
    let mesa_major = driver
        .split_once("Mesa ")
        .and_then(|(_, v)| v.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|m| m.parse::<u32>().ok());
    match (device_type == wgpu::DeviceType::Cpu, mesa_major) {
        (true, Some(m)) if m < 23 => BvhLoads {
            form: "texels",
            reason: "lavapipe before Mesa 23 loads a storage buffer lane by lane through the stack; \
                     texel fetches are straight-line code there (measured on Mesa 22.3.6)",
        },
        (true, Some(_)) => BvhLoads {
            form: "buffers",
            reason: "lavapipe from Mesa 23 loads a storage buffer in straight-line code, with fewer \
                     instructions than texel fetches (measured on Mesa 25.0.7)",
        },
        _ => BvhLoads { form: "buffers", reason: "storage-buffer loads everywhere but old lavapipe" },
    }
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
    /// The defaults for an adapter of this type and driver (`AdapterSummary::driver`): those of
    /// `for_adapter`, with `bvh_texels` as `bvh_texels_for` says, or as `WHITTED_BVH_TEXELS=0|1`
    /// sets it.
    pub fn for_driver(device_type: wgpu::DeviceType, driver: &str) -> Tuning {
        let mut t = Tuning::for_adapter(device_type);
        t.bvh_texels = bvh_texels_for(device_type, driver).form == "texels";
        if let Ok(v) = std::env::var("WHITTED_BVH_TEXELS")
            && let Ok(n) = v.parse::<u32>()
        {
            t.bvh_texels = n != 0;
        }
        t
    }

    /// The defaults for an adapter of this type (`bvh_texels` off), with four overrides for tuning experiments:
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
            bvh_texels: false,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Texels on lavapipe before Mesa 23 only, by the version in the driver string as
    /// `AdapterSummary::driver` gives it.
    #[test]
    fn texels_for_old_lavapipe_only() {
        let form = |t, d| bvh_texels_for(t, d).form;
        assert_eq!(form(wgpu::DeviceType::Cpu, "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)"), "texels");
        assert_eq!(form(wgpu::DeviceType::Cpu, "llvmpipe Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)"), "buffers");
        assert_eq!(form(wgpu::DeviceType::Cpu, "llvmpipe Mesa 23.0.0"), "buffers");
        assert_eq!(form(wgpu::DeviceType::Cpu, ""), "buffers");
        assert_eq!(form(wgpu::DeviceType::DiscreteGpu, "radv Mesa 22.3.6"), "buffers");
    }
}
