//! How the kernel finds triangle hits: our own BVH (src/gpu/bvh.rs, walked by shaders/bvh.wgsl)
//! or the driver's acceleration structures through ray queries (shaders/accel.wgsl), where the
//! adapter offers `EXPERIMENTAL_RAY_QUERY`. Both sit behind one function of the kernel,
//! `bvh_closest(ray, t_max, any_hit)`; src/gpu/shader.rs puts one or the other in the source.
//!
//! On the driver path only the triangles are in the driver's structures (one BLAS, one
//! instance, each triangle slightly enlarged); spheres stay in the flat list. The driver
//! proposes candidate triangles and our watertight test decides each one, so t, the hit point,
//! its error bound and the spawn offset are ours as on the BVH path, and `tests/suite/stability/`
//! holds there too (the driver's own test let rays slip through a closed mesh's vertices on
//! lavapipe). Images agree with the BVH path within the parity tolerance rather than bit for
//! bit: the driver prunes by its own t of the best candidate so far, so two triangles within a
//! few ulps of the same distance can resolve differently.

use wgpu::util::DeviceExt;

use super::context::GpuContext;
use super::error::GpuError;
use super::pack::GpuTriangle;
use crate::scene::Precision;

spelled! {
    /// What a render asks for (`--accel`; each `message` is its line in the command line's help).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum AccelChoice {
        /// The driver's structures on an adapter that offers them and is not a CPU; our BVH
        /// otherwise. On lavapipe (a CPU adapter) our BVH measured faster (docs/lavapipe.md,
        /// "Driver ray queries"); no GPU with ray-tracing hardware has been measured yet, so there
        /// auto takes the driver's, on the expectation that its hardware traversal wins.
        #[default]
        #[strum(
            message = "The driver's structures on a GPU that has ray queries where our tree would hold only triangles, our BVH on lavapipe (measured faster there) and elsewhere"
        )]
        Auto,
        /// Our BVH (src/gpu/bvh.rs, shaders/bvh.wgsl).
        #[strum(message = "Our BVH")]
        Bvh,
        /// The driver's structures; an error where the adapter has no ray queries.
        #[strum(message = "The driver's acceleration structures through ray queries (an error without them)")]
        Driver,
    }
}

spelled! {
    /// What a render used.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum Accel {
        /// Our BVH (or, for at most 16 triangles on a CPU adapter, registers).
        Bvh,
        /// The driver's acceleration structures through ray queries.
        Driver,
    }
}

impl AccelChoice {
    /// The path a render of `triangles` triangles in `precision` takes on `ctx`. A scene
    /// without triangles has nothing for the driver's structures to hold and takes the BVH path
    /// (which then walks nothing); `Driver` is an error where the adapter has no ray queries or
    /// the geometry is f64 (ray queries are f32). `tree_holds_more` says that our tree would also
    /// hold the scene's spheres or quadrics (`Tuning::bvh_spheres_from`): the driver's structures
    /// hold triangles only, so with them every ray would test those one by one, and `Auto` keeps
    /// our BVH (`auto_picks_driver`).
    pub fn resolve(
        self,
        ctx: &GpuContext,
        precision: Precision,
        triangles: u32,
        tree_holds_more: bool,
    ) -> Result<Accel, GpuError> {
        match self {
            AccelChoice::Bvh => Ok(Accel::Bvh),
            _ if triangles == 0 => Ok(Accel::Bvh),
            AccelChoice::Auto => Ok(if auto_picks_driver(ctx.ray_query, precision, ctx.device_type, tree_holds_more) {
                Accel::Driver
            } else {
                Accel::Bvh
            }),
            AccelChoice::Driver if !ctx.ray_query => Err(GpuError::NoRayQuery { adapter: ctx.adapter.name.clone() }),
            AccelChoice::Driver if precision == Precision::F64 => Err(GpuError::NoRayQueryF64),
            AccelChoice::Driver => Ok(Accel::Driver),
        }
    }
}

/// Whether `--accel auto` takes the driver's structures: on a GPU with ray queries, in f32, and
/// only where our tree would hold nothing but triangles (SPD balls' 7381 spheres or rings' 4200
/// cylinders would otherwise be tested by every ray, beside a driver structure over a floor).
fn auto_picks_driver(ray_query: bool, precision: Precision, device: wgpu::DeviceType, tree_holds_more: bool) -> bool {
    ray_query && precision == Precision::F32 && device != wgpu::DeviceType::Cpu && !tree_holds_more
}

