//! API misuse through the C ABI: illegal call sequences, NULL arguments,
//! unknown value references, bad parameters and NaN inputs each give the status
//! the standard prescribes and a log message naming the problem — never a
//! crash or a NaN output.

mod common;
use common::*;
use harness::importer::{raw, ErrorStatus, Status};
use std::ptr;

/// One FMI call to try on an instance.
type Call =
    Box<dyn Fn(&mut harness::importer::Instance) -> Result<Status, harness::importer::FmiError>>;

fn messages_of<T: std::fmt::Debug>(
    r: Result<T, harness::importer::FmiError>,
) -> (ErrorStatus, String) {
    let e = r.expect_err("the call should fail");
    (e.status, e.messages.join(" | "))
}

#[test]
fn illegal_call_sequences_are_logged_and_refused() {
    let fmu = open();
    let mut i = fmu.instantiate("sequence", false).unwrap();
    // fmi2DoStep before initialization
    let (status, text) = messages_of(i.do_step(0.0, 0.1));
    assert_eq!(status, ErrorStatus::Error);
    assert!(
        text.contains("fmi2DoStep: illegal call sequence") && text.contains("Instantiated"),
        "{text}"
    );
    // after fmi2Error the instance is in the Error state until fmi2Reset
    let (_, text) = messages_of(i.enter_initialization_mode());
    assert!(
        text.contains("illegal call sequence") && text.contains("state Error"),
        "{text}"
    );
    i.reset().unwrap();

    let cases: Vec<(&str, Call)> = vec![
        (
            "fmi2ExitInitializationMode",
            Box::new(|i| i.exit_initialization_mode()),
        ),
        ("fmi2GetReal", Box::new(|i| i.get_real(&[30], &mut [0.0]))),
        ("fmi2Terminate", Box::new(|i| i.terminate())),
    ];
    for (name, call) in cases {
        let (status, text) = messages_of(call(&mut i));
        assert_eq!(status, ErrorStatus::Error, "{name}");
        assert!(
            text.contains(&format!("{name}: illegal call sequence")),
            "{name}: {text}"
        );
        i.reset().unwrap();
    }

    // fmi2SetupExperiment after initialization, fmi2CancelStep ever, fmi2DoStep after fmi2Terminate
    let mut i = initializing(&fmu, "late");
    i.exit_initialization_mode().unwrap();
    let f = fmu.functions().expect("an FMI 2.0 FMU");
    let c = i.component();
    assert_eq!(
        unsafe { (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0) },
        raw::FMI2_ERROR
    );
    i.reset().unwrap();
    let mut i = initializing(&fmu, "cancel");
    i.exit_initialization_mode().unwrap();
    assert_eq!(
        unsafe {
            (fmu.co_simulation_functions()
                .expect("<CoSimulation>")
                .fmi2CancelStep)(i.component())
        },
        raw::FMI2_ERROR
    );
    let mut i = initializing(&fmu, "terminated");
    i.exit_initialization_mode().unwrap();
    i.terminate().unwrap();
    let (_, text) = messages_of(i.do_step(0.0, 0.1));
    assert!(
        text.contains("illegal call sequence") && text.contains("Terminated"),
        "{text}"
    );
}

#[test]
fn fixed_parameters_and_outputs_cannot_be_set_while_stepping() {
    let fmu = open();
    let mut i = initializing(&fmu, "fixed");
    i.exit_initialization_mode().unwrap();
    let (status, text) = messages_of(i.set_real(&[vr(&fmu, "muscle.b")], &[5000.0]));
    assert_eq!(status, ErrorStatus::Error);
    assert!(text.contains("muscle.b is a fixed parameter"), "{text}");
    let mut i = initializing(&fmu, "output");
    let (_, text) = messages_of(i.set_real(&[vr(&fmu, "tendon.force")], &[1.0]));
    assert!(text.contains("tendon.force is an output"), "{text}");
}

