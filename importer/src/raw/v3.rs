//! The raw FMI 3.0 C ABI: the C types (`fmi-sys`'s, shared with the FMI 3.0 layer FMUs
//! export) and the resolved function pointers, in three sets: the 40 every binary has that
//! the importer calls, the 4 of Co-Simulation and the 11 of Model Exchange. Scheduled
//! Execution, clocks, Binary variables and adjoint derivatives are not resolved (the
//! importer refuses FMUs that need them).
//!
//! As in FMI 2.0, what comes back *from* the FMU is read as plain integers: `fmi3Status`
//! as `c_int` and every `fmi3Boolean` out-argument as a byte, so that an out-of-range value
//! is a reported error or a plain truth value, never undefined behaviour.

use super::lookup;
use libloading::Library;
use std::ffi::{c_char, c_int};

pub use fmi_sys::fmi3::{
    Fmi3Byte, Fmi3Float64, Fmi3FmuState, Fmi3Instance, Fmi3InstanceEnvironment, Fmi3Int32,
    Fmi3Int64, Fmi3IntermediateUpdateCallback as IntermediateUpdateCallback, Fmi3String,
    Fmi3ValueReference,
};

/// `fmi3Status` as the FMU returns it (0 OK … 4 Fatal).
pub type Status = c_int;
/// An `fmi3Boolean` the FMU writes: any non-zero byte is true.
pub type BooleanOut = u8;
/// `fmi3Float32`.
pub type Fmi3Float32 = f32;

/// `fmi3LogMessageCallback`, with the status the FMU passes read as a plain integer
/// (`fmi_sys`'s takes the exporter's enum, which an out-of-range value would break).
pub type LogMessageCallback = Option<
    unsafe extern "C" fn(
        instance_environment: Fmi3InstanceEnvironment,
        status: Status,
        category: Fmi3String,
        message: Fmi3String,
    ),
>;

/// The value references argument of the getters and setters.
type Vrs = *const Fmi3ValueReference;

fmi_functions! {
    /// The 40 FMI 3.0 functions of every FMU binary that the importer calls.
    struct Functions; names FUNCTION_NAMES;
    fmi3GetVersion: fn() -> *const c_char;
    fmi3SetDebugLogging: fn(Fmi3Instance, bool, usize, *const Fmi3String) -> Status;
    fmi3FreeInstance: fn(Fmi3Instance);
    fmi3EnterInitializationMode: fn(Fmi3Instance, bool, f64, f64, bool, f64) -> Status;
    fmi3ExitInitializationMode: fn(Fmi3Instance) -> Status;
    fmi3EnterEventMode: fn(Fmi3Instance) -> Status;
    fmi3Terminate: fn(Fmi3Instance) -> Status;
    fmi3Reset: fn(Fmi3Instance) -> Status;
    fmi3GetFloat32: fn(Fmi3Instance, Vrs, usize, *mut f32, usize) -> Status;
    fmi3GetFloat64: fn(Fmi3Instance, Vrs, usize, *mut f64, usize) -> Status;
    fmi3GetInt8: fn(Fmi3Instance, Vrs, usize, *mut i8, usize) -> Status;
    fmi3GetUInt8: fn(Fmi3Instance, Vrs, usize, *mut u8, usize) -> Status;
    fmi3GetInt16: fn(Fmi3Instance, Vrs, usize, *mut i16, usize) -> Status;
    fmi3GetUInt16: fn(Fmi3Instance, Vrs, usize, *mut u16, usize) -> Status;
    fmi3GetInt32: fn(Fmi3Instance, Vrs, usize, *mut i32, usize) -> Status;
    fmi3GetUInt32: fn(Fmi3Instance, Vrs, usize, *mut u32, usize) -> Status;
    fmi3GetInt64: fn(Fmi3Instance, Vrs, usize, *mut i64, usize) -> Status;
    fmi3GetUInt64: fn(Fmi3Instance, Vrs, usize, *mut u64, usize) -> Status;
    fmi3GetBoolean: fn(Fmi3Instance, Vrs, usize, *mut BooleanOut, usize) -> Status;
    fmi3GetString: fn(Fmi3Instance, Vrs, usize, *mut Fmi3String, usize) -> Status;
    fmi3SetFloat32: fn(Fmi3Instance, Vrs, usize, *const f32, usize) -> Status;
    fmi3SetFloat64: fn(Fmi3Instance, Vrs, usize, *const f64, usize) -> Status;
    fmi3SetInt8: fn(Fmi3Instance, Vrs, usize, *const i8, usize) -> Status;
    fmi3SetUInt8: fn(Fmi3Instance, Vrs, usize, *const u8, usize) -> Status;
    fmi3SetInt16: fn(Fmi3Instance, Vrs, usize, *const i16, usize) -> Status;
    fmi3SetUInt16: fn(Fmi3Instance, Vrs, usize, *const u16, usize) -> Status;
    fmi3SetInt32: fn(Fmi3Instance, Vrs, usize, *const i32, usize) -> Status;
    fmi3SetUInt32: fn(Fmi3Instance, Vrs, usize, *const u32, usize) -> Status;
    fmi3SetInt64: fn(Fmi3Instance, Vrs, usize, *const i64, usize) -> Status;
    fmi3SetUInt64: fn(Fmi3Instance, Vrs, usize, *const u64, usize) -> Status;
    fmi3SetBoolean: fn(Fmi3Instance, Vrs, usize, *const bool, usize) -> Status;
    fmi3SetString: fn(Fmi3Instance, Vrs, usize, *const Fmi3String, usize) -> Status;
    fmi3GetFMUState: fn(Fmi3Instance, *mut Fmi3FmuState) -> Status;
    fmi3SetFMUState: fn(Fmi3Instance, Fmi3FmuState) -> Status;
    fmi3FreeFMUState: fn(Fmi3Instance, *mut Fmi3FmuState) -> Status;
    fmi3SerializedFMUStateSize: fn(Fmi3Instance, Fmi3FmuState, *mut usize) -> Status;
    fmi3SerializeFMUState: fn(Fmi3Instance, Fmi3FmuState, *mut Fmi3Byte, usize) -> Status;
    fmi3DeserializeFMUState: fn(Fmi3Instance, *const Fmi3Byte, usize, *mut Fmi3FmuState) -> Status;
    fmi3GetDirectionalDerivative: fn(
        Fmi3Instance,
        Vrs,
        usize,
        Vrs,
        usize,
        *const f64,
        usize,
        *mut f64,
        usize
    ) -> Status;
    fmi3UpdateDiscreteStates: fn(
        Fmi3Instance,
        *mut BooleanOut,
        *mut BooleanOut,
        *mut BooleanOut,
        *mut BooleanOut,
        *mut BooleanOut,
        *mut f64
    ) -> Status;
}

