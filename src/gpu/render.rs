//! A frame on the GPU, as a short sequence of named steps: pack the scene, choose the kernel,
//! plan the tiles, check the limits, upload, dispatch tile by tile, read back.
//!
//! The film is a storage buffer of RGBA f32 texels in rows padded to
//! `COPY_BYTES_PER_ROW_ALIGNMENT` (256 bytes), the layout a texture readback has, one band of
//! tile rows high: once a band's tiles are done it is copied to a mappable buffer, unpadded row by
//! row (`readback`) and handed to the caller's `RowSink`, and the next band is rendered into the
//! same buffer. So neither the device nor the host ever holds the whole image, and no binding
//! exceeds the storage binding limit however large it is.

use std::sync::Arc;
use std::time::Instant;

use super::accel::{Accel, AccelChoice, DriverScene};
use super::buffers::{Extras, FrameBuffers};
use super::context::GpuContext;
use super::error::GpuError;
use super::lanes::{LaneCounts, Loops};
use super::pack::{Packed, in_tree, pack_with, padded_row_bytes};
use super::pipeline::{Pipeline, PipelineCache};
use super::readback::{sum_counters, sum_timestamps, unpad_rows};
use super::shader;
use super::tiles::{Tile, TilePlan, check_limits, check_texel_limits, check_workgroup};
use super::tuning::{BvhLoads, Tuning, bvh_texels_for};
use super::variant::{KernelVariant, TrianglePath};
use crate::bailout::Bailout;
use crate::output::{RowSink, Window};
use crate::render::{Error, FrameStats, GpuStats, Kernel, Progress, Request, Timer};
use crate::scene::{Features, Precision, Scene};

