//! Why a render's rows could not go where they were sent: the image file, or a film too large
//! to hold in memory.

use std::path::PathBuf;

/// Why a film could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FilmError {
    /// The output path ends in neither `.png` nor `.exr` (any case).
    #[error("{}: unsupported output format (use .png for an 8-bit tone-mapped image or .exr for linear radiance)", .0.display())]
    UnknownFormat(PathBuf),
    /// A file or directory could not be created, written, synced or renamed, or the output's
    /// directory does not exist.
    #[error("{}: cannot write image: {source}", path.display())]
    Write {
        /// The output that could not be written (or its directory); the temporary file beside it is removed.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The image encoder failed.
    #[error("{}: cannot encode image: {message}", path.display())]
    Encode {
        /// The output being encoded.
        path: PathBuf,
        /// The encoder's error.
        message: String,
    },
    /// The render stopped before its last row (an error, or Ctrl-C), so nothing was written.
    #[error("{}: the render stopped after {rows} rows; nothing was written", path.display())]
    Incomplete {
        /// The output that was not written.
        path: PathBuf,
        /// Rows of the window that had arrived.
        rows: u32,
    },
    /// A film held in memory whole (the library's `Film`, not a render to a file, which streams)
    /// would not fit.
    #[error("a {width}x{height} film needs {} in memory, which cannot be allocated; render to a file, which streams rows, or render a smaller size", crate::bytes::bytes_text(*bytes))]
    TooLarge {
        /// The film's width.
        width: u32,
        /// Its height.
        height: u32,
        /// The bytes it needs.
        bytes: u64,
    },
}
