//! FMU states as both layers keep them: a saved state ([`Snapshot`]) is a
//! copy of the instance's model and its place in the layer's state machine,
//! owned by the instance until freed ([`Snapshots`]); its serialized bytes
//! have one layout, marked by the layer's magic and its description's
//! identity (2.0's GUID, 3.0's instantiationToken), so that a state of another
//! build or of the other version's layer is refused with the reason.
//!
//! Layout: magic (8 bytes), identity length (u32) and bytes, time and last
//! successful time (f64), the state code (u16), the model's bytes, the
//! continuous input tracks and their length (u32), all little-endian.

use crate::input_tracks::InputTracks;
use crate::model::{Failure, Model};
use std::ffi::c_void;
use std::ptr;

/// A saved FMU state: the model and where the instance was, `S` being the
/// layer's state-machine state.
#[derive(Clone)]
pub struct Snapshot<M, S> {
    pub model: M,
    pub time: f64,
    pub last_successful_time: f64,
    pub state: S,
    pub inputs: Option<InputTracks>,
}

/// What one layer's serialized states and messages are marked with.
pub struct Format<'a> {
    /// The first bytes of every serialized state of the layer.
    pub magic: &'a [u8; 8],
    /// The description's identity, checked on deserialization.
    pub id: &'a str,
    /// Its name in messages ("GUID", "instantiationToken").
    pub id_name: &'a str,
    /// The C name of the FMU-state argument ("FMUstate", "FMUState").
    pub argument: &'a str,
    /// The C name of the size function, for a too-small buffer's message.
    pub size_function: &'a str,
}

/// Writes `snapshot` whose state machine's state has code `code`.
pub fn serialize<M: Model, S>(format: &Format, snapshot: &Snapshot<M, S>, code: u16) -> Vec<u8> {
    let mut out = Vec::with_capacity(256);
    out.extend_from_slice(format.magic);
    out.extend_from_slice(&(format.id.len() as u32).to_le_bytes());
    out.extend_from_slice(format.id.as_bytes());
    out.extend_from_slice(&snapshot.time.to_le_bytes());
    out.extend_from_slice(&snapshot.last_successful_time.to_le_bytes());
    out.extend_from_slice(&code.to_le_bytes());
    snapshot.model.serialize(&mut out);
    // The continuous inputs of Model Exchange last, with their length after
    // them, so that the model's data keep their place.
    let start = out.len();
    InputTracks::serialize(snapshot.inputs.as_ref(), &mut out);
    let length = (out.len() - start) as u32;
    out.extend_from_slice(&length.to_le_bytes());
    out
}

/// What [`deserialize`] restores into: a copy of the instance's model, its
/// (empty) input tracks, and the state a code stands for where an instance
/// of `interface` can continue from it.
pub struct Target<'a, M, S> {
    pub template: &'a M,
    pub inputs: Option<InputTracks>,
    pub interface: &'a str,
    pub state: &'a dyn Fn(u16) -> Option<S>,
}

impl<'a, M: Model, S> Target<'a, M, S> {
    /// The target of an instance whose model is `model`, instantiated for the
    /// interface named `interface` (`model_exchange`: Model Exchange), whose
    /// state codes `state` decodes: the model's input tracks as a new
    /// instance of that interface has them.
    pub fn new(
        model: &'a M,
        model_exchange: bool,
        interface: &'a str,
        state: &'a dyn Fn(u16) -> Option<S>,
    ) -> Self {
        Self {
            template: model,
            inputs: crate::input_tracks::for_model::<M>(model_exchange),
            interface,
            state,
        }
    }
}

