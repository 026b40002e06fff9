//! CVODE (SUNDIALS 7, through `sundials-sys`) set up as fmpy's `CVodeSolver` sets it up:
//! BDF with a dense Newton solver, vector absolute tolerances, root finding on the event
//! indicators, a maximum step and at most `max_steps` internal steps per output.
//!
//! The callbacks reach the equations through a [`System`]; a panic or an error there is
//! an unrecoverable failure of the call (a negative return), never an unwind into C.

use std::ffi::{c_char, c_int, c_long, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use sundials_sys as sun;

/// The equations CVODE integrates: both return `false` to stop the integration (the
/// reason is the system's to keep).
pub(super) trait System {
    /// dx/dt at (`t`, `x`) into `dx`.
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> bool;
    /// The event indicators at (`t`, `x`) into `z`.
    fn indicators(&mut self, t: f64, x: &[f64], z: &mut [f64]) -> bool;
}

/// How CVODE is set up.
pub(super) struct Setup<'a> {
    /// The initial state (one dummy state for an FMU without states, as fmpy).
    pub x0: &'a [f64],
    /// One absolute tolerance per state.
    pub absolute: &'a [f64],
    /// The number of event indicators (roots).
    pub roots: usize,
    /// The start time, s.
    pub t0: f64,
    /// The relative tolerance.
    pub relative: f64,
    /// The largest step, s.
    pub max_step: f64,
    /// The most internal steps towards one output time.
    pub max_steps: i64,
}

/// One CVODE integrator and the SUNDIALS objects it owns.
pub(super) struct Cvode {
    context: sun::SUNContext,
    memory: *mut c_void,
    y: sun::N_Vector,
    abstol: sun::N_Vector,
    matrix: sun::SUNMatrix,
    solver: sun::SUNLinearSolver,
    roots: Vec<c_int>,
    relative: f64,
    /// Internal steps before the last restart (CVodeReInit zeroes CVODE's counter).
    earlier_steps: i64,
    /// The last message of SUNDIALS' error handler (boxed: its address is registered).
    message: Box<Option<String>>,
}

/// Where [`Cvode::advance`] stopped.
pub(super) struct Reached {
    /// The time reached, s.
    pub time: f64,
    /// An event indicator crossed zero there.
    pub root: bool,
}

fn vector(n: usize, context: sun::SUNContext, values: &[f64]) -> Result<sun::N_Vector, String> {
    // SAFETY: the context is live; the vector has `n` elements, `values` at least `n`.
    unsafe {
        let v = sun::N_VNew_Serial(n as sun::sunindextype, context);
        if v.is_null() {
            return Err("N_VNew_Serial failed".into());
        }
        std::ptr::copy_nonoverlapping(values.as_ptr(), sun::N_VGetArrayPointer(v), n);
        Ok(v)
    }
}

impl Cvode {
    /// A CVODE integrator for `setup`.
    pub(super) fn new(setup: &Setup) -> Result<Cvode, String> {
        let n = setup.x0.len();
        let mut context: sun::SUNContext = std::ptr::null_mut();
        // SAFETY: `context` is written by the call.
        if unsafe { sun::SUNContext_Create(sun::SUN_COMM_NULL, &mut context) } != 0 {
            return Err("SUNContext_Create failed".into());
        }
        let mut cvode = Cvode {
            context,
            memory: std::ptr::null_mut(),
            y: std::ptr::null_mut(),
            abstol: std::ptr::null_mut(),
            matrix: std::ptr::null_mut(),
            solver: std::ptr::null_mut(),
            roots: vec![0; setup.roots],
            relative: setup.relative,
            earlier_steps: 0,
            message: Box::new(None),
        };
        cvode.y = vector(n, context, setup.x0)?;
        cvode.abstol = vector(n, context, setup.absolute)?;
        cvode.configure(setup)?;
        Ok(cvode)
    }

