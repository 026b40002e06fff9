//! `fmi3Get*` and `fmi3Set*`. Every value is checked against its resolved
//! table entry (type, the states it may be set in, range) before the model
//! sees it. FMI 3.0 splits the table's integers: `Int32` variables go through
//! `fmi3GetInt32`/`fmi3SetInt32`, `Enumeration`s through the `Int64`
//! functions. `fmi3GetFloat64` also answers `time` ([`TIME_VR`]) and the
//! event-indicator locals the 3.0 description declares ([`event_indicator_vr`]).

use crate::instance::{call, call_named, Core};
use crate::state::{settable_states, Function, State, States};
use crate::types::*;
use crate::{event_indicator_vr, TIME_VR};
use fmu_core::access::{Access, Entry};
use fmu_core::args::{arrays, find, not_settable, refused, unknown_reference};
use fmu_core::real_set::{self, Parts, RealGate, Target};
use fmu_core::table::Kind;
use fmu_core::{Failure, Model};

/// Scalar variables only: `nValues` must equal `nValueReferences`.
#[inline(always)]
fn scalar_values(nvr: usize, n_values: usize) -> Result<(), Failure> {
    if n_values == nvr {
        Ok(())
    } else {
        Err(not_scalars(nvr, n_values))
    }
}

// (cold and out of line: the setters' success path then returns without
// building a Result the status is matched from)
#[cold]
#[inline(never)]
fn not_scalars(nvr: usize, n_values: usize) -> Failure {
    Failure::Error(format!(
        "nValues = {n_values}, but the {nvr} value references are all scalars (expected nValues = {nvr})"
    ))
}

/// The value reference of a table-declared Float64 the 3.0 layer adds:
/// `time`, or event indicator `i`.
enum Extra {
    Time,
    Indicator(usize),
}

fn extra<M: Model>(vr: Fmi3ValueReference) -> Option<Extra> {
    let table = M::DESCRIPTION;
    if vr == TIME_VR {
        return Some(Extra::Time);
    }
    let first = event_indicator_vr(table, 0);
    let i = vr.checked_sub(first)? as usize;
    (i < table.event_indicators.len()).then_some(Extra::Indicator(i))
}

/// The value of `time` or of an event indicator.
fn extra_value<M: Model>(
    core: &mut Core<M>,
    which: Extra,
    indicators: &mut Option<Vec<f64>>,
) -> Result<f64, Failure> {
    match which {
        Extra::Time => Ok(core.time),
        Extra::Indicator(i) => {
            if indicators.is_none() {
                let mut z = vec![0.0; M::DESCRIPTION.event_indicators.len()];
                core.model.event_indicators(&mut z)?;
                *indicators = Some(z);
            }
            Ok(indicators.as_ref().map_or(0.0, |z| z[i]))
        }
    }
}

/// `fmi3GetFloat64`.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` and `n_values` elements.
pub unsafe fn get_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut Fmi3Float64,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetFloat64, |core, cx| {
            scalar_values(nvr, n_values)?;
            core.inputs_to_now(cx)?;
            let (vrs, values) = arrays(vr, nvr, value)?;
            // (the indicators are evaluated once per call, if asked for)
            let mut indicators = None;
            for (r, v) in vrs.iter().zip(values.iter_mut()) {
                *v = match find::<M>(*r, Access::Real) {
                    Some(entry) => core.model.get_real(entry)?,
                    None => match extra::<M>(*r) {
                        Some(which) => extra_value(core, which, &mut indicators)?,
                        None => return Err(unknown_reference(*r, Access::Real).into()),
                    },
                };
            }
            Ok(())
        })
    }
}

/// The entry of `vr` if it is an integer variable of the kind the function
/// handles (`enumeration`: the Int64 functions; else the Int32 ones).
#[inline(always)]
fn integer_entry<M: Model>(
    vr: Fmi3ValueReference,
    enumeration: bool,
) -> Result<&'static Entry, Failure> {
    let entry = find::<M>(vr, Access::Integer)
        .filter(|e| matches!(M::variable(e).kind, Kind::Enumeration { .. }) == enumeration);
    entry.ok_or_else(|| {
        let what = if enumeration {
            "Enumeration (fmi3GetInt64/fmi3SetInt64)"
        } else {
            "Int32"
        };
        Failure::Error(format!(
            "unknown value reference {vr}: no {what} variable has it"
        ))
    })
}

/// `fmi3GetInt32` (`enumeration` false) and `fmi3GetInt64` (Enumerations).
///
/// # Safety
/// Non-NULL arrays must hold `nvr` and `n_values` elements.
pub unsafe fn get_integer<M: Model, T: From<i32>>(
    c: Fmi3Instance,
    enumeration: bool,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    n_values: usize,
) -> Fmi3Status {
    let function = if enumeration {
        Function::GetInt64
    } else {
        Function::GetInt32
    };
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, function, |core, _| {
            scalar_values(nvr, n_values)?;
            let (vrs, values) = arrays(vr, nvr, value)?;
            for (r, v) in vrs.iter().zip(values.iter_mut()) {
                *v = T::from(
                    core.model
                        .get_integer(integer_entry::<M>(*r, enumeration)?)?,
                );
            }
            Ok(())
        })
    }
}

