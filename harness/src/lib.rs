//! The Achilles harness: steps any FMI 2.0 Co-Simulation FMU through its C ABI
//! against recorded gait data.

pub mod demo;
pub mod emg;

// Re-exported so that the paths `harness::input_file`, `harness::c3d`, … keep working.
pub use achilles_fit::{fit, versus};
pub use fmi_importer as importer;
pub use gait_data::{c3d, kinematics, recordings, signal, stance};
pub use harness_base::{assignments, input_file, names};
pub use harness_report::{output, plot, progress};
pub use harness_run as run;
pub use harness_run::{compare, summary};
pub use ssp_cosim as cosim;
pub use ssp_system as ssp;
