//! A CSV table written row by row as it is computed: the header quoted as the csv crate
//! quotes it, every number as `{:?}` writes it (the shortest text that reads back to the
//! same f64: [`push_f64`], the one float formatter of the tables). The rows go in batches
//! to a thread of their own, which formats them into one reused buffer (no `String` per
//! value) and writes them while the caller computes the next ones: the formatting costs
//! about as much as a co-simulation's stepping.

use crate::output::push_f64;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;

/// Rows sent to the writer at a time: a few tens of KB, few hand-overs.
const BATCH_ROWS: usize = 512;

/// An open CSV file taking one row of numbers at a time. A write error is kept and
/// reported, naming the file, by [`RowWriter::finish`].
pub struct RowWriter {
    path: PathBuf,
    columns: usize,
    /// The values of the rows not sent yet, row after row.
    batch: Vec<f64>,
    /// To the writer; `None` once it stopped.
    batches: Option<SyncSender<Vec<f64>>>,
    /// The writer's emptied batches, for reuse.
    spent: Receiver<Vec<f64>>,
    writer: Option<JoinHandle<io::Result<()>>>,
    /// A row of the wrong length (nothing after it is written).
    error: Option<io::Error>,
}

impl RowWriter {
    /// Creates `path` (replacing it), writes the `header` row and starts the writer.
    pub fn create(path: &Path, header: &[&str]) -> Result<Self, String> {
        let cannot = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
        if header.is_empty() {
            return Err(cannot(&"a table needs a column"));
        }
        let mut quoted = csv::Writer::from_writer(Vec::new());
        quoted.write_record(header).map_err(|e| cannot(&e))?;
        let quoted = quoted.into_inner().map_err(|e| cannot(&e))?;
        let mut file = BufWriter::with_capacity(
            1 << 16,
            crate::output::create_new(path).map_err(|e| cannot(&e))?,
        );
        file.write_all(&quoted).map_err(|e| cannot(&e))?;
        let columns = header.len();
        // a bound, so that a writer slower than the rows holds a few batches, not all
        let (batches, taken) = mpsc::sync_channel(4);
        let (recycle, spent) = mpsc::channel();
        let writer = std::thread::Builder::new()
            .name("results.csv".into())
            .spawn(move || write_batches(file, columns, &taken, &recycle))
            .map_err(|e| cannot(&format!("cannot start its writer thread: {e}")))?;
        Ok(Self {
            path: path.to_path_buf(),
            columns,
            batch: Vec::with_capacity(BATCH_ROWS * columns),
            batches: Some(batches),
            spent,
            writer: Some(writer),
            error: None,
        })
    }

    /// Appends one row: `values`, as many as the header has columns.
    pub fn row(&mut self, values: impl IntoIterator<Item = f64>) {
        if self.error.is_some() {
            return;
        }
        let start = self.batch.len();
        self.batch.extend(values);
        self.ended_row(start);
    }

    /// Appends one row made of `parts` laid end to end (a cosim's time, then each
    /// component's values), copied a slice at a time rather than a value at a time; as
    /// many values in all as the header has columns.
    pub fn row_of<'v>(&mut self, parts: impl IntoIterator<Item = &'v [f64]>) {
        if self.error.is_some() {
            return;
        }
        let start = self.batch.len();
        for part in parts {
            self.batch.extend_from_slice(part);
        }
        self.ended_row(start);
    }

    /// Checks the row the batch took from `start` on: a row of the wrong length is
    /// dropped and is the error; a full batch goes to the writer.
    fn ended_row(&mut self, start: usize) {
        let count = self.batch.len() - start;
        if count != self.columns {
            self.batch.truncate(start);
            // the rows before it are written, as they were when each went straight out
            self.send();
            self.error = Some(io::Error::other(format!(
                "a row of {count} values under a header of {} columns",
                self.columns
            )));
        } else if self.batch.len() >= BATCH_ROWS * self.columns {
            self.send();
        }
    }

    /// Hands the rows not sent yet to the writer.
    fn send(&mut self) {
        let next = (self.spent.try_recv())
            .unwrap_or_else(|_| Vec::with_capacity(BATCH_ROWS * self.columns));
        let full = std::mem::replace(&mut self.batch, next);
        let sent = self.batches.as_ref().map(|to| to.send(full));
        if let Some(Err(_)) = sent {
            // the writer stopped at an error, which `finish` reports
            self.batches = None;
        }
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes the last rows, flushes the file and returns its path, or the first error
    /// naming it.
    pub fn finish(mut self) -> Result<PathBuf, String> {
        let written = self.close();
        match self.error.take() {
            Some(e) => Err(e),
            None => written,
        }
        .map(|()| self.path.clone())
        .map_err(|e| format!("cannot write {}: {e}", self.path.display()))
    }

    /// Sends the rows not sent yet (unless a row was refused), ends the writer once it
    /// wrote them all and returns its error, if any.
    fn close(&mut self) -> io::Result<()> {
        if self.error.is_none() && !self.batch.is_empty() {
            self.send();
        }
        self.batches = None;
        match self.writer.take().map(JoinHandle::join) {
            None => Ok(()),
            Some(Ok(written)) => written,
            Some(Err(_)) => Err(io::Error::other("its writer thread stopped")),
        }
    }
}

