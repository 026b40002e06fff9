//! The Model Exchange functions (FMI 2.0 §3.2): the master's solver sets time,
//! states and inputs, and reads derivatives and event indicators; the model
//! evaluates its equations at that point and never steps itself.

use crate::instance::call;
use crate::model::{Failure, Model};
use crate::state::{Function, State};
use crate::types::*;
use fmu_core::args::exact_array;

fn boolean(b: bool) -> Fmi2Boolean {
    if b {
        FMI2_TRUE
    } else {
        FMI2_FALSE
    }
}

/// The number of continuous states the table declares.
fn states<M: Model>() -> usize {
    M::DESCRIPTION.continuous_states.len()
}

/// The number of event indicators the table declares.
fn indicators<M: Model>() -> usize {
    M::DESCRIPTION.event_indicators.len()
}

/// `fmi2EnterEventMode`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_event_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::EnterEventMode, |core, _| {
            core.state = State::EventMode;
            Ok(())
        })
    }
}

/// `fmi2NewDiscreteStates`: one step of the event iteration.
///
/// # Safety
/// `info` must be NULL or valid for writes.
pub unsafe fn new_discrete_states<M: Model>(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::NewDiscreteStates, |core, cx| {
            if info.is_null() {
                return Err(Failure::Error("fmi2EventInfo is NULL".into()));
            }
            let update = core.model.new_discrete_states(core.time, cx)?;
            *info = Fmi2EventInfo {
                new_discrete_states_needed: boolean(update.new_discrete_states_needed),
                terminate_simulation: boolean(update.terminate_simulation),
                nominals_of_continuous_states_changed: boolean(
                    update.nominals_of_continuous_states_changed,
                ),
                values_of_continuous_states_changed: boolean(
                    update.values_of_continuous_states_changed,
                ),
                next_event_time_defined: boolean(update.next_event_time.is_some()),
                next_event_time: update.next_event_time.unwrap_or(0.0),
            };
            Ok(())
        })
    }
}

/// `fmi2EnterContinuousTimeMode`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_continuous_time_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::EnterContinuousTimeMode, |core, _| {
            core.state = State::ContinuousTimeMode;
            Ok(())
        })
    }
}

/// `fmi2CompletedIntegratorStep`: the model asks for neither an event nor the
/// end of the simulation; it runs the checks that need not run at every
/// evaluation (and may warn).
///
/// # Safety
/// The output pointers must be NULL or valid for writes.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Fmi2Component,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate_simulation: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::CompletedIntegratorStep, |core, cx| {
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return Err(Failure::Error(
                    "enterEventMode or terminateSimulation is NULL".into(),
                ));
            }
            core.inputs_to_now(cx)?;
            core.model.completed_integrator_step(core.time, cx);
            *enter_event_mode = FMI2_FALSE;
            *terminate_simulation = FMI2_FALSE;
            Ok(())
        })
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn set_time<M: Model>(c: Fmi2Component, time: Fmi2Real) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SetTime, |core, _| {
            if !time.is_finite() {
                return Err(Failure::Error(format!("time = {time} is not finite")));
            }
            core.time = time;
            core.model.set_time(time);
            Ok(())
        })
    }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// `x` must be NULL or hold `nx` elements.
pub unsafe fn set_continuous_states<M: Model>(
    c: Fmi2Component,
    x: *const Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract; x is only read.
    unsafe {
        call::<M>(c, Function::SetContinuousStates, |core, _| {
            let x = exact_array(x as *mut Fmi2Real, nx, states::<M>(), "x")?;
            core.model.set_continuous_states(x)
        })
    }
}

/// `fmi2GetDerivatives`.
///
/// # Safety
/// `dx` must be NULL or hold `nx` elements.
pub unsafe fn get_derivatives<M: Model>(
    c: Fmi2Component,
    dx: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetDerivatives, |core, cx| {
            core.inputs_to_now(cx)?;
            let dx = exact_array(dx, nx, states::<M>(), "derivatives")?;
            core.model.derivatives(dx)
        })
    }
}

/// `fmi2GetEventIndicators`.
///
/// # Safety
/// `z` must be NULL or hold `ni` elements.
pub unsafe fn get_event_indicators<M: Model>(
    c: Fmi2Component,
    z: *mut Fmi2Real,
    ni: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetEventIndicators, |core, cx| {
            core.inputs_to_now(cx)?;
            let z = exact_array(z, ni, indicators::<M>(), "eventIndicators")?;
            core.model.event_indicators(z)
        })
    }
}

/// `fmi2GetContinuousStates`.
///
/// # Safety
/// `x` must be NULL or hold `nx` elements.
pub unsafe fn get_continuous_states<M: Model>(
    c: Fmi2Component,
    x: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetContinuousStates, |core, _| {
            let x = exact_array(x, nx, states::<M>(), "x")?;
            core.model.continuous_states(x);
            Ok(())
        })
    }
}

/// `fmi2GetNominalsOfContinuousStates`: the `nominal` of each state variable
/// in the table.
///
/// # Safety
/// `nominals` must be NULL or hold `nx` elements.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: Fmi2Component,
    nominals: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetNominalsOfContinuousStates, |_, _| {
            let out = exact_array(nominals, nx, states::<M>(), "x_nominal")?;
            fmu_core::args::nominals::<M>(out);
            Ok(())
        })
    }
}
