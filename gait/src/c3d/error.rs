//! The error of the C3D reader: it names the file, the byte offset and the parameter
//! (`GROUP:NAME`) when they are known.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with a C3D file.
///
/// Displays as `path: byte 5120: parameter POINT:LABELS: message`; the byte and parameter
/// parts are left out when unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dError {
    /// The file the problem is in.
    pub path: PathBuf,
    /// 0-based byte offset in the file of the record concerned, when known.
    pub offset: Option<u64>,
    /// The parameter concerned, as `GROUP:NAME` (or a group, or a header word).
    pub parameter: Option<String>,
    /// What is wrong, in words.
    pub message: String,
}

impl C3dError {
    /// An error about `path` as a whole.
    pub fn new(path: &Path, message: impl Into<String>) -> C3dError {
        C3dError {
            path: path.to_path_buf(),
            offset: None,
            parameter: None,
            message: message.into(),
        }
    }

    /// The same error, placed at byte `offset`.
    pub fn at(mut self, offset: usize) -> C3dError {
        self.offset = Some(offset as u64);
        self
    }

    /// The same error, about parameter `name` (`GROUP:NAME`).
    pub fn in_parameter(mut self, name: impl Into<String>) -> C3dError {
        self.parameter = Some(name.into());
        self
    }
}

impl fmt::Display for C3dError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.path.display())?;
        if let Some(offset) = self.offset {
            write!(f, "byte {offset}: ")?;
        }
        if let Some(parameter) = &self.parameter {
            write!(f, "parameter {parameter}: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for C3dError {}
