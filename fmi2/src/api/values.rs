//! `fmi2Get*` and `fmi2Set*`: every value is checked against its resolved
//! table entry (type, the states it may be set in, range) before the model
//! sees it.

use crate::access::{Access, Entry};
use crate::instance::{call, Core};
use crate::model::{Failure, Model};
use crate::state::{settable_states, Function, State};
use crate::table::Causality;
use crate::types::*;
use fmu_core::args::{arrays, find, not_settable, refused, unknown_reference};
use fmu_core::real_set::{self, Parts, RealGate, Target};

/// `fmi2GetReal`.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn get_real<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetReal, |core, cx| {
            core.inputs_to_now(cx)?;
            let (vrs, values) = arrays(vr, nvr, value)?;
            for (r, v) in vrs.iter().zip(values.iter_mut()) {
                let Some(entry) = find::<M>(*r, Access::Real) else {
                    return Err(unknown_reference(*r, Access::Real).into());
                };
                *v = core.model.get_real(entry)?;
            }
            Ok(())
        })
    }
}

/// `fmi2GetInteger` (Integer and Enumeration variables).
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn get_integer<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetInteger, |core, _| {
            let (vrs, values) = arrays(vr, nvr, value)?;
            for (r, v) in vrs.iter().zip(values.iter_mut()) {
                let Some(entry) = find::<M>(*r, Access::Integer) else {
                    return Err(unknown_reference(*r, Access::Integer).into());
                };
                *v = core.model.get_integer(entry)?;
            }
            Ok(())
        })
    }
}

/// `fmi2GetBoolean`, `fmi2GetString`, `fmi2SetBoolean`, `fmi2SetString`: the
/// layer has no variables of these types, so any value reference is unknown.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn no_such_type<M: Model, T>(
    c: Fmi2Component,
    function: Function,
    type_name: &'static str,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut T,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, function, |_, _| {
            let (vrs, _) = arrays(vr, nvr, value)?;
            match vrs.first() {
                Some(r) => Err(Failure::Error(format!(
                    "unknown value reference {r}: the model has no {type_name} variables"
                ))),
                None => Ok(()),
            }
        })
    }
}

/// The entry of `vr` (of type `access`) if a set may give it `value` in `state`:
/// known, settable in this state, a value the table accepts. Integers are checked
/// as the f64 they convert to exactly. (Out of line: a Real set calls it only
/// where [`RealGate::entry`]'s one test does not answer.)
#[inline(never)]
fn settable<M: Model>(
    vr: Fmi2ValueReference,
    access: Access,
    value: f64,
    state: State,
) -> Result<&'static Entry, Failure> {
    let Some(entry) = find::<M>(vr, access) else {
        return Err(unknown_reference(vr, access).into());
    };
    if !settable_states(entry.settable).contains(state) {
        return Err(not_settable::<M>(entry, state.name(), "fmi2ExitInitializationMode").into());
    }
    if !entry.accepts(value) {
        return Err(refused::<M>(entry, value).into());
    }
    Ok(entry)
}

/// The [`RealGate`] of `state`: the kinds of variable its sets may set.
#[inline(always)]
fn real_gate(state: State) -> RealGate {
    RealGate::new(|kind| settable_states(kind).contains(state))
}

/// The instance as `fmi2SetReal` sets it.
impl<M: Model> Target<M, State> for Core<M> {
    const CONTINUOUS: State = State::ContinuousTimeMode;
    fn parts(&mut self) -> Parts<'_, M, State> {
        let inputs = self.inputs.as_mut();
        (&mut self.model, inputs, self.time, &self.state)
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn set_real<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract; the values are only read.
    unsafe {
        call::<M>(c, Function::SetReal, |core, cx| {
            let (vrs, values) = arrays(vr, nvr, value as *mut Fmi2Real)?;
            let checked = |r, v, state| settable::<M>(r, Access::Real, v, state);
            real_set::set_values(core, (vrs, values), real_gate, checked, cx)
        })
    }
}

/// `fmi2SetInteger` (Integer and Enumeration variables).
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn set_integer<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: forwarded contract; the values are only read.
    unsafe {
        call::<M>(c, Function::SetInteger, |core, cx| {
            let (vrs, values) = arrays(vr, nvr, value as *mut Fmi2Integer)?;
            for (r, v) in vrs.iter().zip(values.iter()) {
                let entry = settable::<M>(*r, Access::Integer, f64::from(*v), core.state)?;
                core.model.set_integer(entry, *v, cx)?;
            }
            Ok(())
        })
    }
}

/// What `fmi2SetRealInputDerivatives` accepts: first derivatives, finite, of inputs.
#[inline(always)]
fn derivative_acceptable(entry: &Entry, order: i32, value: f64) -> bool {
    entry.causality == Causality::Input && order == 1 && value.is_finite()
}

#[cold]
#[inline(never)]
fn derivative_refused<M: Model>(entry: &Entry, order: i32, value: f64) -> String {
    let name = M::variable(entry).name;
    if entry.causality != Causality::Input {
        format!("{name} is not an input")
    } else if order != 1 {
        format!(
            "order {order} for {name}: only first derivatives are supported (canInterpolateInputs, maxOutputDerivativeOrder = 0)"
        )
    } else {
        format!("the derivative of {name} = {value} is not finite")
    }
}

/// `fmi2SetRealInputDerivatives` (Co-Simulation): first derivatives of Real
/// inputs, used to ramp the inputs over the next steps.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract; arrays are only read.
    unsafe {
        call::<M>(c, Function::SetRealInputDerivatives, |core, _| {
            let (vrs, values) = arrays(vr, nvr, value as *mut Fmi2Real)?;
            if nvr > 0 && order.is_null() {
                return Err(Failure::Error("order[] is NULL".into()));
            }
            let orders = if nvr > 0 {
                std::slice::from_raw_parts(order, nvr)
            } else {
                &[]
            };
            for ((r, v), o) in vrs.iter().zip(values.iter()).zip(orders) {
                let Some(entry) = find::<M>(*r, Access::Real) else {
                    return Err(unknown_reference(*r, Access::Real).into());
                };
                if !derivative_acceptable(entry, *o, *v) {
                    return Err(derivative_refused::<M>(entry, *o, *v).into());
                }
                core.model.set_real_input_derivative(entry, *v)?;
            }
            Ok(())
        })
    }
}
