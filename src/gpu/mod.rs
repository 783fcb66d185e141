//! The GPU back end: one WGSL compute kernel run through wgpu, headless, on any adapter.
//!
//! `GpuContext` is the adapter and device; a `Renderer` holds one with its `Tuning` and the
//! pipelines it has built, and renders a frame as the steps in `render`: `pack` the scene,
//! choose the kernel (`shader`), plan the `tiles`, upload (`buffers`), dispatch, `readback`.

pub mod accel;
mod buffers;
pub mod bvh;
mod context;
mod error;
pub mod lanes;
pub mod pack;
mod pipeline;
mod readback;
mod render;
pub mod shader;
pub mod tiles;
pub mod tuning;
mod variant;

pub use accel::{Accel, AccelChoice};
pub use context::{AdapterSummary, GpuContext};
pub use error::GpuError;
// `whitted info` prints sizes through this name.
pub use crate::bytes::bytes_text;
pub use render::Renderer;
pub use tuning::Tuning;
pub use variant::{KernelVariant, TrianglePath};
