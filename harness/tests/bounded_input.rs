//! Hostile input files: every reader opens user input through `harness::input_file`, so a
//! FIFO, a device (or a symlink to one) and a file larger than its kind's limit are refused
//! at once, naming the path and the file type or the limit. Each case runs the CLI in a
//! child process killed after 60 s, so a regression (a read that blocks on a FIFO or grows
//! on /dev/zero) fails instead of hanging.
//!
//! Also: `harness cosim` refuses up front a step that would not fit in memory, and names the
//! line at fault in an SSD of 40,000 connectors (the XML reader's line numbers for 40,000
//! siblings: ssp/tests/ssp_reader.rs).

use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tempfile::TempDir;

const TIMEOUT: Duration = Duration::from_secs(60);

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

/// Runs `harness args…` with a 60 s timeout; its exit success and stderr.
fn harness(args: &[&str]) -> (bool, String) {
    let logs = TempDir::new().expect("tempdir");
    let stderr_path = logs.path().join("stderr");
    let started = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(logs.path())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&stderr_path).expect("stderr file"))
        .spawn()
        .expect("harness starts");
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("harness {args:?} still running after {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stderr = std::fs::read_to_string(&stderr_path).expect("stderr");
    println!(
        "harness {args:?}: {:.2} s: {}",
        started.elapsed().as_secs_f64(),
        stderr.trim()
    );
    (status.success(), stderr)
}

/// Asserts that `harness args…` failed with an error holding every one of `needles`.
fn refused(args: &[&str], needles: &[&str]) {
    let (success, stderr) = harness(args);
    assert!(!success, "harness {args:?} succeeded");
    for needle in needles {
        assert!(stderr.contains(needle), "no {needle:?} in: {stderr}");
    }
}

/// `path` as text (temporary paths are UTF-8).
fn text(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 path")
}

fn mkfifo(path: &Path) {
    let name = CString::new(path.as_os_str().as_bytes()).expect("no NUL");
    // SAFETY: `name` is a NUL-terminated path that lives across the call.
    let rc = unsafe { libc::mkfifo(name.as_ptr(), 0o600) };
    assert_eq!(rc, 0, "mkfifo {}", path.display());
}

fn symlink_to_zero(path: &Path) {
    std::os::unix::fs::symlink("/dev/zero", path).expect("symlink");
}

/// A sparse file of `bytes` (no disk used).
fn sparse(path: &Path, bytes: u64) {
    std::fs::File::create(path)
        .and_then(|f| f.set_len(bytes))
        .expect("sparse file");
}

const FIFO: &str = "is a FIFO (named pipe), not a regular file";
const ZERO: &str = "is a symlink to /dev/zero (a character device), not a regular file";

#[test]
fn c3d_devices_fifos_and_oversized_files_are_refused() {
    refused(
        &["c3d", "/dev/zero"],
        &["/dev/zero: is a character device, not a regular file"],
    );
    let dir = TempDir::new().expect("tempdir");
    let out = text(dir.path()).to_owned() + "/out";
    let link = dir.path().join("link").join("trial.c3d");
    std::fs::create_dir(link.parent().expect("parent")).expect("mkdir");
    symlink_to_zero(&link);
    let link = text(&link);
    refused(
        &["c3d", link, "--output", &out],
        &[&format!("{link}: {ZERO}")],
    );
    let fifo = dir.path().join("trial.c3d");
    mkfifo(&fifo);
    let fifo = text(&fifo);
    refused(
        &["c3d", fifo, "--output", &out],
        &[&format!("{fifo}: {FIFO}")],
    );
    // The lab-trial reader of `run`, and a zipped C3D.
    let fmu = packaged("ACHILLES_FMU", "Achilles");
    let fmu = text(&fmu);
    refused(
        &["run", "--fmu", fmu, "--input", fifo, "--out", &out],
        &[&format!("{fifo}: {FIFO}")],
    );
    let zip = dir.path().join("trial.c3d.zip");
    mkfifo(&zip);
    let zip = text(&zip);
    refused(
        &["run", "--fmu", fmu, "--input", zip, "--out", &out],
        &[&format!("{zip}: {FIFO}")],
    );
    let big = dir.path().join("big.c3d");
    sparse(&big, (512 << 20) + 1);
    let big = text(&big);
    refused(
        &["c3d", big, "--output", &out],
        &[&format!(
            "{big}: is larger than the 512 MiB (536870912 bytes) limit of a C3D file: it has \
             536870913 bytes"
        )],
    );
}

