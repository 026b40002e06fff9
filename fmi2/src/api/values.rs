//! `fmi2Get*` and `fmi2Set*`: every value is checked against its resolved
//! table entry (type, the states it may be set in, range) before the model
//! sees it.

use crate::access::{Access, Entry, Settable};
use crate::context::Context;
use crate::instance::call;
use crate::model::{Failure, Model};
use crate::state::{settable_states, Function, State};
use crate::table::Causality;
use crate::types::*;
use fmu_core::args::{arrays, find, not_settable, refused, unknown_reference};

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

/// What a Real set checks of its values in one state, once per call.
#[derive(Clone, Copy)]
struct RealGate {
    state: State,
    /// The bits ([`Settable::bit`]) of the kinds of variable `state` lets a set set.
    kinds: u8,
}

impl RealGate {
    #[inline(always)]
    fn new(state: State) -> Self {
        let kinds = Settable::ALL
            .iter()
            .filter(|k| settable_states(**k).contains(state))
            .fold(0, |mask, k| mask | k.bit());
        Self { state, kinds }
    }

    /// [`settable`] of a Real value, in one test when its entry takes every
    /// value and `kinds` holds its kind: the same answer, since such an entry
    /// is a Real and accepts `value`.
    #[inline(always)]
    fn entry<M: Model>(
        self,
        vr: Fmi2ValueReference,
        value: f64,
    ) -> Result<&'static Entry, Failure> {
        match M::access(vr) {
            Some(entry) if entry.real_gate & self.kinds != 0 => Ok(entry),
            _ => settable::<M>(vr, Access::Real, value, self.state),
        }
    }
}

/// The values of an `fmi2SetReal` without input tracks, each checked and set.
/// (Out of line, so that the loop keeps its pointers in registers.)
#[inline(never)]
fn set_reals<M: Model>(
    model: &mut M,
    vrs: &[Fmi2ValueReference],
    values: &[Fmi2Real],
    gate: RealGate,
    cx: &mut Context,
) -> Result<(), Failure> {
    for (r, v) in vrs.iter().zip(values) {
        let entry = gate.entry::<M>(*r, *v)?;
        model.set_real(entry, *v, cx)?;
    }
    Ok(())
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
            // (the state and the tracks depend on the call only: one loop each)
            let state = core.state;
            let gate = RealGate::new(state);
            let Some(tracks) = core.inputs.as_mut() else {
                return set_reals(&mut core.model, vrs, values, gate, cx);
            };
            let pairs = vrs.iter().zip(values.iter());
            // (Model Exchange, when the model continues its inputs)
            let continuous = state == State::ContinuousTimeMode;
            for (r, v) in pairs {
                let entry = gate.entry::<M>(*r, *v)?;
                core.model.set_real(entry, *v, cx)?;
                if entry.causality == Causality::Input {
                    tracks.record(entry, *v, core.time, continuous);
                }
            }
            Ok(())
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
