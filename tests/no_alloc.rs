//! After initialization, `fmi2DoStep` and the get/set functions allocate no
//! heap memory (a counting global allocator around the Rust entry points, in
//! every drive). tests/memory.rs checks, under valgrind, that nothing leaks.

use achilles::fmi2::exports::*;
use achilles::fmi2::types::{Fmi2CallbackFunctions, Fmi2Component, Fmi2Status, FMI2_CO_SIMULATION};
use achilles::vr;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

fn initialized(drive: i32) -> Fmi2Component {
    let callbacks = Box::leak(Box::new(Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }));
    let guid = std::ffi::CString::new(achilles::GUID).unwrap();
    unsafe {
        let c = fmi2Instantiate(
            c"alloc".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2SetInteger(c, &vr::DRIVE, 1, &drive), Fmi2Status::Ok);
        if drive == 2 {
            let alpha = 3;
            assert_eq!(
                fmi2SetInteger(c, &vr::TENDON_ALPHA, 1, &alpha),
                Fmi2Status::Ok
            );
        }
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        c
    }
}

#[test]
fn stepping_and_value_access_do_not_allocate() {
    for drive in [1, 2, 3] {
        let c = initialized(drive);
        let inputs = [
            vr::TENDON_FORCE_IN,
            vr::MTU_LENGTH_CHANGE,
            vr::MUSCLE_ACTIVE_FORCE,
            vr::GRF_Y,
            vr::COP_X,
            vr::ANKLE_Y,
        ];
        let outputs: Vec<u32> = achilles::variables::VARIABLES
            .iter()
            .filter(|v| v.causality == achilles::variables::Causality::Output)
            .map(|v| v.vr)
            .collect();
        let mut values = vec![0.0; outputs.len()];
        let orders = [1; 6];
        let count = allocations_during(|| unsafe {
            for k in 0..1000 {
                let t = k as f64 * 1e-3;
                let u = [500.0 + t, 0.001 * t, 50.0, 600.0, 0.1, 0.08];
                let du = [1.0, 0.001, 0.0, 10.0, 0.01, 0.0];
                assert_eq!(
                    fmi2SetReal(c, inputs.as_ptr(), inputs.len(), u.as_ptr()),
                    Fmi2Status::Ok
                );
                assert_eq!(
                    fmi2SetRealInputDerivatives(
                        c,
                        inputs.as_ptr(),
                        inputs.len(),
                        orders.as_ptr(),
                        du.as_ptr()
                    ),
                    Fmi2Status::Ok
                );
                assert_eq!(
                    fmi2DoStep(c, t, 1e-3, 1),
                    Fmi2Status::Ok,
                    "drive {drive}, step {k}"
                );
                assert_eq!(
                    fmi2GetReal(c, outputs.as_ptr(), outputs.len(), values.as_mut_ptr()),
                    Fmi2Status::Ok
                );
                let mut d = 0;
                assert_eq!(fmi2GetInteger(c, &vr::DRIVE, 1, &mut d), Fmi2Status::Ok);
            }
        });
        assert_eq!(
            count, 0,
            "drive {drive}: {count} heap allocations in 1000 steps"
        );
        assert!(values.iter().all(|v| v.is_finite()));
        unsafe { fmi2FreeInstance(c) };
    }
}
