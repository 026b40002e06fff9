//! Marker trajectories in the TRC layout:
//!
//! ```text
//! PathFileType  4  (X/Y/Z)  file.trc
//! DataRate  CameraRate  NumFrames  NumMarkers  Units  ...
//! 60.00     60.00       151        41          mm     ...
//! Frame#  Time  R.ASIS        L.ASIS        ...
//!               X1  Y1  Z1    X2  Y2  Z2    ...
//! 1       0.000 617.2 1055.3 170.8 ...
//! ```
//!
//! Each marker becomes three columns `<marker>.X`, `<marker>.Y`, `<marker>.Z`
//! in metres, whatever the file's `Units` (mm, cm or m). Empty cells (marker
//! not seen) are NaN.
//!
//! A file without `Units` is refused rather than taken as mm (or inferred): a wrong
//! guess scales every marker by 10 or 1000 and still gives a plausible-looking run.
//! Inference from the marker spread cannot separate cm from mm (a 1.8 m subject spans
//! 180 cm or 1800 mm; a foot's three markers span 20 cm or 200 mm), and the fix, a
//! `Units` key on the header lines, takes the user a minute.

use std::path::Path;

use super::table::{self, Delimiter, LineCursor, TableBuilder};
use super::{Recording, RecordingError};

/// Reads the text of a `.trc` file; `path` is used in errors.
pub(crate) fn parse(text: &str, path: &Path) -> Result<Recording, RecordingError> {
    let mut cursor = LineCursor::new(text);
    let truncated = |cursor: &LineCursor, what: &str| {
        RecordingError::new(path, format!("truncated header: no {what}")).at_line(cursor.line())
    };

    let Some((first, path_line)) = cursor.next_line() else {
        return Err(RecordingError::new(path, "file is empty"));
    };
    if !path_line.trim_start().starts_with("PathFileType") {
        return Err(RecordingError::new(
            path,
            "not a TRC file: the first line should start with 'PathFileType'",
        )
        .at_line(first));
    }
    let (Some((keys_line, keys)), Some((values_line, values))) =
        (cursor.next_line(), cursor.next_line())
    else {
        return Err(truncated(&cursor, "DataRate/NumFrames/Units lines"));
    };
    let delimiter = match Delimiter::detect(keys) {
        Delimiter::Tab => Delimiter::Tab,
        _ => Delimiter::Whitespace,
    };
    let keys = table::trim_trailing_empty(&table::split_line(keys, delimiter)).to_vec();
    let mut values = table::split_line(values, delimiter);
    // Some writers pad the value line with double tabs (OpenSim's example3DWalking
    // markers_walk.trc: `100.0\t\t100.0\t\t238 ...`): when dropping the empty cells
    // leaves one value per key, those are the values.
    if values.len() != keys.len() && values.iter().filter(|v| !v.is_empty()).count() == keys.len() {
        values.retain(|v| !v.is_empty());
    }
    if values.len() < keys.len() {
        return Err(RecordingError::new(
            path,
            format!(
                "{} header values for the {} keys on line {keys_line}",
                values.len(),
                keys.len()
            ),
        )
        .at_line(values_line));
    }
    let metadata: Vec<(String, String)> = keys.into_iter().zip(values).collect();
    let lookup = |key: &str| {
        metadata
            .iter()
            .find(|(name, _)| name.eq_ignore_ascii_case(key))
            .map(|(_, value)| value.as_str())
    };
    let header_error = |key: &str, message: String| {
        RecordingError::new(path, message)
            .at_line(values_line)
            .in_column(key)
    };
    let whole = |key: &str| -> Result<Option<usize>, RecordingError> {
        lookup(key)
            .map(|value| {
                value.parse::<usize>().map_err(|_| {
                    header_error(
                        key,
                        format!("must be a whole number, not '{}'", table::shorten(value)),
                    )
                })
            })
            .transpose()
    };
    let frames = whole("NumFrames")?;
    let markers = whole("NumMarkers")?;
    let Some(units) = lookup("Units") else {
        return Err(RecordingError::new(
            path,
            format!(
                "no Units in the header (line {keys_line}): the markers could be in mm, cm \
                 or m, a factor of 10 or 1000 the harness will not guess; add Units to \
                 line {keys_line} and its value (mm, cm or m) to line {values_line}"
            ),
        )
        .at_line(keys_line)
        .in_column("Units"));
    };
    let scale = match units.to_ascii_lowercase().as_str() {
        "mm" => 1e-3,
        "cm" => 1e-2,
        "m" => 1.0,
        _ => {
            return Err(header_error(
                "Units",
                format!(
                    "unknown units '{}' (expected mm, cm or m)",
                    table::shorten(units)
                ),
            ))
        }
    };

    let Some((names_line, names_text)) = cursor.next_line() else {
        return Err(truncated(&cursor, "marker-name line (Frame# Time ...)"));
    };
    let cells = table::split_line(names_text, delimiter);
    let lead_ok = cells.len() >= 2
        && cells[0].eq_ignore_ascii_case("Frame#")
        && table::is_time_name(&cells[1]);
    if !lead_ok {
        return Err(RecordingError::new(
            path,
            "missing time column: the marker-name line should start with 'Frame#' and 'Time'",
        )
        .at_line(names_line));
    }
    let marker_names: Vec<&str> = cells[2..]
        .iter()
        .map(String::as_str)
        .filter(|name| !name.is_empty())
        .collect();
    if let Some(expected) = markers {
        if expected != marker_names.len() {
            return Err(RecordingError::new(
                path,
                format!(
                    "header says NumMarkers={expected} (line {values_line}) but line \
                     {names_line} names {} markers",
                    marker_names.len()
                ),
            )
            .at_line(names_line));
        }
    }
    if cursor.next_line().is_none() {
        return Err(truncated(&cursor, "X1 Y1 Z1 ... line"));
    }

    let names: Vec<String> = marker_names
        .iter()
        .flat_map(|marker| ["X", "Y", "Z"].map(|axis| format!("{marker}.{axis}")))
        .collect();
    let mut builder = TableBuilder::new(path, 2, names).with_scale(scale);
    let (body, first_line) = cursor.rest();
    let mut last_line = names_line;
    table::rows(path, body, first_line, delimiter, |line, cells| {
        last_line = line;
        builder.push(line, cells)
    })?;
    if let Some(expected) = frames {
        if expected != builder.rows() {
            return Err(header_error(
                "NumFrames",
                format!(
                    "header says NumFrames={expected} but the file has {} frames",
                    builder.rows()
                ),
            ));
        }
    }
    let (time, columns) = builder.finish(last_line)?;
    Ok(Recording {
        source: path.to_path_buf(),
        time,
        columns,
        in_degrees: None,
        metadata,
    })
}
