//! Achilles fitting and comparison over `harness run`: `harness fit` ([`fit`]: the tendon
//! and muscle parameters, or F_max and the activation time constants, estimated from
//! recorded trials with intervals and identifiability) and `harness versus` ([`versus`]: an
//! EMG-driven run against an ID-driven one per stance, with the least-squares F_max).

pub mod fit;
pub mod versus;

// The crates under the names fit and versus had in the harness (`crate::run`, …).
use fmi_importer as importer;
use gait_data::recordings;
use harness_base::{assignments, input_file, names};
use harness_report::{output, plot, progress};
use harness_run as run;
use harness_run::compare;
