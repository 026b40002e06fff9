//! The closed-form responses of docs/model.md §4 through the C ABI of the real
//! shared library, for communication steps of 1e-4 s and 0.05 s, the FMU's
//! defaults and thesis presets: max error ≤ 1e-9 of the signal's range.
//! The references are the formulas, with b, k1, k2 typed in from the thesis
//! table (not read back from the FMU), so a wrong preset would fail too.

mod common;
use common::*;
use harness::importer::{Fmu, Instance};

const TOLERANCE: f64 = 1e-9;
const STEPS: [f64; 2] = [1e-4, 0.05];
const DELTA_REF: f64 = 1e-3;

/// (preset, b [N.s/m], k1 [N/m], k2 [N/m]) — the thesis' values in SI.
const CASES: [(&str, f64, f64, f64); 4] = [
    ("custom", 13_500.0, 188_000.0, 90_000.0),
    ("V1_right_dorsiflexion", 11_300.0, 51_000.0, 284_000.0),
    ("V3_left_dorsiflexion", 7_000.0, 54_600.0, 14_190.0),
    ("V4_left_plantarflexion", 754.0, 79_390.0, 62_500.0),
];

fn item(name: &str) -> i32 {
    if name == "custom" {
        1
    } else {
        preset_item(name)
    }
}

#[test]
fn isometric_step_eqn_4_22() {
    let fmu = open();
    let f0 = 250.0;
    for (preset, b, k1, k2) in CASES {
        for h in STEPS {
            let mut i = initializing(&fmu, "isometric");
            set_int(&fmu, &mut i, "drive", 2);
            set_int(&fmu, &mut i, "preset", item(preset));
            set(&fmu, &mut i, "muscle.activeForce", f0);
            i.exit_initialization_mode().expect("exit init");
            let (t, force) = trajectory(&fmu, &mut i, "tendon.force", 1.0, h);
            let expected: Vec<f64> = t
                .iter()
                .map(|t| f0 * k1 / (k1 + k2) * (1.0 - (-(k1 + k2) * t / b).exp()))
                .collect();
            let e = max_relative_error(&force, &expected);
            assert!(e <= TOLERANCE, "{preset}, h = {h}: error {e:e}");
        }
    }
}

#[test]
fn passive_creep_eqn_4_29() {
    let fmu = open();
    for (preset, b, k1, k2) in CASES {
        for h in STEPS {
            let mut i = initializing(&fmu, "creep");
            set_int(&fmu, &mut i, "preset", item(preset));
            set(&fmu, &mut i, "tendon.forceIn", 1.0);
            i.exit_initialization_mode().expect("exit init");
            let (t, x1) = trajectory(&fmu, &mut i, "mtu.displacement", 1.0, h);
            let expected: Vec<f64> = t
                .iter()
                .map(|t| (k1 + k2 - k1 * (-k2 * t / b).exp()) / (k1 * k2))
                .collect();
            let e = max_relative_error(&x1, &expected);
            assert!(e <= TOLERANCE, "{preset}, h = {h}: error {e:e}");
        }
    }
}

#[test]
fn force_driven_x2_and_x1_for_every_alpha_eqns_5_2_to_5_5() {
    let fmu = open();
    let (f_at, f_ce) = (800.0, 300.0);
    for (preset, b, k1, k2) in CASES {
        for alpha in 1..=3 {
            for h in STEPS {
                let mut i = initializing(&fmu, "force");
                set_int(&fmu, &mut i, "preset", item(preset));
                set_int(&fmu, &mut i, "tendon.alpha", alpha);
                set(&fmu, &mut i, "tendon.forceIn", f_at);
                set(&fmu, &mut i, "muscle.activeForce", f_ce);
                i.exit_initialization_mode().expect("exit init");
                let (t, x1) = trajectory(&fmu, &mut i, "mtu.displacement", 1.0, h);
                // Eqn 5.5 for α = 3 is the real cube root; α = 2 the positive square root.
                let delta = DELTA_REF * (f_at / (k1 * DELTA_REF)).powf(1.0 / alpha as f64);
                let expected: Vec<f64> = t
                    .iter()
                    .map(|t| (f_at - f_ce) * (1.0 - (-k2 * t / b).exp()) / k2 + delta)
                    .collect();
                let e = max_relative_error(&x1, &expected);
                assert!(
                    e <= TOLERANCE,
                    "{preset}, alpha {alpha}, h = {h}: error {e:e}"
                );
            }
        }
    }
}

