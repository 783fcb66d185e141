//! Where a render's pixels go. A render covers a [`Window`] of the frame (all of it, a crop, or
//! one of N bands for a job array) and hands its rows, top to bottom, to a [`RowSink`]: a
//! `film::FilmSink` that gathers them into a `Film` for the library and the tests, or an
//! [`ImageWriter`] that streams them into a PNG or EXR file, so that no back end ever holds the
//! whole frame (an 8192x8192 film alone is 805 MB). A part records its window in the file (the
//! EXR data window, or a PNG text chunk), and [`merge`] joins parts into the whole image. The
//! errors of all of it are [`FilmError`]s; tone mapping for 8-bit output is in `tonemap`.

mod encoder;
mod error;
mod exr;
pub mod merge;
mod png;
mod tonemap;
mod window;
mod writer;

pub use error::FilmError;
pub use tonemap::{display, encode, tone_map};
pub use window::Window;
pub use writer::{ImageWriter, output_format};

/// Receives a render's rows, top to bottom, each `Window::width` pixels of linear RGB.
pub trait RowSink {
    /// Rows from frame row `y` on (`pixels.len() / width` of them), and each pixel's census
    /// (`stats::pixel_census`) where the back end has it, else an empty slice.
    fn rows(&mut self, y: u32, pixels: &[[f32; 3]], census: &[u32]) -> Result<(), FilmError>;
}
