//! What an encoder thread works with: the rows arriving from the render (`RowsIn`), the
//! temporary file it writes (`TempFile`, through `Output`), and the errors it reports.

use std::path::{Path, PathBuf};
use std::sync::mpsc::Receiver;

use super::{FilmError, Window};

/// Rows on their way from a render to an encoder thread.
pub(super) type Rows = Vec<[f32; 3]>;

/// The encoder thread's end of the channel: hands out the window's rows in order, one or a
/// block at a time, whatever the bands the render sends.
pub(super) struct RowsIn {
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
    /// The receiving end for `window`'s rows, from its first.
    pub(super) fn new(receive: Receiver<Rows>, window: &Window) -> RowsIn {
        RowsIn { receive, buffered: Vec::new(), start: 0, first: window.y0, width: window.width as usize }
    }

    /// Frame rows `y..y + n` (`y` at or after every row asked for before), or `None` when the
    /// render stopped before sending them.
    pub(super) fn get(&mut self, y: u32, n: u32) -> Option<&[[f32; 3]]> {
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
pub(super) struct Output {
    pub(super) file: std::io::BufWriter<std::fs::File>,
    pub(super) path: PathBuf,
}

impl Output {
    /// Flushes the buffer and waits until the file is on disk, so that a full disk is an error
    /// here rather than a short file after the rename.
    pub(super) fn close(self) -> Result<(), FilmError> {
        let write_err = |source| FilmError::Write { path: self.path.clone(), source };
        let file = self.file.into_inner().map_err(|e| write_err(e.into_error()))?;
        file.sync_all().map_err(write_err)
    }
}

/// The temporary file an image is written to, beside its output: renamed into place by
/// `commit`, removed if dropped before, so an existing output is never replaced by a partial one.
pub(super) struct TempFile {
    /// The output it becomes.
    pub(super) path: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl TempFile {
    /// The temporary file beside `path`, and the buffered writer into it, whose errors name `path`.
    pub(super) fn create(path: &Path) -> Result<(TempFile, Output), FilmError> {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let file =
            std::fs::File::create(&tmp).map_err(|source| FilmError::Write { path: path.to_path_buf(), source })?;
        let out = Output { file: std::io::BufWriter::new(file), path: path.to_path_buf() };
        Ok((TempFile { path: path.to_path_buf(), tmp, committed: false }, out))
    }

    /// Renames the finished file (its `Output` closed) into place.
    pub(super) fn commit(&mut self) -> Result<(), FilmError> {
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
pub(super) fn stopped(path: &Path) -> FilmError {
    FilmError::Incomplete { path: path.to_path_buf(), rows: 0 }
}

/// The I/O error inside an encoder's error, as `FilmError::Write`; any other as `Encode`.
pub(super) fn io_or_encode(path: &Path, io: Option<std::io::Error>, message: String) -> FilmError {
    match io {
        Some(source) => FilmError::Write { path: path.to_path_buf(), source },
        None => FilmError::Encode { path: path.to_path_buf(), message },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
