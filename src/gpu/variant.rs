//! What a GPU render reports about the kernel that ran it: the kernel, its precision and
//! override constants, and how it found triangle hits.

use super::accel::Accel;
pub use super::tuning::BvhLoads;
use crate::render::Kernel;
use crate::scene::Precision;

/// How the kernel finds triangle hits for a render (and sphere hits, where the BVH holds them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "path")]
pub enum TrianglePath {
    /// The scene has none.
    None,
    /// At most `shader::UNROLL_LIMIT`, tested brute force from registers (CPU adapters,
    /// specialised kernel, small scene).
    Registers {
        /// Triangles the kernel tests: the scene's, less any of zero area.
        triangles: u32,
    },
    /// Through the BVH (`bvh.wgsl`), with the spheres and the quadrics where the scene has many
    /// (`Tuning::bvh_spheres_from`).
    Bvh {
        /// Triangles the kernel tests: the scene's, less any of zero area.
        triangles: u32,
        /// Whether those triangles are tested one by one beside the tree, not in it (a few beside
        /// spheres or quadrics in it: `FLAT_TRIANGLES` in shaders/scene.wgsl).
        flat: bool,
        /// Spheres in the BVH with them (0: the spheres, if any, are in the flat list).
        spheres: u32,
        /// Quadrics in the BVH with them (0: the quadrics, if any, are in the flat list).
        quadrics: u32,
        /// Nodes of the BVH over them.
        nodes: u32,
    },
    /// Through the driver's acceleration structures (`accel.rs`, `accel.wgsl`); the spheres
    /// and quadrics are in the flat lists.
    Driver {
        /// Triangles the kernel tests: the scene's, less any of zero area.
        triangles: u32,
    },
}

/// The kernel variant a render ran: which kernel, the precision of its geometry, its override
/// constants, whether the pipeline came from this renderer's cache, and its triangle path.
#[derive(Clone, Debug, serde::Serialize)]
pub struct KernelVariant {
    /// General or specialised.
    pub kernel: Kernel,
    /// Floating-point width of the kernel's geometry (`RenderSettings::precision`).
    pub precision: Precision,
    /// The WGSL override constants the pipeline was built with, by name (flags as 0 or 1).
    pub constants: Vec<(String, f64)>,
    /// Whether this renderer had already built the pipeline (else it was built for this render).
    pub cached: bool,
    /// How the kernel found triangle hits.
    pub triangles: TrianglePath,
    /// Our BVH or the driver's structures (`--accel`), as resolved for this render.
    pub accel: Accel,
    /// How the BVH walk (where the render runs it: `triangles` is `Bvh`) loads the BVH's nodes
    /// and the triangles it tests, and why (`Tuning::bvh_texels`).
    pub bvh_loads: BvhLoads,
}
