//! The measured trial: time and the signals of `docs/model.md` §3 under the FMU's own
//! variable names, so that an FMU result CSV can be fed back in.

use super::error::FitError;
use crate::recordings::{Recording, RecordingError};
use achilles_model::names;
use std::path::{Path, PathBuf};

/// A signal the fit knows, with the column names it is read from (the FMU output
/// name first, then the FMU input name that carries the same quantity).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    /// Tendon force F_AT, N (`tendon.force`, or the input `tendon.forceIn`).
    TendonForce,
    /// Contractile-element force F_CE, N (`muscle.activeForce`).
    ActiveForce,
    /// Muscle elongation x2, m (`muscle.elongation`).
    MuscleElongation,
    /// MTU displacement x1 at the heel, m (`mtu.displacement`, or the input `mtu.lengthChange`).
    MtuDisplacement,
}

impl Signal {
    /// Every signal, in a fixed order.
    pub const ALL: [Signal; 4] = [
        Signal::TendonForce,
        Signal::ActiveForce,
        Signal::MuscleElongation,
        Signal::MtuDisplacement,
    ];

    /// The column names accepted, preferred first.
    pub fn names(self) -> &'static [&'static str] {
        match self {
            Signal::TendonForce => &[names::TENDON_FORCE, names::TENDON_FORCE_IN],
            Signal::ActiveForce => &[names::MUSCLE_ACTIVE_FORCE],
            Signal::MuscleElongation => &[names::MUSCLE_ELONGATION],
            Signal::MtuDisplacement => &[names::MTU_DISPLACEMENT, names::MTU_LENGTH_CHANGE],
        }
    }

    /// The preferred (FMU output) column name.
    pub fn name(self) -> &'static str {
        self.names()[0]
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Signal::TendonForce | Signal::ActiveForce => "N",
            Signal::MuscleElongation | Signal::MtuDisplacement => "m",
        }
    }

    /// The symbol of docs/model.md.
    pub fn symbol(self) -> &'static str {
        match self {
            Signal::TendonForce => "F_AT",
            Signal::ActiveForce => "F_CE",
            Signal::MuscleElongation => "x2",
            Signal::MtuDisplacement => "x1",
        }
    }
}

/// One trial, checked: finite, strictly increasing times and finite samples in
/// every signal column present.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// The file it came from (named in errors), or a label for in-memory data.
    pub source: PathBuf,
    /// Sample times, s.
    pub time: Vec<f64>,
    signals: Vec<(Signal, String, Vec<f64>)>,
    /// 1-based file line of each row, when known.
    lines: Option<Vec<usize>>,
}

impl Trial {
    /// Reads a recording (.csv/.tsv/.txt/.mot/.sto; see [`Recording::read`]) and
    /// checks it. Errors name the file, the column and the row (1-based line).
    pub fn read(path: &Path) -> Result<Trial, FitError> {
        let recording = Recording::read(path)?;
        let lines = data_lines(path, recording.len());
        Trial::build(recording, lines)
    }

    /// A trial from a recording already read; rows are located in
    /// `recording.source` for error messages when that file can be read.
    pub fn from_recording(recording: Recording) -> Result<Trial, FitError> {
        let lines = data_lines(&recording.source, recording.len());
        Trial::build(recording, lines)
    }

