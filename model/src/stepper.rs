//! Advancing the muscle–tendon unit over one communication step with inputs
//! held or ramped (first-order hold), `docs/model.md` §3 modes 1 and 2.
//!
//! The result at the end of a step does not depend on how the interval was cut
//! into communication steps: the linear cases are integrated exactly, the
//! non-linear ones to a tolerance far below the tests' 1e-9.
//!
//! The activation a (the second state, [`super::activation`]) is integrated
//! exactly in every step. When it drives the contractile force
//! (F_CE = F_max·a, [`ActiveForce::Activation`]), F_CE over a step is a sum
//! of pieces q0 + q1·s + c·e^(−s/τ): the force drive stays linear in x2 and
//! is integrated exactly piece by piece (the e^(−s/τ) term through
//! [`integrate::exponential_forcing`]); the length drive, whose tendon may go
//! slack inside a piece, takes the adaptive method on each piece.
//!
//! OpenSim's form of the activation dynamics ([`Form::OpenSim`]) has no
//! exact step: the adaptive method integrates a alone when F_CE is the
//! input's (x2 then steps as above), and (x2, a) as one system when
//! F_CE = F_max·a, to the same tolerance, so that the result does not depend
//! on how an interval is cut into steps either.

use super::activation::{clamp_cuts, ActivationDynamics, Form, Piece, Trajectory};
use super::integrate::{self, Exponential, IntegrationFailure, Tolerance};
use super::muscle_tendon::{MuscleTendon, Outputs};
use super::names;
use super::ramp::Ramp;
use super::tendon::TendonExponent;
use std::fmt;

/// What drives the unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// The tendon force F_AT is imposed (§3 mode 1).
    Force,
    /// The MTU displacement x1 is imposed (§3 mode 2).
    Length,
}

/// The unit's inputs over one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepperInputs {
    /// Tendon force F_AT, N (force drive).
    pub tendon_force: Ramp,
    /// MTU displacement x1, m (length drive).
    pub mtu_displacement: Ramp,
    /// Contractile-element force F_CE, N ([`ActiveForce::Input`]).
    pub active_force: Ramp,
    /// Neural excitation u, 1 (clamped to [0, 1]): drives the activation.
    pub excitation: Ramp,
}

/// Where the contractile force F_CE comes from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ActiveForce {
    /// The input [`StepperInputs::active_force`] (the activation is still
    /// integrated, and reported, but moves nothing).
    #[default]
    Input,
    /// F_CE = F_max·a (`docs/model.md` §3), with F_max in N.
    Activation { max_force: f64 },
}

/// Why a step could not be completed; the state is left as it was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepError {
    /// An input is NaN or infinite.
    NonFiniteInput { input: &'static str, value: f64 },
    /// The integration produced a NaN or infinite value.
    NonFinite { time_in_step: f64 },
    /// The adaptive method needed more than its budget of internal steps.
    TooManySteps { time_in_step: f64, steps: usize },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::NonFiniteInput { input, value } => {
                write!(f, "input {input} is {value}; the step was not taken")
            }
            StepError::NonFinite { time_in_step } => write!(
                f,
                "the muscle state became non-finite {time_in_step} s into the step"
            ),
            StepError::TooManySteps {
                time_in_step,
                steps,
            } => write!(
                f,
                "the adaptive integrator gave up after {steps} internal steps, \
                 {time_in_step} s into the step (the problem is too stiff for it)"
            ),
        }
    }
}

/// Tolerances of the adaptive method (x2 is of the order of millimetres, so
/// atol = 1e-15 m is far below anything measurable).
const TOLERANCE: Tolerance = Tolerance {
    rtol: 1e-12,
    atol: 1e-15,
};

/// Internal-step budget of one communication step.
const MAX_INTERNAL_STEPS: usize = 1_000_000;

/// The continuous state of the unit and how to advance it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stepper {
    pub unit: MuscleTendon,
    pub drive: Drive,
    /// Muscle elongation x2, m: the one continuous state.
    pub x2: f64,
    /// Muscle activation a, 1: the second continuous state (at rest:
    /// [`ActivationDynamics::rest_activation`]).
    pub activation: f64,
    /// How the activation follows the excitation.
    pub dynamics: ActivationDynamics,
    /// Where F_CE comes from.
    pub active_force: ActiveForce,
    /// Last step size chosen by the adaptive method, s (0 = none yet).
    pub step_hint: f64,
    /// Coefficients of the last exact step, reused while λ and h stay the same
    /// (they are a pure function of both, so results do not depend on it).
    exponential: Exponential,
}

