//! [`Instance`]: one FMU instance behind one API for FMI 2.0 and 3.0. Each method makes
//! the call of the FMU's version (`set_real` is `fmi2SetReal` or `fmi3SetFloat64`, …); where
//! 3.0 differs, the method maps it onto what callers of the 2.0 API see (`setup_experiment`
//! keeps its values for `fmi3EnterInitializationMode`, `do_step`'s out-arguments answer the
//! status queries, `fmi3UpdateDiscreteStates` fills the 2.0 event info).

mod state;
mod step;
mod typed3;

use crate::api::{Api, FmiVersion, V2, V3};
use crate::logger::{self, Environment};
use crate::raw::{self, v3};
use crate::{ErrorStatus, FmiError, FmiStatus, Fmu, ImportError, Status, Vr};
use std::ffi::{c_int, c_void, CString};
use std::ptr::{self, NonNull};
use std::sync::atomic::{AtomicU64, Ordering};

/// Source of [`Instance`] and [`FmuState`] identities.
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// Which interface an instance is created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Fmu {
    /// Creates a Co-Simulation instance (`fmi2Instantiate` or `fmi3InstantiateCoSimulation`,
    /// not visible; 3.0 without event mode, early return or intermediate updates) with the
    /// XML's GUID (instantiation token) and a logger that collects the messages;
    /// `logging_on` is the instantiation's flag.
    pub fn instantiate(
        &self,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Instance<'_>, ImportError> {
        self.instantiate_as(instance_name, Interface::CoSimulation, logging_on)
    }

    /// Creates a Model Exchange instance, as [`Fmu::instantiate`] does a Co-Simulation one.
    pub fn instantiate_model_exchange(
        &self,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Instance<'_>, ImportError> {
        self.instantiate_as(instance_name, Interface::ModelExchange, logging_on)
    }

    /// Why no call is made after a fatal status, in the FMU's version's words.
    fn fatal_reason(&self) -> String {
        let fatal = FmiStatus::Fatal.named(self.api.version());
        format!("an earlier call of this FMU returned {fatal}")
    }

    fn instantiate_as(
        &self,
        instance_name: &str,
        interface: Interface,
        logging_on: bool,
    ) -> Result<Instance<'_>, ImportError> {
        let refuse = |reason: &str| ImportError::CannotInstantiate {
            instance_name: instance_name.to_owned(),
            reason: reason.to_owned(),
        };
        let declared = match interface {
            Interface::CoSimulation => self.api.has_co_simulation(),
            Interface::ModelExchange => self.api.has_model_exchange(),
        };
        if !declared {
            return Err(refuse(match interface {
                Interface::CoSimulation => "the FMU does not declare <CoSimulation>",
                Interface::ModelExchange => "the FMU does not declare <ModelExchange>",
            }));
        }
        if self.is_fatal() {
            return Err(refuse(&self.fatal_reason()));
        }
        let c_string = |what: &str, text: &str| {
            CString::new(text).map_err(|_| refuse(&format!("the {what} contains a NUL character")))
        };
        let name = c_string("instance name", instance_name)?;
        let guid = c_string("GUID", &self.description.guid)?;
        let resources = match self.api.version() {
            FmiVersion::V2 => c_string("resource URI", &self.resource_uri())?,
            FmiVersion::V3 => c_string("resource path", &self.resource_path())?,
        };
        self.count_instance().map_err(refuse)?;
        let environment = NonNull::from(Box::leak(Box::new(Environment::new(
            self.echo.load(Ordering::Relaxed),
            instance_name,
        ))));
        let strings = [name, guid, resources];
        let (component, callbacks, function) =
            self.instantiate_raw(&strings, interface, logging_on, environment);
        if component.is_null() {
            // SAFETY: both were leaked above and no instance refers to them.
            let environment = unsafe {
                if let Some(callbacks) = callbacks {
                    drop(Box::from_raw(callbacks.as_ptr()));
                }
                Box::from_raw(environment.as_ptr())
            };
            self.live_instances.fetch_sub(1, Ordering::SeqCst);
            return Err(ImportError::Instantiate {
                function,
                instance_name: instance_name.to_owned(),
                messages: environment.since(0),
            });
        }
        Ok(Instance {
            fmu: self,
            component,
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            name: instance_name.to_owned(),
            states: Vec::new(),
            environment,
            callbacks,
            _strings: strings,
            experiment: Experiment::default(),
            step: StepOutcome::default(),
        })
    }

    /// The instantiation call of the FMU's version for `interface`, with the instance
    /// name, GUID and resource location in `strings`: the component (NULL if it failed),
    /// the leaked 2.0 callbacks, and the function called.
    fn instantiate_raw(
        &self,
        strings: &[CString; 3],
        interface: Interface,
        logging_on: bool,
        environment: NonNull<Environment>,
    ) -> (
        *mut c_void,
        Option<NonNull<raw::Fmi2CallbackFunctions>>,
        &'static str,
    ) {
        let [name, guid, resources] = strings.each_ref().map(|s| s.as_ptr());
        // FMI 3.0: NULL when the FMU has no resources folder (there is none to name)
        let resource_path = if self.directory.join("resources").is_dir() {
            resources
        } else {
            ptr::null()
        };
        let env = environment.as_ptr().cast::<c_void>();
        // SAFETY (each call): the strings are NUL-terminated and, like the callbacks and the
        // environment, live until the instance is freed (they move into the Instance).
        match (&self.api, interface) {
            (Api::V2(f), _) => {
                let callbacks = callbacks(environment);
                let fmu_type = match interface {
                    Interface::CoSimulation => raw::FMI2_CO_SIMULATION,
                    Interface::ModelExchange => raw::FMI2_MODEL_EXCHANGE,
                };
                let c = unsafe {
                    (f.common.fmi2Instantiate)(
                        name,
                        fmu_type,
                        guid,
                        resources,
                        callbacks.as_ptr(),
                        raw::FMI2_FALSE,
                        c_int::from(logging_on),
                    )
                };
                (c, Some(callbacks), "fmi2Instantiate")
            }
            (Api::V3(f), Interface::CoSimulation) => {
                const F: &str = "fmi3InstantiateCoSimulation";
                let Some(cs) = &f.co_simulation else {
                    return (ptr::null_mut(), None, F);
                };
                let c = unsafe {
                    (cs.fmi3InstantiateCoSimulation)(
                        name,
                        guid,
                        resource_path,
                        false,
                        logging_on,
                        false,
                        false,
                        ptr::null(),
                        0,
                        env,
                        Some(logger::receive3),
                        None,
                    )
                };
                (c, None, F)
            }
            (Api::V3(f), Interface::ModelExchange) => {
                const F: &str = "fmi3InstantiateModelExchange";
                let Some(me) = &f.model_exchange else {
                    return (ptr::null_mut(), None, F);
                };
                let c = unsafe {
                    (me.fmi3InstantiateModelExchange)(
                        name,
                        guid,
                        resource_path,
                        false,
                        logging_on,
                        env,
                        Some(logger::receive3),
                    )
                };
                (c, None, F)
            }
        }
    }

    /// Counts one more live instance; `Err` if the FMU can be instantiated only once per
    /// process and an instance exists.
    fn count_instance(&self) -> Result<(), &'static str> {
        let only_once = self
            .description
            .co_simulation
            .as_ref()
            .and_then(|cs| cs.can_be_instantiated_only_once_per_process)
            == Some(true)
            || self
                .description
                .model_exchange
                .as_ref()
                .and_then(|me| me.can_be_instantiated_only_once_per_process)
                == Some(true);
        if !only_once {
            self.live_instances.fetch_add(1, Ordering::SeqCst);
            return Ok(());
        }
        self.live_instances
            .compare_exchange(0, 1, Ordering::SeqCst, Ordering::SeqCst)
            .map(|_| ())
            .map_err(|_| "canBeInstantiatedOnlyOncePerProcess=\"true\" and an instance exists")
    }
}

