//! The FMI 3.0 FMU-state functions over the Achilles model: a state got at
//! t1 and set after running on to t2 gives the first run's outputs (CS) or
//! continuous states and derivatives (ME) again bit for bit, as does the
//! same state serialized and deserialized into a fresh instance; each misuse
//! (NULL, a freed or foreign state, garbage, truncated, another build's or
//! an FMI 2.0 state's bytes, a state of the other interface) is fmi3Error
//! with its reason logged.

mod common;

use common::*;
use fmi3::api::fmu_state::*;
use fmi3::api::model_exchange::*;
use fmi3::types::*;
use fmu_core::table::{Causality, Kind};
use fmu_core::Model;
use std::ptr;

/// The value references of the Float64 outputs.
fn outputs() -> Vec<u32> {
    M::DESCRIPTION
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
        .map(|v| v.vr)
        .collect()
}

impl Fmu {
    fn get_state(&mut self) -> Fmi3FmuState {
        let mut state: Fmi3FmuState = ptr::null_mut();
        let s = unsafe { get_fmu_state::<M>(self.c, &mut state) };
        assert_eq!(s, Fmi3Status::Ok, "{:?}", self.log);
        state
    }
    fn set_state(&mut self, state: Fmi3FmuState) {
        let s = unsafe { set_fmu_state::<M>(self.c, state) };
        assert_eq!(s, Fmi3Status::Ok, "{:?}", self.log);
    }
    fn serialize(&mut self, state: Fmi3FmuState) -> Vec<u8> {
        let mut size = 0;
        let s = unsafe { serialized_fmu_state_size::<M>(self.c, state, &mut size) };
        assert_eq!(s, Fmi3Status::Ok, "{:?}", self.log);
        let mut bytes = vec![0u8; size];
        let s = unsafe { serialize_fmu_state::<M>(self.c, state, bytes.as_mut_ptr(), size) };
        assert_eq!(s, Fmi3Status::Ok, "{:?}", self.log);
        bytes
    }
    fn deserialize(&mut self, bytes: &[u8]) -> (Fmi3Status, Fmi3FmuState) {
        let mut state: Fmi3FmuState = ptr::null_mut();
        let s =
            unsafe { deserialize_fmu_state::<M>(self.c, bytes.as_ptr(), bytes.len(), &mut state) };
        (s, state)
    }
    /// Co-Simulation steps of `h` from `t0` to `t0 + n h`: the outputs after each.
    fn cs_run(&mut self, t0: f64, h: f64, n: usize) -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                let (s, _) = self.step(t0 + i as f64 * h, h);
                assert_eq!(s, Fmi3Status::Ok, "{:?}", self.log);
                outputs().into_iter().map(|r| self.get_f64(r)).collect()
            })
            .collect()
    }
}

/// An instance of Model Exchange (`me`) or Co-Simulation out of
/// Initialization Mode, isometric at 250 N of active force.
fn initialized(me: bool) -> Fmu {
    let mut fmu = instantiate(me, &token(), false);
    assert!(!fmu.c.is_null(), "{:?}", fmu.log);
    fmu.init();
    fmu.set_enum("drive", 2);
    fmu.set_f64("muscle.activeForce", 250.0);
    fmu.exit_init();
    fmu
}

/// A Co-Simulation instance stepped to t1 = 0.2 s.
fn cs_at_t1() -> Fmu {
    let mut fmu = initialized(false);
    fmu.cs_run(0.0, 0.01, 20);
    fmu
}

/// From t1 = 0.2 s: the active force raised to 400 N, on to t2 = 0.5 s.
fn cs_on_to_t2(fmu: &mut Fmu) -> Vec<Vec<f64>> {
    fmu.set_f64("muscle.activeForce", 400.0);
    fmu.cs_run(0.2, 0.01, 30)
}

#[test]
fn co_simulation_resumes_from_a_state_bit_for_bit_here_and_in_a_fresh_instance() {
    let mut fmu = cs_at_t1();
    let state = fmu.get_state();
    let first = cs_on_to_t2(&mut fmu);
    assert!((fmu.get_f64(fmi3::TIME_VR) - 0.5).abs() < 1e-12);
    fmu.set_state(state);
    assert_eq!(fmu.get_f64(fmi3::TIME_VR), 0.2, "time back at t1");
    assert_eq!(
        fmu.get_f64(vr("muscle.activeForce")),
        250.0,
        "the input back"
    );
    assert_eq!(cs_on_to_t2(&mut fmu), first);
    assert_ne!(first[0], first[29], "the outputs move over the run");

    let bytes = fmu.serialize(state);
    let mut fresh = instantiate(false, &token(), false);
    let (s, restored) = fresh.deserialize(&bytes);
    assert_eq!(s, Fmi3Status::Ok, "{:?}", fresh.log);
    fresh.set_state(restored);
    assert_eq!(cs_on_to_t2(&mut fresh), first);
    // a state got again into the same slot is updated in place
    let mut again = state;
    assert_eq!(
        unsafe { get_fmu_state::<M>(fmu.c, &mut again) },
        Fmi3Status::Ok
    );
    assert_eq!(again, state);
    let mut freed = state;
    assert_eq!(
        unsafe { free_fmu_state::<M>(fmu.c, &mut freed) },
        Fmi3Status::Ok
    );
    assert!(freed.is_null());
}

