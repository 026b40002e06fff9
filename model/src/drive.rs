//! Which inputs each drive of the muscle–tendon unit reads (docs/model.md §2–3),
//! the drive `auto` chooses from the inputs a user gave, and why an input is
//! not used by a configuration. Written once, for the FMU's binding and for
//! `harness fit`, which reads parameters as the FMU reads them.
//!
//! The names are the model's quantities as the FMU's variable table spells
//! them ([`crate::names`]); nothing here knows how they are set.

use crate::names;

/// What drives the unit (the FMU's `drive`, without `auto`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The tendon force `tendon.forceIn` (mode 1).
    Force,
    /// The displacement `mtu.lengthChange` (mode 2).
    Length,
    /// The foot's planar inverse dynamics (§2) of the ground reaction and foot motion.
    InverseDynamics,
    /// The joint angles through `mtu.geometry` (mode 2).
    Joint,
}

impl Source {
    /// Every drive, in the order of the FMU's `Drive` items.
    pub const ALL: [Source; 4] = [
        Source::Force,
        Source::Length,
        Source::InverseDynamics,
        Source::Joint,
    ];

    /// The item name (`drive = …`).
    pub fn name(self) -> &'static str {
        match self {
            Source::Force => "force",
            Source::Length => "length",
            Source::InverseDynamics => "inverseDynamics",
            Source::Joint => "joint",
        }
    }

    /// The inputs this drive reads (the knee only through `mtu.geometry = gait2354`).
    pub fn inputs(self) -> &'static [&'static str] {
        match self {
            Source::Force => &[names::TENDON_FORCE_IN],
            Source::Length => &[names::MTU_LENGTH_CHANGE],
            // (`foot.omega` too: see `names::INVERSE_DYNAMICS_INPUTS`)
            Source::InverseDynamics => &names::INVERSE_DYNAMICS_INPUTS,
            Source::Joint => &[names::ANKLE_ANGLE, names::KNEE_ANGLE],
        }
    }

    /// The drive whose input `input` is, if any.
    pub fn of_input(input: &str) -> Option<Source> {
        Source::ALL
            .into_iter()
            .find(|s| s.inputs().contains(&input))
    }
}

/// The drive `auto` resolved to, and the inputs it was chosen by.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Chosen {
    pub source: Source,
    /// The given inputs of `source`; empty: none of any drive was given, and
    /// the unit is driven by force at rest.
    pub by: Vec<&'static str>,
}

impl Chosen {
    /// One line for a log or a summary.
    pub fn describe(&self) -> String {
        if self.by.is_empty() {
            "drive = auto: no drive's input was given (every one at its start value), so \
             drive force, the unit at rest"
                .to_string()
        } else {
            format!(
                "drive = auto: {}, the drive whose inputs were given ({})",
                self.source.name(),
                self.by.join(", ")
            )
        }
    }
}

/// `drive = auto`: the one drive with inputs among those for which `given`
/// is true; none, the force drive (at rest); several, an error naming the
/// inputs of each and `drive`.
pub fn choose(given: impl Fn(&str) -> bool) -> Result<Chosen, String> {
    let groups: Vec<(Source, Vec<&'static str>)> = Source::ALL
        .into_iter()
        .map(|s| (s, s.inputs().iter().copied().filter(|i| given(i)).collect()))
        .filter(|(_, inputs): &(Source, Vec<&str>)| !inputs.is_empty())
        .collect();
    match groups.as_slice() {
        [] => Ok(Chosen {
            source: Source::Force,
            by: Vec::new(),
        }),
        [(source, by)] => Ok(Chosen {
            source: *source,
            by: by.clone(),
        }),
        several => {
            let named: Vec<String> = several
                .iter()
                .map(|(s, inputs)| format!("{} ({})", inputs.join(", "), s.name()))
                .collect();
            let (last, first) = named.split_last().unwrap_or((&named[0], &[]));
            let drives: Vec<&str> = several.iter().map(|(s, _)| s.name()).collect();
            Err(format!(
                "{} and {last} were {} given, and drive = auto uses the inputs of one drive: \
                 set drive ({}) and leave the other drives' inputs at their start values",
                first.join(", "),
                if several.len() == 2 { "both" } else { "all" },
                drives.join(" or ")
            ))
        }
    }
}

/// The parameters that decide which inputs are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Uses {
    pub drive: Source,
    /// `drive` was `auto`, which chose `drive` from the inputs given before
    /// the simulation started.
    pub auto: bool,
    /// `mtu.geometry = gait2354` (the knee moves the unit); else momentArm.
    pub knee: bool,
    /// `muscle.activeForceSource = excitation` (F_CE = F_max·a); else activeForce.
    pub excitation: bool,
}

