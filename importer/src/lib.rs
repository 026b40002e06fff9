//! An FMI 2.0 Co-Simulation importer that loads any FMU through its C ABI.
//!
//! [`Fmu::open`] takes a `.fmu` zip (unzipped into a temporary directory that lives as long
//! as the [`Fmu`]) or an unzipped directory, reads its `modelDescription.xml`, loads
//! `binaries/<platform>/<modelIdentifier>.<so|dylib|dll>` and resolves all 34 FMI 2.0
//! Co-Simulation functions, and the 10 of Model Exchange when the FMU declares it.
//! [`Fmu::instantiate`] (or [`Fmu::instantiate_model_exchange`]) creates an [`Instance`] whose methods wrap
//! the C calls: each returns `Ok(`[`Status`]`)` for `fmi2OK`/`fmi2Warning` or an
//! [`FmiError`] carrying the messages the FMU logged during the call. The logger is a C
//! shim (`csrc/logger.c`, the callback is variadic) that formats each message and stores it
//! in the instance's log ([`Instance::messages`]).
//!
//! An FMU may come from anyone, so nothing of it is trusted before it is checked: the
//! `.fmu` is unzipped within [`UnzipLimits`] (no symlinks, no entry outside the folder, no
//! zip bombs), the model description must pass [`ModelDescription::validate`], and the
//! binary must be an ELF shared library of this machine whose segments lie inside the file
//! (a truncated one would kill the process inside `dlopen`). Every error names the user's
//! `.fmu` (or directory) and the entry in it, never the temporary folder, which is removed
//! on every exit path.
//!
//! What a run of any FMU needs around those calls, knowing nothing of the model or of gait
//! data: `name=value` settings typed and applied by the variable's type ([`Setting`]), the
//! FMU's warnings and errors grouped by kind ([`FmuMessages`]), fmpy's grid of
//! communication points ([`fmpy_grid`]) and the memory a run would hold ([`Memory`]), with
//! their error [`SetupError`].
//!
//! [`raw`] gives the C types and the resolved function pointers for calls the safe API
//! does not make (NULL pointers, bad arguments).
//!
//! ```no_run
//! use fmi_importer::Fmu;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let fmu = Fmu::open(std::path::Path::new("Achilles.fmu"))?;
//! let (force, _) = fmu.value_reference("tendon.forceIn")?;
//! let (x1, _) = fmu.value_reference("mtu.displacement")?;
//! let mut instance = fmu.instantiate("a", false)?;
//! instance.setup_experiment(None, 0.0, None)?;
//! instance.enter_initialization_mode()?;
//! instance.set_real(&[force], &[1.0])?;
//! instance.exit_initialization_mode()?;
//! instance.do_step(0.0, 1e-3)?;
//! let mut x = [0.0];
//! instance.get_real(&[x1], &mut x)?;
//! # Ok(()) }
//! ```

mod directory;
#[cfg(all(unix, not(target_os = "macos")))]
mod elf;
mod error;
mod grid;
mod logger;
mod messages;
pub mod model_exchange;
pub mod raw;
mod settings;
mod setup;
mod unzip;

pub use directory::refuse_duplicates;
pub use error::{ErrorStatus, FmiError, FmiStatus, ImportError, Status};
pub use grid::{
    fmpy_grid, grid_points, isclose, try_vec, variable_steps, Memory, MAX_MEMORY_BYTES,
};
pub use logger::LogMessage;
pub use messages::{message_kind, warning_categories, FmuMessage, FmuMessages, MAX_MESSAGE_KINDS};
pub use settings::{enumeration_items, ResolvedSetting, Setting, Value};
pub use setup::SetupError;
pub use unzip::{unzip_archive, unzip_folders, unzip_system};
pub use unzip::{UnzipLimits, MAX_ENTRIES, MAX_RATIO, MAX_TOTAL_BYTES, RATIO_FLOOR};

use harness_base::input_file::Limit;
use harness_base::names::close_names;
use logger::Environment;
use model_description::{ModelDescription, ScalarVariable, VariableKind};
use std::collections::HashMap;
use std::ffi::{c_int, CString};
use std::path::{Path, PathBuf};
use std::ptr::{self, NonNull};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use tempfile::TempDir;

/// A value reference (`fmi2ValueReference`).
pub type Vr = u32;

/// Which `fmi2Get*`/`fmi2Set*` family a variable uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    /// `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// `fmi2GetInteger`/`fmi2SetInteger`.
    Integer,
    /// An enumeration: also `fmi2GetInteger`/`fmi2SetInteger`.
    Enumeration,
    /// `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
    /// `fmi2GetString`/`fmi2SetString`.
    String,
}

