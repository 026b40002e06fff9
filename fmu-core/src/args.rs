//! The checks of a C call's arguments that every version's layer makes the
//! same way: strings, the `(vr, value)` arrays of a get/set, the exact arrays
//! of Model Exchange, and the value references of a get/set against the
//! model's resolved table entries, with the messages of a refusal.

use crate::access::{Access, Entry};
use crate::logger::{Category, Logger};
use crate::model::{Failure, Model};
use crate::table::{Causality, Kind, Variable};
use std::ffi::{c_char, CStr};

/// More values than any sane master asks for in one call; a larger count is
/// taken for a corrupted argument rather than read past the arrays' end.
pub const MAX_VALUES_PER_CALL: usize = 1 << 20;

/// A C string argument, or `None` for NULL.
///
/// # Safety
/// `p` must be NULL or point to a NUL-terminated string.
pub unsafe fn text<'a>(p: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    if p.is_null() {
        None
    } else {
        // SAFETY: per the contract.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy())
    }
}

/// The arrays `(vr[0..n], value[0..n])` of a get/set call.
///
/// # Safety
/// Non-NULL pointers must point to at least `n` elements.
#[inline(always)]
pub unsafe fn arrays<'a, T>(
    vr: *const u32,
    n: usize,
    values: *mut T,
) -> Result<(&'a [u32], &'a mut [T]), String> {
    if n == 0 {
        return Ok((&[], &mut []));
    }
    if n > MAX_VALUES_PER_CALL {
        return Err(format!(
            "nvr = {n} is implausibly large (corrupted argument?)"
        ));
    }
    if vr.is_null() {
        return Err("vr[] is NULL".into());
    }
    if values.is_null() {
        return Err("value[] is NULL".into());
    }
    // SAFETY: non-NULL, and the caller guarantees n elements.
    Ok(unsafe {
        (
            std::slice::from_raw_parts(vr, n),
            std::slice::from_raw_parts_mut(values, n),
        )
    })
}

/// The array `x[0..n]` of a Model Exchange call, which must hold exactly the
/// `expected` elements the table declares (`what` names it in messages).
///
/// # Safety
/// A non-NULL pointer must point to at least `n` elements.
#[inline(always)]
pub unsafe fn exact_array<'a, T>(
    x: *mut T,
    n: usize,
    expected: usize,
    what: &str,
) -> Result<&'a mut [T], String> {
    if n != expected {
        return Err(format!(
            "{what}: n = {n}, but the FMU has {expected} (modelDescription.xml)"
        ));
    }
    if n == 0 {
        return Ok(&mut []);
    }
    if x.is_null() {
        return Err(format!("{what}[] is NULL"));
    }
    // SAFETY: non-NULL, and the caller guarantees n elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(x, n) })
}

// The checks below run for every value of every get/set call: each is a few
// comparisons inline, answering yes or no (nothing to pass back through
// memory), and the message of a refusal is built out of line.

/// The entry of `vr` if it is a variable of the type `access` handles.
#[inline(always)]
pub fn find<M: Model>(vr: u32, access: Access) -> Option<&'static Entry> {
    M::access(vr).filter(|e| e.access == access)
}

#[cold]
#[inline(never)]
pub fn unknown_reference(vr: u32, access: Access) -> String {
    format!(
        "unknown value reference {vr}: no {} variable has it",
        access.name()
    )
}

#[cold]
#[inline(never)]
/// Why `entry` cannot be set in the state named `state` (`exit_initialization`:
/// the C name of the version's function that ends initialization).
pub fn not_settable<M: Model>(entry: &Entry, state: &str, exit_initialization: &str) -> String {
    let name = M::variable(entry).name;
    match entry.causality {
        Causality::Output => format!("{name} is an output and cannot be set"),
        Causality::CalculatedParameter => {
            format!("{name} is a calculated parameter: the model computes it, it cannot be set")
        }
        Causality::Parameter => {
            format!("{name} is a fixed parameter: it can be set only before {exit_initialization}")
        }
        Causality::Input => format!("{name} cannot be set in state {state}"),
    }
}

