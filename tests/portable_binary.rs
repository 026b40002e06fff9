//! The packaged FMU's Linux binary runs on any x86_64 Linux with glibc 2.17 or
//! newer (the manylinux2014 baseline), not only on the machine that built it:
//! `binaries/linux64/Achilles.so` of `target/fmu/Achilles.fmu` (or of the FMU at
//! `$ACHILLES_FMU`) needs no glibc symbol version newer than GLIBC_2.17, no shared
//! library beyond the C runtime, and steps (its exports: tests/exports.rs).
//!
//! The packager checks the versions with its own ELF reader; this test reads
//! them with binutils' `objdump` (`test_support::binary`). It tests the packaged FMU, so run
//! `cargo run --release -p fmu` first.

use harness::importer::Fmu;
use std::path::PathBuf;
use std::sync::OnceLock;

fn fmu_path() -> PathBuf {
    test_support::packaged_fmu_path()
}

/// The packaged FMU, unzipped and loaded by the harness's importer.
fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = fmu_path();
        assert!(
            path.is_file(),
            "{} does not exist: package the FMU first with `cargo run --release -p fmu` \
             (or point ACHILLES_FMU at one)",
            path.display()
        );
        let fmu =
            Fmu::open(&path).unwrap_or_else(|e| panic!("cannot open {}: {e}", path.display()));
        assert_eq!(
            fmu.description().guid,
            achilles::GUID,
            "{} is not of these sources: run `cargo run --release -p fmu` again",
            path.display()
        );
        fmu
    })
}

#[test]
fn needs_no_glibc_symbol_newer_than_2_17_and_only_the_c_runtime() {
    test_support::binary::assert_portable(
        fmu().library_path(),
        &format!("binaries/linux64/Achilles.so of {}", fmu_path().display()),
    );
}

/// The binary built against glibc 2.17 computes: the creep example of docs/fmu.md,
/// a constant 1 kN through the tendon, keeps the tendon force at 1 kN.
#[test]
fn steps_the_creep_example() {
    let fmu = fmu();
    let vr = |name: &str| {
        fmu.value_reference(name)
            .unwrap_or_else(|e| panic!("{e}"))
            .0
    };
    let mut instance = fmu.instantiate("portable", false).expect("instantiate");
    instance
        .set_integer(&[vr("preset")], &[12])
        .expect("set preset");
    instance
        .set_real(&[vr("tendon.forceIn")], &[1000.0])
        .expect("set tendon.forceIn");
    instance.setup_experiment(None, 0.0, None).expect("setup");
    instance.enter_initialization_mode().expect("enter init");
    instance.exit_initialization_mode().expect("exit init");
    let h = 0.01;
    for i in 0..100 {
        instance
            .do_step(f64::from(i) * h, h)
            .unwrap_or_else(|e| panic!("step {i}: {e}"));
    }
    let mut force = [0.0];
    instance
        .get_real(&[vr("tendon.force")], &mut force)
        .expect("get tendon.force");
    assert!(
        (force[0] - 1000.0).abs() < 1e-6,
        "tendon.force {}",
        force[0]
    );
    instance.terminate().expect("terminate");
}
