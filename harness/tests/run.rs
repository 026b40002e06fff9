//! `harness::run` on OpenSim's subject01 walking trial (right foot) through the Achilles
//! FMU's inverse-dynamics drive, against independent references: OpenSim's own
//! inverse-dynamics ankle moment (`ankle_angle_r_moment_opensimID_Nm`), the moment arm
//! relation F_AT = −M / r_AT (docs/model.md §2), and the linear tendon law F = k1·δ with the
//! thesis' fitted k1 and ultrasound rest length read from `data/thesis/`.
//!
//! The FMU is the `libachilles_fmu.so` cargo built for this test run, laid out as an
//! unzipped FMU with `achilles::MODEL_DESCRIPTION_XML` (no packaging step needed).

mod common;
use common::fmu_dir;
use harness::run::default_trial::{self, FootParameters};
use harness::run::{run, RunConfig, RunError, RunResult, Setting};
use std::fs;
use std::path::Path;
use tempfile::TempDir;

/// The default trial through `fmu`, with `extra` settings after the built-in ones.
fn default_trial(fmu: &Path, extra: &[&str]) -> Result<RunResult, RunError> {
    let mut config = default_trial::config().expect("the default trial's files");
    config.fmu = fmu.to_path_buf();
    for text in extra {
        config
            .settings
            .push(Setting::parse(text).expect("name=value"));
    }
    run(&config)
}

fn ok(result: Result<RunResult, RunError>) -> RunResult {
    result.unwrap_or_else(|e| panic!("{e}"))
}

/// A field of `data/thesis/<file>` for the row whose first columns are `key`.
fn thesis_value(file: &str, key: &[&str], column: &str) -> f64 {
    let path = default_trial::workspace_root()
        .join("data/thesis")
        .join(file);
    let mut reader = csv::Reader::from_path(&path).expect("thesis table");
    let headers = reader.headers().expect("header").clone();
    let index = headers
        .iter()
        .position(|h| h == column)
        .unwrap_or_else(|| panic!("{column} not in {}", path.display()));
    for record in reader.records() {
        let record = record.expect("row");
        if key.iter().enumerate().all(|(i, k)| &record[i] == *k) {
            return record[index].parse().expect("a number");
        }
    }
    panic!("no row {key:?} in {}", path.display())
}

#[test]
fn explicit_foot_reproduces_opensim_ankle_moment_to_0_05_nm() {
    let fmu = fmu_dir();
    let result = ok(default_trial(fmu.path(), &[]));
    let c = result.comparison.as_ref().expect("a comparison");
    println!("explicit foot: {c}");
    assert_eq!(c.output, "ankle.moment");
    assert_eq!(c.reference, "ankle_angle_r_moment_opensimID_Nm");
    assert_eq!(c.samples, 151, "every frame compared");
    assert_eq!(result.time().len(), 151);
    assert!(
        c.max_abs_error <= 0.05,
        "max |error| {} N.m",
        c.max_abs_error
    );
    assert!(c.rms_error <= 0.01, "RMS {} N.m", c.rms_error);
    assert!(c.correlation > 0.9999, "r = {}", c.correlation);

    // OpenSim's peak (SOURCE.md): −130.3 N·m at t = 1.233 s, 1.79 N·m/kg for 72.6 kg.
    let peak = result
        .summary
        .peak_plantarflexion_moment
        .expect("a plantarflexion moment");
    assert!((peak.value + 130.3).abs() < 0.05, "peak {}", peak.value);
    assert!((peak.time - 1.2333).abs() < 1e-3, "at {}", peak.time);
    let per_kg = result.summary.moment_per_kg().expect("body mass known");
    assert!((per_kg - (-peak.value / 72.6)).abs() < 1e-12);
    assert!((per_kg - 1.79).abs() < 0.01, "{per_kg} N.m/kg");
}

