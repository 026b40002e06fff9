//! The part of an FMI layer that does not depend on the version of the
//! standard: what a model declares and implements, and what a layer needs to
//! run it. `fmi2` implements FMI 2.0 over it and re-exports it under its old
//! paths (`fmi2::table`, `fmi2::Model`, …), so that a model library is written
//! once for every version.
//!
//! - [`table`]: the types a variable table is written in;
//! - [`model`]: the [`Model`] trait, the one thing a layer knows of a model;
//! - [`context`]: what a model's code gets from the layer during a call;
//! - [`access`]: the per-value-reference entries the checks of every get and set use;
//! - [`fmu_state`]: saved FMU states, their bytes and their checks, for both layers;
//! - [`input_tracks`]: the continuous inputs between the instants a master sets them;
//! - [`logger`]: the master's logger behind a [`logger::Sink`] of the layer, and the
//!   log categories; [`Status`]: the outcome of a call, as both versions code it;
//! - [`registry`]: a set of live instances, by address, that a layer looks
//!   every call's pointer up in before using it;
//! - [`resources`]: the resource URI;
//! - [`args`]: the checks of a C call's arguments both layers make;
//! - [`states`]: the set-of-states type of each layer's state machine.

pub mod access;
pub mod args;
pub mod context;
pub mod fmu_state;
pub mod input_tracks;
pub mod logger;
pub mod model;
pub mod real_set;
pub mod registry;
pub mod resources;
pub mod states;
pub mod table;

pub use context::Context;
pub use model::{EventInfo, Failure, Model};

/// The outcome of a call, ordered by severity, with the codes FMI 2.0's
/// `fmi2Status` and FMI 3.0's `fmi3Status` both give it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}
