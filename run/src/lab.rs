//! A gait lab's C3D trial through the FMU, both feet: `harness run --input trial.c3d`.
//!
//! [`run_c3d`] reads the C3D (or the one `.c3d` inside a `.zip`), picks the marker profile
//! by the markers the file has ([`MarkerProfile::choose`], or a TOML profile), derives each
//! foot's inverse-dynamics inputs ([`lab_trial`](crate::kinematics::lab::lab_trial):
//! sagittal plane from the walking direction, each plate given to the foot standing on
//! it, stances from the events), and runs one FMU instance per foot (`drive =
//! inverseDynamics`, `anthropometry = winter` with the file's body mass and the foot's own
//! ankle-to-toe vector). Results go to `OUT/left/` and
//! `OUT/right/` (the ordinary run files: `marker_inputs.csv`, `results.csv`,
//! `summary.txt`, plots with the foot's stances shaded), with `OUT/summary.txt`,
//! `OUT/stances.csv` naming each stance, the charts of both feet over stance and over time,
//! and `OUT/report.html`.
//!
//! # The lab's own result
//! When the file holds pyCGM2's / Plug-in Gait's `LAnkleMoment` / `RAnkleMoment` (points
//! whose X component is the sagittal ankle moment in N·(POINT:UNITS)/kg, plantarflexion
//! positive: the internal moment), each measured stance is compared with it over
//! [foot strike, foot off]: peak plantarflexion moment and its time, RMS difference and
//! Pearson's r ([`StanceComparison`]). The FMU's `ankle.moment` is the moment of the
//! muscles on the foot about planar z (to the right), plantarflexion negative (docs/model.md §2),
//! so the moment compared is −`ankle.moment` / body mass.

use super::report::{blank_unknown, WrittenTable, REFUSED, STRAIN_BAND, UNKNOWN_LOAD};
use super::{open, run_fmu, FootPlots, RunConfig, RunError, RunResult, Setting, StanceSpan};
use crate::c3d::{AnalogChannels, C3d, C3dError, ReadOptions};
use crate::importer::Fmu;
use crate::kinematics::lab::{lab_trial_timed, point_index, LabFoot, LabOptions, LabTrial, Stance};
use crate::kinematics::profile::{MarkerProfile, Side};
use crate::kinematics::subjects::strip_subject_prefix;
use crate::output::write_csv_text;
use crate::plot::{Band, Chart, Plots, Series, Span};
use crate::stance::{mean_sd, Peak, POINTS};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A C3D run's options.
#[derive(Debug, Clone)]
pub struct LabRunConfig {
    /// The FMU.
    pub fmu: PathBuf,
    /// The `.c3d` file, or a `.zip` holding one.
    pub input: PathBuf,
    /// A TOML marker profile; else the built-in one the markers fit.
    pub profile: Option<PathBuf>,
    /// Body mass, kg, and where it came from (`--body-mass`, a row of `harness batch
    /// --masses`); else the file's (PROCESSING:Bodymass, SUBJECTS:MASS, …).
    pub body_mass: Option<(f64, String)>,
    /// Further settings, applied after the run's own (`--set`).
    pub settings: Vec<Setting>,
    /// Kinematics, plate and stance options.
    pub options: LabOptions,
    /// The results folder; nothing is written when `None`.
    pub out: Option<PathBuf>,
    /// A progress bar on stderr.
    pub progress: bool,
    /// The charts drawn (`--plots`; the HTML report shows the SVGs).
    pub plots: Plots,
    /// The lab moment to compare with (`--lab-moment`: a label or a model suffix); else the
    /// unsuffixed `LAnkleMoment`/`RAnkleMoment`, else the first the file has.
    pub lab_moment: Option<String>,
    /// The subject to run when the file holds several with label prefixes (`--subject`).
    pub subject: Option<String>,
}

impl LabRunConfig {
    /// A run of `input` through `fmu` with the default options, writing nothing.
    pub fn new(fmu: PathBuf, input: PathBuf) -> LabRunConfig {
        LabRunConfig {
            fmu,
            input,
            profile: None,
            body_mass: None,
            settings: Vec::new(),
            options: LabOptions::default(),
            out: None,
            progress: false,
            plots: Plots::Svg,
            lab_moment: None,
            subject: None,
        }
    }
}

/// Whether `path` names a C3D file or a zip of one (by its extension).
pub fn is_c3d(path: &Path) -> bool {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    name.ends_with(".c3d") || name.ends_with(".c3d.zip")
}

/// Reads a `.c3d` file, or the single `.c3d` entry of a `.zip` (named `archive.zip/entry.c3d`
/// in errors), every analog channel.
pub fn read_c3d(path: &Path) -> Result<C3d, String> {
    read_c3d_with(path, ReadOptions::default())
}

/// [`read_c3d`] for a run of the trial: the analog channels of its force plates only (what
/// [`run_c3d`] reads; `harness batch` reads each trial so).
pub fn read_trial(path: &Path) -> Result<C3d, String> {
    let options = ReadOptions {
        analogs: AnalogChannels::Plates,
        ..ReadOptions::default()
    };
    read_c3d_with(path, options)
}

thread_local! {
    /// The bytes of the last file read on this thread: a batch's trials reuse one buffer
    /// (walk.c3d is 4.8 MB) rather than allocating and faulting in a new one each.
    static FILE_BYTES: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// [`read_c3d`] with `options`.
pub fn read_c3d_with(path: &Path, options: ReadOptions) -> Result<C3d, String> {
    FILE_BYTES.with(|bytes| {
        let mut bytes = bytes.borrow_mut();
        let (source, start) = read_bytes(path, options, &mut bytes)?;
        C3d::parse(&bytes[start..], &source, options).map_err(|e| e.to_string())
    })
}

/// The bytes of the `.c3d` file `path`, or of the single `.c3d` entry of the `.zip`
/// `path`, into `bytes` from the index returned (a file's from a page-aligned address:
/// read fastest so); the path to name in errors (`archive.zip/entry.c3d`).
fn read_bytes(
    path: &Path,
    options: ReadOptions,
    bytes: &mut Vec<u8>,
) -> Result<(PathBuf, usize), String> {
    let is_zip = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("zip"));
    if !is_zip {
        let start = crate::input_file::read_into_aligned(path, options.limit(), bytes)
            .map_err(|e| C3dError::new(path, e.reason).to_string())?;
        return Ok((path.to_path_buf(), start));
    }
    let file = crate::input_file::open(path).map_err(|e| e.to_string())?;
    let directory = file
        .try_clone()
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| format!("{}: not a readable zip archive: {e}", path.display()))?;
    // Of two `walk.c3d` entries the zip crate lists one: refused, as for an FMU.
    let start = zip.central_directory_start();
    crate::importer::refuse_duplicates(path, directory, start).map_err(|e| e.to_string())?;
    let names: Vec<String> = zip
        .file_names()
        .filter(|n| n.to_ascii_lowercase().ends_with(".c3d"))
        .map(str::to_owned)
        .collect();
    let [name] = names.as_slice() else {
        return Err(format!(
            "{}: a zip must hold exactly one .c3d file, this one holds {}",
            path.display(),
            names.len()
        ));
    };
    let entry = zip
        .by_name(name)
        .map_err(|e| format!("{}: {name}: {e}", path.display()))?;
    // Bounded by the bytes it inflates, whatever size it declares.
    bytes.clear();
    crate::input_file::read_bounded_into(entry, &path.join(name), options.limit(), bytes)
        .map_err(|e| e.to_string())?;
    Ok((path.join(name), 0))
}

/// One stance against the lab's own ankle moment (N·m/kg, plantarflexion positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceComparison {
    /// Peak of the FMU's moment, N·m/kg.
    pub peak: f64,
    /// Its time, s.
    pub peak_time: f64,
    /// Peak of the lab's moment, N·m/kg.
    pub lab_peak: f64,
    /// Its time, s.
    pub lab_peak_time: f64,
    /// RMS of FMU − lab over the stance, N·m/kg.
    pub rms: f64,
    /// Pearson's correlation over the stance.
    pub r: f64,
    /// Frames compared.
    pub frames: usize,
}

