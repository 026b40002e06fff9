//! Continuous angles from wrapped ones (atan2 output in (−π, π]).

use std::f64::consts::{PI, TAU};

/// Removes the 2π jumps of angles in rad: wherever consecutive samples differ
/// by more than π, a multiple of 2π is added to this and all later samples so
/// the step becomes the smaller one (as numpy's `unwrap`). NaN samples stay NaN
/// and are skipped.
pub fn unwrap_angle(angles: &[f64]) -> Vec<f64> {
    let mut offset = 0.0;
    let mut previous: Option<f64> = None;
    angles
        .iter()
        .map(|&angle| {
            if !angle.is_finite() {
                return angle;
            }
            if let Some(previous) = previous {
                let step = angle - previous;
                if step.abs() > PI {
                    offset -= (step / TAU).round() * TAU;
                }
            }
            previous = Some(angle);
            angle + offset
        })
        .collect()
}
