//! Results per stance, the way biomechanists read them: a signal over one stance
//! [foot strike, foot off] time-normalised to 0–100 % stance ([`POINTS`] = 101 points,
//! 1 % apart), its extremes with the % stance at which they occur, and the mean ± SD
//! across the stances of a side.
//!
//! The normalised curve is the signal interpolated linearly between its samples at
//! t_i = strike + (i/100)·(off − strike); the extremes are taken from the samples inside
//! the stance (their times are sample times, so a peak's % stance is as precise as the
//! sampling). The SD is the sample standard deviation (n − 1), NaN for one stance.

use std::fmt;

/// Points of a time-normalised stance: 0, 1, …, 100 % stance.
pub const POINTS: usize = 101;

/// One stance: from foot strike to foot off, s.
#[derive(Debug, Clone, PartialEq)]
pub struct Stance {
    /// A name for messages and tables, e.g. `right stance 1`.
    pub label: String,
    /// Foot strike, s.
    pub strike: f64,
    /// Foot off, s.
    pub off: f64,
}

/// Why a signal cannot be normalised over a stance.
#[derive(Debug, Clone, PartialEq)]
pub enum StanceError {
    /// Foot off is not after foot strike, or either is not finite.
    Empty {
        /// The stance.
        label: String,
        /// Its strike and off times, s.
        strike: f64,
        off: f64,
    },
    /// The signal does not cover the stance.
    NotCovered {
        /// The stance.
        label: String,
        /// The stance's and the signal's spans, s.
        stance: (f64, f64),
        signal: (f64, f64),
    },
    /// Times and values differ in length, or the times are not increasing.
    BadSignal(String),
}

impl fmt::Display for StanceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StanceError::Empty { label, strike, off } => write!(
                f,
                "{label}: foot off at {off} s is not after foot strike at {strike} s"
            ),
            StanceError::NotCovered {
                label,
                stance,
                signal,
            } => write!(
                f,
                "{label}: the stance from {} s to {} s is not inside the signal's {} s to {} s",
                stance.0, stance.1, signal.0, signal.1
            ),
            StanceError::BadSignal(why) => write!(f, "{why}"),
        }
    }
}

impl std::error::Error for StanceError {}

/// An extreme of a signal over a stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Its value, in the signal's unit.
    pub value: f64,
    /// When, s.
    pub time: f64,
    /// When, % stance (0 at foot strike, 100 at foot off).
    pub percent: f64,
}

/// The largest and the smallest value of a signal over a stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// The maximum.
    pub max: Peak,
    /// The minimum.
    pub min: Peak,
}

fn check(time: &[f64], values: &[f64], stance: &Stance) -> Result<(), StanceError> {
    if time.len() != values.len() || time.len() < 2 {
        return Err(StanceError::BadSignal(format!(
            "{}: {} times and {} values (at least two of each, as many of one as of the other)",
            stance.label,
            time.len(),
            values.len()
        )));
    }
    if let Some(k) = time
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(StanceError::BadSignal(format!(
            "{}: the times are not increasing at sample {}",
            stance.label,
            k + 1
        )));
    }
    if !(stance.strike.is_finite() && stance.off.is_finite() && stance.off > stance.strike) {
        return Err(StanceError::Empty {
            label: stance.label.clone(),
            strike: stance.strike,
            off: stance.off,
        });
    }
    let (t0, t1) = (time[0], time[time.len() - 1]);
    // a stance ending at the last sample to its round-off still counts
    let slack = 1e-9 * (t1 - t0);
    if stance.strike < t0 - slack || stance.off > t1 + slack {
        return Err(StanceError::NotCovered {
            label: stance.label.clone(),
            stance: (stance.strike, stance.off),
            signal: (t0, t1),
        });
    }
    Ok(())
}

/// The signal at `t` by linear interpolation (`t` within `time`'s span).
fn at(time: &[f64], values: &[f64], t: f64) -> f64 {
    let k = time.partition_point(|&s| s <= t);
    match k {
        0 => values[0],
        k if k >= time.len() => values[time.len() - 1],
        k => {
            let (ta, tb) = (time[k - 1], time[k]);
            let w = (t - ta) / (tb - ta);
            values[k - 1] + w * (values[k] - values[k - 1])
        }
    }
}

/// `values` (sampled at `time`) over `stance` at 0, 1, …, 100 % stance.
pub fn normalise(time: &[f64], values: &[f64], stance: &Stance) -> Result<Vec<f64>, StanceError> {
    check(time, values, stance)?;
    let span = stance.off - stance.strike;
    Ok((0..POINTS)
        .map(|i| {
            let t = stance.strike + span * i as f64 / (POINTS - 1) as f64;
            at(time, values, t.clamp(time[0], time[time.len() - 1]))
        })
        .collect())
}

/// The largest and smallest sample of `values` inside `stance` (NaN samples skipped);
/// `None` when no finite sample lies inside it.
pub fn extremes(
    time: &[f64],
    values: &[f64],
    stance: &Stance,
) -> Result<Option<Extremes>, StanceError> {
    check(time, values, stance)?;
    let span = stance.off - stance.strike;
    let peak = |k: usize| Peak {
        value: values[k],
        time: time[k],
        percent: 100.0 * (time[k] - stance.strike) / span,
    };
    let inside = (0..time.len())
        .filter(|&k| time[k] >= stance.strike && time[k] <= stance.off && values[k].is_finite());
    let mut found: Option<(usize, usize)> = None;
    for k in inside {
        found = Some(match found {
            None => (k, k),
            Some((hi, lo)) => (
                if values[k] > values[hi] { k } else { hi },
                if values[k] < values[lo] { k } else { lo },
            ),
        });
    }
    Ok(found.map(|(hi, lo)| Extremes {
        max: peak(hi),
        min: peak(lo),
    }))
}

