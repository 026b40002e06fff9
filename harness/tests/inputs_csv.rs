//! The csu-hmc trial's FMU input table (gait-data's kinematics, tested against OpenSim
//! and closed forms in gait/tests/kinematics.rs) written by the harness's CSV writer and
//! read back: the FMU input names, the values to the bit.

use std::path::Path;

use gait_data::kinematics::profile::MarkerProfile;
use gait_data::kinematics::{csu_hmc_fmu_inputs, ForcePlateOptions, MarkerOptions};
use gait_data::recordings::Recording;
use harness::output::write_csv;

#[test]
fn csu_trial_table_written_as_csv_reads_back_with_the_fmu_input_names() {
    let raw = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/csu-hmc-leg2d/rawdata.txt");
    let trial = csu_hmc_fmu_inputs(
        &raw,
        &MarkerProfile::csu_hmc_right(),
        &MarkerOptions::default(),
        &ForcePlateOptions::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let inputs = &trial.inputs;
    let k = &inputs.foot;
    // Writes as CSV and reads back with the FMU input names.
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("csu_inputs.csv");
    write_csv(&path, inputs.time(), &inputs.columns()).expect("write");
    let back = Recording::read(&path).unwrap_or_else(|error| panic!("{error}"));
    assert_eq!(back.len(), 301);
    assert_eq!(back.column("foot.com.ay"), Some(&k.com_ay[..]));
    let recording = inputs.to_recording(&path);
    assert_eq!(recording.columns.len(), 12);
    assert_eq!(
        recording
            .column("grf.torque")
            .map(|t| t.iter().all(|v| *v == 0.0)),
        Some(true)
    );
}
