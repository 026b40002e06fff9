//! The FMI 3.0 runtime over the Achilles model, called as the exports call it
//! (the generic `fmi3::api` functions with their C arguments): the closed
//! form of docs/model.md Eqn 4.22 and the FMI 2.0 layer give the same numbers
//! through 3.0 Co-Simulation; Model Exchange answers the same derivatives and
//! event indicators as FMI 2.0's at the same states, and `fmi3GetFloat64`
//! reads `time` and the event-indicator locals; calls in the wrong state, of
//! the wrong interface or type, and NULL or freed instances give fmi3Error,
//! logged with the reason.

mod common;

use common::*;
use fmi3::api::model_exchange::*;
use fmi3::api::values::*;
use fmi3::api::{self, Instantiation};
use fmi3::state::Function;
use fmi3::types::*;
use fmu_core::Model;
use std::ffi::c_void;
use std::ptr;

use test_support::max_relative_error;

/// The FMI 2.0 layer's tendon force for the same isometric experiment (the reference).
fn fmi2_isometric(f0: f64, h: f64, n: usize) -> Vec<f64> {
    use fmi2::api as a2;
    use fmi2::types::*;
    let c = fmi2_instance(FMI2_CO_SIMULATION);
    unsafe {
        assert_eq!(
            a2::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0),
            Fmi2Status::Ok
        );
        assert_eq!(a2::enter_initialization_mode::<M>(c), Fmi2Status::Ok);
        let (drive, force) = (2, f0);
        assert_eq!(
            a2::values::set_integer::<M>(c, &vr("drive"), 1, &drive),
            Fmi2Status::Ok
        );
        assert_eq!(
            a2::values::set_real::<M>(c, &vr("muscle.activeForce"), 1, &force),
            Fmi2Status::Ok
        );
        assert_eq!(a2::exit_initialization_mode::<M>(c), Fmi2Status::Ok);
        let mut y = vec![0.0; n + 1];
        a2::values::get_real::<M>(c, &vr("tendon.force"), 1, &mut y[0]);
        for i in 0..n {
            assert_eq!(
                a2::co_simulation::do_step::<M>(c, i as f64 * h, h),
                Fmi2Status::Ok
            );
            a2::values::get_real::<M>(c, &vr("tendon.force"), 1, &mut y[i + 1]);
        }
        a2::free_instance::<M>(c);
        y
    }
}

#[test]
fn co_simulation_gives_the_closed_form_eqn_4_22_and_the_fmi2_numbers() {
    // the FMU's defaults (custom preset): b, k1, k2 as the table's start values
    let (b, k1, k2, f0) = (13_500.0, 188_000.0, 90_000.0, 250.0);
    for h in [1e-4_f64, 0.05] {
        let n = (1.0 / h).round() as usize;
        let mut fmu = instantiate(false, &token(), false);
        assert!(!fmu.c.is_null(), "{:?}", fmu.log);
        fmu.init();
        fmu.set_enum("drive", 2);
        fmu.set_f64("muscle.activeForce", f0);
        fmu.exit_init();
        let force = vr("tendon.force");
        let mut y = vec![fmu.get_f64(force)];
        for i in 0..n {
            let (s, last) = fmu.step(i as f64 * h, h);
            assert_eq!(s, Fmi3Status::Ok, "{:?}", fmu.log);
            assert!(
                (last - (i + 1) as f64 * h).abs() <= 1e-12,
                "lastSuccessfulTime {last}"
            );
            y.push(fmu.get_f64(force));
        }
        assert!((fmu.get_f64(fmi3::TIME_VR) - 1.0).abs() <= 1e-12, "time");
        let closed: Vec<f64> = (0..=n)
            .map(|i| i as f64 * h)
            .map(|t| f0 * k1 / (k1 + k2) * (1.0 - (-(k1 + k2) * t / b).exp()))
            .collect();
        let e = max_relative_error(&y, &closed);
        assert!(e <= 1e-9, "h = {h}: error {e:e} against Eqn 4.22");
        let e2 = max_relative_error(&y, &fmi2_isometric(f0, h, n));
        assert!(e2 <= 1e-12, "h = {h}: {e2:e} from the FMI 2.0 layer");
    }
}

