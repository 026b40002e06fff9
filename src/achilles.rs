//! The Achilles FMU's model: binds the variable table to the physics of
//! [`crate::model`]. This is the only file that knows both.

use crate::fmi2::{Context, Failure, Model};
use crate::model::inverse_dynamics::{
    self, AnkleLoads, FootMotion, FootSegment, GroundReaction, LeverArm, TendonLine, Turn,
};
use crate::model::{
    Drive, Muscle, MuscleTendon, Outputs, Ramp, StepError, Stepper, StepperInputs, Tendon,
    TendonExponent, PRESETS,
};
use crate::variables::{
    self, anthropometry, drive, lever, Causality, Kind, Variable, PRESET_CUSTOM,
};
use crate::vr;
use nalgebra::Vector2;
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
    anthropometry: i32,
    foot_mass: f64,
    foot_inertia: f64,
    foot_com: [f64; 2],
    body_mass: f64,
    foot_toe: [f64; 2],
    gravity: f64,
    lever: i32,
    moment_arm: f64,
    heel: [f64; 2],
    phi: f64,
    strain_warning: f64,
    contact_radius: f64,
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

    /// The muscle's drive: inverse dynamics feeds it a tendon force.
    fn stepper_drive(&self) -> Drive {
        if self.drive == drive::LENGTH {
            Drive::Length
        } else {
            Drive::Force
        }
    }

    fn foot(&self) -> FootSegment {
        if self.anthropometry == anthropometry::WINTER {
            FootSegment::winter(self.body_mass, Vector2::from(self.foot_toe))
        } else {
            FootSegment {
                mass: self.foot_mass,
                inertia: self.foot_inertia,
                com: Vector2::from(self.foot_com),
            }
        }
    }

    fn tendon_line(&self) -> TendonLine {
        let lever = if self.lever == lever::GEOMETRY {
            LeverArm::Geometry {
                heel: Vector2::from(self.heel),
            }
        } else {
            LeverArm::Fixed(self.moment_arm)
        };
        TendonLine::new(lever, self.phi)
    }

    /// Checks what the variable table's ranges cannot express.
    fn validate(&self) -> Result<(), String> {
        self.explicit_unit().validate().map_err(|e| e.to_string())?;
        self.unit().validate().map_err(|e| e.to_string())?;
        if self.moment_arm <= 0.0 {
            return Err(format!(
                "tendon.momentArm = {} is invalid: it must be > 0 m",
                self.moment_arm
            ));
        }
        Ok(())
    }

    /// Checks that only matter when the inverse dynamics runs.
    fn validate_inverse_dynamics(&self) -> Result<(), String> {
        if self.anthropometry == anthropometry::WINTER {
            if self.body_mass <= 0.0 {
                return Err(format!(
                    "body.mass = {} is invalid: Winter's table needs a mass > 0 kg",
                    self.body_mass
                ));
            }
            if Vector2::from(self.foot_toe).norm() == 0.0 {
                return Err(
                    "foot.toe.x = foot.toe.y = 0: Winter's foot segment has no length".into(),
                );
            }
        }
        let r = inverse_dynamics::solve(
            &self.foot(),
            &self.tendon_line(),
            self.gravity,
            &FootMotion::default(),
            &GroundReaction::default(),
        )
        .lever_arm;
        if r < 1e-4 {
            return Err(format!(
                "the tendon line passes {r} m from the ankle: heel.x, heel.y and tendon.phi give no lever"
            ));
        }
        Ok(())
    }
}

/// The inputs in the order of [`Inputs::ramps`].
const INPUT_VRS: [u32; 15] = [
    vr::TENDON_FORCE_IN,
    vr::MTU_LENGTH_CHANGE,
    vr::MUSCLE_ACTIVE_FORCE,
    vr::GRF_X,
    vr::GRF_Y,
    vr::COP_X,
    vr::COP_Y,
    vr::GRF_TORQUE,
    vr::ANKLE_X,
    vr::ANKLE_Y,
    vr::FOOT_ANGLE,
    vr::FOOT_OMEGA,
    vr::FOOT_ALPHA,
    vr::FOOT_COM_AX,
    vr::FOOT_COM_AY,
];

/// The slot of foot.angle.
const FOOT_ANGLE: usize = INPUT_SLOT[vr::FOOT_ANGLE as usize] as usize;

