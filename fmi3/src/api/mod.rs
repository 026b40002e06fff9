//! The FMI 3.0 API for any [`Model`], as safe-as-possible Rust: each function
//! checks its pointers, goes through [`call`] for the state machine and
//! status, and leaves the physics to the model.
//!
//! - this module: creation, logging, initialization, termination, reset, and
//!   the functions this FMU does not provide ([`not_provided`]: clocks,
//!   intervals, directional and adjoint derivatives, output derivatives);
//! - [`fmu_state`]: `fmi3GetFMUState` and its relatives;
//! - [`values`]\: `fmi3Get*`/`fmi3Set*`;
//! - [`model_exchange`] and [`co_simulation`]: the functions of each interface.

pub mod co_simulation;
pub mod fmu_state;
pub mod model_exchange;
pub mod values;

use crate::instance::{call, call_named, Instance, INSTANCES};
use crate::sink::master_logger;
use crate::state::{Function, Interface, State};
use crate::types::*;
use fmu_core::args::{set_categories, text};
use fmu_core::logger::{Category, Logger};
use fmu_core::{Failure, Model};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr;

pub const VERSION: &std::ffi::CStr = c"3.0";

/// Why `fmi3GetOutputDerivatives` answers fmi3Error (the description says
/// `maxOutputDerivativeOrder = 0`): a model computes its outputs at the
/// communication points only, and none has a time derivative the layer could give.
pub const NO_OUTPUT_DERIVATIVES: &str =
    "maxOutputDerivativeOrder = 0: no output of this FMU has time derivatives";

/// What the master passes to every `fmi3Instantiate*`.
pub struct Instantiation {
    pub instance_name: Fmi3String,
    pub instantiation_token: Fmi3String,
    pub resource_path: Fmi3String,
    pub logging_on: Fmi3Boolean,
    pub instance_environment: Fmi3InstanceEnvironment,
    pub log_message: Fmi3LogMessageCallback,
}

/// `fmi3InstantiateModelExchange`; `token` is this binary's instantiation token.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated.
pub unsafe fn instantiate_model_exchange<M: Model>(
    token: &str,
    args: Instantiation,
) -> Fmi3Instance {
    // SAFETY: forwarded contract.
    unsafe { instantiate::<M>(token, Interface::ModelExchange, args, None) }
}

/// `fmi3InstantiateCoSimulation`: without Event Mode and early return (the
/// description says hasEventMode = false, canReturnEarlyAfterIntermediateUpdate
/// absent); an intermediate-update callback is accepted and never called.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated.
pub unsafe fn instantiate_co_simulation<M: Model>(
    token: &str,
    args: Instantiation,
    event_mode_used: Fmi3Boolean,
) -> Fmi3Instance {
    let refusal = event_mode_used
        .then_some("eventModeUsed = true, but this FMU has no Event Mode in Co-Simulation (hasEventMode = false)");
    // SAFETY: forwarded contract.
    unsafe { instantiate::<M>(token, Interface::CoSimulation, args, refusal) }
}

/// `fmi3InstantiateScheduledExecution`: not provided; logged, NULL.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated.
pub unsafe fn instantiate_scheduled_execution<M: Model>(args: Instantiation) -> Fmi3Instance {
    let logger = master_logger(args.log_message, args.instance_environment, true);
    logger.log(
        Category::Error,
        "fmi3InstantiateScheduledExecution: this FMU does not implement Scheduled Execution",
    );
    ptr::null_mut()
}

/// The common part of the `fmi3Instantiate*`: checks the arguments, makes the
/// model and registers the instance; NULL, logged, if any is wrong.
unsafe fn instantiate<M: Model>(
    token: &str,
    interface: Interface,
    args: Instantiation,
    refusal: Option<&str>,
) -> Fmi3Instance {
    let function = match interface {
        Interface::ModelExchange => "fmi3InstantiateModelExchange",
        Interface::CoSimulation => "fmi3InstantiateCoSimulation",
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let logger = master_logger(args.log_message, args.instance_environment, args.logging_on);
        let error = |message: &str| {
            logger.log(Category::Error, &format!("{function}: {message}"));
            ptr::null_mut()
        };
        // SAFETY: per the contract of the string arguments.
        let (name, given, path) = unsafe {
            (
                text(args.instance_name),
                text(args.instantiation_token),
                text(args.resource_path),
            )
        };
        if name.is_none() {
            return error("instanceName is NULL");
        }
        if let Err(message) =
            offered::<M>(interface).and_then(|()| check_token(token, given.as_deref()))
        {
            return error(&message);
        }
        if let Some(message) = refusal {
            return error(message);
        }
        let resources = path
            .as_deref()
            .and_then(|p| resource_folder(p, &logger, function));
        let model = match M::instantiate(resources.as_deref()) {
            Ok(model) => model,
            Err(message) => return error(&message),
        };
        let c = Box::into_raw(Box::new(Instance::<M>::new(
            logger, interface, token, resources, model,
        )));
        // Only now, fully built, may calls reach it.
        INSTANCES.insert(c as usize);
        c as Fmi3Instance
    }));
    result.unwrap_or(ptr::null_mut())
}

