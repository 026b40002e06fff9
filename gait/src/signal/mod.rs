//! Signal processing that inverse dynamics needs: a zero-lag Butterworth
//! low-pass, derivatives on any time grid, angle unwrapping and gap filling; and
//! the gait lab's EMG processing ([`emg_envelope`]): zero-lag band-pass, full-wave
//! rectification, zero-lag low-pass envelope, normalisation.
//!
//! Times are in s, frequencies in Hz; values keep whatever unit they have.

mod butterworth;
mod derivative;
mod emg;
mod gaps;
mod unwrap;

use std::fmt;

pub use butterworth::{
    butterworth_lowpass, butterworth_lowpass_timed, Band, Sos, DEFAULT_CUTOFF_HZ, MAX_ORDER,
    MIN_SAMPLES, TWO_PASS_CORRECTION,
};
pub use derivative::{derivative, second_derivative};
pub use emg::{
    emg_envelope, rectify, EmgOptions, Envelope, Normalisation, DEFAULT_BAND_HZ,
    DEFAULT_BAND_ORDER, DEFAULT_ENVELOPE_HZ, DEFAULT_ENVELOPE_ORDER,
};
pub use gaps::{fill_gaps, missing_runs, Gap, GapError, MAX_EDGE_GAP_SAMPLES};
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
    /// Band-pass edges not with 0 < low < high < Nyquist (Hz).
    InvalidBand {
        /// Lower edge, Hz.
        low_hz: f64,
        /// Upper edge, Hz.
        high_hz: f64,
        /// Half the sample rate, in Hz.
        nyquist_hz: f64,
    },
    /// A filter order outside 1..=[`MAX_ORDER`].
    InvalidOrder(usize),
    /// An MVC value that is not a positive finite number (the signal's unit).
    InvalidMvc(f64),
    /// Normalising to the peak of an envelope that is nowhere above zero (a silent or
    /// disconnected channel).
    NoPeak {
        /// The envelope's largest value.
        peak: f64,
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
            SignalError::InvalidBand {
                low_hz,
                high_hz,
                nyquist_hz,
            } => write!(
                f,
                "band {low_hz}-{high_hz} Hz: the edges must be above 0, the low one below the \
                 high one, and both below the Nyquist frequency {nyquist_hz} Hz"
            ),
            SignalError::InvalidOrder(order) => {
                write!(f, "filter order {order} is not in 1..={MAX_ORDER}")
            }
            SignalError::InvalidMvc(mvc) => {
                write!(f, "MVC {mvc} is not a positive number")
            }
            SignalError::NoPeak { peak } => write!(
                f,
                "cannot normalise to the peak: the envelope's largest value is {peak} \
                 (a silent channel?)"
            ),
        }
    }
}

impl std::error::Error for SignalError {}
