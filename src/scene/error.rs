//! Scene errors that name the file, line, column and field.

use std::ops::Range;
use std::path::{Path, PathBuf};

/// Why a scene did not load. Its `Display` is one line that names the file and, for an invalid
/// scene or mesh, where in it (line and column, or byte offset) and the field.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("{}: cannot read scene: {source}", path.display())]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The I/O error that stopped the read.
        #[source]
        source: std::io::Error,
    },
    /// `file:line:col: field: message`, the form compilers use, so editors can jump to it.
    #[error("{}:{line}:{col}: {}{message}", path.display(), field_prefix(field))]
    Invalid {
        /// The scene's path as given to the loader (for `load_str`, only a name).
        path: PathBuf,
        /// Line of the offending key or value, from 1.
        line: usize,
        /// Column in characters, from 1.
        col: usize,
        /// The dotted key the error is about (`objects[2].radius`), empty when none applies.
        field: String,
        /// What is wrong and, where it helps, what to write instead.
        message: String,
    },
    /// `file: byte offset: field: message`, for a binary file (a binary PLY mesh), which has no
    /// lines to point at.
    #[error("{}: byte {offset}: {}{message}", path.display(), field_prefix(field))]
    AtByte {
        /// The binary file.
        path: PathBuf,
        /// Offset from the start of the file, from 0, of the value (or element) that is wrong.
        offset: u64,
        /// What the value is (`face[12].vertex_indices`), empty when none applies.
        field: String,
        /// What is wrong.
        message: String,
    },
}

fn field_prefix(field: &str) -> String {
    if field.is_empty() { String::new() } else { format!("{field}: ") }
}

impl SceneError {
    /// The (line, column), both from 1, that an `Invalid` error points at; `None` for `Io` and
    /// for `AtByte`, which points at a byte (`byte_offset`).
    pub fn line_col(&self) -> Option<(usize, usize)> {
        match self {
            SceneError::Invalid { line, col, .. } => Some((*line, *col)),
            SceneError::Io { .. } | SceneError::AtByte { .. } => None,
        }
    }

    /// The byte offset an `AtByte` error points at; `None` for the others.
    pub fn byte_offset(&self) -> Option<u64> {
        match self {
            SceneError::AtByte { offset, .. } => Some(*offset),
            _ => None,
        }
    }
}

/// Turns byte spans of one source text into `SceneError::Invalid` with 1-based line and column.
pub struct SourceMap<'a> {
    pub path: &'a Path,
    pub text: &'a str,
}

impl SourceMap<'_> {
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before[line_start..].chars().count() + 1;
        (line, col)
    }

    pub fn error(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> SceneError {
        let (line, col) = self.line_col(span.start);
        SceneError::Invalid {
            path: self.path.to_path_buf(),
            line,
            col,
            field: field.to_string(),
            message: message.into(),
        }
    }
}

/// `SceneError::Invalid` at byte `offset` of the text `bytes` (on line `line`), the column
/// counted in characters as the scene loader counts them.
pub(super) fn text_error(
    path: &Path,
    bytes: &[u8],
    line: usize,
    offset: usize,
    field: &str,
    message: impl Into<String>,
) -> SceneError {
    let offset = offset.min(bytes.len());
    let line_start = bytes[..offset].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let col = String::from_utf8_lossy(&bytes[line_start..offset]).chars().count() + 1;
    SceneError::Invalid { path: path.to_path_buf(), line, col, field: field.to_string(), message: message.into() }
}

/// `SceneError::Invalid` at the end of the text `bytes`, where a reader found it ended early.
pub(super) fn end_error(path: &Path, bytes: &[u8], field: &str, message: impl Into<String>) -> SceneError {
    let line = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
    text_error(path, bytes, line, bytes.len(), field, message)
}
