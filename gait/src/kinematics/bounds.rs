//! Physically impossible marker trajectories (a flipped byte puts a marker kilometres away):
//! a marker beyond [`MAX_COORDINATE_M`] of the lab origin, or moving faster than
//! [`MAX_MARKER_SPEED_M_S`] between two frames. Such a frame is never used as data: a frame
//! beyond the bound, or a one-frame spike (too fast in and out), is made missing (so the
//! 6 Hz filter cannot smear it over the neighbouring stances), and every stance whose frames
//! hold one of them is not measured, naming the marker, the frame, its time and the jump.

use super::profile::Side;
use super::stances::Stance;
use nalgebra::Vector3;

/// No marker moves faster, m/s: a sprinter's foot in swing reaches about 20 m/s.
pub const MAX_MARKER_SPEED_M_S: f64 = 50.0;
/// No capture volume reaches further from the lab origin, m.
pub const MAX_COORDINATE_M: f64 = 100.0;

/// A frame of a marker that is not a physical trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Impossible {
    /// The foot whose marker it is.
    pub side: Side,
    /// The marker.
    pub marker: String,
    /// The C3D frame number (the file's, 1-based).
    pub frame: usize,
    /// Its time, s.
    pub time_s: f64,
    /// What is impossible, in words.
    pub what: String,
}

/// The impossible frames of marker `name` of `side` (m, lab frame; frame `f` at `time[f]`,
/// numbered `first_frame + f` in the file); those beyond the bound and the one-frame spikes
/// are made NaN in `track`.
pub fn impossible_frames(
    side: Side,
    name: &str,
    track: &mut [Vector3<f64>],
    time: &[f64],
    first_frame: usize,
) -> Vec<Impossible> {
    let valid = |p: &Vector3<f64>| p.iter().all(|v| v.is_finite());
    let mut found = Vec::new();
    let mut blank = Vec::new();
    let note = |f: usize, what: String| Impossible {
        side,
        marker: name.to_owned(),
        frame: first_frame + f,
        time_s: time[f],
        what,
    };
    let mut previous: Option<usize> = None;
    let mut jumped_in: Option<usize> = None;
    for f in 0..track.len() {
        if !valid(&track[f]) {
            continue;
        }
        let far = track[f].amax();
        if far > MAX_COORDINATE_M {
            found.push(note(
                f,
                format!("{far:.3e} m from the lab origin, beyond the {MAX_COORDINATE_M} m of any capture volume"),
            ));
            blank.push(f);
            continue;
        }
        if let Some(p) = previous {
            let jump = (track[f] - track[p]).norm();
            let speed = jump / (time[f] - time[p]);
            if speed > MAX_MARKER_SPEED_M_S {
                found.push(note(
                    f,
                    format!(
                        "jumps {jump:.3} m from the frame before ({speed:.3e} m/s, faster than \
                         the {MAX_MARKER_SPEED_M_S} m/s a marker can move)"
                    ),
                ));
                // too fast in and out again: a one-frame spike
                if jumped_in == Some(p) {
                    blank.push(p);
                }
                jumped_in = Some(f);
            } else {
                jumped_in = None;
            }
        }
        previous = Some(f);
    }
    for f in blank {
        track[f] = Vector3::repeat(f64::NAN);
    }
    found
}

/// Marks each measured stance of a foot whose frames (strike to off, and the jump into the
/// first) hold an impossible frame of its markers as not measured, naming it.
pub fn refuse_stances(stances: &mut [Stance], impossible: &[Impossible], period_s: f64) {
    for stance in stances.iter_mut().filter(|s| s.skipped.is_none()) {
        let Some(off) = stance.off_s else {
            continue;
        };
        let inside = |i: &&Impossible| {
            i.side == stance.side
                && i.time_s >= stance.strike_s - period_s - 1e-9
                && i.time_s <= off + 1e-9
        };
        if let Some(i) = impossible.iter().find(inside) {
            stance.skipped = Some(format!(
                "marker {} at frame {} ({} s) {}: not a physical trajectory",
                i.marker, i.frame, i.time_s, i.what
            ));
        }
    }
}
