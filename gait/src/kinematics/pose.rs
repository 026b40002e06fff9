//! Foot kinematics from the ankle position and the foot angle (docs/model.md §2).

use super::{check_series, check_time, rotate, Filter, KinematicsError, Series, Vector2};
use crate::recordings::Recording;
use crate::signal::{derivative, second_derivative};
use std::time::Duration;

/// Planar foot kinematics on one time grid, in the ground frame.
///
/// Positions and the angle are the filtered ones (the ones differentiated), so
/// the columns are consistent with each other.
#[derive(Debug, Clone, PartialEq)]
pub struct FootKinematics {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Ankle centre x (`ankle.x`), m.
    pub ankle_x: Vec<f64>,
    /// Ankle centre y (`ankle.y`), m.
    pub ankle_y: Vec<f64>,
    /// Foot angle θ (`foot.angle`), rad, counter-clockwise, continuous
    /// (unwrapped).
    pub angle: Vec<f64>,
    /// ω = dθ/dt (`foot.omega`), rad/s.
    pub omega: Vec<f64>,
    /// α = d²θ/dt² (`foot.alpha`), rad/s².
    pub alpha: Vec<f64>,
    /// Ankle acceleration x, m/s².
    pub ankle_ax: Vec<f64>,
    /// Ankle acceleration y, m/s².
    pub ankle_ay: Vec<f64>,
    /// Foot COM x = ankle.x + (R(θ)·c_local).x, m.
    pub com_x: Vec<f64>,
    /// Foot COM y, m.
    pub com_y: Vec<f64>,
    /// Foot COM acceleration x (`foot.com.ax`), m/s².
    pub com_ax: Vec<f64>,
    /// Foot COM acceleration y (`foot.com.ay`), m/s².
    pub com_ay: Vec<f64>,
    /// The COM relative to the ankle centre in the foot frame, m (the FMU's
    /// foot COM parameter must be this).
    pub com_local: Vector2<f64>,
    /// The filter that was applied.
    pub filter: Filter,
}

/// Foot kinematics from the ankle-centre position (m) and the foot angle
/// (rad, counter-clockwise, in the ground frame) sampled at `time` (s,
/// strictly increasing), with the COM `com_local` (m) relative to the ankle
/// in the foot frame.
///
/// 1. `ankle_x`, `ankle_y` and `angle` are low-passed with `filter`
///    (default: zero-lag Butterworth at 6 Hz; [`Filter::None`] to skip).
///    The angle must be continuous (unwrap it first if it comes from atan2).
/// 2. ω = dθ/dt, α = d²θ/dt² and a_ank = d²r_ank/dt² by finite differences
///    on the time grid ([`derivative`], [`second_derivative`]: central
///    three-point inside, one-sided at the ends).
/// 3. With r = R(θ)·c_local (the COM relative to the ankle in the ground
///    frame), the COM acceleration (docs/model.md §2)
///    a_com = a_ank + α × r − ω²·r, where planar α × r = α·(−r_y, r_x).
///
/// Errors name the series and the time: a length mismatch, a NaN or
/// infinite value, a time that does not strictly increase, non-uniform
/// sampling when filtering, too few samples for the filter (10), or fewer
/// than 3 samples for α.
pub fn foot_kinematics_from_pose(
    time: &[f64],
    ankle_x: Series<'_>,
    ankle_y: Series<'_>,
    angle: Series<'_>,
    com_local: Vector2<f64>,
    filter: Filter,
) -> Result<FootKinematics, KinematicsError> {
    let series = [ankle_x, ankle_y, angle];
    foot_kinematics_from_pose_timed(time, series, com_local, filter, &mut Duration::default())
}

/// [`foot_kinematics_from_pose`] of `[ankle_x, ankle_y, angle]`, the time the filter took
/// added to `spent`.
pub fn foot_kinematics_from_pose_timed(
    time: &[f64],
    [ankle_x, ankle_y, angle]: [Series<'_>; 3],
    com_local: Vector2<f64>,
    filter: Filter,
    spent: &mut Duration,
) -> Result<FootKinematics, KinematicsError> {
    check_time(time)?;
    if time.len() < 3 {
        return Err(KinematicsError::NoSamples);
    }
    for series in [ankle_x, ankle_y, angle] {
        check_series(time, series)?;
    }
    if !(com_local.x.is_finite() && com_local.y.is_finite()) {
        return Err(KinematicsError::InvalidOption {
            name: "com_local",
            value: if com_local.x.is_finite() {
                com_local.y
            } else {
                com_local.x
            },
        });
    }
    let x = filter.apply_timed(time, ankle_x.name, ankle_x.values, spent)?;
    let y = filter.apply_timed(time, ankle_y.name, ankle_y.values, spent)?;
    let theta = filter.apply_timed(time, angle.name, angle.values, spent)?;

    let omega = derivative(time, &theta);
    let alpha = second_derivative(time, &theta);
    let ankle_ax = second_derivative(time, &x);
    let ankle_ay = second_derivative(time, &y);

    let n = time.len();
    let (mut com_x, mut com_y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut com_ax, mut com_ay) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let r = rotate(theta[i], com_local);
        com_x.push(x[i] + r.x);
        com_y.push(y[i] + r.y);
        // α × r (z × planar vector) = α·(−r_y, r_x); centripetal −ω²·r.
        let a = Vector2::new(ankle_ax[i], ankle_ay[i]) + alpha[i] * Vector2::new(-r.y, r.x)
            - omega[i] * omega[i] * r;
        com_ax.push(a.x);
        com_ay.push(a.y);
    }
    Ok(FootKinematics {
        time: time.to_vec(),
        ankle_x: x,
        ankle_y: y,
        angle: theta,
        omega,
        alpha,
        ankle_ax,
        ankle_ay,
        com_x,
        com_y,
        com_ax,
        com_ay,
        com_local,
        filter,
    })
}

/// [`foot_kinematics_from_pose`] on columns of `recording`: the ankle-centre
/// x and y (m) and the foot angle (rad) named `ankle_x`, `ankle_y`, `angle`.
/// A missing column is an error naming the file and the column.
///
/// For the OpenSim trial:
/// `foot_kinematics_from_recording(&tsv, "ankle_r_x_m", "ankle_r_y_m",
/// "foot_r_angle_rad", Vector2::new(0.06139, -0.01859), Filter::default())`.
pub fn foot_kinematics_from_recording(
    recording: &Recording,
    ankle_x: &str,
    ankle_y: &str,
    angle: &str,
    com_local: Vector2<f64>,
    filter: Filter,
) -> Result<FootKinematics, KinematicsError> {
    foot_kinematics_from_pose(
        &recording.time,
        Series::from_recording(recording, ankle_x)?,
        Series::from_recording(recording, ankle_y)?,
        Series::from_recording(recording, angle)?,
        com_local,
        filter,
    )
}