impl Stepper {
    /// A unit at rest: x1(0) = x2(0) = 0 (Eqn 4.12), a(0) = 0; F_CE from
    /// the input, OpenSim's default time constants.
    pub fn new(unit: MuscleTendon, drive: Drive) -> Self {
        Self {
            unit,
            drive,
            x2: 0.0,
            activation: 0.0,
            dynamics: ActivationDynamics::default(),
            active_force: ActiveForce::Input,
            step_hint: 0.0,
            exponential: Exponential::new(0.0, 0.0),
        }
    }

    /// F_CE now, N: the input's, or F_max·a.
    #[inline]
    pub fn contractile_force(&self, inputs: &StepperInputs) -> f64 {
        match self.active_force {
            ActiveForce::Input => inputs.active_force.value,
            ActiveForce::Activation { max_force } => max_force * self.activation,
        }
    }

    /// da/dt for the present excitation and activation, 1/s.
    #[inline]
    pub fn activation_rate(&self, inputs: &StepperInputs) -> f64 {
        self.dynamics
            .derivative(inputs.excitation.value, self.activation)
    }

    /// The outputs for the inputs' present values.
    pub fn outputs(&self, inputs: &StepperInputs) -> Outputs {
        let active_force = self.contractile_force(inputs);
        match self.drive {
            Drive::Force => {
                self.unit
                    .outputs_force_driven(self.x2, inputs.tendon_force.value, active_force)
            }
            Drive::Length => self.unit.outputs_length_driven(
                inputs.mtu_displacement.value,
                self.x2,
                active_force,
            ),
        }
    }

    /// Tendon strain for the inputs' present values (a cheap part of [`Self::outputs`]).
    pub fn tendon_strain(&self, inputs: &StepperInputs) -> f64 {
        let tendon = &self.unit.tendon;
        let elongation = match self.drive {
            Drive::Force => tendon.elongation(inputs.tendon_force.value),
            Drive::Length => inputs.mtu_displacement.value - self.x2,
        };
        tendon.strain(elongation)
    }

    /// Advances the state by h seconds. On error the state is unchanged.
    #[inline]
    pub fn step(&mut self, inputs: &StepperInputs, h: f64) -> Result<(), StepError> {
        // The default path: F_CE from the input and the activation at rest (a = u,
        // held; a finite u, since a is), so the activation stays and the step is
        // the unit's alone, as cheap as before there was an activation.
        let u = inputs.excitation;
        // (compared as bits, in one branch: −0.0 or a NaN just takes the general path)
        let moving = u.rate.to_bits() | (u.value.to_bits() ^ self.activation.to_bits());
        if moving == 0 && self.active_force == ActiveForce::Input {
            let driving = match self.drive {
                Drive::Force => (names::TENDON_FORCE_IN, inputs.tendon_force),
                Drive::Length => (names::MTU_LENGTH_CHANGE, inputs.mtu_displacement),
            };
            check_finite([(names::MUSCLE_ACTIVE_FORCE, inputs.active_force), driving])?;
            let x2 = match self.drive {
                Drive::Force => self.force_driven(inputs, h),
                Drive::Length => self.length_driven(inputs, h)?,
            };
            if !x2.is_finite() {
                return Err(StepError::NonFinite { time_in_step: h });
            }
            self.x2 = x2;
            return Ok(());
        }
        self.step_activated(inputs, h)
    }

    /// A step in which the activation moves or drives F_CE.
    #[inline(never)]
    fn step_activated(&mut self, inputs: &StepperInputs, h: f64) -> Result<(), StepError> {
        let driving = match self.drive {
            Drive::Force => (names::TENDON_FORCE_IN, inputs.tendon_force),
            Drive::Length => (names::MTU_LENGTH_CHANGE, inputs.mtu_displacement),
        };
        check_finite([(names::MUSCLE_ACTIVE_FORCE, inputs.active_force), driving])?;
        let u = inputs.excitation;
        for value in [u.value, u.rate] {
            if !value.is_finite() {
                return Err(StepError::NonFiniteInput {
                    input: names::MUSCLE_EXCITATION,
                    value,
                });
            }
        }
        if let Form::OpenSim { .. } = self.dynamics.form {
            return self.step_scaled(inputs, h);
        }
        let a = self.dynamics.trajectory(self.activation, u, h);
        let x2 = match (self.active_force, self.drive) {
            (ActiveForce::Input, Drive::Force) => self.force_driven(inputs, h),
            (ActiveForce::Input, Drive::Length) => self.length_driven(inputs, h)?,
            (ActiveForce::Activation { max_force }, Drive::Force) => {
                self.force_driven_activated(inputs, &a, max_force)
            }
            (ActiveForce::Activation { max_force }, Drive::Length) => {
                self.length_driven_activated(inputs, &a, max_force)?
            }
        };
        if !(x2.is_finite() && a.end.is_finite()) {
            return Err(StepError::NonFinite { time_in_step: h });
        }
        self.x2 = x2;
        self.activation = a.end;
        Ok(())
    }

