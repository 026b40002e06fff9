//! The generated FMI 3.0 description claims nothing the runtime refuses:
//! every capability attribute of its `<ModelExchange>` and `<CoSimulation>`
//! is read, and each one claimed is called through the C symbols of
//! `fmi3::export!` (compiled into this test as into the cdylib) and must
//! answer fmi3OK; an attribute this test has no call for fails it, so that a
//! new claim cannot pass unchecked. `maxOutputDerivativeOrder = 0` is held to
//! `fmi3GetOutputDerivatives` answering fmi3Error with its reason.

fmi3::export!(achilles::Achilles);

mod common;

use common::{collect, vr, Log};
use fmi3::types::*;
use fmi3_exports::*;
use quick_xml::events::Event;
use std::collections::BTreeMap;
use std::ffi::{c_void, CString};
use std::ptr;

/// The interface elements of the 3.0 description and their attributes.
fn interfaces() -> Vec<(String, BTreeMap<String, String>)> {
    let (_, xml) = fmi3::build::model_description(
        <achilles::Achilles as fmu_core::Model>::DESCRIPTION,
        env!("CARGO_PKG_VERSION"),
    )
    .expect("the 3.0 description");
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                if tag == "ModelExchange" || tag == "CoSimulation" {
                    let attributes = e.attributes().map(|a| {
                        let a = a.expect("attribute");
                        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                        (key, a.unescape_value().expect("value").into_owned())
                    });
                    out.push((tag, attributes.collect()));
                }
            }
            Event::Eof => return out,
            _ => {}
        }
    }
}

/// An instance made through the C symbols, its log collected.
struct Instance {
    c: Fmi3Instance,
    log: Box<Log>,
    me: bool,
}

