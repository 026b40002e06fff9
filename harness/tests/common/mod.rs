//! Shared by the harness's integration tests: the Achilles binary cargo built
//! for this test run, laid out as an unzipped FMU (no packaging step needed).
#![allow(dead_code)]

use std::fs;
use std::path::PathBuf;
use tempfile::TempDir;

/// `libachilles.so` of this build (`target/<profile>/deps/` as a dev-dependency, else
/// `target/<profile>/`).
pub fn achilles_so() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    let deps = exe.parent().expect("target/<profile>/deps");
    let candidates = [
        deps.join("libachilles.so"),
        deps.parent()
            .expect("target/<profile>")
            .join("libachilles.so"),
    ];
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .unwrap_or_else(|| panic!("libachilles.so not found in {candidates:?}"))
}

/// A fresh unzipped Achilles FMU, removed when dropped.
pub fn fmu_dir() -> TempDir {
    let dir = TempDir::new().expect("temp dir");
    let binaries = dir.path().join("binaries/linux64");
    fs::create_dir_all(&binaries).expect("binaries/linux64");
    fs::copy(achilles_so(), binaries.join("Achilles.so")).expect("copy libachilles.so");
    fs::write(
        dir.path().join("modelDescription.xml"),
        achilles::MODEL_DESCRIPTION_XML,
    )
    .expect("modelDescription.xml");
    dir
}
