//! Physical sanity: the FMU says so (fmi2Warning with a message) when the
//! tendon strain rises above a settable threshold and when the inverse
//! dynamics sees a ground reaction acting off the foot — once per excursion,
//! never silently.

mod common;
use common::*;
use harness::importer::Status;

#[test]
fn strain_above_the_threshold_is_reported_once_per_excursion() {
    let fmu = open();
    let mut i = initializing(&fmu, "strain");
    // V1 right plantarflexion: k1 = 36 N/mm, l_AT0 = 171.7 mm; 1 kN strains it 16.2 %
    set_int(
        &fmu,
        &mut i,
        "preset",
        preset_item("V1_right_plantarflexion"),
    );
    i.exit_initialization_mode().unwrap();
    let force = vr(&fmu, "tendon.forceIn");
    let mut statuses = Vec::new();
    for (k, f) in [1000.0, 1000.0, 100.0, 1000.0].into_iter().enumerate() {
        i.set_real(&[force], &[f]).unwrap();
        i.take_messages();
        statuses.push(i.do_step(k as f64 * 0.01, 0.01).unwrap());
        let messages = i.take_messages();
        if statuses[k] == Status::Warning {
            let text = &messages.last().expect("a message").message;
            assert!(
                text.contains("tendon strain is 16.18 %, above tendon.strainWarning = 10.00 %"),
                "{text}"
            );
        }
    }
    // rises (warn), stays (quiet), falls to 1.6 % (quiet), rises again (warn)
    assert_eq!(
        statuses,
        [Status::Warning, Status::Ok, Status::Ok, Status::Warning]
    );
    assert!((get(&fmu, &mut i, "tendon.strain") - 1000.0 / 36_000.0 / 0.1717).abs() < 1e-12);

    // the threshold is a parameter
    let mut i = initializing(&fmu, "strain");
    set_int(
        &fmu,
        &mut i,
        "preset",
        preset_item("V1_right_plantarflexion"),
    );
    set(&fmu, &mut i, "tendon.strainWarning", 0.2);
    i.exit_initialization_mode().unwrap();
    i.set_real(&[force], &[1000.0]).unwrap();
    assert_eq!(i.do_step(0.0, 0.01).unwrap(), Status::Ok);
}

#[test]
fn a_ground_reaction_off_the_foot_is_reported() {
    let fmu = open();
    let mut i = initializing(&fmu, "contact");
    set_int(&fmu, &mut i, "drive", 3);
    i.exit_initialization_mode().unwrap();
    let names = ["grf.y", "cop.x", "ankle.x", "ankle.y"];
    let vrs: Vec<u32> = names.iter().map(|n| vr(&fmu, n)).collect();
    // under the foot: quiet
    i.set_real(&vrs, &[600.0, 0.10, 0.0, 0.08]).unwrap();
    assert_eq!(i.do_step(0.0, 0.01).unwrap(), Status::Ok);
    // half a metre in front of the ankle: reported
    i.set_real(&vrs, &[600.0, 0.50, 0.0, 0.08]).unwrap();
    i.take_messages();
    assert_eq!(i.do_step(0.01, 0.01).unwrap(), Status::Warning);
    let text = i.take_messages().pop().expect("a message").message;
    assert!(
        text.contains("a ground reaction of 600.0 N acts 0.506 m from the ankle"),
        "{text}"
    );
    // swing with no force: quiet, wherever the CoP column says
    i.set_real(&vrs, &[0.0, 0.50, 0.0, 0.08]).unwrap();
    assert_eq!(i.do_step(0.02, 0.01).unwrap(), Status::Ok);
}

