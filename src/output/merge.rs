//! `whitted merge`: joining parts (`render --crop` or `--tile`, each recording its window) into
//! the whole frame. The parts must be of one format, of one frame, and cover it exactly once;
//! the pixels are copied, never resampled or re-encoded from another format, so the merged image
//! is the whole-frame render bit for bit.

use std::path::{Path, PathBuf};

use super::{FilmError, ImageWriter, RowSink, Window, output_format};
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
    // The windows first, from the files' headers: a gap or an overlap costs no decoding.
    let png = format == image::ImageFormat::Png;
    let windows: Vec<Window> = parts
        .iter()
        .map(|p| if png { super::png::read_window(p) } else { super::exr::read_window(p) }.map_err(part_err(p)))
        .collect::<Result<_, _>>()?;
    let frame = check_cover(parts, &windows)?;
    if png {
        let load = |p: &Path| super::png::read(p).map(bytemuck::cast_vec::<u8, [u8; 3]>);
        let mut rows = Rows::new(parts, &windows, frame, load);
        super::png::write_rgb8_rows(output, frame, |y, out| -> Result<(), MergeError> {
            out.copy_from_slice(bytemuck::cast_slice(rows.row(y)?));
            Ok(())
        })?;
    } else {
        let mut rows = Rows::new(parts, &windows, frame, super::exr::read);
        let mut writer = ImageWriter::create(output, frame, &RenderSettings::default())?;
        for y in 0..frame.height {
            let row = rows.row(y)?;
            writer.rows(y, row, &[])?;
        }
        writer.finish()?;
    }
    Ok(Merged { width: frame.width, height: frame.height, parts: parts.len() })
}

fn part_err(path: &Path) -> impl Fn(String) -> MergeError + '_ {
    move |reason| MergeError::Part { path: path.to_path_buf(), reason }
}

/// The frame every part belongs to, once they are known to cover it exactly once.
fn check_cover(paths: &[PathBuf], parts: &[Window]) -> Result<Window, MergeError> {
    let w0 = &parts[0];
    let frame = Window::full(w0.frame_width, w0.frame_height);
    for (path, w) in paths.iter().zip(parts) {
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
            let (a, b) = (&parts[i], &parts[j]);
            if a.x0 < b.x1() && b.x0 < a.x1() && a.y0 < b.y1() && b.y0 < a.y1() {
                return Err(MergeError::Overlap { a: paths[i].clone(), b: paths[j].clone(), wa: *a, wb: *b });
            }
        }
    }
    let covered: u64 = parts.iter().map(Window::pixels).sum();
    if covered < frame.pixels() {
        // Without overlaps, some pixel is missing: the first, row by row.
        for y in 0..frame.height {
            let mut spans: Vec<(u32, u32)> =
                parts.iter().filter(|w| w.y0 <= y && y < w.y1()).map(|w| (w.x0, w.x1())).collect();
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

/// The frame's rows, top to bottom, copied from the parts that cover them. A part is decoded when
/// the first of its rows is asked for and dropped after its last, so a merge of bands holds one
/// band at a time (crops side by side, the parts of the current row).
struct Rows<'a, T, L> {
    paths: &'a [PathBuf],
    windows: &'a [Window],
    /// Part indices by first row.
    order: Vec<usize>,
    next: usize,
    active: Vec<(Window, Vec<T>)>,
    line: Vec<T>,
    load: L,
}

impl<'a, T: Copy + Default, L: Fn(&Path) -> Result<Vec<T>, String>> Rows<'a, T, L> {
    fn new(paths: &'a [PathBuf], windows: &'a [Window], frame: Window, load: L) -> Self {
        let mut order: Vec<usize> = (0..windows.len()).collect();
        order.sort_by_key(|&i| windows[i].y0);
        Rows {
            paths,
            windows,
            order,
            next: 0,
            active: Vec::new(),
            line: vec![T::default(); frame.width as usize],
            load,
        }
    }

    /// Row `y`; rows are asked for in order. `check_cover` has made sure every pixel of it is in
    /// exactly one part.
    fn row(&mut self, y: u32) -> Result<&[T], MergeError> {
        self.active.retain(|(w, _)| w.y1() > y);
        while let Some(&i) = self.order.get(self.next).filter(|&&i| self.windows[i].y0 == y) {
            let (path, window) = (&self.paths[i], self.windows[i]);
            let pixels = (self.load)(path).map_err(part_err(path))?;
            if pixels.len() as u64 != window.pixels() {
                return Err(part_err(path)(format!("its pixels do not fill its window {}", window.text())));
            }
            self.active.push((window, pixels));
            self.next += 1;
        }
        for (w, pixels) in &self.active {
            let start = (y - w.y0) as usize * w.width as usize;
            self.line[w.x0 as usize..w.x1() as usize].copy_from_slice(&pixels[start..start + w.width as usize]);
        }
        Ok(&self.line)
    }
}
