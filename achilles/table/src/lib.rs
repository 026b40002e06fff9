//! The Achilles FMU's variable table: the one place where every model
//! variable is declared (name, value reference, type, causality, variability,
//! unit, start, description), with its continuous state, event indicator and
//! dependencies.
//!
//! A crate of its own (`achilles-table`) so that the model library's `build.rs`
//! reads it as a build-dependency and generates, through `fmi2::build`,
//! `modelDescription.xml`, the value-reference and slot constants (`achilles::vr`,
//! `achilles::input`, …) and the access table from it; the model library
//! re-exports it as `variables`, the packager renders the variable documentation
//! from it and the FMI layer checks every access against it. The names that code
//! outside the table uses (`harness fit`) are `achilles_model::names`' constants,
//! so that each is written once.

use achilles_model::names::{self, INVERSE_DYNAMICS};
use fmi2::table::{
    Causality, CoSimulation, ContinuousState, DefaultExperiment, Dependency, Description,
    DisplayUnit, Enumeration, EventIndicator, Kind, ModelExchange, Unit, Variability, Variable,
};

pub const MODEL_NAME: &str = "Achilles";
pub const MODEL_IDENTIFIER: &str = "Achilles";
pub const MODEL_DESCRIPTION: &str = "Gastrocnemius muscle in series with the Achilles tendon \
(Hill-type: contractile element, damper and spring in parallel, tendon spring in series), \
driven by tendon force, muscle-tendon length, ankle and knee angles, or the planar inverse dynamics of the foot from ground reaction \
forces and foot kinematics; the contractile force given, or from a neural excitation through first-order activation dynamics";

/// Default experiment: start, stop, communication step (s).
pub const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment {
    start_time: 0.0,
    stop_time: 2.0,
    step_size: 1e-3,
};

#[rustfmt::skip]
pub const UNITS: &[Unit] = &[
    Unit { name: "N", kg: 1, m: 1, s: -2, rad: 0, display_units: &[] },
    Unit { name: "N.m", kg: 1, m: 2, s: -2, rad: 0, display_units: &[] },
    Unit { name: "m", kg: 0, m: 1, s: 0, rad: 0, display_units: &[DisplayUnit { name: "mm", factor: 1000.0 }] },
    Unit { name: "m/s", kg: 0, m: 1, s: -1, rad: 0, display_units: &[DisplayUnit { name: "mm/s", factor: 1000.0 }] },
    Unit { name: "m/s2", kg: 0, m: 1, s: -2, rad: 0, display_units: &[] },
    Unit { name: "kg", kg: 1, m: 0, s: 0, rad: 0, display_units: &[] },
    Unit { name: "kg.m2", kg: 1, m: 2, s: 0, rad: 0, display_units: &[] },
    Unit { name: "rad", kg: 0, m: 0, s: 0, rad: 1, display_units: &[DisplayUnit { name: "deg", factor: 57.29577951308232 }] },
    Unit { name: "rad/s", kg: 0, m: 0, s: -1, rad: 1, display_units: &[DisplayUnit { name: "deg/s", factor: 57.29577951308232 }] },
    Unit { name: "rad/s2", kg: 0, m: 0, s: -2, rad: 1, display_units: &[DisplayUnit { name: "deg/s2", factor: 57.29577951308232 }] },
    Unit { name: "N/m", kg: 1, m: 0, s: -2, rad: 0, display_units: &[DisplayUnit { name: "N/mm", factor: 0.001 }] },
    Unit { name: "N.s/m", kg: 1, m: 0, s: -1, rad: 0, display_units: &[DisplayUnit { name: "N.s/mm", factor: 0.001 }] },
    Unit { name: "1", kg: 0, m: 0, s: 0, rad: 0, display_units: &[DisplayUnit { name: "%", factor: 100.0 }] },
    Unit { name: "s", kg: 0, m: 0, s: 1, rad: 0, display_units: &[DisplayUnit { name: "ms", factor: 1000.0 }] },
    Unit { name: "1/s", kg: 0, m: 0, s: -1, rad: 0, display_units: &[] },
];

/// Item value of `preset` meaning "use the explicit parameters" (`build.rs`
/// makes `custom` the first item of `Preset`; the thesis presets follow as
/// 2, 3, … in the order of `data/thesis/fitted_parameters.csv`).
pub const PRESET_CUSTOM: i32 = 1;