#[test]
fn null_pointers_are_rejected_with_their_names() {
    let fmu = open();
    let f = fmu.functions().expect("an FMI 2.0 FMU");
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
    i.reset().unwrap();
    let i = initializing(&fmu, "null2");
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
    let i = initializing(&fmu, "null3");
    let c = i.component();
    unsafe {
        // nvr = 0 with NULL arrays is a valid no-op
        assert_eq!(
            (f.fmi2GetReal)(c, ptr::null(), 0, ptr::null_mut()),
            raw::FMI2_OK
        );
        assert_eq!(
            (f.fmi2SetReal)(c, ptr::null(), 0, ptr::null()),
            raw::FMI2_OK
        );
        // a NULL instance, and NULL out-pointers of the FMU-state functions
        assert_eq!(
            (fmu.co_simulation_functions()
                .expect("<CoSimulation>")
                .fmi2DoStep)(ptr::null_mut(), 0.0, 0.1, 0),
            raw::FMI2_ERROR
        );
        (f.fmi2FreeInstance)(ptr::null_mut());
        assert_eq!((f.fmi2GetFMUstate)(c, ptr::null_mut()), raw::FMI2_ERROR);
    }
    assert!(i
        .take_messages()
        .iter()
        .any(|m| m.message.contains("FMUstate is NULL")));
    unsafe {
        let name = c"x";
        let guid = std::ffi::CString::new(fmu.description().guid.clone()).unwrap();
        // no callbacks at all: refused, nothing to log to
        let none = (f.fmi2Instantiate)(
            name.as_ptr(),
            raw::FMI2_CO_SIMULATION,
            guid.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        );
        assert!(none.is_null());
        // an fmuType that is neither Model Exchange nor Co-Simulation
        let callbacks = raw::Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: ptr::null_mut(),
        };
        let other = (f.fmi2Instantiate)(
            name.as_ptr(),
            2,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(other.is_null());
    }
}

#[test]
fn a_wrong_guid_is_refused_at_instantiation() {
    let xml = achilles::MODEL_DESCRIPTION_XML
        .replace(achilles::GUID, "{00000000-0000-0000-0000-000000000000}");
    let copy = test_support::unzipped_fmu(&library(), "Achilles", &xml);
    let fmu = harness::importer::Fmu::open(copy.path()).unwrap();
    let err = fmu.instantiate("guid", false).expect_err("wrong GUID");
    let text = err.to_string();
    assert!(
        text.contains("GUID {00000000-0000-0000-0000-000000000000} does not match"),
        "{text}"
    );
}

#[test]
fn unknown_value_references_are_named() {
    let fmu = open();
    let cases: [(&str, Call); 6] = [
        (
            "unknown value reference 999",
            Box::new(|i| i.get_real(&[999], &mut [0.0])),
        ),
        // vr 14: a hole within the table (no variable has it)
        (
            "unknown value reference 14: no Real variable",
            Box::new(|i| i.get_real(&[14], &mut [0.0])),
        ),
        (
            "unknown value reference 14: no Integer or Enumeration variable",
            Box::new(|i| i.set_integer(&[14], &[1])),
        ),
        // vr 1 is the Enumeration `drive`: not a Real
        (
            "unknown value reference 1: no Real variable",
            Box::new(|i| i.get_real(&[1], &mut [0.0])),
        ),
        (
            "no Boolean variables",
            Box::new(|i| i.get_boolean(&[1], &mut [false])),
        ),
        (
            "no String variables",
            Box::new(|i| i.set_string(&[1], &["x"])),
        ),
    ];
    for (expected, call) in cases {
        let mut i = initializing(&fmu, "vr");
        let (status, text) = messages_of(call(&mut i));
        assert_eq!(status, ErrorStatus::Error);
        assert!(text.contains(expected), "expected '{expected}' in: {text}");
    }
}

