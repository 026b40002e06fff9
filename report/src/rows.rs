//! A CSV table written row by row as it is computed: the header quoted as the csv crate
//! quotes it, every number as `{:?}` writes it (the shortest text that reads back to the
//! same f64: [`push_f64`], the one float formatter of the tables), formatted into one
//! reused buffer: no `String` per value.

use crate::output::push_f64;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// An open CSV file taking one row of numbers at a time. A write error is kept and
/// reported, naming the file, by [`RowWriter::finish`].
pub struct RowWriter {
    path: PathBuf,
    file: BufWriter<File>,
    row: String,
    columns: usize,
    error: Option<io::Error>,
}

impl RowWriter {
    /// Creates `path` (replacing it) and writes the `header` row.
    pub fn create(path: &Path, header: &[&str]) -> Result<Self, String> {
        let cannot = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
        let mut quoted = csv::Writer::from_writer(Vec::new());
        quoted.write_record(header).map_err(|e| cannot(&e))?;
        let quoted = quoted.into_inner().map_err(|e| cannot(&e))?;
        let mut file =
            BufWriter::with_capacity(1 << 16, File::create(path).map_err(|e| cannot(&e))?);
        file.write_all(&quoted).map_err(|e| cannot(&e))?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            row: String::with_capacity(32 * header.len()),
            columns: header.len(),
            error: None,
        })
    }

    /// Appends one row: `values`, as many as the header has columns.
    pub fn row(&mut self, values: impl IntoIterator<Item = f64>) {
        if self.error.is_some() {
            return;
        }
        self.row.clear();
        let mut count = 0;
        for (i, v) in values.into_iter().enumerate() {
            if i > 0 {
                self.row.push(',');
            }
            push_f64(&mut self.row, v);
            count = i + 1;
        }
        self.row.push('\n');
        if count != self.columns {
            self.error = Some(io::Error::other(format!(
                "a row of {count} values under a header of {} columns",
                self.columns
            )));
            return;
        }
        if let Err(e) = self.file.write_all(self.row.as_bytes()) {
            self.error = Some(e);
        }
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes the file and returns its path, or the first error naming it.
    pub fn finish(mut self) -> Result<PathBuf, String> {
        let flushed = match self.error.take() {
            Some(e) => Err(e),
            None => self.file.flush(),
        };
        flushed
            .map(|()| self.path.clone())
            .map_err(|e| format!("cannot write {}: {e}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every value reads back bit for bit (std's parser, independent of ryu), the header
    /// is quoted where a name needs it, and the text is what Rust's `{:?}` prints.
    #[test]
    fn values_round_trip_exactly() {
        let values = [
            0.0,
            -0.0,
            0.1 + 0.2,
            1e-5,
            1.5e-7,
            1e16,
            123_456_789.125,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -2.5,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("t.csv");
        let names: Vec<String> = (0..values.len()).map(|i| format!("v{i}")).collect();
        let mut header: Vec<&str> = vec!["a,b"];
        header.extend(names.iter().map(String::as_str));
        let mut rows = RowWriter::create(&path, &header).expect("created");
        for k in 0..3 {
            rows.row(std::iter::once(f64::from(k)).chain(values));
        }
        assert_eq!(rows.finish().expect("written"), path);
        let text = std::fs::read_to_string(&path).expect("read back");
        let mut lines = text.lines();
        assert!(lines.next().expect("header").starts_with("\"a,b\",v0,v1,"));
        for (k, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells[0].parse::<f64>(), Ok(k as f64));
            for (cell, v) in cells[1..].iter().zip(values) {
                let back: f64 = cell.parse().expect("a number");
                assert!(
                    back.to_bits() == v.to_bits() || (v.is_nan() && back.is_nan()),
                    "{cell}"
                );
            }
            assert_eq!(&cells[1..4], ["0.0", "-0.0", "0.30000000000000004"]);
            assert_eq!(cells[12..], ["inf", "-inf", "NaN"]);
        }
    }

    /// A row with a value too few is refused by `finish`, naming the file.
    #[test]
    fn a_short_row_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("t.csv");
        let mut rows = RowWriter::create(&path, &["time", "x"]).expect("created");
        rows.row([0.0]);
        let e = rows.finish().unwrap_err();
        assert!(
            e.contains("t.csv") && e.contains("1 values under a header of 2"),
            "{e}"
        );
    }
}