    /// A trial from in-memory columns `(name, values)` (FMU variable names, see
    /// [`Signal::names`]); `source` labels it in errors (rows are then counted from 1).
    pub fn new(
        source: impl Into<PathBuf>,
        time: Vec<f64>,
        columns: Vec<(String, Vec<f64>)>,
    ) -> Result<Trial, FitError> {
        let source = source.into();
        for (i, pair) in time.windows(2).enumerate() {
            if pair[1].partial_cmp(&pair[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(RecordingError::new(
                    &source,
                    format!(
                        "row {}: time goes from {} to {} s; it must increase strictly",
                        i + 2,
                        pair[0],
                        pair[1]
                    ),
                )
                .in_column("time")
                .into());
            }
        }
        let recording = Recording {
            source,
            time,
            columns: columns
                .into_iter()
                .map(|(name, values)| crate::recordings::Column { name, values })
                .collect(),
            in_degrees: None,
            metadata: Vec::new(),
        };
        if let Some(c) = recording
            .columns
            .iter()
            .find(|c| c.values.len() != recording.time.len())
        {
            return Err(RecordingError::new(
                &recording.source,
                format!(
                    "{} values but {} times",
                    c.values.len(),
                    recording.time.len()
                ),
            )
            .in_column(c.name.clone())
            .into());
        }
        Trial::build(recording, None)
    }

    fn build(recording: Recording, lines: Option<Vec<usize>>) -> Result<Trial, FitError> {
        let mut trial = Trial {
            source: recording.source.clone(),
            time: recording.time.clone(),
            signals: Vec::new(),
            lines,
        };
        if trial.time.len() < 8 {
            return Err(RecordingError::new(
                &trial.source,
                format!(
                    "{} samples: a fit needs at least 8 (and many more for useful intervals)",
                    trial.time.len()
                ),
            )
            .into());
        }
        if let Some(i) = trial.time.iter().position(|t| !t.is_finite()) {
            return Err(trial.row_error("time", i, "time is not finite"));
        }
        for signal in Signal::ALL {
            let Some((name, values)) = signal
                .names()
                .iter()
                .find_map(|n| recording.column(n).map(|v| (*n, v)))
            else {
                continue;
            };
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                let what = if values[i].is_nan() {
                    "is NaN (a missing sample); the fit needs every sample: cut the trial or fill the gap"
                } else {
                    "is infinite"
                };
                return Err(trial.row_error(name, i, what));
            }
            trial
                .signals
                .push((signal, name.to_owned(), values.to_vec()));
        }
        Ok(trial)
    }

    /// An error about row `i` (0-based) of column `column`.
    fn row_error(&self, column: &str, i: usize, what: &str) -> FitError {
        let mut e = RecordingError::new(&self.source, format!("row {} {what}", i + 1));
        if let Some(line) = self.lines.as_ref().and_then(|l| l.get(i)) {
            e = e.at_line(*line);
        }
        e.in_column(column).into()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples (never, once built).
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The samples of `signal`, if the trial has it.
    pub fn get(&self, signal: Signal) -> Option<&[f64]> {
        self.signals
            .iter()
            .find(|(s, _, _)| *s == signal)
            .map(|(_, _, v)| v.as_slice())
    }

    /// The column name `signal` was read from.
    pub fn column_name(&self, signal: Signal) -> Option<&str> {
        self.signals
            .iter()
            .find(|(s, _, _)| *s == signal)
            .map(|(_, n, _)| n.as_str())
    }

    /// The samples of `signal`, or an error naming the file and the missing column
    /// and saying what it is needed for.
    pub fn require(&self, signal: Signal, needed_for: &str) -> Result<&[f64], FitError> {
        self.get(signal).ok_or_else(|| {
            let present: Vec<&str> = self.signals.iter().map(|(_, n, _)| n.as_str()).collect();
            let alias = match signal.names() {
                [_, other] => format!(" (or '{other}')"),
                _ => String::new(),
            };
            RecordingError::new(
                &self.source,
                format!(
                    "missing column: {} ({}, {}){alias} is needed for {needed_for}; \
                     the fit's columns found: {}",
                    signal.name(),
                    signal.symbol(),
                    signal.unit(),
                    if present.is_empty() {
                        "none".to_string()
                    } else {
                        present.join(", ")
                    }
                ),
            )
            .in_column(signal.name())
            .into()
        })
    }

    /// The median sample interval, s.
    pub fn median_step(&self) -> f64 {
        let mut steps: Vec<f64> = self.time.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        steps.get(steps.len() / 2).copied().unwrap_or(f64::NAN)
    }
}

/// The 1-based line numbers of the last `rows` non-blank lines of `path`: the data
/// rows, for every format [`Recording::read`] reads (they end the file). `None`
/// when the file cannot be read or is shorter.
fn data_lines(path: &Path, rows: usize) -> Option<Vec<usize>> {
    let text = crate::input_file::read_text(path, crate::recordings::RECORDING_LIMIT).ok()?;
    let nonblank: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, _)| i + 1)
        .collect();
    let start = nonblank.len().checked_sub(rows)?;
    Some(nonblank[start..].to_vec())
}
