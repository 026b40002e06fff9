//! Shared by the importer's tests: the Achilles FMU under test (`test_support`), laid out
//! as an unzipped FMU.
#![allow(dead_code)]

use std::path::PathBuf;
use tempfile::TempDir;

/// The Achilles library under test (the packaged one under `tests/all.sh`).
pub fn achilles_so() -> PathBuf {
    test_support::achilles_library(achilles::GUID).to_path_buf()
}

/// A fresh directory holding the Achilles FMU, its XML passed through `edit`.
pub fn achilles_dir_with(edit: impl FnOnce(&str) -> String) -> TempDir {
    test_support::unzipped_fmu(
        &achilles_so(),
        "Achilles",
        &edit(achilles::MODEL_DESCRIPTION_XML),
    )
}

pub fn achilles_dir() -> TempDir {
    achilles_dir_with(str::to_owned)
}

/// The packaged FMI 3.0 Achilles.fmu (`$ACHILLES_FMU3`, else `target/fmu/3.0/Achilles.fmu`).
pub fn achilles3_fmu() -> PathBuf {
    std::env::var_os("ACHILLES_FMU3")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let two = test_support::default_fmu_path("Achilles");
            two.with_file_name("3.0").join("Achilles.fmu")
        })
}

/// The FMI 3.0 Achilles FMU's description and library, read through the importer (its
/// temporary folder is gone when this returns).
pub fn achilles3_parts() -> (String, Vec<u8>) {
    let path = achilles3_fmu();
    let fmu = fmi_importer::Fmu::open(&path).unwrap_or_else(|e| {
        panic!("{e}: package it first with `cargo run --release -p fmu` (or point ACHILLES_FMU3 at one)")
    });
    let xml = std::fs::read_to_string(fmu.directory().join("modelDescription.xml")).unwrap();
    let library = std::fs::read(fmu.library_path()).unwrap();
    (xml, library)
}

/// An unzipped FMI 3.0 FMU in a fresh folder: `xml` and `library` at
/// `binaries/x86_64-linux/Achilles.so`.
pub fn achilles3_dir_with(xml: &str, library: &[u8]) -> TempDir {
    let dir = TempDir::new().expect("a temporary folder");
    let binaries = dir.path().join("binaries/x86_64-linux");
    std::fs::create_dir_all(&binaries).unwrap();
    std::fs::create_dir_all(dir.path().join("resources")).unwrap();
    std::fs::write(dir.path().join("modelDescription.xml"), xml).unwrap();
    std::fs::write(binaries.join("Achilles.so"), library).unwrap();
    dir
}