#[test]
fn recordings_of_a_run_and_of_emg_are_refused_unless_regular() {
    let dir = TempDir::new().expect("tempdir");
    let out = text(dir.path()).to_owned() + "/out";
    let fifo = dir.path().join("emg.csv");
    mkfifo(&fifo);
    let fifo = text(&fifo);
    let link = dir.path().join("zero.csv");
    symlink_to_zero(&link);
    let link = text(&link);
    let envelope = out.clone() + "/envelope.csv";
    let fmu = packaged("ACHILLES_FMU", "Achilles");
    let fmu = text(&fmu);
    for (file, why) in [(fifo, FIFO), (link, ZERO)] {
        refused(
            &["emg", file, "--channel", "EMG1", "--output", &envelope],
            &[&format!("{file}: {why}")],
        );
        refused(
            &["run", "--fmu", fmu, "--input", file, "--out", &out],
            &[&format!("{file}: {why}")],
        );
    }
    let big = dir.path().join("big.csv");
    sparse(&big, (1 << 30) + 1);
    let big = text(&big);
    refused(
        &["run", "--fmu", fmu, "--input", big, "--out", &out],
        &[&format!(
            "{big}: is larger than the 1 GiB (1073741824 bytes) limit of a recording"
        )],
    );
}

/// examples/rajagopal-walk/comparison.toml in `dir`, its paths absolute, its model `osim`.
fn versus_spec(dir: &Path, osim: &str) -> PathBuf {
    let example = workspace().join("examples/rajagopal-walk");
    let mut spec = std::fs::read_to_string(example.join("comparison.toml")).expect("spec");
    spec = spec.replace("\"../../data/", &format!("\"{}/data/", text(&workspace())));
    for file in [
        "id_force_mapping.toml",
        "id_force.start.toml",
        "emg_joint_mapping.toml",
        "emg_joint.start.toml",
    ] {
        spec = spec.replace(
            &format!("\"{file}\""),
            &format!("\"{}\"", text(&example.join(file))),
        );
    }
    let model = "/data/opensim-rajagopal-emg/subject_walk_scaled.osim\"";
    let at = spec.find(model).expect("the spec names the model");
    let start = spec[..at].rfind('"').expect("quote");
    spec.replace_range(start..at + model.len(), &format!("\"{osim}\""));
    let path = dir.join("comparison.toml");
    std::fs::write(&path, spec).expect("write spec");
    path
}

#[test]
fn a_versus_spec_and_its_model_are_refused_unless_regular() {
    let dir = TempDir::new().expect("tempdir");
    let fmu = packaged("ACHILLES_FMU", "Achilles");
    let fmu = text(&fmu);
    let out = text(dir.path()).to_owned() + "/out";
    let spec = dir.path().join("spec.toml");
    mkfifo(&spec);
    let spec = text(&spec);
    refused(
        &["versus", "--fmu", fmu, spec, "--out", &out],
        &[&format!("{spec}: {FIFO}")],
    );
    let link = dir.path().join("zero.toml");
    symlink_to_zero(&link);
    let link = text(&link);
    refused(
        &["versus", "--fmu", fmu, link, "--out", &out],
        &[&format!("{link}: {ZERO}")],
    );

    let model = dir.path().join("model.osim");
    mkfifo(&model);
    let spec = versus_spec(dir.path(), "model.osim");
    refused(
        &["versus", "--fmu", fmu, text(&spec), "--out", &out],
        &[&format!("{}: {FIFO}", text(&model))],
    );
    std::fs::remove_file(&model).expect("rm");
    sparse(&model, (64 << 20) + 1);
    refused(
        &["versus", "--fmu", fmu, text(&spec), "--out", &out],
        &[&format!(
            "{}: is larger than the 64 MiB (67108864 bytes) limit of an OpenSim model (.osim)",
            text(&model)
        )],
    );
}

/// examples/foot-pulled-by-calf copied into a new folder (without its FMUs).
fn ssp_folder() -> TempDir {
    let dir = TempDir::new().expect("tempdir");
    let example = workspace().join("examples/foot-pulled-by-calf");
    std::fs::create_dir(dir.path().join("resources")).expect("mkdir");
    for file in ["SystemStructure.ssd", "resources/parameters.ssv"] {
        std::fs::copy(example.join(file), dir.path().join(file)).expect("copy");
    }
    dir
}

#[test]
fn an_ssp_folders_ssd_and_ssv_are_refused_unless_regular() {
    let out = TempDir::new().expect("tempdir");
    let out = text(out.path()).to_owned() + "/out";
    let system = ssp_folder();
    let ssv = system.path().join("resources/parameters.ssv");
    std::fs::remove_file(&ssv).expect("rm");
    mkfifo(&ssv);
    let folder = text(system.path());
    refused(
        &["cosim", folder, "--output", &out],
        &[&format!("{folder}/resources/parameters.ssv: {FIFO}")],
    );

    let ssd = system.path().join("SystemStructure.ssd");
    std::fs::remove_file(&ssd).expect("rm");
    mkfifo(&ssd);
    refused(
        &["cosim", folder, "--output", &out],
        &[&format!("{folder}/SystemStructure.ssd: {FIFO}")],
    );
    std::fs::remove_file(&ssd).expect("rm");
    sparse(&ssd, 2 << 30);
    refused(
        &["cosim", folder, "--output", &out],
        &[&format!(
            "{folder}/SystemStructure.ssd: is larger than the 64 MiB (67108864 bytes) limit of \
             an SSD (SystemStructure.ssd): it has 2147483648 bytes"
        )],
    );
    // An .ssp archive that is a FIFO.
    let archive = system.path().join("system.ssp");
    mkfifo(&archive);
    let archive = text(&archive);
    refused(
        &["cosim", archive, "--output", &out],
        &[&format!("{archive}: cannot open: {FIFO}")],
    );
}

