//! The packaged BalanceController.fmu's Windows binary runs:
//! `binaries/win64/BalanceController.dll` of the FMU at `$BALANCE_CONTROLLER_FMU`
//! (else `target/fmu/BalanceController.fmu`), loaded under wine64 by the plain C
//! host `tests/hosts/win_host.c` with `LoadLibraryA`, as a Windows tool loads it
//! (`test_support::wine`, as for Achilles.dll in `achilles.rs`), against the
//! law written out here, F(t) = clamp(F_bias + kp·(θ(t − τ) − θ_ref) + kd·ω(t − τ),
//! F_min, F_max), with kp = 16000 N/rad, kd = 4000 N.s/rad, θ_ref = 0, F_bias = 0
//! and the limits [0, 1e5] N (the FMU's defaults, set explicitly):
//! - Co-Simulation, delay 0.1 s, h = 1 ms: the angle held at 0.01 rad, then a
//!   held step to 0.03 rad at t = 0.5 s; the force is the law at 0.01 rad up to
//!   0.599 s and the law at 0.03 rad from exactly 0.6 s on (bit for bit), a jump
//!   of kp·0.02 rad = 320 N (as `controller/tests/closed_forms.rs` asks of the Linux library).
//! - Model Exchange (no continuous states), delay 0.1234 s, inputs set at 400
//!   integrator points 1 ms apart and recorded by fmi2CompletedIntegratorStep:
//!   ramps θ = 0.02 + 0.05·t rad, ω = 0.05 − 0.02·t rad/s (constant before
//!   t = 0) come out delayed to 1e-12 of the force's range.
//! - fmi2Instantiate was given `file:///Z:/…/resources` and logs the Windows
//!   path `Z:/…/resources`.
//!
//! With `ACHILLES_WINDOWS=required` (tests/all.sh) every test fails when the FMU
//! has no DLL or MinGW-w64 or wine is missing; otherwise they print why they skip
//! and pass.

use crate::common::BALANCE_CONTROLLER;
use model_description::ModelDescription;
use test_support::wine::field;

/// The law (SI).
const KP: f64 = 16000.0;
const KD: f64 = 4000.0;
const FORCE_MIN: f64 = 0.0;
const FORCE_MAX: f64 = 1e5;
/// Co-Simulation: the delay, step, number of steps, and the held step of the angle.
const CS_DELAY: f64 = 0.1;
const CS_H: f64 = 1e-3;
const CS_STEPS: usize = 1000;
const STEP_AT: usize = 500;
const ANGLE_BEFORE: f64 = 0.01;
const ANGLE_AFTER: f64 = 0.03;
/// Model Exchange: the delay (no multiple of the step), the ramps, the points.
const ME_DELAY: f64 = 0.1234;
const ANGLE0: f64 = 0.02;
const ANGLE_RATE: f64 = 0.05;
const OMEGA0: f64 = 0.05;
const OMEGA_RATE: f64 = -0.02;
const ME_H: f64 = 1e-3;
const ME_STEPS: usize = 400;

/// The model's host arguments (between the value references and the Model Exchange
/// states, which `crate::run` adds).
pub fn arguments(_md: &ModelDescription) -> Vec<String> {
    vec![
        format!("real:kp={KP}"),
        format!("real:kd={KD}"),
        format!("real:delay={ME_DELAY}"),
        "real:angle.reference=0".into(),
        "real:force.bias=0".into(),
        // (force.max first: the setter checks force.min < force.max)
        format!("real:force.max={FORCE_MAX}"),
        format!("real:force.min={FORCE_MIN}"),
        // the Co-Simulation instance alone: its delay, the held step of the angle
        format!("cs:delay={CS_DELAY}"),
        format!("cs:angle={ANGLE_BEFORE}"),
        "cs:omega=0".into(),
        format!("cs@{STEP_AT}:angle={ANGLE_AFTER}"),
        format!("cs.h={CS_H}"),
        format!("cs.steps={CS_STEPS}"),
        "out:force".into(),
        format!("me:angle={ANGLE0}"),
        format!("ramp:angle={ANGLE_RATE}"),
        format!("me:omega={OMEGA0}"),
        format!("ramp:omega={OMEGA_RATE}"),
        format!("me.h={ME_H}"),
        format!("me.steps={ME_STEPS}"),
    ]
}

/// The law at (delayed) inputs, written out independently of the FMU.
fn law(angle: f64, omega: f64) -> f64 {
    (KP * angle + KD * omega).clamp(FORCE_MIN, FORCE_MAX)
}

