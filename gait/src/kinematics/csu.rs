//! The FMU input table for the csu-hmc planar treadmill trial
//! (`data/csu-hmc-leg2d/rawdata.txt`).

use std::path::Path;

use super::profile::FootMarkers;
use super::{
    foot_kinematics_from_markers, ground_reaction_from_origin_moment, FilledGap, FmuInputTable,
    FootInertia, ForcePlateOptions, KinematicsError, Marker, MarkerOptions, Series, Vector2,
};
use crate::recordings::Recording;

/// Body mass of the csu-hmc subject ("subject 7 from the HBM paper"), kg.
pub const CSU_HMC_BODY_MASS_KG: f64 = 67.2;
/// The right-belt force plate; its columns are `FP2.ForX`, `FP2.ForY`,
/// `FP2.MomZ`.
pub const CSU_HMC_FORCE_PLATE: &str = "FP2";

/// The csu-hmc trial ready for the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct CsuHmcTrial {
    /// Time + the 12 inverse-dynamics inputs.
    pub inputs: FmuInputTable,
    /// Marker gaps filled (print these with the run).
    pub gaps: Vec<FilledGap>,
    /// Body mass, kg ([`CSU_HMC_BODY_MASS_KG`]).
    pub body_mass_kg: f64,
    /// Winter's foot for that body mass and the ankle–toe marker distance
    /// ([`FootInertia::winter`]); the COM offset is
    /// `inputs.foot.com_local` (set the FMU's foot parameters to these).
    pub foot: FootInertia,
    /// Time of the first frame with the three markers all present, s (where
    /// the default COM offset and `toe_local` are taken).
    pub reference_time: f64,
    /// The toe marker relative to the ankle centre in the foot frame at the first
    /// complete frame, m. With `anthropometry = winter`, `body.mass` = 67.2
    /// and `foot.toe.x/y` = this, the FMU's foot equals [`Self::foot`] with
    /// COM `inputs.foot.com_local` (= toe_local / 2 by default).
    pub toe_local: Vector2<f64>,
    /// Ankle centre to the toe marker at the first complete frame (|toe_local|), m.
    pub segment_length_m: f64,
}

/// Reads `rawdata.txt` at `path` and builds the FMU input table: foot
/// kinematics from the heel, ankle and toe markers of `foot` (the csu-hmc
/// profile's right foot RHEE, RLM, RMT5 unless told otherwise:
/// [`super::profile::MarkerProfile::csu_hmc_right`]) with `markers` (the foot axis is the
/// heel–toe line as in `leg2d.m`, COM by default at the ankle–toe midpoint;
/// the ankle joint centre instead of the ankle marker when the recording has it),
/// ground reaction from FP2 with `plate` (CoP on the floor, torque 0, swing
/// zeroed below the threshold). See [`foot_kinematics_from_markers`] and
/// [`ground_reaction_from_origin_moment`].
pub fn csu_hmc_fmu_inputs(
    path: &Path,
    foot: &FootMarkers,
    markers: &MarkerOptions,
    plate: &ForcePlateOptions,
) -> Result<CsuHmcTrial, KinematicsError> {
    let raw = Recording::read(path)?;
    let ankle = foot
        .centre_in(|c| Marker::from_recording(&raw, c).is_ok())
        .unwrap_or(&foot.ankle);
    let heel = Marker::from_recording(&raw, &foot.heel)?;
    let ankle = Marker::from_recording(&raw, ankle)?;
    let toe = Marker::from_recording(&raw, &foot.toe)?;
    let foot = foot_kinematics_from_markers(&raw.time, heel, ankle, toe, markers)?;

    let fx = format!("{CSU_HMC_FORCE_PLATE}.ForX");
    let fy = format!("{CSU_HMC_FORCE_PLATE}.ForY");
    let mz = format!("{CSU_HMC_FORCE_PLATE}.MomZ");
    let ground = ground_reaction_from_origin_moment(
        &raw.time,
        Series::from_recording(&raw, &fx)?,
        Series::from_recording(&raw, &fy)?,
        Series::from_recording(&raw, &mz)?,
        plate,
    )?;
    let inputs = FmuInputTable::new(ground, foot.kinematics)?;
    Ok(CsuHmcTrial {
        inputs,
        gaps: foot.gaps,
        body_mass_kg: CSU_HMC_BODY_MASS_KG,
        foot: FootInertia::winter(CSU_HMC_BODY_MASS_KG, foot.segment_length_m),
        reference_time: foot.reference_time,
        toe_local: foot.toe_local,
        segment_length_m: foot.segment_length_m,
    })
}
