//! OpenSim storage files (`.mot`, `.sto`): header lines up to `endheader`, then a
//! row of column names (`time` first) and numeric rows, tab- or space-separated.
//!
//! Header lines `key=value` (and the old `datacolumns N` / `datarows N` form)
//! are kept as metadata; `inDegrees` sets [`Recording::in_degrees`], and `nRows` is
//! checked against the data. `nColumns` must be a count but is not checked: OpenSim leaves
//! it stale when a tool drops columns (example3DWalking's `coordinates.sto`, IK then RRA,
//! says `nColumns=40` over 32 columns, and Moco's example reads it), and every data row is
//! checked against the column-name row anyway.

use std::path::Path;

use super::table::{self, Delimiter, LineCursor, TableBuilder};
use super::{Jump, Recording, RecordingError};

/// A header count (`nRows`, `nColumns`) and the line it was on.
struct Count {
    key: String,
    value: usize,
    line: usize,
}

/// Reads the text of an OpenSim `.mot`/`.sto` file; `path` is used in errors.
pub(crate) fn parse(text: &str, path: &Path) -> Result<(Recording, Vec<Jump>), RecordingError> {
    let mut cursor = LineCursor::new(text);
    let header = header(&mut cursor, path)?;
    let Some((names_line, names_text)) = cursor.next_nonblank() else {
        return Err(
            RecordingError::new(path, "no column-name row after 'endheader'")
                .at_line(cursor.line()),
        );
    };
    let delimiter = Delimiter::tab_or_whitespace(names_text);
    let cells = table::split_line(names_text, delimiter);
    let names = table::header_names(path, names_line, &cells)?;
    if names.is_empty() {
        return Err(RecordingError::new(path, "the column-name row is empty").at_line(names_line));
    }
    table::time_first(path, names_line, &names, |n| n.eq_ignore_ascii_case("time"))?;
    let mut builder = TableBuilder::new(path, 1, names[1..].to_vec());
    let last_line = builder.read_rest(&cursor, delimiter, names_line)?;
    if let Some(expected) = &header.rows {
        if expected.value != builder.rows() {
            return Err(RecordingError::new(
                path,
                format!(
                    "header says {}={} but the file has {} data rows",
                    expected.key,
                    expected.value,
                    builder.rows()
                ),
            )
            .at_line(expected.line));
        }
    }
    builder.into_recording(last_line, header.in_degrees, header.metadata)
}

/// What the header lines up to `endheader` say.
struct Header {
    metadata: Vec<(String, String)>,
    in_degrees: Option<bool>,
    /// `nRows` (or `datarows`).
    rows: Option<Count>,
}

/// Reads the header lines through `endheader`: `key=value` pairs (a first line without
/// `=` is the title), `inDegrees` and the counts checked for form.
fn header(cursor: &mut LineCursor, path: &Path) -> Result<Header, RecordingError> {
    let mut header = Header {
        metadata: Vec::new(),
        in_degrees: None,
        rows: None,
    };
    let mut saw_any = false;
    loop {
        let Some((line, content)) = cursor.next_line() else {
            return Err(if saw_any {
                RecordingError::new(path, "truncated header: no 'endheader' line")
                    .at_line(cursor.line())
            } else {
                RecordingError::new(path, "file is empty")
            });
        };
        let content = content.trim();
        saw_any |= !content.is_empty();
        if content.eq_ignore_ascii_case("endheader") {
            return Ok(header);
        }
        let Some((key, value)) = key_value(content) else {
            if line == 1 && !content.is_empty() {
                header
                    .metadata
                    .push(("title".to_string(), content.to_string()));
            }
            continue;
        };
        match key.to_ascii_lowercase().as_str() {
            "indegrees" => header.in_degrees = Some(yes_no(path, line, &key, &value)?),
            "nrows" | "datarows" => header.rows = Some(count(path, line, &key, &value)?),
            // Stale counts are common (see above); a malformed one is still refused.
            "ncolumns" | "datacolumns" => {
                count(path, line, &key, &value)?;
            }
            _ => {}
        }
        header.metadata.push((key, value));
    }
}

/// `key=value`, or the old `datarows 1501` form, trimmed.
fn key_value(line: &str) -> Option<(String, String)> {
    if let Some((key, value)) = line.split_once('=') {
        let key = key.trim();
        if !key.is_empty() {
            return Some((key.to_string(), value.trim().to_string()));
        }
    }
    let mut words = line.split_whitespace();
    let key = words.next()?;
    let value = words.next()?;
    let old_key = ["datarows", "datacolumns"]
        .iter()
        .any(|known| key.eq_ignore_ascii_case(known));
    (old_key && words.next().is_none()).then(|| (key.to_string(), value.to_string()))
}

fn yes_no(path: &Path, line: usize, key: &str, value: &str) -> Result<bool, RecordingError> {
    match value.to_ascii_lowercase().as_str() {
        "yes" | "true" => Ok(true),
        "no" | "false" => Ok(false),
        _ => Err(RecordingError::new(
            path,
            format!("{key} must be yes or no, not '{}'", table::shorten(value)),
        )
        .at_line(line)),
    }
}

fn count(path: &Path, line: usize, key: &str, value: &str) -> Result<Count, RecordingError> {
    let parsed = value.parse::<usize>().map_err(|_| {
        RecordingError::new(
            path,
            format!(
                "{key} must be a whole number, not '{}'",
                table::shorten(value)
            ),
        )
        .at_line(line)
    })?;
    Ok(Count {
        key: key.to_string(),
        value: parsed,
        line,
    })
}