/// `INPUT_SLOT[vr]`: the position of input `vr` in [`INPUT_VRS`] (`NO_SLOT`: none),
/// derived from that list at compile time.
const INPUT_SLOT: [u8; input_slot_len()] = {
    let mut table = [NO_SLOT; input_slot_len()];
    let mut i = 0;
    while i < INPUT_VRS.len() {
        table[INPUT_VRS[i] as usize] = i as u8;
        i += 1;
    }
    table
};
const NO_SLOT: u8 = u8::MAX;

const fn input_slot_len() -> usize {
    let mut max = 0;
    let mut i = 0;
    while i < INPUT_VRS.len() {
        if INPUT_VRS[i] > max {
            max = INPUT_VRS[i];
        }
        i += 1;
    }
    max as usize + 1
}

/// Every input's value and first derivative over the next step, in the order
/// of [`INPUT_VRS`] (a flat array keeps the per-step checks cheap).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Inputs {
    ramps: [Ramp; INPUT_VRS.len()],
    /// A derivative has been set since instantiation (else every rate is 0
    /// and advancing the ramps can be skipped).
    ramped: bool,
    /// Bit i is set while input i's value is NaN, infinite or beyond
    /// [`MAX_MAGNITUDE`], so that fmi2DoStep checks all inputs at once.
    /// (Derivatives beyond it are refused when set.)
    bad_values: u16,
}

/// `mask` with bit `i` set to `on`.
#[inline]
fn with_bit(mask: u16, i: usize, on: bool) -> u16 {
    (mask & !(1 << i)) | (u16::from(on) << i)
}

impl Inputs {
    /// The slot of input `vr`.
    #[inline]
    fn slot(vr: u32) -> Option<usize> {
        let slot = *INPUT_SLOT.get(usize::try_from(vr).ok()?)?;
        (slot != NO_SLOT).then_some(usize::from(slot))
    }

    /// Sets input `i` to `value`, held (a derivative set later ramps it).
    #[inline]
    fn set_value(&mut self, i: usize, value: f64) {
        self.ramps[i] = Ramp::held(value);
        self.bad_values = with_bit(self.bad_values, i, !usable(value));
    }

    /// Sets the derivative of input `i`; `false` (and nothing set) if it is
    /// beyond ±[`MAX_MAGNITUDE`].
    #[inline]
    fn set_rate(&mut self, i: usize, rate: f64) -> bool {
        if !usable(rate) {
            return false;
        }
        self.ramps[i].rate = rate;
        self.ramped = true;
        true
    }

    fn get(&self, vr: u32) -> Option<Ramp> {
        Self::slot(vr).map(|i| self.ramps[i])
    }

    /// The first input whose value is not usable, and that value.
    #[inline]
    fn first_non_finite(&self) -> Option<(u32, f64)> {
        if self.bad_values == 0 {
            return None;
        }
        let i = self.bad_values.trailing_zeros() as usize;
        Some((INPUT_VRS[i], self.ramps[i].value))
    }

    /// Moves every input along its ramp by `h` seconds.
    fn advance(&mut self, h: f64) {
        if !self.ramped {
            return;
        }
        for (i, ramp) in self.ramps.iter_mut().enumerate() {
            ramp.value = ramp.at(h);
            // a steep ramp can leave the usable range
            self.bad_values |= u16::from(!usable(ramp.value)) << i;
        }
    }

    /// The ground reaction and foot motion after `s` seconds of the step
    /// (slots as in [`INPUT_VRS`]).
    fn ground_and_motion(&self, s: f64) -> (GroundReaction, FootMotion) {
        // (at s = 0 the values themselves: value + rate·0 would cost a multiply-add each)
        let u = |i: usize| {
            let ramp = &self.ramps[i];
            if s == 0.0 {
                ramp.value
            } else {
                ramp.at(s)
            }
        };
        (
            GroundReaction {
                force: Vector2::new(u(3), u(4)),
                cop: Vector2::new(u(5), u(6)),
                torque: u(7),
            },
            FootMotion {
                ankle: Vector2::new(u(8), u(9)),
                angle: u(10),
                alpha: u(12),
                com_acceleration: Vector2::new(u(13), u(14)),
            },
        )
    }

    /// The muscle's inputs, with `tendon_force` as the imposed tendon force
    /// (slots as in [`INPUT_VRS`]).
    fn muscle(&self, tendon_force: Ramp) -> StepperInputs {
        StepperInputs {
            tendon_force,
            mtu_displacement: self.mtu_displacement(),
            active_force: self.ramps[2],
        }
    }

