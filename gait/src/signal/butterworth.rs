//! Butterworth filters run forward and then backward (zero lag).
//!
//! - [`butterworth_lowpass`]: Winter's gait-kinematics low-pass, a 2nd-order section run
//!   twice with the cutoff corrected so the two passes are −3 dB at it (Winter,
//!   *Biomechanics and Motor Control of Human Movement*, §3.4), which is what OpenSim's
//!   tools and the csu-hmc `leg2d.m` use for gait data.
//! - [`Sos`]: any-order low-pass and band-pass designs as scipy's
//!   `butter(N, Wn, btype, fs=fs, output='sos')` makes them (bilinear transform with
//!   pre-warping, no cutoff correction: each pass is −3 dB at the cutoff, the two passes
//!   −6 dB), run forward and backward as `scipy.signal.sosfiltfilt` does, for EMG.

use super::SignalError;
use nalgebra::Complex;
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// Cutoff in Hz used for gait kinematics unless told otherwise (Winter; OpenSim's
/// inverse-dynamics setups use 6 Hz too).
pub const DEFAULT_CUTOFF_HZ: f64 = 6.0;

/// Winter's correction for a 2nd-order filter run twice: (2^(1/2) − 1)^(1/4)
/// ≈ 0.802. Two passes square the gain, so each pass is designed for
/// cutoff / 0.802 to put the two-pass −3 dB point at the cutoff.
pub const TWO_PASS_CORRECTION: f64 = 0.802_243_262_923_150_2;

/// Fewest samples [`butterworth_lowpass`] accepts.
pub const MIN_SAMPLES: usize = 10;

/// One 2nd-order section, y[n] = b0·x[n] + b1·x[n−1] + b2·x[n−2] − a1·y[n−1] − a2·y[n−2]
/// (a first-order one has b2 = a2 = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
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
        let [b0, _, b2] = self.b;
        let [_, a2] = self.a;
        let first = x.first().copied().unwrap_or(0.0);
        // Steady state of the two delays for input = output = 1 (unit DC gain), as the
        // kinematics filter always had it ([`Biquad::steady_state`] computes the gain).
        self.run_from(x, [(1.0 - b0) * first, (b2 - a2) * first]);
    }

    /// The delays in the steady state for a constant input `input`, and the output
    /// there (input × DC gain): what `scipy.signal.lfilter_zi` gives, times the input.
    fn steady_state(&self, input: f64) -> ([f64; 2], f64) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let output = input * (b0 + b1 + b2) / (1.0 + a1 + a2);
        let z2 = b2 * input - a2 * output;
        ([b1 * input - a1 * output + z2, z2], output)
    }

    /// Filters `x` in place (direct form II transposed) from the delays `z`.
    fn run_from(&self, x: &mut [f64], z: [f64; 2]) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let [mut z1, mut z2] = z;
        for sample in x.iter_mut() {
            let input = *sample;
            let output = b0 * input + z1;
            z1 = b1 * input - a1 * output + z2;
            z2 = b2 * input - a2 * output;
            *sample = output;
        }
    }

    /// The section whose poles are `p1`, `p2` (a conjugate pair or two real poles, in
    /// the z-plane), with numerator `b` times a gain that gives |H| = 1 at `reference`
    /// (the unit-circle point e^{jω}).
    fn with_poles(
        p1: Complex<f64>,
        p2: Complex<f64>,
        b: [f64; 3],
        reference: Complex<f64>,
    ) -> Biquad {
        let a = [-(p1 + p2).re, (p1 * p2).re];
        let section = Biquad { b, a };
        let gain = 1.0 / section.response(reference).norm();
        Biquad {
            b: b.map(|c| c * gain),
            a,
        }
    }

    /// H(z) at `z`.
    fn response(&self, z: Complex<f64>) -> Complex<f64> {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let w = z.inv();
        (w * (w * b2 + b1) + b0) / (w * (w * a2 + a1) + 1.0)
    }
}

/// Highest order N an [`Sos`] design takes (a band-pass has 2N poles). scipy has no limit;
/// this only refuses orders nobody filters EMG or gait data with.
pub const MAX_ORDER: usize = 24;

/// The pass band of a Butterworth design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    /// Low-pass, −3 dB at the cutoff (per pass), Hz.
    Lowpass(f64),
    /// Band-pass between two −3 dB frequencies (per pass), Hz; the design has twice the
    /// order's poles, as scipy's and MATLAB's `butter(N, [low, high])`.
    Bandpass(f64, f64),
}

