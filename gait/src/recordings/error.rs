//! The one error type of the readers: it always names the file, and the line and
//! column when they are known.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with a recording or mapping file.
///
/// Displays as `path:line: column 'x': message`; the line and column parts are
/// left out when unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingError {
    /// The file the problem is in.
    pub path: PathBuf,
    /// 1-based line number in that file, when the problem is on one line.
    pub line: Option<usize>,
    /// The column (or mapping variable) concerned, when there is one.
    pub column: Option<String>,
    /// What is wrong, in words.
    pub message: String,
}

impl RecordingError {
    /// An error about `path` as a whole.
    pub fn new(path: &Path, message: impl Into<String>) -> RecordingError {
        RecordingError {
            path: path.to_path_buf(),
            line: None,
            column: None,
            message: message.into(),
        }
    }

    /// The same error, placed on 1-based `line`.
    pub fn at_line(mut self, line: usize) -> RecordingError {
        self.line = Some(line);
        self
    }

    /// The same error, about column `name`.
    pub fn in_column(mut self, name: impl Into<String>) -> RecordingError {
        self.column = Some(name.into());
        self
    }
}

impl fmt::Display for RecordingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        write!(f, ": ")?;
        if let Some(column) = &self.column {
            write!(f, "column '{column}': ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for RecordingError {}
