//! The run's inputs: recordings read, put on one time base and assigned to FMU inputs,
//! by column name or through a mapping file.

use super::error::{Origin, RunError};
use super::{Interface, RunConfig};
use crate::importer::{fmpy_grid, grid_points, isclose, try_vec, variable_steps, Fmu, Memory};
use crate::names::{close_names, resembles};
use crate::recordings::{Jump, Mapping, MappingEntry, Recording, RecordingError};
use harness_base::limits::over_max_memory;
use model_description::{element_names, Causality, Fmi3Type, ModelDescription, VariableKind};
use std::borrow::Cow;
use std::path::Path;
use std::sync::OnceLock;

/// The largest integer magnitude a recording's or results.csv's doubles hold exactly,
/// with every integer below it: 2^53 − 1 (2^53 + 1 reads as 2^53).
pub(crate) const EXACT_INTEGER: i64 = (1 << 53) - 1;

/// Recordings on the run's time base and the FMU inputs they feed.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// The communication points, s: the first recording's times, or a uniform grid
    /// over its span (`--step`). Strictly increasing, at least two.
    pub time: Vec<f64>,
    /// One signal per FMU input, in mapping order (or recording column order).
    pub signals: Vec<InputSignal>,
    /// Every recording, resampled onto `time` (column names as in the files).
    pub recordings: Vec<Recording>,
    /// The gaps `--fill-gaps` filled, as `source: N samples missing from t0 s to t1 s`.
    pub filled_gaps: Vec<String>,
    /// The jumps of the recordings within the run (two rows at one time), one line each:
    /// `FILE lines a and b: t = T s` and whether it is a communication point.
    pub jumps: Vec<String>,
    /// The columns that feed no input (nor are the `--reference`), one line per
    /// recording: `FILE: a, b, …` (named by the private `unfed_columns`).
    pub not_fed: Vec<String>,
    /// The signals as the stepping loop reads them, built on first use.
    feed: OnceLock<Feed>,
}

/// The inputs laid out for stepping: for each step k, the values u(t_k) of every
/// signal and their slopes (u(t_{k+1}⁻) − u(t_k)) / h_k, each row contiguous, so that
/// a step hands the FMU one pointer per call and computes nothing. Built once per
/// [`Inputs`] and shared by every simulation of it (a parameter sweep runs many).
#[derive(Debug, Clone, PartialEq)]
pub struct Feed {
    width: usize,
    values: Vec<f64>,
    slopes: Vec<f64>,
    /// The points where a signal jumps, increasing.
    jumps: Vec<usize>,
}

impl Feed {
    /// The continuous signals of `signals` (the held ones are set apart).
    fn new(time: &[f64], signals: &[InputSignal]) -> Feed {
        let signals: Vec<&InputSignal> = signals
            .iter()
            .filter(|s| s.kind == InputKind::Continuous)
            .collect();
        let (n, width) = (time.len(), signals.len());
        let mut values = Vec::with_capacity(n * width);
        let mut slopes = Vec::with_capacity(n.saturating_sub(1) * width);
        let mut jumps: Vec<usize> = signals
            .iter()
            .flat_map(|s| s.jumps.iter().map(|&(k, _)| k))
            .collect();
        jumps.sort_unstable();
        jumps.dedup();
        for k in 0..n {
            values.extend(signals.iter().map(|s| s.values[k]));
            if k + 1 < n {
                let h = time[k + 1] - time[k];
                slopes.extend(signals.iter().map(|s| (s.before(k + 1) - s.values[k]) / h));
            }
        }
        Feed {
            width,
            values,
            slopes,
            jumps,
        }
    }

    /// Whether a signal jumps at point `k` (then u(t_k) is its value from t_k on).
    pub fn jumps_at(&self, k: usize) -> bool {
        self.jumps.binary_search(&k).is_ok()
    }

    /// u(t_k), one value per signal.
    pub fn values(&self, k: usize) -> &[f64] {
        &self.values[k * self.width..(k + 1) * self.width]
    }

    /// The slopes over step k (from t_k to t_{k+1}, towards the values just before a
    /// jump there), one per signal.
    pub fn slopes(&self, k: usize) -> &[f64] {
        &self.slopes[k * self.width..(k + 1) * self.width]
    }
}

/// How an FMU input is fed (as fmpy's `Input` does).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A continuous Real: linear between the communication points, its slope set
    /// with each step when the FMU can interpolate inputs.
    Continuous,
    /// A discrete Real: held, the value of the last sample at or before each point.
    DiscreteReal,
    /// An Integer or Enumeration: held; whole numbers its type holds, within ±(2^53 − 1).
    Integer,
    /// A Boolean: held; 0 is false, any other number true.
    Boolean,
}

impl InputKind {
    fn of(variable: &model_description::ScalarVariable) -> Option<InputKind> {
        match variable.kind {
            VariableKind::Real(_) => Some(
                if variable.variability == Some(model_description::Variability::Discrete) {
                    InputKind::DiscreteReal
                } else {
                    InputKind::Continuous
                },
            ),
            VariableKind::Integer(_) | VariableKind::Enumeration(_) => Some(InputKind::Integer),
            VariableKind::Boolean(_) => Some(InputKind::Boolean),
            VariableKind::String(_) => None,
        }
    }

    /// Held over a step instead of interpolated.
    pub fn is_held(self) -> bool {
        self != InputKind::Continuous
    }
}

/// One FMU input and its values at the communication points.
#[derive(Debug, Clone, PartialEq)]
pub struct InputSignal {
    /// The FMU variable (a Real, Integer, Enumeration or Boolean input).
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// How it is fed.
    pub kind: InputKind,
    /// Its value at each of [`Inputs::time`], in the FMU's unit (mapping scale and
    /// offset applied).
    pub values: Vec<f64>,
    /// Where it comes from, e.g. `trial.tsv column grf_r_fx_N`.
    pub source: String,
    /// The points where it jumps (a continuous input given two rows at one time): each
    /// point's index and the value just before it, increasing; [`InputSignal::values`]
    /// holds the value from the point on. Empty for held inputs.
    pub jumps: Vec<(usize, f64)>,
    /// The conversion of the file's unit to the input's SI unit, if any (e.g. `deg to
    /// rad: inDegrees=yes`).
    pub converted: Option<&'static str>,
}

impl InputSignal {
    /// The value just before point `k`: the value there, unless it jumps there.
    fn before(&self, k: usize) -> f64 {
        match self.jumps.binary_search_by_key(&k, |&(point, _)| point) {
            Ok(j) => self.jumps[j].1,
            Err(_) => self.values[k],
        }
    }
}

