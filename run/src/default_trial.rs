//! The run `harness run` does with no arguments: OpenSim's subject01 walking trial,
//! right foot (`data/opensim-gait2354/`, SOURCE.md), through the inverse-dynamics drive
//! with the OpenSim model's own foot mass, inertia and centre of mass, compared with
//! OpenSim's ankle moment.

use super::error::RunError;
use super::RunConfig;
use crate::importer::Setting;
use crate::input_file::{Limit, HAND_WRITTEN_BYTES};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The trial's folder, relative to the workspace root.
pub const FOLDER: &str = "data/opensim-gait2354/gait10dof18musc";
/// The planar right-foot inputs and OpenSim's moment, 60 Hz, 151 rows.
pub const INPUTS: &str = "derived_right_foot_planar_inputs_and_reference.tsv";
/// Column names → FMU inputs.
pub const MAPPING: &str = "achilles_mapping.toml";
/// The OpenSim model's right-foot mass, inertia and landmarks.
pub const PARAMETERS: &str = "derived_right_foot_parameters.json";
/// OpenSim's inverse-dynamics ankle moment (N·m, negative = plantarflexion).
pub const REFERENCE: &str = "ankle_angle_r_moment_opensimID_Nm";

/// The workspace root: the folder above the harness crate (so data is found from any
/// working directory in a clone).
pub fn workspace_root() -> PathBuf {
    let harness = Path::new(env!("CARGO_MANIFEST_DIR"));
    harness.parent().unwrap_or(harness).to_path_buf()
}

/// A file of the default trial's folder.
pub fn data_file(name: &str) -> PathBuf {
    workspace_root().join(FOLDER).join(name)
}

/// `derived_right_foot_parameters.json`: the foot of the OpenSim model (talus, calcaneus
/// and toes welded), positions in the calcn_r frame (x anterior, y up, z right), m.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct FootParameters {
    /// Sum of the model's body masses, kg.
    pub body_mass_kg: f64,
    /// Foot mass, kg.
    pub foot_mass_kg: f64,
    /// Moment of inertia about the foot COM, z axis, kg·m².
    #[serde(rename = "foot_Izz_about_com_kgm2")]
    pub foot_izz_about_com_kgm2: f64,
    /// Foot centre of mass.
    pub foot_com_in_calcn_r_frame_m: [f64; 3],
    /// Ankle joint centre (talus_r origin).
    pub ankle_centre_in_calcn_r_frame_m: [f64; 3],
    /// MTP joint centre.
    pub mtp_joint_in_calcn_r_frame_m: [f64; 3],
    /// Gastrocnemius insertion on the calcaneus.
    pub gastroc_r_insertion_in_calcn_r_frame_m: [f64; 3],
}

impl FootParameters {
    /// Reads the JSON file.
    pub fn read(path: &Path) -> Result<FootParameters, RunError> {
        let limit = Limit::new("a foot-parameter file", HAND_WRITTEN_BYTES);
        let text = crate::input_file::read_text(path, limit)
            .map_err(|e| RunError::Config(e.to_string()))?;
        serde_json::from_str(&text)
            .map_err(|e| RunError::Config(format!("{}: {e}", path.display())))
    }

    /// The default trial's file.
    pub fn default_trial() -> Result<FootParameters, RunError> {
        FootParameters::read(&data_file(PARAMETERS))
    }

    /// `point − ankle centre`, x and y in the foot (calcn_r) frame, m.
    fn relative_to_ankle(&self, point: [f64; 3]) -> [f64; 2] {
        let ankle = self.ankle_centre_in_calcn_r_frame_m;
        [point[0] - ankle[0], point[1] - ankle[1]]
    }

    /// Foot COM relative to the ankle centre (`foot.com.x`, `foot.com.y`), m.
    pub fn com_from_ankle(&self) -> [f64; 2] {
        self.relative_to_ankle(self.foot_com_in_calcn_r_frame_m)
    }

    /// MTP joint relative to the ankle centre (`foot.toe.x`, `foot.toe.y`), m.
    pub fn toe_from_ankle(&self) -> [f64; 2] {
        self.relative_to_ankle(self.mtp_joint_in_calcn_r_frame_m)
    }

    /// Gastrocnemius insertion relative to the ankle centre, m.
    pub fn insertion_from_ankle(&self) -> [f64; 2] {
        self.relative_to_ankle(self.gastroc_r_insertion_in_calcn_r_frame_m)
    }
}

/// Whether `fmu` takes the default trial: every FMU input its mapping feeds is a Real
/// input of `fmu` (the Achilles FMU; any other FMU runs to its stop time instead).
pub fn fits(fmu: &crate::importer::Fmu) -> bool {
    let Ok(mapping) = crate::recordings::Mapping::read(&data_file(MAPPING)) else {
        return false;
    };
    mapping.entries.iter().all(|entry| {
        fmu.description()
            .variable(&entry.variable)
            .is_some_and(|v| {
                v.causality == Some(model_description::Causality::Input)
                    && matches!(v.kind, model_description::VariableKind::Real(_))
            })
    })
}

/// The default trial's configuration (see the module documentation): inputs, mapping,
/// `drive=inverseDynamics`, `anthropometry=explicit` with the model's foot, body mass,
/// reference column. Output folder and FMU are `RunConfig::new`'s.
pub fn config() -> Result<RunConfig, RunError> {
    let foot = FootParameters::default_trial()?;
    let origin = format!("built-in ({PARAMETERS})");
    let [com_x, com_y] = foot.com_from_ankle();
    let mut config = RunConfig::new(RunConfig::default_fmu());
    config.inputs = vec![data_file(INPUTS)];
    config.mapping = Some(data_file(MAPPING));
    config.settings = vec![
        Setting::new("drive", "inverseDynamics", "built-in"),
        Setting::new("anthropometry", "explicit", "built-in"),
        Setting::real("foot.mass", foot.foot_mass_kg, &origin),
        Setting::real("foot.inertia", foot.foot_izz_about_com_kgm2, &origin),
        Setting::real("foot.com.x", com_x, &origin),
        Setting::real("foot.com.y", com_y, &origin),
        Setting::real("body.mass", foot.body_mass_kg, &origin),
    ];
    config.reference = Some(REFERENCE.to_owned());
    config.body_mass = Some(foot.body_mass_kg);
    Ok(config)
}
