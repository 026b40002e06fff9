//! The `harness` command line: exit codes for tolerances, errors that name the mapping
//! file and variable, and the files `harness run` writes.

mod common;
use common::fmu_dir;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tempfile::TempDir;
use test_support::hang;

fn data(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/opensim-gait2354/gait10dof18musc")
        .join(relative)
}

/// `harness run --fmu <fmu> --out <out> <args>`, from an unrelated working directory.
fn harness_run(fmu: &Path, out: &Path, args: &[&str]) -> Output {
    let cwd = TempDir::new().expect("cwd");
    harness_run_command(cwd.path(), fmu, out, args)
        .output()
        .expect("run the harness binary")
}

/// `harness run --fmu FMU --out OUT ARGS…` in `cwd`.
fn harness_run_command(cwd: &Path, fmu: &Path, out: &Path, args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_harness"));
    command
        .current_dir(cwd)
        .arg("run")
        .arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .args(args);
    command
}

/// [`harness_run`] under a hang guard (killed after minutes; the time is printed, not
/// asserted), for runs that must be refused before they start: its stderr, once its exit
/// code is checked to be 1 (bad input).
fn harness_refused(fmu: &Path, out: &Path, args: &[&str]) -> String {
    let cwd = TempDir::new().expect("cwd");
    let output = hang::output_guarded(&mut harness_run_command(cwd.path(), fmu, out, args));
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    stderr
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

    // …and one far below the error fails with 6 (not clap's usage code 2), saying which
    // and by how much.
    let tight = harness_run(fmu.path(), out.path(), &["--tolerance-max", "1e-6"]);
    let stderr = text(&tight.stderr);
    assert_eq!(tight.status.code(), Some(6), "{stderr}");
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
    assert_eq!(tight_rms.status.code(), Some(6), "{stderr}");
    assert!(
        stderr.contains("RMS error") && stderr.contains("--tolerance-rms"),
        "{stderr}"
    );
}

