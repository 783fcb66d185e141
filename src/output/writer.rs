//! Streaming a render's rows into a PNG or EXR file, on an encoder thread of its own.

use std::path::Path;
use std::sync::mpsc::SyncSender;
use std::thread::JoinHandle;

use super::encoder::{Rows, RowsIn, TempFile};
use super::{FilmError, RowSink, Window, exr, png};
use crate::scene::RenderSettings;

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
            let rows = RowsIn::new(receive, &window);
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
