//! The frames a foot of a lab trial runs over: only its measured stances need complete
//! markers. A marker gap too long to fill (over [`super::MarkerOptions::max_gap_s`], or more
//! than [`MAX_EDGE_GAP_SAMPLES`] samples at an edge) cuts the trial into stretches; the foot
//! runs over the stretch holding most of its measured stances, within the time window the
//! user asked for (`--start-time`/`--stop-time`). Measured stances outside it are skipped,
//! each with the gap or the window that put it out.

use super::profile::Side;
use super::stances::Stance;
use crate::signal::{missing_runs, MAX_EDGE_GAP_SAMPLES};
use nalgebra::Vector3;

/// A run of frames where a marker is missing for longer than can be filled.
#[derive(Debug, Clone, PartialEq)]
pub struct LongGap {
    /// The marker.
    pub marker: String,
    /// First and last missing frame.
    pub first: usize,
    pub last: usize,
}

/// The marker gaps of `markers` (name, trajectory) that [`crate::signal::fill_gaps`] would
/// not fill with `max_gap_s`.
pub fn long_gaps(
    markers: &[(&str, &[Vector3<f64>])],
    time: &[f64],
    max_gap_s: f64,
) -> Vec<LongGap> {
    let n = time.len();
    let limit = max_gap_s * (1.0 + 1e-9) + 1e-12;
    let mut gaps = Vec::new();
    for (name, series) in markers {
        let valid = |f: usize| series[f].iter().all(|v| v.is_finite());
        for (first, last) in missing_runs(n, valid) {
            let fillable = match (first, last) {
                (0, l) if l == n - 1 => false,
                (0, l) => l < MAX_EDGE_GAP_SAMPLES && time[l + 1] - time[0] <= limit,
                (s, l) if l == n - 1 => {
                    l - s < MAX_EDGE_GAP_SAMPLES && time[l] - time[s - 1] <= limit
                }
                (s, l) => time[l + 1] - time[s - 1] <= limit,
            };
            if !fillable {
                gaps.push(LongGap {
                    marker: (*name).to_owned(),
                    first,
                    last,
                });
            }
        }
    }
    gaps.sort_by_key(|g| g.first);
    gaps
}

/// The frames `[first, last]` the foot `side` runs over, and a note when that is not the
/// whole recording; marks the measured stances of `side` outside it as skipped.
/// `user` is the frames of `--start-time`/`--stop-time` (the whole recording without them).
pub fn foot_window(
    side: Side,
    gaps: &[LongGap],
    time: &[f64],
    user: (usize, usize),
    max_gap_s: f64,
    stances: &mut [Stance],
) -> Result<((usize, usize), Option<String>), String> {
    let segments = stretches(gaps, user);
    let inside = |s: &Stance, (a, b): (usize, usize)| {
        s.off_s
            .is_some_and(|off| time[a] <= s.strike_s + 1e-9 && off <= time[b] + 1e-9)
    };
    let measured = |s: &Stance| s.side == side && s.skipped.is_none();
    let count = |seg| {
        stances
            .iter()
            .filter(|s| measured(s) && inside(s, seg))
            .count()
    };
    // most measured stances, then the longest, then the first
    let Some(&chosen) = segments
        .iter()
        .rev()
        .max_by_key(|&&(a, b)| (count((a, b)), b - a))
    else {
        return Err(format!(
            "{side} foot: no frame with all its markers between {} s and {} s",
            time[user.0], time[user.1]
        ));
    };
    let gap_text = |g: &LongGap| gap_text(g, time, max_gap_s);
    for stance in stances
        .iter_mut()
        .filter(|s| measured(s) && !inside(s, chosen))
    {
        let off = stance.off_s.unwrap_or(f64::INFINITY);
        let gap = gaps
            .iter()
            .find(|g| time[g.first] <= off + 1e-9 && time[g.last] >= stance.strike_s - 1e-9);
        stance.plates.clear();
        stance.skipped = Some(match gap {
            _ if !inside(stance, user) => format!(
                "outside the time window run ({} s to {} s, --start-time/--stop-time)",
                time[user.0], time[user.1]
            ),
            Some(g) => gap_text(g),
            None => format!(
                "its markers are complete, but the foot runs from {} s to {} s, where most of \
                 its stances are (a marker gap between)",
                time[chosen.0], time[chosen.1]
            ),
        });
    }
    if chosen == (0, time.len() - 1) {
        return Ok((chosen, None));
    }
    let why: Vec<String> = gaps
        .iter()
        .filter(|g| g.last < chosen.0 || g.first > chosen.1)
        .filter(|g| g.last >= user.0 && g.first <= user.1)
        .map(gap_text)
        .chain((user != (0, time.len() - 1)).then(|| "--start-time/--stop-time".into()))
        .collect();
    Ok((
        chosen,
        Some(format!(
            "{side} foot run from {} s to {} s only: {}",
            time[chosen.0],
            time[chosen.1],
            why.join("; ")
        )),
    ))
}

/// A long gap in words: the marker, its span and the limit of what is filled.
fn gap_text(g: &LongGap, time: &[f64], max_gap_s: f64) -> String {
    format!(
        "marker {} missing from {} s to {} s, longer than the {max_gap_s} s filled \
         (--fill-gaps)",
        g.marker, time[g.first], time[g.last]
    )
}

/// The stretches of frames within `user` between the long gaps.
fn stretches(gaps: &[LongGap], user: (usize, usize)) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = user.0;
    for g in gaps {
        if g.first > start {
            let end = (g.first - 1).min(user.1);
            if end >= start {
                out.push((start, end));
            }
        }
        start = start.max(g.last + 1);
    }
    if start <= user.1 {
        out.push((start, user.1));
    }
    out
}

/// The frames of `time` within `[start_s, stop_s]` (either open), or an error naming the
/// option at fault.
pub fn user_frames(
    time: &[f64],
    start_s: Option<f64>,
    stop_s: Option<f64>,
) -> Result<(usize, usize), String> {
    let (t0, t1) = (time[0], time[time.len() - 1]);
    for (option, value) in [("--start-time", start_s), ("--stop-time", stop_s)] {
        if let Some(v) = value.filter(|v| !(v.is_finite() && *v >= t0 - 1e-9 && *v <= t1 + 1e-9)) {
            return Err(format!(
                "{option} {v}: not inside the recording's frames ({t0} s to {t1} s)"
            ));
        }
    }
    let first = start_s.map_or(0, |s| time.partition_point(|&t| t < s - 1e-9));
    let last = stop_s.map_or(time.len() - 1, |s| {
        time.partition_point(|&t| t <= s + 1e-9).saturating_sub(1)
    });
    if last < first + 9 {
        return Err(format!(
            "--start-time/--stop-time: {} to {} s leaves {} frames, too few for the \
             kinematics (10 at least)",
            start_s.unwrap_or(t0),
            stop_s.unwrap_or(t1),
            (last + 1).saturating_sub(first)
        ));
    }
    Ok((first, last))
}
