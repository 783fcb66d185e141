//! Pipelines (cached per feature set), tiled dispatch, readback and timing.
//!
//! The image is rendered in tiles, one submit each, waited on in turn: no single dispatch runs
//! long enough for a real GPU's watchdog to reset it, and the caller can show progress. The film
//! is a storage buffer of RGBA f32 texels in image rows padded to `COPY_BYTES_PER_ROW_ALIGNMENT`
//! (256 bytes), the layout a texture readback has; each tile's dispatch binds the band of rows it
//! writes, so no binding exceeds the storage binding limit however large the image. It is copied
//! to a mappable buffer once at the end and unpadded row by row here. (It was a storage texture
//! until lavapipe's `textureStore` proved to cost a quarter of a simple frame; see
//! shaders/trace.wgsl.)

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use wgpu::util::DeviceExt;

use super::context::{GpuContext, GpuError};
use super::pack::{GpuSettings, GpuSmallScene, Packed, pack, padded_row_bytes};
use super::shader;
use crate::film::Film;
use crate::scene::{Features, Scene};
use crate::stats::RayCounts;

/// u32 slots per tile in the counters buffer (`COUNTER_STRIDE` in shaders/types.wgsl).
const COUNTER_STRIDE: u64 = 8;
/// Primary samples per dispatch the tile size aims at: small enough that a dispatch finishes in
/// well under a second on a real GPU even at depth 12, large enough to amortise a submit.
/// (The default of `GpuContext::samples_per_tile`.)
pub const SAMPLES_PER_TILE: u64 = 1 << 20;

/// Which kernel to run: the general one (every feature compiled in) or the one specialised to
/// the scene's `Features`. Both must render the same image bit for bit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    General,
    Specialised,
}

#[derive(Clone, Debug)]
pub struct GpuRender {
    pub film: Film,
    pub counts: RayCounts,
    /// Kernel time from timestamp queries, summed over tiles; `None` where the adapter has none.
    pub gpu_ms: Option<f64>,
    /// Upload, dispatch and readback, as the caller waits for them.
    pub wall_ms: f64,
    pub tiles: u32,
}

struct Pipeline {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

/// Pipelines keyed by their override constants, names and values: the list's length varies
/// (counts are baked in only when small), so values alone could alias two kernels.
type PipelineKey = Vec<(String, u64)>;

#[derive(Default)]
pub(crate) struct PipelineCache {
    map: Mutex<HashMap<PipelineKey, Arc<Pipeline>>>,
}

fn uniform_entry<T>(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<T>() as u64),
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

/// The bind group layout of `shaders/trace.wgsl`, binding by binding.
fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("whitted.trace"),
        entries: &[
            uniform_entry::<GpuSettings>(0),
            storage_entry(1, true),  // spheres
            storage_entry(2, true),  // planes
            storage_entry(3, true),  // triangle_words
            storage_entry(4, true),  // tri_normals
            storage_entry(5, true),  // materials
            storage_entry(6, true),  // lights
            storage_entry(7, false), // film (one tile's band of rows)
            storage_entry(8, false), // counters
            storage_entry(9, true),  // bvh_words
            uniform_entry::<GpuSmallScene>(10),
        ],
    })
}

