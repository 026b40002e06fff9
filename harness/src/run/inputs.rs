//! The run's inputs: recordings read, put on one time base and assigned to FMU inputs,
//! by column name or through a mapping file.

use super::error::{Origin, RunError};
use crate::importer::Fmu;
use crate::names::close_names;
use crate::recordings::{Mapping, Recording, RecordingError};
use model_description::{Causality, VariableKind};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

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
    /// The signals as the stepping loop reads them, built on first use.
    feed: OnceLock<Feed>,
}

/// The inputs laid out for stepping: for each step k, the values u(t_k) of every
/// signal and their slopes (u(t_{k+1}) − u(t_k)) / h_k, each row contiguous, so that
/// a step hands the FMU one pointer per call and computes nothing. Built once per
/// [`Inputs`] and shared by every simulation of it (a parameter sweep runs many).
#[derive(Debug, Clone, PartialEq)]
pub struct Feed {
    width: usize,
    values: Vec<f64>,
    slopes: Vec<f64>,
}

impl Feed {
    fn new(time: &[f64], signals: &[InputSignal]) -> Feed {
        let (n, width) = (time.len(), signals.len());
        let mut values = Vec::with_capacity(n * width);
        let mut slopes = Vec::with_capacity(n.saturating_sub(1) * width);
        for k in 0..n {
            values.extend(signals.iter().map(|s| s.values[k]));
            if k + 1 < n {
                let h = time[k + 1] - time[k];
                slopes.extend(signals.iter().map(|s| (s.values[k + 1] - s.values[k]) / h));
            }
        }
        Feed {
            width,
            values,
            slopes,
        }
    }

    /// u(t_k), one value per signal.
    pub fn values(&self, k: usize) -> &[f64] {
        &self.values[k * self.width..(k + 1) * self.width]
    }

    /// The slopes over step k (from t_k to t_{k+1}), one per signal.
    pub fn slopes(&self, k: usize) -> &[f64] {
        &self.slopes[k * self.width..(k + 1) * self.width]
    }
}

/// One FMU input and its values at the communication points.
#[derive(Debug, Clone, PartialEq)]
pub struct InputSignal {
    /// The FMU variable (a Real input).
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// Its value at each of [`Inputs::time`], in the FMU's unit (mapping scale and
    /// offset applied).
    pub values: Vec<f64>,
    /// Where it comes from, e.g. `trial.tsv column grf_r_fx_N`.
    pub source: String,
}

impl Inputs {
    /// Reads `files`, puts them on the time base (the first file's times, or a uniform
    /// grid of `step` s over its span) and assigns columns to `fmu`'s inputs: as
    /// `mapping` says, or, without one, every column named like an FMU Real input.
    pub fn load(
        fmu: &Fmu,
        files: &[PathBuf],
        mapping: Option<&Path>,
        step: Option<f64>,
    ) -> Result<Inputs, RunError> {
        let Some(first_file) = files.first() else {
            return Err(RunError::Config(
                "no input recording given (--input FILE)".into(),
            ));
        };
        let mapping = mapping.map(Mapping::read).transpose()?;
        let raw = files
            .iter()
            .map(|path| Recording::read(path))
            .collect::<Result<Vec<_>, _>>()?;
        let time = time_base(&raw[0], step)?;
        let (t0, t1) = (time[0], time[time.len() - 1]);
        let mut recordings = Vec::with_capacity(raw.len());
        for (i, recording) in raw.into_iter().enumerate() {
            check_covers(&recording, t0, t1, first_file)?;
            if i == 0 && step.is_none() {
                recordings.push(recording);
            } else {
                recordings.push(recording.resample(&time)?);
            }
        }
        let signals = match &mapping {
            Some(mapping) => mapped_signals(fmu, &recordings, mapping)?,
            None => named_signals(fmu, &recordings)?,
        };
        for signal in &signals {
            if let Some(k) = signal.values.iter().position(|v| !v.is_finite()) {
                return Err(RunError::Config(format!(
                    "{}: no finite value at t = {} s (for FMU input '{}'); fill the gaps \
                     first (harness::signal::fill_gaps)",
                    signal.source, time[k], signal.name
                )));
            }
        }
        Ok(Inputs {
            time,
            signals,
            recordings,
            feed: OnceLock::new(),
        })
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

/// The communication points: `first`'s times, or `t0 + k·step` up to its last time.
fn time_base(first: &Recording, step: Option<f64>) -> Result<Vec<f64>, RunError> {
    if first.len() < 2 {
        return Err(RunError::Recording(RecordingError::new(
            &first.source,
            format!(
                "{} sample(s): a run needs at least two sample times",
                first.len()
            ),
        )));
    }
    let (t0, t1) = (first.time[0], first.time[first.len() - 1]);
    let Some(step) = step else {
        return Ok(first.time.clone());
    };
    if !(step.is_finite() && step > 0.0) {
        return Err(RunError::Config(format!(
            "--step {step}: the step must be a positive number of seconds"
        )));
    }
    let steps = ((t1 - t0) / step + 1e-9).floor();
    if steps < 1.0 {
        return Err(RunError::Config(format!(
            "--step {step} s is longer than {} ({t0} s to {t1} s)",
            first.source.display()
        )));
    }
    if steps > 1e8 {
        return Err(RunError::Config(format!(
            "--step {step} s gives {steps} steps over {t0} s to {t1} s: too many"
        )));
    }
    Ok((0..=steps as usize).map(|k| t0 + k as f64 * step).collect())
}

/// An error unless `recording` spans `t0`..`t1` (to within half its printed time
/// resolution, as [`Recording::resample`] allows).
pub(super) fn check_covers(
    recording: &Recording,
    t0: f64,
    t1: f64,
    first: &Path,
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
            "covers {a} s to {b} s, but the run goes from {t0} s to {t1} s (the span of the \
             first input, {}); every recording must cover the run",
            first.display()
        ),
    )
    .in_column("time")
    .into())
}

