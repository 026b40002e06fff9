//! The twenty subject-specific parameter sets fitted in the thesis
//! (`data/thesis/fitted_parameters.csv`, linear tendon α = 1), with each
//! volunteer's ultrasound tendon rest length (`data/thesis/tendon_lengths.csv`).
//!
//! `build.rs` generates the table from those two files (with `build/presets.rs`,
//! which the FMU's build script shares for its `Preset` enumeration), so the
//! data exist once.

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
}

include!(concat!(env!("OUT_DIR"), "/presets.rs"));

/// The preset called `name`.
pub fn by_name(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}
