//! Where a render's pixels go. A render covers a [`Window`] of the frame (all of it, a crop, or
//! one of N bands for a job array) and hands its rows, top to bottom, to a [`RowSink`]: a
//! [`FilmSink`] that gathers them into a `Film` for the library and the tests, or an
//! [`ImageWriter`] that streams them into a PNG or EXR file, so that no back end ever holds the
//! whole frame (an 8192x8192 film alone is 805 MB). A part records its window in the file (the
//! EXR data window, or a PNG text chunk), and [`merge`] joins parts into the whole image.

mod exr;
pub mod merge;
mod png;

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::JoinHandle;

use crate::film::{Film, FilmError, output_format};
use crate::scene::RenderSettings;

/// A rectangle of a `frame_width` x `frame_height` frame, in pixels from its top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Window {
    /// Left column, inclusive.
    pub x0: u32,
    /// Top row, inclusive.
    pub y0: u32,
    /// Columns in the window (at least 1).
    pub width: u32,
    /// Rows in the window (at least 1).
    pub height: u32,
    /// The whole frame's width: the camera's image plane is this wide whatever the window.
    pub frame_width: u32,
    /// The whole frame's height.
    pub frame_height: u32,
}

impl Window {
    /// The whole `width` x `height` frame.
    pub fn full(width: u32, height: u32) -> Window {
        Window { x0: 0, y0: 0, width, height, frame_width: width, frame_height: height }
    }

    /// Columns `x0..x1` and rows `y0..y1` (ends exclusive) of the frame, or why not: empty, or
    /// reaching past the frame.
    pub fn crop(x0: u32, y0: u32, x1: u32, y1: u32, frame_width: u32, frame_height: u32) -> Result<Window, String> {
        if x1 <= x0 || y1 <= y0 {
            return Err(format!("{x0},{y0},{x1},{y1} is empty: X1 must exceed X0 and Y1 must exceed Y0"));
        }
        if x1 > frame_width || y1 > frame_height {
            return Err(format!("{x0},{y0},{x1},{y1} reaches past the {frame_width}x{frame_height} frame"));
        }
        Ok(Window { x0, y0, width: x1 - x0, height: y1 - y0, frame_width, frame_height })
    }

    /// The `index`-th (from 1) of `count` bands of whole rows that together cover the frame,
    /// their heights differing by at most one row: what a job array's task renders.
    pub fn band(index: u32, count: u32, frame_width: u32, frame_height: u32) -> Result<Window, String> {
        if count == 0 || index == 0 || index > count {
            return Err(format!("{index}/{count}: I must be 1 to N (the first of four bands is 1/4)"));
        }
        if count > frame_height {
            return Err(format!(
                "{index}/{count}: the frame has only {frame_height} rows to share among {count} bands"
            ));
        }
        let row = |i: u32| (frame_height as u64 * i as u64 / count as u64) as u32;
        let (y0, y1) = (row(index - 1), row(index));
        Ok(Window { x0: 0, y0, width: frame_width, height: y1 - y0, frame_width, frame_height })
    }

    /// Whether the window is the whole frame.
    pub fn is_full(&self) -> bool {
        *self == Window::full(self.frame_width, self.frame_height)
    }

    /// The column after the window's last.
    pub fn x1(&self) -> u32 {
        self.x0 + self.width
    }

    /// The row after the window's last.
    pub fn y1(&self) -> u32 {
        self.y0 + self.height
    }

    /// Pixels in the window.
    pub fn pixels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// How a part records its window in a PNG text chunk (`X0,Y0,X1,Y1 of WxH`, the `--crop`
    /// syntax and the frame), read back by `parse`.
    pub fn text(&self) -> String {
        format!("{},{},{},{} of {}x{}", self.x0, self.y0, self.x1(), self.y1(), self.frame_width, self.frame_height)
    }

    /// The window `text` wrote, or why the text is not one.
    pub fn parse(text: &str) -> Result<Window, String> {
        let bad = || format!("`{text}` is not a window (X0,Y0,X1,Y1 of WIDTHxHEIGHT)");
        let (corners, frame) = text.split_once(" of ").ok_or_else(bad)?;
        let c: Vec<u32> = corners.split(',').map(|v| v.trim().parse()).collect::<Result<_, _>>().map_err(|_| bad())?;
        let (w, h) = frame.split_once('x').ok_or_else(bad)?;
        let (w, h) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
        match c[..] {
            [x0, y0, x1, y1] => Window::crop(x0, y0, x1, y1, w, h),
            _ => Err(bad()),
        }
    }
}