/// The FMI 2.0 callbacks pointing at `environment`, leaked: the [`Instance`] frees them
/// after `fmi2FreeInstance` (or the caller, if `fmi2Instantiate` fails).
fn callbacks(environment: NonNull<Environment>) -> NonNull<raw::Fmi2CallbackFunctions> {
    NonNull::from(Box::leak(Box::new(raw::Fmi2CallbackFunctions {
        logger: Some(raw::harness_importer_logger),
        allocate_memory: Some(libc::calloc),
        free_memory: Some(libc::free),
        step_finished: None,
        component_environment: environment.as_ptr().cast(),
    })))
}

/// What `setup_experiment` was given: FMI 3.0 passes it to `fmi3EnterInitializationMode`.
#[derive(Debug, Clone, Copy, Default)]
struct Experiment {
    tolerance: Option<f64>,
    start: f64,
    stop: Option<f64>,
}

/// The out-arguments of the last `fmi3DoStep`.
#[derive(Debug, Clone, Copy)]
struct StepOutcome {
    terminate: bool,
    last_successful_time: f64,
}

impl Default for StepOutcome {
    fn default() -> Self {
        Self {
            terminate: false,
            last_successful_time: f64::NAN,
        }
    }
}

/// One FMU instance (`fmi2Component` or `fmi3Instance`); `Drop` frees its FMU states and
/// the instance.
///
/// Methods take `&mut self`: FMI forbids concurrent calls on one instance. The instance
/// is `Send`, so instances can be stepped in parallel threads.
pub struct Instance<'fmu> {
    pub(crate) fmu: &'fmu Fmu,
    component: *mut c_void,
    id: u64,
    name: String,
    /// FMU states handed out and not yet freed.
    states: Vec<*mut c_void>,
    /// From `Box::leak`; freed in `Drop` after the instance.
    environment: NonNull<Environment>,
    /// FMI 2.0: from `Box::leak`; freed in `Drop` after `fmi2FreeInstance`.
    callbacks: Option<NonNull<raw::Fmi2CallbackFunctions>>,
    /// Instance name, GUID and resource location, kept for FMUs that keep the pointers.
    _strings: [CString; 3],
    experiment: Experiment,
    step: StepOutcome,
}

