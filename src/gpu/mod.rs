//! The GPU back end: one WGSL compute kernel run through wgpu, headless, on any adapter.

pub mod bvh;
mod context;
pub mod pack;
mod render;
pub mod shader;

pub use context::{AdapterSummary, GpuContext, GpuError};
pub use render::{GpuRender, Kernel};