impl Inputs {
    /// The run's inputs and time base, as `config` asks:
    ///
    /// - with `--input` files: reads them, puts them on the time base (the first file's
    ///   times, or a uniform grid of `step` s over its span, up to `stop_time` when
    ///   given) and assigns columns to `fmu`'s inputs: as the mapping says or, without
    ///   one, every column named like an FMU Real input. Files that feed no input are an
    ///   error unless they hold the `--reference` column (a run of an FMU without inputs
    ///   compared with a recording);
    /// - without: no inputs, on fmpy's grid from the FMU's start time to `stop_time`
    ///   (see [`fmpy_grid`]), `step` defaulting to the FMU's DefaultExperiment stepSize.
    ///
    /// Refuses, before allocating, a run that would hold more than
    /// [`RunConfig::max_memory`] bytes (see [`memory_needed`]).
    pub fn load(fmu: &Fmu, config: &RunConfig) -> Result<Inputs, RunError> {
        if config.inputs.is_empty() && config.recordings.is_empty() {
            return Inputs::none(fmu, config);
        }
        let mapping = config.mapping.as_deref().map(Mapping::read).transpose()?;
        Inputs::load_mapped(fmu, config, mapping.as_ref())
    }

    /// [`Inputs::load`] with the mapping given already read (`config.mapping` is not
    /// read): `harness fit` takes its target's entry out of the mapping first.
    pub fn load_mapped(
        fmu: &Fmu,
        config: &RunConfig,
        mapping: Option<&Mapping>,
    ) -> Result<Inputs, RunError> {
        let files = config
            .inputs
            .iter()
            .map(|path| Recording::read_with_jumps(path));
        let (raw, jumps): (Vec<Recording>, Vec<Vec<Jump>>) = (config.recordings.iter())
            .map(|r| Ok((r.clone(), Vec::new())))
            .chain(files)
            .collect::<Result<Vec<_>, RecordingError>>()?
            .into_iter()
            .unzip();
        let Some(first) = raw.first() else {
            return Inputs::none(fmu, config);
        };
        let first_file = first.source.clone();
        let fmu_inputs = fmu_inputs(fmu);
        let fed_names = fed_names(&fmu_inputs, &raw, mapping);
        let fed = fed_names.len();
        let continuous = feeds_continuous(&fmu_inputs, &fed_names);
        let columns = raw.iter().map(|r| r.columns.len()).sum();
        let window = (config.start_time, config.stop_time);
        let grid = Grid {
            variable: variable_grid(fmu, config, continuous)?,
            jump_times: jump_times(&raw, &jumps),
        };
        let time = time_base(&grid, &raw[0], config.step, window, |points| {
            check_memory(
                &memory_needed(points, fed, output_count(fmu), columns),
                config,
            )
        })?;
        let jump_lines = jumps_in_run(&raw, &jumps, &time)?;
        let span = window_text(window, &first_file);
        let recordings = on_time_base(&raw, &jumps, &time, &span)?;
        let sources = Sources {
            raw: &raw,
            jumps: &jumps,
            resampled: &recordings,
            time: &time,
        };
        let mut signals = match mapping {
            Some(mapping) => mapped_signals(fmu, &sources, mapping)?,
            None => named_signals(fmu, &sources)?,
        };
        if mapping.is_none() {
            stray_elements(fmu, &raw)?;
        }
        whole_arrays(fmu, &mut signals)?;
        let filled_gaps = match config.fill_gaps {
            Some(max_gap_s) => fill_signal_gaps(&time, &mut signals, max_gap_s)?,
            None => Vec::new(),
        };
        let not_fed = unfed_columns(fmu, &raw, &signals, mapping, config.reference.as_deref())?;
        drop(raw);
        if signals.is_empty() {
            let reference_only = config
                .reference
                .as_deref()
                .is_some_and(|name| recordings.iter().any(|r| r.column(name).is_some()));
            if !reference_only {
                return Err(no_input_fed(fmu, &recordings));
            }
        }
        check_values(fmu, &signals, &time)?;
        Ok(Inputs {
            time,
            signals,
            recordings,
            filled_gaps,
            jumps: jump_lines,
            not_fed,
            feed: OnceLock::new(),
        })
    }

    /// A run without recordings: no inputs set, fmpy's grid to the stop time.
    fn none(fmu: &Fmu, config: &RunConfig) -> Result<Inputs, RunError> {
        let description = fmu.description();
        let experiment = description.default_experiment.as_ref();
        let name = &config.fmu;
        let Some(stop) = config
            .stop_time
            .or_else(|| experiment.and_then(|e| e.stop_time))
        else {
            return Err(RunError::Config(format!(
                "{}: no --input and no --stop-time, and the FMU's modelDescription.xml has no \
                 DefaultExperiment stopTime: give --input FILE (a recording feeding its \
                 inputs) or --stop-time T",
                name.display()
            )));
        };
        let Some(step) = config.step.or_else(|| experiment.and_then(|e| e.step_size)) else {
            return Err(RunError::Config(format!(
                "{}: a run to t = {stop} s without --input needs --step S: the FMU's \
                 modelDescription.xml has no DefaultExperiment stepSize",
                name.display()
            )));
        };
        let start = config
            .start_time
            .or_else(|| experiment.and_then(|e| e.start_time))
            .unwrap_or(0.0);
        check_step(step)?;
        if !(stop.is_finite() && stop > start) {
            return Err(RunError::Config(format!(
                "--stop-time {stop}: the stop time must be a finite number of seconds after \
                 the FMU's start time {start} s"
            )));
        }
        let points = grid_points(start, stop, step);
        check_memory(&memory_needed(points, 0, output_count(fmu), 0), config)?;
        let time = fmpy_grid(
            start,
            stop,
            step,
            variable_grid(fmu, config, false)?,
            points,
        )?;
        Ok(Inputs {
            time,
            signals: Vec::new(),
            recordings: Vec::new(),
            filled_gaps: Vec::new(),
            jumps: Vec::new(),
            not_fed: Vec::new(),
            feed: OnceLock::new(),
        })
    }

    /// Ends the inputs at `end` (a run the FMU stopped early): the first `reached`
    /// points, then `end` with every value interpolated linearly there.
    pub fn stop_at(&mut self, reached: usize, end: f64) {
        let time = std::mem::take(&mut self.time);
        for signal in &mut self.signals {
            let held = signal.kind.is_held();
            super::stop_at(&mut signal.values, &time, reached, end, held);
            signal.jumps.retain(|&(k, _)| k < reached);
        }
        for recording in &mut self.recordings {
            for column in &mut recording.columns {
                super::stop_at(&mut column.values, &time, reached, end, false);
            }
            recording.time = time[..reached].to_vec();
            recording.time.push(end);
        }
        self.time = time;
        self.time.truncate(reached);
        self.time.push(end);
        self.feed = OnceLock::new();
    }