/// An FMI 2.0 Model Exchange instance in Continuous-Time Mode, isometric at `f0`.
unsafe fn fmi2_me(f0: f64) -> fmi2::types::Fmi2Component {
    use fmi2::api as a2;
    use fmi2::types::*;
    let c = fmi2_instance(FMI2_MODEL_EXCHANGE);
    unsafe {
        a2::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0);
        a2::enter_initialization_mode::<M>(c);
        a2::values::set_integer::<M>(c, &vr("drive"), 1, &2);
        a2::values::set_real::<M>(c, &vr("muscle.activeForce"), 1, &f0);
        assert_eq!(a2::exit_initialization_mode::<M>(c), Fmi2Status::Ok);
        let mut info: Fmi2EventInfo = std::mem::zeroed();
        assert_eq!(
            a2::model_exchange::new_discrete_states::<M>(c, &mut info),
            Fmi2Status::Ok
        );
        assert_eq!(
            a2::model_exchange::enter_continuous_time_mode::<M>(c),
            Fmi2Status::Ok
        );
        c
    }
}

#[test]
fn model_exchange_answers_the_fmi2_derivatives_indicators_and_reads_time() {
    let f0 = 250.0;
    let mut fmu = instantiate(true, &token(), false);
    assert!(!fmu.c.is_null(), "{:?}", fmu.log);
    fmu.init();
    fmu.set_enum("drive", 2);
    fmu.set_f64("muscle.activeForce", f0);
    fmu.exit_init();
    let (mut nx, mut ni) = (usize::MAX, usize::MAX);
    unsafe {
        assert_eq!(get_number_of::<M>(fmu.c, false, &mut nx), Fmi3Status::Ok);
        assert_eq!(get_number_of::<M>(fmu.c, true, &mut ni), Fmi3Status::Ok);
    }
    let (a, b) = fmu.enter_continuous_time();
    assert_eq!(nx, M::DESCRIPTION.continuous_states.len());
    assert_eq!(ni, M::DESCRIPTION.event_indicators.len());
    assert!(nx > 0 && !a && !b);
    let reference = unsafe { fmi2_me(f0) };
    let (mut x, mut x2) = (vec![0.0; nx], vec![0.0; nx]);
    unsafe {
        assert_eq!(
            get_continuous_states::<M>(fmu.c, x.as_mut_ptr(), nx),
            Fmi3Status::Ok
        );
        fmi2::api::model_exchange::get_continuous_states::<M>(reference, x2.as_mut_ptr(), nx);
    }
    assert_eq!(x, x2, "the same initial states");
    for (k, t) in [0.1, 0.3, 0.7].into_iter().enumerate() {
        // states away from the initial ones, the same for both layers
        let x: Vec<f64> = (0..nx).map(|j| 1e-4 * (k + j + 1) as f64).collect();
        let (mut dx, mut dx2, mut z, mut z2) =
            (vec![0.0; nx], vec![0.0; nx], vec![0.0; ni], vec![0.0; ni]);
        unsafe {
            assert_eq!(set_time::<M>(fmu.c, t), Fmi3Status::Ok);
            assert_eq!(
                set_continuous_states::<M>(fmu.c, x.as_ptr(), nx),
                Fmi3Status::Ok
            );
            assert_eq!(
                get_continuous_state_derivatives::<M>(fmu.c, dx.as_mut_ptr(), nx),
                Fmi3Status::Ok
            );
            assert_eq!(
                get_event_indicators::<M>(fmu.c, z.as_mut_ptr(), ni),
                Fmi3Status::Ok
            );
            use fmi2::api::model_exchange as me2;
            me2::set_time::<M>(reference, t);
            me2::set_continuous_states::<M>(reference, x.as_ptr(), nx);
            me2::get_derivatives::<M>(reference, dx2.as_mut_ptr(), nx);
            me2::get_event_indicators::<M>(reference, z2.as_mut_ptr(), ni);
        }
        let scale = dx2.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
        for j in 0..nx {
            assert!(
                (dx[j] - dx2[j]).abs() <= 1e-12 * scale,
                "t = {t}: dx[{j}] {} vs {}",
                dx[j],
                dx2[j]
            );
        }
        assert!(dx.iter().any(|v| *v != 0.0), "a moving state");
        assert_eq!(z, z2, "t = {t}: event indicators");
        for (i, zi) in z.iter().enumerate() {
            assert_eq!(
                fmu.get_f64(fmi3::event_indicator_vr(M::DESCRIPTION, i)),
                *zi
            );
        }
        assert_eq!(fmu.get_f64(fmi3::TIME_VR), t);
    }
    let (mut n3, mut n2) = (vec![0.0; nx], vec![0.0; nx]);
    unsafe {
        get_nominals_of_continuous_states::<M>(fmu.c, n3.as_mut_ptr(), nx);
        fmi2::api::model_exchange::get_nominals_of_continuous_states::<M>(
            reference,
            n2.as_mut_ptr(),
            nx,
        );
        fmi2::api::free_instance::<M>(reference);
    }
    assert_eq!(n3, n2, "nominals");
}

