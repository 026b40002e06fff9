//! Shared by the harness's integration tests: the Achilles library under test
//! (`test_support`), laid out as an unzipped FMU.
#![allow(dead_code)]

use std::path::PathBuf;
use tempfile::TempDir;

/// The Achilles library under test (the packaged one under `tests/all.sh`).
pub fn achilles_so() -> PathBuf {
    test_support::achilles_library(achilles::GUID).to_path_buf()
}

/// A fresh unzipped Achilles FMU, removed when dropped.
pub fn fmu_dir() -> TempDir {
    test_support::unzipped_fmu(&achilles_so(), "Achilles", achilles::MODEL_DESCRIPTION_XML)
}

/// `harness ARGS…` (the binary under test) run to its end: its exit code, stdout and
/// stderr.
pub fn harness(args: &[&dyn AsRef<std::ffi::OsStr>]) -> (Option<i32>, String, String) {
    let done = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args.iter().map(|a| a.as_ref()))
        .output()
        .expect("run the harness binary");
    (
        done.status.code(),
        String::from_utf8_lossy(&done.stdout).into_owned(),
        String::from_utf8_lossy(&done.stderr).into_owned(),
    )
}

/// `harness run --fmu FMU --input INPUT ARGS…`: its exit code, stdout and stderr.
pub fn run_trial(
    fmu: &std::path::Path,
    input: &std::path::Path,
    args: &[&dyn AsRef<std::ffi::OsStr>],
) -> (Option<i32>, String, String) {
    let mut all: Vec<&dyn AsRef<std::ffi::OsStr>> =
        vec![&"run", &"--fmu", &fmu, &"--input", &input];
    all.extend_from_slice(args);
    harness(&all)
}

/// The workspace's root folder.
pub fn root() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A file of OpenSim's Rajagopal walk with EMG, `data/opensim-rajagopal-emg/NAME`.
pub fn rajagopal_data(name: &str) -> PathBuf {
    root().join("data/opensim-rajagopal-emg").join(name)
}

/// A file of the Rajagopal walk example, `examples/rajagopal-walk/NAME`.
pub fn rajagopal_example(name: &str) -> PathBuf {
    root().join("examples/rajagopal-walk").join(name)
}

/// data/kineticstoolkit-c3d/walk.c3d.zip: Vicon Nexus 2.12 + pyCGM2 CGM2.1, 4 plates.
pub fn walk_zip() -> PathBuf {
    root().join("data/kineticstoolkit-c3d/walk.c3d.zip")
}

/// [`walk_zip`] read.
pub fn walk() -> harness::c3d::C3d {
    harness::run::lab::read_c3d(&walk_zip()).unwrap_or_else(|e| panic!("{e}"))
}

/// `harness batch ARGS… --fmu FMU` with a fresh Achilles FMU: its exit code, stdout and
/// stderr.
pub fn batch(args: &[&std::ffi::OsStr]) -> (Option<i32>, String, String) {
    let fmu = fmu_dir();
    let fmu = fmu.path();
    let mut all: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"batch"];
    all.extend(args.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
    all.extend([&"--fmu" as &dyn AsRef<std::ffi::OsStr>, &fmu]);
    harness(&all)
}

/// The packaged FMU `name` (`$<VARIABLE>` as tests/all.sh sets it, else the packager's
/// output), or `None` after saying why the test cannot run.
pub fn packaged(variable: &str, name: &str) -> Option<PathBuf> {
    let path = std::env::var_os(variable)
        .map(PathBuf::from)
        .unwrap_or_else(|| test_support::default_fmu_path(name));
    if path.is_file() {
        Some(path)
    } else {
        test_support::cannot_run(&format!(
            "{} is not there: run `cargo run --release -p fmu` first",
            path.display()
        ));
        None
    }
}

/// An SVG chart of plotters read back: the y axis' tick labels (pixel row, value), each
/// polyline drawn in `stroke` 2 px wide (the legend's two-point sample left out) as its
/// points, and the shaded rectangles filled `fill` (x, width), taller than the legend's.
pub struct Svg {
    pub ticks: Vec<(f64, f64)>,
    pub lines: Vec<Vec<(f64, f64)>>,
    pub rects: Vec<(f64, f64)>,
}

pub fn read_svg(path: &std::path::Path, stroke: &str, fill: &str) -> Svg {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let lines: Vec<&str> = text.lines().collect();
    let attribute = |line: &str, name: &str| -> f64 {
        let start = line.find(&format!(" {name}=\"")).expect(name) + name.len() + 3;
        line[start..].split('"').next().unwrap().parse().unwrap()
    };
    let mut svg = Svg {
        ticks: Vec::new(),
        lines: Vec::new(),
        rects: Vec::new(),
    };
    for (i, line) in lines.iter().enumerate() {
        if line.starts_with("<text") && line.contains("text-anchor=\"end\"") {
            if let Ok(value) = lines[i + 1].trim().parse::<f64>() {
                svg.ticks.push((attribute(line, "y"), value));
            }
        } else if line.starts_with("<polyline")
            && line.contains(&format!("stroke=\"{stroke}\" stroke-width=\"2\""))
        {
            let points = line
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            let points: Vec<(f64, f64)> = points
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            if points.len() > 2 {
                svg.lines.push(points);
            }
        } else if line.starts_with("<rect")
            && line.contains(&format!("fill=\"{fill}\""))
            && attribute(line, "height") > 100.0
        {
            svg.rects
                .push((attribute(line, "x"), attribute(line, "width")));
        }
    }
    svg
}

impl Svg {
    /// The highest value the lines reach, read off the y axis' ticks.
    pub fn top_value(&self) -> f64 {
        let (first, last) = (self.ticks[0], self.ticks[self.ticks.len() - 1]);
        let y = self
            .lines
            .iter()
            .flatten()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        first.1 + (y - first.0) * (last.1 - first.1) / (last.0 - first.0)
    }
}
