//! Readers for recorded gait data: OpenSim `.mot`/`.sto`, marker `.trc`, and
//! delimited `.csv`/`.tsv`/`.txt` tables, all read into one [`Recording`]
//! (a strictly increasing time column in s plus named value columns).
//!
//! Two rows at one time are a jump of the values there (fmpy's input discontinuity: the
//! first row holds the values just before the time, the second those from it on): read
//! with [`Recording::read_with_jumps`], they come back as [`Jump`]s beside the recording;
//! [`Recording::read`] refuses them. A third row at one time is refused by both.
//!
//! Every error is a [`RecordingError`] naming the file, and the 1-based line and
//! column when there is one. No input makes the readers panic.

mod delimited;
mod error;
mod mapping;
mod opensim;
mod table;
mod trc;

use harness_base::input_file::Limit;
use std::path::{Path, PathBuf};

pub use error::RecordingError;
pub use mapping::{Mapping, MappingEntry};

/// One recorded trial: a time column and value columns of the same length.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The file it was read from (named in errors).
    pub source: PathBuf,
    /// Sample times in s, finite and strictly increasing.
    pub time: Vec<f64>,
    /// Value columns, in file order; each as long as `time`. Missing samples are NaN.
    pub columns: Vec<Column>,
    /// OpenSim's `inDegrees=yes/no` header, when the file has one.
    pub in_degrees: Option<bool>,
    /// Header `key = value` pairs in file order (OpenSim header, TRC header row).
    pub metadata: Vec<(String, String)>,
}

/// Two rows at one time of a recording (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Jump {
    /// The index into [`Recording::time`] of the jump's time; the recording's values there
    /// are the second row's, those from that time on.
    pub index: usize,
    /// The first row's values, those just before the time, in column order.
    pub before: Vec<f64>,
    /// The 1-based lines of the two rows.
    pub lines: (usize, usize),
}

/// One named value column. Units are the file's, except TRC markers (m).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Column name as in the file (TRC: `<marker>.X`, `.Y`, `.Z`).
    pub name: String,
    /// One value per sample time; NaN where missing.
    pub values: Vec<f64>,
}

/// The file layouts [`Recording::read`] knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// OpenSim storage: header up to `endheader`, then names and rows (`.mot`, `.sto`).
    OpenSim,
    /// Marker trajectories (`.trc`).
    Trc,
    /// A header row with time first, then rows; tab, comma or whitespace separated
    /// (`.csv`, `.tsv`, `.txt`).
    Delimited,
}

impl Format {
    /// The format for a file name's extension (any case), if known.
    pub fn from_path(path: &Path) -> Option<Format> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "mot" | "sto" => Some(Format::OpenSim),
            "trc" => Some(Format::Trc),
            "csv" | "tsv" | "txt" => Some(Format::Delimited),
            _ => None,
        }
    }
}

impl Recording {
    /// Reads a recording, choosing the reader by extension: `.mot`/`.sto`
    /// (OpenSim), `.trc`, `.csv`/`.tsv`/`.txt` (delimited). Two rows at one time are
    /// an error (see [`Recording::read_with_jumps`]).
    pub fn read(path: &Path) -> Result<Recording, RecordingError> {
        without_jumps(Recording::read_with_jumps(path)?)
    }

    /// [`Recording::read`], with two rows at one time taken as a [`Jump`] there.
    pub fn read_with_jumps(path: &Path) -> Result<(Recording, Vec<Jump>), RecordingError> {
        let format = Format::from_path(path).ok_or_else(|| {
            RecordingError::new(
                path,
                "unknown recording type (expected .mot, .sto, .trc, .csv, .tsv or .txt)",
            )
        })?;
        let text = read_text(path, RECORDING_LIMIT)?;
        Recording::parse_with_jumps(&text, format, path)
    }

    /// Parses recording text in `format`; `source` is the file named in errors. Two rows
    /// at one time are an error.
    pub fn parse(text: &str, format: Format, source: &Path) -> Result<Recording, RecordingError> {
        without_jumps(Recording::parse_with_jumps(text, format, source)?)
    }