/// The packaged FMU `name` ($`variable` as tests/all.sh sets it, else the packager's).
fn packaged(variable: &str, name: &str) -> PathBuf {
    let path = std::env::var_os(variable)
        .map(PathBuf::from)
        .unwrap_or_else(|| test_support::default_fmu_path(name));
    assert!(
        path.is_file(),
        "{} is not there: run `cargo run --release -p fmu` first",
        path.display()
    );
    path
}

#[test]
fn cosim_refuses_a_step_that_would_not_fit_in_memory() {
    let system = ssp_folder();
    for (variable, name) in [
        ("ACHILLES_FMU", "Achilles"),
        ("ANKLE_SEGMENT_FMU", "AnkleSegment"),
    ] {
        let to = system.path().join(format!("resources/{name}.fmu"));
        std::fs::copy(packaged(variable, name), to).expect("copy FMU");
    }
    let out = text(system.path()).to_owned() + "/out";
    // 2 s at 1 ns: 2e9 + 2 points, over the grid's own limit of 1e9 points.
    let folder = text(system.path());
    refused(
        &["cosim", folder, "--step", "1e-9", "--output", &out],
        &["2.000e9 communication points; at most 1e9"],
    );
    // 0.5 s at 1 ns: 5e8 points of the time twice and the connectors, 8 bytes each.
    let (success, stderr) = harness(&[
        "cosim",
        folder,
        "--step",
        "1e-9",
        "--stop-time",
        "0.5",
        "--output",
        &out,
    ]);
    assert!(!success);
    let number = |before: &str, after: &str| -> f64 {
        stderr
            .split(before)
            .nth(1)
            .and_then(|rest| rest.split(after).next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no number after {before:?} in: {stderr}"))
    };
    let points = number(" for ", " communication points");
    let columns = number("the time base twice, ", " connector value(s)");
    // foot.ankle.{angle, omega, torque} and calf's ports: at least the three connections'.
    assert!(columns >= 6.0, "{columns} columns");
    assert!((5e8..5e8 + 3.0).contains(&points), "{points} points");
    let bytes = points * (2.0 + columns) * 8.0;
    let gib = format!(
        "the run would hold {:.1} GiB",
        bytes / f64::from(1u32 << 30)
    );
    for needle in [
        gib.as_str(),
        "more than the limit of 2.0 GiB (--max-memory 2048 MB)",
        "use a larger --step or a shorter --stop-time",
    ] {
        assert!(stderr.contains(needle), "no {needle:?} in: {stderr}");
    }
    assert!(!Path::new(&out).exists(), "nothing is written");
}

/// An SSD folder of one component with `n` connectors, one a line from line 4, then `last`.
fn ssd_of_connectors(n: usize, last: &str) -> TempDir {
    let dir = TempDir::new().expect("tempdir");
    let mut ssd = String::from(
        "<?xml version=\"1.0\"?>\n<ssd:SystemStructureDescription \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" name=\"big\" \
         version=\"1.0\">\n<ssd:System name=\"s\"><ssd:Elements><ssd:Component name=\"c\" \
         source=\"resources/none.fmu\"><ssd:Connectors>\n",
    );
    for i in 0..n {
        ssd += &format!("<ssd:Connector name=\"c{i}\" kind=\"input\"/>\n");
    }
    ssd += last;
    ssd += "\n</ssd:Connectors></ssd:Component></ssd:Elements></ssd:System>\
            </ssd:SystemStructureDescription>\n";
    std::fs::write(dir.path().join("SystemStructure.ssd"), ssd).expect("write SSD");
    dir
}

#[test]
fn an_ssd_of_forty_thousand_connectors_names_the_line_at_fault() {
    let n = 40_000;
    let out = TempDir::new().expect("tempdir");
    let out = text(out.path()).to_owned() + "/out";
    let system = ssd_of_connectors(n, "<ssd:Connector name=\"bad\" kind=\"sideways\"/>");
    let folder = text(system.path());
    refused(
        &["cosim", folder, "--output", &out],
        &[&format!(
            "{folder}/SystemStructure.ssd:{}: <ssd:Connector> name=\"bad\" kind=\"sideways\"",
            n + 4
        )],
    );
    let system = ssd_of_connectors(n, "<ssd:Connector name=\"c7\" kind=\"output\"/>");
    let folder = text(system.path());
    refused(
        &["cosim", folder, "--output", &out],
        &[&format!(
            "{folder}/SystemStructure.ssd:{}: <ssd:Connector> name=\"c7\": component 'c' \
             declares it twice",
            n + 4
        )],
    );
}
