//! Foot kinematics from the thesis' triangle of markers: heel, ankle (lateral
//! malleolus) and toe.

use std::fmt;

use super::{
    check_option, check_time, foot_kinematics_from_pose_timed, rotate, Filter, FootKinematics,
    KinematicsError, Series, Vector2,
};
use crate::recordings::Recording;
use crate::signal::{fill_gaps, unwrap_angle, Gap};
use std::time::Duration;

/// Longest marker gap filled by default, s (time between the valid samples
/// either side).
pub const DEFAULT_MAX_GAP_S: f64 = 0.1;

/// One marker's planar trajectory in the ground frame (m); NaN where missing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker<'a> {
    /// Marker name, used in errors and in the gap report (e.g. `RLM`).
    pub name: &'a str,
    /// Forward coordinate, m.
    pub x: &'a [f64],
    /// Upward coordinate, m.
    pub y: &'a [f64],
}

impl<'a> Marker<'a> {
    /// Marker `name` with coordinates `x`, `y` (m).
    pub fn new(name: &'a str, x: &'a [f64], y: &'a [f64]) -> Marker<'a> {
        Marker { name, x, y }
    }

    /// Marker `name` from `recording`, whose columns are `<name>.PosX` /
    /// `<name>.PosY` (csu-hmc `rawdata.txt`) or `<name>.X` / `<name>.Y` (TRC,
    /// already in m). Missing columns are an error naming the file and the
    /// `.PosX` column.
    pub fn from_recording(
        recording: &'a Recording,
        name: &'a str,
    ) -> Result<Marker<'a>, KinematicsError> {
        for (sx, sy) in [(".PosX", ".PosY"), (".X", ".Y")] {
            let x = recording.column(&format!("{name}{sx}"));
            let y = recording.column(&format!("{name}{sy}"));
            if let (Some(x), Some(y)) = (x, y) {
                return Ok(Marker { name, x, y });
            }
        }
        Err(KinematicsError::MissingColumn {
            source: recording.source.clone(),
            column: format!("{name}.PosX"),
        })
    }
}

/// Where the foot COM is, relative to the ankle centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ComOffset {
    /// Given in the foot frame (m), relative to the ankle centre.
    FootFrame(Vector2<f64>),
    /// Winter's foot segment (ankle to toe, COM at 0.50·L): the midpoint of
    /// the ankle centre and the toe marker, fixed in the foot frame at the
    /// first frame where all three markers are present (raw, unfiltered
    /// markers): c_local = toe_local / 2 with toe_local = R(θ₀)ᵀ·(r_toe −
    /// r_ankle_marker) − ankle_offset (see [`MarkerKinematics::toe_local`]).
    /// With no ankle offset this is the midpoint of the ankle and toe markers.
    AnkleToeMidpoint,
}

/// Options of [`foot_kinematics_from_markers`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerOptions {
    /// Low-pass applied to the ankle position and the foot angle before
    /// differentiating (default Butterworth 6 Hz).
    pub filter: Filter,
    /// Longest marker gap to fill, s (default [`DEFAULT_MAX_GAP_S`] = 0.1 s).
    pub max_gap_s: f64,
    /// Ankle centre relative to the ankle marker, in the foot frame (m;
    /// default 0: the ankle centre is the marker).
    pub ankle_offset: Vector2<f64>,
    /// Added to the heel→toe angle to give the foot angle, rad: θ = atan2(heel
    /// →toe) + offset. Default 0: the foot frame's x axis points from the
    /// heel marker to the toe marker. If the heel→toe line is at angle β in
    /// the foot frame you want, pass −β. Only the meaning of `foot.angle`
    /// and of the COM offset's components change; ω, α and a_com do not.
    pub angle_offset_rad: f64,
    /// The foot COM (default [`ComOffset::AnkleToeMidpoint`]).
    pub com: ComOffset,
    /// The foot's geometry (toe and COM in the foot frame) from the first complete frame at
    /// or after this time, s (a lab trial: its first measured stance); default: the first
    /// complete frame.
    pub reference_from_s: Option<f64>,
}

impl Default for MarkerOptions {
    fn default() -> MarkerOptions {
        MarkerOptions {
            filter: Filter::default(),
            max_gap_s: DEFAULT_MAX_GAP_S,
            ankle_offset: Vector2::zeros(),
            angle_offset_rad: 0.0,
            com: ComOffset::AnkleToeMidpoint,
            reference_from_s: None,
        }
    }
}

