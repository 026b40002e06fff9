//! The Achilles FMU's model: binds the variable table to the physics of
//! [`crate::model`]. This is the only file that knows both.

use crate::fmi2::{Context, Failure, Model};
use crate::model::{
    Drive, Muscle, MuscleTendon, Outputs, Ramp, StepError, Stepper, StepperInputs, Tendon,
    TendonExponent, PRESETS,
};
use crate::variables::{self, drive, Kind, Variable, PRESET_CUSTOM};
use crate::vr;
use std::path::Path;

/// The parameters as the master set them.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Parameters {
    drive: i32,
    preset: i32,
    b: f64,
    k2: f64,
    k1: f64,
    alpha: i32,
    tendon_rest_length: f64,
    muscle_rest_length: f64,
}

impl Parameters {
    /// The unit described by the explicit parameters.
    fn explicit_unit(&self) -> MuscleTendon {
        MuscleTendon {
            muscle: Muscle {
                b: self.b,
                k2: self.k2,
                rest_length: self.muscle_rest_length,
            },
            tendon: Tendon {
                k1: self.k1,
                alpha: TendonExponent::from_int(self.alpha.into())
                    .unwrap_or(TendonExponent::Linear),
                rest_length: self.tendon_rest_length,
            },
        }
    }

    /// The thesis preset selected, if any.
    fn preset(&self) -> Option<&'static crate::model::Preset> {
        let index = usize::try_from(self.preset - PRESET_CUSTOM - 1).ok()?;
        PRESETS.get(index)
    }

    /// The unit in use: the preset's b, k2, k1 and l_AT0 when one is selected.
    fn unit(&self) -> MuscleTendon {
        let mut unit = self.explicit_unit();
        if let Some(p) = self.preset() {
            unit.muscle.b = p.b;
            unit.muscle.k2 = p.k2;
            unit.tendon.k1 = p.k1;
            unit.tendon.rest_length = p.tendon_rest_length;
        }
        unit
    }

    fn drive(&self) -> Drive {
        if self.drive == drive::LENGTH {
            Drive::Length
        } else {
            Drive::Force
        }
    }
}

/// One FMU instance's model data.
#[derive(Debug, Clone, PartialEq)]
pub struct Achilles {
    params: Parameters,
    inputs: StepperInputs,
    stepper: Stepper,
    /// Outputs for the present state and inputs; recomputed lazily.
    outputs: Outputs,
    outputs_stale: bool,
    /// A negative tendon force has been reported (once per instance).
    warned_slack: bool,
}

impl Achilles {
    fn input_mut(&mut self, vr: u32) -> Option<&mut Ramp> {
        match vr {
            vr::TENDON_FORCE_IN => Some(&mut self.inputs.tendon_force),
            vr::MTU_LENGTH_CHANGE => Some(&mut self.inputs.mtu_displacement),
            vr::MUSCLE_ACTIVE_FORCE => Some(&mut self.inputs.active_force),
            _ => None,
        }
    }

    fn inputs_finite(&self) -> bool {
        let i = &self.inputs;
        [i.tendon_force, i.mtu_displacement, i.active_force]
            .iter()
            .all(|r| r.value.is_finite() && r.rate.is_finite())
    }

    fn outputs(&mut self) -> &Outputs {
        // With a non-finite input the outputs stay those of the last valid
        // inputs (the setter warned, and fmi2DoStep refuses to step).
        if self.outputs_stale && self.inputs_finite() {
            self.outputs = self.stepper.outputs(&self.inputs);
            self.outputs_stale = false;
        }
        &self.outputs
    }

    /// Rebuilds the stepper's unit after a parameter change (only before
    /// initialization, when the state is still at rest).
    fn apply_parameters(&mut self) {
        self.stepper.unit = self.params.unit();
        self.stepper.drive = self.params.drive();
        self.outputs_stale = true;
    }

    fn assign_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let p = &mut self.params;
        match vr {
            vr::MUSCLE_B => p.b = value,
            vr::MUSCLE_K2 => p.k2 = value,
            vr::TENDON_K1 => p.k1 = value,
            vr::TENDON_REST_LENGTH => p.tendon_rest_length = value,
            vr::MUSCLE_REST_LENGTH => p.muscle_rest_length = value,
            _ => {
                let input = self
                    .input_mut(vr)
                    .ok_or_else(|| format!("value reference {vr} cannot be set"))?;
                // A value set without a derivative is held over the next step.
                *input = Ramp::held(value);
                self.outputs_stale = true;
                return Ok(());
            }
        }
        self.apply_parameters();
        Ok(())
    }

    fn assign_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
        match vr {
            vr::DRIVE => self.params.drive = value,
            vr::PRESET => self.params.preset = value,
            vr::TENDON_ALPHA => self.params.alpha = value,
            _ => return Err(format!("value reference {vr} cannot be set")),
        }
        self.apply_parameters();
        Ok(())
    }

    fn describe(&self) -> String {
        let u = self.params.unit();
        let source = match self.params.preset() {
            Some(p) => format!(
                "preset {} (overrides muscle.b, muscle.k2, tendon.k1, tendon.restLength)",
                p.name
            ),
            None => "preset custom".to_string(),
        };
        format!(
            "drive {:?}, {source}: b = {} N.s/m ({} N.s/mm), k2 = {} N/m ({} N/mm), k1 = {} N/m ({} N/mm), \
             alpha = {}, l_AT0 = {} m, l_GM0 = {} m",
            self.params.drive(),
            u.muscle.b,
            u.muscle.b * 1e-3,
            u.muscle.k2,
            u.muscle.k2 * 1e-3,
            u.tendon.k1,
            u.tendon.k1 * 1e-3,
            u.tendon.alpha.as_int(),
            u.tendon.rest_length,
            u.muscle.rest_length
        )
    }
}

