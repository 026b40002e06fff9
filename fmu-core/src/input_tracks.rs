//! Model Exchange: continuous inputs between the instants the master sets them.
//!
//! The standard has the master set every input at the time of each evaluation.
//! Some masters set them less often: fmpy's CVode loop sets them in its root
//! function only (at the end of each solver step, and where it locates an
//! event), not in the right-hand side, so every derivative of a step would be
//! evaluated with the inputs of an earlier time. For a model whose table asks
//! for it (`ModelExchange::continues_inputs`), the layer keeps the last few
//! values the master set for each continuous Real input, with their times, and
//! gives the model the input at the time of the evaluation: interpolated
//! linearly between the two values around that time, or continued along the
//! line through the two nearest ones beyond them. The input is then a
//! function of time alone, as a solver needs.
//!
//! - A master that sets the inputs at every evaluation time sees no
//!   difference: the value at that time is the one it set.
//! - A value set in Initialization or Event Mode, or set again at the same
//!   instant with another value, may be a jump: what came before is forgotten
//!   and the input is held from there until the next value set in
//!   Continuous-Time Mode.
//! - "The same instant" includes times within rounding of each other (see
//!   `Track::same_instant`): after an input event fmpy sets the value before
//!   the jump at t and the one after it at t + 1e-14 s (CVODE's root location)
//!   or at t + 1e-10 s (its first step after the restart); the line through
//!   two such values would be a slope of 10¹⁰ per second, which no input
//!   sampled at the master's steps has. It is a jump.
//! - A continuation beyond the values kept (an extrapolation; interpolation
//!   between them is unchanged) stays within their range widened on each
//!   side (`WIDEN`): a line through two close values could otherwise reach any
//!   value before the master sets the next one. Of 3 values or more, by 4
//!   times the range: CVODE grows a step at most 10 times, and 4 values span
//!   3 steps, so a smooth input is continued on its line as far as the next
//!   step reaches (a tighter bound, 1 range, held fmpy's CVode to small steps
//!   on a sampled sine until "mxstep steps taken"). Of 2 values, just after
//!   a restart, by half the range: they may be a jump the rule above did not
//!   see, and an excitation stepped from 0 to 0.8 is then continued to 1.2 at
//!   most. The default trial's figures are the same to the last bit (the
//!   Model Exchange rows of tests/python/test_fmpy_recipes.py).
//! - The model is given the continued values through
//!   [`Model::continue_real`](crate::Model::continue_real): the master did not
//!   set them, so no warning about a value's range is spent on them; the
//!   values the master set are judged when it sets them.

use crate::access::Entry;
use crate::table::{Causality, Kind, Variability};

/// How many values of an input are kept: the neighbourhood of the solver's
/// present step.
const KEPT: usize = 4;

/// Times closer than this many units of rounding of their magnitude (ε·|t|)
/// are one instant: CVODE locates a root to 100·ε·(|t| + |h|), and a master's
/// t + h sums differ from its other sums by a few ε·|t|.
const TIME_ROUNDING: f64 = 1000.0 * f64::EPSILON;

/// A gap below this fraction of the track's spacing (the last gap between two
/// values it kept as a slope) is one instant too: a solver that has sampled
/// the input every millisecond and now sets two values 1e-10 s apart (its
/// first step after an event) sees a jump twice, not a slope it could resolve.
const SPACING_ROUNDING: f64 = 1e-6;

/// How far a continuation beyond the values kept may go beyond their range,
/// as a fraction of that range on each side (see the module's notes): of 3
/// values or more, and of 2 (just after a restart).
const WIDEN: f64 = 4.0;
const WIDEN_FRESH: f64 = 0.5;

/// One input's last values, ordered by time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Track {
    entry: &'static Entry,
    /// (time, value), `len` of them, increasing in time.
    points: [(f64, f64); KEPT],
    len: usize,
    /// The values kept are not all the same.
    moving: bool,
    /// The last gap in time between two values kept as a slope (0 before
    /// there was one); kept across a restart.
    spacing: f64,
}

impl Track {
    fn known(&self) -> &[(f64, f64)] {
        &self.points[..self.len]
    }

    /// Starts over from one value (held).
    fn restart(&mut self, time: f64, value: f64) {
        self.points[0] = (time, value);
        self.len = 1;
        self.moving = false;
    }

    /// Whether `a` and `b` are one instant, within rounding of their
    /// magnitude or far below the track's spacing.
    fn same_instant(&self, a: f64, b: f64) -> bool {
        let gap = (a - b).abs();
        gap <= TIME_ROUNDING * a.abs().max(b.abs()) || gap < SPACING_ROUNDING * self.spacing
    }

