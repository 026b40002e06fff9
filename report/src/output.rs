//! fmpy-compatible CSV results: a `time` column, then one column per variable; and the
//! names of the files written, made safe when they come from the input.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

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

/// [`write_csv`], returning the text written: a table written to a second file is then
/// written from it rather than formatted again (a lab trial's `marker_inputs.csv` is its
/// `fmpy_input.csv`).
pub fn write_csv_text(
    path: &Path,
    time: &[f64],
    columns: &[(&str, &[f64])],
) -> Result<String, String> {
    let mut kept = String::new();
    cells(path, "time", time, columns, |_, _| false, Some(&mut kept))?;
    Ok(kept)
}

/// The table of [`write_table`], the cells where `blank(column, row)` empty. The text is
/// made in one buffer per thread, reused from table to table, and written at once.
fn write_cells(
    path: &Path,
    first: &str,
    time: &[f64],
    columns: &[(&str, &[f64])],
    blank: impl Fn(usize, usize) -> bool,
) -> Result<(), String> {
    cells(path, first, time, columns, blank, None)
}

/// [`write_cells`], the text written also copied into `kept` when given.
fn cells(
    path: &Path,
    first: &str,
    time: &[f64],
    columns: &[(&str, &[f64])],
    blank: impl Fn(usize, usize) -> bool,
    kept: Option<&mut String>,
) -> Result<(), String> {
    if let Some((name, _)) = columns.iter().find(|(_, v)| v.len() != time.len()) {
        return Err(format!(
            "{}: column {name} does not have {} rows",
            path.display(),
            time.len()
        ));
    }
    TABLE.with(|text| {
        let mut text = text.borrow_mut();
        text.clear();
        header_row(&mut text, first, columns)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        for (i, &t) in time.iter().enumerate() {
            push_f64(&mut text, t);
            for (c, (_, v)) in columns.iter().enumerate() {
                text.push(',');
                if !blank(c, i) {
                    push_f64(&mut text, v[i]);
                }
            }
            text.push('\n');
        }
        if let Some(kept) = kept {
            kept.push_str(&text);
        }
        write_new(path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    })
}

/// Writes `bytes` to `path`. A regular file there with no other name is written over in
/// place and then cut to `bytes`' length (`own_file`): freeing its blocks, by removing
/// or truncating it, waits for the disk where it is mounted with `discard` (4–22 ms a file
/// on the development machine once the earlier outputs were written back; about 100 ms
/// for a `harness run`'s nine), while the same blocks written again wait for nothing.
/// Truncating is not the way either: ext4 (`auto_da_alloc`) starts writing a file back when
/// it is closed after being truncated to nothing, and truncating it again waits for that.
/// Anything else is replaced as [`create_new`] does: a symlink or hard link at `path`, the
/// file it reached left as it was.
pub fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write as _;
    if let Some(mut file) = own_file(path) {
        file.write_all(bytes)?;
        return file.set_len(bytes.len() as u64);
    }
    create_new(path)?.write_all(bytes)
}

/// The regular file at `path` opened for writing, not truncated, if it is one with no other
/// name (no hard link) and not reached through a symlink: the file opened must be the one
/// `lstat` found at `path` (same device and inode), so a symlink put there in between is
/// not written through. `None` for anything else, or if it cannot be opened.
#[cfg(unix)]
fn own_file(path: &Path) -> Option<std::fs::File> {
    use std::os::unix::fs::MetadataExt;
    let there = std::fs::symlink_metadata(path).ok()?;
    if !there.file_type().is_file() || there.nlink() != 1 {
        return None;
    }
    let file = std::fs::OpenOptions::new().write(true).open(path).ok()?;
    let opened = file.metadata().ok()?;
    let same = (opened.dev(), opened.ino()) == (there.dev(), there.ino());
    (same && opened.file_type().is_file() && opened.nlink() == 1).then_some(file)
}

/// Elsewhere every file is replaced.
#[cfg(not(unix))]
fn own_file(_: &Path) -> Option<std::fs::File> {
    None
}

