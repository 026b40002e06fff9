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
    use super::{safe_name, OutputFiles, MAX_NAME_BYTES};
    use std::path::Path;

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
