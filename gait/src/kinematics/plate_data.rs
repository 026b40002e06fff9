//! The plates as the kinematics take them: the file's samples (copied only for a plate
//! whose gaps [`super::plate_gaps`] bridged) less the baseline [`super::baseline`] found on
//! it, corrected where a sample is read rather than all at once. A plate's samples are
//! about 400 KB (walk.c3d) and the kinematics read every sample's force but the centre of
//! pressure and the moment only at the frames (one analog sample in 20): correcting and
//! recomputing every sample of a copy cost more than the rest of the plates' work.
//!
//! A corrected sample is what subtracting the baseline in place gave: the force and moment
//! less the baseline's (the same IEEE subtraction), the CoP recomputed from them on the
//! surface (`cop_and_free_moment`), NaN at or below the threshold.

use crate::c3d::ForcePlate;
use nalgebra::Vector3;
use std::borrow::Cow;

/// One plate: its samples (the file's, or bridged), the baseline to remove from each.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateData<'a> {
    plate: Cow<'a, ForcePlate>,
    /// Force and moment removed from every sample, lab frame.
    baseline: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The force along the normal above which a recomputed CoP is defined, N.
    threshold: f64,
}

impl<'a> PlateData<'a> {
    /// `plate` with no baseline removed; `threshold` as the reader's CoP threshold, N.
    pub fn new(plate: Cow<'a, ForcePlate>, threshold: f64) -> PlateData<'a> {
        PlateData {
            plate,
            baseline: None,
            threshold,
        }
    }

    /// The plate's geometry and its samples before the baseline is removed.
    pub fn plate(&self) -> &ForcePlate {
        &self.plate
    }

    /// The plate, to bridge its gaps in (copied from the file's on the first change).
    pub(super) fn plate_mut(&mut self) -> &mut ForcePlate {
        self.plate.to_mut()
    }

    /// Removes `force` and `moment` (lab frame) from every sample read from now on.
    pub(super) fn remove_baseline(&mut self, force: Vector3<f64>, moment: Vector3<f64>) {
        self.baseline = Some((force, moment));
    }

    /// This plate with the samples `force` and `moment` (lab frame, about the surface
    /// centre) and no baseline: a low-passed copy. It has no CoP or free moment: what
    /// reads it takes the wrench only.
    pub(super) fn with_load(
        &self,
        force: Vec<Vector3<f64>>,
        moment: Vec<Vector3<f64>>,
    ) -> PlateData<'static> {
        let plate = &*self.plate;
        let plate = ForcePlate {
            force,
            moment,
            cop: Vec::new(),
            free_moment: Vec::new(),
            channels: plate.channels.clone(),
            ..*plate
        };
        PlateData::new(Cow::Owned(plate), self.threshold)
    }

    /// The analog samples.
    pub fn samples(&self) -> usize {
        self.plate.force.len()
    }

    /// Sample `s`'s force on the foot, lab frame, N; `None` past the last sample.
    pub fn force(&self, s: usize) -> Option<Vector3<f64>> {
        let force = *self.plate.force.get(s)?;
        Some(match &self.baseline {
            Some((removed, _)) => force - removed,
            None => force,
        })
    }

    /// Sample `s`'s moment about the surface centre, lab frame, N·(POINT:UNITS).
    pub fn moment(&self, s: usize) -> Option<Vector3<f64>> {
        let moment = *self.plate.moment.get(s)?;
        Some(match &self.baseline {
            Some((_, removed)) => moment - removed,
            None => moment,
        })
    }

    /// Every sample's force, in order.
    pub fn forces(&self) -> impl Iterator<Item = Vector3<f64>> + '_ {
        (0..self.samples()).filter_map(|s| self.force(s))
    }

    /// Sample `s`'s centre of pressure, lab frame (NaN at or below the threshold): the
    /// file's (or the bridge's), recomputed from the corrected load once a baseline is
    /// removed.
    pub fn cop(&self, s: usize) -> Option<Vector3<f64>> {
        if self.baseline.is_none() {
            return self.plate.cop.get(s).copied();
        }
        let (force, moment) = (self.force(s)?, self.moment(s)?);
        Some(cop_and_free_moment(&self.plate, force, moment, self.threshold).0)
    }

    /// Sample `s`'s wrench about the lab origin ([`ForcePlate::origin_wrench`]), corrected.
    pub fn origin_wrench(&self, s: usize) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let (force, moment) = (self.force(s)?, self.moment(s)?);
        Some(self.plate.wrench_about_origin(force, moment))
    }
}

