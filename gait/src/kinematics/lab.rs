//! A gait lab's C3D trial → the FMU's inverse-dynamics inputs for each foot.
//!
//! [`lab_trial`] takes a [`C3d`] and a [`MarkerProfile`] and gives, per foot the profile
//! finds, an [`FmuInputTable`] in the FMU's planar convention, with the stances and the
//! plates that carried them:
//!
//! 1. **Units**: markers and CoP in POINT:UNITS (`mm`, `cm` or `m`) → m; plate moments in
//!    N·(POINT:UNITS) → N·m.
//! 2. **Sagittal plane** ([`SagittalPlane`]): *up* is the lab axis nearest the summed
//!    ground reaction of all plates (the reaction on the feet points up; z without plates);
//!    *forward* is the horizontal part of the mean displacement of the heel markers from
//!    their first to their last frame, or, when that is under 0.2 m (a treadmill), their
//!    principal horizontal direction, signed by the fastest heel motion (swing is forward).
//!    Planar x = forward, y = up, z = x × y (to the subject's right): a 3-D point p maps to
//!    (p·forward, p·up), and the sagittal moment of a wrench is its component along z,
//!    exact for the force's moment whatever the foot's out-of-plane position.
//! 3. **Foot kinematics**: the heel, ankle and toe markers projected into that plane, through
//!    [`foot_kinematics_from_markers`](super::foot_kinematics_from_markers) (6 Hz zero-lag Butterworth by default); the ankle is
//!    the profile's ankle joint centre (`LAJC`/`RAJC`, else Plug-in Gait's `LTIO`/`RTIO`)
//!    when the file has it, else the malleolus marker ([`LabFoot::malleolus`] says why); the foot angle is heel → toe, the COM Winter's midpoint of ankle and
//!    toe.
//! 4. **Plates to feet** ([`PlateLoad`]): each run of samples where a plate's vertical force
//!    exceeds [`LabOptions::threshold_n`] is given to the foot that is in stance and whose
//!    heel–toe segment (horizontal) is within [`LabOptions::near_cop_m`] of the plate's CoP
//!    for at least [`LabOptions::min_frames`] frames of the run. When both feet are, the plate
//!    was struck by both at once: the run is skipped, with a message, and so is any stance it
//!    carried. In stance means: between the side's Foot Strike and Foot Off events
//!    (EVENT:CONTEXTS `Left`/`Right`) when the file has them, else the slower of heel and toe
//!    moving at most [`LabOptions::stance_speed_m_s`] horizontally.
//! 5. **Ground reaction per foot**: the force and the sagittal moment about the lab origin
//!    ([`ForcePlate::origin_wrench`](crate::c3d::ForcePlate::origin_wrench)) of the plates given to that foot, summed per analog
//!    sample, taken at each 3-D frame's first analog sample; CoP on the plate surface: x = (M_O + y_s·F_x)/F_y with y_s the
//!    surface height; `grf.torque` = 0 (the plates' free moment is about the vertical, so its
//!    sagittal component is zero). Below the threshold the foot is unloaded (all zero).
//! 6. **Stances** ([`Stance`]): Foot Strike → the next Foot Off of the same side when the
//!    file has events, else the loaded runs of the plates given to that foot (a run from
//!    the first or to the last analog sample is a stance the recording cuts: not measured).
//!    A foot off within a frame period after the last frame is clipped to it (with a note).
//!
//! Before step 4, each plate's baseline (an amplifier not zeroed) is estimated from its
//! unloaded periods and removed ([`super::baseline`]; [`LabTrial::baselines`]).

use super::baseline::{remove_baselines, Baseline};
use super::bounds::{impossible_frames, refuse_stances as refuse_impossible, Impossible};
use super::plate_data::PlateData;
use super::plate_gaps::{bridge_plate_gaps, refuse_stances as refuse_missing_plates, PlateGap};
use super::profile::{FootMarkers, MarkerProfile, Side};
pub use super::stances::Stance;
use super::window::{foot_window, long_gaps, user_frames};
use super::{
    foot_kinematics_from_markers_timed, FilledGap, Filter, FmuInputTable, GroundReactionSeries,
    Marker, MarkerOptions, Vector2,
};
use crate::c3d::C3d;
use crate::signal::butterworth_lowpass_timed;
use nalgebra::Vector3;
use std::borrow::Cow;
use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

/// Options of [`lab_trial`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabOptions {
    /// Marker gap filling and the kinematics filter.
    pub markers: MarkerOptions,
    /// A plate is loaded while its vertical force exceeds this, N (default 20 N).
    pub threshold_n: f64,
    /// A foot carries the CoP when its heel–toe segment is this near it, horizontally, m
    /// (default 0.10 m).
    pub near_cop_m: f64,
    /// Frames a foot must carry a plate's CoP for to be on the plate (default 3).
    pub min_frames: usize,
    /// Without events, a foot is in stance while its slower marker (heel or toe) moves at most
    /// this fast horizontally, m/s (default 0.8 m/s).
    pub stance_speed_m_s: f64,
    /// Run from this time on, s (`--start-time`; default: the first frame).
    pub start_s: Option<f64>,
    /// Run up to this time, s (`--stop-time`; default: the last frame).
    pub stop_s: Option<f64>,
    /// The plates' force and moment, low-passed at the analog rate before they are taken
    /// at the frames (default: none, as recorded; pyCGM2 filters at 25 Hz).
    pub plate_filter: Filter,
}

