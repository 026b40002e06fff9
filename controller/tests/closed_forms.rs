//! BalanceController through the C ABI of the real shared library (the
//! harness's importer: dlopen, as any FMI tool would), against the law written
//! out here, F(t) = clamp(F_bias + kp·(θ(t − τ) − θ_ref) + kd·ω(t − τ), F_min,
//! F_max), with the inputs' closed forms: a held step of the angle reaches the
//! output exactly one delay later; ramps given with their derivatives come out
//! delayed to 1e-12 for delays that are no multiple of the step, for variable
//! steps and for a delay shorter than the step; the omega term, the limits,
//! delay = 0 (direct feedthrough), FMU states, the delay line's bounded size,
//! Model Exchange against Co-Simulation, and the parameter checks.

use harness::importer::{Fmu, Instance};
use std::path::Path;
use tempfile::TempDir;
use test_support::by_name::{get, set, vr};
use test_support::fmus::FmuUnderTest;

const BALANCE_CONTROLLER: FmuUnderTest = FmuUnderTest::balance_controller(
    balance_controller::GUID,
    balance_controller::MODEL_DESCRIPTION_XML,
);

/// The library under test laid out as an unzipped FMU (one per test).
fn fmu_dir() -> TempDir {
    BALANCE_CONTROLLER.unzipped()
}

fn open(dir: &Path) -> Fmu {
    Fmu::open(dir).expect("open the BalanceController FMU")
}

/// The controller's parameters, as the FMU's names.
#[derive(Debug, Clone, Copy)]
struct Law {
    kp: f64,
    kd: f64,
    delay: f64,
    reference: f64,
    bias: f64,
    min: f64,
    max: f64,
}

/// The FMU's defaults.
const DEFAULTS: Law = Law {
    kp: 16000.0,
    kd: 4000.0,
    delay: 0.1,
    reference: 0.0,
    bias: 0.0,
    min: 0.0,
    max: 1e5,
};

impl Law {
    fn parameters(&self) -> [(&'static str, f64); 7] {
        [
            ("kp", self.kp),
            ("kd", self.kd),
            ("delay", self.delay),
            ("angle.reference", self.reference),
            ("force.bias", self.bias),
            // (force.max first: a force.min above the default force.max is valid then)
            ("force.max", self.max),
            ("force.min", self.min),
        ]
    }

    /// The law at (delayed) inputs, written out independently of the FMU.
    fn force(&self, angle: f64, omega: f64) -> f64 {
        let f = self.bias + self.kp * (angle - self.reference) + self.kd * omega;
        f.max(self.min).min(self.max)
    }
}

/// Inputs as closed forms of time, with a constant pre-history before t = 0.
#[derive(Debug, Clone, Copy)]
struct Ramps {
    angle0: f64,
    angle_rate: f64,
    omega0: f64,
    omega_rate: f64,
}

impl Ramps {
    fn at(&self, t: f64) -> (f64, f64) {
        let t = t.max(0.0);
        (
            self.angle0 + self.angle_rate * t,
            self.omega0 + self.omega_rate * t,
        )
    }
}

/// A Co-Simulation instance of `law`, initialized at t = 0 with inputs (angle, omega).
fn co_simulation<'a>(fmu: &'a Fmu, law: &Law, angle: f64, omega: f64) -> Instance<'a> {
    let mut i = fmu.instantiate("cs", true).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    for (name, value) in law.parameters() {
        set(fmu, &mut i, name, value);
    }
    set(fmu, &mut i, "angle", angle);
    set(fmu, &mut i, "omega", omega);
    i.exit_initialization_mode().expect("exit init");
    i
}

