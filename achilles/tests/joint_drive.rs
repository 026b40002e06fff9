//! The joint drive (`drive = joint`, `mtu.geometry = momentArm`) through the C ABI
//! of the real shared library: it is the length drive with x1 = r·θ_ankle
//! (bit for bit, in Co-Simulation with the angles' derivatives), it follows the
//! length drive's closed-form step response (docs/model.md §4, Eqns 4.14 and 4.22 with
//! x1 a step), its outputs `mtu.length`, `tendon.leverArm` and
//! `tendon.ankleMoment` are what their descriptions say, and Model Exchange
//! (integrated by an RK4 written here) agrees with Co-Simulation.

mod common;
use common::*;
use harness::importer::{Fmu, Instance};

const JOINT: i32 = 4;
const LENGTH: i32 = 2;
/// A moment arm other than the default, so that a default cannot pass for it.
const R: f64 = 0.045;
const STEPS: [f64; 2] = [1e-4, 0.05];

/// θ_ankle(t): dorsiflexion and back into plantarflexion (the tendon goes
/// slack below x1 = x2); a mild knee flexion (gait2354 only: momentArm refuses it).
fn ankle(t: f64) -> f64 {
    0.25 * (2.0 * std::f64::consts::PI * t).sin() + 0.05
}

fn knee(t: f64) -> f64 {
    -0.3 - 0.2 * t
}

/// A Co-Simulation instance of `drive` with α, r and F_CE = 80 N, initialized.
fn cs<'a>(fmu: &'a Fmu, drive: i32, alpha: i32) -> Instance<'a> {
    let mut i = initializing(fmu, "joint");
    set_int(fmu, &mut i, "drive", drive);
    set_int(fmu, &mut i, "tendon.alpha", alpha);
    set(fmu, &mut i, "tendon.momentArm", R);
    set(fmu, &mut i, "muscle.activeForce", 80.0);
    i.exit_initialization_mode().expect("exit init");
    i
}

const OUTPUTS: [&str; 6] = [
    "tendon.force",
    "mtu.displacement",
    "muscle.elongation",
    "muscle.velocity",
    "tendon.strain",
    "mtu.length",
];

#[test]
fn the_joint_drive_is_the_length_drive_with_x1_r_theta_bit_for_bit() {
    let fmu = open();
    let (ankle_vr, x1_vr) = (vr(&fmu, "ankle.angle"), vr(&fmu, "mtu.lengthChange"));
    for alpha in [1, 3] {
        for h in STEPS {
            let (mut joint, mut length) = (cs(&fmu, JOINT, alpha), cs(&fmu, LENGTH, alpha));
            let rest = get(&fmu, &mut joint, "muscle.restLength")
                + get(&fmu, &mut joint, "tendon.restLength");
            let n = (1.0 / h).round() as usize;
            let mut slack = false;
            for k in 0..=n {
                let t = k as f64 * h;
                // the angles and their secant slopes over the next step
                let (a, a1) = (ankle(t), ankle(t + h));
                let rate = (a1 - a) / h;
                // (momentArm does not read the knee, and refuses it: achilles/tests/drive.rs)
                joint.set_real(&[ankle_vr], &[a]).unwrap();
                joint
                    .set_real_input_derivatives(&[ankle_vr], &[1], &[rate])
                    .unwrap();
                length.set_real(&[x1_vr], &[R * a]).unwrap();
                length
                    .set_real_input_derivatives(&[x1_vr], &[1], &[R * rate])
                    .unwrap();
                for output in OUTPUTS {
                    let (j, l) = (
                        get(&fmu, &mut joint, output),
                        get(&fmu, &mut length, output),
                    );
                    assert_eq!(
                        j.to_bits(),
                        l.to_bits(),
                        "α = {alpha}, h = {h}, t = {t}: {output} joint {j}, length {l}"
                    );
                }
                let force = get(&fmu, &mut joint, "tendon.force");
                slack |= force == 0.0;
                // the outputs of the joint drive, as their descriptions say
                assert_eq!(get(&fmu, &mut joint, "tendon.leverArm"), R);
                assert_eq!(get(&fmu, &mut joint, "tendon.ankleMoment"), -R * force);
                assert_eq!(get(&fmu, &mut joint, "mtu.displacement"), R * a);
                let l = get(&fmu, &mut joint, "mtu.length");
                assert!(
                    (l - (rest + R * a)).abs() <= 1e-15,
                    "{l} vs {}",
                    rest + R * a
                );
                if k < n {
                    joint.do_step(t, h).unwrap();
                    length.do_step(t, h).unwrap();
                }
            }
            assert!(slack, "α = {alpha}, h = {h}: the tendon never went slack");
        }
    }
}