    /// A step of the openSim form: the activation by the adaptive method,
    /// alone when F_CE is the input's, with x2 as one system when
    /// F_CE = F_max·a. On error the state is unchanged.
    #[inline(never)]
    fn step_scaled(&mut self, inputs: &StepperInputs, h: f64) -> Result<(), StepError> {
        let (x2, a) = match self.active_force {
            ActiveForce::Input => {
                let x2 = match self.drive {
                    Drive::Force => self.force_driven(inputs, h),
                    Drive::Length => self.length_driven(inputs, h)?,
                };
                (x2, self.scaled_activation(inputs.excitation, h)?)
            }
            ActiveForce::Activation { max_force } => self.scaled_system(inputs, h, max_force)?,
        };
        if !(x2.is_finite() && a.is_finite()) {
            return Err(StepError::NonFinite { time_in_step: h });
        }
        self.x2 = x2;
        self.activation = a;
        Ok(())
    }

    /// A first trial step for the activation: a hundredth of its shortest
    /// time constant (τ_act/2 or τ_deact/2, at a = 0).
    fn activation_step_guess(&self) -> f64 {
        let d = &self.dynamics;
        5e-3 * d.activation_time.min(d.deactivation_time)
    }

    /// a(h) of the openSim form when nothing else depends on it: Dormand–Prince
    /// between the points where the clamped excitation has a kink
    /// ([`clamp_cuts`]). Held at its target (a muscle at rest, u ≤ a_min = a),
    /// it stays without an integration.
    fn scaled_activation(&self, u: Ramp, h: f64) -> Result<f64, StepError> {
        let dynamics = self.dynamics;
        if u.rate == 0.0 && dynamics.derivative(u.value, self.activation) == 0.0 {
            return Ok(self.activation);
        }
        let (cuts, n) = clamp_cuts(u, h, dynamics.bounds());
        let first = self.activation_step_guess();
        let mut a = self.activation;
        for w in cuts[..=n].windows(2) {
            let (s0, s1) = (w[0], w[1]);
            if s1 <= s0 {
                continue;
            }
            let rhs = |s: f64, a: f64| dynamics.derivative(u.at(s0 + s), a);
            a = integrate::dormand_prince(rhs, a, s1 - s0, first, TOLERANCE, MAX_INTERNAL_STEPS)
                .map_err(|e| step_error(e, s0))?
                .x;
        }
        Ok(a)
    }

    /// (x2, a)(h) of the openSim form with F_CE = F_max·a, in either drive:
    /// Dormand–Prince on the system between the points where the clamped
    /// excitation or (force drive) the clamped tendon force has a kink, so
    /// that it sees a smooth right-hand side there. (Where u crosses a, and
    /// where a length-driven tendon goes slack, its error control shortens
    /// the steps.)
    fn scaled_system(
        &mut self,
        inputs: &StepperInputs,
        h: f64,
        max_force: f64,
    ) -> Result<(f64, f64), StepError> {
        let (unit, dynamics, drive) = (self.unit, self.dynamics, self.drive);
        let (u, f, x1) = (
            inputs.excitation,
            inputs.tendon_force,
            inputs.mtu_displacement,
        );
        let (cuts, n) = clamp_cuts(u, h, dynamics.bounds());
        let mut points = [h; 5];
        points[..=n].copy_from_slice(&cuts[..=n]);
        let mut len = n + 1;
        if drive == Drive::Force && f.rate != 0.0 {
            let crossing = -f.value / f.rate;
            if crossing > 0.0 && crossing < h {
                points[len] = crossing;
                len += 1;
                // (in place and without allocating: this runs in fmi2DoStep)
                points[..len].sort_unstable_by(f64::total_cmp);
            }
        }
        let mut x = [self.x2, self.activation];
        for w in points[..len].windows(2) {
            let (s0, s1) = (w[0], w[1]);
            if s1 <= s0 {
                continue;
            }
            let rhs = |s: f64, x: &[f64; 2]| {
                let t = s0 + s;
                let active_force = max_force * x[1];
                let velocity = match drive {
                    Drive::Force => {
                        unit.muscle_velocity_force_driven(x[0], f.at(t).max(0.0), active_force)
                    }
                    Drive::Length => {
                        unit.muscle_velocity_length_driven(x1.at(t), x[0], active_force)
                    }
                };
                [velocity, dynamics.derivative(u.at(t), x[1])]
            };
            let first = if self.step_hint > 0.0 {
                self.step_hint
            } else {
                self.initial_step_guess(x1.at(s0))
                    .min(self.activation_step_guess())
            };
            let result = integrate::dormand_prince_system(
                rhs,
                x,
                s1 - s0,
                first,
                TOLERANCE,
                MAX_INTERNAL_STEPS,
            )
            .map_err(|e| step_error(e, s0))?;
            self.step_hint = result.next_step;
            x = result.x;
        }
        Ok((x[0], x[1]))
    }

