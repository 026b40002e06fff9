//! BalanceController's modelDescription.xml reads back with the workspace's reader
//! (its exports and the XSD: `fmu/tests/conformance.rs`, for every FMU), and the
//! shared layer's state machine holds for it: illegal call sequences, NULL
//! arguments, the interface's functions only, NaN inputs.

use harness::importer::{raw, ErrorStatus, Fmu, Instance};
use std::path::Path;
use std::ptr;
use tempfile::TempDir;
use test_support::fmus::FmuUnderTest;

const BALANCE_CONTROLLER: FmuUnderTest = FmuUnderTest::balance_controller(
    balance_controller::GUID,
    balance_controller::MODEL_DESCRIPTION_XML,
);

fn fmu_dir() -> TempDir {
    BALANCE_CONTROLLER.unzipped()
}

fn open(dir: &Path) -> Fmu {
    Fmu::open(dir).expect("open the BalanceController FMU")
}

fn initializing<'a>(fmu: &'a Fmu, name: &str) -> Instance<'a> {
    let mut i = fmu.instantiate(name, true).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    i
}

/// The description parses back with the workspace's reader: both interfaces,
/// no continuous states, one output depending on both inputs, and Model
/// Exchange asks for fmi2CompletedIntegratorStep (the delay line is recorded there).
#[test]
fn model_description_reads_back() {
    let md =
        model_description::ModelDescription::from_xml(balance_controller::MODEL_DESCRIPTION_XML)
            .expect("parses");
    assert_eq!(md.guid, balance_controller::GUID);
    assert_eq!(md.model_name, "BalanceController");
    assert!(md.model_structure.derivatives.is_empty());
    let outputs = &md.model_structure.outputs;
    assert_eq!(outputs.len(), 1);
    assert_eq!(outputs[0].dependencies.as_deref(), Some(&[8, 9][..]));
    let me = md.model_exchange.as_ref().expect("Model Exchange");
    assert_eq!(me.completed_integrator_step_not_needed, Some(false));
    let cs = md.co_simulation.as_ref().expect("Co-Simulation");
    assert_eq!(cs.can_interpolate_inputs, Some(true));
}

#[test]
fn illegal_call_sequences_are_refused() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let text = |e: harness::importer::FmiError| e.messages.join(" | ");
    // a step before initialization
    let mut i = fmu.instantiate("early", true).expect("instantiate");
    let e = i.do_step(0.0, 1e-3).expect_err("refused");
    assert_eq!(e.status, ErrorStatus::Error);
    assert!(
        text(e).contains("fmi2DoStep: illegal call sequence"),
        "early step"
    );
    // a fixed parameter after initialization
    let mut i = initializing(&fmu, "late");
    i.exit_initialization_mode().expect("exit init");
    let delay = fmu.value_reference("delay").expect("delay").0;
    let t = text(i.set_real(&[delay], &[0.2]).expect_err("refused"));
    assert!(t.contains("delay is a fixed parameter"), "{t}");
    // the output cannot be set
    let mut i = initializing(&fmu, "output");
    let force = fmu.value_reference("force").expect("force").0;
    let t = text(i.set_real(&[force], &[1.0]).expect_err("refused"));
    assert!(t.contains("force is an output"), "{t}");
    // a Model Exchange function on a Co-Simulation instance
    let mut i = initializing(&fmu, "interface");
    i.exit_initialization_mode().expect("exit init");
    let t = text(i.set_time(0.5).expect_err("refused"));
    assert!(t.contains("instantiated for"), "{t}");
    // a step that does not start where the last one ended
    let mut i = initializing(&fmu, "gap");
    i.exit_initialization_mode().expect("exit init");
    i.do_step(0.0, 1e-3).expect("step");
    let t = text(i.do_step(0.5, 1e-3).expect_err("refused"));
    assert!(t.contains("does not follow the previous step"), "{t}");
}

/// A NaN input is taken with a warning, and the step refused (fmi2Discard)
/// until it is finite again; nothing of it enters the delay line.
#[test]
fn a_nan_input_refuses_the_step() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let angle = fmu.value_reference("angle").expect("angle").0;
    let mut i = initializing(&fmu, "nan");
    i.exit_initialization_mode().expect("exit init");
    i.set_real(&[angle], &[f64::NAN])
        .expect("a warning, not an error");
    let e = i.do_step(0.0, 1e-3).expect_err("discarded");
    assert_eq!(e.status, ErrorStatus::Discard);
    assert!(
        e.messages.join(" ").contains("not finite"),
        "{:?}",
        e.messages
    );
}

#[test]
fn null_pointers_are_refused_with_their_names() {
    let dir = fmu_dir();
    let fmu = open(dir.path());
    let f = fmu.functions().expect("an FMI 2.0 FMU");
    let cs = fmu.co_simulation_functions().expect("<CoSimulation>");
    let mut i = initializing(&fmu, "null");
    let c = i.component();
    let vrs = [30u32];
    let mut value = [0.0];
    unsafe {
        assert_eq!(
            (f.fmi2GetReal)(c, ptr::null(), 1, value.as_mut_ptr()),
            raw::FMI2_ERROR
        );
    }
    assert!(i
        .take_messages()
        .iter()
        .any(|m| m.message.contains("vr[] is NULL")));
    i.reset().expect("reset");
    let mut i = initializing(&fmu, "null2");
    let c = i.component();
    unsafe {
        assert_eq!(
            (f.fmi2GetReal)(c, vrs.as_ptr(), 1, ptr::null_mut()),
            raw::FMI2_ERROR
        );
    }
    assert!(i
        .take_messages()
        .iter()
        .any(|m| m.message.contains("value[] is NULL")));
    i.reset().expect("reset");
    let i = initializing(&fmu, "null3");
    let c = i.component();
    unsafe {
        assert_eq!(
            (f.fmi2GetReal)(c, ptr::null(), 0, ptr::null_mut()),
            raw::FMI2_OK
        );
        assert_eq!(
            (cs.fmi2SetRealInputDerivatives)(c, vrs.as_ptr(), 1, ptr::null(), value.as_ptr()),
            raw::FMI2_ERROR
        );
        assert_eq!(
            (cs.fmi2DoStep)(ptr::null_mut(), 0.0, 0.1, 0),
            raw::FMI2_ERROR
        );
        (f.fmi2FreeInstance)(ptr::null_mut());
    }
    assert!(i
        .take_messages()
        .iter()
        .any(|m| m.message.contains("order[] is NULL")));
}
