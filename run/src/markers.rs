//! The marker-driven run, the thesis' way: heel, lateral-malleolus and toe
//! markers plus a force plate give the foot's kinematics and ground reaction
//! ([`crate::kinematics`]), which then drive the FMU's inverse dynamics through
//! an ordinary [`run`](super::run).
//!
//! The shipped example is the csu-hmc planar walking trial
//! (`data/csu-hmc-leg2d/rawdata.txt`: markers RHEE, RLM, RMT5, plate FP2,
//! body mass 67.2 kg) with Winter's foot.

use super::default_trial::workspace_root;
use super::{RunConfig, RunError, Setting};
use crate::kinematics::profile::FootMarkers;
use crate::kinematics::{csu_hmc_fmu_inputs, FilledGap, ForcePlateOptions, MarkerOptions};
use crate::output::write_csv;
use std::path::{Path, PathBuf};

/// The csu-hmc trial, relative to the workspace root.
pub const CSU_HMC_TRIAL: &str = "data/csu-hmc-leg2d/rawdata.txt";

/// A marker-driven run, ready for [`run`](super::run).
#[derive(Debug, Clone)]
pub struct MarkerRun {
    /// The run: the derived input table, the inverse-dynamics drive and Winter's foot.
    pub config: RunConfig,
    /// Marker gaps that were filled, to report with the run.
    pub gaps: Vec<FilledGap>,
    /// The derived FMU input table (time + the 12 inverse-dynamics inputs).
    pub input_table: PathBuf,
    /// Body mass, kg.
    pub body_mass: f64,
}

/// Prepares the csu-hmc trial at `recording` (default [`CSU_HMC_TRIAL`]) for
/// `fmu` with the markers of `foot` (the built-in csu-hmc profile's right foot
/// unless told otherwise), writing the derived input table into `out`.
pub fn csu_hmc(
    fmu: PathBuf,
    recording: Option<&Path>,
    out: &Path,
    foot: &FootMarkers,
    markers: &MarkerOptions,
    plate: &ForcePlateOptions,
) -> Result<MarkerRun, RunError> {
    let path = recording.map_or_else(|| workspace_root().join(CSU_HMC_TRIAL), Path::to_path_buf);
    let trial = csu_hmc_fmu_inputs(&path, foot, markers, plate)
        .map_err(|e| RunError::Config(e.to_string()))?;
    std::fs::create_dir_all(out)
        .map_err(|e| RunError::Output(format!("cannot create {}: {e}", out.display())))?;
    let input_table = out.join("marker_inputs.csv");
    write_csv(&input_table, trial.inputs.time(), &trial.inputs.columns())
        .map_err(RunError::Output)?;

    let origin = format!("marker-driven run of {}", path.display());
    let mut config = RunConfig::new(fmu);
    // the table goes to the run as data; the file is a report of what the FMU is fed
    config.recordings = vec![trial.inputs.to_recording(&input_table)];
    config.settings = vec![
        Setting::new("drive", "inverseDynamics", &origin),
        Setting::new("anthropometry", "winter", &origin),
        Setting::real("body.mass", trial.body_mass_kg, &origin),
        Setting::real("foot.toe.x", trial.toe_local.x, &origin),
        Setting::real("foot.toe.y", trial.toe_local.y, &origin),
    ];
    config.body_mass = Some(trial.body_mass_kg);
    config.out = Some(out.to_path_buf());
    Ok(MarkerRun {
        config,
        gaps: trial.gaps,
        input_table,
        body_mass: trial.body_mass_kg,
    })
}