    /// The imposed MTU displacement input `mtu.lengthChange`.
    fn mtu_displacement(&self) -> Ramp {
        self.ramps[1]
    }

    /// The imposed tendon force input `tendon.forceIn`.
    fn tendon_force(&self) -> Ramp {
        self.ramps[0]
    }
}

/// Everything the FMU reports, for the present state and inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Report {
    muscle: Outputs,
    ankle: AnkleLoads,
}

impl Report {
    /// The value of output `vr`, if it is one.
    #[inline]
    fn output(&self, vr: u32) -> Option<f64> {
        let (m, a) = (&self.muscle, &self.ankle);
        Some(match vr {
            vr::TENDON_FORCE => m.tendon_force,
            vr::MTU_DISPLACEMENT => m.mtu_displacement,
            vr::MUSCLE_ELONGATION => m.muscle_elongation,
            vr::MUSCLE_VELOCITY => m.muscle_velocity,
            vr::TENDON_ELONGATION => m.tendon_elongation,
            vr::TENDON_STRAIN => m.tendon_strain,
            vr::TENDON_LENGTH => m.tendon_length,
            vr::MUSCLE_LENGTH => m.muscle_length,
            vr::ANKLE_MOMENT => a.moment,
            vr::ANKLE_FORCE_X => a.joint_force.x,
            vr::ANKLE_FORCE_Y => a.joint_force.y,
            vr::ANKLE_CONTACT_FORCE_X => a.contact_force.x,
            vr::ANKLE_CONTACT_FORCE_Y => a.contact_force.y,
            vr::TENDON_LEVER_ARM => a.lever_arm,
            _ => return None,
        })
    }
}

/// One FMU instance's model data.
#[derive(Debug, Clone, PartialEq)]
pub struct Achilles {
    params: Parameters,
    inputs: Inputs,
    stepper: Stepper,
    /// The foot and tendon line the parameters describe (kept, not rebuilt each step).
    segment: (FootSegment, TendonLine),
    report: Report,
    /// `report` must be recomputed before it is read.
    report_stale: bool,
    /// The inverse dynamics at the present input values, once solved. A step
    /// leaves its end loads here, so that neither the outputs nor the next step
    /// solve again unless an input value (or a parameter) is set in between.
    loads_now: Option<AnkleLoads>,
    /// The foot's rotation by foot.angle: from its sine and cosine when the
    /// angle is set, then turned along with the angle's ramp by a small-angle
    /// series, so that a step evaluates no trigonometric function. It is part
    /// of the state (serialized), so that a restored instance continues exactly.
    foot_turn: Turn,
    /// A negative tendon force has been reported (once per instance).
    warned_slack: bool,
    /// The strain is above `tendon.strainWarning` (reported when it rises).
    strain_alarm: bool,
    /// `tendon.strainWarning` as a tendon elongation and as the force that
    /// stretches the tendon so far (the law is monotonic): a step compares the
    /// force or elongation it has instead of computing the strain.
    strain_limit: (f64, f64),
    /// The ground reaction acts off the foot (reported when it starts).
    contact_alarm: bool,
}

impl Achilles {
    fn inputs_finite(&self) -> bool {
        self.inputs.first_non_finite().is_none()
    }

    /// The foot's rotation after `s` seconds of the step.
    fn foot_turn(&self, s: f64) -> Turn {
        let rate = self.inputs.ramps[FOOT_ANGLE].rate;
        if rate == 0.0 || s == 0.0 {
            self.foot_turn
        } else {
            self.foot_turn * inverse_dynamics::turn_by(rate * s)
        }
    }

    fn ankle_loads(&self, s: f64) -> AnkleLoads {
        self.ankle_loads_turned(s, &self.foot_turn(s))
    }

    /// The loads after `s` seconds, with the foot's rotation then.
    fn ankle_loads_turned(&self, s: f64, turn: &Turn) -> AnkleLoads {
        let (ground, motion) = self.inputs.ground_and_motion(s);
        let (foot, tendon) = &self.segment;
        inverse_dynamics::solve_turned(foot, tendon, self.params.gravity, &motion, &ground, turn)
    }

    /// The inverse dynamics at the present input values (solved once, then cached).
    #[inline]
    fn loads_now(&mut self) -> &AnkleLoads {
        if self.loads_now.is_none() {
            self.loads_now = Some(self.ankle_loads(0.0));
        }
        // (filled just above: the default is never used)
        self.loads_now.get_or_insert_with(AnkleLoads::default)
    }