/// A marker gap that was filled (cubic bridge, [`fill_gaps`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FilledGap {
    /// Marker name.
    pub marker: String,
    /// Which coordinates had the gap: `"x, y"`, `"x"` or `"y"`.
    pub coordinates: &'static str,
    /// Time of the first missing sample, s.
    pub start_time: f64,
    /// Time of the last missing sample, s.
    pub end_time: f64,
    /// Missing samples.
    pub samples: usize,
}

impl fmt::Display for FilledGap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "marker {} ({}) filled from {} s to {} s ({} samples)",
            self.marker, self.coordinates, self.start_time, self.end_time, self.samples
        )
    }
}

/// Foot kinematics from markers, with what had to be filled.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerKinematics {
    /// The kinematics (ankle centre, foot angle, ω, α, COM acceleration).
    pub kinematics: FootKinematics,
    /// The marker gaps filled, marker by marker in heel, ankle, toe order.
    pub gaps: Vec<FilledGap>,
    /// Time of the first frame with all three markers present, s.
    pub reference_time: f64,
    /// The toe marker relative to the ankle centre in the foot frame at that
    /// frame, m: the distal end of Winter's segment (the FMU's `foot.toe.x`,
    /// `foot.toe.y` for `anthropometry = winter`).
    pub toe_local: Vector2<f64>,
    /// |toe_local|: ankle centre to toe marker, m (Winter's segment length L;
    /// with no ankle offset, the ankle–toe marker distance).
    pub segment_length_m: f64,
}

/// Foot kinematics from heel, ankle (lateral malleolus) and toe marker
/// trajectories (m, ground frame) sampled at `time` (s).
///
/// 1. Each coordinate's NaN runs are filled with [`fill_gaps`] when the valid
///    samples around them are at most `options.max_gap_s` apart (and at most
///    2 samples at either end); a longer gap is an error naming the marker
///    and the span ("marker RLM missing from 7.43 s to 7.61 s (19 samples):
///    …"). The filled gaps are returned.
/// 2. Foot angle θ = atan2(y_toe − y_heel, x_toe − x_heel), unwrapped, plus
///    `options.angle_offset_rad`. Ankle centre = ankle marker +
///    R(θ)·`options.ankle_offset`.
/// 3. COM offset per `options.com` (default: midpoint of the ankle centre and
///    the toe marker, Winter's foot, fixed in the foot frame at the first
///    complete frame).
/// 4. Then exactly [`foot_kinematics_from_pose`](super::foot_kinematics_from_pose): filter, ω, α, a_com.
pub fn foot_kinematics_from_markers(
    time: &[f64],
    heel: Marker<'_>,
    ankle: Marker<'_>,
    toe: Marker<'_>,
    options: &MarkerOptions,
) -> Result<MarkerKinematics, KinematicsError> {
    foot_kinematics_from_markers_timed(time, [heel, ankle, toe], options, &mut Duration::default())
}

