//! [`export!`](crate::export): the C symbols of FMI 3.0 (Model Exchange and
//! Co-Simulation) for one model, which a thin cdylib declares with
//! `fmi3::export!(my_model::MyModel);`. Each symbol is a one-line shell around
//! the generic function of [`api`](crate::api), which checks pointers and state;
//! the functions the FMU does not provide answer fmi3Error with the reason.
//! The instantiation token is the one `fmi3::build` gives the model's table
//! (computed once, at the first instantiation, from the table compiled in), so
//! that a modelDescription.xml of another build is refused.

/// The FMI 3.0 C symbols for `$model`, in a module `fmi3_exports` of the
/// calling crate (see the [module](crate::exports)). Needs feature `build`
/// of `fmi3` for the token.
#[macro_export]
macro_rules! export {
    ($model:ty) => {
        #[doc(hidden)]
        pub mod fmi3_exports {
            #![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]
            use $crate::api::{self, co_simulation as cs, fmu_state, model_exchange as me, values};
            use $crate::state::Function;
            use $crate::types::*;
            use std::ffi::c_char;
            type Model = $model;

            /// This binary's instantiation token (the 3.0 description's).
            fn token() -> &'static str {
                static TOKEN: std::sync::OnceLock<String> = std::sync::OnceLock::new();
                TOKEN.get_or_init(|| $crate::exports::token(<Model as $crate::exports::Model>::DESCRIPTION))
            }

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                api::VERSION.as_ptr()
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: Fmi3Instance, on: Fmi3Boolean, n: usize, categories: *const Fmi3String) -> Fmi3Status {
                unsafe { api::set_debug_logging::<Model>(c, on, n, categories) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                instance_name: Fmi3String, instantiation_token: Fmi3String, resource_path: Fmi3String,
                _visible: Fmi3Boolean, logging_on: Fmi3Boolean,
                instance_environment: Fmi3InstanceEnvironment, log_message: Fmi3LogMessageCallback,
            ) -> Fmi3Instance {
                let args = api::Instantiation { instance_name, instantiation_token, resource_path, logging_on, instance_environment, log_message };
                unsafe { api::instantiate_model_exchange::<Model>(token(), args) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                instance_name: Fmi3String, instantiation_token: Fmi3String, resource_path: Fmi3String,
                _visible: Fmi3Boolean, logging_on: Fmi3Boolean, event_mode_used: Fmi3Boolean,
                _early_return_allowed: Fmi3Boolean, _required_intermediate_variables: *const Fmi3ValueReference,
                _n_required_intermediate_variables: usize, instance_environment: Fmi3InstanceEnvironment,
                log_message: Fmi3LogMessageCallback, _intermediate_update: Fmi3IntermediateUpdateCallback,
            ) -> Fmi3Instance {
                let args = api::Instantiation { instance_name, instantiation_token, resource_path, logging_on, instance_environment, log_message };
                unsafe { api::instantiate_co_simulation::<Model>(token(), args, event_mode_used) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                instance_name: Fmi3String, instantiation_token: Fmi3String, resource_path: Fmi3String,
                _visible: Fmi3Boolean, logging_on: Fmi3Boolean, instance_environment: Fmi3InstanceEnvironment,
                log_message: Fmi3LogMessageCallback, _clock_update: *const std::ffi::c_void,
                _lock_preemption: *const std::ffi::c_void, _unlock_preemption: *const std::ffi::c_void,
            ) -> Fmi3Instance {
                let args = api::Instantiation { instance_name, instantiation_token, resource_path, logging_on, instance_environment, log_message };
                unsafe { api::instantiate_scheduled_execution::<Model>(args) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
                unsafe { api::free_instance::<Model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Fmi3Instance, _tolerance_defined: Fmi3Boolean, _tolerance: Fmi3Float64,
                start_time: Fmi3Float64, stop_time_defined: Fmi3Boolean, stop_time: Fmi3Float64,
            ) -> Fmi3Status {
                unsafe { api::enter_initialization_mode::<Model>(c, start_time, stop_time_defined, stop_time) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::exit_initialization_mode::<Model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::enter_event_mode::<Model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::terminate::<Model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::reset::<Model>(c) }
            }

            // ---- values ----

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, values: *mut Fmi3Float64, n: usize) -> Fmi3Status {
                unsafe { values::get_float64::<Model>(c, vr, nvr, values, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, values: *const Fmi3Float64, n: usize) -> Fmi3Status {
                unsafe { values::set_float64::<Model>(c, vr, nvr, values, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, values: *mut Fmi3Int32, n: usize) -> Fmi3Status {
                unsafe { values::get_integer::<Model, i32>(c, false, vr, nvr, values, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, values: *const Fmi3Int32, n: usize) -> Fmi3Status {
                unsafe { values::set_integer::<Model, i32>(c, false, vr, nvr, values, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, values: *mut Fmi3Int64, n: usize) -> Fmi3Status {
                unsafe { values::get_integer::<Model, i64>(c, true, vr, nvr, values, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, values: *const Fmi3Int64, n: usize) -> Fmi3Status {
                unsafe { values::set_integer::<Model, i64>(c, true, vr, nvr, values, n) }
            }

            // the types the model has no variables of: (name, type, set?, values' pointer)
            $crate::other_types! {
                fmi3GetFloat32 "Float32" false *mut f32, fmi3SetFloat32 "Float32" true *const f32,
                fmi3GetInt8 "Int8" false *mut i8, fmi3SetInt8 "Int8" true *const i8,
                fmi3GetUInt8 "UInt8" false *mut u8, fmi3SetUInt8 "UInt8" true *const u8,
                fmi3GetInt16 "Int16" false *mut i16, fmi3SetInt16 "Int16" true *const i16,
                fmi3GetUInt16 "UInt16" false *mut u16, fmi3SetUInt16 "UInt16" true *const u16,
                fmi3GetUInt32 "UInt32" false *mut u32, fmi3SetUInt32 "UInt32" true *const u32,
                fmi3GetUInt64 "UInt64" false *mut u64, fmi3SetUInt64 "UInt64" true *const u64,
                fmi3GetBoolean "Boolean" false *mut bool, fmi3SetBoolean "Boolean" true *const bool,
                fmi3GetString "String" false *mut Fmi3String, fmi3SetString "String" true *const Fmi3String,
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, _sizes: *mut usize, _values: *mut *const u8, _n: usize) -> Fmi3Status {
                unsafe { values::no_such_type::<Model>(c, false, "fmi3GetBinary", "Binary", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, _sizes: *const usize, _values: *const *const u8, _n: usize) -> Fmi3Status {
                unsafe { values::no_such_type::<Model>(c, true, "fmi3SetBinary", "Binary", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, _values: *mut bool) -> Fmi3Status {
                unsafe { values::no_such_type::<Model>(c, false, "fmi3GetClock", "Clock", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, _values: *const bool) -> Fmi3Status {
                unsafe { values::no_such_type::<Model>(c, true, "fmi3SetClock", "Clock", vr, nvr) }
            }

            // ---- what the FMU does not provide ----

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: Fmi3Instance, _vr: Fmi3ValueReference, _n: *mut usize) -> Fmi3Status {
                unsafe { api::not_provided::<Model>(c, Function::Unsupported, "fmi3GetNumberOfVariableDependencies", "the dependencies are in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(c: Fmi3Instance, _dependent: Fmi3ValueReference, _a: *mut usize, _b: *mut Fmi3ValueReference, _d: *mut usize, _k: *mut i32, _n: usize) -> Fmi3Status {
                unsafe { api::not_provided::<Model>(c, Function::Unsupported, "fmi3GetVariableDependencies", "the dependencies are in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
                unsafe { fmu_state::get_fmu_state::<Model>(c, state) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
                unsafe { fmu_state::set_fmu_state::<Model>(c, state) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
                unsafe { fmu_state::free_fmu_state::<Model>(c, state) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: Fmi3Instance, state: Fmi3FmuState, size: *mut usize) -> Fmi3Status {
                unsafe { fmu_state::serialized_fmu_state_size::<Model>(c, state, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: Fmi3Instance, state: Fmi3FmuState, bytes: *mut u8, size: usize) -> Fmi3Status {
                unsafe { fmu_state::serialize_fmu_state::<Model>(c, state, bytes, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: Fmi3Instance, bytes: *const u8, size: usize, state: *mut Fmi3FmuState) -> Fmi3Status {
                unsafe { fmu_state::deserialize_fmu_state::<Model>(c, bytes, size, state) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: Fmi3Instance, _u: *const Fmi3ValueReference, _nu: usize, _k: *const Fmi3ValueReference, _nk: usize, _s: *const f64, _ns: usize, _o: *mut f64, _no: usize) -> Fmi3Status {
                unsafe { api::not_provided::<Model>(c, Function::GetDirectionalDerivative, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives = false") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: Fmi3Instance, _u: *const Fmi3ValueReference, _nu: usize, _k: *const Fmi3ValueReference, _nk: usize, _s: *const f64, _ns: usize, _o: *mut f64, _no: usize) -> Fmi3Status {
                unsafe { api::not_provided::<Model>(c, Function::GetAdjointDerivative, "fmi3GetAdjointDerivative", "providesAdjointDerivatives = false") }
            }

            $crate::unsupported! {
                fmi3EnterConfigurationMode "no structural parameters" (),
                fmi3ExitConfigurationMode "no structural parameters" (),
                fmi3GetIntervalDecimal "no clocks" (_v: *const u32, _n: usize, _a: *mut f64, _q: *mut i32),
                fmi3GetIntervalFraction "no clocks" (_v: *const u32, _n: usize, _a: *mut u64, _b: *mut u64, _q: *mut i32),
                fmi3GetShiftDecimal "no clocks" (_v: *const u32, _n: usize, _a: *mut f64),
                fmi3GetShiftFraction "no clocks" (_v: *const u32, _n: usize, _a: *mut u64, _b: *mut u64),
                fmi3SetIntervalDecimal "no clocks" (_v: *const u32, _n: usize, _a: *const f64),
                fmi3SetIntervalFraction "no clocks" (_v: *const u32, _n: usize, _a: *const u64, _b: *const u64),
                fmi3SetShiftDecimal "no clocks" (_v: *const u32, _n: usize, _a: *const f64),
                fmi3SetShiftFraction "no clocks" (_v: *const u32, _n: usize, _a: *const u64, _b: *const u64),
                fmi3EvaluateDiscreteStates "no clocks" (),
                fmi3ActivateModelPartition "no Scheduled Execution" (_clock: u32, _t: f64),
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: Fmi3Instance, _v: *const Fmi3ValueReference, _n: usize, _o: *const i32, _x: *mut Fmi3Float64, _nx: usize) -> Fmi3Status {
                unsafe { api::not_provided::<Model>(c, Function::GetOutputDerivatives, "fmi3GetOutputDerivatives", api::NO_OUTPUT_DERIVATIVES) }
            }

            // ---- discrete states, Model Exchange ----

            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: Fmi3Instance, discrete_states_need_update: *mut Fmi3Boolean, terminate_simulation: *mut Fmi3Boolean,
                nominals_of_continuous_states_changed: *mut Fmi3Boolean, values_of_continuous_states_changed: *mut Fmi3Boolean,
                next_event_time_defined: *mut Fmi3Boolean, next_event_time: *mut Fmi3Float64,
            ) -> Fmi3Status {
                let out = me::DiscreteStatesOut { discrete_states_need_update, terminate_simulation, nominals_of_continuous_states_changed, values_of_continuous_states_changed, next_event_time_defined, next_event_time };
                unsafe { me::update_discrete_states::<Model>(c, out) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { me::enter_continuous_time_mode::<Model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: Fmi3Instance, no_set: Fmi3Boolean, enter_event_mode: *mut Fmi3Boolean, terminate_simulation: *mut Fmi3Boolean) -> Fmi3Status {
                unsafe { me::completed_integrator_step::<Model>(c, no_set, enter_event_mode, terminate_simulation) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, time: Fmi3Float64) -> Fmi3Status {
                unsafe { me::set_time::<Model>(c, time) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: Fmi3Instance, x: *const Fmi3Float64, n: usize) -> Fmi3Status {
                unsafe { me::set_continuous_states::<Model>(c, x, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: Fmi3Instance, dx: *mut Fmi3Float64, n: usize) -> Fmi3Status {
                unsafe { me::get_continuous_state_derivatives::<Model>(c, dx, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: Fmi3Instance, z: *mut Fmi3Float64, n: usize) -> Fmi3Status {
                unsafe { me::get_event_indicators::<Model>(c, z, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: Fmi3Instance, x: *mut Fmi3Float64, n: usize) -> Fmi3Status {
                unsafe { me::get_continuous_states::<Model>(c, x, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: Fmi3Instance, x: *mut Fmi3Float64, n: usize) -> Fmi3Status {
                unsafe { me::get_nominals_of_continuous_states::<Model>(c, x, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Fmi3Instance, n: *mut usize) -> Fmi3Status {
                unsafe { me::get_number_of::<Model>(c, true, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: Fmi3Instance, n: *mut usize) -> Fmi3Status {
                unsafe { me::get_number_of::<Model>(c, false, n) }
            }

            // ---- Co-Simulation ----

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { cs::enter_step_mode::<Model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: Fmi3Instance, current: Fmi3Float64, h: Fmi3Float64, no_set: Fmi3Boolean,
                event_handling_needed: *mut Fmi3Boolean, terminate_simulation: *mut Fmi3Boolean,
                early_return: *mut Fmi3Boolean, last_successful_time: *mut Fmi3Float64,
            ) -> Fmi3Status {
                let out = cs::StepOut { event_handling_needed, terminate_simulation, early_return, last_successful_time };
                unsafe { cs::do_step::<Model>(c, current, h, no_set, out) }
            }
        }
    };
}

/// The getters and setters of [`export!`] for the types the model has no
/// variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! other_types {
    ($($name:ident $type_name:literal $set:literal $values:ty,)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: usize, _values: $values, _n: usize) -> Fmi3Status {
                unsafe { values::no_such_type::<Model>(c, $set, stringify!($name), $type_name, vr, nvr) }
            }
        )*
    };
}

/// The functions of [`export!`] of features the FMU does not have.
#[doc(hidden)]
#[macro_export]
macro_rules! unsupported {
    ($($name:ident $reason:literal ($($arg:ident: $t:ty),*),)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: Fmi3Instance $(, $arg: $t)*) -> Fmi3Status {
                unsafe { api::not_provided::<Model>(c, Function::Unsupported, stringify!($name), $reason) }
            }
        )*
    };
}

pub use fmu_core::Model;

/// The instantiation token of the FMI 3.0 description of `table` (the one
/// the packager writes: `fmi3::build`, crate version as the description's).
/// A table with no description has no token: the text says why, and every
/// instantiation is refused with it (no master's token matches it).
#[cfg(feature = "build")]
pub fn token(table: &fmu_core::table::Description) -> String {
    match crate::build::model_description(table, env!("CARGO_PKG_VERSION")) {
        Ok((token, _)) => token,
        Err(message) => format!("(none: {message})"),
    }
}
