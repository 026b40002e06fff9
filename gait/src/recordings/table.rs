//! Shared pieces of the text readers: walking header lines, splitting rows into
//! cells (the `csv` crate for tab and comma, whitespace runs otherwise), parsing
//! numbers and collecting the time and value columns.

use std::path::Path;

use super::{Column, Jump, Recording, RecordingError};

/// How the cells of a row are separated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Delimiter {
    /// One tab per cell boundary; empty cells are possible.
    Tab,
    /// One comma per cell boundary, with CSV quoting; empty cells are possible.
    Comma,
    /// Any run of spaces or tabs; there are no empty cells.
    Whitespace,
}

impl Delimiter {
    /// Guesses the delimiter from a header line: tab, else comma, else whitespace.
    pub(crate) fn detect(line: &str) -> Delimiter {
        if line.contains('\t') {
            Delimiter::Tab
        } else if line.contains(',') {
            Delimiter::Comma
        } else {
            Delimiter::Whitespace
        }
    }

    /// Tab when `line` has one, else runs of whitespace: the header lines of TRC and
    /// OpenSim files, whose cells commas never separate.
    pub(crate) fn tab_or_whitespace(line: &str) -> Delimiter {
        match Delimiter::detect(line) {
            Delimiter::Tab => Delimiter::Tab,
            _ => Delimiter::Whitespace,
        }
    }

    fn csv_builder(self) -> Option<csv::ReaderBuilder> {
        let (byte, quoting) = match self {
            Delimiter::Tab => (b'\t', false),
            Delimiter::Comma => (b',', true),
            Delimiter::Whitespace => return None,
        };
        let mut builder = csv::ReaderBuilder::new();
        builder
            .delimiter(byte)
            .quoting(quoting)
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All);
        Some(builder)
    }
}

/// Walks a text line by line, remembering 1-based line numbers, so that a
/// reader can take the header lines one at a time and hand the rest on.
#[derive(Clone)]
pub(crate) struct LineCursor<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

impl<'a> LineCursor<'a> {
    pub(crate) fn new(text: &'a str) -> LineCursor<'a> {
        LineCursor {
            text,
            pos: 0,
            line: 0,
        }
    }

    /// The next line (without its line ending) and its 1-based number.
    pub(crate) fn next_line(&mut self) -> Option<(usize, &'a str)> {
        let rest = self.text.get(self.pos..)?;
        if rest.is_empty() {
            return None;
        }
        let (line, used) = match rest.find('\n') {
            Some(end) => (&rest[..end], end + 1),
            None => (rest, rest.len()),
        };
        self.pos += used;
        self.line += 1;
        Some((self.line, line.strip_suffix('\r').unwrap_or(line)))
    }

    /// The next line that is not blank.
    pub(crate) fn next_nonblank(&mut self) -> Option<(usize, &'a str)> {
        loop {
            let (number, line) = self.next_line()?;
            if !line.trim().is_empty() {
                return Some((number, line));
            }
        }
    }

    /// Number of the last line handed out (0 before the first).
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    /// The text not yet handed out and the 1-based number of its first line.
    pub(crate) fn rest(&self) -> (&'a str, usize) {
        (self.text.get(self.pos..).unwrap_or(""), self.line + 1)
    }
}

/// Splits one line into trimmed cells.
pub(crate) fn split_line(line: &str, delimiter: Delimiter) -> Vec<String> {
    let mut cells = Vec::new();
    let outcome = rows(Path::new(""), line, 1, delimiter, |_, row| {
        if cells.is_empty() {
            cells = row.iter().map(|cell| cell.to_string()).collect();
        }
        Ok(())
    });
    match outcome {
        Ok(()) => cells,
        Err(_) => line
            .split(['\t', ','])
            .map(|cell| cell.trim().to_string())
            .collect(),
    }
}

/// Calls `f(line_number, cells)` for every non-blank row of `text`, whose first
/// line is line `first_line` of `path`. Cells are trimmed.
pub(crate) fn rows<F>(
    path: &Path,
    text: &str,
    first_line: usize,
    delimiter: Delimiter,
    mut f: F,
) -> Result<(), RecordingError>
where
    F: FnMut(usize, &[&str]) -> Result<(), RecordingError>,
{
    if delimiter == Delimiter::Tab {
        return tab_rows(text, first_line, f);
    }
    let Some(builder) = delimiter.csv_builder() else {
        let mut cursor = LineCursor::new(text);
        while let Some((number, line)) = cursor.next_line() {
            let cells: Vec<&str> = line.split_whitespace().collect();
            if !cells.is_empty() {
                f(first_line + number - 1, &cells)?;
            }
        }
        return Ok(());
    };
    let line_of = |position: Option<&csv::Position>| {
        let offset = position.map_or(1, |position| {
            usize::try_from(position.line()).unwrap_or(usize::MAX)
        });
        first_line.saturating_add(offset.saturating_sub(1))
    };
    let mut reader = builder.from_reader(text.as_bytes());
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => return Ok(()),
            Err(error) => {
                let line = line_of(error.position());
                return Err(RecordingError::new(path, error.to_string()).at_line(line));
            }
        }
        let cells: Vec<&str> = record.iter().collect();
        if cells.iter().all(|cell| cell.is_empty()) {
            continue;
        }
        f(line_of(record.position()), &cells)?;
    }
}