    /// The signals laid out for stepping, built on the first call from `time` and
    /// `signals` as they are then (change those fields before it, not after).
    pub fn feed(&self) -> &Feed {
        self.feed
            .get_or_init(|| Feed::new(&self.time, &self.signals))
    }

    /// The values of column `name` on the time base: a mapped FMU input of that name,
    /// else the first recording column of that name; with the recording it is from.
    pub fn column(&self, name: &str) -> Option<(String, &[f64])> {
        if let Some(signal) = self.signals.iter().find(|s| s.name == name) {
            return Some((signal.source.clone(), &signal.values));
        }
        self.recordings.iter().find_map(|r| {
            r.column(name)
                .map(|values| (format!("{} column {name}", r.source.display()), values))
        })
    }

    /// Every column name of every recording (for "close names").
    pub fn column_names(&self) -> impl Iterator<Item = &str> {
        self.signals
            .iter()
            .map(|s| s.name.as_str())
            .chain(self.recordings.iter().flat_map(|r| r.names()))
    }

    /// The signal feeding FMU input `name`.
    pub fn signal(&self, name: &str) -> Option<&InputSignal> {
        self.signals.iter().find(|s| s.name == name)
    }
}

/// The names of the FMU inputs the recordings feed: the mapping's entries, or the
/// recordings' columns named as an FMU input.
fn fed_names<'a>(
    inputs: &[FmuInput],
    raw: &'a [Recording],
    mapping: Option<&'a Mapping>,
) -> Vec<&'a str> {
    match mapping {
        Some(mapping) => mapping
            .entries
            .iter()
            .map(|e| e.variable.as_str())
            .collect(),
        None => raw
            .iter()
            .flat_map(|r| r.names())
            .filter(|name| inputs.iter().any(|i| i.name == *name))
            .collect(),
    }
}

/// Whether one of `fed` is a continuous FMU input (which the run interpolates).
fn feeds_continuous(inputs: &[FmuInput], fed: &[&str]) -> bool {
    (inputs.iter()).any(|i| i.kind == InputKind::Continuous && fed.contains(&&*i.name))
}

/// What sets the run's span (for an input that does not cover it).
fn window_text(window: (Option<f64>, Option<f64>), first_file: &Path) -> String {
    match window {
        (None, None) => format!("the span of the first input, {}", first_file.display()),
        (Some(start), None) => format!("--start-time {start}"),
        (None, Some(stop)) => format!("--stop-time {stop}"),
        (Some(start), Some(stop)) => format!("--start-time {start} --stop-time {stop}"),
    }
}

/// Every recording on `time` (resampled across its `jumps` unless it is on it already),
/// each checked to cover it (`span` says what sets it).
fn on_time_base(
    raw: &[Recording],
    jumps: &[Vec<Jump>],
    time: &[f64],
    span: &str,
) -> Result<Vec<Recording>, RunError> {
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let mut recordings = Vec::with_capacity(raw.len());
    for (recording, jumps) in raw.iter().zip(jumps) {
        check_covers(recording, t0, t1, span)?;
        if recording.time == time {
            recordings.push(recording.clone());
        } else {
            recordings.push(recording.resample_with_jumps(jumps, time)?);
        }
    }
    Ok(recordings)
}

/// Whether the run's grid may have steps of any length (its last step ended at the stop
/// time off the step, a step split at a jump): Model Exchange, or Co-Simulation of an FMU
/// that can handle a variable communication step. (`config.interface` is checked here
/// against the FMU as the run then chooses it.)
fn variable_grid(fmu: &Fmu, config: &RunConfig, continuous: bool) -> Result<bool, RunError> {
    let (interface, _) = Interface::choose(config.interface, fmu, continuous)?;
    Ok(interface == Interface::ModelExchange || variable_steps(fmu))
}

/// What shapes a grid of `--step` besides the step: whether it may vary, and the times
/// of the recordings' jumps (increasing), which a variable grid steps to.
struct Grid {
    variable: bool,
    jump_times: Vec<f64>,
}

/// The times of every jump of the recordings, increasing.
fn jump_times(raw: &[Recording], jumps: &[Vec<Jump>]) -> Vec<f64> {
    let mut times: Vec<f64> = (raw.iter().zip(jumps))
        .flat_map(|(r, jumps)| jumps.iter().map(|j| r.time[j.index]))
        .collect();
    times.sort_unstable_by(f64::total_cmp);
    times.dedup();
    times
}

/// The index of the point of `time` within `math.isclose` of `t`, if any.
fn point_at(time: &[f64], t: f64) -> Option<usize> {
    let k = time.partition_point(|&p| p < t);
    [k.checked_sub(1), Some(k)]
        .into_iter()
        .flatten()
        .find(|&k| time.get(k).is_some_and(|&p| isclose(p, t)))
}

/// The summary's line of every jump within the run, or an error for one at its first or
/// last point (no step before it, or none after it, to take one of its rows).
fn jumps_in_run(
    raw: &[Recording],
    jumps: &[Vec<Jump>],
    time: &[f64],
) -> Result<Vec<String>, RunError> {
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let mut lines = Vec::new();
    for (recording, jump) in raw
        .iter()
        .zip(jumps)
        .flat_map(|(r, j)| j.iter().map(move |j| (r, j)))
    {
        let t = recording.time[jump.index];
        let (a, b) = jump.lines;
        if isclose(t, t0) || isclose(t, t1) {
            let end = if isclose(t, t0) { "start" } else { "end" };
            return Err(RunError::Recording(
                RecordingError::new(
                    &recording.source,
                    format!(
                        "two rows at t = {t} s (lines {a} and {b}), the run's {end}: a jump \
                         needs a step before it and one after it; drop one of the rows, or \
                         move the run's {end} (--start-time, --stop-time)"
                    ),
                )
                .at_line(b)
                .in_column("time"),
            ));
        }
        if t < t0 || t > t1 {
            continue;
        }
        let on_grid = match point_at(time, t) {
            Some(_) => "a communication point",
            None => {
                "between communication points: the FMU cannot vary its step \
                     (canHandleVariableCommunicationStepSize is not true), so each step takes \
                     the inputs at its start"
            }
        };
        lines.push(format!(
            "{} lines {a} and {b}: t = {t} s, {on_grid}",
            recording.source.display()
        ));
    }
    Ok(lines)
}

