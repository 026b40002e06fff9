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
