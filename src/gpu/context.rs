//! Finding an adapter and opening a device.

use std::fmt::Write as _;

use super::error::GpuError;

/// What the user should know about the adapter in use.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AdapterSummary {
    /// The adapter's name as the driver reports it; `WGPU_ADAPTER_NAME` matches against it.
    pub name: String,
    /// The wgpu backend in lower case, e.g. `vulkan`, `metal`, `dx12` or `gl`.
    pub backend: String,
    /// Driver name and version information as the driver reports them; may be empty.
    pub driver: String,
    /// wgpu's `DeviceType` by name: `Cpu`, `IntegratedGpu`, `DiscreteGpu`, `VirtualGpu` or `Other`.
    pub device_type: String,
}

/// One adapter and device. A `Renderer` (src/gpu/render.rs) holds one, with its pipelines and
/// tuning; several renderers may share a context.
pub struct GpuContext {
    /// The open device, with all the adapter's limits and, where it has them, timestamp queries and
    /// f64 shaders.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, backend, driver and type, for the user.
    pub adapter: AdapterSummary,
    /// The adapter's type; `Tuning::for_adapter` picks its defaults by it (CPU adapters differ).
    pub device_type: wgpu::DeviceType,
    /// The adapter's own limits, all requested: renders check their needs against them
    /// (`tiles::check_limits`) and say which one a too-large scene exceeds.
    pub limits: wgpu::Limits,
    /// Whether the device has timestamp queries (`Timer::Timestamps` in a render's `FrameStats`).
    pub timestamps: bool,
    /// Whether the device runs f64 shaders (`SHADER_F64`), and so the f64 kernel
    /// (`scene::Precision::F64`).
    pub shader_f64: bool,
    /// Whether the device has ray queries over driver acceleration structures
    /// (`EXPERIMENTAL_RAY_QUERY`), and so `--accel driver` (src/gpu/accel.rs).
    pub ray_query: bool,
    /// Whether the device was opened with subgroup operations (`Features::SUBGROUP`), and so
    /// runs the lane-counting kernel (src/gpu/lanes.rs). Only `with_subgroups` asks for them,
    /// so that every other device, and every kernel that renders, is as it was without them.
    pub subgroups: bool,
    /// Why the device was lost, once wgpu's device-lost callback has said so: every render
    /// after that fails with `GpuError::DeviceLost` instead of waiting on a device that is gone.
    lost: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

impl GpuContext {
    /// Opens the adapter wgpu finds: `WGPU_BACKEND` picks backends (wgpu reads it; without it,
    /// Vulkan, Metal and DX12 are tried before OpenGL), and `WGPU_ADAPTER_NAME`, when set, must
    /// match (case-insensitive substring) an adapter's name.
    pub fn new() -> Result<GpuContext, GpuError> {
        pollster::block_on(Self::new_async(wgpu::Features::empty()))
    }

    /// `new`, with subgroup operations where the adapter has them (`subgroups` says whether it
    /// did): the device of the lane-counting kernel (src/gpu/lanes.rs), which nothing else asks
    /// for, since wgpu then builds every pipeline with varying subgroup sizes allowed.
    pub fn with_subgroups() -> Result<GpuContext, GpuError> {
        pollster::block_on(Self::new_async(wgpu::Features::SUBGROUP))
    }

    async fn new_async(extra: wgpu::Features) -> Result<GpuContext, GpuError> {
        check_backend_var()?;
        // Without WGPU_BACKEND, Vulkan, Metal and DX12 first, and OpenGL only where none of them
        // has an adapter: an instance with the GL backend loads EGL and its driver too, which on
        // lavapipe machines cost 21 MB of every run (docs/lavapipe.md).
        if std::env::var_os("WGPU_BACKEND").is_none_or(|v| v.is_empty()) {
            let mut primary = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            primary.backends = wgpu::Backends::PRIMARY;
            if let Ok(adapter) = Self::find_adapter(&wgpu::Instance::new(primary)).await {
                return Self::open(adapter, extra).await;
            }
        }
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Self::open(Self::find_adapter(&instance).await?, extra).await
    }