#[test]
fn nonlinear_length_drive_is_independent_of_the_communication_step() {
    let fmu = open();
    for alpha in [2, 3] {
        let run = |h: f64| {
            let mut i = initializing(&fmu, "length");
            set_int(&fmu, &mut i, "drive", 2);
            set_int(&fmu, &mut i, "tendon.alpha", alpha);
            set(&fmu, &mut i, "mtu.lengthChange", 0.004);
            set(&fmu, &mut i, "muscle.activeForce", 50.0);
            i.exit_initialization_mode().expect("exit init");
            trajectory(&fmu, &mut i, "tendon.force", 1.0, h).1
        };
        let (fine, coarse) = (run(1e-4), run(0.05));
        let sampled: Vec<f64> = (0..coarse.len()).map(|k| fine[k * 500]).collect();
        let e = max_relative_error(&sampled, &coarse);
        assert!(e <= TOLERANCE, "alpha {alpha}: error {e:e}");
    }
}

// ---- activation (docs/model.md §3: F_CE = a·F_max, da/dt = (u − a)/τ) ----------

/// `muscle.maxForce`'s default typed in from the Rajagopal model
/// (`subject_walk_scaled.osim`): gasmed_r + gaslat_r `max_isometric_force`.
// (the digits as the .osim writes them)
#[allow(clippy::excessive_precision)]
const F_MAX: f64 = 3115.5147540983598 + 1575.0590163934401;
/// (τ_act, τ_deact): the defaults (OpenSim's FirstOrderMuscleActivationDynamics), left
/// unset so that the table's start values are what is tested, and another pair.
const TIME_CONSTANTS: [(f64, f64); 2] = [(0.010, 0.040), (0.015, 0.060)];
/// Source `excitation` of `muscle.activeForceSource`.
const EXCITATION: i32 = 2;

fn set_time_constants(fmu: &Fmu, i: &mut Instance, (act, deact): (f64, f64)) {
    if (act, deact) != TIME_CONSTANTS[0] {
        set(fmu, i, "muscle.activationTime", act);
        set(fmu, i, "muscle.deactivationTime", deact);
    }
}

#[test]
fn activation_step_up_and_down() {
    let fmu = open();
    for (tau_act, tau_deact) in TIME_CONSTANTS {
        for h in [1e-4, 1e-3, 0.05] {
            // up: u = 1 from t = 0, a(0) = 0: a = 1 − e^(−t/τ_act)
            let mut i = initializing(&fmu, "up");
            set_time_constants(&fmu, &mut i, (tau_act, tau_deact));
            // (the FMU refuses an excitation that F_CE would not follow)
            set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
            set(&fmu, &mut i, "muscle.excitation", 1.0);
            i.exit_initialization_mode().expect("exit init");
            let (t, a) = trajectory(&fmu, &mut i, "muscle.activation", 1.0, h);
            let expected: Vec<f64> = t.iter().map(|t| 1.0 - (-t / tau_act).exp()).collect();
            let e = max_relative_error(&a, &expected);
            println!("activation up, tau_act = {tau_act} s, h = {h} s: max error {e:e}");
            assert!(e <= TOLERANCE, "up, h = {h}: error {e:e}");
            // (1 s is 67 τ_act and more: a = 1 to rounding; when the step's gain
            // (u − a)·(1 − e^(−h/τ)) falls below half an ulp, a stops, 5e-15 short for h = τ/100)
            let last = a.last().copied().unwrap_or_default();
            assert!((last - 1.0).abs() < 1e-14, "a(1 s) = {last}");
            // down: u = 0 from t = 1 s: a = e^(−(t − 1)/τ_deact)
            set(&fmu, &mut i, "muscle.excitation", 0.0);
            let n = (1.0 / h).round() as usize;
            let mut e: f64 = 0.0;
            for k in 0..n {
                i.do_step(1.0 + k as f64 * h, h).expect("step");
                let t = (k + 1) as f64 * h;
                let expected = (-t / tau_deact).exp();
                e = e.max((get(&fmu, &mut i, "muscle.activation") - expected).abs());
            }
            println!("activation down, tau_deact = {tau_deact} s, h = {h} s: max error {e:e}");
            assert!(e <= TOLERANCE, "down, h = {h}: error {e:e}");
        }
    }
}