/// Every value of every signal is finite, an Integer input's a whole number its FMU type
/// holds within the ±(2^53 − 1) a double holds exactly, and a Float32 input's a Float32;
/// else an error naming the first that is not.
fn check_values(fmu: &Fmu, signals: &[InputSignal], time: &[f64]) -> Result<(), RunError> {
    for signal in signals {
        let before = signal.jumps.iter().find(|(_, v)| !v.is_finite());
        let missing = signal.values.iter().position(|v| !v.is_finite());
        if let Some(k) = missing.or(before.map(|&(k, _)| k)) {
            return Err(RunError::Config(format!(
                "{}: no finite value at t = {} s (for FMU input '{}'); fill the gaps \
                 with --fill-gaps MAX (those whose valid neighbours are at most MAX s \
                 apart) or in the file",
                signal.source, time[k], signal.name
            )));
        }
        let variable = fmu.description().variable(&signal.name);
        let fmi3_type = variable.and_then(|v| v.fmi3_type);
        // named as the FMU's version names it: a 2.0 Integer or Enumeration, a 3.0 Int64
        let name = variable.map_or("Integer", |v| v.type_name());
        let refusal = match (signal.kind, fmi3_type) {
            (InputKind::Integer, t) => integer_refusal(signal, name, t),
            (_, Some(Fmi3Type::Float32)) => float32_refusal(signal),
            _ => None,
        };
        if let Some((k, why)) = refusal {
            return Err(RunError::Config(format!(
                "{}: {} at t = {} s {why} (for FMU input '{}')",
                signal.source, signal.values[k], time[k], signal.name
            )));
        }
    }
    Ok(())
}

/// The first value of Integer `signal` (FMI type `name`, its 3.0 type `t`, else an
/// Int32's range) that its type or the doubles the harness reads recordings as cannot
/// hold exactly, and why.
fn integer_refusal(
    signal: &InputSignal,
    name: &str,
    t: Option<Fmi3Type>,
) -> Option<(usize, String)> {
    let (lo, hi) = (t.unwrap_or(Fmi3Type::Int32).integer_range())
        .unwrap_or((i32::MIN.into(), i32::MAX.into()));
    let fits = |v: f64| v.fract() == 0.0 && (lo as f64..=hi as f64).contains(&v);
    let exact = EXACT_INTEGER as f64;
    // a value read as ±2^53 or beyond may be another integer rounded (2^53 + 1 reads as 2^53)
    if let Some(k) = signal.values.iter().position(|&v| v.abs() > exact) {
        let why = format!(
            "is beyond ±{EXACT_INTEGER} (2^53 − 1), the integers the harness reads exactly: \
             it reads recordings as doubles, so the file's digits may be rounded already (the \
             {name} holds {lo}..={hi})"
        );
        return Some((k, why));
    }
    let k = signal.values.iter().position(|&v| !fits(v))?;
    Some((
        k,
        format!("is not a whole number within {name}'s range {lo}..={hi}"),
    ))
}

/// The first value of Float32 `signal` that is not a Float32, and why: the harness does
/// not round what it is given.
fn float32_refusal(signal: &InputSignal) -> Option<(usize, String)> {
    let k = (signal.values.iter()).position(|&v| f64::from(v as f32) != v)?;
    let nearest = signal.values[k] as f32;
    let why = format!(
        "is not a Float32 value (the nearest is {nearest}, {}); the harness does not \
         round what it is given",
        f64::from(nearest)
    );
    Some((k, why))
}

/// The communication points of a run with recordings: `first`'s times (up to
/// `stop`), or, with `step`, `t0 + k·step` up to its last time or fmpy's grid up to
/// `stop`; on a variable `grid`, with its jump times besides (as fmpy's loop steps to an
/// input event). `check(points)` is called with the number of points before they are made.
fn time_base(
    grid: &Grid,
    first: &Recording,
    step: Option<f64>,
    (start, stop): (Option<f64>, Option<f64>),
    check: impl Fn(f64) -> Result<(), RunError>,
) -> Result<Vec<f64>, RunError> {
    if first.len() < 2 {
        return Err(RunError::Recording(RecordingError::new(
            &first.source,
            format!(
                "{} sample(s): a run needs at least two sample times",
                first.len()
            ),
        )));
    }
    let t0 = match start {
        Some(start) => start_point(first, start, step, stop)?,
        None => first.time[0],
    };
    if let Some(stop) = stop {
        if !(stop.is_finite() && stop > t0) {
            return Err(RunError::Config(format!(
                "--stop-time {stop}: the stop time must be a finite number of seconds after \
                 the start of {} ({t0} s)",
                first.source.display()
            )));
        }
    }
    let extra = if grid.variable {
        grid.jump_times.len()
    } else {
        0
    };
    let check = |points: f64| check(points + extra as f64);
    let time = match step {
        None => {
            check(first.len() as f64)?;
            recorded_points(first, t0, stop)?
        }
        Some(step) => stepped_points(grid.variable, first, t0, step, stop, check)?,
    };
    Ok(match grid.variable {
        true => with_points(time, &grid.jump_times),
        false => time,
    })
}

/// `time` with every one of `times` (increasing) inside its span that is not one of its
/// points (within `math.isclose`) put in its place.
fn with_points(time: Vec<f64>, times: &[f64]) -> Vec<f64> {
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let new: Vec<f64> = (times.iter().copied())
        .filter(|&t| t > t0 && t < t1 && point_at(&time, t).is_none())
        .collect();
    if new.is_empty() {
        return time;
    }
    let mut merged = Vec::with_capacity(time.len() + new.len());
    let mut rest = new.as_slice();
    for t in time {
        while let Some((&first, tail)) = rest.split_first().filter(|(&first, _)| first < t) {
            merged.push(first);
            rest = tail;
        }
        merged.push(t);
    }
    merged
}

/// `--start-time`: the run begins there (without --step, at the first sample at or
/// after it, as fmpy's isclose has it).
fn start_point(
    first: &Recording,
    start: f64,
    step: Option<f64>,
    stop: Option<f64>,
) -> Result<f64, RunError> {
    let (t0, t1) = (first.time[0], first.time[first.len() - 1]);
    let before_stop = stop.map_or(t1, |stop| stop.min(t1));
    if !(start.is_finite() && start < before_stop) {
        return Err(RunError::Config(format!(
            "--start-time {start}: the start time must be a finite number of seconds \
             before the end of the run ({before_stop} s)"
        )));
    }
    Ok(match step {
        Some(_) => start.max(t0),
        None => first
            .time
            .iter()
            .copied()
            .find(|&t| t >= start || isclose(t, start))
            .unwrap_or(t1),
    })
}