fmi_functions! {
    /// The 4 functions of Co-Simulation, resolved when the FMU declares `<CoSimulation>`.
    struct CoSimulationFunctions; names CO_SIMULATION_FUNCTION_NAMES;
    fmi3InstantiateCoSimulation: fn(
        Fmi3String,
        Fmi3String,
        Fmi3String,
        bool,
        bool,
        bool,
        bool,
        Vrs,
        usize,
        Fmi3InstanceEnvironment,
        LogMessageCallback,
        IntermediateUpdateCallback
    ) -> Fmi3Instance;
    fmi3EnterStepMode: fn(Fmi3Instance) -> Status;
    fmi3GetOutputDerivatives: fn(Fmi3Instance, Vrs, usize, *const i32, *mut f64, usize) -> Status;
    fmi3DoStep: fn(
        Fmi3Instance,
        f64,
        f64,
        bool,
        *mut BooleanOut,
        *mut BooleanOut,
        *mut BooleanOut,
        *mut f64
    ) -> Status;
}

fmi_functions! {
    /// The 11 functions of Model Exchange, resolved when the FMU declares `<ModelExchange>`.
    struct ModelExchangeFunctions; names MODEL_EXCHANGE_FUNCTION_NAMES;
    fmi3InstantiateModelExchange: fn(
        Fmi3String,
        Fmi3String,
        Fmi3String,
        bool,
        bool,
        Fmi3InstanceEnvironment,
        LogMessageCallback
    ) -> Fmi3Instance;
    fmi3EnterContinuousTimeMode: fn(Fmi3Instance) -> Status;
    fmi3CompletedIntegratorStep: fn(Fmi3Instance, bool, *mut BooleanOut, *mut BooleanOut) -> Status;
    fmi3SetTime: fn(Fmi3Instance, f64) -> Status;
    fmi3SetContinuousStates: fn(Fmi3Instance, *const f64, usize) -> Status;
    fmi3GetContinuousStateDerivatives: fn(Fmi3Instance, *mut f64, usize) -> Status;
    fmi3GetEventIndicators: fn(Fmi3Instance, *mut f64, usize) -> Status;
    fmi3GetContinuousStates: fn(Fmi3Instance, *mut f64, usize) -> Status;
    fmi3GetNominalsOfContinuousStates: fn(Fmi3Instance, *mut f64, usize) -> Status;
    fmi3GetNumberOfEventIndicators: fn(Fmi3Instance, *mut usize) -> Status;
    fmi3GetNumberOfContinuousStates: fn(Fmi3Instance, *mut usize) -> Status;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_a_function_of_the_standard_header_once() {
        let header = test_support::conformance::standard_fmi3_functions();
        let mut names = FUNCTION_NAMES.to_vec();
        names.extend(CO_SIMULATION_FUNCTION_NAMES);
        names.extend(MODEL_EXCHANGE_FUNCTION_NAMES);
        assert_eq!(names.len(), 40 + 4 + 11);
        for name in &names {
            assert!(
                header.iter().any(|h| h == name),
                "{name} is not in fmi3Functions.h"
            );
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 55);
    }
}
