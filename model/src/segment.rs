//! A rigid planar segment hinged at the ankle: the body above it in quiet
//! standing (an inverted pendulum, the standard model of standing balance) or
//! the foot hanging below it. Plain SI, no FMI: the `ankle-segment` crate binds
//! it to its variable table.
//!
//! J·θ'' = m·g·d·sin θ − k·θ − c·θ' + τ, with θ the segment's angle from the
//! vertical through the ankle (positive in the sense of τ), d the signed
//! distance from the ankle to the centre of mass (positive above the ankle),
//! J the moment of inertia about the ankle, k and c the joint's passive
//! stiffness and damping, and τ the (muscle) torque on the segment.

use crate::integrate::{self, IntegrationFailure, Tolerance};
use crate::muscle_tendon::ParameterError;
use crate::ramp::Ramp;
use crate::stepper::StepError;

/// The segment and its joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// m, kg.
    pub mass: f64,
    /// d, m: ankle to centre of mass, positive above the ankle.
    pub com_distance: f64,
    /// J, kg.m2: about the ankle (J ≥ m·d², parallel axes).
    pub inertia: f64,
    /// g, m/s2.
    pub gravity: f64,
    /// k, N.m/rad: the joint's passive stiffness, about θ = 0.
    pub stiffness: f64,
    /// c, N.m.s/rad: the joint's passive damping.
    pub damping: f64,
}

/// The continuous state: θ, rad, and ω = θ', rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SegmentState {
    pub angle: f64,
    pub omega: f64,
}

/// Tolerances of the adaptive method: angles of the order of 0.01–1 rad.
const TOLERANCE: Tolerance = Tolerance {
    rtol: 1e-12,
    atol: 1e-14,
};

/// Internal-step budget of one communication step.
const MAX_INTERNAL_STEPS: usize = 1_000_000;

impl Segment {
    /// The gravitational stiffness m·g·d, N.m/rad: the joint stiffness k at
    /// which the upright segment is neutrally stable (k·r² of the tendon
    /// against m·g·h in standing balance).
    pub fn gravity_stiffness(&self) -> f64 {
        self.mass * self.gravity * self.com_distance
    }

    /// θ'' at (θ, ω) under torque τ, rad/s2.
    #[inline]
    pub fn acceleration(&self, state: &SegmentState, torque: f64) -> f64 {
        (self.gravity_stiffness() * state.angle.sin()
            - self.stiffness * state.angle
            - self.damping * state.omega
            + torque)
            / self.inertia
    }

    /// ½·J·ω² + m·g·d·cos θ + ½·k·θ², J: the mechanical energy, conserved when
    /// c = 0 and τ = 0.
    pub fn energy(&self, state: &SegmentState) -> f64 {
        0.5 * self.inertia * state.omega * state.omega
            + self.gravity_stiffness() * state.angle.cos()
            + 0.5 * self.stiffness * state.angle * state.angle
    }

    /// Checks what a segment must be: finite values, m ≥ 0, J > 0 and at least
    /// m·d² (the inertia about the ankle includes the parallel-axis term),
    /// k ≥ 0, c ≥ 0. The error names the parameter as the FMU's table does.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let checks: [(&'static str, f64, bool, &'static str); 6] = [
            (
                "segment.mass",
                self.mass,
                self.mass >= 0.0 && self.mass.is_finite(),
                "finite and >= 0 kg",
            ),
            (
                "segment.comDistance",
                self.com_distance,
                self.com_distance.is_finite(),
                "finite",
            ),
            (
                "segment.inertia",
                self.inertia,
                self.inertia > 0.0 && self.inertia.is_finite(),
                "finite and > 0 kg.m2",
            ),
            ("gravity", self.gravity, self.gravity.is_finite(), "finite"),
            (
                "joint.stiffness",
                self.stiffness,
                self.stiffness >= 0.0 && self.stiffness.is_finite(),
                "finite and >= 0 N.m/rad",
            ),
            (
                "joint.damping",
                self.damping,
                self.damping >= 0.0 && self.damping.is_finite(),
                "finite and >= 0 N.m.s/rad",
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
        // (1e-12 relative: an inertia given as exactly m·d² must pass)
        let point_mass = self.mass * self.com_distance * self.com_distance;
        if self.inertia < point_mass * (1.0 - 1e-12) {
            return Err(ParameterError {
                parameter: "segment.inertia",
                value: self.inertia,
                requirement: "at least segment.mass * segment.comDistance^2 \
                              (the inertia about the ankle includes the parallel-axis term)",
            });
        }
        Ok(())
    }
}