/// Without --step: the recording's samples from `t0` (up to `stop`, as fmpy's
/// isclose has it), at least two.
fn recorded_points(first: &Recording, t0: f64, stop: Option<f64>) -> Result<Vec<f64>, RunError> {
    let from_start = first
        .time
        .iter()
        .copied()
        .skip_while(|&t| t < t0 && !isclose(t, t0));
    let Some(stop) = stop else {
        let time: Vec<f64> = from_start.collect();
        if time.len() < 2 {
            return Err(RunError::Config(format!(
                "--start-time: {} has fewer than two samples from {t0} s on",
                first.source.display()
            )));
        }
        return Ok(time);
    };
    let time: Vec<f64> = from_start
        .take_while(|&t| t <= stop || isclose(t, stop))
        .collect();
    if time.len() < 2 {
        return Err(RunError::Config(format!(
            "--stop-time {stop}: {} has fewer than two samples from {t0} s up to it",
            first.source.display()
        )));
    }
    Ok(time)
}

/// With --step: fmpy's grid from `t0` to `stop`, or `t0 + k·step` up to the
/// recording's last time. `check(points)` before they are made.
fn stepped_points(
    variable: bool,
    first: &Recording,
    t0: f64,
    step: f64,
    stop: Option<f64>,
    check: impl Fn(f64) -> Result<(), RunError>,
) -> Result<Vec<f64>, RunError> {
    check_step(step)?;
    if let Some(stop) = stop {
        let points = grid_points(t0, stop, step);
        check(points)?;
        return Ok(fmpy_grid(t0, stop, step, variable, points)?);
    }
    let t1 = first.time[first.len() - 1];
    let steps = ((t1 - t0) / step + 1e-9).floor();
    if steps < 1.0 {
        return Err(RunError::Config(format!(
            "--step {step} s is longer than {} ({t0} s to {t1} s)",
            first.source.display()
        )));
    }
    check(steps + 1.0)?;
    let mut time = try_vec(steps as usize + 1)?;
    time.extend((0..=steps as usize).map(|k| t0 + k as f64 * step));
    Ok(time)
}

/// `--fill-gaps`: fills every signal's runs of missing samples whose valid neighbours
/// are at most `max_gap_s` apart (on the time base, after resampling, so a gap of the
/// file is the same gap here); the gaps filled, or an error naming the first that could
/// not be.
fn fill_signal_gaps(
    time: &[f64],
    signals: &mut [InputSignal],
    max_gap_s: f64,
) -> Result<Vec<String>, RunError> {
    if !(max_gap_s.is_finite() && max_gap_s > 0.0) {
        return Err(RunError::Config(format!(
            "--fill-gaps {max_gap_s}: the longest gap to fill must be a positive number of seconds"
        )));
    }
    let mut filled = Vec::new();
    for signal in signals.iter_mut() {
        if signal.values.iter().all(|v| v.is_finite()) {
            continue;
        }
        let (values, gaps) =
            crate::signal::fill_gaps(time, &signal.values, max_gap_s).map_err(|e| {
                RunError::Config(format!(
                    "{} (for FMU input '{}'): {e} (--fill-gaps {max_gap_s})",
                    signal.source, signal.name
                ))
            })?;
        signal.values = values;
        filled.extend(gaps.iter().map(|gap| format!("{}: {gap}", signal.source)));
    }
    Ok(filled)
}

fn check_step(step: f64) -> Result<(), RunError> {
    if step.is_finite() && step > 0.0 {
        Ok(())
    } else {
        Err(RunError::Config(format!(
            "--step {step}: the step must be a positive number of seconds"
        )))
    }
}

/// The numeric outputs the run records.
fn output_count(fmu: &Fmu) -> usize {
    fmu.description()
        .variables()
        .iter()
        .filter(|v| {
            v.causality == Some(Causality::Output) && !matches!(v.kind, VariableKind::String(_))
        })
        .map(|v| fmu.description().elements(v.value_reference))
        .sum()
}

/// What a run of `points` communication points holds: the time, each input's values
/// and, for stepping, its values and slopes again (3 per input), each output, and each
/// recording column resampled onto the time base, 8 bytes each.
pub fn memory_needed(points: f64, inputs: usize, outputs: usize, columns: usize) -> Memory {
    Memory::new(
        points,
        1 + 3 * inputs + outputs + columns,
        format!(
            "time, {inputs} input(s) with their slopes, {outputs} output(s), {columns} \
             recording column(s)"
        ),
    )
}

/// Refuses a run that would hold more than `--max-memory`.
fn check_memory(memory: &Memory, config: &RunConfig) -> Result<(), RunError> {
    match memory.excess(config.max_memory) {
        None => Ok(()),
        Some(excess) => Err(RunError::Config(over_max_memory(
            &excess,
            config.max_memory,
        ))),
    }
}

/// An error unless `recording` spans `t0`..`t1` (to within half its printed time
/// resolution, as [`Recording::resample`] allows).
pub(super) fn check_covers(
    recording: &Recording,
    t0: f64,
    t1: f64,
    span: &str,
) -> Result<(), RunError> {
    let (Some(&a), Some(&b)) = (recording.time.first(), recording.time.last()) else {
        return Err(RecordingError::new(&recording.source, "no samples").into());
    };
    let slack = (recording.time_resolution().unwrap_or(0.0) / 2.0).max(1e-9 * (b - a));
    if a - slack <= t0 && b + slack >= t1 {
        return Ok(());
    }
    Err(RecordingError::new(
        &recording.source,
        format!(
            "covers {a} s to {b} s, but the run goes from {t0} s to {t1} s ({span}); every \
             recording must cover the run"
        ),
    )
    .in_column("time")
    .into())
}

/// An FMU input the harness can feed (an element `u[2]` of an FMI 3.0 array input `u`).
struct FmuInput<'a> {
    name: Cow<'a, str>,
    vr: u32,
    kind: InputKind,
    /// Its unit (its own or its declared type's), for the conversions of [`to_si`].
    unit: Option<&'a str>,
}

/// The factor that turns a recording's column into the SI unit of `input`, and what it
/// converts: OpenSim's `inDegrees=yes` header makes the columns feeding an input in rad,
/// rad/s or rad/s2 degrees (OpenSim writes its rotational coordinates, speeds and
/// accelerations so; forces, moments and translations are unaffected, and their inputs
/// are not in radians). Other files are in SI already: a TRC's `Units` is converted when
/// it is read.
fn to_si(recording: &Recording, input: &FmuInput) -> Option<(f64, &'static str)> {
    let angular = matches!(input.unit, Some("rad" | "rad/s" | "rad/s2"));
    (recording.in_degrees == Some(true) && angular)
        .then_some((std::f64::consts::PI / 180.0, "deg to rad: inDegrees=yes"))
}

