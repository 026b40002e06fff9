//! The AnkleSegment FMU's variable table: every model variable declared once
//! (name, value reference, type, causality, variability, unit, start,
//! description), with its continuous states and dependencies.
//!
//! A crate of its own (`ankle-segment-table`) so that the model library's `build.rs`
//! reads it as a build-dependency and generates, through `fmi2::build`,
//! `modelDescription.xml`, the value-reference and slot constants and the
//! access table from it; the model library re-exports it as `variables`, and
//! the packager renders the variable documentation from it.
//!
//! The default segment is the body above the ankles in quiet standing, as one
//! inverted pendulum (e.g. Peterka 2002; Loram and Lakie 2002): a 70 kg adult
//! without the feet (2 × 1.45 % of the body mass, Winter 2009, Table 4.1),
//! 68 kg, whose centre of mass is 0.9 m above the ankle (0.55 of a 1.75 m
//! height from the ground, less the ankle's 0.039, Winter), with an inertia
//! about the ankle of m·d² + m·ρ² = 55.08 + 6.12 = 61.2 kg.m2 (ρ ≈ 0.3 m, the
//! body's radius of gyration about its centre of mass in the sagittal plane).

use fmi2::table::{
    Causality, CoSimulation, ContinuousState, DefaultExperiment, Dependency, Description,
    DisplayUnit, Kind, ModelExchange, Unit, Variability, Variable,
};

pub const MODEL_NAME: &str = "AnkleSegment";
pub const MODEL_IDENTIFIER: &str = "AnkleSegment";
pub const MODEL_DESCRIPTION: &str =
    "A rigid planar segment hinged at the ankle: the body above it \
in quiet standing (an inverted pendulum) or the foot hanging below it, \
J*der(omega) = m*g*d*sin(angle) - k*angle - c*omega + torque";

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
const DEG_S2: &[DisplayUnit] = &[DisplayUnit {
    name: "deg/s2",
    factor: 57.29577951308232,
}];

#[rustfmt::skip]
pub const UNITS: &[Unit] = &[
    Unit { name: "kg", kg: 1, m: 0, s: 0, rad: 0, display_units: &[] },
    Unit { name: "m", kg: 0, m: 1, s: 0, rad: 0, display_units: &[] },
    Unit { name: "kg.m2", kg: 1, m: 2, s: 0, rad: 0, display_units: &[] },
    Unit { name: "m/s2", kg: 0, m: 1, s: -2, rad: 0, display_units: &[] },
    Unit { name: "N.m", kg: 1, m: 2, s: -2, rad: 0, display_units: &[] },
    Unit { name: "N.m/rad", kg: 1, m: 2, s: -2, rad: -1, display_units: &[] },
    Unit { name: "N.m.s/rad", kg: 1, m: 2, s: -1, rad: -1, display_units: &[] },
    Unit { name: "rad", kg: 0, m: 0, s: 0, rad: 1, display_units: DEG },
    Unit { name: "rad/s", kg: 0, m: 0, s: -1, rad: 1, display_units: DEG_S },
    Unit { name: "rad/s2", kg: 0, m: 0, s: -2, rad: 1, display_units: DEG_S2 },
];

use Causality::{Input, Output, Parameter};
use Variability::{Continuous, Fixed};

const fn real(unit: &'static str, start: f64, min: Option<f64>) -> Kind {
    Kind::Real {
        unit: Some(unit),
        display_unit: None,
        start: Some(start),
        min,
        max: None,
        nominal: None,
    }
}

/// An angle, shown in degrees.
const fn angle(unit: &'static str, display_unit: &'static str, start: f64) -> Kind {
    Kind::Real {
        unit: Some(unit),
        display_unit: Some(display_unit),
        start: Some(start),
        min: None,
        max: None,
        nominal: None,
    }
}

/// An output shown in degrees; a continuous state when it has a `nominal`.
const fn output(unit: &'static str, display_unit: &'static str, nominal: Option<f64>) -> Kind {
    Kind::Real {
        unit: Some(unit),
        display_unit: Some(display_unit),
        start: None,
        min: None,
        max: None,
        nominal,
    }
}