/// x1 ≡ 0 (length drive), α = 1, u = 1 from t = 0, F_CE = F_max·a, a = 1 − e^(−μt), μ = 1/τ_act.
///
/// Eqn 4.10 with Eqn 4.11 at x1 = 0: b·x2' = k1·(0 − x2) − F_CE − k2·x2, so with
/// λ = (k1 + k2)/b
///     x2' = −λ·x2 − (F_max/b)·(1 − e^(−μt)),   x2(0) = 0.
/// Its solution is the step response minus the response to the decaying part:
///     x2 = −(F_max/b)·[(1 − e^(−λt))/λ − (e^(−μt) − e^(−λt))/(λ − μ)]
/// (check: x2(0) = 0, and x2' + λx2 = −(F_max/b)·(1 − e^(−μt))). The tendon is taut
/// (x2 < 0), and F_AT = k1·(x1 − x2) = −k1·x2, with k1/(b·λ) = k1/(k1 + k2):
///     F_AT = F_max·k1/(k1 + k2)·[1 − (λ·e^(−μt) − μ·e^(−λt))/(λ − μ)]
/// Two time constants, b/(k1 + k2) and τ_act; as τ_act → 0 (μ → ∞) it is Eqn 4.22
/// with F0 = F_max, and it starts with zero slope (F_CE(0) = 0).
fn isometric_activation_force(t: f64, b: f64, k1: f64, k2: f64, tau_act: f64) -> f64 {
    let (lambda, mu) = ((k1 + k2) / b, 1.0 / tau_act);
    F_MAX * k1 / (k1 + k2)
        * (1.0 - (lambda * (-mu * t).exp() - mu * (-lambda * t).exp()) / (lambda - mu))
}

#[test]
fn isometric_force_response_to_an_excitation_step() {
    let fmu = open();
    // the length drive, and the joint drive at the neutral pose (x1 = r·0 = 0)
    for drive in [2, 4] {
        for (preset, b, k1, k2) in CASES {
            for (tau_act, tau_deact) in TIME_CONSTANTS {
                for h in [1e-4, 1e-3, 0.05] {
                    let mut i = initializing(&fmu, "isometric");
                    set_int(&fmu, &mut i, "drive", drive);
                    set_int(&fmu, &mut i, "preset", item(preset));
                    set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
                    set_time_constants(&fmu, &mut i, (tau_act, tau_deact));
                    set(&fmu, &mut i, "muscle.excitation", 1.0);
                    i.exit_initialization_mode().expect("exit init");
                    let (t, force) = trajectory(&fmu, &mut i, "tendon.force", 1.0, h);
                    let expected: Vec<f64> = t
                        .iter()
                        .map(|t| isometric_activation_force(*t, b, k1, k2, tau_act))
                        .collect();
                    let e = max_relative_error(&force, &expected);
                    println!(
                        "isometric excitation step, drive {drive}, {preset}, tau_act = {tau_act} s, \
                         h = {h} s: max error {e:e}"
                    );
                    assert!(
                        e <= TOLERANCE,
                        "drive {drive}, {preset}, tau_act {tau_act}, h = {h}: error {e:e}"
                    );
                }
            }
        }
    }
}

/// Initialized with `preset`, u = 1 from t = 0 (F_CE = F_max·a) and the load of `drive`:
/// 1200 N on the tendon (force), or a held push-off ground reaction (inverse dynamics),
/// each drive fed only its own inputs (the FMU refuses the other's).
fn excited_and_loaded<'a>(fmu: &'a Fmu, drive: i32, preset: &str) -> Instance<'a> {
    let mut i = initializing(fmu, "force");
    set_int(fmu, &mut i, "drive", drive);
    set_int(fmu, &mut i, "preset", item(preset));
    set_int(fmu, &mut i, "muscle.activeForceSource", EXCITATION);
    set(fmu, &mut i, "muscle.excitation", 1.0);
    if drive == 1 {
        set(fmu, &mut i, "tendon.forceIn", 1200.0);
    } else {
        // push-off: the ankle moment asks the tendon to pull
        set(fmu, &mut i, "grf.y", 800.0);
        set(fmu, &mut i, "cop.x", 0.12);
        set(fmu, &mut i, "cop.y", -0.07);
    }
    i.exit_initialization_mode().expect("exit init");
    i
}

