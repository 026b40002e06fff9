//! The harness does not link the FMU crate: `fit` uses the physics crate
//! (`achilles-model`), so the harness carries no exported `fmi2*` symbols of its own
//! and its build never rebuilds the FMU's library (`achilles` may only be a
//! dev-dependency, for the tests' GUID and model description).

use std::process::Command;

#[test]
fn the_harness_depends_on_the_physics_crate_not_on_the_fmu_crate() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let output = Command::new(&cargo)
        .args([
            "tree",
            "--offline",
            "-p",
            "harness",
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
        "cargo tree failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let packages: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(packages.contains(&"achilles-model"), "{packages:?}");
    assert!(
        !packages.contains(&"achilles"),
        "the harness links the FMU crate: {packages:?}"
    );
}
