//! The spec file of `harness versus`: the two runs, the stances and the muscles of the a
//! priori F_max, in TOML. Paths are relative to the spec file's folder.
//!
//! ```toml
//! stances = [[0.45, 1.003], [1.426, 1.799]]   # s, each [start, end]
//!
//! [id]                    # the ID-driven run: its tendon.force is the reference
//! inputs = ["id_walk.sto"]
//! mapping = "id_force_mapping.toml"
//! start_values = "id_force.start.toml"
//!
//! [emg]                   # the EMG-driven run, whose muscle.maxForce is fitted
//! inputs = ["coordinates.sto", "electromyography.sto"]
//! mapping = "emg_joint_mapping.toml"
//! start_values = "emg_joint.start.toml"
//!
//! [moment]                # optional: the reference ankle moment for tendon.ankleMoment
//! file = "id_walk.sto"
//! column = "ankle_angle_r_moment"
//!
//! [max_force]
//! osim = "subject_walk_scaled.osim"
//! muscles = ["gasmed_r", "gaslat_r", "soleus_r"]
//! scan_to = 2.0           # optional: scan F_max over 0..2 × the a priori one
//! scan_steps = 40         # optional: in 40 steps
//! tolerance = 1.0         # optional: the golden section's, N
//! ```

use crate::input_file::{Limit, HAND_WRITTEN_BYTES};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// One run of the pair: `harness run`'s `--input`, `--mapping` and `--start-values`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// The recordings; the first one's times are the time base.
    pub inputs: Vec<PathBuf>,
    /// Column → FMU input assignments.
    pub mapping: Option<PathBuf>,
    /// Parameters and start values (one `name = value` per line).
    pub start_values: Option<PathBuf>,
}

/// The reference ankle moment: a column of a recording, in the sign convention of
/// `tendon.ankleMoment` (OpenSim's: plantarflexion negative).
#[derive(Debug, Clone, PartialEq)]
pub struct MomentSpec {
    pub file: PathBuf,
    pub column: String,
}

/// Where the a priori `muscle.maxForce` comes from, and how the least-squares one is sought.
#[derive(Debug, Clone, PartialEq)]
pub struct MaxForceSpec {
    /// The OpenSim model.
    pub osim: PathBuf,
    /// The muscles the lumped unit stands for: the a priori F_max is the sum of their
    /// `max_isometric_force`.
    pub muscles: Vec<String>,
    /// The scan covers 0 … `scan_to` × the a priori F_max.
    pub scan_to: f64,
    /// In this many steps (one FMU run each, shared by every stance).
    pub scan_steps: usize,
    /// The golden section stops when its bracket is this narrow, N.
    pub tolerance: f64,
}

/// A whole spec file.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// The spec file (named in errors).
    pub source: PathBuf,
    /// The ID-driven run.
    pub id: RunSpec,
    /// The EMG-driven run.
    pub emg: RunSpec,
    /// The ankle moment compared with the EMG-driven run's `tendon.ankleMoment`.
    pub moment: Option<MomentSpec>,
    pub max_force: MaxForceSpec,
    /// The windows compared, s: [start, end] each.
    pub stances: Vec<(f64, f64)>,
}

impl Spec {
    /// Reads and checks a spec file.
    pub fn read(path: &Path) -> Result<Spec, String> {
        let limit = Limit::new("a versus spec", HAND_WRITTEN_BYTES);
        let text = crate::input_file::read_text(path, limit)
            .map_err(|e| format!("cannot read the spec {e}"))?;
        Spec::parse(&text, path)
    }

