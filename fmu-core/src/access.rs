//! What the layer checks of a value reference on every get and set, resolved
//! from the variable table once, when the FMU is built: `fmi2::build` writes one
//! [`Entry`] per value reference into the FMU crate (`ACCESS`), so that an
//! access is an array load and a few comparisons, with no search and no
//! decoding of the table on the path of every value.

use crate::table::{Causality, Variability};

/// The type of value an access function handles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    Real,
    /// Integer and Enumeration variables (both go through fmi2Get/SetInteger).
    Integer,
    /// No variable has the value reference ([`Entry::UNKNOWN`]): no access
    /// function finds it.
    Unknown,
}

impl Access {
    pub fn name(self) -> &'static str {
        match self {
            Access::Real => "Real",
            Access::Integer => "Integer or Enumeration",
            Access::Unknown => "unknown",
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
    /// (Crate-private, set by [`Entry::real`] only: an entry that passes
    /// `RealGate::gated` is an input's, which `Model::set_reals_fast` relies on.)
    pub(crate) real_gate: u8,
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
    /// The entry of a value reference no variable has, in the holes of the
    /// generated table: found by no access function (`Access::Unknown`), never
    /// settable, `real_gate` 0, so that a Real set's one test refuses it
    /// without a test of its own ([`crate::Model::table_entry`]).
    pub const UNKNOWN: Entry = Entry {
        vr: u32::MAX,
        index: u16::MAX,
        slot: u16::MAX,
        access: Access::Unknown,
        causality: Causality::Output,
        settable: Settable::Never,
        min: f64::NAN,
        max: f64::NAN,
        non_finite: false,
        any: false,
        real_gate: 0,
    };

    /// Whether a variable has this entry's value reference (not [`Entry::UNKNOWN`]).
    #[inline(always)]
    pub fn known(&self) -> bool {
        self.access != Access::Unknown
    }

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
        assert!(u.known() && p.known() && e.known());
    }

    #[test]
    fn the_unknown_entry_is_found_and_set_by_nothing() {
        let n = Entry::UNKNOWN;
        assert!(!n.known() && n.access != Access::Real && n.access != Access::Integer);
        // no state's gate passes it, and no range accepts a value
        assert_eq!((n.real_gate, n.settable), (0, Settable::Never));
        for v in [0.0, 1.0, f64::NAN, f64::INFINITY] {
            assert!(!n.accepts(v), "{v}");
        }
    }
}