#[test]
fn illegal_calls_wrong_types_and_unprovided_functions_answer_fmi3_error_logged() {
    let mut fmu = instantiate(false, &token(), false);
    let c = fmu.c;
    let reset = |fmu: &Fmu| assert_eq!(unsafe { api::reset::<M>(fmu.c) }, Fmi3Status::Ok);
    let s = fmu.step(0.0, 0.1).0;
    refused(
        &fmu,
        s,
        "fmi3DoStep: illegal call sequence: not allowed in state Instantiated",
    );
    reset(&fmu);
    let s = unsafe { set_time::<M>(c, 0.5) };
    refused(&fmu, s, "fmi3SetTime: illegal call sequence: it is a function of Model Exchange, and this instance was instantiated for Co-Simulation");
    reset(&fmu);
    let (mut i, mut v) = (0i32, 0.0);
    let s = unsafe { get_integer::<M, i32>(c, false, &vr("drive"), 1, &mut i, 1) };
    refused(
        &fmu,
        s,
        "fmi3GetInt32: unknown value reference 1: no Int32 variable has it",
    );
    reset(&fmu);
    let s = unsafe { set_float64::<M>(c, &fmi3::TIME_VR, 1, &1.0, 1) };
    refused(
        &fmu,
        s,
        "fmi3SetFloat64: value reference 0 is time or an event indicator",
    );
    reset(&fmu);
    let s = unsafe { get_float64::<M>(c, &vr("tendon.force"), 1, &mut v, 2) };
    refused(
        &fmu,
        s,
        "nValues = 2, but the 1 value references are all scalars",
    );
    reset(&fmu);
    let s = unsafe { no_such_type::<M>(c, false, "fmi3GetBoolean", "Boolean", &7, 1) };
    refused(
        &fmu,
        s,
        "fmi3GetBoolean: unknown value reference 7: the model has no Boolean variables",
    );
    reset(&fmu);
    fmu.init();
    let s = unsafe {
        api::not_provided::<M>(
            c,
            Function::GetDirectionalDerivative,
            "fmi3GetDirectionalDerivative",
            "providesDirectionalDerivatives = false",
        )
    };
    refused(&fmu, s, "fmi3GetDirectionalDerivative: not provided by this FMU (providesDirectionalDerivatives = false)");
    reset(&fmu);
    fmu.init();
    fmu.exit_init();
    let s = unsafe { set_float64::<M>(c, &vr("muscle.b"), 1, &1000.0, 1) };
    refused(
        &fmu,
        s,
        "muscle.b is a fixed parameter: it can be set only before fmi3ExitInitializationMode",
    );
    reset(&fmu);
    // a value the table refuses, by name
    let s = unsafe { set_integer::<M, i64>(c, true, &vr("drive"), 1, &(1i64 << 40), 1) };
    refused(&fmu, s, "drive = 1099511627776 is not an item of Drive");
}

