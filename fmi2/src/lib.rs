//! A generic FMI 2.0 layer, Model Exchange and Co-Simulation, for any model
//! that implements [`Model`] and declares its variables in a [`table::Description`].
//! It knows nothing of any particular model.
//!
//! - [`table`]: the types a variable table is written in;
//! - [`state`]: both state machines as data (states, and each function's mask);
//! - [`context`]: what a model's code gets from the layer during a call;
//! - [`instance`]: an instance, and [`instance::call`], the one place where
//!   pointers and states are checked, panics caught and status escalated;
//! - [`registry`]: the live instances, by address, which every call's pointer
//!   is looked up in before it is used;
//! - [`access`]: the per-value-reference entries the checks of every get and set use;
//! - [`api`]: every FMI function as generic, safe-as-possible Rust;
//! - [`logger`], [`resources`], [`types`]: the master's logger, the resource
//!   URI, the C types;
//! - `exports.rs`: the template of the 44 C symbols, compiled in the FMU's crate,
//!   and [`export!`], the same as a macro (written by `build.rs`) that an FMU's
//!   thin cdylib calls with its model;
//! - `build` (feature `build`): what an FMU's `build.rs` generates from its table.

pub mod access;
pub mod api;
pub mod context;
pub mod input_tracks;
pub mod instance;
pub mod logger;
pub mod model;
pub mod registry;
pub mod resources;
pub mod state;
pub mod table;
pub mod types;

#[cfg(feature = "build")]
pub mod build;

pub use context::Context;

include!(concat!(env!("OUT_DIR"), "/export_macro.rs"));
pub use model::{EventInfo, Failure, Model};