impl Default for LabOptions {
    fn default() -> LabOptions {
        LabOptions {
            markers: MarkerOptions::default(),
            threshold_n: super::DEFAULT_STANCE_THRESHOLD_N,
            near_cop_m: 0.10,
            min_frames: 3,
            stance_speed_m_s: 0.8,
            start_s: None,
            stop_s: None,
            plate_filter: Filter::None,
        }
    }
}

/// The sagittal plane: unit vectors of the lab frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagittalPlane {
    /// Walking direction (planar x), horizontal.
    pub forward: Vector3<f64>,
    /// Vertical, up (planar y).
    pub up: Vector3<f64>,
    /// How `forward` was found.
    pub from: &'static str,
}

impl SagittalPlane {
    /// Planar z = forward × up (to the subject's right).
    pub fn normal(&self) -> Vector3<f64> {
        self.forward.cross(&self.up)
    }

    /// A lab point (m) in the plane: (p·forward, p·up).
    pub fn project(&self, p: Vector3<f64>) -> Vector2<f64> {
        Vector2::new(p.dot(&self.forward), p.dot(&self.up))
    }
}

/// A run of a plate's loaded samples, and the foot it was given to.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateLoad {
    /// Plate number (1-based, FORCE_PLATFORM order).
    pub plate: usize,
    /// First loaded analog sample's time, s.
    pub start_s: f64,
    /// Last loaded analog sample's time, s.
    pub end_s: f64,
    /// The foot on the plate; `None` when skipped.
    pub side: Option<Side>,
    /// Why it was skipped (both feet on it, or neither).
    pub skipped: Option<String>,
    /// First analog sample of the run.
    first_sample: usize,
    /// Last analog sample of the run.
    last_sample: usize,
}

impl fmt::Display for PlateLoad {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "plate {} loaded {:.3}–{:.3} s: ",
            self.plate, self.start_s, self.end_s
        )?;
        match (&self.side, &self.skipped) {
            (Some(side), _) => write!(f, "{side} foot"),
            (None, Some(why)) => write!(f, "skipped: {why}"),
            (None, None) => write!(f, "skipped"),
        }
    }
}

/// One foot of a lab trial, ready for the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct LabFoot {
    /// The foot.
    pub side: Side,
    /// The markers used: heel, ankle (the joint centre when present), toe.
    pub heel: String,
    /// The ankle marker or joint centre used.
    pub ankle: String,
    /// The toe marker.
    pub toe: String,
    /// When the ankle is the malleolus marker rather than a joint centre: why.
    pub malleolus: Option<String>,
    /// The 12 inverse-dynamics inputs on the 3-D frames.
    pub inputs: FmuInputTable,
    /// Marker gaps filled.
    pub gaps: Vec<FilledGap>,
    /// Toe relative to the ankle centre in the foot frame, m (the FMU's `foot.toe.x/y`).
    pub toe_local: Vector2<f64>,
    /// The C3D frame of the inputs' first row (0 unless the foot runs over part of the
    /// trial).
    pub first_frame: usize,
    /// Why the foot runs over part of the trial only, when it does.
    pub window: Option<String>,
}

/// A C3D trial made ready for the FMU: both feet, the plates, the stances.
#[derive(Debug, Clone, PartialEq)]
pub struct LabTrial {
    /// The C3D file.
    pub source: PathBuf,
    /// The marker profile used.
    pub profile: String,
    /// The sagittal plane.
    pub plane: SagittalPlane,
    /// The feet the profile found, left first.
    pub feet: Vec<LabFoot>,
    /// Every loaded run of every plate, in time order.
    pub plates: Vec<PlateLoad>,
    /// Each plate's baseline, removed before anything else ([`super::baseline`]).
    pub baselines: Vec<Baseline>,
    /// The plates' runs of missing samples, bridged or not ([`super::plate_gaps`]).
    pub plate_gaps: Vec<PlateGap>,
    /// The stances of both feet, in time order.
    pub stances: Vec<Stance>,
    /// `events` or `force threshold`: where the stances came from.
    pub stances_from: &'static str,
    /// Messages for the user (skipped plates and stances).
    pub notes: Vec<String>,
}

impl LabTrial {
    /// The foot `side`, if the trial has it.
    pub fn foot(&self, side: Side) -> Option<&LabFoot> {
        self.feet.iter().find(|f| f.side == side)
    }
}

/// Metres per POINT:UNITS unit.
fn metres_per_unit(units: &str, c3d: &C3d) -> Result<f64, String> {
    match units.trim() {
        "mm" => Ok(1e-3),
        "cm" => Ok(1e-2),
        "m" => Ok(1.0),
        "" => Err(format!(
            "{}: POINT:UNITS is missing, so the markers' unit is unknown (mm, cm or m)",
            c3d.source.display()
        )),
        other => Err(format!(
            "{}: POINT:UNITS '{other}' is not a length the harness knows (mm, cm or m)",
            c3d.source.display()
        )),
    }
}

