//! The `harness` command line: exit codes for tolerances, errors that name the mapping
//! file and variable, and the files `harness run` writes.

mod common;
use common::fmu_dir;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tempfile::TempDir;

fn data(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/opensim-gait2354/gait10dof18musc")
        .join(relative)
}

/// `harness run --fmu <fmu> --out <out> <args>`, from an unrelated working directory.
fn harness_run(fmu: &Path, out: &Path, args: &[&str]) -> Output {
    let cwd = TempDir::new().expect("cwd");
    Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(cwd.path())
        .arg("run")
        .arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .expect("run the harness binary")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn tolerances_set_the_exit_code() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();

    // The default trial (no --input) with a loose tolerance passes…
    let loose = harness_run(
        fmu.path(),
        out.path(),
        &["--tolerance-rms", "0.05", "--tolerance-max", "0.05"],
    );
    let stdout = text(&loose.stdout);
    assert_eq!(
        loose.status.code(),
        Some(0),
        "{stdout}\n{}",
        text(&loose.stderr)
    );
    assert!(stdout.contains("peak plantarflexion moment"), "{stdout}");
    assert!(
        stdout.contains("ankle.moment vs ankle_angle_r_moment_opensimID_Nm"),
        "{stdout}"
    );

    // …and one far below the error fails with 2, saying which and by how much.
    let tight = harness_run(fmu.path(), out.path(), &["--tolerance-max", "1e-6"]);
    let stderr = text(&tight.stderr);
    assert_eq!(tight.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("max |error|")
            && stderr.contains("exceeds --tolerance-max 0.000001 N.m by"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("RMS"),
        "only the max limit was given: {stderr}"
    );

    let tight_rms = harness_run(fmu.path(), out.path(), &["--tolerance-rms", "1e-7"]);
    let stderr = text(&tight_rms.stderr);
    assert_eq!(tight_rms.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("RMS error") && stderr.contains("--tolerance-rms"),
        "{stderr}"
    );
}

#[test]
fn results_csv_has_time_and_every_output_for_each_of_151_frames() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let output = harness_run(fmu.path(), out.path(), &[]);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));

    let description = harness::importer::Fmu::open(fmu.path()).expect("open the FMU");
    let outputs: Vec<String> = description
        .description()
        .variables()
        .iter()
        .filter(|v| v.causality == Some(model_description::Causality::Output))
        .map(|v| v.name.clone())
        .collect();
    assert!(outputs.iter().any(|o| o == "ankle.moment"));

    let mut reader = csv::Reader::from_path(out.path().join("results.csv")).expect("results.csv");
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    assert_eq!(header[0], "time");
    assert_eq!(&header[1..], &outputs[..]);
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("row")).collect();
    assert_eq!(rows.len(), 151);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert!(rows
        .iter()
        .all(|r| r.iter().all(|v| v.parse::<f64>().is_ok())));

    // fmpy's input file: time and the 12 mapped inputs, values as in the TSV.
    let mut reader = csv::Reader::from_path(out.path().join("fmpy_input.csv")).expect("fmpy_input");
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    assert_eq!(header.len(), 13, "{header:?}");
    assert_eq!(&header[..3], ["time", "grf.x", "grf.y"]);
    let first = reader.records().next().unwrap().unwrap();
    assert_eq!(first[1].parse::<f64>().unwrap(), 101.511977);

    for file in [
        "summary.txt",
        "comparison.txt",
        "comparison.json",
        "grf.svg",
        "ankle_moment.svg",
        "tendon_force.svg",
        "tendon_strain.svg",
    ] {
        assert!(out.path().join(file).is_file(), "{file} missing");
    }
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.path().join("comparison.json")).unwrap())
            .expect("JSON");
    assert_eq!(json["samples"], 151);
    assert!(json["max_abs_error"].as_f64().unwrap() < 0.05);
    let summary = fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(
        summary.contains("N.m/kg") && summary.contains("BW") && summary.contains("fmpy simulate")
    );
}

#[test]
fn a_mapping_to_a_missing_variable_names_the_file_line_and_variable() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let dir = TempDir::new().unwrap();
    let mapping = dir.path().join("typo.toml");
    fs::write(
        &mapping,
        "[columns]\n\"grf.x\" = \"grf_r_fx_N\"\n\"grf.fy\" = \"grf_r_fy_N\"\n",
    )
    .unwrap();
    let output = harness_run(
        fmu.path(),
        out.path(),
        &[
            "--input",
            data("derived_right_foot_planar_inputs_and_reference.tsv")
                .to_str()
                .unwrap(),
            "--mapping",
            mapping.to_str().unwrap(),
            "--set",
            "drive=inverseDynamics",
        ],
    );
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("{}:3", mapping.display()))
            && stderr.contains("'grf.fy'")
            && stderr.contains("the FMU has no such variable")
            && stderr.contains("grf.y"),
        "{stderr}"
    );
}

#[test]
fn help_lists_run_and_demo_and_the_run_options() {
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", "--help"])
        .output()
        .unwrap();
    let help = text(&output.stdout);
    for option in [
        "--fmu",
        "--input",
        "--mapping",
        "--set",
        "--start-values",
        "--reference",
        "--reference-file",
        "--compare",
        "--tolerance-rms",
        "--tolerance-max",
        "--body-mass",
        "--out",
        "--step",
    ] {
        assert!(help.contains(option), "{option} missing from\n{help}");
    }
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .arg("--help")
        .output()
        .unwrap();
    let help = text(&output.stdout);
    assert!(help.contains("run") && help.contains("demo"), "{help}");
}

#[test]
fn start_values_file_and_reference_file() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let dir = TempDir::new().unwrap();
    let starts = dir.path().join("starts.txt");
    // Overrides the built-in explicit foot with Winter's; --set comes after the file.
    fs::write(
        &starts,
        "# Winter's foot\nanthropometry = \"winter\"\nfoot.toe.x = 0.129312  # MTP - ankle\nfoot.toe.y = -0.0487842\n",
    )
    .unwrap();
    let output = harness_run(
        fmu.path(),
        out.path(),
        &[
            "--start-values",
            starts.to_str().unwrap(),
            "--reference",
            "ankle_angle_r_moment",
            "--reference-file",
            data("subject01_walk_ID.sto").to_str().unwrap(),
            "--tolerance-max",
            "1.5",
            "--body-mass",
            "70",
        ],
    );
    let stdout = text(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{stdout}\n{}",
        text(&output.stderr)
    );
    assert!(stdout.contains("anthropometry = winter (2)"), "{stdout}");
    assert!(
        stdout.contains("ankle.moment vs ankle_angle_r_moment"),
        "{stdout}"
    );
    assert!(
        stdout.contains("body mass                   70.00 kg"),
        "{stdout}"
    );
}