    #[inline]
    fn report(&mut self) -> &Report {
        // With a non-finite input the outputs stay those of the last valid
        // inputs (the setter warned, and fmi2DoStep refuses to step).
        if self.report_stale && self.inputs_finite() {
            let ankle = *self.loads_now();
            let tendon_force = if self.params.drive == drive::INVERSE_DYNAMICS {
                Ramp::held(ankle.tendon_demand)
            } else {
                self.inputs.tendon_force()
            };
            self.report = Report {
                muscle: self.stepper.outputs(&self.inputs.muscle(tendon_force)),
                ankle,
            };
            self.report_stale = false;
        }
        &self.report
    }

    /// Rebuilds the stepper's unit after a parameter change (only before
    /// initialization, when the state is still at rest).
    fn apply_parameters(&mut self) {
        self.stepper.unit = self.params.unit();
        self.stepper.drive = self.params.stepper_drive();
        self.segment = (self.params.foot(), self.params.tendon_line());
        let tendon = self.stepper.unit.tendon;
        let elongation = self.params.strain_warning * tendon.rest_length;
        self.strain_limit = (elongation, tendon.force(elongation));
        self.report_stale = true;
        self.loads_now = None;
    }

    fn parameter_mut(&mut self, vr: u32) -> Option<&mut f64> {
        let p = &mut self.params;
        Some(match vr {
            vr::MUSCLE_B => &mut p.b,
            vr::MUSCLE_K2 => &mut p.k2,
            vr::TENDON_K1 => &mut p.k1,
            vr::TENDON_REST_LENGTH => &mut p.tendon_rest_length,
            vr::MUSCLE_REST_LENGTH => &mut p.muscle_rest_length,
            vr::FOOT_MASS => &mut p.foot_mass,
            vr::FOOT_INERTIA => &mut p.foot_inertia,
            vr::FOOT_COM_X => &mut p.foot_com[0],
            vr::FOOT_COM_Y => &mut p.foot_com[1],
            vr::BODY_MASS => &mut p.body_mass,
            vr::FOOT_TOE_X => &mut p.foot_toe[0],
            vr::FOOT_TOE_Y => &mut p.foot_toe[1],
            vr::GRAVITY => &mut p.gravity,
            vr::TENDON_MOMENT_ARM => &mut p.moment_arm,
            vr::HEEL_X => &mut p.heel[0],
            vr::HEEL_Y => &mut p.heel[1],
            vr::TENDON_PHI => &mut p.phi,
            vr::TENDON_STRAIN_WARNING => &mut p.strain_warning,
            vr::FOOT_CONTACT_RADIUS => &mut p.contact_radius,
            _ => return None,
        })
    }

    fn integer_mut(&mut self, vr: u32) -> Option<&mut i32> {
        let p = &mut self.params;
        Some(match vr {
            vr::DRIVE => &mut p.drive,
            vr::PRESET => &mut p.preset,
            vr::TENDON_ALPHA => &mut p.alpha,
            vr::ANTHROPOMETRY => &mut p.anthropometry,
            vr::TENDON_LEVER => &mut p.lever,
            _ => return None,
        })
    }

