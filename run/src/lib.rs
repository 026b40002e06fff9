//! `harness run`: recorded data through an FMU, summarised and compared with a
//! reference.
//!
//! [`run`] reads the recordings and assigns them to the FMU's inputs ([`Inputs`]), puts
//! them on one time base, applies the `--set` parameters, steps the FMU through every
//! sample with first-order input derivatives ([`simulate`]), and then summarises the
//! peaks ([`Summary`]), compares an output with a reference column ([`Comparison`]) and,
//! when [`RunConfig::out`] is set, writes the results ([`report`]). [`default_trial`] is
//! the run `harness run` does with no arguments; [`lab`] is `harness run --input trial.c3d`
//! (both feet of a gait lab's C3D trial, each stance against the lab's own ankle moment).
//!
//! Any FMI 2.0 Co-Simulation FMU runs: without recordings it runs from its start time
//! to [`RunConfig::stop_time`] (else its DefaultExperiment stopTime) on fmpy's grid
//! ([`fmpy_grid`]). What the FMU logs as warnings and errors comes back in
//! [`Trajectory::messages`]; a step it discards ends the run early
//! ([`Trajectory::stopped`]). A run that would hold more than
//! [`RunConfig::max_memory`] is refused before anything is allocated.
//!
//! ```no_run
//! use harness_run::{run, RunConfig, Setting};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut config = harness_run::default_trial::config()?;
//! config.settings.push(Setting::parse("anthropometry=winter")?);
//! let result = run(&config)?;
//! println!("{}", result.summary);
//! # Ok(()) }
//! ```

pub mod batch;
pub mod compare;
pub mod default_trial;
mod error;
mod inputs;
pub mod lab;
pub mod markers;
pub mod masses;
mod model_exchange;
pub mod report;
mod simulate;
pub mod summary;

// The crates under the names the run had in the harness (`crate::recordings`, …).
use fmi_importer as importer;
use gait_data::{c3d, kinematics, recordings, signal, stance};
use harness_base::{input_file, names};
use harness_report::{output, plot, progress};

pub use crate::names::close_names;
pub use error::{Origin, RunError};
// The FMU-stepping support of the importer, at the paths `harness::run::…` it had.
pub use crate::importer::{
    enumeration_items, fmpy_grid, message_kind, FmuMessage, FmuMessages, Memory, ResolvedSetting,
    Setting, Value, MAX_MEMORY_BYTES, MAX_MESSAGE_KINDS,
};
pub use inputs::{memory_needed, InputKind, InputSignal, Inputs};
pub use model_exchange::{simulate_model_exchange, Interface};
pub use simulate::{simulate, EventRow, Signal, Stopped, Trajectory, PROGRESS_MIN_STEPS};

use crate::compare::{compare, Comparison, Exceedance, Tolerance};
use crate::importer::Fmu;
use crate::recordings::{Recording, RecordingError};
use crate::summary::{Summary, STANDARD_GRAVITY};
pub use harness_report::plot::Plots;
use std::path::PathBuf;

/// The output compared with the reference unless told otherwise.
pub const DEFAULT_COMPARE: &str = "ankle.moment";