/// A pipeline's override constants, by name.
type Constants = Vec<(&'static str, f64)>;

/// Renders scenes on one device: the context, the dispatch tuning, and the pipelines built so
/// far (one per set of override constants).
pub struct Renderer {
    ctx: Arc<GpuContext>,
    tuning: Tuning,
    accel: AccelChoice,
    lanes: Option<Loops>,
    pipelines: PipelineCache,
}

impl Renderer {
    /// Opens the adapter wgpu finds (`GpuContext::new`) with the tuning for its type.
    pub fn new() -> Result<Renderer, GpuError> {
        let ctx = Arc::new(GpuContext::new()?);
        let tuning = Tuning::for_driver(ctx.device_type, &ctx.adapter.driver);
        Ok(Renderer::with_tuning(ctx, tuning))
    }

    /// A renderer on an open context, with a tuning of the caller's.
    pub fn with_tuning(ctx: Arc<GpuContext>, tuning: Tuning) -> Renderer {
        Renderer { ctx, tuning, accel: AccelChoice::Auto, lanes: None, pipelines: PipelineCache::default() }
    }

    /// This renderer with its kernel instrumented to count the lanes of `loops`
    /// (src/gpu/lanes.rs), which each render reports in `GpuStats::lanes`: a diagnostic, whose
    /// images are the uninstrumented kernel's bit for bit. Renders fail with
    /// `GpuError::NoSubgroups` unless the context was opened `with_subgroups` and has them.
    pub fn with_lane_stats(mut self, loops: Loops) -> Renderer {
        self.lanes = Some(loops);
        self
    }

    /// This renderer with triangle hits found as `accel` asks (`--accel`; `Auto` by default).
    pub fn with_accel(mut self, accel: AccelChoice) -> Renderer {
        self.accel = accel;
        self
    }

    /// The adapter and device this renderer runs on.
    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// How this renderer dispatches the kernel.
    pub fn tuning(&self) -> &Tuning {
        &self.tuning
    }

    /// The tiles a render of `scene` is cut into.
    pub fn tile_plan(&self, scene: &Scene) -> TilePlan {
        let r = &scene.render;
        self.window_plan(scene, &Window::full(r.width, r.height))
    }

    /// Tiles sized for the samples one dispatch traces: one pass's (`Tuning::pass_samples`).
    fn window_plan(&self, scene: &Scene, window: &Window) -> TilePlan {
        TilePlan::new(&self.ctx.limits, &self.tuning, window, self.tuning.pass_samples(scene.render.samples))
    }

    /// Checks that `packed`, cut into `plan`, fits this adapter, naming the first limit it
    /// exceeds.
    pub fn check_limits(&self, packed: &Packed, plan: &TilePlan) -> Result<(), GpuError> {
        check_workgroup(&self.ctx.adapter.name, &self.ctx.limits, self.tuning.workgroup)?;
        if self.tuning.bvh_texels {
            check_texel_limits(&self.ctx.adapter.name, &self.ctx.limits, packed)?;
        }
        check_limits(&self.ctx.adapter.name, &self.ctx.limits, packed, plan)
    }

    /// Renders `request` on this renderer's adapter, handing its rows to `sink` band by band,
    /// top to bottom, as they are read back: the device and the host hold one band of film
    /// rows at a time (`tiles::BAND_BYTES`), however large the image. Each pixel is the one a
    /// whole-frame render gives, bit for bit, with either kernel. `Backend::Gpu` is this; it
    /// fails as `Backend::render_into` says.
    pub(crate) fn render_into(&self, request: &Request, sink: &mut dyn RowSink) -> Result<FrameStats, Error> {
        let Request { scene, window, bailout, kernel, progress } = request;
        self.render_window(scene, *kernel, bailout, window, sink, *progress)
    }

    fn render_window(
        &self,
        scene: &Scene,
        kernel: Kernel,
        bailout: &Bailout,
        window: &Window,
        sink: &mut dyn RowSink,
        progress: Progress,
    ) -> Result<FrameStats, Error> {
        let r = &scene.render;
        assert_eq!((window.frame_width, window.frame_height), (r.width, r.height), "a window of this scene's frame");
        let start = Instant::now();
        self.ctx.check_lost()?;
        let precision = r.precision;
        if precision == Precision::F64 && !self.ctx.shader_f64 {
            return Err(GpuError::NoF64 { adapter: self.ctx.adapter.name.clone() }.into());
        }
        if self.lanes.is_some() && !self.ctx.subgroups {
            return Err(GpuError::NoSubgroups { adapter: self.ctx.adapter.name.clone() }.into());
        }
        let (mut packed, constants, accel) = self.pack_for(scene, bailout, kernel)?;
        let s = &mut packed.settings;
        (s.window_x0, s.window_x1, s.window_y1) = (window.x0, window.x1(), window.y1());
        s.film_row = (padded_row_bytes(window.width) / 16) as u32;
        let plan = self.window_plan(scene, window);
        self.check_limits(&packed, &plan)?;
        let building = Instant::now();
        let (pipeline, cached) = self.pipelines.get(&self.ctx, precision, accel, self.lanes, &constants)?;
        let pipeline_ms = building.elapsed().as_secs_f64() * 1e3;
        let variant = KernelVariant {
            kernel,
            precision,
            constants: constants.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
            cached,
            triangles: triangle_path(&packed, &constants, accel),
            accel,
            bvh_loads: self.bvh_loads(),
        };

        let device = &self.ctx.device;
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        // Each tile in passes of `pass` samples per pixel, one dispatch each (`Tuning::pass_samples`).
        let pass = self.tuning.pass_samples(r.samples);
        let passes = r.samples.div_ceil(pass);
        let extras = Extras {
            passes,
            timestamps: self.ctx.timestamps,
            lanes: self.lanes.is_some(),
            bvh_texels: self.tuning.bvh_texels,
        };
        let buffers = FrameBuffers::upload(device, &self.ctx.queue, &packed, &plan, extras);
        let driver = (accel == Accel::Driver).then(|| DriverScene::build(&self.ctx, &packed.triangles));
        let bind_group = buffers.bind_group(device, &pipeline, driver.as_ref());
        let (mut pixels, mut census) = (Vec::new(), Vec::new());
        for ty in 0..plan.tiles_y {
            for tile in plan.row(ty) {
                for p in 0..passes {
                    if crate::interrupt::requested() {
                        return Err(Error::Interrupted);
                    }
                    let samples = p * pass..((p + 1) * pass).min(r.samples);
                    self.dispatch(&pipeline, &buffers, &bind_group, &packed, tile, samples, tile.index * passes + p)?;
                }
                progress(tile.index + 1, plan.count());
            }
            let (y0, rows) = plan.band(ty);
            self.read_band(&buffers, plan.width, rows, &mut pixels, &mut census)?;
            sink.rows(y0, &pixels, &census)?;
        }
        let (counter_bytes, timestamp_bytes, lane_bytes) = self.read_back(&buffers)?;
        if let Some(e) = pollster::block_on(oom.pop()) {
            return Err(GpuError::Device { stage: "allocating buffers", message: e.to_string() }.into());
        }
        if let Some(e) = pollster::block_on(validation.pop()) {
            return Err(GpuError::Device { stage: "rendering", message: e.to_string() }.into());
        }

        let period_ns = self.ctx.queue.get_timestamp_period() as f64;
        let stride = wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT as usize;
        let counts = sum_counters(bytemuck::cast_slice(&counter_bytes));
        // Every sample counts one eye ray, so a dispatch that skipped pixels shows here. Mesa
        // 22.3.6's llvmpipe skipped an invocation's remaining rows once its loops had taken
        // 65535 turns together, which `Tuning::samples_per_invocation` now keeps renders clear
        // of (tuning::CPU_SAMPLES_PER_INVOCATION); a cut in an invocation's last row, which
        // leaves that pixel short of samples, does not show here.
        let expected = window.pixels() * r.samples as u64;
        if counts.eye != expected {
            return Err(Error::Gpu(GpuError::Device {
                stage: "checking the render",
                message: format!(
                    "the kernel traced {} of the {expected} primary rays (workgroup {:?}, {} rows per invocation); \
                     the image would be incomplete",
                    counts.eye, self.tuning.workgroup, self.tuning.rows_per_invocation
                ),
            }));
        }
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        let (ms, timer) = match timestamp_bytes {
            Some(b) => (sum_timestamps(&b, stride, period_ns), Timer::Timestamps),
            None => (wall_ms, Timer::Wall),
        };
        let gpu = GpuStats {
            tiles: plan.count(),
            bvh_build_ms: packed.bvh_build_ms,
            pipeline_ms: if cached { 0.0 } else { pipeline_ms },
            variant,
            lanes: lane_bytes.map(|b| LaneCounts::from_words(bytemuck::cast_slice(&b))),
        };
        Ok(FrameStats { counts, ms, timer, wall_ms, gpu: Some(gpu) })
    }

    /// The override constants of `kernel` for `scene` on this renderer (what a render with it
    /// builds its pipeline with; `examples/compile_time.rs` times that build).
    pub fn kernel_constants(&self, scene: &Scene, kernel: Kernel) -> Result<Constants, GpuError> {
        self.pack_for(scene, &Bailout::of(scene), kernel).map(|(_, constants, _)| constants)
    }

    /// The scene packed for this renderer's way of finding triangles, the kernel's constants,
    /// and that way as resolved. The driver's structures hold triangles only, so for them the
    /// spheres stay in the flat list; triangles the kernel tests from registers (at most 16, CPU
    /// adapters) are tested there whatever `--accel` says, and the render reports the BVH path.
    fn pack_for(
        &self,
        scene: &Scene,
        bailout: &Bailout,
        kernel: Kernel,
    ) -> Result<(Packed, Constants, Accel), GpuError> {
        let triangles = scene.triangles.len() as u32;
        let from = self.tuning.bvh_spheres_from;
        let tree_holds_more = in_tree(scene.spheres.len(), from) || in_tree(scene.quadrics.len(), from);
        let mut accel = self.accel.resolve(&self.ctx, scene.render.precision, triangles, tree_holds_more)?;
        let spheres_from = if accel == Accel::Driver { usize::MAX } else { self.tuning.bvh_spheres_from };
        let packed = pack_with(scene, bailout, spheres_from);
        let constants = self.constants(scene, &packed, kernel);
        if packed.settings.num_triangles == 0 || shader::triangles_in_registers(&constants) {
            accel = Accel::Bvh;
        }
        Ok((packed, constants, accel))
    }

    /// The form of load the BVH walk takes on this renderer (`Tuning::bvh_texels`), and why.
    fn bvh_loads(&self) -> BvhLoads {
        let default = bvh_texels_for(self.ctx.device_type, &self.ctx.adapter.driver);
        match (self.tuning.bvh_texels, default.form == "texels") {
            (a, b) if a == b => default,
            (texels, _) => BvhLoads {
                form: if texels { "texels" } else { "buffers" },
                reason: "the renderer's tuning (WHITTED_BVH_TEXELS, or a caller's) overrides the adapter's default",
            },
        }
    }

    /// The override constants of the kernel this render needs.
    fn constants(&self, scene: &Scene, packed: &Packed, kernel: Kernel) -> Constants {
        let features = Features::of(scene);
        let s = &packed.settings;
        let counts =
            [s.num_spheres, s.num_planes, s.num_quadrics, s.num_lights, scene.materials.len() as u32, s.num_triangles];
        shader::constants(
            (kernel == Kernel::Specialised).then_some(&features),
            scene.render.ray_offset,
            counts,
            packed.fits_small,
            shader::InBvh {
                triangles: s.flat_triangles == 0,
                spheres: s.num_bvh_spheres > 0,
                quadrics: s.num_bvh_quadrics > 0,
            },
            &self.tuning,
        )
    }

    /// One pass over a tile, `samples` of each pixel: its origin and samples into the settings,
    /// one compute pass with a timestamp pair (resolved into slot `slot`), one submit, waited on
    /// (the next dispatch's settings write must not overtake it).
    #[allow(clippy::too_many_arguments)]
    fn dispatch(
        &self,
        pipeline: &Pipeline,
        buffers: &FrameBuffers,
        bind_group: &wgpu::BindGroup,
        packed: &Packed,
        tile: Tile,
        samples: std::ops::Range<u32>,
        slot: u32,
    ) -> Result<(), GpuError> {
        let mut s = packed.settings;
        s.tile_x = tile.x0;
        s.tile_y = tile.y0;
        s.tile_index = tile.index;
        (s.sample_begin, s.sample_end) = (samples.start, samples.end);
        // Ordered before this tile's submit, after the previous one's: queue writes take effect
        // at the next submit.
        self.ctx.queue.write_buffer(&buffers.settings, 0, bytemuck::bytes_of(&s));
        let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
        {
            let timestamp_writes = buffers.timestamps.as_ref().map(|(set, _)| wgpu::ComputePassTimestampWrites {
                query_set: set,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
            let mut pass =
                encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("tile"), timestamp_writes });
            pass.set_pipeline(&pipeline.pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            let (px, py) = self.tuning.workgroup_pixels();
            pass.dispatch_workgroups(tile.width.div_ceil(px), tile.height.div_ceil(py), 1);
        }
        if let Some((set, resolve)) = &buffers.timestamps {
            encoder.resolve_query_set(set, 0..2, resolve, slot as u64 * wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT);
        }
        let submission = self.ctx.queue.submit([encoder.finish()]);
        self.ctx.wait(submission)
    }

    /// Copies the first `rows` rows of the film buffer (the band just rendered) to its readback
    /// buffer and unpads them into `pixels` and `census`, replacing what they held.
    fn read_band(
        &self,
        b: &FrameBuffers,
        width: u32,
        rows: u32,
        pixels: &mut Vec<[f32; 3]>,
        census: &mut Vec<u32>,
    ) -> Result<(), GpuError> {
        let size = rows as u64 * b.row_bytes;
        let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(&b.film, 0, &b.film_readback, 0, size);
        let submission = self.ctx.queue.submit([encoder.finish()]);
        let slice = b.film_readback.slice(..size);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.ctx.wait(submission)?;
        pixels.clear();
        census.clear();
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Device { stage: "reading back", message: e.to_string() })?;
            unpad_rows(&view, b.row_bytes as usize, width, rows, pixels, census);
        }
        b.film_readback.unmap();
        Ok(())
    }

    /// Copies the counters, the timestamps and the lane counters to mappable buffers and returns
    /// their bytes.
    #[allow(clippy::type_complexity)]
    fn read_back(&self, b: &FrameBuffers) -> Result<(Vec<u8>, Option<Vec<u8>>, Option<Vec<u8>>), GpuError> {
        let device = &self.ctx.device;
        let staging = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let counters = staging("counters readback", b.counters.size());
        let timestamps = b.timestamps.as_ref().map(|(_, r)| (r, staging("timestamp readback", r.size())));
        let lanes = b.lanes.as_ref().map(|l| (l, staging("lane counters readback", l.size())));
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(&b.counters, 0, &counters, 0, b.counters.size());
        for (src, dst) in timestamps.iter().chain(&lanes) {
            encoder.copy_buffer_to_buffer(src, 0, dst, 0, src.size());
        }
        let submission = self.ctx.queue.submit([encoder.finish()]);
        let mapped: Vec<&wgpu::Buffer> =
            [Some(&counters), timestamps.as_ref().map(|(_, d)| d), lanes.as_ref().map(|(_, d)| d)]
                .into_iter()
                .flatten()
                .collect();
        for buffer in &mapped {
            buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        }
        self.ctx.wait(submission)?;
        let bytes = |b: &wgpu::Buffer| -> Result<Vec<u8>, GpuError> {
            let view = b
                .slice(..)
                .get_mapped_range()
                .map_err(|e| GpuError::Device { stage: "reading back", message: e.to_string() })?;
            Ok(view.to_vec())
        };
        let timestamp_bytes = match &timestamps {
            Some((_, dst)) => Some(bytes(dst)?),
            None => None,
        };
        let lane_bytes = match &lanes {
            Some((_, dst)) => Some(bytes(dst)?),
            None => None,
        };
        Ok((bytes(&counters)?, timestamp_bytes, lane_bytes))
    }
}

/// The triangle path the kernel built with `constants` takes.
fn triangle_path(packed: &Packed, constants: &[(&str, f64)], accel: Accel) -> TrianglePath {
    let triangles = packed.settings.num_triangles;
    let (spheres, quadrics) = (packed.settings.num_bvh_spheres, packed.settings.num_bvh_quadrics);
    // Spheres or quadrics in the tree rule out the register path (pack.rs leaves out the
    // small-scene block).
    if triangles + spheres + quadrics == 0 {
        TrianglePath::None
    } else if accel == Accel::Driver {
        TrianglePath::Driver { triangles }
    } else if spheres + quadrics == 0 && shader::triangles_in_registers(constants) {
        TrianglePath::Registers { triangles }
    } else {
        let flat = packed.settings.flat_triangles != 0;
        TrianglePath::Bvh { triangles, flat, spheres, quadrics, nodes: packed.bvh.len() as u32 }
    }
}
