//! Model Exchange through the C ABI of the real shared library: the closed forms
//! of docs/model.md §4 integrated by a solver written here (classical Runge–Kutta on
//! `fmi2SetTime`/`fmi2SetContinuousStates`/`fmi2GetDerivatives`), the event
//! indicator against the quantities it is documented to be, the outputs of a
//! state against Co-Simulation's, the ME state machine, and FMU states in ME.

mod common;
use common::*;
use harness::importer::{ErrorStatus, FmiError, Fmu, Instance};

/// (preset, b [N.s/m], k1 [N/m], k2 [N/m]) — the thesis' values in SI.
const CASES: [(&str, f64, f64, f64); 3] = [
    ("custom", 13_500.0, 188_000.0, 90_000.0),
    ("V3_left_dorsiflexion", 7_000.0, 54_600.0, 14_190.0),
    ("V4_left_plantarflexion", 754.0, 79_390.0, 62_500.0),
];

/// Classical RK4 step h; with h = 2e-5 s and the fastest time constant here
/// (b/(k1 + k2) = 5.3 ms) its global error is far below the 1e-8 tolerance.
const H: f64 = 2e-5;
const TOLERANCE: f64 = 1e-8;

fn item(name: &str) -> i32 {
    if name == "custom" {
        1
    } else {
        preset_item(name)
    }
}

/// A Model Exchange instance in initialization mode, experiment from t = 0.
fn me_initializing<'a>(fmu: &'a Fmu, name: &str) -> Instance<'a> {
    let mut i = fmu
        .instantiate_model_exchange(name, true)
        .expect("instantiate ME");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    i
}

/// Leaves initialization, runs the event iteration and enters continuous time,
/// as a master does.
fn start(i: &mut Instance) {
    i.exit_initialization_mode().expect("exit init");
    loop {
        let info = i.new_discrete_states().expect("new discrete states");
        assert_eq!(info.terminate_simulation, 0);
        if info.new_discrete_states_needed == 0 {
            break;
        }
    }
    i.enter_continuous_time_mode().expect("continuous time");
}

/// The states (x2, a).
type X = [f64; 2];

fn derivative(i: &mut Instance, t: f64, x: X) -> X {
    i.set_time(t).expect("set time");
    i.set_continuous_states(&x).expect("set x");
    let mut dx = [0.0; 2];
    i.get_derivatives(&mut dx).expect("derivatives");
    dx
}

/// x + h·k.
fn axpy(x: X, h: f64, k: X) -> X {
    [x[0] + h * k[0], x[1] + h * k[1]]
}