/// [`foot_kinematics_from_markers`] of `[heel, ankle, toe]`, the time the filter took added
/// to `spent`.
pub fn foot_kinematics_from_markers_timed(
    time: &[f64],
    [heel, ankle, toe]: [Marker<'_>; 3],
    options: &MarkerOptions,
    spent: &mut Duration,
) -> Result<MarkerKinematics, KinematicsError> {
    check_time(time)?;
    check_option("max_gap_s", options.max_gap_s, 0.0)?;
    check_option("angle_offset_rad", options.angle_offset_rad, f64::MIN)?;
    check_option("ankle_offset.x", options.ankle_offset.x, f64::MIN)?;
    check_option("ankle_offset.y", options.ankle_offset.y, f64::MIN)?;

    let reference = reference_frame(time, [heel, ankle, toe], options.reference_from_s);

    let mut gaps = Vec::new();
    let heel_xy = fill_marker(time, heel, options.max_gap_s, &mut gaps)?;
    let ankle_xy = fill_marker(time, ankle, options.max_gap_s, &mut gaps)?;
    let toe_xy = fill_marker(time, toe, options.max_gap_s, &mut gaps)?;

    let n = time.len();
    let angle: Vec<f64> = unwrap_angle(&heel_toe_angle(time, (heel, &heel_xy), (toe, &toe_xy))?)
        .into_iter()
        .map(|a| a + options.angle_offset_rad)
        .collect();
    let (mut centre_x, mut centre_y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for ((&theta, &x), &y) in angle.iter().zip(&ankle_xy.0).zip(&ankle_xy.1) {
        let offset = rotate(theta, options.ankle_offset);
        centre_x.push(x + offset.x);
        centre_y.push(y + offset.y);
    }

    let Some(r) = reference else {
        return Err(KinematicsError::NoCompleteFrame {
            markers: format!("{}, {}, {}", heel.name, ankle.name, toe.name),
        });
    };
    let ankle_to_toe = Vector2::new(toe.x[r] - ankle.x[r], toe.y[r] - ankle.y[r]);
    // R(θ₀)ᵀ·v = R(−θ₀)·v.
    let toe_local = rotate(-angle[r], ankle_to_toe) - options.ankle_offset;
    let com_local = match options.com {
        ComOffset::FootFrame(c) => c,
        ComOffset::AnkleToeMidpoint => toe_local / 2.0,
    };

    let names = (
        format!("{} ankle centre x", ankle.name),
        format!("{} ankle centre y", ankle.name),
        format!("foot angle {}→{}", heel.name, toe.name),
    );
    let series = [
        Series::new(&names.0, &centre_x),
        Series::new(&names.1, &centre_y),
        Series::new(&names.2, &angle),
    ];
    let kinematics =
        foot_kinematics_from_pose_timed(time, series, com_local, options.filter, spent)?;
    Ok(MarkerKinematics {
        kinematics,
        gaps,
        reference_time: time[r],
        toe_local,
        segment_length_m: toe_local.norm(),
    })
}

/// The first frame with every marker present (before filling) at or after `from_s`, else
/// the first at all.
fn reference_frame(time: &[f64], markers: [Marker<'_>; 3], from_s: Option<f64>) -> Option<usize> {
    let complete = |i: usize| {
        markers.iter().all(|m| {
            m.x.get(i).is_some_and(|v| v.is_finite()) && m.y.get(i).is_some_and(|v| v.is_finite())
        })
    };
    let from = from_s.map_or(0, |t| time.partition_point(|&x| x < t - 1e-9));
    (from..time.len())
        .find(|&i| complete(i))
        .or_else(|| (0..time.len()).find(|&i| complete(i)))
}

/// The angle of the heel-to-toe line per sample, rad (atan2, not unwrapped), from the filled
/// coordinates of each; an error naming both markers where they coincide.
fn heel_toe_angle(
    time: &[f64],
    (heel, heel_xy): (Marker<'_>, &(Vec<f64>, Vec<f64>)),
    (toe, toe_xy): (Marker<'_>, &(Vec<f64>, Vec<f64>)),
) -> Result<Vec<f64>, KinematicsError> {
    let mut angle = Vec::with_capacity(time.len());
    for (i, &t) in time.iter().enumerate() {
        let dx = toe_xy.0[i] - heel_xy.0[i];
        let dy = toe_xy.1[i] - heel_xy.1[i];
        let length = dx.hypot(dy);
        if length.is_nan() || length <= 1e-6 {
            return Err(KinematicsError::DegenerateFoot {
                heel: heel.name.to_string(),
                toe: toe.name.to_string(),
                time: t,
            });
        }
        angle.push(dy.atan2(dx));
    }
    Ok(angle)
}

/// Fills both coordinates of `marker`, appending the gaps to `report`.
fn fill_marker(
    time: &[f64],
    marker: Marker<'_>,
    max_gap_s: f64,
    report: &mut Vec<FilledGap>,
) -> Result<(Vec<f64>, Vec<f64>), KinematicsError> {
    let fill = |axis: char, values: &[f64]| {
        if values.len() != time.len() {
            return Err(KinematicsError::Length {
                column: format!("marker {} {axis}", marker.name),
                expected: time.len(),
                got: values.len(),
            });
        }
        fill_gaps(time, values, max_gap_s).map_err(|error| KinematicsError::MarkerGap {
            marker: marker.name.to_string(),
            axis,
            error,
        })
    };
    let (x, x_gaps) = fill('x', marker.x)?;
    let (y, y_gaps) = fill('y', marker.y)?;
    let same = |a: &Gap, b: &Gap| a.start_index == b.start_index && a.samples == b.samples;
    let entry = |gap: &Gap, coordinates| FilledGap {
        marker: marker.name.to_string(),
        coordinates,
        start_time: gap.start_time,
        end_time: gap.end_time,
        samples: gap.samples,
    };
    let mut gaps: Vec<(usize, FilledGap)> = Vec::new();
    for gap in &x_gaps {
        let both = y_gaps.iter().any(|g| same(g, gap));
        gaps.push((gap.start_index, entry(gap, if both { "x, y" } else { "x" })));
    }
    for gap in y_gaps.iter().filter(|g| !x_gaps.iter().any(|x| same(x, g))) {
        gaps.push((gap.start_index, entry(gap, "y")));
    }
    gaps.sort_by_key(|(start, _)| *start);
    report.extend(gaps.into_iter().map(|(_, gap)| gap));
    Ok((x, y))
}
