//! FMU states: get, set, free, serialize and deserialize (`fmi2…FMUstate`, `fmi3…FMUState`).

use super::{FmuState, Instance};
use crate::api::Api;
use crate::{FmiError, Status};
use std::ffi::c_void;
use std::ptr;

impl Instance<'_> {
    /// `fmi2GetFMUstate`/`fmi3GetFMUState`: saves the instance's state in a new FMU state.
    pub fn get_fmu_state(&mut self) -> Result<FmuState, FmiError> {
        let mut pointer: *mut c_void = ptr::null_mut();
        let p = &mut pointer as *mut *mut c_void;
        // SAFETY (both): `pointer` is a writable FMU state set to NULL: allocate a new one.
        match self.api() {
            Api::V2(f) => self.call("fmi2GetFMUstate", |c| unsafe {
                (f.common.fmi2GetFMUstate)(c, p)
            }),
            Api::V3(f) => self.call("fmi3GetFMUState", |c| unsafe {
                (f.common.fmi3GetFMUState)(c, p)
            }),
        }?;
        Ok(self.track(pointer))
    }

    /// Records a state the FMU allocated for this instance.
    fn track(&mut self, pointer: *mut c_void) -> FmuState {
        self.states.push(pointer);
        FmuState {
            pointer,
            instance: self.id,
        }
    }

    /// `Err` unless `state` is a live state of this instance.
    fn check_state(&self, function: &'static str, state: &FmuState) -> Result<(), FmiError> {
        if state.instance == self.id && self.states.contains(&state.pointer) {
            Ok(())
        } else {
            Err(FmiError::not_called(
                function,
                format!("the FMU state is not one of instance \"{}\"", self.name),
            ))
        }
    }

    /// `fmi2SetFMUstate`/`fmi3SetFMUState`: restores a state saved by this instance.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<Status, FmiError> {
        let s = state.pointer;
        // SAFETY (both): a live state of this instance.
        match self.api() {
            Api::V2(f) => {
                self.check_state("fmi2SetFMUstate", state)?;
                self.call("fmi2SetFMUstate", |c| unsafe {
                    (f.common.fmi2SetFMUstate)(c, s)
                })
            }
            Api::V3(f) => {
                self.check_state("fmi3SetFMUState", state)?;
                self.call("fmi3SetFMUState", |c| unsafe {
                    (f.common.fmi3SetFMUState)(c, s)
                })
            }
        }
    }

    /// `fmi2FreeFMUstate`/`fmi3FreeFMUState`.
    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<Status, FmiError> {
        let api = self.api();
        let function = match api {
            Api::V2(_) => "fmi2FreeFMUstate",
            Api::V3(_) => "fmi3FreeFMUState",
        };
        self.check_state(function, &state)?;
        // Forgotten whatever the outcome: a failed free must not be retried in `drop`.
        self.states.retain(|&p| p != state.pointer);
        let mut pointer = state.pointer;
        let p = &mut pointer as *mut *mut c_void;
        // SAFETY (both): a live state of this instance, not used again.
        self.call(function, |c| match api {
            Api::V2(f) => unsafe { (f.common.fmi2FreeFMUstate)(c, p) },
            Api::V3(f) => unsafe { (f.common.fmi3FreeFMUState)(c, p) },
        })
    }

    /// `…SerializedFMUstateSize` + `…SerializeFMUstate`: the state as bytes.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>, FmiError> {
        let api = self.api();
        let (size_function, function) = match api {
            Api::V2(_) => ("fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate"),
            Api::V3(_) => ("fmi3SerializedFMUStateSize", "fmi3SerializeFMUState"),
        };
        self.check_state(size_function, state)?;
        let s = state.pointer;
        let mut size = 0usize;
        let size_p = &mut size as *mut usize;
        // SAFETY (both): a live state of this instance; `size` is writable.
        self.call(size_function, |c| match api {
            Api::V2(f) => unsafe { (f.common.fmi2SerializedFMUstateSize)(c, s, size_p) },
            Api::V3(f) => unsafe { (f.common.fmi3SerializedFMUStateSize)(c, s, size_p) },
        })?;
        let mut bytes = vec![0u8; size];
        let b = bytes.as_mut_ptr();
        // SAFETY (both): `bytes` holds `size` writable bytes.
        self.call(function, |c| match api {
            Api::V2(f) => unsafe { (f.common.fmi2SerializeFMUstate)(c, s, b.cast(), size) },
            Api::V3(f) => unsafe { (f.common.fmi3SerializeFMUState)(c, s, b, size) },
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate`/`fmi3DeserializeFMUState`: a new FMU state from bytes of
    /// [`serialize_fmu_state`](Self::serialize_fmu_state).
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, FmiError> {
        let mut pointer: *mut c_void = ptr::null_mut();
        let p = &mut pointer as *mut *mut c_void;
        let (b, n) = (bytes.as_ptr(), bytes.len());
        // SAFETY (both): `bytes` holds `n` readable bytes; `pointer` is NULL: allocate.
        match self.api() {
            Api::V2(f) => self.call("fmi2DeSerializeFMUstate", |c| unsafe {
                (f.common.fmi2DeSerializeFMUstate)(c, b.cast(), n, p)
            }),
            Api::V3(f) => self.call("fmi3DeserializeFMUState", |c| unsafe {
                (f.common.fmi3DeserializeFMUState)(c, b, n, p)
            }),
        }?;
        Ok(self.track(pointer))
    }
}
