//! The fitted quantities and the simulation of the unit with them: the same
//! `achilles_model` code the FMU steps (`Stepper`), with inputs ramped linearly
//! between samples exactly as the harness feeds the FMU (`fmi2SetRealInputDerivatives`):
//! `achilles_model::sampled::run`.

use super::error::FitError;
use achilles_model::names;
use achilles_model::sampled::{self, Interval};
use achilles_model::{
    Drive, Muscle, MuscleTendon, Ramp, Stepper, StepperInputs, Tendon, TendonExponent,
};

/// The rest lengths do not enter F_AT, x1 or x2; any positive value does (m).
const REST_LENGTH_PLACEHOLDER: f64 = 0.2;

/// One parameter set of the muscle–tendon unit (docs/model.md §3), SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitParameters {
    /// Muscle damping b, N·s/m (Eqn 4.10).
    pub b: f64,
    /// Muscle stiffness k2, N/m (Eqn 4.10).
    pub k2: f64,
    /// Tendon stiffness k1, N/m: F = k1·δref·(δ/δref)^α, δref = 1 mm (Eqn 4.11).
    pub k1: f64,
    /// Tendon exponent α.
    pub alpha: TendonExponent,
}

impl UnitParameters {
    /// The unit, with placeholder rest lengths (they affect only strain and lengths).
    pub fn unit(&self) -> MuscleTendon {
        MuscleTendon {
            muscle: Muscle {
                b: self.b,
                k2: self.k2,
                rest_length: REST_LENGTH_PLACEHOLDER,
            },
            tendon: Tendon {
                k1: self.k1,
                alpha: self.alpha,
                rest_length: REST_LENGTH_PLACEHOLDER,
            },
        }
    }

    /// The medians of the thesis' twenty fits (`achilles_model::PRESETS`): a
    /// neutral starting point when the data give none.
    pub fn thesis_medians(alpha: TendonExponent) -> UnitParameters {
        let median = |f: fn(&achilles_model::Preset) -> f64| {
            let mut v: Vec<f64> = achilles_model::PRESETS.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(1.0)
        };
        UnitParameters {
            b: median(|p| p.b),
            k2: median(|p| p.k2),
            k1: median(|p| p.k1),
            alpha,
        }
    }
}

/// A named shape for F_CE when the trial has no `muscle.activeForce` column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// F_CE ≡ 0 (a passive trial).
    Zero,
    /// A step to `magnitude` at `onset`, ramped over one sample interval so that it
    /// is continuous in the onset (the thesis' dorsiflexion trials).
    Step,
    /// A half-sine pulse of peak `magnitude` from `onset` lasting `duration` s
    /// (the thesis' plantar-flexion "impulse").
    Impulse { duration: f64 },
}

impl Shape {
    /// `zero`, `step` or `impulse`.
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Zero => "zero",
            Shape::Step => "step",
            Shape::Impulse { .. } => "impulse",
        }
    }
}

/// A named excitation with its values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    pub shape: Shape,
    /// Onset, s.
    pub onset: f64,
    /// Step height or pulse peak, N.
    pub magnitude: f64,
    /// The step's rise time (one sample interval), s.
    pub rise: f64,
}

impl Excitation {
    /// F_CE(t), N.
    pub fn value(&self, t: f64) -> f64 {
        let s = t - self.onset;
        match self.shape {
            Shape::Zero => 0.0,
            Shape::Step if self.rise > 0.0 => self.magnitude * (s / self.rise).clamp(0.0, 1.0),
            Shape::Step => {
                if s >= 0.0 {
                    self.magnitude
                } else {
                    0.0
                }
            }
            Shape::Impulse { duration } => {
                if s <= 0.0 || s >= duration {
                    0.0
                } else {
                    self.magnitude * (std::f64::consts::PI * s / duration).sin()
                }
            }
        }
    }

    /// F_CE at every sample time, N.
    pub fn sample(&self, time: &[f64]) -> Vec<f64> {
        time.iter().map(|&t| self.value(t)).collect()
    }

