//! The harness: a test module is a kernel's files plus a harness file of entry points
//! (`module`), built and run over case buffers (`Kernel`, `run`, `run_cases`) and read back; the
//! negative controls' altered shaders (`variant`, `must_fail`); the f32/f64 conversions of inputs.

use bytemuck::Pod;
use glam::DVec3;
use wgpu::util::DeviceExt;
use whitted::gpu::shader;

use crate::common;

/// The kernel's files `roots` and what they need, plus a harness file of entry points.
pub(crate) fn module(roots: &[&str], harness: &str) -> String {
    format!("{}// ---- harness ----\n{harness}", shader::module_source(roots))
}

/// `source` with `from` replaced by `to`, for a negative control. `from` must occur exactly once:
/// a control whose replacement found nothing would pass for the wrong reason.
pub(crate) fn variant(source: &str, from: &str, to: &str) -> String {
    assert_eq!(source.matches(from).count(), 1, "negative control: {from:?} should occur once in the module");
    source.replacen(from, to, 1)
}

/// A negative control: the comparator must reject the altered run (`what` says how it was
/// altered). The rejection is printed, to show that it failed for the intended reason.
pub(crate) fn must_fail<T>(result: Result<T, String>, what: &str) {
    match result {
        Ok(_) => panic!("negative control: {what} went unnoticed"),
        Err(e) => eprintln!("negative control ({what}) rejected: {}", e.chars().take(400).collect::<String>()),
    }
}

/// A buffer (or texture) bound in group 0.
pub(crate) enum Data<'a> {
    Uniform(&'a [u8]),
    Read(&'a [u8]),
    /// Starts with these bytes; read back after the dispatch.
    ReadWrite(&'a [u8]),
    /// A 1x1 `Rgba32Uint` texture of zeros: the BVH walk's textures (shaders/bvh.wgsl), which a
    /// module holding the walk declares and, without `BVH_TEXELS`, does not read.
    UnreadTexels,
}

const WORKGROUP: u32 = 64;

/// One harness entry point, built: its pipeline under an explicit layout of exactly the
/// bindings it is given (all in group 0), for dispatching on several sets of buffers of those
/// kinds (building is what costs on lavapipe: over a second for the shading module).
pub(crate) struct Kernel {
    entry: String,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

fn binding_type(data: &Data) -> wgpu::BindingType {
    let buffer = |ty| wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None };
    match data {
        Data::Uniform(_) => buffer(wgpu::BufferBindingType::Uniform),
        Data::Read(_) => buffer(wgpu::BufferBindingType::Storage { read_only: true }),
        Data::ReadWrite(_) => buffer(wgpu::BufferBindingType::Storage { read_only: false }),
        Data::UnreadTexels => wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Uint,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
    }
}

/// A resource for `data`, as `Kernel::dispatch` binds it.
enum Resource {
    Buffer(wgpu::Buffer),
    Texels(wgpu::TextureView),
}

impl Kernel {
    /// Builds `entry` of the WGSL module `source` with the override `constants`, for bindings
    /// like `bindings`. A shader or pipeline error panics with wgpu's message.
    pub(crate) fn new(source: &str, entry: &str, constants: &[(&str, f64)], bindings: &[(u32, Data)]) -> Kernel {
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
                ty: binding_type(data),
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
    pub(crate) fn dispatch(&self, bindings: &[(u32, Data)], cases: usize) -> Vec<Vec<u8>> {
        let ctx = common::gpu().expect("a kernel needs a GPU").context();
        let (device, entry) = (&ctx.device, Some(self.entry.as_str()));
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let buffers: Vec<Resource> = bindings
            .iter()
            .map(|(_, data)| {
                let (contents, usage) = match data {
                    Data::Uniform(b) => (*b, wgpu::BufferUsages::UNIFORM),
                    Data::Read(b) => (*b, wgpu::BufferUsages::STORAGE),
                    Data::ReadWrite(b) => (*b, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC),
                    Data::UnreadTexels => {
                        let texture = device.create_texture(&wgpu::TextureDescriptor {
                            label: entry,
                            size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                            mip_level_count: 1,
                            sample_count: 1,
                            dimension: wgpu::TextureDimension::D2,
                            format: wgpu::TextureFormat::Rgba32Uint,
                            usage: wgpu::TextureUsages::TEXTURE_BINDING,
                            view_formats: &[],
                        });
                        return Resource::Texels(texture.create_view(&Default::default()));
                    }
                };
                assert!(!contents.is_empty(), "{}: empty binding", self.entry);
                Resource::Buffer(device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: entry,
                    contents,
                    usage,
                }))
            })
            .collect();
        let entries: Vec<wgpu::BindGroupEntry> = bindings
            .iter()
            .zip(&buffers)
            .map(|((binding, _), resource)| wgpu::BindGroupEntry {
                binding: *binding,
                resource: match resource {
                    Resource::Buffer(b) => b.as_entire_binding(),
                    Resource::Texels(v) => wgpu::BindingResource::TextureView(v),
                },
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
            .filter_map(|((_, data), resource)| match (data, resource) {
                (Data::ReadWrite(_), Resource::Buffer(b)) => Some(b),
                _ => None,
            })
            .map(|buffer| {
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
pub(crate) fn run(
    source: &str,
    entry: &str,
    constants: &[(&str, f64)],
    bindings: &[(u32, Data)],
    cases: usize,
) -> Vec<Vec<u8>> {
    Kernel::new(source, entry, constants, bindings).dispatch(bindings, cases)
}

/// `run` with one read-only case buffer at binding 20 and an output of `out_stride` bytes per
/// case at binding 21, returned as `T`s.
pub(crate) fn run_cases<T: Pod>(
    source: &str,
    entry: &str,
    constants: &[(&str, f64)],
    cases: &[u8],
    n: usize,
) -> Vec<T> {
    let out = vec![0u8; n * std::mem::size_of::<T>()];
    let bufs = run(source, entry, constants, &[(20, Data::Read(cases)), (21, Data::ReadWrite(&out))], n);
    bytemuck::pod_collect_to_vec(&bufs[0])
}

pub(crate) fn f3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

pub(crate) fn d3(a: [f32; 3]) -> DVec3 {
    DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

/// Rounds a direction to f32 (no longer exactly unit; both sides get the same one).
pub(crate) fn round_dir(d: DVec3) -> [f32; 3] {
    f3(d.normalize())
}
