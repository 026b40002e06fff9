//! A delayed proportional–derivative controller of a muscle's active force:
//! the delayed PD model of human standing balance (Peterka 2002, J
//! Neurophysiol 88:1097), in which the nervous system commands a corrective
//! effort from the body's sway angle and rate as they were a transport delay
//! τ_d earlier. Plain SI, no FMI: the `balance-controller` crate binds it to
//! its variable table.
//!
//! F(t) = clamp(F_bias + k_p·(θ(t − τ_d) − θ_ref) + k_d·ω(t − τ_d), F_min, F_max)
//!
//! The delayed inputs come from a [`DelayLine`], which records the inputs at
//! the instants a master hands them over and holds the past as a chain of
//! ramps. Before the first instant recorded, the inputs are taken constant at
//! their values there (a constant pre-history).

use crate::muscle_tendon::ParameterError;
use std::collections::VecDeque;

/// Two instants closer than this, relative to max(1 s, |t|), are one instant:
/// t1 + τ_d computed by the master and t − τ_d computed here differ by a few
/// rounding errors, and a step of the input at t1 must reach the output at
/// exactly t1 + τ_d on the master's grid. Continuous inputs are unaffected
/// (their ramps are evaluated where they are, on either side).
pub const SAME_INSTANT: f64 = 1e-12;

/// Upper bound of the samples reserved up front (40 bytes each); a line that
/// needs more (a long delay over tiny steps) grows once to what it needs.
const MAX_RESERVED: usize = 1 << 16;

fn tolerance(t: f64) -> f64 {
    SAME_INSTANT * t.abs().max(1.0)
}

/// The controller's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdLaw {
    /// k_p, N/rad: positive, a forward lean (θ > θ_ref) asks for more force.
    pub kp: f64,
    /// k_d, N.s/rad.
    pub kd: f64,
    /// τ_d, s (≥ 0; 0 is a pure PD controller, direct feedthrough).
    pub delay: f64,
    /// θ_ref, rad.
    pub angle_reference: f64,
    /// F_bias, N: the force at θ = θ_ref, ω = 0.
    pub force_bias: f64,
    /// F_min, N (0: a muscle only pulls).
    pub force_min: f64,
    /// F_max, N (> F_min).
    pub force_max: f64,
}

/// The controller's inputs at one instant: the controlled angle and its rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Feedback {
    /// θ, rad.
    pub angle: f64,
    /// ω, rad/s.
    pub omega: f64,
}

impl Feedback {
    fn to_array(self) -> [f64; 2] {
        [self.angle, self.omega]
    }

    fn from_array([angle, omega]: [f64; 2]) -> Self {
        Self { angle, omega }
    }
}

impl PdLaw {
    /// The force commanded for (already delayed) inputs, N. A NaN input gives
    /// NaN (never a limit).
    #[inline]
    pub fn force(&self, at: Feedback) -> f64 {
        let f = self.force_bias + self.kp * (at.angle - self.angle_reference) + self.kd * at.omega;
        // (not f64::clamp, which panics on bad limits)
        if f < self.force_min {
            self.force_min
        } else if f > self.force_max {
            self.force_max
        } else {
            f
        }
    }

    /// Checks what a controller must be: finite values, τ_d ≥ 0 and
    /// F_max > F_min. The error names the parameter as the FMU's table does.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let checks: [(&'static str, f64, bool, &'static str); 7] = [
            ("kp", self.kp, self.kp.is_finite(), "finite"),
            ("kd", self.kd, self.kd.is_finite(), "finite"),
            (
                "delay",
                self.delay,
                self.delay >= 0.0 && self.delay.is_finite(),
                "finite and >= 0 s",
            ),
            (
                "angle.reference",
                self.angle_reference,
                self.angle_reference.is_finite(),
                "finite",
            ),
            (
                "force.bias",
                self.force_bias,
                self.force_bias.is_finite(),
                "finite",
            ),
            (
                "force.min",
                self.force_min,
                self.force_min.is_finite(),
                "finite",
            ),
            (
                "force.max",
                self.force_max,
                self.force_max.is_finite() && self.force_max > self.force_min,
                "finite and > force.min (to raise force.min above force.max, set force.max first)",
            ),
        ];
        for (parameter, value, ok, requirement) in checks {
            if !ok {
                return Err(ParameterError {
                    parameter,
                    value,
                    requirement,
                });
            }
        }
        Ok(())
    }
}

