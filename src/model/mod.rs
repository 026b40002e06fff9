//! The gastrocnemius–Achilles tendon physics of `MODEL.md` §3, in plain SI.
//!
//! Nothing here knows about FMI. The continuous state, its derivative and the
//! algebraic outputs ([`MuscleTendon`]) are kept apart from the time stepping
//! ([`stepper`]), so a Model Exchange or FMI 3.0 layer can reuse them as they are.

pub mod integrate;
pub mod inverse_dynamics;
pub mod muscle_tendon;
pub mod presets;
pub mod stepper;
pub mod tendon;

pub use muscle_tendon::{Muscle, MuscleTendon, Outputs, ParameterError};
pub use presets::{Preset, PRESETS};
pub use stepper::{Drive, Ramp, StepError, Stepper, StepperInputs};
pub use tendon::{Tendon, TendonExponent};
