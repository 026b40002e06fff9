//! Advancing the muscle–tendon unit over one communication step with inputs
//! held or ramped (first-order hold), `MODEL.md` §3 modes 1 and 2.
//!
//! The result at the end of a step does not depend on how the interval was cut
//! into communication steps: the linear cases are integrated exactly, the
//! non-linear ones to a tolerance far below the tests' 1e-9.

use super::integrate::{self, Exponential, IntegrationFailure, Tolerance};
use super::muscle_tendon::{MuscleTendon, Outputs};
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

/// An input over one step: u(s) = value + rate·s for s ∈ [0, h].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ramp {
    pub value: f64,
    /// du/dt, per second.
    pub rate: f64,
}

impl Ramp {
    /// A held (constant) input.
    pub fn held(value: f64) -> Self {
        Self { value, rate: 0.0 }
    }

    /// u(s).
    pub fn at(&self, s: f64) -> f64 {
        self.value + self.rate * s
    }
}

/// The unit's inputs over one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepperInputs {
    /// Tendon force F_AT, N (force drive).
    pub tendon_force: Ramp,
    /// MTU displacement x1, m (length drive).
    pub mtu_displacement: Ramp,
    /// Contractile-element force F_CE, N.
    pub active_force: Ramp,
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
    /// Last step size chosen by the adaptive method, s (0 = none yet).
    pub step_hint: f64,
    /// Coefficients of the last exact step, reused while λ and h stay the same
    /// (they are a pure function of both, so results do not depend on it).
    exponential: Exponential,
}

impl Stepper {
    /// A unit at rest: x1(0) = x2(0) = 0 (Eqn 4.12).
    pub fn new(unit: MuscleTendon, drive: Drive) -> Self {
        Self {
            unit,
            drive,
            x2: 0.0,
            step_hint: 0.0,
            exponential: Exponential::new(0.0, 0.0),
        }
    }

    /// The outputs for the inputs' present values.
    pub fn outputs(&self, inputs: &StepperInputs) -> Outputs {
        match self.drive {
            Drive::Force => self.unit.outputs_force_driven(
                self.x2,
                inputs.tendon_force.value,
                inputs.active_force.value,
            ),
            Drive::Length => self.unit.outputs_length_driven(
                inputs.mtu_displacement.value,
                self.x2,
                inputs.active_force.value,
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
        let driving = match self.drive {
            Drive::Force => ("tendon.forceIn", inputs.tendon_force),
            Drive::Length => ("mtu.lengthChange", inputs.mtu_displacement),
        };
        check_finite([("muscle.activeForce", inputs.active_force), driving])?;
        let x2 = match self.drive {
            Drive::Force => self.force_driven(inputs, h),
            Drive::Length => self.length_driven(inputs, h)?,
        };
        if !x2.is_finite() {
            return Err(StepError::NonFinite { time_in_step: h });
        }
        self.x2 = x2;
        Ok(())
    }

    /// Force drive: b·x2' = max(F_AT, 0) − F_CE − k2·x2 is linear in x2, so each
    /// piece on which the tendon is taut or slack is integrated exactly.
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
                .map_err(|e| match e {
                    IntegrationFailure::NonFinite { s } => StepError::NonFinite { time_in_step: s },
                    IntegrationFailure::TooManySteps { s, steps } => StepError::TooManySteps {
                        time_in_step: s,
                        steps,
                    },
                })?;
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

/// Checks that the ramps are finite. Their sum minus itself is 0 when all
/// four numbers are finite and NaN when one is NaN or ±inf (or the sum
/// overflows, which only numbers near f64::MAX can): one test on the path of
/// every step, and the culprit is looked for only when it fails.
#[allow(clippy::eq_op)]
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
