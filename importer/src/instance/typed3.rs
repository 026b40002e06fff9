//! FMI 3.0's typed getters and setters behind the 2.0-shaped `set_real`/`get_real`/
//! `set_integer`/`get_integer`.
//!
//! 3.0 has one function per type. When every Real is a Float64 (every Integer an Int32)
//! a call is one `fmi3SetFloat64` (`fmi3SetInt32`), as in 2.0. Otherwise each variable is
//! one call of its own type, and the conversion is exact or refused by name: a Float32
//! widens exactly; a value set to a Float32 must be one (the importer does not round what
//! the user gives); integers must fit the variable's type, and values read must fit `i32`
//! (`i64` through `set_integer64`/`get_integer64`, for Int64/UInt32/UInt64 beyond 32 bits).
//!
//! An array variable is one value reference with all its values, row-major (FMI 3.0
//! §2.2.6.2: `nValues` counts values, `nValueReferences` variables): the values given
//! or read for `vrs` must be as many as the description's shapes say.

use super::{same_length, with_buffer, Instance};
use crate::api::{Api, V3};
use crate::{FmiError, Status, Vr};
use model_description::Fmi3Type;

impl Instance<'_> {
    /// The name of the variable on `vr`, for messages.
    fn name_of(&self, vr: Vr) -> String {
        self.fmu
            .description
            .variables()
            .iter()
            .find(|v| v.value_reference == vr)
            .map_or_else(
                || format!("value reference {vr}"),
                |v| format!("\"{}\"", v.name),
            )
    }

    /// The refusal of `function` for the variable on `vr`, for `reason`.
    fn refuse(&self, function: &'static str, vr: Vr, reason: String) -> FmiError {
        FmiError::not_called(function, format!("{} {reason}", self.name_of(vr)))
    }

    /// `Err` naming `function` unless `n` values are what the variables on `vrs` hold: one
    /// each in 2.0 and for scalars, an array's elements (its shape's product) in 3.0.
    pub(super) fn check_values(
        &self,
        function: &'static str,
        vrs: &[Vr],
        n: usize,
    ) -> Result<(), FmiError> {
        let f = match self.api() {
            Api::V3(f) if f.typing.values_of(vrs) != vrs.len() => f,
            _ => return same_length(function, ("value references", vrs.len()), ("values", n)),
        };
        let expected = f.typing.values_of(vrs);
        if expected == n {
            return Ok(());
        }
        let arrays: Vec<String> = (vrs.iter())
            .filter(|&&vr| f.typing.size_of(vr) != 1)
            .map(|&vr| format!("{} {}", self.name_of(vr), f.typing.size_of(vr)))
            .collect();
        Err(FmiError::not_called(
            function,
            format!(
                "{} value references hold {expected} values (arrays: {}) but {n} values were given",
                vrs.len(),
                arrays.join(", ")
            ),
        ))
    }

    /// `Err` naming the first of `vrs` that is a Binary: a 3.0 Binary variable is read as
    /// a String ([`Fmi3Type::Binary`]), but its bytes are no text for `function`.
    pub(super) fn refuse_binary3(
        &self,
        f: &V3,
        function: &'static str,
        vrs: &[Vr],
    ) -> Result<(), FmiError> {
        match vrs
            .iter()
            .find(|&&vr| f.typing.type_of(vr) == Some(Fmi3Type::Binary))
        {
            Some(&vr) => Err(self.refuse(
                function,
                vr,
                "is a Binary variable, which the importer neither sets nor reads".into(),
            )),
            None => Ok(()),
        }
    }

    /// `set_real` of a 3.0 FMU.
    pub(super) fn set_real3(
        &mut self,
        f: &V3,
        vrs: &[Vr],
        values: &[f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi3SetFloat64";
        let set = f.common.fmi3SetFloat64;
        if f.typing.all_float64 {
            // SAFETY: `values` holds the `values.len()` values of the `vrs.len()` value
            // references (`check_values`).
            return self.call(F, |c| unsafe {
                set(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
            });
        }
        let mut status = Status::Ok;
        for (vr, v) in each_variable(f, vrs, values) {
            let s = if f.typing.type_of(*vr) == Some(Fmi3Type::Float32) {
                self.set_float32(f, *vr, v)?
            } else {
                // SAFETY: one value reference and its `v.len()` values.
                self.call(F, |c| unsafe { set(c, vr, 1, v.as_ptr(), v.len()) })?
            };
            status = worst(status, s);
        }
        Ok(status)
    }

    /// Sets the Float32 variable on `vr` to `values`, each exactly a Float32 or refused.
    fn set_float32(&mut self, f: &V3, vr: Vr, values: &[f64]) -> Result<Status, FmiError> {
        const F32: &str = "fmi3SetFloat32";
        with_buffer(values.len(), 0f32, |xs| {
            for (x, &v) in xs.iter_mut().zip(values) {
                *x = v as f32;
                if f64::from(*x) != v && !v.is_nan() {
                    return Err(self.refuse(
                        F32,
                        vr,
                        format!(
                            "is a Float32 and {v} is not one (the nearest is {x}); \
                             the importer does not round the values it is given"
                        ),
                    ));
                }
            }
            let set = f.common.fmi3SetFloat32;
            // SAFETY: one value reference and its `xs.len()` values.
            self.call(F32, |c| unsafe { set(c, &vr, 1, xs.as_ptr(), xs.len()) })
        })
    }

    /// `get_real` of a 3.0 FMU.
    pub(super) fn get_real3(
        &mut self,
        f: &V3,
        vrs: &[Vr],
        values: &mut [f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi3GetFloat64";
        let get = f.common.fmi3GetFloat64;
        if f.typing.all_float64 {
            let n = values.len();
            // SAFETY: `values` has room for the `n` values of the `vrs.len()` value
            // references (`check_values`).
            return self.call(F, |c| unsafe {
                get(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), n)
            });
        }
        let mut status = Status::Ok;
        for (vr, value) in each_variable_mut(f, vrs, values) {
            let n = value.len();
            let s = if f.typing.type_of(*vr) == Some(Fmi3Type::Float32) {
                let get = f.common.fmi3GetFloat32;
                with_buffer(n, 0f32, |xs| {
                    // SAFETY: one value reference and room for its `n` values.
                    let s = self.call("fmi3GetFloat32", |c| unsafe {
                        get(c, vr, 1, xs.as_mut_ptr(), n)
                    })?;
                    for (v, x) in value.iter_mut().zip(xs.iter()) {
                        *v = f64::from(*x);
                    }
                    Ok(s)
                })?
            } else {
                // SAFETY: one value reference and room for its `n` values.
                self.call(F, |c| unsafe { get(c, vr, 1, value.as_mut_ptr(), n) })?
            };
            status = worst(status, s);
        }
        Ok(status)
    }

    /// `set_integer` of a 3.0 FMU.
    pub(super) fn set_integer3(
        &mut self,
        f: &V3,
        vrs: &[Vr],
        values: &[i32],
    ) -> Result<Status, FmiError> {
        if f.typing.all_int32 {
            let (set, n) = (f.common.fmi3SetInt32, values.len());
            // SAFETY: `values` holds the `n` values of the value references (`check_values`).
            return self.call("fmi3SetInt32", |c| unsafe {
                set(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n)
            });
        }
        with_buffer(values.len(), 0, |wide| {
            for (x, &v) in wide.iter_mut().zip(values) {
                *x = v.into();
            }
            self.set_each_integer(f, vrs, wide)
        })
    }

    /// Sets each integer variable on `vrs` (its values in `values`: one, or an array's)
    /// with its own type's setter.
    fn set_each_integer(&mut self, f: &V3, vrs: &[Vr], values: &[i64]) -> Result<Status, FmiError> {
        let mut status = Status::Ok;
        for (vr, v) in each_variable(f, vrs, values) {
            status = worst(status, self.set_one_integer(f, *vr, v)?);
        }
        Ok(status)
    }

    /// `get_integer` of a 3.0 FMU.
    pub(super) fn get_integer3(
        &mut self,
        f: &V3,
        vrs: &[Vr],
        values: &mut [i32],
    ) -> Result<Status, FmiError> {
        if f.typing.all_int32 {
            let (get, n) = (f.common.fmi3GetInt32, values.len());
            // SAFETY: `values` has room for the `n` values of the value references
            // (`check_values`).
            return self.call("fmi3GetInt32", |c| unsafe {
                get(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), n)
            });
        }
        let mut status = Status::Ok;
        for (vr, value) in each_variable_mut(f, vrs, values) {
            let n = value.len();
            let narrow = |xs: &mut [i64]| {
                let (s, function) = self.get_one_integer(f, *vr, xs)?;
                for (value, &v) in value.iter_mut().zip(xs.iter()) {
                    *value = i32::try_from(v).map_err(|_| {
                        let why = format!("= {v}, beyond the 32-bit integers the importer reads");
                        self.refuse(function, *vr, why)
                    })?;
                }
                Ok(s)
            };
            status = worst(status, with_buffer(n, 0, narrow)?);
        }
        Ok(status)
    }

    /// `set_integer` with 64-bit values: each set with its variable's 3.0 type (Int64 and
    /// UInt64 to their full range), `Err` naming one its type cannot hold; FMI 2.0
    /// Integers (and a 3.0 FMU whose integers are all Int32) in one call, of what fits `i32`.
    pub fn set_integer64(&mut self, vrs: &[Vr], values: &[i64]) -> Result<Status, FmiError> {
        self.check_values("fmi2SetInteger", vrs, values.len())?;
        if let Some(f) = self.typed3() {
            return self.set_each_integer(f, vrs, values);
        }
        with_buffer(vrs.len(), 0, |narrow| {
            for ((x, &v), vr) in narrow.iter_mut().zip(values).zip(vrs) {
                *x = i32::try_from(v).map_err(|_| {
                    let why = format!("is a 32-bit integer: {v} does not fit it");
                    let function = match self.api() {
                        Api::V2(_) => "fmi2SetInteger",
                        Api::V3(_) => "fmi3SetInt32",
                    };
                    self.refuse(function, *vr, why)
                })?;
            }
            self.set_integer(vrs, narrow)
        })
    }

    /// `get_integer` with 64-bit values: each read with its variable's 3.0 type (Int64 and
    /// UInt64 to their full range; a UInt64 beyond `i64::MAX` refused by name); FMI 2.0
    /// Integers (and all-Int32 3.0 ones) as `get_integer` reads them, in one call.
    pub fn get_integer64(&mut self, vrs: &[Vr], values: &mut [i64]) -> Result<Status, FmiError> {
        self.check_values("fmi2GetInteger", vrs, values.len())?;
        if let Some(f) = self.typed3() {
            let mut status = Status::Ok;
            for (vr, value) in each_variable_mut(f, vrs, values) {
                status = worst(status, self.get_one_integer(f, *vr, value)?.0);
            }
            return Ok(status);
        }
        with_buffer(vrs.len(), 0, |narrow| {
            let status = self.get_integer(vrs, narrow)?;
            for (value, &x) in values.iter_mut().zip(narrow.iter()) {
                *value = x.into();
            }
            Ok(status)
        })
    }
}