/// `path` created as a new, empty file, as [`write_new`] does. Only a regular file or a
/// symlink is removed first: a device or FIFO the user named (`/dev/null`, `/dev/full`)
/// is written to as it is, never deleted.
pub fn create_new(path: &Path) -> std::io::Result<std::fs::File> {
    let replaceable = std::fs::symlink_metadata(path)
        .map(|m| m.file_type().is_file() || m.file_type().is_symlink())
        .unwrap_or(false);
    if replaceable {
        match std::fs::remove_file(path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    std::fs::File::create(path)
}

thread_local! {
    /// The text of the table being written (results of a batch's trials: about 40 KB each).
    static TABLE: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// Appends the header row, `first` then the columns' names, quoted where a name needs it
/// by the `csv` crate (as every row was before).
fn header_row(text: &mut String, first: &str, columns: &[(&str, &[f64])]) -> Result<(), String> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let names = std::iter::once(first).chain(columns.iter().map(|(n, _)| *n));
    writer.write_record(names).map_err(|e| e.to_string())?;
    let bytes = writer.into_inner().map_err(|e| e.to_string())?;
    text.push_str(&String::from_utf8_lossy(&bytes));
    Ok(())
}

/// Appends `x` exactly as `format!("{x:?}")` writes it: the shortest text that reads back
/// to the same f64 (`0.1`, `1.0`, `1e-7`, `1.5e16`, `NaN`, `inf`, `-0.0`), several times
/// faster. The digits are zmij's (shortest, nearest: Ryū's, in about 30% fewer instructions)
/// but where `x` lies exactly halfway between two shortest decimals (f32 samples often
/// do: 512.58184814453125), which Rust rounds up and zmij to even; the layout is Rust's,
/// which differs from zmij's only for 1e-5 ≤ |x| < 1e-4 (`1.23e-5`, zmij `0.0000123`)
/// and |x| ≥ 1e16 (`1e16`, zmij `1e+16`).
pub fn push_f64(text: &mut String, x: f64) {
    let mut buffer = zmij::Buffer::new();
    let shown = buffer.format(x);
    let (sign, unsigned) = shown.split_at(usize::from(shown.starts_with('-')));
    if let Some((digits, kk)) = halfway_up(x, unsigned) {
        text.push_str(sign);
        push_layout(text, &digits.to_string(), kk);
        return;
    }
    // only from 1e16 up (a shorter search would cost every value); 1e15 for margin
    if x.abs() >= 1e15 {
        if let Some((mantissa, exponent)) = shown.split_once("e+") {
            text.push_str(mantissa);
            text.push('e');
            text.push_str(exponent);
            return;
        }
    }
    let Some(digits) = unsigned.strip_prefix("0.0000") else {
        text.push_str(shown);
        return;
    };
    text.push_str(sign);
    text.push_str(&digits[..1]);
    if digits.len() > 1 {
        text.push('.');
        text.push_str(&digits[1..]);
    }
    text.push_str("e-5");
}

/// The significant digits of zmij's text of a finite non-negative number (its mantissa
/// ends in no zero but its integer padding and `.0`).
fn significant_digits(unsigned: &str) -> usize {
    let mantissa = unsigned.split('e').next().unwrap_or_default().as_bytes();
    let nonzero = |b: &u8| b.is_ascii_digit() && *b != b'0';
    let (Some(first), Some(last)) = (
        mantissa.iter().position(nonzero),
        mantissa.iter().rposition(nonzero),
    ) else {
        return 0;
    };
    let point = mantissa[first..last].contains(&b'.');
    last - first + 1 - usize::from(point)
}

/// When `x` is exactly halfway between the two decimals nearest it of as many digits as
/// zmij's text `shown` (unsigned) and zmij took the lower, even one: Rust's, the upper, as (digits, kk) with
/// x ≈ 0.digits × 10^kk. Halfway means x's exact decimal has one digit more, a 5; x is
/// m·2^e, whose exact decimal is m·5^-e / 10^-e (e < 0) or m·2^e (e ≥ 0): only a few
/// dozen exponents can be that short.
fn halfway_up(x: f64, shown: &str) -> Option<(u64, i32)> {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased == 0 || biased == 0x7ff {
        return None;
    }
    let mut m = (bits & ((1 << 52) - 1)) | (1 << 52);
    let zeros = m.trailing_zeros();
    m >>= zeros;
    let e = biased - 1075 + zeros as i32;
    let (mut exact, mut kk): (u128, i32) = if e < 0 {
        // 5^27 > 10^18: the exact decimal has too many digits for a halfway case
        let k = u32::try_from(-e).ok().filter(|k| *k <= 26)?;
        (u128::from(m) * 5u128.pow(k), -(k as i32))
    } else {
        // m·2^e ends in 5 (after its zeros) only when m holds 5^(e+1): e ≤ 21
        (
            u128::from(m).checked_shl(u32::try_from(e).ok().filter(|e| *e <= 21)?)?,
            0,
        )
    };
    while exact % 10 == 0 {
        exact /= 10;
        kk += 1;
    }
    let length = exact.checked_ilog10()? as usize + 1;
    let down = exact / 10;
    if exact % 10 != 5 || down % 2 == 1 || length != significant_digits(shown) + 1 {
        return None;
    }
    Some((u64::try_from(down + 1).ok()?, kk + length as i32))
}

/// Appends 0.`digits` × 10^`kk` as `{:?}` lays it out: positional from 1e-4 to 1e16
/// (`0.001`, `12.5`, `300.0`), else `d.ddde-7`.
fn push_layout(text: &mut String, digits: &str, kk: i32) {
    let n = digits.len() as i32;
    if !(-3..=16).contains(&kk) {
        text.push_str(&digits[..1]);
        if n > 1 {
            text.push('.');
            text.push_str(&digits[1..]);
        }
        text.push('e');
        text.push_str(&(kk - 1).to_string());
    } else if kk <= 0 {
        text.push_str("0.");
        text.extend(std::iter::repeat_n('0', (-kk) as usize));
        text.push_str(digits);
    } else if kk < n {
        text.push_str(&digits[..kk as usize]);
        text.push('.');
        text.push_str(&digits[kk as usize..]);
    } else {
        text.push_str(digits);
        text.extend(std::iter::repeat_n('0', (kk - n) as usize));
        text.push_str(".0");
    }
}

/// The most bytes a file name takes from one name of the input: file systems allow 255, and
/// the caller adds to it (`{component}_{unit}.svg`).
pub const MAX_NAME_BYTES: usize = 100;

/// `name`, a name from the input (an SSP component, a C3D label, a trial), as one component
/// of a file name that stays in its folder: the path separators `/` and `\`, the characters
/// Windows refuses (`:*?"<>|`) and control characters become `_`; leading dots and spaces
/// and trailing ones (which Windows drops) go; a name Windows reserves (`con`, `nul.txt`,
/// `com1`) gets a leading `_`; past [`MAX_NAME_BYTES`] it is cut and ends in `~` and a hash
/// of the whole name, so two long names stay two. `what` says what `name` is, for the
/// error of a name that leaves nothing (`..`, `/`).
pub fn safe_name(name: &str, what: &str) -> Result<String, String> {
    let replaced = |c: char| c.is_control() || "/\\:*?\"<>|".contains(c);
    if !name
        .chars()
        .any(|c| !replaced(c) && c != '.' && !c.is_whitespace())
    {
        return Err(format!(
            "{what} '{}' gives no file name: nothing is left once its dots, spaces, \
             separators and control characters are taken out; rename it",
            name.escape_debug()
        ));
    }
    let safe: String = name
        .chars()
        .map(|c| if replaced(c) { '_' } else { c })
        .collect();
    let trimmed = safe.trim_matches(|c: char| c == '.' || c.is_whitespace());
    let mut safe = trimmed.to_owned();
    let stem = safe
        .split('.')
        .next()
        .unwrap_or_default()
        .to_ascii_lowercase();
    let reserved = matches!(stem.as_str(), "con" | "prn" | "aux" | "nul")
        || (stem.len() == 4
            && (stem.starts_with("com") || stem.starts_with("lpt"))
            && stem.as_bytes()[3].is_ascii_digit());
    if reserved {
        safe.insert(0, '_');
    }
    if safe.len() > MAX_NAME_BYTES {
        let mut cut = MAX_NAME_BYTES - 9;
        while !safe.is_char_boundary(cut) {
            cut -= 1;
        }
        safe = format!("{}~{:08x}", &safe[..cut], fnv1a(name.as_bytes()));
    }
    Ok(safe)
}

/// FNV-1a, 32 bits: a hash that is the same on every run and machine.
fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811c_9dc5, |hash, &b| {
        (hash ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

/// The files one command writes into its folder, each claimed before anything is written:
/// a second claim of a name (ignoring case, as case-insensitive file systems do) is refused
/// naming both claimants, where it would have overwritten the first file without a word.
#[derive(Debug)]
pub struct OutputFiles {
    dir: PathBuf,
    /// Lower-case file name → what claimed it.
    claimed: HashMap<String, String>,
}

impl OutputFiles {
    /// No file claimed yet in `dir`.
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            claimed: HashMap::new(),
        }
    }

    /// `dir/file` for `what` (e.g. "the chart of component 'calf' in N"). `file` must be one
    /// plain file name: built from [`safe_name`]s.
    pub fn claim(&mut self, file: &str, what: &str) -> Result<PathBuf, String> {
        let path = self.dir.join(file);
        let single = matches!(
            Path::new(file).components().collect::<Vec<_>>().as_slice(),
            [std::path::Component::Normal(_)]
        );
        if !single || file.starts_with('.') {
            return Err(format!(
                "{what}: '{}' is not a plain file name in {}",
                file.escape_debug(),
                self.dir.display()
            ));
        }
        if let Some(first) = self.claimed.get(&file.to_lowercase()) {
            return Err(format!(
                "{what} and {first} would both be written to {} (names are made safe for a \
                 file system and compared ignoring case); rename one",
                path.display()
            ));
        }
        self.claimed.insert(file.to_lowercase(), what.to_owned());
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::{push_f64, safe_name, write_table_blanks, OutputFiles, MAX_NAME_BYTES};
    use std::path::Path;

    fn shown(x: f64) -> String {
        let mut text = String::new();
        push_f64(&mut text, x);
        text
    }

    /// The formatter against Rust's `{:?}` (which the tables were written with before) on
    /// every kind of f64, and each text read back to the same bits.
    #[test]
    fn floats_are_written_as_debug_writes_them_and_read_back_bit_for_bit() {
        let mut special = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-4,
            1e-5,
            -1.5e-5,
            9.999999999999999e-5,
            f64::from_bits(1e-5f64.to_bits() + 1),
            9.99999e-6,
            // halfway: 512.58184814453125, Rust ...313, zmij (and Ryū) ...312
            f64::from(512.581_85_f32),
            -1.2345678901234565e17,
            1e15,
            1e16,
            9_999_999_999_999_998.0,
            123456789.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // 10^k and its neighbours, where the layouts switch
        for k in -330..=310 {
            let x = 10f64.powi(k);
            special.extend([
                x,
                -x,
                f64::from_bits(x.to_bits() + 1),
                f64::from_bits(x.to_bits() - 1),
            ]);
        }
        // random bit patterns (xorshift), and random values of the ranges results take
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..300_000 {
            special.push(f64::from_bits(next()));
            // f32 samples (C3D files store them), whose exact decimals are short
            special.push(f64::from(f32::from_bits(next() as u32)));
            let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
            special.push((unit - 0.5) * 10f64.powi((next() % 24) as i32 - 12));
        }
        for x in special {
            let text = shown(x);
            assert_eq!(text, format!("{x:?}"), "bits {:#x}", x.to_bits());
            let back: f64 = text.parse().unwrap();
            assert!(
                back.to_bits() == x.to_bits() || (x.is_nan() && back.is_nan()),
                "{text} reads back as {back:?}"
            );
        }
    }

    /// A table written over an earlier one that has a hard link is a new file (another
    /// inode), not the old one truncated: the hard link keeps the earlier text, and the new
    /// table holds exactly its own rows, however long the earlier one was.
    #[cfg(unix)]
    #[test]
    fn a_table_written_again_replaces_the_file_rather_than_truncating_it() {
        use std::os::unix::fs::MetadataExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.csv");
        let long = [1.0, 2.0, 3.0];
        write_table_blanks(&path, "time", &long, &[("a", &long[..])], &[]).unwrap();
        let first = std::fs::metadata(&path).unwrap().ino();
        let kept = dir.path().join("kept.csv");
        std::fs::hard_link(&path, &kept).unwrap();
        write_table_blanks(&path, "time", &[0.5], &[("a", &[7.0][..])], &[]).unwrap();
        assert_ne!(std::fs::metadata(&path).unwrap().ino(), first);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "time,a\n0.5,7.0\n");
        assert_eq!(
            std::fs::read_to_string(&kept).unwrap(),
            "time,a\n1.0,1.0\n2.0,2.0\n3.0,3.0\n"
        );
        // A directory in the way is refused by name, not removed.
        let error = write_table_blanks(dir.path(), "time", &[0.5], &[], &[]).unwrap_err();
        assert!(
            error.starts_with(&format!("cannot write {}: ", dir.path().display())),
            "{error}"
        );
        assert!(path.is_file());
    }

    /// A regular file of one name is written over in place, so freeing no blocks: a
    /// reader that opened it before sees the new text (a replaced file would keep the old
    /// one for it), cut to the new length when the old text was longer and grown when it
    /// was shorter; a hard-linked file is still replaced, its other name keeping the old text.
    #[cfg(unix)]
    #[test]
    fn an_own_file_is_written_over_in_place_to_its_new_length() {
        use std::io::{Read as _, Seek as _};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.txt");
        super::write_new(&path, b"a longer first text\n").unwrap();
        let mut before = std::fs::File::open(&path).unwrap();
        super::write_new(&path, b"second\n").unwrap();
        let mut seen = String::new();
        before.read_to_string(&mut seen).unwrap();
        assert_eq!(seen, "second\n");
        super::write_new(&path, b"a third, longest of all\n").unwrap();
        seen.clear();
        before.rewind().unwrap();
        before.read_to_string(&mut seen).unwrap();
        assert_eq!(seen, "a third, longest of all\n");
        let kept = dir.path().join("kept.txt");
        std::fs::hard_link(&path, &kept).unwrap();
        super::write_new(&path, b"fourth\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "fourth\n");
        assert_eq!(
            std::fs::read_to_string(&kept).unwrap(),
            "a third, longest of all\n"
        );
        // Through a symlink nothing is written: the link is replaced, its target kept.
        let target = dir.path().join("target.txt");
        std::fs::write(&target, "target").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        super::write_new(&link, b"fifth\n").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "target");
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_file());
        assert_eq!(std::fs::read_to_string(&link).unwrap(), "fifth\n");
    }

    /// A special file the user named as an output (here a FIFO, as `/dev/null` or
    /// `/dev/full` would be) is written to, not removed and replaced by a regular file.
    #[cfg(unix)]
    #[test]
    fn a_fifo_at_the_path_is_written_to_not_removed() {
        use std::io::Read as _;
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || {
                let mut text = String::new();
                std::fs::File::open(&fifo)
                    .unwrap()
                    .read_to_string(&mut text)
                    .unwrap();
                text
            })
        };
        super::write_new(&fifo, b"through the pipe").unwrap();
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
        assert_eq!(reader.join().unwrap(), "through the pipe");
    }

    /// The table as the `csv` crate wrote it before: the header quoted where a field needs
    /// it, blanks empty, the numbers as `{:?}`.
    #[test]
    fn tables_are_written_as_the_csv_crate_wrote_them() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let time = [0.0, 0.01, 1e-5];
        let a = [1.5, f64::NAN, -2e20];
        let b = [f64::NAN, 3.0, 0.1];
        let columns = [("a,x", &a[..]), ("say \"b\"", &b[..])];
        write_table_blanks(&path, "time", &time, &columns, &["say \"b\""]).unwrap();
        let mut expected = csv::Writer::from_writer(Vec::new());
        expected.write_record(["time", "a,x", "say \"b\""]).unwrap();
        for i in 0..3 {
            let b = if b[i].is_nan() {
                String::new()
            } else {
                format!("{:?}", b[i])
            };
            let row = [format!("{:?}", time[i]), format!("{:?}", a[i]), b];
            expected.write_record(&row).unwrap();
        }
        let expected = String::from_utf8(expected.into_inner().unwrap()).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
        assert_eq!(
            expected,
            "time,\"a,x\",\"say \"\"b\"\"\"\n0.0,1.5,\n0.01,NaN,3.0\n1e-5,-2e20,0.1\n"
        );
    }

    #[test]
    fn names_become_one_plain_component() {
        let safe = |name: &str| safe_name(name, "component").unwrap();
        assert_eq!(safe("calf"), "calf");
        assert_eq!(safe("../../pwned"), "_.._pwned");
        assert_eq!(safe("/abs/pwned"), "_abs_pwned");
        assert_eq!(safe("a/b"), "a_b");
        assert_eq!(safe("a\\b:c*d?\"<>|"), "a_b_c_d_____");
        assert_eq!(safe(".hidden"), "hidden");
        assert_eq!(safe("tab\there\0"), "tab_here_");
        assert_eq!(safe("con"), "_con");
        assert_eq!(safe("NUL.txt"), "_NUL.txt");
        assert_eq!(safe("com7"), "_com7");
        assert_eq!(safe("console"), "console");
        assert_eq!(safe("trailing. "), "trailing");
        let long = "é".repeat(150);
        let cut = safe(&long);
        assert!(cut.len() <= MAX_NAME_BYTES, "{}", cut.len());
        assert!(cut.starts_with("éé") && cut.contains('~'), "{cut}");
        assert_ne!(cut, safe(&format!("{long}x")));
        for nothing in ["..", ".", "/", " . / ", ""] {
            let e = safe_name(nothing, "component").unwrap_err();
            assert!(e.starts_with("component '"), "{e}");
        }
    }

    #[test]
    fn a_second_claim_of_a_name_is_refused() {
        let mut files = OutputFiles::new(Path::new("out"));
        let path = files.claim("a_b_N.svg", "the chart of 'a/b'").unwrap();
        assert_eq!(path, Path::new("out/a_b_N.svg"));
        let e = files.claim("A_b_n.svg", "the chart of 'a_b'").unwrap_err();
        assert!(
            e.contains("the chart of 'a_b' and the chart of 'a/b'"),
            "{e}"
        );
        for bad in ["../x.svg", "a/b.svg", "/x.svg", ".x", ".."] {
            assert!(files.claim(bad, "x").is_err(), "{bad}");
        }
    }
}
