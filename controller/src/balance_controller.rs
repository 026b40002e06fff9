//! The BalanceController FMU's model: binds the variable table to the delayed
//! PD law of `achilles_model::control`. This is the only file that knows both.
//!
//! The output at time t is the law at the inputs of t − delay, read from a
//! delay line (see `DelayLine::at`):
//! - Co-Simulation: every fmi2DoStep(t, h) records the inputs at t with the
//!   first derivatives fmi2SetRealInputDerivatives announced (0 when none
//!   was: the input held over the step), and the line between two
//!   communication points is that announced ramp — exactly what the master
//!   said the input is over the step, a held step input included. The force
//!   after the step is the law at t + h; with delay < h its delayed time falls
//!   inside the step just taken, on its ramp; with delay = 0 it is the present
//!   input (direct feedthrough).
//! - Model Exchange (nx = 0): the inputs are recorded at every
//!   fmi2CompletedIntegratorStep and fmi2NewDiscreteStates, the line is the
//!   straight line between those points and from the last one to the present
//!   input, so its accuracy is that of the integrator's steps. An input that
//!   jumps in Event Mode gives a time event delay later (nextEventTime), where
//!   the output jumps.
//!
//! Before the first recorded instant the inputs are taken constant at their
//! values there (constant pre-history): at the start time the force is the
//! law at the start inputs, for any delay.

use crate::{input, output, parameter};
use achilles_model::{Between, DelayLine, DelayedPd, Feedback, PdLaw, Sample};
use fmi2::access::Entry;
use fmi2::table::{Causality, Kind};
use fmi2::{Context, EventInfo, Failure, Model};
use std::path::Path;

/// One FMU instance's model data.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceController {
    /// The Real parameters as set, by slot (`crate::parameter::*`).
    parameters: [f64; parameter::COUNT],
    /// `angle` and `omega` as set (Co-Simulation: continued along their ramps
    /// to the end of each step).
    input: Feedback,
    /// Their first derivatives from fmi2SetRealInputDerivatives (Co-Simulation).
    rate: Feedback,
    /// The present time: the communication point after the last step, or
    /// the time of fmi2SetTime (s).
    now: f64,
    pd: DelayedPd,
}

impl BalanceController {
    /// The law the parameters describe.
    fn law(&self) -> PdLaw {
        use parameter::*;
        let p = &self.parameters;
        PdLaw {
            kp: p[KP],
            kd: p[KD],
            delay: p[DELAY],
            angle_reference: p[ANGLE_REFERENCE],
            force_bias: p[FORCE_BIAS],
            force_min: p[FORCE_MIN],
            force_max: p[FORCE_MAX],
        }
    }

    /// Sets a Real parameter (before initialization, when nothing is
    /// recorded yet) or an input, without the checks of a set.
    fn assign_real(&mut self, entry: &Entry, value: f64) {
        let slot = usize::from(entry.slot);
        if entry.causality == Causality::Input {
            // a new value is held until a derivative is set for it
            match slot {
                input::ANGLE => (self.input.angle, self.rate.angle) = (value, 0.0),
                _ => (self.input.omega, self.rate.omega) = (value, 0.0),
            }
            return;
        }
        self.parameters[slot] = value;
        self.pd = DelayedPd::new(self.law(), self.pd.line().between());
    }

    /// Sets a parameter if the controller stays valid, else says why, naming it.
    fn set_parameter(&mut self, entry: &Entry, value: f64) -> Result<(), String> {
        let mut candidate = self.clone();
        candidate.assign_real(entry, value);
        match candidate.law().validate() {
            Ok(()) => {
                *self = candidate;
                Ok(())
            }
            Err(e) => {
                let name = Self::variable(entry).name;
                if e.parameter == name {
                    Err(e.to_string())
                } else {
                    Err(format!("{name} = {value} is refused: {e}"))
                }
            }
        }
    }

    /// Model Exchange: the line is of chords (nothing is recorded before the
    /// first call of an interface's functions, so nothing is lost).
    fn record_point(&mut self, time: f64, cx: &mut Context) {
        if self.pd.line().between() != Between::Chords {
            self.pd = DelayedPd::new(self.law(), Between::Chords);
        }
        let Feedback { angle, omega } = self.input;
        if !(angle.is_finite() && omega.is_finite()) {
            cx.warning(format!(
                "at t = {time} s the inputs (angle, omega) = ({angle}, {omega}) are not finite: \
                 they are not recorded, and the delay line goes on from the last finite ones"
            ));
            return;
        }
        self.pd.record(time, self.input, Feedback::default());
    }