/// A usage error is 2 in every subcommand, a refused input 1, and every `--help` lists the
/// same codes; 3 (`--strict`), 4 (a discarded step), 5 (a batch with a failed trial) and 6
/// (a tolerance) are asserted in their own tests.
#[test]
fn every_outcome_has_its_own_exit_code_in_every_subcommand() {
    let subcommands = [
        "run", "batch", "cosim", "fit", "markers", "c3d", "emg", "versus", "demo",
    ];
    for subcommand in subcommands {
        let (code, _, stderr) = common::harness(&[&subcommand, &"--no-such-option"]);
        assert_eq!(code, Some(2), "{subcommand}: {stderr}");
        let (_, help, _) = common::harness(&[&subcommand, &"--help"]);
        for line in [
            "Exit codes (the same for every subcommand):",
            "2  usage error",
            "3  the FMU sent warnings or errors and --strict was given",
            "4  an FMU discarded a step",
            "5  some trials of a batch failed",
            "6  a --tolerance-rms or --tolerance-max was exceeded",
        ] {
            assert!(
                help.contains(line),
                "{subcommand} --help lacks {line:?}:\n{help}"
            );
        }
    }
    let (code, _, stderr) = common::harness(&[&"run", &"--input", &"no-such-file.csv"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("no-such-file.csv"), "{stderr}");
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
    // the legends read as words, not the recording's column names
    let chart = fs::read_to_string(out.path().join("ankle_moment.svg")).unwrap();
    assert!(
        chart.contains("right ankle moment (OpenSim ID, N·m)")
            && chart.contains("ankle moment (FMU)")
            && !chart.contains("ankle_angle_r_moment_opensimID_Nm"),
        "the legend of ankle_moment.svg"
    );
    let chart = fs::read_to_string(out.path().join("grf.svg")).unwrap();
    assert!(chart.lines().any(|l| l.trim() == "GRF x") && !chart.contains("grf.x"));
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
    let stderr = harness_refused(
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
    let (_, help, _) = common::harness(&[&"run", &"--help"]);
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
        "--stop-time",
        "--strict",
        "--max-memory",
    ] {
        assert!(help.contains(option), "{option} missing from\n{help}");
    }
    let (_, help, _) = common::harness(&[&"--help"]);
    assert!(help.contains("run") && help.contains("demo"), "{help}");
    assert!(help.contains("FMI 2.0 and 3.0"), "{help}");
}

/// `harness --version` and `-V`, as cargo's and ripgrep's: the workspace's version.
#[test]
fn version_is_the_workspace_version() {
    for flag in ["--version", "-V"] {
        let (code, stdout, stderr) = common::harness(&[&flag]);
        assert_eq!(code, Some(0), "{stderr}");
        assert_eq!(
            stdout.trim(),
            format!("harness {}", env!("CARGO_PKG_VERSION"))
        );
    }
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

/// The Dahlquist fixture (`fixtures/dahlquist`, x' = −k x by explicit Euler, no inputs,
/// DefaultExperiment 0..1 s every 0.01 s) compiled with `cc` and laid out as an unzipped
/// FMU; `xml` edits its modelDescription.xml.
fn dahlquist(xml: impl Fn(String) -> String) -> TempDir {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/dahlquist");
    let dir = TempDir::new().expect("temp dir");
    let binaries = dir.path().join("binaries/linux64");
    fs::create_dir_all(&binaries).unwrap();
    let description = fs::read_to_string(fixture.join("modelDescription.xml")).unwrap();
    fs::write(dir.path().join("modelDescription.xml"), xml(description)).unwrap();
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let output = Command::new(&compiler)
        .args(["-shared", "-fPIC", "-O2", "-std=c99", "-o"])
        .arg(binaries.join("dahlquist.so"))
        .arg(fixture.join("dahlquist.c"))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(output.status.success(), "{}", text(&output.stderr));
    dir
}

/// `results.csv` as (header, rows of numbers).
fn results(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(out.join("results.csv")).expect("results.csv");
    let header = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn stop_time_runs_an_fmu_without_inputs_on_t0_plus_k_step() {
    let fmu = dahlquist(|xml| xml);
    let out = TempDir::new().unwrap();
    let output = harness_run(
        fmu.path(),
        out.path(),
        &["--stop-time", "1", "--step", "0.1", "--set", "k=2"],
    );
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    let (header, rows) = results(out.path());
    assert_eq!(header, ["time", "x", "steps"]);
    assert_eq!(rows.len(), 11);
    for (k, row) in rows.iter().enumerate() {
        // A product, not a sum: ten additions of 0.1 give 0.9999999999999999, not 1.
        assert_eq!(row[0], k as f64 * 0.1, "t_{k}");
        let euler = (1.0 - 2.0 * 0.1f64).powi(k as i32);
        assert!((row[1] - euler).abs() <= 1e-15, "x at t_{k}: {}", row[1]);
        assert_eq!(row[2], k as f64, "steps at t_{k}");
    }
    assert_eq!(rows[10][0], 1.0);

    // A stop time off the grid: the last step is shortened to end there (fmpy's rule,
    // for an FMU with canHandleVariableCommunicationStepSize).
    let output = harness_run(
        fmu.path(),
        out.path(),
        &["--stop-time", "0.25", "--step", "0.1"],
    );
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    let times: Vec<f64> = results(out.path()).1.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.1, 0.2, 0.25]);
}

#[test]
fn without_input_an_fmu_runs_its_default_experiment_or_says_what_to_give() {
    // No --input, no --stop-time, no --step: the DefaultExperiment (0..1 s every 0.01 s),
    // not the Achilles default trial.
    let fmu = dahlquist(|xml| xml);
    let out = TempDir::new().unwrap();
    let output = harness_run(fmu.path(), out.path(), &[]);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert!(!stdout.contains("Default trial"), "{stdout}");
    let rows = results(out.path()).1;
    assert_eq!(rows.len(), 101);
    assert_eq!(rows[100][0], 100.0 * 0.01);

    // Without a DefaultExperiment: a clear error, never "FMU variable 'grf.x'".
    let bare = dahlquist(|xml| {
        xml.replace(
            r#"<DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>"#,
            "",
        )
    });
    let output = harness_run(bare.path(), out.path(), &[]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("give --input FILE") && stderr.contains("--stop-time T"),
        "{stderr}"
    );
    assert!(!stderr.contains("grf.x"), "{stderr}");
    let output = harness_run(bare.path(), out.path(), &["--stop-time", "1"]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("needs --step S"), "{stderr}");

    // An input file that feeds none of the FMU's inputs is still an error…
    let dir = TempDir::new().unwrap();
    let csv = dir.path().join("x.csv");
    fs::write(&csv, "time,x_ref\n0,1\n0.5,0.6\n1,0.4\n").unwrap();
    let output = harness_run(fmu.path(), out.path(), &["--input", csv.to_str().unwrap()]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("the FMU has no inputs for it to feed"),
        "{stderr}"
    );
    // …unless it holds the reference the output is compared with.
    let output = harness_run(
        fmu.path(),
        out.path(),
        &[
            "--input",
            csv.to_str().unwrap(),
            "--reference",
            "x_ref",
            "--compare",
            "x",
        ],
    );
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert!(stdout.contains("x vs x_ref"), "{stdout}");
}

#[test]
fn a_run_too_big_for_memory_is_refused_at_once_with_the_figures() {
    // The issue's case: a --step asking for 8·10⁷ points of the default trial (12
    // inputs, every output; under the old limit of 10⁸ steps) aborted in an allocation
    // after gigabytes.
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let stderr = harness_refused(fmu.path(), out.path(), &["--step", "3e-8"]);
    assert!(
        stderr.contains("GiB")
            && stderr.contains("communication points")
            && stderr.contains("12 input(s)")
            && stderr.contains("more than the limit of 2.0 GiB (--max-memory 2048 MB)")
            && stderr.contains("use a larger --step or a shorter --stop-time"),
        "{stderr}"
    );

    // Without inputs: 10¹² points refused as well; --max-memory moves the limit.
    let dahlquist = dahlquist(|xml| xml);
    let stderr = harness_refused(
        dahlquist.path(),
        out.path(),
        &["--stop-time", "1000", "--step", "1e-9"],
    );
    assert!(
        stderr.contains("more than the limit of 2.0 GiB"),
        "{stderr}"
    );
    // 10⁵ + 1 points × (time, x, steps) × 8 bytes = 2.4 MB.
    let small = ["--stop-time", "1", "--step", "1e-5", "--max-memory"];
    let output = harness_run(dahlquist.path(), out.path(), &[&small[..], &["2"]].concat());
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("2.3 MiB for 10000") && stderr.contains("--max-memory 2 MB"),
        "{stderr}"
    );
    let output = harness_run(dahlquist.path(), out.path(), &[&small[..], &["3"]].concat());
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert_eq!(results(out.path()).1.len(), 100_001);
}

