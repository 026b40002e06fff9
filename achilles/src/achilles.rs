//! The Achilles FMU's model: binds the variable table to the physics of
//! [`crate::model`]. This is the only file that knows both.

use crate::enumeration::{self, ActiveForceSource, Anthropometry, Geometry, Lever, Preset};
use crate::model::drive::{self as drives, Source, Uses};
use crate::model::inverse_dynamics::{
    self, AnkleLoads, FootMotion, FootSegment, GroundReaction, LeverArm, TendonLine, Turn,
};
use crate::model::joint::{self, Geometry as JointGeometry};
use crate::model::{activation, presets};
use crate::model::{
    ActivationDynamics, ActivationForm, ActiveForce, Drive, Muscle, MuscleTendon, Outputs, Ramp,
    StepError, Stepper, StepperInputs, Tendon, TendonExponent,
};
use crate::{input, integer, output, parameter};
use fmi2::access::Entry;
use fmi2::table::{Causality, Kind};
use fmi2::{Context, Failure, Model};
use nalgebra::Vector2;
use std::path::Path;

/// The parameters as the master set them. Every one is found by its name in
/// the table: the Reals by their slot (`crate::parameter::*`), the Integers
/// and Enumerations by theirs (`crate::integer::*`), the Enumerations as the
/// Rust enums generated from the table (`crate::enumeration::*`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Parameters {
    reals: [f64; parameter::COUNT],
    drive: enumeration::Drive,
    /// The drive that runs (`drive.used`): `drive`, or what `auto` resolved to
    /// at fmi2ExitInitializationMode (force before).
    used: Source,
    preset: Preset,
    alpha: i32,
    anthropometry: Anthropometry,
    lever: Lever,
    geometry: Geometry,
    active_force_source: ActiveForceSource,
    activation_dynamics: enumeration::ActivationDynamics,
}

impl Parameters {
    /// The Real parameter in `slot` (`crate::parameter::*`).
    #[inline]
    fn real(&self, slot: usize) -> f64 {
        self.reals[slot]
    }

    /// The point whose coordinates are the Real parameters in slots `x` and `y`.
    fn point(&self, x: usize, y: usize) -> Vector2<f64> {
        Vector2::new(self.reals[x], self.reals[y])
    }

    /// The Integer or Enumeration parameter in `slot` (`crate::integer::*`).
    fn integer(&self, slot: usize) -> Option<i32> {
        Some(match slot {
            integer::DRIVE => self.drive.into(),
            integer::DRIVE_USED => drive_item(self.used).into(),
            integer::PRESET => self.preset.into(),
            integer::TENDON_ALPHA => self.alpha,
            integer::ANTHROPOMETRY => self.anthropometry.into(),
            integer::TENDON_LEVER => self.lever.into(),
            integer::MTU_GEOMETRY => self.geometry.into(),
            integer::MUSCLE_ACTIVE_FORCE_SOURCE => self.active_force_source.into(),
            integer::MUSCLE_ACTIVATION_DYNAMICS => self.activation_dynamics.into(),
            _ => return None,
        })
    }

    /// Sets the Integer or Enumeration parameter in `slot` (the layer has
    /// checked the value against the table).
    fn set_integer(&mut self, slot: usize, value: i32) -> Result<(), String> {
        match slot {
            integer::DRIVE => {
                self.drive = value.try_into()?;
                self.used = source_of(self.drive).unwrap_or(Source::Force);
            }
            // (only the layer's own restore sets it: fmi2SetInteger refuses a calculated parameter)
            integer::DRIVE_USED => {
                let item: enumeration::Drive = value.try_into()?;
                self.used = source_of(item).ok_or("auto is no drive that runs")?;
            }
            integer::PRESET => self.preset = value.try_into()?,
            integer::TENDON_ALPHA => self.alpha = value,
            integer::ANTHROPOMETRY => self.anthropometry = value.try_into()?,
            integer::TENDON_LEVER => self.lever = value.try_into()?,
            integer::MTU_GEOMETRY => self.geometry = value.try_into()?,
            integer::MUSCLE_ACTIVE_FORCE_SOURCE => self.active_force_source = value.try_into()?,
            integer::MUSCLE_ACTIVATION_DYNAMICS => self.activation_dynamics = value.try_into()?,
            _ => return Err(format!("Integer slot {slot} is bound to no parameter")),
        }
        Ok(())
    }

    /// The unit described by the explicit parameters.
    fn explicit_unit(&self) -> MuscleTendon {
        use parameter::*;
        MuscleTendon {
            muscle: Muscle {
                b: self.real(MUSCLE_B),
                k2: self.real(MUSCLE_K2),
                rest_length: self.real(MUSCLE_REST_LENGTH),
            },
            tendon: Tendon {
                k1: self.real(TENDON_K1),
                alpha: TendonExponent::from_int(self.alpha.into())
                    .unwrap_or(TendonExponent::Linear),
                rest_length: self.real(TENDON_REST_LENGTH),
            },
        }
    }