/// Everything a run needs; `harness run`'s options, one field each.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// The FMU: a `.fmu` file or an unzipped directory (`--fmu`).
    pub fmu: PathBuf,
    /// Recordings (`--input`); the first one's times are the time base.
    pub inputs: Vec<PathBuf>,
    /// Recordings already in memory (a C3D trial's tables derived from markers and
    /// plates), taken before the files of `inputs`; each one's `source` names it in the
    /// summary and in errors.
    pub recordings: Vec<Recording>,
    /// Column → FMU input assignments (`--mapping`); without one, columns named like
    /// FMU inputs feed them.
    pub mapping: Option<PathBuf>,
    /// Parameters and start values, applied in order before initialization
    /// (`--start-values` file, then `--set`).
    pub settings: Vec<Setting>,
    /// Reference column (`--reference`), from the inputs or [`RunConfig::reference_file`].
    pub reference: Option<String>,
    /// A recording holding the reference column (`--reference-file`).
    pub reference_file: Option<PathBuf>,
    /// The output compared with the reference (`--compare`); `None`: [`DEFAULT_COMPARE`]
    /// ([`RunConfig::compared`]).
    pub compare: Option<String>,
    /// Limits on the comparison (`--tolerance-rms`, `--tolerance-max`).
    pub tolerance: Tolerance,
    /// Body mass for N·m/kg and body weights (`--body-mass`); else the FMU's `body.mass`.
    pub body_mass: Option<f64>,
    /// Folder for results, summary, comparison and plots (`--out`); nothing is written
    /// when `None`.
    pub out: Option<PathBuf>,
    /// Uniform communication step, s (`--step`); else the first recording's times
    /// (without recordings: the FMU's DefaultExperiment stepSize).
    pub step: Option<f64>,
    /// Start of the run, s (`--start-time`), with recordings: the run begins at the first
    /// one's first sample at or after it (with `--step`, at it), so that a run can be
    /// cropped to what every recording covers.
    pub start_time: Option<f64>,
    /// End of the run, s (`--stop-time`): without recordings, the run goes from the
    /// FMU's start time to here (default: its DefaultExperiment stopTime); with them,
    /// it ends here instead of at the first one's last sample.
    pub stop_time: Option<f64>,
    /// Fill the runs of missing samples (empty cells, NaN) of every input whose valid
    /// neighbours are at most this many seconds apart (`--fill-gaps MAX`), with
    /// [`crate::signal::fill_gaps`]'s cubic bridge; without it a missing sample is an
    /// error. What was filled is in [`Inputs::filled_gaps`](inputs::Inputs::filled_gaps).
    pub fill_gaps: Option<f64>,
    /// The FMU interface to step (`--interface`); `None`: Co-Simulation when the FMU
    /// has it, else Model Exchange.
    pub interface: Option<Interface>,
    /// Model Exchange: CVODE's relative tolerance (`--relative-tolerance`; default 1e-5).
    pub relative_tolerance: Option<f64>,
    /// Model Exchange: one absolute tolerance for every state (`--absolute-tolerance`;
    /// default: the relative tolerance × each state's nominal).
    pub absolute_tolerance: Option<f64>,
    /// Model Exchange: the solver's largest step, s (`--max-step`; default: a fiftieth
    /// of the run).
    pub max_step: Option<f64>,
    /// The most bytes the run may hold ([`MAX_MEMORY_BYTES`] unless told otherwise).
    pub max_memory: u64,
    /// Show a progress bar on stderr for long runs.
    pub progress: bool,
    /// The plots drawn with the other files (`--plots`: SVG by default; `harness batch`
    /// draws none unless asked).
    pub plots: Plots,
    /// Stretches of time shaded on the plots over time (a C3D run's stances of the foot).
    pub stances: Vec<StanceSpan>,
    /// Plots of one foot of a gait trial, in its report's convention; else the FMU's.
    pub foot: Option<FootPlots>,
}

/// A gait trial's foot, whose plots over time follow its report: the ankle moment in
/// N·m/kg of [`RunConfig::body_mass`], plantarflexion positive (−`ankle.moment` / mass),
/// every line in the side's colour, and nothing drawn where a stance's load is unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct FootPlots {
    /// The foot, for titles: `left`, `right`.
    pub name: String,
    /// Its colour, of [`crate::plot::palette`].
    pub colour: usize,
}

/// A stance shaded on the plots over time.
#[derive(Debug, Clone, PartialEq)]
pub struct StanceSpan {
    /// Foot strike, s.
    pub start: f64,
    /// Foot off, s (infinite when after the recording).
    pub end: f64,
    /// Its load was measured (not a plate shared by both feet).
    pub measured: bool,
    /// Why its outputs are not a result, when the output guard of a C3D run refused them
    /// (it is then not measured either).
    pub refused: Option<String>,
}

impl RunConfig {
    /// The output compared with the reference: `--compare`'s, else [`DEFAULT_COMPARE`].
    pub fn compared(&self) -> &str {
        self.compare.as_deref().unwrap_or(DEFAULT_COMPARE)
    }

    /// A run of `fmu` with no inputs yet, comparing [`DEFAULT_COMPARE`], writing nothing.
    pub fn new(fmu: PathBuf) -> RunConfig {
        RunConfig {
            fmu,
            inputs: Vec::new(),
            recordings: Vec::new(),
            mapping: None,
            settings: Vec::new(),
            reference: None,
            reference_file: None,
            compare: None,
            tolerance: Tolerance::default(),
            body_mass: None,
            out: None,
            step: None,
            start_time: None,
            stop_time: None,
            fill_gaps: None,
            interface: None,
            relative_tolerance: None,
            absolute_tolerance: None,
            max_step: None,
            max_memory: MAX_MEMORY_BYTES,
            progress: false,
            plots: Plots::Svg,
            stances: Vec::new(),
            foot: None,
        }
    }

    /// `target/fmu/Achilles.fmu` of this workspace (what `cargo run -p fmu` writes).
    pub fn default_fmu() -> PathBuf {
        default_trial::workspace_root().join("target/fmu/Achilles.fmu")
    }