/// [`rows`] of a tab-separated text, as the `csv` crate reads it without quoting (the
/// test `tab_rows_read_as_the_csv_crate_does` holds them to it) but without building its
/// reader, which costs more than a trial's rows: a record ends at `\n`, `\r` or `\r\n`,
/// cells are trimmed, rows of empty cells are skipped, and a row's number is that of the
/// line it starts on (only `\n` counts lines).
fn tab_rows<F>(text: &str, first_line: usize, mut f: F) -> Result<(), RecordingError>
where
    F: FnMut(usize, &[&str]) -> Result<(), RecordingError>,
{
    let mut cells: Vec<&str> = Vec::new();
    let mut row = |line: usize, cells: &mut Vec<&str>| {
        let taken = if cells.iter().any(|cell| !cell.is_empty()) {
            f(line, cells)
        } else {
            Ok(())
        };
        cells.clear();
        taken
    };
    // one pass over the bytes; the cuts are at ASCII bytes, so on char boundaries
    let (mut line, mut start) = (first_line, 0);
    for (i, &byte) in text.as_bytes().iter().enumerate() {
        if matches!(byte, b'\t' | b'\r' | b'\n') {
            cells.push(text[start..i].trim());
            start = i + 1;
        }
        if matches!(byte, b'\r' | b'\n') {
            row(line, &mut cells)?;
            line += usize::from(byte == b'\n');
        }
    }
    if start < text.len() || !cells.is_empty() {
        cells.push(text[start..].trim());
        row(line, &mut cells)?;
    }
    Ok(())
}

/// Drops empty cells at the end of a row (left by a trailing delimiter).
pub(crate) fn trim_trailing_empty<T: AsRef<str>>(cells: &[T]) -> &[T] {
    let keep = cells
        .iter()
        .rposition(|cell| !cell.as_ref().is_empty())
        .map_or(0, |last| last + 1);
    &cells[..keep]
}

/// Parses one cell: a finite number, or NaN for an empty cell or `NaN` in any case.
pub(crate) fn parse_cell(cell: &str) -> Result<f64, String> {
    let cell = cell.trim();
    if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
        return Ok(f64::NAN);
    }
    match cell.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(format!("'{}' is not a finite number", shorten(cell))),
        Err(_) => Err(format!("'{}' is not a number", shorten(cell))),
    }
}

/// Whether `cell` reads as a number (used to tell a header row from data).
pub(crate) fn is_numeric(cell: &str) -> bool {
    cell.trim().parse::<f64>().is_ok()
}

/// Whether a column name means time: `time`, `timestamp`, or `time` followed by a
/// unit (`time_s`, `Time (s)`, `time[s]`), in any case.
pub(crate) fn is_time_name(name: &str) -> bool {
    let lower = name.trim().to_ascii_lowercase();
    lower == "time"
        || lower == "timestamp"
        || lower
            .strip_prefix("time")
            .and_then(|rest| rest.chars().next())
            .is_some_and(|next| !next.is_ascii_alphanumeric())
}

/// The first 40 characters of `text`, for messages about bad cells.
pub(crate) fn shorten(text: &str) -> String {
    const LIMIT: usize = 40;
    if text.chars().count() <= LIMIT {
        text.to_string()
    } else {
        let head: String = text.chars().take(LIMIT).collect();
        format!("{head}…")
    }
}

/// Collects the time column and the value columns row by row, checking cell
/// counts, numbers and that time strictly increases.
pub(crate) struct TableBuilder<'p> {
    path: &'p Path,
    /// Cells before the first value cell; the last of them is the time.
    lead: usize,
    /// Factor applied to every value (not to time), e.g. mm → m.
    scale: f64,
    names: Vec<String>,
    time: Vec<f64>,
    values: Vec<Vec<f64>>,
    last: Option<(usize, f64)>,
    /// The times given on two rows, in order.
    jumps: Vec<Jump>,
}

