//! The raw FMI 2.0 C ABI: the C types, the 34 resolved function pointers every
//! Co-Simulation FMU has, and the 10 more of Model Exchange.
//!
//! For callers that need calls the safe [`Instance`](super::Instance) API does not offer
//! (NULL pointers, bad arguments, exotic functions): take the pointers from
//! [`Fmu::functions`](super::Fmu::functions) and the component from
//! [`Instance::component`](super::Instance::component). Every call is `unsafe`: the FMU
//! trusts its arguments as the FMI 2.0 standard describes them.
//!
//! Enumerations coming back *from* the FMU (`fmi2Status`) are plain `c_int`, so that a
//! misbehaving FMU returning an out-of-range value is a reported error, not undefined
//! behaviour.

use libloading::Library;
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
/// `fmi2Status` as the C int the FMU returns; see the `FMI2_OK` .. `FMI2_PENDING` constants.
pub type Fmi2Status = c_int;
/// `fmi2Type`: [`FMI2_MODEL_EXCHANGE`] or [`FMI2_CO_SIMULATION`].
pub type Fmi2Type = c_int;
/// `fmi2StatusKind`: the `FMI2_*_STATUS` / [`FMI2_LAST_SUCCESSFUL_TIME`] / [`FMI2_TERMINATED`] constants.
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

extern "C" {
    /// The importer's logger (`csrc/logger.c`): formats the message with `vsnprintf` and
    /// hands it to the sink in the first field of the component environment, which must
    /// be NULL or point to the importer's `Environment`.
    pub fn harness_importer_logger(
        environment: Fmi2ComponentEnvironment,
        instance_name: Fmi2String,
        status: Fmi2Status,
        category: Fmi2String,
        message: Fmi2String,
        ...
    );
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

/// Declares a struct of function pointers and its loader from one list of names
/// and C signatures.
macro_rules! fmi2_functions {
    (
        $(#[$meta:meta])* struct $struct:ident; names $names:ident;
        $( $name:ident : fn($($arg:ty),*) $(-> $ret:ty)? ; )*
    ) => {
        $(#[$meta])*
        #[allow(non_snake_case)]
        #[derive(Debug, Clone, Copy)]
        pub struct $struct {
            $(
                #[doc = concat!("`", stringify!($name), "`.")]
                pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,
            )*
        }

        #[doc = concat!("The names of the functions of [`", stringify!($struct), "`], in its order.")]
        pub const $names: &[&str] = &[$(stringify!($name)),*];

        impl $struct {
            /// Resolves every function in `library`; `Err` lists the names it lacks.
            ///
            /// # Safety
            /// Each exported symbol with an FMI 2.0 name must have the standard's signature.
            #[allow(non_snake_case)]
            pub(crate) unsafe fn load(library: &Library) -> Result<Self, Vec<&'static str>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: the symbol's type is the FMI 2.0 signature, per this
                    // function's contract; `Option` turns a NULL address into `None`.
                    let $name = unsafe {
                        lookup::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                            library,
                            concat!(stringify!($name), "\0").as_bytes(),
                        )
                    };
                    if $name.is_none() {
                        missing.push(stringify!($name));
                    }
                )*
                match ($($name,)*) {
                    ($(Some($name),)*) => Ok(Self { $($name),* }),
                    _ => Err(missing),
                }
            }
        }
    };
}

