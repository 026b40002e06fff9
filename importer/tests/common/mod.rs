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
