//! `drive = auto` and the refusal of unused inputs, through the C ABI of the
//! real shared library: auto runs the one drive whose inputs were given (the
//! same numbers as that drive set explicitly), the force drive at rest when
//! none was, and fmi2Error naming the inputs and `drive` when several were;
//! `drive.used` tells which ran; an input the configuration does not read is
//! refused by name unless it is at its start value.

mod common;
use common::*;
use harness::importer::{Fmu, Instance};

const FORCE: i32 = 1;
const LENGTH: i32 = 2;
const INVERSE_DYNAMICS: i32 = 3;
const JOINT: i32 = 4;
const AUTO: i32 = 5;

fn get_int(fmu: &Fmu, instance: &mut Instance, name: &str) -> i32 {
    let mut v = [0];
    instance
        .get_integer(&[vr(fmu, name)], &mut v)
        .unwrap_or_else(|e| panic!("get {name}: {e}"));
    v[0]
}

/// Every message the instance logged, one per line.
fn log(instance: &Instance) -> String {
    let lines: Vec<String> = instance.messages().into_iter().map(|m| m.message).collect();
    lines.join("\n")
}

/// The input values that drive each drive away from rest (a stance-like
/// ground reaction in front of the ankle for the inverse dynamics).
fn inputs_of(drive: i32) -> &'static [(&'static str, f64)] {
    match drive {
        FORCE => &[("tendon.forceIn", 800.0)],
        LENGTH => &[("mtu.lengthChange", 0.004)],
        INVERSE_DYNAMICS => &[("grf.y", 700.0), ("cop.x", 0.12), ("ankle.y", 0.08)],
        _ => &[("ankle.angle", 0.15)],
    }
}

/// Instance with `drive` (None: the default) and the inputs of `inputs`,
/// initialized, and its tendon force after 50 steps of 1 ms.
fn run(fmu: &Fmu, drive: Option<i32>, inputs: i32) -> (i32, f64, String) {
    let mut i = initializing(fmu, "drive");
    if let Some(d) = drive {
        set_int(fmu, &mut i, "drive", d);
    }
    for (name, value) in inputs_of(inputs) {
        set(fmu, &mut i, name, *value);
    }
    i.exit_initialization_mode().expect("exit init");
    let used = get_int(fmu, &mut i, "drive.used");
    let (_, force) = trajectory(fmu, &mut i, "tendon.force", 0.05, 1e-3);
    (used, force[force.len() - 1], log(&i))
}

#[test]
fn auto_runs_the_drive_whose_inputs_were_given_exactly_as_that_drive() {
    let fmu = open();
    let mut i = initializing(&fmu, "default");
    let mut v = [0];
    i.get_integer(&[vr(&fmu, "drive")], &mut v).unwrap();
    assert_eq!(v[0], AUTO, "the default drive");
    for drive in [FORCE, LENGTH, INVERSE_DYNAMICS, JOINT] {
        let (used, auto, message) = run(&fmu, None, drive);
        let (used_explicit, explicit, _) = run(&fmu, Some(drive), drive);
        assert_eq!((used, used_explicit), (drive, drive));
        assert!(auto > 10.0, "drive {drive}: tendon force {auto} N");
        assert_eq!(auto.to_bits(), explicit.to_bits(), "drive {drive}");
        assert!(
            message.contains("drive = auto: ") && message.contains(inputs_of(drive)[0].0),
            "{message}"
        );
    }
}

#[test]
fn auto_without_any_drive_input_is_the_force_drive_at_rest_and_says_so() {
    let fmu = open();
    let mut i = initializing(&fmu, "rest");
    // a generic master sets every input to its start value: that gives none
    for name in [
        "tendon.forceIn",
        "grf.x",
        "ankle.angle",
        "muscle.activeForce",
    ] {
        set(&fmu, &mut i, name, 0.0);
    }
    set(&fmu, &mut i, "muscle.activeForce", 50.0);
    i.exit_initialization_mode().expect("exit init");
    assert_eq!(get_int(&fmu, &mut i, "drive.used"), FORCE);
    assert!(
        log(&i).contains("no drive's input was given"),
        "{}",
        log(&i)
    );
    let (_, force) = trajectory(&fmu, &mut i, "tendon.force", 0.01, 1e-3);
    assert!(force.iter().all(|f| *f == 0.0), "{force:?}");
}

#[test]
fn auto_with_the_inputs_of_two_drives_is_an_error_naming_them_and_drive() {
    let fmu = open();
    let mut i = initializing(&fmu, "mixed");
    set(&fmu, &mut i, "grf.x", 100.0);
    set(&fmu, &mut i, "grf.y", 700.0);
    set(&fmu, &mut i, "tendon.forceIn", 300.0);
    assert!(i.exit_initialization_mode().is_err());
    let message = log(&i);
    assert!(
        message
            .contains("tendon.forceIn (force) and grf.x, grf.y (inverseDynamics) were both given")
            && message.contains("set drive (force or inverseDynamics)"),
        "{message}"
    );
}

