//! The BalanceController FMU's variable table: every model variable declared
//! once (name, value reference, type, causality, variability, unit, start,
//! description), with the output's dependencies.
//!
//! A crate of its own (`balance-controller-table`) so that the model library's `build.rs`
//! reads it as a build-dependency and generates, through `fmi2::build`,
//! `modelDescription.xml`, the value-reference and slot constants and the
//! access table from it; the model library re-exports it as `variables`, and
//! the packager renders the variable documentation from it.
//!
//! The controller is the delayed PD model of human standing balance (Peterka
//! 2002, J Neurophysiol 88:1097) commanding a calf muscle's active force,
//! `force = clamp(force.bias + kp·(angle(t − delay) − angle.reference) +
//! kd·omega(t − delay), force.min, force.max)`. The defaults are of the
//! order that holds the standing body upright through the Achilles tendon
//! (a 5 cm moment arm turns 16000 N/rad into 800 N.m/rad of ankle stiffness,
//! above the body's m·g·d ≈ 600 N.m/rad) with a 0.1 s loop delay.

use fmi2::table::{
    Causality, CoSimulation, DefaultExperiment, Dependency, Description, DisplayUnit, Kind,
    ModelExchange, Unit, Variability, Variable,
};

pub const MODEL_NAME: &str = "BalanceController";
pub const MODEL_IDENTIFIER: &str = "BalanceController";
pub const MODEL_DESCRIPTION: &str =
    "A delayed proportional-derivative controller of a muscle's active force \
(the delayed PD model of standing balance, Peterka 2002): force = clamp(force.bias \
+ kp*(angle(t - delay) - angle.reference) + kd*omega(t - delay), force.min, force.max)";

/// Default experiment: start, stop, communication step (s).
pub const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment {
    start_time: 0.0,
    stop_time: 2.0,
    step_size: 1e-3,
};

const DEG: &[DisplayUnit] = &[DisplayUnit {
    name: "deg",
    factor: 57.29577951308232,
}];
const DEG_S: &[DisplayUnit] = &[DisplayUnit {
    name: "deg/s",
    factor: 57.29577951308232,
}];

#[rustfmt::skip]
pub const UNITS: &[Unit] = &[
    Unit { name: "N", kg: 1, m: 1, s: -2, rad: 0, display_units: &[] },
    Unit { name: "N/rad", kg: 1, m: 1, s: -2, rad: -1, display_units: &[] },
    Unit { name: "N.s/rad", kg: 1, m: 1, s: -1, rad: -1, display_units: &[] },
    Unit { name: "s", kg: 0, m: 0, s: 1, rad: 0, display_units: &[] },
    Unit { name: "rad", kg: 0, m: 0, s: 0, rad: 1, display_units: DEG },
    Unit { name: "rad/s", kg: 0, m: 0, s: -1, rad: 1, display_units: DEG_S },
];

use Causality::{Input, Output, Parameter};
use Variability::{Continuous, Fixed};

const fn real(
    unit: &'static str,
    display_unit: Option<&'static str>,
    start: Option<f64>,
    min: Option<f64>,
) -> Kind {
    Kind::Real {
        unit: Some(unit),
        display_unit,
        start,
        min,
        max: None,
        nominal: None,
    }
}

/// Every variable of the FMU, in the order of modelDescription.xml.
#[rustfmt::skip]
pub const VARIABLES: &[Variable] = &[
    // ---- parameters -------------------------------------------------------
    Variable {
        name: "kp", vr: 1, causality: Parameter, variability: Fixed,
        kind: real("N/rad", None, Some(16000.0), None),
        description: "Proportional gain: force per rad of delayed angle above angle.reference \
                      (positive: a forward lean asks for more calf force)",
    },
    Variable {
        name: "kd", vr: 2, causality: Parameter, variability: Fixed,
        kind: real("N.s/rad", None, Some(4000.0), None),
        description: "Derivative gain: force per rad/s of delayed omega",
    },
    Variable {
        name: "delay", vr: 3, causality: Parameter, variability: Fixed,
        kind: real("s", None, Some(0.1), Some(0.0)),
        description: "Feedback time delay, >= 0 (0: a pure PD controller, the force follows \
                      its inputs directly); before the start time the inputs are taken constant \
                      at their start values",
    },
    Variable {
        name: "angle.reference", vr: 4, causality: Parameter, variability: Fixed,
        kind: real("rad", Some("deg"), Some(0.0), None),
        description: "The angle the controller holds (the proportional term is zero there)",
    },
    Variable {
        name: "force.bias", vr: 5, causality: Parameter, variability: Fixed,
        kind: real("N", None, Some(0.0), None),
        description: "Force at angle = angle.reference and omega = 0 (e.g. the tone that balances \
                      gravity's torque at the reference)",
    },
    Variable {
        name: "force.min", vr: 6, causality: Parameter, variability: Fixed,
        kind: real("N", None, Some(0.0), None),
        description: "Lower limit of the force (default 0: a muscle only pulls)",
    },
    Variable {
        name: "force.max", vr: 7, causality: Parameter, variability: Fixed,
        kind: real("N", None, Some(1e5), None),
        description: "Upper limit of the force, > force.min (set it first to raise force.min above it)",
    },
    // ---- inputs -----------------------------------------------------------
    Variable {
        name: "angle", vr: 20, causality: Input, variability: Continuous,
        kind: real("rad", Some("deg"), Some(0.0), None),
        description: "The controlled angle (e.g. AnkleSegment's ankle.angle: positive = forward lean)",
    },
    Variable {
        name: "omega", vr: 21, causality: Input, variability: Continuous,
        kind: real("rad/s", Some("deg/s"), Some(0.0), None),
        description: "The rate of the controlled angle (e.g. AnkleSegment's ankle.omega)",
    },
    // ---- outputs ----------------------------------------------------------
    Variable {
        name: "force", vr: 30, causality: Output, variability: Continuous,
        kind: real("N", None, None, None),
        description: "The commanded active force (e.g. Achilles' muscle.activeForce): the law at \
                      the inputs of delay seconds ago",
    },
];

/// What the output depends on (`ModelStructure`). FMI 2.0 declares one
/// dependency list for every value of the fixed parameters, so it is the
/// union: with delay = 0 the force follows angle and omega directly (and at
/// the start time it does for any delay, through the constant pre-history);
/// with delay > 0 a master that assumes the dependency only sees an
/// algebraic loop that is not there. In the loop controller → Achilles →
/// AnkleSegment → controller, AnkleSegment's angle does not depend directly on
/// its torque, which breaks the loop either way.
#[rustfmt::skip]
pub const DEPENDENCIES: &[Dependency] = &[
    Dependency { unknown: "force", knowns: &["angle", "omega"] },
];

/// The whole table.
pub const TABLE: Description = Description {
    model_name: MODEL_NAME,
    model_identifier: MODEL_IDENTIFIER,
    description: MODEL_DESCRIPTION,
    author: "The Achilles developers",
    license: "Apache-2.0",
    default_experiment: DEFAULT_EXPERIMENT,
    // No continuous states (nx = 0): the delay line is recorded at
    // fmi2CompletedIntegratorStep and in Event Mode, so the master must call them.
    model_exchange: Some(ModelExchange {
        completed_integrator_step_not_needed: false,
        // fmpy sets inputs only in its root function (as for Achilles)
        continues_inputs: true,
    }),
    co_simulation: Some(CoSimulation {
        can_interpolate_inputs: true,
    }),
    units: UNITS,
    enumerations: &[],
    variables: VARIABLES,
    continuous_states: &[],
    event_indicators: &[],
    dependencies: DEPENDENCIES,
};