/// The getters and setters of the types the FMU has no variables of
/// (`name`: the C function, `type_name`: its type): any value reference is unknown.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` elements.
pub unsafe fn no_such_type<M: Model>(
    c: Fmi3Instance,
    set: bool,
    name: &'static str,
    type_name: &'static str,
    vr: *const Fmi3ValueReference,
    nvr: usize,
) -> Fmi3Status {
    let function = if set {
        Function::SetOtherType
    } else {
        Function::GetOtherType
    };
    // SAFETY: forwarded contract.
    unsafe {
        call_named::<M>(c, function, name, |_, _| {
            if nvr > 0 && vr.is_null() {
                return Err(Failure::Error("valueReferences[] is NULL".into()));
            }
            match (nvr > 0).then(|| *vr) {
                Some(r) => Err(Failure::Error(format!(
                    "unknown value reference {r}: the model has no {type_name} variables"
                ))),
                None => Ok(()),
            }
        })
    }
}

/// The entry `entry` if a set with the function of mask `mask` may give it
/// `value` in `state`.
#[inline(always)]
fn settable<M: Model>(
    entry: &'static Entry,
    mask: States,
    value: f64,
    state: State,
) -> Result<&'static Entry, Failure> {
    if !settable_states(entry.settable, mask).contains(state) {
        return Err(not_settable::<M>(entry, state.name(), "fmi3ExitInitializationMode").into());
    }
    if !entry.accepts(value) {
        return Err(refused::<M>(entry, value).into());
    }
    Ok(entry)
}

/// The entry of Float64 `vr` if a set may give it `value` in `state`, every
/// check made with its message. (Out of line: a set calls it only where
/// [`RealGate::entry`]'s one test does not answer.)
#[inline(never)]
fn float64_settable<M: Model>(
    vr: Fmi3ValueReference,
    value: f64,
    state: State,
) -> Result<&'static Entry, Failure> {
    let Some(entry) = find::<M>(vr, Access::Real) else {
        return Err(Failure::Error(match extra::<M>(vr) {
            Some(_) => {
                format!("value reference {vr} is time or an event indicator: it cannot be set")
            }
            None => unknown_reference(vr, Access::Real),
        }));
    };
    settable::<M>(entry, Function::SetFloat64.allowed(), value, state)
}

/// The [`RealGate`] of `state`: the kinds of variable fmi3SetFloat64 may set in it.
#[inline(always)]
fn real_gate(state: State) -> RealGate {
    let mask = Function::SetFloat64.allowed();
    RealGate::new(|kind| settable_states(kind, mask).contains(state))
}

/// The instance as `fmi3SetFloat64` sets it.
impl<M: Model> Target<M, State> for Core<M> {
    const CONTINUOUS: State = State::ContinuousTimeMode;
    fn parts(&mut self) -> Parts<'_, M, State> {
        let inputs = self.inputs.as_mut();
        (&mut self.model, inputs, self.time, &self.state)
    }
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// Non-NULL arrays must hold `nvr` and `n_values` elements.
pub unsafe fn set_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const Fmi3Float64,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract; the values are only read.
    unsafe {
        call::<M>(c, Function::SetFloat64, |core, cx| {
            scalar_values(nvr, n_values)?;
            let (vrs, values) = arrays(vr, nvr, value as *mut Fmi3Float64)?;
            real_set::set_values(core, (vrs, values), real_gate, float64_settable::<M>, cx)
        })
    }
}

/// `fmi3SetInt32` (`enumeration` false) and `fmi3SetInt64` (Enumerations; a
/// value outside i32 is refused by the range check of its items).
///
/// # Safety
/// Non-NULL arrays must hold `nvr` and `n_values` elements.
pub unsafe fn set_integer<M: Model, T: Copy + Into<i64>>(
    c: Fmi3Instance,
    enumeration: bool,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const T,
    n_values: usize,
) -> Fmi3Status {
    let function = if enumeration {
        Function::SetInt64
    } else {
        Function::SetInt32
    };
    // SAFETY: forwarded contract; the values are only read.
    unsafe {
        call::<M>(c, function, |core, cx| {
            scalar_values(nvr, n_values)?;
            let (vrs, values) = arrays(vr, nvr, value as *mut T)?;
            for (r, v) in vrs.iter().zip(values.iter()) {
                let wide: i64 = (*v).into();
                let entry = integer_entry::<M>(*r, enumeration)?;
                // (i64 → f64 is exact within every i32 range the check compares to)
                let entry = settable::<M>(entry, function.allowed(), wide as f64, core.state)?;
                let narrow = i32::try_from(wide).map_err(|_| refused::<M>(entry, wide as f64))?;
                core.model.set_integer(entry, narrow, cx)?;
            }
            Ok(())
        })
    }
}
