//! A folder of gait-lab trials through the FMU: `harness batch 'lab/**/*.c3d' --output out/`.
//!
//! Every trial (a `.c3d`, or a `.zip` holding one) runs as `harness run --input trial.c3d`
//! does ([`run_c3d_read`](crate::lab::run_c3d_read)) with the same options (one marker profile, `--body-mass`, …), on
//! all cores (rayon), with a progress bar on a terminal. Each gets its own folder,
//! `OUT/<name>/` (`folder_names`), and `OUT/batch.csv` has one row per stance of every
//! trial (file, the body mass and where it came from, side, peaks and their % stance, the
//! comparison with the lab's moment, why a stance was skipped) and one row per trial that
//! failed, with its error. A bad file does not stop the batch: the run goes on and lists
//! the failures at the end. Charts are left out unless asked for (`--plots svg` or `png`): drawing them
//! costs more than the trial itself. Body masses per trial or subject come from a table
//! ([`Masses`]).

use super::lab::{
    csv_cell, read_trial, run_c3d_with, stance_cells, LabRunConfig, LabRunResult, Phases,
    STANCE_COLUMNS,
};
use super::masses::Masses;
use super::{open, Plots, RunError};
use crate::importer::Fmu;
use crate::kinematics::subjects::subject_name;
use rayon::prelude::*;
use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};
use std::time::{Duration, Instant};

/// A batch's options.
#[derive(Debug, Clone)]
pub struct BatchConfig {
    /// The trials, in the order their rows come in `batch.csv`.
    pub trials: Vec<PathBuf>,
    /// The folder of folders.
    pub out: PathBuf,
    /// A progress bar on stderr.
    pub progress: bool,
    /// Every trial's run as `harness run --input` takes it (FMU, profile, `--body-mass`,
    /// times, plates, charts); its `input` and `out` are each trial's.
    pub trial: LabRunConfig,
    /// A table of body masses per trial or subject (`--masses`), before `--body-mass`.
    pub masses: Option<PathBuf>,
}

impl BatchConfig {
    /// A batch of `trials` through `fmu` into `out` with `harness run`'s defaults, no charts.
    pub fn new(fmu: PathBuf, trials: Vec<PathBuf>, out: PathBuf) -> BatchConfig {
        BatchConfig {
            trials,
            out,
            progress: false,
            trial: LabRunConfig {
                plots: Plots::None,
                ..LabRunConfig::new(fmu, PathBuf::new())
            },
            masses: None,
        }
    }
}

/// One trial's outcome.
pub struct Trial {
    /// The file.
    pub file: PathBuf,
    /// Its folder of results.
    pub out: PathBuf,
    /// The run, or why it failed.
    pub result: Result<LabRunResult, String>,
    /// Wall time of the trial on its thread.
    pub elapsed: Duration,
}

/// What a batch did.
pub struct BatchResult {
    /// Every trial, in [`BatchConfig::trials`] order.
    pub trials: Vec<Trial>,
    /// `batch.csv`.
    pub table: PathBuf,
    /// Wall-clock time of the whole batch.
    pub elapsed: Duration,
}

impl BatchResult {
    /// The trials that failed.
    pub fn failed(&self) -> impl Iterator<Item = &Trial> {
        self.trials.iter().filter(|t| t.result.is_err())
    }
}

/// The files `patterns` name (glob patterns: `*`, `**`, `?`, `[…]`), sorted, each file once
/// (by device and inode: a link to a trial, or a second pattern naming it, adds nothing);
/// an error for a bad pattern or one that names no file. Folders reached through links
/// are walked once each, so a link back up the tree (`lab/loop -> .`) ends.
pub fn expand(patterns: &[String]) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    for pattern in patterns {
        let found = matching_files(pattern)?;
        if found.is_empty() {
            return Err(format!("pattern '{pattern}' names no file"));
        }
        files.extend(found);
    }
    // of two paths to one file the one that is no link is kept
    files.sort_by_key(|f| (f.is_symlink(), f.clone()));
    let mut seen = HashSet::new();
    files.retain(|f| file_id(f).is_none_or(|id| seen.insert(id)));
    files.sort();
    Ok(files)
}

