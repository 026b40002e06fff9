//! The harness of the FMI 3.0 runtime tests: an Achilles instance made and
//! driven through the generic `fmi3::api` functions with their C arguments,
//! its log collected.
#![allow(dead_code)]

use achilles::Achilles;
use fmi3::api::co_simulation::{do_step, StepOut};
use fmi3::api::values::*;
use fmi3::api::{self, Instantiation};
use fmi3::types::*;
use fmu_core::Model;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr;

pub type M = Achilles;

pub fn vr(name: &str) -> u32 {
    M::DESCRIPTION
        .by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

pub fn token() -> String {
    fmi3::build::model_description(M::DESCRIPTION, "0.1.0")
        .expect("3.0 description")
        .0
}

/// The messages an instance logged, as "status category: message".
pub type Log = Vec<String>;

pub unsafe extern "C" fn collect(
    env: *mut c_void,
    status: Fmi3Status,
    category: Fmi3String,
    message: Fmi3String,
) {
    // SAFETY: env is the test's Box<Log>; the strings are the FMU's, valid for the call.
    let log = unsafe { &mut *(env as *mut Log) };
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.push(format!("{status:?} {}: {}", text(category), text(message)));
}

pub struct Fmu {
    pub c: Fmi3Instance,
    pub log: Box<Log>,
    _strings: [CString; 2],
}

pub fn instantiate(me: bool, token: &str, event_mode_used: bool) -> Fmu {
    let mut log = Box::new(Log::new());
    let strings = [c"test".to_owned(), CString::new(token).unwrap()];
    let args = Instantiation {
        instance_name: strings[0].as_ptr(),
        instantiation_token: strings[1].as_ptr(),
        resource_path: ptr::null(),
        logging_on: false,
        instance_environment: &mut *log as *mut Log as *mut c_void,
        log_message: Some(collect),
    };
    // SAFETY: the strings live as long as the instance (in Fmu).
    let c = unsafe {
        if me {
            api::instantiate_model_exchange::<M>(&self::token(), args)
        } else {
            api::instantiate_co_simulation::<M>(&self::token(), args, event_mode_used)
        }
    };
    Fmu {
        c,
        log,
        _strings: strings,
    }
}

impl Fmu {
    pub fn last_log(&self) -> &str {
        self.log.last().map_or("", |s| s.as_str())
    }
    pub fn set_f64(&mut self, name: &str, v: f64) {
        let s = unsafe { set_float64::<M>(self.c, &vr(name), 1, &v, 1) };
        assert_eq!(s, Fmi3Status::Ok, "set {name}: {:?}", self.log);
    }
    pub fn get_f64(&mut self, r: u32) -> f64 {
        let mut v = f64::NAN;
        let s = unsafe { get_float64::<M>(self.c, &r, 1, &mut v, 1) };
        assert_eq!(s, Fmi3Status::Ok, "get {r}: {:?}", self.log);
        v
    }
    pub fn set_enum(&mut self, name: &str, v: i64) {
        let s = unsafe { set_integer::<M, i64>(self.c, true, &vr(name), 1, &v, 1) };
        assert_eq!(s, Fmi3Status::Ok, "set {name}: {:?}", self.log);
    }
    pub fn init(&mut self) {
        let s = unsafe { api::enter_initialization_mode::<M>(self.c, 0.0, false, 0.0) };
        assert_eq!(s, Fmi3Status::Ok, "{:?}", self.log);
    }
    pub fn exit_init(&mut self) {
        let s = unsafe { api::exit_initialization_mode::<M>(self.c) };
        assert_eq!(s, Fmi3Status::Ok, "{:?}", self.log);
    }
    pub fn step(&mut self, t: f64, h: f64) -> (Fmi3Status, f64) {
        let (mut a, mut b, mut e, mut last) = (true, true, true, f64::NAN);
        let out = StepOut {
            event_handling_needed: &mut a,
            terminate_simulation: &mut b,
            early_return: &mut e,
            last_successful_time: &mut last,
        };
        let s = unsafe { do_step::<M>(self.c, t, h, false, out) };
        if s == Fmi3Status::Ok {
            assert!(!a && !b && !e, "no events, no early return");
        }
        (s, last)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { api::free_instance::<M>(self.c) };
    }
}
/// Asserts that `status` is fmi3Error and that the last message says `reason`.
pub fn refused(fmu: &Fmu, status: Fmi3Status, reason: &str) {
    assert_eq!(status, Fmi3Status::Error, "{reason}: {:?}", fmu.log);
    assert!(
        fmu.last_log().starts_with("Error logStatusError: "),
        "{}",
        fmu.last_log()
    );
    assert!(
        fmu.last_log().contains(reason),
        "{reason} not in {}",
        fmu.last_log()
    );
}

/// An FMI 2.0 Achilles instance of `kind` (the reference layer), instantiated
/// without callbacks.
pub fn fmi2_instance(kind: std::ffi::c_int) -> fmi2::types::Fmi2Component {
    let guid = CString::new(M::GUID).unwrap();
    // SAFETY: zeroed callbacks are NULL ones, which the layer accepts.
    let functions: fmi2::types::Fmi2CallbackFunctions = unsafe { std::mem::zeroed() };
    // SAFETY: the strings are NUL-terminated and live for the call.
    let c = unsafe {
        fmi2::api::instantiate::<M>(
            c"ref".as_ptr(),
            kind,
            guid.as_ptr(),
            ptr::null(),
            &functions,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

impl Fmu {
    /// Event Mode to Continuous-Time Mode (Model Exchange): the discrete
    /// states updated, then `fmi3EnterContinuousTimeMode`; the update's
    /// (discreteStatesNeedUpdate, terminateSimulation).
    pub fn enter_continuous_time(&mut self) -> (bool, bool) {
        use fmi3::api::model_exchange::*;
        let (mut a, mut b, mut c, mut d, mut e, mut next) =
            (true, true, true, true, true, f64::NAN);
        let out = DiscreteStatesOut {
            discrete_states_need_update: &mut a,
            terminate_simulation: &mut b,
            nominals_of_continuous_states_changed: &mut c,
            values_of_continuous_states_changed: &mut d,
            next_event_time_defined: &mut e,
            next_event_time: &mut next,
        };
        unsafe {
            assert_eq!(
                update_discrete_states::<M>(self.c, out),
                Fmi3Status::Ok,
                "{:?}",
                self.log
            );
            assert_eq!(
                enter_continuous_time_mode::<M>(self.c),
                Fmi3Status::Ok,
                "{:?}",
                self.log
            );
        }
        (a, b)
    }
}