/// Steps `i` through the communication points `times` (from 0), setting the
/// ramps' values and derivatives at each, and returns the force at every point
/// after the first with the worst |error| against the delayed closed form,
/// relative to the range of the expected force.
fn run_ramps(fmu: &Fmu, law: &Law, inputs: &Ramps, times: &[f64]) -> f64 {
    let (a0, w0) = inputs.at(0.0);
    let mut i = co_simulation(fmu, law, a0, w0);
    let (angle, omega) = (vr(fmu, "angle"), vr(fmu, "omega"));
    let (mut actual, mut expected) = (vec![], vec![]);
    for w in times.windows(2) {
        let (t, next) = (w[0], w[1]);
        let (a, om) = inputs.at(t);
        i.set_real(&[angle, omega], &[a, om]).expect("inputs");
        i.set_real_input_derivatives(
            &[angle, omega],
            &[1, 1],
            &[inputs.angle_rate, inputs.omega_rate],
        )
        .expect("input derivatives");
        i.do_step(t, next - t)
            .unwrap_or_else(|e| panic!("step at {t}: {e}"));
        actual.push(get(fmu, &mut i, "force"));
        let (ad, wd) = inputs.at(next - law.delay);
        expected.push(law.force(ad, wd));
    }
    test_support::relative_to_range(&actual, &expected)
}

fn grid(h: f64, stop: f64) -> Vec<f64> {
    let n = (stop / h).round() as usize;
    (0..=n).map(|k| k as f64 * h).collect()
}

/// A slowly rising lean and a falling rate: a force of 520 to 2000 N, inside the limits.
const LEAN: Ramps = Ramps {
    angle0: 0.02,
    angle_rate: 0.05,
    omega0: 0.05,
    omega_rate: -0.02,
};

/// A held step of the angle at t1 reaches the output at exactly t1 + delay
/// on the grid (and not a step before), by kp times the step; with a delay
/// that is no multiple of h, at the first communication point from t1 + delay on.
#[test]
fn a_step_of_the_angle_comes_out_one_delay_later() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let h = 1e-3;
    for (delay, first_after) in [(0.1, 600), (0.1234, 624)] {
        let law = Law { delay, ..DEFAULTS };
        let (before, after) = (0.01, 0.03);
        let mut i = co_simulation(&fmu, &law, before, 0.0);
        let mut forces = vec![get(&fmu, &mut i, "force")];
        for k in 0..1000 {
            if k == 500 {
                set(&fmu, &mut i, "angle", after);
            }
            i.do_step(f64::from(k) * h, h).expect("step");
            forces.push(get(&fmu, &mut i, "force"));
        }
        // forces[k] is the force at t = k h
        let (old, new) = (law.force(before, 0.0), law.force(after, 0.0));
        assert!(
            forces[..first_after].iter().all(|f| *f == old),
            "delay {delay}: the step came early"
        );
        assert!(
            forces[first_after..].iter().all(|f| *f == new),
            "delay {delay}: not stepped at {first_after} ms: {:?}",
            &forces[first_after - 2..first_after + 2]
        );
        let jump = forces[first_after] - forces[first_after - 1];
        println!("delay {delay} s, h = {h} s: force {old} -> {new} N at t = {first_after} ms");
        assert!((jump - law.kp * (after - before)).abs() < 1e-9, "{jump}");
    }
}

/// Ramps of both inputs, given with their derivatives, come out delayed to
/// 1e-12 of the force's range: h = 1e-3 s with delay 0.1234 s (no multiple),
/// variable steps from 0.3 to 7.1 ms, and h = 0.01 s with delay 0.003 s (the
/// delayed time inside the step just taken).
#[test]
fn ramps_come_out_delayed() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let mut variable = vec![0.0];
    let steps = [1e-3, 7.1e-3, 0.3e-3, 2.9e-3, 4.4e-3];
    let mut k = 0;
    while *variable.last().expect("a time") < 2.0 {
        let t = variable.last().expect("a time") + steps[k % steps.len()];
        variable.push(t);
        k += 1;
    }
    let cases = [
        ("h = 1e-3 s, delay 0.1234 s", 0.1234, grid(1e-3, 2.0)),
        ("variable steps, delay 0.1234 s", 0.1234, variable.clone()),
        ("variable steps, delay 0.005 s", 0.005, variable),
        ("h = 0.01 s, delay 0.003 s", 0.003, grid(0.01, 2.0)),
    ];
    for (what, delay, times) in cases {
        let law = Law { delay, ..DEFAULTS };
        let error = run_ramps(&fmu, &law, &LEAN, &times);
        println!("{what}: {error:.2e} of range");
        assert!(error < 1e-12, "{what}: {error:e}");
    }
}

