//! The FMI 2.0 Co-Simulation API for any [`Model`], as safe-as-possible Rust.
//! `exports.rs` binds these to the C symbols; each function here checks its
//! pointers, goes through [`call`] for the state machine and status, and
//! leaves the physics to the model.

use super::instance::{call, Core, Instance, Snapshot};
use super::logger::{Category, Logger};
use super::model::{Failure, Model};
use super::resources::path_from_uri;
use super::state::{Function, State};
use super::types::*;
use crate::variables::{Causality, Kind, Variability, Variable};
use std::ffi::{c_char, c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// More values than any sane master asks for in one call; a larger count is
/// taken for a corrupted argument rather than read past the arrays' end.
const MAX_VALUES_PER_CALL: usize = 1 << 20;

pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";

/// A C string argument, or `None` for NULL.
///
/// # Safety
/// `p` must be NULL or point to a NUL-terminated string.
unsafe fn text<'a>(p: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    if p.is_null() {
        None
    } else {
        // SAFETY: per the contract.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy())
    }
}

/// The arrays `(vr[0..n], value[0..n])` of a get/set call.
///
/// # Safety
/// Non-NULL pointers must point to at least `n` elements.
#[inline(always)]
unsafe fn arrays<'a, T>(
    vr: *const Fmi2ValueReference,
    n: usize,
    values: *mut T,
) -> Result<(&'a [Fmi2ValueReference], &'a mut [T]), String> {
    if n == 0 {
        return Ok((&[], &mut []));
    }
    if n > MAX_VALUES_PER_CALL {
        return Err(format!(
            "nvr = {n} is implausibly large (corrupted argument?)"
        ));
    }
    if vr.is_null() {
        return Err("vr[] is NULL".into());
    }
    if values.is_null() {
        return Err("value[] is NULL".into());
    }
    // SAFETY: non-NULL, and the caller guarantees n elements.
    Ok(unsafe {
        (
            std::slice::from_raw_parts(vr, n),
            std::slice::from_raw_parts_mut(values, n),
        )
    })
}

/// The type of value an access function handles.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Access {
    Real,
    Integer,
}

impl Access {
    fn matches(self, kind: &Kind) -> bool {
        match self {
            Access::Real => matches!(kind, Kind::Real { .. }),
            Access::Integer => matches!(kind, Kind::Integer { .. } | Kind::Enumeration { .. }),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Access::Real => "Real",
            Access::Integer => "Integer or Enumeration",
        }
    }
}

// The checks below run for every value of every get/set call: each is a few
// comparisons inline, answering yes or no (nothing to pass back through
// memory), and the message of a refusal is built out of line.

/// The variable `vr` of the type `access` handles, if the table has one.
#[inline]
fn find<M: Model>(vr: Fmi2ValueReference, access: Access) -> Option<&'static Variable> {
    M::variable(vr).filter(|v| access.matches(&v.kind))
}

#[cold]
#[inline(never)]
fn unknown_reference(vr: Fmi2ValueReference, access: Access) -> String {
    format!(
        "unknown value reference {vr}: no {} variable has it",
        access.name()
    )
}

/// FMI 2.0 rules for which variables may be set in which state.
#[inline]
fn settable(variable: &'static Variable, state: State) -> bool {
    match (variable.causality, variable.variability) {
        (Causality::Output, _) => false,
        (Causality::Parameter, Variability::Fixed) => {
            matches!(state, State::Instantiated | State::InitializationMode)
        }
        _ => true,
    }
}

#[cold]
#[inline(never)]
fn not_settable(variable: &Variable) -> String {
    if variable.causality == Causality::Output {
        format!("{} is an output and cannot be set", variable.name)
    } else {
        format!(
            "{} is a fixed parameter: it can be set only before fmi2ExitInitializationMode",
            variable.name
        )
    }
}

/// The table's range and finiteness rules for a Real value.
#[inline]
fn real_acceptable(variable: &'static Variable, value: f64) -> bool {
    let Kind::Real { min, max, .. } = variable.kind else {
        return true;
    };
    let finite = variable.causality != Causality::Parameter || value.is_finite();
    let in_range = !min.is_some_and(|m| value < m) && !max.is_some_and(|m| value > m);
    finite && in_range
}

/// What `fmi2SetRealInputDerivatives` accepts: first derivatives, finite, of inputs.
#[inline]
fn derivative_acceptable(variable: &'static Variable, order: i32, value: f64) -> bool {
    variable.causality == Causality::Input && order == 1 && value.is_finite()
}