/// One recorded instant: from `time` on, the input is `value + rate·(s − time)`
/// until the next sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    pub time: f64,
    pub value: [f64; N],
    pub rate: [f64; N],
}

impl<const N: usize> Sample<N> {
    fn at(&self, s: f64) -> [f64; N] {
        let mut u = self.value;
        for (u, r) in u.iter_mut().zip(self.rate) {
            *u += r * (s - self.time);
        }
        u
    }
}

/// How the line goes on between and after its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Between {
    /// Each sample's own ramp (Co-Simulation: the value and first derivative
    /// the master announced for the step that starts there; a held input has
    /// rate 0). Exact for whatever the master announced, steps included.
    Ramps,
    /// Straight lines between the samples' values (Model Exchange: the inputs
    /// at the integrator's accepted steps), and from the last one to the
    /// present value. As fine as the integrator's steps.
    Chords,
}

/// The past of N inputs: the instants recorded, oldest first, and the rule
/// between them. It keeps only what a delay still needs ([`DelayLine::forget_before`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DelayLine<const N: usize> {
    samples: VecDeque<Sample<N>>,
    between: Between,
}

impl<const N: usize> DelayLine<N> {
    pub fn new(between: Between) -> Self {
        Self {
            samples: VecDeque::new(),
            between,
        }
    }

    pub fn between(&self) -> Between {
        self.between
    }

    /// The samples kept, oldest first.
    pub fn samples(&self) -> impl ExactSizeIterator<Item = &Sample<N>> + '_ {
        self.samples.iter()
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Room for `n` samples in all, so that recording allocates nothing more
    /// while the line holds no more than that (capped at 65536 samples).
    pub fn reserve_total(&mut self, n: usize) {
        let n = n.min(MAX_RESERVED);
        self.samples.reserve(n.saturating_sub(self.samples.len()));
    }

    /// The line from `samples` (oldest first, times never decreasing), or why not.
    pub fn from_samples(between: Between, samples: Vec<Sample<N>>) -> Result<Self, String> {
        let finite = |s: &Sample<N>| {
            s.time.is_finite()
                && s.value.iter().all(|v| v.is_finite())
                && s.rate.iter().all(|r| r.is_finite())
        };
        if let Some(bad) = samples.iter().find(|s| !finite(s)) {
            return Err(format!(
                "a delay-line sample at t = {} is not finite",
                bad.time
            ));
        }
        if samples.windows(2).any(|w| w[1].time < w[0].time) {
            return Err("the delay line's times are not in order".into());
        }
        Ok(Self {
            samples: samples.into(),
            between,
        })
    }

    /// Records the inputs from `time` on. [`Between::Ramps`]: `value` and
    /// `rate` start the ramp until the next sample; a sample at the time of
    /// the last one replaces it (the newer announcement). [`Between::Chords`]:
    /// the previous sample's ramp becomes the straight line to `value` (`rate`
    /// is not used); a second value at the same time is a jump, kept as a
    /// second sample there (the line's left and right limits). A time before
    /// the last sample's is taken as the last sample's.
    pub fn record(&mut self, time: f64, value: [f64; N], rate: [f64; N]) {
        let Some(last) = self.samples.back_mut() else {
            let rate = match self.between {
                Between::Ramps => rate,
                Between::Chords => [0.0; N],
            };
            self.samples.push_back(Sample { time, value, rate });
            return;
        };
        let time = time.max(last.time);
        match self.between {
            Between::Ramps => {
                let sample = Sample { time, value, rate };
                if time == last.time {
                    *last = sample;
                } else {
                    self.samples.push_back(sample);
                }
            }
            Between::Chords => {
                if time == last.time {
                    if value == last.value {
                        return;
                    }
                    let n = self.samples.len();
                    // a jump's left limit stays; of several right limits the last counts
                    if n >= 2 && self.samples[n - 2].time == time {
                        self.samples[n - 1].value = value;
                        return;
                    }
                } else {
                    let dt = time - last.time;
                    for ((r, new), old) in last.rate.iter_mut().zip(value).zip(last.value) {
                        *r = (new - old) / dt;
                    }
                }
                self.samples.push_back(Sample {
                    time,
                    value,
                    rate: [0.0; N],
                });
            }
        }
    }