/// A file's device and inode, following links (`None` when it cannot be read: its run
/// then says why).
fn file_id(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

/// The files `pattern` matches: the folder before its first wildcard walked (to the
/// pattern's depth, any depth for `**`), each folder once by its [`file_id`].
fn matching_files(pattern: &str) -> Result<Vec<PathBuf>, String> {
    let bad = |e: &dyn std::fmt::Display| format!("pattern '{pattern}': {e}");
    let compiled = glob::Pattern::new(pattern).map_err(|e| bad(&e))?;
    let Some(wild) = pattern.find(['*', '?', '[']) else {
        let path = PathBuf::from(pattern);
        return Ok(if path.is_file() {
            vec![path]
        } else {
            Vec::new()
        });
    };
    let (root, rest) = match pattern[..wild].rfind('/') {
        Some(0) => ("/", &pattern[1..]),
        Some(slash) => (&pattern[..slash], &pattern[slash + 1..]),
        None => ("", pattern),
    };
    let depth = (!rest.contains("**")).then(|| rest.split('/').count());
    let options = glob::MatchOptions {
        require_literal_separator: true,
        ..glob::MatchOptions::new()
    };
    let mut walk = Walk {
        visited: HashSet::new(),
        files: Vec::new(),
        matches: |path: &Path| compiled.matches_path_with(path, options),
    };
    let root = PathBuf::from(root);
    walk.visited.extend(file_id(if root.as_os_str().is_empty() {
        Path::new(".")
    } else {
        &root
    }));
    walk.folder(&root, depth).map_err(|e| bad(&e))?;
    Ok(walk.files)
}

/// A walk of folders for [`matching_files`].
struct Walk<F: Fn(&Path) -> bool> {
    /// The folders entered, by [`file_id`].
    visited: HashSet<(u64, u64)>,
    /// The files matched, in walk order.
    files: Vec<PathBuf>,
    matches: F,
}

impl<F: Fn(&Path) -> bool> Walk<F> {
    /// Walks `folder` (`""`: the current one) `depth` levels down (`None`: all).
    fn folder(&mut self, folder: &Path, depth: Option<usize>) -> Result<(), String> {
        use std::os::unix::fs::MetadataExt;
        let read = if folder.as_os_str().is_empty() {
            Path::new(".")
        } else {
            folder
        };
        let entries = std::fs::read_dir(read).map_err(|e| format!("{}: {e}", read.display()))?;
        // links after the real entries: a folder reached both ways is walked by its own path
        let mut names: Vec<_> = entries
            .filter_map(|e| e.ok())
            .map(|e| (e.file_type().is_ok_and(|t| t.is_symlink()), e.file_name()))
            .collect();
        names.sort();
        for (_, name) in names {
            let path = folder.join(name);
            // through links; a dangling one is no file
            let Ok(metadata) = std::fs::metadata(&path) else {
                continue;
            };
            if metadata.is_file() && (self.matches)(&path) {
                self.files.push(path);
            } else if metadata.is_dir()
                && depth != Some(1)
                && self.visited.insert((metadata.dev(), metadata.ino()))
            {
                self.folder(&path, depth.map(|d| d - 1))?;
            }
        }
        Ok(())
    }
}

/// The folder each trial's results go to, below OUT: its path below the longest folder all
/// trials share, `/` as `_`, without the `.c3d` / `.c3d.zip` / `.zip` ending; with the ending
/// when two trials would share a name (`walk.c3d`, `walk.c3d.zip`), and then `~2`, `~3`, … in
/// trial order if they still would (compared ignoring case, as some file systems do). A name
/// of dots only, or none, gets a leading `_`: every name is one plain folder inside OUT.
fn folder_names(files: &[PathBuf]) -> Vec<String> {
    let common = common_folder(files);
    let full: Vec<String> = files
        .iter()
        .map(|f| {
            let relative = f.strip_prefix(&common).unwrap_or(f);
            relative
                .to_string_lossy()
                .replace(|c: char| c == '/' || c == '\\' || c.is_control(), "_")
        })
        .collect();
    let short: Vec<String> = full.iter().map(|f| without_ending(f).to_owned()).collect();
    let lower: Vec<String> = short.iter().map(|s| s.to_lowercase()).collect();
    let mut taken: HashSet<String> = HashSet::from(["batch.csv".to_owned()]);
    let mut names = Vec::new();
    for (i, (full, short)) in full.iter().zip(&short).enumerate() {
        let shared = lower.iter().filter(|l| **l == lower[i]).count() > 1;
        let base = plain_folder(if shared || lower[i] == "batch.csv" {
            full
        } else {
            short
        });
        let mut name = base.clone();
        let mut n = 2;
        while !taken.insert(name.to_lowercase()) {
            name = format!("{base}~{n}");
            n += 1;
        }
        names.push(name);
    }
    names
}

/// `name` as one plain folder name: `_` before a name of dots only (`..`) or an empty one.
fn plain_folder(name: &str) -> String {
    let name = if name.chars().all(|c| c == '.') {
        format!("_{name}")
    } else {
        name.to_owned()
    };
    debug_assert!(matches!(
        Path::new(&name).components().collect::<Vec<_>>().as_slice(),
        [Component::Normal(_)]
    ));
    name
}

/// `name` without a trial's ending (`.c3d`, `.c3d.zip`, `.zip`, any case).
fn without_ending(name: &str) -> &str {
    let lower = name.to_ascii_lowercase();
    let cut = [".c3d.zip", ".c3d", ".zip"]
        .iter()
        .find(|e| lower.ends_with(*e))
        .map_or(0, |e| e.len());
    &name[..name.len() - cut]
}

/// The longest folder every one of `files` is in.
fn common_folder(files: &[PathBuf]) -> PathBuf {
    files
        .iter()
        .map(|f| f.parent().unwrap_or(Path::new("")).to_path_buf())
        .reduce(|a, b| {
            a.components()
                .zip(b.components())
                .take_while(|(x, y)| x == y)
                .map(|(x, _)| x)
                .collect()
        })
        .unwrap_or_default()
}

/// The names a row of the masses table may give a trial: its file stem, its path below
/// the shared folder without and with its ending (`walk`, `s1/walk`, `s1/walk.c3d.zip`).
fn trial_names(files: &[PathBuf]) -> Vec<Vec<String>> {
    let common = common_folder(files);
    files
        .iter()
        .map(|f| {
            let name = f
                .file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default();
            let relative = f
                .strip_prefix(&common)
                .unwrap_or(f)
                .to_string_lossy()
                .replace('\\', "/");
            let mut names = vec![without_ending(&name).to_owned()];
            names.push(without_ending(&relative).to_owned());
            names.push(relative);
            names.dedup();
            names
        })
        .collect()
}

/// Each trial's body mass from `config.masses`, else `--body-mass`, and where it came from;
/// `None`: the C3D's own (an error on a table row that names nothing).
fn trial_masses(config: &BatchConfig) -> Result<Vec<Option<(f64, String)>>, RunError> {
    let given = vec![config.trial.body_mass.clone(); config.trials.len()];
    let Some(path) = &config.masses else {
        return Ok(given);
    };
    let table = Masses::read(path).map_err(RunError::Config)?;
    let subject = config.trial.subject.as_deref();
    // the files' subjects, read only when a row names no trial
    let subjects = || {
        config
            .trials
            .par_iter()
            .map(|f| read_trial(f).ok().and_then(|c| subject_name(&c, subject)))
            .collect()
    };
    let masses = table
        .assign(&trial_names(&config.trials), subjects)
        .map_err(RunError::Config)?;
    Ok(masses
        .into_iter()
        .zip(given)
        .map(|(t, g)| t.or(g))
        .collect())
}

/// Runs one trial of a batch with its body mass (`None`: the file's) through `fmu` (`None`:
/// it did not open, and the trial opens it to say why, as `harness run` would).
fn run_trial(
    config: &BatchConfig,
    file: &Path,
    out: PathBuf,
    body_mass: Option<(f64, String)>,
    fmu: Option<&Fmu>,
) -> Result<LabRunResult, String> {
    let started = Instant::now();
    let c3d = read_trial(file)?;
    let read = started.elapsed();
    if body_mass.is_none() && c3d.mass.is_none() {
        return Err(format!(
            "{}: no body mass (the file has no PROCESSING:Bodymass, SUBJECTS:MASS, … above 0): \
             give --body-mass or a row in {}",
            file.display(),
            config
                .masses
                .as_ref()
                .map_or("a --masses table".to_owned(), |m| m.display().to_string())
        ));
    }
    let lab = LabRunConfig {
        input: file.to_path_buf(),
        out: Some(out),
        body_mass,
        ..config.trial.clone()
    };
    let mut result = run_c3d_with(&lab, &c3d, fmu).map_err(|e| e.to_string())?;
    result.phases.read = read;
    Ok(result)
}

/// Runs every trial of `config` (see the module docs) and writes `batch.csv`.
pub fn run_batch(config: &BatchConfig) -> Result<BatchResult, RunError> {
    let started = Instant::now();
    let masses = trial_masses(config)?;
    // opened once for every trial (unzipped, its library loaded)
    let fmu = open(&config.trial.fmu).ok();
    // a setting the FMU refuses (a name of no variable, a bad value) is refused once, by
    // name, before any trial runs: it would fail every trial alike
    if let Some(fmu) = &fmu {
        for setting in &config.trial.settings {
            setting
                .resolve(fmu)
                .map_err(|e| RunError::Config(e.to_string()))?;
        }
    }
    std::fs::create_dir_all(&config.out)
        .map_err(|e| RunError::Output(format!("cannot create {}: {e}", config.out.display())))?;
    let names = folder_names(&config.trials);
    let bar = config.progress.then(|| {
        crate::progress::bar(
            config.trials.len() as u64,
            "{bar:40} {pos}/{len} trials, {elapsed} ({eta} to go)",
        )
    });
    let trials: Vec<Trial> = config
        .trials
        .par_iter()
        .zip(&names)
        .zip(masses)
        .map(|((file, name), mass)| {
            let out = config.out.join(name);
            let started = Instant::now();
            let result = run_trial(config, file, out.clone(), mass, fmu.as_ref());
            if let Some(bar) = &bar {
                bar.inc(1);
            }
            Trial {
                file: file.clone(),
                out,
                result,
                elapsed: started.elapsed(),
            }
        })
        .collect();
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let table = config.out.join("batch.csv");
    harness_report::output::write_new(&table, batch_csv(&trials).as_bytes())
        .map_err(|e| RunError::Output(format!("cannot write {}: {e}", table.display())))?;
    Ok(BatchResult {
        trials,
        table,
        elapsed: started.elapsed(),
    })
}

/// `batch.csv`: one row per stance of every trial (`file`, the body mass and where it came
/// from, then `stances.csv`'s columns), one per failed trial (its error in the note).
fn batch_csv(trials: &[Trial]) -> String {
    let mut text = format!("file,body_mass_kg,body_mass_from,{STANCE_COLUMNS}\n");
    let empty = ",".repeat(STANCE_COLUMNS.split(',').count() + 1);
    for trial in trials {
        let file = csv_cell(&trial.file.display().to_string());
        match &trial.result {
            Ok(result) => {
                let (kg, from) = &result.body_mass;
                let from = csv_cell(from);
                for s in &result.stances {
                    let _ = writeln!(text, "{file},{kg},{from},{}", stance_cells(s, *kg));
                }
            }
            Err(error) => {
                let note = csv_cell(&format!("failed: {error}"));
                let _ = writeln!(text, "{file},{empty}{note}");
            }
        }
    }
    text
}

/// What the batch prints at its end: counts, time, the failures with their errors.
pub fn summary_text(result: &BatchResult) -> String {
    let n = result.trials.len();
    let failed: Vec<&Trial> = result.failed().collect();
    let stances: usize = result
        .trials
        .iter()
        .filter_map(|t| t.result.as_ref().ok())
        .map(|r| r.stances.iter().filter(|s| s.curves.is_some()).count())
        .sum();
    let seconds = result.elapsed.as_secs_f64();
    let mut text = format!(
        "{} of {n} trials run, {stances} stances measured, in {seconds:.1} s ({:.1} trials/s); \
         {}\n",
        n - failed.len(),
        n as f64 / seconds.max(1e-9),
        result.table.display()
    );
    text.push_str(&phases_line(result));
    if !failed.is_empty() {
        let _ = writeln!(text, "{} failed:", failed.len());
        for t in failed {
            if let Err(error) = &t.result {
                // (the reader's errors start with the file already)
                let file = t.file.display().to_string();
                if error.starts_with(&file) {
                    let _ = writeln!(text, "  {error}");
                } else {
                    let _ = writeln!(text, "  {file}: {error}");
                }
            }
        }
    }
    text
}

/// The time per phase summed over the trials' threads (so over a batch on all cores they
/// add up to more than its wall time), in s: read, filter, kinematics, FMU, write, and
/// the rest of the trials' time (failed trials' included).
fn phases_line(result: &BatchResult) -> String {
    let mut sum = Phases::default();
    for phases in result
        .trials
        .iter()
        .filter_map(|t| Some(t.result.as_ref().ok()?.phases))
    {
        sum.read += phases.read;
        sum.filter += phases.filter;
        sum.kinematics += phases.kinematics;
        sum.fmu += phases.fmu;
        sum.write += phases.write;
    }
    let busy: Duration = result.trials.iter().map(|t| t.elapsed).sum();
    let named = sum.read + sum.filter + sum.kinematics + sum.fmu + sum.write;
    let s = |d: Duration| d.as_secs_f64();
    format!(
        "time per phase, summed over the threads: read {:.3} s, filter {:.3} s, kinematics \
         {:.3} s, FMU {:.3} s, write {:.3} s, other {:.3} s\n",
        s(sum.read),
        s(sum.filter),
        s(sum.kinematics),
        s(sum.fmu),
        s(sum.write),
        s(busy.saturating_sub(named))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folder_names_are_paths_below_the_shared_folder() {
        let files = [
            PathBuf::from("lab/s1/walk.c3d"),
            PathBuf::from("lab/s2/walk.C3D"),
            PathBuf::from("lab/s2/run.c3d.zip"),
        ];
        assert_eq!(folder_names(&files), ["s1_walk", "s2_walk", "s2_run"]);
        assert_eq!(folder_names(&files[..1]), ["walk"]);
    }

    /// `lab/loop -> .` made the glob run lab's trials 41 times over (two such links never
    /// ended); now every folder is walked once and every file taken once.
    #[test]
    fn links_neither_loop_nor_run_a_trial_twice() {
        use std::os::unix::fs::symlink;
        let dir = tempfile::tempdir().unwrap();
        let lab = dir.path().join("lab");
        std::fs::create_dir_all(lab.join("s1")).unwrap();
        for file in ["walk.c3d", "s1/run.c3d.zip", "notes.txt"] {
            std::fs::write(lab.join(file), "").unwrap();
        }
        symlink(".", lab.join("loop")).unwrap();
        symlink("..", lab.join("s1/up")).unwrap();
        let pattern = |p: &str| vec![format!("{}/{p}", lab.display())];
        let expected = [lab.join("s1/run.c3d.zip"), lab.join("walk.c3d")];
        assert_eq!(expand(&pattern("**/*.c3d*")).unwrap(), expected);
        // a second loop, a link to a trial, a link to a folder, the same file by two patterns
        symlink(".", lab.join("loop2")).unwrap();
        symlink("walk.c3d", lab.join("alias.c3d")).unwrap();
        symlink("s1", lab.join("a_s1")).unwrap();
        assert_eq!(expand(&pattern("**/*.c3d*")).unwrap(), expected);
        let mut both = pattern("*.c3d");
        both.extend(pattern("**/walk.c3d"));
        assert_eq!(expand(&both).unwrap(), [lab.join("walk.c3d")]);
        // a pattern's depth is kept: `*` is one folder's names, `**` any depth, `?` a letter
        assert_eq!(
            expand(&pattern("*/*.c3d.zip")).unwrap(),
            [lab.join("s1/run.c3d.zip")]
        );
        assert_eq!(
            expand(&pattern("walk.c3?")).unwrap(),
            [lab.join("walk.c3d")]
        );
        let e = expand(&pattern("*.C3D")).unwrap_err();
        assert!(e.contains("names no file"), "{e}");
        let e = expand(&pattern("[*.c3d")).unwrap_err();
        assert!(e.contains("pattern '"), "{e}");
    }

    #[test]
    fn two_trials_never_share_a_folder() {
        let files = [
            PathBuf::from("lab/run.c3d"),
            PathBuf::from("lab/walk.c3d"),
            PathBuf::from("lab/walk.c3d.zip"),
        ];
        assert_eq!(folder_names(&files), ["run", "walk.c3d", "walk.c3d.zip"]);
        // `/` as `_` makes s1/walk.c3d and s1_walk.c3d one name, WALK.c3d another on a
        // file system that ignores case; batch.csv is taken
        let files = [
            PathBuf::from("lab/WALK.c3d"),
            PathBuf::from("lab/batch.csv.c3d"),
            PathBuf::from("lab/s1/walk.c3d"),
            PathBuf::from("lab/s1_walk.c3d"),
            PathBuf::from("lab/walk.c3d"),
        ];
        assert_eq!(
            folder_names(&files),
            [
                "WALK.c3d",
                "batch.csv.c3d",
                "s1_walk.c3d",
                "s1_walk.c3d~2",
                "walk.c3d~2"
            ]
        );
        let names = folder_names(&files);
        let distinct: HashSet<String> = names.iter().map(|n| n.to_lowercase()).collect();
        assert_eq!(distinct.len(), names.len(), "{names:?}");
    }

    #[test]
    fn folder_names_stay_inside_the_output_folder() {
        let files = [
            PathBuf::from("/abs/lab/x.c3d"),
            PathBuf::from("lab/..c3d"),
            PathBuf::from("lab/.c3d.zip"),
            PathBuf::from("lab/...c3d"),
            PathBuf::from("../up/y.c3d"),
        ];
        let names = folder_names(&files);
        assert_eq!(names, ["_abs_lab_x", "lab_.", "lab_", "lab_..", ".._up_y"]);
        let names = folder_names(&files[1..4]);
        assert_eq!(names, ["_.", "_", "_.."]);
        for name in names {
            let out = Path::new("out").join(&name);
            assert_eq!(out.components().count(), 2, "{name}");
            assert!(matches!(
                out.components().next_back(),
                Some(Component::Normal(_))
            ));
        }
    }

    #[test]
    fn cells_with_commas_are_quoted() {
        assert_eq!(csv_cell("a, b"), "\"a, b\"");
        assert_eq!(csv_cell("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_cell("plain"), "plain");
    }
}