/// Integrates from 0 to `stop` with RK4 and samples `output` 200 times.
fn integrate(fmu: &Fmu, i: &mut Instance, output: &str, stop: f64) -> (Vec<f64>, Vec<f64>) {
    let mut x = [0.0; 2];
    i.get_continuous_states(&mut x).expect("x");
    let steps = (stop / H).round() as usize;
    let sample = steps / 200;
    let (mut ts, mut ys) = (Vec::new(), Vec::new());
    for n in 0..=steps {
        let t = n as f64 * H;
        if n % sample == 0 {
            i.set_time(t).unwrap();
            i.set_continuous_states(&x).unwrap();
            ts.push(t);
            ys.push(get(fmu, i, output));
        }
        if n == steps {
            break;
        }
        let k1 = derivative(i, t, x);
        let k2 = derivative(i, t + H / 2.0, axpy(x, H / 2.0, k1));
        let k3 = derivative(i, t + H / 2.0, axpy(x, H / 2.0, k2));
        let k4 = derivative(i, t + H, axpy(x, H, k3));
        for j in 0..2 {
            x[j] += H / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        let (event, terminate) = i.completed_integrator_step().expect("completed step");
        assert!(!event && !terminate);
    }
    (ts, ys)
}

#[test]
fn isometric_step_eqn_4_22() {
    let fmu = open();
    let f0 = 250.0;
    for (preset, b, k1, k2) in CASES {
        let mut i = me_initializing(&fmu, "isometric");
        set_int(&fmu, &mut i, "drive", 2);
        set_int(&fmu, &mut i, "preset", item(preset));
        set(&fmu, &mut i, "muscle.activeForce", f0);
        start(&mut i);
        let (t, force) = integrate(&fmu, &mut i, "tendon.force", 0.5);
        let expected: Vec<f64> = t
            .iter()
            .map(|t| f0 * k1 / (k1 + k2) * (1.0 - (-(k1 + k2) * t / b).exp()))
            .collect();
        let e = max_relative_error(&force, &expected);
        assert!(e <= TOLERANCE, "{preset}: error {e:e}");
    }
}

#[test]
fn passive_creep_eqn_4_29() {
    let fmu = open();
    for (preset, b, k1, k2) in CASES {
        let mut i = me_initializing(&fmu, "creep");
        set_int(&fmu, &mut i, "preset", item(preset));
        set(&fmu, &mut i, "tendon.forceIn", 1.0);
        start(&mut i);
        let (t, x1) = integrate(&fmu, &mut i, "mtu.displacement", 0.5);
        let expected: Vec<f64> = t
            .iter()
            .map(|t| (k1 + k2 - k1 * (-k2 * t / b).exp()) / (k1 * k2))
            .collect();
        let e = max_relative_error(&x1, &expected);
        assert!(e <= TOLERANCE, "{preset}: error {e:e}");
    }
}

#[test]
fn force_driven_x2_for_every_alpha_eqn_5_2() {
    let fmu = open();
    let (f_at, f_ce) = (800.0, 300.0);
    for (preset, b, k1, k2) in CASES {
        for alpha in 1..=3 {
            let mut i = me_initializing(&fmu, "force");
            set_int(&fmu, &mut i, "preset", item(preset));
            set_int(&fmu, &mut i, "tendon.alpha", alpha);
            set(&fmu, &mut i, "tendon.forceIn", f_at);
            set(&fmu, &mut i, "muscle.activeForce", f_ce);
            start(&mut i);
            let (t, x1) = integrate(&fmu, &mut i, "mtu.displacement", 0.5);
            // x1 = x2 + δref·(F/(k1·δref))^(1/α)
            let delta = 1e-3 * (f_at / (k1 * 1e-3)).powf(1.0 / f64::from(alpha));
            let expected: Vec<f64> = t
                .iter()
                .map(|t| (f_at - f_ce) * (1.0 - (-k2 * t / b).exp()) / k2 + delta)
                .collect();
            let e = max_relative_error(&x1, &expected);
            assert!(e <= TOLERANCE, "{preset}, alpha {alpha}: error {e:e}");
        }
    }
}

#[test]
fn the_event_indicator_is_the_tension_the_drive_asks_of_the_tendon() {
    let fmu = open();
    let mut z = [0.0];
    // force drive: tendon.forceIn itself, both signs
    let mut i = me_initializing(&fmu, "force");
    start(&mut i);
    for f in [350.0, -20.0, 0.0, 1e-9] {
        set(&fmu, &mut i, "tendon.forceIn", f);
        i.get_event_indicators(&mut z).unwrap();
        assert_eq!(z[0], f);
    }
    // length drive: k1·(x1 − x2), negative when slack
    let mut i = me_initializing(&fmu, "length");
    set_int(&fmu, &mut i, "drive", 2);
    set_int(&fmu, &mut i, "tendon.alpha", 3);
    start(&mut i);
    let k1 = get(&fmu, &mut i, "tendon.k1");
    for (x1, x2) in [(0.004, 0.001), (0.001, 0.003)] {
        set(&fmu, &mut i, "mtu.lengthChange", x1);
        i.set_continuous_states(&[x2, 0.0]).unwrap();
        i.get_event_indicators(&mut z).unwrap();
        assert!((z[0] - k1 * (x1 - x2)).abs() <= 1e-12 * k1 * 0.004, "{z:?}");
        // slack: no force, and the muscle relaxes by k2 alone
        if x1 < x2 {
            assert_eq!(get(&fmu, &mut i, "tendon.force"), 0.0);
        }
    }
    // inverse dynamics: −M/r, from the FMU's own outputs, through push-off and swing
    let mut i = me_initializing(&fmu, "id");
    set_int(&fmu, &mut i, "drive", 3);
    start(&mut i);
    for (fy, cop_x) in [(800.0, 0.12), (800.0, -0.05), (0.0, 0.0)] {
        set(&fmu, &mut i, "grf.y", fy);
        set(&fmu, &mut i, "cop.x", cop_x);
        set(&fmu, &mut i, "cop.y", -0.07);
        i.get_event_indicators(&mut z).unwrap();
        let m = get(&fmu, &mut i, "ankle.moment");
        let r = get(&fmu, &mut i, "tendon.leverArm");
        assert!(
            (z[0] + m / r).abs() <= 1e-9 * (1.0 + z[0].abs()),
            "{z:?} vs {}",
            -m / r
        );
        assert_eq!(get(&fmu, &mut i, "tendon.force"), z[0].max(0.0));
    }
}

#[test]
fn a_state_gives_the_same_outputs_in_both_interfaces() {
    // Co-Simulation steps a ramp of the inverse dynamics; Model Exchange, given the
    // same x2 and the inputs at the end of the step, must report the same outputs.
    let fmu = open();
    let inputs = [
        "grf.x",
        "grf.y",
        "cop.x",
        "cop.y",
        "foot.angle",
        "foot.alpha",
    ];
    let start_values = [40.0, 600.0, 0.02, -0.07, -0.2, 3.0];
    let rates = [300.0, 2000.0, 0.9, 0.0, 2.0, -10.0];
    let vrs: Vec<u32> = inputs.iter().map(|n| vr(&fmu, n)).collect();
    let mut cs = initializing(&fmu, "cs");
    set_int(&fmu, &mut cs, "drive", 3);
    cs.set_real(&vrs, &start_values).unwrap();
    cs.exit_initialization_mode().unwrap();
    cs.set_real_input_derivatives(&vrs, &[1; 6], &rates)
        .unwrap();
    cs.do_step(0.0, 0.05).unwrap();
    let x2 = get(&fmu, &mut cs, "muscle.elongation");
    assert!(x2 > 0.0);

    let mut me = me_initializing(&fmu, "me");
    set_int(&fmu, &mut me, "drive", 3);
    start(&mut me);
    me.set_time(0.05).unwrap();
    let end: Vec<f64> = start_values
        .iter()
        .zip(rates)
        .map(|(u, r)| u + r * 0.05)
        .collect();
    me.set_real(&vrs, &end).unwrap();
    let a = get(&fmu, &mut cs, "muscle.activation");
    me.set_continuous_states(&[x2, a]).unwrap();
    for output in [
        "tendon.force",
        "mtu.displacement",
        "muscle.velocity",
        "tendon.strain",
        "ankle.moment",
        "ankle.contactForce.x",
        "ankle.contactForce.y",
    ] {
        let (a, b) = (get(&fmu, &mut cs, output), get(&fmu, &mut me, output));
        assert!(
            (a - b).abs() <= 1e-9 * (1.0 + a.abs()),
            "{output}: CS {a}, ME {b}"
        );
    }
    let mut dx = [0.0; 2];
    me.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx[0], get(&fmu, &mut me, "muscle.velocity"));
    assert_eq!(dx[1], get(&fmu, &mut me, "muscle.activationRate"));
}