#[test]
fn instantiation_refuses_what_the_fmu_does_not_do_logged() {
    let fmu = instantiate(false, "{not-this-build}", false);
    assert!(fmu.c.is_null());
    assert!(
        fmu.last_log()
            .contains("instantiationToken {not-this-build} does not match"),
        "{:?}",
        fmu.log
    );
    let fmu = instantiate(false, &token(), true);
    assert!(fmu.c.is_null());
    assert!(
        fmu.last_log()
            .contains("eventModeUsed = true, but this FMU has no Event Mode"),
        "{:?}",
        fmu.log
    );
    let mut log = Box::new(Log::new());
    let args = Instantiation {
        instance_name: c"s".as_ptr(),
        instantiation_token: c"t".as_ptr(),
        resource_path: ptr::null(),
        logging_on: false,
        instance_environment: &mut *log as *mut Log as *mut c_void,
        log_message: Some(collect),
    };
    assert!(unsafe { api::instantiate_scheduled_execution::<M>(args) }.is_null());
    assert_eq!(log.as_slice(), ["Error logStatusError: fmi3InstantiateScheduledExecution: this FMU does not implement Scheduled Execution"]);
}

#[test]
fn a_null_or_freed_instance_is_refused_without_being_touched() {
    let mut fmu = instantiate(true, &token(), false);
    let live = fmu.c;
    unsafe { api::free_instance::<M>(live) };
    fmu.c = ptr::null_mut();
    let (mut v, mut n) = (0.0, 0usize);
    for c in [ptr::null_mut(), live] {
        unsafe {
            assert_eq!(
                api::enter_initialization_mode::<M>(c, 0.0, false, 0.0),
                Fmi3Status::Error
            );
            assert_eq!(api::reset::<M>(c), Fmi3Status::Error);
            assert_eq!(get_float64::<M>(c, &0, 1, &mut v, 1), Fmi3Status::Error);
            assert_eq!(set_float64::<M>(c, &0, 1, &v, 1), Fmi3Status::Error);
            assert_eq!(get_number_of::<M>(c, false, &mut n), Fmi3Status::Error);
            assert_eq!(set_time::<M>(c, 1.0), Fmi3Status::Error);
            api::free_instance::<M>(c);
        }
    }
    assert!(
        fmu.log.is_empty(),
        "nothing logged through a freed instance: {:?}",
        fmu.log
    );
}

#[test]
fn every_variable_reads_in_instantiated_as_fmi3_allows_at_its_start_value() {
    use fmu_core::table::Kind;
    let mut fmu = instantiate(false, &token(), false);
    for v in M::DESCRIPTION.variables {
        match v.kind {
            Kind::Real {
                start: Some(start), ..
            } => assert_eq!(fmu.get_f64(v.vr), start, "{}", v.name),
            Kind::Real { .. } => {
                fmu.get_f64(v.vr);
            }
            _ => {}
        }
    }
    assert_eq!(fmu.get_f64(fmi3::TIME_VR), 0.0);
}

/// The inverse-dynamics drive's 12 inputs, the set of every sample.
const TRIAL_INPUTS: [&str; 12] = achilles::model::names::INVERSE_DYNAMICS_INPUTS;

/// A stepping inverse-dynamics Co-Simulation instance whose 12 inputs were set
/// once, so that their next sets take fmi3SetFloat64's fast path (given, any
/// value, writable).
fn given_inputs() -> Fmu {
    let mut fmu = instantiate(false, &token(), false);
    fmu.init();
    fmu.set_enum("drive", 3);
    fmu.exit_init();
    let vrs: Vec<u32> = TRIAL_INPUTS.iter().map(|n| vr(n)).collect();
    let values: Vec<f64> = (0..12).map(|k| 0.1 + 0.01 * k as f64).collect();
    let s = unsafe { set_float64::<M>(fmu.c, vrs.as_ptr(), 12, values.as_ptr(), 12) };
    assert_eq!(s, Fmi3Status::Ok, "{:?}", fmu.log);
    fmu
}