/// Force-driven (F_AT imposed) with F_CE = F_max·(1 − e^(−μt)): the tendon force is the
/// input's, whatever the excitation; x2 follows b·x2' = F_AT − F_CE − k2·x2:
///     x2 = (F_AT − F_max)/k2·(1 − e^(−λt)) + (F_max/b)·(e^(−μt) − e^(−λt))/(λ − μ),
/// λ = k2/b, and x1 = x2 + F_AT/k1 (α = 1). In the inverse-dynamics drive the imposed
/// force is −M/r of the (held) ground reaction.
#[test]
fn force_and_inverse_dynamics_drives_excitation_moves_x2_not_the_tendon_force() {
    let fmu = open();
    for drive in [1, 3] {
        for (preset, b, k1, k2) in CASES {
            for h in [1e-4, 0.05] {
                let mut i = excited_and_loaded(&fmu, drive, preset);
                let f_at = get(&fmu, &mut i, "tendon.force");
                if drive == 1 {
                    assert_eq!(f_at, 1200.0);
                } else {
                    assert!(f_at > 1000.0, "{f_at}");
                }
                let (_, forces) = trajectory(&fmu, &mut i, "tendon.force", 0.5, h);
                assert!(
                    forces.iter().all(|f| *f == f_at),
                    "drive {drive}: F_AT moved"
                );
                let mut i = excited_and_loaded(&fmu, drive, preset);
                let (t, x1) = trajectory(&fmu, &mut i, "mtu.displacement", 0.5, h);
                let (lambda, mu) = (k2 / b, 1.0 / 0.010);
                let expected: Vec<f64> = t
                    .iter()
                    .map(|t| {
                        (f_at - F_MAX) / k2 * (1.0 - (-lambda * t).exp())
                            + F_MAX / b * ((-mu * t).exp() - (-lambda * t).exp()) / (lambda - mu)
                            + f_at / k1
                    })
                    .collect();
                let e = max_relative_error(&x1, &expected);
                println!("force-driven excitation step, drive {drive}, {preset}, h = {h} s: max error {e:e}");
                assert!(
                    e <= TOLERANCE,
                    "drive {drive}, {preset}, h = {h}: error {e:e}"
                );
            }
        }
    }
}

/// Ramped excitations (fmi2SetRealInputDerivatives): up through 1 (clamped), down past
/// the activation and through 0, with the tendon going slack in the force drive: the
/// results at common points do not depend on the communication step, in both activation
/// forms (constant: exact pieces, to 1e-11; openSim: the adaptive method, to 1e-10).
#[test]
fn ramped_excitation_results_do_not_depend_on_the_step() {
    let fmu = open();
    // u(t) = 0.3 + 8t up to 0.15 s, then 1.5 − 16(t − 0.15)
    let u = |t: f64| {
        if t < 0.15 {
            (0.3 + 8.0 * t, 8.0)
        } else {
            (1.5 - 16.0 * (t - 0.15), -16.0)
        }
    };
    let f = |t: f64| (900.0 - 5000.0 * t, -5000.0);
    let (vu, vf) = (vr(&fmu, "muscle.excitation"), vr(&fmu, "tendon.forceIn"));
    for (form, drive, alpha, output) in [1, 2].into_iter().flat_map(|form| {
        [
            (form, 1, 1, "mtu.displacement"),
            (form, 2, 1, "tendon.force"),
            (form, 2, 3, "tendon.force"),
        ]
    }) {
        let run = |h: f64| {
            let mut i = initializing(&fmu, "ramp");
            set_int(&fmu, &mut i, "drive", drive);
            set_int(&fmu, &mut i, "tendon.alpha", alpha);
            set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
            set_int(&fmu, &mut i, "muscle.activationDynamics", form);
            if drive == 2 {
                set(&fmu, &mut i, "mtu.lengthChange", 0.002);
            }
            i.exit_initialization_mode().expect("exit init");
            let n = (0.3 / h).round() as usize;
            let mut y = vec![get(&fmu, &mut i, output)];
            for k in 0..n {
                let t = k as f64 * h;
                let ((u0, ru), (f0, rf)) = (u(t), f(t));
                i.set_real(&[vu], &[u0]).unwrap();
                i.set_real_input_derivatives(&[vu], &[1], &[ru]).unwrap();
                if drive == 1 {
                    i.set_real(&[vf], &[f0]).unwrap();
                    i.set_real_input_derivatives(&[vf], &[1], &[rf]).unwrap();
                }
                i.do_step(t, h).unwrap_or_else(|e| panic!("step {k}: {e}"));
                y.push(get(&fmu, &mut i, output));
            }
            y
        };
        let (fine, coarse) = (run(1e-3), run(0.05));
        let sampled: Vec<f64> = (0..coarse.len()).map(|k| fine[k * 50]).collect();
        let e = max_relative_error(&sampled, &coarse);
        println!(
            "ramped excitation, form {form}, drive {drive}, alpha {alpha}: h = 1e-3 vs 0.05 s, \
             max difference {e:e}"
        );
        let bound = if form == 1 { 1e-11 } else { 1e-10 };
        assert!(
            e <= bound,
            "form {form}, drive {drive}, alpha {alpha}: difference {e:e}"
        );
    }
}

