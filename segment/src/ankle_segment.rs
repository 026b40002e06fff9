//! The AnkleSegment FMU's model: binds the variable table to the physics of
//! `achilles_model::segment`. This is the only file that knows both.

use crate::{input, output, parameter};
use achilles_model::{Ramp, Segment, SegmentState, SegmentStepper, StepError};
use fmi2::access::Entry;
use fmi2::table::{Causality, Kind};
use fmi2::{Context, Failure, Model};
use std::path::Path;

/// One FMU instance's model data.
#[derive(Debug, Clone, PartialEq)]
pub struct AnkleSegment {
    /// The Real parameters as set, by slot (`crate::parameter::*`).
    parameters: [f64; parameter::COUNT],
    /// `ankle.torque` and its derivative over the next step.
    torque: Ramp,
    stepper: SegmentStepper,
}

impl AnkleSegment {
    /// The segment the parameters describe.
    fn segment(&self) -> Segment {
        use parameter::*;
        let p = &self.parameters;
        Segment {
            mass: p[SEGMENT_MASS],
            com_distance: p[SEGMENT_COM_DISTANCE],
            inertia: p[SEGMENT_INERTIA],
            gravity: p[GRAVITY],
            stiffness: p[JOINT_STIFFNESS],
            damping: p[JOINT_DAMPING],
        }
    }

    /// The state the start parameters give.
    fn start_state(&self) -> SegmentState {
        SegmentState {
            angle: self.parameters[parameter::ANKLE_ANGLE_START],
            omega: self.parameters[parameter::ANKLE_OMEGA_START],
        }
    }

    /// θ'' now, rad/s2.
    fn acceleration(&self) -> f64 {
        self.stepper
            .segment
            .acceleration(&self.stepper.state, self.torque.value)
    }

    /// Model Exchange: the torque can be used; else a solver is told to step back.
    fn evaluable(&self) -> Result<(), Failure> {
        if self.torque.value.is_finite() {
            Ok(())
        } else {
            Err(Failure::Discard(format!(
                "input ankle.torque is {}: the equations cannot be evaluated",
                self.torque.value
            )))
        }
    }

    /// Sets a Real parameter (before initialization: the state follows the
    /// start values) or the input, without the checks of a set.
    fn assign_real(&mut self, entry: &Entry, value: f64) {
        let slot = usize::from(entry.slot);
        if entry.causality == Causality::Input {
            self.torque = Ramp::held(value);
            return;
        }
        self.parameters[slot] = value;
        self.stepper = SegmentStepper::new(self.segment(), self.start_state());
    }

    fn validate(&self) -> Result<(), String> {
        self.segment().validate().map_err(|e| e.to_string())?;
        let state = self.start_state();
        for (name, value) in [
            ("ankle.angleStart", state.angle),
            ("ankle.omegaStart", state.omega),
        ] {
            if !value.is_finite() {
                return Err(format!("{name} = {value} is invalid: it must be finite"));
            }
        }
        Ok(())
    }
}

/// Reads little-endian f64s off the front of a byte slice.
fn read_f64(bytes: &mut &[u8]) -> Result<f64, String> {
    let (head, rest) = bytes
        .split_first_chunk::<8>()
        .ok_or("model data is truncated")?;
    *bytes = rest;
    Ok(f64::from_le_bytes(*head))
}

impl Model for AnkleSegment {
    const GUID: &'static str = crate::GUID;
    const DESCRIPTION: &'static fmi2::table::Description = &crate::DESCRIPTION;

