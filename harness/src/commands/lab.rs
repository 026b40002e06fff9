//! The options of a gait-lab trial, shared by `harness run --input trial.c3d`, every trial
//! of `harness batch` and `harness markers --input trial.c3d`, and the run of one trial
//! (`harness::run::lab`).

use super::code;
use clap::Args;
use harness::kinematics::lab::LabOptions;
use harness::kinematics::{Filter, MarkerOptions, DEFAULT_MAX_GAP_S};
use harness::run::lab::{run_c3d, summary_text, LabRunConfig, LabRunResult};
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of a gait-lab trial, `harness run --input trial.c3d` and every trial of
/// `harness batch` alike (mass, times and gaps serve `run`'s recordings too).
#[derive(Args, Default, Clone)]
pub struct LabArgs {
    /// With a .c3d input (and in a batch): a TOML marker profile ([left]/[right] heel, ankle,
    /// toe, ankle_centre) [default: the built-in profile the file's markers fit: Plug-in Gait
    /// / CGM, csu-hmc, OpenSim's examples]
    #[arg(long, value_name = "FILE")]
    pub marker_profile: Option<PathBuf>,
    /// With a .c3d input (and in a batch): the lab's ankle moment to compare with, a point
    /// label (`LAnkleMoment_cgm2.4`; the other side's is the same with R/L) or a model suffix
    /// (`cgm2.4`) [default: the unsuffixed LAnkleMoment/RAnkleMoment, else the first; the
    /// summary names the others]
    #[arg(long, value_name = "LABEL|MODEL")]
    pub lab_moment: Option<String>,
    /// With a .c3d input (and in a batch) holding several subjects (SUBJECTS:LABEL_PREFIXES):
    /// the one to run, by name or prefix
    #[arg(long, value_name = "NAME")]
    pub subject: Option<String>,
    /// Body mass for N.m/kg and body weights [default: a .c3d's own mass parameter; with
    /// other recordings the FMU's body.mass]
    #[arg(long, value_name = "KG")]
    pub body_mass: Option<f64>,
    /// Start at T s, with --input: at the first input's first sample at or after T (with
    /// --step, at T), to crop a run to what every recording covers (a .c3d, and each trial
    /// of a batch: its frames from T).
    #[arg(long, value_name = "T")]
    pub start_time: Option<f64>,
    /// Run until T s: without --input, from the FMU's start time with no inputs set
    /// (any FMU, as fmpy's simulate_fmu does) [default: the FMU's DefaultExperiment
    /// stopTime]; with --input, end there instead of at its last sample (a .c3d, and each
    /// trial of a batch: its frames from --start-time to --stop-time; stances outside are
    /// skipped, said so).
    #[arg(long, value_name = "T")]
    pub stop_time: Option<f64>,
    /// Fill the gaps (empty cells, NaN) of every input whose valid neighbours are at most
    /// MAX s apart, with a cubic through two valid samples on each side; the summary lists
    /// them. Without it a missing input sample is an error. With a .c3d input (and in a
    /// batch): the longest marker gap filled [default: 0.1 s]; a longer one only matters in
    /// a measured stance (the foot runs over the frames around its stances, and the summary
    /// says so).
    #[arg(long, value_name = "MAX")]
    pub fill_gaps: Option<f64>,
    /// With a .c3d input (and in a batch): low-pass the force plates' force and moment at
    /// this cutoff, Hz (zero-lag Butterworth at the analog rate, before they are taken at the
    /// frames; pyCGM2 uses 25 Hz) [default: as recorded]
    #[arg(long, value_name = "HZ")]
    pub plate_cutoff: Option<f64>,
}

/// The C3D run `lab` describes of `input` through `fmu` (no settings, writing nothing):
/// `harness run --input trial.c3d`'s and every trial of `harness batch`'s.
pub fn config(lab: LabArgs, fmu: PathBuf, input: PathBuf) -> Result<LabRunConfig, String> {
    if let Some(v) = lab.fill_gaps.filter(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(format!(
            "--fill-gaps {v}: the longest gap filled is a number of s, 0 or more"
        ));
    }
    Ok(LabRunConfig {
        profile: lab.marker_profile,
        lab_moment: lab.lab_moment,
        subject: lab.subject,
        body_mass: lab.body_mass.map(|m| (m, "--body-mass".to_owned())),
        options: LabOptions {
            plate_filter: plate_filter(lab.plate_cutoff),
            start_s: lab.start_time,
            stop_s: lab.stop_time,
            markers: MarkerOptions {
                max_gap_s: lab.fill_gaps.unwrap_or(DEFAULT_MAX_GAP_S),
                ..Default::default()
            },
            ..Default::default()
        },
        ..LabRunConfig::new(fmu, input)
    })
}

/// `--plate-cutoff`: a zero-lag Butterworth at that cutoff, or the plates as recorded.
fn plate_filter(cutoff: Option<f64>) -> Filter {
    cutoff.map_or(Filter::None, |cutoff_hz| Filter::Butterworth { cutoff_hz })
}

/// Runs a C3D trial and prints its summary.
pub fn run(config: &LabRunConfig, strict: bool) -> Result<ExitCode, String> {
    let result = run_c3d(config).map_err(|e| e.to_string())?;
    print!("{}", summary_text(&result));
    println!();
    super::print_files(&result.files, config.plots);
    for note in &result.trial.notes {
        eprintln!("harness: {note}");
    }
    for (side, _, run) in &result.runs {
        for kind in &run.trajectory.messages.kinds {
            eprintln!("harness: {side} foot: {kind}");
        }
        if let Some(stopped) = &run.trajectory.stopped {
            eprintln!(
                "harness: {side} foot: {stopped}; the results end at t = {} s",
                stopped.time
            );
            if !stopped.terminated {
                return Ok(ExitCode::from(code::DISCARDED));
            }
        }
    }
    let messages = fmu_messages(&result);
    if strict && messages > 0 {
        eprintln!("harness: --strict: the FMU sent {messages} warning/error message(s)");
        return Ok(ExitCode::from(code::STRICT));
    }
    Ok(ExitCode::SUCCESS)
}

/// The warning and error messages the FMU sent over both feet of a trial (what `--strict`
/// counts).
pub fn fmu_messages(result: &LabRunResult) -> u64 {
    result
        .runs
        .iter()
        .map(|(_, _, run)| run.trajectory.messages.total())
        .sum()
}