/// `values` and the values just before its `jumps` in SI (see [`to_si`]), and the
/// conversion applied.
fn in_si(
    recording: &Recording,
    input: &FmuInput,
    (values, jumps): Sampled,
) -> (Vec<f64>, Vec<(usize, f64)>, Option<&'static str>) {
    match to_si(recording, input) {
        Some((factor, what)) => (
            values.into_iter().map(|v| v * factor).collect(),
            jumps.into_iter().map(|(k, v)| (k, v * factor)).collect(),
            Some(what),
        ),
        None => (values, jumps, None),
    }
}

/// The FMU inputs of every type but String; an array input as its elements `u[1]`, `u[2]`,
/// … (each fed from a column of its own).
fn fmu_inputs(fmu: &Fmu) -> Vec<FmuInput<'_>> {
    let description = fmu.description();
    let mut inputs = Vec::new();
    for v in description.variables() {
        let Some(kind) = InputKind::of(v).filter(|_| v.causality == Some(Causality::Input)) else {
            continue;
        };
        let (vr, unit) = (v.value_reference, description.unit_of(v));
        match description.shape(vr) {
            None => inputs.push(FmuInput {
                name: Cow::Borrowed(v.name.as_str()),
                vr,
                kind,
                unit,
            }),
            Some(shape) => {
                inputs.extend(
                    element_names(&v.name, shape)
                        .into_iter()
                        .map(|name| FmuInput {
                            name: Cow::Owned(name),
                            vr,
                            kind,
                            unit,
                        }),
                )
            }
        }
    }
    inputs
}

/// What to say of a column or mapping entry naming the array input `v` whole.
fn whole_array(
    description: &ModelDescription,
    v: &model_description::ScalarVariable,
) -> Option<String> {
    let names = element_names(&v.name, description.shape(v.value_reference)?);
    Some(format!(
        "is an array input of {} elements: feed each element from a column of its own, \
         named {} … {}",
        names.len(),
        names.first()?,
        names.last()?
    ))
}

/// `Err` for a column named as an element of an array input that the array does not have
/// (`u[4]` where `u` has 3, `u[0]` where they count from 1): a misspelt element, which would
/// otherwise show only as another element "not fed", or as a column fed to nothing.
fn stray_elements(fmu: &Fmu, recordings: &[Recording]) -> Result<(), RunError> {
    let description = fmu.description();
    for recording in recordings {
        for column in recording.names() {
            let Some((base, _)) = column.strip_suffix(']').and_then(|c| c.split_once('[')) else {
                continue;
            };
            let Some(v) = description.variable(base) else {
                continue;
            };
            let Some(shape) = description.shape(v.value_reference) else {
                continue;
            };
            let names = element_names(&v.name, shape);
            if v.causality == Some(Causality::Input) && !names.iter().any(|n| n == column) {
                return Err(RunError::Config(format!(
                    "column '{column}' of {} names no element of the array input {base}, \
                     whose {} elements are {} … {} (1-based, row-major)",
                    recording.source.display(),
                    names.len(),
                    names.first().map_or("", String::as_str),
                    names.last().map_or("", String::as_str),
                )));
            }
        }
    }
    Ok(())
}

/// FMI 3.0 sets an array input whole (one value reference, all its values): `Err` naming
/// the elements left out when some of an array input's are fed and not all; and the
/// signals ordered so that each array's elements follow each other in element order, where
/// its first one was (the feeders give the FMU one value reference per array).
fn whole_arrays(fmu: &Fmu, signals: &mut [InputSignal]) -> Result<(), RunError> {
    let inputs = fmu_inputs(fmu);
    let position = |name: &str| inputs.iter().position(|i| i.name == name);
    for vr in signals.iter().map(|s| s.vr).collect::<Vec<_>>() {
        let elements = || inputs.iter().filter(move |i| i.vr == vr);
        let missing: Vec<&str> = elements()
            .map(|i| &*i.name)
            .filter(|&name| !signals.iter().any(|s| s.name == name))
            .collect();
        if fmu.description().shape(vr).is_some() && !missing.is_empty() {
            return Err(RunError::Config(format!(
                "the array input of {} elements on value reference {vr} is fed in part: \
                 {} not fed; FMI 3.0 sets an array whole, so give a column (or mapping \
                 entry) for each element",
                elements().count(),
                missing.join(", ")
            )));
        }
    }
    let first = |vr: u32| signals.iter().position(|s| s.vr == vr);
    let keys: Vec<(Option<usize>, Option<usize>)> = (signals.iter())
        .map(|s| (first(s.vr), position(&s.name)))
        .collect();
    let mut order: Vec<usize> = (0..signals.len()).collect();
    order.sort_by_key(|&k| keys[k]);
    let sorted: Vec<InputSignal> = order.iter().map(|&k| signals[k].clone()).collect();
    signals.clone_from_slice(&sorted);
    Ok(())
}

/// The value references of `signals` as one call takes them: an array's once, for the
/// run of its elements' signals ([`whole_arrays`] put them together).
pub(super) fn variable_references<'s>(
    description: &ModelDescription,
    signals: impl Iterator<Item = &'s InputSignal>,
) -> Vec<u32> {
    let mut vrs: Vec<u32> = Vec::new();
    for s in signals {
        if vrs.last() == Some(&s.vr) && description.shape(s.vr).is_some() {
            continue;
        }
        vrs.push(s.vr);
    }
    vrs
}

/// A column on the time base and its jumps there (see [`InputSignal::jumps`]).
type Sampled = (Vec<f64>, Vec<(usize, f64)>);

/// The recordings as read and as put on the time base.
struct Sources<'a> {
    raw: &'a [Recording],
    /// Each raw recording's jumps.
    jumps: &'a [Vec<Jump>],
    resampled: &'a [Recording],
    time: &'a [f64],
}

