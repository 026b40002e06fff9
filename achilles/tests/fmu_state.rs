//! FMU state, reset and several instances: results round-trip bit for bit.

mod common;
use common::*;
use harness::importer::Fmu;

/// Steps `n` steps of 10 ms from `t0`, returning the tendon force after each.
fn steps(fmu: &Fmu, i: &mut harness::importer::Instance, t0: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            i.do_step(t0 + k as f64 * 0.01, 0.01).unwrap();
            get(fmu, i, "tendon.force")
        })
        .collect()
}

fn length_driven<'a>(fmu: &'a Fmu, name: &str, alpha: i32) -> harness::importer::Instance<'a> {
    let mut i = initializing(fmu, name);
    set_int(fmu, &mut i, "drive", 2);
    set_int(fmu, &mut i, "tendon.alpha", alpha);
    set(fmu, &mut i, "mtu.lengthChange", 0.003);
    set(fmu, &mut i, "muscle.activeForce", 40.0);
    i.exit_initialization_mode().unwrap();
    i
}

#[test]
fn get_and_set_fmu_state_round_trips_exactly() {
    let fmu = open();
    let mut i = length_driven(&fmu, "state", 3);
    steps(&fmu, &mut i, 0.0, 30);
    let saved = i.get_fmu_state().unwrap();
    let first = steps(&fmu, &mut i, 0.3, 30);
    i.set_fmu_state(&saved).unwrap();
    let again = steps(&fmu, &mut i, 0.3, 30);
    assert_eq!(first, again);
    i.free_fmu_state(saved).unwrap();
}

#[test]
fn serialized_state_restores_into_another_instance() {
    let fmu = open();
    let mut a = length_driven(&fmu, "a", 2);
    steps(&fmu, &mut a, 0.0, 20);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let expected = steps(&fmu, &mut a, 0.2, 20);

    let mut b = length_driven(&fmu, "b", 1); // other parameters: the state carries them
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).unwrap();
    assert_eq!(steps(&fmu, &mut b, 0.2, 20), expected);

    // damaged bytes are refused with a message, not trusted
    for (damaged, expected_text) in [
        (bytes[..bytes.len() - 1].to_vec(), "truncated"),
        (
            [b"NOTFMI2s".as_slice(), &bytes[8..]].concat(),
            "does not start with the FMU state marker",
        ),
        (bytes[..10].to_vec(), "truncated"),
    ] {
        let mut c = length_driven(&fmu, "c", 1);
        let err = c
            .deserialize_fmu_state(&damaged)
            .expect_err("damaged state");
        assert!(err.to_string().contains(expected_text), "{err}");
    }
}

#[test]
fn reset_gives_the_results_of_a_fresh_instance() {
    let fmu = open();
    let mut fresh = length_driven(&fmu, "fresh", 3);
    let expected = steps(&fmu, &mut fresh, 0.0, 40);
    let mut reused = length_driven(&fmu, "reused", 3);
    steps(&fmu, &mut reused, 0.0, 17);
    reused.reset().unwrap();
    reused.setup_experiment(None, 0.0, None).unwrap();
    reused.enter_initialization_mode().unwrap();
    set_int(&fmu, &mut reused, "drive", 2);
    set_int(&fmu, &mut reused, "tendon.alpha", 3);
    set(&fmu, &mut reused, "mtu.lengthChange", 0.003);
    set(&fmu, &mut reused, "muscle.activeForce", 40.0);
    reused.exit_initialization_mode().unwrap();
    assert_eq!(steps(&fmu, &mut reused, 0.0, 40), expected);
}

/// Eight different instances: (alpha, stretch) of each.
fn configuration(k: usize) -> (i32, f64) {
    (1 + (k % 3) as i32, 0.002 + 0.0005 * k as f64)
}

fn configured<'a>(fmu: &'a Fmu, name: &str, k: usize) -> harness::importer::Instance<'a> {
    let (alpha, stretch) = configuration(k);
    let mut i = initializing(fmu, name);
    set_int(fmu, &mut i, "drive", 2);
    set_int(fmu, &mut i, "tendon.alpha", alpha);
    set(fmu, &mut i, "mtu.lengthChange", stretch);
    set(fmu, &mut i, "muscle.activeForce", 40.0);
    i.exit_initialization_mode().unwrap();
    i
}