/// The CoP (on the surface, lab frame) and free moment of `plate`'s load `force`, `moment`
/// (lab frame, the moment about the surface centre); NaN while the force along the plate's
/// normal is at most `threshold`.
pub(super) fn cop_and_free_moment(
    plate: &ForcePlate,
    force: Vector3<f64>,
    moment: Vector3<f64>,
    threshold: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let centre = plate.centre();
    let r = plate.rotation;
    // plate frame: f, m about the centre; CoP p on the surface, free moment t
    let (f, m) = (r.transpose() * force, r.transpose() * moment);
    if f.z.abs() > threshold {
        let p = crate::c3d::plates::surface_cop(&f, &m);
        (r * p + centre, r * (m + f.cross(&p)))
    } else {
        (Vector3::repeat(f64::NAN), Vector3::repeat(f64::NAN))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::c3d::PlateType;
    use nalgebra::Matrix3;

    /// A level plate (z up) centred at `centre` holding the recorded `samples` (force,
    /// moment about the centre), its CoP and free moment as the reader gives them.
    fn plate(centre: Vector3<f64>, samples: &[(Vector3<f64>, Vector3<f64>)]) -> ForcePlate {
        let (a, b) = (Vector3::new(200.0, 0.0, 0.0), Vector3::new(0.0, 300.0, 0.0));
        let mut plate = ForcePlate {
            kind: PlateType::Type2,
            channels: (0..6).collect(),
            corners: [
                centre + a + b,
                centre - a + b,
                centre - a - b,
                centre + a - b,
            ],
            origin: Vector3::zeros(),
            rotation: Matrix3::identity(),
            force: samples.iter().map(|s| s.0).collect(),
            moment: samples.iter().map(|s| s.1).collect(),
            cop: Vec::new(),
            free_moment: Vec::new(),
        };
        for &(f, m) in samples {
            let (cop, free) = cop_and_free_moment(&plate, f, m, 20.0);
            plate.cop.push(cop);
            plate.free_moment.push(free);
        }
        plate
    }

    /// A baseline removed where the samples are read: the force, the moment, the CoP and the
    /// origin wrench are the closed forms of the load without the offset (r × F + T about the
    /// centre, the CoP at the point of application), the CoP NaN on an unloaded sample, and
    /// the file's plate is neither copied nor changed.
    #[test]
    fn a_baseline_is_removed_where_the_samples_are_read() {
        let centre = Vector3::new(100.0, 200.0, 0.0);
        let (force, point, free) = (
            Vector3::new(10.0, -20.0, 700.0),
            Vector3::new(150.0, 180.0, 0.0),
            Vector3::new(0.0, 0.0, 300.0),
        );
        let moment = (point - centre).cross(&force) + free;
        let (offset_f, offset_m) = (
            Vector3::new(3.0, -2.0, 15.0),
            Vector3::new(40.0, -25.0, 60.0),
        );
        let recorded = plate(
            centre,
            &[(force + offset_f, moment + offset_m), (offset_f, offset_m)],
        );
        let mut data = PlateData::new(Cow::Borrowed(&recorded), 20.0);
        data.remove_baseline(offset_f, offset_m);
        let close = |what: &str, got: Vector3<f64>, want: Vector3<f64>| {
            assert!(
                (got - want).amax() < 1e-9 * want.amax().max(1.0),
                "{what}: {got} ≠ {want}"
            );
        };
        close("force", data.force(0).unwrap(), force);
        close("moment", data.moment(0).unwrap(), moment);
        close("CoP", data.cop(0).unwrap(), point);
        let (f, m_o) = data.origin_wrench(0).unwrap();
        close("origin force", f, force);
        close("origin moment", m_o, point.cross(&force) + free);
        assert!(data.cop(1).unwrap().iter().all(|v| v.is_nan()));
        assert_eq!(data.force(1), Some(Vector3::zeros()));
        assert_eq!(data.force(2), None);
        assert_eq!(data.forces().count(), 2);
        // the recorded CoP (with the offset) is the file's, untouched, and nothing was copied
        assert!(matches!(data.plate, Cow::Borrowed(_)));
        assert!((recorded.cop[0] - point).amax() > 1.0);
    }

    /// Only a plate whose gap is bridged is copied: the others stay the file's.
    #[test]
    fn only_a_bridged_plate_is_copied() {
        let sample = (Vector3::new(0.0, 0.0, 700.0), Vector3::new(10.0, 20.0, 0.0));
        let mut samples = vec![sample; 12];
        let whole = plate(Vector3::zeros(), &samples);
        samples[6].0.z = f64::NAN;
        let gap = plate(Vector3::zeros(), &samples);
        let time: Vec<f64> = (0..12).map(|s| s as f64 * 0.001).collect();
        let plates = [whole, gap];
        let (data, gaps) = super::super::plate_gaps::bridge_plate_gaps(&plates, &time, 0.1, 20.0);
        assert_eq!(gaps.len(), 1);
        assert!(gaps[0].bridged && gaps[0].plate == 2);
        assert!(matches!(data[0].plate, Cow::Borrowed(_)));
        assert!(matches!(data[1].plate, Cow::Owned(_)));
        let bridged = data[1].force(6).unwrap();
        assert!((bridged - sample.0).amax() < 1e-9, "{bridged}");
        assert!(plates[1].force[6].z.is_nan());
    }
}