#[test]
fn a_discarded_step_ends_the_run_there_with_exit_code_4() {
    // k h = 8 × 0.3 > 2 at the third step of these times: Dahlquist discards it.
    let fmu = dahlquist(|xml| xml);
    let out = TempDir::new().unwrap();
    let dir = TempDir::new().unwrap();
    let csv = dir.path().join("x.csv");
    fs::write(&csv, "time,x_ref\n0,1\n0.1,0.2\n0.2,0.04\n0.5,0\n1,0\n").unwrap();
    let output = harness_run(
        fmu.path(),
        out.path(),
        &[
            "--input",
            csv.to_str().unwrap(),
            "--reference",
            "x_ref",
            "--compare",
            "x",
            "--set",
            "k=8",
        ],
    );
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(4), "{stderr}");
    assert!(
        stderr.contains("the FMU discarded the step from t = 0.2 s (h = 0.3 s)")
            && stderr.contains("explicit Euler would be unstable")
            && stderr.contains("the results end at t = 0.2 s"),
        "{stderr}"
    );
    // The results up to there are written, and compared over those three points.
    let rows = results(out.path()).1;
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.1, 0.2]);
    assert!((rows[2][1] - 0.04).abs() < 1e-15, "{}", rows[2][1]);
    let summary = fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(
        summary.contains("STOPPED EARLY") && summary.contains("samples            3\n"),
        "{summary}"
    );
}