    /// `CVodeCreate` .. `CVodeSetNoInactiveRootWarn`, as fmpy calls them.
    fn configure(&mut self, setup: &Setup) -> Result<(), String> {
        let n = setup.x0.len() as sun::sunindextype;
        let message: *mut Option<String> = &mut *self.message;
        // SAFETY: every object passed is live and owned by `self` (freed in Drop); the
        // error handler's data is the boxed message, which lives as long as the context.
        unsafe {
            check(
                sun::SUNContext_ClearErrHandlers(self.context),
                "SUNContext_ClearErrHandlers",
            )?;
            check(
                sun::SUNContext_PushErrHandler(self.context, Some(error_handler), message.cast()),
                "SUNContext_PushErrHandler",
            )?;
            self.memory = sun::CVodeCreate(sun::CV_BDF, self.context);
            if self.memory.is_null() {
                return Err("CVodeCreate failed".into());
            }
            let m = self.memory;
            self.call(sun::CVodeInit(m, Some(rhs), setup.t0, self.y), "CVodeInit")?;
            let tolerances = sun::CVodeSVtolerances(m, setup.relative, self.abstol);
            self.call(tolerances, "CVodeSVtolerances")?;
            let roots = c_int::try_from(setup.roots).map_err(|_| "too many event indicators")?;
            self.call(sun::CVodeRootInit(m, roots, Some(root)), "CVodeRootInit")?;
            self.matrix = sun::SUNDenseMatrix(n, n, self.context);
            self.solver = sun::SUNLinSol_Dense(self.y, self.matrix, self.context);
            if self.matrix.is_null() || self.solver.is_null() {
                return Err("SUNDenseMatrix/SUNLinSol_Dense failed".into());
            }
            let linear = sun::CVodeSetLinearSolver(m, self.solver, self.matrix);
            self.call(linear, "CVodeSetLinearSolver")?;
            self.call(sun::CVodeSetMaxStep(m, setup.max_step), "CVodeSetMaxStep")?;
            let steps = c_long::try_from(setup.max_steps).unwrap_or(c_long::MAX);
            self.call(sun::CVodeSetMaxNumSteps(m, steps), "CVodeSetMaxNumSteps")?;
            self.call(
                sun::CVodeSetNoInactiveRootWarn(m),
                "CVodeSetNoInactiveRootWarn",
            )
        }
    }

    /// `Err` naming `function` and SUNDIALS' message when `flag` is negative.
    fn call(&self, flag: c_int, function: &str) -> Result<(), String> {
        if flag >= 0 {
            return Ok(());
        }
        Err(match self.message.as_deref() {
            Some(message) => format!("{function} failed (flag {flag}): {message}"),
            None => format!("{function} failed (flag {flag})"),
        })
    }

    /// Integrates `system` towards `tout` (`CV_NORMAL`): stops there or at a root.
    pub(super) fn advance(
        &mut self,
        system: &mut dyn System,
        tout: f64,
    ) -> Result<Reached, String> {
        let mut data = UserData {
            system,
            roots: self.roots.len(),
        };
        let pointer: *mut UserData = &mut data;
        let mut time = 0.0;
        *self.message = None;
        // SAFETY: the user data points to `data`, which outlives the call (the callbacks
        // run only inside CVode); `y` and `time` are written by it.
        let flag = unsafe {
            sun::CVodeSetUserData(self.memory, pointer.cast());
            sun::CVode(self.memory, tout, self.y, &mut time, sun::CV_NORMAL)
        };
        self.call(flag, "CVode")?;
        let root = flag == sun::CV_ROOT_RETURN;
        if root && !self.roots.is_empty() {
            // SAFETY: `roots` holds one int per event indicator.
            let info = unsafe { sun::CVodeGetRootInfo(self.memory, self.roots.as_mut_ptr()) };
            self.call(info, "CVodeGetRootInfo")?;
        }
        Ok(Reached { time, root })
    }

    /// Makes the next [`Cvode::advance`] stop at `t` rather than step past it
    /// (`CVodeSetStopTime`): beyond it the equations' inputs are not known yet.
    pub(super) fn stop_at(&mut self, t: f64) -> Result<(), String> {
        // SAFETY: the memory is live.
        let flag = unsafe { sun::CVodeSetStopTime(self.memory, t) };
        self.call(flag, "CVodeSetStopTime")
    }

    /// The state CVODE reached.
    pub(super) fn state(&self) -> &[f64] {
        // SAFETY: `y` is a live serial vector of its length.
        unsafe {
            let n = sun::N_VGetLength(self.y) as usize;
            std::slice::from_raw_parts(sun::N_VGetArrayPointer(self.y), n)
        }
    }

    /// Restarts at (`t`, `x`) after an event (`CVodeReInit`), with new absolute
    /// tolerances when given (the FMU's nominals changed).
    pub(super) fn restart(
        &mut self,
        t: f64,
        x: &[f64],
        absolute: Option<&[f64]>,
    ) -> Result<(), String> {
        let n = self.state().len();
        self.earlier_steps = self.steps();
        // SAFETY: both vectors hold `n` elements; the callers give `n` values.
        unsafe {
            std::ptr::copy_nonoverlapping(x.as_ptr(), sun::N_VGetArrayPointer(self.y), n);
            self.call(sun::CVodeReInit(self.memory, t, self.y), "CVodeReInit")?;
            if let Some(absolute) = absolute {
                std::ptr::copy_nonoverlapping(
                    absolute.as_ptr(),
                    sun::N_VGetArrayPointer(self.abstol),
                    n,
                );
                let relative = sun::CVodeSVtolerances(self.memory, self.relative, self.abstol);
                self.call(relative, "CVodeSVtolerances")?;
            }
        }
        Ok(())
    }

