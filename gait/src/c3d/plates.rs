//! Force plates (FORCE_PLATFORM group) of TYPE 1, 2, 3 and 4: the ground reaction on the
//! foot, its centre of pressure and the free moment, in the lab frame.
//!
//! # Conventions
//! - The load is the reaction *on the foot* (the ground reaction). The plate channels of C3D
//!   files, rotated into the lab by the CORNERS axes below, already are that load: on every
//!   file checked (walk.c3d's Vicon Nexus AMTI plates, the raw AMTI plates of c3d.org's
//!   Sample01 and Sample10, the Kistler plates of TYPE-3.c3d) the vertical force during stance
//!   comes out pointing up in the lab (z up: the markers' heights), about one body weight
//!   (walk.c3d: peak 988 N for 73.4 kg), with F_z < 0 in the z-down plate frame. Negating it as
//!   "the force of the foot on the plate" would make the reaction pull the foot into the floor.
//!   So nothing is negated: force, moment and free moment are as ezc3d's `force`, `moment`,
//!   `Tz`, and the centre of pressure as its `center_of_pressure`.
//! - Plate axes from FORCE_PLATFORM:CORNERS (lab coordinates of the four surface corners,
//!   in plate quadrants 1–4): x along corner 1 − corner 2, y along corner 1 − corner 4 (made
//!   orthogonal to x), z = x × y. The rotation R = [x y z] takes plate to lab coordinates.
//!   Plates whose z points down (AMTI, as in walk.c3d) give a z axis pointing down: no sign
//!   is assumed, everything follows from the corners.
//! - FORCE_PLATFORM:ORIGIN (TYPE 2 and 4, c3d.org "TYPE-2"): the vector from the plate's
//!   measurement origin to the geometric centre of its working surface, in plate coordinates;
//!   with z down and the origin below the surface its z is negative. Older AMTI calibrations
//!   give z positive: a positive z is taken as that convention and the whole vector negated
//!   (as ezc3d and Visual3D do). TYPE 3 (Kistler): ORIGIN = (a, b, az0), the sensor offsets
//!   and the (negative) depth of the sensor plane. TYPE 1: not used.
//! - Moments are about the surface centre: M_c = M + F × ORIGIN. The centre of pressure on
//!   the surface plane, in plate coordinates from the centre: (−M_c,y / F_z, M_c,x / F_z, 0);
//!   the free moment is the moment about the CoP, (0, 0, M_c,z + F_x·y − F_y·x) in plate
//!   coordinates. In the lab: CoP = R·cop + the corners' mean. The kinematics take the
//!   wrench about the lab origin, M_O = M_c + c × F in lab axes
//!   ([`ForcePlate::origin_wrench`], the one place it is expressed in their frame).
//! - TYPE 1: channels Fx Fy Fz Px Py Tz; the CoP (Px, Py) is from the surface centre.
//!   TYPE 2: Fx Fy Fz Mx My Mz. TYPE 4: the same six channels through CAL_MATRIX (6 × 6,
//!   first index fastest: row i, column j = value[i + 6j]; output = CAL_MATRIX · channels).
//!   TYPE 3: fx12 fx34 fy14 fy23 fz1 fz2 fz3 fz4 (Kistler's formulae: Fx = fx12 + fx34, …,
//!   Mx = b(fz1 + fz2 − fz3 − fz4), My = a(−fz1 + fz2 + fz3 − fz4), Mz = b(fx34 − fx12) +
//!   a(fy14 − fy23), then the moments about the surface), with the Kistler CoP correction
//!   polynomial FORCE_PLATFORM:FPCOPPOLY (12 coefficients per plate) when the file has one.
//! - The CoP and free moment are NaN while the force normal to the plate (|F_z| in plate
//!   coordinates, the vertical force for a plate in the floor) is at most the threshold
//!   (default 20 N, [`super::ReadOptions::cop_threshold_n`]).
//! - Units are the file's: forces in the analog units (N), moments in N·(POINT:UNITS), the
//!   CoP in POINT:UNITS (walk.c3d: N, N·mm, mm).