/// Every variable of the FMU, in the order of modelDescription.xml.
#[rustfmt::skip]
pub const VARIABLES: &[Variable] = &[
    // ---- parameters -------------------------------------------------------
    Variable {
        name: "segment.mass", vr: 1, causality: Parameter, variability: Fixed,
        kind: real("kg", 68.0, Some(0.0)),
        description: "Segment mass m, >= 0 (default: a 70 kg body without its feet)",
    },
    Variable {
        name: "segment.comDistance", vr: 2, causality: Parameter, variability: Fixed,
        kind: real("m", 0.9, None),
        description: "Distance d from the ankle to the segment's centre of mass, signed: positive above \
                      the ankle (the body in standing), negative below it (a hanging foot); default 0.9 m",
    },
    Variable {
        name: "segment.inertia", vr: 3, causality: Parameter, variability: Fixed,
        kind: real("kg.m2", 61.2, Some(0.0)),
        description: "Moment of inertia J about the ankle, > 0 and >= m*d^2 \
                      (default: m*d^2 + m*(0.3 m)^2 = 61.2 kg.m2)",
    },
    Variable {
        name: "gravity", vr: 4, causality: Parameter, variability: Fixed,
        kind: real("m/s2", 9.80665, None),
        description: "Gravitational acceleration g (0 turns gravity off)",
    },
    Variable {
        name: "joint.stiffness", vr: 5, causality: Parameter, variability: Fixed,
        kind: real("N.m/rad", 0.0, Some(0.0)),
        description: "Passive joint stiffness k about angle 0, >= 0 (default 0: the muscle-tendon unit \
                      driving ankle.torque is the stiffness; upright standing needs k > m*g*d)",
    },
    Variable {
        name: "joint.damping", vr: 6, causality: Parameter, variability: Fixed,
        kind: real("N.m.s/rad", 0.0, Some(0.0)),
        description: "Passive joint damping c, >= 0 (default 0)",
    },
    Variable {
        name: "ankle.angleStart", vr: 7, causality: Parameter, variability: Fixed,
        kind: angle("rad", "deg", 0.0),
        description: "Initial angle of the segment from the vertical through the ankle \
                      (positive in the sense of ankle.torque: forward lean = dorsiflexion)",
    },
    Variable {
        name: "ankle.omegaStart", vr: 8, causality: Parameter, variability: Fixed,
        kind: angle("rad/s", "deg/s", 0.0),
        description: "Initial angular velocity of the segment",
    },
    // ---- inputs -----------------------------------------------------------
    Variable {
        name: "ankle.torque", vr: 20, causality: Input, variability: Continuous,
        kind: real("N.m", 0.0, None),
        description: "Torque on the segment about the ankle (e.g. the muscles'), positive in the +angle sense",
    },
    // ---- outputs ----------------------------------------------------------
    Variable {
        name: "ankle.angle", vr: 30, causality: Output, variability: Continuous,
        kind: output("rad", "deg", Some(0.1)),
        description: "Angle of the segment from the vertical through the ankle (a continuous state)",
    },
    Variable {
        name: "ankle.omega", vr: 31, causality: Output, variability: Continuous,
        kind: output("rad/s", "deg/s", Some(0.1)),
        description: "Angular velocity of the segment, der(ankle.angle) (a continuous state)",
    },
    Variable {
        name: "ankle.alpha", vr: 32, causality: Output, variability: Continuous,
        kind: output("rad/s2", "deg/s2", None),
        description: "Angular acceleration of the segment, der(ankle.omega)",
    },
];

/// The two continuous states (Model Exchange) and their derivatives.
pub const CONTINUOUS_STATES: &[ContinuousState] = &[
    ContinuousState {
        state: "ankle.angle",
        derivative: "ankle.omega",
    },
    ContinuousState {
        state: "ankle.omega",
        derivative: "ankle.alpha",
    },
];

/// What every output and derivative depends on (`ModelStructure`).
#[rustfmt::skip]
pub const DEPENDENCIES: &[Dependency] = &[
    Dependency { unknown: "ankle.angle", knowns: &["ankle.angle"] },
    Dependency { unknown: "ankle.omega", knowns: &["ankle.omega"] },
    Dependency { unknown: "ankle.alpha", knowns: &["ankle.angle", "ankle.omega", "ankle.torque"] },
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
        completed_integrator_step_not_needed: true,
        // fmpy's CVode sets inputs only in its root function (as for Achilles)
        continues_inputs: true,
    }),
    co_simulation: Some(CoSimulation {
        can_interpolate_inputs: true,
    }),
    units: UNITS,
    enumerations: &[],
    variables: VARIABLES,
    continuous_states: CONTINUOUS_STATES,
    event_indicators: &[],
    dependencies: DEPENDENCIES,
};
