//! Which recording column feeds which FMU variable, read from a small TOML file:
//!
//! ```toml
//! [columns]
//! "grf.x" = "ground_force_vx"                     # FMU variable = recording column
//! "cop.x" = { column = "ground_force_px" }
//! "foot.angle" = { column = "ankle_angle_r", scale = 0.017453292519943295 }
//! "foot.y" = { column = "R.Heel.Y", offset = -0.05 }
//! ```
//!
//! The FMU value is `recording value × scale + offset` (scale 1 and offset 0
//! when not given).

use harness_base::input_file::{Limit, HAND_WRITTEN_BYTES};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::{Spanned, Value};

use super::RecordingError;

/// Recording-column → FMU-variable assignments, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Mapping {
    /// The mapping file (named in errors).
    pub source: PathBuf,
    /// One entry per FMU variable, in the order of the file.
    pub entries: Vec<MappingEntry>,
}

/// One FMU variable fed from one recording column.
#[derive(Debug, Clone, PartialEq)]
pub struct MappingEntry {
    /// FMU variable name (the TOML key).
    pub variable: String,
    /// Recording column name.
    pub column: String,
    /// Factor applied to the recording values (1 when not given).
    pub scale: f64,
    /// Added after scaling, in the FMU variable's unit (0 when not given).
    pub offset: f64,
    /// 1-based line of the entry in the mapping file.
    pub line: usize,
}

impl MappingEntry {
    /// The FMU value for one recording value: `value × scale + offset`.
    pub fn convert(&self, value: f64) -> f64 {
        value * self.scale + self.offset
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMapping {
    columns: Option<BTreeMap<Spanned<String>, Spanned<Value>>>,
}

impl Mapping {
    /// Reads a mapping file.
    pub fn read(path: &Path) -> Result<Mapping, RecordingError> {
        let limit = Limit::new("a mapping file", HAND_WRITTEN_BYTES);
        let text = super::read_text(path, limit)?;
        Mapping::parse(&text, path)
    }

    /// Parses mapping text; `source` is the file named in errors.
    pub fn parse(text: &str, source: &Path) -> Result<Mapping, RecordingError> {
        let raw: RawMapping = toml::from_str(text).map_err(|error| {
            let message = error.message().trim().to_string();
            let error_at = RecordingError::new(source, message);
            match error.span() {
                Some(span) => error_at.at_line(line_of(text, span.start)),
                None => error_at,
            }
        })?;
        let Some(columns) = raw.columns else {
            return Err(RecordingError::new(source, "missing [columns] table"));
        };
        let mut entries = columns
            .into_iter()
            .map(|(variable, value)| {
                let line = line_of(text, variable.span().start);
                entry(source, line, variable.into_inner(), value.into_inner())
            })
            .collect::<Result<Vec<_>, _>>()?;
        entries.sort_by_key(|entry| entry.line);
        Ok(Mapping {
            source: source.to_path_buf(),
            entries,
        })
    }

    /// The entry for FMU variable `variable`.
    pub fn get(&self, variable: &str) -> Option<&MappingEntry> {
        self.entries.iter().find(|entry| entry.variable == variable)
    }
}

/// Interprets one `variable = ...` value.
fn entry(
    source: &Path,
    line: usize,
    variable: String,
    value: Value,
) -> Result<MappingEntry, RecordingError> {
    let error = |message: String| {
        RecordingError::new(source, message)
            .at_line(line)
            .in_column(variable.clone())
    };
    let (column, scale, offset) = match value {
        Value::String(column) => (column, 1.0, 0.0),
        Value::Table(table) => {
            let mut column = None;
            let mut scale = 1.0;
            let mut offset = 0.0;
            for (key, value) in table {
                match (key.as_str(), value) {
                    ("column", Value::String(name)) => column = Some(name),
                    ("scale", value) => {
                        scale = number(&value).ok_or_else(|| {
                            error(format!(
                                "scale must be a finite number, not {}",
                                describe(&value)
                            ))
                        })?
                    }
                    ("offset", value) => {
                        offset = number(&value).ok_or_else(|| {
                            error(format!(
                                "offset must be a finite number, not {}",
                                describe(&value)
                            ))
                        })?
                    }
                    ("column", value) => {
                        return Err(error(format!(
                            "column must be a string, not {}",
                            describe(&value)
                        )))
                    }
                    (key, _) => {
                        return Err(error(format!(
                            "unknown key '{key}' (expected column, scale, offset; \
                             quote variable names that contain dots: \"{variable}.{key}\" = ...)"
                        )))
                    }
                }
            }
            let column = column.ok_or_else(|| error("missing 'column = \"...\"'".into()))?;
            (column, scale, offset)
        }
        other => {
            return Err(error(format!(
                "expected a column name or {{ column = \"...\", scale = ..., offset = ... }}, \
                 not {}",
                describe(&other)
            )))
        }
    };
    if column.is_empty() {
        return Err(error("the column name is empty".into()));
    }
    Ok(MappingEntry {
        variable,
        column,
        scale,
        offset,
        line,
    })
}

/// A TOML value in words for messages: the number itself, or its type.
fn describe(value: &Value) -> String {
    match value {
        Value::Float(number) => number.to_string(),
        Value::Integer(number) => number.to_string(),
        other => format!("a {}", other.type_str()),
    }
}

/// A finite TOML float or integer.
fn number(value: &Value) -> Option<f64> {
    let number = match value {
        Value::Float(number) => *number,
        // Integers in mapping files are small; the conversion is exact below 2^53.
        Value::Integer(number) => *number as f64,
        _ => return None,
    };
    number.is_finite().then_some(number)
}

/// 1-based line of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    1 + text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}