/// Enumeration types declared here; the model library's `build.rs` adds `Preset`, whose items come
/// from `data/thesis/fitted_parameters.csv` (the generated `achilles::DESCRIPTION`
/// has them all, and `achilles::enumeration` each as a Rust enum). Start values
/// name their item ([`Kind::enumeration`]), so that the order of the items
/// is written here only.
#[rustfmt::skip]
pub const ENUMERATIONS: &[Enumeration] = &[
    Enumeration {
        name: "Drive",
        description: "What drives the muscle-tendon unit",
        items: &[
            ("force", "tendon force imposed by input tendon.forceIn (docs/model.md section 3, mode 1)"),
            ("length", "muscle-tendon displacement imposed by input mtu.lengthChange (mode 2)"),
            ("inverseDynamics", "tendon force from the planar inverse dynamics of the foot (section 2) of the grf, cop, ankle and foot inputs"),
            ("joint", "muscle-tendon displacement x1 from inputs ankle.angle and knee.angle through mtu.geometry (length drive, mode 2)"),
            ("auto", "the drive whose inputs the master gave (set to values other than their start values before \
                      the end of Initialization Mode); none: force, at rest; inputs of several drives: refused (Error) naming them"),
        ],
    },
    Enumeration {
        name: "ActiveForceSource",
        description: "Where the contractile-element force F_CE comes from",
        items: &[
            ("activeForce", "F_CE = input muscle.activeForce, N (muscle.activation is still integrated and reported, but moves nothing)"),
            ("excitation", "F_CE = muscle.maxForce * muscle.activation (docs/model.md section 3), the activation following input \
                            muscle.excitation with first-order dynamics (muscle.activationDynamics, muscle.activationTime, \
                            muscle.deactivationTime)"),
        ],
    },
    Enumeration {
        name: "ActivationDynamics",
        description: "How the activation's time constant depends on the activation",
        items: &[
            ("constant", "da/dt = (u - a)/tau, tau = muscle.activationTime while u > a, else muscle.deactivationTime; \
                          u clamped to [0, 1], a(0) = 0: linear, so the muscle-tendon unit keeps closed-form responses"),
            ("openSim", "OpenSim's FirstOrderMuscleActivationDynamics (Thelen 2003): u and a clamped to \
                         [muscle.minimumActivation, 1], tau = muscle.activationTime * (0.5 + 1.5 a) while u > a, \
                         else muscle.deactivationTime / (0.5 + 1.5 a); a(0) = muscle.minimumActivation"),
        ],
    },
    Enumeration {
        name: "Geometry",
        description: "How the joint drive finds the muscle-tendon length from the ankle and knee angles",
        items: &[
            ("momentArm", "x1 = tendon.momentArm * ankle.angle (dorsiflexion stretches the unit), the knee ignored; \
                           x1 = 0 at ankle.angle = 0, so the rest lengths are tendon.restLength and muscle.restLength"),
            ("gait2354", "the path length l of OpenSim gait2354's med_gas_r, a polynomial in ankle.angle and knee.angle fitted to \
                          OpenSim's (data/opensim-gait2354/gait2354/med_gas_r_polynomial.csv) over ankle -0.6..0.45 rad, knee -1.6..0.17 rad \
                          (within 0.35 mm; beyond, it extrapolates); x1 = l - l(0, 0): at rest in the neutral pose"),
        ],
    },
    Enumeration {
        name: "Anthropometry",
        description: "Where the foot's mass, COM and inertia come from",
        items: &[
            ("explicit", "foot.mass, foot.inertia, foot.com.x, foot.com.y as set"),
            ("winter", "Winter's table from body.mass and the segment end foot.toe.x, foot.toe.y"),
        ],
    },
    Enumeration {
        name: "Lever",
        description: "How the Achilles tendon's moment arm about the ankle is found",
        items: &[
            ("fixed", "tendon.momentArm"),
            ("geometry", "from the heel insertion heel.x, heel.y and the tendon angle tendon.phi"),
        ],
    },
];

use Causality::{CalculatedParameter, Input, Output, Parameter};
use Variability::{Continuous, Fixed};

const fn real(
    unit: &'static str,
    display_unit: Option<&'static str>,
    start: f64,
    min: Option<f64>,
) -> Kind {
    Kind::Real {
        unit: Some(unit),
        display_unit,
        start: Some(start),
        min,
        max: None,
        nominal: None,
    }
}

const fn output(unit: &'static str, display_unit: Option<&'static str>) -> Kind {
    Kind::Real {
        unit: Some(unit),
        display_unit,
        start: None,
        min: None,
        max: None,
        nominal: None,
    }
}

