//! Zero-lag low-pass: a 2nd-order Butterworth run forward and then backward
//! (Winter, *Biomechanics and Motor Control of Human Movement*, §3.4), which is
//! what OpenSim's tools and the csu-hmc `leg2d.m` use for gait data.

use super::SignalError;

/// Cutoff in Hz used for gait kinematics unless told otherwise (Winter; OpenSim's
/// inverse-dynamics setups use 6 Hz too).
pub const DEFAULT_CUTOFF_HZ: f64 = 6.0;

/// Winter's correction for a 2nd-order filter run twice: (2^(1/2) − 1)^(1/4)
/// ≈ 0.802. Two passes square the gain, so each pass is designed for
/// cutoff / 0.802 to put the two-pass −3 dB point at the cutoff.
pub const TWO_PASS_CORRECTION: f64 = 0.802_243_262_923_150_2;

/// Fewest samples [`butterworth_lowpass`] accepts.
pub const MIN_SAMPLES: usize = 10;

/// One 2nd-order section, y[n] = b0·x[n] + b1·x[n−1] + b2·x[n−2] − a1·y[n−1] − a2·y[n−2].
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    /// The bilinear-transform Butterworth low-pass whose pre-warped analogue
    /// cutoff is `k` = tan(π·f/fs).
    fn lowpass(k: f64) -> Biquad {
        let sqrt2 = std::f64::consts::SQRT_2;
        let norm = 1.0 / (1.0 + sqrt2 * k + k * k);
        let b0 = k * k * norm;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - sqrt2 * k + k * k) * norm],
        }
    }

    /// Filters `x` in place (direct form II transposed), starting from the
    /// steady state for a constant input equal to `x[0]`.
    fn run(&self, x: &mut [f64]) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let first = x.first().copied().unwrap_or(0.0);
        // Steady state of the two delays for input = output = 1 (unit DC gain).
        let mut z1 = (1.0 - b0) * first;
        let mut z2 = (b2 - a2) * first;
        for sample in x.iter_mut() {
            let input = *sample;
            let output = b0 * input + z1;
            z1 = b1 * input - a1 * output + z2;
            z2 = b2 * input - a2 * output;
            *sample = output;
        }
    }
}

/// Low-passes `x`, sampled at `sample_rate` Hz, with no phase lag: a 2nd-order
/// Butterworth run forward and backward, so the result has a 4th-order
/// roll-off and gain 1/√2 (−3 dB) at `cutoff` Hz.
///
/// Design: the bilinear transform with pre-warping, and Winter's two-pass
/// correction ([`TWO_PASS_CORRECTION`]) applied to the pre-warped frequency,
/// K = tan(π·cutoff/fs) / 0.802, which puts −3 dB exactly at `cutoff` at any
/// rate (Winter divides the cutoff before pre-warping; at 6 Hz and 100 Hz the
/// two differ by 0.05 % in K).
///
/// To tame end transients both ends are padded by an odd reflection
/// (2·x\[0\] − x\[i\]) of about one cutoff period (`sample_rate / cutoff`
/// samples, at least 9, at most `len − 1`), and each pass starts in the steady
/// state of its first sample.
///
/// Errors: fewer than [`MIN_SAMPLES`] samples, a NaN or infinite sample, a
/// sample rate that is not positive, or a cutoff not in (0, Nyquist).
pub fn butterworth_lowpass(
    x: &[f64],
    sample_rate: f64,
    cutoff: f64,
) -> Result<Vec<f64>, SignalError> {
    if !(sample_rate.is_finite() && sample_rate > 0.0) {
        return Err(SignalError::InvalidSampleRate(sample_rate));
    }
    let nyquist_hz = sample_rate / 2.0;
    if !(cutoff.is_finite() && cutoff > 0.0 && cutoff < nyquist_hz) {
        return Err(SignalError::InvalidCutoff {
            cutoff_hz: cutoff,
            nyquist_hz,
        });
    }
    if x.len() < MIN_SAMPLES {
        return Err(SignalError::TooFewSamples {
            needed: MIN_SAMPLES,
            got: x.len(),
        });
    }
    if let Some(index) = x.iter().position(|value| !value.is_finite()) {
        return Err(SignalError::NonFinite { index });
    }

    let k = (std::f64::consts::PI * cutoff / sample_rate).tan() / TWO_PASS_CORRECTION;
    let section = Biquad::lowpass(k);

    let n = x.len();
    let period = (sample_rate / cutoff).ceil();
    let pad = if period < n as f64 {
        (period as usize).max(9)
    } else {
        n
    }
    .min(n - 1);
    let (start, end) = (x[0], x[n - 1]);
    let mut padded = Vec::with_capacity(n + 2 * pad);
    padded.extend((1..=pad).rev().map(|i| 2.0 * start - x[i]));
    padded.extend_from_slice(x);
    padded.extend((1..=pad).map(|i| 2.0 * end - x[n - 1 - i]));

    section.run(&mut padded);
    padded.reverse();
    section.run(&mut padded);
    padded.reverse();
    Ok(padded[pad..pad + n].to_vec())
}