    /// The thesis preset selected, if any: the one of the item's name.
    fn preset(&self) -> Option<&'static crate::model::Preset> {
        match self.preset {
            Preset::Custom => None,
            item => presets::by_name(item.name()),
        }
    }

    /// The unit in use: the preset's b, k2, k1 and l_AT0 when one is selected.
    fn unit(&self) -> MuscleTendon {
        let unit = self.explicit_unit();
        match self.preset() {
            Some(p) => p.apply(unit),
            None => unit,
        }
    }

    /// The muscle's drive: inverse dynamics feeds it a tendon force, the
    /// joint angles a displacement.
    fn stepper_drive(&self) -> Drive {
        match self.used {
            Source::Length | Source::Joint => Drive::Length,
            Source::Force | Source::InverseDynamics => Drive::Force,
        }
    }

    /// What decides which inputs are read.
    fn uses(&self) -> Uses {
        Uses {
            drive: self.used,
            auto: self.drive == enumeration::Drive::Auto,
            knee: self.geometry == Geometry::Gait2354,
            excitation: self.active_force_source == ActiveForceSource::Excitation,
        }
    }

    /// The activation dynamics: time constants and form (`muscle.activationDynamics`).
    fn activation(&self) -> ActivationDynamics {
        ActivationDynamics {
            activation_time: self.real(parameter::MUSCLE_ACTIVATION_TIME),
            deactivation_time: self.real(parameter::MUSCLE_DEACTIVATION_TIME),
            form: match self.activation_dynamics {
                enumeration::ActivationDynamics::Constant => ActivationForm::Constant,
                enumeration::ActivationDynamics::OpenSim => ActivationForm::OpenSim {
                    minimum_activation: self.real(parameter::MUSCLE_MINIMUM_ACTIVATION),
                },
            },
        }
    }

    /// Where F_CE comes from (`muscle.activeForceSource`).
    fn active_force(&self) -> ActiveForce {
        match self.active_force_source {
            ActiveForceSource::ActiveForce => ActiveForce::Input,
            ActiveForceSource::Excitation => ActiveForce::Activation {
                max_force: self.real(parameter::MUSCLE_MAX_FORCE),
            },
        }
    }

    /// The joint drive's geometry (`mtu.geometry`).
    fn joint_geometry(&self) -> JointGeometry {
        match self.geometry {
            Geometry::MomentArm => {
                JointGeometry::MomentArm(self.real(parameter::TENDON_MOMENT_ARM))
            }
            Geometry::Gait2354 => JointGeometry::Gait2354,
        }
    }

    /// The inverse dynamics drives the unit.
    fn inverse_dynamics(&self) -> bool {
        self.used == Source::InverseDynamics
    }

    fn foot(&self) -> FootSegment {
        use parameter::*;
        match self.anthropometry {
            Anthropometry::Winter => {
                FootSegment::winter(self.real(BODY_MASS), self.point(FOOT_TOE_X, FOOT_TOE_Y))
            }
            Anthropometry::Explicit => FootSegment {
                mass: self.real(FOOT_MASS),
                inertia: self.real(FOOT_INERTIA),
                com: self.point(FOOT_COM_X, FOOT_COM_Y),
            },
        }
    }

    fn tendon_line(&self) -> TendonLine {
        use parameter::*;
        let lever = match self.lever {
            Lever::Geometry => LeverArm::Geometry {
                heel: self.point(HEEL_X, HEEL_Y),
            },
            Lever::Fixed => LeverArm::Fixed(self.real(TENDON_MOMENT_ARM)),
        };
        TendonLine::new(lever, self.real(TENDON_PHI))
    }

    /// Checks what the variable table's ranges cannot express.
    fn validate(&self) -> Result<(), String> {
        self.explicit_unit().validate().map_err(|e| e.to_string())?;
        self.unit().validate().map_err(|e| e.to_string())?;
        self.activation().validate().map_err(|e| e.to_string())?;
        // (refused whichever form is chosen, so that a later switch to openSim cannot find it bad)
        activation::validate_minimum_activation(self.real(parameter::MUSCLE_MINIMUM_ACTIVATION))
            .map_err(|e| e.to_string())?;
        let max_force = self.real(parameter::MUSCLE_MAX_FORCE);
        if !(max_force >= 0.0 && max_force.is_finite()) {
            return Err(format!(
                "muscle.maxForce = {max_force} is invalid: it must be finite and >= 0 N"
            ));
        }
        let moment_arm = self.real(parameter::TENDON_MOMENT_ARM);
        if moment_arm <= 0.0 {
            return Err(format!(
                "tendon.momentArm = {moment_arm} is invalid: it must be > 0 m"
            ));
        }
        Ok(())
    }

    /// Checks that only matter when the inverse dynamics runs.
    fn validate_inverse_dynamics(&self) -> Result<(), String> {
        if self.anthropometry == Anthropometry::Winter {
            let body_mass = self.real(parameter::BODY_MASS);
            if body_mass <= 0.0 {
                return Err(format!(
                    "body.mass = {body_mass} is invalid: Winter's table needs a mass > 0 kg"
                ));
            }
            if self
                .point(parameter::FOOT_TOE_X, parameter::FOOT_TOE_Y)
                .norm()
                == 0.0
            {
                return Err(
                    "foot.toe.x = foot.toe.y = 0: Winter's foot segment has no length".into(),
                );
            }
        }
        let r = inverse_dynamics::solve(
            &self.foot(),
            &self.tendon_line(),
            self.real(parameter::GRAVITY),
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

/// The drive that the item `drive` names (`None`: auto).
fn source_of(item: enumeration::Drive) -> Option<Source> {
    Source::ALL.into_iter().find(|s| s.name() == item.name())
}

/// The item of `Drive` that names `source`.
fn drive_item(source: Source) -> enumeration::Drive {
    match source {
        Source::Force => enumeration::Drive::Force,
        Source::Length => enumeration::Drive::Length,
        Source::InverseDynamics => enumeration::Drive::InverseDynamics,
        Source::Joint => enumeration::Drive::Joint,
    }
}

/// The inputs in table order (their slots: `crate::input::*`).
const INPUTS: usize = input::COUNT;

/// Every input's start value, by slot: a set to another value gives the
/// input (`drive = auto`), or is refused where the input is not used.
const INPUT_STARTS: [f64; INPUTS] = input_starts();

/// The inputs whose values `set_real` judges beyond their being usable (it
/// warns of a negative tendon force, an excitation outside [0, 1], an angle
/// outside a fitted range): their sets always take the checked path.
const JUDGED_INPUTS: u32 = 1 << input::TENDON_FORCE_IN
    | 1 << input::MUSCLE_EXCITATION
    | 1 << input::ANKLE_ANGLE
    | 1 << input::KNEE_ANGLE;

const fn input_starts() -> [f64; INPUTS] {
    let variables = crate::variables::VARIABLES;
    let (mut starts, mut i, mut slot) = ([0.0; INPUTS], 0, 0);
    while i < variables.len() {
        if let (Causality::Input, Kind::Real { start, .. }) =
            (variables[i].causality, variables[i].kind)
        {
            starts[slot] = match start {
                Some(s) => s,
                None => panic!("an input without a start value"),
            };
            slot += 1;
        }
        i += 1;
    }
    starts
}

// (one bit per input in `Inputs::bad_values`)
const _: () = assert!(
    INPUTS <= u32::BITS as usize,
    "more inputs than bits in bad_values"
);

/// Every input's value and first derivative over the next step, by slot (a
/// flat array keeps the per-step checks cheap).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Inputs {
    ramps: [Ramp; INPUTS],
    /// A derivative has been set since instantiation (else every rate is 0
    /// and advancing the ramps can be skipped).
    ramped: bool,
    /// Bit i is set while input i's value is NaN, infinite or beyond
    /// [`MAX_MAGNITUDE`], so that fmi2DoStep checks all inputs at once.
    /// (Derivatives beyond it are refused when set.)
    bad_values: u32,
}

/// `mask` with bit `i` set to `on`.
#[inline]
fn with_bit(mask: u32, i: usize, on: bool) -> u32 {
    (mask & !(1 << i)) | (u32::from(on) << i)
}

impl Inputs {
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

    /// The first input whose value is not usable: its name and value.
    #[inline]
    fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        if self.bad_values == 0 {
            return None;
        }
        let i = self.bad_values.trailing_zeros() as usize;
        Some((input_name(i), self.ramps.get(i)?.value))
    }

    /// Moves every input along its ramp by `h` seconds.
    fn advance(&mut self, h: f64) {
        if !self.ramped {
            return;
        }
        for (i, ramp) in self.ramps.iter_mut().enumerate() {
            ramp.value = ramp.at(h);
            // a steep ramp can leave the usable range
            self.bad_values |= u32::from(!usable(ramp.value)) << i;
        }
    }

    /// The ground reaction and foot motion after `s` seconds of the step.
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
        use input::*;
        (
            GroundReaction {
                force: Vector2::new(u(GRF_X), u(GRF_Y)),
                cop: Vector2::new(u(COP_X), u(COP_Y)),
                torque: u(GRF_TORQUE),
            },
            FootMotion {
                ankle: Vector2::new(u(ANKLE_X), u(ANKLE_Y)),
                angle: u(FOOT_ANGLE),
                alpha: u(FOOT_ALPHA),
                com_acceleration: Vector2::new(u(FOOT_COM_AX), u(FOOT_COM_AY)),
            },
        )
    }

    /// The muscle's inputs, with `tendon_force` as the imposed tendon force
    /// and `mtu_displacement` as x1.
    fn muscle(&self, tendon_force: Ramp, mtu_displacement: Ramp) -> StepperInputs {
        StepperInputs {
            tendon_force,
            mtu_displacement,
            active_force: self.ramps[input::MUSCLE_ACTIVE_FORCE],
            excitation: self.ramps[input::MUSCLE_EXCITATION],
        }
    }

    /// The joint angles `ankle.angle` and `knee.angle`.
    fn joint_angles(&self) -> (Ramp, Ramp) {
        (
            self.ramps[input::ANKLE_ANGLE],
            self.ramps[input::KNEE_ANGLE],
        )
    }

    /// The imposed MTU displacement input `mtu.lengthChange`.
    fn mtu_displacement(&self) -> Ramp {
        self.ramps[input::MTU_LENGTH_CHANGE]
    }

    /// The imposed tendon force input `tendon.forceIn`.
    fn tendon_force(&self) -> Ramp {
        self.ramps[input::TENDON_FORCE_IN]
    }
}

/// The name of the input in `slot` (for messages).
#[cold]
fn input_name(slot: usize) -> &'static str {
    crate::DESCRIPTION
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .nth(slot)
        .map_or("?", |v| v.name)
}

/// Everything the FMU reports, for the present state and inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Report {
    muscle: Outputs,
    ankle: AnkleLoads,
    /// The moment arm in use, m (`tendon.leverArm`).
    lever_arm: f64,
    /// −r·F_AT, N·m (`tendon.ankleMoment`).
    tendon_moment: f64,
    /// a, 1 (`muscle.activation`).
    activation: f64,
    /// da/dt, 1/s (`muscle.activationRate`).
    activation_rate: f64,
}