/// The `binaries/` subfolder for this platform (FMI 2.0 §2.3).
const PLATFORM: &str = if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    "linux64"
} else if cfg!(target_os = "linux") {
    "linux32"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else if cfg!(all(windows, target_pointer_width = "64")) {
    "win64"
} else {
    "win32"
};

/// Source of [`Instance`] and [`FmuState`] identities.
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// A loaded FMI 2.0 Co-Simulation FMU: its model description and resolved binary.
///
/// `Fmu` is `Send + Sync`; its [`Instance`]s borrow it and can be moved to other threads.
pub struct Fmu {
    functions: raw::Functions,
    /// The Model Exchange functions, when the FMU declares `<ModelExchange>`.
    model_exchange: Option<raw::ModelExchangeFunctions>,
    description: ModelDescription,
    directory: PathBuf,
    library_path: PathBuf,
    /// Set once any call returned `fmi2Fatal`: then no function of the FMU may be called.
    fatal: AtomicBool,
    live_instances: AtomicUsize,
    echo: AtomicBool,
    /// Unloaded after the fields above (declaration order), before the directory goes.
    _library: libloading::Library,
    /// The unzipped `.fmu`, removed last.
    _unzipped: Option<TempDir>,
    /// Each variable's position in `description.variables()`, by name: a system binds
    /// thousands of connectors by name, and a linear search per name made that quadratic.
    by_name: HashMap<String, usize>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("model_name", &self.description.model_name)
            .field("directory", &self.directory)
            .field("library_path", &self.library_path)
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// Opens the `.fmu` zip or unzipped FMU directory at `path` and loads its binary, with
    /// the default [`UnzipLimits`].
    pub fn open(path: &Path) -> Result<Fmu, ImportError> {
        Self::open_with_limits(path, &UnzipLimits::default())
    }

    /// Opens the FMU at `path` as [`Fmu::open`] does, unzipping a `.fmu` within `limits`.
    ///
    /// Before anything is loaded: the archive's entries are checked (see [`UnzipLimits`]),
    /// `modelDescription.xml` and the binary must not resolve outside the FMU (an unzipped
    /// directory may hold symlinks), the description must pass
    /// [`ModelDescription::validate`], and the binary must be an ELF shared library of this
    /// machine whose segments lie inside the file.
    pub fn open_with_limits(path: &Path, limits: &UnzipLimits) -> Result<Fmu, ImportError> {
        let metadata = std::fs::metadata(path).map_err(|source| ImportError::Io {
            path: path.to_path_buf(),
            action: "cannot open",
            source,
        })?;
        let unzipped = if metadata.is_dir() {
            None
        } else {
            Some(unzip::unzip(path, limits)?)
        };
        let root = unzipped.as_ref().map_or(path, |dir| dir.path());
        let directory = std::fs::canonicalize(root).map_err(|source| ImportError::Io {
            path: path.to_path_buf(),
            action: "cannot resolve",
            source,
        })?;

        let Some(xml) = inside(path, &directory, DESCRIPTION)? else {
            return Err(ImportError::NoModelDescription {
                path: path.to_path_buf(),
            });
        };
        let description = read_description(path, &xml)?;
        let model_identifier = model_identifier(path, &description)?;

        let entry = format!(
            "binaries/{PLATFORM}/{model_identifier}.{}",
            std::env::consts::DLL_EXTENSION
        );
        let Some(library_path) = inside(path, &directory, &entry)?.filter(|p| p.is_file()) else {
            return Err(ImportError::MissingBinary {
                path: path.to_path_buf(),
                found: list_dir(&directory.join("binaries").join(PLATFORM)),
                entry,
            });
        };
        #[cfg(all(unix, not(target_os = "macos")))]
        elf::check(&library_path).map_err(|reason| ImportError::BadBinary {
            path: path.to_path_buf(),
            entry: entry.clone(),
            reason,
        })?;
        let library = load_library(path, &entry, &library_path)?;
        let (functions, model_exchange) = load_functions((path, &entry), &library, &description)?;

        Ok(Fmu {
            functions,
            model_exchange,
            directory,
            library_path,
            fatal: AtomicBool::new(false),
            live_instances: AtomicUsize::new(0),
            echo: AtomicBool::new(false),
            _library: library,
            _unzipped: unzipped,
            by_name: by_name(&description),
            description,
        })
    }

    /// The parsed `modelDescription.xml`.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// The (unzipped) FMU directory, absolute.
    pub fn directory(&self) -> &Path {
        &self.directory
    }

    /// The loaded binary.
    pub fn library_path(&self) -> &Path {
        &self.library_path
    }

    /// The resolved C functions, for calls the safe API does not make.
    pub fn functions(&self) -> &raw::Functions {
        &self.functions
    }

    /// The resolved Model Exchange functions, if the FMU declares `<ModelExchange>`.
    pub fn model_exchange_functions(&self) -> Option<&raw::ModelExchangeFunctions> {
        self.model_exchange.as_ref()
    }

    /// Whether a call of this FMU returned `fmi2Fatal` (then the importer calls nothing more).
    pub fn is_fatal(&self) -> bool {
        self.fatal.load(Ordering::SeqCst)
    }

    /// Sets whether instances created from now on copy their log messages to stderr.
    pub fn set_echo(&self, on: bool) {
        self.echo.store(on, Ordering::Relaxed);
    }

    /// The variable named `name` (as [`ModelDescription::variable`], found by its name's
    /// hash).
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        let &i = self.by_name.get(name)?;
        self.description.variables().get(i)
    }

    /// The 1-based ModelStructure index of the variable named `name` (as
    /// [`ModelDescription::index_of`]).
    pub fn index_of(&self, name: &str) -> Option<u32> {
        u32::try_from(self.by_name.get(name)? + 1).ok()
    }

    /// The value reference and type family of the variable `name`; the error lists close names.
    pub fn value_reference(&self, name: &str) -> Result<(Vr, VarType), ImportError> {
        match self.variable(name) {
            Some(v) => {
                let kind = match v.kind {
                    VariableKind::Real(_) => VarType::Real,
                    VariableKind::Integer(_) => VarType::Integer,
                    VariableKind::Enumeration(_) => VarType::Enumeration,
                    VariableKind::Boolean(_) => VarType::Boolean,
                    VariableKind::String(_) => VarType::String,
                };
                Ok((v.value_reference, kind))
            }
            None => Err(ImportError::UnknownVariable {
                name: name.to_owned(),
                close: close_names(name, self.description.variables().iter().map(|v| &*v.name)),
            }),
        }
    }

    /// `file:///…/resources` of the unzipped directory, percent-encoded (`fmuResourceLocation`).
    pub fn resource_uri(&self) -> String {
        file_uri(&self.directory.join("resources"))
    }

    /// Creates an instance (`fmi2Instantiate`, Co-Simulation, not visible) with the XML's GUID
    /// and a logger that collects the messages; `logging_on` is `fmi2Instantiate`'s flag.
    pub fn instantiate(
        &self,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Instance<'_>, ImportError> {
        self.instantiate_as(instance_name, raw::FMI2_CO_SIMULATION, logging_on)
    }

    /// Creates a Model Exchange instance, as [`Fmu::instantiate`] does a Co-Simulation one.
    pub fn instantiate_model_exchange(
        &self,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Instance<'_>, ImportError> {
        if self.model_exchange.is_none() {
            return Err(ImportError::CannotInstantiate {
                instance_name: instance_name.to_owned(),
                reason: "the FMU does not declare <ModelExchange>".to_owned(),
            });
        }
        self.instantiate_as(instance_name, raw::FMI2_MODEL_EXCHANGE, logging_on)
    }

    fn instantiate_as(
        &self,
        instance_name: &str,
        fmu_type: raw::Fmi2Type,
        logging_on: bool,
    ) -> Result<Instance<'_>, ImportError> {
        let refuse = |reason: &str| ImportError::CannotInstantiate {
            instance_name: instance_name.to_owned(),
            reason: reason.to_owned(),
        };
        if self.is_fatal() {
            return Err(refuse("an earlier call of this FMU returned fmi2Fatal"));
        }
        let c_string = |what: &str, text: &str| {
            CString::new(text).map_err(|_| refuse(&format!("the {what} contains a NUL character")))
        };
        let name = c_string("instance name", instance_name)?;
        let guid = c_string("GUID", &self.description.guid)?;
        let resources = c_string("resource URI", &self.resource_uri())?;

        self.count_instance().map_err(refuse)?;
        let (environment, callbacks) = self.callbacks();
        // SAFETY: the strings are NUL-terminated and, like the callbacks and the environment
        // they point to, live until the instance is freed (they move into the Instance, the
        // heap data stays put).
        let component = unsafe {
            (self.functions.fmi2Instantiate)(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                resources.as_ptr(),
                callbacks.as_ptr(),
                raw::FMI2_FALSE,
                c_int::from(logging_on),
            )
        };
        if component.is_null() {
            // SAFETY: both were leaked above and no instance refers to them.
            let environment = unsafe {
                drop(Box::from_raw(callbacks.as_ptr()));
                Box::from_raw(environment.as_ptr())
            };
            self.live_instances.fetch_sub(1, Ordering::SeqCst);
            return Err(ImportError::Instantiate {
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
            _strings: [name, guid, resources],
        })
    }
}

