//! The workspace's FMUs as the checks every FMU passes see them: one [`FmuUnderTest`]
//! each (its name, the variable naming its packaged `.fmu`, the cdylib cargo builds,
//! the GUID and `modelDescription.xml` the test crate was compiled with), so that the
//! exports, portability, schema and Windows checks are written once for all of them.

use crate::wine::Packaged;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

/// One FMU of the workspace.
#[derive(Debug, Clone, Copy)]
pub struct FmuUnderTest {
    /// `modelDescription.xml`'s modelIdentifier: `<id>.fmu`, `binaries/linux64/<id>.so`.
    pub model_identifier: &'static str,
    /// The variable that names its packaged `.fmu` (`tests/all.sh` sets it).
    pub variable: &'static str,
    /// The stem of the cdylib cargo builds for it (`lib<stem>.so`).
    pub library: &'static str,
    /// The GUID the test crate was compiled with.
    pub guid: &'static str,
    /// The `modelDescription.xml` the test crate was compiled with.
    pub model_description: &'static str,
}

impl FmuUnderTest {
    /// Achilles (the cdylib `achilles-fmu`), of these sources' `guid` and `modelDescription.xml`.
    pub const fn achilles(guid: &'static str, model_description: &'static str) -> Self {
        FmuUnderTest {
            model_identifier: "Achilles",
            variable: "ACHILLES_FMU",
            library: "achilles_fmu",
            guid,
            model_description,
        }
    }

    /// AnkleSegment (the cdylib `ankle-segment-fmu`), as [`FmuUnderTest::achilles`].
    pub const fn ankle_segment(guid: &'static str, model_description: &'static str) -> Self {
        FmuUnderTest {
            model_identifier: "AnkleSegment",
            variable: "ANKLE_SEGMENT_FMU",
            library: "ankle_segment_fmu",
            guid,
            model_description,
        }
    }

    /// BalanceController (the cdylib `balance-controller-fmu`), as [`FmuUnderTest::achilles`].
    pub const fn balance_controller(guid: &'static str, model_description: &'static str) -> Self {
        FmuUnderTest {
            model_identifier: "BalanceController",
            variable: "BALANCE_CONTROLLER_FMU",
            library: "balance_controller_fmu",
            guid,
            model_description,
        }
    }

    /// The packaged FMU: `$variable`, else where the packager writes it
    /// ([`crate::default_fmu_path`]); it may not exist.
    pub fn packaged_path(&self) -> PathBuf {
        std::env::var_os(self.variable)
            .map(PathBuf::from)
            .unwrap_or_else(|| crate::default_fmu_path(self.model_identifier))
    }

    /// The library under test: `binaries/linux64/<id>.so` of `$variable` when that is
    /// set, else the cdylib cargo built (see [`crate::achilles_library`]).
    pub fn library(&self) -> &'static Path {
        crate::library_under_test(
            self.variable,
            self.model_identifier,
            self.library,
            self.guid,
        )
    }

    /// The library under test laid out as an unzipped FMU ([`crate::unzipped_fmu`]).
    pub fn unzipped(&self) -> TempDir {
        crate::unzipped_fmu(
            self.library(),
            self.model_identifier,
            self.model_description,
        )
    }

    /// The packaged FMU as the Windows checks take it ([`crate::wine`]).
    pub fn packaged(&self) -> Packaged {
        Packaged::from_env(self.variable, self.model_identifier, self.guid)
    }
}
