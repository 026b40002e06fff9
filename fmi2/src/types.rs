//! The C types of the FMI 2.0 API (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), from the
//! `fmi-sys` crate the importer shares; [`Fmi2Status`] is its enum, the status our
//! functions return.
//!
//! Enumerations coming *in* from the master (`fmi2Type`, `fmi2StatusKind`) are
//! taken as plain `c_int` so that an out-of-range value is an error we report,
//! not undefined behaviour.

pub use fmi_sys::fmi2::Status as Fmi2Status;
pub use fmi_sys::fmi2::{
    Fmi2Boolean, Fmi2Byte, Fmi2CallbackFunctions, Fmi2CallbackLogger, Fmi2Component,
    Fmi2ComponentEnvironment, Fmi2EventInfo, Fmi2FmuState, Fmi2Integer, Fmi2Real, Fmi2String,
    Fmi2ValueReference, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_MODEL_EXCHANGE, FMI2_TRUE,
};

/// `fmi2StatusKind` values.
pub mod status_kind {
    pub use fmi_sys::fmi2::{
        FMI2_DO_STEP_STATUS as DO_STEP_STATUS, FMI2_LAST_SUCCESSFUL_TIME as LAST_SUCCESSFUL_TIME,
        FMI2_PENDING_STATUS as PENDING_STATUS, FMI2_TERMINATED as TERMINATED,
    };
}
