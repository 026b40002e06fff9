//! `harness emg FILE --channel NAME...`: raw EMG channels of a C3D file (analogs, scaled
//! as the reader scales them) or of a recording (`.sto`, `.mot`, `.csv`, ... columns)
//! through [`emg_envelope`], written as a CSV with `time` first and one column per
//! channel (named as the channel), which `harness run --input` reads and a mapping
//! feeds to an FMU input.

use crate::names::close_names;
use crate::recordings::Recording;
use crate::run::lab::{is_c3d, read_c3d};
use crate::signal::{emg_envelope, EmgOptions, Envelope, Normalisation, SignalError};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `harness emg` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct EmgConfig {
    /// A `.c3d` (or a `.zip` of one) or a recording.
    pub input: PathBuf,
    /// Channel labels (C3D `ANALOG:LABELS`) or column names, exact.
    pub channels: Vec<String>,
    /// The filters, and [`Normalisation::None`] or [`Normalisation::Peak`] for every channel.
    pub options: EmgOptions,
    /// MVC values (raw unit): one for every channel, or one per channel in order.
    /// Overrides `options.normalisation` when given.
    pub mvc: Vec<f64>,
    /// Clamp the envelope to 0–1 after normalising (for an excitation input): the
    /// low-pass undershoots below 0 next to bursts, and a dynamic contraction can exceed
    /// its MVC.
    pub clamp: bool,
    /// The envelope CSV to write.
    pub output: PathBuf,
}

/// One processed channel.
#[derive(Debug, Clone, PartialEq)]
pub struct EmgChannel {
    /// Its label or column name.
    pub name: String,
    /// The unit of the raw signal (C3D `ANALOG:UNITS`; empty when unknown).
    pub unit: String,
    /// How it was normalised.
    pub normalisation: Normalisation,
    /// The envelope (clamped to 0–1 when asked).
    pub envelope: Envelope,
    /// Samples below 0 and above 1 before clamping (both 0 when not asked to clamp).
    pub clamped: (usize, usize),
}

/// What `harness emg` did.
#[derive(Debug, Clone, PartialEq)]
pub struct EmgResult {
    /// The file read (a C3D inside a zip as `archive.zip/entry.c3d`).
    pub source: PathBuf,
    /// Sample times, s (a C3D's from the start of its recording, frame 1 at 0 s).
    pub time: Vec<f64>,
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// The channels, in the order asked.
    pub channels: Vec<EmgChannel>,
    /// The options used.
    pub options: EmgOptions,
}

/// Raw channels read from a file.
struct Raw {
    source: PathBuf,
    time: Vec<f64>,
    rate: f64,
    /// (name, unit, values)
    channels: Vec<(String, String, Vec<f64>)>,
}

/// Reads the channels, processes them and writes the envelope CSV.
pub fn run(config: &EmgConfig) -> Result<EmgResult, String> {
    if config.channels.is_empty() {
        return Err("give at least one --channel".into());
    }
    let normalisations = normalisations(config)?;
    let raw = read_raw(&config.input, &config.channels)?;
    let mut channels = Vec::with_capacity(raw.channels.len());
    for ((name, unit, values), normalisation) in raw.channels.into_iter().zip(normalisations) {
        let options = EmgOptions {
            normalisation,
            ..config.options
        };
        let mut envelope = emg_envelope(&values, raw.rate, &options).map_err(|e| {
            let place = format!("{}: channel '{name}'", raw.source.display());
            match e {
                SignalError::NonFinite { index } => format!(
                    "{place}: sample {index} (t = {} s) is {}; the EMG filters need every \
                     sample",
                    raw.time.get(index).copied().unwrap_or(f64::NAN),
                    values.get(index).copied().unwrap_or(f64::NAN)
                ),
                SignalError::TooFewSamples { needed, got } => format!(
                    "{place}: {got} samples, but the filters pad each end with {} and need \
                     at least {needed}",
                    needed - 1
                ),
                other => format!("{place}: {other}"),
            }
        })?;
        let mut clamped = (0, 0);
        if config.clamp {
            for v in &mut envelope.values {
                if *v < 0.0 {
                    clamped.0 += 1;
                } else if *v > 1.0 {
                    clamped.1 += 1;
                }
                *v = v.clamp(0.0, 1.0);
            }
        }
        channels.push(EmgChannel {
            name,
            unit,
            normalisation,
            envelope,
            clamped,
        });
    }
    let result = EmgResult {
        source: raw.source,
        time: raw.time,
        sample_rate: raw.rate,
        channels,
        options: config.options,
    };
    write_csv(&result, &config.output)?;
    Ok(result)
}

/// Each channel's normalisation.
fn normalisations(config: &EmgConfig) -> Result<Vec<Normalisation>, String> {
    let n = config.channels.len();
    let mvc = match config.mvc.as_slice() {
        [] => return Ok(vec![config.options.normalisation; n]),
        [one] => vec![*one; n],
        many if many.len() == n => many.to_vec(),
        many => {
            return Err(format!(
                "{} --mvc values for {n} channels: give one for all, or one per --channel",
                many.len()
            ))
        }
    };
    if let Some((name, value)) = config
        .channels
        .iter()
        .zip(&mvc)
        .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        return Err(format!(
            "--mvc {value} for channel '{name}': an MVC must be a positive number (the \
             envelope of a maximum contraction, in the raw signal's unit)"
        ));
    }
    Ok(mvc.into_iter().map(Normalisation::Mvc).collect())
}

