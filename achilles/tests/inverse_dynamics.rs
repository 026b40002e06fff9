//! The inverse-dynamics drive through the C ABI against OpenSim's inverse
//! dynamics of subject01's walk (right foot, 151 frames at 60 Hz), docs/model.md §2
//! and §6. The reference is the stored OpenSim result, not our own formula.

mod common;
use common::*;
use harness::importer::{Fmu, Instance};
use harness::recordings::Recording;
use std::path::PathBuf;

const TSV: &str =
    "data/opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv";

/// FMU input ← TSV column.
const MAPPING: [(&str, &str); 12] = [
    ("grf.x", "grf_r_fx_N"),
    ("grf.y", "grf_r_fy_N"),
    ("cop.x", "cop_r_x_m"),
    ("cop.y", "cop_r_y_m"),
    ("grf.torque", "grf_r_torque_z_Nm"),
    ("ankle.x", "ankle_r_x_m"),
    ("ankle.y", "ankle_r_y_m"),
    ("foot.angle", "foot_r_angle_rad"),
    ("foot.omega", "foot_r_omega_radps"),
    ("foot.alpha", "foot_r_alpha_radps2"),
    ("foot.com.ax", "foot_r_com_ax_mps2"),
    ("foot.com.ay", "foot_r_com_ay_mps2"),
];

fn trial() -> Recording {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(TSV);
    Recording::read(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Plays the trial back sample by sample with first-order input derivatives
/// and returns `outputs` at every sample time.
fn play(fmu: &Fmu, setup: impl Fn(&mut Instance), outputs: &[&str]) -> Vec<Vec<f64>> {
    let rec = trial();
    let columns: Vec<&[f64]> = MAPPING
        .iter()
        .map(|(_, c)| rec.column(c).expect("column"))
        .collect();
    let vrs: Vec<u32> = MAPPING.iter().map(|(n, _)| vr(fmu, n)).collect();
    let out_vrs: Vec<u32> = outputs.iter().map(|n| vr(fmu, n)).collect();
    let t = &rec.time;
    let mut i = fmu.instantiate("walk", false).unwrap();
    i.setup_experiment(None, t[0], None).unwrap();
    i.enter_initialization_mode().unwrap();
    set_int(fmu, &mut i, "drive", 3);
    setup(&mut i);
    let at = |k: usize| columns.iter().map(|c| c[k]).collect::<Vec<f64>>();
    i.set_real(&vrs, &at(0)).unwrap();
    i.exit_initialization_mode().unwrap();
    let mut values = vec![0.0; outputs.len()];
    let mut result = vec![Vec::new(); outputs.len()];
    let mut record = |i: &mut Instance, result: &mut Vec<Vec<f64>>| {
        i.get_real(&out_vrs, &mut values).unwrap();
        result.iter_mut().zip(&values).for_each(|(r, v)| r.push(*v));
    };
    record(&mut i, &mut result);
    for k in 0..t.len() - 1 {
        let h = t[k + 1] - t[k];
        let slopes: Vec<f64> = columns.iter().map(|c| (c[k + 1] - c[k]) / h).collect();
        i.set_real(&vrs, &at(k)).unwrap();
        i.set_real_input_derivatives(&vrs, &vec![1; vrs.len()], &slopes)
            .unwrap();
        i.do_step(t[k], h).unwrap();
        record(&mut i, &mut result);
    }
    result
}

fn errors(actual: &[f64], reference: &[f64]) -> (f64, f64) {
    let n = actual.len() as f64;
    let sq: f64 = actual
        .iter()
        .zip(reference)
        .map(|(a, r)| (a - r).powi(2))
        .sum();
    let max = actual
        .iter()
        .zip(reference)
        .map(|(a, r)| (a - r).abs())
        .fold(0.0, f64::max);
    ((sq / n).sqrt(), max)
}

#[test]
fn explicit_foot_matches_opensim_within_0_05_nm() {
    let fmu = open();
    let out = play(&fmu, |_| {}, &["ankle.moment"]);
    let reference = trial();
    let reference = reference
        .column("ankle_angle_r_moment_opensimID_Nm")
        .unwrap();
    assert_eq!(out[0].len(), 151);
    let (rms, max) = errors(&out[0], reference);
    println!("explicit foot: RMS {rms:.4} N.m, max {max:.4} N.m over 151 frames");
    assert!(max <= 0.05, "max error {max} N.m");
}

#[test]
fn winter_foot_matches_opensim_within_its_bounds() {
    let fmu = open();
    let out = play(
        &fmu,
        |i| {
            set_int(&fmu, i, "anthropometry", 2);
            set(&fmu, i, "body.mass", 72.6);
            // MTP joint minus ankle centre in calcn_r (derived_right_foot_parameters.json)
            set(&fmu, i, "foot.toe.x", 0.183642 - 0.05433);
            set(&fmu, i, "foot.toe.y", -0.0020542 - 0.04673);
        },
        &["ankle.moment"],
    );
    let reference = trial();
    let (rms, max) = errors(
        &out[0],
        reference
            .column("ankle_angle_r_moment_opensimID_Nm")
            .unwrap(),
    );
    println!("Winter foot: RMS {rms:.3} N.m, max {max:.3} N.m");
    assert!(rms <= 0.5 && max <= 1.5, "RMS {rms}, max {max}");
}

#[test]
fn tendon_force_is_the_plantarflexion_moment_over_the_lever() {
    let fmu = open();
    let preset = preset_item("V1_right_plantarflexion");
    for (lever, expected_arm) in [(1, 0.05), (2, 0.05433)] {
        let out = play(
            &fmu,
            |i| {
                set_int(&fmu, i, "preset", preset);
                set_int(&fmu, i, "tendon.lever", lever);
            },
            &[
                "ankle.moment",
                "tendon.force",
                "tendon.leverArm",
                "tendon.elongation",
                "tendon.strain",
            ],
        );
        let (moment, force, arm) = (&out[0], &out[1], &out[2]);
        let peak_moment = moment.iter().copied().fold(f64::INFINITY, f64::min);
        let (k, peak_force) = force
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0), |b, (k, f)| if f > b.1 { (k, f) } else { b });
        assert!(
            (arm[k] - expected_arm).abs() < 1e-12,
            "lever arm {}",
            arm[k]
        );
        let expected = -peak_moment / expected_arm;
        assert!(
            (peak_force - expected).abs() <= 1e-9 * expected,
            "{peak_force} vs {expected}"
        );
        // V1 right plantarflexion: linear tendon, k1 = 36 N/mm, l_AT0 = 171.7 mm
        assert!((out[3][k] - peak_force / 36_000.0).abs() <= 1e-12 * out[3][k].abs().max(1.0));
        assert!((out[4][k] - out[3][k] / 0.1717).abs() <= 1e-12);
        // dorsiflexing moments leave the tendon slack
        for (m, f) in moment.iter().zip(force) {
            if *m > 0.0 {
                assert_eq!(*f, 0.0);
            }
        }
    }
}