impl Uses {
    /// Why `input` is not read in this configuration ("not used with drive =
    /// force: set …"), or `None` when it is read (or is no input of the unit).
    pub fn unused(&self, input: &str) -> Option<String> {
        if let Some(owner) = Source::of_input(input) {
            if owner != self.drive && self.auto {
                return Some(format!(
                    "not used with drive = auto, which chose {} from the inputs given before \
                     the simulation started (at fmi2ExitInitializationMode): set drive = {}",
                    self.drive.name(),
                    owner.name()
                ));
            }
            if owner != self.drive {
                return Some(format!(
                    "not used with drive = {}: set drive = {} (or auto)",
                    self.drive.name(),
                    owner.name()
                ));
            }
        }
        match input {
            names::KNEE_ANGLE if !self.knee => Some(
                "not used with mtu.geometry = momentArm (the knee does not move the unit): \
                 set mtu.geometry = gait2354"
                    .into(),
            ),
            names::MUSCLE_EXCITATION if !self.excitation => Some(
                "not used with muscle.activeForceSource = activeForce (F_CE is the input \
                 muscle.activeForce): set muscle.activeForceSource = excitation"
                    .into(),
            ),
            names::MUSCLE_ACTIVE_FORCE if self.excitation => Some(
                "not used with muscle.activeForceSource = excitation (F_CE = muscle.maxForce * \
                 muscle.activation): set muscle.activeForceSource = activeForce"
                    .into(),
            ),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_takes_the_one_drive_given_else_force_else_refuses_by_name() {
        let chosen = choose(|i| i == "grf.y" || i == "cop.x").expect("one drive");
        assert_eq!(chosen.source, Source::InverseDynamics);
        assert_eq!(chosen.by, ["grf.y", "cop.x"]);
        let rest = choose(|_| false).expect("none");
        assert_eq!((rest.source, rest.by.len()), (Source::Force, 0));
        assert_eq!(
            choose(|i| i == "knee.angle").map(|c| c.source),
            Ok(Source::Joint)
        );
        let mixed = choose(|i| i == "grf.x" || i == "tendon.forceIn").expect_err("two");
        assert!(
            mixed.starts_with("tendon.forceIn (force) and grf.x (inverseDynamics) were both given")
                && mixed.contains("set drive (force or inverseDynamics)"),
            "{mixed}"
        );
    }

    #[test]
    fn every_input_is_unused_exactly_outside_its_configuration() {
        let uses = Uses {
            drive: Source::Force,
            auto: false,
            knee: false,
            excitation: false,
        };
        assert_eq!(uses.unused("tendon.forceIn"), None);
        assert_eq!(uses.unused("muscle.activeForce"), None);
        assert_eq!(
            uses.unused("grf.x").as_deref(),
            Some("not used with drive = force: set drive = inverseDynamics (or auto)")
        );
        assert!(uses.unused("muscle.excitation").is_some());
        let auto = Uses { auto: true, ..uses };
        assert_eq!(
            auto.unused("mtu.lengthChange").as_deref(),
            Some(
                "not used with drive = auto, which chose force from the inputs given before the \
                 simulation started (at fmi2ExitInitializationMode): set drive = length"
            )
        );
        let joint = Uses {
            drive: Source::Joint,
            ..uses
        };
        assert!(joint.unused("knee.angle").is_some() && joint.unused("ankle.angle").is_none());
        let gait = Uses {
            knee: true,
            excitation: true,
            ..joint
        };
        assert_eq!(gait.unused("knee.angle"), None);
        assert!(gait.unused("muscle.activeForce").is_some());
        assert_eq!(gait.unused("muscle.excitation"), None);
    }
}