/// The default trial's mapping with the centre of pressure in mm instead of m.
fn cop_in_mm(dir: &Path) -> PathBuf {
    let mapping = fs::read_to_string(data("achilles_mapping.toml")).unwrap();
    let mapping = mapping
        .replace(
            r#""cop.x" = "cop_r_x_m""#,
            r#""cop.x" = { column = "cop_r_x_m", scale = 1000 }"#,
        )
        .replace(
            r#""cop.y" = "cop_r_y_m""#,
            r#""cop.y" = { column = "cop_r_y_m", scale = 1000 }"#,
        );
    assert!(mapping.contains("scale = 1000 }\n\"cop.y\""));
    let path = dir.join("mm.toml");
    fs::write(&path, mapping).unwrap();
    path
}

#[test]
fn the_fmus_warnings_are_shown_counted_and_fail_strict_runs() {
    // A new user's mistake: the centre of pressure in mm. The FMU warns (ground reaction
    // far from the ankle, tendon strain above tendon.strainWarning); that reaches stderr
    // and summary.txt, and --strict turns it into exit code 3.
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let dir = TempDir::new().unwrap();
    let mapping = cop_in_mm(dir.path());
    let output = harness_run(
        fmu.path(),
        out.path(),
        &["--mapping", mapping.to_str().unwrap()],
    );
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("harness: FMU warning at t = "))
        .collect();
    assert!(
        lines
            .iter()
            .any(|l| l.contains("tendon strain") && l.contains("above tendon.strainWarning")),
        "{stderr}"
    );
    // Once per kind, with the count: no two lines of the same kind.
    let kinds: std::collections::BTreeSet<String> = lines
        .iter()
        .map(|l| harness::run::message_kind(l.split_once(": ").map_or(l, |(_, m)| m)))
        .collect();
    assert_eq!(kinds.len(), lines.len(), "{stderr}");
    assert!(lines.iter().any(|l| l.contains(" s (\u{d7}")), "{stderr}");
    let summary = fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(
        summary.contains("FMU messages: ") && summary.contains(" warnings"),
        "{summary}"
    );
    assert!(summary.contains("  FMU warning at t = "), "{summary}");

    let strict = harness_run(
        fmu.path(),
        out.path(),
        &["--mapping", mapping.to_str().unwrap(), "--strict"],
    );
    let stderr = text(&strict.stderr);
    assert_eq!(strict.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("--strict: the FMU sent"), "{stderr}");

    // The trial as recorded (in m) gives no warning, and --strict passes.
    let clean = harness_run(fmu.path(), out.path(), &["--strict"]);
    let stderr = text(&clean.stderr);
    assert_eq!(clean.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("FMU warning"), "{stderr}");
    let summary = fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(summary.contains("FMU messages: none"), "{summary}");
}

#[test]
fn a_body_mass_that_is_not_a_positive_number_is_refused() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    for mass in ["-1", "0", "NaN", "inf", "-inf"] {
        let output = harness_run(fmu.path(), out.path(), &[&format!("--body-mass={mass}")]);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{mass}: {stderr}");
        assert!(
            stderr.contains("--body-mass") && stderr.contains("must be a positive number of kg"),
            "{mass}: {stderr}"
        );
    }
}

/// `--compare` without a reference column would compare nothing and say nothing of it: refused
/// by name, where `--tolerance-rms` alone already is; the built-in trial has its reference.
#[test]
fn compare_without_a_reference_is_refused() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let input = data("right_foot_fmu_inputs.csv");
    let stderr = harness_refused(
        fmu.path(),
        out.path(),
        &[
            "--input",
            input.to_str().unwrap(),
            "--compare",
            "tendon.force",
        ],
    );
    assert!(
        stderr.contains("--compare tendon.force needs a --reference column"),
        "{stderr}"
    );
    assert!(!out.path().join("results.csv").exists());
    let built_in = harness_run(fmu.path(), out.path(), &["--compare", "ankle.moment"]);
    assert_eq!(
        built_in.status.code(),
        Some(0),
        "{}",
        text(&built_in.stderr)
    );
    assert!(out.path().join("comparison.txt").exists());
}

