//! What a render gives back: the film in memory (`Frame`) or, for a render streamed into a row
//! sink, only its statistics (`FrameStats`), with the GPU's own figures in an optional part.

use crate::film::Film;
use crate::gpu::KernelVariant;
use crate::stats::RayCounts;

spelled! {
    /// What measured a render's `ms`.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Timer {
        /// The GPU's timestamp queries around each dispatch, summed: kernel time only.
        Timestamps,
        /// The wall clock around the whole render, as its caller waited for it (the CPU
        /// reference, and adapters without timestamp queries).
        Wall,
    }
}

/// A render held in memory: its film, each pixel's ray counts, and its statistics.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Linear radiance per pixel of the request's window.
    pub film: Film,
    /// Each pixel's own ray counts, packed as `stats::pixel_census` packs them, in film order.
    pub census: Vec<u32>,
    /// What the render traced and how long it took.
    pub stats: FrameStats,
}

/// What a render traced and how long it took, on either back end.
#[derive(Clone, Debug)]
pub struct FrameStats {
    /// Every ray the render traced, by kind.
    pub counts: RayCounts,
    /// Milliseconds the render took, as `timer` measured them.
    pub ms: f64,
    /// What measured `ms`: never a silent fallback from one to the other.
    pub timer: Timer,
    /// Milliseconds of wall clock around the whole render (upload, dispatch and readback on
    /// the GPU), as the caller waited for it.
    pub wall_ms: f64,
    /// What only the GPU back end reports; `None` from the CPU reference.
    pub gpu: Option<GpuStats>,
}

/// What only the GPU back end reports about a render.
#[derive(Clone, Debug)]
pub struct GpuStats {
    /// Tiles the render was cut into (`Renderer::tile_plan`), each one dispatch per pass of
    /// samples.
    pub tiles: u32,
    /// Host time building the BVH, part of `wall_ms`.
    pub bvh_build_ms: f64,
    /// Time building the kernel's pipeline for this render (shader translation and the
    /// driver's compile), part of `wall_ms`; 0 when the renderer had already built it.
    pub pipeline_ms: f64,
    /// The kernel variant that rendered it.
    pub variant: KernelVariant,
    /// What the kernel counted of its lanes, where the renderer was asked to
    /// (`Renderer::with_lane_stats`; src/gpu/lanes.rs).
    pub lanes: Option<crate::gpu::lanes::LaneCounts>,
}
