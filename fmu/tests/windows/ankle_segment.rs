//! The packaged AnkleSegment.fmu's Windows binary runs: `binaries/win64/AnkleSegment.dll`
//! of the FMU at `$ANKLE_SEGMENT_FMU` (else `target/fmu/AnkleSegment.fmu`), loaded
//! under wine64 by the plain C host `tests/hosts/win_host.c` with `LoadLibraryA`, as
//! a Windows tool loads it (`test_support::wine`, as for Achilles.dll in
//! `achilles.rs`).
//!
//! The segment: m = 3 kg, d = 0.2 m, J = 1.2 kg.m2, k = 30 N.m/rad, c = 0.8
//! N.m.s/rad (ω_n = 5 rad/s, ζ = 0.067), J·θ'' = m·g·d·sin θ − k·θ − c·θ' + τ.
//! - Co-Simulation, gravity 0 (a linear damped oscillator), at rest at 0 and a
//!   torque τ = 3 N.m held from t = 0: θ(t) = τ/k·(1 − e^{−ζω_n t}(cos ω_d t +
//!   ζω_n/ω_d·sin ω_d t)) and ω(t) = τ/k·ω_n²/ω_d·e^{−ζω_n t}·sin ω_d t, at every
//!   step of 0.05 s up to 5 s, to 1e-9 of their ranges (as `segment/tests/closed_forms.rs`
//!   asks of the Linux library).
//! - Model Exchange, g = 9.81 m/s2, from θ = 0.3 rad, ω = −1 rad/s, explicit
//!   Euler (100 steps of 1 ms) with a rising torque τ = 2 + 50·t N.m:
//!   fmi2GetDerivatives gives ω and (m·g·d·sin θ − k·θ − c·ω + τ)/J at every
//!   point to 1e-12 (relative), and the state and derivative variables
//!   (ankle.angle, ankle.omega; ankle.omega, ankle.alpha) are the solver's.
//! - fmi2Instantiate was given `file:///Z:/…/resources` and logs the Windows
//!   path `Z:/…/resources`.
//!
//! With `ACHILLES_WINDOWS=required` (tests/all.sh) every test fails when the FMU
//! has no DLL or MinGW-w64 or wine is missing; otherwise they print why they skip
//! and pass.

use crate::common::ANKLE_SEGMENT;
use model_description::ModelDescription;
use test_support::relative_to_range;
use test_support::wine::field;

/// The segment (SI).
const MASS: f64 = 3.0;
const COM_DISTANCE: f64 = 0.2;
const INERTIA: f64 = 1.2;
const STIFFNESS: f64 = 30.0;
const DAMPING: f64 = 0.8;
/// Co-Simulation: gravity off, at rest at 0, the held torque, step and number of steps.
const CS_TORQUE: f64 = 3.0;
const CS_H: f64 = 0.05;
const CS_STEPS: usize = 100;
/// Model Exchange: gravity, the start state, τ = ME_TORQUE + ME_RAMP·t.
const GRAVITY: f64 = 9.81;
const ME_ANGLE: f64 = 0.3;
const ME_OMEGA: f64 = -1.0;
const ME_TORQUE: f64 = 2.0;
const ME_RAMP: f64 = 50.0;
const ME_H: f64 = 1e-3;
const ME_STEPS: usize = 100;

/// The model's host arguments (between the value references and the Model Exchange
/// states, which `crate::run` adds).
pub fn arguments(_md: &ModelDescription) -> Vec<String> {
    vec![
        format!("real:segment.mass={MASS}"),
        format!("real:segment.comDistance={COM_DISTANCE}"),
        format!("real:segment.inertia={INERTIA}"),
        format!("real:joint.stiffness={STIFFNESS}"),
        format!("real:joint.damping={DAMPING}"),
        format!("real:gravity={GRAVITY}"),
        format!("real:ankle.angleStart={ME_ANGLE}"),
        format!("real:ankle.omegaStart={ME_OMEGA}"),
        // the Co-Simulation instance alone: no gravity, at rest at 0
        "cs:gravity=0".into(),
        "cs:ankle.angleStart=0".into(),
        "cs:ankle.omegaStart=0".into(),
        format!("cs:ankle.torque={CS_TORQUE}"),
        format!("cs.h={CS_H}"),
        format!("cs.steps={CS_STEPS}"),
        "out:ankle.angle".into(),
        "out:ankle.omega".into(),
        format!("me:ankle.torque={ME_TORQUE}"),
        format!("ramp:ankle.torque={ME_RAMP}"),
        format!("me.h={ME_H}"),
        format!("me.steps={ME_STEPS}"),
    ]
}

/// θ(t), ω(t) of J θ'' + c θ' + k θ = τ from rest at 0 (underdamped).
fn step_response(t: f64) -> (f64, f64) {
    let wn = (STIFFNESS / INERTIA).sqrt();
    let zeta = DAMPING / (2.0 * (STIFFNESS * INERTIA).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * wn * t).exp();
    let (s, c) = (wd * t).sin_cos();
    let theta = CS_TORQUE / STIFFNESS * (1.0 - decay * (c + zeta * wn / wd * s));
    let omega = CS_TORQUE / STIFFNESS * wn * wn / wd * decay * s;
    (theta, omega)
}