impl GpuContext {
    fn pipeline(&self, constants: &[(&str, f64)]) -> Result<Arc<Pipeline>, GpuError> {
        let key: PipelineKey = constants.iter().map(|(n, v)| (n.to_string(), v.to_bits())).collect();
        let mut map = self.pipelines.map.lock().unwrap();
        if let Some(p) = map.get(&key) {
            return Ok(p.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let desc = wgpu::ShaderModuleDescriptor {
            label: Some("whitted.trace"),
            source: wgpu::ShaderSource::Wgsl(shader::kernel_source().into()),
        };
        let module = self.device.create_shader_module(desc);
        let layout = bind_group_layout(&self.device);
        let pipeline_layout = self.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("whitted.trace"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("whitted.trace"),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(shader::ENTRY_POINT),
            compilation_options: wgpu::PipelineCompilationOptions { constants, zero_initialize_workgroup_memory: true },
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device { stage: "building the kernel", message: e.to_string() });
        }
        let p = Arc::new(Pipeline { pipeline, layout });
        map.insert(key, p.clone());
        Ok(p)
    }

    /// Renders with the kernel specialised to the scene.
    pub fn render(&self, scene: &Scene, progress: &mut dyn FnMut(u32, u32)) -> Result<GpuRender, GpuError> {
        self.render_with(scene, Kernel::Specialised, progress)
    }

    /// The side of a square tile for `samples` per pixel in an image `width` wide, a multiple of
    /// the pixels a workgroup covers in each direction, and small enough that a band of that
    /// many film rows fits one storage binding (when a band of the smallest tile does:
    /// `check_limits` says so otherwise).
    pub fn tile_side(&self, samples: u32, width: u32) -> u32 {
        let (wx, wy) = shader::workgroup();
        let (wx, wy) = (wx, wy * self.rows_per_invocation);
        let step = wx.max(wy);
        let per_pixel = samples.max(1) as u64;
        let side = ((self.samples_per_tile / per_pixel) as f64).sqrt() as u32;
        let max_side = self.limits.max_compute_workgroups_per_dimension.saturating_mul(wx.min(wy));
        let band_rows = (self.limits.max_storage_buffer_binding_size / padded_row_bytes(width)).min(u32::MAX as u64);
        (side / step * step).min(band_rows as u32 / step * step).clamp(step, max_side.max(step))
    }

    /// Checks that the scene fits this adapter's limits, naming the first one it exceeds.
    pub fn check_limits(&self, packed: &Packed, tiles: u64) -> Result<(), GpuError> {
        let s = &packed.settings;
        let l = &self.limits;
        let too_small = |what, needed: u64, limit: u64| {
            if needed > limit {
                Err(GpuError::TooSmall { adapter: self.adapter.name.clone(), what, needed, limit })
            } else {
                Ok(())
            }
        };
        let side = self.tile_side(s.samples, s.width) as u64;
        too_small(
            "one tile's band of film rows (max_storage_buffer_binding_size)",
            side.min(s.height as u64) * padded_row_bytes(s.width),
            l.max_storage_buffer_binding_size,
        )?;
        let buffers = [
            ("the sphere buffer (max_storage_buffer_binding_size)", size_of_val(&packed.spheres[..]) as u64),
            ("the plane buffer (max_storage_buffer_binding_size)", size_of_val(&packed.planes[..]) as u64),
            ("the triangle buffer (max_storage_buffer_binding_size)", size_of_val(&packed.triangles[..]) as u64),
            ("the vertex-normal buffer (max_storage_buffer_binding_size)", size_of_val(&packed.tri_normals[..]) as u64),
            ("the material buffer (max_storage_buffer_binding_size)", size_of_val(&packed.materials[..]) as u64),
            ("the light buffer (max_storage_buffer_binding_size)", size_of_val(&packed.lights[..]) as u64),
            ("the counters buffer (max_storage_buffer_binding_size)", tiles * COUNTER_STRIDE * 4),
            ("the BVH buffer (max_storage_buffer_binding_size)", size_of_val(&packed.bvh[..]) as u64),
        ];
        for (what, size) in buffers {
            too_small(what, size, l.max_storage_buffer_binding_size)?;
        }
        let film = padded_row_bytes(s.width) * s.height as u64;
        too_small("the film buffer (max_buffer_size)", film, l.max_buffer_size)
    }

    pub fn render_with(
        &self,
        scene: &Scene,
        kernel: Kernel,
        progress: &mut dyn FnMut(u32, u32),
    ) -> Result<GpuRender, GpuError> {
        let start = Instant::now();
        let features = Features::of(scene);
        let specialise = if kernel == Kernel::Specialised { Some(&features) } else { None };
        let packed = pack(scene);
        let s = &packed.settings;
        let counts = [s.num_spheres, s.num_planes, s.num_lights, scene.materials.len() as u32, s.num_triangles];
        let rows = self.rows_per_invocation;
        let constants = shader::constants(
            specialise,
            scene.render.ray_offset,
            counts,
            packed.fits_small,
            rows,
            self.register_copies,
        );
        let (width, height) = (scene.render.width, scene.render.height);
        let side = self.tile_side(scene.render.samples, width);
        let (tiles_x, tiles_y) = (width.div_ceil(side), height.div_ceil(side));
        let tiles = tiles_x * tiles_y;
        self.check_limits(&packed, tiles as u64)?;
        let pipeline = self.pipeline(&constants)?;

        let device = &self.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let storage = |label, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let settings_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("settings"),
            contents: bytemuck::bytes_of(&packed.settings),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let spheres = storage("spheres", bytemuck::cast_slice(&packed.spheres));
        let planes = storage("planes", bytemuck::cast_slice(&packed.planes));
        let triangles = storage("triangles", bytemuck::cast_slice(&packed.triangles));
        let tri_normals = storage("tri_normals", bytemuck::cast_slice(&packed.tri_normals));
        let materials = storage("materials", bytemuck::cast_slice(&packed.materials));
        let lights = storage("lights", bytemuck::cast_slice(&packed.lights));
        let bvh = storage("bvh", bytemuck::cast_slice(&packed.bvh));
        let small = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("small scene"),
            contents: bytemuck::bytes_of(packed.small.as_ref()),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let counters_size = tiles as u64 * COUNTER_STRIDE * 4;
        // Buffers start zeroed (wgpu guarantees it), so the counters need no clear.
        let counters = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("counters"),
            size: counters_size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let row_bytes = padded_row_bytes(width);
        let film = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("film"),
            size: row_bytes * height as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        // One bind group per band of tile rows: the film binding starts at the band's first
        // row (row starts are 256-byte aligned, which every adapter accepts as a storage
        // binding offset) and holds its rows.
        let band_bind_group = |y0: u32, rows: u32| {
            let band = wgpu::BufferBinding {
                buffer: &film,
                offset: y0 as u64 * row_bytes,
                size: wgpu::BufferSize::new(rows as u64 * row_bytes),
            };
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("whitted.trace"),
                layout: &pipeline.layout,
                entries: &[
                    buf(&settings_buf, 0),
                    buf(&spheres, 1),
                    buf(&planes, 2),
                    buf(&triangles, 3),
                    buf(&tri_normals, 4),
                    buf(&materials, 5),
                    buf(&lights, 6),
                    wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::Buffer(band) },
                    buf(&counters, 8),
                    buf(&bvh, 9),
                    buf(&small, 10),
                ],
            })
        };

        // Timestamps: one pair per tile, each resolved to its own 256-byte-aligned slot.
        let timing = self.timestamps.then(|| {
            let set = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("tile timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            });
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve"),
                size: tiles as u64 * wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (set, resolve)
        });

        let (wx, wy) = shader::workgroup();
        for ty in 0..tiles_y {
            let y0 = ty * side;
            let bind_group = band_bind_group(y0, side.min(height - y0));
            for tx in 0..tiles_x {
                let index = ty * tiles_x + tx;
                let x0 = tx * side;
                let (w, h) = (side.min(width - x0), side.min(height - y0));
                let mut s = packed.settings;
                s.tile_x = x0;
                s.tile_y = y0;
                s.tile_index = index;
                // Ordered before this tile's submit, after the previous one's: queue writes
                // take effect at the next submit.
                self.queue.write_buffer(&settings_buf, 0, bytemuck::bytes_of(&s));
                let mut encoder = device.create_command_encoder(&Default::default());
                {
                    let timestamp_writes = timing.as_ref().map(|(set, _)| wgpu::ComputePassTimestampWrites {
                        query_set: set,
                        beginning_of_pass_write_index: Some(0),
                        end_of_pass_write_index: Some(1),
                    });
                    let mut pass = encoder
                        .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("tile"), timestamp_writes });
                    pass.set_pipeline(&pipeline.pipeline);
                    pass.set_bind_group(0, &bind_group, &[]);
                    pass.dispatch_workgroups(w.div_ceil(wx), h.div_ceil(wy * rows), 1);
                }
                if let Some((set, resolve)) = &timing {
                    encoder.resolve_query_set(set, 0..2, resolve, index as u64 * wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT);
                }
                let submission = self.queue.submit([encoder.finish()]);
                self.wait(submission)?;
                progress(index + 1, tiles);
            }
        }

        // Readback: the film with rows padded to 256 bytes, the counters, the timestamps.
        let readback = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let film_read = readback("film readback", row_bytes * height as u64);
        let counters_read = readback("counters readback", counters_size);
        let timing_read = timing.as_ref().map(|(_, r)| (r, readback("timestamp readback", r.size())));
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(&film, 0, &film_read, 0, film.size());
        encoder.copy_buffer_to_buffer(&counters, 0, &counters_read, 0, counters_size);
        if let Some((src, dst)) = &timing_read {
            encoder.copy_buffer_to_buffer(src, 0, dst, 0, src.size());
        }
        let submission = self.queue.submit([encoder.finish()]);
        for b in [Some(&film_read), Some(&counters_read), timing_read.as_ref().map(|(_, d)| d)].into_iter().flatten() {
            b.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        }
        self.wait(submission)?;
        if let Some(e) = pollster::block_on(oom.pop()) {
            return Err(GpuError::Device { stage: "allocating buffers", message: e.to_string() });
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device { stage: "rendering", message: e.to_string() });
        }

        let mapped = |b: &wgpu::Buffer| -> Result<Vec<u8>, GpuError> {
            let view = b
                .slice(..)
                .get_mapped_range()
                .map_err(|e| GpuError::Device { stage: "reading back", message: e.to_string() })?;
            Ok(view.to_vec())
        };
        let film_bytes = mapped(&film_read)?;
        let mut pixels = Vec::with_capacity((width * height) as usize);
        for row in film_bytes.chunks_exact(row_bytes as usize) {
            let texels: &[[f32; 4]] = bytemuck::cast_slice(&row[..width as usize * 16]);
            pixels.extend(texels.iter().map(|t| [t[0], t[1], t[2]]));
        }
        let counter_words: Vec<u32> = bytemuck::cast_slice(&mapped(&counters_read)?).to_vec();
        let mut counts = RayCounts::default();
        for slot in counter_words.chunks_exact(COUNTER_STRIDE as usize) {
            counts.add(&RayCounts {
                eye: slot[0] as u64,
                eye_hits: slot[1] as u64,
                reflected: slot[2] as u64,
                shadow: slot[3] as u64,
                nonfinite: slot[4] as u64,
            });
        }
        let gpu_ms = match &timing_read {
            Some((_, dst)) => {
                let bytes = mapped(dst)?;
                let period_ns = self.queue.get_timestamp_period() as f64;
                let mut ticks = 0u64;
                for slot in bytes.chunks_exact(wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT as usize) {
                    let t: &[u64] = bytemuck::cast_slice(&slot[..16]);
                    ticks += t[1].saturating_sub(t[0]);
                }
                Some(ticks as f64 * period_ns * 1e-6)
            }
            None => None,
        };
        Ok(GpuRender {
            film: Film { width, height, pixels },
            counts,
            gpu_ms,
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
            tiles,
        })
    }

    fn wait(&self, submission: wgpu::SubmissionIndex) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: None })
            .map(|_| ())
            .map_err(|e| GpuError::Device { stage: "waiting for the GPU", message: e.to_string() })
    }
}

fn buf(b: &wgpu::Buffer, binding: u32) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() }
}
