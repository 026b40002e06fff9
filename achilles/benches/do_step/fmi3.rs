//! The FMI 3.0 build of Achilles in the same loops, for `do_step --loop CASE N`:
//! `fmi3-linear` (fmi3DoStep, force drive), `fmi3-id` (the trial's 12 inputs set by
//! fmi3SetFloat64, then fmi3DoStep: FMI 3.0 has no input derivatives), `fmi3-id-values`
//! (the 12 values alone), `fmi3-me-cycle` (fmi3SetTime + fmi3SetContinuousStates +
//! fmi3GetContinuousStateDerivatives, explicit Euler), each through the exports linked
//! in-process (`fmi3::export!` in `do_step3.rs`) and, as `fmu3-…`, through the packaged
//! `target/fmu/3.0/Achilles.fmu`'s library (unzipped, dlopened).

use achilles::vr;
use fmi3::types::{
    Fmi3Instance, Fmi3IntermediateUpdateCallback as Update, Fmi3LogMessageCallback as Log,
    Fmi3Status,
};
use std::ffi::{c_char, c_void, CString};
use std::hint::black_box;
use std::path::{Path, PathBuf};

type InstantiateCs = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    *mut c_void,
    Log,
    Update,
) -> Fmi3Instance;
type InstantiateMe = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    *mut c_void,
    Log,
) -> Fmi3Instance;
type EnterInit = unsafe extern "C" fn(Fmi3Instance, bool, f64, f64, bool, f64) -> Fmi3Status;
type Plain = unsafe extern "C" fn(Fmi3Instance) -> Fmi3Status;
type SetFloat64 =
    unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *const f64, usize) -> Fmi3Status;
type SetInt64 =
    unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *const i64, usize) -> Fmi3Status;
