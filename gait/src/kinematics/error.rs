//! The one error type of [`kinematics`](super): it names the column or marker
//! and, where there is one, the time.

use std::fmt;
use std::path::PathBuf;

use crate::recordings::RecordingError;
use crate::signal::{GapError, SignalError};

/// Why foot kinematics or ground reaction could not be derived.
#[derive(Debug, Clone, PartialEq)]
pub enum KinematicsError {
    /// No samples (or a single one where a rate is needed).
    NoSamples,
    /// Time is not finite and strictly increasing at this sample.
    InvalidTime {
        /// 0-based index.
        index: usize,
        /// The offending time, s.
        time: f64,
    },
    /// Filtering needs uniform sampling; this sample is off the grid.
    NonUniform {
        /// 0-based index.
        index: usize,
        /// The offending time, s.
        time: f64,
        /// Mean step, s.
        step: f64,
    },
    /// A column does not have one value per time.
    Length {
        /// Column or quantity.
        column: String,
        /// Number of times.
        expected: usize,
        /// Number of values.
        got: usize,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// Column or quantity.
        column: String,
        /// Time of the first such value, s.
        time: f64,
    },
    /// A column is not in the recording.
    MissingColumn {
        /// The recording's file.
        source: PathBuf,
        /// The column looked for.
        column: String,
    },
    /// The low-pass refused a column.
    Filter {
        /// Column or quantity.
        column: String,
        /// Why.
        error: SignalError,
    },
    /// A marker coordinate has a gap that may not be filled (too long, at an
    /// edge) or no data at all.
    MarkerGap {
        /// Marker name (e.g. `RLM`).
        marker: String,
        /// `x` or `y`.
        axis: char,
        /// The gap-filling error, with the gap's times.
        error: GapError,
    },
    /// Heel and toe markers coincide, so the foot angle is undefined.
    DegenerateFoot {
        /// Heel marker.
        heel: String,
        /// Toe marker.
        toe: String,
        /// Time, s.
        time: f64,
    },
    /// No frame has all markers present (for the default COM offset).
    NoCompleteFrame {
        /// The markers.
        markers: String,
    },
    /// An option value is out of range.
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Ground reaction and foot kinematics are on different time grids.
    TimeMismatch {
        /// Ground-reaction time, s.
        ground_time: f64,
        /// Foot-kinematics time, s.
        foot_time: f64,
    },
    /// Reading the recording failed.
    Recording(RecordingError),
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KinematicsError::NoSamples => write!(f, "there are not enough samples"),
            KinematicsError::InvalidTime { index, time } => write!(
                f,
                "time {time} s at sample {index} is not finite and strictly increasing"
            ),
            KinematicsError::NonUniform { index, time, step } => write!(
                f,
                "time {time} s at sample {index} is off the uniform {step} s grid; \
                 filtering needs uniform sampling (resample first, or filter none)"
            ),
            KinematicsError::Length {
                column,
                expected,
                got,
            } => write!(f, "{column}: {got} values for {expected} times"),
            KinematicsError::NonFinite { column, time } => write!(
                f,
                "{column} is missing (NaN or infinite) at t = {time} s; fill gaps first"
            ),
            KinematicsError::MissingColumn { source, column } => {
                write!(f, "{}: no column '{column}'", source.display())
            }
            KinematicsError::Filter { column, error } => write!(f, "{column}: {error}"),
            KinematicsError::MarkerGap {
                marker,
                axis,
                error,
            } => match error.gap() {
                // "marker RLM missing from 7.43 s to 7.61 s (19 samples): …"
                Some(_) => write!(f, "marker {marker} {error}"),
                None => write!(f, "marker {marker} ({axis}): {error}"),
            },
            KinematicsError::DegenerateFoot { heel, toe, time } => write!(
                f,
                "markers {heel} and {toe} coincide at t = {time} s; the foot angle is undefined"
            ),
            KinematicsError::NoCompleteFrame { markers } => write!(
                f,
                "no frame has all of the markers {markers}, needed for the default COM offset"
            ),
            KinematicsError::InvalidOption { name, value } => {
                write!(f, "option {name} = {value} is out of range")
            }
            KinematicsError::TimeMismatch {
                ground_time,
                foot_time,
            } => write!(
                f,
                "ground reaction at t = {ground_time} s but foot kinematics at t = {foot_time} s: \
                 they must share the time grid"
            ),
            KinematicsError::Recording(error) => write!(f, "{error}"),
        }
    }
}

impl std::error::Error for KinematicsError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            KinematicsError::Filter { error, .. } => Some(error),
            KinematicsError::MarkerGap { error, .. } => Some(error),
            KinematicsError::Recording(error) => Some(error),
            _ => None,
        }
    }
}

impl From<RecordingError> for KinematicsError {
    fn from(error: RecordingError) -> KinematicsError {
        KinematicsError::Recording(error)
    }
}