#[test]
fn an_input_the_drive_does_not_use_is_refused_by_name_unless_at_its_start() {
    let fmu = open();
    // given before initialization with an explicit drive: refused when it is fixed
    let mut i = initializing(&fmu, "early");
    set_int(&fmu, &mut i, "drive", FORCE);
    set(&fmu, &mut i, "grf.x", 100.0);
    assert!(i.exit_initialization_mode().is_err());
    assert!(
        log(&i).contains(
            "grf.x = 100 is not used with drive = force: set drive = inverseDynamics (or auto)"
        ),
        "{}",
        log(&i)
    );
    // after initialization: fmi2SetReal itself refuses it, and its derivative
    // (each an fmi2Error, which ends the instance: one instance each)
    let grf_x = vr(&fmu, "grf.x");
    let late = |name| {
        let mut i = initializing(&fmu, name);
        set_int(&fmu, &mut i, "drive", FORCE);
        i.exit_initialization_mode().expect("exit init");
        i.set_real(&[grf_x], &[0.0])
            .expect("the start value is legal");
        i.set_real_input_derivatives(&[grf_x], &[1], &[0.0])
            .expect("a zero rate too");
        i.do_step(0.0, 1e-3).expect("a step");
        i
    };
    let mut i = late("late");
    assert!(i.set_real(&[grf_x], &[5.0]).is_err());
    assert_eq!(
        get(&fmu, &mut i, "grf.x"),
        0.0,
        "the refused value was not taken"
    );
    assert!(log(&i).contains("grf.x = 5 is not used with drive = force"));
    let mut i = late("late rate");
    assert!(i
        .set_real_input_derivatives(&[grf_x], &[1], &[2.0])
        .is_err());
    assert!(
        log(&i).contains("the derivative of grf.x = 2 is not used with drive = force"),
        "{}",
        log(&i)
    );
    // with auto, the message says what auto chose
    let mut i = initializing(&fmu, "auto");
    set(&fmu, &mut i, "mtu.lengthChange", 0.001);
    i.exit_initialization_mode().expect("exit init");
    // drive.used is the model's to compute
    assert!(i.set_integer(&[vr(&fmu, "drive.used")], &[FORCE]).is_err());
    assert!(log(&i).contains("drive.used is a calculated parameter"));
    let mut i = initializing(&fmu, "auto");
    set(&fmu, &mut i, "mtu.lengthChange", 0.001);
    i.exit_initialization_mode().expect("exit init");
    assert!(i.set_real(&[vr(&fmu, "tendon.forceIn")], &[10.0]).is_err());
    assert!(
        log(&i).contains("tendon.forceIn = 10 is not used with drive = auto, which chose length"),
        "{}",
        log(&i)
    );
}

#[test]
fn the_knee_and_the_active_force_inputs_are_refused_where_they_move_nothing() {
    let fmu = open();
    let cases: [(&str, &str, i32, &str); 4] = [
        // (input, parameter, its value, what the message names)
        ("knee.angle", "mtu.geometry", 1, "mtu.geometry = momentArm"),
        (
            "muscle.excitation",
            "muscle.activeForceSource",
            1,
            "muscle.activeForceSource = activeForce",
        ),
        (
            "muscle.activeForce",
            "muscle.activeForceSource",
            2,
            "muscle.activeForceSource = excitation",
        ),
        ("knee.angle", "mtu.geometry", 2, ""),
    ];
    for (input, parameter, value, refusal) in cases {
        let mut i = initializing(&fmu, input);
        set_int(&fmu, &mut i, "drive", JOINT);
        set_int(&fmu, &mut i, parameter, value);
        i.exit_initialization_mode().expect("exit init");
        let result = i.set_real(&[vr(&fmu, input)], &[0.3]);
        if refusal.is_empty() {
            result.expect("the knee moves the gait2354 path");
        } else {
            assert!(result.is_err(), "{input} with {parameter} = {value}");
            let expected = format!("{input} = 0.3 is not used with {refusal}");
            assert!(log(&i).contains(&expected), "{}", log(&i));
        }
    }
}

#[test]
fn a_restored_state_keeps_the_drive_chosen_and_the_refusals() {
    let fmu = open();
    let mut i = initializing(&fmu, "state");
    set(&fmu, &mut i, "grf.y", 700.0);
    i.exit_initialization_mode().expect("exit init");
    let bytes = {
        let state = i.get_fmu_state().expect("state");
        i.serialize_fmu_state(&state).expect("serialize")
    };
    let mut j = initializing(&fmu, "restored");
    j.exit_initialization_mode().expect("exit init");
    assert_eq!(get_int(&fmu, &mut j, "drive.used"), FORCE);
    let state = j.deserialize_fmu_state(&bytes).expect("deserialize");
    j.set_fmu_state(&state).expect("restore");
    assert_eq!(get_int(&fmu, &mut j, "drive.used"), INVERSE_DYNAMICS);
    j.set_real(&[vr(&fmu, "grf.x")], &[1.0])
        .expect("an input of the drive");
    assert!(j.set_real(&[vr(&fmu, "tendon.forceIn")], &[1.0]).is_err());
}
