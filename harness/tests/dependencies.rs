//! The crates' edges are one-way, read from `cargo tree`.
//!
//! The harness does not link the FMU crate: `fit` uses the physics crate
//! (`achilles-model`), so the harness carries no exported `fmi2*` symbols of its own
//! and its build never rebuilds the FMU's library (`achilles` may only be a
//! dev-dependency, for the tests' GUID and model description). The crates it is made of
//! depend one way: the shared base knows no FMI, model or gait data, gait data no FMI, the importer and the SSP reader no model and no gait data, the report writers no FMI, model or gait data, the co-simulation master no model and no gait data, the run and the fits no FMU crate and no co-simulation.

use std::process::Command;

/// The packages `package` depends on (normal and build edges, itself included), by name.
fn dependencies_of(package: &str) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let output = Command::new(&cargo)
        .args([
            "tree",
            "--offline",
            "-p",
            package,
            "-e",
            "normal,build",
            "--prefix",
            "none",
            "--format",
            "{p}",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cargo} tree: {e}"));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "cargo tree -p {package} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_owned)
        .collect()
}

/// Asserts that `package` depends on none of `forbidden`.
fn assert_depends_on_none(package: &str, forbidden: &[&str]) {
    let packages = dependencies_of(package);
    assert!(
        packages.iter().any(|p| p == package),
        "{package} is not in its own tree: {packages:?}"
    );
    for name in forbidden {
        assert!(
            !packages.iter().any(|p| p == name),
            "{package} depends on {name}: {packages:?}"
        );
    }
}

/// The FMI crates: the importer's, the FMUs', their schema's and their C types'.
const FMI: [&str; 5] = [
    "model-description",
    "fmi-sys",
    "fmi2",
    "libloading",
    "fmi-importer",
];

#[test]
fn the_harness_depends_on_the_physics_crate_not_on_the_fmu_crate() {
    let packages = dependencies_of("harness");
    assert!(
        packages.iter().any(|p| p == "achilles-model"),
        "{packages:?}"
    );
    assert!(
        !packages.iter().any(|p| p == "achilles"),
        "the harness links the FMU crate: {packages:?}"
    );
}

#[test]
fn the_base_knows_no_fmi_no_model_and_no_gait_data() {
    let mut forbidden = FMI.to_vec();
    forbidden.extend(["achilles", "achilles-model", "gait-data", "harness"]);
    assert_depends_on_none("harness-base", &forbidden);
}

#[test]
fn gait_data_knows_no_fmi() {
    let mut forbidden = FMI.to_vec();
    forbidden.extend(["achilles", "harness"]);
    assert_depends_on_none("gait-data", &forbidden);
}

#[test]
fn the_importer_knows_no_model_and_no_gait_data() {
    assert_depends_on_none(
        "fmi-importer",
        &["achilles", "achilles-model", "gait-data", "harness"],
    );
}

/// The importer and the FMI layer FMUs export share the C types of `fmi-sys`: the importer
/// loads any FMU through the C ABI, never through our export layer.
#[test]
fn the_importer_shares_the_c_types_not_the_fmi2_export_layer() {
    assert!(
        dependencies_of("fmi-importer")
            .iter()
            .any(|p| p == "fmi-sys"),
        "fmi-importer does not use fmi-sys"
    );
    assert!(
        dependencies_of("fmi2").iter().any(|p| p == "fmi-sys"),
        "fmi2 does not use fmi-sys"
    );
    assert_depends_on_none("fmi-importer", &["fmi2"]);
}

#[test]
fn the_ssp_reader_knows_no_model_and_no_gait_data() {
    assert_depends_on_none(
        "ssp-system",
        &["achilles", "achilles-model", "gait-data", "harness"],
    );
}

#[test]
fn the_report_writers_know_no_fmi_no_model_and_no_gait_data() {
    let mut forbidden = FMI.to_vec();
    forbidden.extend(["achilles", "achilles-model", "gait-data", "harness"]);
    assert_depends_on_none("harness-report", &forbidden);
}

#[test]
fn the_cosimulation_master_knows_no_gait_data_and_no_model() {
    assert_depends_on_none(
        "ssp-cosim",
        &["achilles", "achilles-model", "gait-data", "harness"],
    );
}

#[test]
fn the_run_links_no_fmu_and_knows_no_cosimulation() {
    assert_depends_on_none(
        "harness-run",
        &["achilles", "fmi2", "harness", "ssp-system", "ssp-cosim"],
    );
}

#[test]
fn the_fits_link_no_fmu_and_know_no_cosimulation() {
    assert_depends_on_none(
        "achilles-fit",
        &["achilles", "fmi2", "harness", "ssp-system", "ssp-cosim"],
    );
}

#[test]
fn the_test_helpers_do_not_build_the_harness() {
    // gait-data's and ssp-system's tests use test-support: they must not compile the CLI.
    assert_depends_on_none("test-support", &["harness", "harness-run", "achilles-fit"]);
}
