//! Why the GPU back end cannot run or could not finish a render.

use crate::bytes::bytes_text;

/// Why the GPU back end cannot run. Every message says what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// wgpu found no adapter it can use (no usable Vulkan, Metal, DX12 or GL driver).
    #[error(
        "no GPU adapter found{detail}. Install a Vulkan driver (on Debian or Ubuntu, \
         `apt-get install mesa-vulkan-drivers libvulkan1` gives lavapipe, Vulkan on the CPU), \
         or render with `--backend cpu`"
    )]
    NoAdapter {
        /// wgpu's reason, as ` (reason)` to append to the message.
        detail: String,
    },
    /// `WGPU_ADAPTER_NAME` is set, and no adapter's name contains it.
    #[error("WGPU_ADAPTER_NAME={wanted:?} matches no adapter; found: {found}")]
    NoMatchingAdapter {
        /// The value of `WGPU_ADAPTER_NAME`.
        wanted: String,
        /// The adapters there are, as `name (backend)` separated by commas, or `none`.
        found: String,
    },
    /// `WGPU_BACKEND` names a backend wgpu does not know (wgpu itself would skip it silently and
    /// fall back to the others, or to none).
    #[error(
        "WGPU_BACKEND={value}: unknown backend \"{unknown}\" (expected a comma-separated list of: vulkan, \
         metal, dx12, gl, webgpu, noop)"
    )]
    BadBackendVar {
        /// The variable's value.
        value: String,
        /// The first entry wgpu would not recognise.
        unknown: String,
    },
    /// The adapter would not open a device.
    #[error("cannot open a device on {adapter}: {message}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's error.
        message: String,
    },
    /// A buffer or binding of this render is larger than the adapter's limit for it.
    #[error(
        "{adapter} is too small for this render: {what} needs {}, the adapter allows {}",
        bytes_text(*needed),
        bytes_text(*limit)
    )]
    TooSmall {
        /// The adapter's name.
        adapter: String,
        /// What is too large, and the wgpu limit it exceeds.
        what: String,
        /// Bytes it needs.
        needed: u64,
        /// Bytes the limit allows.
        limit: u64,
    },
    /// The kernel's workgroup (`Tuning::workgroup`, set by `WHITTED_WORKGROUP`) exceeds one of
    /// the adapter's compute limits.
    #[error(
        "{adapter} cannot run a {}x{} workgroup: {what} is {limit}, it needs {needed}; choose a smaller \
         WHITTED_WORKGROUP, or unset it for the adapter's default",
        workgroup.0,
        workgroup.1
    )]
    WorkgroupTooLarge {
        /// The adapter's name.
        adapter: String,
        /// The workgroup's shape in invocations.
        workgroup: (u32, u32),
        /// Which limit, by its wgpu name.
        what: String,
        /// What the workgroup needs of it.
        needed: u64,
        /// What the adapter allows.
        limit: u64,
    },
    /// The scene asks for `Precision::F64` and the adapter has no f64 shaders (`SHADER_F64`).
    #[error(
        "{adapter} has no f64 shaders (wgpu's SHADER_F64), so it cannot run the f64 kernel; \
         render with precision f32, or with `--backend cpu` (f64 throughout)"
    )]
    NoF64 {
        /// The adapter's name.
        adapter: String,
    },
    /// Lane counting (`whitted bench --lanes`, src/gpu/lanes.rs) on a device without subgroup
    /// operations.
    #[error(
        "{adapter} has no subgroup operations (wgpu's SUBGROUP), or its device was opened without \
         them (`GpuContext::with_subgroups` asks for them), so it cannot count lanes"
    )]
    NoSubgroups {
        /// The adapter's name.
        adapter: String,
    },
    /// `--accel driver` where the device has no ray queries (or the render is in f64).
    #[error(
        "adapter {adapter} has no ray queries over driver acceleration structures \
         (EXPERIMENTAL_RAY_QUERY; on lavapipe Mesa 25 has them, Mesa 22 does not): \
         render with --accel bvh or auto"
    )]
    NoRayQuery {
        /// The adapter's name.
        adapter: String,
    },
    /// `--accel driver` for a render in f64: ray queries are f32.
    #[error(
        "ray queries over driver acceleration structures are f32, and this render asks for f64 \
         geometry: render with --accel bvh or auto, or with precision f32"
    )]
    NoRayQueryF64,
    /// The device was lost (a driver reset, a GPU removed, or `Device::destroy`); nothing more
    /// can run on this context, and the image is discarded.
    #[error(
        "the GPU device on {adapter} was lost ({message}); the render was discarded, rerun it or use --backend cpu"
    )]
    DeviceLost {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason and message.
        message: String,
    },
    /// wgpu reported an error while building the kernel, allocating buffers, rendering or reading
    /// back, or the kernel traced fewer eye rays than the image has samples (an incomplete image).
    #[error("the GPU reported an error ({stage}): {message}")]
    Device {
        /// What was under way, e.g. `building the kernel` or `rendering`.
        stage: &'static str,
        /// wgpu's error, or what was wrong with the render.
        message: String,
    },
}