/// The analogue Butterworth prototype's poles in the upper half plane, then the real one
/// of an odd order: −sin φ + j cos φ, φ = π(2m + 1)/(2·order).
fn prototype_poles(order: usize) -> Vec<Complex<f64>> {
    (0..order.div_ceil(2))
        .map(|m| {
            let phi = PI * (2 * m + 1) as f64 / (2 * order) as f64;
            if 2 * m + 1 == order {
                Complex::new(-1.0, 0.0)
            } else {
                Complex::new(-phi.sin(), phi.cos())
            }
        })
        .collect()
}

/// The bilinear transform z = (1 + s)/(1 − s).
fn to_z(s: Complex<f64>) -> Complex<f64> {
    (s + 1.0) / (-s + 1.0)
}

/// Low-pass sections of pre-warped cutoff `k`: zeros at z = −1, unit DC gain.
fn lowpass_sections(prototype: &[Complex<f64>], k: f64) -> Vec<Biquad> {
    let dc = Complex::new(1.0, 0.0);
    prototype
        .iter()
        .map(|p| {
            let z = to_z(p * k);
            if p.im == 0.0 {
                let a1 = -z.re;
                let g = (1.0 + a1) / 2.0;
                Biquad {
                    b: [g, g, 0.0],
                    a: [a1, 0.0],
                }
            } else {
                Biquad::with_poles(z, z.conj(), [1.0, 2.0, 1.0], dc)
            }
        })
        .collect()
}

/// Band-pass sections of pre-warped edges `(k_low, k_high)`: zeros at z = ±1, unit gain at
/// the centre frequency (tan(ω₀/2) = √(K_lo·K_hi)).
fn bandpass_sections(prototype: &[Complex<f64>], (k_low, k_high): (f64, f64)) -> Vec<Biquad> {
    let (half_width, centre) = ((k_high - k_low) / 2.0, (k_low * k_high).sqrt());
    let reference = Complex::from_polar(1.0, 2.0 * centre.atan());
    let numerator = [1.0, 0.0, -1.0];
    let mut sections = Vec::with_capacity(2 * prototype.len());
    for p in prototype {
        // s_lp = (s² + centre²)/(s·2·half_width): two band-pass poles per pole
        let q = p * half_width;
        let d = (q * q - centre * centre).sqrt();
        let (s1, s2) = (q + d, q - d);
        if p.im == 0.0 {
            // both poles of a real prototype pole: a conjugate pair or two reals
            let pair = if s1.im == 0.0 { s2 } else { s1.conj() };
            sections.push(Biquad::with_poles(
                to_z(s1),
                to_z(pair),
                numerator,
                reference,
            ));
        } else {
            for s in [s1, s2] {
                let z = to_z(s);
                sections.push(Biquad::with_poles(z, z.conj(), numerator, reference));
            }
        }
    }
    sections
}

/// A digital Butterworth filter as a cascade of second-order sections (numerically robust
/// at high orders and low cutoffs, where the polynomial `b`, `a` form loses digits).
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    sections: Vec<Biquad>,
    poles: usize,
    sample_rate: f64,
}

