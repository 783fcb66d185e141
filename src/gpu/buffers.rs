//! The buffers of one frame on the device, uploaded from the packed scene, and the bind group
//! every tile of the frame uses.

use wgpu::util::DeviceExt;

use super::accel::DriverScene;
use super::pack::{Packed, TEXEL_ROW, padded_row_bytes};
use super::pipeline::{Pipeline, binding};
use super::tiles::{COUNTER_STRIDE, TilePlan};

/// A binding of all of `b`.
fn whole(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() }
}

/// The buffers of one frame: the scene (as packed), the settings (rewritten per dispatch), the film,
/// the counters, and the timestamp queries where the adapter has them.
pub(super) struct FrameBuffers {
    pub(super) settings: wgpu::Buffer,
    pub(super) spheres: wgpu::Buffer,
    pub(super) planes: wgpu::Buffer,
    pub(super) quadrics: wgpu::Buffer,
    pub(super) triangles: wgpu::Buffer,
    pub(super) tri_normals: wgpu::Buffer,
    pub(super) materials: wgpu::Buffer,
    pub(super) lights: wgpu::Buffer,
    pub(super) bvh: wgpu::Buffer,
    /// The BVH's words and the triangles' as textures (`Tuning::bvh_texels`; 1x1 without).
    pub(super) bvh_texels: wgpu::TextureView,
    pub(super) triangle_texels: wgpu::TextureView,
    pub(super) small: wgpu::Buffer,
    pub(super) bailout: wgpu::Buffer,
    /// One band of film rows, rendered into and read back before the next band.
    pub(super) film: wgpu::Buffer,
    pub(super) film_readback: wgpu::Buffer,
    pub(super) row_bytes: u64,
    pub(super) counters: wgpu::Buffer,
    /// One pair of timestamps, resolved for each dispatch into its own 256-byte-aligned slot.
    pub(super) timestamps: Option<(wgpu::QuerySet, wgpu::Buffer)>,
    /// The lane counters of the instrumented kernel (src/gpu/lanes.rs), where it runs.
    pub(super) lanes: Option<wgpu::Buffer>,
}

/// `words` (16-byte words) as the texels of a 2D `Rgba32Uint` texture, `TEXEL_ROW` a row (the
/// last row padded with zeros), for the BVH walk with `Tuning::bvh_texels`; a 1x1 texture of
/// zeros, which the kernel binds but does not read, without it.
fn texels(device: &wgpu::Device, queue: &wgpu::Queue, label: &str, words: Option<&[u8]>) -> wgpu::TextureView {
    let n = words.map_or(1, |w| (w.len() / 16).max(1) as u32);
    let (width, height) = (n.min(TEXEL_ROW), n.div_ceil(TEXEL_ROW));
    let mut data = words.unwrap_or_default().to_vec();
    data.resize((width * height) as usize * 16, 0);
    let texture = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Uint,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    );
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

/// What a frame's buffers hold besides the scene: one timestamp slot per pass of each tile where
/// the adapter times dispatches, lane counters for the instrumented kernel (src/gpu/lanes.rs),
/// and the BVH as texels where `Tuning::bvh_texels` reads it so.
pub(super) struct Extras {
    pub(super) passes: u32,
    pub(super) timestamps: bool,
    pub(super) lanes: bool,
    pub(super) bvh_texels: bool,
}

