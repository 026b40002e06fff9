//! The gastrocnemius–Achilles tendon physics of `docs/model.md`, in plain SI: the
//! foot's inverse dynamics (§2, [`inverse_dynamics`]), the muscle–tendon unit
//! (§3) with its activation dynamics ([`activation`]), the joint angles' geometry ([`joint`]) and the thesis parameter sets
//! ([`presets`]); and, for the `AnkleSegment` FMU, a rigid segment hinged at
//! the ankle ([`segment`]), with the same adaptive integrator ([`integrate`]);
//! for the `BalanceController` FMU, a delayed PD controller of a muscle's
//! force with its delay line ([`control`]).
//!
//! Nothing here knows about FMI: the FMU crate (`achilles`) binds it to its
//! variable table, and `harness fit` simulates it directly, both through the
//! same pieces: a preset applied to a unit ([`Preset::apply`]), the run over a
//! table of samples ([`sampled`]), the inputs over a step ([`Ramp`]) and the
//! variables' names ([`names`]). The continuous
//! state, its derivative and the algebraic outputs ([`MuscleTendon`]) are kept
//! apart from the time stepping ([`stepper`]), so a Model Exchange or FMI 3.0
//! layer can reuse them as they are.

pub mod activation;
pub mod control;
pub mod drive;
pub mod integrate;
pub mod inverse_dynamics;
pub mod joint;
pub mod muscle_tendon;
pub mod names;
pub mod presets;
pub mod ramp;
pub mod sampled;
pub mod segment;
pub mod stepper;
pub mod tendon;

pub use activation::{ActivationDynamics, Form as ActivationForm};
pub use control::{Between, DelayLine, DelayedPd, Feedback, PdLaw, Sample};
pub use muscle_tendon::{Muscle, MuscleTendon, Outputs, ParameterError};
pub use presets::{Preset, PRESETS};
pub use ramp::Ramp;
pub use segment::{Segment, SegmentState, SegmentStepper};
pub use stepper::{ActiveForce, Drive, StepError, Stepper, StepperInputs};
pub use tendon::{Tendon, TendonExponent};