    /// Adds a value set in Continuous-Time Mode.
    fn add(&mut self, time: f64, value: f64) {
        if let Some(same) = self
            .known()
            .iter()
            .position(|p| self.same_instant(p.0, time))
        {
            if self.points[same].1 != value {
                self.restart(time, value); // a jump at one instant
            }
            return;
        }
        if self.len == KEPT {
            // drop the value farthest in time from the new one
            let far = (0..KEPT)
                .max_by(|&i, &j| {
                    let (di, dj) = (
                        (self.points[i].0 - time).abs(),
                        (self.points[j].0 - time).abs(),
                    );
                    di.total_cmp(&dj)
                })
                .unwrap_or(0);
            self.points.copy_within(far + 1.., far);
            self.len -= 1;
        }
        let at = self
            .known()
            .iter()
            .position(|p| p.0 > time)
            .unwrap_or(self.len);
        self.points.copy_within(at..self.len, at + 1);
        self.points[at] = (time, value);
        self.len += 1;
        // (the nearest neighbour: there is one, and it is not the same instant)
        let neighbours = [at.checked_sub(1), Some(at + 1).filter(|&n| n < self.len)];
        self.spacing = neighbours
            .into_iter()
            .flatten()
            .map(|n| (self.points[n].0 - time).abs())
            .fold(f64::INFINITY, f64::min);
        self.moving = self.known().windows(2).any(|w| w[0].1 != w[1].1);
    }

    /// The input at `time`: between the two values around it, or on the line
    /// through the two nearest ones, bounded beyond them ([`WIDEN`]).
    fn at(&self, time: f64) -> f64 {
        let p = self.known();
        if p.len() < 2 {
            return p.first().map_or(0.0, |p| p.1);
        }
        let i = p
            .windows(2)
            .position(|w| time <= w[1].0)
            .unwrap_or(p.len() - 2);
        let ((t0, u0), (t1, u1)) = (p[i], p[i + 1]);
        if time == t1 {
            return u1;
        }
        let u = u0 + (u1 - u0) * ((time - t0) / (t1 - t0));
        if p[0].0 <= time && time <= p[p.len() - 1].0 {
            return u;
        }
        let (low, high) = p
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p.1), h.max(p.1))
            });
        let margin = (if p.len() > 2 { WIDEN } else { WIDEN_FRESH }) * (high - low);
        // (not `clamp`, which panics on bounds out of order or NaN)
        u.max(low - margin).min(high + margin)
    }
}

/// The continuous inputs of one instance.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InputTracks {
    tracks: Vec<Track>,
    /// Some input is moving.
    moving: bool,
    /// The time the model's inputs were last brought to.
    applied_at: f64,
}

impl InputTracks {
    /// One track per continuous Real input of the table (`entry` resolves each).
    pub fn new(
        variables: &'static [crate::table::Variable],
        entry: impl Fn(u32) -> Option<&'static Entry>,
    ) -> Self {
        let tracks = variables
            .iter()
            .filter(|v| {
                v.causality == Causality::Input
                    && v.variability == Variability::Continuous
                    && matches!(v.kind, Kind::Real { .. })
            })
            .filter_map(|v| {
                let start = match v.kind {
                    Kind::Real { start, .. } => start.unwrap_or(0.0),
                    _ => 0.0,
                };
                entry(v.vr).map(|entry| Track {
                    entry,
                    points: [(0.0, start); KEPT],
                    len: 1,
                    moving: false,
                    spacing: 0.0,
                })
            })
            .collect();
        Self {
            tracks,
            moving: false,
            applied_at: f64::NAN,
        }
    }

    /// The master set `entry` to `value` at `time`; `continuous` if in
    /// Continuous-Time Mode.
    #[inline]
    pub fn record(&mut self, entry: &Entry, value: f64, time: f64, continuous: bool) {
        // (tracks are in table order, as the slots of the Real inputs)
        let Some(track) = self
            .tracks
            .get_mut(usize::from(entry.slot))
            .filter(|t| t.entry.vr == entry.vr)
        else {
            return;
        };
        let was_moving = track.moving;
        if continuous && value.is_finite() && time.is_finite() {
            track.add(time, value);
        } else {
            track.restart(time, value);
        }
        if track.moving != was_moving {
            self.moving = self.tracks.iter().any(|t| t.moving);
        }
        self.applied_at = time;
    }

