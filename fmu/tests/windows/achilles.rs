//! The packaged FMU's Windows binary runs: `binaries/win64/Achilles.dll` of the
//! FMU at `$ACHILLES_FMU` (else `target/fmu/Achilles.fmu`), loaded under wine64
//! by a plain C host (`tests/hosts/win_host.c`, compiled here with MinGW-w64's
//! `x86_64-w64-mingw32-gcc` against the FMI 2.0.1 headers of
//! `tests/fixtures/fmi2`) with `LoadLibraryA`, as a Windows tool loads it
//! (`test_support::wine`, shared with the wine tests of AnkleSegment and
//! BalanceController).
//!
//! - Co-Simulation, the force drive's passive creep (docs/model.md Eqn 4.29): a
//!   constant tendon.forceIn of 1 N from t = 0, no active force; with
//!   b = 13 500 N·s/m, k1 = 188 000 N/m, k2 = 90 000 N/m and the linear tendon,
//!   `x1(t) = (k1 + k2 − k1·exp(−k2·t/b))/(k1·k2)`: mtu.displacement within
//!   1e-9 (relative) of it at every step of 10 ms up to 1 s.
//! - Model Exchange, explicit Euler (10 steps of 1 ms) with a rising
//!   tendon.forceIn F and a constant muscle.activeForce F_CE: fmi2GetDerivatives
//!   gives the force-driven muscle equation `dx2/dt = (F − F_CE − k2·x2)/b` at
//!   every point, and the state and derivative variables are the solver's.
//! - fmi2Instantiate was given `file:///Z:/…/resources` and logs the Windows
//!   path `Z:/…/resources` (no leading `/` before the drive).
//!
//! Value references and enumeration codes come from the FMU's
//! `modelDescription.xml`. wine runs in its own prefix, `target/<profile>/wine-prefix`,
//! never the user's `~/.wine`; the unzipped FMU and the host are in a temporary
//! folder, kept when the host fails. Debian 12's wine 8.0 lacks
//! `bcryptprimitives.dll`, which Rust's std needs, so a stub of it
//! (`tests/hosts/wine_bcryptprimitives.c`) is compiled into the host's folder
//! — never into the FMU.
//!
//! With `ACHILLES_WINDOWS=required` (tests/all.sh sets it when the Rust target
//! x86_64-pc-windows-gnu is installed, so the packager builds the DLL) every
//! test fails when the FMU has no DLL or MinGW-w64 or wine is missing;
//! otherwise they print why they skip and pass.

use crate::common::ACHILLES;
use model_description::ModelDescription;
use test_support::wine::{enumeration_item, field};

/// The parameters of the closed forms (SI), set explicitly in the host.
const B: f64 = 13_500.0;
const K1: f64 = 188_000.0;
const K2: f64 = 90_000.0;
/// Co-Simulation: the creep force, step and number of steps.
const CREEP_FORCE: f64 = 1.0;
const CS_H: f64 = 0.01;
const CS_STEPS: usize = 100;
/// Model Exchange: F = ME_FORCE + ME_RAMP·t, F_CE = ME_ACTIVE_FORCE.
const ME_FORCE: f64 = 800.0;
const ME_RAMP: f64 = 2000.0;
const ME_ACTIVE_FORCE: f64 = 300.0;
const ME_H: f64 = 1e-3;
const ME_STEPS: usize = 10;

/// The model's host arguments (between the value references and the Model Exchange
/// states, which `crate::run` adds).
pub fn arguments(md: &ModelDescription) -> Vec<String> {
    let force = enumeration_item(md, "drive", "force");
    let custom = enumeration_item(md, "preset", "custom");
    vec![
        format!("int:drive={force}"),
        format!("int:preset={custom}"),
        "int:tendon.alpha=1".into(),
        format!("real:muscle.b={B}"),
        format!("real:muscle.k2={K2}"),
        format!("real:tendon.k1={K1}"),
        format!("cs:tendon.forceIn={CREEP_FORCE}"),
        "cs:muscle.activeForce=0".into(),
        format!("cs.h={CS_H}"),
        format!("cs.steps={CS_STEPS}"),
        "out:mtu.displacement".into(),
        "out:tendon.force".into(),
        format!("me:tendon.forceIn={ME_FORCE}"),
        format!("ramp:tendon.forceIn={ME_RAMP}"),
        format!("me:muscle.activeForce={ME_ACTIVE_FORCE}"),
        format!("me.h={ME_H}"),
        format!("me.steps={ME_STEPS}"),
    ]
}