/// Receives a render's rows, top to bottom, each `Window::width` pixels of linear RGB.
pub trait RowSink {
    /// Rows from frame row `y` on (`pixels.len() / width` of them), and each pixel's census
    /// (`stats::pixel_census`) where the back end has it, else an empty slice.
    fn rows(&mut self, y: u32, pixels: &[[f32; 3]], census: &[u32]) -> Result<(), FilmError>;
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

/// Rows on their way from a render to an encoder thread.
type Rows = Vec<[f32; 3]>;

/// Streams rows into a PNG (tone-mapped, 8-bit) or EXR (linear f32) file by the output's
/// extension, encoding on a thread of its own while the render goes on. The image is written to a
/// temporary file beside the output and renamed into place by `finish` only when every row is in
/// and on disk; dropped unfinished (an error, Ctrl-C) it removes the temporary file, so an
/// existing output is never replaced by a partial one.
pub struct ImageWriter {
    tmp: TempFile,
    window: Window,
    next_row: u32,
    rows: Option<SyncSender<Rows>>,
    encoder: Option<JoinHandle<Result<(), FilmError>>>,
}

impl ImageWriter {
    /// Starts writing the `window` of a render with `settings` (its tone mapping and gamma, for
    /// PNG) to `path`. A window short of the whole frame is recorded in the file.
    pub fn create(path: &Path, window: Window, settings: &RenderSettings) -> Result<ImageWriter, FilmError> {
        let format = output_format(path)?;
        // Two bands in flight: the encoder works on one while the render fills the next.
        let (send, receive) = std::sync::mpsc::sync_channel::<Rows>(2);
        // Created here, so that a directory we cannot write to fails before the render starts.
        let (tmp, out) = TempFile::create(path)?;
        let (tonemap, gamma) = (settings.tonemap, settings.gamma);
        let spawned = std::thread::Builder::new().name("whitted image encoder".into()).spawn(move || {
            let rows =
                RowsIn { receive, buffered: Vec::new(), start: 0, first: window.y0, width: window.width as usize };
            match format {
                image::ImageFormat::OpenExr => exr::encode(out, &window, rows),
                _ => png::encode(out, &window, tonemap, gamma, rows),
            }
        });
        let encoder = spawned.map_err(|source| FilmError::Write { path: path.to_path_buf(), source })?;
        Ok(ImageWriter { tmp, window, next_row: window.y0, rows: Some(send), encoder: Some(encoder) })
    }

    /// Waits for the encoder, then renames the finished file into place. Fails (leaving no
    /// file) if the encoder failed or rows are missing.
    pub fn finish(mut self) -> Result<(), FilmError> {
        if self.next_row != self.window.y1() {
            return Err(FilmError::Incomplete { path: self.tmp.path.clone(), rows: self.next_row - self.window.y0 });
        }
        self.join()?;
        self.tmp.commit()
    }

    /// Closes the rows' channel and waits for the encoder's result.
    fn join(&mut self) -> Result<(), FilmError> {
        self.rows = None;
        match self.encoder.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            None => Ok(()),
        }
    }
}

impl RowSink for ImageWriter {
    fn rows(&mut self, y: u32, pixels: &[[f32; 3]], _census: &[u32]) -> Result<(), FilmError> {
        let width = self.window.width as usize;
        assert!(y == self.next_row && pixels.len().is_multiple_of(width), "rows arrive whole and in order");
        self.next_row += (pixels.len() / width) as u32;
        let sent = self.rows.as_ref().is_some_and(|s| s.send(pixels.to_vec()).is_ok());
        if !sent {
            // The encoder stopped early: its error says why.
            self.join()?;
            return Err(FilmError::Incomplete { path: self.tmp.path.clone(), rows: y - self.window.y0 });
        }
        Ok(())
    }
}

impl Drop for ImageWriter {
    /// Waits for the encoder before the temporary file (`TempFile`'s drop) goes.
    fn drop(&mut self) {
        let _ = self.join();
    }
}

/// The encoder thread's end of the channel: hands out the window's rows in order, one or a
/// block at a time, whatever the bands the render sends.
struct RowsIn {
    receive: Receiver<Rows>,
    buffered: Rows,
    /// Where in `buffered` the next unread row starts: rows already handed out are dropped only
    /// when more arrive, so a band is moved at most once however many blocks it is read in.
    start: usize,
    /// The frame row at `start`.
    first: u32,
    width: usize,
}

impl RowsIn {
    /// Frame rows `y..y + n` (`y` at or after every row asked for before), or `None` when the
    /// render stopped before sending them.
    fn get(&mut self, y: u32, n: u32) -> Option<&[[f32; 3]]> {
        self.start = (self.start + (y - self.first) as usize * self.width).min(self.buffered.len());
        self.first = y;
        let wanted = n as usize * self.width;
        while self.buffered.len() - self.start < wanted {
            let more = self.receive.recv().ok()?;
            self.buffered.drain(..self.start);
            self.start = 0;
            self.buffered.extend_from_slice(&more);
        }
        Some(&self.buffered[self.start..self.start + wanted])
    }
}