impl Fmu {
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

    /// A new instance's log environment and the callbacks that point at it, both leaked:
    /// the [`Instance`] frees them after `fmi2FreeInstance` (or the caller, if
    /// `fmi2Instantiate` fails).
    fn callbacks(&self) -> (NonNull<Environment>, NonNull<raw::Fmi2CallbackFunctions>) {
        let environment = NonNull::from(Box::leak(Box::new(Environment::new(
            self.echo.load(Ordering::Relaxed),
        ))));
        let callbacks = NonNull::from(Box::leak(Box::new(raw::Fmi2CallbackFunctions {
            logger: Some(raw::harness_importer_logger),
            allocate_memory: Some(libc::calloc),
            free_memory: Some(libc::free),
            step_finished: None,
            component_environment: environment.as_ptr().cast(),
        })));
        (environment, callbacks)
    }
}

/// One FMU instance (`fmi2Component`); `Drop` frees its FMU states and calls `fmi2FreeInstance`.
///
/// Methods take `&mut self`: FMI 2.0 forbids concurrent calls on one instance. The instance
/// is `Send`, so instances can be stepped in parallel threads.
pub struct Instance<'fmu> {
    fmu: &'fmu Fmu,
    component: raw::Fmi2Component,
    id: u64,
    name: String,
    /// FMU states handed out and not yet freed.
    states: Vec<raw::Fmi2FmuState>,
    /// From `Box::leak`; freed in `Drop` after `fmi2FreeInstance`.
    environment: NonNull<Environment>,
    /// From `Box::leak`; freed in `Drop` after `fmi2FreeInstance`.
    callbacks: NonNull<raw::Fmi2CallbackFunctions>,
    /// Instance name, GUID and resource URI, kept for FMUs that keep the pointers.
    _strings: [CString; 3],
}

// SAFETY: FMI 2.0 lets an instance be called from any thread as long as calls are not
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

