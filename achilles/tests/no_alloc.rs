//! After initialization, `fmi2DoStep` and the get/set functions allocate no
//! heap memory (a counting global allocator around the Rust entry points, in
//! every drive); nor, in Model Exchange, does a solver's loop of
//! `fmi2SetTime`, inputs, `fmi2SetContinuousStates`, `fmi2GetDerivatives`,
//! `fmi2GetEventIndicators`, `fmi2CompletedIntegratorStep` and outputs, with
//! evaluations between the times the inputs are set, where the layer continues
//! them (`fmu-core/src/input_tracks.rs`), and an event iteration now and then. The
//! count is per thread, as the tests run in parallel. achilles/tests/memory.rs checks,
//! under valgrind, that nothing leaks.

// The C symbols linked in-process (the cdylib `achilles-fmu`'s whole source), so
// that this binary's allocator counts their allocations.
fmi2::export!(achilles::Achilles);
use achilles::vr;
use fmi2::types::{
    Fmi2Boolean, Fmi2CallbackFunctions, Fmi2Component, Fmi2EventInfo, Fmi2Status,
    FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_MODEL_EXCHANGE, FMI2_TRUE,
};
use fmi2_exports::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::c_int;

/// Counts the allocations of each thread: the tests run in parallel threads,
/// and only the allocations of the thread running the FMU count.
struct Counting;

thread_local! {
    // (a const-initialized Cell: reading it allocates nothing)
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // (try_with: not while the thread's locals are being destroyed)
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The heap allocations this thread makes in `f`.
fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// Instantiated as `interface`, the drive set, initialization exited.
fn initialized(interface: c_int, drive: i32) -> Fmi2Component {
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
            interface,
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
            // α = 3 and F_CE = F_max·a: the adaptive method on each piece of the activation
            let (alpha, source) = (3, 2);
            assert_eq!(
                fmi2SetInteger(c, &vr::TENDON_ALPHA, 1, &alpha),
                Fmi2Status::Ok
            );
            assert_eq!(
                fmi2SetInteger(c, &vr::MUSCLE_ACTIVE_FORCE_SOURCE, 1, &source),
                Fmi2Status::Ok
            );
        }
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        c
    }
}

/// The continuous inputs the tests set, every drive's.
const INPUTS: [u32; 7] = [
    vr::TENDON_FORCE_IN,
    vr::MTU_LENGTH_CHANGE,
    vr::MUSCLE_ACTIVE_FORCE,
    vr::GRF_Y,
    vr::COP_X,
    vr::ANKLE_Y,
    vr::MUSCLE_EXCITATION,
];

/// Which of [`INPUTS`] `drive` reads (the FMU refuses the others): its own,
/// and F_CE's source, the excitation with the length drive (see [`initialized`]).
const fn reads(drive: i32) -> [bool; 7] {
    match drive {
        1 => [true, false, true, false, false, false, false],
        2 => [false, true, false, false, false, false, true],
        _ => [false, false, true, true, true, true, false],
    }
}

/// The inputs `drive` reads, with their values in `u` (and `du`), packed in
/// front of fixed arrays (no heap): (value references, values, derivatives, count).
fn pick(drive: i32, u: &[f64; 7], du: &[f64; 7]) -> ([u32; 7], [f64; 7], [f64; 7], usize) {
    let (mut vrs, mut values, mut rates, mut n) = ([0; 7], [0.0; 7], [0.0; 7], 0);
    for (k, read) in reads(drive).into_iter().enumerate() {
        if read {
            (vrs[n], values[n], rates[n]) = (INPUTS[k], u[k], du[k]);
            n += 1;
        }
    }
    (vrs, values, rates, n)
}

fn outputs() -> Vec<u32> {
    achilles::variables::VARIABLES
        .iter()
        .filter(|v| v.causality == fmi2::table::Causality::Output)
        .map(|v| v.vr)
        .collect()
}

#[test]
fn the_counter_sees_an_allocation_of_this_thread_only() {
    let other = std::thread::spawn(|| {
        for _ in 0..1000 {
            std::hint::black_box(vec![0u8; 16]);
        }
    });
    let n = allocations_during(|| {
        std::hint::black_box(Vec::<u8>::with_capacity(8));
    });
    other.join().unwrap();
    assert_eq!(n, 1);
}

