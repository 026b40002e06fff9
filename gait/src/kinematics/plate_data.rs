//! The plates as the kinematics take them: the file's samples (copied only for a plate
//! whose gaps [`super::plate_gaps`] bridged) less the baseline [`super::baseline`] found on
//! it, corrected where a sample is read rather than all at once. A plate's samples are
//! about 400 KB (walk.c3d) and the kinematics read every sample's force but the centre of
//! pressure and the moment only at the frames (one analog sample in 20): correcting and
//! recomputing every sample of a copy cost more than the rest of the plates' work.
//!
//! A corrected sample is what subtracting the baseline in place gave: the force and moment
//! less the baseline's (the same IEEE subtraction), the CoP recomputed from them on the
//! surface ([`cop_and_free_moment`]), NaN at or below the threshold.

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
