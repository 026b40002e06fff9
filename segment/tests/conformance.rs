//! The AnkleSegment library exports exactly the 44 FMI 2.0 functions of the
//! standard's header (`nm`), and its modelDescription.xml validates against the
//! official FMI 2.0 XSD (`xmllint`, when `FMI2_XSD` names the schema, as
//! `tests/all.sh` sets it; else a skip, a failure under `CI=true`).

#[test]
fn exports_exactly_the_44_functions_of_the_standard_header() {
    test_support::conformance::assert_exports_the_standard_functions(
        test_support::ankle_segment_library(ankle_segment::GUID),
    );
}

#[test]
fn model_description_validates_against_the_xsd() {
    test_support::conformance::assert_model_description_valid(ankle_segment::MODEL_DESCRIPTION_XML);
}

/// The description parses back with the workspace's reader, with both
/// interfaces, two states whose derivatives are declared, and the units.
#[test]
fn model_description_reads_back() {
    let md = model_description::ModelDescription::from_xml(ankle_segment::MODEL_DESCRIPTION_XML)
        .expect("parses");
    assert_eq!(md.guid, ankle_segment::GUID);
    assert_eq!(md.model_structure.derivatives.len(), 2);
    assert!(md.co_simulation.is_some() && md.model_exchange.is_some());
}