    /// The FMU the benchmarks measure: `$ACHILLES_FMU` when set, else the one
    /// `cargo run -p fmu` wrote into `$CARGO_TARGET_DIR/fmu/` when it exists, else
    /// [`RunConfig::default_fmu`].
    pub fn measured_fmu() -> PathBuf {
        if let Some(path) = std::env::var_os("ACHILLES_FMU") {
            return path.into();
        }
        if let Some(target) = std::env::var_os("CARGO_TARGET_DIR") {
            let path = PathBuf::from(target).join("fmu/Achilles.fmu");
            if path.exists() {
                return path;
            }
        }
        Self::default_fmu()
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The inputs on the time base.
    pub inputs: Inputs,
    /// The FMU's outputs and parameters.
    pub trajectory: Trajectory,
    /// The reference signal on the time base, when one was asked for.
    pub reference: Option<Reference>,
    /// Peaks of moment, tendon force and strain.
    pub summary: Summary,
    /// The output against the reference.
    pub comparison: Option<Comparison>,
    /// Tolerances the comparison exceeds (empty when within, or none given).
    pub exceeded: Vec<Exceedance>,
    /// Files written, in order.
    pub files: Vec<PathBuf>,
}

/// A reference signal on the run's time base.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// The column name.
    pub name: String,
    /// Where it is from (file and column).
    pub source: String,
    /// Its values at the communication points.
    pub values: Vec<f64>,
}

impl RunResult {
    /// The communication points, s.
    pub fn time(&self) -> &[f64] {
        &self.trajectory.time
    }

    /// The values of output `name`.
    pub fn output(&self, name: &str) -> Option<&[f64]> {
        self.trajectory.output(name).map(|s| s.values.as_slice())
    }
}

/// Opens the FMU of a run (`.fmu` file or unzipped directory).
pub fn open(path: &std::path::Path) -> Result<Fmu, RunError> {
    Fmu::open(path).map_err(|error| RunError::Fmu {
        path: path.to_path_buf(),
        error,
    })
}

/// Does the run `config` describes; see the module documentation.
pub fn run(config: &RunConfig) -> Result<RunResult, RunError> {
    check_config(config)?;
    let fmu = open(&config.fmu)?;
    run_fmu(&fmu, config)
}

/// Where the run's tendon comes from when it is not one given for the subject: a preset
/// (`preset` set to other than `custom`) or, with neither `tendon.k1` nor
/// `tendon.restLength` set, the FMU's default; with the values the FMU used. `None` for a
/// tendon set by the user or an FMU without these parameters.
fn tendon_default(settings: &[Setting], trajectory: &Trajectory) -> Option<String> {
    let k1 = trajectory.parameter(achilles_model::names::TENDON_K1)?;
    let rest = trajectory.parameter(achilles_model::names::TENDON_REST_LENGTH)?;
    let alpha = trajectory
        .parameter(achilles_model::names::TENDON_ALPHA)
        .unwrap_or(1.0);
    let values = format!(
        "tendon.k1 = {} N/mm, tendon.restLength = {} mm, tendon.alpha = {alpha}",
        k1 * 1e-3,
        (rest * 1e7).round() / 1e4
    );
    let last = |name: &str| settings.iter().rev().find(|s| s.name == name);
    match last(achilles_model::names::PRESET) {
        Some(p) if p.value != "custom" => {
            Some(format!("the {} preset's tendon ({values})", p.value))
        }
        _ if last(achilles_model::names::TENDON_K1).is_some()
            || last(achilles_model::names::TENDON_REST_LENGTH).is_some() =>
        {
            None
        }
        _ => Some(format!("the FMU's default tendon ({values})")),
    }
}

/// The checks of `config` that need no FMU.
fn check_config(config: &RunConfig) -> Result<(), RunError> {
    if let Some(mass) = config.body_mass {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(RunError::Config(format!(
                "--body-mass {mass}: the body mass must be a positive number of kg"
            )));
        }
    }
    if config.tolerance.is_set() && config.reference.is_none() {
        return Err(RunError::Config(
            "--tolerance-rms/--tolerance-max need a --reference column to compare with".into(),
        ));
    }
    if let (Some(compare), None) = (&config.compare, &config.reference) {
        return Err(RunError::Config(format!(
            "--compare {compare} needs a --reference column to compare it with \
             (nothing would be compared)"
        )));
    }
    if config.reference_file.is_some() && config.reference.is_none() {
        return Err(RunError::Config(
            "--reference-file needs --reference COLUMN: which column of it to use".into(),
        ));
    }
    Ok(())
}