impl<'fmu> Instance<'fmu> {
    /// The 3.0 functions when the FMU's integers are not all Int32 (then each variable
    /// is a call of its own type); `None` for 2.0 and all-Int32 3.0 FMUs.
    fn typed3(&self) -> Option<&'fmu V3> {
        match self.api() {
            Api::V3(f) if !f.typing.all_int32 => Some(f),
            _ => None,
        }
    }
}

/// The arms of [`Instance::set_one_integer`] and [`Instance::get_one_integer`]: one per
/// 3.0 integer type, with its setter, getter and Rust type.
macro_rules! integer_access {
    ($( $variant:ident => $rust:ty, $set:ident, $get:ident; )*) => {
        impl Instance<'_> {
            /// Sets the integer variable on `vr` (its `values`: one, or an array's) with its
            /// type's setter; `Err` if a value does not fit the type.
            fn set_one_integer(&mut self, f: &V3, vr: Vr, values: &[i64]) -> Result<Status, FmiError> {
                let n = values.len();
                match f.typing.type_of(vr) {
                    $(Some(Fmi3Type::$variant) => with_buffer(n, <$rust>::default(), |xs| {
                        const F: &str = stringify!($set);
                        for (x, &value) in xs.iter_mut().zip(values) {
                            *x = <$rust>::try_from(value).map_err(|_| self.refuse(
                                F,
                                vr,
                                format!(concat!("is a ", stringify!($variant), ": {} does not fit it"), value),
                            ))?;
                        }
                        let set = f.common.$set;
                        // SAFETY: one value reference and its `n` values.
                        self.call(F, |c| unsafe { set(c, &vr, 1, xs.as_ptr(), n) })
                    }),)*
                    _ => with_buffer(n, 0i32, |xs| {
                        const F: &str = "fmi3SetInt32";
                        for (x, &value) in xs.iter_mut().zip(values) {
                            *x = i32::try_from(value).map_err(|_| self.refuse(
                                F,
                                vr,
                                format!("is an Int32: {value} does not fit it"),
                            ))?;
                        }
                        let set = f.common.fmi3SetInt32;
                        // SAFETY: one value reference and its `n` values.
                        self.call(F, |c| unsafe { set(c, &vr, 1, xs.as_ptr(), n) })
                    }),
                }
            }

            /// Reads the integer variable on `vr` into `values` (one, or an array's) with its
            /// type's getter, and names the getter; `Err` if a value does not fit `i64` (a
            /// UInt64 beyond it).
            fn get_one_integer(
                &mut self,
                f: &V3,
                vr: Vr,
                values: &mut [i64],
            ) -> Result<(Status, &'static str), FmiError> {
                let n = values.len();
                match f.typing.type_of(vr) {
                    $(Some(Fmi3Type::$variant) => with_buffer(n, <$rust>::default(), |xs| {
                        const F: &str = stringify!($get);
                        let get = f.common.$get;
                        // SAFETY: one value reference and room for its `n` values.
                        let s = self.call(F, |c| unsafe { get(c, &vr, 1, xs.as_mut_ptr(), n) })?;
                        for (value, &x) in values.iter_mut().zip(xs.iter()) {
                            *value = i64::try_from(x).map_err(|_| self.refuse(
                                F,
                                vr,
                                format!("= {x}, beyond the 64-bit signed integers the importer reads"),
                            ))?;
                        }
                        Ok((s, F))
                    }),)*
                    _ => with_buffer(n, 0i32, |xs| {
                        const F: &str = "fmi3GetInt32";
                        let get = f.common.fmi3GetInt32;
                        // SAFETY: one value reference and room for its `n` values.
                        let s = self.call(F, |c| unsafe { get(c, &vr, 1, xs.as_mut_ptr(), n) })?;
                        for (value, &x) in values.iter_mut().zip(xs.iter()) {
                            *value = x.into();
                        }
                        Ok((s, F))
                    }),
                }
            }
        }
    };
}