// ---- the openSim activation form (muscle.activationDynamics = openSim) ----------------

/// Item `openSim` of `muscle.activationDynamics`.
const OPENSIM: i32 = 2;

/// The openSim form's step responses, through the C ABI, for h = 1e-4 … 0.05 s.
///
/// OpenSim's FirstOrderMuscleActivationDynamics clamps u and a to [a_min, 1] and takes
/// τ = τ_act·(0.5 + 1.5a) while u > a, else τ_deact/(0.5 + 1.5a). With u held, its
/// clamped value v is constant and a moves monotonically towards it, so τ keeps its
/// branch and da/dt = (v − a)/τ separates:
///
/// Rising (v > a): dt = τ_act·(0.5 + 1.5a)/(v − a)·da, and
/// (0.5 + 1.5a)/(v − a) = (0.5 + 1.5v)/(v − a) − 1.5, so from a0
///     t = τ_act·((0.5 + 1.5v)·ln((v − a0)/(v − a)) − 1.5·(a − a0)),
/// for the step up to u = 1: t = τ_act·(2·ln((1 − a0)/(1 − a)) − 1.5·(a − a0)).
/// Implicit in a; the test solves it by bisection (`common::opensim_activation`).
///
/// Falling (v < a; v = a_min for u ≤ a_min): da/dt = −(a − v)·(0.5 + 1.5a)/τ_deact.
/// Partial fractions:
///     1/((a − v)(0.5 + 1.5a)) = (1/(a − v) − 1.5/(0.5 + 1.5a))/(0.5 + 1.5v)
/// (the numerators: (0.5 + 1.5a) − 1.5·(a − v) = 0.5 + 1.5v), whose integral is
/// ln((a − v)/(0.5 + 1.5a))/(0.5 + 1.5v). So q = (a − v)/(0.5 + 1.5a) decays as
///     q(t) = q(a0)·e^(−(0.5 + 1.5v)·t/τ_deact),   a = (v + 0.5q)/(1 − 1.5q);
/// with a_min = 0 and u = 0: a/(0.5 + 1.5a) = (a0/(0.5 + 1.5a0))·e^(−t/(2τ_deact)).
///
/// Run in every way the stepper integrates a: alone (F_CE the input's), and with x2 as
/// one system (F_CE = F_max·a) in the force and the length drive.
#[test]
fn opensim_activation_step_up_and_down() {
    use common::opensim_activation::{falling, falling_to_zero, rising};
    let fmu = open();
    // (drive, muscle.activeForceSource)
    // (not activeForce: the FMU refuses an excitation F_CE would not follow)
    let ways = [(1, EXCITATION), (2, EXCITATION)];
    // a_min: the default (unset), and 0
    for a_min in [0.01, 0.0] {
        for (tau_act, tau_deact) in TIME_CONSTANTS {
            for h in [1e-4, 1e-3, 0.01, 0.05] {
                for (drive, source) in ways {
                    let mut i = initializing(&fmu, "openSim");
                    set_int(&fmu, &mut i, "drive", drive);
                    set_int(&fmu, &mut i, "muscle.activeForceSource", source);
                    set_int(&fmu, &mut i, "muscle.activationDynamics", OPENSIM);
                    if a_min != 0.01 {
                        set(&fmu, &mut i, "muscle.minimumActivation", a_min);
                    }
                    set_time_constants(&fmu, &mut i, (tau_act, tau_deact));
                    if drive == 1 {
                        set(&fmu, &mut i, "tendon.forceIn", 1000.0);
                    }
                    set(&fmu, &mut i, "muscle.excitation", 1.0);
                    i.exit_initialization_mode().expect("exit init");
                    let way = format!(
                        "a_min {a_min}, drive {drive}, source {source}, tau_act {tau_act}, h {h}"
                    );
                    // up: u = 1 from a(0) = a_min
                    let (t, a) = trajectory(&fmu, &mut i, "muscle.activation", 0.3, h);
                    assert_eq!(a[0], a_min, "{way}: a(0)");
                    let expected: Vec<f64> =
                        t.iter().map(|t| rising(*t, a_min, 1.0, tau_act)).collect();
                    let up = max_relative_error(&a, &expected);
                    // down: u = 0 (clamped to a_min) from t = 0.3 s, from the a the closed
                    // form has there (1 − 1.4e-7 with τ_act = 10 ms: near a = 1, τ is 2τ_act)
                    let a0 = rising(0.3, a_min, 1.0, tau_act);
                    set(&fmu, &mut i, "muscle.excitation", 0.0);
                    let (t, a) = steps_from(&fmu, &mut i, "muscle.activation", 0.3, 0.5, h);
                    let expected: Vec<f64> = t
                        .iter()
                        .map(|t| {
                            if a_min == 0.0 {
                                falling_to_zero(*t, a0, tau_deact)
                            } else {
                                falling(*t, a0, a_min, tau_deact)
                            }
                        })
                        .collect();
                    let down = max_relative_error(&a, &expected);
                    println!(
                        "openSim activation, {way}: step up max error {up:e}, step down {down:e}"
                    );
                    assert!(up <= TOLERANCE, "{way}: up, error {up:e}");
                    assert!(down <= TOLERANCE, "{way}: down, error {down:e}");
                }
            }
        }
    }
}