impl<'p> TableBuilder<'p> {
    /// A builder for rows of `lead` leading cells (time last) followed by one
    /// cell per name.
    pub(crate) fn new(path: &'p Path, lead: usize, names: Vec<String>) -> TableBuilder<'p> {
        let values = vec![Vec::new(); names.len()];
        TableBuilder {
            path,
            lead: lead.max(1),
            scale: 1.0,
            names,
            time: Vec::new(),
            values,
            last: None,
            jumps: Vec::new(),
        }
    }

    /// Multiplies every value (not time) by `scale`.
    pub(crate) fn with_scale(mut self, scale: f64) -> TableBuilder<'p> {
        self.scale = scale;
        self
    }

    /// Number of data rows taken so far (a jump's two rows count two).
    pub(crate) fn rows(&self) -> usize {
        self.time.len() + self.jumps.len()
    }

    /// Takes the cells of data row `line`.
    pub(crate) fn push(&mut self, line: usize, cells: &[&str]) -> Result<(), RecordingError> {
        let expected = self.lead + self.names.len();
        // Empty cells past the expected ones come from a trailing delimiter.
        let cells = match cells.get(expected..) {
            Some(extra) if extra.iter().all(|cell| cell.is_empty()) => &cells[..expected],
            _ => cells,
        };
        if cells.len() != expected {
            return Err(RecordingError::new(
                self.path,
                format!(
                    "row has {} cells, expected {expected} (as many as the header names)",
                    cells.len()
                ),
            )
            .at_line(line));
        }
        let time_cell = cells[self.lead - 1];
        let time = parse_cell(time_cell).map_err(|message| self.error(line, "time", message))?;
        if time.is_nan() {
            return Err(self.error(line, "time", "time is missing".to_string()));
        }
        let repeated = match self.last {
            Some((_, last_time)) if time < last_time => {
                return Err(self.error(
                    line,
                    "time",
                    format!("time goes back from {last_time} to {time} at line {line}"),
                ));
            }
            Some((last_line, last_time)) if time == last_time => {
                self.start_jump(last_line, line, time)?;
                true
            }
            _ => false,
        };
        for (index, cell) in cells[self.lead..].iter().enumerate() {
            let value = match parse_cell(cell) {
                Ok(value) => value * self.scale,
                Err(message) => {
                    let name = self.names.get(index).map_or("", String::as_str);
                    return Err(self.error(line, name, message));
                }
            };
            if let Some(column) = self.values.get_mut(index) {
                column.push(value);
            }
        }
        if !repeated {
            self.time.push(time);
        }
        self.last = Some((line, time));
        Ok(())
    }

    /// Line `line` repeats the time of line `last_line`: the values taken from that line
    /// become the jump's values before `time`, and this line's replace them. A third row
    /// at one time is an error.
    fn start_jump(
        &mut self,
        last_line: usize,
        line: usize,
        time: f64,
    ) -> Result<(), RecordingError> {
        let index = self.time.len() - 1;
        if let Some(jump) = self.jumps.last().filter(|j| j.index == index) {
            return Err(self.error(
                line,
                "time",
                format!(
                    "time {time} is on three rows (lines {}, {} and {line}): two rows at one \
                     time are a jump (the values just before it, then those from it on), a \
                     third has no meaning",
                    jump.lines.0, jump.lines.1
                ),
            ));
        }
        let before = self
            .values
            .iter_mut()
            .map(|column| column.pop().unwrap_or(f64::NAN))
            .collect();
        self.jumps.push(Jump {
            index,
            before,
            lines: (last_line, line),
        });
        Ok(())
    }

    /// Takes every row of the rest of `cursor`; the number of the last line read
    /// (`header_line` when there is none).
    pub(crate) fn read_rest(
        &mut self,
        cursor: &LineCursor,
        delimiter: Delimiter,
        header_line: usize,
    ) -> Result<usize, RecordingError> {
        let (body, first_line) = cursor.rest();
        let mut last_line = header_line;
        rows(self.path, body, first_line, delimiter, |line, cells| {
            last_line = line;
            self.push(line, cells)
        })?;
        Ok(last_line)
    }

