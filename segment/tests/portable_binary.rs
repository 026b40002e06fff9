//! The packaged AnkleSegment.fmu's Linux binary (`$ANKLE_SEGMENT_FMU`, else
//! `target/fmu/AnkleSegment.fmu`) needs no glibc symbol version newer than
//! GLIBC_2.17 and no shared library beyond the C runtime (read with binutils'
//! `objdump`, independently of the packager's own ELF reader), and steps. It
//! tests the packaged FMU: run `cargo run --release -p fmu` first.

use harness::importer::Fmu;
use std::path::PathBuf;

fn fmu_path() -> PathBuf {
    std::env::var_os("ANKLE_SEGMENT_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| test_support::default_fmu_path("AnkleSegment"))
}

fn fmu() -> Fmu {
    let path = fmu_path();
    assert!(
        path.is_file(),
        "{} does not exist: package it first with `cargo run --release -p fmu`",
        path.display()
    );
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("cannot open {}: {e}", path.display()));
    assert_eq!(
        fmu.description().guid,
        ankle_segment::GUID,
        "{} is not of these sources: run `cargo run --release -p fmu` again",
        path.display()
    );
    fmu
}

#[test]
fn loads_with_glibc_2_17_and_the_c_runtime_only_and_steps() {
    let fmu = fmu();
    test_support::binary::assert_portable(
        fmu.library_path(),
        &format!(
            "binaries/linux64/AnkleSegment.so of {}",
            fmu_path().display()
        ),
    );
    // a pendulum released from 0.1 rad on an ankle as stiff as twice m g d swings back
    let vr = |name: &str| {
        fmu.value_reference(name)
            .unwrap_or_else(|e| panic!("{e}"))
            .0
    };
    let mut i = fmu.instantiate("portable", false).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    let mgd = 68.0 * 9.80665 * 0.9;
    i.set_real(
        &[vr("joint.stiffness"), vr("ankle.angleStart")],
        &[2.0 * mgd, 0.1],
    )
    .expect("set");
    i.exit_initialization_mode().expect("exit init");
    let mut lowest = f64::INFINITY;
    for k in 0..200 {
        i.do_step(f64::from(k) * 0.01, 0.01).expect("step");
        let mut angle = [0.0];
        i.get_real(&[vr("ankle.angle")], &mut angle).expect("get");
        lowest = lowest.min(angle[0]);
    }
    // the small-angle swing of an undamped oscillator goes to about −0.1 rad
    assert!(lowest < -0.09, "{lowest}");
}