    /// Force drive with F_CE = F_max·a(s): b·x2' = max(F_AT, 0) − F_max·a − k2·x2
    /// is still linear in x2. On each piece of the activation (split again
    /// where the tendon goes slack or taut) F_CE = F_max·(q0 + q1·σ + c·e^(−σ/τ)),
    /// so x2' = A0 + A1·σ + B·e^(−σ/τ) − λ·x2 with λ = k2/b, whose exact step is
    /// the affine one plus B·∫e^(−λ(L−σ))e^(−σ/τ)dσ.
    #[inline(never)]
    fn force_driven_activated(
        &self,
        inputs: &StepperInputs,
        activation: &Trajectory,
        max_force: f64,
    ) -> f64 {
        let m = self.unit.muscle;
        let lambda = m.k2 / m.b;
        let f = inputs.tendon_force;
        let crossing = if f.rate != 0.0 {
            -f.value / f.rate
        } else {
            -1.0
        };
        let piece = |x2: f64, p: &Piece, end: f64| {
            let length = end - p.start;
            let (f0, f1) = if f.at(0.5 * (p.start + end)) > 0.0 {
                (f.at(p.start), f.rate)
            } else {
                (0.0, 0.0)
            };
            let a0 = (f0 - max_force * p.q0) / m.b;
            let a1 = (f1 - max_force * p.q1) / m.b;
            let c = -max_force * p.c / m.b;
            Exponential::new(lambda, length).step(x2, a0, a1)
                + c * integrate::exponential_forcing(lambda, 1.0 / p.tau, length)
        };
        let mut x2 = self.x2;
        for p in activation.pieces() {
            if crossing > p.start && crossing < p.end {
                x2 = piece(x2, p, crossing);
                x2 = piece(x2, &p.from(crossing), p.end);
            } else {
                x2 = piece(x2, p, p.end);
            }
        }
        x2
    }

    /// Length drive with F_CE = F_max·a(s): the adaptive method on each piece
    /// of the activation (where a is smooth), with a(s) exact.
    #[inline(never)]
    fn length_driven_activated(
        &mut self,
        inputs: &StepperInputs,
        activation: &Trajectory,
        max_force: f64,
    ) -> Result<f64, StepError> {
        let unit = self.unit;
        let x1 = inputs.mtu_displacement;
        let mut x2 = self.x2;
        for p in activation.pieces() {
            let start = p.start;
            let rhs = |s: f64, x2: f64| {
                unit.muscle_velocity_length_driven(
                    x1.at(start + s),
                    x2,
                    max_force * p.at(start + s),
                )
            };
            let first = if self.step_hint > 0.0 {
                self.step_hint
            } else {
                self.initial_step_guess(x1.at(start))
            };
            let result = integrate::dormand_prince(
                rhs,
                x2,
                p.end - start,
                first,
                TOLERANCE,
                MAX_INTERNAL_STEPS,
            )
            .map_err(|e| step_error(e, start))?;
            self.step_hint = result.next_step;
            x2 = result.x;
        }
        Ok(x2)
    }

