//! The buffers of one frame on the device, uploaded from the packed scene, and the bind group
//! every tile of the frame uses.

use wgpu::util::DeviceExt;

use super::accel::DriverScene;
use super::pack::{Packed, padded_row_bytes};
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

impl FrameBuffers {
    pub(super) fn upload(
        device: &wgpu::Device,
        packed: &Packed,
        plan: &TilePlan,
        passes: u32,
        timestamps: bool,
        lanes: bool,
    ) -> FrameBuffers {
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let storage = |label, contents: &[u8]| init(label, contents, wgpu::BufferUsages::STORAGE);
        let empty = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
        };
        let row_bytes = padded_row_bytes(plan.width);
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
            triangles: storage("triangles", bytemuck::cast_slice(&packed.triangles)),
            tri_normals: storage("tri_normals", bytemuck::cast_slice(&packed.tri_normals)),
            materials: storage("materials", bytemuck::cast_slice(&packed.materials)),
            lights: storage("lights", bytemuck::cast_slice(&packed.lights)),
            bvh: storage("bvh", &packed.bvh_bytes()),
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
