//! The one error type of `harness run`.

use crate::compare::CompareError;
use crate::importer::{FmiError, ImportError, SetupError};
use crate::recordings::RecordingError;
use std::fmt;
use std::path::PathBuf;

/// Why a run could not be done. Every variant names what it is about: the file (and
/// line), the FMU variable, the FMI call and the simulation time.
#[derive(Debug)]
#[non_exhaustive]
pub enum RunError {
    /// The FMU could not be opened (or a variable looked up).
    Fmu {
        /// The `.fmu` file or directory.
        path: PathBuf,
        /// The importer's error.
        error: ImportError,
    },
    /// A recording or mapping file could not be read, resampled or mapped.
    Recording(RecordingError),
    /// An input (from a mapping entry or a recording column) the FMU cannot take.
    Input {
        /// Where it was asked for: the mapping file and 1-based line, or the recording.
        origin: Origin,
        /// The FMU variable name.
        variable: String,
        /// What is wrong.
        message: String,
        /// FMU input names close to `variable`.
        close: Vec<String>,
    },
    /// A `--set` or start-values entry that cannot be applied.
    Setting {
        /// `--set name=value`, or `file:line`.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// An FMI call failed.
    Fmi {
        /// What the harness was doing, e.g. `"setting foot.mass = -1"` or `"stepping"`.
        action: String,
        /// The simulation time, when stepping.
        time: Option<f64>,
        /// The call, its status and the FMU's log messages.
        error: FmiError,
    },
    /// The reference and the output cannot be compared.
    Compare(CompareError),
    /// The run was asked for something inconsistent (see the message).
    Config(String),
    /// A result file could not be written.
    Output(String),
}

/// Where an input was asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// A mapping file entry.
    Mapping {
        /// The mapping file.
        path: PathBuf,
        /// 1-based line of the entry.
        line: usize,
    },
    /// A column of a recording (no mapping).
    Recording(PathBuf),
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Mapping { path, line } => write!(f, "{}:{line}", path.display()),
            Origin::Recording(path) => write!(f, "{}", path.display()),
        }
    }
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Fmu { path, error } => {
                let text = error.to_string();
                if text.contains(&*path.to_string_lossy()) {
                    f.write_str(&text)?;
                } else {
                    write!(f, "{}: {text}", path.display())?;
                }
                if matches!(error, ImportError::Io { .. }) && !path.exists() {
                    write!(f, " (build it with `cargo run --release -p fmu`)")?;
                }
                Ok(())
            }
            RunError::Recording(error) => write!(f, "{error}"),
            RunError::Input {
                origin,
                variable,
                message,
                close,
            } => {
                write!(f, "{origin}: FMU variable '{variable}': {message}")?;
                if !close.is_empty() {
                    write!(f, "; close names: {}", close.join(", "))?;
                }
                Ok(())
            }
            RunError::Setting { origin, message } => write!(f, "{origin}: {message}"),
            RunError::Fmi {
                action,
                time,
                error,
            } => {
                write!(f, "{action}")?;
                if let Some(t) = time {
                    write!(f, " at t = {t} s")?;
                }
                write!(f, ": {error}")
            }
            RunError::Compare(error) => write!(f, "{error}"),
            RunError::Config(message) | RunError::Output(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for RunError {}

impl From<RecordingError> for RunError {
    fn from(error: RecordingError) -> Self {
        RunError::Recording(error)
    }
}

/// Each variant into this one's of the same name, whose text is the same.
impl From<SetupError> for RunError {
    fn from(error: SetupError) -> Self {
        match error {
            SetupError::Setting { origin, message } => RunError::Setting { origin, message },
            SetupError::Config(message) => RunError::Config(message),
            other => RunError::Config(other.to_string()),
        }
    }
}

impl From<CompareError> for RunError {
    fn from(error: CompareError) -> Self {
        RunError::Compare(error)
    }
}