/// The POINT:LABELS entry of point `name` (0-based), `None` when absent; a label given
/// twice is refused, naming both entries (1-based): taking the first would silently pick
/// one of two trajectories.
pub fn point_index(c3d: &C3d, name: &str) -> Result<Option<usize>, String> {
    let mut at = (0..c3d.points.labels.len()).filter(|&i| c3d.points.labels[i] == name);
    let first = at.next();
    match (first, at.next()) {
        (Some(a), Some(b)) => Err(format!(
            "{}: point {name} is in POINT:LABELS twice (entries {} and {}), so which trajectory \
             is {name} is unknown: relabel one",
            c3d.source.display(),
            a + 1,
            b + 1
        )),
        _ => Ok(first),
    }
}

/// Notes on the labels POINT:LABELS holds more than once that the run does not use.
fn unused_duplicates(c3d: &C3d, used: &[&str]) -> Vec<String> {
    let labels = &c3d.points.labels;
    let mut notes = Vec::new();
    for (i, label) in labels.iter().enumerate() {
        let first = labels.iter().position(|l| l == label);
        if label.is_empty() || first != Some(i) || used.contains(&label.as_str()) {
            continue;
        }
        let entries: Vec<String> = (0..labels.len())
            .filter(|&j| labels[j] == *label)
            .map(|j| (j + 1).to_string())
            .collect();
        if entries.len() > 1 {
            notes.push(format!(
                "point {label} is in POINT:LABELS {} times (entries {}), not used by this run",
                entries.len(),
                entries.join(", ")
            ));
        }
    }
    notes
}

/// A marker's trajectory in m, or an error naming the file and the marker.
fn trajectory(c3d: &C3d, name: &str, scale: f64) -> Result<Vec<Vector3<f64>>, String> {
    let p = point_index(c3d, name)?.ok_or_else(|| {
        format!(
            "{}: marker {name} is not in the file (POINT:LABELS)",
            c3d.source.display()
        )
    })?;
    Ok(c3d
        .points
        .trajectory(p)
        .into_iter()
        .map(|v| Vector3::new(v[0], v[1], v[2]) * scale)
        .collect())
}

/// A foot's markers in m (heel, ankle or centre, toe) and their names.
struct FootTracks {
    side: Side,
    names: [String; 3],
    heel: Vec<Vector3<f64>>,
    ankle: Vec<Vector3<f64>>,
    toe: Vec<Vector3<f64>>,
    /// Why the ankle is the malleolus marker, when it is.
    malleolus: Option<String>,
}

/// The C3D trial `c3d` through `profile`: see the module docs.
pub fn lab_trial(
    c3d: &C3d,
    profile: &MarkerProfile,
    options: &LabOptions,
) -> Result<LabTrial, String> {
    lab_trial_timed(c3d, profile, options).map(|(trial, _)| trial)
}

/// [`lab_trial`] and the time its low-pass filtering took (`harness batch`'s filter phase).
pub fn lab_trial_timed(
    c3d: &C3d,
    profile: &MarkerProfile,
    options: &LabOptions,
) -> Result<(LabTrial, Duration), String> {
    let file = c3d.source.display();
    let scale = metres_per_unit(&c3d.points.units, c3d)?;
    let frames = c3d.points.frames;
    if frames < 10 {
        return Err(format!(
            "{file}: {frames} frames are too few for the kinematics (10 at least)"
        ));
    }
    let mut tracks = profile_tracks(c3d, profile, scale)?;
    let time: Vec<f64> = (0..frames).map(|f| c3d.frame_time(f)).collect();
    let impossible = blank_impossible(&mut tracks, &time, c3d.first_frame);
    let analog_time: Vec<f64> = (0..c3d.analogs.samples())
        .map(|s| c3d.analog_time(s))
        .collect();
    let (mut plate_data, plate_gaps) = bridge_plate_gaps(
        &c3d.plates,
        &analog_time,
        options.markers.max_gap_s,
        options.threshold_n,
    );
    let baselines = remove_baselines(&mut plate_data, c3d.analogs.rate_hz);
    let plane = sagittal_plane(c3d, &plate_data, &tracks, &time)?;
    let scene = Scene {
        c3d,
        tracks: &tracks,
        time: &time,
        plane: &plane,
        scale,
        options,
    };
    let stance_events = events(c3d, &time);
    let plates = scene.plate_loads(&plate_data, &scene.in_stance(&stance_events));
    let mut stances = scene.stances(&stance_events, &plates);
    let mut notes = scene.stance_notes(&mut stances, &plates, &plate_gaps, &impossible);
    let mut filtered = Duration::ZERO;
    let feet = scene.feet(
        &plate_data,
        &plates,
        &mut stances,
        &mut notes,
        &mut filtered,
    )?;
    notes.extend(
        stances
            .iter()
            .filter_map(|s| s.skipped.as_ref().map(|why| format!("{}: {why}", s.name()))),
    );
    let trial = LabTrial {
        source: c3d.source.clone(),
        profile: profile.name.clone(),
        plane,
        feet,
        plates,
        baselines,
        plate_gaps,
        stances,
        stances_from: if stance_events.is_empty() {
            "force threshold"
        } else {
            "events"
        },
        notes,
    };
    Ok((trial, filtered))
}

