//! The Achilles harness: steps any FMI 2.0 Co-Simulation FMU through its C ABI
//! against recorded gait data.

pub mod assignments;
pub mod c3d;
pub mod compare;
pub mod cosim;
pub mod demo;
pub mod emg;
pub mod fit;
pub mod importer;
pub mod kinematics;
pub mod output;
pub mod plot;
pub mod progress;
pub mod recordings;
pub mod run;
pub mod signal;
pub mod ssp;
pub mod stance;
pub mod summary;
pub mod versus;

// Re-exported so that `harness::input_file` and `harness::names` keep working.
pub use harness_base::{input_file, names};
