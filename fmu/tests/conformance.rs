//! Every FMU's shared library under test (the packaged one under `tests/all.sh`)
//! exports exactly the 44 FMI 2.0 functions (Model Exchange and Co-Simulation) that
//! the standard's own header declares (`nm`; what it needs at run time:
//! `portable_binary.rs`), and its modelDescription.xml validates against the
//! official FMI 2.0 XSD (`xmllint`, when `FMI2_XSD` names the schema, as
//! `tests/all.sh` sets it; else a skip, a failure under `CI=true`).

mod common;
use common::FmuUnderTest;

fn exports_exactly_the_44_functions_of_the_standard_header(fmu: FmuUnderTest) {
    test_support::conformance::assert_exports_the_standard_functions(fmu.library());
}

fn model_description_validates_against_the_xsd(fmu: FmuUnderTest) {
    test_support::conformance::assert_model_description_valid(fmu.model_description);
}

every_fmu!(
    exports_exactly_the_44_functions_of_the_standard_header,
    model_description_validates_against_the_xsd,
);
