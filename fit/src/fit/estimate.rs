//! One fitted parameter as reported: SI value, 95 % interval, unit, and the
//! thesis' display unit (N/mm, N.s/mm).

use achilles_model::names;
use serde::Serialize;

/// What a fitted quantity is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quantity {
    /// Muscle damping b (Eqn 4.10).
    B,
    /// Muscle stiffness k2 (Eqn 4.10).
    K2,
    /// Tendon stiffness k1 (Eqn 4.11).
    K1,
    /// Peak (impulse) or height (step) of the named F_CE shape.
    Magnitude,
    /// Onset of the named F_CE shape.
    Onset,
}

impl Quantity {
    /// The FMU variable (or `excitation.*` for the shape's values).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::B => names::MUSCLE_B,
            Quantity::K2 => names::MUSCLE_K2,
            Quantity::K1 => names::TENDON_K1,
            Quantity::Magnitude => "excitation.magnitude",
            Quantity::Onset => "excitation.onset",
        }
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::B => "N.s/m",
            Quantity::K2 | Quantity::K1 => "N/m",
            Quantity::Magnitude => "N",
            Quantity::Onset => "s",
        }
    }

    /// The thesis' unit and the factor from SI to it.
    pub fn display(self) -> (&'static str, f64) {
        match self {
            Quantity::B => ("N.s/mm", 1e-3),
            Quantity::K2 | Quantity::K1 => ("N/mm", 1e-3),
            Quantity::Magnitude => ("N", 1.0),
            Quantity::Onset => ("s", 1.0),
        }
    }

    /// Whether it is fitted as ln θ (positive quantities).
    pub fn logarithmic(self) -> bool {
        !matches!(self, Quantity::Onset)
    }

    /// A sentence on what the data need to show for this quantity to be seen.
    pub fn hint(self) -> &'static str {
        match self {
            Quantity::B => {
                "The damping shows only while the muscle elongation x2 changes on its time scale \
                 b/k2: this trial's F_AT and F_CE do not vary enough on that scale (e.g. they are \
                 constant after a short transient). Use a trial with a step, an impulse or an \
                 oscillating load, or fix b"
            }
            Quantity::K2 => {
                "The muscle stiffness shows only when F_AT − F_CE changes the muscle's length x2: \
                 here it barely does"
            }
            Quantity::K1 => {
                "The tendon stiffness needs the tendon force to vary with a measured tendon \
                 elongation x1 − x2"
            }
            Quantity::Magnitude | Quantity::Onset => {
                "The excitation's effect is hidden in this trial: give --magnitude/--onset \
                 or record muscle.activeForce"
            }
        }
    }
}

/// A value in the thesis' display unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Displayed {
    pub unit: String,
    pub value: f64,
    pub ci95: [Option<f64>; 2],
}

/// One estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterEstimate {
    /// The estimate, SI.
    pub value: f64,
    /// SI unit.
    pub unit: String,
    /// 95 % interval [low, high], SI; `null` where unbounded.
    pub ci95: [Option<f64>; 2],
    /// How `ci95` was computed.
    pub interval: String,
    /// Standard error, SI (delta method for log-scale fits); `null` if unbounded.
    pub standard_error: Option<f64>,
    /// (high − low)/(2·|value|) (onset: relative to the trial's duration); `null` if unbounded.
    pub relative_ci_half_width: Option<f64>,
    /// Profile-likelihood 95 % interval, when asked for (SI).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_ci95: Option<[Option<f64>; 2]>,
    /// Value and interval in the thesis' unit.
    pub display: Displayed,
    /// The estimate sits on its positivity bound (equation-error fit).
    pub at_bound: bool,
    /// False when this trial cannot pin the parameter down: do not trust `value`.
    pub identifiable: bool,
    /// Why it is not identifiable, in words.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
}

/// Turns a finite number into `Some`, anything else into `None` (JSON `null`).
pub fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl ParameterEstimate {
    /// An estimate with interval [low, high] (SI, non-finite = unbounded).
    pub fn new(
        quantity: Quantity,
        value: f64,
        ci: (f64, f64),
        standard_error: f64,
        relative_half_width: f64,
        interval: &str,
    ) -> ParameterEstimate {
        let (display_unit, factor) = quantity.display();
        ParameterEstimate {
            value,
            unit: quantity.unit().to_owned(),
            ci95: [finite(ci.0), finite(ci.1)],
            interval: interval.to_owned(),
            standard_error: finite(standard_error),
            relative_ci_half_width: finite(relative_half_width),
            profile_ci95: None,
            display: Displayed {
                unit: display_unit.to_owned(),
                value: value * factor,
                ci95: [finite(ci.0 * factor), finite(ci.1 * factor)],
            },
            at_bound: false,
            identifiable: true,
            warning: None,
        }
    }
}
