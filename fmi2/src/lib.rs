//! A generic FMI 2.0 layer, Model Exchange and Co-Simulation, for any model
//! that implements [`Model`] and declares its variables in a [`table::Description`].
//! It knows nothing of any particular model.
//!
//! The version-neutral part is the crate `fmu_core`, re-exported here under
//! its old paths: [`table`], [`model`] ([`Model`]), [`context`], [`access`],
//! [`input_tracks`], [`logger`], [`registry`], [`resources`]. FMI 2.0's own:
//!
//! - [`state`]: both state machines as data (states, and each function's mask);
//! - [`instance`]: an instance, and [`instance::call`], the one place where
//!   pointers and states are checked, panics caught and status escalated;
//!   [`instance::INSTANCES`]: the live instances, by address, which every
//!   call's pointer is looked up in before it is used;
//! - [`api`]: every FMI function as generic, safe-as-possible Rust;
//! - [`sink`], [`types`]: the master's `fmi2CallbackLogger`, the C types;
//! - `exports.rs`: the template of the 44 C symbols, compiled in the FMU's crate,
//!   and [`export!`], the same as a macro (written by `build.rs`) that an FMU's
//!   thin cdylib calls with its model;
//! - `build` (feature `build`): what an FMU's `build.rs` generates from its table.

pub mod api;
pub mod instance;
pub mod sink;
pub mod state;
pub mod types;

pub use fmu_core::{
    access, context, input_tracks, logger, model, registry, resources, table, Status,
};

#[cfg(feature = "build")]
pub mod build;

pub use context::Context;

include!(concat!(env!("OUT_DIR"), "/export_macro.rs"));
pub use model::{EventInfo, Failure, Model};