/// Reads what [`serialize`] wrote for `format`, every part checked.
pub fn deserialize<M: Model, S>(
    format: &Format,
    target: Target<M, S>,
    bytes: &[u8],
) -> Result<Snapshot<M, S>, String> {
    let bad = |what: &str| format!("the serialized FMU state is invalid: {what}");
    let rest = bytes
        .strip_prefix(format.magic.as_slice())
        .ok_or_else(|| bad("it does not start with the FMU state marker"))?;
    let (len, rest) = rest
        .split_first_chunk::<4>()
        .ok_or_else(|| bad("truncated"))?;
    let len = u32::from_le_bytes(*len) as usize;
    let (id, rest) = rest
        .split_at_checked(len)
        .ok_or_else(|| bad(&format!("truncated {}", format.id_name)))?;
    if id != format.id.as_bytes() {
        return Err(bad(&format!(
            "it was saved by a different build of the FMU ({} differs)",
            format.id_name
        )));
    }
    let (time, rest) = rest
        .split_first_chunk::<8>()
        .ok_or_else(|| bad("truncated"))?;
    let (last, rest) = rest
        .split_first_chunk::<8>()
        .ok_or_else(|| bad("truncated"))?;
    let (code, rest) = rest
        .split_first_chunk::<2>()
        .ok_or_else(|| bad("truncated"))?;
    let state = (target.state)(u16::from_le_bytes(*code)).ok_or_else(|| {
        bad(&format!(
            "it holds no state a {} instance can continue from",
            target.interface
        ))
    })?;
    let (time, last) = (f64::from_le_bytes(*time), f64::from_le_bytes(*last));
    if !(time.is_finite() && last.is_finite()) {
        return Err(bad("its time is not finite"));
    }
    let (model_data, tracks) = split_tracks(rest).ok_or_else(|| bad("truncated input values"))?;
    let mut inputs = target.inputs;
    InputTracks::deserialize(inputs.as_mut(), tracks).map_err(|e| bad(&e))?;
    let mut model = target.template.clone();
    model.deserialize(model_data).map_err(|e| bad(&e))?;
    Ok(Snapshot {
        model,
        time,
        last_successful_time: last,
        state,
        inputs,
    })
}

/// The model's bytes and the input tracks' bytes, by the length at the end.
fn split_tracks(rest: &[u8]) -> Option<(&[u8], &[u8])> {
    let (rest, length) = rest.split_last_chunk::<4>()?;
    let length = u32::from_le_bytes(*length) as usize;
    rest.split_at_checked(rest.len().checked_sub(length)?)
}

/// The FMU states an instance handed out and has not freed: only these are
/// accepted back (a freed or foreign pointer is refused without being
/// dereferenced), and all are freed with the instance.
pub struct Snapshots<M, S>(Vec<*mut Snapshot<M, S>>);

// The raw snapshot pointers are owned by the instance and never shared.
unsafe impl<M: Send, S: Send> Send for Snapshots<M, S> {}

impl<M, S> Default for Snapshots<M, S> {
    fn default() -> Self {
        Self(Vec::new())
    }
}

impl<M, S> Drop for Snapshots<M, S> {
    fn drop(&mut self) {
        self.clear();
    }
}

impl<M, S> Snapshots<M, S> {
    /// Frees every state still owned.
    pub fn clear(&mut self) {
        for ptr in self.0.drain(..) {
            // SAFETY: every pointer in the list came from Box::into_raw and
            // was removed from the list when freed individually.
            drop(unsafe { Box::from_raw(ptr) });
        }
    }

    /// The owned state behind `state`, or why not.
    pub fn owned(&self, format: &Format, state: *mut c_void) -> Result<&Snapshot<M, S>, String> {
        let ptr = state as *mut Snapshot<M, S>;
        if !ptr.is_null() && self.0.contains(&ptr) {
            // SAFETY: an owned snapshot is a live Box allocation of ours.
            Ok(unsafe { &*ptr })
        } else {
            Err(format!(
                "{} {state:p} is not a live FMU state of this instance",
                format.argument
            ))
        }
    }

