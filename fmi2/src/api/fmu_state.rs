//! `fmi2GetFMUstate`, `fmi2SetFMUstate`, `fmi2FreeFMUstate` and their
//! serialization: a saved state is a copy of the instance's model and its place
//! in the state machine, owned by the instance until freed. The layout, the
//! copy and the checks are `fmu_core::fmu_state`'s, shared with FMI 3.0.

use crate::instance::call;
use crate::model::{Failure, Model};
use crate::state::{Function, Interface, State};
use crate::types::*;
use fmu_core::fmu_state::{self as saved, Format, Target};

/// This layer's marks on a serialized state.
fn format<M: Model>() -> Format<'static> {
    Format {
        magic: b"FMI2FMUs",
        id: M::GUID,
        id_name: "GUID",
        argument: "FMUstate",
        size_function: "fmi2SerializedFMUstateSize",
    }
}

/// The state saved as `code`, if an instance of `interface` can be in it and
/// continue from it (not Fatal, not in the middle of a step).
fn state_from_code(code: u16, interface: Interface) -> Option<State> {
    State::ALL.into_iter().find(|s| {
        *s as u16 == code
            && s.interface().is_none_or(|i| i == interface)
            && !matches!(s, State::Fatal | State::StepInProgress)
    })
}

/// `fmi2GetFMUstate`.
///
/// # Safety
/// `state` must be NULL or valid for reads and writes.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetFmuState, |core, _| {
            let snapshot = core.snapshot();
            core.snapshots.store(&format::<M>(), state, snapshot)
        })
    }
}

/// `fmi2SetFMUstate`: the instance returns to the saved state, including its
/// place in the state machine (so a failed or terminated run can resume).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SetFmuState, |core, _| {
            let snapshot = core.snapshots.owned(&format::<M>(), state)?.clone();
            core.model = snapshot.model;
            core.time = snapshot.time;
            core.last_successful_time = snapshot.last_successful_time;
            core.state = snapshot.state;
            core.inputs = snapshot.inputs;
            Ok(())
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` must be NULL or valid for reads and writes.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::FreeFmuState, |core, _| {
            core.snapshots.free(&format::<M>(), state)
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` must be NULL or valid for writes.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SerializedFmuStateSize, |core, _| {
            if size.is_null() {
                return Err(Failure::Error("size is NULL".into()));
            }
            *size = serialized::<M>(core, state)?.len();
            Ok(())
        })
    }
}

/// The bytes of the owned state `state`.
fn serialized<M: Model>(
    core: &crate::instance::Core<M>,
    state: Fmi2FmuState,
) -> Result<Vec<u8>, String> {
    let format = format::<M>();
    let snapshot = core.snapshots.owned(&format, state)?;
    Ok(saved::serialize(&format, snapshot, snapshot.state as u16))
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `bytes` must be NULL or hold `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SerializeFmuState, |core, _| {
            if bytes.is_null() {
                return Err(Failure::Error("serializedState is NULL".into()));
            }
            let data = serialized::<M>(core, state)?;
            saved::copy_out(&format::<M>(), &data, bytes as *mut u8, size)
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// `bytes` must be NULL or hold `size` bytes; `state` NULL or valid.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::DeSerializeFmuState, |core, _| {
            let interface = core.interface;
            let from = |code| state_from_code(code, interface);
            let model_exchange = interface == Interface::ModelExchange;
            let target = Target::new(&core.model, model_exchange, interface.name(), &from);
            let format = format::<M>();
            core.snapshots
                .restore(&format, target, (bytes as *const u8, size), state)
        })
    }
}