/// `r` failed with fmi2Error and a message of `function` that says `says`.
fn refused<T: std::fmt::Debug>(r: Result<T, FmiError>, function: &str, says: &str) {
    let e = r.expect_err(function);
    let text = e.messages.join(" | ");
    assert_eq!(e.status, ErrorStatus::Error, "{function}: {text}");
    assert!(
        text.contains(&format!("{function}: ")) && text.contains(says),
        "{function}: {text}"
    );
}

#[test]
fn the_model_exchange_state_machine_is_enforced() {
    let fmu = open();
    // a Co-Simulation function on a Model Exchange instance, and the reverse
    let mut i = me_initializing(&fmu, "me");
    start(&mut i);
    refused(
        i.do_step(0.0, 0.1),
        "fmi2DoStep",
        "illegal call sequence: it is a function of Co-Simulation, and this instance was instantiated for Model Exchange",
    );
    let mut c = initializing(&fmu, "cs");
    c.exit_initialization_mode().unwrap();
    refused(
        c.set_time(0.1),
        "fmi2SetTime",
        "it is a function of Model Exchange",
    );
    // states: continuous states only in continuous time, the event iteration only in event mode
    let mut i = me_initializing(&fmu, "modes");
    refused(
        i.set_continuous_states(&[0.0, 0.0]),
        "fmi2SetContinuousStates",
        "not allowed in state InitializationMode",
    );
    let mut i = me_initializing(&fmu, "modes");
    start(&mut i);
    refused(
        i.new_discrete_states(),
        "fmi2NewDiscreteStates",
        "not allowed in state ContinuousTimeMode",
    );
    let mut i = me_initializing(&fmu, "modes");
    i.exit_initialization_mode().unwrap();
    refused(
        i.set_continuous_states(&[0.0, 0.0]),
        "fmi2SetContinuousStates",
        "not allowed in state EventMode",
    );
    // Integer parameters cannot change while integrating; Reals inputs can
    let mut i = me_initializing(&fmu, "modes");
    start(&mut i);
    set(&fmu, &mut i, "tendon.forceIn", 10.0);
    refused(
        i.set_integer(&[vr(&fmu, "drive")], &[2]),
        "fmi2SetInteger",
        "not allowed in state ContinuousTimeMode",
    );
    // sizes must be the table's: two states, one event indicator
    let mut i = me_initializing(&fmu, "sizes");
    start(&mut i);
    refused(
        i.get_derivatives(&mut [0.0]),
        "fmi2GetDerivatives",
        "n = 1, but the FMU has 2",
    );
    let mut i = me_initializing(&fmu, "sizes");
    start(&mut i);
    refused(
        i.get_event_indicators(&mut []),
        "fmi2GetEventIndicators",
        "n = 0, but the FMU has 1",
    );
    // NULL arrays through the raw functions
    let mut i = me_initializing(&fmu, "null");
    start(&mut i);
    let f = fmu.model_exchange_functions().expect("ME functions");
    let status = unsafe { (f.fmi2GetDerivatives)(i.component(), std::ptr::null_mut(), 2) };
    assert_eq!(status, harness::importer::raw::FMI2_ERROR);
    let text = i
        .take_messages()
        .iter()
        .map(|m| m.message.clone())
        .collect::<Vec<_>>()
        .join(" | ");
    assert!(text.contains("derivatives[] is NULL"), "{text}");
    // terminated: no more derivatives setting, but reading is allowed
    let mut i = me_initializing(&fmu, "end");
    start(&mut i);
    i.terminate().unwrap();
    i.get_derivatives(&mut [0.0; 2])
        .expect("readable after fmi2Terminate");
    refused(
        i.set_time(1.0),
        "fmi2SetTime",
        "not allowed in state Terminated",
    );
}