#[test]
fn bad_parameters_are_refused_at_the_setter() {
    let fmu = open();
    let reals = [
        ("muscle.b", -1.0, "muscle.b = -1 is below its minimum 0"),
        (
            "muscle.b",
            0.0,
            "muscle.b = 0 is invalid: it must be finite and >= 1e-6 N.s/m",
        ),
        ("tendon.k1", 0.0, "tendon.k1 = 0 is invalid"),
        ("muscle.k2", -5.0, "muscle.k2 = -5 is below its minimum 0"),
        (
            "muscle.b",
            f64::NAN,
            "muscle.b = NaN is not a finite number",
        ),
        (
            "tendon.k1",
            f64::INFINITY,
            "tendon.k1 = inf is not a finite number",
        ),
        ("tendon.restLength", 0.0, "tendon.restLength = 0 is invalid"),
    ];
    for (name, value, expected) in reals {
        let mut i = initializing(&fmu, "param");
        let (status, text) = messages_of(i.set_real(&[vr(&fmu, name)], &[value]));
        assert_eq!(status, ErrorStatus::Error, "{name} = {value}");
        assert!(text.contains(expected), "expected '{expected}' in: {text}");
    }
    let integers = [
        (
            "tendon.alpha",
            4,
            "tendon.alpha = 4 is outside its range 1..3",
        ),
        (
            "tendon.alpha",
            0,
            "tendon.alpha = 0 is outside its range 1..3",
        ),
        (
            "drive",
            7,
            "drive = 7 is not an item of Drive: 1 force, 2 length, 3 inverseDynamics",
        ),
        (
            "preset",
            99,
            "preset = 99 is not an item of Preset: 1 custom, 2 V1_right_dorsiflexion",
        ),
    ];
    for (name, value, expected) in integers {
        let mut i = initializing(&fmu, "param");
        let (status, text) = messages_of(i.set_integer(&[vr(&fmu, name)], &[value]));
        assert_eq!(status, ErrorStatus::Error, "{name} = {value}");
        assert!(text.contains(expected), "expected '{expected}' in: {text}");
    }
    // a tendon line through the ankle gives no lever: refused when the inverse dynamics would start
    let mut i = initializing(&fmu, "lever");
    set_int(&fmu, &mut i, "drive", 3);
    set_int(&fmu, &mut i, "tendon.lever", 2);
    set(&fmu, &mut i, "heel.x", 0.0);
    let (_, text) = messages_of(i.exit_initialization_mode());
    assert!(
        text.contains("heel.x, heel.y and tendon.phi give no lever"),
        "{text}"
    );
    let mut i = initializing(&fmu, "arm");
    let (_, text) = messages_of(i.set_real(&[vr(&fmu, "tendon.momentArm")], &[0.0]));
    assert!(text.contains("tendon.momentArm = 0 is invalid"), "{text}");
}

#[test]
fn a_nan_input_discards_the_step_and_never_yields_nan() {
    let fmu = open();
    let mut i = initializing(&fmu, "nan");
    set(&fmu, &mut i, "tendon.forceIn", 500.0);
    i.exit_initialization_mode().unwrap();
    i.do_step(0.0, 0.1).unwrap();
    let before = get(&fmu, &mut i, "mtu.displacement");
    let status = i
        .set_real(&[vr(&fmu, "tendon.forceIn")], &[f64::NAN])
        .unwrap();
    assert_eq!(status, Status::Warning);
    let (status, text) = messages_of(i.do_step(0.1, 0.1));
    assert_eq!(status, ErrorStatus::Discard);
    assert!(
        text.contains("input tendon.forceIn is NaN") && text.contains("t = 0.1"),
        "{text}"
    );
    for name in [
        "tendon.force",
        "mtu.displacement",
        "tendon.strain",
        "muscle.velocity",
    ] {
        assert!(get(&fmu, &mut i, name).is_finite(), "{name} is not finite");
    }
    assert_eq!(get(&fmu, &mut i, "mtu.displacement"), before);
    assert!((i.get_real_status_last_successful_time().unwrap() - 0.1).abs() < 1e-12);
    // after fmi2Discard the instance is StepFailed: no further steps
    let (_, text) = messages_of(i.do_step(0.1, 0.1));
    assert!(text.contains("StepFailed"), "{text}");
}