use super::error::C3dError;
use super::parameters::{Parameter, Parameters};
use super::Analogs;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use std::path::Path;

/// The plate types read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlateType {
    /// Fx Fy Fz Px Py Tz.
    Type1,
    /// Fx Fy Fz Mx My Mz (AMTI-style).
    Type2,
    /// Eight channels (Kistler).
    Type3,
    /// As TYPE 2 through the CAL_MATRIX.
    Type4,
}

/// One plate: its geometry and, per analog sample, the load on the foot in the lab frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePlate {
    /// Its FORCE_PLATFORM:TYPE.
    pub kind: PlateType,
    /// FORCE_PLATFORM:CHANNEL, 0-based analog channels.
    pub channels: Vec<usize>,
    /// The four corners, lab coordinates.
    pub corners: [Vector3<f64>; 4],
    /// ORIGIN as used (after the sign convention above), plate coordinates.
    pub origin: Vector3<f64>,
    /// Plate-to-lab rotation [x y z].
    pub rotation: Matrix3<f64>,
    /// Ground reaction force on the foot, lab frame, N; one per analog sample.
    pub force: Vec<Vector3<f64>>,
    /// Moment on the foot about the surface centre, lab frame, N·(POINT:UNITS).
    pub moment: Vec<Vector3<f64>>,
    /// Centre of pressure, lab frame, POINT:UNITS; NaN while |F_z| is at most the threshold.
    pub cop: Vec<Vector3<f64>>,
    /// Free moment on the foot about the CoP (along the plate normal), lab frame; NaN at or
    /// below the threshold.
    pub free_moment: Vec<Vector3<f64>>,
}

impl ForcePlate {
    /// The centre of the working surface (mean of the corners), lab frame.
    pub fn centre(&self) -> Vector3<f64> {
        self.corners.iter().sum::<Vector3<f64>>() / 4.0
    }

    /// Sample `s`'s wrench in the frame the kinematics use: the force and its moment about
    /// the lab origin, lab axes (N, N·(POINT:UNITS)): M_O = M_c + c × F with c the surface
    /// centre. `None` past the last sample.
    pub fn origin_wrench(&self, s: usize) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let (force, moment) = (self.force.get(s)?, self.moment.get(s)?);
        Some(self.wrench_about_origin(*force, *moment))
    }

    /// The load `force`, `moment` (about the surface centre, lab axes) of this plate as
    /// [`ForcePlate::origin_wrench`] gives it: the force and M_O = M_c + c × F.
    pub fn wrench_about_origin(
        &self,
        force: Vector3<f64>,
        moment: Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        (force, moment + self.centre().cross(&force))
    }
}

/// The plates of FORCE_PLATFORM:USED (none when the group or USED is absent or zero).
pub fn read(
    parameters: &Parameters,
    analogs: &Analogs,
    threshold: f64,
    path: &Path,
) -> Result<Vec<ForcePlate>, C3dError> {
    let Some(group) = PlateGroup::read(parameters, analogs, path)? else {
        return Ok(Vec::new());
    };
    (0..group.used)
        .map(|i| plate(&group, i, analogs, threshold))
        .collect()
}