/// The named channels of a C3D file's analogs or of a recording's columns.
fn read_raw(path: &Path, names: &[String]) -> Result<Raw, String> {
    if is_c3d(path) {
        let c3d = read_c3d(path)?;
        let analogs = &c3d.analogs;
        let mut channels = Vec::with_capacity(names.len());
        for name in names {
            let found: Vec<usize> = (0..analogs.labels.len())
                .filter(|&c| analogs.labels[c] == *name)
                .collect();
            let c = match found.as_slice() {
                [c] => *c,
                [] => {
                    return Err(missing(
                        &c3d.source,
                        name,
                        "analog channel",
                        &analogs
                            .labels
                            .iter()
                            .map(String::as_str)
                            .collect::<Vec<_>>(),
                    ))
                }
                _ => {
                    return Err(format!(
                        "{}: {} analog channels are labelled '{name}'",
                        c3d.source.display(),
                        found.len()
                    ))
                }
            };
            let unit = analogs.units.get(c).cloned().unwrap_or_default();
            let values = c3d
                .analog_channel(c, "an EMG channel")
                .map_err(|e| e.to_string())?;
            channels.push((name.clone(), unit, values));
        }
        let time = (0..analogs.samples()).map(|s| c3d.analog_time(s)).collect();
        return Ok(Raw {
            source: c3d.source.clone(),
            time,
            rate: analogs.rate_hz,
            channels,
        });
    }
    let recording = Recording::read(path).map_err(|e| e.to_string())?;
    let rate = recording.sample_rate().ok_or_else(|| {
        format!(
            "{}: the times are not uniformly spaced; the EMG filters need one sample rate",
            path.display()
        )
    })?;
    let mut channels = Vec::with_capacity(names.len());
    for name in names {
        let values = recording
            .column(name)
            .ok_or_else(|| missing(path, name, "column", &recording.names().collect::<Vec<_>>()))?;
        channels.push((name.clone(), String::new(), values.to_vec()));
    }
    Ok(Raw {
        source: path.to_path_buf(),
        time: recording.time,
        rate,
        channels,
    })
}

/// "no analog channel 'X'; close names: ..." (or the first few names when none is close).
fn missing(path: &Path, name: &str, what: &str, names: &[&str]) -> String {
    let close = close_names(name, names.iter().copied());
    let (label, listed) = if close.is_empty() {
        let first: Vec<String> = names.iter().take(8).map(|n| n.to_string()).collect();
        ("the first ones are", first)
    } else {
        ("close names", close)
    };
    format!(
        "{}: no {what} '{name}'; {label}: {}",
        path.display(),
        listed
            .iter()
            .map(|n| format!("'{n}'"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The envelope CSV: `time`, then one column per channel; numbers in the shortest form
/// that reads back to the same f64.
fn write_csv(result: &EmgResult, path: &Path) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let fail = |e: csv::Error| format!("{}: {e}", path.display());
    let mut writer = csv::Writer::from_path(path).map_err(fail)?;
    let mut header = vec!["time".to_string()];
    header.extend(result.channels.iter().map(|c| c.name.clone()));
    writer.write_record(&header).map_err(fail)?;
    for (k, t) in result.time.iter().enumerate() {
        let mut row = vec![format!("{t}")];
        row.extend(
            result
                .channels
                .iter()
                .map(|c| format!("{}", c.envelope.values[k])),
        );
        writer.write_record(&row).map_err(fail)?;
    }
    writer
        .flush()
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// What was done, for the terminal.
pub fn summary_text(result: &EmgResult) -> String {
    let o = &result.options;
    let mut text = String::new();
    let (first, last) = (
        result.time.first().copied().unwrap_or(f64::NAN),
        result.time.last().copied().unwrap_or(f64::NAN),
    );
    let _ = writeln!(
        text,
        "{}: {} channel(s), {} samples at {} Hz ({first} s to {last} s)",
        result.source.display(),
        result.channels.len(),
        result.time.len(),
        result.sample_rate
    );
    let band = match o.band {
        Some((low, high)) => format!(
            "band-pass {low}-{high} Hz (Butterworth N = {}, {} poles)",
            o.band_order,
            2 * o.band_order
        ),
        None => "no band-pass".into(),
    };
    let _ = writeln!(
        text,
        "{band}, full-wave rectified, low-pass {} Hz (Butterworth N = {}); each filter run \
         forward and backward (zero lag, as scipy's sosfiltfilt)",
        o.envelope_hz, o.envelope_order
    );
    for c in &result.channels {
        let unit = if c.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", c.unit)
        };
        let peak = c.envelope.values[c.envelope.peak_index];
        let at = result.time[c.envelope.peak_index];
        let scale = match c.normalisation {
            Normalisation::None => format!("peak {peak}{unit} at {at} s"),
            Normalisation::Mvc(mvc) => {
                format!("MVC {mvc}{unit}; peak {peak:.4} of MVC at {at} s")
            }
            Normalisation::Peak => {
                format!("divided by its peak {}{unit} at {at} s", c.envelope.divisor)
            }
        };
        let clamped = match c.clamped {
            (0, 0) => String::new(),
            (below, above) => format!("; clamped to 0-1: {below} samples below, {above} above"),
        };
        let _ = writeln!(text, "  {}: {scale}{clamped}", c.name);
    }
    text
}