#[cold]
#[inline(never)]
pub fn refused<M: Model>(entry: &Entry, value: f64) -> String {
    let variable = M::variable(entry);
    let name = variable.name;
    match variable.kind {
        Kind::Enumeration { type_name, .. } => {
            let items = M::DESCRIPTION
                .enumeration(type_name)
                .map(|e| e.item_list())
                .unwrap_or_default();
            format!("{name} = {value} is not an item of {type_name}: {items}")
        }
        Kind::Integer { min, max, .. } => {
            format!("{name} = {value} is outside its range {min}..{max}")
        }
        Kind::Real { .. } if !value.is_finite() => {
            format!("{name} = {value} is not a finite number")
        }
        Kind::Real { .. } if value < entry.min => {
            format!("{name} = {value} is below its minimum {}", entry.min)
        }
        Kind::Real { .. } => format!("{name} = {value} is above its maximum {}", entry.max),
    }
}

/// `fmiXSetDebugLogging`'s categories: switches every category (`n` = 0) or
/// the `n` named ones on or off; an unknown name is refused with the known ones.
///
/// # Safety
/// `categories` must be NULL or hold `n` pointers to NULL or NUL-terminated strings.
pub unsafe fn set_categories(
    logger: &mut Logger,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> Result<(), String> {
    if n == 0 {
        logger.set_all(on);
        return Ok(());
    }
    if categories.is_null() || n > MAX_VALUES_PER_CALL {
        return Err(format!(
            "categories[] is NULL or nCategories = {n} is implausible"
        ));
    }
    // SAFETY: non-NULL, and the caller guarantees n elements.
    for &p in unsafe { std::slice::from_raw_parts(categories, n) } {
        // SAFETY: per the contract.
        let name = unsafe { text(p) }.ok_or_else(|| "a category name is NULL".to_string())?;
        let category = Category::from_name(&name).ok_or_else(|| {
            let known: Vec<_> = Category::ALL.iter().map(|c| c.name()).collect();
            format!(
                "unknown log category '{name}' (known: {})",
                known.join(", ")
            )
        })?;
        logger.set(category, on);
    }
    Ok(())
}

/// The `nominal` of each continuous state variable in the table, in order
/// (`out` holds one per state; 1 where the table has none).
pub fn nominals<M: Model>(out: &mut [f64]) {
    let table = M::DESCRIPTION;
    for (n, s) in out.iter_mut().zip(table.continuous_states) {
        // (Description::check made sure every state has one)
        *n = match table.by_name(s.state) {
            Some(Variable {
                kind: Kind::Real {
                    nominal: Some(v), ..
                },
                ..
            }) => *v,
            _ => 1.0,
        };
    }
}

/// That a communication step from `current` by `h` may be taken by an
/// instance at `time` with `stop` time: `h` finite and > 0, `current` the end
/// of the previous step, the step not past `stop`.
pub fn check_step(time: f64, stop: Option<f64>, current: f64, h: f64) -> Result<(), Failure> {
    // (NaN fails both comparisons)
    if !(h > 0.0 && h <= f64::MAX) {
        return Err(Failure::Error(format!(
            "communicationStepSize = {h} must be finite and > 0"
        )));
    }
    let tolerance = 1e-9 * time.abs().max(1.0);
    let offset = (current - time).abs();
    if offset.is_nan() || offset > tolerance {
        return Err(Failure::Error(format!(
            "currentCommunicationPoint = {current} does not follow the previous step, which ended at t = {time}"
        )));
    }
    if let Some(stop) = stop {
        if current + h > stop + 1e-9 * stop.abs().max(1.0) {
            return Err(Failure::Error(format!(
                "the step to t = {} goes past stopTime = {stop}",
                current + h
            )));
        }
    }
    Ok(())
}