/// The FORCE_PLATFORM parameters every plate reads, with their values.
struct PlateGroup<'p> {
    parameters: &'p Parameters,
    path: &'p Path,
    /// FORCE_PLATFORM:USED.
    used: usize,
    types: (&'p Parameter, Vec<f64>),
    channel: (&'p Parameter, Vec<f64>),
    /// Rows of CHANNEL: the channels per plate.
    rows: usize,
    corners: (&'p Parameter, Vec<f64>),
    origin: (&'p Parameter, Vec<f64>),
    poly: Option<&'p Parameter>,
}

impl<'p> PlateGroup<'p> {
    /// None when FORCE_PLATFORM:USED is absent or 0; an error when a parameter the plates
    /// need is missing or USED exceeds the analog channels.
    fn read(
        parameters: &'p Parameters,
        analogs: &Analogs,
        path: &'p Path,
    ) -> Result<Option<PlateGroup<'p>>, C3dError> {
        let Some(used_parameter) = parameters.get("FORCE_PLATFORM", "USED") else {
            return Ok(None);
        };
        let used = used_parameter.count(path)?;
        if used == 0 {
            return Ok(None);
        }
        // bounds what is allocated below by the analog data already read
        if used > analogs.labels.len() {
            return Err(used_parameter.error(
                path,
                format!(
                    "{used} plates but only {} analog channels",
                    analogs.labels.len()
                ),
            ));
        }
        let mut group = PlateGroup {
            parameters,
            path,
            used,
            types: (used_parameter, Vec::new()),
            channel: (used_parameter, Vec::new()),
            rows: 0,
            corners: (used_parameter, Vec::new()),
            origin: (used_parameter, Vec::new()),
            poly: parameters.get("FORCE_PLATFORM", "FPCOPPOLY"),
        };
        group.types = group.with_numbers("TYPE")?;
        group.channel = group.with_numbers("CHANNEL")?;
        group.rows = (group.channel.0.dimensions.first().copied()).unwrap_or(group.channel.1.len());
        group.corners = group.with_numbers("CORNERS")?;
        group.origin = group.with_numbers("ORIGIN")?;
        Ok(Some(group))
    }

    /// FORCE_PLATFORM:`name`, refused by name when missing.
    fn get(&self, name: &str) -> Result<&'p Parameter, C3dError> {
        self.parameters.get("FORCE_PLATFORM", name).ok_or_else(|| {
            C3dError::new(
                self.path,
                format!("missing, but FORCE_PLATFORM:USED is {}", self.used),
            )
            .in_parameter(format!("FORCE_PLATFORM:{name}"))
        })
    }

    fn with_numbers(&self, name: &str) -> Result<(&'p Parameter, Vec<f64>), C3dError> {
        let p = self.get(name)?;
        Ok((p, p.numbers(self.path)?))
    }

    /// Plate `i`'s TYPE.
    fn kind(&self, i: usize) -> Result<PlateType, C3dError> {
        let (types, values) = &self.types;
        match values.get(i).copied() {
            Some(1.0) => Ok(PlateType::Type1),
            Some(2.0) => Ok(PlateType::Type2),
            Some(3.0) => Ok(PlateType::Type3),
            Some(4.0) => Ok(PlateType::Type4),
            Some(other) => Err(types.error(
                self.path,
                format!(
                    "plate {}: type {other} is not read (only TYPE 1, 2, 3 and 4)",
                    i + 1
                ),
            )),
            None => Err(types.error(
                self.path,
                format!(
                    "has {} values, FORCE_PLATFORM:USED is {}",
                    values.len(),
                    self.used
                ),
            )),
        }
    }

    /// Plate `i`'s analog channels, 0-based: 8 for TYPE 3, else 6, each of a channel of
    /// the file whose ANALOG:SCALE is not 0.
    fn channels(
        &self,
        i: usize,
        kind: PlateType,
        analogs: &Analogs,
    ) -> Result<Vec<usize>, C3dError> {
        let (channel, values) = &self.channel;
        let (number, rows, width) = (i + 1, self.rows, analogs.labels.len());
        let n = if kind == PlateType::Type3 { 8 } else { 6 };
        if rows < n {
            return Err(channel.error(
                self.path,
                format!(
                    "plate {number}: {rows} channels per plate, TYPE {} needs {n}",
                    self.types.1[i]
                ),
            ));
        }
        let mut channels = Vec::with_capacity(n);
        for k in 0..n {
            let value = values.get(i * rows + k).copied().ok_or_else(|| {
                channel.error(
                    self.path,
                    format!(
                        "plate {number}: has {} values, not enough for {} plates",
                        values.len(),
                        self.used
                    ),
                )
            })?;
            if value.fract() != 0.0 || value < 1.0 || value > width as f64 {
                return Err(channel.error(
                    self.path,
                    format!(
                        "plate {number}: channel {value} is not one of the {width} analog channels"
                    ),
                ));
            }
            channels.push(value as usize - 1);
        }
        for &c in &channels {
            let user = format!("force plate {number}, FORCE_PLATFORM:CHANNEL");
            super::read::check_scale(self.parameters, analogs, c, &user, self.path)?;
        }
        Ok(channels)
    }

    /// Plate `i`'s four corners, lab frame, each finite.
    fn corners(&self, i: usize) -> Result<[Vector3<f64>; 4], C3dError> {
        let (corners, values) = &self.corners;
        let corner = |k: usize| -> Result<Vector3<f64>, C3dError> {
            let at = i * 12 + k * 3;
            match values.get(at..at + 3) {
                Some(v) if v.iter().all(|x| x.is_finite()) => Ok(Vector3::new(v[0], v[1], v[2])),
                Some(_) => Err(corners.error(
                    self.path,
                    format!("plate {}: corner {} is not finite", i + 1, k + 1),
                )),
                None => Err(corners.error(
                    self.path,
                    format!(
                        "has {} values, {} plates need {}",
                        values.len(),
                        self.used,
                        12 * self.used
                    ),
                )),
            }
        };
        Ok([corner(0)?, corner(1)?, corner(2)?, corner(3)?])
    }

    /// The plate-to-lab rotation of plate `i` from its corners (see the conventions).
    fn rotation(&self, i: usize, c: &[Vector3<f64>; 4]) -> Result<Matrix3<f64>, C3dError> {
        let x = c[0] - c[1];
        let y0 = c[0] - c[3];
        let z = x.cross(&y0);
        let y = z.cross(&x);
        let (nx, ny, nz) = (x.norm(), y.norm(), z.norm());
        if !(nx > 0.0 && ny > 0.0 && nz > 0.0) {
            return Err(self.corners.0.error(
                self.path,
                format!("plate {}: the corners do not span a surface", i + 1),
            ));
        }
        Ok(Matrix3::from_columns(&[x / nx, y / ny, z / nz]))
    }

    /// Plate `i`'s ORIGIN as used: TYPE 1 keeps only z; a positive z is the older AMTI
    /// convention and the vector is negated.
    fn origin(&self, i: usize, kind: PlateType) -> Result<Vector3<f64>, C3dError> {
        let (origin, values) = &self.origin;
        let mut o = match values.get(i * 3..i * 3 + 3) {
            Some(v) if v.iter().all(|x| x.is_finite()) => Vector3::new(v[0], v[1], v[2]),
            Some(_) => return Err(origin.error(self.path, format!("plate {}: not finite", i + 1))),
            None => {
                return Err(origin.error(
                    self.path,
                    format!(
                        "has {} values, {} plates need {}",
                        values.len(),
                        self.used,
                        3 * self.used
                    ),
                ))
            }
        };
        if kind == PlateType::Type1 {
            o = Vector3::new(0.0, 0.0, o.z);
        }
        if o.z > 0.0 {
            o = -o;
        }
        Ok(o)
    }

    /// Plate `i`'s 12 FPCOPPOLY coefficients, for a TYPE 3 plate of a file that has them.
    fn polynomial(&self, i: usize, kind: PlateType) -> Result<Option<Vec<f64>>, C3dError> {
        let (PlateType::Type3, Some(p)) = (kind, self.poly) else {
            return Ok(None);
        };
        let v = p.numbers(self.path)?;
        let k = v.get(i * 12..i * 12 + 12).map(|s| s.to_vec());
        if let Some(bad) = k.iter().flatten().find(|x| !x.is_finite()) {
            return Err(p.error(
                self.path,
                format!(
                    "plate {}: a coefficient is {bad}, not a finite number",
                    i + 1
                ),
            ));
        }
        Ok(k)
    }
}

/// Plate `i`: its geometry, then its load at every analog sample.
fn plate(
    group: &PlateGroup,
    i: usize,
    analogs: &Analogs,
    threshold: f64,
) -> Result<ForcePlate, C3dError> {
    let kind = group.kind(i)?;
    let channels = group.channels(i, kind, analogs)?;
    let corners = group.corners(i)?;
    let rotation = group.rotation(i, &corners)?;
    let origin = group.origin(i, kind)?;
    let calibration = match kind {
        PlateType::Type4 => Some(calibration(
            group.get("CAL_MATRIX")?,
            i,
            group.used,
            group.path,
        )?),
        _ => None,
    };
    let sensor = Sensor {
        kind,
        origin,
        calibration,
        polynomial: group.polynomial(i, kind)?,
    };
    // where each channel's values are held (every channel CHANNEL names is read)
    let mut at = Vec::with_capacity(channels.len());
    for &c in &channels {
        at.push(analogs.stored_index(c).ok_or_else(|| {
            C3dError::new(
                group.path,
                format!("plate {}: channel {} was not read", i + 1, c + 1),
            )
            .in_parameter("FORCE_PLATFORM:CHANNEL")
        })?);
    }
    let mut plate = ForcePlate::unloaded(kind, channels, corners, origin, rotation);
    plate.push_loads(&sensor, analogs, &at, threshold);
    Ok(plate)
}

/// What turns a plate's channels into its load, in plate coordinates.
struct Sensor {
    kind: PlateType,
    /// ORIGIN as used.
    origin: Vector3<f64>,
    /// TYPE 4's CAL_MATRIX.
    calibration: Option<Matrix6<f64>>,
    /// TYPE 3's FPCOPPOLY.
    polynomial: Option<Vec<f64>>,
}

/// A plate's load in plate coordinates: force, moment about the surface centre, CoP from
/// the centre, free moment.
struct Load {
    force: Vector3<f64>,
    moment: Vector3<f64>,
    cop: Vector3<f64>,
    free: Vector3<f64>,
}

impl Sensor {
    /// The load of one sample, `ch(k)` being the plate's k-th channel.
    fn load(&self, ch: impl Fn(usize) -> f64) -> Load {
        if self.kind == PlateType::Type1 {
            let force = Vector3::new(ch(0), ch(1), ch(2));
            let cop = Vector3::new(ch(3), ch(4), 0.0);
            let free = Vector3::new(0.0, 0.0, ch(5));
            // moment about the centre of a force at the CoP plus the free moment
            return Load {
                force,
                moment: cop.cross(&force) + free,
                cop,
                free,
            };
        }
        let (f, m, surface) = if self.kind == PlateType::Type3 {
            let (f, m) = kistler(self.origin.x, self.origin.y, &ch);
            (f, m, Vector3::new(0.0, 0.0, self.origin.z))
        } else {
            let mut raw = Vector6::new(ch(0), ch(1), ch(2), ch(3), ch(4), ch(5));
            if let Some(cal) = &self.calibration {
                raw = cal * raw;
            }
            (
                raw.fixed_rows::<3>(0).into(),
                raw.fixed_rows::<3>(3).into(),
                self.origin,
            )
        };
        let m_c = m + f.cross(&surface);
        let mut cop = surface_cop(&f, &m_c);
        if let Some(k) = &self.polynomial {
            cop = kistler_cop_correction(k, cop);
        }
        Load {
            force: f,
            moment: m_c,
            cop,
            free: m_c + f.cross(&cop),
        }
    }
}

/// The centre of pressure on the surface plane, plate coordinates from the surface centre,
/// of the force `f` whose moment about that centre is `m_c` (both plate coordinates).
pub(crate) fn surface_cop(f: &Vector3<f64>, m_c: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-m_c.y / f.z, m_c.x / f.z, 0.0)
}

