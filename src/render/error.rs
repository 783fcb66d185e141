//! The crate's one error type: what failed, and on which side.

use crate::gpu::GpuError;
use crate::output::FilmError;
use crate::scene::SceneError;

/// Why whitted could not load, render or write something. Each variant says which side failed;
/// its message (`Display`) is one line that says what and where.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file could not be read or is not a valid scene.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The GPU back end cannot run this render or could not finish it (no adapter, a limit, a
    /// device error, rays the kernel did not trace). The CPU reference never gives this.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The rows could not go where the render sent them: the image file, or a film too large to
    /// hold in memory.
    #[error(transparent)]
    Output(#[from] FilmError),
    /// The render was asked to stop (`crate::interrupt::request`) and stopped before its next
    /// unit of work (a band of rows on the CPU, a dispatch on the GPU); what it had sent to its
    /// sink is incomplete and should be discarded.
    #[error("interrupted")]
    Interrupted,
}
