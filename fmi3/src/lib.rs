//! The FMI 3.0 layer, over the version-neutral core (`fmu_core`: the variable
//! table, the [`Model`](fmu_core::Model) trait) that the FMI 2.0 layer `fmi2`
//! implements too: one model, two version layers (see this crate's README).
//!
//! - `build` (feature `build`): the FMI 3.0 `modelDescription.xml` of a table.

#[cfg(feature = "build")]
pub mod build;