#[test]
fn co_simulation_creep_matches_the_closed_form() {
    let Some(run) = crate::run(ACHILLES) else {
        return;
    };
    let points = run.records("cs");
    assert_eq!(points.len(), CS_STEPS + 1, "{:?}", run.lines);
    let mut worst: f64 = 0.0;
    for (i, point) in points.iter().enumerate() {
        let t = field(point, "t");
        assert!((t - i as f64 * CS_H).abs() < 1e-12, "t = {t} at step {i}");
        // fmi2Warning would be a result too, but not for a 1 N creep
        let status = field(point, "status");
        assert!(status <= 0.0, "fmi2DoStep returned {status} at t = {t}");
        let x1 = field(point, "mtu.displacement");
        let expected = (K1 + K2 - K1 * (-K2 * t / B).exp()) / (K1 * K2);
        let error = (x1 - expected).abs() / expected;
        worst = worst.max(error);
        assert!(
            error <= 1e-9,
            "t = {t}: mtu.displacement {x1:e}, closed form {expected:e} (relative error {error:e})"
        );
        let force = field(point, "tendon.force");
        assert!(
            (force - CREEP_FORCE).abs() <= 1e-12,
            "t = {t}: tendon.force {force}"
        );
    }
    eprintln!("creep: largest relative error of mtu.displacement {worst:.1e}");
    // creep: the displacement grows from F/k1 towards F/k1 + F/k2
    let first = field(&points[0], "mtu.displacement");
    let last = field(&points[CS_STEPS], "mtu.displacement");
    assert!(
        (first - CREEP_FORCE / K1).abs() < 1e-15 && last > 1.9 * first,
        "{first} {last}"
    );
    run.assert_last_successful_time(CS_STEPS as f64 * CS_H);
}

#[test]
fn model_exchange_derivatives_follow_the_muscle_equation() {
    let Some(run) = crate::run(ACHILLES) else {
        return;
    };
    let points = run.records("me");
    assert_eq!(points.len(), ME_STEPS + 1, "{:?}", run.lines);
    assert!(
        !run.lines.iter().any(|l| l.starts_with("me-event")),
        "no event while the tendon is taut: {:?}",
        run.lines
    );
    let mut worst: f64 = 0.0;
    let nx = run.md.model_structure.derivatives.len();
    assert_eq!(
        nx, 2,
        "two continuous states, the muscle elongation x2 and the activation"
    );
    for (i, point) in points.iter().enumerate() {
        let t = field(point, "t");
        assert!((t - i as f64 * ME_H).abs() < 1e-12, "t = {t} at step {i}");
        let (x2, dx2) = (field(point, "x0"), field(point, "dx0"));
        let force = field(point, "tendon.forceIn");
        assert!(
            (force - (ME_FORCE + ME_RAMP * t)).abs() < 1e-9,
            "F = {force} at t = {t}"
        );
        let active = field(point, "muscle.activeForce");
        let expected = (force - active - K2 * x2) / B;
        worst = worst.max((dx2 - expected).abs() / expected.abs());
        assert!(
            (dx2 - expected).abs() <= 1e-12 * expected.abs(),
            "t = {t}, x2 = {x2:e}: fmi2GetDerivatives {dx2:e}, (F - F_CE - k2 x2)/b = {expected:e}"
        );
        assert_eq!(field(point, "state0"), x2, "the state variable at t = {t}");
        assert_eq!(
            field(point, "derivative0"),
            dx2,
            "the derivative variable at t = {t}"
        );
        if i > 0 {
            // explicit Euler from the previous point
            let previous = &points[i - 1];
            let euler = field(previous, "x0") + ME_H * field(previous, "dx0");
            assert_eq!(x2, euler, "x2 at t = {t}");
        }
    }
    assert!(
        field(&points[ME_STEPS], "x0") > 0.0,
        "the muscle lengthened"
    );
    eprintln!("Model Exchange: largest relative error of dx2/dt {worst:.1e}");
}