/// [`run`] with the FMU already open (`config.fmu` only names it).
pub fn run_fmu(fmu: &Fmu, config: &RunConfig) -> Result<RunResult, RunError> {
    check_config(config)?;
    let mut inputs = Inputs::load(fmu, config)?;
    let mut reference = match &config.reference {
        Some(name) => Some(reference(config, &inputs, name)?),
        None => None,
    };
    if reference.is_some() {
        check_output(fmu, config.compared())?;
    }
    let trajectory = simulate_interface(fmu, config, &inputs)?;
    // A discarded step: everything ends where the FMU's results do.
    if trajectory.stopped.is_some() {
        let end = &trajectory.time;
        let reached = inputs.time.partition_point(|&t| t < end[end.len() - 1]);
        let extra = end[end.len() - 1];
        if let Some(reference) = &mut reference {
            stop_at(&mut reference.values, &inputs.time, reached, extra, false);
        }
        inputs.stop_at(reached, extra);
    }

    let summary = summarise(config, &trajectory);
    let comparison = match &reference {
        Some(reference) => {
            let output = trajectory.output(config.compared()).ok_or_else(|| {
                RunError::Config(format!("the FMU has no output '{}'", config.compared()))
            })?;
            Some(compare(
                config.compared(),
                &reference.name,
                output.unit.as_deref(),
                &trajectory.time,
                &output.values,
                &reference.values,
            )?)
        }
        None => None,
    };
    let exceeded = comparison
        .as_ref()
        .map(|c| c.check(&config.tolerance))
        .unwrap_or_default();
    let mut result = RunResult {
        inputs,
        trajectory,
        reference,
        summary,
        comparison,
        exceeded,
        files: Vec::new(),
    };
    if let Some(out) = &config.out {
        result.files = report::write(out, config, &result)?;
    }
    Ok(result)
}

/// The trajectory of the interface [`Interface::choose`] picks; the solver options are
/// refused for Co-Simulation, whose FMU integrates itself.
fn simulate_interface(
    fmu: &Fmu,
    config: &RunConfig,
    inputs: &Inputs,
) -> Result<Trajectory, RunError> {
    let continuous = inputs
        .signals
        .iter()
        .any(|s| s.kind == InputKind::Continuous);
    let (interface, why) = Interface::choose(config.interface, fmu, continuous)?;
    let options = [
        ("--relative-tolerance", config.relative_tolerance),
        ("--absolute-tolerance", config.absolute_tolerance),
        ("--max-step", config.max_step),
    ];
    match interface {
        Interface::CoSimulation => {
            if let Some((option, _)) = options.iter().find(|(_, v)| v.is_some()) {
                return Err(RunError::Config(format!(
                    "{option} is for Model Exchange (--interface model-exchange); this run \
                     steps the FMU's Co-Simulation interface ({why})"
                )));
            }
            let mut trajectory = simulate(fmu, inputs, &config.settings, config.progress)?;
            trajectory.interface = format!("Co-Simulation ({why}): the FMU's own solver");
            if let Some(reason) = model_exchange::held_inputs(fmu).filter(|_| continuous) {
                // other numbers than a run that interpolates: say so where they are shown
                trajectory.interface.push_str(&format!(
                    "; each continuous input held over the step ({reason}; --interface \
                     model-exchange follows them between the points)"
                ));
            }
            Ok(trajectory)
        }
        Interface::ModelExchange => {
            let tolerances = crate::importer::model_exchange::from_options(
                config.relative_tolerance,
                config.absolute_tolerance,
                config.max_step,
            )
            .map_err(RunError::Config)?;
            simulate_model_exchange(fmu, inputs, &config.settings, &tolerances, &why)
        }
    }
}

/// The run's peaks, per kg of the body mass given (else the FMU's `body.mass`), with the
/// defaults they rest on named; the stances whose load is unknown left out, for their
/// outputs are not results.
pub(crate) fn summarise(config: &RunConfig, trajectory: &Trajectory) -> Summary {
    let body_mass = config
        .body_mass
        .or_else(|| trajectory.parameter("body.mass"));
    let gravity = trajectory
        .parameter("gravity")
        .filter(|g| g.is_finite() && *g > 0.0)
        .unwrap_or(STANDARD_GRAVITY);
    let known: Vec<(&str, Vec<f64>)> = match config.stances.iter().any(|s| !s.measured) {
        true => trajectory
            .outputs
            .iter()
            .map(|s| {
                let values = report::blank_unknown(&trajectory.time, &s.values, &config.stances);
                (s.name.as_str(), values)
            })
            .collect(),
        false => Vec::new(),
    };
    let output = |name: &str| match known.iter().find(|k| k.0 == name) {
        Some(k) => Some(k.1.as_slice()),
        None => trajectory.output(name).map(|s| s.values.as_slice()),
    };
    let mut summary = Summary::new(&trajectory.time, output, body_mass, gravity);
    let set = |name: &str| config.settings.iter().any(|s| s.name == name);
    summary.body_mass_default = config.body_mass.is_none() && !set("body.mass");
    summary.tendon_default = tendon_default(&config.settings, trajectory);
    summary
}