#[test]
fn winter_foot_is_within_0_5_nm_rms_and_1_5_nm_max() {
    let fmu = fmu_dir();
    let foot = FootParameters::default_trial().expect("the foot JSON");
    let [toe_x, toe_y] = foot.toe_from_ankle();
    assert!((toe_x - 0.129312).abs() < 1e-9 && (toe_y + 0.0487842).abs() < 1e-9);
    let result = ok(default_trial(
        fmu.path(),
        &[
            "anthropometry=winter",
            "body.mass=72.6",
            &format!("foot.toe.x={toe_x:?}"),
            &format!("foot.toe.y={toe_y:?}"),
        ],
    ));
    let c = result.comparison.as_ref().expect("a comparison");
    println!("Winter foot: {c}");
    assert_eq!(c.samples, 151);
    assert!(c.rms_error <= 0.5, "RMS {} N.m", c.rms_error);
    assert!(
        c.max_abs_error <= 1.5,
        "max |error| {} N.m",
        c.max_abs_error
    );
    // Winter's foot is not the model's: the moment must differ measurably.
    assert!(
        c.max_abs_error > 0.05,
        "max |error| {} N.m",
        c.max_abs_error
    );
}

#[test]
fn tendon_force_and_strain_follow_the_lever_and_the_linear_tendon() {
    let fmu = fmu_dir();
    let result = ok(default_trial(
        fmu.path(),
        &[
            "preset=V1_right_plantarflexion",
            "tendon.alpha=1",
            "tendon.lever=fixed",
        ],
    ));
    let moment_arm = 0.05; // tendon.momentArm's start value, m
    assert_eq!(
        result.trajectory.parameter("tendon.momentArm"),
        Some(moment_arm)
    );
    let k1 = 1000.0
        * thesis_value(
            "fitted_parameters.csv",
            &["1", "right", "plantarflexion"],
            "k1_N_per_mm",
        );
    let rest = 1e-3
        * thesis_value(
            "tendon_lengths.csv",
            &["1", "right", "ultrasound"],
            "rest_length_mm",
        );
    assert_eq!((k1, rest), (36_000.0, 0.1717));

    let summary = &result.summary;
    let moment = summary.peak_plantarflexion_moment.expect("plantarflexion");
    let force = summary.peak_tendon_force.expect("tendon force");
    let expected_force = -moment.value / moment_arm;
    let relative = (force.value - expected_force).abs() / expected_force;
    println!(
        "peak moment {} N.m at {} s; peak tendon force {} N at {} s (−M/r = {expected_force} N, \
         relative error {relative:.2e}); {:.3} BW",
        moment.value,
        moment.time,
        force.value,
        force.time,
        summary.force_in_body_weights().unwrap_or(f64::NAN)
    );
    assert!(relative <= 1e-9, "relative error {relative:e}");
    assert_eq!(force.index, moment.index, "the peaks coincide");

    // At the peak: δ = F/k1 (Eqn 4.11, α = 1), ε = δ / l_AT0.
    let at = force.index;
    let elongation = result
        .output("tendon.elongation")
        .expect("tendon.elongation")[at];
    let strain = result.output("tendon.strain").expect("tendon.strain")[at];
    let expected_elongation = force.value / k1;
    println!(
        "elongation {elongation} m (F/k1 = {expected_elongation} m), strain {strain} \
         (δ/l_AT0 = {})",
        expected_elongation / rest
    );
    assert!((elongation - expected_elongation).abs() <= 1e-9 * expected_elongation);
    assert!((strain - expected_elongation / rest).abs() <= 1e-9 * strain);
    let peak_strain = summary.peak_tendon_strain.expect("strain");
    assert_eq!(peak_strain.index, at);
    // Where the moment is not plantarflexing, the tendon is slack in this model.
    let moments = result.output("ankle.moment").expect("ankle.moment");
    let forces = result.output("tendon.force").expect("tendon.force");
    for (m, f) in moments.iter().zip(forces) {
        let expected = (-m / moment_arm).max(0.0);
        assert!(
            (f - expected).abs() <= 1e-9 * expected.max(1.0),
            "{f} vs {expected}"
        );
    }
}