// SAFETY: FMI lets an instance be called from any thread as long as calls are not
// concurrent, which `&mut self` ensures; the environment is Sync (Mutex, atomics) and the
// callbacks are never written after instantiation.
unsafe impl Send for Instance<'_> {}

impl std::fmt::Debug for Instance<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("component", &self.component)
            .field("states", &self.states.len())
            .finish_non_exhaustive()
    }
}

/// A saved instance state (`fmi2FMUstate`, `fmi3FMUState`) from [`Instance::get_fmu_state`].
///
/// Free it with [`Instance::free_fmu_state`]; states not freed are freed with the instance.
#[derive(Debug)]
pub struct FmuState {
    pointer: *mut c_void,
    instance: u64,
}

// SAFETY: an opaque handle only dereferenced by the FMU, through its owning Instance.
unsafe impl Send for FmuState {}

impl FmuState {
    /// The FMU's pointer, for raw calls.
    pub fn as_raw(&self) -> raw::Fmi2FmuState {
        self.pointer
    }
}

/// Values converted on the stack up to this many per call (more: on the heap).
const STACK_VALUES: usize = 64;

/// Runs `f` with `n` copies of `zero`: on the stack for up to [`STACK_VALUES`], so that
/// the usual call does not allocate.
pub(crate) fn with_buffer<T: Copy, R>(n: usize, zero: T, f: impl FnOnce(&mut [T]) -> R) -> R {
    if n <= STACK_VALUES {
        let mut buffer = [zero; STACK_VALUES];
        f(&mut buffer[..n])
    } else {
        f(&mut vec![zero; n])
    }
}

/// `Err` naming `function` unless `a` and `b` have the same length.
pub(crate) fn same_length(
    function: &'static str,
    what: (&str, usize),
    other: (&str, usize),
) -> Result<(), FmiError> {
    if what.1 == other.1 {
        Ok(())
    } else {
        Err(FmiError::not_called(
            function,
            format!("{} {} but {} {}", what.1, what.0, other.1, other.0),
        ))
    }
}

/// The error of calling `function` of an interface the FMU does not declare.
fn undeclared(function: &'static str, element: &str) -> FmiError {
    FmiError::not_called(function, format!("the FMU does not declare <{element}>"))
}

