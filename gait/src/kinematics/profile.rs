//! Marker profiles: which markers of a recording are each foot's heel, ankle and toe.
//!
//! Built in ([`MarkerProfile::built_in`]), tried in this order:
//! - **Plug-in Gait / CGM** (Vicon, pyCGM2): `LHEE LANK LTOE`, `RHEE RANK RTOE`; the ankle
//!   joint centre when the file has it: `LAJC`/`RAJC` (pyCGM2's outputs), else `LTIO`/`RTIO`
//!   (Plug-in Gait's tibia origin, which is its ankle joint centre).
//! - **csu-hmc** (`data/csu-hmc-leg2d`): `LHEE LLM LMT5`, `RHEE RLM RMT5`.
//! - **OpenSim's examples** (`markers_walk.trc` of the Rajagopal model; gait2354's
//!   `subject01_walk1.trc`): `L.Heel L.Ankle L.Toe`, `R.Heel R.Ankle R.Toe`, or `L.Heel
//!   L.Midfoot.Lat L.Toe.Tip` and the right-side ones.
//!
//! A profile fits a recording when every marker of at least one side is in it
//! ([`MarkerProfile::choose`] names what is missing otherwise). For any other marker set, a
//! TOML file ([`MarkerProfile::read_toml`]):
//!
//! ```toml
//! name = "our lab"          # optional
//! [left]
//! heel = "L_HEEL"
//! ankle = "L_LAT_MALL"      # lateral malleolus
//! toe = "L_MT2"
//! ankle_centre = "L_AJC"    # optional: the ankle joint centre, used instead of `ankle`
//! [right]
//! heel = "R_HEEL"
//! ankle = "R_LAT_MALL"
//! toe = "R_MT2"
//! ```
//!
//! Either side may be left out.

use harness_base::input_file::{Limit, HAND_WRITTEN_BYTES};
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// A side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// The left foot.
    Left,
    /// The right foot.
    Right,
}

impl Side {
    /// Both sides, left first.
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// `left` or `right` (folder names, TOML tables).
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    /// The C3D EVENT:CONTEXTS of this side (`Left`, `Right`).
    pub fn context(self) -> &'static str {
        match self {
            Side::Left => "Left",
            Side::Right => "Right",
        }
    }

    /// The other foot.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One foot's markers.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootMarkers {
    /// Heel (calcaneus) marker.
    pub heel: String,
    /// Ankle marker (lateral malleolus).
    pub ankle: String,
    /// Toe marker (2nd or 5th metatarsal head, or the toe tip).
    pub toe: String,
    /// The ankle joint centre, used instead of `ankle` when the recording has it.
    #[serde(default)]
    pub ankle_centre: Option<String>,
    /// Other names of the joint centre, tried after `ankle_centre` (built-in profiles only:
    /// Plug-in Gait's tibia origin).
    #[serde(skip)]
    pub other_centres: Vec<String>,
}

impl FootMarkers {
    fn new(heel: &str, ankle: &str, toe: &str, centre: Option<&str>) -> FootMarkers {
        FootMarkers {
            heel: heel.into(),
            ankle: ankle.into(),
            toe: toe.into(),
            ankle_centre: centre.map(Into::into),
            other_centres: Vec::new(),
        }
    }

    /// The joint centre names to try, in order.
    pub fn centres(&self) -> impl Iterator<Item = &str> {
        self.ankle_centre
            .iter()
            .chain(&self.other_centres)
            .map(String::as_str)
    }

    /// The first of [`FootMarkers::centres`] that `has`, if any.
    pub fn centre_in(&self, has: impl Fn(&str) -> bool) -> Option<&str> {
        self.centres().find(|c| has(c))
    }

    fn or_centre(mut self, name: &str) -> FootMarkers {
        self.other_centres.push(name.into());
        self
    }

    /// The markers that must be present: heel, ankle, toe.
    pub fn required(&self) -> [&str; 3] {
        [&self.heel, &self.ankle, &self.toe]
    }
}

/// A marker set: each foot's markers.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerProfile {
    /// What it is called in messages.
    #[serde(default = "custom_name")]
    pub name: String,
    /// The left foot's markers, if the set has them.
    #[serde(default)]
    pub left: Option<FootMarkers>,
    /// The right foot's markers, if the set has them.
    #[serde(default)]
    pub right: Option<FootMarkers>,
}

fn custom_name() -> String {
    "custom".into()
}

impl MarkerProfile {
    /// The built-in profiles, in the order [`MarkerProfile::choose`] tries them.
    pub fn built_in() -> Vec<MarkerProfile> {
        let both = |name: &str, l: FootMarkers, r: FootMarkers| MarkerProfile {
            name: name.into(),
            left: Some(l),
            right: Some(r),
        };
        vec![
            both(
                "Plug-in Gait / CGM",
                FootMarkers::new("LHEE", "LANK", "LTOE", Some("LAJC")).or_centre("LTIO"),
                FootMarkers::new("RHEE", "RANK", "RTOE", Some("RAJC")).or_centre("RTIO"),
            ),
            both(
                "csu-hmc",
                FootMarkers::new("LHEE", "LLM", "LMT5", None),
                MarkerProfile::csu_hmc_right(),
            ),
            both(
                "OpenSim example (Rajagopal)",
                FootMarkers::new("L.Heel", "L.Ankle", "L.Toe", None),
                FootMarkers::new("R.Heel", "R.Ankle", "R.Toe", None),
            ),
            both(
                "OpenSim example (gait2354)",
                FootMarkers::new("L.Heel", "L.Midfoot.Lat", "L.Toe.Tip", None),
                FootMarkers::new("R.Heel", "R.Midfoot.Lat", "R.Toe.Tip", None),
            ),
        ]
    }