#[test]
fn step_option_resamples_the_inputs_onto_a_uniform_grid() {
    let fmu = fmu_dir();
    let mut config = default_trial::config().expect("default trial");
    config.fmu = fmu.path().to_path_buf();
    config.step = Some(1.0 / 120.0);
    let result = ok(run(&config));
    let time = result.time();
    // 2.499998 s of data at 120 Hz: 0, 1/120, …, 299/120 (= 2.491667 s).
    assert_eq!(time.len(), 300);
    assert!((time[1] - 1.0 / 120.0).abs() < 1e-15);
    // Every second point is one of OpenSim's frames (to the TSV's 1e-6 s rounding of
    // the times): there the moment is OpenSim's as at 60 Hz. In between, the inputs
    // (accelerations included) are interpolated linearly, and so is the reference.
    let c = result.comparison.as_ref().expect("comparison");
    assert_eq!(c.samples, 300);
    let moment = result.output("ankle.moment").expect("ankle.moment");
    let reference = &result.reference.as_ref().expect("reference").values;
    let at_frames = (0..300)
        .step_by(2)
        .map(|k| (moment[k] - reference[k]).abs())
        .fold(0.0, f64::max);
    println!("120 Hz: {c}\n  max |error| at the 60 Hz frames {at_frames:.6} N.m");
    assert!(
        at_frames <= 0.05,
        "max |error| at the frames {at_frames} N.m"
    );
    assert!(c.rms_error < 0.1, "RMS {} N.m", c.rms_error);
    assert!(c.max_abs_error < 0.5, "max {} N.m", c.max_abs_error);
}

#[test]
fn errors_name_the_file_and_what_is_wrong() {
    let fmu = fmu_dir();
    let dir = TempDir::new().expect("temp dir");
    let base = || {
        let mut config = RunConfig::new(fmu.path().to_path_buf());
        config.settings.push(Setting::new("drive", "force", "test"));
        config
    };

    // Time going back.
    let bad_time = dir.path().join("back.csv");
    fs::write(&bad_time, "time,tendon.forceIn\n0,1\n0.2,2\n0.1,3\n").unwrap();
    let mut config = base();
    config.inputs = vec![bad_time.clone()];
    let message = run(&config).expect_err("time goes back").to_string();
    assert!(
        message.contains("back.csv:4") && message.contains("time goes back"),
        "{message}"
    );

    // A second recording that does not cover the run.
    let long = dir.path().join("long.csv");
    fs::write(&long, "time,tendon.forceIn\n0,1\n1,2\n2,3\n").unwrap();
    let short = dir.path().join("short.csv");
    fs::write(&short, "time,other\n0.5,1\n1.5,2\n").unwrap();
    let mut config = base();
    config.inputs = vec![long.clone(), short];
    let message = run(&config).expect_err("not covered").to_string();
    assert!(
        message.contains("short.csv") && message.contains("covers 0.5 s to 1.5 s"),
        "{message}"
    );

    // A mapping to a variable the FMU lacks: the mapping file, line and close names.
    let mapping = dir.path().join("map.toml");
    fs::write(
        &mapping,
        "[columns]\n\"tendon.forceIn\" = \"tendon.forceIn\"\n\"grf.z\" = \"tendon.forceIn\"\n",
    )
    .unwrap();
    let mut config = base();
    config.inputs = vec![long.clone()];
    config.mapping = Some(mapping);
    let message = run(&config).expect_err("no grf.z").to_string();
    assert!(
        message.contains("map.toml:3") && message.contains("'grf.z'") && message.contains("grf.x"),
        "{message}"
    );

    // A parameter given as an input.
    let mapping = dir.path().join("param.toml");
    fs::write(&mapping, "[columns]\n\"foot.mass\" = \"tendon.forceIn\"\n").unwrap();
    config.mapping = Some(mapping);
    let message = run(&config).expect_err("a parameter").to_string();
    assert!(
        message.contains("param.toml:2") && message.contains("is a parameter"),
        "{message}"
    );

    // An unknown enumeration item lists the items.
    let mut config = base();
    config.inputs = vec![long.clone()];
    config
        .settings
        .push(Setting::parse("drive=inverse").unwrap());
    let message = run(&config).expect_err("no such item").to_string();
    assert!(
        message.contains("--set drive=inverse") && message.contains("inverseDynamics"),
        "{message}"
    );

    // A misspelt parameter.
    let mut config = base();
    config.inputs = vec![long.clone()];
    config.settings.push(Setting::parse("foot.mas=1").unwrap());
    let message = run(&config).expect_err("no such variable").to_string();
    assert!(message.contains("foot.mass"), "{message}");

    // A value the FMU refuses: its own message comes through.
    let mut config = base();
    config.inputs = vec![long];
    config
        .settings
        .push(Setting::parse("tendon.k1=-5").unwrap());
    let message = run(&config).expect_err("negative stiffness").to_string();
    assert!(message.contains("tendon.k1"), "{message}");
}