fn item_list(type_name: &str) -> String {
    if type_name == "Preset" {
        let mut s = format!("{PRESET_CUSTOM} custom");
        for (i, p) in PRESETS.iter().enumerate() {
            s.push_str(&format!(", {} {}", i as i32 + PRESET_CUSTOM + 1, p.name));
        }
        return s;
    }
    variables::ENUMERATIONS
        .iter()
        .find(|e| e.name == type_name)
        .map(|e| {
            e.items
                .iter()
                .enumerate()
                .map(|(i, (name, _))| format!("{} {name}", i + 1))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

fn check_item(variable: &Variable, value: i32) -> Result<(), String> {
    if let Kind::Enumeration { type_name, .. } = variable.kind {
        let count = match type_name {
            "Preset" => PRESETS.len() as i32 + 1,
            _ => variables::ENUMERATIONS
                .iter()
                .find(|e| e.name == type_name)
                .map_or(0, |e| e.items.len() as i32),
        };
        if !(1..=count).contains(&value) {
            return Err(format!(
                "{} = {value} is not an item of {type_name}: {}",
                variable.name,
                item_list(type_name)
            ));
        }
    }
    Ok(())
}

const SERIAL_F64: usize = 13;
const SERIAL_I32: usize = 5;
/// Length of [`Achilles::serialize`]'s output, bytes.
const SERIAL_LEN: usize = SERIAL_F64 * 8 + SERIAL_I32 * 4;

impl Model for Achilles {
    const GUID: &'static str = crate::GUID;

    fn variables() -> &'static [Variable] {
        variables::VARIABLES
    }

    fn instantiate(_resources: Option<&Path>) -> Self {
        let nan = f64::NAN;
        let params = Parameters {
            drive: drive::FORCE,
            preset: PRESET_CUSTOM,
            b: nan,
            k2: nan,
            k1: nan,
            alpha: 1,
            tendon_rest_length: nan,
            muscle_rest_length: nan,
        };
        let mut model = Achilles {
            params,
            inputs: StepperInputs::default(),
            stepper: Stepper::new(params.unit(), params.drive()),
            outputs: Outputs::default(),
            outputs_stale: true,
            warned_slack: false,
        };
        // Start values come from the variable table, nowhere else. A missing
        // one leaves NaN, which fmi2ExitInitializationMode refuses.
        for v in variables::VARIABLES {
            let _ = match v.kind {
                Kind::Real { start: Some(s), .. } => model.assign_real(v.vr, s),
                Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => {
                    model.assign_integer(v.vr, start)
                }
                Kind::Real { start: None, .. } => Ok(()),
            };
        }
        model
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, String> {
        let unit = self.params.unit();
        let i = &self.inputs;
        Ok(match vr {
            vr::MUSCLE_B => unit.muscle.b,
            vr::MUSCLE_K2 => unit.muscle.k2,
            vr::TENDON_K1 => unit.tendon.k1,
            vr::TENDON_REST_LENGTH => unit.tendon.rest_length,
            vr::MUSCLE_REST_LENGTH => unit.muscle.rest_length,
            vr::TENDON_FORCE_IN => i.tendon_force.value,
            vr::MTU_LENGTH_CHANGE => i.mtu_displacement.value,
            vr::MUSCLE_ACTIVE_FORCE => i.active_force.value,
            vr::TENDON_FORCE => self.outputs().tendon_force,
            vr::MTU_DISPLACEMENT => self.outputs().mtu_displacement,
            vr::MUSCLE_ELONGATION => self.outputs().muscle_elongation,
            vr::MUSCLE_VELOCITY => self.outputs().muscle_velocity,
            vr::TENDON_ELONGATION => self.outputs().tendon_elongation,
            vr::TENDON_STRAIN => self.outputs().tendon_strain,
            vr::TENDON_LENGTH => self.outputs().tendon_length,
            vr::MUSCLE_LENGTH => self.outputs().muscle_length,
            _ => return Err(format!("value reference {vr} has no Real value")),
        })
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, String> {
        match vr {
            vr::DRIVE => Ok(self.params.drive),
            vr::PRESET => Ok(self.params.preset),
            vr::TENDON_ALPHA => Ok(self.params.alpha),
            _ => Err(format!("value reference {vr} has no Integer value")),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64, cx: &mut Context) -> Result<(), String> {
        let variable =
            variables::by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        if variable.causality == variables::Causality::Parameter {
            let mut candidate = self.clone();
            candidate.assign_real(vr, value)?;
            candidate
                .params
                .explicit_unit()
                .validate()
                .map_err(|e| e.to_string())?;
            *self = candidate;
            return Ok(());
        }
        if !value.is_finite() {
            cx.warning(format!(
                "{} = {value} is not finite: fmi2DoStep will refuse to step until it is",
                variable.name
            ));
        } else if vr == vr::TENDON_FORCE_IN && value < 0.0 && !self.warned_slack {
            self.warned_slack = true;
            cx.warning(format!(
                "tendon.forceIn = {value} N < 0: a tendon cannot push, so it is treated as slack (0 N); \
                 this is reported once per instance"
            ));
        }
        self.assign_real(vr, value)
    }

    fn set_integer(&mut self, vr: u32, value: i32, _cx: &mut Context) -> Result<(), String> {
        let variable =
            variables::by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        check_item(variable, value)?;
        self.assign_integer(vr, value)
    }

    fn set_real_input_derivative(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let input = self
            .input_mut(vr)
            .ok_or_else(|| format!("value reference {vr} is not a Real input"))?;
        input.rate = value;
        Ok(())
    }

    fn exit_initialization_mode(&mut self, cx: &mut Context) -> Result<(), String> {
        if self.params.drive == drive::INVERSE_DYNAMICS {
            return Err(
                "drive = inverseDynamics is not available in this version of Achilles.fmu; \
                        use force (tendon.forceIn) or length (mtu.lengthChange)"
                    .into(),
            );
        }
        self.params.unit().validate().map_err(|e| e.to_string())?;
        self.params
            .explicit_unit()
            .validate()
            .map_err(|e| e.to_string())?;
        if cx.wants_info() {
            cx.info(self.describe());
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _cx: &mut Context) -> Result<(), Failure> {
        match self.stepper.step(&self.inputs, h) {
            Ok(()) => {
                // The inputs follow their ramps to t + h, where the outputs now belong.
                let i = &mut self.inputs;
                for ramp in [
                    &mut i.tendon_force,
                    &mut i.mtu_displacement,
                    &mut i.active_force,
                ] {
                    ramp.value = ramp.at(h);
                }
                self.outputs_stale = true;
                Ok(())
            }
            Err(e @ StepError::NonFiniteInput { .. }) => {
                Err(Failure::Discard(format!("at t = {t} s: {e}")))
            }
            Err(e) => Err(Failure::Discard(format!("at t = {t} s, h = {h} s: {e}"))),
        }
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let p = &self.params;
        let i = &self.inputs;
        let reals: [f64; SERIAL_F64] = [
            p.b,
            p.k2,
            p.k1,
            p.tendon_rest_length,
            p.muscle_rest_length,
            i.tendon_force.value,
            i.tendon_force.rate,
            i.mtu_displacement.value,
            i.mtu_displacement.rate,
            i.active_force.value,
            i.active_force.rate,
            self.stepper.x2,
            self.stepper.step_hint,
        ];
        let ints: [i32; SERIAL_I32] = [p.drive, p.preset, p.alpha, self.warned_slack as i32, 0];
        reals
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
        ints.iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.len() != SERIAL_LEN {
            return Err(format!(
                "model data is {} bytes, expected {SERIAL_LEN}",
                bytes.len()
            ));
        }
        let (reals, ints) = bytes.split_at(SERIAL_F64 * 8);
        let r: Vec<f64> = reals
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect();
        let n: Vec<i32> = ints
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().unwrap_or([0; 4])))
            .collect();
        let params = Parameters {
            b: r[0],
            k2: r[1],
            k1: r[2],
            tendon_rest_length: r[3],
            muscle_rest_length: r[4],
            drive: n[0],
            preset: n[1],
            alpha: n[2],
        };
        for (vr, value) in [
            (vr::DRIVE, params.drive),
            (vr::PRESET, params.preset),
            (vr::TENDON_ALPHA, params.alpha),
        ] {
            if let Some(v) = variables::by_vr(vr) {
                check_item(v, value)?;
                if let Kind::Integer { min, max, .. } = v.kind {
                    if !(min..=max).contains(&value) {
                        return Err(format!("{} = {value} is out of range", v.name));
                    }
                }
            }
        }
        params.unit().validate().map_err(|e| e.to_string())?;
        params
            .explicit_unit()
            .validate()
            .map_err(|e| e.to_string())?;
        if !(r[11].is_finite() && r[12].is_finite()) {
            return Err("the muscle state is not finite".into());
        }
        let ramp = |k: usize| Ramp {
            value: r[k],
            rate: r[k + 1],
        };
        self.params = params;
        self.inputs = StepperInputs {
            tendon_force: ramp(5),
            mtu_displacement: ramp(7),
            active_force: ramp(9),
        };
        self.stepper = Stepper::new(params.unit(), params.drive());
        self.stepper.x2 = r[11];
        self.stepper.step_hint = r[12];
        self.warned_slack = n[3] != 0;
        self.outputs_stale = true;
        Ok(())
    }
}
