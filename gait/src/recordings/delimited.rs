//! Delimited tables (`.csv`, `.tsv`, `.txt`) in the fmpy style: a header row of
//! column names with time first, then one row per sample.
//!
//! The delimiter is taken from the header: tab, else comma, else runs of
//! whitespace. The header may be a `%` or `#` comment line, as in
//! `rawdata.txt` (`% TimeStamp\tRSHO.PosX ...`): leading comment lines are
//! skipped, and the last of them holds the names when the first other line is
//! already numeric. The first column must be time (`time`, `TimeStamp`,
//! `time_s`, `Time (s)`, any case). Empty cells and `NaN` read as NaN.

use std::path::Path;

use super::table::{self, Delimiter, LineCursor, TableBuilder};
use super::{Jump, Recording, RecordingError};

/// Reads the text of a delimited table; `path` is used in errors.
pub(crate) fn parse(text: &str, path: &Path) -> Result<(Recording, Vec<Jump>), RecordingError> {
    let mut cursor = LineCursor::new(text);
    let mut last_comment: Option<(usize, &str)> = None;
    let mut before;
    let (mut header_line, mut header) = loop {
        before = cursor.clone();
        let Some((line, content)) = cursor.next_nonblank() else {
            return Err(match last_comment {
                Some((line, _)) => {
                    RecordingError::new(path, "no data rows after the header").at_line(line)
                }
                None => RecordingError::new(path, "file is empty"),
            });
        };
        match comment_text(content) {
            Some(comment) => last_comment = Some((line, comment)),
            None => break (line, content),
        }
    };
    if table::split_line(header, Delimiter::detect(header))
        .first()
        .is_some_and(|cell| table::is_numeric(cell))
    {
        // The first line that is not a comment is data: the names are in the
        // last comment line, and the data start at the line just read.
        let Some((line, comment)) = last_comment else {
            return Err(RecordingError::new(
                path,
                "no header row: the first line is numeric, expected column names with time first",
            )
            .at_line(header_line));
        };
        (header_line, header) = (line, comment);
        cursor = before;
    }
    let delimiter = Delimiter::detect(header);
    if delimiter != Delimiter::Tab && header.contains(';') {
        // a spreadsheet's export in a locale with decimal commas: read as commas it would
        // split every number in two, so refuse it and say how to save it
        return Err(RecordingError::new(
            path,
            "semicolon-separated (a spreadsheet's export with decimal commas, such as \
             '0,01;12,5'?): save it as CSV with ',' between cells and '.' as the decimal \
             point, or as tab-separated text",
        )
        .at_line(header_line));
    }
    let cells = table::split_line(header, delimiter);
    let names = table::header_names(path, header_line, &cells)?;
    table::time_first(path, header_line, &names, table::is_time_name)?;
    let mut builder = TableBuilder::new(path, 1, names[1..].to_vec());
    let last_line = builder.read_rest(&cursor, delimiter, header_line)?;
    builder.into_recording(last_line, None, Vec::new())
}

/// The text after a leading `%` or `#`, when `line` is a comment.
fn comment_text(line: &str) -> Option<&str> {
    let line = line.trim_start();
    line.strip_prefix('%')
        .or_else(|| line.strip_prefix('#'))
        .map(str::trim)
}