#[test]
fn an_excitation_outside_zero_to_one_is_clamped_and_said_so_once() {
    let fmu = open();
    let mut i = initializing(&fmu, "excitation");
    set_int(&fmu, &mut i, "muscle.activeForceSource", 2);
    i.exit_initialization_mode().unwrap();
    let u = vr(&fmu, "muscle.excitation");
    i.take_messages();
    assert_eq!(i.set_real(&[u], &[1.25]).unwrap(), Status::Warning);
    let text = i
        .take_messages()
        .iter()
        .map(|m| m.message.clone())
        .collect::<Vec<_>>()
        .join(" | ");
    assert!(
        text.contains(
            "muscle.excitation = 1.25 is outside [0, 1]: the activation dynamics clamp it to 1"
        ),
        "{text}"
    );
    // once per instance
    assert_eq!(i.set_real(&[u], &[-0.5]).unwrap(), Status::Ok);
    assert_eq!(i.set_real(&[u], &[1.25]).unwrap(), Status::Ok);
    // the set value is kept as given, and the dynamics use 1: a = 1 − e^(−t/τ_act)
    assert_eq!(get(&fmu, &mut i, "muscle.excitation"), 1.25);
    i.do_step(0.0, 0.01).unwrap();
    let a = get(&fmu, &mut i, "muscle.activation");
    assert!((a - (1.0 - (-1.0_f64).exp())).abs() < 1e-15, "{a}");
    // a time constant of 0 is refused by name
    let mut i = initializing(&fmu, "tau");
    let e = i
        .set_real(&[vr(&fmu, "muscle.deactivationTime")], &[0.0])
        .expect_err("zero");
    assert!(
        e.messages
            .join(" ")
            .contains("muscle.deactivationTime = 0 is invalid: it must be finite and > 0 s"),
        "{e:?}"
    );
}

/// The openSim activation form's minimum activation is refused outside [0, 1) by name,
/// whichever form is chosen; the form starts the activation there, and says so.
#[test]
fn the_minimum_activation_is_refused_outside_zero_to_one() {
    let fmu = open();
    for form in [1, 2] {
        for bad in [1.0, -0.01, 1.5] {
            let mut i = initializing(&fmu, "a_min");
            set_int(&fmu, &mut i, "muscle.activationDynamics", form);
            let e = i
                .set_real(&[vr(&fmu, "muscle.minimumActivation")], &[bad])
                .expect_err("out of range");
            let text = e.messages.join(" ");
            // (below 0 the table's minimum refuses it first)
            let why = if bad < 0.0 {
                "is below its minimum 0"
            } else {
                "is invalid: it must be in [0, 1)"
            };
            assert!(
                text.contains(&format!("muscle.minimumActivation = {bad} {why}")),
                "form {form}: {e:?}"
            );
        }
    }
    let mut i = initializing(&fmu, "a_min");
    set_int(&fmu, &mut i, "muscle.activationDynamics", 2);
    set(&fmu, &mut i, "muscle.minimumActivation", 0.05);
    i.take_messages();
    i.exit_initialization_mode().unwrap();
    assert_eq!(get(&fmu, &mut i, "muscle.activation"), 0.05);
    let text = i
        .take_messages()
        .iter()
        .map(|m| m.message.clone())
        .collect::<Vec<_>>()
        .join(" | ");
    assert!(text.contains("activation dynamics openSim"), "{text}");
}

/// With the gait2354 length polynomial (mtu.geometry = gait2354), a joint angle outside the
/// range it was fitted on is said once per instance: the length is extrapolated there,
/// which a wrong sign convention (a knee flexed positive) would otherwise hide.
#[test]
fn a_joint_angle_outside_the_fitted_range_is_said_once() {
    let fmu = open();
    let mut i = initializing(&fmu, "angle");
    set_int(&fmu, &mut i, "drive", 4);
    set_int(&fmu, &mut i, "mtu.geometry", 2);
    i.exit_initialization_mode().unwrap();
    let (ankle, knee) = (vr(&fmu, "ankle.angle"), vr(&fmu, "knee.angle"));
    i.take_messages();
    // inside [-0.6, 0.45] x [-1.6, 0.17]: quiet
    assert_eq!(
        i.set_real(&[ankle, knee], &[0.1, -0.5]).unwrap(),
        Status::Ok
    );
    // a knee flexed 1.26 rad with the sign of Rajagopal's walker_knee_r: said
    assert_eq!(i.set_real(&[knee], &[1.26]).unwrap(), Status::Warning);
    let text = i.take_messages().pop().expect("a message").message;
    assert!(
        text.contains("knee.angle = 1.26 rad is outside [-1.6, 0.17] rad"),
        "{text}"
    );
    // once per instance
    assert_eq!(i.set_real(&[ankle], &[0.9]).unwrap(), Status::Ok);
    // with a constant moment arm there is no fitted range (and the knee does not move the
    // unit: its angle is refused by name)
    let mut i = initializing(&fmu, "moment arm");
    set_int(&fmu, &mut i, "drive", 4);
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.set_real(&[ankle], &[0.9]).unwrap(), Status::Ok);
    let refused = i.set_real(&[knee], &[1.26]).expect_err("knee unused");
    assert!(
        refused
            .messages
            .join(" ")
            .contains("knee.angle = 1.26 is not used with mtu.geometry = momentArm"),
        "{:?}",
        refused.messages
    );
}
