//! The FMI 3.0 shared library (achilles-fmu3, `fmi3::export!`) exports exactly
//! the functions the standard's `fmi3Functions.h` declares
//! (tests/fixtures/fmi3/), each a symbol `dlsym` finds, and no other.

#[test]
fn the_library_exports_every_function_of_fmi3functions_h() {
    let names = test_support::conformance::standard_fmi3_functions();
    assert!(names.iter().any(|n| n == "fmi3DoStep") && names.iter().any(|n| n == "fmi3GetFloat64"));
    test_support::conformance::assert_exports_the_fmi3_functions("achilles_fmu3");
}