    /// The shape with unit magnitude, sampled (the regressor of the magnitude).
    pub fn unit_shape(&self, time: &[f64]) -> Vec<f64> {
        Excitation {
            magnitude: 1.0,
            ..*self
        }
        .sample(time)
    }
}

/// What a simulation gives at every sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The drive's output: x1 (m) for the force drive, F_AT (N) for the length drive.
    pub output: Vec<f64>,
    /// Muscle elongation x2, m.
    pub x2: Vec<f64>,
}

/// The output the drive makes of the unit: x1 when F_AT is imposed, F_AT when x1 is.
pub fn output_name(drive: Drive) -> &'static str {
    match drive {
        Drive::Force => names::MTU_DISPLACEMENT,
        Drive::Length => names::TENDON_FORCE,
    }
}

/// The FMU input the drive reads: `tendon.forceIn` or `mtu.lengthChange`.
pub fn driving_input_name(drive: Drive) -> &'static str {
    match drive {
        Drive::Force => names::TENDON_FORCE_IN,
        Drive::Length => names::MTU_LENGTH_CHANGE,
    }
}

/// Runs the unit from rest (x2(0) = 0, Eqn 4.12) through the samples: `driving` is
/// F_AT (N, force drive) or x1 (m, length drive), `active` is F_CE (N); both are
/// ramped linearly between samples. `output` and `x2` are sampled at `time`.
pub fn simulate(
    drive: Drive,
    parameters: &UnitParameters,
    time: &[f64],
    driving: &[f64],
    active: &[f64],
) -> Result<Simulation, FitError> {
    check_lengths(time, &[("the driving input", driving), ("F_CE", active)])?;
    let unit = parameters.unit();
    unit.validate()
        .map_err(|e| FitError::Model(e.to_string()))?;
    let mut stepper = Stepper::new(unit, drive);
    let mut output = Vec::with_capacity(time.len());
    let mut x2 = Vec::with_capacity(time.len());
    let inputs = |drive_ramp: Ramp, active_force: Ramp| match drive {
        Drive::Force => StepperInputs {
            tendon_force: drive_ramp,
            active_force,
            ..StepperInputs::default()
        },
        Drive::Length => StepperInputs {
            mtu_displacement: drive_ramp,
            active_force,
            ..StepperInputs::default()
        },
    };
    let ramps = |i: Interval| inputs(i.ramp(driving), i.ramp(active));
    // (the outputs at a sample from the inputs' sampled values, held)
    let record = |stepper: &Stepper, k: usize, _: Option<Interval>| {
        let now = stepper.outputs(&inputs(Ramp::held(driving[k]), Ramp::held(active[k])));
        output.push(match drive {
            Drive::Force => now.mtu_displacement,
            Drive::Length => now.tendon_force,
        });
        x2.push(stepper.x2);
    };
    sampled::run(&mut stepper, time, ramps, record)
        .map_err(|e| FitError::Model(format!("at t = {} s: {}", e.time, e.error)))?;
    Ok(Simulation { output, x2 })
}

/// Checks that there are at least two samples, strictly increasing finite times, and
/// that every signal has one finite value per time.
pub fn check_lengths(time: &[f64], signals: &[(&str, &[f64])]) -> Result<(), FitError> {
    if time.len() < 2 {
        return Err(FitError::Config(format!(
            "{} samples: at least 2 are needed",
            time.len()
        )));
    }
    if !time.iter().all(|t| t.is_finite())
        || time
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(FitError::Config(
            "the times must be finite and strictly increasing".into(),
        ));
    }
    for (name, values) in signals {
        if values.len() != time.len() {
            return Err(FitError::Config(format!(
                "{name} has {} samples for {} times",
                values.len(),
                time.len()
            )));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(FitError::Config(format!(
                "{name} is not finite at sample {} (row {})",
                i,
                i + 1
            )));
        }
    }
    Ok(())
}