    #[inline(always)]
    fn access(vr: u32) -> Option<&'static Entry> {
        crate::access(vr)
    }

    #[inline(always)]
    fn table_entry(vr: u32) -> Option<&'static Entry> {
        crate::table_entry(vr)
    }

    fn instantiate(_resources: Option<&Path>) -> Result<Self, String> {
        let nan = Segment {
            mass: f64::NAN,
            com_distance: f64::NAN,
            inertia: f64::NAN,
            gravity: f64::NAN,
            stiffness: f64::NAN,
            damping: f64::NAN,
        };
        let mut model = AnkleSegment {
            parameters: [f64::NAN; parameter::COUNT],
            torque: Ramp::held(0.0),
            stepper: SegmentStepper::new(nan, SegmentState::default()),
        };
        // Start values come from the variable table, nowhere else.
        for v in crate::DESCRIPTION.variables {
            let entry = crate::access(v.vr)
                .ok_or_else(|| format!("{}: value reference {} has no entry", v.name, v.vr))?;
            if let Kind::Real { start: Some(s), .. } = v.kind {
                model.assign_real(entry, s);
            }
        }
        Ok(model)
    }

    fn get_real(&mut self, entry: &'static Entry) -> Result<f64, String> {
        let slot = usize::from(entry.slot);
        match entry.causality {
            Causality::Output => match slot {
                output::ANKLE_ANGLE => Ok(self.stepper.state.angle),
                output::ANKLE_OMEGA => Ok(self.stepper.state.omega),
                output::ANKLE_ALPHA => Ok(self.acceleration()),
                _ => Err(format!(
                    "output {} is not bound",
                    Self::variable(entry).name
                )),
            },
            Causality::Input => Ok(self.torque.value),
            Causality::Parameter | Causality::CalculatedParameter => Ok(self.parameters[slot]),
        }
    }

    fn get_integer(&mut self, entry: &'static Entry) -> Result<i32, String> {
        Err(format!(
            "{} has no Integer value",
            Self::variable(entry).name
        ))
    }

    fn set_real(
        &mut self,
        entry: &'static Entry,
        value: f64,
        cx: &mut Context,
    ) -> Result<(), String> {
        if entry.causality == Causality::Input && !value.is_finite() {
            cx.warning(format!(
                "{} = {value} is not finite: fmi2DoStep and fmi2GetDerivatives will refuse \
                 to step or evaluate until it is",
                Self::variable(entry).name
            ));
        }
        self.assign_real(entry, value);
        Ok(())
    }

    fn set_integer(
        &mut self,
        entry: &'static Entry,
        _value: i32,
        _cx: &mut Context,
    ) -> Result<(), String> {
        Err(format!(
            "{} has no Integer value",
            Self::variable(entry).name
        ))
    }

    fn set_real_input_derivative(
        &mut self,
        entry: &'static Entry,
        value: f64,
    ) -> Result<(), String> {
        debug_assert_eq!(usize::from(entry.slot), input::ANKLE_TORQUE);
        self.torque.rate = value;
        Ok(())
    }

    fn exit_initialization_mode(&mut self, cx: &mut Context) -> Result<(), String> {
        self.validate()?;
        if cx.wants_info() {
            let s = self.segment();
            cx.info(format!(
                "m = {} kg, d = {} m, J = {} kg.m2, g = {} m/s2, k = {} N.m/rad \
                 (m*g*d = {} N.m/rad), c = {} N.m.s/rad; angle {} rad, omega {} rad/s",
                s.mass,
                s.com_distance,
                s.inertia,
                s.gravity,
                s.stiffness,
                s.gravity_stiffness(),
                s.damping,
                self.stepper.state.angle,
                self.stepper.state.omega
            ));
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _cx: &mut Context) -> Result<(), Failure> {
        match self.stepper.step(self.torque, h) {
            Ok(()) => {
                // The torque follows its ramp to t + h, where the outputs now belong.
                self.torque.value = self.torque.at(h);
                Ok(())
            }
            Err(e @ StepError::NonFiniteInput { .. }) => {
                Err(Failure::Discard(format!("at t = {t} s: {e}")))
            }
            Err(e) => Err(Failure::Discard(format!(
                "at t = {t} s, h = {h} s: {}",
                e.to_string().replace("muscle state", "segment's state")
            ))),
        }
    }

    // ---- Model Exchange: the same equations, evaluated where the solver asks ----

    fn continuous_states(&self, x: &mut [f64]) {
        if let [angle, omega] = x {
            *angle = self.stepper.state.angle;
            *omega = self.stepper.state.omega;
        }
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Failure> {
        let &[angle, omega] = x else {
            return Err(Failure::Error("two continuous states expected".into()));
        };
        if !(angle.is_finite() && omega.is_finite()) {
            return Err(Failure::Discard(format!(
                "the states (ankle.angle, ankle.omega) = ({angle}, {omega}) are not finite; \
                 they were not taken"
            )));
        }
        self.stepper.state = SegmentState { angle, omega };
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), Failure> {
        self.evaluable()?;
        if let [d_angle, d_omega] = dx {
            *d_angle = self.stepper.state.omega;
            *d_omega = self.acceleration();
        }
        Ok(())
    }

    /// Layout: every Real parameter in slot order, the torque's value and
    /// rate, the state (angle, omega) and the integrator's step hint, all f64.
    fn serialize(&self, out: &mut Vec<u8>) {
        let values = self.parameters.iter().chain([
            &self.torque.value,
            &self.torque.rate,
            &self.stepper.state.angle,
            &self.stepper.state.omega,
            &self.stepper.step_hint,
        ]);
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = bytes;
        let mut model = Self::instantiate(None)?;
        for v in crate::DESCRIPTION.variables {
            let Some(entry) = crate::access(v.vr) else {
                continue;
            };
            if entry.causality == Causality::Parameter {
                let value = read_f64(&mut r)?;
                if !entry.accepts(value) {
                    return Err(format!("{} = {value} is out of its range", v.name));
                }
                model.assign_real(entry, value);
            }
        }
        model.validate()?;
        model.torque = Ramp {
            value: read_f64(&mut r)?,
            rate: read_f64(&mut r)?,
        };
        let (angle, omega, hint) = (read_f64(&mut r)?, read_f64(&mut r)?, read_f64(&mut r)?);
        if !r.is_empty() {
            return Err(format!("model data has {} bytes too many", r.len()));
        }
        if !(angle.is_finite() && omega.is_finite() && hint.is_finite()) {
            return Err("the segment's state is not finite".into());
        }
        model.stepper.state = SegmentState { angle, omega };
        model.stepper.step_hint = hint;
        *self = model;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vr_of(name: &str) -> u32 {
        crate::DESCRIPTION
            .by_name(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .vr
    }

    /// Every parameter binds the physics quantity of its name.
    #[test]
    fn every_parameter_drives_the_quantity_of_its_name() {
        let names = [
            "segment.mass",
            "segment.comDistance",
            "segment.inertia",
            "gravity",
            "joint.stiffness",
            "joint.damping",
            "ankle.angleStart",
            "ankle.omegaStart",
        ];
        for (k, name) in names.iter().enumerate() {
            let mut model = AnkleSegment::instantiate(None).expect("instantiate");
            let entry = crate::access(vr_of(name)).expect("an entry");
            let value = 100.0 + k as f64;
            model.assign_real(entry, value);
            let s = model.stepper.segment;
            let state = model.stepper.state;
            let physics = [
                s.mass,
                s.com_distance,
                s.inertia,
                s.gravity,
                s.stiffness,
                s.damping,
                state.angle,
                state.omega,
            ];
            for (j, p) in physics.iter().enumerate() {
                assert_eq!(*p == value, j == k, "{name} moved slot {j}");
            }
            assert_eq!(model.get_real(entry), Ok(value));
        }
    }

    #[test]
    fn the_defaults_are_a_valid_standing_body() {
        let model = AnkleSegment::instantiate(None).expect("instantiate");
        model.validate().expect("valid defaults");
        let s = model.segment();
        // J = m d² + m (0.3 m)²
        assert!((s.inertia - (s.mass * 0.81 + s.mass * 0.09)).abs() < 1e-9);
    }

    #[test]
    fn serialize_round_trips() {
        let mut model = AnkleSegment::instantiate(None).expect("instantiate");
        model.torque = Ramp {
            value: 3.0,
            rate: -1.0,
        };
        model.stepper.state.angle = 0.2;
        let mut bytes = Vec::new();
        model.serialize(&mut bytes);
        let mut copy = AnkleSegment::instantiate(None).expect("instantiate");
        copy.deserialize(&bytes).expect("its own bytes");
        assert_eq!(copy, model);
        assert!(copy.deserialize(&bytes[1..]).is_err());
    }
}
