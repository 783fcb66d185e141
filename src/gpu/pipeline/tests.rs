//! The bind group layout `layout_entries` builds against the bindings the kernel declares, as
//! naga reflects them from the source the pipeline compiles: no GPU needed, so a binding renamed
//! or made writable in the WGSL (or in `binding`) fails here rather than at pipeline creation on
//! some adapter.

use std::collections::BTreeMap;

use super::{Accel, Loops, binding, layout_entries, layout_entries_for};
use crate::gpu::shader;
use crate::scene::Precision;

/// What a binding holds, as the layout and the shader each say: a uniform block of a size, a
/// storage buffer read only or read and written, or an acceleration structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Uniform {
        size: u64,
    },
    StorageRead,
    StorageReadWrite,
    AccelerationStructure {
        vertex_return: bool,
    },
    /// A 2D texture of u32 texels, not multisampled.
    TextureUint2d,
}

/// The layout's bindings, by number.
fn layout_kinds(entries: &[wgpu::BindGroupLayoutEntry]) -> Result<BTreeMap<u32, Kind>, String> {
    let mut kinds = BTreeMap::new();
    for e in entries {
        if e.visibility != wgpu::ShaderStages::COMPUTE || e.count.is_some() {
            return Err(format!("binding {}: not one compute-stage resource", e.binding));
        }
        let kind = match e.ty {
            wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size } => match ty {
                wgpu::BufferBindingType::Uniform => {
                    let size = min_binding_size.ok_or(format!("binding {}: a uniform of no size", e.binding))?;
                    Kind::Uniform { size: size.get() }
                }
                wgpu::BufferBindingType::Storage { read_only: true } => Kind::StorageRead,
                wgpu::BufferBindingType::Storage { read_only: false } => Kind::StorageReadWrite,
            },
            wgpu::BindingType::AccelerationStructure { vertex_return } => Kind::AccelerationStructure { vertex_return },
            wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Uint,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            } => Kind::TextureUint2d,
            ty => return Err(format!("binding {}: unexpected {ty:?}", e.binding)),
        };
        if kinds.insert(e.binding, kind).is_some() {
            return Err(format!("binding {} is laid out twice", e.binding));
        }
    }
    Ok(kinds)
}

/// The bindings of group 0 that `source` declares, by number, each with whether the entry
/// point uses it: from naga's module and its validation info (a uniform's size from naga's
/// layouter, a storage buffer's access from its address space).
fn shader_kinds(
    (module, info): &(naga::Module, naga::valid::ModuleInfo),
) -> Result<BTreeMap<u32, (Kind, bool)>, String> {
    let entry = module.entry_points.iter().position(|e| e.name == shader::ENTRY_POINT).ok_or("no entry point")?;
    let uses = info.get_entry_point(entry);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).map_err(|e| format!("{e:?}"))?;
    let mut kinds = BTreeMap::new();
    for (handle, var) in module.global_variables.iter() {
        let Some(b) = &var.binding else { continue };
        let name = var.name.as_deref().unwrap_or("?");
        if b.group != 0 {
            return Err(format!("{name} is in group {}", b.group));
        }
        let kind = match (var.space, &module.types[var.ty].inner) {
            (naga::AddressSpace::Uniform, _) => Kind::Uniform { size: layouter[var.ty].size as u64 },
            (naga::AddressSpace::Storage { access }, _) if access.contains(naga::StorageAccess::STORE) => {
                Kind::StorageReadWrite
            }
            (naga::AddressSpace::Storage { .. }, _) => Kind::StorageRead,
            (naga::AddressSpace::Handle, naga::TypeInner::AccelerationStructure { vertex_return }) => {
                Kind::AccelerationStructure { vertex_return: *vertex_return }
            }
            (
                naga::AddressSpace::Handle,
                naga::TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class: naga::ImageClass::Sampled { kind: naga::ScalarKind::Uint, multi: false },
                },
            ) => Kind::TextureUint2d,
            (space, ty) => return Err(format!("{name}: unexpected {space:?} {ty:?}")),
        };
        if kinds.insert(b.binding, (kind, !uses[handle].is_empty())).is_some() {
            return Err(format!("binding {} is declared twice", b.binding));
        }
    }
    Ok(kinds)
}