/// The markers of each foot of `profile` the file has, in m; an error naming the markers
/// missing when it has neither foot's.
fn profile_tracks(
    c3d: &C3d,
    profile: &MarkerProfile,
    scale: f64,
) -> Result<Vec<FootTracks>, String> {
    let sides = profile.sides_in(&c3d.points.labels);
    if sides.is_empty() {
        let missing: Vec<String> = Side::BOTH
            .into_iter()
            .filter_map(|s| profile.foot(s).map(|f| (s, f)))
            .map(|(s, f)| {
                let absent: Vec<&str> = f
                    .required()
                    .into_iter()
                    .filter(|m| c3d.points.index(m).is_none())
                    .collect();
                format!("{s} foot: no marker {}", absent.join(", "))
            })
            .collect();
        return Err(format!(
            "{}: the marker profile '{}' finds neither foot's heel, ankle and toe ({})",
            c3d.source.display(),
            profile.name,
            missing.join("; ")
        ));
    }
    let mut tracks = Vec::new();
    for &side in &sides {
        if let Some(m) = profile.foot(side) {
            tracks.push(foot_tracks(c3d, side, m, scale)?);
        }
    }
    Ok(tracks)
}

/// The stances of each side from the file's events: (foot strike, foot off) s.
type StanceEvents = std::collections::BTreeMap<Side, Vec<(f64, Option<f64>)>>;

/// What a trial is prepared from: the file, the feet's markers (m) on the frames' times,
/// the sagittal plane, metres per point unit and the options.
struct Scene<'a> {
    c3d: &'a C3d,
    tracks: &'a [FootTracks],
    time: &'a [f64],
    plane: &'a SagittalPlane,
    scale: f64,
    options: &'a LabOptions,
}