fmi2_functions! {
    /// The 34 FMI 2.0 functions of a Co-Simulation FMU binary, as plain function
    /// pointers (valid while the [`Fmu`](super::Fmu) that resolved them lives).
    struct Functions; names FUNCTION_NAMES;
    fmi2GetTypesPlatform: fn() -> *const c_char;
    fmi2GetVersion: fn() -> *const c_char;
    fmi2SetDebugLogging: fn(Fmi2Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
    fmi2Instantiate: fn(
        Fmi2String,
        Fmi2Type,
        Fmi2String,
        Fmi2String,
        *const Fmi2CallbackFunctions,
        Fmi2Boolean,
        Fmi2Boolean
    ) -> Fmi2Component;
    fmi2FreeInstance: fn(Fmi2Component);
    fmi2SetupExperiment: fn(
        Fmi2Component,
        Fmi2Boolean,
        Fmi2Real,
        Fmi2Real,
        Fmi2Boolean,
        Fmi2Real
    ) -> Fmi2Status;
    fmi2EnterInitializationMode: fn(Fmi2Component) -> Fmi2Status;
    fmi2ExitInitializationMode: fn(Fmi2Component) -> Fmi2Status;
    fmi2Terminate: fn(Fmi2Component) -> Fmi2Status;
    fmi2Reset: fn(Fmi2Component) -> Fmi2Status;
    fmi2GetReal: fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Real) -> Fmi2Status;
    fmi2GetInteger: fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Integer) -> Fmi2Status;
    fmi2GetBoolean: fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Boolean) -> Fmi2Status;
    fmi2GetString: fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2String) -> Fmi2Status;
    fmi2SetReal: fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Real) -> Fmi2Status;
    fmi2SetInteger: fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Integer) -> Fmi2Status;
    fmi2SetBoolean: fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Boolean) -> Fmi2Status;
    fmi2SetString: fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2String) -> Fmi2Status;
    fmi2GetFMUstate: fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    fmi2SetFMUstate: fn(Fmi2Component, Fmi2FmuState) -> Fmi2Status;
    fmi2FreeFMUstate: fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    fmi2SerializedFMUstateSize: fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2Status;
    fmi2SerializeFMUstate: fn(Fmi2Component, Fmi2FmuState, *mut Fmi2Byte, usize) -> Fmi2Status;
    fmi2DeSerializeFMUstate: fn(Fmi2Component, *const Fmi2Byte, usize, *mut Fmi2FmuState) -> Fmi2Status;
    fmi2GetDirectionalDerivative: fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Real,
        *mut Fmi2Real
    ) -> Fmi2Status;
    fmi2SetRealInputDerivatives: fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Integer,
        *const Fmi2Real
    ) -> Fmi2Status;
    fmi2GetRealOutputDerivatives: fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Integer,
        *mut Fmi2Real
    ) -> Fmi2Status;
    fmi2DoStep: fn(Fmi2Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> Fmi2Status;
    fmi2CancelStep: fn(Fmi2Component) -> Fmi2Status;
    fmi2GetStatus: fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Status) -> Fmi2Status;
    fmi2GetRealStatus: fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Real) -> Fmi2Status;
    fmi2GetIntegerStatus: fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Integer) -> Fmi2Status;
    fmi2GetBooleanStatus: fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Boolean) -> Fmi2Status;
    fmi2GetStringStatus: fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2String) -> Fmi2Status;
}

fmi2_functions! {
    /// The 10 functions only Model Exchange has, resolved when the FMU declares
    /// `<ModelExchange>`.
    struct ModelExchangeFunctions; names MODEL_EXCHANGE_FUNCTION_NAMES;
    fmi2EnterEventMode: fn(Fmi2Component) -> Fmi2Status;
    fmi2NewDiscreteStates: fn(Fmi2Component, *mut Fmi2EventInfo) -> Fmi2Status;
    fmi2EnterContinuousTimeMode: fn(Fmi2Component) -> Fmi2Status;
    fmi2CompletedIntegratorStep: fn(
        Fmi2Component,
        Fmi2Boolean,
        *mut Fmi2Boolean,
        *mut Fmi2Boolean
    ) -> Fmi2Status;
    fmi2SetTime: fn(Fmi2Component, Fmi2Real) -> Fmi2Status;
    fmi2SetContinuousStates: fn(Fmi2Component, *const Fmi2Real, usize) -> Fmi2Status;
    fmi2GetDerivatives: fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
    fmi2GetEventIndicators: fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
    fmi2GetContinuousStates: fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
    fmi2GetNominalsOfContinuousStates: fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
}

/// The function pointer `name` (NUL-terminated) exported by `library`, `None` if it is
/// absent or NULL.
///
/// # Safety
/// `F` must be the symbol's actual (function pointer) type.
unsafe fn lookup<F: Copy>(library: &Library, name: &[u8]) -> Option<F> {
    // SAFETY: per the contract `F` is the symbol's type; `Option<F>` of a function pointer
    // has the same layout with NULL as `None`.
    let symbol = unsafe { library.get::<Option<F>>(name) }.ok()?;
    *symbol
}

#[cfg(test)]
mod tests {
    use super::{FUNCTION_NAMES, MODEL_EXCHANGE_FUNCTION_NAMES};

    #[test]
    fn lists_all_44_functions_once() {
        assert_eq!(FUNCTION_NAMES.len(), 34);
        assert_eq!(MODEL_EXCHANGE_FUNCTION_NAMES.len(), 10);
        let mut names = FUNCTION_NAMES.to_vec();
        names.extend(MODEL_EXCHANGE_FUNCTION_NAMES);
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 44);
    }
}