#[test]
fn two_rows_at_one_time_are_a_jump_and_more_or_one_at_an_end_are_refused() {
    let fmu = fmu_dir();
    let dir = TempDir::new().expect("temp dir");
    let config = |text: &str, step: Option<f64>| {
        let path = dir.path().join("jump.csv");
        fs::write(&path, text).unwrap();
        let mut config = RunConfig::new(fmu.path().to_path_buf());
        config.settings.push(Setting::new("drive", "force", "test"));
        config.inputs = vec![path];
        config.step = step;
        config
    };
    // On the file's times: the value from the jump on at its point, the one before it kept.
    let result = ok(run(&config(
        "time,tendon.forceIn\n0,100\n0.5,200\n0.5,400\n1,500\n",
        None,
    )));
    assert_eq!(result.inputs.time, [0.0, 0.5, 1.0]);
    let signal = result.inputs.signal("tendon.forceIn").expect("fed");
    assert_eq!(signal.values, [100.0, 400.0, 500.0]);
    assert_eq!(signal.jumps, [(1, 200.0)]);
    assert_eq!(result.inputs.jumps.len(), 1);
    assert!(
        result.inputs.jumps[0].contains("jump.csv lines 3 and 4: t = 0.5 s"),
        "{:?}",
        result.inputs.jumps
    );
    // --step 0.2: the FMU can vary its step, so the grid steps to the jump at 0.5 s too.
    let result = ok(run(&config(
        "time,tendon.forceIn\n0,100\n0.5,200\n0.5,400\n1,500\n",
        Some(0.2),
    )));
    let time: Vec<f64> = result
        .inputs
        .time
        .iter()
        .map(|t| (t * 1e9).round() / 1e9)
        .collect();
    assert_eq!(time, [0.0, 0.2, 0.4, 0.5, 0.6, 0.8, 1.0]);
    let signal = result.inputs.signal("tendon.forceIn").expect("fed");
    assert_eq!(signal.jumps, [(3, 200.0)]);
    assert!(
        (signal.values[2] - 180.0).abs() < 1e-9,
        "{:?}",
        signal.values
    );
    // Three rows at one time, and a jump at the run's end: the file and line.
    let three = "time,tendon.forceIn\n0,1\n0.5,2\n0.5,3\n0.5,4\n1,5\n";
    let message = run(&config(three, None))
        .expect_err("three rows")
        .to_string();
    assert!(
        message.contains("jump.csv:5: column 'time': time 0.5 is on three rows"),
        "{message}"
    );
    let at_end = "time,tendon.forceIn\n0,1\n0.5,2\n1,3\n1,4\n";
    let message = run(&config(at_end, None))
        .expect_err("at the end")
        .to_string();
    assert!(
        message.contains(
            "jump.csv:5: column 'time': two rows at t = 1 s (lines 4 and 5), the \
                          run's end"
        ),
        "{message}"
    );
}

#[test]
fn a_step_the_fmu_discards_ends_the_run_at_the_last_point_reached() {
    // drive = force; tendon.forceIn reaches 2·10¹² N at t = 2 s, beyond what Achilles
    // steps with (±10¹²): it warns when the input is set and discards the step.
    let fmu = fmu_dir();
    let dir = TempDir::new().unwrap();
    let csv = dir.path().join("force.csv");
    fs::write(&csv, "time,tendon.forceIn\n0,0\n1,1e12\n2,2e12\n3,2e12\n").unwrap();
    let mut config = RunConfig::new(fmu.path().to_path_buf());
    config.inputs = vec![csv];
    config.settings = vec![Setting::parse("drive=force").unwrap()];
    let result = ok(run(&config));
    let stopped = result.trajectory.stopped.as_ref().expect("stopped");
    assert_eq!((stopped.from, stopped.time, stopped.step), (2.0, 2.0, 1.0));
    assert!(!stopped.terminated);
    assert!(
        stopped
            .reason
            .contains("input tendon.forceIn is 2000000000000"),
        "{stopped}"
    );
    // Results, inputs and time base all end at t = 2 s.
    assert_eq!(result.time(), [0.0, 1.0, 2.0]);
    assert_eq!(result.output("tendon.force").map(<[f64]>::len), Some(3));
    assert_eq!(result.inputs.time, [0.0, 1.0, 2.0]);
    assert_eq!(result.inputs.signals[0].values, [0.0, 1e12, 2e12]);
    let messages = &result.trajectory.messages;
    assert_eq!(messages.count(harness::importer::FmiStatus::Discard), 1);
    assert!(messages.count(harness::importer::FmiStatus::Warning) >= 1);
}

