//! The raw FMI C ABI: the C types (the `fmi-sys` crate's, which the FMI layers FMUs export
//! share) and the resolved function pointers, each version's in three sets: the ones every
//! binary has, the ones of Co-Simulation and the ones of Model Exchange (a binary exports
//! only the interfaces it declares). FMI 2.0 here (25 + 9 + 10), FMI 3.0 in [`v3`].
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
use std::ffi::c_char;

pub use fmi_sys::fmi2::{
    Fmi2Boolean, Fmi2Byte, Fmi2CallbackAllocateMemory, Fmi2CallbackFreeMemory,
    Fmi2CallbackFunctions, Fmi2CallbackLogger, Fmi2Component, Fmi2ComponentEnvironment,
    Fmi2EventInfo, Fmi2FmuState, Fmi2Integer, Fmi2Real, Fmi2Status, Fmi2StatusKind,
    Fmi2StepFinished, Fmi2String, Fmi2Type, Fmi2ValueReference, FMI2_CO_SIMULATION, FMI2_DISCARD,
    FMI2_DO_STEP_STATUS, FMI2_ERROR, FMI2_FALSE, FMI2_FATAL, FMI2_LAST_SUCCESSFUL_TIME,
    FMI2_MODEL_EXCHANGE, FMI2_OK, FMI2_PENDING, FMI2_PENDING_STATUS, FMI2_TERMINATED, FMI2_TRUE,
    FMI2_WARNING,
};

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

/// Declares a struct of function pointers and its loader from one list of names
/// and C signatures.
macro_rules! fmi_functions {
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
            /// Each exported symbol with an FMI name must have the standard's signature.
            #[allow(non_snake_case)]
            pub(crate) unsafe fn load(library: &Library) -> Result<Self, Vec<&'static str>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: the symbol's type is the FMI signature, per this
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

// After the macro, which it uses.
pub mod v3;

fmi_functions! {
    /// The 25 FMI 2.0 functions every FMU binary has (Co-Simulation or Model Exchange),
    /// as plain function pointers (valid while the [`Fmu`](super::Fmu) that resolved them
    /// lives).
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
}

fmi_functions! {
    /// The 9 functions only Co-Simulation has, resolved when the FMU declares
    /// `<CoSimulation>`.
    struct CoSimulationFunctions; names CO_SIMULATION_FUNCTION_NAMES;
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

fmi_functions! {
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
    use super::{CO_SIMULATION_FUNCTION_NAMES, FUNCTION_NAMES, MODEL_EXCHANGE_FUNCTION_NAMES};

    #[test]
    fn lists_all_44_functions_once() {
        assert_eq!(FUNCTION_NAMES.len(), 25);
        assert_eq!(CO_SIMULATION_FUNCTION_NAMES.len(), 9);
        assert_eq!(MODEL_EXCHANGE_FUNCTION_NAMES.len(), 10);
        let mut names = FUNCTION_NAMES.to_vec();
        names.extend(CO_SIMULATION_FUNCTION_NAMES);
        names.extend(MODEL_EXCHANGE_FUNCTION_NAMES);
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 44);
    }
}