    /// Stores `snapshot` in `*slot` (the Get and Deserialize functions): in
    /// place if it already holds one of ours.
    ///
    /// # Safety
    /// `slot` must be NULL or valid for reads and writes.
    pub unsafe fn store(
        &mut self,
        format: &Format,
        slot: *mut *mut c_void,
        snapshot: Snapshot<M, S>,
    ) -> Result<(), Failure> {
        if slot.is_null() {
            return Err(Failure::Error(format!("{} is NULL", format.argument)));
        }
        // SAFETY: per the contract.
        let existing = unsafe { *slot } as *mut Snapshot<M, S>;
        if !existing.is_null() && self.0.contains(&existing) {
            // SAFETY: an owned snapshot is a live Box allocation of ours.
            unsafe { *existing = snapshot };
        } else {
            let raw = Box::into_raw(Box::new(snapshot));
            self.0.push(raw);
            // SAFETY: per the contract.
            unsafe { *slot = raw as *mut c_void };
        }
        Ok(())
    }

    /// Frees `*slot` (the Free function); a NULL `*slot` is nothing to free.
    ///
    /// # Safety
    /// `slot` must be NULL or valid for reads and writes.
    pub unsafe fn free(&mut self, format: &Format, slot: *mut *mut c_void) -> Result<(), Failure> {
        if slot.is_null() {
            return Err(Failure::Error(format!("{} is NULL", format.argument)));
        }
        // SAFETY: per the contract.
        let state = unsafe { *slot };
        if state.is_null() {
            return Ok(());
        }
        let ptr = self.owned(format, state)? as *const Snapshot<M, S> as *mut Snapshot<M, S>;
        self.0.retain(|p| *p != ptr);
        // SAFETY: it was owned, and is no longer listed.
        drop(unsafe { Box::from_raw(ptr) });
        // SAFETY: per the contract.
        unsafe { *slot = ptr::null_mut() };
        Ok(())
    }
}

impl<M: Model, S> Snapshots<M, S> {
    /// The Deserialize function: the master's `size` bytes at `bytes` read
    /// back into `target`, and stored in `*slot` as [`Self::store`] does.
    ///
    /// # Safety
    /// `bytes` must be NULL or valid for `size` bytes of reads; `slot` NULL
    /// or valid for reads and writes.
    pub unsafe fn restore(
        &mut self,
        format: &Format,
        target: Target<M, S>,
        (bytes, size): (*const u8, usize),
        slot: *mut *mut c_void,
    ) -> Result<(), Failure> {
        // SAFETY: per the contract.
        let data = unsafe { copy_in(format, bytes, size, slot) }?;
        let snapshot = deserialize(format, target, data)?;
        // SAFETY: per the contract.
        unsafe { self.store(format, slot, snapshot) }
    }
}

/// Writes `data` to the master's buffer `bytes` of `size` bytes (the
/// Serialize function), refusing a NULL or too small one.
///
/// # Safety
/// `bytes` must be NULL or valid for `size` bytes of writes.
pub unsafe fn copy_out(
    format: &Format,
    data: &[u8],
    bytes: *mut u8,
    size: usize,
) -> Result<(), Failure> {
    if bytes.is_null() {
        return Err(Failure::Error("serializedState is NULL".into()));
    }
    if size < data.len() {
        return Err(Failure::Error(format!(
            "size = {size} is smaller than the {} bytes {} reported",
            data.len(),
            format.size_function
        )));
    }
    // SAFETY: per the contract, and data.len() <= size.
    unsafe { ptr::copy_nonoverlapping(data.as_ptr(), bytes, data.len()) };
    Ok(())
}

/// The master's serialized state (the Deserialize function), refusing a NULL
/// or implausibly large one.
///
/// # Safety
/// `bytes` must be NULL or valid for `size` bytes of reads, for `'a`.
unsafe fn copy_in<'a>(
    format: &Format,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> Result<&'a [u8], Failure> {
    if bytes.is_null() || slot.is_null() {
        return Err(Failure::Error(format!(
            "serializedState or {} is NULL",
            format.argument
        )));
    }
    if size > (1 << 30) {
        return Err(Failure::Error(format!(
            "size = {size} is implausibly large"
        )));
    }
    // SAFETY: per the contract.
    Ok(unsafe { std::slice::from_raw_parts(bytes, size) })
}