#[test]
fn a_non_finite_state_or_input_is_discarded_not_used() {
    let fmu = open();
    let mut i = me_initializing(&fmu, "nan");
    set(&fmu, &mut i, "tendon.forceIn", 100.0);
    // (the excitation is read with this source only: with activeForce it is refused)
    set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
    start(&mut i);
    i.set_continuous_states(&[0.002, 0.3]).unwrap();
    for (bad, name) in [
        ([f64::NAN, 0.3], "muscle.elongation = NaN"),
        ([0.002, f64::INFINITY], "muscle.activation = inf"),
    ] {
        let e = i.set_continuous_states(&bad).expect_err("non-finite state");
        assert_eq!(e.status, ErrorStatus::Discard);
        assert!(e.messages.join(" ").contains(name), "{:?}", e.messages);
        let mut x = [0.0; 2];
        i.get_continuous_states(&mut x).unwrap();
        assert_eq!(x, [0.002, 0.3], "the state stays as it was");
    }
    // a NaN input is taken with a warning; the equations refuse to run on it
    i.set_real(&[vr(&fmu, "tendon.forceIn")], &[f64::NAN])
        .expect("accepted with a warning");
    let e = i.get_derivatives(&mut [0.0; 2]).expect_err("NaN input");
    assert_eq!(e.status, ErrorStatus::Discard);
    assert!(
        e.messages.join(" ").contains("input tendon.forceIn is NaN"),
        "{:?}",
        e.messages
    );
    // and works again once the input is finite
    set(&fmu, &mut i, "tendon.forceIn", 100.0);
    i.get_derivatives(&mut [0.0; 2]).unwrap();
    // and so is a NaN excitation, by name
    i.set_real(&[vr(&fmu, "muscle.excitation")], &[f64::NAN])
        .expect("accepted with a warning");
    let e = i
        .get_derivatives(&mut [0.0; 2])
        .expect_err("NaN excitation");
    assert!(
        e.messages
            .join(" ")
            .contains("input muscle.excitation is NaN"),
        "{:?}",
        e.messages
    );
}