    fn assign_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        if let Some(parameter) = self.parameter_mut(vr) {
            *parameter = value;
            self.apply_parameters();
            return Ok(());
        }
        self.set_input(vr, value)
    }

    /// Sets input `vr`; a value set without a derivative is held over the next step.
    #[inline]
    fn set_input(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let i = Inputs::slot(vr).ok_or_else(|| format!("value reference {vr} cannot be set"))?;
        self.inputs.set_value(i, value);
        if i == FOOT_ANGLE {
            self.foot_turn = Turn::new(value);
        }
        self.report_stale = true;
        self.loads_now = None;
        Ok(())
    }

    fn assign_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
        let parameter = self
            .integer_mut(vr)
            .ok_or_else(|| format!("value reference {vr} cannot be set"))?;
        *parameter = value;
        self.apply_parameters();
        Ok(())
    }

    /// Warns about an input value that the step will refuse or treat specially.
    #[cold]
    fn warn_about_input(&mut self, variable: &Variable, value: f64, cx: &mut Context) {
        if !usable(value) {
            cx.warning(format!(
                "{} = {value} is not finite or beyond ±{MAX_MAGNITUDE:e}: fmi2DoStep will refuse \
                 to step until it is",
                variable.name
            ));
        } else if variable.vr == vr::TENDON_FORCE_IN && value < 0.0 && !self.warned_slack {
            self.warned_slack = true;
            cx.warning(format!(
                "tendon.forceIn = {value} N < 0: a tendon cannot push, so it is treated as slack (0 N); \
                 this is reported once per instance"
            ));
        }
    }

    /// Sets a Real parameter: on a trial copy, which must pass validation.
    /// (Out of line: the copy's large stack frame would otherwise weigh on
    /// every input set.)
    #[inline(never)]
    fn set_parameter(&mut self, variable: &Variable, value: f64) -> Result<(), String> {
        if !usable(value) {
            return Err(format!(
                "{} = {value} is implausibly large (|value| > {MAX_MAGNITUDE:e} in SI)",
                variable.name
            ));
        }
        let mut candidate = self.clone();
        candidate.assign_real(variable.vr, value)?;
        candidate.params.validate()?;
        *self = candidate;
        Ok(())
    }

    /// Warns (fmi2Warning) when the tendon strain rises above its threshold
    /// and when a ground reaction acts off the foot, once per excursion.
    /// `tendon_force` is the force the step imposed at its end (force drive).
    fn check_sanity(&mut self, t: f64, tendon_force: f64, cx: &mut Context) {
        let (limit_elongation, limit_force) = self.strain_limit;
        let over = match self.stepper.drive {
            Drive::Force => tendon_force > limit_force,
            Drive::Length => {
                self.inputs.mtu_displacement().value - self.stepper.x2 > limit_elongation
            }
        };
        if over {
            if !self.strain_alarm {
                let end = self.inputs.muscle(Ramp::held(tendon_force));
                let (strain, limit) =
                    (self.stepper.tendon_strain(&end), self.params.strain_warning);
                cx.warning(format!(
                    "at t = {t} s the tendon strain is {:.2} %, above tendon.strainWarning = {:.2} % \
                     (tendons start to fail at 6-10 %)",
                    strain * 100.0,
                    limit * 100.0
                ));
            }
            self.strain_alarm = true;
        } else {
            self.strain_alarm = false;
        }
        if self.params.drive != drive::INVERSE_DYNAMICS {
            return;
        }
        // Squared magnitudes: no square roots on the path of every step.
        let (ground, motion) = self.inputs.ground_and_motion(0.0);
        let force2 = ground.force.norm_squared();
        let distance2 = (ground.cop - motion.ankle).norm_squared();
        let radius = self.params.contact_radius;
        if force2 > CONTACT_FORCE_N * CONTACT_FORCE_N && distance2 > radius * radius {
            if !self.contact_alarm {
                let (force, distance) = (force2.sqrt(), distance2.sqrt());
                cx.warning(format!(
                    "at t = {t} s a ground reaction of {force:.1} N acts {distance:.3} m from the ankle, \
                     farther than foot.contactRadius = {} m: is the foot off the ground, or the centre of \
                     pressure wrong?",
                    self.params.contact_radius
                ));
            }
            self.contact_alarm = true;
        } else {
            self.contact_alarm = false;
        }
    }

    fn describe(&self) -> String {
        let p = &self.params;
        let u = p.unit();
        let source = match p.preset() {
            Some(preset) => format!(
                "preset {} (overrides muscle.b, muscle.k2, tendon.k1, tendon.restLength)",
                preset.name
            ),
            None => "preset custom".to_string(),
        };
        let mut s = format!(
            "drive {}, {source}: b = {} N.s/m ({} N.s/mm), k2 = {} N/m ({} N/mm), k1 = {} N/m ({} N/mm), \
             alpha = {}, l_AT0 = {} m, l_GM0 = {} m",
            item_name("Drive", p.drive),
            u.muscle.b,
            u.muscle.b * 1e-3,
            u.muscle.k2,
            u.muscle.k2 * 1e-3,
            u.tendon.k1,
            u.tendon.k1 * 1e-3,
            u.tendon.alpha.as_int(),
            u.tendon.rest_length,
            u.muscle.rest_length
        );
        if p.drive == drive::INVERSE_DYNAMICS {
            let foot = p.foot();
            s.push_str(&format!(
                "; foot ({}): m = {} kg, I = {} kg.m2, COM = ({}, {}) m; lever {}: r = {} m",
                item_name("Anthropometry", p.anthropometry),
                foot.mass,
                foot.inertia,
                foot.com.x,
                foot.com.y,
                item_name("Lever", p.lever),
                self.ankle_loads(0.0).lever_arm
            ));
        }
        s
    }
}

