//! What every FMU of the workspace is checked for against the standard itself: its library
//! exports exactly the FMI 2.0 functions of the standard's header (`nm`), and its
//! modelDescription.xml validates against the official FMI 2.0 XSD (`xmllint`, when
//! `FMI2_XSD` names the schema, as `tests/all.sh` sets it; else a skip, a failure under
//! `CI=true`).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Asserts that `library` exports exactly [`crate::standard_fmi2_functions`].
pub fn assert_exports_the_standard_functions(library: &Path) {
    assert_exports_exactly(library, crate::standard_fmi2_functions());
}

/// Asserts that `library` exports exactly `expected` (`nm -D`).
fn assert_exports_exactly(library: &Path, mut expected: Vec<String>) {
    let nm = crate::binary::binutils("nm", &["-D", "--defined-only"], library);
    let mut exported: Vec<&str> = nm
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .collect();
    exported.sort_unstable();
    expected.sort_unstable();
    assert_eq!(exported, expected, "the exports of {}", library.display());
}

/// Asserts that `library` loads with `RTLD_NOW` and `dlsym` finds each of `names`.
fn assert_found(library: &Path, names: &[String]) {
    use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
    // SAFETY: a library of this workspace, whose initialisers are Rust's.
    let loaded = unsafe { Library::open(Some(library), RTLD_NOW | RTLD_LOCAL) }
        .unwrap_or_else(|e| panic!("dlopen {}: {e}", library.display()));
    for name in names {
        // SAFETY: only the address is looked up, never called.
        let found = unsafe { loaded.get::<*const ()>(name.as_bytes()) };
        assert!(found.is_ok(), "dlsym {name} in {}", library.display());
    }
}

/// The 75 function names of the FMI 3.0 standard's `fmi3Functions.h` (its
/// `#define fmi3X fmi3FullName(fmi3X)` lines), from `tests/fixtures/fmi3/`.
pub fn standard_fmi3_functions() -> Vec<String> {
    let header = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../fixtures/fmi3/fmi3Functions.h"
    );
    let text = std::fs::read_to_string(header).unwrap_or_else(|e| panic!("{header}: {e}"));
    let names: Vec<String> = text
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            let name = words.next()?;
            (words.next()? == format!("fmi3FullName({name})")).then(|| name.to_string())
        })
        .collect();
    assert_eq!(names.len(), 75, "{header} declares 75 functions");
    names
}

/// Asserts that the FMI 3.0 cdylib `lib<crate_name>.so` cargo built for this
/// test run exports exactly [`standard_fmi3_functions`] (no FMI 2.0 symbol, no
/// misspelt name), each of which `dlsym` finds.
pub fn assert_exports_the_fmi3_functions(crate_name: &str) {
    let library = crate::built(crate_name);
    let names = standard_fmi3_functions();
    assert_exports_exactly(&library, names.clone());
    assert_found(&library, &names);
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