/// A `TempFile`'s contents, buffered, and the output's name for errors.
struct Output {
    file: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
}

impl Output {
    /// Flushes the buffer and waits until the file is on disk, so that a full disk is an error
    /// here rather than a short file after the rename.
    fn close(self) -> Result<(), FilmError> {
        let write_err = |source| FilmError::Write { path: self.path.clone(), source };
        let file = self.file.into_inner().map_err(|e| write_err(e.into_error()))?;
        file.sync_all().map_err(write_err)
    }
}

/// The temporary file an image is written to, beside its output: renamed into place by
/// `commit`, removed if dropped before, so an existing output is never replaced by a partial one.
struct TempFile {
    /// The output it becomes.
    path: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl TempFile {
    /// The temporary file beside `path`, and the buffered writer into it, whose errors name `path`.
    fn create(path: &Path) -> Result<(TempFile, Output), FilmError> {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let file =
            std::fs::File::create(&tmp).map_err(|source| FilmError::Write { path: path.to_path_buf(), source })?;
        let out = Output { file: std::io::BufWriter::new(file), path: path.to_path_buf() };
        Ok((TempFile { path: path.to_path_buf(), tmp, committed: false }, out))
    }

    /// Renames the finished file (its `Output` closed) into place.
    fn commit(&mut self) -> Result<(), FilmError> {
        std::fs::rename(&self.tmp, &self.path)
            .map_err(|source| FilmError::Write { path: self.path.clone(), source })?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// The render stopped before its last row; the writer removes the file.
fn stopped(path: &Path) -> FilmError {
    FilmError::Incomplete { path: path.to_path_buf(), rows: 0 }
}

/// The I/O error inside an encoder's error, as `FilmError::Write`; any other as `Encode`.
fn io_or_encode(path: &Path, io: Option<std::io::Error>, message: String) -> FilmError {
    match io {
        Some(source) => FilmError::Write { path: path.to_path_buf(), source },
        None => FilmError::Encode { path: path.to_path_buf(), message },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_frame_once_and_differ_by_at_most_a_row() {
        for (h, n) in [(7, 3), (100, 7), (5, 5), (64, 1)] {
            let bands: Vec<Window> = (1..=n).map(|i| Window::band(i, n, 9, h).unwrap()).collect();
            assert_eq!(bands[0].y0, 0);
            assert_eq!(bands[n as usize - 1].y1(), h);
            for pair in bands.windows(2) {
                assert_eq!(pair[0].y1(), pair[1].y0);
            }
            let (lo, hi) = (bands.iter().map(|b| b.height).min(), bands.iter().map(|b| b.height).max());
            assert!(hi.unwrap() - lo.unwrap() <= 1 && lo.unwrap() >= 1, "{bands:?}");
        }
        assert!(Window::band(0, 4, 9, 9).is_err());
        assert!(Window::band(5, 4, 9, 9).is_err());
        assert!(Window::band(1, 10, 9, 9).is_err());
    }

    #[test]
    fn a_window_survives_its_text_and_bad_text_is_refused() {
        let w = Window::crop(3, 4, 10, 12, 16, 20).unwrap();
        assert_eq!(Window::parse(&w.text()), Ok(w));
        assert_eq!(w.text(), "3,4,10,12 of 16x20");
        assert!(Window::full(16, 20).is_full() && !w.is_full());
        for bad in ["3,4,10 of 16x20", "3,4,10,12", "3,4,10,12 of 16", "3,4,2,12 of 16x20", "0,0,17,1 of 16x20"] {
            assert!(Window::parse(bad).is_err(), "{bad}");
        }
    }

    /// The encoder's rows come out in order whatever the band sizes the render sends.
    #[test]
    fn rows_in_regroups_bands() {
        let (send, receive) = std::sync::mpsc::sync_channel(8);
        let px = |y: u32| [[y as f32; 3]; 2];
        for band in [0..3, 3..4, 4..9] {
            send.send(band.flat_map(px).collect()).unwrap();
        }
        drop(send);
        let mut rows = RowsIn { receive, buffered: Vec::new(), start: 0, first: 0, width: 2 };
        assert_eq!(rows.get(0, 2).unwrap(), &[px(0), px(1)].concat()[..]);
        assert_eq!(rows.get(2, 4).unwrap(), &[px(2), px(3), px(4), px(5)].concat()[..]);
        assert_eq!(rows.get(6, 3).unwrap(), &[px(6), px(7), px(8)].concat()[..]);
        assert!(rows.get(9, 1).is_none());
    }
}