/// Kistler's force and moment (about the sensor plane's centre) from the eight channels
/// fx12 fx34 fy14 fy23 fz1 fz2 fz3 fz4, sensor offsets `a`, `b`.
fn kistler(a: f64, b: f64, ch: impl Fn(usize) -> f64) -> (Vector3<f64>, Vector3<f64>) {
    let fz = [ch(4), ch(5), ch(6), ch(7)];
    (
        Vector3::new(ch(0) + ch(1), ch(2) + ch(3), fz.iter().sum()),
        Vector3::new(
            b * (fz[0] + fz[1] - fz[2] - fz[3]),
            a * (-fz[0] + fz[1] + fz[2] - fz[3]),
            b * (ch(1) - ch(0)) + a * (ch(2) - ch(3)),
        ),
    )
}

/// The CoP `p` corrected by Kistler's polynomial of coefficients `k` (FPCOPPOLY).
fn kistler_cop_correction(k: &[f64], mut p: Vector3<f64>) -> Vector3<f64> {
    let (x, y) = (p.x, p.y);
    let dx = (k[0] * y.powi(4) + k[1] * y.powi(2) + k[2]) * x.powi(3)
        + (k[3] * y.powi(4) + k[4] * y.powi(2) + k[5]) * x;
    let dy = (k[6] * x.powi(4) + k[7] * x.powi(2) + k[8]) * y.powi(3)
        + (k[9] * x.powi(4) + k[10] * x.powi(2) + k[11]) * y;
    p.x -= dx;
    p.y -= dy;
    p
}

