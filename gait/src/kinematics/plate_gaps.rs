//! Missing force-plate samples (a float C3D can store NaN or infinite analog values): never
//! a 0 N ground reaction. A run of samples whose force or moment is not finite is bridged,
//! each component by [`fill_gaps`]'s cubic through the two samples on each side, when it
//! lies inside the recording and its valid neighbours are at most the marker gaps' limit
//! apart ([`super::MarkerOptions::max_gap_s`], `--fill-gaps`, default 0.1 s); the summary
//! names the plate, the samples and the bridge. A longer run, or one at the start or end,
//! stays missing, and every stance it overlaps is not measured, named with the plate and
//! the times: whether that plate carried the foot then is unknown.

use super::plate_data::{cop_and_free_moment, PlateData};
use super::stances::Stance;
use crate::c3d::ForcePlate;
use crate::signal::fill_gaps;
use std::borrow::Cow;
use std::fmt;

/// A run of a plate's analog samples with no finite force or moment.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateGap {
    /// Plate number, 1-based.
    pub plate: usize,
    /// First and last missing analog sample (0-based).
    pub first: usize,
    pub last: usize,
    /// Their times, s.
    pub start_s: f64,
    pub end_s: f64,
    /// Bridged (else left missing).
    pub bridged: bool,
    /// The longest gap bridged, s.
    pub max_gap_s: f64,
}

impl fmt::Display for PlateGap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "plate {}: analog samples {}–{} ({} s to {} s, {} samples) not finite, ",
            self.plate,
            self.first + 1,
            self.last + 1,
            self.start_s,
            self.end_s,
            self.last - self.first + 1
        )?;
        if self.bridged {
            write!(
                f,
                "bridged by a cubic through the two samples on each side (gaps up to {} s are, \
                 --fill-gaps)",
                self.max_gap_s
            )
        } else {
            write!(
                f,
                "not bridged: longer than the {} s bridged (--fill-gaps) or at an end of the \
                 recording",
                self.max_gap_s
            )
        }
    }
}

/// `plates` with their short gaps bridged (see the module docs; a plate is copied only to
/// bridge one) and every gap found; `time` is the analog samples' times, `threshold` the
/// force along the normal above which the CoP of a bridged sample is defined.
pub fn bridge_plate_gaps<'a>(
    plates: &'a [ForcePlate],
    time: &[f64],
    max_gap_s: f64,
    threshold: f64,
) -> (Vec<PlateData<'a>>, Vec<PlateGap>) {
    let limit = max_gap_s * (1.0 + 1e-9) + 1e-12;
    let mut out: Vec<PlateData> = plates
        .iter()
        .map(|p| PlateData::new(Cow::Borrowed(p), threshold))
        .collect();
    let mut gaps = Vec::new();
    for (p, data) in out.iter_mut().enumerate() {
        let plate = data.plate();
        let n = plate.force.len().min(plate.moment.len()).min(time.len());
        let valid = |plate: &ForcePlate, s: usize| {
            plate.force[s]
                .iter()
                .chain(plate.moment[s].iter())
                .all(|v| v.is_finite())
        };
        let mut s = 0;
        while s < n {
            if valid(data.plate(), s) {
                s += 1;
                continue;
            }
            let first = s;
            while s < n && !valid(data.plate(), s) {
                s += 1;
            }
            let last = s - 1;
            let inside = first > 0 && last + 1 < n && time[last + 1] - time[first - 1] <= limit;
            let bridged = inside && bridge(data, time, (first, last), max_gap_s, threshold);
            gaps.push(PlateGap {
                plate: p + 1,
                first,
                last,
                start_s: time[first],
                end_s: time[last],
                bridged,
                max_gap_s,
            });
        }
    }
    (out, gaps)
}

/// Bridges samples `first..=last` of `data`'s plate, each force and moment component
/// through [`fill_gaps`] on the two samples either side; false (the plate unchanged, and
/// not copied) when one cannot be (a neighbour is itself missing).
fn bridge(
    data: &mut PlateData,
    time: &[f64],
    (first, last): (usize, usize),
    max_gap_s: f64,
    threshold: f64,
) -> bool {
    let (lo, hi) = (first.saturating_sub(2), (last + 2).min(time.len() - 1));
    let t = &time[lo..=hi];
    let mut filled = Vec::with_capacity(6);
    for series in [&data.plate().force, &data.plate().moment] {
        for axis in 0..3 {
            let x: Vec<f64> = series[lo..=hi].iter().map(|v| v[axis]).collect();
            match fill_gaps(t, &x, max_gap_s) {
                Ok((values, _)) => filled.push(values),
                Err(_) => return false,
            }
        }
    }
    let plate = data.plate_mut();
    for (k, values) in filled.iter().enumerate() {
        let series = if k < 3 {
            &mut plate.force
        } else {
            &mut plate.moment
        };
        for (s, v) in (lo..=hi).zip(values) {
            series[s][k % 3] = *v;
        }
    }
    for s in first..=last {
        let (cop, free) = cop_and_free_moment(plate, plate.force[s], plate.moment[s], threshold);
        if let Some(c) = plate.cop.get_mut(s) {
            *c = cop;
        }
        if let Some(t) = plate.free_moment.get_mut(s) {
            *t = free;
        }
    }
    true
}

/// Marks each measured stance that a gap left missing overlaps as not measured, naming
/// the plate and the times; also a stance found on no plate, as the gap may be why.
pub fn refuse_stances(stances: &mut [Stance], gaps: &[PlateGap]) {
    for stance in stances
        .iter_mut()
        .filter(|s| s.skipped.is_none() || (s.plates.is_empty() && !s.strike_before_recording))
    {
        let Some(off) = stance.off_s else {
            continue;
        };
        let missing = gaps
            .iter()
            .find(|g| !g.bridged && g.start_s <= off && g.end_s >= stance.strike_s);
        if let Some(g) = missing {
            stance.skipped = Some(format!(
                "plate {} has no data from {} s to {} s ({} analog samples not finite, longer \
                 than the {} s bridged, --fill-gaps, or at an end of the recording)",
                g.plate,
                g.start_s,
                g.end_s,
                g.last - g.first + 1,
                g.max_gap_s
            ));
        }
    }
}