    /// Force drive: b·x2' = max(F_AT, 0) − F_CE − k2·x2 is linear in x2, so each
    /// piece on which the tendon is taut or slack is integrated exactly.
    // (always inlined: with a second caller, step_activated, LLVM stopped
    // inlining it into fmi2DoStep, which cost the linear step 27 instructions)
    #[inline(always)]
    fn force_driven(&mut self, inputs: &StepperInputs, h: f64) -> f64 {
        let m = self.unit.muscle;
        let lambda = m.k2 / m.b;
        let f = inputs.tendon_force;
        let c = inputs.active_force;
        // The piece [s0, s1] with the tendon force ramp clamped at zero.
        let piece = |x2: f64, s0: f64, s1: f64, exp: &Exponential| {
            let (f0, f1) = if f.at(0.5 * (s0 + s1)) > 0.0 {
                (f.at(s0), f.rate)
            } else {
                (0.0, 0.0)
            };
            exp.step(x2, (f0 - c.at(s0)) / m.b, (f1 - c.rate) / m.b)
        };
        let crossing = if f.rate != 0.0 {
            -f.value / f.rate
        } else {
            -1.0
        };
        if crossing > 0.0 && crossing < h {
            // The tendon goes slack or taut inside the step: split there.
            let first = Exponential::new(lambda, crossing);
            let second = Exponential::new(lambda, h - crossing);
            let x2 = piece(self.x2, 0.0, crossing, &first);
            piece(x2, crossing, h, &second)
        } else {
            let x2 = self.x2;
            piece(x2, 0.0, h, self.exponential.prepare(lambda, h))
        }
    }

    /// Length drive. With a linear tendon that stays taut the ODE is linear and
    /// integrated exactly; otherwise the adaptive method takes over.
    // Out of line: the adaptive method's large frame would otherwise be set up
    // on every step of the force drive too.
    #[inline(never)]
    fn length_driven(&mut self, inputs: &StepperInputs, h: f64) -> Result<f64, StepError> {
        if self.unit.tendon.alpha == TendonExponent::Linear {
            if let Some(x2) = self.linear_taut_step(inputs, h) {
                return Ok(x2);
            }
        }
        let unit = self.unit;
        let (x1, c) = (inputs.mtu_displacement, inputs.active_force);
        let rhs = |s: f64, x2: f64| unit.muscle_velocity_length_driven(x1.at(s), x2, c.at(s));
        let first = if self.step_hint > 0.0 {
            self.step_hint
        } else {
            self.initial_step_guess(x1.value)
        };
        let result =
            integrate::dormand_prince(rhs, self.x2, h, first, TOLERANCE, MAX_INTERNAL_STEPS)
                .map_err(|e| step_error(e, 0.0))?;
        self.step_hint = result.next_step;
        Ok(result.x)
    }

    /// A first trial step from the local time constant b/(k2 + dF/dδ).
    fn initial_step_guess(&self, x1: f64) -> f64 {
        let u = &self.unit;
        let stiffness = u.muscle.k2 + u.tendon.stiffness(x1 - self.x2).max(u.tendon.k1 * 1e-3);
        1e-2 * u.muscle.b / stiffness
    }

    /// The exact step of b·x2' = k1·(x1 − x2) − F_CE − k2·x2, valid only while
    /// the tendon stays taut (x1 − x2 ≥ 0) over the whole step.
    fn linear_taut_step(&mut self, inputs: &StepperInputs, h: f64) -> Option<f64> {
        let (m, k1) = (self.unit.muscle, self.unit.tendon.k1);
        let (x1, c) = (inputs.mtu_displacement, inputs.active_force);
        let lambda = (k1 + m.k2) / m.b;
        let a0 = (k1 * x1.value - c.value) / m.b;
        let a1 = (k1 * x1.rate - c.rate) / m.b;
        let x2_end = self.exponential.prepare(lambda, h).step(self.x2, a0, a1);
        // x2(s) = p0 + p1·s + C·e^(−λs); the tendon elongation δ(s) = x1(s) − x2(s)
        // is concave for C > 0 (its minimum is at an end) and convex for C < 0.
        let slack_tolerance = -1e-15 * (x1.value.abs() + self.x2.abs() + 1e-9);
        let taut = |delta: f64| delta >= slack_tolerance;
        if !taut(x1.value - self.x2) || !taut(x1.at(h) - x2_end) {
            return None;
        }
        let p1 = a1 / lambda;
        let p0 = (a0 - p1) / lambda;
        let amplitude = self.x2 - p0;
        if amplitude < 0.0 {
            // δ'(s) = (x1' − p1) + λ·C·e^(−λs) = 0 at e^(−λs) = (p1 − x1')/(λ·C).
            let ratio = (p1 - x1.rate) / (lambda * amplitude);
            if ratio > (-lambda * h).exp() && ratio < 1.0 {
                let s = -ratio.ln() / lambda;
                let x2_s = p0 + p1 * s + amplitude * ratio;
                if !taut(x1.at(s) - x2_s) {
                    return None;
                }
            }
        }
        Some(x2_end)
    }
}

