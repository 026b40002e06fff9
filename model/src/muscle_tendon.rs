//! The Hill-type muscle–tendon unit, `docs/model.md` Eqns 4.8–4.11.
//!
//! The gastrocnemius is a contractile element (force F_CE), a damper b and a
//! spring k2 in parallel; it sits in series with the tendon spring. The one
//! continuous state is the muscle elongation x2.

use super::names;
use super::tendon::Tendon;
use std::fmt;

/// The smallest damping (N·s/m) or tendon stiffness (N/m) accepted: physical
/// values are 1e2–1e6, and far smaller ones overflow x2' = F/b or δ = F/k1.
pub const MIN_COEFFICIENT: f64 = 1e-6;

/// The gastrocnemius' passive elements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Muscle {
    /// Damping b, N·s/m.
    pub b: f64,
    /// Parallel stiffness k2, N/m.
    pub k2: f64,
    /// Rest length l_GM0, m.
    pub rest_length: f64,
}

/// A parameter that cannot describe a physical muscle–tendon unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterError {
    /// The parameter's name, as in the FMU's variable table.
    pub parameter: &'static str,
    pub value: f64,
    /// What it must be.
    pub requirement: &'static str,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is invalid: it must be {}",
            self.parameter, self.value, self.requirement
        )
    }
}

impl std::error::Error for ParameterError {}

/// Gastrocnemius in series with the Achilles tendon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleTendon {
    pub muscle: Muscle,
    pub tendon: Tendon,
}

/// Everything the unit reports at one instant, SI.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    /// Tendon force F_AT, N.
    pub tendon_force: f64,
    /// MTU displacement x1 at the heel, m.
    pub mtu_displacement: f64,
    /// Muscle elongation x2, m.
    pub muscle_elongation: f64,
    /// Muscle elongation rate dx2/dt, m/s.
    pub muscle_velocity: f64,
    /// Tendon elongation x1 − x2, m.
    pub tendon_elongation: f64,
    /// Tendon strain (x1 − x2)/l_AT0, 1.
    pub tendon_strain: f64,
    /// Tendon length l_AT0 + x1 − x2, m.
    pub tendon_length: f64,
    /// Muscle length l_GM0 + x2, m.
    pub muscle_length: f64,
    /// Muscle–tendon length l_GM0 + l_AT0 + x1, m (x1 = 0 at rest, §3).
    pub mtu_length: f64,
}

impl MuscleTendon {
    /// Checks that every parameter describes a physical unit.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let checks: [(&'static str, f64, bool, &'static str); 5] = [
            (
                names::MUSCLE_B,
                self.muscle.b,
                self.muscle.b >= MIN_COEFFICIENT,
                "finite and >= 1e-6 N.s/m",
            ),
            (
                names::MUSCLE_K2,
                self.muscle.k2,
                self.muscle.k2 >= 0.0,
                "finite and >= 0 N/m",
            ),
            (
                names::TENDON_K1,
                self.tendon.k1,
                self.tendon.k1 >= MIN_COEFFICIENT,
                "finite and >= 1e-6 N/m",
            ),
            (
                names::TENDON_REST_LENGTH,
                self.tendon.rest_length,
                self.tendon.rest_length > 0.0,
                "finite and > 0 m",
            ),
            (
                names::MUSCLE_REST_LENGTH,
                self.muscle.rest_length,
                self.muscle.rest_length > 0.0,
                "finite and > 0 m",
            ),
        ];
        for (parameter, value, ok, requirement) in checks {
            if !ok || !value.is_finite() {
                return Err(ParameterError {
                    parameter,
                    value,
                    requirement,
                });
            }
        }
        Ok(())
    }

    /// dx2/dt when the tendon force is imposed (force-driven, §3 mode 1):
    /// b·dx2/dt = F_AT − F_CE − k2·x2 (Eqn 4.10 with Eqn 4.9).
    pub fn muscle_velocity_force_driven(
        &self,
        x2: f64,
        tendon_force: f64,
        active_force: f64,
    ) -> f64 {
        (tendon_force - active_force - self.muscle.k2 * x2) / self.muscle.b
    }

    /// dx2/dt when the MTU displacement is imposed (length-driven, §3 mode 2):
    /// b·dx2/dt = k1·(x1 − x2)^α − F_CE − k2·x2.
    pub fn muscle_velocity_length_driven(&self, x1: f64, x2: f64, active_force: f64) -> f64 {
        (self.tendon.force(x1 - x2) - active_force - self.muscle.k2 * x2) / self.muscle.b
    }

    /// Outputs of the force-driven unit in state x2: the tendon carries
    /// `tendon_force` (a slack tendon carries none), x1 = x2 + δ(F_AT).
    pub fn outputs_force_driven(&self, x2: f64, tendon_force: f64, active_force: f64) -> Outputs {
        let force = tendon_force.max(0.0);
        let delta = self.tendon.elongation(force);
        let velocity = self.muscle_velocity_force_driven(x2, force, active_force);
        self.outputs(x2 + delta, x2, force, velocity)
    }

    /// Outputs of the length-driven unit in state x2 with MTU displacement x1.
    pub fn outputs_length_driven(&self, x1: f64, x2: f64, active_force: f64) -> Outputs {
        let force = self.tendon.force(x1 - x2);
        let velocity = self.muscle_velocity_length_driven(x1, x2, active_force);
        self.outputs(x1, x2, force, velocity)
    }

    fn outputs(&self, x1: f64, x2: f64, force: f64, velocity: f64) -> Outputs {
        let delta = x1 - x2;
        Outputs {
            tendon_force: force,
            mtu_displacement: x1,
            muscle_elongation: x2,
            muscle_velocity: velocity,
            tendon_elongation: delta,
            tendon_strain: self.tendon.strain(delta),
            tendon_length: self.tendon.rest_length + delta,
            muscle_length: self.muscle.rest_length + x2,
            mtu_length: self.muscle.rest_length + self.tendon.rest_length + x1,
        }
    }
}