#[cold]
#[inline(never)]
fn derivative_refused(variable: &Variable, order: i32, value: f64) -> String {
    if variable.causality != Causality::Input {
        format!("{} is not an input", variable.name)
    } else if order != 1 {
        format!(
            "order {order} for {}: only first derivatives are supported (canInterpolateInputs, maxOutputDerivativeOrder = 0)",
            variable.name
        )
    } else {
        format!(
            "the derivative of {} = {value} is not finite",
            variable.name
        )
    }
}

#[cold]
#[inline(never)]
fn real_refused(variable: &Variable, value: f64) -> String {
    let (min, max) = match variable.kind {
        Kind::Real { min, max, .. } => (min, max),
        _ => (None, None),
    };
    if variable.causality == Causality::Parameter && !value.is_finite() {
        format!("{} = {value} is not a finite number", variable.name)
    } else if let Some(min) = min.filter(|&m| value < m) {
        format!("{} = {value} is below its minimum {min}", variable.name)
    } else if let Some(max) = max.filter(|&m| value > m) {
        format!("{} = {value} is above its maximum {max}", variable.name)
    } else {
        format!("{} = {value} is refused", variable.name)
    }
}

fn check_integer(variable: &Variable, value: i32) -> Result<(), String> {
    if let Kind::Integer { min, max, .. } = variable.kind {
        if value < min || value > max {
            return Err(format!(
                "{} = {value} is outside its range {min}..{max}",
                variable.name
            ));
        }
    }
    Ok(())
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
        let logger = Logger::new(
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
        if fmu_type != FMI2_CO_SIMULATION {
            return error(format!(
                "fmuType = {fmu_type}: this FMU implements Co-Simulation (fmi2CoSimulation = 1) only"
            ));
        }
        match guid.as_deref() {
            Some(g) if g == M::GUID => {}
            other => {
                return error(format!(
                    "GUID {} does not match this binary's {}: modelDescription.xml and the binary come from different builds",
                    other.unwrap_or("NULL"),
                    M::GUID
                ))
            }
        }
        let resources = match location.as_deref().map(path_from_uri) {
            Some(Ok(path)) => Some(path),
            Some(Err(message)) => {
                logger.log(Category::Warning, &format!("fmi2Instantiate: fmuResourceLocation {message}; continuing without resources"));
                None
            }
            None => None,
        };
        if logger.wants(Category::Calls) {
            logger.log(
                Category::Calls,
                &format!(
                    "fmi2Instantiate(instanceName=\"{}\", resources={:?})",
                    name.as_deref().unwrap_or(""),
                    resources
                ),
            );
        }
        Box::into_raw(Box::new(Instance::<M>::new(logger, resources))) as Fmi2Component
    }));
    result.unwrap_or(ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` must be NULL or an instance of this library not yet freed.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    // SAFETY: forwarded contract.
    let status = unsafe {
        call::<M>(c, Function::FreeInstance, |core, _| {
            core.free_snapshots();
            Ok(())
        })
    };
    if status <= Fmi2Status::Warning {
        // SAFETY: `call` verified that c is a live instance of ours.
        let mut instance = unsafe { Box::from_raw(c as *mut Instance<M>) };
        instance.invalidate();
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
            if n == 0 {
                cx.logger().set_all(on);
                return Ok(());
            }
            if categories.is_null() || n > MAX_VALUES_PER_CALL {
                return Err(Failure::Error(format!(
                    "categories[] is NULL or nCategories = {n} is implausible"
                )));
            }
            for &p in std::slice::from_raw_parts(categories, n) {
                let name = text(p).ok_or_else(|| "a category name is NULL".to_string())?;
                let category = Category::from_name(&name).ok_or_else(|| {
                    let known: Vec<_> = Category::ALL.iter().map(|c| c.name()).collect();
                    format!(
                        "unknown log category '{name}' (known: {})",
                        known.join(", ")
                    )
                })?;
                cx.logger().set(category, on);
            }
            Ok(())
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

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::ExitInitializationMode, |core, cx| {
            core.model.exit_initialization_mode(cx)?;
            core.state = State::StepComplete;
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
            core.model = M::instantiate(core.resources.as_deref());
            core.time = 0.0;
            core.last_successful_time = 0.0;
            core.stop_time = None;
            core.state = State::Instantiated;
            Ok(())
        })
    }
}

// ---- values -----------------------------------------------------------------

/// `fmi2GetReal`.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn get_real<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetReal, |core, _| {
            let (vrs, values) = arrays(vr, nvr, value)?;
            for (r, v) in vrs.iter().zip(values.iter_mut()) {
                let Some(variable) = find::<M>(*r, Access::Real) else {
                    return Err(unknown_reference(*r, Access::Real).into());
                };
                *v = core.model.get_real(variable)?;
            }
            Ok(())
        })
    }
}

/// `fmi2GetInteger` (Integer and Enumeration variables).
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn get_integer<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetInteger, |core, _| {
            let (vrs, values) = arrays(vr, nvr, value)?;
            for (r, v) in vrs.iter().zip(values.iter_mut()) {
                let Some(variable) = find::<M>(*r, Access::Integer) else {
                    return Err(unknown_reference(*r, Access::Integer).into());
                };
                *v = core.model.get_integer(variable)?;
            }
            Ok(())
        })
    }
}

/// `fmi2GetBoolean`, `fmi2GetString`, `fmi2SetBoolean`, `fmi2SetString`: the
/// model has no variables of these types, so any value reference is unknown.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn no_such_type<M: Model, T>(
    c: Fmi2Component,
    function: Function,
    type_name: &'static str,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut T,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, function, |_, _| {
            let (vrs, _) = arrays(vr, nvr, value)?;
            match vrs.first() {
                Some(r) => Err(Failure::Error(format!(
                    "unknown value reference {r}: the model has no {type_name} variables"
                ))),
                None => Ok(()),
            }
        })
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn set_real<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract; the values are only read.
    unsafe {
        call::<M>(c, Function::SetReal, |core, cx| {
            let (vrs, values) = arrays(vr, nvr, value as *mut Fmi2Real)?;
            for (r, v) in vrs.iter().zip(values.iter()) {
                let Some(variable) = find::<M>(*r, Access::Real) else {
                    return Err(unknown_reference(*r, Access::Real).into());
                };
                if !settable(variable, core.state) {
                    return Err(not_settable(variable).into());
                }
                if !real_acceptable(variable, *v) {
                    return Err(real_refused(variable, *v).into());
                }
                core.model.set_real(variable, *v, cx)?;
            }
            Ok(())
        })
    }
}

/// `fmi2SetInteger` (Integer and Enumeration variables).
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn set_integer<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: forwarded contract; the values are only read.
    unsafe {
        call::<M>(c, Function::SetInteger, |core, cx| {
            let (vrs, values) = arrays(vr, nvr, value as *mut Fmi2Integer)?;
            for (r, v) in vrs.iter().zip(values.iter()) {
                let Some(variable) = find::<M>(*r, Access::Integer) else {
                    return Err(unknown_reference(*r, Access::Integer).into());
                };
                if !settable(variable, core.state) {
                    return Err(not_settable(variable).into());
                }
                check_integer(variable, *v)?;
                core.model.set_integer(variable, *v, cx)?;
            }
            Ok(())
        })
    }
}

// ---- FMU state ----------------------------------------------------------------

const STATE_MAGIC: &[u8; 8] = b"ACHFMUS1";

fn state_code(state: State) -> u16 {
    state as u16
}

fn state_from_code(code: u16) -> Option<State> {
    use State::*;
    [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]
    .into_iter()
    .find(|s| *s as u16 == code)
}

fn serialize<M: Model>(snapshot: &Snapshot<M>) -> Vec<u8> {
    let mut out = Vec::with_capacity(256);
    out.extend_from_slice(STATE_MAGIC);
    out.extend_from_slice(&(M::GUID.len() as u32).to_le_bytes());
    out.extend_from_slice(M::GUID.as_bytes());
    out.extend_from_slice(&snapshot.time.to_le_bytes());
    out.extend_from_slice(&snapshot.last_successful_time.to_le_bytes());
    out.extend_from_slice(&state_code(snapshot.state).to_le_bytes());
    snapshot.model.serialize(&mut out);
    out
}

fn deserialize<M: Model>(template: &M, bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let bad = |what: &str| format!("the serialized FMU state is invalid: {what}");
    let rest = bytes
        .strip_prefix(STATE_MAGIC.as_slice())
        .ok_or_else(|| bad("it does not start with the Achilles marker"))?;
    let (len, rest) = rest
        .split_first_chunk::<4>()
        .ok_or_else(|| bad("truncated"))?;
    let len = u32::from_le_bytes(*len) as usize;
    let (guid, rest) = rest
        .split_at_checked(len)
        .ok_or_else(|| bad("truncated GUID"))?;
    if guid != M::GUID.as_bytes() {
        return Err(bad(
            "it was saved by a different build of the FMU (GUID differs)",
        ));
    }
    let (time, rest) = rest
        .split_first_chunk::<8>()
        .ok_or_else(|| bad("truncated"))?;
    let (last, rest) = rest
        .split_first_chunk::<8>()
        .ok_or_else(|| bad("truncated"))?;
    let (code, rest) = rest
        .split_first_chunk::<2>()
        .ok_or_else(|| bad("truncated"))?;
    let state =
        state_from_code(u16::from_le_bytes(*code)).ok_or_else(|| bad("unknown instance state"))?;
    let (time, last) = (f64::from_le_bytes(*time), f64::from_le_bytes(*last));
    if !(time.is_finite() && last.is_finite()) {
        return Err(bad("its time is not finite"));
    }
    let mut model = template.clone();
    model.deserialize(rest).map_err(|e| bad(&e))?;
    Ok(Snapshot {
        model,
        time,
        last_successful_time: last,
        state,
    })
}

/// Stores `snapshot` in `*slot`: in place if it already holds one of ours.
///
/// # Safety
/// `slot` must be valid for reads and writes.
unsafe fn store<M: Model>(
    core: &mut Core<M>,
    slot: *mut Fmi2FmuState,
    snapshot: Snapshot<M>,
) -> Result<(), String> {
    // SAFETY: per the contract.
    let existing = unsafe { *slot } as *mut Snapshot<M>;
    if core.owns_snapshot(existing) {
        // SAFETY: an owned snapshot is a live Box allocation of ours.
        unsafe { *existing = snapshot };
    } else {
        let raw = Box::into_raw(Box::new(snapshot));
        core.snapshots.push(raw);
        // SAFETY: per the contract.
        unsafe { *slot = raw as Fmi2FmuState };
    }
    Ok(())
}

fn owned<M: Model>(core: &Core<M>, state: Fmi2FmuState) -> Result<*mut Snapshot<M>, String> {
    let ptr = state as *mut Snapshot<M>;
    if core.owns_snapshot(ptr) {
        Ok(ptr)
    } else {
        Err(format!(
            "FMUstate {state:p} is not a live FMU state of this instance"
        ))
    }
}

/// `fmi2GetFMUstate`.
///
/// # Safety
/// `state` must be NULL or valid for reads and writes.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetFmuState, |core, _| {
            if state.is_null() {
                return Err(Failure::Error("FMUstate is NULL".into()));
            }
            let snapshot = core.snapshot();
            Ok(store(core, state, snapshot)?)
        })
    }
}

/// `fmi2SetFMUstate`: the instance returns to the saved state, including its
/// place in the state machine (so a failed or terminated run can resume).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SetFmuState, |core, _| {
            let ptr = owned(core, state)?;
            // SAFETY: owned snapshots are live.
            let snapshot = (*ptr).clone();
            core.model = snapshot.model;
            core.time = snapshot.time;
            core.last_successful_time = snapshot.last_successful_time;
            core.state = snapshot.state;
            Ok(())
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` must be NULL or valid for reads and writes.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::FreeFmuState, |core, _| {
            if state.is_null() {
                return Err(Failure::Error("FMUstate is NULL".into()));
            }
            if (*state).is_null() {
                return Ok(());
            }
            let ptr = owned(core, *state)?;
            core.snapshots.retain(|p| *p != ptr);
            drop(Box::from_raw(ptr));
            *state = ptr::null_mut();
            Ok(())
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` must be NULL or valid for writes.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SerializedFmuStateSize, |core, _| {
            if size.is_null() {
                return Err(Failure::Error("size is NULL".into()));
            }
            let ptr = owned(core, state)?;
            *size = serialize(&*ptr).len();
            Ok(())
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `bytes` must be NULL or hold `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SerializeFmuState, |core, _| {
            if bytes.is_null() {
                return Err(Failure::Error("serializedState is NULL".into()));
            }
            let ptr = owned(core, state)?;
            let data = serialize(&*ptr);
            if size < data.len() {
                return Err(Failure::Error(format!(
                    "size = {size} is smaller than the {} bytes fmi2SerializedFMUstateSize reported",
                    data.len()
                )));
            }
            ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, data.len());
            Ok(())
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// `bytes` must be NULL or hold `size` bytes; `state` NULL or valid.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::DeSerializeFmuState, |core, _| {
            if bytes.is_null() || state.is_null() {
                return Err(Failure::Error("serializedState or FMUstate is NULL".into()));
            }
            if size > (1 << 30) {
                return Err(Failure::Error(format!(
                    "size = {size} is implausibly large"
                )));
            }
            let data = std::slice::from_raw_parts(bytes as *const u8, size);
            let snapshot = deserialize(&core.model, data)?;
            Ok(store(core, state, snapshot)?)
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

// ---- co-simulation --------------------------------------------------------------

/// `fmi2SetRealInputDerivatives`: first derivatives of Real inputs, used to
/// ramp the inputs over the next steps.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract; arrays are only read.
    unsafe {
        call::<M>(c, Function::SetRealInputDerivatives, |core, _| {
            let (vrs, values) = arrays(vr, nvr, value as *mut Fmi2Real)?;
            if nvr > 0 && order.is_null() {
                return Err(Failure::Error("order[] is NULL".into()));
            }
            let orders = if nvr > 0 {
                std::slice::from_raw_parts(order, nvr)
            } else {
                &[]
            };
            for ((r, v), o) in vrs.iter().zip(values.iter()).zip(orders) {
                let Some(variable) = find::<M>(*r, Access::Real) else {
                    return Err(unknown_reference(*r, Access::Real).into());
                };
                if !derivative_acceptable(variable, *o, *v) {
                    return Err(derivative_refused(variable, *o, *v).into());
                }
                core.model.set_real_input_derivative(variable, *v)?;
            }
            Ok(())
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder = 0).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn get_real_output_derivatives<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetRealOutputDerivatives, |_, _| {
            Err(Failure::Error(
                "not provided by this FMU (maxOutputDerivativeOrder = 0)".into(),
            ))
        })
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn do_step<M: Model>(c: Fmi2Component, current: Fmi2Real, h: Fmi2Real) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::DoStep, |core, cx| {
            // (NaN fails both comparisons)
            if !(h > 0.0 && h <= f64::MAX) {
                return Err(Failure::Error(format!(
                    "communicationStepSize = {h} must be finite and > 0"
                )));
            }
            let tolerance = 1e-9 * core.time.abs().max(1.0);
            let offset = (current - core.time).abs();
            if offset.is_nan() || offset > tolerance {
                return Err(Failure::Error(format!(
                    "currentCommunicationPoint = {current} does not follow the previous step, which ended at t = {}",
                    core.time
                )));
            }
            if let Some(stop) = core.stop_time {
                if current + h > stop + 1e-9 * stop.abs().max(1.0) {
                    return Err(Failure::Error(format!(
                        "the step to t = {} goes past stopTime = {stop}",
                        current + h
                    )));
                }
            }
            match core.model.do_step(current, h, cx) {
                Ok(()) => {
                    core.time = current + h;
                    core.last_successful_time = core.time;
                    Ok(())
                }
                Err(Failure::Discard(message)) => {
                    core.state = State::StepFailed;
                    core.last_successful_time = current;
                    Err(Failure::Discard(message))
                }
                Err(error) => Err(error),
            }
        })
    }
}