/// That the table declares `interface`.
fn offered<M: Model>(interface: Interface) -> Result<(), String> {
    let d = M::DESCRIPTION;
    let yes = match interface {
        Interface::ModelExchange => d.model_exchange.is_some(),
        Interface::CoSimulation => d.co_simulation.is_some(),
    };
    if yes {
        Ok(())
    } else {
        Err(format!("this FMU does not implement {}", interface.name()))
    }
}

/// That the master's instantiation token is this binary's: else
/// modelDescription.xml and the binary come from different builds.
fn check_token(token: &str, given: Option<&str>) -> Result<(), String> {
    match given {
        Some(g) if g == token => Ok(()),
        other => Err(format!(
            "instantiationToken {} does not match this binary's {token}: modelDescription.xml and the binary come from different builds",
            other.unwrap_or("NULL")
        )),
    }
}

/// The folder `resourcePath` names (FMI 3.0: a path, not a URI), or `None`
/// after a warning when it is no folder.
fn resource_folder(path: &str, logger: &Logger, function: &str) -> Option<PathBuf> {
    let folder = PathBuf::from(path);
    if folder.is_dir() {
        return Some(folder);
    }
    logger.log(
        Category::Warning,
        &format!("{function}: resourcePath {path:?} is not a folder; continuing without resources"),
    );
    None
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `c` must be NULL or an instance of this library not yet freed.
pub unsafe fn free_instance<M: Model>(c: Fmi3Instance) {
    // SAFETY: forwarded contract.
    let status = unsafe { call::<M>(c, Function::FreeInstance, |_, _| Ok(())) };
    // Out of the registry first: from here on every call with c is refused.
    if status <= Fmi3Status::Warning && INSTANCES.remove(c as usize) {
        // SAFETY: `call` found c live and this caller removed it: ours to drop.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// `categories` must be NULL or hold `n` string pointers.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SetDebugLogging, |_, cx| {
            Ok(set_categories(cx.logger(), logging_on, n, categories)?)
        })
    }
}

/// `fmi3EnterInitializationMode`: FMI 3.0 gives the experiment here (2.0's
/// `fmi2SetupExperiment`). The tolerance is not used: the model's own
/// integration is fixed-step per communication step (docs/fmi3.md).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Fmi3Instance,
    start_time: Fmi3Float64,
    stop_time_defined: Fmi3Boolean,
    stop_time: Fmi3Float64,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::EnterInitializationMode, |core, _| {
            if !start_time.is_finite() {
                return Err(Failure::Error(format!(
                    "startTime = {start_time} is not finite"
                )));
            }
            let stop = stop_time_defined.then_some(stop_time);
            if let Some(stop) = stop.filter(|s| !(s.is_finite() && *s >= start_time)) {
                return Err(Failure::Error(format!(
                    "stopTime = {stop} must be finite and not before startTime = {start_time}"
                )));
            }
            core.time = start_time;
            core.stop_time = stop;
            core.model.set_time(start_time);
            core.state = State::InitializationMode;
            Ok(())
        })
    }
}

/// `fmi3ExitInitializationMode`: to Step Mode (Co-Simulation) or Event Mode
/// (Model Exchange).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::ExitInitializationMode, |core, cx| {
            core.model.exit_initialization_mode(cx)?;
            core.state = State::after_initialization(core.interface);
            Ok(())
        })
    }
}

/// `fmi3EnterEventMode` (Model Exchange; Co-Simulation's needs eventModeUsed).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_event_mode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::EnterEventMode, |core, _| {
            core.state = State::EventMode;
            Ok(())
        })
    }
}

/// `fmi3Terminate`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn terminate<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::Terminate, |core, _| {
            core.state = State::Terminated;
            Ok(())
        })
    }
}

/// `fmi3Reset`: back to Instantiated with every variable at its start value.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn reset<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::Reset, |core, _| {
            core.model = M::instantiate(core.resources.as_deref())?;
            core.inputs = Instance::<M>::input_tracks(core.interface);
            core.time = 0.0;
            core.stop_time = None;
            core.state = State::Instantiated;
            Ok(())
        })
    }
}

/// A function this FMU does not provide (`name`, whose mask is `function`'s):
/// fmi3Error, logged with `reason`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn not_provided<M: Model>(
    c: Fmi3Instance,
    function: Function,
    name: &'static str,
    reason: &'static str,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_named::<M>(c, function, name, |_, _| {
            Err(Failure::Error(format!(
                "not provided by this FMU ({reason})"
            )))
        })
    }
}