/// (preset, b [N.s/m], k1 [N/m], k2 [N/m]) — the thesis' values in SI.
const CASES: [(&str, f64, f64, f64); 3] = [
    ("custom", 13_500.0, 188_000.0, 90_000.0),
    ("V3_left_dorsiflexion", 7_000.0, 54_600.0, 14_190.0),
    ("V4_left_plantarflexion", 754.0, 79_390.0, 62_500.0),
];

#[test]
fn an_ankle_step_gives_the_length_drive_step_response() {
    // x1 = r·θ0 from t = 0 and F_CE = F0: b·x2' = k1·(x1 − x2) − F0 − k2·x2 (Eqn 4.10),
    // so x2 = (k1·x1 − F0)/(k1 + k2)·(1 − exp(−(k1 + k2)·t/b)) — the first-order
    // response of Eqn 4.22 — and F_AT = k1·(x1 − x2) (Eqn 4.14 with X1 a step).
    let fmu = open();
    let (theta0, f0) = (0.12, 250.0);
    let x1 = R * theta0;
    for (preset, b, k1, k2) in CASES {
        for h in STEPS {
            let mut i = initializing(&fmu, "step");
            set_int(&fmu, &mut i, "drive", JOINT);
            if preset != "custom" {
                set_int(&fmu, &mut i, "preset", preset_item(preset));
            }
            set(&fmu, &mut i, "tendon.momentArm", R);
            set(&fmu, &mut i, "ankle.angle", theta0);
            set(&fmu, &mut i, "muscle.activeForce", f0);
            i.exit_initialization_mode().expect("exit init");
            let n = (1.0 / h).round() as usize;
            let (mut x2s, mut forces, mut x2e, mut fe) = (vec![], vec![], vec![], vec![]);
            for k in 0..=n {
                let t = k as f64 * h;
                let x2 = (k1 * x1 - f0) / (k1 + k2) * (1.0 - (-(k1 + k2) * t / b).exp());
                x2e.push(x2);
                fe.push(k1 * (x1 - x2));
                x2s.push(get(&fmu, &mut i, "muscle.elongation"));
                forces.push(get(&fmu, &mut i, "tendon.force"));
                if k < n {
                    i.do_step(t, h).unwrap();
                }
            }
            for (what, got, expected) in [("x2", &x2s, &x2e), ("F_AT", &forces, &fe)] {
                let e = max_relative_error(got, expected);
                assert!(e <= 1e-9, "{preset}, h = {h}: {what} error {e:e}");
            }
        }
    }
}

/// θ_ankle(t) for Model Exchange against Co-Simulation: a dorsiflexion ramp to
/// 0.2 rad over 0.25 s, then held (the kink at a step of both).
fn ramp_and_hold(t: f64) -> f64 {
    0.8 * t.min(0.25)
}

#[test]
fn model_exchange_agrees_with_co_simulation() {
    const H: f64 = 2e-5;
    const STOP: f64 = 0.5;
    const CS_STEP: f64 = 1e-3;
    let fmu = open();
    let ankle_vr = vr(&fmu, "ankle.angle");
    for alpha in [1, 3] {
        // Co-Simulation, the ramp passed as the angle's derivative
        let mut c = cs(&fmu, JOINT, alpha);
        let n = (STOP / CS_STEP).round() as usize;
        let mut reference = Vec::new();
        for k in 0..=n {
            let t = k as f64 * CS_STEP;
            let a = ramp_and_hold(t);
            c.set_real(&[ankle_vr], &[a]).unwrap();
            let rate = (ramp_and_hold(t + CS_STEP) - a) / CS_STEP;
            c.set_real_input_derivatives(&[ankle_vr], &[1], &[rate])
                .unwrap();
            reference.push(get(&fmu, &mut c, "tendon.force"));
            if k < n {
                c.do_step(t, CS_STEP).unwrap();
            }
        }
        // Model Exchange: the angle at every stage's time, RK4
        let mut m = fmu.instantiate_model_exchange("me", true).unwrap();
        m.setup_experiment(None, 0.0, None).unwrap();
        m.enter_initialization_mode().unwrap();
        set_int(&fmu, &mut m, "drive", JOINT);
        set_int(&fmu, &mut m, "tendon.alpha", alpha);
        set(&fmu, &mut m, "tendon.momentArm", R);
        set(&fmu, &mut m, "muscle.activeForce", 80.0);
        m.exit_initialization_mode().unwrap();
        let info = m.new_discrete_states().unwrap();
        assert_eq!(info.new_discrete_states_needed, 0);
        m.enter_continuous_time_mode().unwrap();
        let f = |m: &mut Instance, t: f64, x: f64| {
            m.set_time(t).unwrap();
            m.set_real(&[ankle_vr], &[ramp_and_hold(t)]).unwrap();
            // (the activation stays at rest: no excitation)
            m.set_continuous_states(&[x, 0.0]).unwrap();
            let mut dx = [0.0; 2];
            m.get_derivatives(&mut dx).unwrap();
            assert_eq!(dx[1], 0.0);
            dx[0]
        };
        let mut x = 0.0;
        let steps = (STOP / H).round() as usize;
        let every = (CS_STEP / H).round() as usize;
        let mut me = Vec::new();
        for s in 0..=steps {
            let t = s as f64 * H;
            if s % every == 0 {
                f(&mut m, t, x);
                me.push(get(&fmu, &mut m, "tendon.force"));
                let mut z = [0.0];
                m.get_event_indicators(&mut z).unwrap();
                // the tendon stays taut: k1·(x1 − x2) > 0
                assert!(z[0] > 0.0 || s == 0, "t = {t}: {z:?}");
            }
            if s == steps {
                break;
            }
            let k1 = f(&mut m, t, x);
            let k2 = f(&mut m, t + H / 2.0, x + H / 2.0 * k1);
            let k3 = f(&mut m, t + H / 2.0, x + H / 2.0 * k2);
            let k4 = f(&mut m, t + H, x + H * k3);
            x += H / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            let (event, terminate) = m.completed_integrator_step().unwrap();
            assert!(!event && !terminate);
        }
        let e = max_relative_error(&me, &reference);
        eprintln!("α = {alpha}: ME vs CS max error {e:e} of the range");
        assert!(e <= 1e-8, "α = {alpha}: ME vs CS error {e:e}");
    }
}