/// A Model Exchange instance in Continuous-Time Mode.
fn me_instance() -> Fmu {
    let mut fmu = initialized(true);
    fmu.enter_continuous_time();
    fmu
}

/// `n` explicit Euler steps of `h` from `t0`: the states and derivatives after each.
fn euler(fmu: &Fmu, t0: f64, h: f64, n: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let nx = M::DESCRIPTION.continuous_states.len();
    let (mut x, mut dx) = (vec![0.0; nx], vec![0.0; nx]);
    let (mut enter, mut stop) = (false, false);
    (0..n)
        .map(|i| unsafe {
            assert_eq!(
                get_continuous_states::<M>(fmu.c, x.as_mut_ptr(), nx),
                Fmi3Status::Ok
            );
            assert_eq!(
                get_continuous_state_derivatives::<M>(fmu.c, dx.as_mut_ptr(), nx),
                Fmi3Status::Ok
            );
            let next: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
            assert_eq!(
                set_time::<M>(fmu.c, t0 + (i + 1) as f64 * h),
                Fmi3Status::Ok
            );
            assert_eq!(
                set_continuous_states::<M>(fmu.c, next.as_ptr(), nx),
                Fmi3Status::Ok,
                "{:?}",
                fmu.log
            );
            assert_eq!(
                completed_integrator_step::<M>(fmu.c, false, &mut enter, &mut stop),
                Fmi3Status::Ok
            );
            (next, dx.clone())
        })
        .collect()
}

#[test]
fn model_exchange_resumes_from_a_state_bit_for_bit_here_and_in_a_fresh_instance() {
    let mut fmu = me_instance();
    euler(&fmu, 0.0, 1e-4, 100);
    let state = fmu.get_state();
    let first = euler(&fmu, 0.01, 1e-4, 200);
    assert_ne!(first[0].0, first[199].0, "the states move");
    fmu.set_state(state);
    assert_eq!(fmu.get_f64(fmi3::TIME_VR), 0.01, "time back at t1");
    assert_eq!(euler(&fmu, 0.01, 1e-4, 200), first);

    let bytes = fmu.serialize(state);
    let mut fresh = instantiate(true, &token(), false);
    let (s, restored) = fresh.deserialize(&bytes);
    assert_eq!(s, Fmi3Status::Ok, "{:?}", fresh.log);
    fresh.set_state(restored);
    assert_eq!(euler(&fresh, 0.01, 1e-4, 200), first);
    // the state machine's place came with it: ME's Continuous-Time Mode
    let mut cs = instantiate(false, &token(), false);
    let s = cs.deserialize(&bytes).0;
    refused(&cs, s, "fmi3DeserializeFMUState: the serialized FMU state is invalid: it holds no state a Co-Simulation instance can continue from");
}

/// The serialized bytes of an FMI 2.0 Achilles instance's state.
fn fmi2_state_bytes() -> Vec<u8> {
    use fmi2::api::{self as a2, fmu_state as s2};
    use fmi2::types::*;
    let c = fmi2_instance(FMI2_CO_SIMULATION);
    unsafe {
        let mut state: Fmi2FmuState = ptr::null_mut();
        assert_eq!(s2::get_fmu_state::<M>(c, &mut state), Fmi2Status::Ok);
        let mut size = 0;
        assert_eq!(
            s2::serialized_fmu_state_size::<M>(c, state, &mut size),
            Fmi2Status::Ok
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            s2::serialize_fmu_state::<M>(c, state, bytes.as_mut_ptr() as *mut Fmi2Byte, size),
            Fmi2Status::Ok
        );
        a2::free_instance::<M>(c);
        bytes
    }
}