/// A stance and, when measured and the file has the lab's moment, the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct StanceResult {
    /// The stance.
    pub stance: Stance,
    /// Peak plantarflexion moment of the FMU over the stance, N·m/kg, and its time, s.
    pub peak: Option<(f64, f64)>,
    /// Against the lab's own result.
    pub comparison: Option<StanceComparison>,
    /// The lab moment compared with: point and model.
    pub lab: Option<(String, String)>,
    /// The stance's curves over 0–100 % stance, when measured.
    pub curves: Option<StanceCurves>,
    /// The output guard refused the FMU's outputs over it (beyond physical bounds, or not
    /// a number): `stance.skipped` says why, and its foot's files hold nothing there.
    pub refused: bool,
}

/// One measured stance time-normalised to 0–100 % stance ([`crate::stance::POINTS`]
/// points), the way biomechanists read it, with each curve's peak and its % stance.
#[derive(Debug, Clone, PartialEq)]
pub struct StanceCurves {
    /// Ankle moment, N·m/kg, plantarflexion positive (−ankle.moment / body mass).
    pub moment: Vec<f64>,
    /// Achilles tendon force, N (`tendon.force`).
    pub force: Vec<f64>,
    /// Achilles tendon force, body weights (N / (m·g), g = 9.80665 m/s²).
    pub force_bw: Vec<f64>,
    /// Tendon strain, % (`tendon.strain` × 100; 6–10 % is where tendons start to fail).
    pub strain: Vec<f64>,
    /// The lab's own ankle moment over the stance (N·m/kg, plantarflexion positive; NaN
    /// where the file has no value), when the file has it.
    pub lab_moment: Option<Vec<f64>>,
    /// The peaks of the moment, the force (N) and the strain (%), from the samples.
    pub moment_peak: Peak,
    pub force_peak: Peak,
    pub strain_peak: Peak,
}

/// No ankle moment beyond this is a result, N·m/kg (walking peaks near 1.6, jumps near 3).
pub const MAX_MOMENT_N_M_PER_KG: f64 = 10.0;
/// No tendon strain beyond this is a result, % (tendons fail at 8–15 %).
pub const MAX_STRAIN_PCT: f64 = 20.0;

/// `result` unchanged, or, when its ankle moment or tendon strain is beyond the physical
/// bounds above (an input no marker detection caught), a stance not measured saying so:
/// such numbers are never written as a result.
fn refuse_beyond_bounds(result: StanceResult) -> StanceResult {
    let Some(curves) = &result.curves else {
        return result;
    };
    let largest = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let (moment, strain) = (largest(&curves.moment), largest(&curves.strain));
    let why = if moment > MAX_MOMENT_N_M_PER_KG {
        format!(
            "the FMU's ankle moment reaches {moment:.4e} N.m/kg, beyond the {MAX_MOMENT_N_M_PER_KG} \
             N.m/kg any ankle gives: the input is not physical, not a result"
        )
    } else if strain > MAX_STRAIN_PCT {
        format!(
            "the FMU's tendon strain reaches {strain:.4e} %, beyond the {MAX_STRAIN_PCT} % any \
             tendon survives: the input is not physical, not a result"
        )
    } else {
        return result;
    };
    refused(result, why)
}

/// The outputs a stance is measured by, each a curve of its [`StanceCurves`].
const GUARDED_OUTPUTS: [&str; 3] = ["ankle.moment", "tendon.force", "tendon.strain"];

/// `result` unchanged, or, when one of `outputs` (name, values at `time`: the run's
/// [`GUARDED_OUTPUTS`]) is not a number at a sample of the stance (the peaks and curves
/// would pass over it), the stance refused naming the foot, its stance `number`, the time
/// and the output.
fn refuse_not_finite(
    result: StanceResult,
    time: &[f64],
    outputs: &[(&str, &[f64])],
    number: usize,
) -> StanceResult {
    let Some(off) = result.stance.off_s else {
        return result;
    };
    let strike = result.stance.strike_s;
    let inside = |i: &usize| time[*i] >= strike - 1e-9 && time[*i] <= off + 1e-9;
    let found = outputs.iter().find_map(|(name, values)| {
        let i = (0..time.len().min(values.len()))
            .filter(inside)
            .find(|&i| !values[i].is_finite())?;
        Some((name, values[i], time[i]))
    });
    let Some((name, value, at)) = found else {
        return result;
    };
    let why = format!(
        "the FMU's {name} is {value} at t = {at} s (the {} foot's stance {number}): an output \
         that is not a number is not a result",
        result.stance.side
    );
    refused(result, why)
}

/// `result` as a stance not measured, its outputs refused by the guard for `why`.
fn refused(result: StanceResult, why: String) -> StanceResult {
    let mut stance = result.stance;
    stance.skipped = Some(why);
    StanceResult {
        stance,
        peak: None,
        comparison: None,
        lab: None,
        curves: None,
        refused: true,
    }
}

/// Standard gravity, m/s², for body weights.
pub(crate) const G: f64 = 9.80665;

/// The curves of one stance of `run` (see [`StanceCurves`]); `None` when an output is
/// missing or the stance has no sample.
/// A run's ankle moment in N·m/kg (plantarflexion positive), tendon force in N and
/// strain in %, as biomechanists read them; `None` without those outputs.
fn scaled(run: &RunResult, body_mass: f64) -> Option<(Vec<f64>, &[f64], Vec<f64>)> {
    let moment = run.output("ankle.moment")?;
    let force = run.output("tendon.force")?;
    let strain = run.output("tendon.strain")?;
    Some((
        moment.iter().map(|m| -m / body_mass).collect(),
        force,
        strain.iter().map(|e| 100.0 * e).collect(),
    ))
}

fn stance_curves(
    run: &RunResult,
    stance: &crate::stance::Stance,
    body_mass: f64,
) -> Result<Option<StanceCurves>, RunError> {
    use crate::stance::{extremes, normalise};
    let time = run.time();
    let Some((moment, force, strain)) = scaled(run, body_mass) else {
        return Ok(None);
    };
    let error = |e: crate::stance::StanceError| RunError::Config(e.to_string());
    let peaks = (
        extremes(time, &moment, stance).map_err(error)?,
        extremes(time, force, stance).map_err(error)?,
        extremes(time, &strain, stance).map_err(error)?,
    );
    let (Some(m), Some(f), Some(e)) = peaks else {
        return Ok(None);
    };
    let force_curve = normalise(time, force, stance).map_err(error)?;
    Ok(Some(StanceCurves {
        moment: normalise(time, &moment, stance).map_err(error)?,
        force_bw: force_curve.iter().map(|f| f / (body_mass * G)).collect(),
        force: force_curve,
        strain: normalise(time, &strain, stance).map_err(error)?,
        lab_moment: None,
        moment_peak: m.max,
        force_peak: f.max,
        strain_peak: e.max,
    }))
}

/// What [`run_c3d`] produced.
#[derive(Debug, Clone)]
pub struct LabRunResult {
    /// The trial as prepared.
    pub trial: LabTrial,
    /// The subject prefix stripped from the labels (`IS070607:`), when the file declares one.
    pub label_prefix: Option<String>,
    /// Body mass, kg, and where it came from.
    pub body_mass: (f64, String),
    /// Each foot's run, left first.
    pub runs: Vec<(Side, RunConfig, RunResult)>,
    /// Every stance, in time order.
    pub stances: Vec<StanceResult>,
    /// The lab moment compared with, per side, when the file has it.
    pub lab_moments: Vec<LabMoment>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Where the run's time went.
    pub phases: Phases,
}

/// Where a C3D run's time went, wall time on its thread: `harness batch` prints the sums.
/// What none of these is (choosing the profile, measuring the stances, the batch's own
/// work) is the rest of a trial's time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Phases {
    /// Reading the C3D (zero when the run was handed one read already).
    pub read: Duration,
    /// The low-pass filtering of the kinematics (markers, and plates with `--plate-cutoff`).
    pub filter: Duration,
    /// The kinematics and the feet's inputs, without the filtering
    /// ([`lab_trial`](crate::kinematics::lab::lab_trial)).
    pub kinematics: Duration,
    /// Opening the FMU (unless the run was handed it open) and both feet's runs.
    pub fmu: Duration,
    /// Writing the results: each foot's files and the trial's.
    pub write: Duration,
}

