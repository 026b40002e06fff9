//! Ground reaction from a force plate that reports the moment about the
//! global origin (csu-hmc `rawdata.txt`: `FP2.ForX`, `FP2.ForY`, `FP2.MomZ`).
//!
//! ## Sign convention (checked on `data/csu-hmc-leg2d/rawdata.txt`)
//!
//! The file gives the force **of the ground on the foot**, so no sign flip is
//! applied. Evidence: during the right-belt stances (7.21–7.98 s, 8.41–9.17 s
//! and 9.60 s to the end with |Fy| ≥ 20 N) `FP2.ForY` is positive (about
//! +700 N at its peaks ≈ 1.07 body weights for 67.2 kg); `FP2.ForX` is
//! negative in early stance (braking, down to −83 N) and positive at push-off
//! (up to +99 N), as for a subject facing +x (the foot markers move towards
//! −x with the belt in stance). `FP2.MomZ` is the z component of r_cop × F
//! about the origin: x_cop = MomZ/ForY (floor y = 0) runs, while Fy > 100 N,
//! from 2 cm in front of the heel marker RHEE just after heel strike to 8 cm
//! beyond the 5th-metatarsal marker RMT5 at push-off (the toes), moving
//! forward along the foot through stance. With the opposite sign it would be
//! at −x_cop, about a metre behind the foot. The markers during flat foot
//! (RMT5 at y ≈ 0.04 m, RHEE ≈ 0.07 m) agree with the floor at y = 0.

use super::{check_option, check_series, check_time, Filter, KinematicsError, Series};

/// |Fy| below which the foot counts as unloaded (swing), N.
pub const DEFAULT_STANCE_THRESHOLD_N: f64 = 20.0;

/// Options of [`ground_reaction_from_origin_moment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcePlateOptions {
    /// Samples with |Fy| below this (N) are swing: GRF, CoP and torque are set
    /// to 0 there (default [`DEFAULT_STANCE_THRESHOLD_N`] = 20 N).
    pub threshold_n: f64,
    /// Low-pass applied to Fx, Fy and the moment before the CoP is computed
    /// and the threshold applied. Default [`Filter::None`]: the plate signals
    /// are used raw, as is common for GRF (filtering smears heel strike and
    /// toe-off). Note that Winter/van den Bogert recommend filtering GRF and
    /// kinematics alike for inverse dynamics; pass the kinematics' filter for
    /// that.
    pub filter: Filter,
}

impl Default for ForcePlateOptions {
    fn default() -> ForcePlateOptions {
        ForcePlateOptions {
            threshold_n: DEFAULT_STANCE_THRESHOLD_N,
            filter: Filter::None,
        }
    }
}

/// Ground reaction force on the foot at the CoP, on one time grid (ground
/// frame): the samples of what the model's `GroundReaction` is at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundReactionSeries {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Force x (`grf.x`), N.
    pub fx: Vec<f64>,
    /// Force y (`grf.y`), N; positive up in stance.
    pub fy: Vec<f64>,
    /// CoP x (`cop.x`), m.
    pub cop_x: Vec<f64>,
    /// CoP y (`cop.y`), m.
    pub cop_y: Vec<f64>,
    /// Torque about z at the CoP (`grf.torque`), N·m.
    pub torque: Vec<f64>,
    /// True where the foot was unloaded (|Fy| below the threshold) and every
    /// ground value was set to 0.
    pub unloaded: Vec<bool>,
}

impl GroundReactionSeries {
    /// No load at any of the times `time`: every value 0, every sample unloaded (the
    /// start of a reaction filled in where the foot is loaded).
    pub fn unloaded(time: &[f64]) -> Self {
        let n = time.len();
        GroundReactionSeries {
            time: time.to_vec(),
            fx: vec![0.0; n],
            fy: vec![0.0; n],
            cop_x: vec![0.0; n],
            cop_y: vec![0.0; n],
            torque: vec![0.0; n],
            unloaded: vec![true; n],
        }
    }

