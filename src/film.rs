//! The linear film both back ends fill, its tone mapping, and PNG / EXR output.

use std::path::{Path, PathBuf};

use crate::output::{ImageWriter, RowSink, Window};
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
    #[error("a {width}x{height} film needs {} in memory, which cannot be allocated; render to a file, which streams rows, or render a smaller size", crate::gpu::bytes_text(*bytes))]
    TooLarge {
        /// The film's width.
        width: u32,
        /// Its height.
        height: u32,
        /// The bytes it needs.
        bytes: u64,
    },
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

/// The image format for an output path (by extension), checked before a render starts so a
/// typo costs nothing: `.png` or `.exr`, in a directory that exists.
pub fn output_format(path: &Path) -> Result<image::ImageFormat, FilmError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("png") => image::ImageFormat::Png,
        Some("exr") => image::ImageFormat::OpenExr,
        _ => return Err(FilmError::UnknownFormat(path.to_path_buf())),
    };
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        let what = if dir.exists() { "is not a directory" } else { "does not exist" };
        let source = std::io::Error::new(std::io::ErrorKind::NotFound, format!("{} {what}", dir.display()));
        return Err(FilmError::Write { path: path.to_path_buf(), source });
    }
    Ok(format)
}

/// One pixel's tone mapping and encoding.
pub fn display(c: [f32; 3], tonemap: Tonemap, gamma: Gamma) -> [u8; 3] {
    let mapped = tone_map(c, tonemap);
    mapped.map(|x| (encode(x, gamma) * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
}

/// Brings a colour into [0, 1]: `max_to_one` divides by the largest channel when it exceeds 1
/// (keeping hue), `clamp` clips each channel.
pub fn tone_map(c: [f32; 3], tonemap: Tonemap) -> [f32; 3] {
    let c = c.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
    match tonemap {
        Tonemap::Clamp => c.map(|x| x.min(1.0)),
        Tonemap::MaxToOne => {
            let m = c[0].max(c[1]).max(c[2]);
            if m > 1.0 { c.map(|x| x / m) } else { c }
        }
    }
}

/// Applies `gamma` to one tone-mapped channel in [0, 1]: `x^(1/g)` for `Gamma::Power(g)`,
/// or the sRGB transfer function.
pub fn encode(x: f32, gamma: Gamma) -> f32 {
    match gamma {
        Gamma::Power(1.0) => x,
        Gamma::Power(g) => x.powf(1.0 / g as f32),
        Gamma::Srgb => {
            if x <= 0.003_130_8 {
                12.92 * x
            } else {
                1.055 * x.powf(1.0 / 2.4) - 0.055
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_to_one_keeps_hue_and_clamp_clips() {
        assert_eq!(tone_map([2.0, 1.0, 0.5], Tonemap::MaxToOne), [1.0, 0.5, 0.25]);
        assert_eq!(tone_map([2.0, 1.0, 0.5], Tonemap::Clamp), [1.0, 1.0, 0.5]);
        assert_eq!(tone_map([0.5, 0.25, 0.0], Tonemap::MaxToOne), [0.5, 0.25, 0.0]);
    }

    #[test]
    fn srgb_encodes_the_standard_points() {
        assert!((encode(0.5, Gamma::Srgb) - 0.735_357).abs() < 1e-5);
        assert_eq!(encode(0.0, Gamma::Srgb), 0.0);
        assert!((encode(1.0, Gamma::Srgb) - 1.0).abs() < 1e-6);
        assert_eq!(encode(0.25, Gamma::Power(1.0)), 0.25);
        assert!((encode(0.25, Gamma::Power(2.0)) - 0.5).abs() < 1e-6);
    }
}