impl Scene<'_> {
    /// Per foot, per frame: whether it is in stance, by the events, else by its markers'
    /// speed.
    fn in_stance(&self, events: &StanceEvents) -> Vec<Vec<bool>> {
        let time = self.time;
        self.tracks
            .iter()
            .map(|t| match events.get(&t.side) {
                Some(stances) => time
                    .iter()
                    .map(|&x| {
                        stances
                            .iter()
                            .any(|(s, o)| x >= *s && o.is_none_or(|o| x <= o))
                    })
                    .collect(),
                None => slow(
                    &t.heel,
                    &t.toe,
                    self.plane,
                    time,
                    self.options.stance_speed_m_s,
                ),
            })
            .collect()
    }

    /// Every loaded run of every plate with the foot standing on it, in time order.
    fn plate_loads(&self, plate_data: &[PlateData], in_stance: &[Vec<bool>]) -> Vec<PlateLoad> {
        let (c3d, options) = (self.c3d, self.options);
        let mut plates = Vec::new();
        for (p, plate) in plate_data.iter().enumerate() {
            for (first, last) in loaded_runs(plate, &self.plane.up, options.threshold_n) {
                let (side, skipped) = self.carrier(plate, (first, last), in_stance);
                plates.push(PlateLoad {
                    plate: p + 1,
                    start_s: c3d.analog_time(first),
                    end_s: c3d.analog_time(last),
                    side,
                    skipped,
                    first_sample: first,
                    last_sample: last,
                });
            }
        }
        plates.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
        plates
    }

    /// The foot that stands on `plate` over its analog samples `first..=last`: the only one
    /// in stance within reach of its CoP for enough frames; else why none is.
    fn carrier(
        &self,
        plate: &PlateData,
        (first, last): (usize, usize),
        in_stance: &[Vec<bool>],
    ) -> (Option<Side>, Option<String>) {
        let options = self.options;
        let sample_of = |f: usize| f * self.c3d.analogs.per_frame.max(1);
        let mut carriers = Vec::new();
        for (t, track) in self.tracks.iter().enumerate() {
            let frames_on = (0..self.time.len())
                .filter(|&f| (first..=last).contains(&sample_of(f)) && in_stance[t][f])
                .filter(|&f| {
                    let cop = plate.cop(sample_of(f)).unwrap_or_default();
                    let cop = cop * self.scale;
                    cop.iter().all(|v| v.is_finite())
                        && horizontal_distance(cop, track.heel[f], track.toe[f], &self.plane.up)
                            <= options.near_cop_m
                })
                .count();
            if frames_on >= options.min_frames {
                carriers.push((track.side, frames_on));
            }
        }
        match carriers.as_slice() {
            [(side, _)] => (Some(*side), None),
            [] => (
                None,
                Some(format!(
                    "no foot in stance within {} m of its centre of pressure",
                    options.near_cop_m
                )),
            ),
            both => (
                None,
                Some(format!(
                    "struck by both feet at once ({}), so the load of neither is known",
                    both.iter()
                        .map(|(s, n)| format!("{s} foot on it for {n} frames"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            ),
        }
    }

    /// The stances of each foot, in time order: from the events, else (a file without any)
    /// from the plate loads given to it.
    fn stances(&self, events: &StanceEvents, plates: &[PlateLoad]) -> Vec<Stance> {
        let first_frame_s = self.time[0];
        let mut stances = Vec::new();
        for track in self.tracks {
            let side = track.side;
            match events.get(&side) {
                Some(list) => {
                    for &(strike, off) in list {
                        stances.push(stance_on_plates(side, strike, off, plates, first_frame_s));
                    }
                }
                None if events.is_empty() => {
                    let last_sample = self.c3d.analogs.samples().saturating_sub(1);
                    for load in plates.iter().filter(|l| l.side == Some(side)) {
                        stances.push(stance_of_load(side, load, last_sample, first_frame_s));
                    }
                }
                None => {}
            }
        }
        stances.sort_by(|a, b| a.strike_s.total_cmp(&b.strike_s));
        stances
    }

    /// The stances clipped to the frames and refused where a plate's samples or a marker's
    /// frames are missing or impossible; the notes saying so, with the plates skipped and
    /// the duplicate labels not used.
    fn stance_notes(
        &self,
        stances: &mut [Stance],
        plates: &[PlateLoad],
        plate_gaps: &[PlateGap],
        impossible: &[Impossible],
    ) -> Vec<String> {
        let period_s = 1.0 / self.c3d.points.rate_hz;
        let mut notes: Vec<String> = plates
            .iter()
            .filter(|l| l.skipped.is_some())
            .map(|l| l.to_string())
            .collect();
        let last_frame = self.time[self.time.len() - 1];
        for stance in stances.iter_mut() {
            notes.extend(clip_to_frames(stance, last_frame, period_s));
        }
        refuse_missing_plates(stances, plate_gaps);
        refuse_impossible(stances, impossible, period_s);
        notes.extend(impossible_notes(impossible));
        let used: Vec<&str> = self
            .tracks
            .iter()
            .flat_map(|t| t.names.iter().map(String::as_str))
            .collect();
        notes.extend(unused_duplicates(self.c3d, &used));
        notes
    }

    /// Per foot: the frames it runs over, its ground reaction and kinematics; the time
    /// their filtering took added to `filtered`.
    fn feet(
        &self,
        plate_data: &[PlateData],
        plates: &[PlateLoad],
        stances: &mut [Stance],
        notes: &mut Vec<String>,
        filtered: &mut Duration,
    ) -> Result<Vec<LabFoot>, String> {
        let (file, time, options) = (self.c3d.source.display(), self.time, self.options);
        let user = user_frames(time, options.start_s, options.stop_s)
            .map_err(|e| format!("{file}: {e}"))?;
        let max_gap_s = options.markers.max_gap_s;
        let mut feet = Vec::new();
        for track in self.tracks {
            let markers: Vec<(&str, &[Vector3<f64>])> = track
                .names
                .iter()
                .map(String::as_str)
                .zip([&track.heel[..], &track.ankle[..], &track.toe[..]])
                .collect();
            let gaps = long_gaps(&markers, time, max_gap_s);
            let (window, note) = foot_window(track.side, &gaps, time, user, max_gap_s, stances)
                .map_err(|e| format!("{file}: {e}"))?;
            notes.extend(note.clone());
            let ground = ground_reaction(
                self.c3d, plate_data, track.side, plates, self.plane, self.scale, time, options,
                filtered,
            )?;
            let view = FootView {
                track,
                plane: self.plane,
                time,
                window,
                note,
            };
            feet.push(
                lab_foot(
                    &view,
                    slice_ground(&ground, window),
                    stances,
                    options,
                    filtered,
                )
                .map_err(|e| format!("{file}: {} foot: {e}", track.side))?,
            );
        }
        Ok(feet)
    }
}

fn foot_tracks(c3d: &C3d, side: Side, m: &FootMarkers, scale: f64) -> Result<FootTracks, String> {
    let centre = m.centre_in(|c| c3d.points.index(c).is_some());
    let ankle = centre.unwrap_or(&m.ankle).to_owned();
    let malleolus = centre.is_none().then(|| {
        let names: Vec<&str> = m.centres().collect();
        match names.as_slice() {
            [] => "the marker profile names no joint centre".to_owned(),
            names => format!("the file has no joint centre ({})", names.join(", ")),
        }
    });
    Ok(FootTracks {
        side,
        heel: trajectory(c3d, &m.heel, scale)?,
        ankle: trajectory(c3d, &ankle, scale)?,
        toe: trajectory(c3d, &m.toe, scale)?,
        names: [m.heel.clone(), ankle, m.toe.clone()],
        malleolus,
    })
}

/// The sagittal plane of the module docs (step 2).
fn sagittal_plane(
    c3d: &C3d,
    plate_data: &[PlateData],
    tracks: &[FootTracks],
    time: &[f64],
) -> Result<SagittalPlane, String> {
    let total: Vector3<f64> = plate_data
        .iter()
        .flat_map(|p| p.forces())
        .filter(|f| f.iter().all(|v| v.is_finite()))
        .sum();
    let up = if total.norm() > 0.0 {
        let k = total.iamax();
        let mut axis = Vector3::zeros();
        axis[k] = total[k].signum();
        axis
    } else {
        Vector3::z()
    };
    let horizontal = |v: Vector3<f64>| v - up * v.dot(&up);
    let mut displacement = Vector3::zeros();
    for t in tracks {
        let valid: Vec<&Vector3<f64>> = t
            .heel
            .iter()
            .filter(|p| p.iter().all(|v| v.is_finite()))
            .collect();
        if let (Some(a), Some(b)) = (valid.first(), valid.last()) {
            displacement += horizontal(*b - *a);
        }
    }
    displacement /= tracks.len().max(1) as f64;
    if displacement.norm() >= 0.2 {
        return Ok(SagittalPlane {
            forward: displacement.normalize(),
            up,
            from: "the heel markers' mean displacement",
        });
    }
    // a treadmill: the principal horizontal direction of the heel positions
    let points: Vec<Vector3<f64>> = tracks
        .iter()
        .flat_map(|t| t.heel.iter().copied())
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .map(horizontal)
        .collect();
    if points.len() < 3 {
        return Err(format!(
            "{}: too few heel marker samples to find the walking direction",
            c3d.source.display()
        ));
    }
    let mean = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let covariance = points
        .iter()
        .map(|p| (p - mean) * (p - mean).transpose())
        .sum::<nalgebra::Matrix3<f64>>();
    let eigen = covariance.symmetric_eigen();
    let mut axis = horizontal(eigen.eigenvectors.column(eigen.eigenvalues.iamax()).into());
    // swing is forward: the fastest heel motion along the axis points forward
    let mut fastest = 0.0_f64;
    for t in tracks {
        for i in 1..t.heel.len() {
            let v = (t.heel[i] - t.heel[i - 1]).dot(&axis) / (time[i] - time[i - 1]);
            if v.is_finite() && v.abs() > fastest.abs() {
                fastest = v;
            }
        }
    }
    if fastest < 0.0 {
        axis = -axis;
    }
    Ok(SagittalPlane {
        forward: axis.normalize(),
        up,
        from: "the heel markers' principal direction (treadmill)",
    })
}

/// The stances of each side from Foot Strike / Foot Off events: (strike, off) with `None`
/// for a stance the recording ends in; an off before any strike makes a stance from the
/// first frame.
fn events(c3d: &C3d, time: &[f64]) -> StanceEvents {
    let mut out = std::collections::BTreeMap::new();
    for side in Side::BOTH {
        let mut list: Vec<(f64, bool)> = c3d
            .events
            .iter()
            .filter(|e| e.context.eq_ignore_ascii_case(side.context()))
            .filter_map(|e| match e.label.to_ascii_lowercase().as_str() {
                "foot strike" => Some((e.time_s, true)),
                "foot off" => Some((e.time_s, false)),
                _ => None,
            })
            .collect();
        if list.is_empty() {
            continue;
        }
        list.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut stances = Vec::new();
        let mut strike = None;
        for (i, &(t, is_strike)) in list.iter().enumerate() {
            match (is_strike, strike) {
                (true, _) => strike = Some(t),
                (false, Some(s)) => {
                    stances.push((s, Some(t)));
                    strike = None;
                }
                (false, None) if i == 0 => {
                    // the recording starts in this stance: from its first frame, marked by
                    // a start before it (see stance_on_plates)
                    let first = time.first().copied().unwrap_or(t);
                    stances.push((first - 1.0, Some(t)));
                }
                (false, None) => {}
            }
        }
        if let Some(s) = strike {
            stances.push((s, None));
        }
        out.insert(side, stances);
    }
    out
}

/// Per frame: the slower of heel and toe moves at most `limit` m/s horizontally.
fn slow(
    heel: &[Vector3<f64>],
    toe: &[Vector3<f64>],
    plane: &SagittalPlane,
    time: &[f64],
    limit: f64,
) -> Vec<bool> {
    let n = time.len();
    let speed = |m: &[Vector3<f64>], i: usize| {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        let d = m[b] - m[a];
        let d = d - plane.up * d.dot(&plane.up);
        d.norm() / (time[b] - time[a])
    };
    (0..n)
        .map(|i| speed(heel, i).min(speed(toe, i)) <= limit)
        .collect()
}

/// The runs of samples where `plate`'s force along `up` exceeds `threshold` (first, last).
fn loaded_runs(plate: &PlateData, up: &Vector3<f64>, threshold: f64) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, f) in plate.forces().enumerate() {
        let loaded = f.dot(up) > threshold;
        match (loaded, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, plate.samples() - 1));
    }
    runs
}

