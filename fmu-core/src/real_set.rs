//! One Real set (fmi2SetReal, fmi3SetFloat64) over the entry table: the state's
//! [`RealGate`], checked once per call, and the loop that hands each run of values
//! passing its one test to [`Model::set_reals_fast`], the rest to the version's full
//! checks ([`set_values`], on an instance that is a [`Target`]). Above `access` (the
//! table) and `model` (the trait), so neither imports it.

use crate::access::{Entry, Settable};
use crate::context::Context;
use crate::input_tracks::InputTracks;
use crate::model::{Failure, Model};
use crate::table::Causality;

/// What a Real set checks of its values in one state, once per call: the bits
/// ([`Settable::bit`]) of the kinds of variable the state lets it set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RealGate {
    kinds: u8,
}

impl RealGate {
    /// The gate of a state where a variable of kind `k` may be set iff `allowed(k)`
    /// (the version's state machine answers).
    #[inline(always)]
    pub fn new(allowed: impl Fn(Settable) -> bool) -> Self {
        // (a variable never settable never passes, whatever `allowed` says)
        let kinds = Settable::ALL
            .iter()
            .filter(|k| **k != Settable::Never && allowed(**k))
            .fold(0, |mask, k| mask | k.bit());
        Self { kinds }
    }

    /// The entry of `vr` if a set may give it `value`: in one test when the
    /// entry takes every value (`Entry::real_gate`) and the state allows its
    /// kind, the same answer the full checks give (such an entry is a Real that
    /// accepts `value`); otherwise `checked(vr, value)`, the version's full
    /// checks with their messages.
    #[inline(always)]
    pub fn entry<M: Model>(
        self,
        vr: u32,
        value: f64,
        checked: impl FnOnce(u32, f64) -> Result<&'static Entry, Failure>,
    ) -> Result<&'static Entry, Failure> {
        match self.gated::<M>(vr) {
            Some(entry) => Ok(entry),
            None => checked(vr, value),
        }
    }

    /// The entry of `vr` if the one test passes: an input taking every value,
    /// settable in this state. (An unknown value reference's table entry,
    /// [`Entry::UNKNOWN`], has no gate bits: the one test refuses it too.)
    #[inline(always)]
    pub fn gated<M: Model>(self, vr: u32) -> Option<&'static Entry> {
        M::table_entry(vr).filter(|entry| entry.real_gate & self.kinds != 0)
    }
}

/// An instance's parts that a Real set touches, borrowed apart: its model, its
/// input tracks (if it keeps any), its time and its state.
pub type Parts<'a, M, S> = (&'a mut M, Option<&'a mut InputTracks>, f64, &'a S);

/// An instance a Real set runs on: each version's `Core`, of state type `S`.
pub trait Target<M: Model, S: Copy + PartialEq> {
    /// Continuous-time mode, where the inputs a set gives are recorded on the tracks.
    const CONTINUOUS: S;
    fn parts(&mut self) -> Parts<'_, M, S>;
}

/// A Real set of `values` to `vrs` on instance `core`: `set_reals` with the
/// gate of its state (`gate`) and the version's full checks (`checked`, which
/// reads the state from the instance: the loop then has a register more).
#[inline(always)]
pub fn set_values<M: Model, S: Copy + PartialEq, C: Target<M, S>>(
    core: &mut C,
    (vrs, values): (&[u32], &[f64]),
    gate: impl Fn(S) -> RealGate,
    checked: impl Fn(u32, f64, S) -> Result<&'static Entry, Failure>,
    cx: &mut Context,
) -> Result<(), Failure> {
    let (model, inputs, time, state) = core.parts();
    let at = TrackedAt::of(inputs, time, *state == C::CONTINUOUS);
    let gate = gate(*state);
    set_reals(
        model,
        at,
        vrs,
        values,
        gate,
        |r, v| checked(r, v, *state),
        cx,
    )
}

/// Where a Model Exchange set records the inputs it sets, when the model
/// continues them between the instants the master sets them.
struct TrackedAt<'a> {
    tracks: &'a mut InputTracks,
    /// The instance's time.
    time: f64,
    /// The instance is in continuous-time mode.
    continuous: bool,
}

impl<'a> TrackedAt<'a> {
    /// The instance's input tracks, if it keeps any, at `time` (`continuous`:
    /// in continuous-time mode).
    #[inline(always)]
    fn of(tracks: Option<&'a mut InputTracks>, time: f64, continuous: bool) -> Option<Self> {
        tracks.map(|tracks| Self {
            tracks,
            time,
            continuous,
        })
    }
}

/// The values of one Real set, in order. Without input tracks, each run of
/// values that pass `gate`'s one test is handed to [`Model::set_reals_fast`]
/// in one call (a loop without calls, where the model does once per run what
/// each value's set would repeat); every other value, and with tracks every
/// value, is checked by `checked` where the gate does not answer (the
/// version's full checks, with their messages), set by [`Model::set_real`]
/// and, an input's, recorded on the tracks. The first refusal ends the call,
/// the values before it set.
#[inline(always)]
fn set_reals<M: Model>(
    model: &mut M,
    at: Option<TrackedAt>,
    vrs: &[u32],
    values: &[f64],
    gate: RealGate,
    checked: impl Fn(u32, f64) -> Result<&'static Entry, Failure>,
    cx: &mut Context,
) -> Result<(), Failure> {
    let Some(at) = at else {
        let mut k = 0;
        loop {
            let run = vrs[k..].iter().zip(&values[k..]);
            k += model.set_reals_fast(run.map_while(|(r, v)| Some((gate.gated::<M>(*r)?, *v))));
            let (Some(&r), Some(&v)) = (vrs.get(k), values.get(k)) else {
                return Ok(());
            };
            model.set_real(gate.entry::<M>(r, v, &checked)?, v, cx)?;
            k += 1;
        }
    };
    for (r, v) in vrs.iter().zip(values) {
        let entry = gate.entry::<M>(*r, *v, &checked)?;
        model.set_real(entry, *v, cx)?;
        if entry.causality == Causality::Input {
            at.tracks.record(entry, *v, at.time, at.continuous);
        }
    }
    Ok(())
}
