//! The C types of the FMI 3.0 API (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`).
//!
//! Arguments coming *in* from the master that C declares as `bool` are taken
//! as `bool` (`fmi3Boolean` is C99 `bool`); out-arguments are written only
//! after their pointer is checked.

use std::ffi::{c_char, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
pub type Fmi3Float64 = f64;
pub type Fmi3Int32 = i32;
pub type Fmi3Int64 = i64;
pub type Fmi3Boolean = bool;
pub type Fmi3String = *const c_char;
pub type Fmi3Byte = u8;

/// `fmi3Status`: the same codes as the FMI layer's status (`fmu_core::Status`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fmi3Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// `fmi3LogMessageCallback`.
pub type Fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instance_environment: Fmi3InstanceEnvironment,
        status: Fmi3Status,
        category: Fmi3String,
        message: Fmi3String,
    ),
>;

/// `fmi3IntermediateUpdateCallback` (never called: no intermediate update).
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instance_environment: Fmi3InstanceEnvironment,
        intermediate_update_time: Fmi3Float64,
        intermediate_variable_set_requested: Fmi3Boolean,
        intermediate_variable_get_allowed: Fmi3Boolean,
        intermediate_step_finished: Fmi3Boolean,
        can_return_early: Fmi3Boolean,
        early_return_requested: *mut Fmi3Boolean,
        early_return_time: *mut Fmi3Float64,
    ),
>;
