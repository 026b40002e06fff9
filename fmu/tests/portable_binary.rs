//! Every packaged FMU's Linux binary runs on any x86_64 Linux with glibc 2.17 or
//! newer (the manylinux2014 baseline), not only on the machine that built it:
//! `binaries/linux64/<id>.so` of `target/fmu/<id>.fmu` (or of the FMU at
//! `$ACHILLES_FMU`, `$ANKLE_SEGMENT_FMU`, `$BALANCE_CONTROLLER_FMU`) needs no glibc
//! symbol version newer than GLIBC_2.17, no shared library beyond the C runtime, and
//! steps (its exports: `conformance.rs`).
//!
//! The packager checks the versions with its own ELF reader; this test reads
//! them with binutils' `objdump` (`test_support::binary`). It tests the packaged FMUs, so run
//! `cargo run --release -p fmu` first.

mod common;
use common::{open_packaged, FmuUnderTest, ACHILLES, ANKLE_SEGMENT, BALANCE_CONTROLLER};
use test_support::by_name::vr;

fn needs_no_glibc_symbol_newer_than_2_17_and_only_the_c_runtime(fmu: FmuUnderTest) {
    let opened = open_packaged(fmu);
    test_support::binary::assert_portable(
        opened.library_path(),
        &format!(
            "binaries/linux64/{}.so of {}",
            fmu.model_identifier,
            fmu.packaged_path().display()
        ),
    );
}

every_fmu!(needs_no_glibc_symbol_newer_than_2_17_and_only_the_c_runtime);

/// The Achilles binary built against glibc 2.17 computes: the creep example of docs/fmu.md,
/// a constant 1 kN through the tendon, keeps the tendon force at 1 kN.
#[test]
fn achilles_steps_the_creep_example() {
    let fmu = open_packaged(ACHILLES);
    let mut instance = fmu.instantiate("portable", false).expect("instantiate");
    instance
        .set_integer(&[vr(&fmu, "preset")], &[12])
        .expect("set preset");
    instance
        .set_real(&[vr(&fmu, "tendon.forceIn")], &[1000.0])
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
        .get_real(&[vr(&fmu, "tendon.force")], &mut force)
        .expect("get tendon.force");
    assert!(
        (force[0] - 1000.0).abs() < 1e-6,
        "tendon.force {}",
        force[0]
    );
    instance.terminate().expect("terminate");
}

/// A pendulum released from 0.1 rad on an ankle as stiff as twice m g d swings back.
#[test]
fn ankle_segment_swings_back() {
    let fmu = open_packaged(ANKLE_SEGMENT);
    let mut i = fmu.instantiate("portable", false).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    let mgd = 68.0 * 9.80665 * 0.9;
    i.set_real(
        &[vr(&fmu, "joint.stiffness"), vr(&fmu, "ankle.angleStart")],
        &[2.0 * mgd, 0.1],
    )
    .expect("set");
    i.exit_initialization_mode().expect("exit init");
    let mut lowest = f64::INFINITY;
    for k in 0..200 {
        i.do_step(f64::from(k) * 0.01, 0.01).expect("step");
        let mut angle = [0.0];
        i.get_real(&[vr(&fmu, "ankle.angle")], &mut angle)
            .expect("get");
        lowest = lowest.min(angle[0]);
    }
    // the small-angle swing of an undamped oscillator goes to about −0.1 rad
    assert!(lowest < -0.09, "{lowest}");
}

/// A step of the angle at 0.05 s reaches the force 0.1 s later.
#[test]
fn balance_controller_delays_a_step_of_the_angle() {
    let fmu = open_packaged(BALANCE_CONTROLLER);
    let mut i = fmu.instantiate("portable", false).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    i.set_real(&[vr(&fmu, "angle")], &[0.01]).expect("set");
    i.exit_initialization_mode().expect("exit init");
    let mut forces = vec![];
    for k in 0..20 {
        if k == 5 {
            i.set_real(&[vr(&fmu, "angle")], &[0.02]).expect("set");
        }
        i.do_step(f64::from(k) * 0.01, 0.01).expect("step");
        let mut force = [0.0];
        i.get_real(&[vr(&fmu, "force")], &mut force).expect("get");
        forces.push(force[0]);
    }
    // forces[k] is at t = (k + 1) * 10 ms: 160 N (kp 16000 N/rad) until 0.15 s, then 320 N
    assert_eq!(forces[13], 160.0);
    assert_eq!(forces[14], 320.0);
}

/// The FMI 3.0 Achilles.fmu (`$ACHILLES_FMU3`, else `target/fmu/3.0/Achilles.fmu`): its
/// `binaries/x86_64-linux/Achilles.so` (FMI 3.0's platform tuple) passes the same check.
#[test]
fn the_fmi3_achilles_binary_needs_no_glibc_symbol_newer_than_2_17_and_only_the_c_runtime() {
    let path = std::env::var_os("ACHILLES_FMU3")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            let two = test_support::default_fmu_path("Achilles");
            two.with_file_name("3.0").join("Achilles.fmu")
        });
    let file = std::fs::File::open(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}: package it first with `cargo run --release -p fmu` (or point ACHILLES_FMU3 at one)",
            path.display()
        )
    });
    let mut archive = zip::ZipArchive::new(file).expect("a zip archive");
    let entry = "binaries/x86_64-linux/Achilles.so";
    let mut library = archive
        .by_name(entry)
        .unwrap_or_else(|e| panic!("{entry} of {}: {e}", path.display()));
    let unpacked = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmi3-Achilles.so");
    let mut out = std::fs::File::create(&unpacked).expect("create the unpacked library");
    std::io::copy(&mut library, &mut out).expect("unpack the library");
    test_support::binary::assert_portable(&unpacked, &format!("{entry} of {}", path.display()));
}
