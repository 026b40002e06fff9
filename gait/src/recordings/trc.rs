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
use super::{Jump, Recording, RecordingError};

/// Reads the text of a `.trc` file; `path` is used in errors.
pub(crate) fn parse(text: &str, path: &Path) -> Result<(Recording, Vec<Jump>), RecordingError> {
    let mut cursor = LineCursor::new(text);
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
    let header = Header::read(&mut cursor, path)?;
    let (names_line, markers) = marker_names(&mut cursor, &header, path)?;
    if cursor.next_line().is_none() {
        return Err(truncated(path, &cursor, "X1 Y1 Z1 ... line"));
    }
    let names: Vec<String> = markers
        .iter()
        .flat_map(|marker| ["X", "Y", "Z"].map(|axis| format!("{marker}.{axis}")))
        .collect();
    let mut builder = TableBuilder::new(path, 2, names).with_scale(header.scale);
    let last_line = builder.read_rest(&cursor, header.delimiter, names_line)?;
    if let Some(expected) = header.frames {
        if expected != builder.rows() {
            return Err(header.error(
                path,
                "NumFrames",
                format!(
                    "header says NumFrames={expected} but the file has {} frames",
                    builder.rows()
                ),
            ));
        }
    }
    builder.into_recording(last_line, None, header.metadata)
}

fn truncated(path: &Path, cursor: &LineCursor, what: &str) -> RecordingError {
    RecordingError::new(path, format!("truncated header: no {what}")).at_line(cursor.line())
}

/// The header's key and value lines (`DataRate CameraRate NumFrames NumMarkers Units …`).
struct Header {
    delimiter: Delimiter,
    keys_line: usize,
    values_line: usize,
    /// The keys and their values, in file order.
    metadata: Vec<(String, String)>,
    /// NumFrames and NumMarkers, when given.
    frames: Option<usize>,
    markers: Option<usize>,
    /// Units to metres.
    scale: f64,
}

impl Header {
    /// Reads the key and value lines and checks NumFrames, NumMarkers and Units.
    fn read(cursor: &mut LineCursor, path: &Path) -> Result<Header, RecordingError> {
        let (Some((keys_line, keys)), Some((values_line, values))) =
            (cursor.next_line(), cursor.next_line())
        else {
            return Err(truncated(path, cursor, "DataRate/NumFrames/Units lines"));
        };
        let delimiter = Delimiter::tab_or_whitespace(keys);
        let keys = table::trim_trailing_empty(&table::split_line(keys, delimiter)).to_vec();
        let mut values = table::split_line(values, delimiter);
        // Some writers pad the value line with double tabs (OpenSim's example3DWalking
        // markers_walk.trc: `100.0\t\t100.0\t\t238 ...`): when dropping the empty cells
        // leaves one value per key, those are the values.
        if values.len() != keys.len()
            && values.iter().filter(|v| !v.is_empty()).count() == keys.len()
        {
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
        let mut header = Header {
            delimiter,
            keys_line,
            values_line,
            metadata: keys.into_iter().zip(values).collect(),
            frames: None,
            markers: None,
            scale: 1.0,
        };
        header.frames = header.whole("NumFrames", path)?;
        header.markers = header.whole("NumMarkers", path)?;
        header.scale = header.units_scale(path)?;
        Ok(header)
    }

    fn lookup(&self, key: &str) -> Option<&str> {
        self.metadata
            .iter()
            .find(|(name, _)| name.eq_ignore_ascii_case(key))
            .map(|(_, value)| value.as_str())
    }

    /// An error about the value of `key`, on the value line.
    fn error(&self, path: &Path, key: &str, message: String) -> RecordingError {
        RecordingError::new(path, message)
            .at_line(self.values_line)
            .in_column(key)
    }

    /// The value of `key` as a whole number, when the header has it.
    fn whole(&self, key: &str, path: &Path) -> Result<Option<usize>, RecordingError> {
        self.lookup(key)
            .map(|value| {
                value.parse::<usize>().map_err(|_| {
                    self.error(
                        path,
                        key,
                        format!("must be a whole number, not '{}'", table::shorten(value)),
                    )
                })
            })
            .transpose()
    }

    /// Units to metres: mm, cm or m; refused when absent (see the module's comment).
    fn units_scale(&self, path: &Path) -> Result<f64, RecordingError> {
        let (keys_line, values_line) = (self.keys_line, self.values_line);
        let Some(units) = self.lookup("Units") else {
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
        match units.to_ascii_lowercase().as_str() {
            "mm" => Ok(1e-3),
            "cm" => Ok(1e-2),
            "m" => Ok(1.0),
            _ => Err(self.error(
                path,
                "Units",
                format!(
                    "unknown units '{}' (expected mm, cm or m)",
                    table::shorten(units)
                ),
            )),
        }
    }
}

/// The marker-name line (`Frame# Time name …`): its number and the names, as many as
/// NumMarkers says.
fn marker_names(
    cursor: &mut LineCursor,
    header: &Header,
    path: &Path,
) -> Result<(usize, Vec<String>), RecordingError> {
    let Some((names_line, names_text)) = cursor.next_line() else {
        return Err(truncated(
            path,
            cursor,
            "marker-name line (Frame# Time ...)",
        ));
    };
    let cells = table::split_line(names_text, header.delimiter);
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
    let names: Vec<String> = cells[2..]
        .iter()
        .filter(|name| !name.is_empty())
        .cloned()
        .collect();
    if let Some(expected) = header.markers {
        if expected != names.len() {
            return Err(RecordingError::new(
                path,
                format!(
                    "header says NumMarkers={expected} (line {}) but line \
                     {names_line} names {} markers",
                    header.values_line,
                    names.len()
                ),
            )
            .at_line(names_line));
        }
    }
    Ok((names_line, names))
}