#[test]
fn fmu_states_work_in_model_exchange() {
    let fmu = open();
    let mut i = me_initializing(&fmu, "state");
    set(&fmu, &mut i, "tendon.forceIn", 500.0);
    start(&mut i);
    i.set_time(0.3).unwrap();
    i.set_continuous_states(&[0.0042, 0.625]).unwrap();
    let saved = i.get_fmu_state().unwrap();
    let bytes = i.serialize_fmu_state(&saved).unwrap();
    i.set_continuous_states(&[0.0, 0.0]).unwrap();
    set(&fmu, &mut i, "tendon.forceIn", 0.0);
    i.set_fmu_state(&saved).unwrap();
    let mut x = [0.0; 2];
    i.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.0042, 0.625]);
    assert_eq!(get(&fmu, &mut i, "tendon.forceIn"), 500.0);
    // restored into continuous-time mode: the solver goes on
    i.set_continuous_states(&[0.0043, 0.6]).unwrap();

    // into another ME instance, from its bytes
    let mut other = me_initializing(&fmu, "other");
    let state = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&state).unwrap();
    other.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.0042, 0.625]);
    other.set_continuous_states(&[0.0044, 0.6]).unwrap();

    // a Co-Simulation state cannot be continued by a Model Exchange instance
    let mut cs = initializing(&fmu, "cs");
    cs.exit_initialization_mode().unwrap();
    let cs_state = cs.get_fmu_state().unwrap();
    let cs_bytes = cs.serialize_fmu_state(&cs_state).unwrap();
    let mut me = me_initializing(&fmu, "me");
    let e = me
        .deserialize_fmu_state(&cs_bytes)
        .expect_err("CS state in ME");
    assert!(
        e.messages
            .join(" ")
            .contains("it holds no state a Model Exchange instance can continue from"),
        "{:?}",
        e.messages
    );
}

#[test]
fn nominals_come_from_the_table() {
    let fmu = open();
    let mut i = fmu.instantiate_model_exchange("nominal", false).unwrap();
    let mut n = [0.0; 2];
    i.get_nominals_of_continuous_states(&mut n).unwrap();
    let xml = fmu.description();
    for (name, nominal) in ["muscle.elongation", "muscle.activation"].iter().zip(n) {
        let state = xml
            .model_variables
            .variables
            .iter()
            .find(|v| v.name == *name)
            .unwrap();
        match &state.kind {
            model_description::VariableKind::Real(r) => assert_eq!(r.nominal, Some(nominal)),
            other => panic!("{other:?}"),
        }
    }
    assert_eq!(n, [1e-3, 1.0]);
}

// ---- activation: the second state (docs/model.md §3: F_CE = a·F_max) -------------

/// The activation closed forms ask 1e-9 of the range (RK4's error with H = 2e-5 s and
/// τ ≥ 5 ms is about (H/τ)⁴/120 < 1e-12 of it).
const ACTIVATION_TOLERANCE: f64 = 1e-9;
/// `muscle.maxForce`'s default: gasmed_r + gaslat_r of the Rajagopal model.
// (the digits as the .osim writes them)
#[allow(clippy::excessive_precision)]
const F_MAX: f64 = 3115.5147540983598 + 1575.0590163934401;
const EXCITATION: i32 = 2;