fn item_name(type_name: &str, value: i32) -> &'static str {
    variables::ENUMERATIONS
        .iter()
        .find(|e| e.name == type_name)
        .and_then(|e| e.items.get(usize::try_from(value - 1).ok()?))
        .map_or("?", |(name, _)| name)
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

/// Checks an Integer or Enumeration value against the table.
fn check_integer(variable: &Variable, value: i32) -> Result<(), String> {
    match variable.kind {
        Kind::Enumeration { type_name, .. } => {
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
        Kind::Integer { min, max, .. } if !(min..=max).contains(&value) => {
            return Err(format!(
                "{} = {value} is outside its range {min}..{max}",
                variable.name
            ));
        }
        _ => {}
    }
    Ok(())
}

/// Inputs and parameters beyond this magnitude (SI) are refused: no physical
/// value is near it, and products of such values overflow to inf or NaN.
const MAX_MAGNITUDE: f64 = 1e12;

/// Whether `x` is finite and within ±[`MAX_MAGNITUDE`].
fn usable(x: f64) -> bool {
    x.abs() <= MAX_MAGNITUDE
}

/// A ground reaction above this (N) counts as foot contact for the sanity check.
const CONTACT_FORCE_N: f64 = 20.0;

/// Reads little-endian values off the front of a byte slice.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn f64(&mut self) -> Result<f64, String> {
        let (head, rest) = self
            .0
            .split_first_chunk::<8>()
            .ok_or("model data is truncated")?;
        self.0 = rest;
        Ok(f64::from_le_bytes(*head))
    }

    fn i32(&mut self) -> Result<i32, String> {
        let (head, rest) = self
            .0
            .split_first_chunk::<4>()
            .ok_or("model data is truncated")?;
        self.0 = rest;
        Ok(i32::from_le_bytes(*head))
    }
}

impl Model for Achilles {
    const GUID: &'static str = crate::GUID;