impl Report {
    /// The value of the output in `slot` (`crate::output::*`), if it is bound.
    #[inline]
    fn output(&self, slot: usize) -> Option<f64> {
        use output::*;
        let (m, a) = (&self.muscle, &self.ankle);
        Some(match slot {
            TENDON_FORCE => m.tendon_force,
            MTU_DISPLACEMENT => m.mtu_displacement,
            MUSCLE_ELONGATION => m.muscle_elongation,
            MUSCLE_VELOCITY => m.muscle_velocity,
            TENDON_ELONGATION => m.tendon_elongation,
            TENDON_STRAIN => m.tendon_strain,
            TENDON_LENGTH => m.tendon_length,
            MUSCLE_LENGTH => m.muscle_length,
            MTU_LENGTH => m.mtu_length,
            ANKLE_MOMENT => a.moment,
            ANKLE_FORCE_X => a.joint_force.x,
            ANKLE_FORCE_Y => a.joint_force.y,
            ANKLE_CONTACT_FORCE_X => a.contact_force.x,
            ANKLE_CONTACT_FORCE_Y => a.contact_force.y,
            TENDON_LEVER_ARM => self.lever_arm,
            TENDON_ANKLE_MOMENT => self.tendon_moment,
            MUSCLE_ACTIVATION => self.activation,
            MUSCLE_ACTIVATION_RATE => self.activation_rate,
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
    /// The joint drive's geometry the parameters describe.
    joint: JointGeometry,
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
    /// Stale while `turn_stale` has foot.angle's bit (see [`Achilles::turn_now`]).
    foot_turn: Turn,
    /// With bit `input::FOOT_ANGLE`: foot.angle has been set since `foot_turn`
    /// was, so the turn is `Turn::new(foot.angle)`, computed where it is first
    /// used (a set only stores the value, so that a set of every input costs no
    /// sine or cosine). Every set ORs its input's bit, one instruction instead
    /// of a comparison; the other bits mean nothing.
    turn_stale: u32,
    /// A negative tendon force has been reported (once per instance).
    warned_slack: bool,
    /// An excitation outside [0, 1] has been reported (once per instance).
    warned_excitation: bool,
    /// A joint angle outside the range the gait2354 length polynomial was fitted on has
    /// been reported (once per instance).
    warned_angle: bool,
    /// The strain is above `tendon.strainWarning` (reported when it rises).
    strain_alarm: bool,
    /// `tendon.strainWarning` as a tendon elongation and as the force that
    /// stretches the tendon so far (the law is monotonic): a step compares the
    /// force or elongation it has instead of computing the strain.
    strain_limit: (f64, f64),
    /// The ground reaction acts off the foot (reported when it starts).
    contact_alarm: bool,
    /// Bit i: input i has been set to a value other than its start value.
    given: u32,
    /// Bit i: input i is not used in the configuration fixed at
    /// fmi2ExitInitializationMode, and a value other than its start is refused.
    refused: u32,
    /// Bit i: a set of input i may take `set_real`'s fast path: given, not
    /// refused, not judged. Derived from `given` and `refused` by
    /// [`Achilles::set_given_refused`], the one place that writes them.
    fast_inputs: u32,
}

impl Achilles {
    fn inputs_finite(&self) -> bool {
        self.inputs.first_non_finite().is_none()
    }

    /// Model Exchange: the equations can be evaluated (every input usable);
    /// else a solver is told to step back.
    fn evaluable(&self) -> Result<(), Failure> {
        match self.inputs.first_non_finite() {
            None => Ok(()),
            Some((name, value)) => Err(Failure::Discard(format!(
                "input {name} is {value}: the equations cannot be evaluated"
            ))),
        }
    }

    /// x1 over the next step: the input `mtu.lengthChange`, or in the joint
    /// drive the angles' through the geometry (its ramp from theirs).
    #[inline]
    fn mtu_displacement(&self) -> Ramp {
        if self.params.used == Source::Joint {
            let (ankle, knee) = self.inputs.joint_angles();
            self.joint.displacement(ankle, knee)
        } else {
            self.inputs.mtu_displacement()
        }
    }

    /// The muscle's inputs, with `tendon_force` as the imposed tendon force.
    #[inline]
    fn muscle_inputs(&self, tendon_force: Ramp) -> StepperInputs {
        self.inputs.muscle(tendon_force, self.mtu_displacement())
    }

    /// The moment arm in use (`tendon.leverArm`): the joint geometry's at the
    /// present angles in the joint drive, else the inverse dynamics' lever.
    fn lever_arm(&self, ankle: &AnkleLoads) -> f64 {
        if self.params.used == Source::Joint {
            let (a, k) = self.inputs.joint_angles();
            self.joint.moment_arm(a.value, k.value)
        } else {
            ankle.lever_arm
        }
    }

    /// The tension the drive asks of the tendon now, N: its sign is the event
    /// indicator `tendon.tension` (slack where it is ≤ 0).
    fn tension_demand(&mut self) -> f64 {
        match self.params.used {
            Source::InverseDynamics => self.loads_now().tendon_demand,
            Source::Length | Source::Joint => {
                let x1 = self.mtu_displacement().value;
                self.stepper.unit.tendon.k1 * (x1 - self.stepper.x2)
            }
            Source::Force => self.inputs.tendon_force().value,
        }
    }

    /// The foot's rotation after `s` seconds of the step.
    fn foot_turn(&self, s: f64) -> Turn {
        let rate = self.inputs.ramps[input::FOOT_ANGLE].rate;
        if rate == 0.0 || s == 0.0 {
            self.turn_now()
        } else {
            self.turn_now() * inverse_dynamics::turn_by(rate * s)
        }
    }

    /// The foot's rotation now: by the foot.angle set last, or as the steps since
    /// turned it.
    #[inline]
    fn turn_now(&self) -> Turn {
        if self.turn_stale & 1 << input::FOOT_ANGLE != 0 {
            Turn::new(self.inputs.ramps[input::FOOT_ANGLE].value)
        } else {
            self.foot_turn
        }
    }

    /// Computes the turn of a foot.angle set, once for the evaluations that follow.
    #[inline]
    fn settle_turn(&mut self) {
        if self.turn_stale & 1 << input::FOOT_ANGLE != 0 {
            self.foot_turn = self.turn_now();
            self.turn_stale = 0;
        }
    }

    fn ankle_loads(&self, s: f64) -> AnkleLoads {
        self.ankle_loads_turned(s, &self.foot_turn(s))
    }

    /// The loads after `s` seconds, with the foot's rotation then.
    fn ankle_loads_turned(&self, s: f64, turn: &Turn) -> AnkleLoads {
        let (ground, motion) = self.inputs.ground_and_motion(s);
        let (foot, tendon) = &self.segment;
        let gravity = self.params.real(parameter::GRAVITY);
        inverse_dynamics::solve_turned(foot, tendon, gravity, &motion, &ground, turn)
    }

    /// The inverse dynamics at the present input values (solved once, then cached).
    #[inline]
    fn loads_now(&mut self) -> &AnkleLoads {
        if self.loads_now.is_none() {
            self.settle_turn();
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
            let tendon_force = if self.params.inverse_dynamics() {
                Ramp::held(ankle.tendon_demand)
            } else {
                self.inputs.tendon_force()
            };
            let inputs = self.muscle_inputs(tendon_force);
            let mut muscle = self.stepper.outputs(&inputs);
            if self.params.used == Source::Joint {
                // the geometry's length at rest (gait2354: OpenSim's in the neutral pose)
                let unit = &self.stepper.unit;
                let rest = unit.muscle.rest_length + unit.tendon.rest_length;
                muscle.mtu_length = self.joint.rest_length(rest) + muscle.mtu_displacement;
            }
            let lever_arm = self.lever_arm(&ankle);
            self.report = Report {
                muscle,
                ankle,
                lever_arm,
                tendon_moment: joint::ankle_moment(lever_arm, muscle.tendon_force),
                activation: self.stepper.activation,
                activation_rate: self.stepper.activation_rate(&inputs),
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
        self.stepper.dynamics = self.params.activation();
        // a(0): 0, or the openSim form's a_min
        self.stepper.activation = self.stepper.dynamics.rest_activation();
        self.stepper.active_force = self.params.active_force();
        self.segment = (self.params.foot(), self.params.tendon_line());
        self.joint = self.params.joint_geometry();
        let tendon = self.stepper.unit.tendon;
        let elongation = self.params.real(parameter::TENDON_STRAIN_WARNING) * tendon.rest_length;
        self.strain_limit = (elongation, tendon.force(elongation));
        self.report_stale = true;
        self.loads_now = None;
    }

    /// Sets a Real parameter or input by its entry, without the checks of a set.
    fn assign_real(&mut self, entry: &Entry, value: f64) -> Result<(), String> {
        if entry.causality == Causality::Input {
            self.set_input(usize::from(entry.slot), value);
            return Ok(());
        }
        self.params.reals[usize::from(entry.slot)] = value;
        self.apply_parameters();
        Ok(())
    }

    /// Sets the input in `slot`; a value set without a derivative is held over
    /// the next step.
    #[inline]
    fn set_input(&mut self, slot: usize, value: f64) {
        self.inputs.set_value(slot, value);
        self.inputs_moved(slot);
    }

    /// `Model::set_real` of an input, every check made: a value other than the
    /// start gives the input (or is refused where it is not used), and a value
    /// the step will refuse or treat specially is warned about.
    #[inline(never)]
    fn set_input_checked(
        &mut self,
        entry: &Entry,
        value: f64,
        cx: &mut Context,
    ) -> Result<(), String> {
        let slot = usize::from(entry.slot);
        if value != INPUT_STARTS[slot] {
            if self.refused & (1 << slot) != 0 {
                return Err(self.refusal(slot, value));
            }
            self.set_given_refused(self.given | 1 << slot, self.refused);
        }
        if !usable(value)
            || (slot == input::TENDON_FORCE_IN && value < 0.0 && !self.warned_slack)
            || (slot == input::MUSCLE_EXCITATION
                && !(0.0..=1.0).contains(&value)
                && !self.warned_excitation)
            || (!self.warned_angle && self.outside_length_fit(slot, value).is_some())
        {
            self.warn_about_input(entry, value, cx);
        }
        self.set_input(slot, value);
        Ok(())
    }

    /// `set_real`'s fast path, for most sets: an input already given (no start
    /// to compare with), not refused, none of the judged ones, the value
    /// usable, where the checks of `set_input_checked` would pass and warn of
    /// nothing. Sets its value and answers its slot, for
    /// [`Achilles::given_inputs_moved`]; `None` (nothing done) elsewhere.
    /// `fast` is `fast_inputs` for an input's entry, 0 for any other.
    #[inline(always)]
    fn set_given_input(&mut self, fast: u32, entry: &Entry, value: f64) -> Option<usize> {
        let slot = usize::from(entry.slot);
        // (`slot < INPUTS` tested first: the index below then needs no bounds check)
        if slot >= INPUTS || fast & (1 << slot) == 0 || !usable(value) {
            return None;
        }
        self.inputs.ramps[slot] = Ramp::held(value);
        Some(slot)
    }

    /// The rest of [`Achilles::set_given_input`] for the inputs of `bits`: their
    /// values are usable, and what depends on them is to be computed again.
    #[inline(always)]
    fn given_inputs_moved(&mut self, bits: u32) {
        if bits != 0 {
            self.inputs.bad_values &= !bits;
            self.turn_stale |= bits;
            self.report_stale = true;
            self.loads_now = None;
        }
    }

    /// What depends on the input in `slot`, just set, is to be computed again.
    #[inline(always)]
    fn inputs_moved(&mut self, slot: usize) {
        self.turn_stale |= 1 << slot;
        self.report_stale = true;
        self.loads_now = None;
    }

    /// Sets an Integer or Enumeration parameter by its entry, without the
    /// checks of a set.
    fn assign_integer(&mut self, entry: &Entry, value: i32) -> Result<(), String> {
        self.params
            .set_integer(usize::from(entry.slot), value)
            .map_err(|e| format!("{}: {e}", Self::variable(entry).name))?;
        self.apply_parameters();
        Ok(())
    }

    /// The fitted range of the joint angle in `slot` when the gait2354 length polynomial
    /// is in use and `value` is outside it (the MTU length is then extrapolated).
    #[inline]
    fn outside_length_fit(&self, slot: usize, value: f64) -> Option<(f64, f64)> {
        use crate::model::joint::med_gas_r::{ANKLE_RANGE, KNEE_RANGE};
        if self.joint != JointGeometry::Gait2354 {
            return None;
        }
        let range = match slot {
            input::ANKLE_ANGLE => ANKLE_RANGE,
            input::KNEE_ANGLE => KNEE_RANGE,
            _ => return None,
        };
        (!(range.0..=range.1).contains(&value)).then_some(range)
    }

    /// Warns about an input value that the step will refuse or treat specially.
    #[cold]
    fn warn_about_input(&mut self, entry: &Entry, value: f64, cx: &mut Context) {
        let variable = Self::variable(entry);
        if !usable(value) {
            cx.warning(format!(
                "{} = {value} is not finite or beyond ±{MAX_MAGNITUDE:e}: fmi2DoStep and \
                 fmi2GetDerivatives will refuse to step or evaluate until it is",
                variable.name
            ));
        } else if usize::from(entry.slot) == input::TENDON_FORCE_IN
            && value < 0.0
            && !self.warned_slack
        {
            self.warned_slack = true;
            cx.warning(format!(
                "tendon.forceIn = {value} N < 0: a tendon cannot push, so it is treated as slack (0 N); \
                 this is reported once per instance"
            ));
        } else if usize::from(entry.slot) == input::MUSCLE_EXCITATION
            && !(0.0..=1.0).contains(&value)
            && !self.warned_excitation
        {
            self.warned_excitation = true;
            cx.warning(format!(
                "muscle.excitation = {value} is outside [0, 1]: the activation dynamics clamp it to {}; \
                 this is reported once per instance",
                value.clamp(0.0, 1.0)
            ));
        } else if let (false, Some((low, high))) = (
            self.warned_angle,
            self.outside_length_fit(usize::from(entry.slot), value),
        ) {
            self.warned_angle = true;
            cx.warning(format!(
                "{} = {value} rad is outside [{low}, {high}] rad, the range gait2354's med_gas_r length \
                 was fitted on (mtu.geometry = gait2354): the MTU length is extrapolated there (check \
                 the angle's sign convention: OpenSim's, flexion of the knee negative); this is \
                 reported once per instance",
                variable.name
            ));
        }
    }

    /// Sets a Real parameter: on a trial copy, which must pass validation.
    /// (Out of line: the copy's large stack frame would otherwise weigh on
    /// every input set.)
    #[inline(never)]
    fn set_parameter(&mut self, entry: &Entry, value: f64) -> Result<(), String> {
        if !usable(value) {
            return Err(format!(
                "{} = {value} is implausibly large (|value| > {MAX_MAGNITUDE:e} in SI)",
                Self::variable(entry).name
            ));
        }
        let mut candidate = self.clone();
        candidate.assign_real(entry, value)?;
        candidate.params.validate()?;
        *self = candidate;
        Ok(())
    }

    /// Warns (fmi2Warning) when the tendon strain rises above its threshold
    /// and when a ground reaction acts off the foot, once per excursion.
    /// `tendon_force` is the force the step imposed at its end (force drive).
    #[inline(always)]
    fn check_sanity(&mut self, t: f64, tendon_force: f64, cx: &mut Context) {
        let (limit_elongation, limit_force) = self.strain_limit;
        let over = match self.stepper.drive {
            Drive::Force => tendon_force > limit_force,
            Drive::Length => self.mtu_displacement().value - self.stepper.x2 > limit_elongation,
        };
        if over {
            if !self.strain_alarm {
                let end = self.muscle_inputs(Ramp::held(tendon_force));
                let (strain, limit) = (
                    self.stepper.tendon_strain(&end),
                    self.params.real(parameter::TENDON_STRAIN_WARNING),
                );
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
        if !self.params.inverse_dynamics() {
            return;
        }
        // Squared magnitudes: no square roots on the path of every step.
        let (ground, motion) = self.inputs.ground_and_motion(0.0);
        let force2 = ground.force.norm_squared();
        let distance2 = (ground.cop - motion.ankle).norm_squared();
        let radius = self.params.real(parameter::FOOT_CONTACT_RADIUS);
        if force2 > CONTACT_FORCE_N * CONTACT_FORCE_N && distance2 > radius * radius {
            if !self.contact_alarm {
                let (force, distance) = (force2.sqrt(), distance2.sqrt());
                cx.warning(format!(
                    "at t = {t} s a ground reaction of {force:.1} N acts {distance:.3} m from the ankle, \
                     farther than foot.contactRadius = {radius} m: is the foot off the ground, or the centre of \
                     pressure wrong?"
                ));
            }
            self.contact_alarm = true;
        } else {
            self.contact_alarm = false;
        }
    }

    /// Resolves `drive = auto` from the inputs given, and fixes which inputs
    /// are refused from now on: an unused one already given is an error.
    #[cold]
    fn fix_drive(&mut self, cx: &mut Context) -> Result<(), String> {
        let given =
            |name: &str| (0..INPUTS).any(|i| self.given & (1 << i) != 0 && input_name(i) == name);
        if source_of(self.params.drive).is_none() {
            let chosen = drives::choose(given)?;
            cx.info(chosen.describe());
            self.params.used = chosen.source;
            self.apply_parameters();
        }
        let uses = self.params.uses();
        let refused = (0..INPUTS)
            .filter(|i| uses.unused(input_name(*i)).is_some())
            .fold(0u32, |mask, i| mask | 1 << i);
        // the inputs given but unused, grouped by why
        let mut wrong: Vec<(String, Vec<String>)> = Vec::new();
        for i in (0..INPUTS).filter(|i| refused & self.given & (1 << i) != 0) {
            let why = uses.unused(input_name(i)).unwrap_or_default();
            let value = format!("{} = {}", input_name(i), self.inputs.ramps[i].value);
            match wrong.iter_mut().find(|(w, _)| *w == why) {
                Some((_, values)) => values.push(value),
                None => wrong.push((why, vec![value])),
            }
        }
        if !wrong.is_empty() {
            let groups: Vec<String> = wrong
                .iter()
                .map(|(why, values)| {
                    format!(
                        "{} {} {why}",
                        values.join(", "),
                        if values.len() == 1 { "is" } else { "are" }
                    )
                })
                .collect();
            return Err(format!(
                "{}; an unused input may only be set to its start value",
                groups.join("; ")
            ));
        }
        self.set_given_refused(self.given, refused);
        Ok(())
    }

    /// Sets the masks of the inputs given and refused, and the fast path's.
    fn set_given_refused(&mut self, given: u32, refused: u32) {
        self.given = given;
        self.refused = refused;
        self.fast_inputs = given & !refused & !JUDGED_INPUTS;
    }

    /// Why the input in `slot` may not be set to `value` (it is not used).
    #[cold]
    #[inline(never)]
    fn refusal(&self, slot: usize, value: f64) -> String {
        let name = input_name(slot);
        let why = self.params.uses().unused(name).unwrap_or_default();
        format!(
            "{name} = {value} is {why}; an unused input may only be set to its start value {}",
            INPUT_STARTS[slot]
        )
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
            p.used.name(),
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
        let a = p.activation();
        match p.active_force() {
            ActiveForce::Input => s.push_str("; F_CE from muscle.activeForce"),
            ActiveForce::Activation { max_force } => s.push_str(&format!(
                "; F_CE = F_max * a from muscle.excitation: F_max = {max_force} N, \
                 tau_act = {} s, tau_deact = {} s",
                a.activation_time, a.deactivation_time
            )),
        }
        if let ActivationForm::OpenSim { minimum_activation } = a.form {
            s.push_str(&format!(
                "; activation dynamics openSim (tau scaled by the activation): a_min = a(0) = {minimum_activation}"
            ));
        }
        if p.used == Source::Joint {
            s.push_str(&format!("; mtu.geometry {}", p.geometry.name()));
            if p.geometry == Geometry::MomentArm {
                s.push_str(&format!(": r = {} m", p.real(parameter::TENDON_MOMENT_ARM)));
            }
        }
        if p.inverse_dynamics() {
            let foot = p.foot();
            s.push_str(&format!(
                "; foot ({}): m = {} kg, I = {} kg.m2, COM = ({}, {}) m; lever {}: r = {} m",
                p.anthropometry.name(),
                foot.mass,
                foot.inertia,
                foot.com.x,
                foot.com.y,
                p.lever.name(),
                self.ankle_loads(0.0).lever_arm
            ));
        }
        s
    }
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
        // Every value here is replaced by the table's start value below.
        let params = Parameters {
            reals: [f64::NAN; parameter::COUNT],
            drive: enumeration::Drive::Force,
            used: Source::Force,
            preset: Preset::Custom,
            alpha: 1,
            anthropometry: Anthropometry::Explicit,
            lever: Lever::Fixed,
            geometry: Geometry::MomentArm,
            active_force_source: ActiveForceSource::ActiveForce,
            activation_dynamics: enumeration::ActivationDynamics::Constant,
        };
        let mut model = Achilles {
            params,
            inputs: Inputs::default(),
            stepper: Stepper::new(params.unit(), params.stepper_drive()),
            segment: (params.foot(), params.tendon_line()),
            joint: params.joint_geometry(),
            report: Report::default(),
            report_stale: true,
            loads_now: None,
            foot_turn: Turn::identity(),
            turn_stale: 0,
            warned_slack: false,
            warned_excitation: false,
            warned_angle: false,
            strain_alarm: false,
            strain_limit: (f64::NAN, f64::NAN),
            contact_alarm: false,
            given: 0,
            refused: 0,
            fast_inputs: 0,
        };
        // Start values come from the variable table, nowhere else. A missing
        // one leaves NaN, which fmi2ExitInitializationMode refuses.
        for v in crate::DESCRIPTION.variables {
            let entry = crate::access(v.vr)
                .ok_or_else(|| format!("{}: value reference {} has no entry", v.name, v.vr))?;
            match v.kind {
                Kind::Real { start: Some(s), .. } => model.assign_real(entry, s),
                Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => {
                    model.assign_integer(entry, start)
                }
                Kind::Real { start: None, .. } => Ok(()),
            }
            .map_err(|e| format!("the start value of {} cannot be bound: {e}", v.name))?;
        }
        Ok(model)
    }

    #[inline]
    fn get_real(&mut self, entry: &'static Entry) -> Result<f64, String> {
        let slot = usize::from(entry.slot);
        match entry.causality {
            // Outputs first: they are what a master reads every step.
            Causality::Output => self
                .report()
                .output(slot)
                .ok_or_else(|| format!("output {} is not bound", Self::variable(entry).name)),
            Causality::Input => Ok(self.inputs.ramps[slot].value),
            Causality::Parameter | Causality::CalculatedParameter => {
                // b, k2, k1 and l_AT0 report the values in use (a preset's, if selected).
                let unit = || self.params.unit();
                Ok(match slot {
                    parameter::MUSCLE_B => unit().muscle.b,
                    parameter::MUSCLE_K2 => unit().muscle.k2,
                    parameter::TENDON_K1 => unit().tendon.k1,
                    parameter::TENDON_REST_LENGTH => unit().tendon.rest_length,
                    _ => self.params.real(slot),
                })
            }
        }
    }

    fn get_integer(&mut self, entry: &'static Entry) -> Result<i32, String> {
        self.params
            .integer(usize::from(entry.slot))
            .ok_or_else(|| format!("{} has no Integer value", Self::variable(entry).name))
    }

    // (inlined into the layer's loop over the values: it runs for every value set)
    #[inline(always)]
    fn set_real(
        &mut self,
        entry: &'static Entry,
        value: f64,
        cx: &mut Context,
    ) -> Result<(), String> {
        if entry.causality == Causality::Parameter {
            return self.set_parameter(entry, value);
        }
        let fast = match entry.causality {
            Causality::Input => self.fast_inputs,
            _ => 0,
        };
        if let Some(slot) = self.set_given_input(fast, entry, value) {
            self.given_inputs_moved(1 << slot);
            return Ok(());
        }
        self.set_input_checked(entry, value, cx)
    }

    // The inputs of one fmi2SetReal / fmi3SetFloat64 that take the fast path:
    // the bookkeeping of their sets done once, for all of them.
    #[inline(always)]
    fn set_reals_fast<I>(&mut self, values: I) -> usize
    where
        I: Iterator<Item = (&'static Entry, f64)>,
    {
        let (mut taken, mut moved) = (0, 0);
        // (unchanged by these sets: read once)
        let fast = self.fast_inputs;
        for (entry, value) in values {
            // (each an input's entry, as Model::set_reals_fast has it)
            debug_assert_eq!(entry.causality, Causality::Input);
            let Some(slot) = self.set_given_input(fast, entry, value) else {
                break;
            };
            moved |= 1 << slot;
            taken += 1;
        }
        self.given_inputs_moved(moved);
        taken
    }

    // The value the layer continued an input to, not one the master set: the
    // warnings of `set_real` judged the master's values (a line through them
    // may pass beyond [0, 1] or a fitted range where no value set does).
    #[inline]
    fn continue_real(
        &mut self,
        entry: &'static Entry,
        value: f64,
        _cx: &mut Context,
    ) -> Result<(), String> {
        self.set_input(usize::from(entry.slot), value);
        Ok(())
    }

    fn set_integer(
        &mut self,
        entry: &'static Entry,
        value: i32,
        _cx: &mut Context,
    ) -> Result<(), String> {
        self.assign_integer(entry, value)
    }

    #[inline]
    fn set_real_input_derivative(
        &mut self,
        entry: &'static Entry,
        value: f64,
    ) -> Result<(), String> {
        // Only the rate changes: the outputs and the loads now stay as they are.
        let slot = usize::from(entry.slot);
        if value != 0.0 && self.refused & (1 << slot) != 0 {
            return Err(format!("the derivative of {}", self.refusal(slot, value)));
        }
        if self.inputs.set_rate(slot, value) {
            Ok(())
        } else {
            Err(format!(
                "the derivative of {} = {value} is implausibly large (|value| > {MAX_MAGNITUDE:e} in SI)",
                Self::variable(entry).name
            ))
        }
    }

    fn exit_initialization_mode(&mut self, cx: &mut Context) -> Result<(), String> {
        self.params.validate()?;
        self.fix_drive(cx)?;
        if self.params.inverse_dynamics() {
            self.params.validate_inverse_dynamics()?;
        }
        if cx.wants_info() {
            cx.info(self.describe());
        }
        Ok(())
    }

    // (inlined into fmi2DoStep, its one caller)
    #[inline(always)]
    fn do_step(&mut self, t: f64, h: f64, cx: &mut Context) -> Result<(), Failure> {
        if let Some((name, value)) = self.inputs.first_non_finite() {
            return Err(Failure::Discard(format!(
                "at t = {t} s: input {name} is {value}; the step was not taken"
            )));
        }
        // The inverse-dynamics drive imposes the tendon force −M/r, ramped
        // linearly from now to the end of the step (the stepper clamps it at 0).
        // (the other drives refuse foot.angle and its derivative: the foot does not turn)
        let mut end_turn = None;
        let mut end_loads = None;
        let tendon_force = if self.params.inverse_dynamics() {
            self.settle_turn();
            let turn = end_turn.insert(self.foot_turn(h));
            let end = self.ankle_loads_turned(h, turn);
            let start = self.loads_now().tendon_demand;
            Ramp::between(start, end_loads.insert(end).tendon_demand, h)
        } else {
            self.inputs.tendon_force()
        };
        let muscle = self.muscle_inputs(tendon_force);
        match self.stepper.step(&muscle, h) {
            Ok(()) => {
                // The inputs follow their ramps to t + h, where the outputs now
                // belong, and so do the loads at the end of the step.
                if let Some(turn) = end_turn {
                    self.foot_turn = turn;
                }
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

    // ---- Model Exchange: the same equations, evaluated where the solver asks ----

    fn continuous_states(&self, x: &mut [f64]) {
        if let [x2, a, ..] = x {
            *x2 = self.stepper.x2;
            *a = self.stepper.activation;
        }
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Failure> {
        let (x2, a) = match x {
            [x2, a, ..] => (*x2, *a),
            _ => (f64::NAN, f64::NAN),
        };
        if !usable(x2) {
            return Err(Failure::Discard(format!(
                "muscle.elongation = {x2} m is not finite or beyond ±{MAX_MAGNITUDE:e} m; the state was not taken"
            )));
        }
        // A solver's iterate may leave [0, 1] by its tolerance: taken as it is,
        // so that the equations stay the linear ones it integrates.
        if !usable(a) {
            return Err(Failure::Discard(format!(
                "muscle.activation = {a} is not finite or beyond ±{MAX_MAGNITUDE:e}; the state was not taken"
            )));
        }
        self.stepper.x2 = x2;
        self.stepper.activation = a;
        // (the loads depend on the inputs only, and stay)
        self.report_stale = true;
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), Failure> {
        self.evaluable()?;
        // dx2/dt of Eqn 4.10 with the drive's tendon force, as the outputs have it, and da/dt
        let report = self.report();
        let (velocity, rate) = (report.muscle.muscle_velocity, report.activation_rate);
        if let [d_x2, d_a, ..] = dx {
            *d_x2 = velocity;
            *d_a = rate;
        }
        Ok(())
    }

    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), Failure> {
        self.evaluable()?;
        let tension = self.tension_demand();
        if let Some(z) = z.first_mut() {
            *z = tension;
        }
        Ok(())
    }

    fn completed_integrator_step(&mut self, time: f64, cx: &mut Context) {
        if self.inputs_finite() {
            let tension = self.tension_demand();
            self.check_sanity(time, tension, cx);
        }
    }

    /// Layout: for every parameter and input of the variable table, in table
    /// order, its value as set (Reals as f64, Integers as i32; inputs also
    /// their derivative); then x2, the activation, the solver's step hint, the foot's rotation
    /// (cos, sin), one word of flags and the masks of the inputs given and refused.
    fn serialize(&self, out: &mut Vec<u8>) {
        for v in crate::DESCRIPTION.variables {
            let Some(entry) = crate::access(v.vr) else {
                continue;
            };
            let slot = usize::from(entry.slot);
            match (v.causality, v.kind) {
                (Causality::Output, _) => {}
                (_, Kind::Integer { .. } | Kind::Enumeration { .. }) => {
                    // (every Integer slot is bound: `instantiate` set them all)
                    let value = self.params.integer(slot).unwrap_or(0);
                    out.extend_from_slice(&value.to_le_bytes());
                }
                (Causality::Parameter | Causality::CalculatedParameter, Kind::Real { .. }) => {
                    out.extend_from_slice(&self.params.real(slot).to_le_bytes());
                }
                (Causality::Input, Kind::Real { .. }) => {
                    let ramp = self.inputs.ramps[slot];
                    out.extend_from_slice(&ramp.value.to_le_bytes());
                    out.extend_from_slice(&ramp.rate.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&self.stepper.x2.to_le_bytes());
        out.extend_from_slice(&self.stepper.activation.to_le_bytes());
        out.extend_from_slice(&self.stepper.step_hint.to_le_bytes());
        let turn = self.turn_now();
        out.extend_from_slice(&turn.cos_angle().to_le_bytes());
        out.extend_from_slice(&turn.sin_angle().to_le_bytes());
        let flags = self.warned_slack as i32
            | (self.strain_alarm as i32) << 1
            | (self.contact_alarm as i32) << 2
            | (self.warned_excitation as i32) << 3
            | (self.warned_angle as i32) << 4;
        out.extend_from_slice(&flags.to_le_bytes());
        out.extend_from_slice(&self.given.to_le_bytes());
        out.extend_from_slice(&self.refused.to_le_bytes());
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut model = Self::instantiate(None)?;
        let mut r = Reader(bytes);
        for v in crate::DESCRIPTION.variables {
            let Some(entry) = crate::access(v.vr) else {
                continue;
            };
            match (v.causality, v.kind) {
                (Causality::Output, _) => {}
                (_, Kind::Integer { .. } | Kind::Enumeration { .. }) => {
                    let value = r.i32()?;
                    if !entry.accepts(f64::from(value)) {
                        return Err(format!("{} = {value} is out of its range", v.name));
                    }
                    model.assign_integer(entry, value)?;
                }
                (Causality::Parameter | Causality::CalculatedParameter, Kind::Real { .. }) => {
                    let value = r.f64()?;
                    if !usable(value) || !entry.accepts(value) {
                        return Err(format!("{} = {value} is out of its range", v.name));
                    }
                    model.assign_real(entry, value)?;
                }
                (Causality::Input, Kind::Real { .. }) => {
                    let (value, rate) = (r.f64()?, r.f64()?);
                    let i = usize::from(entry.slot);
                    model.inputs.set_value(i, value);
                    if rate != 0.0 && !model.inputs.set_rate(i, rate) {
                        return Err(format!("the derivative of {} is out of range", v.name));
                    }
                }
            }
        }
        model.params.validate()?;
        let (x2, activation, hint) = (r.f64()?, r.f64()?, r.f64()?);
        let (cos, sin, warned) = (r.f64()?, r.f64()?, r.i32()?);
        let (given, refused) = (r.i32()? as u32, r.i32()? as u32);
        if !r.0.is_empty() {
            return Err(format!("model data has {} bytes too many", r.0.len()));
        }
        if !(x2.is_finite() && hint.is_finite()) {
            return Err("the muscle state is not finite".into());
        }
        // (what fmi2SetContinuousStates accepts: a solver's iterate may leave [0, 1] a little)
        if !usable(activation) {
            return Err(format!(
                "muscle.activation = {activation} is not finite or beyond ±{MAX_MAGNITUDE:e}"
            ));
        }
        // a turn, as far as the rounding of many small turns can have taken it
        if !((cos * cos + sin * sin) - 1.0).abs().le(&1e-9) {
            return Err(format!(
                "the foot's rotation (cos, sin) = ({cos}, {sin}) is not a rotation"
            ));
        }
        model.stepper.x2 = x2;
        model.stepper.activation = activation;
        model.stepper.step_hint = hint;
        model.foot_turn = Turn::from_cos_sin_unchecked(cos, sin);
        model.turn_stale = 0;
        model.warned_slack = warned & 1 != 0;
        model.strain_alarm = warned & 2 != 0;
        model.contact_alarm = warned & 4 != 0;
        model.warned_excitation = warned & 8 != 0;
        model.warned_angle = warned & 16 != 0;
        model.set_given_refused(given, refused);
        model.report_stale = true;
        *self = model;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_exports::*;

    // The C symbols, as the cdylib `achilles-fmu` exports them.
    fmi2::export!(crate::Achilles);
    use crate::model::PRESETS;
    use fmi2::instance::Instance;
    use fmi2::table::Variable;
    use fmi2::types::{Fmi2CallbackFunctions, Fmi2Component, Fmi2Status, FMI2_CO_SIMULATION};

    /// A Co-Simulation instance through the C API, as a master makes one.
    fn instantiated() -> Fmi2Component {
        let callbacks = Box::leak(Box::new(Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        }));
        let guid = std::ffi::CString::new(crate::GUID).expect("a GUID without NUL");
        // SAFETY: valid strings and callbacks.
        let c = unsafe {
            fmi2Instantiate(
                c"wiring".as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        c
    }

    /// The model of a live instance, read as the layer holds it.
    fn model_of(c: Fmi2Component) -> &'static Achilles {
        // SAFETY: `c` is a live instance of this library, not used meanwhile.
        unsafe { &(*(c as *const Instance<Achilles>)).core.model }
    }

    fn vr_of(name: &str) -> u32 {
        crate::DESCRIPTION
            .by_name(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .vr
    }

    /// What the physics reads of the inputs, each under the name of the
    /// input that is meant to drive it (written from docs/model.md, not from the
    /// binding: the names are the table's, the fields the physics').
    fn physics_inputs(m: &Achilles) -> Vec<(&'static str, f64)> {
        let (ground, foot) = m.inputs.ground_and_motion(0.0);
        let unit = m.muscle_inputs(m.inputs.tendon_force());
        let (ankle, knee) = m.inputs.joint_angles();
        vec![
            ("tendon.forceIn", unit.tendon_force.value),
            ("mtu.lengthChange", unit.mtu_displacement.value),
            ("ankle.angle", ankle.value),
            ("knee.angle", knee.value),
            ("muscle.activeForce", unit.active_force.value),
            ("muscle.excitation", unit.excitation.value),
            ("grf.x", ground.force.x),
            ("grf.y", ground.force.y),
            ("cop.x", ground.cop.x),
            ("cop.y", ground.cop.y),
            ("grf.torque", ground.torque),
            ("ankle.x", foot.ankle.x),
            ("ankle.y", foot.ankle.y),
            ("foot.angle", foot.angle),
            ("foot.alpha", foot.alpha),
            ("foot.com.ax", foot.com_acceleration.x),
            ("foot.com.ay", foot.com_acceleration.y),
        ]
    }

    /// Inputs the equations do not use (docs/model.md §2: the moment needs the COM
    /// acceleration, not the angular velocity).
    const UNUSED_INPUTS: [&str; 1] = ["foot.omega"];

    /// Every input, set alone through fmi2SetReal, moves exactly the physics
    /// quantity of its name: the binding follows the table's names, so that
    /// reordering the table cannot mis-wire it.
    #[test]
    fn every_input_drives_the_quantity_of_its_name_and_nothing_else() {
        let inputs: Vec<&Variable> = crate::DESCRIPTION
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .collect();
        for (k, v) in inputs.iter().enumerate() {
            let c = instantiated();
            let before = physics_inputs(model_of(c));
            let turn_before = model_of(c).turn_now();
            // distinct for every input, and a plausible angle for foot.angle
            let value = 0.25 + 0.01 * k as f64;
            // SAFETY: one value.
            let status = unsafe { fmi2SetReal(c, &vr_of(v.name), 1, &value) };
            assert_eq!(status, Fmi2Status::Ok, "{}", v.name);
            let after = physics_inputs(model_of(c));
            let moved: Vec<&str> = before
                .iter()
                .zip(&after)
                .filter(|(b, a)| b.1 != a.1)
                .map(|(_, a)| a.0)
                .collect();
            if UNUSED_INPUTS.contains(&v.name) {
                assert!(moved.is_empty(), "{} moved {moved:?}", v.name);
            } else {
                assert_eq!(moved, [v.name], "setting {} moved {moved:?}", v.name);
                let (_, got) = after
                    .iter()
                    .find(|(n, _)| *n == v.name)
                    .copied()
                    .unwrap_or_default();
                assert_eq!(got, value, "{}", v.name);
            }
            // the foot's rotation turns with foot.angle alone
            let turn = model_of(c).turn_now();
            if v.name == "foot.angle" {
                assert!((turn.sin_angle() - value.sin()).abs() < 1e-15, "{turn:?}");
            } else {
                assert_eq!(turn, turn_before, "{} turned the foot", v.name);
            }
            // SAFETY: a live instance, freed once.
            unsafe { fmi2FreeInstance(c) };
        }
        // and every input of the table is accounted for
        let named: Vec<&str> = physics_inputs(model_of_new())
            .iter()
            .map(|(n, _)| *n)
            .chain(UNUSED_INPUTS)
            .collect();
        let mut table: Vec<&str> = inputs.iter().map(|v| v.name).collect();
        let mut named_sorted = named.clone();
        table.sort_unstable();
        named_sorted.sort_unstable();
        assert_eq!(table, named_sorted);
    }

    /// A model at its start values, for what does not need an instance.
    fn model_of_new() -> &'static Achilles {
        Box::leak(Box::new(Achilles::instantiate(None).expect("instantiate")))
    }

    /// Every output reads the physics quantity of its name.
    #[test]
    fn every_output_reads_the_quantity_of_its_name() {
        let report = Report {
            muscle: Outputs {
                tendon_force: 1.0,
                mtu_displacement: 2.0,
                muscle_elongation: 3.0,
                muscle_velocity: 4.0,
                tendon_elongation: 5.0,
                tendon_strain: 6.0,
                tendon_length: 7.0,
                muscle_length: 8.0,
                mtu_length: 15.0,
            },
            ankle: AnkleLoads {
                moment: 9.0,
                joint_force: Vector2::new(10.0, 11.0),
                lever_arm: -1.0,
                contact_force: Vector2::new(13.0, 14.0),
                ..AnkleLoads::default()
            },
            lever_arm: 12.0,
            tendon_moment: 16.0,
            activation: 17.0,
            activation_rate: 18.0,
        };
        let expected = [
            ("tendon.force", 1.0),
            ("mtu.displacement", 2.0),
            ("muscle.elongation", 3.0),
            ("muscle.velocity", 4.0),
            ("tendon.elongation", 5.0),
            ("tendon.strain", 6.0),
            ("tendon.length", 7.0),
            ("muscle.length", 8.0),
            ("mtu.length", 15.0),
            ("tendon.ankleMoment", 16.0),
            ("muscle.activation", 17.0),
            ("muscle.activationRate", 18.0),
            ("ankle.moment", 9.0),
            ("ankle.force.x", 10.0),
            ("ankle.force.y", 11.0),
            ("tendon.leverArm", 12.0),
            ("ankle.contactForce.x", 13.0),
            ("ankle.contactForce.y", 14.0),
        ];
        let outputs: Vec<&Variable> = crate::DESCRIPTION
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .collect();
        assert_eq!(outputs.len(), expected.len());
        for (name, value) in expected {
            let entry = crate::access(vr_of(name)).expect("an entry");
            assert_eq!(
                report.output(usize::from(entry.slot)),
                Some(value),
                "{name}"
            );
        }
    }

    /// The Integer and Enumeration parameters keep every value of their range
    /// under their own name, and the enumerations convert both ways.
    #[test]
    fn integer_parameters_round_trip_by_name() {
        let mut model = Achilles::instantiate(None).expect("instantiate");
        for v in crate::DESCRIPTION.variables {
            let (min, max) = match v.kind {
                Kind::Integer { min, max, .. } => (min, max),
                Kind::Enumeration { type_name, .. } => (
                    1,
                    crate::DESCRIPTION
                        .enumeration(type_name)
                        .expect("declared")
                        .items
                        .len() as i32,
                ),
                Kind::Real { .. } => continue,
            };
            let entry = crate::access(v.vr).expect("an entry");
            // (the drive that runs is never auto, the last item)
            let max = if v.name == "drive.used" {
                assert!(model.assign_integer(entry, max).is_err());
                max - 1
            } else {
                max
            };
            for value in min..=max {
                model.assign_integer(entry, value).expect("in range");
                assert_eq!(model.get_integer(entry), Ok(value), "{}", v.name);
            }
        }
        assert_eq!(
            enumeration::Drive::try_from(3),
            Ok(enumeration::Drive::InverseDynamics)
        );
        assert_eq!(
            enumeration::Drive::InverseDynamics.name(),
            "inverseDynamics"
        );
        // users write the items' numbers (start_values={'drive': 3}): auto came last
        assert_eq!(i32::from(enumeration::Drive::Auto), 5);
        for (k, source) in Source::ALL.into_iter().enumerate() {
            assert_eq!(i32::from(drive_item(source)), k as i32 + 1);
            assert_eq!(source_of(drive_item(source)), Some(source));
        }
        assert_eq!(i32::from(Lever::Geometry), 2);
        assert_eq!(
            Anthropometry::try_from(3),
            Err("3 is not an item of Anthropometry: 1 explicit, 2 winter".to_string())
        );
        assert!(Preset::ALL
            .iter()
            .skip(1)
            .all(|p| PRESETS.iter().any(|q| q.name == p.name())));
    }

    /// Serializing reads the model and changes nothing of it.
    #[test]
    fn serialize_round_trips_without_touching_the_model() {
        let mut model = Achilles::instantiate(None).expect("instantiate");
        model.inputs.set_value(input::GRF_X, 12.5);
        model.params.drive = enumeration::Drive::Length;
        model.params.used = Source::Length;
        let before = model.clone();
        let mut bytes = Vec::new();
        model.serialize(&mut bytes);
        assert_eq!(model, before);
        let mut copy = Achilles::instantiate(None).expect("instantiate");
        copy.deserialize(&bytes).expect("its own bytes");
        assert_eq!(copy.params, model.params);
        assert_eq!(copy.inputs.ramps, model.inputs.ramps);
    }

    /// muscle.maxForce's default is what its description says: gasmed_r plus
    /// gaslat_r of the Rajagopal model shipped in data/.
    #[test]
    fn the_max_force_default_is_the_rajagopal_gastrocnemii() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data/opensim-rajagopal-emg/subject_walk_scaled.osim");
        let osim = std::fs::read_to_string(&path).expect("the .osim");
        let force = |muscle: &str| -> f64 {
            let at = osim
                .find(&format!("name=\"{muscle}\""))
                .unwrap_or_else(|| panic!("no {muscle}"));
            let tag = "<max_isometric_force>";
            let start = at + osim[at..].find(tag).expect("a max force") + tag.len();
            let end = start + osim[start..].find('<').expect("closed");
            osim[start..end].trim().parse().expect("a number")
        };
        let sum = force("gasmed_r") + force("gaslat_r");
        let model = Achilles::instantiate(None).expect("instantiate");
        let default = model.params.real(parameter::MUSCLE_MAX_FORCE);
        assert!((default - sum).abs() < 1e-9, "{default} vs {sum}");
        assert!((sum - 4690.57).abs() < 0.01, "{sum}");
    }

    /// muscle.minimumActivation's default is the Rajagopal gastrocnemii's
    /// minimum_activation (and their default_activation, where the openSim form starts).
    #[test]
    fn the_minimum_activation_default_is_the_rajagopal_gastrocnemii() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data/opensim-rajagopal-emg/subject_walk_scaled.osim");
        let osim = std::fs::read_to_string(&path).expect("the .osim");
        let property = |muscle: &str, name: &str| -> f64 {
            let at = osim
                .find(&format!("name=\"{muscle}\""))
                .unwrap_or_else(|| panic!("no {muscle}"));
            let tag = format!("<{name}>");
            let start = at + osim[at..].find(&tag).expect("the property") + tag.len();
            let end = start + osim[start..].find('<').expect("closed");
            osim[start..end].trim().parse().expect("a number")
        };
        let model = Achilles::instantiate(None).expect("instantiate");
        let default = model.params.real(parameter::MUSCLE_MINIMUM_ACTIVATION);
        for muscle in ["gasmed_r", "gaslat_r"] {
            assert_eq!(property(muscle, "minimum_activation"), default, "{muscle}");
            assert_eq!(property(muscle, "default_activation"), default, "{muscle}");
        }
        assert_eq!(default, 0.01);
    }

    #[test]
    fn every_parameter_and_output_of_the_table_is_bound() {
        let mut model = Achilles::instantiate(None).expect("instantiate");
        for v in crate::DESCRIPTION.variables {
            let entry = crate::access(v.vr).expect("every variable has an entry");
            match v.kind {
                Kind::Real { .. } => {
                    let value = model
                        .get_real(entry)
                        .unwrap_or_else(|e| panic!("{}: {e}", v.name));
                    assert!(value.is_finite(), "{} = {value}", v.name);
                }
                Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => {
                    assert_eq!(model.get_integer(entry), Ok(start), "{}", v.name);
                }
            }
            if let Kind::Real {
                start: Some(start), ..
            } = v.kind
            {
                if v.causality != Causality::Output {
                    assert_eq!(model.get_real(entry), Ok(start), "{} start", v.name);
                }
            }
        }
    }
}
