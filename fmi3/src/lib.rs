//! The FMI 3.0 layer, over the version-neutral core (`fmu_core`: the variable
//! table, the [`Model`](fmu_core::Model) trait) that the FMI 2.0 layer `fmi2`
//! implements too: one model, two version layers (see this crate's README).
//!
//! - [`state`]: the FMI 3.0 state machine as data (states, each function's mask);
//! - [`instance`]: an instance, and [`instance::call`], the one place where
//!   pointers and states are checked, panics caught and status escalated;
//!   [`instance::INSTANCES`]: this layer's live instances;
//! - [`api`]: the FMI 3.0 functions of Model Exchange and Co-Simulation as
//!   generic, safe-as-possible Rust over any [`Model`](fmu_core::Model);
//! - [`sink`], [`types`]: the master's `fmi3LogMessageCallback`, the C types;
//! - `build` (feature `build`): the FMI 3.0 `modelDescription.xml` of a table.

pub mod api;
pub mod instance;
pub mod sink;
pub mod state;
pub mod types;

#[cfg(feature = "build")]
pub mod build;

use fmu_core::table::Description;

/// The value reference of the independent variable `time`.
pub const TIME_VR: u32 = 0;

/// The value reference of the table's event indicator `i` (0-based): one past
/// the largest of the table's, and so on.
pub fn event_indicator_vr(table: &Description, i: usize) -> u32 {
    let last = table.variables.iter().map(|v| v.vr).max().unwrap_or(0);
    last + 1 + i as u32
}

pub mod exports;