    fn variables() -> &'static [Variable] {
        variables::VARIABLES
    }

    fn variable(vr: u32) -> Option<&'static Variable> {
        crate::variable(vr)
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
            anthropometry: anthropometry::EXPLICIT,
            foot_mass: nan,
            foot_inertia: nan,
            foot_com: [nan; 2],
            body_mass: nan,
            foot_toe: [nan; 2],
            gravity: nan,
            lever: lever::FIXED,
            moment_arm: nan,
            heel: [nan; 2],
            phi: nan,
            strain_warning: nan,
            contact_radius: nan,
        };
        let mut model = Achilles {
            params,
            inputs: Inputs::default(),
            stepper: Stepper::new(params.unit(), params.stepper_drive()),
            segment: (params.foot(), params.tendon_line()),
            report: Report::default(),
            report_stale: true,
            loads_now: None,
            foot_turn: Turn::identity(),
            warned_slack: false,
            strain_alarm: false,
            strain_limit: (f64::NAN, f64::NAN),
            contact_alarm: false,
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

    #[inline]
    fn get_real(&mut self, variable: &'static Variable) -> Result<f64, String> {
        let vr = variable.vr;
        // Outputs first: they are what a master reads every step.
        if variable.causality == Causality::Output {
            return self
                .report()
                .output(vr)
                .ok_or_else(|| format!("output {} is not bound", variable.name));
        }
        // b, k2, k1 and l_AT0 report the values in use (a preset's, if selected).
        let unit = || self.params.unit();
        match vr {
            vr::MUSCLE_B => return Ok(unit().muscle.b),
            vr::MUSCLE_K2 => return Ok(unit().muscle.k2),
            vr::TENDON_K1 => return Ok(unit().tendon.k1),
            vr::TENDON_REST_LENGTH => return Ok(unit().tendon.rest_length),
            _ => {}
        }
        if let Some(input) = self.inputs.get(vr) {
            return Ok(input.value);
        }
        self.parameter_mut(vr)
            .map(|p| *p)
            .ok_or_else(|| format!("value reference {vr} has no Real value"))
    }

    fn get_integer(&mut self, variable: &'static Variable) -> Result<i32, String> {
        self.integer_mut(variable.vr)
            .map(|v| *v)
            .ok_or_else(|| format!("{} has no Integer value", variable.name))
    }

    #[inline]
    fn set_real(
        &mut self,
        variable: &'static Variable,
        value: f64,
        cx: &mut Context,
    ) -> Result<(), String> {
        if variable.causality == Causality::Parameter {
            return self.set_parameter(variable, value);
        }
        if !usable(value)
            || (variable.vr == vr::TENDON_FORCE_IN && value < 0.0 && !self.warned_slack)
        {
            self.warn_about_input(variable, value, cx);
        }
        self.set_input(variable.vr, value)
    }

    fn set_integer(
        &mut self,
        variable: &'static Variable,
        value: i32,
        _cx: &mut Context,
    ) -> Result<(), String> {
        check_integer(variable, value)?;
        self.assign_integer(variable.vr, value)
    }

    #[inline]
    fn set_real_input_derivative(
        &mut self,
        variable: &'static Variable,
        value: f64,
    ) -> Result<(), String> {
        // Only the rate changes: the outputs and the loads now stay as they are.
        let i = Inputs::slot(variable.vr)
            .ok_or_else(|| format!("{} is not a Real input", variable.name))?;
        if self.inputs.set_rate(i, value) {
            Ok(())
        } else {
            Err(format!(
                "the derivative of {} = {value} is implausibly large (|value| > {MAX_MAGNITUDE:e} in SI)",
                variable.name
            ))
        }
    }

    fn exit_initialization_mode(&mut self, cx: &mut Context) -> Result<(), String> {
        self.params.validate()?;
        if self.params.drive == drive::INVERSE_DYNAMICS {
            self.params.validate_inverse_dynamics()?;
        }
        if cx.wants_info() {
            cx.info(self.describe());
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, cx: &mut Context) -> Result<(), Failure> {
        if let Some((vr, value)) = self.inputs.first_non_finite() {
            let name = variables::by_vr(vr).map_or("?", |v| v.name);
            return Err(Failure::Discard(format!(
                "at t = {t} s: input {name} is {value}; the step was not taken"
            )));
        }
        // The inverse-dynamics drive imposes the tendon force −M/r, ramped
        // linearly from now to the end of the step (the stepper clamps it at 0).
        let inverse_dynamics = self.params.drive == drive::INVERSE_DYNAMICS;
        let end_turn = self.foot_turn(h);
        let mut end_loads = None;
        let tendon_force = if inverse_dynamics {
            let start = self.loads_now().tendon_demand;
            let end = end_loads
                .insert(self.ankle_loads_turned(h, &end_turn))
                .tendon_demand;
            Ramp {
                value: start,
                rate: (end - start) / h,
            }
        } else {
            self.inputs.tendon_force()
        };
        let muscle = self.inputs.muscle(tendon_force);
        match self.stepper.step(&muscle, h) {
            Ok(()) => {
                // The inputs follow their ramps to t + h, where the outputs now
                // belong, and so do the loads at the end of the step.
                self.foot_turn = end_turn;
                self.inputs.advance(h);
                self.report_stale = true;
                if end_loads.is_some() {
                    self.loads_now = end_loads;
                } else if self.inputs.ramped {
                    self.loads_now = None; // the inputs moved on
                }
                self.check_sanity(t + h, muscle.tendon_force.at(h), cx);
                Ok(())
            }
            Err(e @ StepError::NonFiniteInput { .. }) => {
                Err(Failure::Discard(format!("at t = {t} s: {e}")))
            }
            Err(e) => Err(Failure::Discard(format!("at t = {t} s, h = {h} s: {e}"))),
        }
    }

    /// Layout: for every parameter and input of the variable table, in table
    /// order, its value as set (Reals as f64, Integers as i32; inputs also
    /// their derivative); then x2, the solver's step hint, the foot's rotation
    /// (cos, sin) and one word of flags.
    fn serialize(&self, out: &mut Vec<u8>) {
        let mut me = self.clone();
        for v in variables::VARIABLES {
            match (v.causality, v.kind) {
                (Causality::Output, _) => {}
                (_, Kind::Integer { .. } | Kind::Enumeration { .. }) => {
                    let value = me.integer_mut(v.vr).map_or(0, |x| *x);
                    out.extend_from_slice(&value.to_le_bytes());
                }
                (Causality::Parameter, Kind::Real { .. }) => {
                    let value = me.parameter_mut(v.vr).map_or(f64::NAN, |x| *x);
                    out.extend_from_slice(&value.to_le_bytes());
                }
                (Causality::Input, Kind::Real { .. }) => {
                    let ramp = me.inputs.get(v.vr).unwrap_or_default();
                    out.extend_from_slice(&ramp.value.to_le_bytes());
                    out.extend_from_slice(&ramp.rate.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&self.stepper.x2.to_le_bytes());
        out.extend_from_slice(&self.stepper.step_hint.to_le_bytes());
        out.extend_from_slice(&self.foot_turn.cos_angle().to_le_bytes());
        out.extend_from_slice(&self.foot_turn.sin_angle().to_le_bytes());
        let flags = self.warned_slack as i32
            | (self.strain_alarm as i32) << 1
            | (self.contact_alarm as i32) << 2;
        out.extend_from_slice(&flags.to_le_bytes());
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut model = Self::instantiate(None);
        let mut r = Reader(bytes);
        for v in variables::VARIABLES {
            match (v.causality, v.kind) {
                (Causality::Output, _) => {}
                (_, Kind::Integer { .. } | Kind::Enumeration { .. }) => {
                    let value = r.i32()?;
                    check_integer(v, value)?;
                    model.assign_integer(v.vr, value)?;
                }
                (Causality::Parameter, Kind::Real { .. }) => {
                    let value = r.f64()?;
                    let (min, max) = match v.kind {
                        Kind::Real { min, max, .. } => (min, max),
                        _ => (None, None),
                    };
                    if !usable(value)
                        || min.is_some_and(|m| value < m)
                        || max.is_some_and(|m| value > m)
                    {
                        return Err(format!("{} = {value} is out of its range", v.name));
                    }
                    model.assign_real(v.vr, value)?;
                }
                (Causality::Input, Kind::Real { .. }) => {
                    let (value, rate) = (r.f64()?, r.f64()?);
                    let i = Inputs::slot(v.vr).ok_or("an input of the table has no slot")?;
                    model.inputs.set_value(i, value);
                    if rate != 0.0 && !model.inputs.set_rate(i, rate) {
                        return Err(format!("the derivative of {} is out of range", v.name));
                    }
                }
            }
        }
        model.params.validate()?;
        let (x2, hint) = (r.f64()?, r.f64()?);
        let (cos, sin, warned) = (r.f64()?, r.f64()?, r.i32()?);
        if !r.0.is_empty() {
            return Err(format!("model data has {} bytes too many", r.0.len()));
        }
        if !(x2.is_finite() && hint.is_finite()) {
            return Err("the muscle state is not finite".into());
        }
        // a turn, as far as the rounding of many small turns can have taken it
        if !((cos * cos + sin * sin) - 1.0).abs().le(&1e-9) {
            return Err(format!(
                "the foot's rotation (cos, sin) = ({cos}, {sin}) is not a rotation"
            ));
        }
        model.stepper.x2 = x2;
        model.stepper.step_hint = hint;
        model.foot_turn = Turn::from_cos_sin_unchecked(cos, sin);
        model.warned_slack = warned & 1 != 0;
        model.strain_alarm = warned & 2 != 0;
        model.contact_alarm = warned & 4 != 0;
        model.report_stale = true;
        *self = model;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_input_of_the_table_has_a_slot_and_no_other() {
        let table: Vec<u32> = variables::VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| v.vr)
            .collect();
        for (i, vr) in INPUT_VRS.iter().enumerate() {
            assert_eq!(Inputs::slot(*vr), Some(i), "vr {vr}");
        }
        let mut slots = INPUT_VRS.to_vec();
        slots.sort_unstable();
        let mut table_sorted = table.clone();
        table_sorted.sort_unstable();
        assert_eq!(slots, table_sorted);
    }

    #[test]
    fn every_parameter_and_output_of_the_table_is_bound() {
        let mut model = Achilles::instantiate(None);
        for v in variables::VARIABLES {
            match v.kind {
                Kind::Real { .. } => {
                    let value = model
                        .get_real(v)
                        .unwrap_or_else(|e| panic!("{}: {e}", v.name));
                    assert!(value.is_finite(), "{} = {value}", v.name);
                }
                Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => {
                    assert_eq!(model.get_integer(v), Ok(start), "{}", v.name);
                }
            }
            if let Kind::Real {
                start: Some(start), ..
            } = v.kind
            {
                if v.causality != Causality::Output {
                    assert_eq!(model.get_real(v), Ok(start), "{} start", v.name);
                }
            }
        }
    }
}
