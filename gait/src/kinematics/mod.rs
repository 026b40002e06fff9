//! Foot kinematics and ground reaction for the FMU's inverse-dynamics inputs
//! (`drive = inverseDynamics`, docs/model.md §2).
//!
//! Everything is planar, in the ground frame: x forward, y up, z = x × y out of
//! the sagittal plane, angles counter-clockwise positive. SI units throughout
//! (s, m, rad, N, N·m, kg).
//!
//! The FMU's foot frame is the frame that rotates with `foot.angle` = θ; a
//! vector c given in it is R(θ)·c in the ground frame, with
//! R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]. The foot COM is given relative to
//! the ankle centre in that frame (`c_local`), so r_com = r_ank + R(θ)·c_local.
//!
//! The pieces:
//! * [`foot_kinematics_from_pose`] (and [`foot_kinematics_from_recording`]):
//!   ankle position and foot angle → filtered pose, ω, α and the COM
//!   acceleration a_com = a_ank + α × r − ω²·r (docs/model.md §2).
//! * [`foot_kinematics_from_markers`]: heel, ankle (lateral malleolus) and toe
//!   markers → the same, with short marker gaps filled and reported.
//! * [`ground_reaction_from_origin_moment`]: force plate Fx, Fy and the
//!   moment about the global origin → GRF, CoP on the floor y = 0, torque 0.
//! * [`FmuInputTable`]: the two combined, with columns named exactly as the
//!   FMU inputs ([`FMU_INPUT_NAMES`]), ready for
//!   `harness::output::write_csv` or as a [`Recording`].
//! * [`csu_hmc_fmu_inputs`]: the whole table for `data/csu-hmc-leg2d/rawdata.txt`.
//! * [`lab::lab_trial`]: a gait lab's C3D trial (any marker set of [`profile`]) → one
//!   table per foot, in the sagittal plane of the walking direction, with each plate given
//!   to the foot standing on it and the stances from the file's events.
//! * [`ankle_moment`]: the planar Newton–Euler ankle moment of docs/model.md §2, as
//!   an FMU-independent cross-check.

pub mod baseline;
pub mod bounds;
mod csu;
mod dynamics;
mod error;
pub mod lab;
mod markers;
mod plate;
pub mod plate_data;
pub mod plate_gaps;
mod pose;
pub mod profile;
mod stances;
pub mod subjects;
pub mod window;

use std::path::Path;

pub use nalgebra::Vector2;

pub use csu::{csu_hmc_fmu_inputs, CsuHmcTrial, CSU_HMC_BODY_MASS_KG, CSU_HMC_FORCE_PLATE};
pub use dynamics::{ankle_moment, AnkleDynamics, FootInertia, GRAVITY};
pub use error::KinematicsError;
pub use markers::{
    foot_kinematics_from_markers, foot_kinematics_from_markers_timed, ComOffset, FilledGap, Marker,
    MarkerKinematics, MarkerOptions, DEFAULT_MAX_GAP_S,
};
pub use plate::{
    ground_reaction_from_origin_moment, ForcePlateOptions, GroundReactionSeries,
    DEFAULT_STANCE_THRESHOLD_N,
};
pub use pose::{
    foot_kinematics_from_pose, foot_kinematics_from_pose_timed, foot_kinematics_from_recording,
    FootKinematics,
};

use crate::recordings::{Column, Recording};
use crate::signal::{butterworth_lowpass_timed, DEFAULT_CUTOFF_HZ};
use std::time::Duration;

/// FMU input: ground reaction force on the foot, x component, N.
pub const GRF_X: &str = achilles_model::names::GRF_X;
/// FMU input: ground reaction force on the foot, y component, N.
pub const GRF_Y: &str = achilles_model::names::GRF_Y;
/// FMU input: centre of pressure, x, m.
pub const COP_X: &str = achilles_model::names::COP_X;
/// FMU input: centre of pressure, y, m.
pub const COP_Y: &str = achilles_model::names::COP_Y;
/// FMU input: ground torque about z at the CoP, N·m.
pub const GRF_TORQUE: &str = achilles_model::names::GRF_TORQUE;
/// FMU input: ankle centre, x, m.
pub const ANKLE_X: &str = achilles_model::names::ANKLE_X;
/// FMU input: ankle centre, y, m.
pub const ANKLE_Y: &str = achilles_model::names::ANKLE_Y;
/// FMU input: foot angle θ, counter-clockwise, rad.
pub const FOOT_ANGLE: &str = achilles_model::names::FOOT_ANGLE;
/// FMU input: foot angular velocity ω = dθ/dt, rad/s.
pub const FOOT_OMEGA: &str = achilles_model::names::FOOT_OMEGA;
/// FMU input: foot angular acceleration α = d²θ/dt², rad/s².
pub const FOOT_ALPHA: &str = achilles_model::names::FOOT_ALPHA;
/// FMU input: acceleration of the foot COM, x, m/s².
pub const FOOT_COM_AX: &str = achilles_model::names::FOOT_COM_AX;
/// FMU input: acceleration of the foot COM, y, m/s².
pub const FOOT_COM_AY: &str = achilles_model::names::FOOT_COM_AY;
/// FMU input: active (contractile) muscle force F_CE, N.
pub const MUSCLE_ACTIVE_FORCE: &str = achilles_model::names::MUSCLE_ACTIVE_FORCE;