#[test]
fn interleaved_and_threaded_instances_match_each_alone() {
    let fmu = open();
    let alone: Vec<Vec<f64>> = (0..8)
        .map(|k| {
            let mut i = configured(&fmu, "alone", k);
            steps(&fmu, &mut i, 0.0, 50)
        })
        .collect();

    // interleaved, one step each in turn
    let mut instances: Vec<_> = (0..8).map(|k| configured(&fmu, "interleaved", k)).collect();
    let mut interleaved = vec![Vec::new(); 8];
    for k in 0..50 {
        for (i, out) in instances.iter_mut().zip(interleaved.iter_mut()) {
            i.do_step(k as f64 * 0.01, 0.01).unwrap();
            out.push(get(&fmu, i, "tendon.force"));
        }
    }
    assert_eq!(interleaved, alone);

    // concurrently, eight threads, one instance each: bit-identical
    let threaded: Vec<Vec<f64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|k| {
                let fmu = &fmu;
                s.spawn(move || {
                    let mut i = configured(fmu, "thread", k);
                    steps(fmu, &mut i, 0.0, 50)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(threaded, alone);
}

/// Inverse dynamics with the foot turning along its ramp (the FMU follows the foot's
/// rotation by small turns, not by sin and cos of the angle): a serialized state
/// restored into another instance continues bit for bit.
#[test]
fn a_restored_turning_foot_continues_exactly() {
    let fmu = open();
    let start = |name: &str| {
        let mut i = initializing(&fmu, name);
        set_int(&fmu, &mut i, "drive", 3);
        for (input, value) in [
            ("grf.x", 120.0),
            ("grf.y", 700.0),
            ("cop.x", 0.10),
            ("cop.y", -0.08),
            ("ankle.y", 0.0),
            ("foot.angle", 0.2),
        ] {
            set(&fmu, &mut i, input, value);
        }
        i.exit_initialization_mode().unwrap();
        let angle = vr(&fmu, "foot.angle");
        i.set_real_input_derivatives(&[angle], &[1], &[-3.0])
            .unwrap();
        i
    };
    let run = |i: &mut harness::importer::Instance, t0: f64| -> Vec<[f64; 2]> {
        (0..25)
            .map(|k| {
                i.do_step(t0 + k as f64 * 0.004, 0.004).unwrap();
                [get(&fmu, i, "ankle.moment"), get(&fmu, i, "tendon.force")]
            })
            .collect()
    };
    let mut a = start("a");
    run(&mut a, 0.0);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let expected = run(&mut a, 0.1);
    assert!(
        expected[0][0] != expected[24][0],
        "the moment changes as the foot turns"
    );
    let mut b = start("b");
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).unwrap();
    assert_eq!(run(&mut b, 0.1), expected);
}

/// The activation is part of the FMU state: restored in the same or another instance it
/// continues exactly, and a damaged one is refused naming it; in both activation forms.
#[test]
fn the_activation_round_trips_through_the_fmu_state() {
    let fmu = open();
    // muscle.activationDynamics: constant, openSim
    for form in [1, 2] {
        the_activation_round_trips_in(&fmu, form);
    }
}

fn the_activation_round_trips_in(fmu: &Fmu, form: i32) {
    let excited = |name: &str| {
        let mut i = initializing(fmu, name);
        set_int(fmu, &mut i, "drive", 2);
        set_int(fmu, &mut i, "muscle.activeForceSource", 2);
        set_int(fmu, &mut i, "muscle.activationDynamics", form);
        set(fmu, &mut i, "muscle.excitation", 0.8);
        i.exit_initialization_mode().unwrap();
        i
    };
    let mut a = excited("a");
    steps(fmu, &mut a, 0.0, 3);
    let activation = get(fmu, &mut a, "muscle.activation");
    assert!(activation > 0.5 && activation < 0.8, "{activation}");
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let expected = steps(fmu, &mut a, 0.03, 10);
    a.set_fmu_state(&state).unwrap();
    assert_eq!(get(fmu, &mut a, "muscle.activation"), activation);
    assert_eq!(steps(fmu, &mut a, 0.03, 10), expected);

    let mut b = excited("b");
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).unwrap();
    assert_eq!(get(fmu, &mut b, "muscle.activation"), activation);
    assert_eq!(steps(fmu, &mut b, 0.03, 10), expected);

    // the activation's bytes (its value occurs once in the state) made NaN
    let pattern = activation.to_le_bytes();
    let at: Vec<usize> = (0..bytes.len() - 8)
        .filter(|&k| bytes[k..k + 8] == pattern)
        .collect();
    assert_eq!(at.len(), 1, "{at:?}");
    let mut damaged = bytes.clone();
    damaged[at[0]..at[0] + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    let mut c = excited("c");
    let err = c
        .deserialize_fmu_state(&damaged)
        .expect_err("a NaN activation");
    assert!(err.to_string().contains("muscle.activation = NaN"), "{err}");
}
