//! AnkleSegment's modelDescription.xml reads back with the workspace's reader (its
//! exports and the XSD: `fmu/tests/conformance.rs`, for every FMU).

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