    fn force(&self) -> f64 {
        self.pd.force(self.now, self.input)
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

fn between_code(b: Between) -> f64 {
    match b {
        Between::Ramps => 0.0,
        Between::Chords => 1.0,
    }
}

impl Model for BalanceController {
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
        let nan = PdLaw {
            kp: f64::NAN,
            kd: f64::NAN,
            delay: f64::NAN,
            angle_reference: f64::NAN,
            force_bias: f64::NAN,
            force_min: f64::NAN,
            force_max: f64::NAN,
        };
        let mut model = BalanceController {
            parameters: [f64::NAN; parameter::COUNT],
            input: Feedback::default(),
            rate: Feedback::default(),
            now: 0.0,
            pd: DelayedPd::new(nan, Between::Ramps),
        };
        // Start values come from the variable table, nowhere else.
        for v in crate::DESCRIPTION.variables {
            let entry = crate::access(v.vr)
                .ok_or_else(|| format!("{}: value reference {} has no entry", v.name, v.vr))?;
            if let Kind::Real { start: Some(s), .. } = v.kind {
                model.assign_real(entry, s);
            }
        }
        model.law().validate().map_err(|e| e.to_string())?;
        Ok(model)
    }

    fn get_real(&mut self, entry: &'static Entry) -> Result<f64, String> {
        let slot = usize::from(entry.slot);
        match entry.causality {
            Causality::Output => match slot {
                output::FORCE => Ok(self.force()),
                _ => Err(format!(
                    "output {} is not bound",
                    Self::variable(entry).name
                )),
            },
            Causality::Input => Ok(match slot {
                input::ANGLE => self.input.angle,
                _ => self.input.omega,
            }),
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
        if entry.causality == Causality::Parameter {
            return self.set_parameter(entry, value);
        }
        if !value.is_finite() {
            cx.warning(format!(
                "{} = {value} is not finite: fmi2DoStep will refuse to step until it is",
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
        match usize::from(entry.slot) {
            input::ANGLE => self.rate.angle = value,
            _ => self.rate.omega = value,
        }
        Ok(())
    }

    fn exit_initialization_mode(&mut self, cx: &mut Context) -> Result<(), String> {
        let law = self.law();
        law.validate().map_err(|e| e.to_string())?;
        if cx.wants_info() {
            cx.info(format!(
                "kp = {} N/rad, kd = {} N.s/rad, delay = {} s, angle.reference = {} rad, \
                 force = {} N + kp*(angle - angle.reference) + kd*omega in [{}, {}] N",
                law.kp,
                law.kd,
                law.delay,
                law.angle_reference,
                law.force_bias,
                law.force_min,
                law.force_max
            ));
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _cx: &mut Context) -> Result<(), Failure> {
        let Feedback { angle, omega } = self.input;
        if !(angle.is_finite() && omega.is_finite()) {
            return Err(Failure::Discard(format!(
                "at t = {t} s the inputs (angle, omega) = ({angle}, {omega}) are not finite; \
                 the step was not taken"
            )));
        }
        // (no allocation once the line has room for one delay at this step size)
        self.pd.reserve_for_step(h);
        self.pd.record(t, self.input, self.rate);
        // The inputs follow their ramps to t + h, where the output now belongs.
        self.input.angle += self.rate.angle * h;
        self.input.omega += self.rate.omega * h;
        self.now = t + h;
        Ok(())
    }

    // ---- Model Exchange: no continuous states; the line is recorded at the
    // ---- integrator's accepted steps and at events.

    fn set_time(&mut self, time: f64) {
        self.now = time;
    }

    fn completed_integrator_step(&mut self, time: f64, cx: &mut Context) {
        self.now = time;
        self.record_point(time, cx);
    }

    fn new_discrete_states(&mut self, time: f64, cx: &mut Context) -> Result<EventInfo, Failure> {
        self.now = time;
        self.record_point(time, cx);
        Ok(EventInfo {
            next_event_time: self.pd.next_jump_output(time),
            ..EventInfo::default()
        })
    }

    /// Layout, all f64 but the count: every Real parameter in slot order,
    /// the inputs (angle, omega) and their rates, the present time, the
    /// line's kind (0 ramps, 1 chords), the number of samples (u64), and each
    /// sample's time, values (angle, omega) and rates.
    fn serialize(&self, out: &mut Vec<u8>) {
        let line = self.pd.line();
        let head = self.parameters.iter().copied().chain([
            self.input.angle,
            self.input.omega,
            self.rate.angle,
            self.rate.omega,
            self.now,
            between_code(line.between()),
        ]);
        for v in head {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&(line.len() as u64).to_le_bytes());
        for s in line.samples() {
            for v in [s.time, s.value[0], s.value[1], s.rate[0], s.rate[1]] {
                out.extend_from_slice(&v.to_le_bytes());
            }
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
                model.parameters[usize::from(entry.slot)] = value;
            }
        }
        model.law().validate().map_err(|e| e.to_string())?;
        model.input = Feedback {
            angle: read_f64(&mut r)?,
            omega: read_f64(&mut r)?,
        };
        model.rate = Feedback {
            angle: read_f64(&mut r)?,
            omega: read_f64(&mut r)?,
        };
        model.now = read_f64(&mut r)?;
        let between = match read_f64(&mut r)? {
            0.0 => Between::Ramps,
            1.0 => Between::Chords,
            other => return Err(format!("unknown delay-line kind {other}")),
        };
        let (count, rest) = r
            .split_first_chunk::<8>()
            .ok_or("model data is truncated")?;
        r = rest;
        let count = u64::from_le_bytes(*count);
        // (each sample is 40 bytes: a count beyond the data is refused before allocating)
        if count > (r.len() / 40) as u64 {
            return Err(format!(
                "the delay line claims {count} samples, more than the data hold"
            ));
        }
        let mut samples = Vec::with_capacity(count as usize);
        for _ in 0..count {
            let time = read_f64(&mut r)?;
            let value = [read_f64(&mut r)?, read_f64(&mut r)?];
            let rate = [read_f64(&mut r)?, read_f64(&mut r)?];
            samples.push(Sample { time, value, rate });
        }
        if !r.is_empty() {
            return Err(format!("model data has {} bytes too many", r.len()));
        }
        if !(model.rate.angle.is_finite() && model.rate.omega.is_finite() && model.now.is_finite())
        {
            return Err("the input rates or the time are not finite".into());
        }
        model.pd = DelayedPd::new(model.law(), between);
        model
            .pd
            .set_line(DelayLine::from_samples(between, samples)?);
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

    /// Every parameter binds the law's quantity of its name.
    #[test]
    fn every_parameter_drives_the_quantity_of_its_name() {
        let names = [
            "kp",
            "kd",
            "delay",
            "angle.reference",
            "force.bias",
            "force.min",
            "force.max",
        ];
        for (k, name) in names.iter().enumerate() {
            let mut model = BalanceController::instantiate(None).expect("instantiate");
            let entry = crate::access(vr_of(name)).expect("an entry");
            // (force.min below force.max, force.max above force.min)
            let value = if *name == "force.min" {
                -50.0
            } else {
                100.0 + k as f64
            };
            model.assign_real(entry, value);
            let l = model.pd.law;
            let law = [
                l.kp,
                l.kd,
                l.delay,
                l.angle_reference,
                l.force_bias,
                l.force_min,
                l.force_max,
            ];
            for (j, p) in law.iter().enumerate() {
                assert_eq!(*p == value, j == k, "{name} moved slot {j}");
            }
            assert_eq!(model.get_real(entry), Ok(value));
        }
    }

    #[test]
    fn the_defaults_are_a_valid_controller() {
        let model = BalanceController::instantiate(None).expect("instantiate");
        assert_eq!(model.law().delay, 0.1);
        assert_eq!((model.law().force_min, model.law().force_max), (0.0, 1e5));
    }

    #[test]
    fn serialize_round_trips() {
        let mut model = BalanceController::instantiate(None).expect("instantiate");
        model.input = Feedback {
            angle: 0.02,
            omega: -0.1,
        };
        model.rate.angle = -0.1;
        for k in 0..5 {
            model
                .pd
                .record(f64::from(k) * 0.03, model.input, model.rate);
        }
        model.now = 0.15;
        let mut bytes = Vec::new();
        model.serialize(&mut bytes);
        let mut copy = BalanceController::instantiate(None).expect("instantiate");
        copy.deserialize(&bytes).expect("its own bytes");
        assert_eq!(copy, model);
        assert!(copy.deserialize(&bytes[1..]).is_err());
        assert!(copy.deserialize(&bytes[..bytes.len() - 8]).is_err());
    }
}
