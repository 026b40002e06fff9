//! `harness batch --masses masses.csv`: a lab's body masses, per trial or per subject.
//!
//! The table is a CSV with the header `name,body_mass_kg` and one row per trial or subject:
//! a name is a trial's when it is one trial's file stem (`walk` for `walk.c3d.zip`) or its
//! path below the folder the trials share (`s1/walk`, `s1/walk.c3d.zip`); any other name is
//! a subject's, as SUBJECTS:NAMES of the C3D files (or `--subject`) names them. Every row
//! must name something: a typo must not leave a trial on another mass without a word.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The largest table read, bytes (a lab's masses are a few kB).
const MAX_BYTES: u64 = 16 << 20;

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct MassRow {
    /// Its line in the file.
    pub line: u64,
    /// The trial or subject it names.
    pub name: String,
    /// Body mass, kg.
    pub kg: f64,
}

/// A table of masses, read and checked.
#[derive(Debug, Clone)]
pub struct Masses {
    /// The file.
    pub path: PathBuf,
    /// Its rows, in file order.
    pub rows: Vec<MassRow>,
}

impl Masses {
    /// Reads `path` (see the module docs): an error names the file and line of a bad
    /// header, a bad number or a name given twice.
    pub fn read(path: &Path) -> Result<Masses, String> {
        let file = path.display();
        let metadata = std::fs::metadata(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
        if !metadata.is_file() || metadata.len() > MAX_BYTES {
            return Err(format!(
                "{file}: not a regular file of at most {MAX_BYTES} bytes"
            ));
        }
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
        Masses::parse(&text, path)
    }

    /// [`Masses::read`] on the text of `path`.
    pub fn parse(text: &str, path: &Path) -> Result<Masses, String> {
        let file = path.display();
        // line by line: the csv crate's own line count skips blank lines
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i as u64 + 1, l))
            .filter(|(_, l)| !l.trim().is_empty());
        let header = lines
            .next()
            .map_or(Ok(Vec::new()), |(n, l)| cells(l, n, path))?;
        if header != ["name", "body_mass_kg"] {
            return Err(format!(
                "{file}: line 1: the header must be `name,body_mass_kg`, not `{}`",
                header.join(",")
            ));
        }
        let mut rows: Vec<MassRow> = Vec::new();
        for (line, text) in lines {
            let cells = cells(text, line, path)?;
            let [name, kg] = cells.as_slice() else {
                return Err(format!(
                    "{file}: line {line}: {} cells, expected 2 (name,body_mass_kg)",
                    cells.len()
                ));
            };
            let kg = kg
                .parse::<f64>()
                .ok()
                .filter(|m| m.is_finite() && *m > 0.0)
                .ok_or_else(|| {
                    format!(
                        "{file}: line {line}: body_mass_kg '{kg}' of '{name}' is not a positive \
                         number of kg"
                    )
                })?;
            if name.is_empty() {
                return Err(format!("{file}: line {line}: the name is empty"));
            }
            if let Some(first) = rows.iter().find(|r| r.name == *name) {
                return Err(format!(
                    "{file}: line {line}: '{name}' is given on line {} already",
                    first.line
                ));
            }
            rows.push(MassRow {
                line,
                name: name.clone(),
                kg,
            });
        }
        Ok(Masses {
            path: path.to_path_buf(),
            rows,
        })
    }

    /// Each trial's mass from the table and where it came from (`masses.csv line 3, trial
    /// s1/walk`), `None` for a trial no row names: a trial's own row, else its subject's.
    /// `trials[i]` are the names trial i answers to, `subjects(i)` its subject's name
    /// (called only when a row names no trial). An error names a row that names several
    /// trials, or no trial and no subject.
    pub fn assign(
        &self,
        trials: &[Vec<String>],
        subjects: impl Fn() -> Vec<Option<String>>,
    ) -> Result<Vec<Option<(f64, String)>>, String> {
        let file = self.path.display();
        let mut masses: Vec<Option<(f64, String)>> = vec![None; trials.len()];
        let mut others = Vec::new();
        for row in &self.rows {
            let named: Vec<usize> = (0..trials.len())
                .filter(|&i| trials[i].contains(&row.name))
                .collect();
            match named.as_slice() {
                [] => others.push(row),
                [i] => {
                    masses[*i] = Some((
                        row.kg,
                        format!("{file} line {}, trial {}", row.line, row.name),
                    ))
                }
                _ => {
                    return Err(format!(
                        "{file}: line {}: '{}' names {} trials ({}): name one by its path below \
                         the folder they share",
                        row.line,
                        row.name,
                        named.len(),
                        named
                            .iter()
                            .map(|&i| trials[i].last().map_or("", String::as_str))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                }
            }
        }
        if others.is_empty() {
            return Ok(masses);
        }
        let subjects = subjects();
        let by_subject: HashMap<&str, &MassRow> =
            others.iter().map(|r| (r.name.as_str(), *r)).collect();
        for row in &others {
            if !subjects
                .iter()
                .any(|s| s.as_deref() == Some(row.name.as_str()))
            {
                let known = trials
                    .iter()
                    .flatten()
                    .chain(subjects.iter().flatten())
                    .map(String::as_str);
                let close = crate::names::close_names(&row.name, known);
                return Err(format!(
                    "{file}: line {}: '{}' names no trial (its file stem or path below the \
                     folder the trials share) and no subject (SUBJECTS:NAMES){}",
                    row.line,
                    row.name,
                    if close.is_empty() {
                        String::new()
                    } else {
                        format!("; did you mean {}?", close.join(", "))
                    }
                ));
            }
        }
        for (mass, subject) in masses.iter_mut().zip(&subjects) {
            if let (None, Some(row)) = (&mass, subject.as_deref().and_then(|s| by_subject.get(s))) {
                *mass = Some((
                    row.kg,
                    format!("{file} line {}, subject {}", row.line, row.name),
                ));
            }
        }
        Ok(masses)
    }
}

/// The cells of one CSV line (quotes as in CSV), trimmed.
fn cells(line: &str, number: u64, path: &Path) -> Result<Vec<String>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .from_reader(line.as_bytes());
    match reader.records().next() {
        Some(Ok(record)) => Ok(record.iter().map(str::to_owned).collect()),
        Some(Err(e)) => Err(format!("{}: line {number}: {e}", path.display())),
        None => Ok(Vec::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Result<Masses, String> {
        Masses::parse(text, Path::new("masses.csv"))
    }

    #[test]
    fn rows_are_read_with_their_lines_and_bad_ones_named() {
        let t = table("name,body_mass_kg\nwalk, 80\n\ns1/run,65.5\n").unwrap();
        let lines: Vec<(u64, &str, f64)> = t
            .rows
            .iter()
            .map(|r| (r.line, r.name.as_str(), r.kg))
            .collect();
        assert_eq!(lines, [(2, "walk", 80.0), (4, "s1/run", 65.5)]);
        let e = table("name,body_mass_kg\nwalk,80\nrun,8O\n").unwrap_err();
        assert!(
            e.contains("masses.csv: line 3: body_mass_kg '8O' of 'run'"),
            "{e}"
        );
        let e = table("name,body_mass_kg\nwalk,-1\n").unwrap_err();
        assert!(e.contains("line 2") && e.contains("positive"), "{e}");
        let e = table("trial,mass\nwalk,80\n").unwrap_err();
        assert!(
            e.contains("line 1: the header must be `name,body_mass_kg`"),
            "{e}"
        );
        let e = table("name,body_mass_kg\nwalk,80\nwalk,81\n").unwrap_err();
        assert!(e.contains("line 3: 'walk' is given on line 2"), "{e}");
        let e = table("name,body_mass_kg\nwalk,80,kg\n").unwrap_err();
        assert!(e.contains("line 2: 3 cells"), "{e}");
    }

    #[test]
    fn a_trial_row_beats_its_subject_row_and_a_stray_row_is_an_error() {
        let trials = [
            vec!["walk".to_owned(), "s1/walk".to_owned()],
            vec!["run".to_owned(), "s1/run".to_owned()],
            vec!["walk".to_owned(), "s2/walk".to_owned()],
        ];
        let subjects = || vec![Some("anna".to_owned()), Some("anna".to_owned()), None];
        let t = table("name,body_mass_kg\nanna,70\ns1/walk,71\n").unwrap();
        let masses = t.assign(&trials, subjects).unwrap();
        assert_eq!(
            masses[0],
            Some((71.0, "masses.csv line 3, trial s1/walk".to_owned()))
        );
        assert_eq!(
            masses[1],
            Some((70.0, "masses.csv line 2, subject anna".to_owned()))
        );
        assert_eq!(masses[2], None);
        let e = table("name,body_mass_kg\nwalk,71\n")
            .unwrap()
            .assign(&trials, subjects)
            .unwrap_err();
        assert!(
            e.contains("line 2: 'walk' names 2 trials (s1/walk, s2/walk)"),
            "{e}"
        );
        let e = table("name,body_mass_kg\nana,71\n")
            .unwrap()
            .assign(&trials, subjects)
            .unwrap_err();
        assert!(
            e.contains("line 2: 'ana' names no trial") && e.contains("did you mean anna"),
            "{e}"
        );
    }
}