    /// The recording of the rows taken and its jumps; an error when there are none.
    pub(crate) fn into_recording(
        self,
        last_line: usize,
        in_degrees: Option<bool>,
        metadata: Vec<(String, String)>,
    ) -> Result<(Recording, Vec<Jump>), RecordingError> {
        if self.time.is_empty() {
            return Err(
                RecordingError::new(self.path, "no data rows after the header")
                    .at_line(last_line.max(1)),
            );
        }
        let columns = (self.names.into_iter().zip(self.values))
            .map(|(name, values)| Column { name, values })
            .collect();
        let recording = Recording {
            source: self.path.to_path_buf(),
            time: self.time,
            columns,
            in_degrees,
            metadata,
        };
        Ok((recording, self.jumps))
    }

    fn error(&self, line: usize, column: &str, message: String) -> RecordingError {
        RecordingError::new(self.path, message)
            .at_line(line)
            .in_column(column)
    }
}

/// Checks a header's names: no empty name; returns them without trailing empties.
pub(crate) fn header_names(
    path: &Path,
    line: usize,
    cells: &[String],
) -> Result<Vec<String>, RecordingError> {
    let names = trim_trailing_empty(cells);
    if let Some(index) = names.iter().position(String::is_empty) {
        return Err(
            RecordingError::new(path, format!("column name {} is empty", index + 1)).at_line(line),
        );
    }
    Ok(names.to_vec())
}

/// Refuses `names` (of header line `line`) unless the first is a time name by `is_time`.
pub(crate) fn time_first(
    path: &Path,
    line: usize,
    names: &[String],
    is_time: impl Fn(&str) -> bool,
) -> Result<(), RecordingError> {
    match names.first() {
        Some(first) if is_time(first) => Ok(()),
        first => Err(RecordingError::new(
            path,
            format!(
                "missing time column: the first column is '{}', expected 'time'",
                shorten(first.map_or("", String::as_str))
            ),
        )
        .at_line(line)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows the `csv` crate reads from `text` (the reader `rows` used for tabs before
    /// `tab_rows`); its line numbers are not compared: after a `\r\n` it counts the `\n`
    /// into the next row, one line early.
    fn csv_cells(text: &str) -> Vec<Vec<String>> {
        let mut out = Vec::new();
        let builder = Delimiter::Tab.csv_builder();
        let mut reader = builder.expect("tab reader").from_reader(text.as_bytes());
        let mut record = csv::StringRecord::new();
        while reader.read_record(&mut record).expect("csv reads tabs") {
            let cells: Vec<String> = record.iter().map(str::to_string).collect();
            if cells.iter().any(|cell| !cell.is_empty()) {
                out.push(cells);
            }
        }
        out
    }

    fn tab_rows_of(text: &str, first_line: usize) -> Vec<(usize, Vec<String>)> {
        let mut out = Vec::new();
        tab_rows(text, first_line, |line, cells| {
            out.push((line, cells.iter().map(|c| c.to_string()).collect()));
            Ok(())
        })
        .expect("no error from the callback");
        out
    }

    #[test]
    fn tab_rows_read_the_cells_the_csv_crate_reads() {
        let texts = [
            "0\t1\t2\n0.1\t3\t4\n",
            "0\t1\r\n0.1\t2\r\n",
            "0\t1\n\n\n0.1\t2",
            "0\t1\r\r0.1\t2\n\r\n0.2\t3",
            " 0 \t 1\u{a0}\t\n\t\t\n  \n0.1\t\t2\t\n",
            "\n\n0\t\"1\"\t'2'\n#0.1\tx, y\n",
            "",
            "\n\r\n",
            "0\t1",
            "0\t1\t",
            "\t",
            "0\t\u{e9}\u{2003}\t\u{3000}2\n",
        ];
        for text in texts {
            let cells: Vec<Vec<String>> = tab_rows_of(text, 1).into_iter().map(|r| r.1).collect();
            assert_eq!(cells, csv_cells(text), "{text:?}");
        }
    }

    #[test]
    fn tab_rows_number_the_line_each_row_is_on() {
        let lines = |text: &str, first_line: usize| -> Vec<usize> {
            tab_rows_of(text, first_line).iter().map(|r| r.0).collect()
        };
        assert_eq!(lines("0\t1\n0.1\t2\n\n0.2\t3\n", 1), [1, 2, 4]);
        assert_eq!(lines("0\t1\r\n0.1\t2\r\n\r\n0.2\t3\r\n", 1), [1, 2, 4]);
        assert_eq!(lines("0\t1\r\n0.1\t2\r\n", 7), [7, 8]);
        // a lone CR ends a row (as in csv) but not a line
        assert_eq!(lines("0\t1\r0.1\t2\n0.2\t3", 1), [1, 1, 2]);
    }
}