/// The inverse-dynamics inputs of the FMU that [`FmuInputTable`] always
/// provides, in column order (`muscle.activeForce` follows when set).
pub const FMU_INPUT_NAMES: [&str; 12] = achilles_model::names::INVERSE_DYNAMICS_INPUTS;

/// A low-pass to apply before differentiating (or not).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filter {
    /// Use the samples as they are.
    None,
    /// Zero-lag Butterworth ([`butterworth_lowpass`](crate::signal::butterworth_lowpass): 2nd order run forward
    /// and backward, −3 dB at `cutoff_hz`). Needs uniform sampling.
    Butterworth {
        /// −3 dB cutoff in Hz, in (0, Nyquist).
        cutoff_hz: f64,
    },
}

impl Default for Filter {
    /// Butterworth at [`DEFAULT_CUTOFF_HZ`] (6 Hz), as OpenSim and Winter use
    /// for gait kinematics.
    fn default() -> Filter {
        Filter::Butterworth {
            cutoff_hz: DEFAULT_CUTOFF_HZ,
        }
    }
}

impl Filter {
    /// Applies the filter to `values` (called `name` in errors), sampled at
    /// `time` (s).
    pub(crate) fn apply(
        &self,
        time: &[f64],
        name: &str,
        values: &[f64],
    ) -> Result<Vec<f64>, KinematicsError> {
        self.apply_timed(time, name, values, &mut Duration::default())
    }

    /// [`Filter::apply`], the time the low-pass took added to `spent`.
    pub(crate) fn apply_timed(
        &self,
        time: &[f64],
        name: &str,
        values: &[f64],
        spent: &mut Duration,
    ) -> Result<Vec<f64>, KinematicsError> {
        match *self {
            Filter::None => Ok(values.to_vec()),
            Filter::Butterworth { cutoff_hz } => {
                let rate = uniform_rate(time)?;
                butterworth_lowpass_timed(values, rate, cutoff_hz, spent).map_err(|error| {
                    KinematicsError::Filter {
                        column: name.to_string(),
                        error,
                    }
                })
            }
        }
    }
}

/// A named signal: the name is used in error messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Series<'a> {
    /// Name of the column or quantity (e.g. `ankle_r_x_m`).
    pub name: &'a str,
    /// One value per sample time.
    pub values: &'a [f64],
}

impl<'a> Series<'a> {
    /// `values` called `name`.
    pub fn new(name: &'a str, values: &'a [f64]) -> Series<'a> {
        Series { name, values }
    }

    /// The column `name` of `recording`, or an error naming file and column.
    pub fn from_recording(
        recording: &'a Recording,
        name: &'a str,
    ) -> Result<Series<'a>, KinematicsError> {
        recording
            .column(name)
            .map(|values| Series { name, values })
            .ok_or_else(|| KinematicsError::MissingColumn {
                source: recording.source.clone(),
                column: name.to_string(),
            })
    }
}

/// The FMU's inverse-dynamics inputs on one time grid: the ground reaction and
/// the foot kinematics, plus optionally `muscle.activeForce`.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuInputTable {
    /// Ground reaction force, CoP and torque.
    pub ground: GroundReactionSeries,
    /// Ankle position, foot angle and its derivatives, COM acceleration.
    pub foot: FootKinematics,
    /// `muscle.activeForce` (N) per sample, when set; otherwise the column is
    /// left out and the FMU keeps its start value.
    pub active_force: Option<Vec<f64>>,
}

impl FmuInputTable {
    /// Combines `ground` and `foot`, which must share the time grid (same
    /// length, times equal to 1e-9 s).
    pub fn new(
        ground: GroundReactionSeries,
        foot: FootKinematics,
    ) -> Result<FmuInputTable, KinematicsError> {
        if ground.time.len() != foot.time.len() {
            return Err(KinematicsError::Length {
                column: "foot kinematics time".to_string(),
                expected: ground.time.len(),
                got: foot.time.len(),
            });
        }
        if let Some((&a, &b)) = ground
            .time
            .iter()
            .zip(&foot.time)
            .find(|(a, b)| !close(**a, **b, 1e-9))
        {
            return Err(KinematicsError::TimeMismatch {
                ground_time: a,
                foot_time: b,
            });
        }
        Ok(FmuInputTable {
            ground,
            foot,
            active_force: None,
        })
    }

    /// Adds a `muscle.activeForce` column (N, one value per sample).
    pub fn with_active_force(
        mut self,
        active_force: Vec<f64>,
    ) -> Result<FmuInputTable, KinematicsError> {
        check_series(
            &self.ground.time,
            Series::new(MUSCLE_ACTIVE_FORCE, &active_force),
        )?;
        self.active_force = Some(active_force);
        Ok(self)
    }