#[test]
fn the_fmus_warnings_come_back_by_kind_with_the_time_of_the_first() {
    // The centre of pressure in mm: the tendon strain warning, first at the first step.
    let fmu = fmu_dir();
    let dir = TempDir::new().unwrap();
    let mapping = fs::read_to_string(default_trial::data_file(default_trial::MAPPING))
        .unwrap()
        .replace(
            r#""cop.x" = "cop_r_x_m""#,
            r#""cop.x" = { column = "cop_r_x_m", scale = 1000 }"#,
        );
    let path = dir.path().join("mm.toml");
    fs::write(&path, mapping).unwrap();
    let mut config = default_trial::config().unwrap();
    config.fmu = fmu.path().to_path_buf();
    config.mapping = Some(path);
    let result = ok(run(&config));
    let messages = &result.trajectory.messages;
    let strain = messages
        .kinds
        .iter()
        .find(|k| k.text.contains("tendon strain"))
        .unwrap_or_else(|| panic!("{messages:?}"));
    assert_eq!(strain.status, harness::importer::FmiStatus::Warning);
    assert_eq!(strain.category, "logStatusWarning");
    assert!(strain.count >= 1);
    // The communication point the warned step reached, as the FMU's own text says.
    assert!(
        strain.text.contains(&format!("at t = {} s", strain.time)),
        "{strain}"
    );
    assert!(messages.total() >= strain.count);
    assert!(result.trajectory.stopped.is_none());

    // The trial as recorded: not one warning.
    let mut config = default_trial::config().unwrap();
    config.fmu = fmu.path().to_path_buf();
    assert!(ok(run(&config)).trajectory.messages.is_empty());
}

#[test]
fn message_kinds_ignore_the_numbers() {
    use harness::run::message_kind;
    assert_eq!(
        message_kind("at t = 0.53 s the tendon strain is 86913.2 %, above -1.5e-3"),
        "at t = # s the tendon strain is # %, above #"
    );
    assert_eq!(
        message_kind("at t = 1e5 s: x2 = -.5"),
        message_kind("at t = 2 s: x7 = +3")
    );
    assert_eq!(message_kind("no numbers here."), "no numbers here.");
}

#[test]
fn fmpy_grid_is_start_plus_k_step_and_ends_as_fmpy_does() {
    use harness::run::fmpy_grid;
    let grid = fmpy_grid(0.0, 1.0, 0.1, true, 12.0).unwrap();
    assert_eq!(grid.len(), 11);
    assert!(grid.iter().enumerate().all(|(k, &t)| t == k as f64 * 0.1));
    // Off the grid: a shortened last step, or none when the FMU cannot vary its step.
    assert_eq!(
        fmpy_grid(0.0, 0.25, 0.1, true, 4.0).unwrap(),
        [0.0, 0.1, 0.2, 0.25]
    );
    assert_eq!(
        fmpy_grid(0.0, 0.25, 0.1, false, 4.0).unwrap(),
        [0.0, 0.1, 0.2]
    );
    // Within math.isclose of the stop time is the stop time: no sliver of a step.
    assert_eq!(
        fmpy_grid(0.0, 0.3 + 1e-12, 0.1, true, 5.0).unwrap().len(),
        4
    );
    assert!(fmpy_grid(1e9, 1e9 + 1.0, 1e-9, true, 1e9).is_err());
}

#[test]
fn a_body_mass_that_is_not_positive_and_finite_is_refused() {
    let fmu = fmu_dir();
    for mass in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
        let mut config = default_trial::config().unwrap();
        config.fmu = fmu.path().to_path_buf();
        config.body_mass = Some(mass);
        match run(&config) {
            Err(RunError::Config(message)) => assert!(
                message.contains(&format!("--body-mass {mass}")),
                "{message}"
            ),
            other => panic!("{mass}: {:?}", other.map(|r| r.summary)),
        }
    }
}