#[test]
fn activation_step_up_and_down() {
    let fmu = open();
    for (tau_act, tau_deact) in [(0.010, 0.040), (0.015, 0.060)] {
        // up: u = 1, a(0) = 0: a = 1 − e^(−t/τ_act)
        let mut i = me_initializing(&fmu, "up");
        set(&fmu, &mut i, "muscle.activationTime", tau_act);
        set(&fmu, &mut i, "muscle.deactivationTime", tau_deact);
        set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
        set(&fmu, &mut i, "muscle.excitation", 1.0);
        start(&mut i);
        let (t, a) = integrate(&fmu, &mut i, "muscle.activation", 0.2);
        let expected: Vec<f64> = t.iter().map(|t| 1.0 - (-t / tau_act).exp()).collect();
        let e = max_relative_error(&a, &expected);
        println!("ME activation up, tau_act = {tau_act} s: max error {e:e}");
        assert!(e <= ACTIVATION_TOLERANCE, "up: error {e:e}");
        // down: from a = 1, u = 0: a = e^(−t/τ_deact)
        let mut i = me_initializing(&fmu, "down");
        set(&fmu, &mut i, "muscle.activationTime", tau_act);
        set(&fmu, &mut i, "muscle.deactivationTime", tau_deact);
        start(&mut i);
        i.set_continuous_states(&[0.0, 1.0]).unwrap();
        let (t, a) = integrate(&fmu, &mut i, "muscle.activation", 0.4);
        let expected: Vec<f64> = t.iter().map(|t| (-t / tau_deact).exp()).collect();
        let e = max_relative_error(&a, &expected);
        println!("ME activation down, tau_deact = {tau_deact} s: max error {e:e}");
        assert!(e <= ACTIVATION_TOLERANCE, "down: error {e:e}");
    }
}

/// x1 ≡ 0, α = 1, u = 1 from t = 0 (derivation in `achilles/tests/closed_forms.rs`):
/// F_AT = F_max·k1/(k1 + k2)·[1 − (λ·e^(−μt) − μ·e^(−λt))/(λ − μ)],
/// λ = (k1 + k2)/b, μ = 1/τ_act.
#[test]
fn isometric_force_response_to_an_excitation_step() {
    let fmu = open();
    for (preset, b, k1, k2) in CASES {
        let mut i = me_initializing(&fmu, "isometric");
        set_int(&fmu, &mut i, "drive", 2);
        set_int(&fmu, &mut i, "preset", item(preset));
        set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
        set(&fmu, &mut i, "muscle.excitation", 1.0);
        start(&mut i);
        let (t, force) = integrate(&fmu, &mut i, "tendon.force", 0.5);
        let (lambda, mu) = ((k1 + k2) / b, 1.0 / 0.010);
        let expected: Vec<f64> = t
            .iter()
            .map(|t| {
                F_MAX * k1 / (k1 + k2)
                    * (1.0 - (lambda * (-mu * t).exp() - mu * (-lambda * t).exp()) / (lambda - mu))
            })
            .collect();
        let e = max_relative_error(&force, &expected);
        println!("ME isometric excitation step, {preset}: max error {e:e}");
        assert!(e <= ACTIVATION_TOLERANCE, "{preset}: error {e:e}");
    }
}

/// The derivatives are the equations: da/dt = (u − a)/τ with τ switching at u = a
/// (continuous there), u clamped to [0, 1]; dx2/dt uses F_max·a with the excitation source.
#[test]
fn activation_derivatives_are_the_equations() {
    let fmu = open();
    let mut i = me_initializing(&fmu, "rates");
    set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
    set(&fmu, &mut i, "tendon.forceIn", 2000.0);
    start(&mut i);
    let (b, k2) = (13_500.0, 90_000.0);
    for (u, a, rate) in [
        (0.8, 0.3, 0.5 / 0.010),
        (0.3, 0.8, -0.5 / 0.040),
        (0.5, 0.5, 0.0),
        (1.4, 0.5, 0.5 / 0.010),
        (-0.2, 0.5, -0.5 / 0.040),
    ] {
        set(&fmu, &mut i, "muscle.excitation", u);
        i.set_continuous_states(&[0.001, a]).unwrap();
        let mut dx = [0.0; 2];
        i.get_derivatives(&mut dx).unwrap();
        assert!(
            (dx[1] - rate).abs() <= 1e-12 * rate.abs(),
            "u {u}, a {a}: {dx:?}"
        );
        let velocity = (2000.0 - F_MAX * a - k2 * 0.001) / b;
        assert!(
            (dx[0] - velocity).abs() <= 1e-12 * velocity.abs(),
            "u {u}, a {a}: {dx:?}"
        );
        assert_eq!(get(&fmu, &mut i, "muscle.activation"), a);
        assert_eq!(get(&fmu, &mut i, "muscle.activationRate"), dx[1]);
    }
}