/// `values` on `time` cut to the points before `end` (the first `reached`) and a last
/// value at `end`, interpolated linearly (`held`: the value before).
pub(crate) fn stop_at(values: &mut Vec<f64>, time: &[f64], reached: usize, end: f64, held: bool) {
    let at_end = match (time.get(reached), values.get(reached)) {
        (Some(&t), Some(&v)) if t == end => v,
        (Some(_), Some(_)) if held && reached > 0 => values[reached - 1],
        (Some(&t1), Some(&v1)) if reached > 0 => {
            let (t0, v0) = (time[reached - 1], values[reached - 1]);
            v0 + (v1 - v0) * (end - t0) / (t1 - t0)
        }
        _ => values.last().copied().unwrap_or(f64::NAN),
    };
    values.truncate(reached);
    values.push(at_end);
}

/// An error unless `name` is an output of `fmu` (checked before stepping).
fn check_output(fmu: &Fmu, name: &str) -> Result<(), RunError> {
    use model_description::Causality;
    let outputs = fmu
        .description()
        .variables()
        .iter()
        .filter(|v| v.causality == Some(Causality::Output));
    if let Some(output) = outputs.clone().find(|v| v.name == name) {
        if let model_description::VariableKind::String(_) = output.kind {
            // a String (or 3.0 Binary) output is not recorded: refused before stepping
            return Err(RunError::Config(format!(
                "--compare {name}: FMU output '{name}' is a {} output, which the harness does \
                 not record (it records numbers and Booleans only): --compare needs one of those",
                output.type_name()
            )));
        }
        return Ok(());
    }
    let close = close_names(name, outputs.map(|v| v.name.as_str()));
    let mut message = format!("--compare {name}: the FMU has no output '{name}'");
    if !close.is_empty() {
        message += &format!("; close names: {}", close.join(", "));
    }
    Err(RunError::Config(message))
}

/// The reference column on the run's time base: from `--reference-file`, else from the
/// inputs.
fn reference(config: &RunConfig, inputs: &Inputs, name: &str) -> Result<Reference, RunError> {
    if let Some(path) = &config.reference_file {
        let recording = Recording::read(path)?;
        let Some(values) = recording.column(name) else {
            return Err(missing_column(path, name, recording.names()));
        };
        let only = Recording {
            columns: vec![crate::recordings::Column {
                name: name.to_owned(),
                values: values.to_vec(),
            }],
            ..recording.clone()
        };
        let (t0, t1) = (inputs.time[0], inputs.time[inputs.time.len() - 1]);
        let first = config.recordings.first().map(|r| r.source.as_path());
        let span = match first.or(config.inputs.first().map(PathBuf::as_path)) {
            Some(first) => format!("the span of the first input, {}", first.display()),
            None => format!("the run of {} without inputs", config.fmu.display()),
        };
        inputs::check_covers(&only, t0, t1, &span)?;
        let resampled = only.resample(&inputs.time)?;
        return Ok(Reference {
            name: name.to_owned(),
            source: format!("{} column {name}", path.display()),
            values: resampled.columns[0].values.clone(),
        });
    }
    match inputs.column(name) {
        Some((source, values)) => Ok(Reference {
            name: name.to_owned(),
            source,
            values: values.to_vec(),
        }),
        None => {
            let files: Vec<String> = config
                .inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            let close = close_names(name, inputs.column_names());
            let mut message = format!(
                "--reference {name}: no such column in {} (use --reference-file for another \
                 file)",
                files.join(", ")
            );
            if !close.is_empty() {
                message += &format!("; close names: {}", close.join(", "));
            }
            Err(RunError::Config(message))
        }
    }
}

fn missing_column<'a>(
    path: &std::path::Path,
    name: &str,
    names: impl Iterator<Item = &'a str>,
) -> RunError {
    let close = close_names(name, names);
    let mut message = "no such column (for --reference)".to_owned();
    if !close.is_empty() {
        message += &format!("; close names: {}", close.join(", "));
    }
    RunError::Recording(RecordingError::new(path, message).in_column(name))
}