/// `--fill-gaps MAX`: a force recording with five empty cells drives the force drive.
/// The recording is a cubic in t, which the cubic bridge through two valid samples on
/// each side reproduces exactly; the FMU's tendon.force (= tendon.forceIn in this drive)
/// follows it through the gap. Without the option, or with a limit shorter than the gap,
/// the run is refused, naming the column.
#[test]
fn fill_gaps_bridges_missing_input_samples_with_a_cubic() {
    let fmu = fmu_dir();
    let dir = TempDir::new().expect("temp dir");
    let cubic = |t: f64| 500.0 + 2000.0 * t - 3000.0 * t * t + 1000.0 * t * t * t;
    let mut text = String::from("time,tendon.forceIn\n");
    for k in 0..=100 {
        let t = k as f64 / 100.0;
        if (40..45).contains(&k) {
            text.push_str(&format!("{t},\n"));
        } else {
            text.push_str(&format!("{t},{}\n", cubic(t)));
        }
    }
    let file = dir.path().join("force.csv");
    fs::write(&file, text).expect("write");
    let config = |fill_gaps: Option<f64>| {
        let mut config = RunConfig::new(fmu.path().to_path_buf());
        config.inputs = vec![file.clone()];
        config.settings = vec![Setting::parse("drive=force").expect("setting")];
        config.fill_gaps = fill_gaps;
        config
    };

    let error = run(&config(None))
        .expect_err("a gap without --fill-gaps")
        .to_string();
    assert!(
        error.contains("column tendon.forceIn") && error.contains("--fill-gaps MAX"),
        "{error}"
    );
    // the valid neighbours are 0.39 s and 0.45 s: 0.06 s apart
    let error = run(&config(Some(0.05))).expect_err("too long").to_string();
    assert!(
        error.contains("tendon.forceIn") && error.contains("--fill-gaps 0.05"),
        "{error}"
    );

    let result = ok(run(&config(Some(0.06 + 1e-9))));
    assert_eq!(
        result.inputs.filled_gaps.len(),
        1,
        "{:?}",
        result.inputs.filled_gaps
    );
    assert!(
        result.inputs.filled_gaps[0].contains("from 0.4 s to 0.44 s (5 samples)"),
        "{:?}",
        result.inputs.filled_gaps
    );
    let time = result.time().to_vec();
    let fed = &result.inputs.signal("tendon.forceIn").expect("fed").values;
    let force = result.output("tendon.force").expect("tendon.force");
    for k in 38..48 {
        let expected = cubic(time[k]);
        assert!(
            (fed[k] - expected).abs() <= 1e-9 * expected,
            "t = {}: filled {} against the cubic {expected}",
            time[k],
            fed[k]
        );
        assert!(
            (force[k] - expected).abs() <= 1e-9 * expected,
            "t = {}: tendon.force {} against {expected}",
            time[k],
            force[k]
        );
    }
}

/// OpenSim's IK file says `inDegrees=yes`: its ankle_angle_r, fed to the joint drive's
/// `ankle.angle` (rad) through a mapping, arrives in radians, so x1 = r·θ is
/// tendon.momentArm · ankle_angle_r · π/180 at every frame; the summary names the
/// conversion. The GRF file says `inDegrees=yes` too, and its forces (N inputs) stay as
/// they are: the default trial's tests above still match OpenSim.
#[test]
fn an_opensim_file_in_degrees_feeds_radian_inputs_in_radians() {
    let fmu = fmu_dir();
    let dir = TempDir::new().expect("temp dir");
    let ik = default_trial::workspace_root()
        .join("data/opensim-gait2354/gait10dof18musc/subject01_walk_IK.mot");
    let mapping = dir.path().join("joint.toml");
    fs::write(
        &mapping,
        // the knee moves nothing with mtu.geometry = momentArm: feeding it is refused
        "[columns]\n\"ankle.angle\" = \"ankle_angle_r\"\n",
    )
    .expect("write");
    let mut config = RunConfig::new(fmu.path().to_path_buf());
    config.inputs = vec![ik.clone()];
    config.mapping = Some(mapping);
    config.settings = vec![Setting::parse("drive=joint").expect("setting")];
    config.out = Some(dir.path().join("out"));
    let result = ok(run(&config));

    let recording = harness::recordings::Recording::read(&ik).expect("the IK file");
    assert_eq!(recording.in_degrees, Some(true));
    let degrees = recording.column("ankle_angle_r").expect("ankle_angle_r");
    let x1 = result.output("mtu.displacement").expect("mtu.displacement");
    let r = 0.05; // tendon.momentArm's default
    assert_eq!(x1.len(), degrees.len());
    for (k, (x, d)) in x1.iter().zip(degrees).enumerate() {
        let expected = r * d.to_radians();
        assert!(
            (x - expected).abs() <= 1e-12,
            "frame {k}: x1 = {x} m, r·θ = {expected} m ({d} deg)"
        );
    }
    // a mapping that converts the degrees itself would convert them twice: refused
    let twice = dir.path().join("twice.toml");
    fs::write(
        &twice,
        "[columns]\n\"ankle.angle\" = { column = \"ankle_angle_r\", scale = 0.017453292519943295 }\n",
    )
    .expect("write");
    let mut again = config.clone();
    again.mapping = Some(twice);
    let error = run(&again).expect_err("converted twice").to_string();
    assert!(
        error.contains("twice.toml:2") && error.contains("a second time"),
        "{error}"
    );
    let angle = result.inputs.signal("ankle.angle").expect("fed");
    assert_eq!(angle.converted, Some("deg to rad: inDegrees=yes"));
    let summary = fs::read_to_string(dir.path().join("out/summary.txt")).expect("summary");
    assert!(
        summary.contains("units    ankle.angle <- ")
            && summary.contains("(deg to rad: inDegrees=yes)"),
        "{summary}"
    );
}

