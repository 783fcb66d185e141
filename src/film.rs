//! The linear film both back ends fill, the row sink that gathers a render into one, and its
//! 8-bit and file output (through `output`).

use std::path::Path;

pub use crate::output::FilmError;
// The command line checks an output path through this name.
pub use crate::output::output_format;
use crate::output::{ImageWriter, RowSink, Window, display};
use crate::scene::{Gamma, RenderSettings, Tonemap};

/// Linear f32 RGB radiance, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// `width * height` linear RGB radiance values, row by row from the top-left pixel; index
    /// `y * width + x`.
    pub pixels: Vec<[f32; 3]>,
}

impl Film {
    /// The linear RGB of pixel (`x`, `y`), `x` from the left and `y` from the top. The caller keeps
    /// `x < width` and `y < height`: only an index past the last pixel panics.
    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// 8-bit display values: tone map out-of-gamut colours, then encode with `gamma`.
    pub fn to_rgb8(&self, tonemap: Tonemap, gamma: Gamma) -> Vec<u8> {
        self.pixels.iter().flat_map(|&c| display(c, tonemap, gamma)).collect()
    }

    /// Writes `.png` (tone-mapped, 8-bit) or `.exr` (linear f32) by the extension, through
    /// `output::ImageWriter`: into a temporary file beside `path` that is renamed into place only
    /// when complete, so an interrupted or failed run never leaves a truncated image behind.
    pub fn save(&self, path: &Path, settings: &RenderSettings) -> Result<(), FilmError> {
        let mut writer = ImageWriter::create(path, Window::full(self.width, self.height), settings)?;
        writer.rows(0, &self.pixels, &[])?;
        writer.finish()
    }
}

/// Gathers a render's rows into a `Film` of the window's size, and the pixels' census where the
/// back end gives one.
pub struct FilmSink {
    /// The film so far.
    pub film: Film,
    /// Each pixel's census, in film order; empty unless the back end gave one.
    pub census: Vec<u32>,
}

impl FilmSink {
    /// An empty film for `window`, its memory reserved up front, or `FilmError::TooLarge` with
    /// the bytes it would need.
    pub fn new(window: &Window) -> Result<FilmSink, FilmError> {
        let n = window.pixels() as usize;
        let mut pixels = Vec::new();
        pixels.try_reserve_exact(n).map_err(|_| FilmError::TooLarge {
            width: window.width,
            height: window.height,
            bytes: window.pixels().saturating_mul(std::mem::size_of::<[f32; 3]>() as u64),
        })?;
        Ok(FilmSink { film: Film { width: window.width, height: window.height, pixels }, census: Vec::new() })
    }
}

impl RowSink for FilmSink {
    fn rows(&mut self, _y: u32, pixels: &[[f32; 3]], census: &[u32]) -> Result<(), FilmError> {
        self.film.pixels.extend_from_slice(pixels);
        self.census.extend_from_slice(census);
        Ok(())
    }
}
