//! The FMU start-value file a fit writes and `harness run --start-values` reads.
//!
//! Format (also valid TOML; [`read_assignments`] is its one reader, which
//! `harness::run::Setting::read_file` uses too):
//! one `name = value` per line, the name an FMU variable, `#` starting a comment
//! (outside double quotes), blank lines ignored, each name at most once. Values are SI; Reals are written
//! with Rust's shortest round-trip formatting (`{:?}`, always with a `.` or an
//! exponent), Integers and Enumerations as integers (an Enumeration may also be
//! given by its item name, in double quotes). The fit writes, in this order:
//!
//! ```text
//! preset = 1                           # custom: the values below, not a thesis preset
//! drive = 1                            # force (tendon.forceIn drives the unit)
//! muscle.b = 11300.0                   # N.s/m (11.3 N.s/mm)
//! muscle.k2 = 284000.0                 # N/m (284 N/mm)
//! tendon.alpha = 1
//! tendon.k1 = 51000.0                  # N/m (51 N/mm)
//! ```

use super::error::FitError;
use super::model::UnitParameters;
use crate::assignments::read_assignments;
use achilles_model::names;
use achilles_model::Drive;
use std::path::Path;

/// A start value as written.
#[derive(Debug, Clone, PartialEq)]
pub enum StartValue {
    /// A number with a `.` or an exponent (`1130.0`, `5.1e4`), or `inf`/`nan` spelled out.
    Real(f64),
    /// A whole number (`1`, `-3`): an Integer or Enumeration, or a Real that happens to be whole.
    Integer(i64),
    /// `true` or `false`.
    Boolean(bool),
    /// Anything else, e.g. a quoted Enumeration item name (`"force"`), quotes removed.
    Text(String),
}

impl StartValue {
    /// The value as a Real, for Real and Integer values.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            StartValue::Real(v) => Some(*v),
            StartValue::Integer(v) => Some(*v as f64),
            _ => None,
        }
    }

    /// The value as an Integer, for Integer values and whole Reals.
    pub fn as_i32(&self) -> Option<i32> {
        match self {
            StartValue::Integer(v) => i32::try_from(*v).ok(),
            StartValue::Real(v) if v.fract() == 0.0 && v.abs() <= i32::MAX as f64 => {
                Some(*v as i32)
            }
            _ => None,
        }
    }

    /// The value as it is written in the file.
    pub fn to_text(&self) -> String {
        match self {
            StartValue::Real(v) => format!("{v:?}"),
            StartValue::Integer(v) => v.to_string(),
            StartValue::Boolean(v) => v.to_string(),
            StartValue::Text(v) => format!("\"{v}\""),
        }
    }

    fn parse(text: &str) -> StartValue {
        if let Some(inner) = text.strip_prefix('"').and_then(|t| t.strip_suffix('"')) {
            return StartValue::Text(inner.to_owned());
        }
        match text {
            "true" => return StartValue::Boolean(true),
            "false" => return StartValue::Boolean(false),
            _ => {}
        }
        if let Ok(v) = text.parse::<i64>() {
            return StartValue::Integer(v);
        }
        match text.parse::<f64>() {
            Ok(v) => StartValue::Real(v),
            Err(_) => StartValue::Text(text.to_owned()),
        }
    }
}

/// One line of a start-value file: name, value, and a comment.
#[derive(Debug, Clone, PartialEq)]
pub struct StartValueLine {
    pub name: String,
    pub value: StartValue,
    pub comment: Option<String>,
}

/// Writes `lines` after `header` comment lines (each prefixed with `# `).
pub fn write_start_values(
    path: &Path,
    header: &[String],
    lines: &[StartValueLine],
) -> Result<(), FitError> {
    let mut text = String::new();
    for h in header {
        text.push_str(&format!("# {h}\n"));
    }
    for line in lines {
        let assignment = format!("{} = {}", line.name, line.value.to_text());
        match &line.comment {
            Some(c) => text.push_str(&format!("{assignment:<36} # {c}\n")),
            None => text.push_str(&format!("{assignment}\n")),
        }
    }
    std::fs::write(path, text).map_err(|e| FitError::File {
        path: path.display().to_string(),
        message: format!("cannot write: {e}"),
    })
}

/// Reads a start-value file into typed values ([`read_assignments`]: errors
/// name the file and the 1-based line; a name given twice is an error).
pub fn read_start_values(path: &Path) -> Result<Vec<(String, StartValue)>, FitError> {
    let assignments = read_assignments(path).map_err(|e| FitError::File {
        path: e.origin,
        message: e.message,
    })?;
    Ok(assignments
        .into_iter()
        .map(|a| {
            let value = StartValue::parse(&a.value);
            (a.name, value)
        })
        .collect())
}

/// The start-value lines for parameter set `p` with `drive` (see the module documentation).
pub fn start_value_lines(p: &UnitParameters, drive: Drive) -> Vec<StartValueLine> {
    let real = |name: &str, v: f64, unit: &str, display: &str| StartValueLine {
        name: name.to_owned(),
        value: StartValue::Real(v),
        comment: Some(format!("{unit} ({:.6} {display})", v * 1e-3)),
    };
    vec![
        StartValueLine {
            name: names::PRESET.into(),
            value: StartValue::Integer(1),
            comment: Some("custom: the values below, not a thesis preset".into()),
        },
        StartValueLine {
            name: names::DRIVE.into(),
            value: StartValue::Integer(match drive {
                Drive::Force => 1,
                Drive::Length => 2,
            }),
            comment: Some(match drive {
                Drive::Force => "force (tendon.forceIn drives the unit)".into(),
                Drive::Length => "length (mtu.lengthChange drives the unit)".into(),
            }),
        },
        real(names::MUSCLE_B, p.b, "N.s/m", "N.s/mm"),
        real(names::MUSCLE_K2, p.k2, "N/m", "N/mm"),
        StartValueLine {
            name: names::TENDON_ALPHA.into(),
            value: StartValue::Integer(p.alpha.as_int().into()),
            comment: Some("tendon law F = k1·δref·(δ/δref)^α, δref = 1 mm".into()),
        },
        real(names::TENDON_K1, p.k1, "N/m", "N/mm"),
    ]
}
