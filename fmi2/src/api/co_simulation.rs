//! The Co-Simulation functions: `fmi2DoStep` and the status queries.

use crate::instance::{call, Core};
use crate::model::{Failure, Model};
use crate::state::{Function, State};
use crate::types::*;
use fmu_core::args::check_step;
use std::ffi::c_int;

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
            check_step(core.time, core.stop_time, current, h)?;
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