impl<'fmu> Instance<'fmu> {
    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &'fmu Fmu {
        self.fmu
    }

    /// The FMI version of the FMU.
    pub fn fmi_version(&self) -> FmiVersion {
        self.fmu.api.version()
    }

    /// The instance name given to the instantiation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU's `fmi2Component` (or `fmi3Instance`), for raw calls (see [`raw`]).
    pub fn component(&self) -> raw::Fmi2Component {
        self.component
    }

    /// The functions, borrowed from the FMU (not from `self`).
    pub(crate) fn api(&self) -> &'fmu Api {
        &self.fmu.api
    }

    fn environment(&self) -> &Environment {
        // SAFETY: leaked in `instantiate`, freed only in `drop`; shared access only.
        unsafe { self.environment.as_ref() }
    }

    /// A copy of every message the FMU logged (and not yet taken).
    pub fn messages(&self) -> Vec<crate::LogMessage> {
        self.environment().messages()
    }

    /// Every message the FMU logged, emptying the log.
    pub fn take_messages(&self) -> Vec<crate::LogMessage> {
        self.environment().take()
    }

    /// Sets whether log messages are copied to stderr as they arrive.
    pub fn set_echo(&self, on: bool) {
        self.environment().set_echo(on);
    }

    /// Makes one FMI call with `body` (given the component) and turns its status into the
    /// result.
    ///
    /// The path of a call that returns OK/Warning is two atomic loads (the FMU's fatal
    /// flag, the log's message count) around the C call: no lock, no allocation. Only a
    /// failing call locks the log, for the messages it produced.
    #[inline]
    pub(crate) fn call(
        &mut self,
        function: &'static str,
        body: impl FnOnce(*mut c_void) -> c_int,
    ) -> Result<Status, FmiError> {
        if self.fmu.is_fatal() {
            return Err(FmiError::not_called(function, self.fmu.fatal_reason()));
        }
        let mark = self.environment().mark();
        let status = body(self.component);
        let status = match FmiStatus::from_raw(status) {
            FmiStatus::Ok => return Ok(Status::Ok),
            FmiStatus::Warning => return Ok(Status::Warning),
            FmiStatus::Discard => ErrorStatus::Discard,
            FmiStatus::Error => ErrorStatus::Error,
            FmiStatus::Fatal => {
                self.fmu.fatal.store(true, Ordering::SeqCst);
                ErrorStatus::Fatal
            }
            // fmi3Status has no Pending: a 3.0 FMU's 5 is invalid
            FmiStatus::Pending => match self.api().version() {
                FmiVersion::V2 => ErrorStatus::Pending,
                FmiVersion::V3 => ErrorStatus::Invalid(status),
            },
            FmiStatus::Invalid(value) => ErrorStatus::Invalid(value),
        };
        Err(self.failure(function, status, mark))
    }

    /// The error of a call that returned `status`, with the messages logged since `mark`.
    #[cold]
    #[inline(never)]
    fn failure(&self, function: &'static str, status: ErrorStatus, mark: u64) -> FmiError {
        FmiError {
            function,
            status,
            messages: self.environment().since(mark),
        }
    }

    /// The 2.0 Co-Simulation functions, `Err` naming `function` if the FMU has none.
    fn cs2(
        f: &'fmu V2,
        function: &'static str,
    ) -> Result<&'fmu raw::CoSimulationFunctions, FmiError> {
        f.co_simulation
            .as_ref()
            .ok_or_else(|| undeclared(function, "CoSimulation"))
    }

    /// The 2.0 Model Exchange functions, `Err` naming `function` if the FMU has none.
    fn me2(
        f: &'fmu V2,
        function: &'static str,
    ) -> Result<&'fmu raw::ModelExchangeFunctions, FmiError> {
        f.model_exchange
            .as_ref()
            .ok_or_else(|| undeclared(function, "ModelExchange"))
    }

    /// The 3.0 Co-Simulation functions, `Err` naming `function` if the FMU has none.
    fn cs3(
        f: &'fmu V3,
        function: &'static str,
    ) -> Result<&'fmu v3::CoSimulationFunctions, FmiError> {
        f.co_simulation
            .as_ref()
            .ok_or_else(|| undeclared(function, "CoSimulation"))
    }

    /// The 3.0 Model Exchange functions, `Err` naming `function` if the FMU has none.
    fn me3(
        f: &'fmu V3,
        function: &'static str,
    ) -> Result<&'fmu v3::ModelExchangeFunctions, FmiError> {
        f.model_exchange
            .as_ref()
            .ok_or_else(|| undeclared(function, "ModelExchange"))
    }

    /// `fmi2SetDebugLogging`/`fmi3SetDebugLogging`: switches logging on or off, for
    /// `categories` (all if empty).
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<Status, FmiError> {
        let owned = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| {
                let function = match self.fmi_version() {
                    FmiVersion::V2 => "fmi2SetDebugLogging",
                    FmiVersion::V3 => "fmi3SetDebugLogging",
                };
                FmiError::not_called(function, "a category contains a NUL character")
            })?;
        let pointers: Vec<raw::Fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let (p, n) = (pointers.as_ptr(), pointers.len());
        // SAFETY (both): `pointers` holds `n` NUL-terminated strings alive for the call.
        match self.api() {
            Api::V2(f) => self.call("fmi2SetDebugLogging", |c| unsafe {
                (f.common.fmi2SetDebugLogging)(c, c_int::from(logging_on), n, p)
            }),
            Api::V3(f) => self.call("fmi3SetDebugLogging", |c| unsafe {
                (f.common.fmi3SetDebugLogging)(c, logging_on, n, p)
            }),
        }
    }

    /// `fmi2SetupExperiment`: `None` leaves the tolerance or stop time undefined. FMI 3.0
    /// has no such call: the values are kept for `fmi3EnterInitializationMode`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Status, FmiError> {
        match self.api() {
            // SAFETY: plain values.
            Api::V2(f) => self.call("fmi2SetupExperiment", |c| unsafe {
                (f.common.fmi2SetupExperiment)(
                    c,
                    c_int::from(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    start,
                    c_int::from(stop.is_some()),
                    stop.unwrap_or(0.0),
                )
            }),
            Api::V3(_) => {
                self.experiment = Experiment {
                    tolerance,
                    start,
                    stop,
                };
                Ok(Status::Ok)
            }
        }
    }

    /// `fmi2EnterInitializationMode`, or `fmi3EnterInitializationMode` with the values of
    /// [`setup_experiment`](Self::setup_experiment) (start 0 and no tolerance or stop time
    /// if it was not called).
    pub fn enter_initialization_mode(&mut self) -> Result<Status, FmiError> {
        let e = self.experiment;
        // SAFETY (both): the component is live; plain values.
        match self.api() {
            Api::V2(f) => self.call("fmi2EnterInitializationMode", |c| unsafe {
                (f.common.fmi2EnterInitializationMode)(c)
            }),
            Api::V3(f) => self.call("fmi3EnterInitializationMode", |c| unsafe {
                (f.common.fmi3EnterInitializationMode)(
                    c,
                    e.tolerance.is_some(),
                    e.tolerance.unwrap_or(0.0),
                    e.start,
                    e.stop.is_some(),
                    e.stop.unwrap_or(0.0),
                )
            }),
        }
    }

    /// `fmi2ExitInitializationMode`/`fmi3ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<Status, FmiError> {
        // SAFETY (both): the component is live.
        match self.api() {
            Api::V2(f) => self.call("fmi2ExitInitializationMode", |c| unsafe {
                (f.common.fmi2ExitInitializationMode)(c)
            }),
            Api::V3(f) => self.call("fmi3ExitInitializationMode", |c| unsafe {
                (f.common.fmi3ExitInitializationMode)(c)
            }),
        }
    }

    /// `fmi2Terminate`/`fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<Status, FmiError> {
        // SAFETY (both): the component is live.
        match self.api() {
            Api::V2(f) => self.call("fmi2Terminate", |c| unsafe { (f.common.fmi2Terminate)(c) }),
            Api::V3(f) => self.call("fmi3Terminate", |c| unsafe { (f.common.fmi3Terminate)(c) }),
        }
    }

    /// `fmi2Reset`/`fmi3Reset`: back to the state right after instantiation.
    pub fn reset(&mut self) -> Result<Status, FmiError> {
        self.step = StepOutcome::default();
        // SAFETY (both): the component is live.
        match self.api() {
            Api::V2(f) => self.call("fmi2Reset", |c| unsafe { (f.common.fmi2Reset)(c) }),
            Api::V3(f) => self.call("fmi3Reset", |c| unsafe { (f.common.fmi3Reset)(c) }),
        }
    }

    /// `fmi2SetReal` (3.0: `fmi3SetFloat64`, Float32 variables converted, see
    /// `instance/typed3.rs`): `values[i]` to variable `vrs[i]`.
    pub fn set_real(&mut self, vrs: &[Vr], values: &[f64]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetReal";
        self.check_values(F, vrs, values.len())?;
        match self.api() {
            // SAFETY: both arrays hold `vrs.len()` elements.
            Api::V2(f) => self.call(F, |c| unsafe {
                (f.common.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
            }),
            Api::V3(f) => self.set_real3(f, vrs, values),
        }
    }

    /// `fmi2GetReal` (3.0: `fmi3GetFloat64`, Float32 variables widened): variable `vrs[i]`
    /// into `values[i]`.
    pub fn get_real(&mut self, vrs: &[Vr], values: &mut [f64]) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetReal";
        self.check_values(F, vrs, values.len())?;
        match self.api() {
            // SAFETY: both arrays hold `vrs.len()` elements; `values` is writable.
            Api::V2(f) => self.call(F, |c| unsafe {
                (f.common.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
            }),
            Api::V3(f) => self.get_real3(f, vrs, values),
        }
    }

    /// `fmi2SetInteger` (also for enumerations; 3.0: the variable's integer type, a value
    /// outside it refused by name).
    pub fn set_integer(&mut self, vrs: &[Vr], values: &[i32]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetInteger";
        self.check_values(F, vrs, values.len())?;
        match self.api() {
            // SAFETY: both arrays hold `vrs.len()` elements.
            Api::V2(f) => self.call(F, |c| unsafe {
                (f.common.fmi2SetInteger)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
            }),
            Api::V3(f) => self.set_integer3(f, vrs, values),
        }
    }

    /// `fmi2GetInteger` (also for enumerations; 3.0: the variable's integer type, a value
    /// beyond `i32` refused by name).
    pub fn get_integer(&mut self, vrs: &[Vr], values: &mut [i32]) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetInteger";
        self.check_values(F, vrs, values.len())?;
        match self.api() {
            // SAFETY: both arrays hold `vrs.len()` elements; `values` is writable.
            Api::V2(f) => self.call(F, |c| unsafe {
                (f.common.fmi2GetInteger)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
            }),
            Api::V3(f) => self.get_integer3(f, vrs, values),
        }
    }

    /// `fmi2SetBoolean`/`fmi3SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[Vr], values: &[bool]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetBoolean";
        self.check_values(F, vrs, values.len())?;
        let n = values.len();
        match self.api() {
            Api::V2(f) => with_buffer(n, raw::FMI2_FALSE, |ints| {
                for (int, &b) in ints.iter_mut().zip(values) {
                    *int = c_int::from(b);
                }
                // SAFETY: both arrays hold `n` elements.
                self.call(F, |c| unsafe {
                    (f.common.fmi2SetBoolean)(c, vrs.as_ptr(), n, ints.as_ptr())
                })
            }),
            // SAFETY: `vrs` holds `vrs.len()` value references whose `n` values `values`
            // holds (`check_values`); a Rust bool is a C99 bool.
            Api::V3(f) => self.call("fmi3SetBoolean", |c| unsafe {
                (f.common.fmi3SetBoolean)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n)
            }),
        }
    }

    /// `fmi2GetBoolean`/`fmi3GetBoolean`: any non-zero value reads as `true`.
    pub fn get_boolean(&mut self, vrs: &[Vr], values: &mut [bool]) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetBoolean";
        self.check_values(F, vrs, values.len())?;
        let n = values.len();
        match self.api() {
            Api::V2(f) => with_buffer(n, raw::FMI2_FALSE, |ints| {
                // SAFETY: both arrays hold `n` elements; `ints` is writable.
                let status = self.call(F, |c| unsafe {
                    (f.common.fmi2GetBoolean)(c, vrs.as_ptr(), n, ints.as_mut_ptr())
                })?;
                for (value, int) in values.iter_mut().zip(ints.iter()) {
                    *value = *int != raw::FMI2_FALSE;
                }
                Ok(status)
            }),
            Api::V3(f) => with_buffer(n, 0u8, |bytes| {
                // SAFETY: the `vrs.len()` value references have `n` values (`check_values`);
                // `bytes` is writable.
                let status = self.call("fmi3GetBoolean", |c| unsafe {
                    (f.common.fmi3GetBoolean)(c, vrs.as_ptr(), vrs.len(), bytes.as_mut_ptr(), n)
                })?;
                for (value, byte) in values.iter_mut().zip(bytes.iter()) {
                    *value = *byte != 0;
                }
                Ok(status)
            }),
        }
    }

    /// `fmi2SetString`/`fmi3SetString`.
    pub fn set_string(&mut self, vrs: &[Vr], values: &[&str]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetString";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        let owned = values
            .iter()
            .map(|s| CString::new(*s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| FmiError::not_called(F, "a value contains a NUL character"))?;
        let pointers: Vec<raw::Fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        let (n, p) = (vrs.len(), pointers.as_ptr());
        // SAFETY (both): both arrays hold `n` elements; the strings live for the call.
        match self.api() {
            Api::V2(f) => self.call(F, |c| unsafe {
                (f.common.fmi2SetString)(c, vrs.as_ptr(), n, p)
            }),
            Api::V3(f) => {
                self.refuse_binary3(f, "fmi3SetString", vrs)?;
                self.call("fmi3SetString", |c| unsafe {
                    (f.common.fmi3SetString)(c, vrs.as_ptr(), n, p, n)
                })
            }
        }
    }

    /// `fmi2GetString`/`fmi3GetString`: the values of `vrs` (a NULL string reads as empty).
    pub fn get_string(&mut self, vrs: &[Vr]) -> Result<Vec<String>, FmiError> {
        let mut pointers: Vec<raw::Fmi2String> = vec![ptr::null(); vrs.len()];
        let (n, p) = (vrs.len(), pointers.as_mut_ptr());
        // SAFETY (both): both arrays hold `n` elements; `pointers` is writable.
        match self.api() {
            Api::V2(f) => self.call("fmi2GetString", |c| unsafe {
                (f.common.fmi2GetString)(c, vrs.as_ptr(), n, p)
            }),
            Api::V3(f) => {
                self.refuse_binary3(f, "fmi3GetString", vrs)?;
                self.call("fmi3GetString", |c| unsafe {
                    (f.common.fmi3GetString)(c, vrs.as_ptr(), n, p, n)
                })
            }
        }?;
        Ok(pointers
            .iter()
            // SAFETY: the FMU returned NULL or NUL-terminated strings valid until its next call.
            .map(|&p| unsafe { logger::text(p) })
            .collect())
    }
}