/// A saved instance state (`fmi2FMUstate`) from [`Instance::get_fmu_state`].
///
/// Free it with [`Instance::free_fmu_state`]; states not freed are freed with the instance.
#[derive(Debug)]
pub struct FmuState {
    pointer: raw::Fmi2FmuState,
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

/// Booleans converted on the stack up to this many per call (more: on the heap).
const STACK_BOOLEANS: usize = 64;

/// Runs `f` with `n` `fmi2Boolean`s set to `fmi2False`: on the stack for up to
/// [`STACK_BOOLEANS`], so that the usual call does not allocate.
fn with_booleans<R>(n: usize, f: impl FnOnce(&mut [raw::Fmi2Boolean]) -> R) -> R {
    if n <= STACK_BOOLEANS {
        let mut buffer = [raw::FMI2_FALSE; STACK_BOOLEANS];
        f(&mut buffer[..n])
    } else {
        f(&mut vec![raw::FMI2_FALSE; n])
    }
}

/// `Err` naming `function` unless `a` and `b` have the same length.
fn same_length(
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

impl<'fmu> Instance<'fmu> {
    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &'fmu Fmu {
        self.fmu
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU's `fmi2Component`, for raw calls (see [`raw`]).
    pub fn component(&self) -> raw::Fmi2Component {
        self.component
    }

    fn environment(&self) -> &Environment {
        // SAFETY: leaked in `instantiate`, freed only in `drop`; shared access only.
        unsafe { self.environment.as_ref() }
    }

    /// A copy of every message the FMU logged (and not yet taken).
    pub fn messages(&self) -> Vec<LogMessage> {
        self.environment().messages()
    }

    /// Every message the FMU logged, emptying the log.
    pub fn take_messages(&self) -> Vec<LogMessage> {
        self.environment().take()
    }

    /// Sets whether log messages are copied to stderr as they arrive.
    pub fn set_echo(&self, on: bool) {
        self.environment().set_echo(on);
    }

    /// Makes one FMI call with `body` and turns its status into the result.
    ///
    /// The path of a call that returns `fmi2OK`/`fmi2Warning` is two atomic loads (the
    /// FMU's fatal flag, the log's message count) around the C call: no lock, no
    /// allocation. Only a failing call locks the log, for the messages it produced.
    #[inline]
    fn call(
        &mut self,
        function: &'static str,
        body: impl FnOnce(&raw::Functions, raw::Fmi2Component) -> raw::Fmi2Status,
    ) -> Result<Status, FmiError> {
        if self.fmu.is_fatal() {
            return Err(FmiError::not_called(
                function,
                "an earlier call of this FMU returned fmi2Fatal",
            ));
        }
        let mark = self.environment().mark();
        let status = body(&self.fmu.functions, self.component);
        let status = match FmiStatus::from_raw(status) {
            FmiStatus::Ok => return Ok(Status::Ok),
            FmiStatus::Warning => return Ok(Status::Warning),
            FmiStatus::Discard => ErrorStatus::Discard,
            FmiStatus::Error => ErrorStatus::Error,
            FmiStatus::Fatal => {
                self.fmu.fatal.store(true, Ordering::SeqCst);
                ErrorStatus::Fatal
            }
            FmiStatus::Pending => ErrorStatus::Pending,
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

    /// `fmi2SetDebugLogging`: switches logging on or off, for `categories` (all if empty).
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetDebugLogging";
        let owned = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| FmiError::not_called(F, "a category contains a NUL character"))?;
        let pointers: Vec<raw::Fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        self.call(F, |f, c| {
            // SAFETY: `pointers` holds `len` NUL-terminated strings alive for the call.
            unsafe {
                (f.fmi2SetDebugLogging)(
                    c,
                    c_int::from(logging_on),
                    pointers.len(),
                    pointers.as_ptr(),
                )
            }
        })
    }

    /// `fmi2SetupExperiment`: `None` leaves the tolerance or stop time undefined.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Status, FmiError> {
        self.call("fmi2SetupExperiment", |f, c| {
            // SAFETY: plain values.
            unsafe {
                (f.fmi2SetupExperiment)(
                    c,
                    c_int::from(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    start,
                    c_int::from(stop.is_some()),
                    stop.unwrap_or(0.0),
                )
            }
        })
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<Status, FmiError> {
        // SAFETY: the component is live.
        self.call("fmi2EnterInitializationMode", |f, c| unsafe {
            (f.fmi2EnterInitializationMode)(c)
        })
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<Status, FmiError> {
        // SAFETY: the component is live.
        self.call("fmi2ExitInitializationMode", |f, c| unsafe {
            (f.fmi2ExitInitializationMode)(c)
        })
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<Status, FmiError> {
        // SAFETY: the component is live.
        self.call("fmi2Terminate", |f, c| unsafe { (f.fmi2Terminate)(c) })
    }

    /// `fmi2Reset`: back to the state right after instantiation.
    pub fn reset(&mut self) -> Result<Status, FmiError> {
        // SAFETY: the component is live.
        self.call("fmi2Reset", |f, c| unsafe { (f.fmi2Reset)(c) })
    }

    /// `fmi2SetReal`: `values[i]` to variable `vrs[i]`.
    pub fn set_real(&mut self, vrs: &[Vr], values: &[f64]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetReal";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        self.call(F, |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements.
            unsafe { (f.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })
    }

    /// `fmi2GetReal`: variable `vrs[i]` into `values[i]`.
    pub fn get_real(&mut self, vrs: &[Vr], values: &mut [f64]) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetReal";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        self.call(F, |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements; `values` is writable.
            unsafe { (f.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
        })
    }

    /// `fmi2SetInteger` (also for enumerations).
    pub fn set_integer(&mut self, vrs: &[Vr], values: &[i32]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetInteger";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        self.call(F, |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements.
            unsafe { (f.fmi2SetInteger)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })
    }

    /// `fmi2GetInteger` (also for enumerations).
    pub fn get_integer(&mut self, vrs: &[Vr], values: &mut [i32]) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetInteger";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        self.call(F, |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements; `values` is writable.
            unsafe { (f.fmi2GetInteger)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
        })
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[Vr], values: &[bool]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetBoolean";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        with_booleans(values.len(), |ints| {
            for (int, &b) in ints.iter_mut().zip(values) {
                *int = c_int::from(b);
            }
            self.call(F, |f, c| {
                // SAFETY: both arrays hold `vrs.len()` elements.
                unsafe { (f.fmi2SetBoolean)(c, vrs.as_ptr(), vrs.len(), ints.as_ptr()) }
            })
        })
    }

    /// `fmi2GetBoolean`: any non-zero `fmi2Boolean` reads as `true`.
    pub fn get_boolean(&mut self, vrs: &[Vr], values: &mut [bool]) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetBoolean";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        with_booleans(vrs.len(), |ints| {
            let status = self.call(F, |f, c| {
                // SAFETY: both arrays hold `vrs.len()` elements; `ints` is writable.
                unsafe { (f.fmi2GetBoolean)(c, vrs.as_ptr(), vrs.len(), ints.as_mut_ptr()) }
            })?;
            for (value, int) in values.iter_mut().zip(ints.iter()) {
                *value = *int != raw::FMI2_FALSE;
            }
            Ok(status)
        })
    }

    /// `fmi2SetString`.
    pub fn set_string(&mut self, vrs: &[Vr], values: &[&str]) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetString";
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        let owned = values
            .iter()
            .map(|s| CString::new(*s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| FmiError::not_called(F, "a value contains a NUL character"))?;
        let pointers: Vec<raw::Fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        self.call(F, |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements; the strings live for the call.
            unsafe { (f.fmi2SetString)(c, vrs.as_ptr(), vrs.len(), pointers.as_ptr()) }
        })
    }

    /// `fmi2GetString`: the values of `vrs` (a NULL string reads as empty).
    pub fn get_string(&mut self, vrs: &[Vr]) -> Result<Vec<String>, FmiError> {
        let mut pointers: Vec<raw::Fmi2String> = vec![ptr::null(); vrs.len()];
        self.call("fmi2GetString", |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements; `pointers` is writable.
            unsafe { (f.fmi2GetString)(c, vrs.as_ptr(), vrs.len(), pointers.as_mut_ptr()) }
        })?;
        Ok(pointers
            .iter()
            // SAFETY: the FMU returned NULL or NUL-terminated strings valid until its next call.
            .map(|&p| unsafe { logger::text(p) })
            .collect())
    }

    /// `fmi2SetRealInputDerivatives`: the `orders[i]`-th derivative of input `vrs[i]`.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[Vr],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetRealInputDerivatives";
        same_length(F, ("value references", vrs.len()), ("orders", orders.len()))?;
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        self.call(F, |f, c| {
            // SAFETY: all three arrays hold `vrs.len()` elements.
            unsafe {
                (f.fmi2SetRealInputDerivatives)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    values.as_ptr(),
                )
            }
        })
    }

    /// `fmi2GetRealOutputDerivatives`: the `orders[i]`-th derivative of output `vrs[i]`.
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[Vr],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetRealOutputDerivatives";
        same_length(F, ("value references", vrs.len()), ("orders", orders.len()))?;
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        self.call(F, |f, c| {
            // SAFETY: all three arrays hold `vrs.len()` elements; `values` is writable.
            unsafe {
                (f.fmi2GetRealOutputDerivatives)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    values.as_mut_ptr(),
                )
            }
        })
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = J · dv_known` for the given variables.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[Vr],
        knowns: &[Vr],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetDirectionalDerivative";
        same_length(F, ("knowns", knowns.len()), ("seed values", dv_known.len()))?;
        same_length(
            F,
            ("unknowns", unknowns.len()),
            ("results", dv_unknown.len()),
        )?;
        self.call(F, |f, c| {
            // SAFETY: each array holds as many elements as the count passed with it.
            unsafe {
                (f.fmi2GetDirectionalDerivative)(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns.as_ptr(),
                    knowns.len(),
                    dv_known.as_ptr(),
                    dv_unknown.as_mut_ptr(),
                )
            }
        })
    }

    /// Makes one Model Exchange call with `body`, as [`Instance::call`] does.
    fn call_me(
        &mut self,
        function: &'static str,
        body: impl FnOnce(&raw::ModelExchangeFunctions, raw::Fmi2Component) -> raw::Fmi2Status,
    ) -> Result<Status, FmiError> {
        let Some(me) = self.fmu.model_exchange else {
            return Err(FmiError::not_called(
                function,
                "the FMU does not declare <ModelExchange>",
            ));
        };
        self.call(function, |_, c| body(&me, c))
    }

    /// `fmi2EnterEventMode` (Model Exchange).
    pub fn enter_event_mode(&mut self) -> Result<Status, FmiError> {
        // SAFETY: the component is live.
        self.call_me("fmi2EnterEventMode", |f, c| unsafe {
            (f.fmi2EnterEventMode)(c)
        })
    }

    /// `fmi2NewDiscreteStates` (Model Exchange): one step of the event iteration.
    pub fn new_discrete_states(&mut self) -> Result<raw::Fmi2EventInfo, FmiError> {
        let mut info = raw::Fmi2EventInfo::default();
        // SAFETY: `info` is writable.
        self.call_me("fmi2NewDiscreteStates", |f, c| unsafe {
            (f.fmi2NewDiscreteStates)(c, &mut info)
        })?;
        Ok(info)
    }

    /// `fmi2EnterContinuousTimeMode` (Model Exchange).
    pub fn enter_continuous_time_mode(&mut self) -> Result<Status, FmiError> {
        // SAFETY: the component is live.
        self.call_me("fmi2EnterContinuousTimeMode", |f, c| unsafe {
            (f.fmi2EnterContinuousTimeMode)(c)
        })
    }

    /// `fmi2CompletedIntegratorStep` (Model Exchange): (enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), FmiError> {
        let (mut event, mut terminate) = (raw::FMI2_FALSE, raw::FMI2_FALSE);
        // SAFETY: both outputs are writable.
        self.call_me("fmi2CompletedIntegratorStep", |f, c| unsafe {
            (f.fmi2CompletedIntegratorStep)(c, raw::FMI2_TRUE, &mut event, &mut terminate)
        })?;
        Ok((event != raw::FMI2_FALSE, terminate != raw::FMI2_FALSE))
    }

    /// `fmi2SetTime` (Model Exchange).
    pub fn set_time(&mut self, time: f64) -> Result<Status, FmiError> {
        // SAFETY: plain values.
        self.call_me("fmi2SetTime", |f, c| unsafe { (f.fmi2SetTime)(c, time) })
    }

    /// `fmi2SetContinuousStates` (Model Exchange).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<Status, FmiError> {
        // SAFETY: `x` holds `x.len()` elements.
        self.call_me("fmi2SetContinuousStates", |f, c| unsafe {
            (f.fmi2SetContinuousStates)(c, x.as_ptr(), x.len())
        })
    }

    /// `fmi2GetContinuousStates` (Model Exchange), into `x`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<Status, FmiError> {
        // SAFETY: `x` holds `x.len()` writable elements.
        self.call_me("fmi2GetContinuousStates", |f, c| unsafe {
            (f.fmi2GetContinuousStates)(c, x.as_mut_ptr(), x.len())
        })
    }

    /// `fmi2GetDerivatives` (Model Exchange), into `dx`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<Status, FmiError> {
        // SAFETY: `dx` holds `dx.len()` writable elements.
        self.call_me("fmi2GetDerivatives", |f, c| unsafe {
            (f.fmi2GetDerivatives)(c, dx.as_mut_ptr(), dx.len())
        })
    }

    /// `fmi2GetEventIndicators` (Model Exchange), into `z`.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<Status, FmiError> {
        // SAFETY: `z` holds `z.len()` writable elements.
        self.call_me("fmi2GetEventIndicators", |f, c| unsafe {
            (f.fmi2GetEventIndicators)(c, z.as_mut_ptr(), z.len())
        })
    }

    /// `fmi2GetNominalsOfContinuousStates` (Model Exchange), into `nominals`.
    pub fn get_nominals_of_continuous_states(
        &mut self,
        nominals: &mut [f64],
    ) -> Result<Status, FmiError> {
        // SAFETY: `nominals` holds `nominals.len()` writable elements.
        self.call_me("fmi2GetNominalsOfContinuousStates", |f, c| unsafe {
            (f.fmi2GetNominalsOfContinuousStates)(c, nominals.as_mut_ptr(), nominals.len())
        })
    }

    /// `fmi2DoStep` from communication point `t` with step `h`.
    ///
    /// `noSetFMUStatePriorToCurrentPoint` is `fmi2False`: a saved earlier state may still be set.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, FmiError> {
        // SAFETY: plain values.
        self.call("fmi2DoStep", |f, c| unsafe {
            (f.fmi2DoStep)(c, t, h, raw::FMI2_FALSE)
        })
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: the end of the last successful step.
    pub fn get_real_status_last_successful_time(&mut self) -> Result<f64, FmiError> {
        let mut time = f64::NAN;
        self.call("fmi2GetRealStatus", |f, c| {
            // SAFETY: `time` is a writable fmi2Real.
            unsafe { (f.fmi2GetRealStatus)(c, raw::FMI2_LAST_SUCCESSFUL_TIME, &mut time) }
        })?;
        Ok(time)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: whether the FMU wants the simulation to end.
    pub fn get_boolean_status_terminated(&mut self) -> Result<bool, FmiError> {
        let mut terminated = raw::FMI2_FALSE;
        self.call("fmi2GetBooleanStatus", |f, c| {
            // SAFETY: `terminated` is a writable fmi2Boolean.
            unsafe { (f.fmi2GetBooleanStatus)(c, raw::FMI2_TERMINATED, &mut terminated) }
        })?;
        Ok(terminated != raw::FMI2_FALSE)
    }

    /// `fmi2GetFMUstate`: saves the instance's state in a new FMU state.
    pub fn get_fmu_state(&mut self) -> Result<FmuState, FmiError> {
        let mut pointer: raw::Fmi2FmuState = ptr::null_mut();
        self.call("fmi2GetFMUstate", |f, c| {
            // SAFETY: `pointer` is a writable fmi2FMUstate set to NULL: allocate a new one.
            unsafe { (f.fmi2GetFMUstate)(c, &mut pointer) }
        })?;
        Ok(self.track(pointer))
    }

    /// Records a state the FMU allocated for this instance.
    fn track(&mut self, pointer: raw::Fmi2FmuState) -> FmuState {
        self.states.push(pointer);
        FmuState {
            pointer,
            instance: self.id,
        }
    }

    /// `Err` unless `state` is a live state of this instance.
    fn check_state(&self, function: &'static str, state: &FmuState) -> Result<(), FmiError> {
        if state.instance == self.id && self.states.contains(&state.pointer) {
            Ok(())
        } else {
            Err(FmiError::not_called(
                function,
                format!("the FMU state is not one of instance \"{}\"", self.name),
            ))
        }
    }

    /// `fmi2SetFMUstate`: restores a state saved by this instance.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetFMUstate";
        self.check_state(F, state)?;
        // SAFETY: a live state of this instance.
        self.call(F, |f, c| unsafe { (f.fmi2SetFMUstate)(c, state.pointer) })
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<Status, FmiError> {
        const F: &str = "fmi2FreeFMUstate";
        self.check_state(F, &state)?;
        // Forgotten whatever the outcome: a failed free must not be retried in `drop`.
        self.states.retain(|&p| p != state.pointer);
        let mut pointer = state.pointer;
        // SAFETY: a live state of this instance, not used again.
        self.call(F, |f, c| unsafe { (f.fmi2FreeFMUstate)(c, &mut pointer) })
    }

    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`: the state as bytes.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>, FmiError> {
        const F: &str = "fmi2SerializedFMUstateSize";
        self.check_state(F, state)?;
        let mut size = 0usize;
        self.call(F, |f, c| {
            // SAFETY: a live state of this instance; `size` is writable.
            unsafe { (f.fmi2SerializedFMUstateSize)(c, state.pointer, &mut size) }
        })?;
        let mut bytes = vec![0u8; size];
        self.call("fmi2SerializeFMUstate", |f, c| {
            // SAFETY: `bytes` holds `size` writable bytes (fmi2Byte is a C char).
            unsafe { (f.fmi2SerializeFMUstate)(c, state.pointer, bytes.as_mut_ptr().cast(), size) }
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate`: a new FMU state from bytes of [`serialize_fmu_state`](Self::serialize_fmu_state).
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, FmiError> {
        let mut pointer: raw::Fmi2FmuState = ptr::null_mut();
        self.call("fmi2DeSerializeFMUstate", |f, c| {
            // SAFETY: `bytes` holds `len` readable bytes; `pointer` is NULL: allocate a new state.
            unsafe {
                (f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr().cast(), bytes.len(), &mut pointer)
            }
        })?;
        Ok(self.track(pointer))
    }
}

impl Drop for Instance<'_> {
    /// Frees the outstanding FMU states and the instance, then the callbacks and the log.
    ///
    /// After an `fmi2Fatal` nothing is called (FMI 2.0 §2.1.3) and the callbacks and the
    /// log are leaked, as the FMU may still refer to them.
    fn drop(&mut self) {
        if !self.fmu.is_fatal() {
            let functions = self.fmu.functions;
            for mut state in std::mem::take(&mut self.states) {
                // SAFETY: a state of this live instance, freed once.
                unsafe { (functions.fmi2FreeFMUstate)(self.component, &mut state) };
            }
            // SAFETY: the live instance, freed once; nothing refers to it afterwards.
            unsafe { (functions.fmi2FreeInstance)(self.component) };
            // SAFETY: leaked in `instantiate`; the instance that used them is gone.
            unsafe {
                drop(Box::from_raw(self.callbacks.as_ptr()));
                drop(Box::from_raw(self.environment.as_ptr()));
            }
        }
        self.fmu.live_instances.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The model description's entry in an FMU.
const DESCRIPTION: &str = "modelDescription.xml";

/// The most bytes of a `modelDescription.xml`, read whole: 256 MiB (the largest FMUs'
/// descriptions, of tens of thousands of variables, have some tens of MB).
pub const DESCRIPTION_LIMIT: Limit =
    Limit::new("a model description (modelDescription.xml)", 256 << 20);

/// The file `entry` of the FMU unzipped in (or being) `directory` (canonical), resolved;
/// `None` if it is absent or a directory (a FIFO or a device is returned, for its reader
/// to refuse by name). `Err` if it resolves outside `directory`: an unzipped FMU may hold
/// symlinks (a `.fmu` may not: `unzip` refuses them).
fn inside(fmu: &Path, directory: &Path, entry: &str) -> Result<Option<PathBuf>, ImportError> {
    let joined = directory.join(entry);
    if std::fs::symlink_metadata(&joined).is_err() {
        return Ok(None);
    }
    let refuse = |reason: String| ImportError::BadEntry {
        path: fmu.to_path_buf(),
        entry: entry.to_owned(),
        reason,
    };
    let resolved = std::fs::canonicalize(&joined)
        .map_err(|e| refuse(format!("cannot resolve (a dangling symbolic link?): {e}")))?;
    if !resolved.starts_with(directory) {
        return Err(refuse(format!(
            "is a symbolic link to {}, outside the FMU; the importer reads nothing outside it",
            resolved.display()
        )));
    }
    Ok((!resolved.is_dir()).then_some(resolved))
}

/// The bytes of `xml`, the model description of the FMU at `fmu`: a regular file of at
/// most [`DESCRIPTION_LIMIT`] (an unzipped FMU's may be a FIFO, a device or a sparse file
/// of gigabytes); the error names the FMU and the entry.
fn description_bytes(fmu: &Path, xml: &Path) -> Result<Vec<u8>, ImportError> {
    harness_base::input_file::read(xml, DESCRIPTION_LIMIT).map_err(|error| ImportError::BadEntry {
        path: fmu.to_path_buf(),
        entry: DESCRIPTION.to_owned(),
        reason: error.reason,
    })
}

/// Parses `xml`, the model description of the FMU at `fmu`, and checks it: fmiVersion 2.0
/// and the rules of [`ModelDescription::validate`].
fn read_description(fmu: &Path, xml: &Path) -> Result<ModelDescription, ImportError> {
    let version_error = |version| ImportError::UnsupportedFmiVersion {
        path: fmu.to_path_buf(),
        version,
    };
    let bytes = description_bytes(fmu, xml)?;
    match ModelDescription::from_bytes(&bytes) {
        Ok(description) if description.fmi_version.trim() == "2.0" => {
            description
                .validate()
                .map_err(|problems| ImportError::InvalidDescription {
                    path: fmu.to_path_buf(),
                    problems,
                })?;
            Ok(description)
        }
        Ok(description) => Err(version_error(description.fmi_version)),
        Err(error) => match sniff_fmi_version(&bytes) {
            Some(version) if version.trim() != "2.0" => Err(version_error(version)),
            _ => Err(ImportError::ModelDescription {
                message: format!("{}: {DESCRIPTION}: {error}", fmu.display()),
            }),
        },
    }
}

/// The first `fmiVersion="…"` attribute value in the document, if any (for error messages).
fn sniff_fmi_version(bytes: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(bytes);
    let start = text.find("fmiVersion")? + "fmiVersion".len();
    let rest = text[start..].trim_start().strip_prefix('=')?.trim_start();
    let quote = rest.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = &rest[1..];
    let end = value.find(quote)?;
    Some(value[..end].to_owned())
}

/// The `modelIdentifier` of `description`'s `<CoSimulation>`, else of its
/// `<ModelExchange>` (the FMU at `fmu`), which must be a C identifier.
fn model_identifier(fmu: &Path, description: &ModelDescription) -> Result<String, ImportError> {
    let model_identifier = match (&description.co_simulation, &description.model_exchange) {
        (Some(cs), _) => cs.model_identifier.clone(),
        (None, Some(me)) => me.model_identifier.clone(),
        (None, None) => {
            return Err(ImportError::NoCoSimulation {
                path: fmu.to_path_buf(),
            })
        }
    };
    if !is_c_identifier(&model_identifier) {
        return Err(ImportError::ModelDescription {
            message: format!(
                "{}: {DESCRIPTION}: modelIdentifier \"{model_identifier}\" is not a C identifier",
                fmu.display()
            ),
        });
    }
    Ok(model_identifier)
}

/// The FMI functions of `library` (the entry `binary.1` of the FMU at `binary.0`): the
/// Co-Simulation ones, and the Model Exchange ones if `description` declares it; checks
/// what `fmi2GetVersion` and `fmi2GetTypesPlatform` return.
fn load_functions(
    binary: (&Path, &str),
    library: &libloading::Library,
    description: &ModelDescription,
) -> Result<(raw::Functions, Option<raw::ModelExchangeFunctions>), ImportError> {
    let missing = |symbols| ImportError::MissingSymbols {
        path: binary.0.to_path_buf(),
        entry: binary.1.to_owned(),
        symbols,
    };
    // SAFETY: an FMI 2.0 binary exports its fmi2 functions with the standard's
    // signatures, which `raw::Functions` declares.
    let functions = unsafe { raw::Functions::load(library) }.map_err(missing)?;
    let model_exchange = match &description.model_exchange {
        None => None,
        // SAFETY: as above, for the Model Exchange functions.
        Some(_) => Some(unsafe { raw::ModelExchangeFunctions::load(library) }.map_err(missing)?),
    };
    check_string(binary, "fmi2GetVersion", functions.fmi2GetVersion)?;
    check_string(
        binary,
        "fmi2GetTypesPlatform",
        functions.fmi2GetTypesPlatform,
    )?;
    Ok((functions, model_exchange))
}

/// Each variable's position in the document, by name; of two of one name (which
/// `validate` refuses) the first, as [`ModelDescription::variable`] finds it.
fn by_name(description: &ModelDescription) -> HashMap<String, usize> {
    let mut index = HashMap::with_capacity(description.variables().len());
    for (i, v) in description.variables().iter().enumerate() {
        index.entry(v.name.clone()).or_insert(i);
    }
    index
}

/// Whether `name` is a C identifier (so it is also a safe file name).
fn is_c_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The names in `directory`, sorted; empty if it cannot be read.
fn list_dir(directory: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(directory)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Loads the binary at `path` (the `entry` of the FMU at `fmu`), resolving its own
/// dependencies now (`RTLD_NOW`).
fn load_library(fmu: &Path, entry: &str, path: &Path) -> Result<libloading::Library, ImportError> {
    let error = |e: libloading::Error| ImportError::LoadLibrary {
        path: fmu.to_path_buf(),
        entry: entry.to_owned(),
        // The loader names the file it loaded, which may be a deleted temporary one.
        message: e.to_string().replace(&path.display().to_string(), entry),
    };
    #[cfg(unix)]
    {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        // SAFETY: loading runs the FMU binary's initialisers; an FMU is trusted code, as it
        // must be for any of its functions to be called.
        unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) }
            .map(libloading::Library::from)
            .map_err(error)
    }
    #[cfg(not(unix))]
    {
        // SAFETY: as above.
        unsafe { libloading::Library::new(path) }.map_err(error)
    }
}

/// `Err` unless `function()` of `binary` (the FMU and the entry) returns the string FMI 2.0
/// requires ([`error::expected_return`]).
fn check_string(
    binary: (&Path, &str),
    function: &'static str,
    f: unsafe extern "C" fn() -> *const std::ffi::c_char,
) -> Result<(), ImportError> {
    let expected = error::expected_return(function);
    // SAFETY: an FMI 2.0 function without arguments returning a static C string or NULL.
    let found = unsafe {
        let p = f();
        (!p.is_null()).then(|| logger::text(p))
    };
    if found.as_deref() == Some(expected) {
        Ok(())
    } else {
        Err(ImportError::WrongVersion {
            path: binary.0.to_path_buf(),
            entry: binary.1.to_owned(),
            function,
            found,
        })
    }
}

/// A `file:///…` URI of the absolute `path`, every byte but unreserved ones and `/` %-encoded.
fn file_uri(path: &Path) -> String {
    #[cfg(unix)]
    let bytes = {
        use std::os::unix::ffi::OsStrExt;
        path.as_os_str().as_bytes().to_vec()
    };
    #[cfg(not(unix))]
    let bytes = path.to_string_lossy().replace('\\', "/").into_bytes();
    let mut uri = String::from("file://");
    if bytes.first() != Some(&b'/') {
        uri.push('/');
    }
    for &b in &bytes {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/') {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thread_safety() {
        fn send_sync<T: Send + Sync>() {}
        fn send<T: Send>() {}
        send_sync::<Fmu>();
        send::<Instance<'static>>();
        send::<FmuState>();
    }

    #[test]
    fn uri_is_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/my fmu/résources")),
            "file:///tmp/my%20fmu/r%C3%A9sources"
        );
    }

    #[test]
    fn close_names_rank_by_distance() {
        let names = [
            "mtu.displacement",
            "muscle.b",
            "tendon.force",
            "tendon.forceIn",
        ];
        assert_eq!(
            close_names("mtu.displacment", names.into_iter()),
            vec!["mtu.displacement"]
        );
        assert_eq!(
            close_names("tendon.forcein", names.into_iter()),
            vec!["tendon.forceIn", "tendon.force"]
        );
        assert!(close_names("zzz", names.into_iter()).is_empty());
    }

    #[test]
    fn sniffs_the_version() {
        let xml = br#"<?xml version="1.0"?><fmiModelDescription fmiVersion = '1.0' x="y">"#;
        assert_eq!(sniff_fmi_version(xml).as_deref(), Some("1.0"));
        assert_eq!(sniff_fmi_version(b"<a/>"), None);
    }

    #[test]
    fn c_identifiers() {
        assert!(is_c_identifier("Achilles_2"));
        assert!(!is_c_identifier("../evil"));
        assert!(!is_c_identifier("2x"));
        assert!(!is_c_identifier(""));
    }
}
