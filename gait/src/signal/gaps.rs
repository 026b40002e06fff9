//! Filling short runs of missing (NaN) samples, as marker dropouts leave them.

use std::fmt;

/// Most samples missing at the very start or end that [`fill_gaps`] fills (by
/// extending the nearest samples' line); longer edge gaps are an error.
pub const MAX_EDGE_GAP_SAMPLES: usize = 2;

/// A run of missing samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Time of the first missing sample, in s.
    pub start_time: f64,
    /// Time of the last missing sample, in s.
    pub end_time: f64,
    /// Number of missing samples.
    pub samples: usize,
    /// Index of the first missing sample.
    pub start_index: usize,
}

impl fmt::Display for Gap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "missing from {} s to {} s ({} samples)",
            self.start_time, self.end_time, self.samples
        )
    }
}

/// Why [`fill_gaps`] could not fill a signal.
#[derive(Debug, Clone, PartialEq)]
pub enum GapError {
    /// An interior gap longer than allowed.
    TooLong {
        /// The gap.
        gap: Gap,
        /// Time between the valid samples on either side, in s.
        without_data_s: f64,
        /// The limit given, in s.
        max_gap_s: f64,
    },
    /// A gap at the start or the end (no valid sample on one side) of more
    /// than [`MAX_EDGE_GAP_SAMPLES`] samples or longer than allowed.
    AtEdge {
        /// The gap.
        gap: Gap,
        /// The limit given, in s.
        max_gap_s: f64,
    },
    /// No sample is valid.
    NoData,
    /// `t` and `x` differ in length.
    LengthMismatch {
        /// Length of `t`.
        times: usize,
        /// Length of `x`.
        values: usize,
    },
    /// Time is not finite and strictly increasing at this index.
    InvalidTime {
        /// 0-based index of the offending time.
        index: usize,
    },
    /// The limit is negative or not a number.
    InvalidLimit(f64),
}

impl GapError {
    /// The gap that could not be filled, if the error is about one.
    pub fn gap(&self) -> Option<&Gap> {
        match self {
            GapError::TooLong { gap, .. } | GapError::AtEdge { gap, .. } => Some(gap),
            _ => None,
        }
    }
}

impl fmt::Display for GapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GapError::TooLong {
                gap,
                without_data_s,
                max_gap_s,
            } => write!(
                f,
                "{gap}: {without_data_s} s between valid samples, more than the {max_gap_s} s \
                 that may be filled"
            ),
            GapError::AtEdge { gap, max_gap_s } => write!(
                f,
                "{gap} at the edge of the recording: only {MAX_EDGE_GAP_SAMPLES} samples \
                 (and at most {max_gap_s} s) there may be filled"
            ),
            GapError::NoData => write!(f, "every sample is missing"),
            GapError::LengthMismatch { times, values } => {
                write!(f, "{times} times but {values} values")
            }
            GapError::InvalidTime { index } => {
                write!(f, "time at sample {index} is not finite and increasing")
            }
            GapError::InvalidLimit(limit) => {
                write!(f, "the gap limit {limit} s is not a non-negative number")
            }
        }
    }
}

impl std::error::Error for GapError {}

/// Fills the runs of missing (NaN or infinite) samples of `x`, sampled at
/// times `t` (s), whose valid neighbours are at most `max_gap_s` apart.
///
/// A gap is bridged by the polynomial through up to two valid samples on each
/// side: cubic with two on both sides, quadratic with two on one side only,
/// linear with one on each side. A gap
/// at the start or end (a valid sample on one side only) is filled by the line
/// through the two nearest valid samples when it has at most
/// [`MAX_EDGE_GAP_SAMPLES`] samples and spans at most `max_gap_s` from the
/// nearest valid sample.
///
/// Returns the filled signal and the gaps filled, or the first gap that could
/// not be filled, whose [`Gap`] gives the times to report ("RLM.X missing
/// from 7.43 s to 7.46 s").
pub fn fill_gaps(t: &[f64], x: &[f64], max_gap_s: f64) -> Result<(Vec<f64>, Vec<Gap>), GapError> {
    if t.len() != x.len() {
        return Err(GapError::LengthMismatch {
            times: t.len(),
            values: x.len(),
        });
    }
    if !(max_gap_s >= 0.0 && max_gap_s.is_finite()) {
        return Err(GapError::InvalidLimit(max_gap_s));
    }
    if let Some(index) =
        (0..t.len()).find(|&i| !t[i].is_finite() || (i > 0 && !increasing(t[i - 1], t[i])))
    {
        return Err(GapError::InvalidTime { index });
    }
    let valid = |i: usize| x.get(i).is_some_and(|value| value.is_finite());
    let n = x.len();
    if n > 0 && !(0..n).any(valid) {
        return Err(GapError::NoData);
    }
    let limit = max_gap_s * (1.0 + 1e-9) + 1e-12;

    let mut filled = x.to_vec();
    let mut gaps = Vec::new();
    for (start, end) in missing_runs(n, valid) {
        let gap = Gap {
            start_time: t[start],
            end_time: t[end],
            samples: end - start + 1,
            start_index: start,
        };
        let at_edge = start == 0 || end == n - 1;
        // Valid neighbours: up to two contiguous on each side.
        let before: Vec<usize> = [start.checked_sub(2), start.checked_sub(1)]
            .into_iter()
            .flatten()
            .filter(|&j| valid(j) && (j + 1..start).all(valid))
            .collect();
        let after: Vec<usize> = [end + 1, end + 2]
            .into_iter()
            .filter(|&j| j < n && valid(j) && (end + 1..j).all(valid))
            .collect();
        let nodes: Vec<usize> = before.iter().chain(&after).copied().collect();
        if at_edge {
            let nearest = if start == 0 {
                after.first()
            } else {
                before.last()
            };
            let reach = nearest.map_or(f64::INFINITY, |&j| {
                (t[j] - t[start]).abs().max((t[j] - t[end]).abs())
            });
            if gap.samples > MAX_EDGE_GAP_SAMPLES || reach > limit {
                return Err(GapError::AtEdge { gap, max_gap_s });
            }
        } else {
            let without_data_s = t[end + 1] - t[start - 1];
            if without_data_s > limit {
                return Err(GapError::TooLong {
                    gap,
                    without_data_s,
                    max_gap_s,
                });
            }
        }
        for (slot, &time) in filled[start..=end].iter_mut().zip(&t[start..=end]) {
            *slot = lagrange(t, x, &nodes, time);
        }
        gaps.push(gap);
    }
    Ok((filled, gaps))
}

/// The runs of samples `0..n` that `valid` rejects, as (first, last) indices, in order.
pub fn missing_runs(n: usize, valid: impl Fn(usize) -> bool) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut i = 0;
    while i < n {
        if valid(i) {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && !valid(i) {
            i += 1;
        }
        runs.push((start, i - 1));
    }
    runs
}

fn increasing(a: f64, b: f64) -> bool {
    b > a
}

/// The polynomial through the samples at `nodes`, evaluated at `at`.
fn lagrange(t: &[f64], x: &[f64], nodes: &[usize], at: f64) -> f64 {
    if let [only] = nodes {
        return x[*only];
    }
    nodes
        .iter()
        .map(|&j| {
            let basis: f64 = nodes
                .iter()
                .filter(|&&m| m != j)
                .map(|&m| (at - t[m]) / (t[j] - t[m]))
                .product();
            basis * x[j]
        })
        .sum()
}