/// A continuous state: an output with the `nominal` a solver scales it by.
const fn state(unit: &'static str, display_unit: Option<&'static str>, nominal: f64) -> Kind {
    Kind::Real {
        unit: Some(unit),
        display_unit,
        start: None,
        min: None,
        max: None,
        nominal: Some(nominal),
    }
}

/// Every variable of the FMU, in the order of modelDescription.xml.
#[rustfmt::skip]
pub const VARIABLES: &[Variable] = &[
    // ---- parameters -------------------------------------------------------
    Variable {
        name: names::DRIVE, vr: 1, causality: Parameter, variability: Fixed,
        kind: Kind::enumeration(ENUMERATIONS, "Drive", "auto"),
        description: "What drives the unit: force (input tendon.forceIn), length (input mtu.lengthChange), \
                      inverseDynamics (the ground reaction and foot motion inputs), joint (inputs ankle.angle, knee.angle), \
                      auto (the one drive whose inputs were given; none: force). An input the drive does not use, \
                      set to a value other than its start value, is refused (Error) naming drive",
    },
    Variable {
        name: "drive.used", vr: 90, causality: CalculatedParameter, variability: Fixed,
        // (the value before fmi2ExitInitializationMode resolves drive = auto)
        kind: Kind::enumeration(ENUMERATIONS, "Drive", "force"),
        description: "The drive that runs: drive, or with drive = auto the one it chose at the end of Initialization Mode",
    },
    Variable {
        name: names::PRESET, vr: 2, causality: Parameter, variability: Fixed,
        kind: Kind::Enumeration { type_name: "Preset", start: PRESET_CUSTOM },
        description: "custom uses muscle.b, muscle.k2, tendon.k1 and tendon.restLength as set; \
                      a thesis fit (volunteer, foot, movement) overrides them",
    },
    Variable {
        name: names::MUSCLE_B, vr: 3, causality: Parameter, variability: Fixed,
        kind: real("N.s/m", Some("N.s/mm"), 13_500.0, Some(0.0)),
        description: "Muscle damping b, > 0 (default: thesis V1 right plantarflexion, 13.5 N.s/mm)",
    },
    Variable {
        name: names::MUSCLE_K2, vr: 4, causality: Parameter, variability: Fixed,
        kind: real("N/m", Some("N/mm"), 90_000.0, Some(0.0)),
        description: "Muscle parallel stiffness k2, >= 0 (default: V1 right plantarflexion, 90 N/mm)",
    },
    Variable {
        name: names::TENDON_K1, vr: 5, causality: Parameter, variability: Fixed,
        kind: real("N/m", Some("N/mm"), 188_000.0, Some(0.0)),
        description: "Tendon stiffness k1 of F = k1*dref*(d/dref)^alpha with dref = 1 mm, > 0 \
                      (default: 188 N/mm, Lichtwark and Wilson's in-vivo walking value; the thesis fits, \
                      31-145 N/mm from low-load trials, are the presets)",
    },
    Variable {
        name: names::TENDON_ALPHA, vr: 6, causality: Parameter, variability: Fixed,
        kind: Kind::Integer { start: 1, min: 1, max: 3 },
        description: "Tendon law exponent alpha: 1 linear, 2 or 3 non-linear (docs/model.md Eqn 4.11)",
    },
    Variable {
        name: names::TENDON_REST_LENGTH, vr: 7, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), 0.1717, Some(0.0)),
        description: "Tendon rest (slack) length l_AT0, > 0 (default: V1 right, ultrasound, 171.7 mm)",
    },
    Variable {
        name: names::MUSCLE_REST_LENGTH, vr: 8, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), 0.25, Some(0.0)),
        description: "Gastrocnemius rest length l_GM0, > 0 (default: a typical adult belly length, 250 mm)",
    },
    Variable {
        name: names::MTU_GEOMETRY, vr: 9, causality: Parameter, variability: Fixed,
        kind: Kind::enumeration(ENUMERATIONS, "Geometry", "momentArm"),
        description: "Joint drive: how x1 and the moment arm tendon.leverArm follow the angles; \
                      momentArm: x1 = tendon.momentArm * ankle.angle, r = tendon.momentArm; \
                      gait2354: l and r = dl/d(ankle.angle) of OpenSim gait2354's med_gas_r, x1 = l - l(0, 0)",
    },
    // ---- activation (docs/model.md section 3: F_CE = a * F_max) ----------------------
    Variable {
        name: names::MUSCLE_ACTIVE_FORCE_SOURCE, vr: 10, causality: Parameter, variability: Fixed,
        kind: Kind::enumeration(ENUMERATIONS, "ActiveForceSource", "activeForce"),
        description: "Where F_CE comes from: activeForce (input muscle.activeForce, N) or excitation \
                      (muscle.maxForce * muscle.activation, the activation following input muscle.excitation); \
                      with drive = force the tendon force is imposed, so the excitation moves x2 and x1 but not tendon.force",
    },
    Variable {
        name: names::MUSCLE_MAX_FORCE, vr: 11, causality: Parameter, variability: Fixed,
        kind: real("N", None, 4690.5737704918, Some(0.0)),
        description: "Maximal contractile force F_max, >= 0 (muscle.activeForceSource = excitation); default: the sum of \
                      the max_isometric_force of gasmed_r (3115.51 N) and gaslat_r (1575.06 N) in the Rajagopal 2016 model \
                      as scaled for OpenSim's example3DWalking (data/opensim-rajagopal-emg/subject_walk_scaled.osim)",
    },
    Variable {
        name: names::MUSCLE_ACTIVATION_TIME, vr: 12, causality: Parameter, variability: Fixed,
        kind: real("s", Some("ms"), 0.010, Some(0.0)),
        description: "Activation time constant tau_act of da/dt = (u - a)/tau, tau = tau_act while u > a, > 0 \
                      (default 10 ms: OpenSim's FirstOrderMuscleActivationDynamics); muscle.activationDynamics = openSim \
                      scales it, tau = tau_act * (0.5 + 1.5 a), as OpenSim and Thelen 2003 do",
    },
    Variable {
        name: names::MUSCLE_DEACTIVATION_TIME, vr: 13, causality: Parameter, variability: Fixed,
        kind: real("s", Some("ms"), 0.040, Some(0.0)),
        description: "Deactivation time constant tau_deact, used while u <= a, > 0 \
                      (default 40 ms: OpenSim's FirstOrderMuscleActivationDynamics); muscle.activationDynamics = openSim \
                      scales it, tau = tau_deact / (0.5 + 1.5 a)",
    },
    Variable {
        name: names::MUSCLE_ACTIVATION_DYNAMICS, vr: 88, causality: Parameter, variability: Fixed,
        kind: Kind::enumeration(ENUMERATIONS, "ActivationDynamics", "constant"),
        description: "constant: da/dt = (u - a)/tau with tau = muscle.activationTime or muscle.deactivationTime, a(0) = 0; \
                      openSim: OpenSim's FirstOrderMuscleActivationDynamics::calcActivationDerivative (Thelen 2003), \
                      u and a clamped to [muscle.minimumActivation, 1], tau = tau_act * (0.5 + 1.5 a) while u > a, \
                      else tau_deact / (0.5 + 1.5 a), a(0) = muscle.minimumActivation",
    },
    Variable {
        name: names::MUSCLE_MINIMUM_ACTIVATION, vr: 89, causality: Parameter, variability: Fixed,
        kind: real("1", None, 0.01, Some(0.0)),
        description: "Minimum activation a_min of muscle.activationDynamics = openSim, in [0, 1): the floor of u and a, \
                      and a(0) (default 0.01: the minimum_activation and default_activation of gasmed_r and gaslat_r \
                      in data/opensim-rajagopal-emg/subject_walk_scaled.osim, and the default minimum_activation of \
                      OpenSim's Thelen2003Muscle and Millard2012EquilibriumMuscle); the constant form ignores it",
    },
    // ---- inverse dynamics parameters (docs/model.md section 2) ------------------
    Variable {
        name: "anthropometry", vr: 40, causality: Parameter, variability: Fixed,
        kind: Kind::enumeration(ENUMERATIONS, "Anthropometry", "explicit"),
        description: "Foot inertia: explicit (foot.mass, foot.inertia, foot.com.*) or winter (from body.mass and foot.toe.*)",
    },
    Variable {
        name: "foot.mass", vr: 41, causality: Parameter, variability: Fixed,
        kind: real("kg", None, 1.5131, Some(0.0)),
        description: "Foot mass (explicit anthropometry; default: OpenSim subject01 right foot)",
    },
    Variable {
        name: "foot.inertia", vr: 42, causality: Parameter, variability: Fixed,
        kind: real("kg.m2", None, 0.008449, Some(0.0)),
        description: "Foot moment of inertia about its COM, z axis (explicit anthropometry)",
    },
    Variable {
        name: "foot.com.x", vr: 43, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), 0.06139, None),
        description: "Foot COM relative to the ankle, foot frame x (explicit anthropometry)",
    },
    Variable {
        name: "foot.com.y", vr: 44, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), -0.01859, None),
        description: "Foot COM relative to the ankle, foot frame y (explicit anthropometry)",
    },
    Variable {
        name: "body.mass", vr: 45, causality: Parameter, variability: Fixed,
        kind: real("kg", None, 72.6, Some(0.0)),
        description: "Body mass (Winter anthropometry: foot mass = 0.0145 body.mass)",
    },
    Variable {
        name: "foot.toe.x", vr: 46, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), 0.129312, None),
        description: "Distal end of Winter's foot segment (e.g. the MTP joint) relative to the ankle, foot frame x",
    },
    Variable {
        name: "foot.toe.y", vr: 47, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), -0.0487842, None),
        description: "Distal end of Winter's foot segment relative to the ankle, foot frame y",
    },
    Variable {
        name: "gravity", vr: 48, causality: Parameter, variability: Fixed,
        kind: real("m/s2", None, 9.80665, None),
        description: "Gravitational acceleration (acting along -y)",
    },
    Variable {
        name: "tendon.lever", vr: 49, causality: Parameter, variability: Fixed,
        kind: Kind::enumeration(ENUMERATIONS, "Lever", "fixed"),
        description: "Achilles moment arm: fixed (tendon.momentArm) or geometry (heel.x, heel.y, tendon.phi)",
    },
    Variable {
        name: names::TENDON_MOMENT_ARM, vr: 50, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), 0.05, Some(0.0)),
        description: "Achilles tendon moment arm about the ankle, > 0 (fixed lever; joint drive with mtu.geometry = momentArm)",
    },
    Variable {
        name: "heel.x", vr: 51, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), -0.05433, None),
        description: "Achilles insertion on the heel relative to the ankle, foot frame x (geometry lever)",
    },
    Variable {
        name: "heel.y", vr: 52, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), -0.0148905, None),
        description: "Achilles insertion on the heel relative to the ankle, foot frame y (geometry lever)",
    },
    Variable {
        name: "tendon.phi", vr: 53, causality: Parameter, variability: Fixed,
        kind: real("rad", Some("deg"), std::f64::consts::FRAC_PI_2, None),
        description: "Angle of the tendon (heel upwards) to the foot's x axis; sets the tendon direction for ankle.contactForce",
    },
    // ---- physical sanity ----------------------------------------------------
    Variable {
        name: "tendon.strainWarning", vr: 54, causality: Parameter, variability: Fixed,
        kind: real("1", Some("%"), 0.10, Some(0.0)),
        description: "A step ends with a Warning, and a message, when tendon.strain rises above this \
                      (tendons start to fail at 6-10 %)",
    },
    Variable {
        name: "foot.contactRadius", vr: 55, causality: Parameter, variability: Fixed,
        kind: real("m", Some("mm"), 0.3, Some(0.0)),
        description: "Inverse dynamics: a ground reaction above 20 N acting farther than this from the ankle \
                      is reported (Warning) as a foot off the ground or a wrong centre of pressure",
    },
    // ---- inputs -----------------------------------------------------------
    Variable {
        name: names::TENDON_FORCE_IN, vr: 20, causality: Input, variability: Continuous,
        kind: real("N", None, 0.0, None),
        description: "Imposed tendon force F_AT (drive = force); a tendon only pulls, negative values count as slack",
    },
    Variable {
        name: names::MTU_LENGTH_CHANGE, vr: 21, causality: Input, variability: Continuous,
        kind: real("m", Some("mm"), 0.0, None),
        description: "Imposed muscle-tendon displacement x1 at the heel from rest, lengthening positive (drive = length)",
    },
    Variable {
        name: names::ANKLE_ANGLE, vr: 23, causality: Input, variability: Continuous,
        kind: real("rad", Some("deg"), 0.0, None),
        description: "Ankle angle (drive = joint), OpenSim gait2354's ankle_angle_r: dorsiflexion positive, 0 = neutral",
    },
    Variable {
        name: names::KNEE_ANGLE, vr: 24, causality: Input, variability: Continuous,
        kind: real("rad", Some("deg"), 0.0, None),
        description: "Knee angle (drive = joint), OpenSim gait2354's knee_angle_r (mtu.geometry = momentArm ignores it)",
    },
    Variable {
        name: names::MUSCLE_ACTIVE_FORCE, vr: 22, causality: Input, variability: Continuous,
        kind: real("N", None, 0.0, None),
        description: "Contractile-element force F_CE (activation times maximal force), \
                      used with muscle.activeForceSource = activeForce",
    },
    Variable {
        name: names::MUSCLE_EXCITATION, vr: 25, causality: Input, variability: Continuous,
        kind: real("1", None, 0.0, None),
        description: "Neural excitation u, 0-1 (e.g. a normalised EMG envelope or a controller's command): drives \
                      muscle.activation; values outside [0, 1] are clamped (with a warning, once per instance)",
    },
    // ---- inverse dynamics inputs (ground frame: x forward, y up) ----------
    Variable { name: names::GRF_X, vr: 60, causality: Input, variability: Continuous, kind: real("N", None, 0.0, None),
        description: "Ground reaction force on the foot, x" },
    Variable { name: names::GRF_Y, vr: 61, causality: Input, variability: Continuous, kind: real("N", None, 0.0, None),
        description: "Ground reaction force on the foot, y" },
    Variable { name: names::COP_X, vr: 62, causality: Input, variability: Continuous, kind: real("m", Some("mm"), 0.0, None),
        description: "Centre of pressure, x" },
    Variable { name: names::COP_Y, vr: 63, causality: Input, variability: Continuous, kind: real("m", Some("mm"), 0.0, None),
        description: "Centre of pressure, y" },
    Variable { name: names::GRF_TORQUE, vr: 64, causality: Input, variability: Continuous, kind: real("N.m", None, 0.0, None),
        description: "Free torque of the ground on the foot about z at the centre of pressure" },
    Variable { name: names::ANKLE_X, vr: 65, causality: Input, variability: Continuous, kind: real("m", Some("mm"), 0.0, None),
        description: "Ankle joint centre, x" },
    Variable { name: names::ANKLE_Y, vr: 66, causality: Input, variability: Continuous, kind: real("m", Some("mm"), 0.0, None),
        description: "Ankle joint centre, y" },
    Variable { name: names::FOOT_ANGLE, vr: 67, causality: Input, variability: Continuous, kind: real("rad", Some("deg"), 0.0, None),
        description: "Foot angle about z, counter-clockwise (the foot frame's rotation)" },
    Variable { name: names::FOOT_OMEGA, vr: 68, causality: Input, variability: Continuous, kind: real("rad/s", Some("deg/s"), 0.0, None),
        description: "Foot angular velocity (not needed by the Newton-Euler moment when foot.com.ax/ay are given)" },
    Variable { name: names::FOOT_ALPHA, vr: 69, causality: Input, variability: Continuous, kind: real("rad/s2", Some("deg/s2"), 0.0, None),
        description: "Foot angular acceleration" },
    Variable { name: names::FOOT_COM_AX, vr: 70, causality: Input, variability: Continuous, kind: real("m/s2", None, 0.0, None),
        description: "Acceleration of the foot's centre of mass, x" },
    Variable { name: names::FOOT_COM_AY, vr: 71, causality: Input, variability: Continuous, kind: real("m/s2", None, 0.0, None),
        description: "Acceleration of the foot's centre of mass, y" },
    // ---- outputs ----------------------------------------------------------
    Variable {
        name: names::TENDON_FORCE, vr: 30, causality: Output, variability: Continuous,
        kind: output("N", None),
        description: "Achilles tendon force F_AT",
    },
    Variable {
        name: names::MTU_DISPLACEMENT, vr: 31, causality: Output, variability: Continuous,
        kind: output("m", Some("mm")),
        description: "Muscle-tendon displacement x1 at the heel",
    },
    Variable {
        name: names::MUSCLE_ELONGATION, vr: 32, causality: Output, variability: Continuous,
        kind: state("m", Some("mm"), 1e-3),
        description: "Muscle elongation x2 (the first continuous state, nominal 1 mm)",
    },
    Variable {
        name: "muscle.activation", vr: 39, causality: Output, variability: Continuous,
        kind: state("1", None, 1.0),
        description: "Muscle activation a, 0-1 (the second continuous state): da/dt = (u - a)/tau, \
                      tau = muscle.activationTime if u > a else muscle.deactivationTime, a(0) = 0; \
                      muscle.activationDynamics = openSim: OpenSim's scaled tau, a in [muscle.minimumActivation, 1], \
                      a(0) = muscle.minimumActivation",
    },
    Variable {
        name: "muscle.velocity", vr: 33, causality: Output, variability: Continuous,
        kind: output("m/s", Some("mm/s")),
        description: "Muscle elongation rate dx2/dt (the state derivative)",
    },
    Variable {
        name: names::TENDON_ELONGATION, vr: 34, causality: Output, variability: Continuous,
        kind: output("m", Some("mm")),
        description: "Tendon elongation x1 - x2",
    },
    Variable {
        name: names::TENDON_STRAIN, vr: 35, causality: Output, variability: Continuous,
        kind: output("1", Some("%")),
        description: "Tendon strain (x1 - x2)/l_AT0; tendons start to fail at 6-10 %",
    },
    Variable {
        name: "tendon.length", vr: 36, causality: Output, variability: Continuous,
        kind: output("m", Some("mm")),
        description: "Tendon length l_AT0 + x1 - x2",
    },
    Variable {
        name: "muscle.length", vr: 37, causality: Output, variability: Continuous,
        kind: output("m", Some("mm")),
        description: "Muscle length l_GM0 + x2",
    },
    Variable {
        name: "mtu.length", vr: 38, causality: Output, variability: Continuous,
        kind: output("m", Some("mm")),
        description: "Muscle-tendon length l_GM0 + l_AT0 + x1 (the rest lengths' sum plus x1; \
                      drive = joint, mtu.geometry = momentArm: l_GM0 + l_AT0 + tendon.momentArm * ankle.angle; \
                      gait2354: OpenSim's med_gas_r path length, l(0, 0) + x1)",
    },
    // ---- inverse dynamics outputs -------------------------------------------
    Variable { name: "muscle.activationRate", vr: 87, causality: Output, variability: Continuous, kind: output("1/s", None),
        description: "da/dt (the derivative of muscle.activation)" },
    Variable { name: "ankle.moment", vr: 80, causality: Output, variability: Continuous, kind: output("N.m", None),
        description: "Net muscle moment on the foot about the ankle; negative = plantarflexion (OpenSim's sign)" },
    Variable { name: "ankle.force.x", vr: 81, causality: Output, variability: Continuous, kind: output("N", None),
        description: "Force of the shank on the foot at the ankle, x" },
    Variable { name: "ankle.force.y", vr: 82, causality: Output, variability: Continuous, kind: output("N", None),
        description: "Force of the shank on the foot at the ankle, y" },
    Variable { name: "ankle.contactForce.x", vr: 83, causality: Output, variability: Continuous, kind: output("N", None),
        description: "Bone-on-bone ankle force on the foot after removing the tendon pull, x" },
    Variable { name: "ankle.contactForce.y", vr: 84, causality: Output, variability: Continuous, kind: output("N", None),
        description: "Bone-on-bone ankle force on the foot after removing the tendon pull, y" },
    Variable { name: "tendon.leverArm", vr: 85, causality: Output, variability: Continuous, kind: output("m", Some("mm")),
        description: "Achilles tendon moment arm in use r: the inverse dynamics' lever (tendon.lever), \
                      or the joint drive's dl/d(ankle.angle) (mtu.geometry = momentArm: tendon.momentArm; gait2354: of med_gas_r's path)" },
    Variable { name: names::TENDON_ANKLE_MOMENT, vr: 86, causality: Output, variability: Continuous, kind: output("N.m", None),
        description: "Moment of the tendon on the foot about the ankle, -tendon.leverArm * tendon.force; \
                      negative = plantarflexion (OpenSim's sign)" },
];