/// The Model Exchange ramps at `t`, constant before 0.
fn ramps(t: f64) -> (f64, f64) {
    let t = t.max(0.0);
    (ANGLE0 + ANGLE_RATE * t, OMEGA0 + OMEGA_RATE * t)
}

/// A held step of the angle at 0.5 s reaches the force at exactly 0.6 s on the
/// grid, and not a step before, by kp times the step.
#[test]
fn co_simulation_a_step_of_the_angle_comes_out_one_delay_later() {
    let Some(run) = crate::run(BALANCE_CONTROLLER) else {
        return;
    };
    let points = run.records("cs");
    assert_eq!(points.len(), CS_STEPS + 1, "{:?}", run.lines);
    let mut forces = vec![];
    for (i, point) in points.iter().enumerate() {
        let t = field(point, "t");
        assert!((t - i as f64 * CS_H).abs() < 1e-12, "t = {t} at step {i}");
        let status = field(point, "status");
        assert!(status <= 0.0, "fmi2DoStep returned {status} at t = {t}");
        forces.push(field(point, "force"));
    }
    // forces[k] is the force at t = k h
    let first_after = STEP_AT + (CS_DELAY / CS_H).round() as usize;
    let (old, new) = (law(ANGLE_BEFORE, 0.0), law(ANGLE_AFTER, 0.0));
    assert!(
        forces[..first_after].iter().all(|f| *f == old),
        "the step came early: {:?}",
        forces
            .iter()
            .enumerate()
            .find(|(_, f)| **f != old)
            .map(|(k, f)| (k as f64 * CS_H, f))
    );
    assert!(
        forces[first_after..].iter().all(|f| *f == new),
        "not stepped at {first_after} ms: {:?}",
        &forces[first_after - 2..first_after + 2]
    );
    let jump = forces[first_after] - forces[first_after - 1];
    let expected = KP * (ANGLE_AFTER - ANGLE_BEFORE);
    eprintln!(
        "CS delay {CS_DELAY} s, h = {CS_H} s: force {old} -> {new} N at t = {first_after} ms, \
         jump {jump} N (kp·Δangle = {expected} N, off by {:.1e})",
        (jump - expected).abs()
    );
    assert!((jump - expected).abs() < 1e-9, "{jump}");
    run.assert_last_successful_time(CS_STEPS as f64 * CS_H);
}

/// Ramps recorded at the integrator's points (straight lines between them are
/// exact for ramps) come out delayed by 0.1234 s, the pre-history constant.
#[test]
fn model_exchange_ramps_come_out_delayed() {
    let Some(run) = crate::run(BALANCE_CONTROLLER) else {
        return;
    };
    assert!(
        run.md.model_structure.derivatives.is_empty(),
        "no continuous states"
    );
    let points = run.records("me");
    assert_eq!(points.len(), ME_STEPS + 1, "{:?}", run.lines);
    assert!(
        !run.lines.iter().any(|l| l.starts_with("me-event")),
        "no event for inputs without jumps: {:?}",
        run.lines
    );
    let (mut worst, mut lo, mut hi) = (0.0_f64, f64::INFINITY, f64::NEG_INFINITY);
    for (i, point) in points.iter().enumerate() {
        let t = field(point, "t");
        assert!((t - i as f64 * ME_H).abs() < 1e-12, "t = {t} at step {i}");
        assert!(!point.contains_key("x0"), "no states: {point:?}");
        let (angle, omega) = ramps(t);
        assert!(
            (field(point, "angle") - angle).abs() < 1e-15
                && (field(point, "omega") - omega).abs() < 1e-15,
            "the inputs set at t = {t}: {point:?}"
        );
        let (delayed_angle, delayed_omega) = ramps(t - ME_DELAY);
        let expected = law(delayed_angle, delayed_omega);
        (lo, hi) = (lo.min(expected), hi.max(expected));
        worst = worst.max((field(point, "force") - expected).abs());
    }
    let relative = worst / (hi - lo);
    eprintln!(
        "ME delay {ME_DELAY} s, {ME_STEPS} points {ME_H} s apart: largest error of force \
         {worst:.1e} N, {relative:.1e} of its range [{lo:.1}, {hi:.1}] N"
    );
    // the force first holds the law at the start inputs, then follows the ramps
    assert_eq!(field(&points[0], "force"), law(ANGLE0, OMEGA0), "at t = 0");
    assert!(hi - lo > 100.0, "[{lo}, {hi}]");
    assert!(relative < 1e-12, "{relative:e} of range");
}