impl Sos {
    /// scipy's `butter(order, band, btype, fs=sample_rate, output='sos')`: the same
    /// transfer function (its poles, zeros and gain), paired into sections our own way.
    ///
    /// Design: the analogue prototype's poles −sin φ + j cos φ, φ = π(2m + 1)/(2·order);
    /// pre-warped edges K = tan(π·f/fs); for a band-pass the low-pass-to-band-pass
    /// transform s → (s² + K_lo·K_hi)/(s·(K_hi − K_lo)); then the bilinear transform
    /// z = (1 + s)/(1 − s). Low-pass sections have their zeros at z = −1 and unit DC gain;
    /// band-pass sections one zero at z = 1 and one at z = −1 and unit gain at the
    /// centre frequency (tan(ω₀/2) = √(K_lo·K_hi)), where the Butterworth band-pass is 1.
    ///
    /// Errors: an order not in 1..=[`MAX_ORDER`], a sample rate that is not positive,
    /// a cutoff not in (0, Nyquist), band edges not with 0 < low < high < Nyquist.
    pub fn butterworth(order: usize, band: Band, sample_rate: f64) -> Result<Sos, SignalError> {
        if !(sample_rate.is_finite() && sample_rate > 0.0) {
            return Err(SignalError::InvalidSampleRate(sample_rate));
        }
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(SignalError::InvalidOrder(order));
        }
        let nyquist_hz = sample_rate / 2.0;
        let inside = |f: f64| f.is_finite() && f > 0.0 && f < nyquist_hz;
        let warp = |f: f64| (PI * f / sample_rate).tan();
        let prototype = prototype_poles(order);
        let (sections, poles) = match band {
            Band::Lowpass(cutoff_hz) => {
                if !inside(cutoff_hz) {
                    return Err(SignalError::InvalidCutoff {
                        cutoff_hz,
                        nyquist_hz,
                    });
                }
                (lowpass_sections(&prototype, warp(cutoff_hz)), order)
            }
            Band::Bandpass(low_hz, high_hz) => {
                if !(inside(low_hz) && inside(high_hz) && low_hz < high_hz) {
                    return Err(SignalError::InvalidBand {
                        low_hz,
                        high_hz,
                        nyquist_hz,
                    });
                }
                let edges = (warp(low_hz), warp(high_hz));
                (bandpass_sections(&prototype, edges), 2 * order)
            }
        };
        Ok(Sos {
            sections,
            poles,
            sample_rate,
        })
    }

    /// Number of poles (the order of the whole transfer function; 2N for a band-pass of
    /// order N).
    pub fn poles(&self) -> usize {
        self.poles
    }

    /// The sample rate it was designed for, Hz.
    pub fn sample_rate(&self) -> f64 {
        self.sample_rate
    }

    /// The sections as scipy lays them out: `[b0, b1, b2, 1, a1, a2]`.
    pub fn sections(&self) -> Vec<[f64; 6]> {
        self.sections
            .iter()
            .map(|s| [s.b[0], s.b[1], s.b[2], 1.0, s.a[0], s.a[1]])
            .collect()
    }

    /// The frequency response of one pass at `frequency_hz`.
    pub fn response(&self, frequency_hz: f64) -> Complex<f64> {
        let z = Complex::from_polar(1.0, 2.0 * PI * frequency_hz / self.sample_rate);
        self.sections.iter().map(|s| s.response(z)).product()
    }

    /// Samples added at each end by [`Sos::filtfilt`]: scipy's default for `filtfilt` and
    /// `sosfiltfilt`, 3·max(len(a), len(b)) = 3·(poles + 1). (MATLAB's `filtfilt` pads
    /// 3·poles.)
    pub fn padding(&self) -> usize {
        3 * (self.poles + 1)
    }

    /// `x` filtered forward and then backward, as `scipy.signal.sosfiltfilt(sos, x)` with
    /// its defaults (`padtype='odd'`, `padlen` = [`Sos::padding`]): `x` extended at each
    /// end by its odd reflection (2·x\[0\] − x\[i\]), each pass started in the steady
    /// state of its first sample (`sosfilt_zi`), the extension cut off again. Zero phase;
    /// the magnitude is that of one pass squared (so −6 dB at a cutoff, 2×poles roll-off).
    ///
    /// Errors: no more samples than [`Sos::padding`] (scipy refuses those too), or a NaN
    /// or infinite sample (its index).
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, SignalError> {
        let pad = self.padding();
        let n = x.len();
        if n <= pad {
            return Err(SignalError::TooFewSamples {
                needed: pad + 1,
                got: n,
            });
        }
        if let Some(index) = x.iter().position(|value| !value.is_finite()) {
            return Err(SignalError::NonFinite { index });
        }
        let (start, end) = (x[0], x[n - 1]);
        let mut padded = Vec::with_capacity(n + 2 * pad);
        padded.extend((1..=pad).rev().map(|i| 2.0 * start - x[i]));
        padded.extend_from_slice(x);
        padded.extend((1..=pad).map(|i| 2.0 * end - x[n - 1 - i]));

        self.run_from_steady_state(&mut padded);
        padded.reverse();
        self.run_from_steady_state(&mut padded);
        padded.reverse();
        Ok(padded[pad..pad + n].to_vec())
    }

    /// One pass through every section, each started in the steady state of a constant
    /// input equal to `x[0]` (what reaches it then: x\[0\] × the DC gains before it).
    fn run_from_steady_state(&self, x: &mut [f64]) {
        let mut input = x.first().copied().unwrap_or(0.0);
        for section in &self.sections {
            let (z, output) = section.steady_state(input);
            section.run_from(x, z);
            input = output;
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

/// [`butterworth_lowpass`], the time it took added to `spent` (`harness batch`'s time per
/// phase counts a trial's filtering so).
pub fn butterworth_lowpass_timed(
    x: &[f64],
    sample_rate: f64,
    cutoff: f64,
    spent: &mut Duration,
) -> Result<Vec<f64>, SignalError> {
    let started = Instant::now();
    let filtered = butterworth_lowpass(x, sample_rate, cutoff);
    *spent += started.elapsed();
    filtered
}