impl Sources<'_> {
    /// Column `column` of recording `i` on the time base, for an input of `kind`, and
    /// its jumps there (see [`InputSignal::jumps`]): resampled (linear), the value from
    /// a jump on at its point (fmpy's `after_event`); or, for held inputs, the last
    /// sample at or before each point (fmpy's rule for discrete inputs: a sample at t
    /// counts at t, and of two at t the second), without jumps: the first of two rows
    /// must then hold the value before (fmpy would not use it), else an error.
    fn values(&self, i: usize, column: &str, kind: InputKind) -> Result<Sampled, RunError> {
        if kind.is_held() {
            self.check_held_jumps(i, column)?;
            return Ok((self.held(i, column), Vec::new()));
        }
        let mut values = self.resampled[i]
            .column(column)
            .unwrap_or_default()
            .to_vec();
        let raw = &self.raw[i];
        let (Some(c), Some(recorded)) = (
            raw.columns.iter().position(|c| c.name == column),
            raw.column(column),
        ) else {
            return Ok((values, Vec::new()));
        };
        let mut jumps = Vec::new();
        for jump in &self.jumps[i] {
            if let Some(k) = point_at(self.time, raw.time[jump.index]) {
                values[k] = recorded[jump.index];
                jumps.push((k, jump.before[c]));
            }
        }
        Ok((values, jumps))
    }

    /// An error at the first jump of recording `i` whose first row gives held column
    /// `column` another value than the row before it.
    fn check_held_jumps(&self, i: usize, column: &str) -> Result<(), RunError> {
        let raw = &self.raw[i];
        let (Some(c), Some(values)) = (
            raw.columns.iter().position(|c| c.name == column),
            raw.column(column),
        ) else {
            return Ok(());
        };
        let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
        for jump in &self.jumps[i] {
            let (before, earlier) = (jump.before[c], values[jump.index.saturating_sub(1)]);
            if jump.index > 0 && !same(before, earlier) {
                let t = raw.time[jump.index];
                return Err(RecordingError::new(
                    &raw.source,
                    format!(
                        "{before} on the first of the two rows at t = {t} s (lines {} and {}) \
                         is not the value before, {earlier}: a held input keeps its earlier \
                         value up to t and takes the second row's from t on, so the first \
                         row's would not be used; give it {earlier} there",
                        jump.lines.0, jump.lines.1
                    ),
                )
                .at_line(jump.lines.0)
                .in_column(column)
                .into());
            }
        }
        Ok(())
    }

    /// Column `column` of recording `i` held: the last sample at or before each point.
    fn held(&self, i: usize, column: &str) -> Vec<f64> {
        let resampled = self.resampled[i].column(column).unwrap_or_default();
        let raw = &self.raw[i];
        if raw.time == self.time {
            return resampled.to_vec();
        }
        let values = raw.column(column).unwrap_or_default();
        let mut j = 0;
        self.time
            .iter()
            .map(|&t| {
                while j + 1 < raw.time.len()
                    && (raw.time[j + 1] <= t || isclose(raw.time[j + 1], t))
                {
                    j += 1;
                }
                values.get(j).copied().unwrap_or(f64::NAN)
            })
            .collect()
    }
}

/// The signals a mapping file asks for, each checked to be an FMU input.
fn mapped_signals(
    fmu: &Fmu,
    sources: &Sources,
    mapping: &Mapping,
) -> Result<Vec<InputSignal>, RunError> {
    let recordings = sources.resampled;
    let inputs = fmu_inputs(fmu);
    let mut signals = Vec::with_capacity(mapping.entries.len());
    for entry in &mapping.entries {
        let origin = Origin::Mapping {
            path: mapping.source.clone(),
            line: entry.line,
        };
        let input = input_reference(fmu, &inputs, &entry.variable, origin)?;
        let error = |message: String| {
            RunError::Recording(
                RecordingError::new(&mapping.source, message)
                    .at_line(entry.line)
                    .in_column(entry.column.clone()),
            )
        };
        let index = column_holder(recordings, entry).map_err(error)?;
        // the file's units to SI first; the mapping's scale and offset act on SI values
        let (values, jumps, converted) = in_si(
            &recordings[index],
            input,
            sources.values(index, &entry.column, input.kind)?,
        );
        if converted.is_some() && (entry.scale - std::f64::consts::PI / 180.0).abs() < 1e-6 {
            // a mapping written when the harness fed degrees raw would convert twice
            return Err(error(format!(
                "scale = {} would turn degrees into radians a second time: {} says \
                 inDegrees=yes and the harness converts the column for the FMU's rad input \
                 '{}' itself; drop the scale",
                entry.scale,
                recordings[index].source.display(),
                entry.variable
            )));
        }
        signals.push(InputSignal {
            name: entry.variable.clone(),
            vr: input.vr,
            kind: input.kind,
            values: values.iter().map(|&v| entry.convert(v)).collect(),
            source: format!(
                "{} column {}",
                recordings[index].source.display(),
                entry.column
            ),
            jumps: (jumps.iter())
                .map(|&(k, v)| (k, entry.convert(v)))
                .collect(),
            converted,
        });
    }
    Ok(signals)
}

/// The one recording that has `entry`'s column, or why not (none: close names;
/// several: which).
fn column_holder(recordings: &[Recording], entry: &MappingEntry) -> Result<usize, String> {
    let holders: Vec<usize> = (0..recordings.len())
        .filter(|&i| recordings[i].column(&entry.column).is_some())
        .collect();
    match holders.as_slice() {
        [one] => Ok(*one),
        [] => {
            let files: Vec<String> = recordings
                .iter()
                .map(|r| r.source.display().to_string())
                .collect();
            let close = close_names(&entry.column, recordings.iter().flat_map(|r| r.names()));
            let mut message = format!(
                "no such column in {} (for FMU variable '{}')",
                files.join(", "),
                entry.variable
            );
            if !close.is_empty() {
                message += &format!("; close names: {}", close.join(", "));
            }
            Err(message)
        }
        several => {
            let files: Vec<String> = several
                .iter()
                .map(|&i| recordings[i].source.display().to_string())
                .collect();
            Err(format!(
                "ambiguous: the column is in {} (for FMU variable '{}')",
                files.join(" and "),
                entry.variable
            ))
        }
    }
}

/// FMU input `name`, or an error saying what it is instead.
fn input_reference<'a>(
    fmu: &Fmu,
    inputs: &'a [FmuInput<'a>],
    name: &str,
    origin: Origin,
) -> Result<&'a FmuInput<'a>, RunError> {
    if let Some(input) = inputs.iter().find(|i| i.name == name) {
        return Ok(input);
    }
    let message = match fmu.description().variable(name) {
        None => "the FMU has no such variable".to_owned(),
        Some(v) => match (v.causality.unwrap_or_default(), &v.kind) {
            (Causality::Input, _) if whole_array(fmu.description(), v).is_some() => {
                whole_array(fmu.description(), v).unwrap_or_default()
            }
            (Causality::Input, _) => format!(
                "is a {} input, which the harness cannot feed from a recording (it is left \
                 at its start value)",
                v.type_name()
            ),
            (Causality::Parameter, _) => {
                "is a parameter, not an input: give it with --set name=value".to_owned()
            }
            (causality, _) => format!("is not an input (causality {causality:?})"),
        },
    };
    Err(RunError::Input {
        origin,
        variable: name.to_owned(),
        message,
        close: close_names(name, inputs.iter().map(|i| &*i.name)),
    })
}