/// The segment's state and how to advance it over a communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentStepper {
    pub segment: Segment,
    pub state: SegmentState,
    /// Last step size chosen by the adaptive method, s (0 = none yet).
    pub step_hint: f64,
}

impl SegmentStepper {
    pub fn new(segment: Segment, state: SegmentState) -> Self {
        Self {
            segment,
            state,
            step_hint: 0.0,
        }
    }

    /// Advances the state by `h` seconds under the torque τ(s) = `torque`
    /// (held or ramped), with the adaptive Dormand–Prince 5(4) method to a
    /// relative tolerance of 1e-12. On an error the state is left as it was.
    pub fn step(&mut self, torque: Ramp, h: f64) -> Result<(), StepError> {
        if !(torque.value.is_finite() && torque.rate.is_finite()) {
            return Err(StepError::NonFiniteInput {
                input: "ankle.torque",
                value: if torque.value.is_finite() {
                    torque.rate
                } else {
                    torque.value
                },
            });
        }
        let segment = self.segment;
        let rhs = |s: f64, x: &[f64; 2]| {
            let state = SegmentState {
                angle: x[0],
                omega: x[1],
            };
            [x[1], segment.acceleration(&state, torque.at(s))]
        };
        let first = if self.step_hint > 0.0 {
            self.step_hint
        } else {
            self.initial_step_guess()
        };
        let result = integrate::dormand_prince_system(
            rhs,
            [self.state.angle, self.state.omega],
            h,
            first,
            TOLERANCE,
            MAX_INTERNAL_STEPS,
        )
        .map_err(|e| match e {
            IntegrationFailure::NonFinite { s } => StepError::NonFinite { time_in_step: s },
            IntegrationFailure::TooManySteps { s, steps } => StepError::TooManySteps {
                time_in_step: s,
                steps,
            },
        })?;
        self.state = SegmentState {
            angle: result.x[0],
            omega: result.x[1],
        };
        self.step_hint = result.next_step;
        Ok(())
    }

    /// A first trial step: a hundredth of the fastest time scale of the
    /// linearised dynamics, √(J/|k − m·g·d|) and J/c.
    fn initial_step_guess(&self) -> f64 {
        let s = &self.segment;
        let rate = ((s.stiffness - s.gravity_stiffness()).abs() / s.inertia).sqrt()
            + s.damping / s.inertia;
        if rate > 0.0 && rate.is_finite() {
            1e-2 / rate
        } else {
            1e-3
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn standing() -> Segment {
        Segment {
            mass: 68.0,
            com_distance: 0.9,
            inertia: 61.2,
            gravity: 9.80665,
            stiffness: 0.0,
            damping: 0.0,
        }
    }

    #[test]
    fn validation_names_the_parameter() {
        let bad = Segment {
            inertia: 0.0,
            ..standing()
        };
        assert_eq!(bad.validate().unwrap_err().parameter, "segment.inertia");
        let too_small = Segment {
            inertia: 50.0,
            ..standing()
        };
        let e = too_small.validate().unwrap_err();
        assert!(e.to_string().contains("parallel-axis"), "{e}");
        let damping = Segment {
            damping: -1.0,
            ..standing()
        };
        assert_eq!(damping.validate().unwrap_err().parameter, "joint.damping");
        assert!(standing().validate().is_ok());
    }

    #[test]
    fn a_hanging_pendulum_keeps_its_energy() {
        let segment = Segment {
            com_distance: -0.05,
            mass: 1.0,
            inertia: 0.01,
            ..standing()
        };
        let mut stepper = SegmentStepper::new(
            segment,
            SegmentState {
                angle: 2.0,
                omega: 0.0,
            },
        );
        let e0 = segment.energy(&stepper.state);
        for _ in 0..100 {
            stepper.step(Ramp::held(0.0), 0.01).unwrap();
        }
        let e1 = segment.energy(&stepper.state);
        assert!(((e1 - e0) / e0).abs() < 1e-10, "{e0} → {e1}");
    }
}