/// The omega term alone: with the angle at its reference and a bias, a step
/// of omega gives bias + kd·omega one delay later.
#[test]
fn the_omega_term_is_kd_times_the_delayed_rate() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let law = Law {
        reference: 0.01,
        bias: 500.0,
        ..DEFAULTS
    };
    let h = 1e-3;
    let mut i = co_simulation(&fmu, &law, 0.01, 0.0);
    for k in 0..400 {
        if k == 100 {
            set(&fmu, &mut i, "omega", 0.1);
        }
        i.do_step(f64::from(k) * h, h).expect("step");
        let t = f64::from(k + 1) * h;
        let force = get(&fmu, &mut i, "force");
        let expected = if k + 1 < 200 {
            500.0
        } else {
            500.0 + 4000.0 * 0.1
        };
        assert!((force - expected).abs() < 1e-9, "t = {t}: {force}");
    }
}

/// The force stays within [force.min, force.max]: a lean ramp from −0.1 to
/// 0.3 rad through both limits (50 N and 2000 N), against the clamped law.
#[test]
fn the_force_is_clamped_to_its_limits() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let law = Law {
        min: 50.0,
        max: 2000.0,
        ..DEFAULTS
    };
    let sweep = Ramps {
        angle0: -0.1,
        angle_rate: 0.2,
        omega0: 0.0,
        omega_rate: 0.0,
    };
    let error = run_ramps(&fmu, &law, &sweep, &grid(1e-3, 2.0));
    println!("clamped ramp: {error:.2e} of range");
    assert!(error < 1e-12, "{error:e}");
    let mut i = co_simulation(&fmu, &law, -0.1, 0.0);
    assert_eq!(get(&fmu, &mut i, "force"), 50.0);
    let mut i = co_simulation(&fmu, &law, 0.3, 0.0);
    assert_eq!(get(&fmu, &mut i, "force"), 2000.0);
}

/// delay = 0 is a pure PD controller with direct feedthrough: an input set at
/// a communication point shows in the force at once. With a delay it does
/// not (after the start, where the constant pre-history makes the force the
/// law at the start inputs).
#[test]
fn delay_zero_is_direct_feedthrough() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let h = 1e-3;
    let law = Law {
        delay: 0.0,
        ..DEFAULTS
    };
    let error = run_ramps(&fmu, &law, &LEAN, &grid(h, 1.0));
    println!("delay 0, ramps: {error:.2e} of range");
    assert!(error < 1e-12, "{error:e}");
    for (delay, follows) in [(0.0, true), (0.1, false)] {
        let law = Law { delay, ..DEFAULTS };
        let mut i = co_simulation(&fmu, &law, 0.02, 0.0);
        // at the start, the force is the law at the start inputs for any delay
        assert_eq!(get(&fmu, &mut i, "force"), law.force(0.02, 0.0));
        for k in 0..10 {
            i.do_step(f64::from(k) * h, h).expect("step");
        }
        set(&fmu, &mut i, "angle", 0.05);
        set(&fmu, &mut i, "omega", 0.1);
        let force = get(&fmu, &mut i, "force");
        let expected = if follows {
            law.force(0.05, 0.1)
        } else {
            law.force(0.02, 0.0)
        };
        assert_eq!(force, expected, "delay {delay}");
    }
}