/// The step error of an adaptive integration that began `start` s into the step.
fn step_error(e: IntegrationFailure, start: f64) -> StepError {
    match e {
        IntegrationFailure::NonFinite { s } => StepError::NonFinite {
            time_in_step: start + s,
        },
        IntegrationFailure::TooManySteps { s, steps } => StepError::TooManySteps {
            time_in_step: start + s,
            steps,
        },
    }
}

/// Checks that the ramps are finite. Their sum minus itself is 0 when all
/// four numbers are finite and NaN when one is NaN or ±inf (or the sum
/// overflows, which only numbers near f64::MAX can): one test on the path of
/// every step, and the culprit is looked for only when it fails. Always inlined:
/// the packaged library's build (cargo-zigbuild, glibc 2.17) otherwise kept it out
/// of line, a call on every linear step (perf/callgrind.sh, packaged figure).
#[allow(clippy::eq_op)]
#[inline(always)]
fn check_finite(ramps: [(&'static str, Ramp); 2]) -> Result<(), StepError> {
    let [(_, a), (_, b)] = ramps;
    let sum = (a.value + a.rate) + (b.value + b.rate);
    if sum - sum == 0.0 {
        return Ok(());
    }
    non_finite(ramps)
}

#[cold]
fn non_finite(ramps: [(&'static str, Ramp); 2]) -> Result<(), StepError> {
    for (input, ramp) in ramps {
        for value in [ramp.value, ramp.rate] {
            if !value.is_finite() {
                return Err(StepError::NonFiniteInput { input, value });
            }
        }
    }
    // finite, but summing beyond f64::MAX
    let (input, ramp) = ramps[0];
    Err(StepError::NonFiniteInput {
        input,
        value: ramp.value,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::muscle_tendon::Muscle;
    use crate::tendon::Tendon;

    /// The default unit of the FMU: b = 13.5 N·s/mm, k2 = 90 N/mm, k1 = 188 N/mm
    /// (the sampled run's tests take it too).
    pub(crate) const UNIT: MuscleTendon = MuscleTendon {
        muscle: Muscle {
            b: 13_500.0,
            k2: 90_000.0,
            rest_length: 0.25,
        },
        tendon: Tendon {
            k1: 188_000.0,
            alpha: TendonExponent::Linear,
            rest_length: 0.1717,
        },
    };
    const F_MAX: f64 = 4000.0;
    const TAU_ACT: f64 = 0.010;

    fn activated(drive: Drive) -> Stepper {
        let mut s = Stepper::new(UNIT, drive);
        s.active_force = ActiveForce::Activation { max_force: F_MAX };
        s
    }

    /// (x2, a) after `t` s of steps `h`, with the inputs `at(s)` ramped over each step.
    fn run(mut s: Stepper, inputs: impl Fn(f64) -> StepperInputs, t: f64, h: f64) -> (f64, f64) {
        let n = (t / h).round() as usize;
        for k in 0..n {
            s.step(&inputs(k as f64 * h), h).expect("step");
        }
        (s.x2, s.activation)
    }

    #[test]
    fn force_drive_with_an_excitation_step_is_exact() {
        // b·x2' = F − F_max·(1 − e^(−μt)) − k2·x2, x2(0) = 0, μ = 1/τ_act, λ = k2/b:
        // x2 = (F − F_max)/k2·(1 − e^(−λt)) + F_max/b·(e^(−μt) − e^(−λt))/(λ − μ)
        let force = 1500.0;
        let (b, k2) = (UNIT.muscle.b, UNIT.muscle.k2);
        let (lambda, mu) = (k2 / b, 1.0 / TAU_ACT);
        let inputs = |_: f64| StepperInputs {
            tendon_force: Ramp::held(force),
            excitation: Ramp::held(1.0),
            ..StepperInputs::default()
        };
        for t in [0.05, 0.2, 1.0] {
            let exact = (force - F_MAX) / k2 * (1.0 - (-lambda * t).exp())
                + F_MAX / b * ((-mu * t).exp() - (-lambda * t).exp()) / (lambda - mu);
            for h in [1e-4, 1e-3, 0.05] {
                let (x2, a) = run(activated(Drive::Force), inputs, t, h);
                assert!(
                    (x2 - exact).abs() < 1e-12 * exact.abs(),
                    "t {t}, h {h}: {x2} vs {exact}"
                );
                assert!(
                    (a - (1.0 - (-mu * t).exp())).abs() < 1e-14,
                    "t {t}, h {h}: a = {a}"
                );
            }
        }
    }

    #[test]
    fn isometric_length_drive_with_an_excitation_step_is_exact() {
        // x1 = 0: b·x2' = −(k1 + k2)·x2 − F_max·(1 − e^(−μt)); F_AT = −k1·x2 =
        // F_max·k1/(k1 + k2)·(1 − (λ·e^(−μt) − μ·e^(−λt))/(λ − μ)), λ = (k1 + k2)/b
        let (b, k1, k2) = (UNIT.muscle.b, UNIT.tendon.k1, UNIT.muscle.k2);
        let (lambda, mu) = ((k1 + k2) / b, 1.0 / TAU_ACT);
        let inputs = |_: f64| StepperInputs {
            excitation: Ramp::held(1.0),
            ..StepperInputs::default()
        };
        for t in [0.01, 0.05, 0.3] {
            let exact = F_MAX * k1 / (k1 + k2)
                * (1.0 - (lambda * (-mu * t).exp() - mu * (-lambda * t).exp()) / (lambda - mu));
            for h in [1e-4, 1e-3, 0.01] {
                let (x2, _) = run(activated(Drive::Length), inputs, t, h);
                let force = -k1 * x2;
                assert!(
                    (force - exact).abs() < 1e-10 * exact,
                    "t {t}, h {h}: {force} vs {exact}"
                );
            }
        }
    }

    /// A tendon force that goes slack and an excitation that rises and falls
    /// inside steps: the end state does not depend on how the interval is cut.
    #[test]
    fn ramped_activation_is_independent_of_the_step_in_both_drives() {
        let inputs = |s: f64| StepperInputs {
            tendon_force: Ramp {
                value: 800.0 - 4000.0 * s,
                rate: -4000.0,
            },
            mtu_displacement: Ramp {
                value: 0.004 - 0.02 * s,
                rate: -0.02,
            },
            excitation: if s < 0.1 {
                Ramp {
                    value: 10.0 * s,
                    rate: 10.0,
                }
            } else {
                Ramp {
                    value: 1.0 - 10.0 * (s - 0.1),
                    rate: -10.0,
                }
            },
            ..StepperInputs::default()
        };
        for drive in [Drive::Force, Drive::Length] {
            let runs: Vec<(f64, f64)> = [1e-3, 0.01, 0.05, 0.1]
                .iter()
                .map(|h| run(activated(drive), inputs, 0.2, *h))
                .collect();
            for r in &runs {
                assert!(
                    (r.0 - runs[0].0).abs() < 1e-12 * runs[0].0.abs(),
                    "{drive:?}: {runs:?}"
                );
                assert!((r.1 - runs[0].1).abs() < 1e-14, "{drive:?}: {runs:?}");
            }
            assert!(runs[0].1 > 0.3 && runs[0].1 < 1.0, "{runs:?}");
        }
    }

    #[test]
    fn with_the_input_force_the_activation_moves_nothing_but_itself() {
        let with = |u: f64| StepperInputs {
            tendon_force: Ramp::held(700.0),
            active_force: Ramp::held(100.0),
            excitation: Ramp::held(u),
            ..StepperInputs::default()
        };
        let (x2_rest, a_rest) = run(Stepper::new(UNIT, Drive::Force), |_| with(0.0), 0.1, 1e-3);
        let (x2, a) = run(Stepper::new(UNIT, Drive::Force), |_| with(1.0), 0.1, 1e-3);
        assert_eq!(x2, x2_rest);
        assert_eq!(a_rest, 0.0);
        assert!((a - (1.0 - (-0.1 / TAU_ACT).exp())).abs() < 1e-14);
    }

    #[test]
    fn a_non_finite_excitation_is_refused_by_name() {
        let mut s = activated(Drive::Force);
        let inputs = StepperInputs {
            excitation: Ramp::held(f64::NAN),
            ..StepperInputs::default()
        };
        let e = s.step(&inputs, 1e-3).expect_err("NaN");
        assert!(
            matches!(
                e,
                StepError::NonFiniteInput {
                    input: "muscle.excitation",
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!((s.x2, s.activation), (0.0, 0.0));
    }

    /// OpenSim's form (a_min = 0.01, its default) with F_CE from the activation.
    fn scaled(drive: Drive, active_force: ActiveForce) -> Stepper {
        let mut s = Stepper::new(UNIT, drive);
        s.dynamics.form = Form::OpenSim {
            minimum_activation: 0.01,
        };
        s.activation = s.dynamics.rest_activation();
        s.active_force = active_force;
        s
    }

    /// The openSim form's step up, u = 1 from a0 = a_min: t = τ_act·(2·ln((1 − a0)/(1 − a))
    /// − 1.5·(a − a0)) (the derivation is in `achilles/tests/closed_forms.rs`), solved for a by
    /// bisection; the same a whether F_CE is the input's (a alone) or F_max·a (the system).
    #[test]
    fn the_opensim_form_steps_up_as_its_implicit_closed_form() {
        let a0 = 0.01;
        let time = |a: f64| TAU_ACT * (2.0 * ((1.0 - a0) / (1.0 - a)).ln() - 1.5 * (a - a0));
        let exact = |t: f64| {
            let (mut lo, mut hi) = (a0, 1.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if time(mid) < t {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let inputs = |_: f64| StepperInputs {
            tendon_force: Ramp::held(1500.0),
            excitation: Ramp::held(1.0),
            ..StepperInputs::default()
        };
        for t in [0.005, 0.02, 0.1] {
            for h in [1e-4, 1e-3, 0.005] {
                for source in [
                    ActiveForce::Input,
                    ActiveForce::Activation { max_force: F_MAX },
                ] {
                    for drive in [Drive::Force, Drive::Length] {
                        let (_, a) = run(scaled(drive, source), inputs, t, h);
                        assert!(
                            (a - exact(t)).abs() < 1e-11,
                            "t {t}, h {h}, {source:?}, {drive:?}: {a} vs {}",
                            exact(t)
                        );
                    }
                }
            }
        }
    }

    /// At rest (u = 0 ≤ a_min = a) the openSim form's activation stays at a_min, and
    /// x2 moves exactly as in the constant form.
    #[test]
    fn the_opensim_form_rests_at_the_minimum_activation() {
        let inputs = |_: f64| StepperInputs {
            tendon_force: Ramp::held(700.0),
            active_force: Ramp::held(100.0),
            ..StepperInputs::default()
        };
        let (x2, a) = run(scaled(Drive::Force, ActiveForce::Input), inputs, 0.1, 1e-3);
        let (x2_constant, _) = run(Stepper::new(UNIT, Drive::Force), inputs, 0.1, 1e-3);
        assert_eq!((x2, a), (x2_constant, 0.01));
    }

    /// Ramps that cross the clamp's bounds and the activation, and a tendon force that
    /// goes slack, in the openSim form: the end state does not depend on the cut (a to
    /// 1e-11; x2 to 1e-9 relative: the length drive's slack tendon, with F_CE from the
    /// input, is the adaptive method's as in the constant form, 1.3e-10 apart here).
    #[test]
    fn the_opensim_form_is_independent_of_the_step_in_both_drives() {
        let inputs = |s: f64| StepperInputs {
            tendon_force: Ramp {
                value: 800.0 - 4000.0 * s,
                rate: -4000.0,
            },
            mtu_displacement: Ramp {
                value: 0.004 - 0.02 * s,
                rate: -0.02,
            },
            excitation: if s < 0.1 {
                Ramp {
                    value: -0.1 + 12.0 * s,
                    rate: 12.0,
                }
            } else {
                Ramp {
                    value: 1.1 - 12.0 * (s - 0.1),
                    rate: -12.0,
                }
            },
            ..StepperInputs::default()
        };
        for source in [
            ActiveForce::Input,
            ActiveForce::Activation { max_force: F_MAX },
        ] {
            for drive in [Drive::Force, Drive::Length] {
                let runs: Vec<(f64, f64)> = [1e-3, 0.01, 0.05, 0.1]
                    .iter()
                    .map(|h| run(scaled(drive, source), inputs, 0.2, *h))
                    .collect();
                println!("openSim form, {source:?}, {drive:?}: {runs:?}");
                for r in &runs {
                    assert!(
                        (r.0 - runs[0].0).abs() < 1e-9 * runs[0].0.abs(),
                        "{drive:?}, {source:?}: {runs:?}"
                    );
                    assert!((r.1 - runs[0].1).abs() < 1e-11, "{drive:?}: {runs:?}");
                }
                assert!(runs[0].1 > 0.2 && runs[0].1 < 1.0, "{runs:?}");
            }
        }
    }
}
