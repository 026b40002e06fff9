//! AnkleSegment through the C ABI of the real shared library (the harness's
//! importer: dlopen, as any FMI tool would), against closed forms:
//! (a) with d = 0, a linear damped oscillator J θ'' + c θ' + k θ = τ, in
//!     Co-Simulation at h = 1e-3 s and 0.05 s (τ held, and ramped through
//!     fmi2SetRealInputDerivatives) and in Model Exchange with the classical
//!     Runge–Kutta method written here;
//! (b) c = k = τ = 0 with gravity: the energy ½Jω² + m g d cos θ of large swings;
//! (c) the static equilibrium m g d sin θ − k θ + τ = 0 under a held torque,
//!     with damping;
//! and the parameter checks of fmi2ExitInitializationMode.

use harness::importer::{Fmu, Instance};
use std::path::Path;
use tempfile::TempDir;
use test_support::by_name::{get, set, vr};
use test_support::fmus::FmuUnderTest;
use test_support::relative_to_range;

const ANKLE_SEGMENT: FmuUnderTest =
    FmuUnderTest::ankle_segment(ankle_segment::GUID, ankle_segment::MODEL_DESCRIPTION_XML);

/// The library under test laid out as an unzipped FMU (one per test).
fn fmu_dir() -> TempDir {
    ANKLE_SEGMENT.unzipped()
}

fn open(dir: &Path) -> Fmu {
    Fmu::open(dir).expect("open the AnkleSegment FMU")
}

/// The segment's parameters, as the FMU's names.
#[derive(Debug, Clone, Copy)]
struct Case {
    mass: f64,
    com_distance: f64,
    inertia: f64,
    gravity: f64,
    stiffness: f64,
    damping: f64,
    angle0: f64,
    omega0: f64,
}

impl Case {
    fn parameters(&self) -> [(&'static str, f64); 8] {
        [
            ("segment.mass", self.mass),
            ("segment.comDistance", self.com_distance),
            ("segment.inertia", self.inertia),
            ("gravity", self.gravity),
            ("joint.stiffness", self.stiffness),
            ("joint.damping", self.damping),
            ("ankle.angleStart", self.angle0),
            ("ankle.omegaStart", self.omega0),
        ]
    }
}

/// d = 0: no gravity torque, an underdamped oscillator (ω_n = 5 rad/s, ζ = 0.067).
const OSCILLATOR: Case = Case {
    mass: 3.0,
    com_distance: 0.0,
    inertia: 1.2,
    gravity: 9.81,
    stiffness: 30.0,
    damping: 0.8,
    angle0: 0.3,
    omega0: -1.0,
};

/// θ(t), ω(t) of J θ'' + c θ' + k θ = τ0 + r·t (underdamped), θ(0) = θ0, ω(0) = ω0.
fn oscillator(case: &Case, tau0: f64, rate: f64, t: f64) -> (f64, f64) {
    let (j, c, k) = (case.inertia, case.damping, case.stiffness);
    // particular solution θp = p0 + p1 t
    let p1 = rate / k;
    let p0 = (tau0 - c * p1) / k;
    let alpha = c / (2.0 * j);
    let wd = (k / j - alpha * alpha).sqrt();
    let a = case.angle0 - p0;
    let b = (case.omega0 - p1 + alpha * a) / wd;
    let (s, co) = (wd * t).sin_cos();
    let e = (-alpha * t).exp();
    let theta = p0 + p1 * t + e * (a * co + b * s);
    let omega = p1 + e * ((b * wd - alpha * a) * co - (alpha * b + a * wd) * s);
    (theta, omega)
}

/// A Co-Simulation instance of `case`, initialized at t = 0 with torque `tau0`.
fn co_simulation<'a>(fmu: &'a Fmu, case: &Case, tau0: f64) -> Instance<'a> {
    let mut i = fmu.instantiate("cs", true).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    for (name, value) in case.parameters() {
        set(fmu, &mut i, name, value);
    }
    set(fmu, &mut i, "ankle.torque", tau0);
    i.exit_initialization_mode().expect("exit init");
    i
}

