//! The shared library under test (the packaged one under `tests/all.sh`) exports
//! exactly the 44 FMI 2.0 functions (Model Exchange and Co-Simulation) that the
//! standard's own header declares (checked with `nm`; what it needs at run time:
//! tests/portable_binary.rs).

mod common;
use common::library;

#[test]
fn exports_exactly_the_44_functions_of_the_standard_header() {
    test_support::conformance::assert_exports_the_standard_functions(&library());
}