#[test]
fn co_simulation_follows_the_damped_oscillator() {
    let Some(run) = crate::run(ANKLE_SEGMENT) else {
        return;
    };
    let points = run.records("cs");
    assert_eq!(points.len(), CS_STEPS + 1, "{:?}", run.lines);
    let (mut angle, mut omega) = (vec![], vec![]);
    let (mut angle_exact, mut omega_exact) = (vec![], vec![]);
    for (i, point) in points.iter().enumerate() {
        let t = field(point, "t");
        assert!((t - i as f64 * CS_H).abs() < 1e-12, "t = {t} at step {i}");
        let status = field(point, "status");
        assert!(status <= 0.0, "fmi2DoStep returned {status} at t = {t}");
        angle.push(field(point, "ankle.angle"));
        omega.push(field(point, "ankle.omega"));
        let (a, w) = step_response(t);
        angle_exact.push(a);
        omega_exact.push(w);
    }
    assert_eq!((angle[0], omega[0]), (0.0, 0.0), "at rest at t = 0");
    let (ea, ew) = (
        relative_to_range(&angle, &angle_exact),
        relative_to_range(&omega, &omega_exact),
    );
    eprintln!(
        "CS h = {CS_H} s: largest error of ankle.angle {ea:.1e}, of ankle.omega {ew:.1e} of range"
    );
    assert!(
        ea < 1e-9 && ew < 1e-9,
        "angle {ea:e}, omega {ew:e} of range"
    );
    // the step response swings past τ/k (ζ = 0.067) and settles towards it
    let peak = angle.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(peak > 1.5 * CS_TORQUE / STIFFNESS, "peak {peak}");
    run.assert_last_successful_time(CS_STEPS as f64 * CS_H);
}

#[test]
fn model_exchange_derivatives_follow_the_segment_equation() {
    let Some(run) = crate::run(ANKLE_SEGMENT) else {
        return;
    };
    let states: Vec<(&str, &str)> = run
        .md
        .continuous_states()
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .map(|(s, d)| (s.name.as_str(), d.name.as_str()))
        .collect();
    assert_eq!(
        states,
        [
            ("ankle.angle", "ankle.omega"),
            ("ankle.omega", "ankle.alpha")
        ]
    );
    let points = run.records("me");
    assert_eq!(points.len(), ME_STEPS + 1, "{:?}", run.lines);
    assert!(
        !run.lines.iter().any(|l| l.starts_with("me-event")),
        "no event indicators, no event: {:?}",
        run.lines
    );
    assert_eq!(
        (field(&points[0], "x0"), field(&points[0], "x1")),
        (ME_ANGLE, ME_OMEGA),
        "the start state"
    );
    let mut worst: f64 = 0.0;
    for (i, point) in points.iter().enumerate() {
        let t = field(point, "t");
        assert!((t - i as f64 * ME_H).abs() < 1e-12, "t = {t} at step {i}");
        let (angle, omega) = (field(point, "x0"), field(point, "x1"));
        let (d_angle, d_omega) = (field(point, "dx0"), field(point, "dx1"));
        let torque = field(point, "ankle.torque");
        assert!(
            (torque - (ME_TORQUE + ME_RAMP * t)).abs() < 1e-12,
            "τ = {torque} at t = {t}"
        );
        assert_eq!(d_angle, omega, "der(ankle.angle) at t = {t}");
        let expected =
            (MASS * GRAVITY * COM_DISTANCE * angle.sin() - STIFFNESS * angle - DAMPING * omega
                + torque)
                / INERTIA;
        let error = (d_omega - expected).abs() / expected.abs();
        worst = worst.max(error);
        assert!(
            error <= 1e-12,
            "t = {t}, θ = {angle}, ω = {omega}: fmi2GetDerivatives {d_omega:e}, \
             (m g d sin θ − k θ − c ω + τ)/J = {expected:e}"
        );
        for (k, x, dx) in [(0, angle, d_angle), (1, omega, d_omega)] {
            assert_eq!(
                field(point, &format!("state{k}")),
                x,
                "state {k} at t = {t}"
            );
            assert_eq!(
                field(point, &format!("derivative{k}")),
                dx,
                "derivative {k} at t = {t}"
            );
        }
        if i > 0 {
            // explicit Euler from the previous point
            let previous = &points[i - 1];
            for k in 0..2 {
                let euler =
                    field(previous, &format!("x{k}")) + ME_H * field(previous, &format!("dx{k}"));
                assert_eq!(field(point, &format!("x{k}")), euler, "x{k} at t = {t}");
            }
        }
    }
    eprintln!("Model Exchange: largest relative error of der(ankle.omega) {worst:.1e}");
}