/// (a) in Co-Simulation: τ held, and τ ramped by its derivative (set at every
/// step with the value at the step's start, as a master does).
#[test]
fn co_simulation_follows_the_damped_oscillator() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let stop: f64 = 5.0;
    for (tau0, rate) in [(3.0, 0.0), (3.0, -2.0)] {
        for h in [1e-3_f64, 0.05] {
            let mut i = co_simulation(&fmu, &OSCILLATOR, tau0);
            let torque = vr(&fmu, "ankle.torque");
            let n = (stop / h).round() as usize;
            let (mut angle, mut omega) = (vec![], vec![]);
            let (mut angle_exact, mut omega_exact) = (vec![], vec![]);
            for step in 0..=n {
                let t = step as f64 * h;
                angle.push(get(&fmu, &mut i, "ankle.angle"));
                omega.push(get(&fmu, &mut i, "ankle.omega"));
                let (a, w) = oscillator(&OSCILLATOR, tau0, rate, t);
                angle_exact.push(a);
                omega_exact.push(w);
                if step == n {
                    break;
                }
                set(&fmu, &mut i, "ankle.torque", tau0 + rate * t);
                if rate != 0.0 {
                    i.set_real_input_derivatives(&[torque], &[1], &[rate])
                        .expect("input derivative");
                }
                i.do_step(t, h)
                    .unwrap_or_else(|e| panic!("step {step}: {e}"));
            }
            let (ea, ew) = (
                relative_to_range(&angle, &angle_exact),
                relative_to_range(&omega, &omega_exact),
            );
            println!("CS h = {h} s, dτ/dt = {rate}: angle {ea:.2e}, omega {ew:.2e} of range");
            assert!(
                ea < 1e-9 && ew < 1e-9,
                "h = {h}, rate = {rate}: {ea:e}, {ew:e}"
            );
        }
    }
}

/// A Model Exchange instance of `case` in Continuous-Time Mode at t = 0.
fn model_exchange<'a>(fmu: &'a Fmu, case: &Case, tau: f64) -> Instance<'a> {
    let mut i = fmu
        .instantiate_model_exchange("me", true)
        .expect("instantiate ME");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    for (name, value) in case.parameters() {
        set(fmu, &mut i, name, value);
    }
    set(fmu, &mut i, "ankle.torque", tau);
    i.exit_initialization_mode().expect("exit init");
    let info = i.new_discrete_states().expect("new discrete states");
    assert_eq!(info.new_discrete_states_needed, 0);
    i.enter_continuous_time_mode().expect("continuous time");
    i
}

fn derivatives(i: &mut Instance, t: f64, x: [f64; 2]) -> [f64; 2] {
    i.set_time(t).expect("set time");
    i.set_continuous_states(&x).expect("set states");
    let mut dx = [0.0; 2];
    i.get_derivatives(&mut dx).expect("derivatives");
    dx
}