#[test]
fn bad_step_arguments_are_refused() {
    let fmu = open();
    for (t, h, expected) in [
        (0.0, 0.0, "communicationStepSize = 0 must be finite and > 0"),
        (0.0, -0.1, "communicationStepSize = -0.1 must be finite and > 0"),
        (0.0, f64::NAN, "communicationStepSize = NaN"),
        (0.5, 0.1, "currentCommunicationPoint = 0.5 does not follow the previous step, which ended at t = 0"),
    ] {
        let mut i = initializing(&fmu, "step");
        i.exit_initialization_mode().unwrap();
        let (status, text) = messages_of(i.do_step(t, h));
        assert_eq!(status, ErrorStatus::Error);
        assert!(text.contains(expected), "expected '{expected}' in: {text}");
    }
    // stepping past a declared stop time
    let mut i = fmu.instantiate("stop", false).unwrap();
    i.setup_experiment(None, 0.0, Some(0.15)).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i.do_step(0.0, 0.1).unwrap();
    let (_, text) = messages_of(i.do_step(0.1, 0.1));
    assert!(text.contains("goes past stopTime = 0.15"), "{text}");
}

#[test]
fn log_categories_are_honoured_and_percent_signs_survive() {
    let fmu = open();
    let mut i = fmu.instantiate("log", false).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    assert!(
        i.take_messages().is_empty(),
        "logging is off: no information messages"
    );

    let mut i = fmu.instantiate("log", false).unwrap();
    i.set_debug_logging(true, &["logModel"]).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let messages = i.take_messages();
    assert!(
        messages.iter().any(
            |m| m.category == "logModel" && m.message.contains("b = 13500 N.s/m (13.5 N.s/mm)")
        ),
        "{messages:?}"
    );

    // an unknown category is an error whose message keeps its % signs as they are
    let (status, text) = messages_of(i.set_debug_logging(true, &["log%s%n%d"]));
    assert_eq!(status, ErrorStatus::Error);
    assert!(text.contains("unknown log category 'log%s%n%d'"), "{text}");
}

#[test]
fn freed_and_foreign_instance_pointers_are_refused_without_being_used() {
    let fmu = open();
    let f = fmu.functions().expect("an FMI 2.0 FMU");
    let i = initializing(&fmu, "freed");
    let c = i.component();
    let probe = [vr(&fmu, "tendon.force")];
    let mut out = [0.0];
    unsafe {
        (f.fmi2FreeInstance)(c);
        // (the importer's logger environment lives until `i` is dropped)
        assert_eq!(
            (fmu.co_simulation_functions()
                .expect("<CoSimulation>")
                .fmi2DoStep)(c, 0.0, 0.1, 1),
            raw::FMI2_ERROR
        );
        assert_eq!(
            (f.fmi2GetReal)(c, probe.as_ptr(), 1, out.as_mut_ptr()),
            raw::FMI2_ERROR
        );
        // a second fmi2FreeInstance frees nothing
        (f.fmi2FreeInstance)(c);
    }
    // nothing reaches the freed instance's logger: a master may release its
    // callbacks with the instance
    let messages: Vec<String> = i
        .take_messages()
        .into_iter()
        .map(|m| m.message)
        .filter(|m| !m.starts_with("fmi2Instantiate("))
        .collect();
    assert!(messages.is_empty(), "{messages:?}");
    assert_eq!(out, [0.0], "nothing was written");
    // (dropping `i` frees it a third time: refused as well)
    drop(i);

    // pointers that never were instances: a block of our own (also one byte
    // into it) and a made-up address; the block is neither read as an
    // instance nor written
    let mut block = vec![0xA5u8; 4096];
    let foreign = [
        block.as_mut_ptr().cast(),
        block.as_mut_ptr().wrapping_add(1).cast(),
        0x10000 as raw::Fmi2Component,
    ];
    for p in foreign {
        unsafe {
            assert_eq!(
                (fmu.co_simulation_functions()
                    .expect("<CoSimulation>")
                    .fmi2DoStep)(p, 0.0, 0.1, 1),
                raw::FMI2_ERROR,
                "{p:p}"
            );
            assert_eq!((f.fmi2Terminate)(p), raw::FMI2_ERROR, "{p:p}");
            assert_eq!(
                (f.fmi2SetReal)(p, probe.as_ptr(), 1, [1.0].as_ptr()),
                raw::FMI2_ERROR,
                "{p:p}"
            );
            (f.fmi2FreeInstance)(p);
        }
    }
    assert!(block.iter().all(|b| *b == 0xA5), "the block was written");
}