#[test]
fn gait2354_outputs_are_consistent_and_the_knee_acts() {
    // mtu.geometry = gait2354: tendon.ankleMoment = −r·F_AT with r = ∂l/∂θ_ankle
    // (tendon.leverArm), mtu.length = l(0, 0) + x1, and the knee moves x1 (the
    // gastrocnemius spans it); CS with h = 1e-4 and 1e-3 agree (the angles'
    // tangent ramp is exact to O(h²) in x1).
    let fmu = open();
    let (ankle_vr, knee_vr) = (vr(&fmu, "ankle.angle"), vr(&fmu, "knee.angle"));
    let run = |h: f64| {
        let mut i = initializing(&fmu, "gait2354");
        set_int(&fmu, &mut i, "drive", JOINT);
        set_int(&fmu, &mut i, "mtu.geometry", 2);
        set(&fmu, &mut i, "muscle.activeForce", 80.0);
        i.exit_initialization_mode().expect("exit init");
        let n = (0.5 / h).round() as usize;
        let mut forces = Vec::new();
        for k in 0..=n {
            let t = k as f64 * h;
            let (a, kn) = (ankle(t), knee(t));
            i.set_real(&[ankle_vr, knee_vr], &[a, kn]).unwrap();
            i.set_real_input_derivatives(
                &[ankle_vr, knee_vr],
                &[1, 1],
                &[(ankle(t + h) - a) / h, (knee(t + h) - kn) / h],
            )
            .unwrap();
            let force = get(&fmu, &mut i, "tendon.force");
            let r = get(&fmu, &mut i, "tendon.leverArm");
            assert!(r > 0.04 && r < 0.06, "r = {r}");
            assert_eq!(get(&fmu, &mut i, "tendon.ankleMoment"), -r * force);
            let (l, x1) = (
                get(&fmu, &mut i, "mtu.length"),
                get(&fmu, &mut i, "mtu.displacement"),
            );
            let neutral = achilles::model::joint::med_gas_r::COEFFICIENTS[0].2;
            assert!((l - (neutral + x1)).abs() <= 1e-15);
            if k % ((1e-2 / h).round() as usize) == 0 {
                forces.push(force);
            }
            if k < n {
                i.do_step(t, h).unwrap();
            }
        }
        forces
    };
    let (fine, coarse) = (run(1e-4), run(1e-3));
    let e = max_relative_error(&coarse, &fine);
    eprintln!("gait2354: h = 1e-3 vs 1e-4, max error {e:e} of the range");
    assert!(e <= 2e-5, "{e:e}");
    // the knee acts: at the same ankle angle, a flexed knee slackens the unit
    let mut i = initializing(&fmu, "knee");
    set_int(&fmu, &mut i, "drive", JOINT);
    set_int(&fmu, &mut i, "mtu.geometry", 2);
    i.exit_initialization_mode().expect("exit init");
    set(&fmu, &mut i, "ankle.angle", 0.1);
    let straight = get(&fmu, &mut i, "mtu.displacement");
    set(&fmu, &mut i, "knee.angle", -1.0);
    let flexed = get(&fmu, &mut i, "mtu.displacement");
    assert!(straight - flexed > 0.01, "{straight} {flexed}");
}