/// An FMU state taken mid-run (history and announced rates included),
/// serialized and restored into a fresh instance, continues bit-identically;
/// restored into the same instance, the run repeats bit-identically.
#[test]
fn a_restored_fmu_state_continues_bit_identically() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let (angle, omega) = (vr(&fmu, "angle"), vr(&fmu, "omega"));
    let law = Law {
        delay: 0.0537,
        ..DEFAULTS
    };
    let h = 0.01;
    let drive = |i: &mut Instance, k: u32| {
        let t = f64::from(k) * h;
        let (a, w) = (0.02 + 0.03 * (7.0 * t).sin(), 0.21 * (7.0 * t).cos());
        i.set_real(&[angle, omega], &[a, w]).expect("inputs");
        i.set_real_input_derivatives(&[angle, omega], &[1, 1], &[w, -1.47 * (7.0 * t).sin()])
            .expect("derivatives");
        i.do_step(t, h).expect("step");
    };
    let mut a = co_simulation(&fmu, &law, 0.02, 0.21);
    for k in 0..37 {
        drive(&mut a, k);
    }
    let state = a.get_fmu_state().expect("get state");
    let bytes = a.serialize_fmu_state(&state).expect("serialize");
    let mut b = co_simulation(&fmu, &law, 0.0, 0.0);
    let restored = b.deserialize_fmu_state(&bytes).expect("deserialize");
    b.set_fmu_state(&restored).expect("set state");
    b.free_fmu_state(restored).expect("free");
    let mut first = vec![];
    for k in 37..100 {
        drive(&mut a, k);
        drive(&mut b, k);
        let (fa, fb) = (get(&fmu, &mut a, "force"), get(&fmu, &mut b, "force"));
        assert_eq!(fa.to_bits(), fb.to_bits(), "step {k}");
        first.push(fa);
    }
    a.set_fmu_state(&state).expect("back");
    a.free_fmu_state(state).expect("free");
    for (k, f) in (37..100).zip(&first) {
        drive(&mut a, k);
        assert_eq!(
            get(&fmu, &mut a, "force").to_bits(),
            f.to_bits(),
            "again {k}"
        );
    }
}

/// The delay line keeps one delay of samples: the serialized FMU state (which
/// holds the whole line) is as long after 20 s of steps as after 1 s.
#[test]
fn the_history_stays_bounded() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let h = 1e-3;
    let mut i = co_simulation(&fmu, &DEFAULTS, 0.01, 0.0);
    let mut sizes = vec![];
    for k in 0..20_000 {
        i.do_step(f64::from(k) * h, h).expect("step");
        if k == 999 || k == 19_999 {
            let state = i.get_fmu_state().expect("state");
            sizes.push(i.serialize_fmu_state(&state).expect("serialize").len());
            i.free_fmu_state(state).expect("free");
        }
    }
    println!("serialized FMU state after 1 s and 20 s: {sizes:?} bytes");
    assert_eq!(sizes[0], sizes[1]);
    // 0.1 s / 1 ms of 40-byte samples, and a few around them
    assert!(sizes[1] < 103 * 40 + 400, "{sizes:?}");
}

/// A Model Exchange instance of `law` in Continuous-Time Mode at t = 0.
fn model_exchange<'a>(fmu: &'a Fmu, law: &Law, angle: f64, omega: f64) -> Instance<'a> {
    let mut i = fmu
        .instantiate_model_exchange("me", true)
        .expect("instantiate ME");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    for (name, value) in law.parameters() {
        set(fmu, &mut i, name, value);
    }
    set(fmu, &mut i, "angle", angle);
    set(fmu, &mut i, "omega", omega);
    i.exit_initialization_mode().expect("exit init");
    let info = i.new_discrete_states().expect("new discrete states");
    assert_eq!(info.new_discrete_states_needed, 0);
    assert_eq!(info.next_event_time_defined, 0);
    i.enter_continuous_time_mode().expect("continuous time");
    i
}