/// The unzipped test FMUs are one folder per GUID, reused by every run: a folder per
/// process (`test-fmu-<pid>`, as before) piled up in `target/` on every `cargo test`.
#[test]
fn the_test_fmu_folder_is_reused_by_every_run() {
    let dir = fmu_dir();
    let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or_default();
    let hex: String = achilles::GUID
        .chars()
        .filter(char::is_ascii_alphanumeric)
        .collect();
    assert_eq!(name, format!("test-fmu-{hex}"), "{}", dir.display());
    let pid = std::process::id().to_string();
    let profile = dir.parent().expect("target/<profile>");
    let per_process: Vec<String> = std::fs::read_dir(profile)
        .expect("target/<profile>")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(&format!("-{pid}")))
        .collect();
    assert!(
        per_process.is_empty(),
        "left by this process: {per_process:?}"
    );
}

/// fmi2SetReal checks every value the same way whether or not the instance
/// keeps input tracks (Model Exchange in Continuous-Time Mode keeps them, a
/// stepping Co-Simulation instance does not): an unknown reference, a fixed
/// parameter and an output are refused by name in both.
#[test]
fn set_real_refuses_by_name_with_and_without_input_tracks() {
    let fmu = open();
    let cases = [
        (999, "unknown value reference 999"),
        (vr(&fmu, "muscle.b"), "muscle.b is a fixed parameter"),
        (
            vr(&fmu, "tendon.force"),
            "tendon.force is an output and cannot be set",
        ),
    ];
    for me in [false, true] {
        for (r, expected) in cases {
            let mut i = if me {
                fmu.instantiate_model_exchange("tracks", false).unwrap()
            } else {
                fmu.instantiate("steps", false).unwrap()
            };
            i.setup_experiment(None, 0.0, None).unwrap();
            i.enter_initialization_mode().unwrap();
            i.exit_initialization_mode().unwrap();
            if me {
                i.new_discrete_states().unwrap();
                i.enter_continuous_time_mode().unwrap();
            }
            // (after an input it takes)
            let good = vr(&fmu, "tendon.forceIn");
            let (status, text) = messages_of(i.set_real(&[good, r], &[10.0, 1.0]));
            assert_eq!(status, ErrorStatus::Error, "me = {me}, vr {r}");
            assert!(
                text.contains(expected),
                "me = {me}: expected '{expected}' in: {text}"
            );
        }
    }
}

/// The inverse-dynamics drive's 12 inputs, the set of every sample.
const TRIAL_INPUTS: [&str; 12] = achilles::model::names::INVERSE_DYNAMICS_INPUTS;

/// A stepping inverse-dynamics instance whose 12 inputs were set once (so that
/// their next sets take fmi2SetReal's fast path: given, any value, writable).
fn given_inputs<'a>(
    fmu: &'a harness::importer::Fmu,
    name: &str,
) -> harness::importer::Instance<'a> {
    let mut i = initializing(fmu, name);
    set_int(fmu, &mut i, "drive", 3);
    i.exit_initialization_mode().unwrap();
    let vrs: Vec<u32> = TRIAL_INPUTS.iter().map(|n| vr(fmu, n)).collect();
    let values: Vec<f64> = (0..12).map(|k| 0.1 + 0.01 * k as f64).collect();
    assert_eq!(i.set_real(&vrs, &values).unwrap(), Status::Ok);
    i
}