    /// Parses spec text; `source` is the file named in errors, and its folder the one the
    /// paths are relative to.
    pub fn parse(text: &str, source: &Path) -> Result<Spec, String> {
        let file = source.display().to_string();
        let table: Table = text.parse().map_err(|e: toml::de::Error| {
            format!("{file}: not a TOML file: {}", e.message().trim())
        })?;
        let at = Keys {
            file: &file,
            folder: source.parent().unwrap_or(Path::new("")),
        };
        at.only(&table, "", &["stances", "id", "emg", "moment", "max_force"])?;
        let stances = at.stances(&table)?;
        let id = at.run(&table, "id")?;
        let emg = at.run(&table, "emg")?;
        let moment = match table.get("moment") {
            None => None,
            Some(value) => {
                let moment = at.table(value, "moment")?;
                at.only(moment, "moment.", &["file", "column"])?;
                Some(MomentSpec {
                    file: at.path(moment, "moment.", "file")?,
                    column: at.string(moment, "moment.", "column")?,
                })
            }
        };
        let max_force = at.table(at.required(&table, "", "max_force")?, "max_force")?;
        at.only(
            max_force,
            "max_force.",
            &["osim", "muscles", "scan_to", "scan_steps", "tolerance"],
        )?;
        let muscles = at.strings(max_force, "max_force.", "muscles")?;
        if muscles.is_empty() {
            return Err(format!(
                "{file}: max_force.muscles is empty: name the muscles of the .osim whose \
                 max_isometric_force make the a priori F_max"
            ));
        }
        let positive = |key: &str, default: f64| -> Result<f64, String> {
            match max_force.get(key) {
                None => Ok(default),
                Some(value) => number(value).filter(|v| *v > 0.0).ok_or_else(|| {
                    format!(
                        "{file}: max_force.{key} = {}: expected a positive number",
                        show(value)
                    )
                }),
            }
        };
        let scan_steps = match max_force.get("scan_steps") {
            None => 40,
            Some(value) => value
                .as_integer()
                .filter(|n| (2..=10_000).contains(n))
                .map(|n| n as usize)
                .ok_or_else(|| {
                    format!(
                        "{file}: max_force.scan_steps = {}: expected an integer 2..10000",
                        show(value)
                    )
                })?,
        };
        Ok(Spec {
            source: source.to_path_buf(),
            id,
            emg,
            moment,
            max_force: MaxForceSpec {
                osim: at.path(max_force, "max_force.", "osim")?,
                muscles,
                scan_to: positive("scan_to", 2.0)?,
                scan_steps,
                tolerance: positive("tolerance", 1.0)?,
            },
            stances,
        })
    }
}

/// A finite TOML float or integer.
fn number(value: &Value) -> Option<f64> {
    match value {
        Value::Float(v) => Some(*v),
        // the spec's integers are small: exact below 2^53
        Value::Integer(v) => Some(*v as f64),
        _ => None,
    }
    .filter(|v| v.is_finite())
}

/// A TOML value as the spec would write it, for messages (a table as `{…}`).
fn show(value: &Value) -> String {
    match value {
        Value::String(s) => format!("{s:?}"),
        Value::Integer(v) => v.to_string(),
        Value::Float(v) => format!("{v:?}"),
        Value::Boolean(v) => v.to_string(),
        Value::Datetime(v) => v.to_string(),
        Value::Array(items) => format!(
            "[{}]",
            items.iter().map(show).collect::<Vec<_>>().join(", ")
        ),
        Value::Table(_) => "{…}".into(),
    }
}

/// Looks keys up in the spec, with errors that name the file and the key.
struct Keys<'a> {
    file: &'a str,
    folder: &'a Path,
}