/// (a) in Model Exchange: the classical Runge–Kutta method on the FMU's
/// derivatives, h = 2e-4 s (its global error, ~(ω h)⁴, is ~1e-11 here).
#[test]
fn model_exchange_follows_the_damped_oscillator() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let tau = 3.0;
    let mut i = model_exchange(&fmu, &OSCILLATOR, tau);
    let mut x = [0.0; 2];
    i.get_continuous_states(&mut x).expect("states");
    assert_eq!(x, [OSCILLATOR.angle0, OSCILLATOR.omega0]);
    let (h, stop): (f64, f64) = (2e-4, 5.0);
    let n = (stop / h).round() as usize;
    let (mut angle, mut angle_exact) = (vec![x[0]], vec![x[0]]);
    let (mut omega, mut omega_exact) = (vec![x[1]], vec![x[1]]);
    let add = |x: [f64; 2], k: [f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
    for step in 0..n {
        let t = step as f64 * h;
        let k1 = derivatives(&mut i, t, x);
        let k2 = derivatives(&mut i, t + h / 2.0, add(x, k1, h / 2.0));
        let k3 = derivatives(&mut i, t + h / 2.0, add(x, k2, h / 2.0));
        let k4 = derivatives(&mut i, t + h, add(x, k3, h));
        for n in 0..2 {
            x[n] += h / 6.0 * (k1[n] + 2.0 * k2[n] + 2.0 * k3[n] + k4[n]);
        }
        i.set_time(t + h).expect("set time");
        i.set_continuous_states(&x).expect("set states");
        i.completed_integrator_step().expect("completed step");
        // the outputs are the states
        angle.push(get(&fmu, &mut i, "ankle.angle"));
        omega.push(get(&fmu, &mut i, "ankle.omega"));
        let (a, w) = oscillator(&OSCILLATOR, tau, 0.0, t + h);
        angle_exact.push(a);
        omega_exact.push(w);
    }
    let (ea, ew) = (
        relative_to_range(&angle, &angle_exact),
        relative_to_range(&omega, &omega_exact),
    );
    println!("ME RK4 h = {h} s: angle {ea:.2e}, omega {ew:.2e} of range");
    assert!(ea < 1e-8 && ew < 1e-8, "{ea:e}, {ew:e}");
    // ankle.alpha is der(ankle.omega)
    let alpha = get(&fmu, &mut i, "ankle.alpha");
    let dx = derivatives(&mut i, stop, x);
    assert_eq!(alpha, dx[1]);
}

/// (b) no damping, stiffness or torque: a foot hanging below the ankle swinging
/// through ±143° keeps ½Jω² + m g d cos θ to 1e-9 over 10 s, in CS at two step
/// sizes.
#[test]
fn large_swings_keep_their_energy() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let foot = Case {
        mass: 1.0,
        com_distance: -0.07,
        inertia: 0.012,
        gravity: 9.80665,
        stiffness: 0.0,
        damping: 0.0,
        angle0: 2.5,
        omega0: 0.0,
    };
    let energy = |angle: f64, omega: f64| {
        0.5 * foot.inertia * omega * omega
            + foot.mass * foot.gravity * foot.com_distance * angle.cos()
    };
    let e0 = energy(foot.angle0, foot.omega0);
    for h in [1e-3_f64, 0.05] {
        let mut i = co_simulation(&fmu, &foot, 0.0);
        let n = (10.0 / h).round() as usize;
        let mut worst: f64 = 0.0;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for step in 0..n {
            i.do_step(step as f64 * h, h).expect("step");
            let (a, w) = (
                get(&fmu, &mut i, "ankle.angle"),
                get(&fmu, &mut i, "ankle.omega"),
            );
            (lo, hi) = (lo.min(a), hi.max(a));
            worst = worst.max(((energy(a, w) - e0) / e0).abs());
        }
        println!(
            "CS h = {h} s: energy drift {worst:.2e} relative, angle in [{lo:.3}, {hi:.3}] rad"
        );
        assert!(worst < 1e-9, "h = {h}: {worst:e}");
        // large swings, through both sides
        assert!(lo < -2.4 && hi > 2.4, "[{lo}, {hi}]");
    }
}

/// θ solving m g d sin θ − k θ + τ = 0 (Newton, from τ/(k − m g d)).
fn equilibrium(case: &Case, tau: f64) -> f64 {
    let mgd = case.mass * case.gravity * case.com_distance;
    let mut theta = tau / (case.stiffness - mgd);
    for _ in 0..50 {
        let f = mgd * theta.sin() - case.stiffness * theta + tau;
        let df = mgd * theta.cos() - case.stiffness;
        theta -= f / df;
    }
    theta
}