    /// The adapter of `instance` that `WGPU_ADAPTER_NAME` names, or wgpu's default one.
    async fn find_adapter(instance: &wgpu::Instance) -> Result<wgpu::Adapter, GpuError> {
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) if !wanted.is_empty() => {
                let adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
                let mut found = String::new();
                let mut chosen = None;
                for a in adapters {
                    let info = a.get_info();
                    let _ =
                        write!(found, "{}{} ({:?})", if found.is_empty() { "" } else { ", " }, info.name, info.backend);
                    if chosen.is_none() && info.name.to_lowercase().contains(&wanted.to_lowercase()) {
                        chosen = Some(a);
                    }
                }
                if found.is_empty() {
                    found = "none".into();
                }
                chosen.ok_or(GpuError::NoMatchingAdapter { wanted, found })?
            }
            _ => instance
                .request_adapter(&wgpu::RequestAdapterOptions::default())
                .await
                .map_err(|e| GpuError::NoAdapter { detail: format!(" ({e})") })?,
        };
        Ok(adapter)
    }

    /// A context on every adapter wgpu finds (`WGPU_BACKEND` still picks the backends), each
    /// opened or the error that stopped it: `whitted parity --all-adapters` runs on them side by
    /// side. Empty when there is none.
    pub fn all() -> Vec<Result<GpuContext, GpuError>> {
        if let Err(e) = check_backend_var() {
            return vec![Err(e)];
        }
        pollster::block_on(async {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
            let mut v = Vec::new();
            for a in instance.enumerate_adapters(wgpu::Backends::all()).await {
                v.push(Self::open(a, wgpu::Features::empty()).await);
            }
            v
        })
    }

    /// Opens a device on `adapter` with all its limits and, where it has them, timestamp queries,
    /// f64 shaders and ray queries, and of `extra` those it has.
    async fn open(adapter: wgpu::Adapter, extra: wgpu::Features) -> Result<GpuContext, GpuError> {
        let info = adapter.get_info();
        let summary = AdapterSummary {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend).to_lowercase(),
            driver: format!("{} {}", info.driver, info.driver_info).trim().to_string(),
            device_type: format!("{:?}", info.device_type),
        };
        let wanted = wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::SHADER_F64
            | wgpu::Features::EXPERIMENTAL_RAY_QUERY
            | extra;
        let required_features = adapter.features() & wanted;
        let timestamps = required_features.contains(wgpu::Features::TIMESTAMP_QUERY);
        let shader_f64 = required_features.contains(wgpu::Features::SHADER_F64);
        let ray_query = required_features.contains(wgpu::Features::EXPERIMENTAL_RAY_QUERY);
        let subgroups = required_features.contains(wgpu::Features::SUBGROUP);
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("whitted"),
                required_features,
                required_limits: limits.clone(),
                // SAFETY: the one experimental feature requested is ray queries, used only as
                // wgpu 30 documents them (src/gpu/accel.rs, shaders/accel.wgsl), and only where
                // the adapter offers them.
                experimental_features: if ray_query {
                    unsafe { wgpu::ExperimentalFeatures::enabled() }
                } else {
                    wgpu::ExperimentalFeatures::disabled()
                },
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::RequestDevice { adapter: info.name.clone(), message: e.to_string() })?;
        let lost = std::sync::Arc::new(std::sync::Mutex::new(None));
        let record = std::sync::Arc::clone(&lost);
        device.set_device_lost_callback(move |reason, message| {
            let text = if message.is_empty() { format!("{reason:?}") } else { format!("{reason:?}: {message}") };
            *record.lock().unwrap_or_else(|e| e.into_inner()) = Some(text);
        });
        Ok(GpuContext {
            device,
            queue,
            adapter: summary,
            device_type: info.device_type,
            limits,
            timestamps,
            shader_f64,
            ray_query,
            subgroups,
            lost,
        })
    }
}

impl GpuContext {
    /// Blocks until `submission` has finished on the device; a device lost meanwhile is
    /// `GpuError::DeviceLost` (renders also check it before they start).
    pub(crate) fn wait(&self, submission: wgpu::SubmissionIndex) -> Result<(), GpuError> {
        let waited = self
            .device
            .poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: None })
            .map(|_| ())
            .map_err(|e| GpuError::Device { stage: "waiting for the GPU", message: e.to_string() });
        self.check_lost()?;
        waited
    }

    /// This context's device and queue, as if the adapter had only `limits` and, where the flags
    /// say so, no timestamp queries or f64 shaders (a flag cannot add what the device lacks):
    /// how tests meet a smaller adapter than the one they have.
    pub fn restricted(&self, limits: wgpu::Limits, timestamps: bool, shader_f64: bool) -> GpuContext {
        GpuContext {
            device: self.device.clone(),
            queue: self.queue.clone(),
            adapter: self.adapter.clone(),
            device_type: self.device_type,
            limits,
            timestamps: timestamps && self.timestamps,
            shader_f64: shader_f64 && self.shader_f64,
            ray_query: self.ray_query,
            subgroups: self.subgroups,
            lost: std::sync::Arc::clone(&self.lost),
        }
    }

    /// `GpuError::DeviceLost` once wgpu has reported the device lost. A non-blocking poll first
    /// lets wgpu run a pending device-lost callback.
    pub(crate) fn check_lost(&self) -> Result<(), GpuError> {
        let _ = self.device.poll(wgpu::PollType::Poll);
        match self.lost.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            Some(why) => Err(GpuError::DeviceLost { adapter: self.adapter.name.clone(), message: why.clone() }),
            None => Ok(()),
        }
    }
}

/// An error for a `WGPU_BACKEND` entry that wgpu's `Backends::from_comma_list` would skip.
fn check_backend_var() -> Result<(), GpuError> {
    let Ok(value) = std::env::var("WGPU_BACKEND") else { return Ok(()) };
    const KNOWN: [&str; 11] =
        ["vulkan", "vk", "dx12", "d3d12", "metal", "mtl", "opengl", "gles", "gl", "webgpu", "noop"];
    match value.to_lowercase().split(',').map(str::trim).find(|b| !KNOWN.contains(b)) {
        Some(unknown) => Err(GpuError::BadBackendVar { unknown: unknown.to_string(), value }),
        None => Ok(()),
    }
}
