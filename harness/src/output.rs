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
        row.extend(columns.iter().map(|(name, v)| match v[i] {
            v if v.is_nan() && blanks.contains(name) => String::new(),
            v => format!("{v:?}"),
        }));
        writer.write_record(&row).map_err(|e| err(&e))?;
    }
    writer.flush().map_err(|e| err(&e))
}