/// The continuous states (Model Exchange) and their derivatives: x2 (docs/model.md
/// §3) and the activation a. The activation's τ switches where u = a, but
/// da/dt is 0 there from both sides, so no event indicator is needed.
pub const CONTINUOUS_STATES: &[ContinuousState] = &[
    ContinuousState {
        state: names::MUSCLE_ELONGATION,
        derivative: "muscle.velocity",
    },
    ContinuousState {
        state: "muscle.activation",
        derivative: "muscle.activationRate",
    },
];

/// Where the equations are not smooth: the tendon law's max(·, 0) (Eqn 4.11)
/// and F_AT = max(0, −M/r) (§2) are one and the same point, the tendon going
/// slack or taut, in every drive. The strain and contact warnings change no
/// equation, so they have no indicator.
pub const EVENT_INDICATORS: &[EventIndicator] = &[EventIndicator {
    name: "tendon.tension",
    description: "The tension the drive asks of the tendon, N, positive while it is taut: \
                  tendon.forceIn (force), -M/r (inverseDynamics), k1*(x1 - x2) (length, and joint with \
                  x1 from the angles through mtu.geometry)",
}];

/// x2, the tendon force of the force drive, the displacement of the length
/// drive and the joint angles of the joint drive (the knee through gait2354).
const UNIT: [&str; 5] = [
    names::MUSCLE_ELONGATION,
    names::TENDON_FORCE_IN,
    names::MTU_LENGTH_CHANGE,
    names::ANKLE_ANGLE,
    names::KNEE_ANGLE,
];