integer_access! {
    Int8 => i8, fmi3SetInt8, fmi3GetInt8;
    UInt8 => u8, fmi3SetUInt8, fmi3GetUInt8;
    Int16 => i16, fmi3SetInt16, fmi3GetInt16;
    UInt16 => u16, fmi3SetUInt16, fmi3GetUInt16;
    UInt32 => u32, fmi3SetUInt32, fmi3GetUInt32;
    Int64 => i64, fmi3SetInt64, fmi3GetInt64;
    Enumeration => i64, fmi3SetInt64, fmi3GetInt64;
    UInt64 => u64, fmi3SetUInt64, fmi3GetUInt64;
}

/// The worse of two successful statuses.
fn worst(a: Status, b: Status) -> Status {
    if a == Status::Warning || b == Status::Warning {
        Status::Warning
    } else {
        Status::Ok
    }
}

/// Each of `vrs` with its values in `values` (one, or an array's; `values` holds them all,
/// as `check_values` made sure).
fn each_variable<'v, T>(
    f: &'v V3,
    vrs: &'v [Vr],
    values: &'v [T],
) -> impl Iterator<Item = (&'v Vr, &'v [T])> {
    let mut rest = values;
    vrs.iter().map(move |vr| {
        let (own, after) = rest.split_at(f.typing.size_of(*vr).min(rest.len()));
        rest = after;
        (vr, own)
    })
}

/// [`each_variable`] with the values writable.
fn each_variable_mut<'v, T>(
    f: &'v V3,
    vrs: &'v [Vr],
    values: &'v mut [T],
) -> impl Iterator<Item = (&'v Vr, &'v mut [T])> {
    let mut rest = values;
    vrs.iter().map(move |vr| {
        let all = std::mem::take(&mut rest);
        let (own, after) = all.split_at_mut(f.typing.size_of(*vr).min(all.len()));
        rest = after;
        (vr, own)
    })
}