// ---- the openSim activation form (muscle.activationDynamics = openSim) ----------------

/// The openSim form's step up from a(0) = a_min and down (u = 0, clamped to a_min) from
/// the closed form's a at 0.2 s, integrated here (RK4, H = 2e-5 s: the shortest τ is
/// τ_act/2 = 5 ms), against the closed forms derived in `achilles/tests/closed_forms.rs`; with
/// F_CE = F_max·a in the length drive, so that x2 moves too.
#[test]
fn opensim_activation_step_up_and_down() {
    use common::opensim_activation::{falling, falling_to_zero, rising};
    let fmu = open();
    for a_min in [0.01, 0.0] {
        let initialized = |name: &str, u: f64| {
            let mut i = me_initializing(&fmu, name);
            set_int(&fmu, &mut i, "drive", 2);
            set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
            set_int(&fmu, &mut i, "muscle.activationDynamics", 2);
            set(&fmu, &mut i, "muscle.minimumActivation", a_min);
            set(&fmu, &mut i, "muscle.excitation", u);
            start(&mut i);
            i
        };
        let mut i = initialized("up", 1.0);
        let mut x = [0.0; 2];
        i.get_continuous_states(&mut x).expect("x");
        assert_eq!(x, [0.0, a_min], "the states at t = 0");
        let (t, a) = integrate(&fmu, &mut i, "muscle.activation", 0.2);
        let expected: Vec<f64> = t.iter().map(|t| rising(*t, a_min, 1.0, 0.010)).collect();
        let up = max_relative_error(&a, &expected);
        let mut i = initialized("down", 0.0);
        let a0 = rising(0.2, a_min, 1.0, 0.010);
        i.set_continuous_states(&[0.0, a0]).unwrap();
        let (t, a) = integrate(&fmu, &mut i, "muscle.activation", 0.4);
        let expected: Vec<f64> = t
            .iter()
            .map(|t| {
                if a_min == 0.0 {
                    falling_to_zero(*t, a0, 0.040)
                } else {
                    falling(*t, a0, a_min, 0.040)
                }
            })
            .collect();
        let down = max_relative_error(&a, &expected);
        println!("ME openSim activation, a_min {a_min}: max error up {up:e}, down {down:e}");
        assert!(
            up <= ACTIVATION_TOLERANCE,
            "a_min {a_min}: up, error {up:e}"
        );
        assert!(
            down <= ACTIVATION_TOLERANCE,
            "a_min {a_min}: down, error {down:e}"
        );
    }
}

/// The openSim form's derivative is OpenSim's calcActivationDerivative: u and a clamped
/// to [a_min, 1], τ = τ_act·(0.5 + 1.5a) while u > a, else τ_deact/(0.5 + 1.5a).
#[test]
fn opensim_activation_derivatives_are_the_equations() {
    let fmu = open();
    let mut i = me_initializing(&fmu, "rates");
    set_int(&fmu, &mut i, "muscle.activationDynamics", 2);
    set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
    start(&mut i);
    for (u, a, rate) in [
        (0.8, 0.3, 0.5 / (0.010 * 0.95)),
        (0.3, 0.8, -0.5 * 1.7 / 0.040),
        (1.4, 0.5, 0.5 / (0.010 * 1.25)),
        (-0.2, 0.5, -0.49 * 1.25 / 0.040),
        (0.0, 0.01, 0.0),
        // a below a_min (a solver's iterate) counts as a_min
        (0.6, 0.002, 0.59 / (0.010 * 0.515)),
    ] {
        set(&fmu, &mut i, "muscle.excitation", u);
        i.set_continuous_states(&[0.0, a]).unwrap();
        let mut dx = [0.0; 2];
        i.get_derivatives(&mut dx).unwrap();
        assert!(
            (dx[1] - rate).abs() <= 1e-12 * rate.abs(),
            "u {u}, a {a}: {dx:?} vs {rate}"
        );
    }
}