#[test]
fn stepping_and_value_access_do_not_allocate() {
    for drive in [1, 2, 3] {
        let c = initialized(FMI2_CO_SIMULATION, drive);
        let outputs = outputs();
        let mut values = vec![0.0; outputs.len()];
        let orders = [1; 7];
        let count = allocations_during(|| unsafe {
            for k in 0..1000 {
                let t = k as f64 * 1e-3;
                // (the excitation a triangle: the activation's τ switches inside steps)
                let e = if k % 200 < 100 {
                    0.005 * (k % 100) as f64
                } else {
                    0.5
                };
                let de = if k % 200 < 100 { 5.0 } else { -5.0 };
                let u = [500.0 + t, 0.001 * t, 50.0, 600.0, 0.1, 0.08, e];
                let du = [1.0, 0.001, 0.0, 10.0, 0.01, 0.0, de];
                let (inputs, u, du, n) = pick(drive, &u, &du);
                assert_eq!(
                    fmi2SetReal(c, inputs.as_ptr(), n, u.as_ptr()),
                    Fmi2Status::Ok
                );
                assert_eq!(
                    fmi2SetRealInputDerivatives(
                        c,
                        inputs.as_ptr(),
                        n,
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

/// The inputs at `t`, moving (so that the layer keeps and continues them).
fn inputs_at(t: f64) -> [f64; 7] {
    let s = (2.0 * std::f64::consts::PI * t).sin();
    [
        500.0 + 100.0 * s,
        0.001 * t + 0.0005 * s,
        50.0 + 10.0 * t,
        600.0 + 200.0 * s,
        0.1 + 0.01 * t,
        0.08,
        0.5 + 0.4 * s,
    ]
}

/// Event Mode's iteration, then Continuous-Time Mode.
unsafe fn to_continuous_time(c: Fmi2Component) {
    let mut info = Fmi2EventInfo::default();
    loop {
        assert_eq!(
            unsafe { fmi2NewDiscreteStates(c, &mut info) },
            Fmi2Status::Ok
        );
        assert_eq!(info.terminate_simulation, FMI2_FALSE);
        if info.new_discrete_states_needed == FMI2_FALSE {
            break;
        }
    }
    assert_eq!(unsafe { fmi2EnterContinuousTimeMode(c) }, Fmi2Status::Ok);
}

#[test]
fn model_exchange_evaluations_do_not_allocate() {
    let h = 1e-3;
    for drive in [1, 2, 3] {
        let c = initialized(FMI2_MODEL_EXCHANGE, drive);
        unsafe { to_continuous_time(c) };
        let outputs = outputs();
        let mut values = vec![0.0; outputs.len()];
        let mut x = [0.0; 2];
        assert_eq!(
            unsafe { fmi2GetContinuousStates(c, x.as_mut_ptr(), 2) },
            Fmi2Status::Ok
        );
        let (mut dx, mut z) = ([0.0; 2], [0.0]);
        let count = allocations_during(|| unsafe {
            for k in 0..1000 {
                let t = k as f64 * h;
                // a step of explicit Euler, the inputs set where the solver evaluates
                let (inputs, u, _, n) = pick(drive, &inputs_at(t), &[0.0; 7]);
                assert_eq!(fmi2SetTime(c, t), Fmi2Status::Ok);
                assert_eq!(
                    fmi2SetReal(c, inputs.as_ptr(), n, u.as_ptr()),
                    Fmi2Status::Ok
                );
                assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 2), Fmi2Status::Ok);
                assert_eq!(
                    fmi2GetDerivatives(c, dx.as_mut_ptr(), 2),
                    Fmi2Status::Ok,
                    "drive {drive}, t = {t}"
                );
                assert_eq!(fmi2GetEventIndicators(c, z.as_mut_ptr(), 1), Fmi2Status::Ok);
                let (mut event, mut terminate): (Fmi2Boolean, Fmi2Boolean) = (1, 1);
                assert_eq!(
                    fmi2CompletedIntegratorStep(c, FMI2_TRUE, &mut event, &mut terminate),
                    Fmi2Status::Ok,
                    "drive {drive}, t = {t}"
                );
                assert_eq!((event, terminate), (FMI2_FALSE, FMI2_FALSE));
                assert_eq!(
                    fmi2GetReal(c, outputs.as_ptr(), outputs.len(), values.as_mut_ptr()),
                    Fmi2Status::Ok
                );
                // and where it does not set them: the layer continues the
                // inputs from the values it has, between them (half a step
                // back) and beyond them (half a step on)
                for s in [-0.5 * h, 0.5 * h] {
                    if t + s < 0.0 {
                        continue;
                    }
                    let p = [x[0] + s * dx[0], x[1] + s * dx[1]];
                    assert_eq!(fmi2SetTime(c, t + s), Fmi2Status::Ok);
                    assert_eq!(fmi2SetContinuousStates(c, p.as_ptr(), 2), Fmi2Status::Ok);
                    let mut dp = [0.0; 2];
                    assert_eq!(fmi2GetDerivatives(c, dp.as_mut_ptr(), 2), Fmi2Status::Ok);
                    assert_eq!(fmi2GetEventIndicators(c, z.as_mut_ptr(), 1), Fmi2Status::Ok);
                }
                x[0] += h * dx[0];
                x[1] += h * dx[1];
                if k % 100 == 99 {
                    // an event, as where an indicator changes sign
                    assert_eq!(fmi2EnterEventMode(c), Fmi2Status::Ok);
                    to_continuous_time(c);
                }
            }
        });
        assert_eq!(
            count, 0,
            "drive {drive}: {count} heap allocations in 1000 Model Exchange steps"
        );
        assert!(values.iter().all(|v| v.is_finite()));
        assert!(x[0].is_finite() && dx[0].is_finite() && z[0].is_finite());
        unsafe { fmi2FreeInstance(c) };
    }
}