/// The muscle–tendon outputs: the unit's inputs, x2, and the inverse dynamics
/// that drives it in `inverseDynamics`.
const MUSCLE_TENDON: [&str; 16] = names::concat(UNIT, INVERSE_DYNAMICS);

/// The same and F_CE, which moves the muscle (dx2/dt, Eqn 4.10): the input,
/// or F_max times the activation state.
const MUSCLE_VELOCITY: [&str; 18] = names::concat(
    MUSCLE_TENDON,
    [names::MUSCLE_ACTIVE_FORCE, "muscle.activation"],
);

/// What every output and the derivative depend on (`ModelStructure`), as the
/// union over the drives; `achilles/tests/model_structure.rs` checks it against the
/// model by perturbing every input and the state.
#[rustfmt::skip]
pub const DEPENDENCIES: &[Dependency] = &[
    Dependency { unknown: names::TENDON_FORCE, knowns: &MUSCLE_TENDON },
    Dependency { unknown: names::MTU_DISPLACEMENT, knowns: &MUSCLE_TENDON },
    // the state itself, which depends on no other known (as the Reference FMUs declare it)
    Dependency { unknown: names::MUSCLE_ELONGATION, knowns: &[] },
    Dependency { unknown: "muscle.velocity", knowns: &MUSCLE_VELOCITY },
    Dependency { unknown: "muscle.activation", knowns: &[] },
    Dependency { unknown: "muscle.activationRate", knowns: &[names::MUSCLE_EXCITATION, "muscle.activation"] },
    Dependency { unknown: names::TENDON_ELONGATION, knowns: &MUSCLE_TENDON },
    Dependency { unknown: names::TENDON_STRAIN, knowns: &MUSCLE_TENDON },
    Dependency { unknown: "tendon.length", knowns: &MUSCLE_TENDON },
    Dependency { unknown: "muscle.length", knowns: &[names::MUSCLE_ELONGATION] },
    Dependency { unknown: "mtu.length", knowns: &MUSCLE_TENDON },
    Dependency { unknown: "ankle.moment", knowns: &INVERSE_DYNAMICS },
    Dependency { unknown: "ankle.force.x", knowns: &[names::GRF_X, names::FOOT_COM_AX] },
    Dependency { unknown: "ankle.force.y", knowns: &[names::GRF_Y, names::FOOT_COM_AY] },
    Dependency { unknown: "ankle.contactForce.x", knowns: &INVERSE_DYNAMICS },
    Dependency { unknown: "ankle.contactForce.y", knowns: &INVERSE_DYNAMICS },
    // the perpendicular distance of the tendon line turns with the foot: constant
    // and the joint drive's: constant for momentArm, dl/dθ_ankle(θ_ankle, θ_knee) for gait2354
    Dependency { unknown: "tendon.leverArm", knowns: &[names::ANKLE_ANGLE, names::KNEE_ANGLE] },
    // −r·F_AT: as tendon.force (whose knowns include the angles)
    Dependency { unknown: names::TENDON_ANKLE_MOMENT, knowns: &MUSCLE_TENDON },
];

/// The whole table.
pub const TABLE: Description = Description {
    model_name: MODEL_NAME,
    model_identifier: MODEL_IDENTIFIER,
    description: MODEL_DESCRIPTION,
    author: "The Achilles developers",
    license: "Apache-2.0",
    default_experiment: DEFAULT_EXPERIMENT,
    model_exchange: Some(ModelExchange {
        // it checks strain and contact there
        completed_integrator_step_not_needed: false,
        // fmpy's CVode sets inputs only in its root function (docs/fmu.md)
        continues_inputs: true,
    }),
    co_simulation: Some(CoSimulation {
        can_interpolate_inputs: true,
    }),
    units: UNITS,
    enumerations: ENUMERATIONS,
    variables: VARIABLES,
    continuous_states: CONTINUOUS_STATES,
    event_indicators: EVENT_INDICATORS,
    dependencies: DEPENDENCIES,
};