    /// The values every moving input has at `time`, for the model to take
    /// (`None` when nothing is to be done).
    #[inline]
    pub fn due(&mut self, time: f64) -> Option<impl Iterator<Item = (&'static Entry, f64)> + '_> {
        if !self.moving || self.applied_at == time {
            return None;
        }
        self.applied_at = time;
        Some(
            self.tracks
                .iter()
                .filter(|t| t.moving)
                .map(move |t| (t.entry, t.at(time))),
        )
    }
}

impl InputTracks {
    /// Appends `tracks` to `out`: their number (0 for an instance that keeps
    /// none), then each one's count of values, its (time, value) pairs and its
    /// spacing, then the time the inputs were last brought to.
    pub fn serialize(tracks: Option<&InputTracks>, out: &mut Vec<u8>) {
        let Some(this) = tracks else {
            out.extend_from_slice(&0u32.to_le_bytes());
            return;
        };
        out.extend_from_slice(&(this.tracks.len() as u32).to_le_bytes());
        for t in &this.tracks {
            out.extend_from_slice(&(t.len as u32).to_le_bytes());
            for (time, value) in t.known() {
                out.extend_from_slice(&time.to_le_bytes());
                out.extend_from_slice(&value.to_le_bytes());
            }
            out.extend_from_slice(&t.spacing.to_le_bytes());
        }
        out.extend_from_slice(&this.applied_at.to_le_bytes());
    }

    /// Reads what [`Self::serialize`] wrote, all of `bytes`, into `tracks` (of
    /// the same table). A state saved without tracks (by a Co-Simulation
    /// instance) leaves them as they are; tracks saved by a Model Exchange
    /// instance are checked and dropped when this instance keeps none.
    pub fn deserialize(tracks: Option<&mut InputTracks>, bytes: &[u8]) -> Result<(), String> {
        let mut r = bytes;
        let count = read_u32(&mut r)? as usize;
        let mut scratch;
        let this = match tracks {
            _ if count == 0 => return finished(r),
            Some(this) => this,
            None => {
                // (only to check them)
                scratch = InputTracks::default();
                scratch.tracks.resize(
                    count.min(1024),
                    Track {
                        entry: &UNUSED,
                        points: [(0.0, 0.0); KEPT],
                        len: 1,
                        moving: false,
                        spacing: 0.0,
                    },
                );
                &mut scratch
            }
        };
        if count != this.tracks.len() {
            return Err(format!(
                "it has {count} continuous inputs, this FMU {}",
                this.tracks.len()
            ));
        }
        for t in &mut this.tracks {
            let len = read_u32(&mut r)? as usize;
            if !(1..=KEPT).contains(&len) {
                return Err(format!("an input keeps {len} values (1 to {KEPT})"));
            }
            for i in 0..len {
                let point = (read_f64(&mut r)?, read_f64(&mut r)?);
                if !point.0.is_finite() || (i > 0 && point.0 <= t.points[i - 1].0) {
                    return Err("the times of an input's values are not increasing".into());
                }
                t.points[i] = point;
            }
            t.len = len;
            t.moving = t.known().windows(2).any(|w| w[0].1 != w[1].1);
            t.spacing = read_f64(&mut r)?;
            if !(t.spacing.is_finite() && t.spacing >= 0.0) {
                return Err(format!("an input's spacing is {} s", t.spacing));
            }
        }
        this.applied_at = read_f64(&mut r)?;
        this.moving = this.tracks.iter().any(|t| t.moving);
        finished(r)
    }
}

/// The entry of the tracks read only to be checked.
static UNUSED: Entry = Entry::real(
    0,
    0,
    0,
    Causality::Input,
    Variability::Continuous,
    None,
    None,
);

fn finished(rest: &[u8]) -> Result<(), String> {
    if rest.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} bytes too many after the input values",
            rest.len()
        ))
    }
}

fn read_u32(r: &mut &[u8]) -> Result<u32, String> {
    let (head, rest) = r.split_first_chunk::<4>().ok_or("truncated input values")?;
    *r = rest;
    Ok(u32::from_le_bytes(*head))
}

fn read_f64(r: &mut &[u8]) -> Result<f64, String> {
    let (head, rest) = r.split_first_chunk::<8>().ok_or("truncated input values")?;
    *r = rest;
    Ok(f64::from_le_bytes(*head))
}

/// The input tracks of an instance of `M` (`model_exchange`: instantiated
/// for Model Exchange), if its model wants them (`continues_inputs`).
pub fn for_model<M: crate::Model>(model_exchange: bool) -> Option<InputTracks> {
    let wanted = model_exchange
        && M::DESCRIPTION
            .model_exchange
            .is_some_and(|me| me.continues_inputs);
    wanted.then(|| InputTracks::new(M::DESCRIPTION.variables, M::access))
}

