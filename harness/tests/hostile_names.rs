//! Names from the input that would make file names: every file the harness writes stays in
//! the folder the user gave, whatever the SSP component or C3D label is called; names that
//! give no file name, or two that would give one, are refused naming them. And archives
//! listing one entry twice (the zip crate keeps the last): refused, naming the entry.
//!
//! Each test runs the `harness` binary from a working directory deep in a scratch folder T
//! with `--output T/a/b/out`, then walks all of T: every file written must be under
//! T/a/b/out. An absolute name points into T (`T/abs/pwned`), so that the walk sees it.

mod common;

use common::packaged;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tempfile::TempDir;

fn workspace(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

/// A scratch folder T, its output folder T/a/b/out and working directory T/c/w/d.
struct Scratch {
    dir: TempDir,
}

impl Scratch {
    fn new() -> Self {
        let dir = TempDir::new().expect("a temporary folder");
        fs::create_dir_all(dir.path().join("c/w/d")).expect("cwd");
        Scratch { dir }
    }

    fn path(&self, relative: &str) -> PathBuf {
        self.dir.path().join(relative)
    }

    fn out(&self) -> PathBuf {
        self.path("a/b/out")
    }

    /// `harness <args>` from T/c/w/d (deep enough that `../../x` from there is in T).
    fn harness(&self, args: &[&std::ffi::OsStr]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_harness"))
            .current_dir(self.path("c/w/d"))
            .args(args)
            .output()
            .expect("run the harness binary")
    }

    /// Every file under T that is not under `inputs` (what the test wrote itself).
    fn written(&self, inputs: &Path) -> Vec<PathBuf> {
        let mut files = Vec::new();
        let mut stack = vec![self.dir.path().to_path_buf()];
        while let Some(dir) = stack.pop() {
            for entry in fs::read_dir(&dir).expect("read_dir") {
                let path = entry.expect("entry").path();
                let kind = fs::symlink_metadata(&path).expect("metadata").file_type();
                if path.starts_with(inputs) {
                    continue;
                }
                if kind.is_dir() {
                    stack.push(path);
                } else {
                    files.push(path);
                }
            }
        }
        files.sort();
        files
    }

    /// Asserts that everything written (outside `inputs`) is inside T/a/b/out; returns the
    /// file names written there.
    fn all_inside_out(&self, inputs: &Path, output: &Output) -> Vec<String> {
        let out = self.out();
        let written = self.written(inputs);
        let outside: Vec<&PathBuf> = written.iter().filter(|p| !p.starts_with(&out)).collect();
        assert!(
            outside.is_empty(),
            "written outside {}: {outside:?}\n{}",
            out.display(),
            text(&output.stderr)
        );
        written
            .iter()
            .map(|p| p.strip_prefix(&out).unwrap().display().to_string())
            .collect()
    }
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn os(s: &str) -> &std::ffi::OsStr {
    std::ffi::OsStr::new(s)
}

/// `s` escaped for an XML attribute.
fn attribute(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
}

// ---- SSP component names -----------------------------------------------------------------

/// examples/foot-pulled-by-calf unpacked into T/ssp with the two packaged FMUs, its
/// components `calf` and `foot` renamed.
fn foot_system(scratch: &Scratch, calf: &str, foot: &str) -> Option<PathBuf> {
    let achilles = packaged("ACHILLES_FMU", "Achilles")?;
    let segment = packaged("ANKLE_SEGMENT_FMU", "AnkleSegment")?;
    let example = workspace("examples/foot-pulled-by-calf");
    let system = scratch.path("ssp");
    fs::create_dir_all(system.join("resources")).expect("resources/");
    fs::copy(
        example.join("resources/parameters.ssv"),
        system.join("resources/parameters.ssv"),
    )
    .expect("parameters.ssv");
    fs::copy(achilles, system.join("resources/Achilles.fmu")).expect("Achilles.fmu");
    fs::copy(segment, system.join("resources/AnkleSegment.fmu")).expect("AnkleSegment.fmu");
    let ssd = fs::read_to_string(example.join("SystemStructure.ssd")).expect("the SSD");
    let mut renamed = ssd;
    for (old, new) in [("calf", calf), ("foot", foot)] {
        let new = attribute(new);
        renamed = renamed
            .replace(&format!("name=\"{old}\""), &format!("name=\"{new}\""))
            .replace(&format!("Element=\"{old}\""), &format!("Element=\"{new}\""));
    }
    fs::write(system.join("SystemStructure.ssd"), renamed).expect("the SSD");
    Some(system)
}

/// `harness cosim` of the foot system for 10 ms into T/a/b/out, its charts as SVG and PNG
/// (`--plots png`: every file name a chart can take).
fn cosim(scratch: &Scratch, system: &Path) -> Output {
    let out = scratch.out();
    scratch.harness(&[
        os("cosim"),
        system.as_os_str(),
        os("--stop-time"),
        os("0.01"),
        os("--output"),
        out.as_os_str(),
        os("--plots"),
        os("png"),
    ])
}

#[test]
fn component_names_stay_inside_the_output_folder() {
    let long = "x".repeat(300);
    let scratch = Scratch::new();
    let absolute = scratch.path("abs/pwned").display().to_string();
    for (calf, foot) in [("../../pwned", absolute.as_str()), ("con", long.as_str())] {
        let _ = fs::remove_dir_all(scratch.path("ssp"));
        let _ = fs::remove_dir_all(scratch.out());
        let Some(system) = foot_system(&scratch, calf, foot) else {
            return;
        };
        let output = cosim(&scratch, &system);
        assert!(output.status.success(), "{}", text(&output.stderr));
        let files = scratch.all_inside_out(&system, &output);
        // 2 tables and 2 files (SVG, PNG) for each of 3 + 5 units
        assert_eq!(files.len(), 18, "{files:?}");
        for file in &files {
            assert!(file.len() <= 100 + "_rad_per_s.svg".len(), "{file}");
        }
        let charts = |prefix: &str| files.iter().filter(|f| f.starts_with(prefix)).count();
        if calf == "con" {
            // Windows reserves CON; the 300 x are cut to 91 and a hash
            assert_eq!(charts("_con_"), 10, "{files:?}");
            assert_eq!(charts(&format!("{}~", "x".repeat(91))), 6, "{files:?}");
        } else {
            assert_eq!(charts("_.._pwned_"), 10, "{files:?}");
            assert_eq!(charts(&absolute.replace('/', "_")), 6, "{files:?}");
        }
        assert!(!scratch.path("pwned_N.m.svg").exists());
        assert!(!scratch.path("a/pwned_N.m.svg").exists());
    }
}

#[test]
fn components_without_a_file_name_or_sharing_one_are_refused() {
    let scratch = Scratch::new();
    let shared: &[&str] = &[
        "harness: the chart of component 'a/b' in rad and the chart of component 'a_b' in rad",
        "would both be written to",
        "a/b/out/a_b_rad.svg",
    ];
    let case: &[&str] = &["component 'A' in rad and the chart of component 'a' in rad"];
    for (calf, foot, expected) in [
        ("a/b", "a_b", shared),
        ("A", "a", case),
        (
            "..",
            "foot",
            &["harness: component '..' gives no file name"][..],
        ),
        (
            "calf",
            "/",
            &["harness: component '/' gives no file name"][..],
        ),
    ] {
        let _ = fs::remove_dir_all(scratch.path("ssp"));
        let Some(system) = foot_system(&scratch, calf, foot) else {
            return;
        };
        let output = cosim(&scratch, &system);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{calf}, {foot}: {stderr}");
        for part in expected {
            assert!(stderr.contains(part), "{calf}, {foot}: {stderr}");
        }
        // names are claimed before anything is written
        assert_eq!(
            scratch.all_inside_out(&system, &output),
            Vec::<String>::new()
        );
    }
}

// ---- archives listing one entry twice ----------------------------------------------------

/// A zip of `entries` (stored), then every `from` in its bytes made `to` (of one length): the
/// zip writers refuse a name twice, so the second entry is written under another name first.
fn zip_with_twin(path: &Path, entries: &[(&str, Vec<u8>)], (from, to): (&str, &str)) {
    use std::io::Write as _;
    assert_eq!(from.len(), to.len());
    let mut writer = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in entries {
        writer.start_file(*name, options).expect("start_file");
        writer.write_all(bytes).expect("write");
    }
    let mut bytes = writer.finish().expect("finish").into_inner();
    let mut patched = 0;
    for at in 0..bytes.len().saturating_sub(from.len()) {
        if bytes[at..].starts_with(from.as_bytes()) {
            bytes[at..at + to.len()].copy_from_slice(to.as_bytes());
            patched += 1;
        }
    }
    assert_eq!(patched, 2, "the local header and the central record");
    fs::write(path, bytes).expect("the zip");
}

#[test]
fn an_ssp_with_two_system_structures_is_refused() {
    let scratch = Scratch::new();
    let Some(system) = foot_system(&scratch, "calf", "foot") else {
        return;
    };
    let read = |relative: &str| fs::read(system.join(relative)).expect(relative);
    let ssd = read("SystemStructure.ssd");
    // the second system: another stop time, which the zip crate would have run
    let other = String::from_utf8(ssd.clone())
        .unwrap()
        .replace("FootPulledByCalf", "SomeOtherSystem");
    for twin in ["SystemStructure.ssd", "systemstructure.SSD"] {
        let ssp = system.join("twice.ssp");
        zip_with_twin(
            &ssp,
            &[
                ("SystemStructure.ssd", ssd.clone()),
                ("resources/parameters.ssv", read("resources/parameters.ssv")),
                ("resources/Achilles.fmu", read("resources/Achilles.fmu")),
                (
                    "resources/AnkleSegment.fmu",
                    read("resources/AnkleSegment.fmu"),
                ),
                ("SystemStructure.ss_", other.clone().into_bytes()),
            ],
            ("SystemStructure.ss_", twin),
        );
        let output = cosim(&scratch, &ssp);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        let why = if twin == "SystemStructure.ssd" {
            "is listed twice in the archive".to_owned()
        } else {
            "names the same file as entry SystemStructure.ssd".to_owned()
        };
        let expected = format!("harness: {}: {twin}: {why}", ssp.display());
        assert!(stderr.starts_with(&expected), "{expected}\n{stderr}");
        assert_eq!(
            scratch.all_inside_out(&system, &output),
            Vec::<String>::new()
        );
    }
}

/// data/kineticstoolkit-c3d/walk.c3d.zip's walk.c3d.
fn walk_c3d() -> Vec<u8> {
    let zipped = fs::read(workspace("data/kineticstoolkit-c3d/walk.c3d.zip")).expect("walk.zip");
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(zipped)).expect("a zip");
    let mut walk = Vec::new();
    std::io::Read::read_to_end(
        &mut archive.by_name("walk.c3d").expect("walk.c3d"),
        &mut walk,
    )
    .expect("walk.c3d");
    walk
}

#[test]
fn a_c3d_zip_with_two_trials_of_one_name_is_refused() {
    let scratch = Scratch::new();
    let walk = walk_c3d();
    let mut other = walk.clone();
    other.truncate(512 * 8); // a different, broken trial
    let trial = scratch.path("inputs/twice.c3d.zip");
    fs::create_dir_all(trial.parent().unwrap()).unwrap();
    zip_with_twin(
        &trial,
        &[("walk.c3d", walk), ("walk.c3_", other)],
        ("walk.c3_", "walk.c3d"),
    );
    let out = scratch.out();
    let output = scratch.harness(&[
        os("run"),
        os("--input"),
        trial.as_os_str(),
        os("--out"),
        out.as_os_str(),
    ]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let expected = format!(
        "{}: walk.c3d: is listed twice in the archive",
        trial.display()
    );
    assert!(stderr.contains(&expected), "{expected}\n{stderr}");
}

// ---- C3D labels, and the subcommands that write files --------------------------------------

/// data/kineticstoolkit-c3d's walk.c3d with three labels of its parameter section made
/// hostile (of their own length, so the file stays valid): an unused marker `LTHI2` as
/// `../..`, the angle `LHipAngles` as `../../pwnd` and the EMG channel `Sensor 7.EMG7` as
/// `../../pwned/7`.
fn hostile_walk(path: &Path) {
    let mut bytes = walk_c3d();
    // the parameter section: from its first block (header byte 0), as many blocks as the
    // section's byte 2 says
    let start = 512 * (usize::from(bytes[0]) - 1);
    let end = start + 512 * usize::from(bytes[start + 2]);
    for (label, hostile) in [
        ("LTHI2", "../.."),
        ("LHipAngles", "../../pwnd"),
        ("Sensor 7.EMG7", "../../pwned/7"),
    ] {
        let section = &mut bytes[start..end];
        let at = section
            .windows(label.len())
            .position(|w| w == label.as_bytes())
            .unwrap_or_else(|| panic!("{label} in walk.c3d's parameters"));
        section[at..at + label.len()].copy_from_slice(hostile.as_bytes());
    }
    fs::create_dir_all(path.parent().unwrap()).unwrap();
    fs::write(path, bytes).expect("the hostile walk.c3d");
}

#[test]
fn every_subcommand_writes_only_into_its_output_folder() {
    let Some(fmu) = packaged("ACHILLES_FMU", "Achilles") else {
        return;
    };
    let scratch = Scratch::new();
    let inputs = scratch.path("inputs");
    let trial = inputs.join("walk.c3d");
    hostile_walk(&trial);
    let out = |sub: &str| scratch.out().join(sub).display().to_string();
    let (fmu, trial) = (fmu.display().to_string(), trial.display().to_string());
    let pattern = inputs.join("*.c3d").display().to_string();
    let creep = scratch
        .out()
        .join("creep/results.csv")
        .display()
        .to_string();
    let spec = workspace("examples/rajagopal-walk/comparison.toml");
    let spec = spec.display().to_string();
    let commands: [&[&str]; 9] = [
        &["c3d", &trial, "--output", &out("c3d")],
        &[
            "run",
            "--fmu",
            &fmu,
            "--input",
            &trial,
            "--out",
            &out("run"),
        ],
        &[
            "markers",
            "--fmu",
            &fmu,
            "--input",
            &trial,
            "--out",
            &out("markers"),
        ],
        &["batch", "--fmu", &fmu, &pattern, "--output", &out("batch")],
        &[
            "emg",
            &trial,
            "--channel",
            "../../pwned/7",
            "--output",
            &out("emg/envelope.csv"),
        ],
        &["demo", "--fmu", &fmu, "--out", &out("demo")],
        &[
            "run",
            "--fmu",
            &fmu,
            "--stop-time",
            "2",
            "--step",
            "0.001",
            "--set",
            "drive=force",
            "--set",
            "tendon.forceIn=1000",
            "--out",
            &out("creep"),
        ],
        &[
            "fit",
            "--input",
            &creep,
            "--excitation",
            "zero",
            "--alpha",
            "auto",
            "--output",
            &out("fit/fit.json"),
            "--plot",
            &out("fit"),
        ],
        &["versus", &spec, "--fmu", &fmu, "--out", &out("versus")],
    ];
    for args in commands {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| os(a)).collect();
        let output = scratch.harness(&args);
        assert!(
            output.status.success(),
            "{args:?}: {}",
            text(&output.stderr)
        );
        let files = scratch.all_inside_out(&inputs, &output);
        let folder = Path::new(args[args.len() - 1]);
        assert!(
            files
                .iter()
                .any(|f| scratch.out().join(f).starts_with(folder)),
            "{args:?} wrote nothing: {files:?}"
        );
    }
    // the hostile labels reached the tables, as column names, not as file names
    let points = fs::read_to_string(scratch.out().join("c3d/points.csv")).expect("points.csv");
    assert!(points.contains("../../pwnd.x"), "{}", &points[..200]);
}