/// fmi3SetFloat64's fast path keeps every check of the checked one: amid the
/// inputs it takes in one test, `time`, an unknown reference, an Enumeration,
/// a fixed parameter after initialization, an output and an unused input are
/// refused with fmi3Error and the checked path's message; the values before the
/// refusal are set, those after it not.
#[test]
fn set_float64_fast_path_keeps_every_check() {
    let cases = [
        (fmi3::TIME_VR, 0.5, "fmi3SetFloat64: value reference 0 is time or an event indicator: it cannot be set".to_owned()),
        (999, 0.5, "fmi3SetFloat64: unknown value reference 999: no Real variable has it".into()),
        // vr 14: a hole within the table (no variable has it), refused by the fast path's one test
        (14, 0.5, "fmi3SetFloat64: unknown value reference 14: no Real variable has it".into()),
        (vr("drive"), 3.0, format!("fmi3SetFloat64: unknown value reference {}: no Real variable has it", vr("drive"))),
        (vr("muscle.b"), 5000.0, "fmi3SetFloat64: muscle.b is a fixed parameter: it can be set only before fmi3ExitInitializationMode".into()),
        (vr("muscle.b"), f64::NAN, "fmi3SetFloat64: muscle.b is a fixed parameter: it can be set only before fmi3ExitInitializationMode".into()),
        (vr("tendon.force"), 1.0, "fmi3SetFloat64: tendon.force is an output and cannot be set".into()),
        (
            vr("mtu.lengthChange"),
            0.01,
            "fmi3SetFloat64: mtu.lengthChange = 0.01 is not used with drive = inverseDynamics: \
             set drive = length (or auto); an unused input may only be set to its start value 0"
                .into(),
        ),
    ];
    for (r, value, expected) in cases {
        let mut fmu = given_inputs();
        let mut vrs: Vec<u32> = TRIAL_INPUTS.iter().map(|n| vr(n)).collect();
        let mut values = vec![0.2; 12];
        vrs.insert(6, r);
        values.insert(6, value);
        let s = unsafe { set_float64::<M>(fmu.c, vrs.as_ptr(), 13, values.as_ptr(), 13) };
        refused(&fmu, s, &expected);
        assert!(fmu.last_log().ends_with(&expected), "{}", fmu.last_log());
        let before = fmu.get_f64(vrs[5]);
        let after = fmu.get_f64(vrs[7]);
        assert_eq!((before, after), (0.2, 0.1 + 0.01 * 6.0), "vr {r} = {value}");
    }
}

/// A NaN input set by the checked path amid fast-path sets warns and the step
/// refuses it (fmi3Discard), whatever came before it in the same call; a usable
/// value of the same input after it in the same call clears it again.
#[test]
fn set_float64_fast_and_checked_sets_of_one_input_keep_their_order() {
    let (angle, grf) = (vr("foot.angle"), vr("grf.y"));
    let mut fmu = given_inputs();
    let s = unsafe {
        set_float64::<M>(
            fmu.c,
            [grf, angle, angle].as_ptr(),
            3,
            [700.0, 0.3, f64::NAN].as_ptr(),
            3,
        )
    };
    assert_eq!(s, Fmi3Status::Warning, "{:?}", fmu.log);
    let (s, _) = fmu.step(0.0, 0.01);
    assert_eq!(s, Fmi3Status::Discard, "{:?}", fmu.log);
    assert!(fmu.get_f64(angle).is_nan());
    let mut fmu = given_inputs();
    let s = unsafe {
        set_float64::<M>(
            fmu.c,
            [angle, grf, angle].as_ptr(),
            3,
            [f64::NAN, 700.0, 0.3].as_ptr(),
            3,
        )
    };
    assert_eq!(s, Fmi3Status::Warning, "{:?}", fmu.log);
    assert_eq!(fmu.step(0.0, 0.01).0, Fmi3Status::Ok, "{:?}", fmu.log);
    assert_eq!(fmu.get_f64(angle), 0.3);
}

