//! Cost of one `fmi2DoStep` through the C ABI, for the linear force-driven and
//! the non-linear (adaptive) length-driven cases. Prints ns per step.
//!
//! `cargo bench -p achilles --bench do_step`

use achilles::fmi2::exports::*;
use achilles::fmi2::types::{Fmi2CallbackFunctions, Fmi2Component, Fmi2Status, FMI2_CO_SIMULATION};
use achilles::vr;
use std::ffi::CString;
use std::hint::black_box;
use std::time::Instant;

fn instantiate() -> Fmi2Component {
    let callbacks = Box::leak(Box::new(Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }));
    let name = CString::new("bench").unwrap();
    let guid = CString::new(achilles::GUID).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

/// Steps `steps` times with h = 1 ms after `setup`, returning ns per step.
fn measure(setup: impl Fn(Fmi2Component), steps: usize) -> f64 {
    let c = instantiate();
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        setup(c);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        let h = 1e-3;
        let start = Instant::now();
        for i in 0..steps {
            let status = fmi2DoStep(c, black_box(i as f64 * h), h, 1);
            debug_assert_eq!(status, Fmi2Status::Ok);
        }
        let elapsed = start.elapsed();
        let mut out = [0.0];
        fmi2GetReal(c, &vr::TENDON_FORCE, 1, out.as_mut_ptr());
        black_box(out);
        fmi2FreeInstance(c);
        elapsed.as_nanos() as f64 / steps as f64
    }
}

fn main() {
    let steps = 2_000_000;
    let force = measure(
        |c| unsafe {
            fmi2SetReal(
                c,
                [vr::TENDON_FORCE_IN, vr::MUSCLE_ACTIVE_FORCE].as_ptr(),
                2,
                [1500.0, 200.0].as_ptr(),
            );
        },
        steps,
    );
    let length = measure(
        |c| unsafe {
            fmi2SetInteger(
                c,
                [vr::DRIVE, vr::TENDON_ALPHA].as_ptr(),
                2,
                [2, 3].as_ptr(),
            );
            fmi2SetReal(
                c,
                [vr::MTU_LENGTH_CHANGE, vr::MUSCLE_ACTIVE_FORCE].as_ptr(),
                2,
                [0.004, 50.0].as_ptr(),
            );
        },
        steps / 20,
    );
    println!("fmi2DoStep, linear force-driven (alpha = 1, exact):       {force:8.1} ns/step");
    println!("fmi2DoStep, non-linear length-driven (alpha = 3, adaptive): {length:8.1} ns/step");
}
