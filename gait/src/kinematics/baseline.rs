//! Force-plate baselines: the offset an amplifier that was not zeroed before the trial adds
//! to every sample, estimated from the plate's unloaded periods and removed.
//!
//! The force along the plate's normal is cut into windows of [`WINDOW_S`]; a window is
//! *flat* when its standard deviation is at most [`FLAT_SD_N`] above the quietest window's.
//! Walking on a plate is never flat, standing on it is but far from zero: the unloaded level
//! is the largest group of flat windows whose means lie within [`LEVEL_TOLERANCE_N`] of each
//! other, provided it covers at least [`MIN_UNLOADED_S`] and lies within
//! [`MAX_BASELINE_N`] of zero (else the plate is kept as recorded, and the summary says so).
//! The baseline is the mean force and moment over those windows' samples; subtracting it
//! is exact for the plates whose force and moment are linear in their channels (types 2, 3
//! and 4). The centre of pressure is recomputed from the corrected force and moment
//! ([`PlateData::cop`]).

use super::plate_data::PlateData;
use crate::c3d::ForcePlate;
use nalgebra::Vector3;
use std::fmt;

/// Window length, s.
pub const WINDOW_S: f64 = 0.1;
/// A flat window's standard deviation above the quietest window's, N.
pub const FLAT_SD_N: f64 = 5.0;
/// Flat windows within this of each other are one level, N.
pub const LEVEL_TOLERANCE_N: f64 = 10.0;
/// The unloaded level must cover this much of the recording, s.
pub const MIN_UNLOADED_S: f64 = 0.2;
/// A level further from zero than this is a load (someone standing), not a baseline, N.
pub const MAX_BASELINE_N: f64 = 100.0;

/// The baseline found on one plate (or why none was).
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    /// Plate number, 1-based.
    pub plate: usize,
    /// Force removed, lab frame, N; `None` when the plate was kept as recorded.
    pub force: Option<Vector3<f64>>,
    /// Moment removed, lab frame, N·(POINT:UNITS).
    pub moment: Vector3<f64>,
    /// The unloaded time it was estimated from, s.
    pub unloaded_s: f64,
}

impl fmt::Display for Baseline {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.force {
            Some(v) => write!(
                f,
                "plate {} baseline removed: force ({:+.1}, {:+.1}, {:+.1}) N, moment ({:+.0}, \
                 {:+.0}, {:+.0}) in the lab, from {:.1} s unloaded",
                self.plate,
                v.x,
                v.y,
                v.z,
                self.moment.x,
                self.moment.y,
                self.moment.z,
                self.unloaded_s
            ),
            None => write!(
                f,
                "plate {} kept as recorded: no unloaded period of {MIN_UNLOADED_S} s within \
                 {MAX_BASELINE_N} N of zero to estimate its baseline from",
                self.plate
            ),
        }
    }
}

/// `plates` with their baselines removed (see the module docs; each sample corrected where
/// it is read, [`PlateData`]), and what was removed; `rate_hz` is the analog rate.
pub fn remove_baselines(plates: &mut [PlateData], rate_hz: f64) -> Vec<Baseline> {
    let mut found = Vec::with_capacity(plates.len());
    for (i, data) in plates.iter_mut().enumerate() {
        let window = ((WINDOW_S * rate_hz).round() as usize).max(2);
        let mut baseline = Baseline {
            plate: i + 1,
            force: None,
            moment: Vector3::zeros(),
            unloaded_s: 0.0,
        };
        let plate = data.plate();
        if let Some(windows) = unloaded_windows(plate, window) {
            let samples: Vec<usize> = windows
                .iter()
                .flat_map(|&w| w * window..(w + 1) * window)
                .collect();
            let n = samples.len() as f64;
            let force = samples
                .iter()
                .map(|&s| plate.force[s])
                .sum::<Vector3<f64>>()
                / n;
            let moment = samples
                .iter()
                .map(|&s| plate.moment[s])
                .sum::<Vector3<f64>>()
                / n;
            data.remove_baseline(force, moment);
            baseline.force = Some(force);
            baseline.moment = moment;
            baseline.unloaded_s = n / rate_hz;
        }
        found.push(baseline);
    }
    found
}

/// The windows of the unloaded level, or `None` when there is none (module docs).
fn unloaded_windows(plate: &ForcePlate, window: usize) -> Option<Vec<usize>> {
    let normal: Vector3<f64> = plate.rotation.column(2).into();
    let along: Vec<f64> = plate.force.iter().map(|f| f.dot(&normal)).collect();
    let stats: Vec<(f64, f64)> = along
        .chunks_exact(window)
        .filter(|w| w.iter().all(|v| v.is_finite()))
        .map(|w| {
            let mean = w.iter().sum::<f64>() / w.len() as f64;
            let var = w.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / w.len() as f64;
            (mean, var.sqrt())
        })
        .collect();
    // chunks with a NaN are left out above: index the kept ones by their chunk number
    let index: Vec<usize> = along
        .chunks_exact(window)
        .enumerate()
        .filter(|(_, w)| w.iter().all(|v| v.is_finite()))
        .map(|(i, _)| i)
        .collect();
    let quietest = stats.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    let flat: Vec<usize> = (0..stats.len())
        .filter(|&k| stats[k].1 <= quietest + FLAT_SD_N)
        .collect();
    let group = |k: usize| -> Vec<usize> {
        flat.iter()
            .copied()
            .filter(|&j| (stats[j].0 - stats[k].0).abs() <= LEVEL_TOLERANCE_N)
            .collect()
    };
    let best = flat.iter().map(|&k| group(k)).max_by_key(|g| g.len())?;
    let level = best.iter().map(|&k| stats[k].0).sum::<f64>() / best.len() as f64;
    let covers = best.len() as f64 * WINDOW_S;
    (level.abs() <= MAX_BASELINE_N && covers >= MIN_UNLOADED_S)
        .then(|| best.iter().map(|&k| index[k]).collect())
}