#[test]
fn each_misuse_of_the_fmu_state_functions_is_fmi3_error_with_its_reason() {
    let mut fmu = cs_at_t1();
    let c = fmu.c;
    let reset = |fmu: &Fmu| {
        // back to a usable instance after each Error (the state stays owned)
        assert_eq!(unsafe { fmi3::api::reset::<M>(fmu.c) }, Fmi3Status::Ok)
    };
    let s = unsafe { get_fmu_state::<M>(c, ptr::null_mut()) };
    refused(&fmu, s, "fmi3GetFMUState: FMUState is NULL");
    reset(&fmu);
    let state = fmu.get_state();
    let bytes = fmu.serialize(state);
    let mut small = vec![0u8; bytes.len() - 1];
    let s = unsafe { serialize_fmu_state::<M>(c, state, small.as_mut_ptr(), small.len()) };
    refused(
        &fmu,
        s,
        &format!(
            "size = {} is smaller than the {} bytes fmi3SerializedFMUStateSize reported",
            bytes.len() - 1,
            bytes.len()
        ),
    );
    reset(&fmu);
    let s = unsafe { serialize_fmu_state::<M>(c, state, ptr::null_mut(), 0) };
    refused(&fmu, s, "fmi3SerializeFMUState: serializedState is NULL");
    reset(&fmu);
    let s = unsafe { serialized_fmu_state_size::<M>(c, state, ptr::null_mut()) };
    refused(&fmu, s, "fmi3SerializedFMUStateSize: size is NULL");
    reset(&fmu);
    let s = unsafe { set_fmu_state::<M>(c, ptr::null_mut()) };
    refused(
        &fmu,
        s,
        "fmi3SetFMUState: FMUState 0x0 is not a live FMU state of this instance",
    );
    reset(&fmu);
    // another instance's state
    let mut other = cs_at_t1();
    let foreign = other.get_state();
    let s = unsafe { set_fmu_state::<M>(c, foreign) };
    refused(&fmu, s, "is not a live FMU state of this instance");
    reset(&fmu);
    // a freed state, to every function that takes one
    let mut freed = state;
    assert_eq!(
        unsafe { free_fmu_state::<M>(c, &mut freed) },
        Fmi3Status::Ok
    );
    let mut again = state;
    let mut size = 0;
    let calls: [(&str, Fmi3Status); 4] = unsafe {
        [
            ("fmi3SetFMUState", set_fmu_state::<M>(c, state)),
            (
                "fmi3SerializedFMUStateSize",
                serialized_fmu_state_size::<M>(c, state, &mut size),
            ),
            (
                "fmi3SerializeFMUState",
                serialize_fmu_state::<M>(c, state, small.as_mut_ptr(), small.len()),
            ),
            ("fmi3FreeFMUState", free_fmu_state::<M>(c, &mut again)),
        ]
    };
    let reasons: Vec<&String> = fmu.log.iter().rev().take(4).collect();
    for ((name, s), logged) in calls.iter().zip(reasons.into_iter().rev()) {
        assert_eq!(*s, Fmi3Status::Error, "{name}");
        assert!(
            logged.contains(&format!(
                "{name}: FMUState {state:p} is not a live FMU state of this instance"
            )),
            "{logged}"
        );
    }
    reset(&fmu);
    let s = unsafe { free_fmu_state::<M>(c, ptr::null_mut()) };
    refused(&fmu, s, "fmi3FreeFMUState: FMUState is NULL");
    reset(&fmu);
    let mut none: Fmi3FmuState = ptr::null_mut();
    assert_eq!(
        unsafe { free_fmu_state::<M>(c, &mut none) },
        Fmi3Status::Ok,
        "NULL: nothing to free"
    );
    // bytes that are no state of this build
    let invalid = "fmi3DeserializeFMUState: the serialized FMU state is invalid: ";
    let mut foreign_token = bytes.clone();
    foreign_token[12] ^= 1; // (after the magic and the token's length)
    let cases: [(&[u8], &str); 5] = [
        (
            b"garbage bytes, not a state",
            "it does not start with the FMU state marker",
        ),
        (
            &fmi2_state_bytes(),
            "it does not start with the FMU state marker",
        ),
        (&bytes[..bytes.len() / 2], "truncated"),
        (&bytes[..20], "truncated instantiationToken"),
        (
            &foreign_token,
            "it was saved by a different build of the FMU (instantiationToken differs)",
        ),
    ];
    for (data, reason) in cases {
        let s = fmu.deserialize(data).0;
        refused(&fmu, s, &format!("{invalid}{reason}"));
        reset(&fmu);
    }
    let s = unsafe { deserialize_fmu_state::<M>(c, ptr::null(), 0, &mut none) };
    refused(&fmu, s, "serializedState or FMUState is NULL");
    // a freed instance: refused without being touched
    let live = other.c;
    unsafe { fmi3::api::free_instance::<M>(live) };
    other.c = ptr::null_mut();
    let mut slot: Fmi3FmuState = ptr::null_mut();
    assert_eq!(
        unsafe { get_fmu_state::<M>(live, &mut slot) },
        Fmi3Status::Error
    );
    assert!(slot.is_null());
    drop(fmu);
}