/// The peak of `ankle.moment` in OUT/results.csv, N·m (its most negative value).
fn peak_moment(out: &Path) -> f64 {
    let (header, rows) = results(out);
    let column = header.iter().position(|h| h == "ankle.moment").unwrap();
    rows.iter().map(|r| r[column]).fold(f64::INFINITY, f64::min)
}

/// A column that feeds nothing but resembles an FMU input nothing feeds is refused with
/// the close name (`grf.X` was dropped: 11 of 12 inputs, a peak of 118 N·m at the wrong
/// time, exit 0); spelt right the run gives the default trial's 130.3 N·m. Columns that
/// resemble no input are listed as "not fed"; a mapping naming a variable the FMU lacks or
/// a column the file lacks is refused by name.
#[test]
fn a_misspelt_input_column_is_refused_with_the_close_name() {
    let fmu = fmu_dir();
    let dir = TempDir::new().unwrap();
    let csv = fs::read_to_string(data("right_foot_fmu_inputs.csv")).unwrap();
    let id = ["--set", "drive=inverseDynamics", "--input"];
    for (wrong, right) in [("grf.X", "grf.x"), ("foot_alpha", "foot.alpha")] {
        let (head, rest) = csv.split_once('\n').unwrap();
        let file = dir.path().join(format!("{wrong}.csv"));
        fs::write(&file, format!("{}\n{rest}", head.replace(right, wrong))).unwrap();
        let output = harness_run(
            fmu.path(),
            dir.path(),
            &[&id[..], &[file.to_str().unwrap()]].concat(),
        );
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(&format!(
                "column '{wrong}' of {} feeds no input; did you mean {right}?",
                file.display()
            )),
            "{stderr}"
        );
    }

    let spelt_right = TempDir::new().unwrap();
    let input = data("right_foot_fmu_inputs.csv");
    let output = harness_run(
        fmu.path(),
        spelt_right.path(),
        &[&id[..], &[input.to_str().unwrap()]].concat(),
    );
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert!(text(&output.stdout).contains("(12 inputs, 18 outputs)"));
    let default_trial = TempDir::new().unwrap();
    let output = harness_run(fmu.path(), default_trial.path(), &[]);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    let (peak, expected) = (
        peak_moment(spelt_right.path()),
        peak_moment(default_trial.path()),
    );
    assert!((expected + 130.26).abs() < 0.01, "default trial {expected}");
    assert!((peak - expected).abs() < 0.01, "{peak} vs {expected}");
    // the TSV's columns no input takes, the reference apart
    assert!(
        stdout.contains(
            "derived_right_foot_planar_inputs_and_reference.tsv: foot_r_com_x_m, \
             foot_r_com_y_m, ankle_r_force_on_foot_x_N, ankle_r_force_on_foot_y_N, \
             ankle_r_moment_planarNE_Nm\n"
        ) && stdout.contains("not fed  "),
        "{stdout}"
    );

    let tsv = data("derived_right_foot_planar_inputs_and_reference.tsv");
    for (entry, says) in [
        (
            "\"grf.X\" = \"grf_r_fx_N\"",
            "FMU variable 'grf.X': the FMU has no such variable; close names: grf.x",
        ),
        (
            "\"grf.x\" = \"grf_r_fx\"",
            "column 'grf_r_fx': no such column in",
        ),
    ] {
        let mapping = dir.path().join("mapping.toml");
        fs::write(&mapping, format!("[columns]\n{entry}\n")).unwrap();
        let args = [
            "--input",
            tsv.to_str().unwrap(),
            "--mapping",
            mapping.to_str().unwrap(),
        ];
        let output = harness_run(fmu.path(), dir.path(), &args);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(&format!("{}:2: {says}", mapping.display())),
            "{stderr}"
        );
    }
}

