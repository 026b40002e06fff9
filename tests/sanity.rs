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