/// Without a mapping: every recording column named like an FMU input.
fn named_signals(fmu: &Fmu, sources: &Sources) -> Result<Vec<InputSignal>, RunError> {
    let inputs = fmu_inputs(fmu);
    let mut signals: Vec<InputSignal> = Vec::new();
    for (index, recording) in sources.resampled.iter().enumerate() {
        for column in &recording.columns {
            let Some(input) = inputs.iter().find(|i| i.name == column.name) else {
                refuse_unfeedable(fmu, recording, &column.name)?;
                continue;
            };
            if let Some(earlier) = signals.iter().find(|s| s.name == column.name) {
                return Err(RunError::Input {
                    origin: Origin::Recording(recording.source.clone()),
                    variable: column.name.clone(),
                    message: format!(
                        "also given by {}; use --mapping to choose one",
                        earlier.source
                    ),
                    close: Vec::new(),
                });
            }
            let (values, jumps, converted) = in_si(
                recording,
                input,
                sources.values(index, &column.name, input.kind)?,
            );
            signals.push(InputSignal {
                name: column.name.clone(),
                vr: input.vr,
                kind: input.kind,
                values,
                source: format!("{} column {}", recording.source.display(), column.name),
                jumps,
                converted,
            });
        }
    }
    Ok(signals)
}

/// `Err` when `column` of `recording` is named as a String or Binary input, which the
/// harness cannot feed (a column it would silently leave out).
fn refuse_unfeedable(fmu: &Fmu, recording: &Recording, column: &str) -> Result<(), RunError> {
    let array = (fmu.description().variable(column))
        .filter(|v| v.causality == Some(Causality::Input))
        .and_then(|v| whole_array(fmu.description(), v));
    if let Some(message) = array {
        return Err(RunError::Input {
            origin: Origin::Recording(recording.source.clone()),
            variable: column.to_owned(),
            message,
            close: Vec::new(),
        });
    }
    match fmu.description().variable(column) {
        Some(v)
            if v.causality == Some(Causality::Input)
                && matches!(v.kind, VariableKind::String(_)) =>
        {
            Err(RunError::Input {
                origin: Origin::Recording(recording.source.clone()),
                variable: column.to_owned(),
                message: format!(
                    "is a {} input, which the harness cannot feed from a recording (it is \
                     left at its start value); drop or rename the column",
                    v.type_name()
                ),
                close: Vec::new(),
            })
        }
        _ => Ok(()),
    }
}

/// The columns of `recordings` that feed no input and are not `reference`, one line per
/// recording (`FILE: a, b, …`, at most 8 named), for the summary.
///
/// Without a mapping, such a column that resembles an input nothing feeds (see
/// [`resembles`]: `grf.X` for `grf.x`) is refused with the close name: it is almost
/// surely that input misspelt, and the run would go on without it and give a wrong
/// number. Columns that resemble no input (an OpenSim reference moment, a marker) are
/// legitimately there and only listed, and so is one named as another FMU variable (a
/// recorded output such as `tendon.force`). With a mapping the user chose the columns, so the
/// rest are only listed (a mapping is also the way past a refusal).
fn unfed_columns(
    fmu: &Fmu,
    recordings: &[Recording],
    signals: &[InputSignal],
    mapping: Option<&Mapping>,
    reference: Option<&str>,
) -> Result<Vec<String>, RunError> {
    let inputs = fmu_inputs(fmu);
    let used = |column: &str| match mapping {
        Some(mapping) => mapping.entries.iter().any(|e| e.column == column),
        None => inputs.iter().any(|i| i.name == column),
    };
    let mut lines = Vec::new();
    for recording in recordings {
        let rest: Vec<&str> = recording
            .names()
            .filter(|&name| !used(name) && Some(name) != reference)
            .collect();
        let unfed_input = |column: &str| {
            inputs
                .iter()
                .map(|i| &*i.name)
                .filter(|&input| !signals.iter().any(|s| s.name == input))
                .find(|&input| resembles(column, input))
        };
        // a column named as another FMU variable (`tendon.force`, a recorded output) is
        // that variable, not a misspelt input (`tendon.forceIn`)
        let misspelt =
            |column: &str| mapping.is_none() && fmu.description().variable(column).is_none();
        for &column in rest.iter().filter(|c| misspelt(c)) {
            if let Some(input) = unfed_input(column) {
                return Err(RunError::Config(format!(
                    "column '{column}' of {} feeds no input; did you mean {input}? (FMU \
                     input names are matched exactly, case included: rename the column, \
                     or give --mapping FILE to say which column feeds which input)",
                    recording.source.display()
                )));
            }
        }
        if !rest.is_empty() {
            let mut line = format!(
                "{}: {}",
                recording.source.display(),
                rest[..rest.len().min(8)].join(", ")
            );
            if rest.len() > 8 {
                line += &format!(" and {} more", rest.len() - 8);
            }
            lines.push(line);
        }
    }
    Ok(lines)
}

/// The error of recordings none of whose columns feeds an FMU input.
fn no_input_fed(fmu: &Fmu, recordings: &[Recording]) -> RunError {
    let files: Vec<String> = recordings
        .iter()
        .map(|r| r.source.display().to_string())
        .collect();
    let inputs = fmu_inputs(fmu);
    if inputs.is_empty() {
        return RunError::Config(format!(
            "{}: the FMU has no inputs for it to feed; run it without --input (with \
             --stop-time T), or give --reference COLUMN to compare an output with it",
            files.join(", ")
        ));
    }
    let names: Vec<&str> = inputs.iter().map(|i| &*i.name).collect();
    RunError::Config(format!(
        "no column of {} is named like an FMU input ({}); give --mapping FILE to \
         assign columns to inputs",
        files.join(", "),
        names.join(", ")
    ))
}

/// The `<CoSimulation>` of `description` takes input derivatives (`canInterpolateInputs`;
/// never for a description read from FMI 3.0, which has none).
pub(crate) fn interpolates_inputs(description: &model_description::ModelDescription) -> bool {
    (description.co_simulation.as_ref())
        .and_then(|cs| cs.can_interpolate_inputs)
        .unwrap_or(false)
}
