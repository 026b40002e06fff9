//! What the layer checks of a value reference on every get and set, resolved
//! from the variable table once, when the FMU is built: `fmi2::build` writes one
//! [`Entry`] per value reference into the FMU crate (`ACCESS`), so that an
//! access is an array load and a few comparisons, with no search and no
//! decoding of the table on the path of every value.

use crate::context::Context;
use crate::input_tracks::InputTracks;
use crate::model::{Failure, Model};
use crate::table::{Causality, Variability};

/// The type of value an access function handles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    Real,
    /// Integer and Enumeration variables (both go through fmi2Get/SetInteger).
    Integer,
}

impl Access {
    pub fn name(self) -> &'static str {
        match self {
            Access::Real => "Real",
            Access::Integer => "Integer or Enumeration",
        }
    }
}

/// One value reference, resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    pub vr: u32,
    /// Position of the variable in `Description::variables`.
    pub index: u16,
    /// Position among the variables of the same causality and access, in table
    /// order (input 0, 1, …): where a model keeps its value.
    pub slot: u16,
    pub access: Access,
    pub causality: Causality,
    /// When `fmi2Set*` may set it: each version's state machine has the
    /// states of each kind.
    pub settable: Settable,
    /// The values a set accepts: `min ≤ v ≤ max` (parameters: finite in the
    /// table's range; Integers and Enumerations: their range or items).
    pub min: f64,
    pub max: f64,
    /// NaN and ±inf are accepted too (inputs: the model warns and refuses to
    /// step or evaluate until they are finite).
    pub non_finite: bool,
    /// Every value is accepted (`non_finite` and no range): a set checks
    /// nothing more, one test instead of the range's comparisons.
    pub any: bool,
    /// An input accepting every value (`any`): the bit of its [`Settable`] kind
    /// ([`Settable::bit`]), else 0. A Real set ANDs it with the bits of the kinds
    /// its state allows (one mask per call), so that such a value costs one test.
    /// (Private, set by [`Entry::real`] only: an entry that passes
    /// [`RealGate::gated`] is an input's, which [`Model::set_reals_fast`] relies on.)
    real_gate: u8,
}

/// When a variable may be set, whatever the version's state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Settable {
    /// Outputs and calculated parameters.
    Never,
    /// Fixed parameters: until initialization ends.
    BeforeInitialized,
    /// Tunable parameters and inputs: wherever a Real may be written.
    Writable,
}

impl Settable {
    /// Every kind, for the masks of the states that allow them.
    pub const ALL: [Settable; 3] = [
        Settable::Never,
        Settable::BeforeInitialized,
        Settable::Writable,
    ];

    /// Its bit in `Entry::real_gate` and in a call's mask.
    #[inline(always)]
    pub const fn bit(self) -> u8 {
        1 << self as u8
    }
}

const fn settable(causality: Causality, variability: Variability) -> Settable {
    match (causality, variability) {
        (Causality::Output | Causality::CalculatedParameter, _) => Settable::Never,
        (Causality::Parameter, Variability::Fixed) => Settable::BeforeInitialized,
        _ => Settable::Writable,
    }
}

impl Entry {
    /// A Real variable with the table's `min`/`max` (`None`: unbounded).
    pub const fn real(
        vr: u32,
        index: u16,
        slot: u16,
        causality: Causality,
        variability: Variability,
        min: Option<f64>,
        max: Option<f64>,
    ) -> Entry {
        // Parameters must be finite; inputs may be anything (see `non_finite`).
        let parameter = matches!(causality, Causality::Parameter);
        let unbounded = if parameter { f64::MAX } else { f64::INFINITY };
        let any = !parameter && min.is_none() && max.is_none();
        let settable = settable(causality, variability);
        Entry {
            any,
            real_gate: if any && matches!(causality, Causality::Input) {
                settable.bit()
            } else {
                0
            },
            vr,
            index,
            slot,
            access: Access::Real,
            causality,
            settable,
            min: match min {
                Some(m) => m,
                None => -unbounded,
            },
            max: match max {
                Some(m) => m,
                None => unbounded,
            },
            non_finite: !parameter,
        }
    }

    /// An Integer or Enumeration variable taking `min..=max`.
    pub const fn integer(
        vr: u32,
        index: u16,
        slot: u16,
        causality: Causality,
        variability: Variability,
        min: i32,
        max: i32,
    ) -> Entry {
        Entry {
            vr,
            index,
            slot,
            access: Access::Integer,
            causality,
            settable: settable(causality, variability),
            min: min as f64,
            max: max as f64,
            non_finite: false,
            any: false,
            real_gate: 0,
        }
    }

    /// Whether a set may give it `value`.
    #[inline(always)]
    pub fn accepts(&self, value: f64) -> bool {
        self.any || (value >= self.min && value <= self.max) || (self.non_finite && value.is_nan())
    }
}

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
    /// settable in this state.
    #[inline(always)]
    pub fn gated<M: Model>(self, vr: u32) -> Option<&'static Entry> {
        M::access(vr).filter(|entry| entry.real_gate & self.kinds != 0)
    }
}

/// Where a Model Exchange set records the inputs it sets, when the model
/// continues them between the instants the master sets them.
pub struct TrackedAt<'a> {
    pub tracks: &'a mut InputTracks,
    /// The instance's time.
    pub time: f64,
    /// The instance is in continuous-time mode.
    pub continuous: bool,
}

impl<'a> TrackedAt<'a> {
    /// The instance's input tracks, if it keeps any, at `time` (`continuous`:
    /// in continuous-time mode).
    #[inline(always)]
    pub fn of(tracks: Option<&'a mut InputTracks>, time: f64, continuous: bool) -> Option<Self> {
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
pub fn set_reals<M: Model>(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_are_finite_and_inputs_anything_within_their_range() {
        let p = Entry::real(
            7,
            0,
            0,
            Causality::Parameter,
            Variability::Fixed,
            Some(0.0),
            None,
        );
        assert!(p.accepts(0.0) && p.accepts(1e300));
        assert!(!p.accepts(-1e-300) && !p.accepts(f64::INFINITY) && !p.accepts(f64::NAN));
        let u = Entry::real(
            8,
            1,
            0,
            Causality::Input,
            Variability::Continuous,
            None,
            None,
        );
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -3.0, 1e308] {
            assert!(u.accepts(v), "{v}");
        }
        // (which states each kind means: the versions' `state` tests)
        assert_eq!(p.settable, Settable::BeforeInitialized);
        assert_eq!(u.settable, Settable::Writable);
        assert!(u.any && !p.any);
        // only a Real taking any value skips the range: the gate is its kind's bit
        assert_eq!((u.real_gate, p.real_gate), (Settable::Writable.bit(), 0));
        // an input with a range: no shortcut, NaN and ±inf still accepted
        let r = Entry::real(
            10,
            3,
            1,
            Causality::Input,
            Variability::Continuous,
            Some(0.0),
            Some(1.0),
        );
        assert!(!r.any && r.real_gate == 0 && r.accepts(0.5) && r.accepts(f64::NAN));
        assert!(!r.accepts(-0.1) && !r.accepts(1.5) && !r.accepts(f64::INFINITY));
        let e = Entry::integer(9, 2, 0, Causality::Parameter, Variability::Fixed, 1, 3);
        assert!(!e.any && e.real_gate == 0);
        assert!(e.accepts(1.0) && e.accepts(3.0) && !e.accepts(0.0) && !e.accepts(4.0));
    }
}
