//! The C types of the FMI 2.0 API (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`).
//!
//! Enumerations that cross the ABI (`fmi2Status`, `fmi2Type`, `fmi2StatusKind`) are plain
//! `c_int`, with their values as constants, so that an out-of-range value from the other
//! side is an error the receiver reports, not undefined behaviour. [`Status`] is
//! `fmi2Status` as a Rust enum, for the side that produces it (an FMU's functions).

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the FMU's instance handle.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer passed back to its callbacks.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: a saved instance state.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean`: [`FMI2_TRUE`] or [`FMI2_FALSE`].
pub type Fmi2Boolean = c_int;
/// `fmi2String`: a NUL-terminated C string.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`: one byte of a serialized FMU state.
pub type Fmi2Byte = c_char;
/// `fmi2Status` as the C int that crosses the ABI; see the `FMI2_OK` .. `FMI2_PENDING`
/// constants.
pub type Fmi2Status = c_int;
/// `fmi2Type`: [`FMI2_MODEL_EXCHANGE`] or [`FMI2_CO_SIMULATION`].
pub type Fmi2Type = c_int;
/// `fmi2StatusKind`: the `FMI2_*_STATUS` / [`FMI2_LAST_SUCCESSFUL_TIME`] / [`FMI2_TERMINATED`]
/// constants.
pub type Fmi2StatusKind = c_int;

/// `fmi2True`.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2OK`.
pub const FMI2_OK: Fmi2Status = 0;
/// `fmi2Warning`.
pub const FMI2_WARNING: Fmi2Status = 1;
/// `fmi2Discard`.
pub const FMI2_DISCARD: Fmi2Status = 2;
/// `fmi2Error`.
pub const FMI2_ERROR: Fmi2Status = 3;
/// `fmi2Fatal`.
pub const FMI2_FATAL: Fmi2Status = 4;
/// `fmi2Pending`.
pub const FMI2_PENDING: Fmi2Status = 5;

/// `fmi2Status` as the enum an FMU returns, ordered by severity; `status as Fmi2Status`
/// is its C int.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// `fmi2OK`.
    Ok = FMI2_OK as isize,
    /// `fmi2Warning`.
    Warning = FMI2_WARNING as isize,
    /// `fmi2Discard`.
    Discard = FMI2_DISCARD as isize,
    /// `fmi2Error`.
    Error = FMI2_ERROR as isize,
    /// `fmi2Fatal`.
    Fatal = FMI2_FATAL as isize,
    /// `fmi2Pending`.
    Pending = FMI2_PENDING as isize,
}

/// `fmi2ModelExchange`.
pub const FMI2_MODEL_EXCHANGE: Fmi2Type = 0;
/// `fmi2CoSimulation`.
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;

/// `fmi2DoStepStatus`.
pub const FMI2_DO_STEP_STATUS: Fmi2StatusKind = 0;
/// `fmi2PendingStatus`.
pub const FMI2_PENDING_STATUS: Fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const FMI2_LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const FMI2_TERMINATED: Fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: printf-style and variadic.
pub type Fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        Fmi2String,
        Fmi2Status,
        Fmi2String,
        Fmi2String,
        ...
    ),
>;
/// `fmi2CallbackAllocateMemory`: `calloc`-like.
pub type Fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`.
pub type Fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished`.
pub type Fmi2StepFinished = Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// `logger`.
    pub logger: Fmi2CallbackLogger,
    /// `allocateMemory`.
    pub allocate_memory: Fmi2CallbackAllocateMemory,
    /// `freeMemory`.
    pub free_memory: Fmi2CallbackFreeMemory,
    /// `stepFinished` (asynchronous `fmi2DoStep` only).
    pub step_finished: Fmi2StepFinished,
    /// `componentEnvironment`: passed back as the first argument of `logger`.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// `fmi2EventInfo`, filled by `fmi2NewDiscreteStates`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Fmi2EventInfo {
    /// `newDiscreteStatesNeeded`.
    pub new_discrete_states_needed: Fmi2Boolean,
    /// `terminateSimulation`.
    pub terminate_simulation: Fmi2Boolean,
    /// `nominalsOfContinuousStatesChanged`.
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    /// `valuesOfContinuousStatesChanged`.
    pub values_of_continuous_states_changed: Fmi2Boolean,
    /// `nextEventTimeDefined`.
    pub next_event_time_defined: Fmi2Boolean,
    /// `nextEventTime`.
    pub next_event_time: Fmi2Real,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_enum_has_the_c_values() {
        let all = [
            (Status::Ok, FMI2_OK),
            (Status::Warning, FMI2_WARNING),
            (Status::Discard, FMI2_DISCARD),
            (Status::Error, FMI2_ERROR),
            (Status::Fatal, FMI2_FATAL),
            (Status::Pending, FMI2_PENDING),
        ];
        for (status, code) in all {
            assert_eq!(status as Fmi2Status, code, "{status:?}");
        }
        // a C enum is an int: the FMU's functions return it where the importer reads one
        assert_eq!(
            std::mem::size_of::<Status>(),
            std::mem::size_of::<Fmi2Status>()
        );
    }
}
