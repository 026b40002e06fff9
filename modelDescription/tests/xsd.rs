//! Our XML validates against the official FMI 2.0 XSD (when `FMI2_XSD` and `xmllint` exist).
//!
//! Run with e.g.
//! `FMI2_XSD=/path/to/fmi2ModelDescription.xsd cargo test -p model-description --test xsd`;
//! without `FMI2_XSD` the tests print "skipped: FMI2_XSD not set" and pass, except under
//! `CI=true`, where that is a failure. When `FMI2_XSD` is set, a missing schema file or a
//! missing `xmllint` is a failure, not a skip.

mod common;

use std::path::Path;
use test_support::conformance::{assert_schema_valid, fmi2_schema as schema};

use model_description::ModelDescription;

/// Write `md` to a temporary file and validate it.
fn assert_description_valid(xsd: &Path, md: &ModelDescription, name: &str) {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join(name);
    std::fs::write(&file, md.to_xml().expect("to_xml")).expect("write temp file");
    assert_schema_valid(xsd, &file);
}

#[test]
fn round_trip_example_validates_against_the_xsd() {
    let Some(xsd) = schema() else { return };
    assert_description_valid(&xsd, &common::example(), "example.xml");
}

#[test]
fn rewritten_fixtures_validate_against_the_xsd() {
    let Some(xsd) = schema() else { return };
    for fixture in ["BouncingBall.xml", "Feedthrough-latin1.xml"] {
        let path = common::fixture(fixture);
        assert_schema_valid(&xsd, &path);
        let md = ModelDescription::from_path(&path).expect("fixture parses");
        assert_description_valid(&xsd, &md, fixture);
    }
}

#[test]
fn minimal_default_based_description_validates_against_the_xsd() {
    use model_description::*;
    let Some(xsd) = schema() else { return };
    let md = ModelDescription {
        model_name: "Minimal".into(),
        guid: "{0}".into(),
        co_simulation: Some(CoSimulation {
            model_identifier: "minimal".into(),
            ..Default::default()
        }),
        model_variables: ModelVariables {
            variables: vec![ScalarVariable {
                name: "x".into(),
                ..Default::default()
            }],
        },
        ..Default::default()
    };
    assert_description_valid(&xsd, &md, "minimal.xml");
}