// ---- inputs continued by the layer (fmpy sets them only in its root function) ----

/// The warnings logged since the last call to this.
fn warnings(i: &mut Instance) -> Vec<String> {
    i.take_messages()
        .into_iter()
        .filter(|m| m.category == "logStatusWarning")
        .map(|m| m.message)
        .collect()
}

/// fmpy's calls around an input event from 0 to 0.8 at 0.2 s (traced with its
/// `fmi_call_logger`): the old value at CVODE's steps, the new one in Event Mode,
/// then in the root function the old value at 0.2 s and the new one `gap` later.
/// The line through those two gave u = 8 at the next evaluation (da/dt clamped to
/// 1/τ_act = 100/s, and "muscle.excitation = 8.0000007 is outside [0, 1]" spent
/// the once-per-instance warning); it is a jump: u = 0.8, da/dt = 0.8/τ_act.
/// A line the layer continues beyond 1 is not reported either; a value set is.
#[test]
fn an_input_event_replayed_as_fmpy_sets_it_is_a_jump() {
    let fmu = open();
    // (CVODE's first step after the restart; its root location at t ≈ 0.6 s)
    for (t_event, gap) in [(0.2, 8.6e-11), (0.6, 1.3e-14)] {
        let mut i = me_initializing(&fmu, "event");
        set_int(&fmu, &mut i, "drive", 2);
        set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
        set(&fmu, &mut i, "mtu.lengthChange", 0.0);
        set(&fmu, &mut i, "muscle.excitation", 0.0);
        start(&mut i);
        let excitation = vr(&fmu, "muscle.excitation");
        let root = |i: &mut Instance, t: f64, u: f64| {
            i.set_time(t).unwrap();
            i.set_real(&[excitation], &[u]).unwrap();
        };
        for k in (1..=4).rev() {
            root(&mut i, t_event - 1e-3 * f64::from(k), 0.0);
        }
        root(&mut i, t_event, 0.0);
        i.enter_event_mode().unwrap();
        i.set_real(&[excitation], &[0.8]).unwrap();
        assert_eq!(
            i.new_discrete_states().unwrap().new_discrete_states_needed,
            0
        );
        i.enter_continuous_time_mode().unwrap();
        root(&mut i, t_event, 0.0);
        root(&mut i, t_event + gap, 0.8);
        for t in [t_event + 10.0 * gap, t_event + 1e-3] {
            let rate = derivative(&mut i, t, [0.0, 0.0])[1];
            assert!(
                (rate - 0.8 / 0.010).abs() <= 1e-12,
                "{gap} s: da/dt {rate} at {t} s"
            );
        }
        // a ramp to 1 continued on its line to 1.1 (clamped by the model to 1):
        // a value the master did not set, not reported
        root(&mut i, t_event + 1e-3, 0.9);
        root(&mut i, t_event + 2e-3, 1.0);
        let rate = derivative(&mut i, t_event + 3e-3, [0.0, 0.0])[1];
        assert!((rate - 1.0 / 0.010).abs() <= 1e-12, "{gap} s: da/dt {rate}");
        assert_eq!(warnings(&mut i), Vec::<String>::new(), "{gap} s");
        // a value the master sets outside [0, 1] is reported, once
        root(&mut i, t_event + 3e-3, 1.5);
        root(&mut i, t_event + 4e-3, 1.6);
        let said = warnings(&mut i);
        assert_eq!(said.len(), 1, "{said:?}");
        assert!(
            said[0].starts_with("fmi2SetReal: muscle.excitation = 1.5 is outside [0, 1]"),
            "{said:?}"
        );
    }
}