impl LabRunResult {
    /// The foot `side`'s run.
    pub fn run(&self, side: Side) -> Option<&RunResult> {
        self.runs.iter().find(|r| r.0 == side).map(|r| &r.2)
    }
}

/// The lab's own ankle moment of one side: the point compared with and the model that wrote
/// it.
#[derive(Debug, Clone, PartialEq)]
pub struct LabMoment {
    /// The foot.
    pub side: Side,
    /// The point (`LAnkleMoment`, `RAnkleMoment_cgm2.4`, …).
    pub label: String,
    /// The model, from the label's suffix (pyCGM2 writes `<label>_<suffix>`, e.g. `cgm2.4`),
    /// the point's POINT:DESCRIPTIONS or SUBJECTS:MARKER_SETS, else that the file does not say.
    pub model: String,
    /// The other ankle moments of this side in the file, not compared.
    pub others: Vec<String>,
}

/// `LAnkleMoment` / `RAnkleMoment`: the point name of `side`'s lab moment, before a suffix.
fn lab_moment_name(side: Side) -> String {
    format!(
        "{}AnkleMoment",
        match side {
            Side::Left => "L",
            Side::Right => "R",
        }
    )
}

/// The model that wrote point `label` (see [`LabMoment::model`]).
fn lab_model(c3d: &C3d, label: &str, base: &str) -> String {
    if let Some(suffix) = label.strip_prefix(base).and_then(|s| s.strip_prefix('_')) {
        return suffix.to_owned();
    }
    let description = c3d
        .parameters
        .get("POINT", "DESCRIPTIONS")
        .and_then(|p| p.strings(&c3d.source).ok())
        .zip(c3d.points.index(label))
        .and_then(|(d, i)| d.get(i).map(|d| d.trim().to_owned()))
        .filter(|d| !d.is_empty());
    // an unsuffixed output: the subject's marker set names the model (pyCGM2 writes
    // `pyCGM2-LowerLimb_CGM21_PATELLA`)
    let marker_set = || {
        c3d.parameters
            .get("SUBJECTS", "MARKER_SETS")
            .and_then(|p| p.strings(&c3d.source).ok())
            .and_then(|m| {
                m.into_iter()
                    .map(|m| m.trim().to_owned())
                    .find(|m| !m.is_empty())
            })
            .map(|m| format!("SUBJECTS:MARKER_SETS {m}"))
    };
    description
        .or_else(marker_set)
        .unwrap_or_else(|| "not named in the file".to_owned())
}

/// The lab moment of `side` to compare with: `choice` (`--lab-moment`: a label, whose
/// suffix then picks the other side's too, or a model suffix such as `cgm2.4`), else the
/// unsuffixed one, else the first; `None` when the file has none.
fn lab_moment(c3d: &C3d, side: Side, choice: Option<&str>) -> Result<Option<LabMoment>, String> {
    let base = lab_moment_name(side);
    let found: Vec<&String> = c3d
        .points
        .labels
        .iter()
        .filter(|l| *l == &base || l.starts_with(&format!("{base}_")))
        .collect();
    let label = match choice {
        Some(choice) => {
            let suffix = ["LAnkleMoment", "RAnkleMoment"]
                .iter()
                .find_map(|b| choice.strip_prefix(b))
                .map_or_else(|| format!("_{choice}"), str::to_owned);
            let wanted = format!("{base}{suffix}");
            if found.is_empty() {
                return Ok(None);
            }
            if !found.iter().any(|l| **l == wanted) {
                return Err(format!(
                    "{}: --lab-moment {choice}: no point {wanted} in the file (its {side} ankle \
                     moments: {})",
                    c3d.source.display(),
                    join(&found)
                ));
            }
            wanted
        }
        None => match found.iter().find(|l| ***l == base).or(found.first()) {
            Some(l) => (*l).clone(),
            None => return Ok(None),
        },
    };
    point_index(c3d, &label)?;
    Ok(Some(LabMoment {
        side,
        model: lab_model(c3d, &label, &base),
        others: found
            .into_iter()
            .filter(|l| **l != label)
            .cloned()
            .collect(),
        label,
    }))
}