/// A general held excitation in the openSim form: up from a_min = 0.01 to u = 0.6,
/// then down to u = 0.3 (the closed forms of [`opensim_activation_step_up_and_down`]
/// with v = 0.6 and v = 0.3), with F_CE = F_max·a in the length drive.
#[test]
fn opensim_activation_held_excitation_up_and_down() {
    use common::opensim_activation::{falling, rising};
    let fmu = open();
    for h in [1e-4, 1e-3, 0.05] {
        let mut i = initializing(&fmu, "openSim");
        set_int(&fmu, &mut i, "drive", 2);
        set_int(&fmu, &mut i, "muscle.activeForceSource", EXCITATION);
        set_int(&fmu, &mut i, "muscle.activationDynamics", OPENSIM);
        set(&fmu, &mut i, "muscle.excitation", 0.6);
        i.exit_initialization_mode().expect("exit init");
        let (t, a) = trajectory(&fmu, &mut i, "muscle.activation", 0.1, h);
        let expected: Vec<f64> = t.iter().map(|t| rising(*t, 0.01, 0.6, 0.010)).collect();
        let up = max_relative_error(&a, &expected);
        let a0 = a.last().copied().unwrap_or_default();
        let exact0 = rising(0.1, 0.01, 0.6, 0.010);
        set(&fmu, &mut i, "muscle.excitation", 0.3);
        let (t, a) = steps_from(&fmu, &mut i, "muscle.activation", 0.1, 0.3, h);
        let expected: Vec<f64> = t.iter().map(|t| falling(*t, exact0, 0.3, 0.040)).collect();
        let down = max_relative_error(&a, &expected);
        println!("openSim activation, u = 0.6 then 0.3, h {h}: max error up {up:e}, down {down:e} (a(0.1 s) = {a0})");
        assert!(up <= TOLERANCE, "h {h}: up, error {up:e}");
        assert!(down <= TOLERANCE, "h {h}: down, error {down:e}");
    }
}

/// Steps from `start` for `duration` s with step `h`, sampling `output` at every
/// point; the times are measured from `start`.
fn steps_from(
    fmu: &Fmu,
    i: &mut Instance,
    output: &str,
    start: f64,
    duration: f64,
    h: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = (duration / h).round() as usize;
    let (mut t, mut y) = (vec![0.0], vec![get(fmu, i, output)]);
    for k in 0..n {
        i.do_step(start + k as f64 * h, h)
            .unwrap_or_else(|e| panic!("step {k}: {e}"));
        t.push((k + 1) as f64 * h);
        y.push(get(fmu, i, output));
    }
    (t, y)
}