/// A Model Exchange instance in Continuous-Time Mode, driven by its input
/// muscle.activeForce (drive = force from activeForce), which it starts at `f0`.
fn continuous_time(f0: f64) -> Fmu {
    let mut fmu = instantiate(true, &token(), false);
    fmu.init();
    fmu.set_enum("drive", 2);
    fmu.set_f64("muscle.activeForce", f0);
    fmu.exit_init();
    fmu.enter_continuous_time();
    fmu
}

/// In Continuous-Time Mode fmi3SetFloat64 records the inputs it sets on the
/// input tracks, as fmi2SetReal does: muscle.activeForce set to 200 N at
/// t = 0.1 s and 300 N at t = 0.2 s reads 320 N at t = 0.22 s (their line,
/// within the continuation's bound of half their range beyond 300 N), and the
/// derivatives there are the FMI 2.0 layer's after the same calls.
#[test]
fn continuous_time_sets_continue_the_inputs_as_fmi2_does() {
    use fmi2::api::model_exchange as me2;
    let (force, nx) = (
        vr("muscle.activeForce"),
        M::DESCRIPTION.continuous_states.len(),
    );
    let mut fmu = continuous_time(250.0);
    let reference = unsafe { fmi2_me(250.0) };
    let (mut dx, mut dx2) = (vec![0.0; nx], vec![0.0; nx]);
    unsafe {
        for (t, f) in [(0.1, 200.0), (0.2, 300.0)] {
            assert_eq!(set_time::<M>(fmu.c, t), Fmi3Status::Ok);
            assert_eq!(set_float64::<M>(fmu.c, &force, 1, &f, 1), Fmi3Status::Ok);
            me2::set_time::<M>(reference, t);
            fmi2::api::values::set_real::<M>(reference, &force, 1, &f);
        }
        assert_eq!(set_time::<M>(fmu.c, 0.22), Fmi3Status::Ok);
        let s = get_continuous_state_derivatives::<M>(fmu.c, dx.as_mut_ptr(), nx);
        assert_eq!(s, Fmi3Status::Ok, "{:?}", fmu.log);
        me2::set_time::<M>(reference, 0.22);
        me2::get_derivatives::<M>(reference, dx2.as_mut_ptr(), nx);
        fmi2::api::free_instance::<M>(reference);
    }
    let continued = 200.0 + (300.0 - 200.0) * (0.22 - 0.1) / (0.2 - 0.1);
    let read = fmu.get_f64(force);
    assert!(
        (read - continued).abs() <= 1e-9,
        "{read} N, not {continued}"
    );
    assert_eq!(dx, dx2, "the FMI 2.0 derivatives");
    assert!(dx.iter().any(|v| *v != 0.0), "a moving state");
}

/// fmi3SetFloat64 refuses by name in Continuous-Time Mode too, where it
/// records the inputs it sets on the input tracks: `time`, an unknown
/// reference, a fixed parameter and an output, each after an input it takes,
/// with fmi3Error and the message of the checked path.
#[test]
fn set_float64_refuses_by_name_with_input_tracks() {
    let cases = [
        (fmi3::TIME_VR, "fmi3SetFloat64: value reference 0 is time or an event indicator: it cannot be set"),
        (999, "fmi3SetFloat64: unknown value reference 999: no Real variable has it"),
        (vr("muscle.b"), "fmi3SetFloat64: muscle.b is a fixed parameter: it can be set only before fmi3ExitInitializationMode"),
        (vr("tendon.force"), "fmi3SetFloat64: tendon.force is an output and cannot be set"),
    ];
    for (r, expected) in cases {
        let fmu = continuous_time(250.0);
        let vrs = [vr("muscle.activeForce"), r];
        let s = unsafe { set_float64::<M>(fmu.c, vrs.as_ptr(), 2, [260.0, 1.0].as_ptr(), 2) };
        refused(&fmu, s, expected);
        assert!(fmu.last_log().ends_with(expected), "{}", fmu.last_log());
    }
}