type DoStep = unsafe extern "C" fn(
    Fmi3Instance,
    f64,
    f64,
    bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> Fmi3Status;
type UpdateDiscrete = unsafe extern "C" fn(
    Fmi3Instance,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> Fmi3Status;
type SetTime = unsafe extern "C" fn(Fmi3Instance, f64) -> Fmi3Status;
type SetStates = unsafe extern "C" fn(Fmi3Instance, *const f64, usize) -> Fmi3Status;
type GetDerivatives = unsafe extern "C" fn(Fmi3Instance, *mut f64, usize) -> Fmi3Status;
type Free = unsafe extern "C" fn(Fmi3Instance);

/// The FMI 3.0 functions the loops call, as C function pointers.
#[derive(Clone, Copy)]
struct Api {
    instantiate_cs: InstantiateCs,
    instantiate_me: InstantiateMe,
    enter_init: EnterInit,
    exit_init: Plain,
    update_discrete: UpdateDiscrete,
    enter_continuous: Plain,
    set_float64: SetFloat64,
    set_int64: SetInt64,
    do_step: DoStep,
    set_time: SetTime,
    set_states: SetStates,
    get_derivatives: GetDerivatives,
    free: Free,
}

impl Api {
    /// The exports linked into this binary.
    fn in_process() -> Api {
        use crate::fmi3_exports::*;
        Api {
            instantiate_cs: fmi3InstantiateCoSimulation,
            instantiate_me: fmi3InstantiateModelExchange,
            enter_init: fmi3EnterInitializationMode,
            exit_init: fmi3ExitInitializationMode,
            update_discrete: fmi3UpdateDiscreteStates,
            enter_continuous: fmi3EnterContinuousTimeMode,
            set_float64: fmi3SetFloat64,
            set_int64: fmi3SetInt64,
            do_step: fmi3DoStep,
            set_time: fmi3SetTime,
            set_states: fmi3SetContinuousStates,
            get_derivatives: fmi3GetContinuousStateDerivatives,
            free: fmi3FreeInstance,
        }
    }

    /// The functions of the library at `so`, dlopened (and never closed).
    fn dlopened(so: &Path) -> Api {
        let path = CString::new(so.to_str().expect("UTF-8 path")).unwrap();
        // SAFETY: a NUL-terminated path; the library stays loaded for the process.
        let lib = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        assert!(!lib.is_null(), "dlopen {} failed", so.display());
        let symbol = |name: &str| {
            let c = CString::new(name).unwrap();
            // SAFETY: a live handle and a NUL-terminated name.
            let p = unsafe { libc::dlsym(lib, c.as_ptr()) };
            assert!(!p.is_null(), "{name} not in {}", so.display());
            p
        };
        // SAFETY: each symbol is the FMI 3.0 function of that name, of the C type
        // fmi3FunctionTypes.h gives it, which each field's type spells.
        unsafe {
            use std::mem::transmute as f;
            Api {
                instantiate_cs: f::<*mut c_void, InstantiateCs>(symbol(
                    "fmi3InstantiateCoSimulation",
                )),
                instantiate_me: f::<*mut c_void, InstantiateMe>(symbol(
                    "fmi3InstantiateModelExchange",
                )),
                enter_init: f::<*mut c_void, EnterInit>(symbol("fmi3EnterInitializationMode")),
                exit_init: f::<*mut c_void, Plain>(symbol("fmi3ExitInitializationMode")),
                update_discrete: f::<*mut c_void, UpdateDiscrete>(symbol(
                    "fmi3UpdateDiscreteStates",
                )),
                enter_continuous: f::<*mut c_void, Plain>(symbol("fmi3EnterContinuousTimeMode")),
                set_float64: f::<*mut c_void, SetFloat64>(symbol("fmi3SetFloat64")),
                set_int64: f::<*mut c_void, SetInt64>(symbol("fmi3SetInt64")),
                do_step: f::<*mut c_void, DoStep>(symbol("fmi3DoStep")),
                set_time: f::<*mut c_void, SetTime>(symbol("fmi3SetTime")),
                set_states: f::<*mut c_void, SetStates>(symbol("fmi3SetContinuousStates")),
                get_derivatives: f::<*mut c_void, GetDerivatives>(symbol(
                    "fmi3GetContinuousStateDerivatives",
                )),
                free: f::<*mut c_void, Free>(symbol("fmi3FreeInstance")),
            }
        }
    }
}

/// A set-up FMI 3.0 instance and what its loop calls.
pub struct Case {
    api: Api,
    c: Fmi3Instance,
    h: f64,
    t: f64,
    /// The values set before every step (cycled), with their value references.
    feed: Option<(Vec<u32>, Vec<Vec<f64>>)>,
    /// Whether the loop steps (`false`: the sets alone).
    step: bool,
    me: bool,
}

impl Case {
    /// `steps` iterations; panics unless every call returned fmi3OK.
    pub fn run(&mut self, steps: usize) {
        let (api, c, h) = (black_box(self.api), self.c, self.h);
        let (mut t, mut statuses) = (self.t, 0);
        let (mut x, mut dx) = ([0.0; 2], [0.0; 2]);
        let (mut a, mut b, mut e, mut last) = (false, false, false, 0.0);
        for i in 0..steps {
            // SAFETY: a live instance in the mode of its case; arrays of the sizes given.
            unsafe {
                if self.me {
                    statuses |= (api.set_time)(c, black_box(t)) as i32;
                }
                if let Some((vrs, rows)) = &self.feed {
                    let row = &rows[i % rows.len()];
                    statuses |=
                        (api.set_float64)(c, vrs.as_ptr(), vrs.len(), row.as_ptr(), row.len())
                            as i32;
                }
                if self.me {
                    statuses |= (api.set_states)(c, x.as_ptr(), 2) as i32;
                    statuses |= (api.get_derivatives)(c, dx.as_mut_ptr(), 2) as i32;
                    x[0] += h * dx[0];
                    x[1] += h * dx[1];
                } else if self.step {
                    statuses |=
                        (api.do_step)(c, black_box(t), h, false, &mut a, &mut b, &mut e, &mut last)
                            as i32;
                }
            }
            t += h;
        }
        self.t = if self.step || self.me { t } else { self.t };
        assert_eq!(statuses, 0, "a call did not return fmi3OK");
        black_box((x, last));
    }
}

impl Drop for Case {
    fn drop(&mut self) {
        // SAFETY: the instance is not used after this.
        unsafe { (self.api.free)(self.c) }
    }
}

/// What a case sets before initialization ends: Real pairs, and the drive.
struct Setup {
    reals: Vec<(u32, f64)>,
    drive: Option<i64>,
}

/// An instance of `api` (whose token is `token`), set up, initialised, in step mode
/// (Co-Simulation) or continuous-time mode (`me`).
fn case(api: Api, token: &str, me: bool, setup: Setup, h: f64) -> Case {
    let (name, token) = (c"bench", CString::new(token).unwrap());
    let null = std::ptr::null();
    // SAFETY: NUL-terminated strings, no callbacks; then a live instance.
    unsafe {
        let c = if me {
            (api.instantiate_me)(
                name.as_ptr(),
                token.as_ptr(),
                null,
                false,
                false,
                std::ptr::null_mut(),
                None,
            )
        } else {
            (api.instantiate_cs)(
                name.as_ptr(),
                token.as_ptr(),
                null,
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                None,
            )
        };
        assert!(!c.is_null(), "instantiate");
        let ok = |s: Fmi3Status, what: &str| assert_eq!(s, Fmi3Status::Ok, "{what}");
        ok(
            (api.enter_init)(c, false, 0.0, 0.0, false, 0.0),
            "enter initialization",
        );
        if let Some(drive) = setup.drive {
            ok((api.set_int64)(c, &vr::DRIVE, 1, &drive, 1), "drive");
        }
        for (r, v) in &setup.reals {
            ok((api.set_float64)(c, r, 1, v, 1), "a start value");
        }
        ok((api.exit_init)(c), "exit initialization");
        if me {
            let (mut a, mut b, mut d, mut e, mut f, mut next) =
                (false, false, false, false, false, 0.0);
            ok(
                (api.update_discrete)(c, &mut a, &mut b, &mut d, &mut e, &mut f, &mut next),
                "event iteration",
            );
            ok((api.enter_continuous)(c), "continuous-time mode");
        }
        Case {
            api,
            c,
            h,
            t: 0.0,
            feed: None,
            step: true,
            me,
        }
    }
}

/// The in-process token, or the packaged description's `instantiationToken`.
fn token(packaged: Option<&Path>) -> String {
    use fmi2::Model;
    let Some(dir) = packaged else {
        return fmi3::exports::token(achilles::Achilles::DESCRIPTION);
    };
    let xml =
        std::fs::read_to_string(dir.join("modelDescription.xml")).expect("modelDescription.xml");
    let start = xml
        .find("instantiationToken=\"")
        .expect("instantiationToken")
        + 20;
    xml[start..start + xml[start..].find('"').unwrap()].to_owned()
}

/// The packaged FMI 3.0 Achilles.fmu beside the 2.0 one, unzipped (kept for the process).
fn packaged() -> PathBuf {
    let two = crate::trial::packaged_fmu().expect("no packaged Achilles.fmu found");
    let fmu = two.with_file_name("3.0").join("Achilles.fmu");
    let limits = harness::importer::UnzipLimits::default();
    let dir = harness::importer::unzip_archive(&fmu, &limits, Some("modelDescription.xml"))
        .unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
    dir.keep()
}

/// The case `name` (`fmi3-…` in-process, `fmu3-…` packaged), if it is one.
pub fn prepare(name: &str) -> Option<Case> {
    let (dir, what) = match name.split_once('-')? {
        ("fmi3", what) => (None, what),
        ("fmu3", what) => (Some(packaged()), what),
        _ => return None,
    };
    let api = match &dir {
        None => Api::in_process(),
        Some(dir) => Api::dlopened(&dir.join("binaries/x86_64-linux/Achilles.so")),
    };
    let token = token(dir.as_deref());
    let force = || Setup {
        reals: vec![
            (vr::TENDON_FORCE_IN, 1500.0),
            (vr::MUSCLE_ACTIVE_FORCE, 200.0),
        ],
        drive: None,
    };
    let trial = |step: bool| {
        let (feed, h) = crate::trial::trial_feed(false);
        let drive = i64::from(i32::from(achilles::enumeration::Drive::InverseDynamics));
        let reals = feed
            .vrs
            .iter()
            .copied()
            .zip(feed.values[0].iter().copied())
            .collect();
        let mut case = case(
            api,
            &token,
            false,
            Setup {
                reals,
                drive: Some(drive),
            },
            h,
        );
        (case.feed, case.step) = (Some((feed.vrs, feed.values)), step);
        case
    };
    Some(match what {
        "linear" => case(api, &token, false, force(), crate::trial::H),
        "id" => trial(true),
        "id-values" => trial(false),
        "me-cycle" => case(api, &token, true, force(), crate::trial::H),
        _ => return None,
    })
}