impl Drop for RowWriter {
    /// Every row written and the file closed, as a `BufWriter` flushes when dropped (a
    /// caller may remove the file next).
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// The writer: formats each batch of rows of `columns` values taken from `taken` into one
/// reused text, writes it to `file` and hands the emptied batch back on `recycle`, until
/// the rows end (flushing the file) or a write fails.
fn write_batches(
    mut file: BufWriter<File>,
    columns: usize,
    taken: &Receiver<Vec<f64>>,
    recycle: &mpsc::Sender<Vec<f64>>,
) -> io::Result<()> {
    let mut text = String::with_capacity(BATCH_ROWS * columns * 24);
    for mut batch in taken {
        text.clear();
        for row in batch.chunks_exact(columns) {
            for (i, &v) in row.iter().enumerate() {
                if i > 0 {
                    text.push(',');
                }
                push_f64(&mut text, v);
            }
            text.push('\n');
        }
        file.write_all(text.as_bytes())?;
        batch.clear();
        // the caller may have finished: then nobody reuses it
        let _ = recycle.send(batch);
    }
    file.flush()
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

    /// Rows of slices are the rows of their values laid end to end, and a row of slices a
    /// value short is refused as a short row is, naming the file.
    #[test]
    fn a_row_of_slices_is_its_values_end_to_end() {
        let (_dir, path) = scratch();
        let mut rows = RowWriter::create(&path, &["time", "a", "b", "c"]).expect("created");
        let (a, bc) = ([0.5], [1e-7, -0.0]);
        rows.row_of([&[2.0][..], &a, &bc]);
        rows.row_of([&[3.0][..], &[], &[1.0, 2.0, 3.0]]);
        rows.row_of([&[4.0][..], &bc]);
        let e = rows.finish().unwrap_err();
        assert!(e.contains("3 values under a header of 4"), "{e}");
        let text = std::fs::read_to_string(&path).expect("read back");
        assert_eq!(text, "time,a,b,c\n2.0,0.5,1e-7,-0.0\n3.0,1.0,2.0,3.0\n");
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

    /// An earlier run's results.csv is replaced, not truncated (truncating a file ext4 is
    /// still writing back waits for that write): a hard link to the old file keeps the old
    /// text, the path has the new rows.
    #[test]
    fn an_earlier_file_is_replaced_not_truncated() {
        let (dir, path) = scratch();
        std::fs::write(&path, "old\n").expect("old file");
        let link = dir.path().join("link.csv");
        std::fs::hard_link(&path, &link).expect("hard link");
        let mut rows = RowWriter::create(&path, &["time"]).expect("created");
        rows.row([1.5]);
        rows.finish().expect("written");
        assert_eq!(std::fs::read_to_string(&path).expect("new"), "time\n1.5\n");
        assert_eq!(std::fs::read_to_string(&link).expect("old"), "old\n");
    }

    /// `t.csv` in a new temporary folder (removed when the folder is dropped).
    fn scratch() -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("t.csv");
        (dir, path)
    }

    /// Rows past several batches (each formatted on the writer thread) are all written, in
    /// order, each value as `{:?}` writes it: the text of the same rows written one by one
    /// with `format!`.
    #[test]
    fn rows_of_many_batches_are_written_in_order_as_debug_writes_them() {
        let (_dir, path) = scratch();
        let mut rows = RowWriter::create(&path, &["time", "x", "y"]).expect("created");
        let mut expected = String::from("time,x,y\n");
        for k in 0..3 * BATCH_ROWS + 7 {
            let t = k as f64 * 1e-4;
            let row = [t, (t * 7.0).sin() * 1e17, 1.0 / (k as f64 + 0.5)];
            rows.row(row);
            expected.push_str(&format!("{:?},{:?},{:?}\n", row[0], row[1], row[2]));
        }
        rows.finish().expect("written");
        assert_eq!(std::fs::read_to_string(&path).expect("read back"), expected);
    }

    /// A write that fails on the writer thread (a full disk: `/dev/full`) is the error of
    /// `finish`, naming the file, not lost with the thread.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_failed_write_is_an_error_naming_the_file() {
        let mut rows = RowWriter::create(Path::new("/dev/full"), &["time"]).expect("opened");
        for k in 0..4 * BATCH_ROWS {
            rows.row([k as f64]);
        }
        let e = rows.finish().unwrap_err();
        assert!(
            e.contains("/dev/full") && e.contains("No space left"),
            "{e}"
        );
    }

    /// A table of no columns is refused, naming the file.
    #[test]
    fn a_table_of_no_columns_is_refused() {
        let (_dir, path) = scratch();
        let e = RowWriter::create(&path, &[]).err().expect("refused");
        assert!(e.contains("t.csv") && e.contains("needs a column"), "{e}");
    }
}
