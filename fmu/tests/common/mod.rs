//! The FMUs the packager writes, as the checks every FMU passes take them
//! ([`test_support::fmus::FmuUnderTest`]), and [`every_fmu!`], which makes each
//! check one test per FMU (`achilles::<check>`, `ankle_segment::<check>`,
//! `balance_controller::<check>`).
#![allow(dead_code)]

use harness::importer::Fmu;
pub use test_support::fmus::FmuUnderTest;

pub const ACHILLES: FmuUnderTest =
    FmuUnderTest::achilles(achilles::GUID, achilles::MODEL_DESCRIPTION_XML);

pub const ANKLE_SEGMENT: FmuUnderTest =
    FmuUnderTest::ankle_segment(ankle_segment::GUID, ankle_segment::MODEL_DESCRIPTION_XML);

pub const BALANCE_CONTROLLER: FmuUnderTest = FmuUnderTest::balance_controller(
    balance_controller::GUID,
    balance_controller::MODEL_DESCRIPTION_XML,
);

/// `every_fmu!(check, …)`: for each `fn check(fmu: FmuUnderTest)` of the test file,
/// one `#[test]` per FMU, in a module named after the FMU.
#[macro_export]
macro_rules! every_fmu {
    ($($check:ident),+ $(,)?) => {
        $crate::every_fmu!(@one achilles, ACHILLES, $($check),+);
        $crate::every_fmu!(@one ankle_segment, ANKLE_SEGMENT, $($check),+);
        $crate::every_fmu!(@one balance_controller, BALANCE_CONTROLLER, $($check),+);
    };
    (@one $module:ident, $fmu:ident, $($check:ident),+) => {
        mod $module {
            $(
                #[test]
                fn $check() {
                    super::$check(super::common::$fmu);
                }
            )+
        }
    };
}

/// The packaged FMU (`$<variable>`, else `target/fmu/<id>.fmu`), unzipped and loaded
/// by the harness's importer; it must be of these sources (its GUID).
pub fn open_packaged(fmu: FmuUnderTest) -> Fmu {
    let path = fmu.packaged_path();
    assert!(
        path.is_file(),
        "{} does not exist: package it first with `cargo run --release -p fmu` \
         (or point {} at one)",
        path.display(),
        fmu.variable
    );
    let opened = Fmu::open(&path).unwrap_or_else(|e| panic!("cannot open {}: {e}", path.display()));
    assert_eq!(
        opened.description().guid,
        fmu.guid,
        "{} is not of these sources: run `cargo run --release -p fmu` again",
        path.display()
    );
    opened
}
