//! The Co-Simulation functions: `fmi3DoStep`, `fmi3EnterStepMode`.

use crate::instance::call;
use crate::state::{Function, State};
use crate::types::*;
use fmu_core::args::check_step;
use fmu_core::{Failure, Model};

/// The out-arguments of `fmi3DoStep`.
pub struct StepOut {
    pub event_handling_needed: *mut Fmi3Boolean,
    pub terminate_simulation: *mut Fmi3Boolean,
    pub early_return: *mut Fmi3Boolean,
    pub last_successful_time: *mut Fmi3Float64,
}

/// `fmi3DoStep`: no events, no early return; `lastSuccessfulTime` is the end
/// of the step, or its start when the model discards it (to StepDiscarded).
///
/// # Safety
/// The out pointers must be NULL or valid for writes.
pub unsafe fn do_step<M: Model>(
    c: Fmi3Instance,
    current: Fmi3Float64,
    h: Fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    out: StepOut,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::DoStep, |core, cx| {
            if out.event_handling_needed.is_null()
                || out.terminate_simulation.is_null()
                || out.early_return.is_null()
                || out.last_successful_time.is_null()
            {
                return Err(Failure::Error("an out-argument is NULL".into()));
            }
            *out.event_handling_needed = false;
            *out.terminate_simulation = false;
            *out.early_return = false;
            *out.last_successful_time = core.time;
            check_step(core.time, core.stop_time, current, h)?;
            match core.model.do_step(current, h, cx) {
                Ok(()) => {
                    core.time = current + h;
                    *out.last_successful_time = core.time;
                    Ok(())
                }
                Err(Failure::Discard(message)) => {
                    core.state = State::StepDiscarded;
                    Err(Failure::Discard(message))
                }
                Err(error) => Err(error),
            }
        })
    }
}

/// `fmi3EnterStepMode`: from Co-Simulation's Event Mode, which this FMU does
/// not have (hasEventMode = false), so the state machine refuses every call.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_step_mode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::EnterStepMode, |core, _| {
            core.state = State::StepMode;
            Ok(())
        })
    }
}
