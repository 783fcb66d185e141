//! `whitted merge`: joining parts (`render --crop` or `--tile`, each recording its window) into
//! the whole frame. The parts must be of one format, of one frame, and cover it exactly once;
//! the pixels are copied, never resampled or re-encoded from another format, so the merged image
//! is the whole-frame render bit for bit.

use std::path::{Path, PathBuf};

use super::{ImageWriter, RowSink, Window};
use crate::film::{FilmError, output_format};
use crate::scene::RenderSettings;

/// Why parts could not be merged. Each names the file it is about.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A part could not be read, or is not a part whitted wrote.
    #[error("{}: {reason}", path.display())]
    Part {
        /// The part.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// Two parts overlap.
    #[error("{} and {} overlap (windows {} and {})", a.display(), b.display(), wa.text(), wb.text())]
    Overlap {
        /// One part.
        a: PathBuf,
        /// The other.
        b: PathBuf,
        /// `a`'s window.
        wa: Window,
        /// `b`'s window.
        wb: Window,
    },
    /// Some pixel of the frame is in no part.
    #[error(
        "the parts leave pixel ({x}, {y}) of the {width}x{height} frame uncovered ({covered} of {total} pixels covered)"
    )]
    Gap {
        /// Column of the first pixel no part covers, row by row from the top.
        x: u32,
        /// Its row.
        y: u32,
        /// The frame's width.
        width: u32,
        /// The frame's height.
        height: u32,
        /// Pixels the parts cover.
        covered: u64,
        /// Pixels in the frame.
        total: u64,
    },
    /// No parts were given.
    #[error("no parts to merge")]
    NoParts,
    /// The merged image could not be written.
    #[error(transparent)]
    Output(#[from] FilmError),
}

/// What `merge` wrote.
#[derive(Debug)]
pub struct Merged {
    /// The frame's size.
    pub width: u32,
    /// The frame's height.
    pub height: u32,
    /// How many parts went in.
    pub parts: usize,
}

/// Joins `parts` into `output`, which must have the parts' format (`.png` or `.exr`).
pub fn merge(parts: &[PathBuf], output: &Path) -> Result<Merged, MergeError> {
    let format = output_format(output)?;
    if parts.is_empty() {
        return Err(MergeError::NoParts);
    }
    for part in parts {
        let ext_format = output_format(part).ok().filter(|f| *f == format);
        if ext_format.is_none() {
            let want = if format == image::ImageFormat::Png { "PNG" } else { "EXR" };
            let reason =
                format!("not a {want} part like the output {}; parts are merged without conversion", output.display());
            return Err(MergeError::Part { path: part.clone(), reason });
        }
    }
    let frame = if format == image::ImageFormat::Png {
        let read: Vec<(Window, Vec<[u8; 3]>)> = parts
            .iter()
            .map(|p| super::png::read(p).map(|(w, px)| (w, bytemuck::cast_vec(px))).map_err(part_err(p)))
            .collect::<Result<_, _>>()?;
        let frame = check_cover(parts, &read)?;
        let mut rgb = Vec::with_capacity(frame.pixels() as usize);
        assemble(&read, frame, |_, row| {
            rgb.extend_from_slice(row);
            Ok(())
        })?;
        super::png::write_rgb8(output, frame, bytemuck::cast_slice(&rgb))?;
        frame
    } else {
        let read: Vec<(Window, Vec<[f32; 3]>)> =
            parts.iter().map(|p| super::exr::read(p).map_err(part_err(p))).collect::<Result<_, _>>()?;
        let frame = check_cover(parts, &read)?;
        let mut writer = ImageWriter::create(output, frame, &RenderSettings::default())?;
        assemble(&read, frame, |y, row| writer.rows(y, row, &[]))?;
        writer.finish()?;
        frame
    };
    Ok(Merged { width: frame.width, height: frame.height, parts: parts.len() })
}

fn part_err(path: &Path) -> impl Fn(String) -> MergeError + '_ {
    move |reason| MergeError::Part { path: path.to_path_buf(), reason }
}

/// The frame every part belongs to, once they are known to cover it exactly once.
fn check_cover<T>(paths: &[PathBuf], parts: &[(Window, Vec<T>)]) -> Result<Window, MergeError> {
    let (w0, _) = &parts[0];
    let frame = Window::full(w0.frame_width, w0.frame_height);
    for (path, (w, _)) in paths.iter().zip(parts) {
        if (w.frame_width, w.frame_height) != (frame.width, frame.height) {
            let reason = format!(
                "its window {} is of a {}x{} frame, {}'s of {}x{}",
                w.text(),
                w.frame_width,
                w.frame_height,
                paths[0].display(),
                frame.width,
                frame.height
            );
            return Err(MergeError::Part { path: path.clone(), reason });
        }
    }
    for i in 0..parts.len() {
        for j in i + 1..parts.len() {
            let (a, b) = (&parts[i].0, &parts[j].0);
            if a.x0 < b.x1() && b.x0 < a.x1() && a.y0 < b.y1() && b.y0 < a.y1() {
                return Err(MergeError::Overlap { a: paths[i].clone(), b: paths[j].clone(), wa: *a, wb: *b });
            }
        }
    }
    let covered: u64 = parts.iter().map(|(w, _)| w.pixels()).sum();
    if covered < frame.pixels() {
        // Without overlaps, some pixel is missing: the first, row by row.
        for y in 0..frame.height {
            let mut spans: Vec<(u32, u32)> =
                parts.iter().filter(|(w, _)| w.y0 <= y && y < w.y1()).map(|(w, _)| (w.x0, w.x1())).collect();
            spans.sort_unstable();
            let mut x = 0;
            for (x0, x1) in spans {
                if x0 > x {
                    break;
                }
                x = x1;
            }
            if x < frame.width {
                let (width, height, total) = (frame.width, frame.height, frame.pixels());
                return Err(MergeError::Gap { x, y, width, height, covered, total });
            }
        }
    }
    Ok(frame)
}

/// Hands each row of the frame, top to bottom, to `row` (frame row, pixels), copied from the
/// parts that cover it.
fn assemble<T: Copy + Default>(
    parts: &[(Window, Vec<T>)],
    frame: Window,
    mut row: impl FnMut(u32, &[T]) -> Result<(), FilmError>,
) -> Result<(), FilmError> {
    let mut line = vec![T::default(); frame.width as usize];
    for y in 0..frame.height {
        for (w, pixels) in parts.iter().filter(|(w, _)| w.y0 <= y && y < w.y1()) {
            let start = (y - w.y0) as usize * w.width as usize;
            line[w.x0 as usize..w.x1() as usize].copy_from_slice(&pixels[start..start + w.width as usize]);
        }
        row(y, &line)?;
    }
    Ok(())
}
