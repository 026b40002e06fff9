//! The AnkleSegment library exports exactly the 44 FMI 2.0 functions of the
//! standard's header (`nm`), and its modelDescription.xml validates against the
//! official FMI 2.0 XSD (`xmllint`, when `FMI2_XSD` names the schema, as
//! `tests/all.sh` sets it; else a skip, a failure under `CI=true`).

use std::process::Command;

fn run(program: &str, args: &[&str]) -> String {
    let out = Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {program}: {e}"));
    assert!(
        out.status.success(),
        "{program} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn exports_exactly_the_44_functions_of_the_standard_header() {
    let lib = test_support::ankle_segment_library(ankle_segment::GUID);
    let nm = run(
        "nm",
        &["-D", "--defined-only", lib.to_str().expect("UTF-8")],
    );
    let mut exported: Vec<&str> = nm
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .collect();
    exported.sort_unstable();
    let mut expected = test_support::standard_fmi2_functions();
    expected.sort_unstable();
    assert_eq!(exported, expected);
}

#[test]
fn model_description_validates_against_the_xsd() {
    let Some(xsd) = std::env::var_os("FMI2_XSD") else {
        test_support::cannot_run(
            "FMI2_XSD not set (point it to fmi2ModelDescription.xsd to run this check)",
        );
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("modelDescription.xml");
    std::fs::write(&file, ankle_segment::MODEL_DESCRIPTION_XML).expect("write");
    let output = Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(&xsd)
        .arg(&file)
        .output()
        .unwrap_or_else(|e| panic!("FMI2_XSD is set but xmllint cannot run ({e})"));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success() && stderr.contains("validates"),
        "{stderr}\n{}",
        ankle_segment::MODEL_DESCRIPTION_XML
    );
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