/// A TRC without `Units` is refused, naming the file and the header lines (it was taken
/// as mm: a file in metres became 1000 times too small, exit 0); with them, the summary
/// says the unit of every recording and where it came from.
#[test]
fn a_trc_without_units_is_refused_and_the_summary_names_every_unit() {
    let fmu = fmu_dir();
    let dir = TempDir::new().unwrap();
    let trc_path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/opensim-gait2354/gait2354/subject01_walk1.trc");
    let trc = fs::read_to_string(&trc_path).unwrap();
    let mut lines: Vec<String> = trc.lines().map(str::to_owned).collect();
    let units = lines[1].split('\t').position(|k| k == "Units").unwrap();
    for line in &mut lines[1..3] {
        let mut cells: Vec<&str> = line.split('\t').collect();
        cells.remove(units);
        *line = cells.join("\t");
    }
    let bare = dir.path().join("no_units.trc");
    fs::write(&bare, lines.join("\n") + "\n").unwrap();
    let csv = data("right_foot_fmu_inputs.csv");
    // the CSV first: its times are the time base, and the second recording covers them
    let run = |second: &Path| {
        let args = [
            "--set",
            "drive=inverseDynamics",
            "--input",
            csv.to_str().unwrap(),
            "--input",
            second.to_str().unwrap(),
        ];
        harness_run(fmu.path(), dir.path(), &args)
    };
    let output = run(&bare);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{}:2: column 'Units': no Units in the header",
            bare.display()
        )) && stderr.contains("mm, cm or m"),
        "{stderr}"
    );

    let output = run(&trc_path);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    for line in [
        format!("units    {}: markers in mm (header Units), converted to m", trc_path.display()),
        format!(
            "units    {}: as written, taken as SI, angles in rad (default: the file has no unit header)",
            csv.display()
        ),
    ] {
        assert!(stdout.contains(&line), "{line}\n{stdout}");
    }
    let mot = data("subject01_walk_IK.mot");
    let stdout = text(&run(&mot).stdout);
    assert!(
        stdout.contains(&format!(
            "units    {}: angles in degrees (header inDegrees=yes)",
            mot.display()
        )),
        "{stdout}"
    );
}

/// A CSV run with no body mass: the per-kg figures are of the FMU's default 72.6 kg, and
/// the summary says so; with `--body-mass` it does not. The strain is said to come from
/// the FMU's default tendon, the 6-10 % band a reference, not a diagnosis.
#[test]
fn the_summary_says_which_figures_come_from_defaults() {
    let fmu = fmu_dir();
    let inputs = data("right_foot_fmu_inputs.csv");
    let inputs = inputs.to_str().unwrap();
    let run = |extra: &[&str]| {
        let out = TempDir::new().unwrap();
        let mut args = vec!["--input", inputs, "--set", "drive=inverseDynamics"];
        args.extend(extra);
        let output = harness_run(fmu.path(), out.path(), &args);
        assert!(output.status.success(), "{}", text(&output.stderr));
        fs::read_to_string(out.path().join("summary.txt")).unwrap()
    };
    let summary = run(&[]);
    assert!(
        summary
            .contains("body mass                   72.6 kg (the FMU's default; give --body-mass)"),
        "{summary}"
    );
    assert!(
        summary.contains("= 1.794 N.m/kg (of the FMU's default body mass)"),
        "{summary}"
    );
    assert!(summary.contains(
        "peak tendon strain          8.07 % at t = 1.2333 s, from the FMU's default tendon \
         (tendon.k1 = 188 N/mm, tendon.restLength = 171.7 mm, tendon.alpha = 1), not the subject's"
    ));
    assert!(summary.contains("reference: tendons start to fail at 6-10 % strain"));
    assert!(!summary.contains("within the 6-10 % band"), "{summary}");
    let given = run(&["--body-mass", "72.6", "--set", "tendon.k1=188000"]);
    // (the units line's "default: the file has no unit header" is of the file, not the figures)
    assert!(!given.contains("the FMU's default"), "{given}");
    assert!(given.contains("within the 6-10 % band where tendons start to fail"));
}

/// `--plate-cutoff` low-passes a C3D's force plates; with recordings it was dropped
/// without a word (exit 0). Now it is refused, as `--marker-profile` is.
#[test]
fn plate_cutoff_without_a_c3d_is_refused() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let input = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/opensim-gait2354/gait10dof18musc/right_foot_fmu_inputs.csv");
    let output = harness_run(
        fmu.path(),
        out.path(),
        &["--input", input.to_str().unwrap(), "--plate-cutoff", "25"],
    );
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--plate-cutoff is for a .c3d --input"),
        "{stderr}"
    );
}

