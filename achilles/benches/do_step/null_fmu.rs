//! C functions that return at once, to measure what the bench loop and an indirect
//! C call cost alone. They are the only C entry points of the bench and cannot panic
//! (the bench's set-up code, which may, lives in `do_step.rs`).

use super::Component;
use std::ffi::c_int;

/// An `fmi2DoStep` that does nothing.
pub unsafe extern "C" fn do_step(_: Component, _: f64, _: f64, _: c_int) -> c_int {
    0
}

/// An `fmi2GetReal` that writes zeros.
pub unsafe extern "C" fn get_real(
    _: Component,
    _: *const u32,
    n: usize,
    values: *mut f64,
) -> c_int {
    // SAFETY: the caller passes `n` writable values.
    unsafe { std::slice::from_raw_parts_mut(values, n).fill(0.0) };
    0
}

/// Stand-ins for the Model Exchange functions of an FMU that has none: they
/// fail (fmi2Error), so a loop that calls them reports it.
pub unsafe extern "C" fn set_time(_: Component, _: f64) -> c_int {
    3
}

/// See [`set_time`].
pub unsafe extern "C" fn set_states(_: Component, _: *const f64, _: usize) -> c_int {
    3
}

/// See [`set_time`].
pub unsafe extern "C" fn get_derivatives(_: Component, _: *mut f64, _: usize) -> c_int {
    3
}