/// (c) the standing body (the FMU's defaults) on an ankle 1.5 times as stiff
/// as m g d, with damping, settles under a held torque where the gravity,
/// spring and torque balance.
#[test]
fn settles_at_the_static_equilibrium() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let mut i = fmu.instantiate("defaults", true).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    let standing = Case {
        mass: get(&fmu, &mut i, "segment.mass"),
        com_distance: get(&fmu, &mut i, "segment.comDistance"),
        inertia: get(&fmu, &mut i, "segment.inertia"),
        gravity: get(&fmu, &mut i, "gravity"),
        stiffness: 0.0,
        damping: 0.0,
        angle0: 0.0,
        omega0: 0.0,
    };
    assert_eq!(
        (standing.mass, standing.com_distance, standing.inertia),
        (68.0, 0.9, 61.2)
    );
    let case = Case {
        stiffness: 1.5 * standing.mass * standing.gravity * standing.com_distance,
        damping: 200.0,
        angle0: -0.05,
        ..standing
    };
    let tau = 120.0;
    let mut i = co_simulation(&fmu, &case, tau);
    let h = 0.05;
    for step in 0..(40.0 / h) as usize {
        i.do_step(step as f64 * h, h).expect("step");
    }
    let expected = equilibrium(&case, tau);
    let (angle, omega, alpha) = (
        get(&fmu, &mut i, "ankle.angle"),
        get(&fmu, &mut i, "ankle.omega"),
        get(&fmu, &mut i, "ankle.alpha"),
    );
    println!("equilibrium {expected:.12} rad, reached {angle:.12} rad");
    // beyond the small-angle τ/(k − m g d), and met to 1e-10 rad
    assert!((expected - tau / (case.stiffness - 600.0)).abs() > 1e-3);
    assert!((angle - expected).abs() < 1e-10, "{angle} vs {expected}");
    assert!(omega.abs() < 1e-9 && alpha.abs() < 1e-9, "{omega}, {alpha}");
}

/// fmi2ExitInitializationMode refuses a segment that cannot be, naming the parameter.
#[test]
fn invalid_parameters_are_refused_by_name() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    for (name, value, expected) in [
        ("segment.inertia", 0.0, "segment.inertia"),
        ("segment.inertia", 40.0, "parallel-axis"),
        ("segment.comDistance", 2.0, "segment.inertia"),
    ] {
        let mut i = fmu.instantiate("bad", true).expect("instantiate");
        i.setup_experiment(None, 0.0, None).expect("setup");
        i.enter_initialization_mode().expect("enter init");
        set(&fmu, &mut i, name, value);
        assert!(i.exit_initialization_mode().is_err(), "{name} = {value}");
        let messages: Vec<String> = i.messages().into_iter().map(|m| m.message).collect();
        assert!(
            messages.iter().any(|m| m.contains(expected)),
            "{name} = {value}: {messages:?}"
        );
    }
    // the table's ranges: a negative damping is refused when set
    let mut i = fmu.instantiate("negative", true).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    assert!(i.set_real(&[vr(&fmu, "joint.damping")], &[-1.0]).is_err());
}

/// An FMU state taken mid-swing, serialized and restored into another instance,
/// continues exactly as the original does (the integrator's step hint included).
#[test]
fn a_restored_fmu_state_continues_exactly() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let torque = vr(&fmu, "ankle.torque");
    let mut a = co_simulation(&fmu, &OSCILLATOR, 3.0);
    let h = 0.01;
    for k in 0..37 {
        a.do_step(f64::from(k) * h, h).expect("step");
    }
    a.set_real_input_derivatives(&[torque], &[1], &[-0.5])
        .expect("input derivative");
    let state = a.get_fmu_state().expect("get state");
    let bytes = a.serialize_fmu_state(&state).expect("serialize");
    a.free_fmu_state(state).expect("free");
    let mut b = co_simulation(&fmu, &OSCILLATOR, 0.0);
    let restored = b.deserialize_fmu_state(&bytes).expect("deserialize");
    b.set_fmu_state(&restored).expect("set state");
    b.free_fmu_state(restored).expect("free");
    for k in 37..100 {
        let t = f64::from(k) * h;
        a.do_step(t, h).expect("step a");
        b.do_step(t, h).expect("step b");
        for name in ["ankle.angle", "ankle.omega", "ankle.torque"] {
            assert_eq!(
                get(&fmu, &mut a, name),
                get(&fmu, &mut b, name),
                "{name} at {t}"
            );
        }
    }
}
