//! Signal processing that inverse dynamics needs: a zero-lag Butterworth
//! low-pass, derivatives on any time grid, angle unwrapping and gap filling.
//!
//! Times are in s, frequencies in Hz; values keep whatever unit they have.

mod butterworth;
mod derivative;
mod gaps;
mod unwrap;

use std::fmt;

pub use butterworth::{butterworth_lowpass, DEFAULT_CUTOFF_HZ, MIN_SAMPLES, TWO_PASS_CORRECTION};
pub use derivative::{derivative, second_derivative};
pub use gaps::{fill_gaps, Gap, GapError, MAX_EDGE_GAP_SAMPLES};
pub use unwrap::unwrap_angle;

/// Why a signal could not be filtered.
#[derive(Debug, Clone, PartialEq)]
pub enum SignalError {
    /// Fewer samples than the filter needs.
    TooFewSamples {
        /// Samples needed.
        needed: usize,
        /// Samples given.
        got: usize,
    },
    /// A sample is NaN or infinite (fill gaps first).
    NonFinite {
        /// 0-based index of the first such sample.
        index: usize,
    },
    /// The sample rate is not a positive finite number (Hz).
    InvalidSampleRate(f64),
    /// The cutoff is not positive or not below the Nyquist frequency (Hz).
    InvalidCutoff {
        /// Requested cutoff in Hz.
        cutoff_hz: f64,
        /// Half the sample rate, in Hz.
        nyquist_hz: f64,
    },
}

impl fmt::Display for SignalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SignalError::TooFewSamples { needed, got } => {
                write!(f, "the filter needs at least {needed} samples, got {got}")
            }
            SignalError::NonFinite { index } => write!(
                f,
                "sample {index} is NaN or infinite; fill gaps before filtering"
            ),
            SignalError::InvalidSampleRate(rate) => {
                write!(f, "sample rate {rate} Hz is not a positive number")
            }
            SignalError::InvalidCutoff {
                cutoff_hz,
                nyquist_hz,
            } => write!(
                f,
                "cutoff {cutoff_hz} Hz must be above 0 and below the Nyquist frequency \
                 {nyquist_hz} Hz"
            ),
        }
    }
}

impl std::error::Error for SignalError {}