    /// [`Recording::parse`], with two rows at one time taken as a [`Jump`] there.
    pub fn parse_with_jumps(
        text: &str,
        format: Format,
        source: &Path,
    ) -> Result<(Recording, Vec<Jump>), RecordingError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        match format {
            Format::OpenSim => opensim::parse(text, source),
            Format::Trc => trc::parse(text, source),
            Format::Delimited => delimited::parse(text, source),
        }
    }

    /// The units of the values and where they come from, for a summary: a TRC's `Units`
    /// header (its markers are converted to m), OpenSim's `inDegrees` header, or neither
    /// (the values are taken as written, in SI, angles in rad: the harness's default).
    pub fn units_text(&self) -> String {
        let header = |key: &str| {
            self.metadata
                .iter()
                .find(|(name, _)| name.eq_ignore_ascii_case(key))
                .map(|(_, value)| value.as_str())
        };
        match (Format::from_path(&self.source), self.in_degrees) {
            (Some(Format::Trc), _) => format!(
                "markers in {} (header Units), converted to m",
                header("Units").unwrap_or("m")
            ),
            (_, Some(true)) => "angles in degrees (header inDegrees=yes), converted to rad where \
                                they feed a rad input; the rest as written, taken as SI"
                .to_owned(),
            (_, Some(false)) => {
                "as written, angles in rad (header inDegrees=no), taken as SI".to_owned()
            }
            (Some(Format::OpenSim), None) => "as written, taken as SI, angles in rad (default: \
                                               no inDegrees header)"
                .to_owned(),
            _ => "as written, taken as SI, angles in rad (default: the file has no unit header)"
                .to_owned(),
        }
    }

    /// Number of samples (rows).
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The values of the first column called `name` (exact match).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|column| column.name == name)
            .map(|column| column.values.as_slice())
    }

    /// The column names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|column| column.name.as_str())
    }

    /// Number of NaN (missing) samples in each column, in column order.
    pub fn nan_counts(&self) -> Vec<(&str, usize)> {
        self.columns
            .iter()
            .map(|column| {
                let missing = column.values.iter().filter(|value| value.is_nan()).count();
                (column.name.as_str(), missing)
            })
            .collect()
    }

    /// The decimal resolution the time column was written with (1e-4 s for
    /// `0.0017`, `0.0033`, …), if every time is a whole multiple of some
    /// 10^-k s with k ≤ 9.
    pub fn time_resolution(&self) -> Option<f64> {
        (0..=9).map(|k| 10f64.powi(-k)).find(|&step| {
            self.time.iter().all(|&t| {
                let units = t / step;
                (units - units.round()).abs() <= 1e-6
            })
        })
    }

    /// The sample rate in Hz, when the samples are uniform: every time lies
    /// within 1e-6 of a step, plus the printed [`time_resolution`], of the
    /// uniform grid from the first to the last time. (Each printed time, and
    /// so each end of the grid, is off by up to half the resolution.) The
    /// resolution counts only when it is at most a tenth of the step. So the
    /// 600 Hz GRF file, whose times are rounded to 4 decimals, gives 600.
    ///
    /// [`time_resolution`]: Recording::time_resolution
    pub fn sample_rate(&self) -> Option<f64> {
        let (&first, &last) = (self.time.first()?, self.time.last()?);
        let steps = self.time.len().checked_sub(1).filter(|&n| n > 0)? as f64;
        let step = (last - first) / steps;
        if !(step.is_finite() && step > 0.0) {
            return None;
        }
        // Rounding only excuses deviations when it is fine compared with the step.
        let rounding = self
            .time_resolution()
            .filter(|&resolution| resolution <= 0.1 * step)
            .unwrap_or(0.0);
        let tolerance = 1e-6 * step + rounding;
        let uniform = self
            .time
            .iter()
            .enumerate()
            .all(|(i, &t)| (t - (first + i as f64 * step)).abs() <= tolerance);
        uniform.then_some(1.0 / step)
    }

    /// The recording linearly interpolated onto `times` (s, any order).
    ///
    /// Times outside the recorded span are an error naming the file and span,
    /// except within half the printed [`time_resolution`] of an end (so
    /// OpenSim's `-0.0000005` start matches a file starting at `0`), where
    /// the end value is used.
    ///
    /// [`time_resolution`]: Recording::time_resolution
    pub fn resample(&self, times: &[f64]) -> Result<Recording, RecordingError> {
        self.resample_with_jumps(&[], times)
    }

    /// [`Recording::resample`] of a recording with `jumps` (its own, as read): a time
    /// before a jump's is interpolated towards the values just before it, one at it or
    /// after it from the values from then on.
    pub fn resample_with_jumps(
        &self,
        jumps: &[Jump],
        times: &[f64],
    ) -> Result<Recording, RecordingError> {
        let (Some(&first), Some(&last)) = (self.time.first(), self.time.last()) else {
            return Err(RecordingError::new(
                &self.source,
                "cannot resample: no samples",
            ));
        };
        let slack = (self.time_resolution().unwrap_or(0.0) / 2.0).max(1e-9 * (last - first));
        let mut positions = Vec::with_capacity(times.len());
        for &t in times {
            if !(t.is_finite() && t >= first - slack && t <= last + slack) {
                return Err(RecordingError::new(
                    &self.source,
                    format!(
                        "cannot resample at t = {t} s: outside the recording's span \
                         {first} s to {last} s"
                    ),
                )
                .in_column("time"));
            }
            let (i, weight) = self.bracket(t.clamp(first, last));
            // towards a jump: the values just before it
            let jump = (weight < 1.0)
                .then(|| jumps.binary_search_by_key(&(i + 1), |j| j.index).ok())
                .flatten();
            positions.push((i, weight, jump));
        }
        let columns = (self.columns.iter().enumerate())
            .map(|(c, column)| Column {
                name: column.name.clone(),
                values: positions
                    .iter()
                    .map(|&(i, weight, jump)| {
                        let before = jump.and_then(|j| jumps[j].before.get(c).copied());
                        interpolate(&column.values, i, weight, before)
                    })
                    .collect(),
            })
            .collect();
        Ok(Recording {
            source: self.source.clone(),
            time: times.to_vec(),
            columns,
            in_degrees: self.in_degrees,
            metadata: self.metadata.clone(),
        })
    }

    /// For `t` within the span: index `i` and weight `w` with
    /// t = (1 − w)·time\[i\] + w·time\[i + 1\].
    fn bracket(&self, t: f64) -> (usize, f64) {
        let upper = self.time.partition_point(|&sample| sample < t);
        if upper == 0 || self.time.len() < 2 {
            return (0, 0.0);
        }
        let i = (upper - 1).min(self.time.len() - 2);
        let (t0, t1) = (self.time[i], self.time[i + 1]);
        (i, ((t - t0) / (t1 - t0)).clamp(0.0, 1.0))
    }

    /// Renames (and scales) columns as `mapping` says: afterwards there is one
    /// column per mapping entry, named for its FMU variable, holding
    /// `value × scale + offset`, in mapping order; then the columns the mapping
    /// did not use, unless their name is one of the new ones. On error the
    /// recording is unchanged.
    ///
    /// An entry naming a column that is missing (or appears twice) is an error
    /// naming the mapping file, its line and the column.
    pub fn apply_mapping(&mut self, mapping: &Mapping) -> Result<(), RecordingError> {
        let mut used = vec![false; self.columns.len()];
        let mut mapped = Vec::with_capacity(mapping.entries.len() + self.columns.len());
        for entry in &mapping.entries {
            let mut matches = self
                .columns
                .iter()
                .enumerate()
                .filter(|(_, column)| column.name == entry.column);
            let error = |message: String| {
                RecordingError::new(&mapping.source, message)
                    .at_line(entry.line)
                    .in_column(entry.column.clone())
            };
            let Some((index, column)) = matches.next() else {
                return Err(error(format!(
                    "no such column in {} (for FMU variable '{}')",
                    self.source.display(),
                    entry.variable
                )));
            };
            if matches.next().is_some() {
                return Err(error(format!(
                    "ambiguous: {} has more than one column of that name",
                    self.source.display()
                )));
            }
            used[index] = true;
            mapped.push(Column {
                name: entry.variable.clone(),
                values: column.values.iter().map(|&v| entry.convert(v)).collect(),
            });
        }
        let rest: Vec<Column> = self
            .columns
            .iter()
            .zip(&used)
            .filter(|(column, &was_used)| !was_used && mapping.get(&column.name).is_none())
            .map(|(column, _)| column.clone())
            .collect();
        mapped.extend(rest);
        self.columns = mapped;
        Ok(())
    }
}

