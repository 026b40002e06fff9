//! The packaged BalanceController.fmu's Linux binary (`$BALANCE_CONTROLLER_FMU`,
//! else `target/fmu/BalanceController.fmu`) needs no glibc symbol version newer than
//! GLIBC_2.17 and no shared library beyond the C runtime (read with binutils'
//! `objdump`, independently of the packager's own ELF reader), and steps. It
//! tests the packaged FMU: run `cargo run --release -p fmu` first.

use harness::importer::Fmu;
use std::path::PathBuf;

fn fmu_path() -> PathBuf {
    std::env::var_os("BALANCE_CONTROLLER_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| test_support::default_fmu_path("BalanceController"))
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
        balance_controller::GUID,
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
            "binaries/linux64/BalanceController.so of {}",
            fmu_path().display()
        ),
    );
    // a step of the angle at 0.05 s reaches the force 0.1 s later
    let vr = |name: &str| {
        fmu.value_reference(name)
            .unwrap_or_else(|e| panic!("{e}"))
            .0
    };
    let mut i = fmu.instantiate("portable", false).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    i.set_real(&[vr("angle")], &[0.01]).expect("set");
    i.exit_initialization_mode().expect("exit init");
    let mut forces = vec![];
    for k in 0..20 {
        if k == 5 {
            i.set_real(&[vr("angle")], &[0.02]).expect("set");
        }
        i.do_step(f64::from(k) * 0.01, 0.01).expect("step");
        let mut force = [0.0];
        i.get_real(&[vr("force")], &mut force).expect("get");
        forces.push(force[0]);
    }
    // forces[k] is at t = (k + 1) * 10 ms: 160 N (kp 16000 N/rad) until 0.15 s, then 320 N
    assert_eq!(forces[13], 160.0);
    assert_eq!(forces[14], 320.0);
}