/// The FMU Real inputs: (name, value reference).
fn fmu_inputs(fmu: &Fmu) -> Vec<(&str, u32)> {
    fmu.description()
        .variables()
        .iter()
        .filter(|v| {
            v.causality == Some(Causality::Input) && matches!(v.kind, VariableKind::Real(_))
        })
        .map(|v| (v.name.as_str(), v.value_reference))
        .collect()
}

/// The signals a mapping file asks for, each checked to be an FMU Real input.
fn mapped_signals(
    fmu: &Fmu,
    recordings: &[Recording],
    mapping: &Mapping,
) -> Result<Vec<InputSignal>, RunError> {
    let inputs = fmu_inputs(fmu);
    let mut signals = Vec::with_capacity(mapping.entries.len());
    for entry in &mapping.entries {
        let origin = Origin::Mapping {
            path: mapping.source.clone(),
            line: entry.line,
        };
        let vr = input_reference(fmu, &inputs, &entry.variable, origin)?;
        let holders: Vec<&Recording> = recordings
            .iter()
            .filter(|r| r.column(&entry.column).is_some())
            .collect();
        let error = |message: String| {
            RunError::Recording(
                RecordingError::new(&mapping.source, message)
                    .at_line(entry.line)
                    .in_column(entry.column.clone()),
            )
        };
        let recording = match holders.as_slice() {
            [one] => *one,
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
                return Err(error(message));
            }
            several => {
                let files: Vec<String> = several
                    .iter()
                    .map(|r| r.source.display().to_string())
                    .collect();
                return Err(error(format!(
                    "ambiguous: the column is in {} (for FMU variable '{}')",
                    files.join(" and "),
                    entry.variable
                )));
            }
        };
        let values = recording.column(&entry.column).unwrap_or_default();
        signals.push(InputSignal {
            name: entry.variable.clone(),
            vr,
            values: values.iter().map(|&v| entry.convert(v)).collect(),
            source: format!("{} column {}", recording.source.display(), entry.column),
        });
    }
    Ok(signals)
}

/// The value reference of FMU Real input `name`, or an error saying what it is instead.
fn input_reference(
    fmu: &Fmu,
    inputs: &[(&str, u32)],
    name: &str,
    origin: Origin,
) -> Result<u32, RunError> {
    if let Some((_, vr)) = inputs.iter().find(|(n, _)| *n == name) {
        return Ok(*vr);
    }
    let message = match fmu.description().variable(name) {
        None => "the FMU has no such variable".to_owned(),
        Some(v) => match (v.causality.unwrap_or_default(), &v.kind) {
            (Causality::Input, _) => "is an input but not a Real one".to_owned(),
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
        close: close_names(name, inputs.iter().map(|(n, _)| *n)),
    })
}

/// Without a mapping: every recording column named like an FMU Real input.
fn named_signals(fmu: &Fmu, recordings: &[Recording]) -> Result<Vec<InputSignal>, RunError> {
    let inputs = fmu_inputs(fmu);
    let mut signals: Vec<InputSignal> = Vec::new();
    for recording in recordings {
        for column in &recording.columns {
            let Some((_, vr)) = inputs.iter().find(|(n, _)| *n == column.name) else {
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
            signals.push(InputSignal {
                name: column.name.clone(),
                vr: *vr,
                values: column.values.clone(),
                source: format!("{} column {}", recording.source.display(), column.name),
            });
        }
    }
    if signals.is_empty() {
        let files: Vec<String> = recordings
            .iter()
            .map(|r| r.source.display().to_string())
            .collect();
        let names: Vec<&str> = inputs.iter().map(|(n, _)| *n).collect();
        return Err(RunError::Config(format!(
            "no column of {} is named like an FMU input ({}); give --mapping FILE to \
             assign columns to inputs",
            files.join(", "),
            names.join(", ")
        )));
    }
    Ok(signals)
}