impl ForcePlate {
    /// A plate of this geometry with no samples yet.
    fn unloaded(
        kind: PlateType,
        channels: Vec<usize>,
        corners: [Vector3<f64>; 4],
        origin: Vector3<f64>,
        rotation: Matrix3<f64>,
    ) -> ForcePlate {
        ForcePlate {
            kind,
            channels,
            corners,
            origin,
            rotation,
            force: Vec::new(),
            moment: Vec::new(),
            cop: Vec::new(),
            free_moment: Vec::new(),
        }
    }

    /// Appends the load of every analog sample in the lab frame, the plate's k-th channel
    /// being `analogs`' stored channel `at[k]`; the CoP and free moment NaN while |F_z| is
    /// at most `threshold`.
    fn push_loads(&mut self, sensor: &Sensor, analogs: &Analogs, at: &[usize], threshold: f64) {
        let samples = analogs.samples();
        let (centre, width) = (self.centre(), analogs.stored.len());
        self.force.reserve(samples);
        self.moment.reserve(samples);
        self.cop.reserve(samples);
        self.free_moment.reserve(samples);
        for s in 0..samples {
            let load = sensor.load(|k| analogs.values[s * width + at[k]]);
            self.force.push(self.rotation * load.force);
            self.moment.push(self.rotation * load.moment);
            if load.force.z.abs() > threshold {
                self.cop.push(self.rotation * load.cop + centre);
                self.free_moment.push(self.rotation * load.free);
            } else {
                self.cop.push(Vector3::repeat(f64::NAN));
                self.free_moment.push(Vector3::repeat(f64::NAN));
            }
        }
    }
}