/// A set of foot.angle stores it and the foot's turn is computed where it is
/// first used (the step, an output, a saved state): a second set of every input
/// (fmi2SetReal's fast path) turns the foot exactly as one set of those values
/// does, in the outputs, in the step and in a state serialized before either
/// (the turn of the first values computed in between, by their outputs).
#[test]
fn a_foot_angle_set_again_turns_the_foot_as_one_set_does() {
    let fmu = open();
    let vrs: Vec<u32> = MAPPING.iter().map(|(n, _)| vr(&fmu, n)).collect();
    let first: Vec<f64> = (0..12).map(|k| 0.5 - 0.03 * k as f64).collect();
    // (ground reaction 700 N up, the foot at 0.3 rad)
    let mut second: Vec<f64> = (0..12).map(|k| 0.02 * k as f64).collect();
    second[1] = 700.0;
    second[7] = 0.3;
    let outputs: Vec<u32> = ["ankle.moment", "ankle.force.x", "ankle.force.y"]
        .iter()
        .map(|n| vr(&fmu, n))
        .collect();
    let instance = |name: &str, sets: &[&[f64]]| {
        let mut i = initializing(&fmu, name);
        set_int(&fmu, &mut i, "drive", 3);
        i.exit_initialization_mode().unwrap();
        for values in sets {
            i.set_real(&vrs, values).unwrap();
        }
        i
    };
    let read = |i: &mut Instance| {
        let mut v = vec![0.0; outputs.len()];
        i.get_real(&outputs, &mut v).unwrap();
        v
    };
    let mut once = instance("once", &[&second]);
    let mut twice = instance("twice", &[&first]);
    // (the outputs of the first values turn the foot by them)
    assert_ne!(read(&mut twice), read(&mut once));
    twice.set_real(&vrs, &second).unwrap();
    // a state saved with the turn not yet computed, restored into a third instance
    let saved = twice.get_fmu_state().unwrap();
    let bytes = twice.serialize_fmu_state(&saved).unwrap();
    let mut restored = instance("restored", &[]);
    let state = restored.deserialize_fmu_state(&bytes).unwrap();
    restored.set_fmu_state(&state).unwrap();
    let expected = read(&mut once);
    assert!(
        expected.iter().all(|v| v.is_finite() && *v != 0.0),
        "{expected:?}"
    );
    assert_eq!(read(&mut twice), expected);
    assert_eq!(read(&mut restored), expected);
    for i in [&mut once, &mut twice, &mut restored] {
        i.do_step(0.0, 0.01).unwrap();
    }
    let expected = read(&mut once);
    assert_eq!(read(&mut twice), expected);
    assert_eq!(read(&mut restored), expected);
}