impl FrameBuffers {
    pub(super) fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        packed: &Packed,
        plan: &TilePlan,
        extras: Extras,
    ) -> FrameBuffers {
        let Extras { passes, timestamps, lanes, bvh_texels } = extras;
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let storage = |label, contents: &[u8]| init(label, contents, wgpu::BufferUsages::STORAGE);
        let empty = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
        };
        let row_bytes = padded_row_bytes(plan.width);
        let bvh_bytes = packed.bvh_bytes();
        let out = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        FrameBuffers {
            settings: init(
                "settings",
                bytemuck::bytes_of(&packed.settings),
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            spheres: storage("spheres", bytemuck::cast_slice(&packed.spheres)),
            planes: storage("planes", bytemuck::cast_slice(&packed.planes)),
            quadrics: storage("quadrics", bytemuck::cast_slice(&packed.quadrics)),
            // With texels every triangle load reads those (`triangle_word` in
            // shaders/scene.wgsl); the buffer the kernel still binds holds one word.
            triangles: storage(
                "triangles",
                if bvh_texels { &[0; 16] } else { bytemuck::cast_slice(&packed.triangles) },
            ),
            tri_normals: storage("tri_normals", bytemuck::cast_slice(&packed.tri_normals)),
            materials: storage("materials", bytemuck::cast_slice(&packed.materials)),
            lights: storage("lights", bytemuck::cast_slice(&packed.lights)),
            // With texels the walk reads the BVH from those; the buffer the kernel still binds
            // holds one word.
            bvh: storage("bvh", if bvh_texels { &[0; 16] } else { &bvh_bytes }),
            bvh_texels: texels(device, queue, "bvh texels", bvh_texels.then_some(&bvh_bytes[..])),
            triangle_texels: texels(
                device,
                queue,
                "triangle texels",
                bvh_texels.then_some(bytemuck::cast_slice(&packed.triangles)),
            ),
            small: init("small scene", bytemuck::bytes_of(packed.small.as_ref()), wgpu::BufferUsages::UNIFORM),
            bailout: init("bail-out bounds", bytemuck::cast_slice(&packed.bailout_table), wgpu::BufferUsages::UNIFORM),
            film: empty("film band", row_bytes * plan.band_rows() as u64, out),
            film_readback: empty(
                "film band readback",
                row_bytes * plan.band_rows() as u64,
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            row_bytes,
            // Buffers start zeroed (wgpu guarantees it), so the counters need no clear.
            counters: empty("counters", plan.count() as u64 * COUNTER_STRIDE * 4, out),
            timestamps: timestamps.then(|| {
                let set = device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("tile timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: 2,
                });
                // One slot per dispatch: each pass of each tile.
                let size = plan.count() as u64 * passes as u64 * wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT;
                let usage = wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC;
                (set, empty("timestamp resolve", size, usage))
            }),
            lanes: lanes.then(|| empty("lane counters", (super::lanes::WORDS * 4) as u64, out)),
        }
    }

    /// The bind group every tile uses: the film binding is the one band's buffer.
    pub(super) fn bind_group(
        &self,
        device: &wgpu::Device,
        pipeline: &Pipeline,
        driver: Option<&DriverScene>,
    ) -> wgpu::BindGroup {
        let mut entries = vec![
            whole(binding::SETTINGS, &self.settings),
            whole(binding::SPHERES, &self.spheres),
            whole(binding::PLANES, &self.planes),
            whole(binding::TRIANGLES, &self.triangles),
            whole(binding::TRI_NORMALS, &self.tri_normals),
            whole(binding::MATERIALS, &self.materials),
            whole(binding::LIGHTS, &self.lights),
            whole(binding::FILM, &self.film),
            whole(binding::COUNTERS, &self.counters),
            whole(binding::BVH, &self.bvh),
            whole(binding::SMALL_SCENE, &self.small),
            whole(binding::BAILOUT, &self.bailout),
            whole(binding::QUADRICS, &self.quadrics),
        ];
        if let Some(b) = &self.lanes {
            entries.push(whole(binding::LANES, b));
        }
        // Every kernel's triangle loads (`pipeline::layout_entries`); the BVH kernel's walk.
        entries.push(wgpu::BindGroupEntry {
            binding: binding::TRIANGLE_TEXELS,
            resource: wgpu::BindingResource::TextureView(&self.triangle_texels),
        });
        if driver.is_none() {
            entries.push(wgpu::BindGroupEntry {
                binding: binding::BVH_TEXELS,
                resource: wgpu::BindingResource::TextureView(&self.bvh_texels),
            });
        }
        if let Some(d) = driver {
            entries.push(wgpu::BindGroupEntry {
                binding: binding::TLAS,
                resource: wgpu::BindingResource::AccelerationStructure(&d.tlas),
            });
        }
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("whitted.render"),
            layout: &pipeline.layout,
            entries: &entries,
        })
    }
}
