//! The fit's one error type.

use crate::recordings::RecordingError;
use std::fmt;

/// Why a fit could not be made or its results not written.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    /// A problem with the trial's data: a missing column, a NaN, time going back.
    /// Displays as `path:line: column 'x': message` (line and column when known).
    Input(RecordingError),
    /// The options ask for something the data cannot give (e.g. the equation-error
    /// fit without `muscle.elongation`).
    Config(String),
    /// The model refused a parameter set or could not be stepped.
    Model(String),
    /// A file could not be read or written, or a start-values line is malformed.
    File { path: String, message: String },
}

impl fmt::Display for FitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitError::Input(e) => write!(f, "{e}"),
            FitError::Config(m) => write!(f, "{m}"),
            FitError::Model(m) => write!(f, "model: {m}"),
            FitError::File { path, message } => write!(f, "{path}: {message}"),
        }
    }
}

impl std::error::Error for FitError {}

impl From<RecordingError> for FitError {
    fn from(e: RecordingError) -> Self {
        FitError::Input(e)
    }
}