/// Linear interpolation between `values[i]` and `values[i + 1]` (or `upper`, the value
/// just before a jump at `i + 1`, in its place).
fn interpolate(values: &[f64], i: usize, weight: f64, upper: Option<f64>) -> f64 {
    let a = values.get(i).copied().unwrap_or(f64::NAN);
    if weight == 0.0 {
        return a;
    }
    let b = upper.unwrap_or_else(|| values.get(i + 1).copied().unwrap_or(f64::NAN));
    if weight == 1.0 {
        return b;
    }
    a + weight * (b - a)
}

/// `read`'s recording, or the error of its first jump: [`Recording::read`] and
/// [`Recording::parse`] take no two rows at one time.
fn without_jumps((recording, jumps): (Recording, Vec<Jump>)) -> Result<Recording, RecordingError> {
    match jumps.first() {
        None => Ok(recording),
        Some(jump) => Err(RecordingError::new(
            &recording.source,
            format!(
                "time {} repeats (lines {} and {})",
                recording.time[jump.index], jump.lines.0, jump.lines.1
            ),
        )
        .at_line(jump.lines.1)
        .in_column("time")),
    }
}

/// The most bytes of a recording (CSV, TSV, TRC, MOT, STO, EMG): 1 GiB, some ten million
/// rows.
pub const RECORDING_LIMIT: Limit = Limit::new("a recording", 1 << 30);

/// The file's text, a regular file of at most `limit` bytes; an error names the file (and
/// the line of invalid UTF-8).
pub(crate) fn read_text(path: &Path, limit: Limit) -> Result<String, RecordingError> {
    harness_base::input_file::read_text(path, limit).map_err(|e| {
        let error = RecordingError::new(path, e.reason);
        match e.line {
            Some(line) => error.at_line(line),
            None => error,
        }
    })
}
