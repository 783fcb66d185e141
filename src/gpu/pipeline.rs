//! The kernel's bind group layout, binding by binding, and its pipelines, built once per set of
//! override constants and cached.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::accel::Accel;
use super::context::GpuContext;
use super::error::GpuError;
use super::lanes::{self, Loops};
use super::pack::{BAILOUT_ENTRIES, GpuSettings, GpuSmallScene};
use super::shader;
use crate::scene::Precision;

/// A built kernel and the layout its bind groups follow.
pub(crate) struct Pipeline {
    pub pipeline: wgpu::ComputePipeline,
    pub layout: wgpu::BindGroupLayout,
}

/// The bindings of the kernel, in binding order, as shaders/scene.wgsl, render.wgsl, shade.wgsl
/// and accel.wgsl declare them (pipeline/tests.rs checks the layout against those).
pub(crate) mod binding {
    pub const SETTINGS: u32 = 0;
    pub const SPHERES: u32 = 1;
    pub const PLANES: u32 = 2;
    pub const TRIANGLES: u32 = 3;
    pub const TRI_NORMALS: u32 = 4;
    pub const MATERIALS: u32 = 5;
    pub const LIGHTS: u32 = 6;
    /// One tile's band of film rows.
    pub const FILM: u32 = 7;
    pub const COUNTERS: u32 = 8;
    pub const BVH: u32 = 9;
    pub const SMALL_SCENE: u32 = 10;
    /// The bail-out's bound table (`pack::BAILOUT_ENTRIES` vec4s).
    pub const BAILOUT: u32 = 11;
    /// The driver's TLAS over the triangles (`Accel::Driver` only; shaders/accel.wgsl).
    pub const TLAS: u32 = 12;
    /// Exact cylinders and disks (`pack::GpuQuadric`).
    pub const QUADRICS: u32 = 13;
    /// The lane counters (the instrumented kernel only; shaders/lanes.wgsl).
    pub const LANES: u32 = super::lanes::BINDING;
    /// The BVH's words as the texels of a 2D `Rgba32Uint` texture (`Accel::Bvh` only;
    /// shaders/bvh.wgsl `bvh_word`, read with `Tuning::bvh_texels`, else 1x1 and unread).
    pub const BVH_TEXELS: u32 = 15;
    /// The triangles' words as texels, as `BVH_TEXELS`, for every kernel (shaders/scene.wgsl
    /// `triangle_word`).
    pub const TRIANGLE_TEXELS: u32 = 16;
}

fn uniform_entry<T>(binding: u32) -> wgpu::BindGroupLayoutEntry {
    uniform_entry_of(binding, std::mem::size_of::<T>() as u64)
}

fn uniform_entry_of(binding: u32, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The entries of the kernel's bind group layout for `accel`, in binding order (pipeline/tests.rs
/// holds them to the bindings naga reflects from the kernel's source).
pub(crate) fn layout_entries(accel: Accel) -> Vec<wgpu::BindGroupLayoutEntry> {
    use binding::*;
    let mut entries = vec![
        uniform_entry::<GpuSettings>(SETTINGS),
        storage_entry(SPHERES, true),
        storage_entry(PLANES, true),
        storage_entry(TRIANGLES, true),
        storage_entry(TRI_NORMALS, true),
        storage_entry(MATERIALS, true),
        storage_entry(LIGHTS, true),
        storage_entry(FILM, false),
        storage_entry(COUNTERS, false),
        storage_entry(BVH, true),
        uniform_entry::<GpuSmallScene>(SMALL_SCENE),
        uniform_entry_of(BAILOUT, (BAILOUT_ENTRIES * 16) as u64),
        storage_entry(QUADRICS, true),
    ];
    for b in if accel == Accel::Bvh { &[TRIANGLE_TEXELS, BVH_TEXELS][..] } else { &[TRIANGLE_TEXELS] } {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: *b,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Uint,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        });
    }
    if accel == Accel::Driver {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: TLAS,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::AccelerationStructure { vertex_return: false },
            count: None,
        });
    }
    entries
}

/// `layout_entries`, with the lane counters' binding for the kernel instrumented by
/// `lanes::instrument`.
pub(crate) fn layout_entries_for(accel: Accel, lanes: Option<Loops>) -> Vec<wgpu::BindGroupLayoutEntry> {
    let mut entries = layout_entries(accel);
    if lanes.is_some() {
        entries.push(storage_entry(binding::LANES, false));
    }
    entries
}

fn bind_group_layout(device: &wgpu::Device, accel: Accel, lanes: Option<Loops>) -> wgpu::BindGroupLayout {
    let entries = layout_entries_for(accel, lanes);
    device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("whitted.render"), entries: &entries })
}

/// Pipelines keyed by their precision, way of finding triangles, lane counting (`lanes.rs`), and
/// override constants, names and values: the list's length varies (counts are baked in only when
/// small), so values alone could alias two kernels.
type PipelineKey = (Precision, Accel, Option<Loops>, Vec<(String, u64)>);

#[derive(Default)]
pub(crate) struct PipelineCache {
    map: Mutex<HashMap<PipelineKey, Arc<Pipeline>>>,
}

impl PipelineCache {
    /// The kernel in `precision` built with `constants` (instrumented to count `lanes`, where
    /// given), and whether it came from the cache (built by an earlier render of this renderer).
    pub fn get(
        &self,
        ctx: &GpuContext,
        precision: Precision,
        accel: Accel,
        lanes: Option<Loops>,
        constants: &[(&str, f64)],
    ) -> Result<(Arc<Pipeline>, bool), GpuError> {
        let key: PipelineKey =
            (precision, accel, lanes, constants.iter().map(|(n, v)| (n.to_string(), v.to_bits())).collect());
        let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = map.get(&key) {
            return Ok((p.clone(), true));
        }
        let p = Arc::new(build(ctx, precision, accel, lanes, constants)?);
        map.insert(key, p.clone());
        Ok((p, false))
    }
}

fn build(
    ctx: &GpuContext,
    precision: Precision,
    accel: Accel,
    lanes: Option<Loops>,
    constants: &[(&str, f64)],
) -> Result<Pipeline, GpuError> {
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut source = shader::kernel_source_with(precision, constants, accel);
    if let Some(loops) = lanes {
        source = lanes::instrument(&source, loops);
    }
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("whitted.render"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let layout = bind_group_layout(device, accel, lanes);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("whitted.render"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("whitted.render"),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some(shader::ENTRY_POINT),
        compilation_options: wgpu::PipelineCompilationOptions { constants, zero_initialize_workgroup_memory: true },
        cache: None,
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Device { stage: "building the kernel", message: e.to_string() });
    }
    Ok(Pipeline { pipeline, layout })
}

#[cfg(test)]
mod tests;