    /// A ground reaction given directly: force (N), CoP (m) and torque about z
    /// at the CoP (N·m), e.g. the OpenSim TSV's `grf_r_*`, `cop_r_*` columns.
    /// Nothing is marked unloaded. Errors name the series and the time.
    pub fn from_cop(
        time: &[f64],
        fx: Series<'_>,
        fy: Series<'_>,
        cop_x: Series<'_>,
        cop_y: Series<'_>,
        torque: Series<'_>,
    ) -> Result<GroundReactionSeries, KinematicsError> {
        check_time(time)?;
        for series in [fx, fy, cop_x, cop_y, torque] {
            check_series(time, series)?;
        }
        Ok(GroundReactionSeries {
            time: time.to_vec(),
            fx: fx.values.to_vec(),
            fy: fy.values.to_vec(),
            cop_x: cop_x.values.to_vec(),
            cop_y: cop_y.values.to_vec(),
            torque: torque.values.to_vec(),
            unloaded: vec![false; time.len()],
        })
    }

    /// Sample `i` loaded by the force (`fx`, `fy`), N, whose sagittal moment about the
    /// origin is `moment` (N·m), on a floor at y = `height` (m): the CoP is where the force's
    /// line crosses the floor, M_O = x_cop·Fy − y_cop·Fx, and the torque 0 (the free moment
    /// is folded into the CoP by this choice; force and moment about any point unchanged).
    pub(crate) fn load(&mut self, i: usize, (fx, fy): (f64, f64), moment: f64, height: f64) {
        self.fx[i] = fx;
        self.fy[i] = fy;
        self.cop_x[i] = (moment + height * fx) / fy;
        self.cop_y[i] = height;
        self.unloaded[i] = false;
    }

    /// The loaded (stance) runs as (first time, last time), s.
    pub fn stance_phases(&self) -> Vec<(f64, f64)> {
        let mut phases = Vec::new();
        let mut start = None;
        for (i, (&t, &unloaded)) in self.time.iter().zip(&self.unloaded).enumerate() {
            match (unloaded, start) {
                (false, None) => start = Some(t),
                (true, Some(s)) => {
                    phases.push((s, self.time[i - 1]));
                    start = None;
                }
                _ => {}
            }
        }
        if let (Some(s), Some(&last)) = (start, self.time.last()) {
            phases.push((s, last));
        }
        phases
    }
}

/// Ground reaction on the foot from a plate reporting Fx, Fy (N, force of the
/// ground on the foot, ground frame) and the sagittal moment of that force
/// about the global origin `moment_z` (N·m), with the plate surface at y = 0.
///
/// The CoP is put on the floor: M_O = x_cop·Fy − y_cop·Fx with y_cop = 0
/// gives x_cop = M_O / Fy, and `grf.torque` = 0 (the free moment is folded into
/// the CoP by this choice; force and moment about any point are unchanged).
/// Where |Fy| < `options.threshold_n` (swing) the force, CoP and torque are 0
/// and the sample is marked [`GroundReactionSeries::unloaded`].
///
/// Errors name the series and the time (length, NaN, time order), or the
/// filter's problem.
pub fn ground_reaction_from_origin_moment(
    time: &[f64],
    fx: Series<'_>,
    fy: Series<'_>,
    moment_z: Series<'_>,
    options: &ForcePlateOptions,
) -> Result<GroundReactionSeries, KinematicsError> {
    check_time(time)?;
    check_option("threshold_n", options.threshold_n, 0.0)?;
    for series in [fx, fy, moment_z] {
        check_series(time, series)?;
    }
    let force_x = options.filter.apply(time, fx.name, fx.values)?;
    let force_y = options.filter.apply(time, fy.name, fy.values)?;
    let moment = options.filter.apply(time, moment_z.name, moment_z.values)?;

    let n = time.len();
    let mut ground = GroundReactionSeries::unloaded(time);
    for i in 0..n {
        // Fy is finite here; a zero threshold still leaves Fy = 0 unloaded.
        if force_y[i].abs() < options.threshold_n || force_y[i] == 0.0 {
            continue;
        }
        ground.load(i, (force_x[i], force_y[i]), moment[i], 0.0);
    }
    Ok(ground)
}