impl Drop for Instance<'_> {
    /// Frees the outstanding FMU states and the instance, then the callbacks and the log.
    ///
    /// After a Fatal status nothing is called (FMI 2.0 §2.1.3) and the callbacks and the
    /// log are leaked, as the FMU may still refer to them.
    fn drop(&mut self) {
        if !self.fmu.is_fatal() {
            let c = self.component;
            for mut state in std::mem::take(&mut self.states) {
                // SAFETY (both): a state of this live instance, freed once.
                match &self.fmu.api {
                    Api::V2(f) => unsafe { (f.common.fmi2FreeFMUstate)(c, &mut state) },
                    Api::V3(f) => unsafe { (f.common.fmi3FreeFMUState)(c, &mut state) },
                };
            }
            // SAFETY (both): the live instance, freed once; nothing refers to it afterwards.
            match &self.fmu.api {
                Api::V2(f) => unsafe { (f.common.fmi2FreeInstance)(c) },
                Api::V3(f) => unsafe { (f.common.fmi3FreeInstance)(c) },
            }
            // SAFETY: leaked in `instantiate`; the instance that used them is gone.
            unsafe {
                if let Some(callbacks) = self.callbacks {
                    drop(Box::from_raw(callbacks.as_ptr()));
                }
                drop(Box::from_raw(self.environment.as_ptr()));
            }
        }
        self.fmu.live_instances.fetch_sub(1, Ordering::SeqCst);
    }
}
