//! A generic FMI 2.0 Co-Simulation layer: state machine, logging, value access,
//! FMU state. It knows a model only through [`Model`] and its variable table.

pub mod api;
pub mod exports;
pub mod instance;
pub mod logger;
pub mod model;
pub mod resources;
pub mod state;
pub mod types;

pub use instance::Context;
pub use model::{Failure, Model};