/// Horizontal distance from `p` to the segment `a`–`b`.
fn horizontal_distance(
    p: Vector3<f64>,
    a: Vector3<f64>,
    b: Vector3<f64>,
    up: &Vector3<f64>,
) -> f64 {
    let h = |v: Vector3<f64>| v - up * v.dot(up);
    let (p, a, b) = (h(p), h(a), h(b));
    let ab = b - a;
    let s = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * s)).norm()
}

/// The ground reaction on `side`'s foot from the plate runs given to it (step 5), out of
/// `plate_data` (the plates with their baselines removed).
#[allow(clippy::too_many_arguments)]
fn ground_reaction(
    c3d: &C3d,
    plate_data: &[PlateData],
    side: Side,
    plates: &[PlateLoad],
    plane: &SagittalPlane,
    scale: f64,
    time: &[f64],
    options: &LabOptions,
    filtered: &mut Duration,
) -> Result<GroundReactionSeries, String> {
    let per_frame = c3d.analogs.per_frame.max(1);
    let n = time.len();
    let normal = plane.normal();
    let (mut fx, mut fy, mut mo, mut height) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // the plates as recorded, or low-passed: those this foot stands on
    let mut sources: Vec<Cow<PlateData>> = plate_data.iter().map(Cow::Borrowed).collect();
    if let Filter::Butterworth { cutoff_hz } = options.plate_filter {
        for load in plates.iter().filter(|l| l.side == Some(side)) {
            if let Cow::Borrowed(plate) = sources[load.plate - 1] {
                sources[load.plate - 1] =
                    Cow::Owned(low_passed(c3d, plate, load.plate, cutoff_hz, filtered)?);
            }
        }
    }
    for load in plates.iter().filter(|l| l.side == Some(side)) {
        let plate = &sources[load.plate - 1];
        let centre = plate.plate().centre() * scale;
        for (f, t) in time.iter().enumerate() {
            let s = f * per_frame;
            if !(load.first_sample..=load.last_sample).contains(&s) {
                continue;
            }
            // the moment about the lab origin, N·(POINT:UNITS)
            let Some((force, moment)) = plate.origin_wrench(s) else {
                continue;
            };
            if !(force.iter().chain(moment.iter()).all(|v| v.is_finite())) {
                return Err(format!(
                    "{}: plate {}: no force or moment at {t} s",
                    c3d.source.display(),
                    load.plate
                ));
            }
            let planar = plane.project(force);
            fx[f] += planar.x;
            fy[f] += planar.y;
            // → N·m
            mo[f] += moment.dot(&normal) * scale;
            height[f] = centre.dot(&plane.up);
        }
    }
    let mut ground = GroundReactionSeries::unloaded(time);
    for i in 0..n {
        if fy[i] <= options.threshold_n {
            continue;
        }
        ground.load(i, (fx[i], fy[i]), mo[i], height[i]);
    }
    Ok(ground)
}