/// Brings `model`'s continuous inputs to `time`, where the model asked for
/// it (`tracks`, Model Exchange) and they move.
#[inline]
pub fn inputs_to_now<M: crate::Model>(
    model: &mut M,
    tracks: Option<&mut InputTracks>,
    time: f64,
    cx: &mut crate::Context,
) -> Result<(), crate::Failure> {
    if let Some(values) = tracks.and_then(|t| t.due(time)) {
        for (entry, value) in values {
            model.continue_real(entry, value, cx)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::Causality;

    static ENTRY: Entry = Entry::real(
        5,
        0,
        0,
        Causality::Input,
        Variability::Continuous,
        None,
        None,
    );

    fn track() -> Track {
        Track {
            entry: &ENTRY,
            points: [(0.0, 0.0); KEPT],
            len: 1,
            moving: false,
            spacing: 0.0,
        }
    }

    #[test]
    fn a_line_is_reproduced_between_and_beyond_its_values() {
        let mut t = track();
        let u = |t: f64| 2.0 - 3.0 * t;
        for time in [0.3, 0.1, 0.2, 0.5, 0.4] {
            t.add(time, u(time));
        }
        assert_eq!(t.len, KEPT);
        for time in [0.15, 0.25, 0.45, 0.5, 0.7, 0.0] {
            assert!((t.at(time) - u(time)).abs() < 1e-15, "{time}");
        }
        // the value set at a time is returned exactly
        assert_eq!(t.at(0.4), u(0.4));
    }

    #[test]
    fn a_kink_is_interpolated_around_and_a_jump_restarts() {
        let mut t = track();
        t.restart(0.0, 0.0);
        for (time, value) in [(0.1, 1.0), (0.2, 2.0), (0.3, 1.0)] {
            t.add(time, value);
        }
        assert!((t.at(0.25) - 1.5).abs() < 1e-15);
        assert!((t.at(0.35) - 0.5).abs() < 1e-15);
        t.add(0.3, 7.0); // another value at the same time: a jump
        assert_eq!((t.len, t.at(0.9)), (1, 7.0));
        assert!(!t.moving);
    }

    /// fmpy after an input event from 0 to 0.8 at 0.2 s (achilles/tests/model_exchange.rs
    /// replays its calls): the new value in Event Mode, then in its root function
    /// the old one at 0.2 and the new one at 0.2 + 8.6e-11 s (CVODE's first step),
    /// or 1.3e-14 s later (its root location). A line through them reached
    /// u = 8 at the next evaluation, 10 steps of 8.6e-11 s on.
    #[test]
    fn two_values_within_rounding_of_one_instant_are_a_jump() {
        let mut t = track();
        for k in 0..=4 {
            t.add(0.196 + 1e-3 * f64::from(k), 0.0); // CVODE's steps before it
        }
        t.restart(0.2, 0.8);
        t.add(0.2, 0.0);
        t.add(0.2 + 8.6e-11, 0.8);
        assert_eq!((t.len, t.moving), (1, false));
        assert_eq!(t.at(0.2 + 8.6e-10), 0.8);
        // within rounding of the time's magnitude, with no spacing known yet
        let mut t = track();
        t.restart(0.6, 0.0);
        t.add(0.6 + 1.3e-14, 0.8);
        assert_eq!((t.len, t.at(0.61)), (1, 0.8));
        // a gap above both is a slope, as before
        t.add(0.6 + 1e-9, 0.9);
        assert_eq!(t.len, 2);
        assert!((t.at(0.6 + 0.5e-9) - 0.85).abs() < 1e-6);
    }

    #[test]
    fn a_continuation_stays_within_its_bound_beyond_the_values_kept() {
        let mut t = track();
        t.restart(0.2, 0.0);
        t.add(0.2 + 1e-6, 0.8); // a steep line: 8e5 per second
                                // between them unchanged
        assert!((t.at(0.2 + 0.25e-6) - 0.2).abs() < 1e-9);
        // of 2 values, beyond them on the line up to 0.8 + 0.4, before them
        // down to -0.4
        assert!((t.at(0.2 + 1.25e-6) - 1.0).abs() < 1e-9);
        assert!((t.at(0.3) - 1.2).abs() < 1e-15);
        assert!((t.at(0.1) + 0.4).abs() < 1e-15);
        // of 4 values, 4 times their range (0.8) beyond it, on the last two's line
        for (time, value) in [(0.3, 0.4), (0.4, 0.0)] {
            t.add(time, value);
        }
        assert!((t.at(1.0) + 2.4).abs() < 1e-12);
        assert!((t.at(2.0) + 3.2).abs() < 1e-15);
    }
}
