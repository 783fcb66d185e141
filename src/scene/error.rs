//! Scene errors that name the file, line, column and field.

use std::ops::Range;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{}: cannot read scene: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// `file:line:col: field: message`, the form compilers use, so editors can jump to it.
    #[error("{}:{line}:{col}: {}{message}", path.display(), field_prefix(field))]
    Invalid {
        path: PathBuf,
        line: usize,
        col: usize,
        /// The dotted key the error is about (`objects[2].radius`), empty when none applies.
        field: String,
        message: String,
    },
}

fn field_prefix(field: &str) -> String {
    if field.is_empty() { String::new() } else { format!("{field}: ") }
}

impl SceneError {
    pub fn line_col(&self) -> Option<(usize, usize)> {
        match self {
            SceneError::Invalid { line, col, .. } => Some((*line, *col)),
            SceneError::Io { .. } => None,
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
