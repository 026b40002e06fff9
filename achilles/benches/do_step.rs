//! Cost of `fmi2DoStep` through the C ABI, in-process, and what an instance costs in memory.
//!
//! `cargo bench -p achilles --bench do_step` prints, each with its ratio to the target
//! or to the C competitor measured in the same run:
//! - ns per Model Exchange cycle (`fmi2SetTime` + `fmi2SetContinuousStates` +
//!   `fmi2GetDerivatives`) and per `fmi2SetReal` value;
//! - ns per `fmi2DoStep` (h = 1 ms, best of several batches) for the linear force-driven
//!   case (α = 1, one exact exponential step), the non-linear length-driven case
//!   (α = 3, adaptive Dormand–Prince; held input, and a 1 Hz sine given with its
//!   derivative), and the inverse-dynamics drive fed OpenSim subject01's walk (12 inputs
//!   and their derivatives set before every step, the step alone by difference with the
//!   same loop without the step);
//! - heap allocations per step, counted by this binary's global allocator (the FMU is
//!   linked in-process: `fmi2::export!(achilles::Achilles)`, the
//!   cdylib's whole source, expanded here and called through function pointers
//!   as an importer would);
//! - bytes per instance: `size_of` the instance struct, and the heap blocks and bytes
//!   `fmi2Instantiate` leaves allocated (the instance's box included);
//! - the same `fmi2DoStep` loop on the C Dahlquist test FMU
//!   (`harness/tests/fixtures/dahlquist`, compiled here with `cc -O2 -shared -fPIC`,
//!   dlopened), explicit Euler and exact, and on the packaged `Achilles.so` when found
//!   (`ACHILLES_FMU`, else `$CARGO_TARGET_DIR/fmu/Achilles.fmu`, else `target/fmu/`).
//!
//! `do_step --loop CASE N` only sets up CASE and calls it N times, for
//! `valgrind --tool=callgrind` (`perf/callgrind.sh` runs N and 2N and divides the
//! difference by N, so the setup cancels). CASE is one of `null` (the loop around a C
//! function that returns at once), `linear`, `length`,
//! `length-sine`, `length-sine-sets`, `id`, `id-sets` (the per-step set calls without the step),
//! `id-values` (fmi2SetReal of the 12 inputs alone), `dahlquist-euler`, `dahlquist-exact`,
//! `fmu-linear`, `fmu-id-values` (packaged), and Model Exchange: `me-cycle` (fmi2SetTime + fmi2SetContinuousStates +
//! fmi2GetDerivatives, force drive), `me-id`/`me-id-sets` (inverse dynamics: fmi2SetTime and
//! the 12 inputs set each cycle, then the cycle / the time and sets alone), `fmu-me-cycle`
//! (packaged). The FMI 3.0 build's loops are the `do_step3` bench's.
//!
//! With `PERF_RESULTS=FILE` every figure is also appended to FILE as a JSON line.

#[path = "do_step/null_fmu.rs"]
mod null_fmu;
#[path = "do_step/trial.rs"]
mod trial;

fmi2::export!(achilles::Achilles);
use achilles::vr;
use fmi2::types::{Fmi2CallbackFunctions, FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE};
use fmi2_exports::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_int, c_void, CString};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;
use trial::{packaged_fmu, trial_feed, Feed, H};

// ---- a counting global allocator ---------------------------------------------------

