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

/// Amplitude and phase (rad) of the `frequency` Hz component of `y(t)` over the samples
/// `range`, by least squares on sin and cos: y ≈ a·sin(2πft) + b·cos(2πft) gives
/// amplitude √(a² + b²) and phase atan2(b, a).
pub fn sine_fit(t: &[f64], y: &[f64], frequency: f64, range: std::ops::Range<usize>) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in range {
        let (s, c) = (std::f64::consts::TAU * frequency * t[k]).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y[k] * s;
        yc += y[k] * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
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