/// Plate `i`'s (0-based) 6 × 6 CAL_MATRIX (row r, column c = value[r + 6c] of its block):
/// the parameter must be 6 × 6 × (at least `used`) and every entry finite. A matrix of
/// another size read as 6 × 6 blocks would mix plates' entries, a NaN would blank every force.
fn calibration(
    cal: &Parameter,
    i: usize,
    used: usize,
    path: &Path,
) -> Result<Matrix6<f64>, C3dError> {
    let values = cal.numbers(path)?;
    let dims = &cal.dimensions;
    let plates = match dims.as_slice() {
        [6, 6] => 1,
        [6, 6, n] => *n,
        _ => 0,
    };
    if plates < used || values.len() < 36 * used {
        let shown: Vec<String> = dims.iter().map(usize::to_string).collect();
        return Err(cal.error(
            path,
            format!(
                "dimensions {} ({} values): TYPE 4 plates need a 6 × 6 matrix each, \
                 6 × 6 × {used} for FORCE_PLATFORM:USED = {used}",
                if shown.is_empty() {
                    "none".to_owned()
                } else {
                    shown.join(" × ")
                },
                values.len()
            ),
        ));
    }
    let block = &values[36 * i..36 * (i + 1)];
    if let Some(k) = block.iter().position(|v| !v.is_finite()) {
        return Err(cal.error(
            path,
            format!(
                "plate {}: row {}, column {} is {}, not a finite number",
                i + 1,
                k % 6 + 1,
                k / 6 + 1,
                block[k]
            ),
        ));
    }
    Ok(Matrix6::from_column_slice(block))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::GroundReactionSeries;

    /// A TYPE 2 plate turned 90° about the vertical, z down (x along lab y, y along lab x),
    /// its surface centre off the lab origin, loaded by a known force at a known point with
    /// a free moment about the vertical: the plate's wrench, its CoP and the origin moment
    /// the kinematics take are the closed forms r × F + T, and the planar CoP derived from
    /// that moment is the point's forward coordinate.
    #[test]
    fn an_offset_rotated_plate_gives_the_origin_moment_and_cop_of_its_load() {
        let (x, y) = (Vector3::new(0.0, 1.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
        let rotation = Matrix3::from_columns(&[x, y, x.cross(&y)]);
        let centre = Vector3::new(1200.0, 300.0, 10.0);
        let (a, b) = (200.0 * x, 300.0 * y);
        let corners = [
            centre + a + b,
            centre - a + b,
            centre - a - b,
            centre + a - b,
        ];
        // the load on the foot, lab frame: N at a point of the surface (mm), N·mm
        let force = Vector3::new(30.0, -120.0, 700.0);
        let point = Vector3::new(1250.0, 220.0, 10.0);
        let free = Vector3::new(0.0, 0.0, 4000.0);
        // the channels: plate coordinates, the moment about the measurement origin, which
        // lies -ORIGIN from the surface centre
        let origin = Vector3::new(1.5, -2.0, -40.0);
        let r = rotation.transpose();
        let f_p = r * force;
        let m_p = (r * (point - centre) + origin).cross(&f_p) + r * free;
        let analogs = Analogs {
            labels: (1..=6).map(|k| format!("A{k}")).collect(),
            units: vec![String::new(); 6],
            rate_hz: 1000.0,
            per_frame: 1,
            stored: (0..6).collect(),
            values: vec![f_p.x, f_p.y, f_p.z, m_p.x, m_p.y, m_p.z],
            scales: vec![1.0; 6],
        };
        let sensor = Sensor {
            kind: PlateType::Type2,
            origin,
            calibration: None,
            polynomial: None,
        };
        let mut plate = ForcePlate::unloaded(
            PlateType::Type2,
            (0..6).collect(),
            corners,
            origin,
            rotation,
        );
        plate.push_loads(&sensor, &analogs, &[0, 1, 2, 3, 4, 5], 20.0);
        assert_eq!(plate.centre(), centre);
        let close = |what: &str, got: Vector3<f64>, want: Vector3<f64>| {
            assert!(
                (got - want).amax() < 1e-9 * want.amax().max(1.0),
                "{what}: {got} ≠ {want}"
            );
        };
        close("force", plate.force[0], force);
        close(
            "moment about the centre",
            plate.moment[0],
            (point - centre).cross(&force) + free,
        );
        close("CoP", plate.cop[0], point);
        close("free moment", plate.free_moment[0], free);
        let (f, m_o) = plate.origin_wrench(0).expect("sample 0");
        close("origin wrench force", f, force);
        close("origin moment", m_o, point.cross(&force) + free);
        assert_eq!(plate.origin_wrench(1), None);

        // walking along lab x, z up: the sagittal normal is x × z = -y, the floor at the
        // centre's height; the CoP the kinematics derive from M_O is the point's x (in m)
        let (forward, up) = (Vector3::x(), Vector3::z());
        let mut ground = GroundReactionSeries::unloaded(&[0.0]);
        let mo = m_o.dot(&forward.cross(&up)) * 1e-3;
        ground.load(0, (force.x, force.z), mo, centre.z * 1e-3);
        assert!(
            (ground.cop_x[0] - point.x * 1e-3).abs() < 1e-12,
            "{}",
            ground.cop_x[0]
        );
        assert_eq!(ground.cop_y[0], centre.z * 1e-3);
    }
}