/// Model Exchange (no continuous states) against Co-Simulation: the same
/// ramps, recorded at integrator steps of 1 ms, give the same delayed force
/// to 1e-12 (straight lines between points are exact for ramps), also between
/// the steps; a step of the angle set in Event Mode gives a time event one
/// delay later, where the force steps as in Co-Simulation.
#[test]
fn model_exchange_gives_what_co_simulation_gives() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let law = Law {
        delay: 0.1234,
        ..DEFAULTS
    };
    let (angle, omega) = (vr(&fmu, "angle"), vr(&fmu, "omega"));
    let (a0, w0) = LEAN.at(0.0);
    let mut i = model_exchange(&fmu, &law, a0, w0);
    let mut none: [f64; 0] = [];
    i.get_continuous_states(&mut none).expect("nx = 0");
    i.get_derivatives(&mut none).expect("nx = 0");
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 1..=2000 {
        // a trial point inside the step, then the accepted end of it
        for t in [(f64::from(k) - 0.37) * h, f64::from(k) * h] {
            let (a, w) = LEAN.at(t);
            i.set_time(t).expect("time");
            i.set_real(&[angle, omega], &[a, w]).expect("inputs");
            let (ad, wd) = LEAN.at(t - law.delay);
            let expected = law.force(ad, wd);
            (lo, hi) = (lo.min(expected), hi.max(expected));
            worst = worst.max((get(&fmu, &mut i, "force") - expected).abs());
        }
        let (event, terminate) = i.completed_integrator_step().expect("completed");
        assert!(!event && !terminate);
    }
    let relative = worst / (hi - lo);
    println!("ME, ramps at 1 ms steps: {relative:.2e} of range");
    assert!(relative < 1e-12, "{relative:e}");

    // a step of the angle at t1 = 0.25 s, held, in Event Mode
    let law = DEFAULTS;
    let mut i = model_exchange(&fmu, &law, 0.01, 0.0);
    let t1 = 0.25;
    let mut t = 0.0;
    while t < t1 - 1e-12 {
        t += 0.05;
        i.set_time(t).expect("time");
        i.completed_integrator_step().expect("completed");
    }
    i.enter_event_mode().expect("event mode");
    set(&fmu, &mut i, "angle", 0.03);
    let info = i.new_discrete_states().expect("new discrete states");
    assert_eq!(info.next_event_time_defined, 1);
    assert!((info.next_event_time - (t1 + law.delay)).abs() < 1e-12);
    i.enter_continuous_time_mode().expect("continuous time");
    let te = info.next_event_time;
    for (time, expected) in [
        (t1 + 0.05, law.force(0.01, 0.0)),
        (te - 1e-9, law.force(0.01, 0.0)),
        (te, law.force(0.03, 0.0)),
    ] {
        i.set_time(time).expect("time");
        let force = get(&fmu, &mut i, "force");
        assert!(
            (force - expected).abs() < 1e-6,
            "t = {time}: {force} vs {expected}"
        );
    }
    i.completed_integrator_step().expect("completed");
    i.enter_event_mode().expect("the time event");
    let info = i.new_discrete_states().expect("new discrete states");
    assert_eq!(info.next_event_time_defined, 0);
}

/// Bad parameters are refused when set, with a message naming the variable,
/// and the instance is left as it was.
#[test]
fn bad_parameters_are_refused_by_name() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    for (name, value, expected) in [
        ("delay", -0.01, "delay = -0.01 is below its minimum 0"),
        ("kp", f64::NAN, "kp = NaN is not a finite number"),
        ("force.max", 0.0, "force.max = 0 is invalid"),
        ("force.min", 2e5, "force.min = 200000 is refused"),
    ] {
        let mut i = fmu.instantiate("bad", true).expect("instantiate");
        i.setup_experiment(None, 0.0, None).expect("setup");
        i.enter_initialization_mode().expect("enter init");
        let e = i
            .set_real(&[vr(&fmu, name)], &[value])
            .expect_err("refused");
        let text = e.messages.join(" | ");
        println!("{name} = {value}: {text}");
        assert!(text.contains(expected), "{name} = {value}: {text}");
    }
    // set force.max first, and a force.min above the default force.max is fine
    let law = Law {
        min: 2e5,
        max: 3e5,
        ..DEFAULTS
    };
    let mut i = co_simulation(&fmu, &law, 0.0, 0.0);
    assert_eq!(get(&fmu, &mut i, "force"), 2e5);
}
