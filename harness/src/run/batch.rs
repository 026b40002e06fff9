//! A folder of gait-lab trials through the FMU: `harness batch 'lab/**/*.c3d' --output out/`.
//!
//! Every trial (a `.c3d`, or a `.zip` holding one) runs as `harness run --input trial.c3d`
//! does ([`run_c3d`]), on all cores (rayon), with a progress bar on a terminal. Each gets
//! its own folder, `OUT/<name>/` (the trial's path below the pattern's fixed part, `/` as
//! `_`), and `OUT/batch.csv` has one row per stance of every trial (file, side, peaks and
//! their % stance, the comparison with the lab's moment, why a stance was skipped) and one
//! row per trial that failed, with its error. A bad file does not stop the batch: the run
//! goes on and lists the failures at the end. Charts are left out unless asked for
//! (`--plots`): drawing them costs more than the trial itself.

use super::lab::{csv_cell, run_c3d, stance_cells, LabRunConfig, LabRunResult, STANCE_COLUMNS};
use super::RunError;
use crate::kinematics::lab::LabOptions;
use crate::kinematics::Filter;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A batch's options.
#[derive(Debug, Clone)]
pub struct BatchConfig {
    /// The FMU every trial runs through.
    pub fmu: PathBuf,
    /// The trials, in the order their rows come in `batch.csv`.
    pub trials: Vec<PathBuf>,
    /// The folder of folders.
    pub out: PathBuf,
    /// Draw each trial's charts (SVG, PNG) too.
    pub plots: bool,
    /// A progress bar on stderr.
    pub progress: bool,
    /// The force plates' low-pass ([`LabOptions::plate_filter`]).
    pub plate_filter: Filter,
}

/// One trial's outcome.
pub struct Trial {
    /// The file.
    pub file: PathBuf,
    /// Its folder of results.
    pub out: PathBuf,
    /// The run, or why it failed.
    pub result: Result<LabRunResult, String>,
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

/// The files `patterns` name (glob patterns: `*`, `**`, `?`, `[…]`), sorted, each once;
/// an error for a bad pattern or one that names no file.
pub fn expand(patterns: &[String]) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    for pattern in patterns {
        let paths = glob::glob(pattern).map_err(|e| format!("pattern '{pattern}': {e}"))?;
        let mut found = 0;
        for path in paths {
            let path = path.map_err(|e| format!("pattern '{pattern}': {e}"))?;
            if path.is_file() {
                files.push(path);
                found += 1;
            }
        }
        if found == 0 {
            return Err(format!("pattern '{pattern}' names no file"));
        }
    }
    files.sort();
    files.dedup();
    Ok(files)
}

/// The folder name of `file`: its path below the longest folder all trials share, `/`
/// as `_`, without the `.c3d` / `.c3d.zip` ending.
fn folder_names(files: &[PathBuf]) -> Vec<String> {
    let common: PathBuf = files
        .iter()
        .map(|f| f.parent().unwrap_or(Path::new("")).to_path_buf())
        .reduce(|a, b| {
            a.components()
                .zip(b.components())
                .take_while(|(x, y)| x == y)
                .map(|(x, _)| x)
                .collect()
        })
        .unwrap_or_default();
    files
        .iter()
        .map(|f| {
            let relative = f.strip_prefix(&common).unwrap_or(f);
            let text = relative.to_string_lossy().replace(['/', '\\'], "_");
            let lower = text.to_ascii_lowercase();
            let cut = [".c3d.zip", ".c3d", ".zip"]
                .iter()
                .find(|e| lower.ends_with(*e))
                .map_or(0, |e| e.len());
            text[..text.len() - cut].to_owned()
        })
        .collect()
}

/// Runs every trial of `config` (see the module docs) and writes `batch.csv`.
pub fn run_batch(config: &BatchConfig) -> Result<BatchResult, RunError> {
    let started = Instant::now();
    std::fs::create_dir_all(&config.out)
        .map_err(|e| RunError::Output(format!("cannot create {}: {e}", config.out.display())))?;
    let names = folder_names(&config.trials);
    let bar = config.progress.then(|| {
        let bar = indicatif::ProgressBar::new(config.trials.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} trials, {elapsed} ({eta} to go)",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    });
    let trials: Vec<Trial> = config
        .trials
        .par_iter()
        .zip(&names)
        .map(|(file, name)| {
            let out = config.out.join(name);
            let lab = LabRunConfig {
                out: Some(out.clone()),
                plots: config.plots,
                options: LabOptions {
                    plate_filter: config.plate_filter,
                    ..LabOptions::default()
                },
                ..LabRunConfig::new(config.fmu.clone(), file.clone())
            };
            let result = run_c3d(&lab).map_err(|e| e.to_string());
            if let Some(bar) = &bar {
                bar.inc(1);
            }
            Trial {
                file: file.clone(),
                out,
                result,
            }
        })
        .collect();
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let table = config.out.join("batch.csv");
    std::fs::write(&table, batch_csv(&trials))
        .map_err(|e| RunError::Output(format!("cannot write {}: {e}", table.display())))?;
    Ok(BatchResult {
        trials,
        table,
        elapsed: started.elapsed(),
    })
}

/// `batch.csv`: one row per stance of every trial (`file`, then `stances.csv`'s columns),
/// one per failed trial (its error in the note).
fn batch_csv(trials: &[Trial]) -> String {
    let mut text = format!("file,{STANCE_COLUMNS}\n");
    let empty = ",".repeat(STANCE_COLUMNS.split(',').count() - 1);
    for trial in trials {
        let file = csv_cell(&trial.file.display().to_string());
        match &trial.result {
            Ok(result) => {
                for s in &result.stances {
                    let _ = writeln!(text, "{file},{}", stance_cells(s, result.body_mass.0));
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

    #[test]
    fn cells_with_commas_are_quoted() {
        assert_eq!(csv_cell("a, b"), "\"a, b\"");
        assert_eq!(csv_cell("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_cell("plain"), "plain");
    }
}