    /// The inputs at `s`, given their present `value` at `now` (not before
    /// any sample): at `now` and after it, `value`; before the first sample,
    /// the first sample's value (constant pre-history); else the sample at or
    /// before `s` continued as [`Between`] says — after the last sample along
    /// its ramp ([`Between::Ramps`]) or along the line to `value` at `now`
    /// ([`Between::Chords`]). With no sample, `value`.
    pub fn at(&self, s: f64, now: f64, value: [f64; N]) -> [f64; N] {
        let tol = tolerance(now);
        if s >= now - tol {
            return value;
        }
        let (Some(first), Some(last)) = (self.samples.front(), self.samples.back()) else {
            return value;
        };
        if s < first.time - tol {
            return first.value;
        }
        // the last sample at or (within the tolerance) before s
        let k = self.samples.partition_point(|p| p.time <= s + tol) - 1;
        let sample = &self.samples[k];
        if k + 1 == self.samples.len() && self.between == Between::Chords && now > last.time {
            let w = (s - last.time) / (now - last.time);
            let mut u = last.value;
            for (u, v) in u.iter_mut().zip(value) {
                *u += (v - *u) * w;
            }
            return u;
        }
        sample.at(s)
    }

    /// Drops the samples no time from `s` on needs: all but the last one at
    /// or before `s`.
    pub fn forget_before(&mut self, s: f64) {
        let tol = tolerance(s);
        while self.samples.len() >= 2 && self.samples[1].time < s - tol {
            self.samples.pop_front();
        }
    }
}

/// The controller with its delay line.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayedPd {
    pub law: PdLaw,
    line: DelayLine<2>,
}

impl DelayedPd {
    pub fn new(law: PdLaw, between: Between) -> Self {
        Self {
            law,
            line: DelayLine::new(between),
        }
    }

    pub fn line(&self) -> &DelayLine<2> {
        &self.line
    }

    /// Replaces the delay line (a restored state).
    pub fn set_line(&mut self, line: DelayLine<2>) {
        self.line = line;
    }

    /// Reserves the samples a delay needs at communication steps of `h`
    /// seconds (τ_d/h, and the two around it), so that stepping at that size
    /// or larger allocates nothing.
    pub fn reserve_for_step(&mut self, h: f64) {
        let per_delay = self.law.delay / h;
        let n = if per_delay.is_finite() && per_delay < MAX_RESERVED as f64 {
            per_delay.ceil() as usize + 3
        } else {
            MAX_RESERVED
        };
        self.line.reserve_total(n);
    }

    /// Records the inputs at `time` (and, [`Between::Ramps`], their rates
    /// from there on), and forgets what no output from `time` on needs.
    pub fn record(&mut self, time: f64, input: Feedback, rate: Feedback) {
        self.line.record(time, input.to_array(), rate.to_array());
        self.line.forget_before(time - self.law.delay);
    }

    /// The inputs the law sees at `now`: those of `now − τ_d`, given the
    /// present ones (see [`DelayLine::at`]).
    pub fn delayed(&self, now: f64, present: Feedback) -> Feedback {
        Feedback::from_array(self.line.at(now - self.law.delay, now, present.to_array()))
    }

    /// The force commanded at `now`, N.
    pub fn force(&self, now: f64, present: Feedback) -> f64 {
        self.law.force(self.delayed(now, present))
    }