impl Instance {
    /// Model Exchange (`me`) or Co-Simulation, initialized: in Continuous-Time
    /// Mode or Step Mode at t = 0, isometric at 250 N.
    fn new(me: bool) -> Self {
        let (token, _) = fmi3::build::model_description(
            <achilles::Achilles as fmu_core::Model>::DESCRIPTION,
            env!("CARGO_PKG_VERSION"),
        )
        .unwrap();
        let token = CString::new(token).unwrap();
        let mut log = Box::new(Log::new());
        let env = &mut *log as *mut Log as *mut c_void;
        let name = c"claims".as_ptr();
        let c = unsafe {
            if me {
                fmi3InstantiateModelExchange(
                    name,
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    false,
                    env,
                    Some(collect),
                )
            } else {
                fmi3InstantiateCoSimulation(
                    name,
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    false,
                    false,
                    false,
                    ptr::null(),
                    0,
                    env,
                    Some(collect),
                    None,
                )
            }
        };
        assert!(!c.is_null(), "{log:?}");
        let this = Self { c, log, me };
        unsafe {
            this.ok(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0));
            this.ok(fmi3SetInt64(c, &vr("drive"), 1, &2, 1));
            this.ok(fmi3SetFloat64(c, &vr("muscle.activeForce"), 1, &250.0, 1));
            this.ok(fmi3ExitInitializationMode(c));
            if me {
                let (mut a, mut b, mut d, mut e, mut f, mut t) =
                    (false, false, false, false, false, 0.0);
                this.ok(fmi3UpdateDiscreteStates(
                    c, &mut a, &mut b, &mut d, &mut e, &mut f, &mut t,
                ));
                this.ok(fmi3EnterContinuousTimeMode(c));
            }
        }
        this
    }

    fn ok(&self, status: Fmi3Status) {
        assert_eq!(status, Fmi3Status::Ok, "{:?}", self.log);
    }

    /// Moves time on by `h`: a communication step, or a solver step.
    fn advance(&self, t: f64, h: f64) {
        let (mut a, mut b, mut e, mut last) = (false, false, false, 0.0);
        unsafe {
            if self.me {
                self.ok(fmi3SetTime(self.c, t + h));
                self.ok(fmi3CompletedIntegratorStep(self.c, true, &mut a, &mut b));
            } else {
                self.ok(fmi3DoStep(
                    self.c, t, h, true, &mut a, &mut b, &mut e, &mut last,
                ));
            }
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

/// `canGetAndSetFMUState`: a state got, time moved on, the state set: time is back.
fn get_and_set(me: bool) {
    let i = Instance::new(me);
    let mut state: Fmi3FmuState = ptr::null_mut();
    let mut t = 0.0;
    unsafe {
        i.ok(fmi3GetFMUState(i.c, &mut state));
        i.advance(0.0, 0.1);
        i.ok(fmi3SetFMUState(i.c, state));
        i.ok(fmi3GetFloat64(i.c, &0, 1, &mut t, 1));
        i.ok(fmi3FreeFMUState(i.c, &mut state));
    }
    assert_eq!(t, 0.0);
}

/// `canSerializeFMUState`: a state serialized, deserialized and set.
fn serialize(me: bool) {
    let i = Instance::new(me);
    let (mut state, mut back): (Fmi3FmuState, Fmi3FmuState) = (ptr::null_mut(), ptr::null_mut());
    let mut size = 0;
    unsafe {
        i.ok(fmi3GetFMUState(i.c, &mut state));
        i.ok(fmi3SerializedFMUStateSize(i.c, state, &mut size));
        let mut bytes = vec![0u8; size];
        i.ok(fmi3SerializeFMUState(i.c, state, bytes.as_mut_ptr(), size));
        i.ok(fmi3DeserializeFMUState(
            i.c,
            bytes.as_ptr(),
            size,
            &mut back,
        ));
        i.ok(fmi3SetFMUState(i.c, back));
    }
}

/// `maxOutputDerivativeOrder`: 0 is held to the call's refusal, with its reason.
fn output_derivatives(order: i32) {
    let i = Instance::new(false);
    let (force, mut d) = (vr("tendon.force"), 0.0);
    let status = unsafe { fmi3GetOutputDerivatives(i.c, &force, 1, &order.max(1), &mut d, 1) };
    if order >= 1 {
        i.ok(status);
    } else {
        assert_eq!(status, Fmi3Status::Error);
        let last = i.log.last().expect("a logged reason");
        assert!(last.contains(fmi3::api::NO_OUTPUT_DERIVATIVES), "{last}");
    }
}

/// Checks the claim `name = value` of interface `tag`.
fn check(tag: &str, name: &str, value: &str) {
    let me = tag == "ModelExchange";
    let claimed = value == "true";
    match name {
        "modelIdentifier" => assert_eq!(value, "Achilles"),
        "canGetAndSetFMUState" if claimed => get_and_set(me),
        "canSerializeFMUState" if claimed => serialize(me),
        "canBeInstantiatedOnlyOncePerProcess" if !claimed => {
            let (_a, _b) = (Instance::new(me), Instance::new(me));
        }
        "canHandleVariableCommunicationStepSize" if claimed => {
            let i = Instance::new(false);
            i.advance(0.0, 0.01);
            i.advance(0.01, 0.03);
        }
        "needsCompletedIntegratorStep" => Instance::new(true).advance(0.0, 1e-3),
        "maxOutputDerivativeOrder" => output_derivatives(value.parse().expect("an integer")),
        // not claimed: nothing the runtime must do
        "providesDirectionalDerivatives" | "providesIntermediateUpdate" | "hasEventMode"
            if !claimed => {}
        _ => panic!("{tag} declares {name} = {value}: this test has no call that checks it"),
    }
}

#[test]
fn every_capability_the_generated_3_0_description_claims_is_answered_by_the_runtime() {
    let interfaces = interfaces();
    let tags: Vec<&str> = interfaces.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(tags, ["ModelExchange", "CoSimulation"]);
    for (tag, attributes) in &interfaces {
        for (name, value) in attributes {
            check(tag, name, value);
        }
    }
    let claims = &interfaces[1].1;
    assert_eq!(claims["canGetAndSetFMUState"], "true");
    assert_eq!(claims["maxOutputDerivativeOrder"], "0");
}