/// Mean and sample standard deviation (n − 1) at each % stance of normalised curves.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanSd {
    /// The number of stances.
    pub n: usize,
    /// The mean at 0, 1, …, 100 % stance.
    pub mean: Vec<f64>,
    /// The SD at 0, 1, …, 100 % stance; NaN when n = 1.
    pub sd: Vec<f64>,
}

/// The mean ± SD of `curves` (each of [`POINTS`] values, from [`normalise`]); `None`
/// for no curves or curves of another length.
pub fn mean_sd(curves: &[Vec<f64>]) -> Option<MeanSd> {
    let n = curves.len();
    if n == 0 || curves.iter().any(|c| c.len() != POINTS) {
        return None;
    }
    let mean: Vec<f64> = (0..POINTS)
        .map(|i| curves.iter().map(|c| c[i]).sum::<f64>() / n as f64)
        .collect();
    let sd = (0..POINTS)
        .map(|i| {
            if n < 2 {
                return f64::NAN;
            }
            let ss: f64 = curves.iter().map(|c| (c[i] - mean[i]).powi(2)).sum();
            (ss / (n - 1) as f64).sqrt()
        })
        .collect();
    Some(MeanSd { n, mean, sd })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn stance(strike: f64, off: f64) -> Stance {
        Stance {
            label: "right stance 1".into(),
            strike,
            off,
        }
    }

    /// sin(π·(t − a)/(b − a)), a stance [a, b] = [0.3105, 0.9301] s, sampled at 1 kHz from 0 s:
    /// linear interpolation's error is at most h²/8·max|f''| = 1e-6/8·(π/0.62)².
    fn half_sine() -> (Vec<f64>, Vec<f64>, Stance) {
        let s = stance(0.3105, 0.9301);
        let time: Vec<f64> = (0..=1200).map(|k| k as f64 * 1e-3).collect();
        let values = time
            .iter()
            .map(|&t| (PI * (t - s.strike) / (s.off - s.strike)).sin())
            .collect();
        (time, values, s)
    }

    #[test]
    fn a_half_sine_normalises_to_sin_of_pi_percent() {
        let (time, values, s) = half_sine();
        let curve = normalise(&time, &values, &s).expect("covered");
        assert_eq!(curve.len(), POINTS);
        let bound = 1e-6 / 8.0 * (PI / (s.off - s.strike)).powi(2) + 1e-15;
        for (i, c) in curve.iter().enumerate() {
            let expected = (PI * i as f64 / 100.0).sin();
            assert!(
                (c - expected).abs() <= bound,
                "{i} %: {c} against {expected} (bound {bound:e})"
            );
        }
    }

    #[test]
    fn the_peak_of_a_half_sine_is_at_half_stance() {
        let (time, values, s) = half_sine();
        let e = extremes(&time, &values, &s)
            .expect("covered")
            .expect("samples");
        // the sample nearest the middle, 0.6203 s: 0.620 s
        assert!((e.max.time - 0.620).abs() < 1e-12, "{e:?}");
        assert!((e.max.percent - 100.0 * (0.620 - 0.3105) / 0.6196).abs() < 1e-9);
        assert!((e.max.value - 1.0).abs() < 1e-4);
        // the smallest inside the stance is at its last sample, 0.930 s (u = 0.99984;
        // the first, 0.311 s, has u = 0.00081)
        assert!((e.min.time - 0.930).abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn mean_and_sd_of_scaled_curves_are_closed_forms() {
        // c_j = k_j·f with k = 1, 2, 3: mean 2 f, SD 1·|f| (sample SD of 1, 2, 3)
        let f: Vec<f64> = (0..POINTS).map(|i| (i as f64 / 10.0).cos()).collect();
        let curves: Vec<Vec<f64>> = [1.0, 2.0, 3.0]
            .iter()
            .map(|k| f.iter().map(|v| k * v).collect())
            .collect();
        let m = mean_sd(&curves).expect("three curves");
        assert_eq!(m.n, 3);
        for ((mean, sd), v) in m.mean.iter().zip(&m.sd).zip(&f) {
            assert!((mean - 2.0 * v).abs() < 1e-15);
            assert!((sd - v.abs()).abs() < 1e-15);
        }
        let one = mean_sd(&curves[..1]).expect("one curve");
        assert!(one.sd.iter().all(|v| v.is_nan()));
        assert_eq!(mean_sd(&[]), None);
        assert_eq!(mean_sd(&[vec![0.0; 5]]), None);
    }

    #[test]
    fn stances_outside_the_signal_or_backwards_are_refused() {
        let (time, values, _) = half_sine();
        let error = normalise(&time, &values, &stance(1.0, 1.3)).expect_err("past the end");
        assert_eq!(
            error.to_string(),
            "right stance 1: the stance from 1 s to 1.3 s is not inside the signal's 0 s to 1.2 s"
        );
        let error = normalise(&time, &values, &stance(0.5, 0.5)).expect_err("empty");
        assert!(
            error.to_string().contains("is not after foot strike"),
            "{error}"
        );
        let error = normalise(&[0.0, 0.0], &[1.0, 2.0], &stance(0.0, 0.0)).expect_err("times");
        assert!(error.to_string().contains("not increasing"), "{error}");
        // a stance ending at the last sample counts
        assert!(normalise(&time, &values, &stance(0.2, 1.2)).is_ok());
    }
}
