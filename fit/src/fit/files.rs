//! Writing a fit's files: the JSON report, the FMU start values, the fitted curve
//! as CSV, and the plots.

use super::start_values::{start_value_lines, write_start_values};
use super::{plot, FitError, FitReport, UnitParameters};
use crate::plot::Plots;
use achilles_model::names;
use achilles_model::Drive;
use std::path::{Path, PathBuf};

/// Where [`write_outputs`] puts its files.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputPaths {
    /// The JSON report.
    pub json: PathBuf,
    /// The start-value file [default: the JSON's name with `.start.toml`].
    pub start_values: PathBuf,
    /// The fitted curve [default: the JSON's name with `.fitted.csv`].
    pub fitted_csv: PathBuf,
    /// Folder for the plots, if any.
    pub plot_dir: Option<PathBuf>,
    /// The plots written there (`--plots`: SVG, or SVG and PNG).
    pub plots: Plots,
}

impl OutputPaths {
    /// The defaults beside `json`.
    pub fn beside(json: &Path) -> OutputPaths {
        OutputPaths {
            json: json.to_path_buf(),
            start_values: json.with_extension("start.toml"),
            fitted_csv: json.with_extension("fitted.csv"),
            plot_dir: None,
            plots: Plots::Svg,
        }
    }
}

/// Writes the JSON report, then the side files: the start-value file, the
/// fitted curve (CSV: `time`, the driving FMU input, `muscle.activeForce`, then
/// `measured.<output>`, `fitted.<output>`, `residual.<output>`) and, with a plot
/// folder, the plots as `paths.plots` asks. Returns every file written (also listed in
/// the report's `files`).
///
/// The side files are written only once the report is: a report path that is a
/// folder or cannot be written (`/dev/full`) fails before anything lands beside
/// it. A side file that then fails is named by the error.
pub fn write_outputs(
    report: &mut FitReport,
    paths: &OutputPaths,
) -> Result<Vec<PathBuf>, FitError> {
    let best = report
        .best
        .ok_or_else(|| FitError::Config("the report has no fitted parameters".into()))?;
    let mut files = vec![
        paths.json.clone(),
        paths.start_values.clone(),
        paths.fitted_csv.clone(),
    ];
    if let Some(dir) = &paths.plot_dir {
        files.extend(plot::paths(dir, paths.plots));
    }
    report.files = files.iter().map(|f| f.display().to_string()).collect();
    let json = serde_json::to_string_pretty(&*report)
        .map_err(|e| file_error(&paths.json, format!("cannot serialise the report: {e}")))?;
    create_parent(&paths.json)?;
    std::fs::write(&paths.json, json + "\n")
        .map_err(|e| file_error(&paths.json, format!("cannot write: {e}")))?;

    for path in [&paths.start_values, &paths.fitted_csv] {
        create_parent(path)?;
    }
    write_start_values(
        &paths.start_values,
        &start_values_header(report, &best),
        &start_value_lines(&best, report.drive_kind.unwrap_or(Drive::Force)),
    )?;
    let c = &report.curve;
    let residuals = c.residuals();
    let measured_name = format!("measured.{}", c.output_name);
    let fitted_name = format!("fitted.{}", c.output_name);
    let residual_name = format!("residual.{}", c.output_name);
    crate::output::write_csv(
        &paths.fitted_csv,
        &c.time,
        &[
            (c.driving_name.as_str(), &c.driving),
            (names::MUSCLE_ACTIVE_FORCE, &c.active),
            (measured_name.as_str(), &c.measured),
            (fitted_name.as_str(), &c.fitted),
            (residual_name.as_str(), &residuals),
        ],
    )
    .map_err(|m| file_error(&paths.fitted_csv, m))?;
    if let Some(dir) = &paths.plot_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| file_error(dir, format!("cannot create the folder: {e}")))?;
        plot::write(report, dir, paths.plots).map_err(|m| file_error(dir, m))?;
    }
    Ok(files)
}

fn file_error(path: &Path, message: String) -> FitError {
    FitError::File {
        path: path.display().to_string(),
        message,
    }
}

/// Creates the folder `path` goes into, if it has one.
fn create_parent(path: &Path) -> Result<(), FitError> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(parent) => std::fs::create_dir_all(parent)
            .map_err(|e| file_error(parent, format!("cannot create the folder: {e}"))),
        None => Ok(()),
    }
}

/// The start-value file's comment lines: where the values come from, and a
/// warning for each recommended parameter the trial could not identify.
fn start_values_header(report: &FitReport, best: &UnitParameters) -> Vec<String> {
    let mut header = vec![
        format!(
            "Achilles FMU start values fitted by `harness fit` ({} fit, docs/model.md §5), SI units",
            report.recommended.replace('_', "-")
        ),
        format!(
            "from {} ({} samples, {} … {} s), drive {}, fitted {}, alpha {}",
            report.input,
            report.samples,
            report.time_span_s[0],
            report.time_span_s[1],
            report.drive,
            report.measured,
            best.alpha.as_int()
        ),
        "format: `name = value` per line, `#` comments; read by `harness run --start-values FILE`"
            .into(),
    ];
    if let Some(parameters) = report.recommended_parameters() {
        for (name, e) in parameters {
            if !e.identifiable {
                header.push(format!(
                    "WARNING: {name} is not identifiable from this trial; its value below is not determined by the data"
                ));
            }
        }
    }
    header
}