/// `fmi2CancelStep`: steps are synchronous, so there is never one to cancel
/// and the state machine reports the call as illegal.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn cancel_step<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { call::<M>(c, Function::CancelStep, |_, _| Ok(())) }
}

/// `fmi2GetStatus` and friends. Only `fmi2LastSuccessfulTime` (Real) and
/// `fmi2Terminated` (Boolean, always false) are available; other kinds give
/// fmi2Discard as the standard prescribes.
///
/// # Safety
/// `value` must be NULL or valid for writes.
pub unsafe fn get_status<M: Model, T>(
    c: Fmi2Component,
    function: Function,
    kind: c_int,
    value: *mut T,
    answer: impl FnOnce(&Core<M>, c_int) -> Option<T>,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, function, |core, _| {
            if value.is_null() {
                return Err(Failure::Error("value is NULL".into()));
            }
            if !(status_kind::DO_STEP_STATUS..=status_kind::TERMINATED).contains(&kind) {
                return Err(Failure::Error(format!("unknown fmi2StatusKind {kind}")));
            }
            match answer(core, kind) {
                Some(v) => {
                    *value = v;
                    Ok(())
                }
                None => Err(Failure::Discard(format!(
                    "status kind {kind} is not available from {} (steps are synchronous)",
                    function.name()
                ))),
            }
        })
    }
}
