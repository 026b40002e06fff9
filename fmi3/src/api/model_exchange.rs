//! The Model Exchange functions (FMI 3.0 §3.2), and the discrete-state and
//! size queries both interfaces have: the master's solver sets time, states
//! and inputs and reads derivatives and event indicators; the model evaluates
//! its equations at that point and never steps itself.

use crate::instance::call;
use crate::state::{Function, State};
use crate::types::*;
use fmu_core::args::{exact_array, nominals};
use fmu_core::{Failure, Model};

fn states<M: Model>() -> usize {
    M::DESCRIPTION.continuous_states.len()
}

fn indicators<M: Model>() -> usize {
    M::DESCRIPTION.event_indicators.len()
}

/// The out-arguments of `fmi3UpdateDiscreteStates`.
pub struct DiscreteStatesOut {
    pub discrete_states_need_update: *mut Fmi3Boolean,
    pub terminate_simulation: *mut Fmi3Boolean,
    pub nominals_of_continuous_states_changed: *mut Fmi3Boolean,
    pub values_of_continuous_states_changed: *mut Fmi3Boolean,
    pub next_event_time_defined: *mut Fmi3Boolean,
    pub next_event_time: *mut Fmi3Float64,
}

impl DiscreteStatesOut {
    fn any_null(&self) -> bool {
        self.discrete_states_need_update.is_null()
            || self.terminate_simulation.is_null()
            || self.nominals_of_continuous_states_changed.is_null()
            || self.values_of_continuous_states_changed.is_null()
            || self.next_event_time_defined.is_null()
            || self.next_event_time.is_null()
    }
}

/// `fmi3UpdateDiscreteStates`: one step of the event iteration.
///
/// # Safety
/// The out pointers must be NULL or valid for writes.
pub unsafe fn update_discrete_states<M: Model>(
    c: Fmi3Instance,
    out: DiscreteStatesOut,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::UpdateDiscreteStates, |core, cx| {
            if out.any_null() {
                return Err(Failure::Error("an out-argument is NULL".into()));
            }
            let update = core.model.new_discrete_states(core.time, cx)?;
            *out.discrete_states_need_update = update.new_discrete_states_needed;
            *out.terminate_simulation = update.terminate_simulation;
            *out.nominals_of_continuous_states_changed =
                update.nominals_of_continuous_states_changed;
            *out.values_of_continuous_states_changed = update.values_of_continuous_states_changed;
            *out.next_event_time_defined = update.next_event_time.is_some();
            *out.next_event_time = update.next_event_time.unwrap_or(0.0);
            Ok(())
        })
    }
}

/// `fmi3GetNumberOfContinuousStates` (`event_indicators` false) and
/// `fmi3GetNumberOfEventIndicators`: the table's counts.
///
/// # Safety
/// `n` must be NULL or valid for writes.
pub unsafe fn get_number_of<M: Model>(
    c: Fmi3Instance,
    event_indicators: bool,
    n: *mut usize,
) -> Fmi3Status {
    let (function, count) = if event_indicators {
        (Function::GetNumberOfEventIndicators, indicators::<M>())
    } else {
        (Function::GetNumberOfContinuousStates, states::<M>())
    };
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, function, |_, _| {
            if n.is_null() {
                return Err(Failure::Error("the out-argument is NULL".into()));
            }
            *n = count;
            Ok(())
        })
    }
}

/// `fmi3EnterContinuousTimeMode`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_continuous_time_mode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::EnterContinuousTimeMode, |core, _| {
            core.state = State::ContinuousTimeMode;
            Ok(())
        })
    }
}

/// `fmi3CompletedIntegratorStep`: the model asks for neither an event nor the
/// end of the simulation; it runs the checks that need not run at every
/// evaluation (and may warn).
///
/// # Safety
/// The out pointers must be NULL or valid for writes.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Fmi3Instance,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    enter_event_mode: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
) -> Fmi3Status {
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
            *enter_event_mode = false;
            *terminate_simulation = false;
            Ok(())
        })
    }
}

/// `fmi3SetTime`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn set_time<M: Model>(c: Fmi3Instance, time: Fmi3Float64) -> Fmi3Status {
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

/// `fmi3SetContinuousStates`.
///
/// # Safety
/// `x` must be NULL or hold `nx` elements.
pub unsafe fn set_continuous_states<M: Model>(
    c: Fmi3Instance,
    x: *const Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract; x is only read.
    unsafe {
        call::<M>(c, Function::SetContinuousStates, |core, _| {
            let x = exact_array(x as *mut Fmi3Float64, nx, states::<M>(), "continuousStates")?;
            core.model.set_continuous_states(x)
        })
    }
}

/// `fmi3GetContinuousStateDerivatives`.
///
/// # Safety
/// `dx` must be NULL or hold `nx` elements.
pub unsafe fn get_continuous_state_derivatives<M: Model>(
    c: Fmi3Instance,
    dx: *mut Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetContinuousStateDerivatives, |core, cx| {
            core.inputs_to_now(cx)?;
            let dx = exact_array(dx, nx, states::<M>(), "derivatives")?;
            core.model.derivatives(dx)
        })
    }
}

/// `fmi3GetEventIndicators`.
///
/// # Safety
/// `z` must be NULL or hold `ni` elements.
pub unsafe fn get_event_indicators<M: Model>(
    c: Fmi3Instance,
    z: *mut Fmi3Float64,
    ni: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetEventIndicators, |core, cx| {
            core.inputs_to_now(cx)?;
            let z = exact_array(z, ni, indicators::<M>(), "eventIndicators")?;
            core.model.event_indicators(z)
        })
    }
}

/// `fmi3GetContinuousStates`.
///
/// # Safety
/// `x` must be NULL or hold `nx` elements.
pub unsafe fn get_continuous_states<M: Model>(
    c: Fmi3Instance,
    x: *mut Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetContinuousStates, |core, _| {
            let x = exact_array(x, nx, states::<M>(), "continuousStates")?;
            core.model.continuous_states(x);
            Ok(())
        })
    }
}

/// `fmi3GetNominalsOfContinuousStates`: the `nominal` of each state variable.
///
/// # Safety
/// `nominals` must be NULL or hold `nx` elements.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: Fmi3Instance,
    out: *mut Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetNominalsOfContinuousStates, |_, _| {
            nominals::<M>(exact_array(out, nx, states::<M>(), "nominals")?);
            Ok(())
        })
    }
}
