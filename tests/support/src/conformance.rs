//! What every FMU of the workspace is checked for against the standard itself: its library
//! exports exactly the FMI 2.0 functions of the standard's header (`nm`), and its
//! modelDescription.xml validates against the official FMI 2.0 XSD (`xmllint`, when
//! `FMI2_XSD` names the schema, as `tests/all.sh` sets it; else a skip, a failure under
//! `CI=true`).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Asserts that `library` exports exactly [`crate::standard_fmi2_functions`].
pub fn assert_exports_the_standard_functions(library: &Path) {
    let nm = crate::binary::binutils("nm", &["-D", "--defined-only"], library);
    let mut exported: Vec<&str> = nm
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .collect();
    exported.sort_unstable();
    let mut expected = crate::standard_fmi2_functions();
    expected.sort_unstable();
    assert_eq!(exported, expected, "the exports of {}", library.display());
}

/// The schema from `FMI2_XSD`, or `None` (after saying why, a failure under `CI=true`)
/// when the check cannot run.
pub fn fmi2_schema() -> Option<PathBuf> {
    schema_from("FMI2_XSD", "fmi2ModelDescription.xsd")
}

/// The FMI 3.0 schema from `FMI3_XSD` (fmpy's `schema/fmi3/fmi3ModelDescription.xsd`,
/// as `tests/all.sh` sets it), or `None` as for [`fmi2_schema`].
pub fn fmi3_schema() -> Option<PathBuf> {
    schema_from("FMI3_XSD", "fmi3ModelDescription.xsd")
}

fn schema_from(variable: &str, file: &str) -> Option<PathBuf> {
    let Some(xsd) = std::env::var_os(variable) else {
        crate::cannot_run(&format!(
            "{variable} not set (point it to {file} to run this check)"
        ));
        return None;
    };
    let xsd = PathBuf::from(xsd);
    assert!(xsd.is_file(), "{variable}={} is not a file", xsd.display());
    Some(xsd)
}

/// Runs `xmllint --noout --schema xsd file` and asserts that it reports the file valid.
pub fn assert_schema_valid(xsd: &Path, file: &Path) {
    let output = Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(xsd)
        .arg(file)
        .output()
        .unwrap_or_else(|e| {
            panic!("a schema is set but xmllint cannot run ({e}); install libxml2-utils")
        });
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "{} does not validate against {}:\n{stderr}\n--- document ---\n{}",
        file.display(),
        xsd.display(),
        std::fs::read_to_string(file).unwrap_or_default()
    );
    assert!(
        stderr.contains("validates"),
        "unexpected xmllint output: {stderr}"
    );
}

/// Asserts that the modelDescription.xml text `xml` validates against the FMI 2.0 XSD
/// (skipped as [`fmi2_schema`] says when there is none).
pub fn assert_model_description_valid(xml: &str) {
    let Some(xsd) = fmi2_schema() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("modelDescription.xml");
    std::fs::write(&file, xml).expect("write modelDescription.xml");
    assert_schema_valid(&xsd, &file);
}