    /// The number of internal steps so far.
    // c_long is 32 bits on Windows, 64 here.
    #[allow(clippy::useless_conversion)]
    pub(super) fn steps(&self) -> i64 {
        let mut steps: c_long = 0;
        // SAFETY: the memory is live and `steps` writable.
        let _ = unsafe { sun::CVodeGetNumSteps(self.memory, &mut steps) };
        self.earlier_steps + i64::from(steps)
    }
}

/// `Err` naming `function` when a SUNDIALS set-up call returned an error code.
fn check(code: sun::SUNErrCode, function: &str) -> Result<(), String> {
    if code == 0 {
        Ok(())
    } else {
        Err(format!("{function} failed (code {code})"))
    }
}

impl Drop for Cvode {
    fn drop(&mut self) {
        // SAFETY: each object was created by `new` (or is NULL) and is freed once.
        unsafe {
            if !self.memory.is_null() {
                sun::CVodeFree(&mut self.memory);
            }
            if !self.solver.is_null() {
                sun::SUNLinSolFree(self.solver);
            }
            if !self.matrix.is_null() {
                sun::SUNMatDestroy(self.matrix);
            }
            for v in [self.y, self.abstol] {
                if !v.is_null() {
                    sun::N_VDestroy(v);
                }
            }
            sun::SUNContext_Free(&mut self.context);
        }
    }
}

/// What CVODE's user data points to during [`Cvode::advance`].
struct UserData<'a> {
    system: &'a mut dyn System,
    roots: usize,
}

/// The system behind CVODE's user data, the state `y` and the output (`n_out` values,
/// `None`: the number of roots).
///
/// # Safety
/// `data` must be the pointer [`Cvode::advance`] set; `y` a live vector and `out` live
/// memory of `n_out` values.
unsafe fn with_system(
    data: *mut c_void,
    y: sun::N_Vector,
    out: *mut f64,
    n_out: Option<usize>,
    body: impl FnOnce(&mut dyn System, &[f64], &mut [f64]) -> bool,
) -> c_int {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if data.is_null() || y.is_null() || out.is_null() {
            return false;
        }
        // SAFETY: per this function's contract.
        let (system, x, out) = unsafe {
            let data = &mut *data.cast::<UserData>();
            let n_out = n_out.unwrap_or(data.roots);
            let system = &mut *data.system;
            let n = sun::N_VGetLength(y) as usize;
            let x = std::slice::from_raw_parts(sun::N_VGetArrayPointer(y), n);
            let out = std::slice::from_raw_parts_mut(out, n_out);
            (system, x, out)
        };
        body(system, x, out)
    }));
    // A negative return is an unrecoverable failure: CVode stops and reports it.
    if matches!(result, Ok(true)) {
        0
    } else {
        -1
    }
}

unsafe extern "C" fn rhs(
    t: f64,
    y: sun::N_Vector,
    ydot: sun::N_Vector,
    data: *mut c_void,
) -> c_int {
    if ydot.is_null() {
        return -1;
    }
    // SAFETY: CVODE passes live vectors of the state's length and the user data set.
    unsafe {
        let n = sun::N_VGetLength(ydot) as usize;
        let out = sun::N_VGetArrayPointer(ydot);
        with_system(data, y, out, Some(n), |s, x, dx| s.derivatives(t, x, dx))
    }
}

unsafe extern "C" fn root(t: f64, y: sun::N_Vector, gout: *mut f64, data: *mut c_void) -> c_int {
    // SAFETY: CVODE passes `gout` with one value per root and the user data set.
    unsafe { with_system(data, y, gout, None, |s, x, z| s.indicators(t, x, z)) }
}

unsafe extern "C" fn error_handler(
    _line: c_int,
    function: *const c_char,
    _file: *const c_char,
    message: *const c_char,
    code: sun::SUNErrCode,
    data: *mut c_void,
    _context: sun::SUNContext,
) {
    let _ = catch_unwind(|| {
        if data.is_null() {
            return;
        }
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: SUNDIALS passes NUL-terminated strings.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        // SAFETY: `data` is the boxed message registered in `configure`.
        let slot = unsafe { &mut *data.cast::<Option<String>>() };
        *slot = Some(format!(
            "{} (code {code}): {}",
            text(function),
            text(message)
        ));
    });
}