/// `System`, counting calls and live bytes.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
static LIVE_BLOCKS: AtomicUsize = AtomicUsize::new(0);
static LIVE_BYTES: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to `System`, only adding counters.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        LIVE_BLOCKS.fetch_add(1, Relaxed);
        LIVE_BYTES.fetch_add(layout.size(), Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        LIVE_BLOCKS.fetch_add(1, Relaxed);
        LIVE_BYTES.fetch_add(layout.size(), Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BLOCKS.fetch_sub(1, Relaxed);
        LIVE_BYTES.fetch_sub(layout.size(), Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        LIVE_BYTES.fetch_add(new_size, Relaxed);
        LIVE_BYTES.fetch_sub(layout.size(), Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// (allocation calls including reallocations, live blocks, live bytes) so far.
fn heap() -> (usize, usize, usize) {
    (
        ALLOCATIONS.load(Relaxed),
        LIVE_BLOCKS.load(Relaxed),
        LIVE_BYTES.load(Relaxed),
    )
}

// ---- the C ABI as an importer sees it ----------------------------------------------

type Component = *mut c_void;

type DoStepFn = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
type SetRealFn = unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> c_int;
type SetDerivativesFn =
    unsafe extern "C" fn(Component, *const u32, usize, *const c_int, *const f64) -> c_int;
type GetRealFn = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int;
type SetTimeFn = unsafe extern "C" fn(Component, f64) -> c_int;
type SetStatesFn = unsafe extern "C" fn(Component, *const f64, usize) -> c_int;
type GetDerivativesFn = unsafe extern "C" fn(Component, *mut f64, usize) -> c_int;

/// The functions a stepping loop calls, as plain C function pointers.
#[derive(Clone, Copy)]
struct Api {
    do_step: DoStepFn,
    set_real: SetRealFn,
    set_derivatives: SetDerivativesFn,
    get_real: GetRealFn,
    /// Model Exchange: a solver's cycle.
    set_time: SetTimeFn,
    set_states: SetStatesFn,
    get_derivatives: GetDerivativesFn,
}

impl Api {
    /// The Achilles exports linked into this binary. `Fmi2Status` is a `#[repr(C)]` enum,
    /// returned as a C int.
    fn in_process() -> Api {
        // SAFETY: same C signatures; `Fmi2Status` (repr(C), values 0..=5) is returned as
        // a C int and only compared with 0 here.
        unsafe {
            Api {
                do_step: std::mem::transmute::<*const (), DoStepFn>(fmi2DoStep as *const ()),
                set_real: std::mem::transmute::<*const (), SetRealFn>(fmi2SetReal as *const ()),
                set_derivatives: std::mem::transmute::<*const (), SetDerivativesFn>(
                    fmi2SetRealInputDerivatives as *const (),
                ),
                get_real: std::mem::transmute::<*const (), GetRealFn>(fmi2GetReal as *const ()),
                set_time: std::mem::transmute::<*const (), SetTimeFn>(fmi2SetTime as *const ()),
                set_states: std::mem::transmute::<*const (), SetStatesFn>(
                    fmi2SetContinuousStates as *const (),
                ),
                get_derivatives: std::mem::transmute::<*const (), GetDerivativesFn>(
                    fmi2GetDerivatives as *const (),
                ),
            }
        }
    }

    fn of(fmu: &harness::importer::Fmu) -> Api {
        let (f, me) = (fmu.functions(), fmu.model_exchange_functions());
        let f = f.expect("an FMI 2.0 FMU");
        let cs = fmu
            .co_simulation_functions()
            .expect("an FMU with <CoSimulation>");
        Api {
            do_step: cs.fmi2DoStep,
            set_real: f.fmi2SetReal,
            set_derivatives: cs.fmi2SetRealInputDerivatives,
            get_real: f.fmi2GetReal,
            set_time: me.map_or(null_fmu::set_time, |me| me.fmi2SetTime),
            set_states: me.map_or(null_fmu::set_states, |me| me.fmi2SetContinuousStates),
            get_derivatives: me.map_or(null_fmu::get_derivatives, |me| me.fmi2GetDerivatives),
        }
    }
}

/// A set-up instance ready to step with `h`.
struct Prepared {
    api: Api,
    c: Component,
    h: f64,
    /// The current communication point.
    t: f64,
    /// A Real output read after each run (tendon.force; Dahlquist's x).
    probe: u32,
    feed: Option<Feed>,
    /// Model Exchange: an explicit Euler solver's cycle (fmi2SetTime,
    /// fmi2SetContinuousStates, fmi2GetDerivatives) instead of fmi2DoStep.
    me: bool,
    /// Frees the instance (and what owns the dlopened library).
    free: Box<dyn FnOnce(Component)>,
}

impl Prepared {
    /// `steps` iterations of the loop: set inputs (if fed), then `fmi2DoStep` (or the
    /// Model Exchange cycle). Panics unless every call returned fmi2OK.
    fn run(&mut self, steps: usize) {
        if self.me {
            self.run_me(steps);
        } else {
            self.run_cs(steps);
        }
    }

    /// `steps` explicit Euler cycles: the time, the inputs (if fed) at that time, then the
    /// states and the derivatives, as the standard has it.
    fn run_me(&mut self, steps: usize) {
        let api = black_box(self.api);
        let (c, h) = (self.c, self.h);
        let mut t = self.t;
        // OR of every status: 0 iff all were fmi2OK.
        let mut statuses = 0;
        // (x2 and the activation)
        let mut x = [0.0; 2];
        let mut dx = [0.0; 2];
        for i in 0..steps {
            // SAFETY: a live instance in continuous-time mode; two states.
            unsafe {
                statuses |= (api.set_time)(c, black_box(t));
                if let Some(feed) = &self.feed {
                    let k = i % feed.values.len();
                    statuses |= (api.set_real)(
                        c,
                        feed.vrs.as_ptr(),
                        feed.vrs.len(),
                        feed.values[k].as_ptr(),
                    );
                }
                if self.feed.as_ref().is_none_or(|f| f.step) {
                    statuses |= (api.set_states)(c, x.as_ptr(), 2);
                    statuses |= (api.get_derivatives)(c, dx.as_mut_ptr(), 2);
                    x[0] += h * dx[0];
                    x[1] += h * dx[1];
                }
            }
            t += h;
        }
        self.t = t;
        assert_eq!(statuses, 0, "a call did not return fmi2OK");
        black_box(x);
    }

    /// `steps` co-simulation steps, each after the fed inputs and their derivatives; then
    /// the probe read back, finite.
    fn run_cs(&mut self, steps: usize) {
        let api = black_box(self.api);
        let (c, h) = (self.c, self.h);
        let mut t = self.t;
        // OR of every status: 0 iff all were fmi2OK.
        let mut statuses = 0;
        match &self.feed {
            None => {
                for _ in 0..steps {
                    // SAFETY: a live, initialised instance; plain values.
                    statuses |= unsafe { (api.do_step)(c, black_box(t), h, 0) };
                    t += h;
                }
            }
            Some(feed) => {
                let rows = feed.values.len();
                let n = feed.vrs.len();
                for i in 0..steps {
                    let k = i % rows;
                    // SAFETY: every array holds `n` elements.
                    unsafe {
                        statuses |=
                            (api.set_real)(c, feed.vrs.as_ptr(), n, feed.values[k].as_ptr());
                        if feed.values_only {
                            continue;
                        }
                        statuses |= (api.set_derivatives)(
                            c,
                            feed.vrs.as_ptr(),
                            n,
                            feed.orders.as_ptr(),
                            feed.slopes[k].as_ptr(),
                        );
                        if feed.step {
                            statuses |= (api.do_step)(c, black_box(t), h, 0);
                            t += h;
                        }
                    }
                }
            }
        }
        self.t = t;
        assert_eq!(statuses, 0, "a call did not return fmi2OK");
        let mut out = [0.0];
        // SAFETY: one writable value.
        let status = unsafe { (api.get_real)(c, &self.probe, 1, out.as_mut_ptr()) };
        assert_eq!(status, 0, "fmi2GetReal failed");
        assert!(out[0].is_finite(), "output {} is {}", self.probe, out[0]);
        black_box(out);
    }
}

impl Drop for Prepared {
    fn drop(&mut self) {
        let free = std::mem::replace(&mut self.free, Box::new(|_| {}));
        free(self.c);
    }
}

/// `fmi2CallbackFunctions` without a logger, in a static (no heap of ours to count).
struct NoCallbacks(Fmi2CallbackFunctions);
// SAFETY: never written; the FMU only reads it.
unsafe impl Sync for NoCallbacks {}
static CALLBACKS: NoCallbacks = NoCallbacks(Fmi2CallbackFunctions {
    logger: None,
    allocate_memory: None,
    free_memory: None,
    step_finished: None,
    component_environment: std::ptr::null_mut(),
});

/// `fmi2Instantiate` of the linked-in Achilles, no logger, Co-Simulation.
fn instantiate() -> Component {
    instantiate_as(FMI2_CO_SIMULATION)
}

/// `fmi2Instantiate` of the linked-in Achilles, no logger, for `fmu_type`.
fn instantiate_as(fmu_type: c_int) -> Component {
    let name = c"bench";
    let guid = CString::new(achilles::GUID).unwrap();
    // SAFETY: NUL-terminated strings; the callbacks are static.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmu_type,
            guid.as_ptr(),
            std::ptr::null(),
            &CALLBACKS.0,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

/// The linked-in Achilles, initialised after `setup`, stepping with `h`.
fn achilles_case(setup: impl Fn(Component), h: f64, feed: Option<Feed>) -> Prepared {
    achilles_case_as(FMI2_CO_SIMULATION, setup, h, feed)
}

/// The same for `fmu_type` (Model Exchange: in continuous-time mode after the
/// initial event iteration).
fn achilles_case_as(
    fmu_type: c_int,
    setup: impl Fn(Component),
    h: f64,
    feed: Option<Feed>,
) -> Prepared {
    let c = instantiate_as(fmu_type);
    use fmi2::types::Fmi2Status::Ok;
    // SAFETY: a live instance; plain values.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Ok);
        setup(c);
        if let Some(feed) = &feed {
            let n = feed.vrs.len();
            assert_eq!(
                fmi2SetReal(c, feed.vrs.as_ptr(), n, feed.values[0].as_ptr()),
                Ok
            );
        }
        assert_eq!(fmi2ExitInitializationMode(c), Ok);
        if fmu_type == FMI2_MODEL_EXCHANGE {
            let mut info = fmi2::types::Fmi2EventInfo::default();
            assert_eq!(fmi2NewDiscreteStates(c, &mut info), Ok);
            assert_eq!(fmi2EnterContinuousTimeMode(c), Ok);
        }
    }
    Prepared {
        api: Api::in_process(),
        c,
        h,
        t: 0.0,
        probe: vr::TENDON_FORCE,
        feed,
        me: fmu_type == FMI2_MODEL_EXCHANGE,
        // SAFETY: the instance is not used after this.
        free: Box::new(|c| unsafe { fmi2FreeInstance(c) }),
    }
}

fn set_integers(c: Component, pairs: &[(u32, i32)]) {
    let (vrs, values): (Vec<u32>, Vec<i32>) = pairs.iter().copied().unzip();
    // SAFETY: both arrays hold `len` elements.
    let status = unsafe { fmi2SetInteger(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
    assert_eq!(status, fmi2::types::Fmi2Status::Ok);
}

fn set_reals(c: Component, pairs: &[(u32, f64)]) {
    let (vrs, values): (Vec<u32>, Vec<f64>) = pairs.iter().copied().unzip();
    // SAFETY: both arrays hold `len` elements.
    let status = unsafe { fmi2SetReal(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
    assert_eq!(status, fmi2::types::Fmi2Status::Ok);
}

fn linear() -> Prepared {
    achilles_case(
        |c| {
            set_reals(
                c,
                &[
                    (vr::TENDON_FORCE_IN, 1500.0),
                    (vr::MUSCLE_ACTIVE_FORCE, 200.0),
                ],
            )
        },
        H,
        None,
    )
}

fn length_setup(c: Component) {
    set_integers(
        c,
        &[
            (vr::DRIVE, achilles::enumeration::Drive::Length.into()),
            (vr::TENDON_ALPHA, 3),
        ],
    );
    set_reals(
        c,
        &[
            (vr::MTU_LENGTH_CHANGE, 0.004),
            (vr::MUSCLE_ACTIVE_FORCE, 50.0),
        ],
    );
}

fn length() -> Prepared {
    achilles_case(length_setup, H, None)
}

/// x1 = 4 mm · (1 + sin 2πt)/2 … sampled every ms over one period, with its derivative.
fn length_sine(step: bool) -> Prepared {
    let n = 1000;
    let w = 2.0 * std::f64::consts::PI;
    let x = |t: f64| 0.002 * (1.0 + (w * t).sin());
    let values = (0..n).map(|k| vec![x(k as f64 * H)]).collect();
    let slopes = (0..n)
        .map(|k| vec![(x((k + 1) as f64 * H) - x(k as f64 * H)) / H])
        .collect();
    let feed = Feed {
        vrs: vec![vr::MTU_LENGTH_CHANGE],
        orders: vec![1],
        values,
        slopes,
        step,
        values_only: false,
    };
    achilles_case(length_setup, H, Some(feed))
}

fn inverse_dynamics(step: bool) -> Prepared {
    let (feed, h) = trial_feed(step);
    achilles_case(
        |c| {
            set_integers(
                c,
                &[(
                    vr::DRIVE,
                    achilles::enumeration::Drive::InverseDynamics.into(),
                )],
            )
        },
        h,
        Some(feed),
    )
}

/// fmi2SetReal of the trial's 12 inputs alone, `n` calls (CS, no derivatives):
/// the cost of value access.
fn id_values() -> Prepared {
    let (mut feed, h) = trial_feed(false);
    feed.values_only = true;
    achilles_case(
        |c| {
            set_integers(
                c,
                &[(
                    vr::DRIVE,
                    achilles::enumeration::Drive::InverseDynamics.into(),
                )],
            )
        },
        h,
        Some(feed),
    )
}

/// Model Exchange, force drive: the solver's cycle alone.
fn me_cycle() -> Prepared {
    achilles_case_as(
        FMI2_MODEL_EXCHANGE,
        |c| {
            set_reals(
                c,
                &[
                    (vr::TENDON_FORCE_IN, 1500.0),
                    (vr::MUSCLE_ACTIVE_FORCE, 200.0),
                ],
            )
        },
        H,
        None,
    )
}

/// Model Exchange, inverse dynamics: the trial's 12 inputs set, then the cycle
/// (`cycle` false: the sets alone, to subtract).
fn me_inverse_dynamics(cycle: bool) -> Prepared {
    let (mut feed, h) = trial_feed(cycle);
    feed.values_only = true;
    achilles_case_as(
        FMI2_MODEL_EXCHANGE,
        |c| {
            set_integers(
                c,
                &[(
                    vr::DRIVE,
                    achilles::enumeration::Drive::InverseDynamics.into(),
                )],
            )
        },
        h,
        Some(feed),
    )
}

// ---- FMUs loaded from disk ---------------------------------------------------------

/// Compiles the C Dahlquist fixture into an unzipped FMU under the temp directory
/// (once per source change) and returns its folder.
fn dahlquist_dir() -> PathBuf {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/tests/fixtures/dahlquist");
    let dir = std::env::temp_dir().join("achilles-perf-dahlquist");
    let binaries = dir.join("binaries/linux64");
    let so = binaries.join("dahlquist.so");
    let source = fixture.join("dahlquist.c");
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if modified(&so).is_none() || modified(&so) < modified(&source) {
        std::fs::create_dir_all(&binaries).expect("temp dir");
        let status = std::process::Command::new(std::env::var("CC").unwrap_or("cc".into()))
            .args(["-O2", "-shared", "-fPIC", "-std=c99", "-o"])
            .arg(&so)
            .arg(&source)
            .arg("-lm")
            .status()
            .expect("cannot run cc");
        assert!(status.success(), "cc failed on {}", source.display());
    }
    std::fs::copy(
        fixture.join("modelDescription.xml"),
        dir.join("modelDescription.xml"),
    )
    .expect("modelDescription.xml");
    dir
}

/// An instance of the FMU at `path` (dlopened through `harness::importer`), set up by
/// `setup` and initialised; the loop calls its raw function pointers.
fn loaded_case(
    path: &Path,
    probe: &str,
    setup: impl FnOnce(&mut harness::importer::Instance<'static>, &harness::importer::Fmu),
) -> Prepared {
    loaded_case_as(false, path, probe, setup)
}

/// [`loaded_case`], a Model Exchange instance in continuous-time mode when `me`.
fn loaded_case_as(
    me: bool,
    path: &Path,
    probe: &str,
    setup: impl FnOnce(&mut harness::importer::Instance<'static>, &harness::importer::Fmu),
) -> Prepared {
    // The Fmu must outlive the instance: the free closure drops the instance, then it.
    let owned = Box::into_raw(Box::new(
        harness::importer::Fmu::open(path).unwrap_or_else(|e| panic!("{e}")),
    ));
    // SAFETY: from Box::into_raw above; freed only in the free closure, after the instance.
    let fmu: &'static harness::importer::Fmu = unsafe { &*owned };
    let mut instance = if me {
        fmu.instantiate_model_exchange("bench", false)
    } else {
        fmu.instantiate("bench", false)
    }
    .expect("instantiate");
    instance.setup_experiment(None, 0.0, None).expect("setup");
    instance.enter_initialization_mode().expect("enter");
    setup(&mut instance, fmu);
    instance.exit_initialization_mode().expect("exit");
    if me {
        instance.new_discrete_states().expect("event iteration");
        instance
            .enter_continuous_time_mode()
            .expect("continuous time");
    }
    let c = instance.component();
    let (probe, _) = fmu.value_reference(probe).expect("probe output");
    let api = Api::of(fmu);
    let holder = std::cell::Cell::new(Some(instance));
    Prepared {
        api,
        c,
        h: H,
        t: 0.0,
        probe,
        feed: None,
        me,
        free: Box::new(move |_| {
            drop(holder.take());
            // SAFETY: the only instance of it is gone; nothing else refers to it.
            drop(unsafe { Box::from_raw(owned) });
        }),
    }
}

fn dahlquist(exact: bool) -> Prepared {
    loaded_case(&dahlquist_dir(), "x", |instance, fmu| {
        let (exact_vr, _) = fmu.value_reference("exact").unwrap();
        let (k_vr, _) = fmu.value_reference("k").unwrap();
        instance.set_boolean(&[exact_vr], &[exact]).unwrap();
        // k·h = 1e-3: far from Euler's stability limit, x decays slowly over the run.
        instance.set_real(&[k_vr], &[1.0]).unwrap();
    })
}

fn fmu_linear(path: &Path) -> Prepared {
    loaded_case(path, "tendon.force", |instance, _| {
        instance
            .set_real(
                &[vr::TENDON_FORCE_IN, vr::MUSCLE_ACTIVE_FORCE],
                &[1500.0, 200.0],
            )
            .unwrap();
    })
}

/// [`id_values`] on the packaged library: its fmi2SetReal through `dlopen`.
fn fmu_id_values(path: &Path) -> Prepared {
    let (mut feed, h) = trial_feed(false);
    feed.values_only = true;
    let drive = achilles::enumeration::Drive::InverseDynamics.into();
    let mut prepared = loaded_case(path, "tendon.force", |instance, _| {
        instance.set_integer(&[vr::DRIVE], &[drive]).unwrap();
        instance.set_real(&feed.vrs, &feed.values[0]).unwrap();
    });
    (prepared.h, prepared.feed) = (h, Some(feed));
    prepared
}

/// The packaged library's Model Exchange cycle, force drive.
fn fmu_me_cycle(path: &Path) -> Prepared {
    loaded_case_as(true, path, "tendon.force", |instance, _| {
        instance
            .set_real(
                &[vr::TENDON_FORCE_IN, vr::MUSCLE_ACTIVE_FORCE],
                &[1500.0, 200.0],
            )
            .unwrap();
    })
}

/// The stepping loop around a C function that returns at once.
fn null_case() -> Prepared {
    let mut prepared = linear();
    prepared.api.do_step = null_fmu::do_step;
    prepared.api.get_real = null_fmu::get_real;
    prepared
}

fn prepare(case: &str) -> Prepared {
    match case {
        "null" => null_case(),
        "linear" => linear(),
        "length" => length(),
        "length-sine" => length_sine(true),
        "length-sine-sets" => length_sine(false),
        "id" => inverse_dynamics(true),
        "id-sets" => inverse_dynamics(false),
        "dahlquist-euler" => dahlquist(false),
        "dahlquist-exact" => dahlquist(true),
        "fmu-linear" => fmu_linear(&packaged_fmu().expect("no packaged Achilles.fmu found")),
        "id-values" => id_values(),
        "fmu-id-values" => fmu_id_values(&packaged_fmu().expect("no packaged Achilles.fmu found")),
        "me-cycle" => me_cycle(),
        "me-id" => me_inverse_dynamics(true),
        "me-id-sets" => me_inverse_dynamics(false),
        "fmu-me-cycle" => fmu_me_cycle(&packaged_fmu().expect("no packaged Achilles.fmu found")),
        other => panic!("unknown case {other}"),
    }
}

// ---- measuring and printing --------------------------------------------------------

/// One timed batch of `steps` iterations: (ns per iteration, allocations per iteration).
fn batch(case: &mut Prepared, steps: usize) -> (f64, f64) {
    let before = heap().0;
    let start = Instant::now();
    case.run(steps);
    let ns = start.elapsed().as_nanos() as f64 / steps as f64;
    (ns, (heap().0 - before) as f64 / steps as f64)
}

/// ns per loop iteration and heap allocations per iteration: the best of at least
/// `batches` batches of `steps` iterations (after a warm-up), taking more batches until
/// about 0.5 s has been spent. Short batches, many of them: on a shared machine the
/// minimum is the figure that does not depend on the neighbours.
fn measure(case: &mut Prepared, steps: usize, batches: usize) -> (f64, f64) {
    case.run(steps / 10 + 1);
    let (mut best, mut allocations) = (f64::INFINITY, f64::INFINITY);
    let budget = Instant::now();
    let mut done = 0;
    while done < batches || (budget.elapsed().as_secs_f64() < 0.5 && done < 100 * batches) {
        let (ns, allocs) = batch(case, steps);
        best = best.min(ns);
        allocations = allocations.min(allocs);
        done += 1;
    }
    (best, allocations)
}

/// Like [`measure`] for two loops whose difference is wanted: their batches alternate,
/// so both see the same neighbours. Returns ((ns, allocations) of `a`, ns of `b`).
fn measure_pair(
    a: &mut Prepared,
    b: &mut Prepared,
    steps: usize,
    batches: usize,
) -> ((f64, f64), f64) {
    a.run(steps / 10 + 1);
    b.run(steps / 10 + 1);
    let (mut best_a, mut best_b, mut allocations) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let budget = Instant::now();
    let mut done = 0;
    while done < batches || (budget.elapsed().as_secs_f64() < 1.0 && done < 100 * batches) {
        let (ns, allocs) = batch(a, steps);
        best_a = best_a.min(ns);
        allocations = allocations.min(allocs);
        best_b = best_b.min(batch(b, steps).0);
        done += 1;
    }
    ((best_a, allocations), best_b)
}

/// Prints one figure with its ratio to `target` (`≤ target` is the goal) and appends it
/// to `$PERF_RESULTS` as a JSON line.
fn figure(key: &str, label: &str, value: f64, unit: &str, target: Option<(f64, &str)>) {
    let comparison = match target {
        Some((t, what)) if t > 0.0 => {
            let verdict = if value <= t { "met" } else { "MISSED" };
            format!("{:6.2}× {what} {t} {unit} ({verdict})", value / t)
        }
        Some((_, what)) => {
            let verdict = if value == 0.0 { "met" } else { "MISSED" };
            format!("target {what} 0 ({verdict})")
        }
        None => String::new(),
    };
    println!("{label:<62} {value:>10.1} {unit:<6} {comparison}");
    if let Some(file) = std::env::var_os("PERF_RESULTS") {
        use std::io::Write;
        let target = target.map_or("null".to_owned(), |(t, _)| format!("{t}"));
        let line = format!(
            "{{\"key\":\"{key}\",\"label\":\"{label}\",\"value\":{value},\"unit\":\"{unit}\",\"target\":{target}}}\n"
        );
        let _ = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(file)
            .and_then(|mut f| f.write_all(line.as_bytes()));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--loop") {
        let case = args.get(i + 1).expect("--loop CASE N");
        let steps: usize = args
            .get(i + 2)
            .and_then(|n| n.parse().ok())
            .expect("--loop CASE N");
        let mut prepared = prepare(case);
        prepared.run(steps);
        return;
    }
    // `cargo bench -- --quick` or BENCH_QUICK=1: fewer steps (a smoke run).
    let scale = if args.iter().any(|a| a == "--quick") || std::env::var_os("BENCH_QUICK").is_some()
    {
        20
    } else {
        1
    };
    let batches = 7;
    co_simulation(scale, batches);
    fed_inputs(scale, batches);
    model_exchange(scale, batches);
    instance_memory();
    dlopened(scale, batches);
}

/// A zero heap-allocation count per iteration is the goal.
fn allocations(key: &str, label: &str, allocs: f64) {
    figure(key, label, allocs, "", Some((0.0, "=")));
}

/// `fmi2DoStep` with held inputs: the linear force-driven and the non-linear
/// length-driven case.
fn co_simulation(scale: usize, batches: usize) {
    println!("fmi2DoStep through the C ABI, in-process (h = 1 ms unless said), best of {batches} batches");
    let (ns, allocs) = measure(&mut linear(), 100_000 / scale, batches);
    figure(
        "do_step.linear.ns",
        "linear force-driven (α = 1, exact), ns/step",
        ns,
        "ns",
        Some((30.0, "target ≤")),
    );
    figure(
        "do_step.linear.vs_reference",
        "  vs Reference FMUs' ≈ 25 ns/step",
        ns,
        "ns",
        Some((25.0, "Reference FMUs")),
    );
    allocations(
        "do_step.linear.allocs",
        "  heap allocations per step",
        allocs,
    );

    let (ns, allocs) = measure(&mut length(), 20_000 / scale, batches);
    figure(
        "do_step.length.ns",
        "non-linear length-driven (α = 3, adaptive, held input), ns/step",
        ns,
        "ns",
        Some((1000.0, "target ≤")),
    );
    allocations(
        "do_step.length.allocs",
        "  heap allocations per step",
        allocs,
    );
}

/// Inputs set before every step: the length drive's sine, the inverse-dynamics drive's
/// trial (the step alone by difference), and `fmi2SetReal` of those 12 inputs alone.
fn fed_inputs(scale: usize, batches: usize) {
    let ((with, allocs), sets) = measure_pair(
        &mut length_sine(true),
        &mut length_sine(false),
        10_000 / scale,
        batches,
    );
    figure(
        "do_step.length_sine.ns",
        "non-linear length-driven (α = 3, 1 Hz sine + derivative), ns/step",
        with - sets,
        "ns",
        Some((1000.0, "target ≤")),
    );
    allocations(
        "do_step.length_sine.allocs",
        "  heap allocations per step (set, derivative, step)",
        allocs,
    );

    let ((with, allocs), sets) = measure_pair(
        &mut inverse_dynamics(true),
        &mut inverse_dynamics(false),
        5_000 / scale,
        batches,
    );
    figure(
        "do_step.id.loop_ns",
        "inverse dynamics (drive = 3, h = 1/60 s): set 12 + 12 derivatives + step",
        with,
        "ns",
        None,
    );
    figure(
        "do_step.id.sets_ns",
        "  of which fmi2SetReal(12) + fmi2SetRealInputDerivatives(12)",
        sets,
        "ns",
        None,
    );
    figure(
        "do_step.id.ns",
        "  fmi2DoStep alone (difference), ns/step",
        with - sets,
        "ns",
        Some((60.0, "target ≤")),
    );
    allocations(
        "do_step.id.allocs",
        "  heap allocations per step (sets and step)",
        allocs,
    );

    let (ns, allocs) = measure(&mut id_values(), 10_000 / scale, batches);
    figure(
        "set_real.id12.ns",
        "fmi2SetReal of the 12 inverse-dynamics inputs, ns/call",
        ns,
        "ns",
        None,
    );
    figure(
        "set_real.id12.per_value_ns",
        "  per value",
        ns / 12.0,
        "ns",
        None,
    );
    allocations(
        "set_real.id12.allocs",
        "  heap allocations per call",
        allocs,
    );
}

/// An explicit Euler solver's Model Exchange cycle: the force drive, and the
/// inverse-dynamics drive after its 12 inputs (by difference).
fn model_exchange(scale: usize, batches: usize) {
    println!("\nModel Exchange: an explicit Euler solver's cycle (fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives)");
    let (ns, allocs) = measure(&mut me_cycle(), 100_000 / scale, batches);
    figure(
        "me.cycle.ns",
        "force drive, ns/cycle",
        ns,
        "ns",
        Some((30.0, "target ≤")),
    );
    allocations("me.cycle.allocs", "  heap allocations per cycle", allocs);
    let ((with, allocs), sets) = measure_pair(
        &mut me_inverse_dynamics(true),
        &mut me_inverse_dynamics(false),
        5_000 / scale,
        batches,
    );
    figure(
        "me.id.ns",
        "inverse dynamics: fmi2SetContinuousStates + fmi2GetDerivatives after the 12 inputs, ns",
        with - sets,
        "ns",
        None,
    );
    allocations(
        "me.id.allocs",
        "  heap allocations per cycle (sets and cycle)",
        allocs,
    );
}

/// Bytes per instance: what fmi2Instantiate leaves allocated; then what initialising and
/// stepping add (lazily allocated state would show there).
fn instance_memory() {
    let before = heap();
    let c = instantiate();
    let after = heap();
    // SAFETY: a live instance, freed once.
    unsafe { fmi2FreeInstance(c) };
    let freed = heap();
    let b0 = heap();
    let mut stepped = linear();
    let b1 = heap();
    stepped.run(1000);
    let b2 = heap();
    drop(stepped);
    let size = std::mem::size_of::<fmi2::instance::Instance<achilles::Achilles>>();
    let blocks = after.1 - before.1;
    figure(
        "instance.size_of",
        "size_of::<Instance<Achilles>>()",
        size as f64,
        "B",
        None,
    );
    figure(
        "instance.heap_blocks",
        "heap blocks fmi2Instantiate leaves allocated",
        blocks as f64,
        "",
        None,
    );
    figure(
        "instance.heap_bytes",
        "heap bytes fmi2Instantiate leaves allocated (box included)",
        (after.2 - before.2) as f64,
        "B",
        None,
    );
    figure(
        "instance.heap_bytes_initialised",
        "  live heap bytes once set up and initialised",
        (b1.2 - b0.2) as f64,
        "B",
        None,
    );
    figure(
        "instance.heap_bytes_stepping",
        "  live heap bytes added by 1000 steps",
        b2.2 as f64 - b1.2 as f64,
        "B",
        None,
    );
    assert_eq!(
        freed.2, before.2,
        "fmi2FreeInstance must free what fmi2Instantiate allocated"
    );
}

/// The same loop on dlopened binaries: the C Dahlquist fixture and the packaged FMU.
fn dlopened(scale: usize, batches: usize) {
    println!("\nThe same loop on dlopened binaries (no allocation counts: they have their own allocator)");
    match std::panic::catch_unwind(|| {
        let euler = measure(&mut dahlquist(false), 100_000 / scale, batches).0;
        let exact = measure(&mut dahlquist(true), 100_000 / scale, batches).0;
        (euler, exact)
    }) {
        Ok((euler, exact)) => {
            figure(
                "do_step.dahlquist_euler.ns",
                "C Dahlquist fixture (cc -O2), explicit Euler, ns/step",
                euler,
                "ns",
                None,
            );
            figure(
                "do_step.dahlquist_exact.ns",
                "C Dahlquist fixture (cc -O2), exact exp(-k h), ns/step",
                exact,
                "ns",
                None,
            );
        }
        Err(_) => println!("(C Dahlquist fixture not measured: compiling it with cc failed)"),
    }
    match packaged_fmu() {
        Some(path) => {
            let ns = measure(&mut fmu_linear(&path), 100_000 / scale, batches).0;
            figure(
                "do_step.fmu_linear.ns",
                "packaged Achilles.so (dlopened), linear force-driven, ns/step",
                ns,
                "ns",
                Some((30.0, "target ≤")),
            );
        }
        None => println!("(packaged Achilles.fmu not found: run `cargo run --release -p fmu`)"),
    }
    if let Some(path) = packaged_fmu() {
        let ns = measure(&mut fmu_me_cycle(&path), 100_000 / scale, batches).0;
        figure(
            "me.fmu_cycle.ns",
            "packaged Achilles.so (dlopened), Model Exchange cycle, ns",
            ns,
            "ns",
            Some((30.0, "target ≤")),
        );
    }
}