/// Plate `number` (1-based) with its force and moment low-passed at the analog rate
/// (zero-lag Butterworth at `cutoff_hz`, each component over the whole recording), its
/// baseline removed first; it keeps no CoP or free moment ([`ground_reaction`] takes the
/// wrench only). The filtering's time is added to `filtered`.
fn low_passed(
    c3d: &C3d,
    data: &PlateData,
    number: usize,
    cutoff_hz: f64,
    filtered: &mut Duration,
) -> Result<PlateData<'static>, String> {
    let rate = c3d.analogs.rate_hz;
    let error = |what: &str, e: crate::signal::SignalError| {
        format!(
            "{}: plate {number}: cannot filter its {what} at {cutoff_hz} Hz ({rate} Hz analog \
             rate): {e}",
            c3d.source.display()
        )
    };
    let samples = data.samples();
    let mut force: Vec<Vector3<f64>> = (0..samples).filter_map(|s| data.force(s)).collect();
    let mut moment: Vec<Vector3<f64>> = (0..samples).filter_map(|s| data.moment(s)).collect();
    for (what, series) in [("force", &mut force), ("moment", &mut moment)] {
        for axis in 0..3 {
            let values: Vec<f64> = series.iter().map(|v| v[axis]).collect();
            let smooth = butterworth_lowpass_timed(&values, rate, cutoff_hz, filtered)
                .map_err(|e| error(what, e))?;
            for (v, s) in series.iter_mut().zip(smooth) {
                v[axis] = s;
            }
        }
    }
    Ok(data.with_load(force, moment))
}

/// The stance (strike, off) of `side` with the plates under it, or why it has none.
fn stance_on_plates(
    side: Side,
    strike: f64,
    off: Option<f64>,
    plates: &[PlateLoad],
    first_frame_s: f64,
) -> Stance {
    let mut stance = Stance {
        side,
        strike_s: strike,
        strike_before_recording: false,
        off_s: off,
        plates: Vec::new(),
        skipped: None,
    };
    let Some(off) = off else {
        stance.skipped = Some("the recording ends before its foot off".into());
        return stance;
    };
    if strike < first_frame_s {
        stance.strike_s = first_frame_s;
        stance.strike_before_recording = true;
        stance.skipped = Some("the recording starts after its foot strike".into());
        return stance;
    }
    let overlap = |l: &PlateLoad| (l.end_s.min(off) - l.start_s.max(strike)).max(0.0);
    let length = off - strike;
    stance.plates = plates
        .iter()
        .filter(|l| l.side == Some(side) && overlap(l) >= 0.5 * length)
        .map(|l| l.plate)
        .collect();
    if !stance.plates.is_empty() {
        return stance;
    }
    stance.skipped = Some(
        match plates
            .iter()
            .find(|l| l.side.is_none() && l.skipped.is_some() && overlap(l) > 0.0)
        {
            Some(l) => format!(
                "on plate {}, {}",
                l.plate,
                l.skipped.as_deref().unwrap_or("skipped")
            ),
            None => "no force plate under it".into(),
        },
    );
    stance
}

/// The stance a plate's loaded run gives (no events): a run from the first analog sample
/// starts before the recording, one to the last sample ends after it (neither is measured).
fn stance_of_load(side: Side, load: &PlateLoad, last_sample: usize, first_frame_s: f64) -> Stance {
    let mut stance = Stance {
        side,
        strike_s: load.start_s,
        strike_before_recording: false,
        off_s: Some(load.end_s),
        plates: vec![load.plate],
        skipped: None,
    };
    if load.first_sample == 0 {
        stance.strike_s = first_frame_s;
        stance.strike_before_recording = true;
        stance.skipped = Some(format!(
            "the recording starts after its foot strike (plate {} is loaded from its first \
             sample)",
            load.plate
        ));
    } else if load.last_sample >= last_sample {
        stance.off_s = None;
        stance.skipped = Some(format!(
            "the recording ends before its foot off (plate {} is loaded to its last sample)",
            load.plate
        ));
    }
    stance
}