impl Keys<'_> {
    /// Refuses keys of `table` (at `prefix`) other than `known`.
    fn only(&self, table: &Table, prefix: &str, known: &[&str]) -> Result<(), String> {
        match table.keys().find(|k| !known.contains(&k.as_str())) {
            Some(key) => Err(format!(
                "{}: unknown key {prefix}{key} (expected {})",
                self.file,
                known
                    .iter()
                    .map(|k| format!("{prefix}{k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            None => Ok(()),
        }
    }

    fn required<'t>(&self, table: &'t Table, prefix: &str, key: &str) -> Result<&'t Value, String> {
        table
            .get(key)
            .ok_or_else(|| format!("{}: missing key {prefix}{key}", self.file))
    }

    fn table<'t>(&self, value: &'t Value, key: &str) -> Result<&'t Table, String> {
        value.as_table().ok_or_else(|| {
            format!(
                "{}: {key} must be a table ([{key}]), not a {}",
                self.file,
                value.type_str()
            )
        })
    }

    fn string(&self, table: &Table, prefix: &str, key: &str) -> Result<String, String> {
        match self.required(table, prefix, key)? {
            Value::String(s) if !s.is_empty() => Ok(s.clone()),
            other => Err(format!(
                "{}: {prefix}{key} = {}: expected a non-empty string",
                self.file,
                show(other)
            )),
        }
    }

    fn path(&self, table: &Table, prefix: &str, key: &str) -> Result<PathBuf, String> {
        Ok(self.folder.join(self.string(table, prefix, key)?))
    }

    fn optional_path(
        &self,
        table: &Table,
        prefix: &str,
        key: &str,
    ) -> Result<Option<PathBuf>, String> {
        match table.get(key) {
            None => Ok(None),
            Some(_) => self.path(table, prefix, key).map(Some),
        }
    }

    fn strings(&self, table: &Table, prefix: &str, key: &str) -> Result<Vec<String>, String> {
        let value = self.required(table, prefix, key)?;
        let bad = || {
            format!(
                "{}: {prefix}{key} = {}: expected a list of non-empty strings",
                self.file,
                show(value)
            )
        };
        value
            .as_array()
            .ok_or_else(bad)?
            .iter()
            .map(|v| v.as_str().filter(|s| !s.is_empty()).map(str::to_owned))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(bad)
    }

    fn run(&self, table: &Table, key: &str) -> Result<RunSpec, String> {
        let run = self.table(self.required(table, "", key)?, key)?;
        let prefix = format!("{key}.");
        self.only(run, &prefix, &["inputs", "mapping", "start_values"])?;
        let inputs = self.strings(run, &prefix, "inputs")?;
        if inputs.is_empty() {
            return Err(format!(
                "{}: {key}.inputs is empty: the run needs at least one recording",
                self.file
            ));
        }
        Ok(RunSpec {
            inputs: inputs.iter().map(|f| self.folder.join(f)).collect(),
            mapping: self.optional_path(run, &prefix, "mapping")?,
            start_values: self.optional_path(run, &prefix, "start_values")?,
        })
    }

    fn stances(&self, table: &Table) -> Result<Vec<(f64, f64)>, String> {
        let value = self.required(table, "", "stances")?;
        let list = value.as_array().filter(|l| !l.is_empty()).ok_or_else(|| {
            format!(
                "{}: stances = {}: expected a list of [start, end] windows in s",
                self.file,
                show(value)
            )
        })?;
        list.iter()
            .enumerate()
            .map(|(k, window)| {
                let pair = window
                    .as_array()
                    .filter(|p| p.len() == 2)
                    .and_then(|p| number(&p[0]).zip(number(&p[1])))
                    .filter(|(start, end)| end > start);
                pair.ok_or_else(|| {
                    format!(
                        "{}: stances[{k}] = {}: expected [start, end] in s with end > start",
                        self.file,
                        show(window)
                    )
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = r#"
stances = [[0.45, 1.003], [1.426, 1.799]]
[id]
inputs = ["id.sto"]
mapping = "id.toml"
[emg]
inputs = ["q.sto", "emg.sto"]
start_values = "emg.start.toml"
[max_force]
osim = "m.osim"
muscles = ["gasmed_r", "soleus_r"]
scan_steps = 20
"#;

    fn parse(text: &str) -> Result<Spec, String> {
        Spec::parse(text, Path::new("dir/spec.toml"))
    }

    #[test]
    fn paths_are_relative_to_the_spec_and_the_scan_has_defaults() {
        let spec = parse(SPEC).unwrap();
        assert_eq!(spec.stances, vec![(0.45, 1.003), (1.426, 1.799)]);
        assert_eq!(spec.id.inputs, vec![PathBuf::from("dir/id.sto")]);
        assert_eq!(spec.id.mapping, Some(PathBuf::from("dir/id.toml")));
        assert_eq!(spec.id.start_values, None);
        assert_eq!(spec.emg.mapping, None);
        assert_eq!(spec.moment, None);
        assert_eq!(spec.max_force.osim, PathBuf::from("dir/m.osim"));
        assert_eq!(
            (
                spec.max_force.scan_to,
                spec.max_force.scan_steps,
                spec.max_force.tolerance
            ),
            (2.0, 20, 1.0)
        );
    }

    #[test]
    fn errors_name_the_file_the_key_and_the_value() {
        let cases = [
            (
                SPEC.replace("inputs = [\"id.sto\"]\n", ""),
                "missing key id.inputs",
            ),
            (
                SPEC.replace("mapping = ", "mappin = "),
                "unknown key id.mappin",
            ),
            (
                SPEC.replace("[0.45, 1.003]", "[1.003, 0.45]"),
                "stances[0] = [1.003, 0.45]",
            ),
            (
                SPEC.replace("scan_steps = 20", "scan_steps = 1"),
                "max_force.scan_steps = 1",
            ),
            (
                SPEC.replace("[\"gasmed_r\", \"soleus_r\"]", "[]"),
                "max_force.muscles is empty",
            ),
            (
                SPEC.replace("[max_force]", "[moment]\nfile = \"id.sto\"\n[max_force]"),
                "missing key moment.column",
            ),
        ];
        for (text, expected) in cases {
            let error = parse(&text).unwrap_err();
            assert!(error.starts_with("dir/spec.toml: "), "{error}");
            assert!(error.contains(expected), "{error} lacks {expected}");
        }
    }
}
