//! The one error type of what prepares a run of an FMU: its settings, its grid and its
//! memory.

use std::fmt;

/// Why a run of an FMU could not be set up. `harness run`'s `RunError` turns each
/// variant into its own of the same name, with the same text.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SetupError {
    /// A `--set` or start-values entry that cannot be applied.
    Setting {
        /// `--set name=value`, or `file:line`.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// The run was asked for something inconsistent: a step, a stop time or a memory
    /// limit (see the message).
    Config(String),
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::Setting { origin, message } => write!(f, "{origin}: {message}"),
            SetupError::Config(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for SetupError {}