    /// The first time after `now` at which a jump recorded in the inputs
    /// reaches the output (t_jump + τ_d), if any: a time event for Model
    /// Exchange, so that a solver stops exactly there.
    pub fn next_jump_output(&self, now: f64) -> Option<f64> {
        let tol = tolerance(now);
        let mut previous: Option<&Sample<2>> = None;
        for s in self.line.samples() {
            if let Some(p) = previous {
                let at = s.time + self.law.delay;
                if s.time == p.time && s.value != p.value && at > now + tol {
                    return Some(at);
                }
            }
            previous = Some(s);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(delay: f64) -> PdLaw {
        PdLaw {
            kp: 16000.0,
            kd: 4000.0,
            delay,
            angle_reference: 0.0,
            force_bias: 0.0,
            force_min: 0.0,
            force_max: 1e5,
        }
    }

    fn at(angle: f64, omega: f64) -> Feedback {
        Feedback { angle, omega }
    }

    #[test]
    fn the_law_is_pd_clamped() {
        let l = PdLaw {
            force_bias: 100.0,
            angle_reference: 0.01,
            ..law(0.1)
        };
        assert_eq!(l.force(at(0.02, 0.001)), 100.0 + 160.0 + 4.0);
        assert_eq!(l.force(at(-1.0, 0.0)), 0.0);
        assert_eq!(l.force(at(10.0, 0.0)), 1e5);
        assert!(l.force(at(f64::NAN, 0.0)).is_nan());
    }

    #[test]
    fn validation_names_the_parameter() {
        let bad = |l: PdLaw| l.validate().unwrap_err().parameter;
        assert_eq!(bad(law(-1e-3)), "delay");
        assert_eq!(
            bad(PdLaw {
                kp: f64::NAN,
                ..law(0.1)
            }),
            "kp"
        );
        assert_eq!(
            bad(PdLaw {
                force_max: 0.0,
                ..law(0.1)
            }),
            "force.max"
        );
        law(0.0).validate().expect("a pure PD controller");
    }

    /// Ramps: a held step at 0.5 reaches s = 0.5 and not before; a ramp is
    /// continued within and after its step; before the first sample the
    /// first value holds.
    #[test]
    fn ramps_give_what_was_announced() {
        let mut line = DelayLine::<1>::new(Between::Ramps);
        line.record(0.0, [1.0], [0.0]);
        line.record(0.5, [2.0], [0.0]);
        line.record(0.6, [2.0], [10.0]);
        let now = 0.7;
        let v = |s: f64| line.at(s, now, [-7.0])[0];
        assert_eq!(v(-1.0), 1.0);
        assert_eq!(v(0.49), 1.0);
        assert_eq!(v(0.6 - 0.1), 2.0);
        assert_eq!(v(0.55), 2.0);
        assert!((v(0.65) - 2.5).abs() < 1e-15);
        assert_eq!(v(now), -7.0);
        line.forget_before(0.55);
        assert_eq!(line.len(), 2);
        assert_eq!(line.at(0.55, now, [-7.0]), [2.0]);
    }

    /// Chords: straight lines between samples and to the present; a jump
    /// keeps its left and right limits.
    #[test]
    fn chords_join_the_points() {
        let mut line = DelayLine::<1>::new(Between::Chords);
        line.record(0.0, [0.0], [99.0]);
        line.record(1.0, [1.0], [0.0]);
        line.record(1.0, [5.0], [0.0]);
        line.record(1.0, [6.0], [0.0]);
        line.record(2.0, [8.0], [0.0]);
        assert_eq!(line.len(), 4);
        let v = |s: f64| line.at(s, 3.0, [10.0])[0];
        assert_eq!(v(0.25), 0.25);
        assert_eq!(v(1.0), 6.0);
        assert_eq!(v(1.5), 7.0);
        assert_eq!(v(2.5), 9.0);
    }

    #[test]
    fn the_line_keeps_one_delay_of_samples() {
        let mut pd = DelayedPd::new(law(0.1), Between::Ramps);
        pd.reserve_for_step(1e-3);
        let capacity = pd.line.samples.capacity();
        for k in 0..10_000 {
            pd.record(f64::from(k) * 1e-3, at(0.0, 0.0), at(0.0, 0.0));
        }
        assert!(pd.line.len() <= 103, "{}", pd.line.len());
        assert_eq!(pd.line.samples.capacity(), capacity);
    }

    #[test]
    fn jumps_become_time_events() {
        let mut pd = DelayedPd::new(law(0.1), Between::Chords);
        pd.record(0.0, at(0.0, 0.0), at(0.0, 0.0));
        pd.record(0.3, at(0.0, 0.0), at(0.0, 0.0));
        pd.record(0.3, at(0.1, 0.0), at(0.0, 0.0));
        assert_eq!(pd.next_jump_output(0.3), Some(0.3 + 0.1));
        assert_eq!(pd.next_jump_output(0.4), None);
    }
}