/// fmi2SetReal's fast path keeps every check of the checked one: amid the
/// inputs it takes in one test, an unknown reference, an Enumeration, a fixed
/// parameter after initialization, an output and an unused input are refused
/// with fmi2Error and the checked path's message, and a NaN input is taken
/// with its warning (and the step then refuses it by name).
#[test]
fn set_real_fast_path_keeps_every_check() {
    let fmu = open();
    let cases = [
        (999, 0.5, "fmi2SetReal: unknown value reference 999: no Real variable has it"),
        // vr 0 and 14: holes within the table (no variable has them), whose entry the
        // fast path's one test reads and refuses (`Entry::UNKNOWN`)
        (0, 0.5, "fmi2SetReal: unknown value reference 0: no Real variable has it"),
        (14, f64::NAN, "fmi2SetReal: unknown value reference 14: no Real variable has it"),
        // vr 1 is the Enumeration `drive`
        (1, 3.0, "fmi2SetReal: unknown value reference 1: no Real variable has it"),
        (
            vr(&fmu, "muscle.b"),
            5000.0,
            "fmi2SetReal: muscle.b is a fixed parameter: it can be set only before fmi2ExitInitializationMode",
        ),
        (
            vr(&fmu, "muscle.b"),
            f64::NAN,
            "fmi2SetReal: muscle.b is a fixed parameter: it can be set only before fmi2ExitInitializationMode",
        ),
        (
            vr(&fmu, "tendon.force"),
            1.0,
            "fmi2SetReal: tendon.force is an output and cannot be set",
        ),
        (
            vr(&fmu, "mtu.lengthChange"),
            0.01,
            "fmi2SetReal: mtu.lengthChange = 0.01 is not used with drive = inverseDynamics: \
             set drive = length (or auto); an unused input may only be set to its start value 0",
        ),
    ];
    for (r, value, expected) in cases {
        let mut i = given_inputs(&fmu, "fast");
        let mut vrs: Vec<u32> = TRIAL_INPUTS.iter().map(|n| vr(&fmu, n)).collect();
        let mut values = vec![0.2; 12];
        vrs.insert(6, r);
        values.insert(6, value);
        let (status, text) = messages_of(i.set_real(&vrs, &values));
        assert_eq!(status, ErrorStatus::Error, "vr {r} = {value}");
        assert_eq!(text, expected, "vr {r} = {value}");
    }
    let mut i = given_inputs(&fmu, "nan");
    let status = i
        .set_real(
            &[vr(&fmu, "grf.y"), vr(&fmu, "foot.angle")],
            &[700.0, f64::NAN],
        )
        .unwrap();
    assert_eq!(status, Status::Warning);
    let (status, text) = messages_of(i.do_step(0.0, 0.01));
    assert_eq!(status, ErrorStatus::Discard);
    assert!(text.contains("input foot.angle is NaN"), "{text}");
}

/// fmi2SetReal takes a run of fast-path inputs in one go: a NaN set by the
/// checked path after a fast set of the same input still warns and stops the
/// step by name, and a usable value after it in the same call clears it again;
/// a refusal leaves the values before it set and those after it not.
#[test]
fn set_real_fast_and_checked_sets_of_one_input_keep_their_order() {
    let fmu = open();
    let (angle, grf) = (vr(&fmu, "foot.angle"), vr(&fmu, "grf.y"));
    let mut i = given_inputs(&fmu, "nan last");
    let status = i
        .set_real(&[grf, angle, angle], &[700.0, 0.3, f64::NAN])
        .unwrap();
    assert_eq!(status, Status::Warning);
    let (status, text) = messages_of(i.do_step(0.0, 0.01));
    assert_eq!(status, ErrorStatus::Discard);
    assert!(text.contains("input foot.angle is NaN"), "{text}");
    let mut i = given_inputs(&fmu, "nan first");
    let status = i
        .set_real(&[angle, grf, angle], &[f64::NAN, 700.0, 0.3])
        .unwrap();
    assert_eq!(status, Status::Warning);
    assert_eq!(i.do_step(0.0, 0.01).unwrap(), Status::Ok);
    assert_eq!(get(&fmu, &mut i, "foot.angle"), 0.3);
    let mut i = given_inputs(&fmu, "refused");
    let vrs = [grf, vr(&fmu, "tendon.force"), angle];
    let (status, _) = messages_of(i.set_real(&vrs, &[650.0, 1.0, 0.4]));
    assert_eq!(status, ErrorStatus::Error);
    assert_eq!(get(&fmu, &mut i, "grf.y"), 650.0);
    assert_eq!(get(&fmu, &mut i, "foot.angle"), 0.1 + 0.01 * 7.0);
}
