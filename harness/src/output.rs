//! fmpy-compatible CSV results: a `time` column, then one column per variable.

use std::path::Path;

/// Writes `time` and `columns` (name, values) to `path` as CSV.
pub fn write_csv(path: &Path, time: &[f64], columns: &[(&str, &[f64])]) -> Result<(), String> {
    write_table(path, "time", time, columns)
}

/// Writes a first column `first` of values `x`, then `columns` (name, values), to `path`
/// as CSV (e.g. `pct_stance` for curves over stance).
pub fn write_table(
    path: &Path,
    first: &str,
    time: &[f64],
    columns: &[(&str, &[f64])],
) -> Result<(), String> {
    write_table_blanks(path, first, time, columns, &[])
}

/// [`write_table`], the NaN of the columns named in `blanks` written as empty cells: no
/// value there (a recording's missing sample), rather than `NaN`, a result undefined.
pub fn write_table_blanks(
    path: &Path,
    first: &str,
    time: &[f64],
    columns: &[(&str, &[f64])],
    blanks: &[&str],
) -> Result<(), String> {
    let blank = |c: usize, i: usize| columns[c].1[i].is_nan() && blanks.contains(&columns[c].0);
    write_cells(path, first, time, columns, blank)
}

/// [`write_csv`] with every cell but the time empty in the rows `unknown` marks: rows
/// whose values are not known (a gait trial's stance whose load was not measured), which
/// the harness's readers take as missing samples.
pub fn write_csv_unknown(
    path: &Path,
    time: &[f64],
    columns: &[(&str, &[f64])],
    unknown: &[bool],
) -> Result<(), String> {
    let blank = |_: usize, i: usize| unknown.get(i).copied().unwrap_or(false);
    write_cells(path, "time", time, columns, blank)
}

/// The table of [`write_table`], the cells where `blank(column, row)` empty.
fn write_cells(
    path: &Path,
    first: &str,
    time: &[f64],
    columns: &[(&str, &[f64])],
    blank: impl Fn(usize, usize) -> bool,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
    if let Some((name, _)) = columns.iter().find(|(_, v)| v.len() != time.len()) {
        return Err(format!(
            "{}: column {name} does not have {} rows",
            path.display(),
            time.len()
        ));
    }
    let mut writer = csv::Writer::from_path(path).map_err(|e| err(&e))?;
    let header: Vec<&str> = std::iter::once(first)
        .chain(columns.iter().map(|(n, _)| *n))
        .collect();
    writer.write_record(&header).map_err(|e| err(&e))?;
    let mut row = Vec::with_capacity(header.len());
    for (i, t) in time.iter().enumerate() {
        row.clear();
        // {:?} prints the shortest text that reads back to the same f64.
        row.push(format!("{t:?}"));
        row.extend(columns.iter().enumerate().map(|(c, (_, v))| {
            if blank(c, i) {
                String::new()
            } else {
                format!("{:?}", v[i])
            }
        }));
        writer.write_record(&row).map_err(|e| err(&e))?;
    }
    writer.flush().map_err(|e| err(&e))
}