/// The driver's structures over a frame's triangles: one BLAS of them in the order of the
/// triangle buffer (so a committed hit's primitive index is the buffer index), in one TLAS
/// instance. The BLAS and the vertex buffer are kept alive with the TLAS.
pub(crate) struct DriverScene {
    pub tlas: wgpu::Tlas,
    _blas: wgpu::Blas,
    _vertices: wgpu::Buffer,
}

/// The triangle's vertices moved apart in its plane, away from its centroid, by 2^-10 of their
/// distance from it plus 2^-12 of their largest coordinate (at least 2^-20): far beyond the
/// rounding of any f32 triangle test, so the driver proposes every triangle our watertight test
/// can hit (accel.wgsl decides). Computed in f64 and rounded outward from the centroid.
fn enlarged(t: &GpuTriangle) -> [[f32; 3]; 3] {
    let v = [t.v0, t.v1, t.v2].map(|p| glam::DVec3::from(p.map(f64::from)));
    let c = (v[0] + v[1] + v[2]) / 3.0;
    v.map(|p| {
        let d = p - c;
        let grow =
            d * 2f64.powi(-10) + d.normalize_or_zero() * (p.abs().max_element() * 2f64.powi(-12)).max(2f64.powi(-20));
        let q = p + grow;
        [q.x as f32, q.y as f32, q.z as f32]
    })
}

const IDENTITY: [f32; 12] = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];

impl DriverScene {
    /// Builds the structures over `triangles` (eye-relative f32, as packed) and submits the
    /// build; later submissions on the queue see it built.
    pub fn build(ctx: &GpuContext, triangles: &[GpuTriangle]) -> DriverScene {
        let device = &ctx.device;
        let vertices: Vec<[f32; 3]> = triangles.iter().flat_map(enlarged).collect();
        let vbuf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("driver BLAS vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::BLAS_INPUT,
        });
        // Every query forces the triangles non-opaque, so each becomes a candidate that our own
        // test decides (accel.wgsl).
        let size = wgpu::BlasTriangleGeometrySizeDescriptor {
            vertex_format: wgpu::VertexFormat::Float32x3,
            vertex_count: vertices.len() as u32,
            index_format: None,
            index_count: None,
            flags: wgpu::AccelerationStructureGeometryFlags::OPAQUE,
        };
        let blas = device.create_blas(
            &wgpu::CreateBlasDescriptor {
                label: Some("whitted triangles"),
                flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
                update_mode: wgpu::AccelerationStructureUpdateMode::Build,
            },
            wgpu::BlasGeometrySizeDescriptors::Triangles { descriptors: vec![size.clone()] },
        );
        let mut tlas = device.create_tlas(&wgpu::CreateTlasDescriptor {
            label: Some("whitted scene"),
            max_instances: 1,
            flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
            update_mode: wgpu::AccelerationStructureUpdateMode::Build,
        });
        tlas[0] = Some(wgpu::TlasInstance::new(&blas, IDENTITY, 0, 0xff));
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("build AS") });
        let geometry = wgpu::BlasTriangleGeometry {
            size: &size,
            vertex_buffer: &vbuf,
            first_vertex: 0,
            vertex_stride: 12,
            index_buffer: None,
            first_index: None,
            transform_buffer: None,
            transform_buffer_offset: None,
        };
        enc.build_acceleration_structures(
            std::iter::once(&wgpu::BlasBuildEntry {
                blas: &blas,
                geometry: wgpu::BlasGeometries::TriangleGeometries(vec![geometry]),
            }),
            std::iter::once(&tlas),
        );
        ctx.queue.submit([enc.finish()]);
        DriverScene { tlas, _blas: blas, _vertices: vbuf }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `auto` takes the driver's structures only on a GPU with ray queries, in f32, where our
    /// tree would hold triangles alone; each condition alone turns it back to our BVH.
    #[test]
    fn auto_takes_the_driver_only_where_the_tree_would_hold_triangles_alone() {
        use wgpu::DeviceType::{Cpu, DiscreteGpu};
        assert!(auto_picks_driver(true, Precision::F32, DiscreteGpu, false));
        assert!(!auto_picks_driver(true, Precision::F32, DiscreteGpu, true), "spheres or quadrics in the tree");
        assert!(!auto_picks_driver(false, Precision::F32, DiscreteGpu, false), "no ray queries");
        assert!(!auto_picks_driver(true, Precision::F64, DiscreteGpu, false), "f64");
        assert!(!auto_picks_driver(true, Precision::F32, Cpu, false), "lavapipe");
    }
}