/// A foot off after the last frame but within a frame period of it (a plate's analog
/// samples run a frame past it) is clipped to the last frame, further it is beyond the
/// recording (the stance is not measured); the note says which.
fn clip_to_frames(stance: &mut Stance, last_frame_s: f64, period_s: f64) -> Option<String> {
    let off = stance.off_s?;
    if off <= last_frame_s + 1e-9 {
        return None;
    }
    let name = stance.name();
    if off <= last_frame_s + period_s + 1e-9 {
        stance.off_s = Some(last_frame_s);
        return Some(format!(
            "{name}: its foot off at {off} s is after the last frame, clipped to it \
             ({last_frame_s} s)"
        ));
    }
    stance.off_s = None;
    stance.plates.clear();
    stance.skipped = Some(format!(
        "the recording ends before its foot off ({off} s, last frame {last_frame_s} s)"
    ));
    None
}

/// One foot's markers over the frames it runs.
struct FootView<'a> {
    track: &'a FootTracks,
    plane: &'a SagittalPlane,
    time: &'a [f64],
    window: (usize, usize),
    note: Option<String>,
}

/// The foot of `view` ready for the FMU: kinematics over its frames with the ground
/// reaction `ground` (already on them); the foot's geometry from its first measured stance.
/// The filtering's time is added to `filtered`.
fn lab_foot(
    view: &FootView,
    ground: GroundReactionSeries,
    stances: &[Stance],
    options: &LabOptions,
    filtered: &mut Duration,
) -> Result<LabFoot, String> {
    let (a, b) = view.window;
    let track = view.track;
    let xy = |v: &[Vector3<f64>]| -> (Vec<f64>, Vec<f64>) {
        v[a..=b]
            .iter()
            .map(|p| view.plane.project(*p))
            .map(|q| (q.x, q.y))
            .unzip()
    };
    let (hx, hy) = xy(&track.heel);
    let (ax, ay) = xy(&track.ankle);
    let (tx, ty) = xy(&track.toe);
    let [heel, ankle, toe] = &track.names;
    let markers = MarkerOptions {
        reference_from_s: stances
            .iter()
            .find(|s| s.side == track.side && s.skipped.is_none())
            .map(|s| s.strike_s),
        ..options.markers
    };
    let time = &view.time[a..=b];
    let tracks = [
        Marker::new(heel, &hx, &hy),
        Marker::new(ankle, &ax, &ay),
        Marker::new(toe, &tx, &ty),
    ];
    let kinematics = foot_kinematics_from_markers_timed(time, tracks, &markers, filtered)
        .map_err(|e| e.to_string())?;
    let inputs = FmuInputTable::new(ground, kinematics.kinematics).map_err(|e| e.to_string())?;
    Ok(LabFoot {
        side: track.side,
        heel: heel.clone(),
        ankle: ankle.clone(),
        toe: toe.clone(),
        malleolus: track.malleolus.clone(),
        inputs,
        gaps: kinematics.gaps,
        toe_local: kinematics.toe_local,
        first_frame: a,
        window: view.note.clone(),
    })
}

/// `ground` on the frames `[a, b]` only.
fn slice_ground(ground: &GroundReactionSeries, (a, b): (usize, usize)) -> GroundReactionSeries {
    GroundReactionSeries {
        time: ground.time[a..=b].to_vec(),
        fx: ground.fx[a..=b].to_vec(),
        fy: ground.fy[a..=b].to_vec(),
        cop_x: ground.cop_x[a..=b].to_vec(),
        cop_y: ground.cop_y[a..=b].to_vec(),
        torque: ground.torque[a..=b].to_vec(),
        unloaded: ground.unloaded[a..=b].to_vec(),
    }
}

/// The impossible frames of every foot's markers ([`super::bounds`]), those that cannot be
/// data made missing.
fn blank_impossible(
    tracks: &mut [FootTracks],
    time: &[f64],
    first_frame: usize,
) -> Vec<Impossible> {
    let mut impossible = Vec::new();
    for t in tracks {
        let series = [&mut t.heel, &mut t.ankle, &mut t.toe];
        for (name, track) in t.names.iter().zip(series) {
            impossible.extend(impossible_frames(t.side, name, track, time, first_frame));
        }
    }
    impossible
}

/// One note per marker with impossible frames: how many, the first, and what was done.
fn impossible_notes(impossible: &[Impossible]) -> Vec<String> {
    let mut notes = Vec::new();
    for (k, i) in impossible.iter().enumerate() {
        let same = |j: &Impossible| j.side == i.side && j.marker == i.marker;
        if impossible[..k].iter().any(same) {
            continue;
        }
        let count = impossible.iter().filter(|j| same(j)).count();
        notes.push(format!(
            "{} foot: marker {}: {count} impossible frame(s), the first at frame {} ({} s): {}; \
             frames beyond {} m and one-frame spikes are made missing, stances holding any are \
             not measured",
            i.side,
            i.marker,
            i.frame,
            i.time_s,
            i.what,
            super::bounds::MAX_COORDINATE_M
        ));
    }
    notes
}