fn join(labels: &[&String]) -> String {
    labels
        .iter()
        .map(|l| l.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The lab's ankle moment `label` per frame from the foot's `first` frame, N·m/kg,
/// plantarflexion positive (X of the point, in N·(POINT:UNITS)/kg; NaN where the file has
/// no value).
fn lab_values(c3d: &C3d, label: &str, first: usize) -> Vec<f64> {
    let unit = match c3d.points.units.trim() {
        "mm" => 1e-3,
        "cm" => 1e-2,
        _ => 1.0,
    };
    let Some(p) = c3d.points.index(label) else {
        return Vec::new();
    };
    c3d.points
        .trajectory(p)
        .iter()
        .skip(first)
        .map(|v| v[0] * unit)
        .collect()
}

/// The lab's moment (per frame, the run's time base) over 0–100 % of `stance`, as our
/// curves are; NaN where the file has no value; `None` when the frames do not cover the run.
fn lab_curve(time: &[f64], lab: &[f64], stance: &crate::stance::Stance) -> Option<Vec<f64>> {
    crate::stance::normalise(time, lab.get(..time.len())?, stance).ok()
}

/// Reads, prepares and runs the C3D trial of `config` (see the module docs).
pub fn run_c3d(config: &LabRunConfig) -> Result<LabRunResult, RunError> {
    let started = Instant::now();
    let c3d = read_trial(&config.input).map_err(RunError::Config)?;
    let read = started.elapsed();
    let mut result = run_c3d_read(config, &c3d)?;
    result.phases.read = read;
    Ok(result)
}

/// [`run_c3d`] on a C3D already read (`config.input` only names it).
pub fn run_c3d_read(config: &LabRunConfig, c3d: &C3d) -> Result<LabRunResult, RunError> {
    run_c3d_with(config, c3d, None)
}

/// [`run_c3d_read`] through `fmu` already open (`harness batch` opens it once), else
/// opening `config.fmu`.
pub fn run_c3d_with(
    config: &LabRunConfig,
    c3d: &C3d,
    fmu: Option<&Fmu>,
) -> Result<LabRunResult, RunError> {
    let stripped =
        strip_subject_prefix(c3d, config.subject.as_deref()).map_err(RunError::Config)?;
    let Some((labels, prefix)) = stripped else {
        return run_c3d_labelled(config, c3d, None, fmu);
    };
    let mut bare = c3d.clone();
    bare.points.labels = labels;
    run_c3d_labelled(config, &bare, Some(prefix), fmu)
}

/// [`run_c3d_with`] once the labels are bare (`prefix`: the subject prefix stripped).
fn run_c3d_labelled(
    config: &LabRunConfig,
    c3d: &C3d,
    prefix: Option<String>,
    fmu: Option<&Fmu>,
) -> Result<LabRunResult, RunError> {
    let file = config.input.display().to_string();
    let profile = marker_profile(config, c3d, &file)?;
    let body_mass = body_mass(config, c3d, &file)?;
    let started = Instant::now();
    let (trial, filter) =
        lab_trial_timed(c3d, &profile, &config.options).map_err(RunError::Config)?;
    let mut phases = Phases {
        filter,
        kinematics: started.elapsed().saturating_sub(filter),
        ..Phases::default()
    };
    check_measurable(&file, c3d, &trial)?;
    let (mut runs, fed) = run_feet(config, &trial, fmu, body_mass.0, &mut phases)?;
    let lab_moments = lab_moments(config, c3d, &file)?;
    let stances = measure_stances(config, c3d, &trial, &runs, &lab_moments, body_mass.0)?;
    // a refused stance's outputs are no result: empty in each foot's files, as an unknown load
    refuse_in_runs(&mut runs, &stances);
    let started = Instant::now();
    let files = match &config.out {
        Some(out) => write_feet(out, &mut runs, &trial, &fed)?,
        None => Vec::new(),
    };
    phases.write += started.elapsed();
    refuse_if_nothing_measured(&file, &stances)?;
    let mut result = LabRunResult {
        trial,
        label_prefix: prefix,
        body_mass,
        runs,
        stances,
        lab_moments,
        files,
        phases,
    };
    if let Some(out) = &config.out {
        let started = Instant::now();
        let written = write_trial_files(out, &result, config.plots)?;
        result.files.extend(written);
        result.phases.write += started.elapsed();
    }
    Ok(result)
}

/// Each foot's runs.
type Runs = Vec<(Side, RunConfig, RunResult)>;

/// Each foot's run through `fmu`, else through `config.fmu` opened here, with its time
/// (and the writing of its `marker_inputs.csv`) added to `phases`; the text of each foot's
/// `marker_inputs.csv` (none without an output folder).
fn run_feet(
    config: &LabRunConfig,
    trial: &LabTrial,
    fmu: Option<&Fmu>,
    body_mass: f64,
    phases: &mut Phases,
) -> Result<(Runs, Vec<Option<String>>), RunError> {
    let opened;
    let fmu = match fmu {
        Some(fmu) => fmu,
        None => {
            let started = Instant::now();
            opened = open(&config.fmu)?;
            phases.fmu += started.elapsed();
            &opened
        }
    };
    let (mut runs, mut texts) = (Vec::new(), Vec::new());
    for foot in &trial.feet {
        let started = Instant::now();
        let (run, text) = foot_run(config, trial, foot, body_mass)?;
        phases.write += started.elapsed();
        let started = Instant::now();
        let result = run_fmu(fmu, &run)?;
        phases.fmu += started.elapsed();
        runs.push((foot.side, run, result));
        texts.push(text);
    }
    Ok((runs, texts))
}

/// The marker profile of `config` (a TOML file), else the built-in one the labels fit.
fn marker_profile(config: &LabRunConfig, c3d: &C3d, file: &str) -> Result<MarkerProfile, RunError> {
    match &config.profile {
        Some(path) => MarkerProfile::read_toml(path).map_err(RunError::Config),
        None => MarkerProfile::choose(&c3d.points.labels)
            .map_err(|e| RunError::Config(format!("{file}: {e}"))),
    }
}

/// The body mass, kg, and where it came from: `config`'s, else the file's.
fn body_mass(config: &LabRunConfig, c3d: &C3d, file: &str) -> Result<(f64, String), RunError> {
    match (&config.body_mass, &c3d.mass) {
        (Some((m, from)), _) if m.is_finite() && *m > 0.0 => Ok((*m, from.clone())),
        (Some((m, from)), _) => Err(RunError::Config(format!(
            "{from} {m}: the body mass must be a positive number of kg"
        ))),
        // f32 in the file: 73.4000015… → 73.4
        (None, Some((m, from))) => Ok(((m * 1e4).round() / 1e4, format!("{from} of {file}"))),
        (None, None) => Err(RunError::Config(format!(
            "{file} has no subject mass (PROCESSING:Bodymass, SUBJECTS:MASS, …): give --body-mass KG"
        ))),
    }
}

/// The run of `foot`: its inputs in memory, the inverse-dynamics drive and Winter's foot of
/// `body_mass` kg, its stances shaded; with an output folder, its `marker_inputs.csv`
/// written there as a report of what the FMU is fed (its text returned). The run writes
/// nothing itself: [`write_feet`] does, once the stances are checked.
fn foot_run(
    config: &LabRunConfig,
    trial: &LabTrial,
    foot: &LabFoot,
    body_mass: f64,
) -> Result<(RunConfig, Option<String>), RunError> {
    let file = config.input.display();
    let origin = format!("{} foot of {file}", foot.side);
    let mut run = RunConfig::new(config.fmu.clone());
    run.settings = vec![
        Setting::new("drive", "inverseDynamics", &origin),
        Setting::new("anthropometry", "winter", &origin),
        Setting::real("body.mass", body_mass, &origin),
        Setting::real("foot.toe.x", foot.toe_local.x, &origin),
        Setting::real("foot.toe.y", foot.toe_local.y, &origin),
    ];
    run.settings.extend(config.settings.iter().cloned());
    run.body_mass = Some(body_mass);
    run.progress = config.progress;
    run.plots = config.plots;
    run.foot = Some(FootPlots {
        name: foot.side.name().to_owned(),
        colour: side_colour(foot.side),
    });
    run.stances = trial
        .stances
        .iter()
        .filter(|s| s.side == foot.side)
        .map(|s| StanceSpan {
            start: s.strike_s,
            end: s.off_s.unwrap_or(f64::INFINITY),
            measured: s.skipped.is_none(),
            refused: None,
        })
        .collect();
    let Some(out) = &config.out else {
        let source = format!("{file} ({} foot's inputs)", foot.side);
        run.recordings = vec![foot.inputs.to_recording(Path::new(&source))];
        return Ok((run, None));
    };
    let dir = out.join(foot.side.name());
    std::fs::create_dir_all(&dir)
        .map_err(|e| RunError::Output(format!("cannot create {}: {e}", dir.display())))?;
    let table = dir.join("marker_inputs.csv");
    let text = write_csv_text(&table, foot.inputs.time(), &foot.inputs.columns())
        .map_err(RunError::Output)?;
    run.recordings = vec![foot.inputs.to_recording(&table)];
    Ok((run, Some(text)))
}

/// Marks each stance the output guard refused in its foot's run: not measured, saying why,
/// so that its outputs are empty in `results.csv` and the plots and out of the peaks.
fn refuse_in_runs(runs: &mut [(Side, RunConfig, RunResult)], stances: &[StanceResult]) {
    for s in stances.iter().filter(|s| s.refused) {
        let Some((_, config, result)) = runs.iter_mut().find(|r| r.0 == s.stance.side) else {
            continue;
        };
        let same = |span: &&mut StanceSpan| span.start == s.stance.strike_s;
        if let Some(span) = config.stances.iter_mut().find(same) {
            span.measured = false;
            span.refused = s.stance.skipped.clone();
        }
        result.summary = super::summarise(config, &result.trajectory);
    }
}

/// Each foot's run files in `out/<side>/` (the ordinary run files); the files written,
/// each foot's `marker_inputs.csv` ([`foot_run`] wrote it, `fed` its texts) first. Its
/// `fmpy_input.csv` is that text again when the FMU was fed that table.
fn write_feet(
    out: &Path,
    runs: &mut [(Side, RunConfig, RunResult)],
    trial: &LabTrial,
    fed: &[Option<String>],
) -> Result<Vec<PathBuf>, RunError> {
    let mut files = Vec::new();
    for ((side, config, result), text) in runs.iter_mut().zip(fed) {
        let dir = out.join(side.name());
        files.push(dir.join("marker_inputs.csv"));
        config.out = Some(dir.clone());
        let foot = trial.foot(*side);
        let columns = foot.map(|f| f.inputs.columns()).unwrap_or_default();
        let table = match (foot, text) {
            (Some(foot), Some(text)) => Some(WrittenTable {
                time: foot.inputs.time(),
                columns: &columns,
                text,
            }),
            _ => None,
        };
        result.files = super::report::write_fed(&dir, config, result, table.as_ref())?;
        files.extend(result.files.iter().cloned());
    }
    Ok(files)
}

/// The lab moment of each side to compare with (see [`lab_moment`]); an error when
/// `--lab-moment` was given and the file has none.
fn lab_moments(config: &LabRunConfig, c3d: &C3d, file: &str) -> Result<Vec<LabMoment>, RunError> {
    let mut found = Vec::new();
    for side in Side::BOTH {
        let choice = config.lab_moment.as_deref();
        found.extend(lab_moment(c3d, side, choice).map_err(RunError::Config)?);
    }
    if let (Some(choice), true) = (&config.lab_moment, found.is_empty()) {
        return Err(RunError::Config(format!(
            "{file}: --lab-moment {choice}: the file has no LAnkleMoment/RAnkleMoment point to \
             compare with"
        )));
    }
    Ok(found)
}

/// Every stance of `trial` with what its foot's run gives over it (see [`measure_stance`]).
fn measure_stances(
    config: &LabRunConfig,
    c3d: &C3d,
    trial: &LabTrial,
    runs: &[(Side, RunConfig, RunResult)],
    lab_moments: &[LabMoment],
    body_mass: f64,
) -> Result<Vec<StanceResult>, RunError> {
    let mut stances = Vec::new();
    let mut count = [0usize; 2];
    for stance in &trial.stances {
        let number = &mut count[usize::from(stance.side == Side::Right)];
        *number += 1;
        let mut result = StanceResult {
            stance: stance.clone(),
            peak: None,
            comparison: None,
            lab: None,
            curves: None,
            refused: false,
        };
        let run = runs.iter().find(|r| r.0 == stance.side).map(|r| &r.2);
        if let (Some(off), None, Some(run)) = (stance.off_s, &stance.skipped, run) {
            let lab = lab_moments.iter().find(|l| l.side == stance.side);
            let first = trial.foot(stance.side).map_or(0, |f| f.first_frame);
            let measured = Measured {
                c3d,
                run,
                lab: lab.map(|l| (l, first)),
                body_mass,
            };
            measured.fill(&mut result, off, &config.fmu)?;
            let outputs: Vec<(&str, &[f64])> = (GUARDED_OUTPUTS.iter())
                .filter_map(|name| Some((*name, run.output(name)?)))
                .collect();
            result = refuse_not_finite(result, run.time(), &outputs, *number);
            result = refuse_beyond_bounds(result);
        }
        stances.push(result);
    }
    Ok(stances)
}

/// What a stance is measured from: the file (for the lab's moment), its foot's run, the lab
/// moment of its side with the foot's first frame, and the body mass, kg.
struct Measured<'a> {
    c3d: &'a C3d,
    run: &'a RunResult,
    lab: Option<(&'a LabMoment, usize)>,
    body_mass: f64,
}

impl Measured<'_> {
    /// `result`'s peak, curves and, with the lab's moment, the comparison over
    /// [strike, `off`].
    fn fill(&self, result: &mut StanceResult, off: f64, fmu: &Path) -> Result<(), RunError> {
        let stance = &result.stance;
        let (time, run) = (self.run.time(), self.run);
        let Some(moment) = run.output("ankle.moment") else {
            return Err(RunError::Config(format!(
                "{}: the FMU has no output ankle.moment",
                fmu.display()
            )));
        };
        let fmu_kg: Vec<f64> = moment.iter().map(|m| -m / self.body_mass).collect();
        let window: Vec<usize> = (0..time.len())
            .filter(|&i| time[i] >= stance.strike_s - 1e-9 && time[i] <= off + 1e-9)
            .collect();
        result.peak = peak_of(&window, time, &fmu_kg);
        let span = crate::stance::Stance {
            label: stance.name(),
            strike: stance.strike_s,
            off,
        };
        result.curves = stance_curves(run, &span, self.body_mass)?;
        let Some((lab, first)) = self.lab else {
            return Ok(());
        };
        // the run's time base is the C3D's frames from the foot's first one
        let values = lab_values(self.c3d, &lab.label, first);
        if let Some(curves) = &mut result.curves {
            curves.lab_moment = lab_curve(time, &values, &span);
        }
        let window: Vec<usize> = window
            .into_iter()
            .filter(|&i| values.get(i).is_some_and(|v| v.is_finite()))
            .collect();
        result.comparison = compare(&window, time, &fmu_kg, &values);
        result.lab = Some((lab.label.clone(), lab.model.clone()));
        Ok(())
    }
}

/// A trial whose every stance was refused by the output guard measured nothing: an error
/// naming each stance and why.
fn refuse_if_nothing_measured(file: &str, stances: &[StanceResult]) -> Result<(), RunError> {
    if !stances.iter().any(|s| s.refused) || stances.iter().any(|s| s.peak.is_some()) {
        return Ok(());
    }
    let why: Vec<String> = stances
        .iter()
        .filter_map(|s| {
            Some(format!(
                "{}: {}",
                s.stance.name(),
                s.stance.skipped.as_ref()?
            ))
        })
        .collect();
    Err(RunError::Config(format!(
        "{file}: no stance gave a result ({}); nothing was measured",
        why.join("; ")
    )))
}

/// The trial's own files in `out`: `stances.csv`, the curves over stance, the charts over
/// time, `summary.txt` and `report.html`; the files written.
fn write_trial_files(
    out: &Path,
    result: &LabRunResult,
    plots: Plots,
) -> Result<Vec<PathBuf>, RunError> {
    let path = out.join("stances.csv");
    write_stances(&path, result).map_err(RunError::Output)?;
    let mut files = vec![path];
    files.extend(write_stance_curves(out, result, plots).map_err(RunError::Output)?);
    if plots.any() {
        files.extend(write_time_charts(out, result, plots).map_err(RunError::Output)?);
    }
    for (name, text) in [
        ("summary.txt", summary_text(result)),
        ("report.html", report_html(result, plots)),
    ] {
        let path = out.join(name);
        crate::output::write_new(&path, text.as_bytes())
            .map_err(|e| RunError::Output(format!("cannot write {}: {e}", path.display())))?;
        files.push(path);
    }
    Ok(files)
}

/// A trial with no stance to measure is an error, not a run: without a foot on a plate
/// the inverse dynamics has no ground reaction, and the "peaks" of its summary would be
/// the swinging foot's few newtons. `harness batch` counts it as failed.
fn check_measurable(file: &str, c3d: &C3d, trial: &LabTrial) -> Result<(), RunError> {
    let measurable =
        |s: &&Stance| s.skipped.is_none() && s.off_s.is_some() && trial.foot(s.side).is_some();
    if trial.stances.iter().any(|s| measurable(&s)) {
        return Ok(());
    }
    let why = if c3d.plates.is_empty() {
        "it has no force plate (FORCE_PLATFORM:USED is 0 or absent)".to_owned()
    } else if trial.stances.is_empty() {
        format!(
            "no foot loaded any of its {} force plate(s)",
            c3d.plates.len()
        )
    } else {
        let reasons: Vec<String> = trial
            .stances
            .iter()
            .map(|s| {
                format!(
                    "{}: {}",
                    s.name(),
                    s.skipped.as_deref().unwrap_or("skipped")
                )
            })
            .collect();
        format!(
            "none of its stances can be measured ({})",
            reasons.join("; ")
        )
    };
    Err(RunError::Config(format!(
        "{file}: {why}; nothing was measured (the ankle moment needs a foot on a force plate)"
    )))
}

/// `&`, `<`, `>` and `"` as HTML entities.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `report.html`: the trial's report for a browser — the stances as a table, the charts
/// over stance (the SVGs beside it, so it opens from the folder with nothing else), and
/// the summary.
pub fn report_html(result: &LabRunResult, plots: Plots) -> String {
    let t = &result.trial;
    let mut html = html_head(&format!("Achilles: {}", t.source.display()));
    let _ = writeln!(
        html,
        "<p>{} profile; body mass {} kg ({}); stances from {}.</p>",
        escape(&t.profile),
        result.body_mass.0,
        escape(&result.body_mass.1),
        escape(t.stances_from)
    );
    for caveat in malleolus_caveats(t) {
        let _ = writeln!(html, "<p><strong>Note:</strong> {}</p>", escape(&caveat));
    }
    html.push_str(&stance_table(result));
    html.push_str(&chart_images(result, plots));
    let _ = write!(
        html,
        "<h2>Summary</h2>\n<pre>{}</pre>\n</body>\n</html>\n",
        escape(&summary_text(result))
    );
    html
}

/// The page's head, its style and its `title` as heading.
fn html_head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>\n\
         body {{ font-family: sans-serif; margin: 2em; color: #222; }}\n\
         table {{ border-collapse: collapse; }}\n\
         th, td {{ border: 1px solid #bbb; padding: 0.3em 0.6em; text-align: right; }}\n\
         th:first-child, td:first-child, td.note {{ text-align: left; }}\n\
         img {{ width: 100%; max-width: 1350px; display: block; margin: 1em 0; }}\n\
         pre {{ background: #f6f6f6; padding: 1em; overflow-x: auto; }}\n\
         </style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(title),
        escape(title)
    )
}

/// The stances as a table, a row each (empty cells where not measured, the note why).
fn stance_table(result: &LabRunResult) -> String {
    let mut html = String::from(
        "<h2>Stances</h2>\n<table>\n<tr><th>stance</th><th>plate</th>\
         <th>peak moment, N·m/kg</th><th>at % stance</th><th>lab peak, N·m/kg</th>\
         <th>RMS vs lab, N·m/kg</th><th>r</th><th>peak tendon force, N (BW)</th>\
         <th>peak strain, %</th><th>note</th></tr>\n",
    );
    let mass = result.body_mass.0;
    for s in &result.stances {
        let c = s.comparison;
        let k = s.curves.as_ref();
        let cell = |v: Option<String>| v.unwrap_or_default();
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td class=\"note\">{}</td></tr>",
            escape(&s.stance.name()),
            plates(&s.stance),
            cell(s.peak.map(|p| format!("{:.3}", p.0))),
            cell(k.map(|k| format!("{:.0}", k.moment_peak.percent))),
            cell(c.map(|c| format!("{:.3}", c.lab_peak))),
            cell(c.map(|c| format!("{:.3}", c.rms))),
            cell(c.map(|c| format!("{:.4}", c.r))),
            cell(k.map(|k| format!(
                "{:.0} ({:.2})",
                k.force_peak.value,
                k.force_peak.value / (mass * G)
            ))),
            cell(k.map(|k| format!("{:.2}", k.strain_peak.value))),
            escape(s.stance.skipped.as_deref().unwrap_or(""))
        );
    }
    html.push_str("</table>\n");
    html
}

/// The charts over stance and over the trial (the SVGs beside the page: every `--plots`
/// but none writes them), or why none.
fn chart_images(result: &LabRunResult, plots: Plots) -> String {
    let mut html = String::from("<h2>Over stance</h2>\n");
    if !plots.any() {
        html.push_str(
            "<p>Charts not drawn (--plots none, harness batch's default): --plots svg draws \
             them.</p>\n",
        );
    } else if result.stances.iter().any(|s| s.curves.is_some()) {
        for (chart, alt) in [
            ("stance_ankle_moment", "Ankle moment over stance"),
            ("stance_tendon_force", "Achilles tendon force over stance"),
            (
                "stance_tendon_strain",
                "Achilles tendon strain over stance, the 6-10 % band",
            ),
        ] {
            let _ = writeln!(html, "<img src=\"{chart}.svg\" alt=\"{alt}\">");
        }
    } else {
        html.push_str("<p>No stance was measured.</p>\n");
    }
    if plots.any() && !result.runs.is_empty() {
        html.push_str("<h2>Over the trial</h2>\n");
        for (chart, alt) in [
            (
                "time_ankle_moment",
                "Ankle moment of both feet over time, stances shaded",
            ),
            (
                "time_tendon_force",
                "Achilles tendon force of both feet over time, stances shaded",
            ),
            (
                "time_tendon_strain",
                "Achilles tendon strain of both feet over time, stances shaded",
            ),
        ] {
            let _ = writeln!(html, "<img src=\"{chart}.svg\" alt=\"{alt}\">");
        }
    }
    html
}

/// The largest value over `window` and its time.
fn peak_of(window: &[usize], time: &[f64], values: &[f64]) -> Option<(f64, f64)> {
    window
        .iter()
        .map(|&i| (values[i], time[i]))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// FMU against lab over `window` (at least 3 frames).
fn compare(window: &[usize], time: &[f64], fmu: &[f64], lab: &[f64]) -> Option<StanceComparison> {
    if window.len() < 3 {
        return None;
    }
    let (peak, peak_time) = peak_of(window, time, fmu)?;
    let (lab_peak, lab_peak_time) = peak_of(window, time, lab)?;
    let n = window.len() as f64;
    let rms = (window
        .iter()
        .map(|&i| (fmu[i] - lab[i]).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let (ma, mb) = (
        window.iter().map(|&i| fmu[i]).sum::<f64>() / n,
        window.iter().map(|&i| lab[i]).sum::<f64>() / n,
    );
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for &i in window {
        let (a, b) = (fmu[i] - ma, lab[i] - mb);
        sab += a * b;
        saa += a * a;
        sbb += b * b;
    }
    Some(StanceComparison {
        peak,
        peak_time,
        lab_peak,
        lab_peak_time,
        rms,
        r: sab / (saa * sbb).sqrt(),
        frames: window.len(),
    })
}

/// The columns of a stance in `stances.csv` (and, after `file`, in `harness batch`'s
/// `batch.csv`).
pub(super) const STANCE_COLUMNS: &str = "side,strike_s,off_s,plates,peak_moment_Nm_per_kg,\
     peak_time_s,peak_moment_at_pct_stance,lab_peak_Nm_per_kg,lab_peak_time_s,rms_Nm_per_kg,r,\
     lab_moment,lab_model,peak_tendon_force_N,peak_tendon_force_BW,peak_tendon_force_at_pct_stance,\
     peak_tendon_strain_pct,peak_tendon_strain_at_pct_stance,note";

/// A stance's cells in the order of [`STANCE_COLUMNS`], joined by commas (empty where not
/// measured; the note, why it was skipped, quoted when it needs to be).
pub(super) fn stance_cells(s: &StanceResult, body_mass: f64) -> String {
    let number = |v: Option<f64>| v.map(|v| format!("{v}")).unwrap_or_default();
    let (c, k) = (s.comparison, s.curves.as_ref());
    let plates: Vec<String> = s.stance.plates.iter().map(|p| p.to_string()).collect();
    [
        s.stance.side.to_string(),
        s.stance.strike_s.to_string(),
        number(s.stance.off_s),
        plates.join(" "),
        number(s.peak.map(|p| p.0)),
        number(s.peak.map(|p| p.1)),
        number(k.map(|k| k.moment_peak.percent)),
        number(c.map(|c| c.lab_peak)),
        number(c.map(|c| c.lab_peak_time)),
        number(c.map(|c| c.rms)),
        number(c.map(|c| c.r)),
        csv_cell(s.lab.as_ref().map_or("", |l| &l.0)),
        csv_cell(s.lab.as_ref().map_or("", |l| &l.1)),
        number(k.map(|k| k.force_peak.value)),
        number(k.map(|k| k.force_peak.value / (body_mass * G))),
        number(k.map(|k| k.force_peak.percent)),
        number(k.map(|k| k.strain_peak.value)),
        number(k.map(|k| k.strain_peak.percent)),
        csv_cell(s.stance.skipped.as_deref().unwrap_or("")),
    ]
    .join(",")
}

/// A CSV cell: quoted (its quotes doubled, line breaks made spaces) when it holds a comma,
/// a quote or a line break.
pub(super) fn csv_cell(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\"").replace('\n', " "))
    } else {
        text.to_owned()
    }
}

/// `stances.csv`: a row per stance, [`STANCE_COLUMNS`].
fn write_stances(path: &Path, result: &LabRunResult) -> Result<(), String> {
    let mut text = format!("{STANCE_COLUMNS}\n");
    for s in &result.stances {
        let _ = writeln!(text, "{}", stance_cells(s, result.body_mass.0));
    }
    crate::output::write_new(path, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The quantities of [`StanceCurves`] as columns, plots and axis labels.
const QUANTITIES: [(&str, &str, &str); 3] = [
    (
        "ankle_moment_Nm_per_kg",
        "Ankle moment over stance (plantarflexion positive)",
        "ankle moment (N.m/kg)",
    ),
    (
        "tendon_force_BW",
        "Achilles tendon force over stance",
        "tendon force (body weights)",
    ),
    (
        "tendon_strain_pct",
        "Achilles tendon strain over stance",
        "tendon strain (%)",
    ),
];

fn curve(k: &StanceCurves, quantity: usize) -> &[f64] {
    match quantity {
        0 => &k.moment,
        1 => &k.force_bw,
        _ => &k.strain,
    }
}

/// `stance_curves.csv` (`pct_stance`, then per measured stance `<side><n>.<quantity>`,
/// then per side `<side>_mean.<quantity>` and `<side>_sd.<quantity>`) and one chart per
/// quantity with every stance of both feet over 0–100 % stance (the strain with the 6–10 %
/// band); the files written.
fn write_stance_curves(
    out: &Path,
    result: &LabRunResult,
    plots: Plots,
) -> Result<Vec<PathBuf>, String> {
    let measured: Vec<(String, &StanceCurves, Side)> = {
        let mut count = std::collections::HashMap::new();
        result
            .stances
            .iter()
            .filter_map(|s| {
                let k = s.curves.as_ref()?;
                let n = count.entry(s.stance.side).or_insert(0);
                *n += 1;
                Some((format!("{}{n}", s.stance.side.name()), k, s.stance.side))
            })
            .collect()
    };
    if measured.is_empty() {
        return Ok(Vec::new());
    }
    let percent: Vec<f64> = (0..POINTS).map(|i| i as f64).collect();
    let mut names = Vec::new();
    let mut values: Vec<Vec<f64>> = Vec::new();
    for (q, (quantity, _, _)) in QUANTITIES.iter().enumerate() {
        for (name, k, _) in &measured {
            names.push(format!("{name}.{quantity}"));
            values.push(curve(k, q).to_vec());
            if let (0, Some(lab)) = (q, &k.lab_moment) {
                names.push(format!("{name}.lab_{quantity}"));
                values.push(lab.clone());
            }
        }
        for side in [Side::Left, Side::Right] {
            let curves: Vec<Vec<f64>> = measured
                .iter()
                .filter(|m| m.2 == side)
                .map(|(_, k, _)| curve(k, q).to_vec())
                .collect();
            if let Some(m) = mean_sd(&curves) {
                names.push(format!("{}_mean.{quantity}", side.name()));
                values.push(m.mean);
                names.push(format!("{}_sd.{quantity}", side.name()));
                values.push(m.sd);
            }
        }
    }
    let columns: Vec<(&str, &[f64])> = names
        .iter()
        .map(String::as_str)
        .zip(values.iter().map(Vec::as_slice))
        .collect();
    let csv = out.join("stance_curves.csv");
    // the lab's moment is empty where the file has no value
    let blanks: Vec<&str> = columns
        .iter()
        .map(|c| c.0)
        .filter(|n| n.contains(".lab_"))
        .collect();
    crate::output::write_table_blanks(&csv, "pct_stance", &percent, &columns, &blanks)?;
    let mut files = vec![csv];
    if plots.any() {
        files.extend(draw_stance_charts(out, result, &measured, &percent, plots)?);
    }
    Ok(files)
}

/// The charts over stance of the `measured` stances (name, curves, side), one per quantity:
/// a side's colour for all its stances, the later ones dashed; on the moment's, the lab's
/// own moment dashed in the stance's colour; the strain's with the 6–10 % band.
fn draw_stance_charts(
    out: &Path,
    result: &LabRunResult,
    measured: &[(String, &StanceCurves, Side)],
    percent: &[f64],
    plots: Plots,
) -> Result<Vec<PathBuf>, String> {
    let labels: Vec<String> = result
        .stances
        .iter()
        .filter(|s| s.curves.is_some())
        .map(|s| s.stance.name())
        .collect();
    let lab_labels: Vec<String> = measured
        .iter()
        .map(|(name, _, side)| {
            let point = result.lab_moments.iter().find(|l| l.side == *side);
            let point = point.map_or("the file's", |l| l.label.as_str());
            // a side's first stance is its lab curve's plain name, later ones numbered
            match name.trim_start_matches(side.name()) {
                "1" => format!("lab ({point})"),
                n => format!("lab ({point}) {n}"),
            }
        })
        .collect();
    let mut files = Vec::new();
    for (q, (quantity, title, label)) in QUANTITIES.iter().enumerate() {
        let mut series = Vec::new();
        let mut colours = Vec::new();
        for (i, ((_, k, side), label)) in measured.iter().zip(&labels).enumerate() {
            series.push(Series {
                name: label,
                x: percent,
                y: curve(k, q),
                dashed: measured[..i].iter().any(|m| m.2 == *side),
            });
            colours.push(side_colour(*side));
            if let (0, Some(lab)) = (q, &k.lab_moment) {
                series.push(Series {
                    name: &lab_labels[i],
                    x: percent,
                    y: lab,
                    dashed: true,
                });
                colours.push(side_colour(*side));
            }
        }
        let bands: &[Band] = if q == 2 { &STRAIN_BAND } else { &[] };
        let svg = out.join(format!("stance_{}.svg", chart_name(quantity)));
        files.extend(
            Chart::new(title, "stance (%)", label, &series)
                .bands(bands)
                .colours(&colours)
                .draw(&svg, plots)?,
        );
    }
    Ok(files)
}

/// One chart per quantity of [`QUANTITIES`] over the trial's time with both feet, each
/// foot's stances shaded in its curve's colour (`time_ankle_moment.svg`, …); the files
/// written.
fn write_time_charts(
    out: &Path,
    result: &LabRunResult,
    plots: Plots,
) -> Result<Vec<PathBuf>, String> {
    let mass = result.body_mass.0;
    // nothing drawn where a stance's load is unknown: unknown is not zero
    let feet: Vec<(Side, &RunResult, [Vec<f64>; 3])> = result
        .runs
        .iter()
        .filter_map(|(side, config, run)| {
            let (moment, force, strain) = scaled(run, mass)?;
            let bw: Vec<f64> = force.iter().map(|f| f / (mass * G)).collect();
            let blank = |v: &[f64]| blank_unknown(run.time(), v, &config.stances);
            Some((*side, run, [blank(&moment), blank(&bw), blank(&strain)]))
        })
        .collect();
    let labels: Vec<String> = feet.iter().map(|f| format!("{} foot", f.0)).collect();
    let colours: Vec<usize> = feet.iter().map(|f| side_colour(f.0)).collect();
    let spans = time_spans(result);
    let mut files = Vec::new();
    for (q, (quantity, title, label)) in QUANTITIES.iter().enumerate() {
        let series: Vec<Series> = feet
            .iter()
            .zip(&labels)
            .map(|((_, run, curves), name)| Series {
                name,
                x: run.time(),
                y: &curves[q],
                dashed: false,
            })
            .collect();
        let bands: &[Band] = if q == 2 { &STRAIN_BAND } else { &[] };
        let title = title.replace("over stance", "over the trial");
        let svg = out.join(format!("time_{}.svg", chart_name(quantity)));
        files.extend(
            Chart::new(&title, "time (s)", label, &series)
                .bands(bands)
                .spans(&spans)
                .colours(&colours)
                .draw(&svg, plots)?,
        );
    }
    Ok(files)
}

/// Every stance shaded on the charts over time: measured in its side's colour, else grey
/// (its load unknown, or its outputs refused by the guard).
fn time_spans(result: &LabRunResult) -> Vec<Span<'static>> {
    result
        .stances
        .iter()
        .map(|r| {
            let s = &r.stance;
            Span {
                name: match (s.side, s.skipped.is_some(), r.refused) {
                    (_, _, true) => REFUSED,
                    (_, true, false) => UNKNOWN_LOAD,
                    (Side::Left, false, _) => "left stance",
                    (Side::Right, false, _) => "right stance",
                },
                start: s.strike_s,
                end: s.off_s.unwrap_or(f64::INFINITY),
                colour: s.skipped.is_none().then_some(side_colour(s.side)),
            }
        })
        .collect()
}

/// A side's colour on the charts, the gait-lab convention's.
fn side_colour(side: Side) -> usize {
    match side {
        Side::Left => crate::plot::LEFT,
        Side::Right => crate::plot::RIGHT,
    }
}

/// `tendon_force_BW` → `tendon_force`: a quantity's chart name.
fn chart_name(quantity: &str) -> String {
    quantity.split('_').take(2).collect::<Vec<_>>().join("_")
}

/// The summary: the trial, the plates, and each stance with its comparison.
pub fn summary_text(result: &LabRunResult) -> String {
    let mut text = trial_text(result);
    text.push_str(&moment_heading(result));
    for s in &result.stances {
        text.push_str(&stance_text(result, s));
    }
    for (side, config, run) in &result.runs {
        let _ = writeln!(text, "\n{side} foot ({}):", config.fmu.display());
        text.push_str(&run.summary.to_string());
        let messages = super::report::messages_text(run);
        if !messages.trim().is_empty() {
            text.push_str(&messages);
        }
    }
    text
}

/// The summary's head: the file, the markers of each foot, the body mass, the plane, the
/// plates and where the stances come from.
fn trial_text(result: &LabRunResult) -> String {
    let t = &result.trial;
    let mut text = String::new();
    let _ = writeln!(text, "C3D      {}", t.source.display());
    let _ = writeln!(text, "markers  {} profile", t.profile);
    if let Some(prefix) = &result.label_prefix {
        let _ = writeln!(
            text,
            "         the subject prefix '{prefix}' stripped from the labels (SUBJECTS:LABEL_PREFIXES)"
        );
    }
    for foot in &t.feet {
        let _ = writeln!(
            text,
            "  {:<5}  heel {}, ankle {}, toe {}",
            foot.side, foot.heel, foot.ankle, foot.toe
        );
        for gap in &foot.gaps {
            let _ = writeln!(text, "         {gap}");
        }
        if let Some(window) = &foot.window {
            let _ = writeln!(text, "         {window}");
        }
    }
    for caveat in malleolus_caveats(t) {
        let _ = writeln!(text, "  note   {caveat}");
    }
    let _ = writeln!(
        text,
        "mass     {} kg ({})",
        result.body_mass.0, result.body_mass.1
    );
    let p = &t.plane;
    let _ = writeln!(
        text,
        "plane    forward ({:.3}, {:.3}, {:.3}), up ({:.0}, {:.0}, {:.0}) in the lab, from {}",
        p.forward.x, p.forward.y, p.forward.z, p.up.x, p.up.y, p.up.z, p.from
    );
    let _ = writeln!(text, "plates   {} loaded runs", t.plates.len());
    for load in &t.plates {
        let _ = writeln!(text, "  {load}");
    }
    for baseline in &t.baselines {
        let _ = writeln!(text, "  {baseline}");
    }
    for gap in &t.plate_gaps {
        let _ = writeln!(text, "  {gap}");
    }
    let _ = writeln!(text, "stances  from {}", t.stances_from);
    text
}

/// The heading of the stances: the moment's convention and the lab moments compared with.
fn moment_heading(result: &LabRunResult) -> String {
    if result.lab_moments.is_empty() {
        return "\nAnkle moment, N.m/kg, plantarflexion positive (-ankle.moment / body mass):\n"
            .to_owned();
    }
    let mut text = format!(
        "\nAnkle moment, N.m/kg, plantarflexion positive (-ankle.moment / body mass), \
         against the file's {} (X, N.mm/kg / 1000), over [foot strike, foot off]:\n",
        result
            .lab_moments
            .iter()
            .map(|l| format!("{} (model: {})", l.label, l.model))
            .collect::<Vec<_>>()
            .join(" and ")
    );
    let others: Vec<&str> = result
        .lab_moments
        .iter()
        .flat_map(|l| l.others.iter().map(String::as_str))
        .collect();
    if !others.is_empty() {
        let _ = writeln!(
            text,
            "  (the file also has {}, not compared: choose with --lab-moment LABEL or MODEL)",
            others.join(", ")
        );
    }
    text
}

/// A stance's lines of the summary: skipped and why, or its peak, comparison and curves.
fn stance_text(result: &LabRunResult, s: &StanceResult) -> String {
    let name = s.stance.name();
    let mut text = match (&s.stance.skipped, s.peak, s.comparison) {
        (Some(why), _, _) => format!("  {name}: skipped, {why}\n"),
        (None, _, Some(c)) => format!(
            "  {name} (plate {}): peak {:.3} at {:.3} s, lab {:.3} at {:.3} s \
             (Δ {:+.3} N.m/kg, {:+.3} s); RMS {:.3} N.m/kg, r {:.4} ({} frames)\n",
            plates(&s.stance),
            c.peak,
            c.peak_time,
            c.lab_peak,
            c.lab_peak_time,
            c.peak - c.lab_peak,
            c.peak_time - c.lab_peak_time,
            c.rms,
            c.r,
            c.frames
        ),
        (None, Some((peak, at)), None) => format!(
            "  {name} (plate {}): peak {peak:.3} at {at:.3} s\n",
            plates(&s.stance)
        ),
        (None, None, None) => format!("  {name}: no result\n"),
    };
    if let Some(k) = &s.curves {
        let _ = writeln!(
            text,
            "    moment peak at {:.0} % stance; tendon force peak {:.0} N ({:.2} BW) at \
             {:.0} %; strain peak {:.2} % at {:.0} %{}",
            k.moment_peak.percent,
            k.force_peak.value,
            k.force_peak.value / (result.body_mass.0 * G),
            k.force_peak.percent,
            k.strain_peak.value,
            k.strain_peak.percent,
            strain_note(result, s.stance.side, k.strain_peak.value)
        );
    }
    text
}

/// What using the lateral malleolus as the ankle costs, measured on walk.c3d (its LAJC/RAJC
/// against LANK/RANK, `c3d_run.rs`): the stance peak higher by this much, N·m/kg (left, right).
pub const MALLEOLUS_PEAK_COST: (f64, f64) = (0.032, 0.099);

/// A sentence per foot whose ankle is the malleolus marker, not a joint centre.
fn malleolus_caveats(trial: &LabTrial) -> Vec<String> {
    let (left, right) = MALLEOLUS_PEAK_COST;
    trial
        .feet
        .iter()
        .filter_map(|f| {
            let why = f.malleolus.as_ref()?;
            Some(format!(
                "the {} ankle is the malleolus marker {}, not the ankle joint centre ({why}): \
                 the moment arm about the ankle shifts, and the stance peak reads high (on \
                 walk.c3d, +{left:.2} and +{right:.2} N.m/kg against its joint centres; other \
                 labs report up to +0.27)",
                f.side, f.ankle
            ))
        })
        .collect()
}

/// After a stance's strain peak (%): where it stands against the 6–10 % band, as a
/// reference when the foot's tendon is a default or a preset, not the subject's.
fn strain_note(result: &LabRunResult, side: Side, strain: f64) -> String {
    let tendon = result
        .run(side)
        .and_then(|run| run.summary.tendon_default.as_deref());
    match (tendon, strain >= 6.0) {
        (_, false) => String::new(),
        (Some(_), true) => " (6-10 % is where tendons start to fail, a reference: this is \
                            the FMU's default tendon, not the subject's)"
            .to_owned(),
        (None, true) => " (in or above the 6-10 % risk band)".to_owned(),
    }
}

fn plates(stance: &Stance) -> String {
    stance
        .plates
        .iter()
        .map(|p| p.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A measured right stance from 1 s to 2 s with its curves (the values do not matter).
    fn measured() -> StanceResult {
        let peak = Peak {
            value: 1.0,
            time: 1.5,
            percent: 50.0,
        };
        StanceResult {
            stance: Stance {
                side: Side::Right,
                strike_s: 1.0,
                strike_before_recording: false,
                off_s: Some(2.0),
                plates: vec![4],
                skipped: None,
            },
            peak: Some((1.0, 1.5)),
            comparison: None,
            lab: None,
            curves: Some(StanceCurves {
                moment: vec![1.0; POINTS],
                force: vec![1.0; POINTS],
                force_bw: vec![1.0; POINTS],
                strain: vec![1.0; POINTS],
                lab_moment: None,
                moment_peak: peak,
                force_peak: peak,
                strain_peak: peak,
            }),
            refused: false,
        }
    }

    /// Issue 21: a NaN inside a stance passed the guard (the peaks and the bounds skip NaN):
    /// it is refused naming the foot, the stance number, the time and the output; a NaN
    /// outside the stance, and finite outputs, leave it measured.
    #[test]
    fn a_nan_output_inside_a_stance_refuses_it_by_name() {
        let time = [0.5, 1.0, 1.25, 1.5, 2.0, 2.5];
        let moment = [0.0, 1.0, 1.0, 1.0, 1.0, f64::NAN];
        let strain = [0.0, 0.01, f64::NAN, 0.01, 0.01, 0.0];
        let finite = [0.0, 1.0, 1.0, 1.0, 1.0, 0.0];
        let outputs = [
            ("ankle.moment", &moment[..]),
            ("tendon.strain", &strain[..]),
        ];
        // what the bounds alone made of it: a result
        assert_eq!(refuse_beyond_bounds(measured()), measured());
        let refused = refuse_not_finite(measured(), &time, &outputs, 2);
        assert!(refused.refused && refused.peak.is_none() && refused.curves.is_none());
        assert_eq!(
            refused.stance.skipped.as_deref(),
            Some(
                "the FMU's tendon.strain is NaN at t = 1.25 s (the right foot's stance 2): an \
                 output that is not a number is not a result"
            )
        );
        let outside = [
            ("ankle.moment", &moment[..]),
            ("tendon.strain", &finite[..]),
        ];
        assert_eq!(
            refuse_not_finite(measured(), &time, &outside, 2),
            measured()
        );
    }
}