/// `harness … | head`: a reader that stops early (here: a pipe closed before the harness
/// writes) ends the harness quietly, killed by SIGPIPE as `cat` is, or exiting 0; before,
/// the C3D run's summary panicked ("failed printing to stdout: Broken pipe", exit 101).
#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_the_harness_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let walk =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/kineticstoolkit-c3d/walk.c3d.zip");
    let csv = data("right_foot_fmu_inputs.csv");
    let runs: [Vec<&std::ffi::OsStr>; 3] = [
        vec!["run".as_ref(), "--help".as_ref()],
        vec![
            "run".as_ref(),
            "--fmu".as_ref(),
            fmu.path().as_ref(),
            "--input".as_ref(),
            walk.as_ref(),
            "--out".as_ref(),
            out.path().as_ref(),
        ],
        vec![
            "run".as_ref(),
            "--fmu".as_ref(),
            fmu.path().as_ref(),
            "--input".as_ref(),
            csv.as_ref(),
            "--set".as_ref(),
            "drive=3".as_ref(),
            "--out".as_ref(),
            out.path().as_ref(),
        ],
    ];
    for args in runs {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let output = Command::new(env!("CARGO_BIN_EXE_harness"))
            .args(&args)
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .output()
            .unwrap();
        let stderr = text(&output.stderr);
        println!("{args:?}: {:?}", output.status);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(
            output.status.success() || output.status.signal() == Some(libc::SIGPIPE),
            "{args:?}: {:?}\n{stderr}",
            output.status
        );
    }
}

/// One convention everywhere (issue 20): a CSV run's ankle moment plot is the report's,
/// plantarflexion positive in N·m/kg, and its label says the mass is the FMU's default
/// 72.6 kg; the peak read off the SVG is +130.26 N·m / 72.6 kg = +1.794 N·m/kg (before:
/// "moment (N.m)", negative = plantarflexion, the peak at −130.26).
#[test]
fn a_csv_runs_moment_plot_is_plantarflexion_positive_per_kg_of_the_default_mass() {
    let fmu = fmu_dir();
    let out = TempDir::new().unwrap();
    let input = data("right_foot_fmu_inputs.csv");
    let input = input.to_str().unwrap();
    let output = harness_run(
        fmu.path(),
        out.path(),
        &["--input", input, "--set", "drive=3"],
    );
    assert!(output.status.success(), "{}", text(&output.stderr));
    let path = out.path().join("ankle_moment.svg");
    let svg = fs::read_to_string(&path).unwrap().replace("&apos;", "'");
    assert!(
        svg.contains("ankle moment (N.m/kg of the FMU's default 72.6 kg, plantarflexion +)"),
        "{svg}"
    );
    assert!(svg.contains("Ankle moment on the foot (plantarflexion positive)"));
    let top = common::read_svg(&path, "#1F77B4", "#808080").top_value();
    println!("peak read off the SVG {top:.3} N.m/kg");
    assert!((top - 130.26 / 72.6).abs() < 0.02, "{top}");

    let output = harness_run(
        fmu.path(),
        out.path(),
        &["--input", input, "--set", "drive=3", "--body-mass", "80"],
    );
    assert!(output.status.success(), "{}", text(&output.stderr));
    let svg = fs::read_to_string(&path).unwrap();
    assert!(
        svg.contains("ankle moment (N.m/kg, plantarflexion +)"),
        "{svg}"
    );
    let top = common::read_svg(&path, "#1F77B4", "#808080").top_value();
    assert!((top - 130.26 / 80.0).abs() < 0.02, "{top}");
}

