//! `fmi3GetFMUState`, `fmi3SetFMUState`, `fmi3FreeFMUState` and their
//! serialization: a saved state is a copy of the instance's model and its
//! place in the 3.0 state machine, owned by the instance until freed. The
//! layout, the copy and the checks are `fmu_core::fmu_state`'s (as FMI 2.0's),
//! with this layer's magic and the instantiation token: neither a 2.0 state's
//! bytes nor another build's are taken.

use crate::instance::{call, Core};
use crate::state::{Function, Interface, State};
use crate::types::*;
use fmu_core::fmu_state::{self as saved, Format, Target};
use fmu_core::{Failure, Model};

/// This layer's marks on a serialized state of the instance with `token`.
fn format(token: &str) -> Format<'_> {
    Format {
        magic: b"FMI3FMUs",
        id: token,
        id_name: "instantiationToken",
        argument: "FMUState",
        size_function: "fmi3SerializedFMUStateSize",
    }
}

/// The state saved as `code`, if an instance of `interface` can be in it and
/// continue from it (not Fatal).
fn state_from_code(code: u16, interface: Interface) -> Option<State> {
    State::ALL.into_iter().find(|s| {
        *s as u16 == code && s.interface().is_none_or(|i| i == interface) && *s != State::Fatal
    })
}

/// `fmi3GetFMUState`.
///
/// # Safety
/// `state` must be NULL or valid for reads and writes.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::GetFmuState, |core, _| {
            let snapshot = core.snapshot();
            core.snapshots.store(&format(&core.token), state, snapshot)
        })
    }
}

/// `fmi3SetFMUState`: the instance returns to the saved state, its place in
/// the state machine included.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn set_fmu_state<M: Model>(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SetFmuState, |core, _| {
            let snapshot = core.snapshots.owned(&format(&core.token), state)?.clone();
            core.model = snapshot.model;
            core.time = snapshot.time;
            core.state = snapshot.state;
            core.inputs = snapshot.inputs;
            Ok(())
        })
    }
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// `state` must be NULL or valid for reads and writes.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::FreeFmuState, |core, _| {
            core.snapshots.free(&format(&core.token), state)
        })
    }
}

/// The bytes of the owned state `state`.
fn serialized<M: Model>(core: &Core<M>, state: Fmi3FmuState) -> Result<Vec<u8>, String> {
    let format = format(&core.token);
    let snapshot = core.snapshots.owned(&format, state)?;
    Ok(saved::serialize(&format, snapshot, snapshot.state as u16))
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// `size` must be NULL or valid for writes.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SerializedFmuStateSize, |core, _| {
            if size.is_null() {
                return Err(Failure::Error("size is NULL".into()));
            }
            *size = serialized(core, state)?.len();
            Ok(())
        })
    }
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
/// `bytes` must be NULL or hold `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    bytes: *mut u8,
    size: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::SerializeFmuState, |core, _| {
            if bytes.is_null() {
                return Err(Failure::Error("serializedState is NULL".into()));
            }
            let data = serialized(core, state)?;
            saved::copy_out(&format(&core.token), &data, bytes, size)
        })
    }
}

/// `fmi3DeserializeFMUState`: a new FMU state of this instance (or the one
/// `*state` already is) from bytes `fmi3SerializeFMUState` wrote.
///
/// # Safety
/// `bytes` must be NULL or hold `size` bytes; `state` NULL or valid.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Function::DeserializeFmuState, |core, _| {
            let interface = core.interface;
            let from = |code| state_from_code(code, interface);
            let model_exchange = interface == Interface::ModelExchange;
            let target = Target::new(&core.model, model_exchange, interface.name(), &from);
            let format = format(&core.token);
            core.snapshots
                .restore(&format, target, (bytes, size), state)
        })
    }
}
