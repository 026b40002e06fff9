//! The twenty subject-specific parameter sets fitted in the thesis
//! (`data/thesis/fitted_parameters.csv`, linear tendon α = 1), with each
//! volunteer's ultrasound tendon rest length (`data/thesis/tendon_lengths.csv`).
//!
//! `build.rs` generates the table from those two files (with `build/presets.rs`);
//! the FMU's build script lists the same table as its `Preset` enumeration, so
//! the data exist once.
//!
//! What a selected preset does to a unit is written here too
//! ([`Preset::apply`]), so the FMU and `harness fit` override the same four
//! parameters the same way.

use crate::muscle_tendon::MuscleTendon;

/// One fitted parameter set, in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// Enumeration item name, e.g. `V1_right_plantarflexion`.
    pub name: &'static str,
    pub volunteer: u8,
    /// `left` or `right`.
    pub foot: &'static str,
    /// `dorsiflexion` (a step in F_CE) or `plantarflexion` (an impulse).
    pub movement: &'static str,
    /// Muscle damping b and its 95 % interval, N·s/m.
    pub b: f64,
    pub b_ci: (f64, f64),
    /// Muscle stiffness k2 and its 95 % interval, N/m.
    pub k2: f64,
    pub k2_ci: (f64, f64),
    /// Tendon stiffness k1 and its 95 % interval, N/m.
    pub k1: f64,
    pub k1_ci: (f64, f64),
    /// Ultrasound tendon rest length l_AT0, m.
    pub tendon_rest_length: f64,
    /// The thesis' figures as its tables print them (N·s/mm, N/mm, mm): the
    /// description of the FMU's `Preset` item.
    pub summary: &'static str,
}

include!(concat!(env!("OUT_DIR"), "/presets.rs"));

impl Preset {
    /// `unit` with this preset's b, k2, k1 and l_AT0 in place of its own; the
    /// muscle's rest length and the tendon's exponent α are the unit's (the
    /// thesis fitted a linear tendon and measured no muscle rest length).
    pub fn apply(&self, unit: MuscleTendon) -> MuscleTendon {
        let mut unit = unit;
        unit.muscle.b = self.b;
        unit.muscle.k2 = self.k2;
        unit.tendon.k1 = self.k1;
        unit.tendon.rest_length = self.tendon_rest_length;
        unit
    }
}

/// The preset called `name`.
pub fn by_name(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle_tendon::Muscle;
    use crate::tendon::{Tendon, TendonExponent};

    /// V1's right dorsiflexion fit (`data/thesis/fitted_parameters.csv` row 1:
    /// b = 11.3 N·s/mm, k2 = 284 N/mm, k1 = 51 N/mm; `tendon_lengths.csv`:
    /// l_AT0 = 171.7 mm) replaces those four, and keeps the muscle's rest
    /// length and the tendon's α.
    #[test]
    fn a_preset_replaces_b_k2_k1_and_the_tendon_rest_length_only() {
        let unit = MuscleTendon {
            muscle: Muscle {
                b: 1.0,
                k2: 2.0,
                rest_length: 0.3,
            },
            tendon: Tendon {
                k1: 3.0,
                alpha: TendonExponent::Cubic,
                rest_length: 0.4,
            },
        };
        let Some(v1) = by_name("V1_right_dorsiflexion") else {
            panic!("no preset V1_right_dorsiflexion");
        };
        let used = v1.apply(unit);
        assert!((used.muscle.b - 11_300.0).abs() < 1e-9);
        assert!((used.muscle.k2 - 284_000.0).abs() < 1e-9);
        assert!((used.tendon.k1 - 51_000.0).abs() < 1e-9);
        assert!((used.tendon.rest_length - 0.1717).abs() < 1e-12);
        assert_eq!(used.muscle.rest_length, 0.3);
        assert_eq!(used.tendon.alpha, TendonExponent::Cubic);
    }
}