/// `--start-time`: the default trial cropped to start at 0.6 s begins at its first frame
/// at or after it (with `--step`, at exactly the time given), and its ankle moment is
/// still OpenSim's there (inverse dynamics needs no history); a start after the end is
/// refused.
#[test]
fn start_time_crops_the_run_to_begin_there() {
    let fmu = fmu_dir();
    let mut config = default_trial::config().expect("default trial");
    config.fmu = fmu.path().to_path_buf();
    let whole = ok(run(&config));
    config.start_time = Some(0.6);
    let cropped = ok(run(&config));
    let first = whole
        .time()
        .iter()
        .position(|&t| t >= 0.6 - 1e-9)
        .expect("a frame after 0.6 s");
    assert_eq!(cropped.time(), &whole.time()[first..]);
    let c = cropped.comparison.as_ref().expect("comparison");
    println!("from 0.6 s: {c}");
    assert_eq!(c.samples, whole.time().len() - first);
    assert!(c.max_abs_error < 0.05, "{c}");
    let (a, b) = (
        cropped.output("ankle.moment").expect("moment"),
        whole.output("ankle.moment").expect("moment"),
    );
    for (k, (x, y)) in a.iter().zip(&b[first..]).enumerate() {
        assert!((x - y).abs() <= 1e-9, "frame {k}: {x} against {y}");
    }

    config.step = Some(0.01);
    config.start_time = Some(0.605);
    config.stop_time = Some(1.2);
    let gridded = ok(run(&config));
    assert_eq!(gridded.time()[0], 0.605);
    assert!((gridded.time().last().expect("points") - 1.2).abs() < 1e-12);

    config.step = None;
    config.stop_time = None;
    config.start_time = Some(9.0);
    let error = run(&config).expect_err("after the end").to_string();
    assert!(error.contains("--start-time 9"), "{error}");
}

#[test]
fn inverse_dynamics_inputs_without_a_drive_run_the_inverse_dynamics_and_say_so() {
    // issue 20: drive defaulted to force, and this gave 0 N with exit 0
    let fmu = fmu_dir();
    let mut config = RunConfig::new(fmu.path().to_path_buf());
    config.inputs = vec![default_trial::workspace_root()
        .join("data/opensim-gait2354/gait10dof18musc/right_foot_fmu_inputs.csv")];
    let result = ok(run(&config));
    let peak = |r: &RunResult| r.summary.peak_tendon_force.as_ref().expect("a peak").value;
    let trial = ok(default_trial(fmu.path(), &[]));
    let (auto, reference) = (peak(&result), peak(&trial));
    println!("peak tendon force: {auto} N (no drive set), {reference} N (the default trial)");
    assert!(
        (auto - reference).abs() <= 1e-9 * reference,
        "{auto} N vs {reference} N"
    );
    assert!(auto > 2500.0);
    let text = harness::run::report::summary_text(&config, &result, None);
    assert!(
        text.contains("chosen   drive.used = inverseDynamics (drive = auto)"),
        "{text}"
    );
}
