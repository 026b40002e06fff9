//! The closed-form responses of MODEL.md §4 through the C ABI of the real
//! shared library, for communication steps of 1e-4 s and 0.05 s, the FMU's
//! defaults and thesis presets: max error ≤ 1e-9 of the signal's range.
//! The references are the formulas, with b, k1, k2 typed in from the thesis
//! table (not read back from the FMU), so a wrong preset would fail too.

mod common;
use common::*;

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