    /// The built-in csu-hmc profile's right foot (RHEE, RLM, RMT5): the markers of the
    /// csu-hmc trial's instrumented side (plate FP2 is the right belt).
    pub fn csu_hmc_right() -> FootMarkers {
        FootMarkers::new("RHEE", "RLM", "RMT5", None)
    }

    /// Reads a TOML profile (see the module docs); errors name the file.
    pub fn read_toml(path: &Path) -> Result<MarkerProfile, String> {
        let limit = Limit::new("a marker profile", HAND_WRITTEN_BYTES);
        let text = harness_base::input_file::read_text(path, limit).map_err(|e| e.to_string())?;
        let profile: MarkerProfile =
            toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if profile.left.is_none() && profile.right.is_none() {
            return Err(format!(
                "{}: a marker profile needs a [left] or a [right] table (heel, ankle, toe)",
                path.display()
            ));
        }
        Ok(profile)
    }

    /// The markers of `side`, if the profile has that side.
    pub fn foot(&self, side: Side) -> Option<&FootMarkers> {
        match side {
            Side::Left => self.left.as_ref(),
            Side::Right => self.right.as_ref(),
        }
    }

    /// The sides of this profile whose heel, ankle and toe are all in `labels`.
    pub fn sides_in(&self, labels: &[String]) -> Vec<Side> {
        let has = |m: &str| labels.iter().any(|l| l == m);
        Side::BOTH
            .into_iter()
            .filter(|&s| {
                self.foot(s)
                    .is_some_and(|f| f.required().into_iter().all(has))
            })
            .collect()
    }

    /// The first built-in profile with at least one complete side in `labels`, or an error
    /// listing what each profile lacks.
    pub fn choose(labels: &[String]) -> Result<MarkerProfile, String> {
        let profiles = MarkerProfile::built_in();
        if let Some(p) = profiles.iter().find(|p| !p.sides_in(labels).is_empty()) {
            return Ok(p.clone());
        }
        let has = |m: &str| labels.iter().any(|l| l == m);
        let lacks: Vec<String> = profiles
            .iter()
            .map(|p| {
                let missing: Vec<&str> = Side::BOTH
                    .into_iter()
                    .filter_map(|s| p.foot(s))
                    .flat_map(|f| f.required())
                    .filter(|m| !has(m))
                    .collect();
                format!("{} (missing {})", p.name, missing.join(", "))
            })
            .collect();
        Err(format!(
            "no built-in marker profile fits: {}; give a TOML profile with --marker-profile FILE \
             ([left]/[right] heel, ankle, toe)",
            lacks.join("; ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_profile_is_chosen_by_the_markers_present() {
        let pig = labels(&["LHEE", "LANK", "LTOE", "RHEE", "RANK", "RTOE", "LAJC"]);
        let p = MarkerProfile::choose(&pig).unwrap();
        assert_eq!(p.name, "Plug-in Gait / CGM");
        assert_eq!(p.sides_in(&pig), vec![Side::Left, Side::Right]);
        let csu = labels(&["RHEE", "RLM", "RMT5", "RGTRO"]);
        let p = MarkerProfile::choose(&csu).unwrap();
        assert_eq!(p.name, "csu-hmc");
        assert_eq!(p.sides_in(&csu), vec![Side::Right]);
        let osim = labels(&["R.Heel", "R.Ankle", "R.Toe", "L.Heel", "L.Ankle", "L.Toe"]);
        assert_eq!(
            MarkerProfile::choose(&osim).unwrap().name,
            "OpenSim example (Rajagopal)"
        );
        let none = MarkerProfile::choose(&labels(&["RHEE"])).unwrap_err();
        assert!(
            none.contains("missing") && none.contains("--marker-profile"),
            "{none}"
        );
    }

    #[test]
    fn a_toml_profile_reads_and_refuses_unknown_keys() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("lab.toml");
        std::fs::write(
            &path,
            "[right]\nheel = \"RH\"\nankle = \"RA\"\ntoe = \"RT\"\nankle_centre = \"RC\"\n",
        )
        .unwrap();
        let p = MarkerProfile::read_toml(&path).unwrap();
        assert_eq!(p.name, "custom");
        assert_eq!(p.right.unwrap().ankle_centre.as_deref(), Some("RC"));
        std::fs::write(
            &path,
            "[right]\nheel = \"RH\"\nankel = \"RA\"\ntoe = \"RT\"\n",
        )
        .unwrap();
        let e = MarkerProfile::read_toml(&path).unwrap_err();
        assert!(e.contains("lab.toml") && e.contains("ankel"), "{e}");
        std::fs::write(&path, "name = \"x\"\n").unwrap();
        assert!(MarkerProfile::read_toml(&path)
            .unwrap_err()
            .contains("[left]"));
    }
}