/// `Ok` when `entries` lay out exactly the bindings the kernel `module` declares, each as it
/// declares it, and the entry point uses all of them but `unused` (which wgpu allows: a layout
/// may bind more than a pipeline reads).
fn check(
    entries: &[wgpu::BindGroupLayoutEntry],
    module: &(naga::Module, naga::valid::ModuleInfo),
    unused: &[u32],
) -> Result<(), String> {
    let layout = layout_kinds(entries)?;
    let shader = shader_kinds(module)?;
    for (binding, (kind, used)) in &shader {
        match layout.get(binding) {
            None => return Err(format!("binding {binding} ({kind:?}) is not in the layout")),
            Some(laid) if laid != kind => {
                return Err(format!("binding {binding}: the layout has {laid:?}, the kernel {kind:?}"));
            }
            _ => {}
        }
        match (used, unused.contains(binding)) {
            (true, true) => return Err(format!("binding {binding} is used, not unused")),
            (false, false) => {
                return Err(format!("binding {binding} is declared, but the entry point does not use it"));
            }
            _ => {}
        }
    }
    match layout.keys().find(|b| !shader.contains_key(b)) {
        Some(b) => Err(format!("binding {b} is laid out but not declared by the kernel")),
        None => Ok(()),
    }
}

/// The general kernel in f32 and in f64 (naga validates f64 with its FLOAT64 capability, no
/// adapter needed), and the driver-walk kernel, which does not read our BVH, against their
/// layouts. Negative controls: a storage buffer's access flipped either way, a uniform of
/// another size, and an entry dropped.
#[test]
fn layout_matches_the_bindings_naga_reflects() {
    let f32_kernel = shader::validate(&shader::kernel_source()).unwrap();
    let f64_kernel = shader::validate_in(&shader::kernel_source_in(Precision::F64), Precision::F64).unwrap();
    let driver = shader::kernel_source_with(Precision::F32, &[], Accel::Driver);
    let driver_kernel = shader::validate_with_ray_queries(&driver).unwrap();
    check(&layout_entries(Accel::Bvh), &f32_kernel, &[]).unwrap();
    check(&layout_entries(Accel::Bvh), &f64_kernel, &[]).unwrap();
    check(&layout_entries(Accel::Driver), &driver_kernel, &[binding::BVH]).unwrap();
    // The lane-counting kernel has the lane counters besides (src/gpu/lanes.rs).
    let counting = super::lanes::instrument(&shader::kernel_source(), Loops::ALL);
    let counting_kernel = shader::validate_with_subgroups(&counting, Precision::F32).unwrap();
    check(&layout_entries_for(Accel::Bvh, Some(Loops::ALL)), &counting_kernel, &[]).unwrap();
    assert!(check(&layout_entries(Accel::Bvh), &counting_kernel, &[]).unwrap_err().contains("binding 14"));

    let changed = |binding: u32, ty: wgpu::BindingType| {
        let mut entries = layout_entries(Accel::Bvh);
        entries.iter_mut().find(|e| e.binding == binding).unwrap().ty = ty;
        check(&entries, &f32_kernel, &[]).unwrap_err()
    };
    let storage = |read_only| wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    };
    assert!(changed(binding::FILM, storage(true)).contains("binding 7: the layout has StorageRead"));
    assert!(changed(binding::SPHERES, storage(false)).contains("binding 1: the layout has StorageReadWrite"));
    let small = wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: wgpu::BufferSize::new(16),
    };
    assert!(changed(binding::SETTINGS, small).contains("binding 0: the layout has Uniform { size: 16 }"));
    let mut dropped = layout_entries(Accel::Bvh);
    dropped.retain(|e| e.binding != binding::COUNTERS);
    assert!(check(&dropped, &f32_kernel, &[]).unwrap_err().contains("binding 8"));
}
