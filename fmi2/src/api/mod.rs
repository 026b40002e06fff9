//! The FMI 2.0 API for any [`Model`], as safe-as-possible Rust. The exports
//! template (`exports.rs`) binds these to the C symbols; each function here
//! checks its pointers, goes through [`call`] for the state machine and status,
//! and leaves the physics to the model.
//!
//! - this module: creation, logging, initialization, termination, reset;
//! - [`values`]\: `fmi2Get*`/`fmi2Set*`;
//! - [`fmu_state`]: `fmi2GetFMUstate` and its relatives;
//! - [`model_exchange`] and [`co_simulation`]: the functions of each interface.

pub mod co_simulation;
pub mod fmu_state;
pub mod model_exchange;
pub mod values;

use super::instance::{call, Instance, INSTANCES};
use super::logger::{Category, Logger};
use super::model::{Failure, Model};
use super::resources::path_from_uri;
use super::sink::master_logger;
use super::state::{Function, Interface, State};
use super::types::*;
use fmu_core::args::{set_categories, text};
use std::ffi::{c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr;

pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";

/// The C names of the 44 functions an FMU of this layer exports (`exports.rs`):
/// the three that take no instance, then every [`Function`] of the state machine;
/// `fmu/src/main.rs`'s tests hold them to the standard's `fmi2Functions.h`.
pub fn exported_functions() -> impl Iterator<Item = &'static str> {
    ["fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"]
        .into_iter()
        .chain(Function::ALL.iter().map(|f| f.name()))
}

// ---- creation and destruction --------------------------------------------

/// `fmi2Instantiate`.
///
/// # Safety
/// String arguments must be NULL or NUL-terminated; `functions` NULL or valid.
pub unsafe fn instantiate<M: Model>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    if functions.is_null() {
        return ptr::null_mut();
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: checked non-NULL; the master owns the struct.
        let functions = unsafe { &*functions };
        // SAFETY: per the contract of the string arguments.
        let (name, guid, location) =
            unsafe { (text(instance_name), text(guid), text(resource_location)) };
        let logger = master_logger(
            functions.logger,
            functions.component_environment,
            name.as_deref().unwrap_or("(unnamed)"),
            logging_on != FMI2_FALSE,
        );
        let error = |message: String| {
            logger.log(Category::Error, &format!("fmi2Instantiate: {message}"));
            ptr::null_mut()
        };
        if name.is_none() {
            return error("instanceName is NULL".into());
        }
        let interface = match offered_interface::<M>(fmu_type)
            .and_then(|interface| check_guid::<M>(guid.as_deref()).map(|()| interface))
        {
            Ok(interface) => interface,
            Err(message) => return error(message),
        };
        let resources = location
            .as_deref()
            .and_then(|location| resource_folder(location, &logger));
        if logger.wants(Category::Calls) {
            logger.log(
                Category::Calls,
                &format!(
                    "fmi2Instantiate(instanceName=\"{}\", {}, resources={:?})",
                    name.as_deref().unwrap_or(""),
                    interface.name(),
                    resources
                ),
            );
        }
        let model = match M::instantiate(resources.as_deref()) {
            Ok(model) => model,
            Err(message) => return error(message),
        };
        let instance = Instance::<M>::new(logger, interface, resources, model);
        let c = Box::into_raw(Box::new(instance));
        // Only now, fully built, may calls reach it.
        INSTANCES.insert(c as usize);
        c as Fmi2Component
    }));
    result.unwrap_or(ptr::null_mut())
}

/// The interface `fmuType` asks for, if this FMU implements it.
fn offered_interface<M: Model>(fmu_type: c_int) -> Result<Interface, String> {
    let description = M::DESCRIPTION;
    let offered = |i: Interface| match i {
        Interface::ModelExchange => description.model_exchange.is_some(),
        Interface::CoSimulation => description.co_simulation.is_some(),
    };
    match Interface::from_fmi2_type(fmu_type) {
        Some(i) if offered(i) => Ok(i),
        Some(i) => Err(format!(
            "fmuType = {fmu_type}: this FMU does not implement {}",
            i.name()
        )),
        None => Err(format!(
            "fmuType = {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
        )),
    }
}

/// That `guid` is this binary's: else modelDescription.xml and the binary come
/// from different builds.
fn check_guid<M: Model>(guid: Option<&str>) -> Result<(), String> {
    match guid {
        Some(g) if g == M::GUID => Ok(()),
        other => Err(format!(
            "GUID {} does not match this binary's {}: modelDescription.xml and the binary come from different builds",
            other.unwrap_or("NULL"),
            M::GUID
        )),
    }
}

/// The folder of `fmuResourceLocation`, or `None` after a warning when it is none.
fn resource_folder(location: &str, logger: &Logger) -> Option<PathBuf> {
    match path_from_uri(location) {
        Ok(path) => Some(path),
        Err(message) => {
            logger.log(
                Category::Warning,
                &format!(
                    "fmi2Instantiate: fmuResourceLocation {message}; continuing without resources"
                ),
            );
            None
        }
    }
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` must be NULL or an instance of this library not yet freed.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    // SAFETY: forwarded contract.
    let status = unsafe {
        call::<M>(c, Function::FreeInstance, |core, _| {
            core.snapshots.clear();
            Ok(())
        })
    };
    // Out of the registry first: from here on every call with c is refused.
    if status <= Fmi2Status::Warning && INSTANCES.remove(c as usize) {
        // SAFETY: `call` found c live, and of the callers that may have raced
        // to free it this one removed it: the box is ours to drop.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    }
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `categories` must be NULL or hold `n` string pointers.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SetDebugLogging, |_, cx| {
            let on = logging_on != FMI2_FALSE;
            Ok(set_categories(cx.logger(), on, n, categories)?)
        })
    }
}

// ---- initialization, termination, reset ------------------------------------

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SetupExperiment, |core, _| {
            if !start_time.is_finite() {
                return Err(Failure::Error(format!(
                    "startTime = {start_time} is not finite"
                )));
            }
            let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
            if let Some(stop) = stop.filter(|s| !(s.is_finite() && *s >= start_time)) {
                return Err(Failure::Error(format!(
                    "stopTime = {stop} must be finite and not before startTime = {start_time}"
                )));
            }
            core.time = start_time;
            core.last_successful_time = start_time;
            core.stop_time = stop;
            core.model.set_time(start_time);
            Ok(())
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::EnterInitializationMode, |core, _| {
            core.state = State::InitializationMode;
            Ok(())
        })
    }
}

/// `fmi2ExitInitializationMode`: to StepComplete (Co-Simulation) or Event
/// Mode (Model Exchange).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::ExitInitializationMode, |core, cx| {
            core.model.exit_initialization_mode(cx)?;
            core.state = State::after_initialization(core.interface);
            Ok(())
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn terminate<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::Terminate, |core, _| {
            core.state = State::Terminated;
            Ok(())
        })
    }
}

/// `fmi2Reset`: back to Instantiated with every variable at its start value.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn reset<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::Reset, |core, _| {
            core.model = M::instantiate(core.resources.as_deref())?;
            core.inputs = Instance::<M>::input_tracks(core.interface);
            core.time = 0.0;
            core.last_successful_time = 0.0;
            core.stop_time = None;
            core.state = State::Instantiated;
            Ok(())
        })
    }
}

/// `fmi2GetDirectionalDerivative`: not provided (providesDirectionalDerivative = false).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn get_directional_derivative<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetDirectionalDerivative, |_, _| {
            Err(Failure::Error(
                "not provided by this FMU (providesDirectionalDerivative = false)".into(),
            ))
        })
    }
}
