//! The marker-driven run on the csu-hmc trial through the FMU's C ABI: it
//! completes, reports the marker gaps it filled, and the ankle moment peaks in
//! stance within the physiological range of walking: docs/model.md §5 gives
//! about 1.7–1.8 N·m/kg plantarflexion at the peak for typical walking; one
//! trial's speed and subject may differ, so 1.2–2.0 N·m/kg is accepted.

use harness::kinematics::profile::{FootMarkers, MarkerProfile};
use harness::kinematics::{ForcePlateOptions, MarkerOptions};
use harness::run::{markers, run};
mod common;

#[test]
fn csu_hmc_marker_driven_run_peaks_in_the_physiological_range() {
    let out = tempfile::tempdir().unwrap();
    let fmu = common::fmu_dir();
    let prepared = markers::csu_hmc(
        fmu.path().to_path_buf(),
        None,
        out.path(),
        &MarkerProfile::csu_hmc_right(),
        &MarkerOptions::default(),
        &ForcePlateOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // RLM drops out at 7.38 s and from 7.43 to 7.46 s (SOURCE.md: 22 NaN samples, 5 of them RLM)
    let rlm: Vec<_> = prepared.gaps.iter().filter(|g| g.marker == "RLM").collect();
    assert!(!rlm.is_empty(), "gaps: {:?}", prepared.gaps);
    assert!(
        rlm.iter()
            .any(|g| (g.start_time - 7.43).abs() < 1e-9 && (g.end_time - 7.46).abs() < 1e-9),
        "{rlm:?}"
    );

    let result = run(&prepared.config).unwrap_or_else(|e| panic!("{e}"));
    let time = result.time();
    let moment = result.output("ankle.moment").expect("ankle.moment");
    assert_eq!(time.len(), 301);
    // the two complete right-belt stances: about 7.20-7.96 s and 8.40-9.15 s
    for (from, to) in [(7.20, 7.98), (8.40, 9.17)] {
        let peak = time
            .iter()
            .zip(moment)
            .filter(|(t, _)| (from..=to).contains(*t))
            .map(|(_, m)| -m / prepared.body_mass)
            .fold(f64::NEG_INFINITY, f64::max);
        println!("stance {from}-{to} s: peak plantarflexion {peak:.3} N.m/kg");
        assert!(
            (1.2..=2.0).contains(&peak),
            "peak plantarflexion {peak} N.m/kg in {from}-{to} s"
        );
    }
    assert!(result.summary.to_string().contains("N.m/kg"));
}

/// `harness markers` takes its markers from a profile like `harness run` on a C3D: a TOML
/// profile naming another toe (the knee marker RLEK, absurd but present) changes the foot's
/// geometry (toe_local) and so the inputs; one naming a marker the recording lacks is refused
/// with the marker named.
#[test]
fn the_markers_come_from_the_profile() {
    let fmu = common::fmu_dir();
    let prepare = |foot: &FootMarkers| {
        let out = tempfile::tempdir().unwrap();
        markers::csu_hmc(
            fmu.path().to_path_buf(),
            None,
            out.path(),
            foot,
            &MarkerOptions::default(),
            &ForcePlateOptions::default(),
        )
        .map(|p| std::fs::read_to_string(p.input_table).unwrap())
    };
    let default = prepare(&MarkerProfile::csu_hmc_right()).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("lab.toml");
    std::fs::write(
        &toml,
        "[right]\nheel = \"RHEE\"\nankle = \"RLM\"\ntoe = \"RMT5\"\n",
    )
    .unwrap();
    let same = MarkerProfile::read_toml(&toml).unwrap().right.unwrap();
    assert_eq!(prepare(&same).unwrap(), default, "the same markers by TOML");
    let knee = FootMarkers {
        toe: "RLEK".into(),
        ..same.clone()
    };
    assert_ne!(prepare(&knee).unwrap(), default);
    let missing = FootMarkers {
        toe: "RTOE".into(),
        ..same
    };
    let error = prepare(&missing)
        .expect_err("no RTOE in the recording")
        .to_string();
    assert!(error.contains("RTOE"), "{error}");
}

/// Acceptance 3 of the inverse-dynamics work: the harness derives ω, α and the
/// COM acceleration itself (6 Hz zero-lag Butterworth, central differences)
/// from the OpenSim trial's ankle position and foot angle only; through the
/// FMU the ankle moment stays within OpenSim's own ID regression bound,
/// RMS ≤ 2 N·m, of OpenSim's result.
#[test]
fn derived_kinematics_through_the_fmu_match_opensim_within_2_nm_rms() {
    use harness::kinematics::{
        foot_kinematics_from_recording, Filter, FmuInputTable, GroundReactionSeries, Series,
        Vector2,
    };
    use harness::recordings::Recording;
    let root = harness::run::default_trial::workspace_root();
    let tsv = root.join(
        "data/opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv",
    );
    let rec = Recording::read(&tsv).unwrap();
    let col = |name| Series::from_recording(&rec, name).unwrap();
    // foot COM minus ankle centre in calcn_r (derived_right_foot_parameters.json)
    let com = Vector2::new(0.11572 - 0.05433, 0.02814 - 0.04673);
    let foot = foot_kinematics_from_recording(
        &rec,
        "ankle_r_x_m",
        "ankle_r_y_m",
        "foot_r_angle_rad",
        com,
        Filter::Butterworth { cutoff_hz: 6.0 },
    )
    .unwrap();
    let ground = GroundReactionSeries::from_cop(
        &rec.time,
        col("grf_r_fx_N"),
        col("grf_r_fy_N"),
        col("cop_r_x_m"),
        col("cop_r_y_m"),
        col("grf_r_torque_z_Nm"),
    )
    .unwrap();
    let table = FmuInputTable::new(ground, foot).unwrap();
    let out = tempfile::tempdir().unwrap();
    let csv = out.path().join("derived.csv");
    harness::output::write_csv(&csv, table.time(), &table.columns()).unwrap();

    let fmu = common::fmu_dir();
    let mut config = harness::run::RunConfig::new(fmu.path().to_path_buf());
    config.inputs = vec![csv];
    config.settings = vec![harness::run::Setting::new(
        "drive",
        "inverseDynamics",
        "test",
    )];
    let result = run(&config).unwrap_or_else(|e| panic!("{e}"));
    let moment = result.output("ankle.moment").unwrap();
    let reference = rec.column("ankle_angle_r_moment_opensimID_Nm").unwrap();
    let n = moment.len() as f64;
    let rms = (moment
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let max = moment
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("derived kinematics: RMS {rms:.3} N.m, max {max:.3} N.m");
    assert_eq!(moment.len(), 151);
    assert!(rms <= 2.0, "RMS {rms} N.m");
}