/// No clap below the binary (issue 22): the library's modules take plain option structs;
/// only `main.rs` and `commands/` (the binary's module tree) name clap. Before, `fit/cli.rs`
/// derived the `harness fit` arguments and `cosim::Scheme` was a `clap::ValueEnum`.
#[test]
fn only_the_binary_parses_the_command_line() {
    fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                rust_files(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let binary =
        |path: &Path| path == src.join("main.rs") || path.starts_with(src.join("commands"));
    let naming_clap: Vec<_> = files
        .iter()
        .filter(|path| !binary(path) && fs::read_to_string(path).unwrap().contains("clap"))
        .collect();
    assert!(
        naming_clap.is_empty(),
        "clap below the binary: {naming_clap:?}"
    );
    // (the scan reads the right tree: the binary's side does parse with clap)
    let commands = files.iter().filter(|path| binary(path)).count();
    assert!(commands >= 10, "main.rs and commands/: {commands} files");
    assert!(fs::read_to_string(src.join("main.rs"))
        .unwrap()
        .contains("clap::"));
}

/// The files of `dir` with extension `ext`, by name, sorted.
fn files_with(dir: &Path, ext: &str) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("out")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(&format!(".{ext}")))
        .collect();
    names.sort();
    names
}

/// `--plots`: the default run writes its four charts as SVG alone and says so under the
/// files; `--plots png` the same SVGs and beside each a PNG (its signature, 1350 × 750
/// in its IHDR), listed; `--plots none` no chart, said so; every subcommand that draws
/// takes the option with the same words, and a bad word is a usage error naming it.
#[test]
fn plots_are_svg_by_default_and_png_or_none_when_asked() {
    let fmu = fmu_dir();
    let charts = [
        "ankle_moment.svg",
        "grf.svg",
        "tendon_force.svg",
        "tendon_strain.svg",
    ];
    let svg = TempDir::new().unwrap();
    let output = harness_run(fmu.path(), svg.path(), &[]);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert_eq!(files_with(svg.path(), "svg"), charts);
    assert!(files_with(svg.path(), "png").is_empty());
    assert!(
        stdout.contains("plots: SVG only; --plots png writes a PNG beside each"),
        "{stdout}"
    );

    let png = TempDir::new().unwrap();
    let output = harness_run(fmu.path(), png.path(), &["--plots", "png"]);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert_eq!(files_with(png.path(), "svg"), charts);
    let pngs: Vec<String> = charts.iter().map(|c| c.replace(".svg", ".png")).collect();
    assert_eq!(files_with(png.path(), "png"), pngs);
    for (chart, name) in charts.iter().zip(&pngs) {
        let bytes = fs::read(png.path().join(name)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
        assert_eq!((be(16), be(20)), (1350, 750), "{name}");
        assert!(stdout.contains(&format!("wrote {}", png.path().join(name).display())));
        // the same chart as the default run's
        assert_eq!(
            fs::read(png.path().join(chart)).unwrap(),
            fs::read(svg.path().join(chart)).unwrap()
        );
    }
    assert!(
        stdout.contains("plots: SVG and PNG (--plots png)"),
        "{stdout}"
    );

    let none = TempDir::new().unwrap();
    let output = harness_run(fmu.path(), none.path(), &["--plots", "none"]);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert!(files_with(none.path(), "svg").is_empty() && files_with(none.path(), "png").is_empty());
    assert!(none.path().join("results.csv").is_file());
    assert!(stdout.contains("plots: none (--plots none)"), "{stdout}");

    let (code, _, stderr) = common::harness(&[&"run", &"--plots", &"gif"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("'gif' is not svg, png or none"), "{stderr}");
    for subcommand in ["run", "markers", "batch", "cosim", "versus"] {
        let (_, help, _) = common::harness(&[&subcommand, &"--help"]);
        assert!(
            help.contains("--plots <svg|png|none>"),
            "{subcommand}: {help}"
        );
    }
    let (_, help, _) = common::harness(&[&"fit", &"--help"]);
    assert!(help.contains("--plots <svg|png>"), "{help}");
    // fit's charts go to --plot DIR: --plots without it, or none with it, is refused
    // before the trial is read (it does not exist)
    for (args, error) in [
        (
            vec!["--plots", "png"],
            "--plots png applies with --plot DIR",
        ),
        (
            vec!["--plot", "charts", "--plots", "none"],
            "--plots none with --plot charts: drop one of them",
        ),
    ] {
        let mut command: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![
            &"fit",
            &"--input",
            &"no-such-trial.csv",
            &"--output",
            &"fit.json",
        ];
        command.extend(args.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        let (code, _, stderr) = common::harness(&command);
        assert_eq!(code, Some(1), "{stderr}");
        assert!(stderr.contains(error), "{stderr}");
    }
}