    /// Sample times in s.
    pub fn time(&self) -> &[f64] {
        &self.ground.time
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.ground.time.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.ground.time.is_empty()
    }

    /// (FMU input name, values) in [`FMU_INPUT_NAMES`] order, then
    /// `muscle.activeForce` when set — the argument
    /// `harness::output::write_csv` takes.
    pub fn columns(&self) -> Vec<(&'static str, &[f64])> {
        let (g, f) = (&self.ground, &self.foot);
        let mut columns: Vec<(&'static str, &[f64])> = vec![
            (GRF_X, &g.fx),
            (GRF_Y, &g.fy),
            (COP_X, &g.cop_x),
            (COP_Y, &g.cop_y),
            (GRF_TORQUE, &g.torque),
            (ANKLE_X, &f.ankle_x),
            (ANKLE_Y, &f.ankle_y),
            (FOOT_ANGLE, &f.angle),
            (FOOT_OMEGA, &f.omega),
            (FOOT_ALPHA, &f.alpha),
            (FOOT_COM_AX, &f.com_ax),
            (FOOT_COM_AY, &f.com_ay),
        ];
        if let Some(active) = &self.active_force {
            columns.push((MUSCLE_ACTIVE_FORCE, active));
        }
        columns
    }

    /// The values of the FMU input `name`, if the table has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns()
            .into_iter()
            .find(|(column, _)| *column == name)
            .map(|(_, values)| values)
    }

    /// The table as a [`Recording`] whose columns are named for the FMU
    /// inputs, for the run pipeline; `source` is what errors will name.
    pub fn to_recording(&self, source: &Path) -> Recording {
        Recording {
            source: source.to_path_buf(),
            time: self.time().to_vec(),
            columns: self
                .columns()
                .into_iter()
                .map(|(name, values)| Column {
                    name: name.to_string(),
                    values: values.to_vec(),
                })
                .collect(),
            // no unit header, as the CSV it was written to: angles in rad, the default
            in_degrees: None,
            metadata: Vec::new(),
        }
    }
}

/// The rotation R(θ)·v (ground components of the foot-frame vector `v`).
pub fn rotate(theta: f64, v: Vector2<f64>) -> Vector2<f64> {
    let (s, c) = theta.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// 2-D cross product p × q = px·qy − py·qx (z component).
pub fn cross(p: Vector2<f64>, q: Vector2<f64>) -> f64 {
    p.x * q.y - p.y * q.x
}

/// Checks that `time` is finite and strictly increasing with at least one
/// sample.
pub(crate) fn check_time(time: &[f64]) -> Result<(), KinematicsError> {
    if time.is_empty() {
        return Err(KinematicsError::NoSamples);
    }
    for (index, &t) in time.iter().enumerate() {
        let previous = index.checked_sub(1).and_then(|i| time.get(i));
        // The previous time is finite (checked one step earlier).
        if !t.is_finite() || previous.is_some_and(|&p| t <= p) {
            return Err(KinematicsError::InvalidTime { index, time: t });
        }
    }
    Ok(())
}

/// Checks that `series` has one finite value per time.
pub(crate) fn check_series(time: &[f64], series: Series<'_>) -> Result<(), KinematicsError> {
    if series.values.len() != time.len() {
        return Err(KinematicsError::Length {
            column: series.name.to_string(),
            expected: time.len(),
            got: series.values.len(),
        });
    }
    if let Some((&t, _)) = time
        .iter()
        .zip(series.values)
        .find(|(_, value)| !value.is_finite())
    {
        return Err(KinematicsError::NonFinite {
            column: series.name.to_string(),
            time: t,
        });
    }
    Ok(())
}

/// The sample rate (Hz) of `time` if every time lies within 1 % of a step of
/// the uniform grid from the first to the last time (so times rounded to a
/// few decimals still count as uniform).
pub(crate) fn uniform_rate(time: &[f64]) -> Result<f64, KinematicsError> {
    let (Some(&first), Some(&last)) = (time.first(), time.last()) else {
        return Err(KinematicsError::NoSamples);
    };
    let steps = time.len().saturating_sub(1);
    if steps == 0 {
        return Err(KinematicsError::NoSamples);
    }
    let step = (last - first) / steps as f64;
    if let Some((i, &t)) = time
        .iter()
        .enumerate()
        .find(|(i, &t)| !close(t, first + *i as f64 * step, 0.01 * step))
    {
        return Err(KinematicsError::NonUniform {
            index: i,
            time: t,
            step,
        });
    }
    Ok(1.0 / step)
}

/// Checks that an option is finite and at least `min`.
pub(crate) fn check_option(
    name: &'static str,
    value: f64,
    min: f64,
) -> Result<(), KinematicsError> {
    if value.is_finite() && value >= min {
        Ok(())
    } else {
        Err(KinematicsError::InvalidOption { name, value })
    }
}

/// |a − b| ≤ tolerance (false when either is NaN).
fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}
