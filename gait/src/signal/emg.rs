//! Surface EMG to a linear envelope, as gait labs process it: zero-lag band-pass (to
//! remove motion artefact and offset below and noise above the EMG band), full-wave
//! rectification, zero-lag low-pass (the envelope), normalisation to a maximum.
//!
//! Every filter is an [`Sos`] Butterworth run forward and backward (scipy's
//! `butter(..., output='sos')` + `sosfiltfilt`), so nothing lags the raw signal. The
//! thesis (docs/model.md §3) rectified and low-passed at 5 Hz with a zero-phase 5th-order
//! Butterworth: `band: None, envelope_hz: 5.0, envelope_order: 5`.

use super::{Band, SignalError, Sos};

/// Default band-pass edges, Hz: the surface-EMG band (De Luca et al. 2010, J Biomech
/// 43:1573, recommend the 20 Hz high-pass against movement artefact); 450 Hz stays below
/// the Nyquist frequency of a 1 kHz recording.
pub const DEFAULT_BAND_HZ: (f64, f64) = (20.0, 450.0);
/// Default band-pass order N, as in `butter(N, [low, high], 'bandpass')`: 2N poles, run twice.
pub const DEFAULT_BAND_ORDER: usize = 4;
/// Default envelope low-pass cutoff, Hz (one pass's −3 dB point; −6 dB after both).
pub const DEFAULT_ENVELOPE_HZ: f64 = 6.0;
/// Default envelope low-pass order, run twice.
pub const DEFAULT_ENVELOPE_ORDER: usize = 4;

/// What the envelope is divided by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Normalisation {
    /// Not normalised: the envelope in the raw signal's unit.
    None,
    /// By this value, in the raw signal's unit: the envelope of a maximum voluntary
    /// contraction processed the same way, so 1 means MVC.
    Mvc(f64),
    /// By the envelope's own largest value, so its peak is 1.
    Peak,
}

/// The EMG pipeline's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmgOptions {
    /// Band-pass edges, Hz; `None` rectifies the raw signal as it is.
    pub band: Option<(f64, f64)>,
    /// Band-pass order N (2N poles per pass).
    pub band_order: usize,
    /// Envelope low-pass cutoff, Hz.
    pub envelope_hz: f64,
    /// Envelope low-pass order.
    pub envelope_order: usize,
    /// What the envelope is divided by.
    pub normalisation: Normalisation,
}

impl Default for EmgOptions {
    fn default() -> EmgOptions {
        EmgOptions {
            band: Some(DEFAULT_BAND_HZ),
            band_order: DEFAULT_BAND_ORDER,
            envelope_hz: DEFAULT_ENVELOPE_HZ,
            envelope_order: DEFAULT_ENVELOPE_ORDER,
            normalisation: Normalisation::None,
        }
    }
}

/// An EMG envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// One value per raw sample: the raw unit, or a fraction of the maximum when normalised.
    pub values: Vec<f64>,
    /// What the filtered envelope was divided by (1 when not normalised), raw unit.
    pub divisor: f64,
    /// Index of the largest value.
    pub peak_index: usize,
}

/// |x| at every sample (full-wave rectification).
pub fn rectify(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| v.abs()).collect()
}

/// The linear envelope of raw EMG `raw`, sampled at `sample_rate` Hz: band-pass (if
/// asked), rectify, low-pass, normalise, every filter zero-lag (see the module doc).
///
/// The low-pass of a rectified signal can dip slightly below zero where the muscle
/// is silent next to a burst (the filter's undershoot); the values are kept as they are,
/// as scipy gives them.
///
/// Errors: those of [`Sos::butterworth`] and [`Sos::filtfilt`] (a cutoff at or above
/// Nyquist, too few samples for the padding, a NaN sample with its index), an MVC that
/// is not positive, or peak normalisation of an envelope that is nowhere positive.
pub fn emg_envelope(
    raw: &[f64],
    sample_rate: f64,
    options: &EmgOptions,
) -> Result<Envelope, SignalError> {
    if let Normalisation::Mvc(mvc) = options.normalisation {
        if !(mvc.is_finite() && mvc > 0.0) {
            return Err(SignalError::InvalidMvc(mvc));
        }
    }
    let low_pass = Sos::butterworth(
        options.envelope_order,
        Band::Lowpass(options.envelope_hz),
        sample_rate,
    )?;
    let band_passed = match options.band {
        Some((low, high)) => {
            Sos::butterworth(options.band_order, Band::Bandpass(low, high), sample_rate)?
                .filtfilt(raw)?
        }
        None => raw.to_vec(),
    };
    let mut values = low_pass.filtfilt(&rectify(&band_passed))?;
    let (peak_index, peak) =
        values
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (i, v)| {
                if v > best.1 {
                    (i, v)
                } else {
                    best
                }
            });
    let divisor = match options.normalisation {
        Normalisation::None => 1.0,
        Normalisation::Mvc(mvc) => mvc,
        Normalisation::Peak if peak > 0.0 => peak,
        Normalisation::Peak => return Err(SignalError::NoPeak { peak }),
    };
    if divisor != 1.0 {
        values.iter_mut().for_each(|v| *v /= divisor);
    }
    Ok(Envelope {
        values,
        divisor,
        peak_index,
    })
}
