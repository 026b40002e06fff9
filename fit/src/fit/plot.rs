//! The plots of a fit: the measured and fitted output, and the residuals.

use super::FitReport;
use crate::plot::{Chart, Plots, Series};
use achilles_model::names;
use std::path::{Path, PathBuf};

/// The two charts [`write()`] draws into `dir`, as SVG paths: the signal, the residuals.
fn charts(dir: &Path) -> [PathBuf; 2] {
    [dir.join("fit_signal.svg"), dir.join("fit_residuals.svg")]
}

/// Every file [`write()`] writes into `dir` as `plots` asks: the signal plot, then the
/// residuals, each its SVG and, with `--plots png`, its PNG.
pub fn paths(dir: &Path, plots: Plots) -> Vec<PathBuf> {
    charts(dir).iter().flat_map(|c| plots.files(c)).collect()
}

/// Writes `fit_signal.svg` (measured vs fitted, and method 1's simulation when it
/// ran) and `fit_residuals.svg` into `dir`, with a PNG beside each when `plots` asks;
/// returns every file written ([`paths`]). Lengths are drawn in mm.
pub fn write(report: &FitReport, dir: &Path, plots: Plots) -> Result<Vec<PathBuf>, String> {
    let [signal, residual_path] = charts(dir);
    let c = &report.curve;
    let (scale, unit) = if c.output_name == names::TENDON_FORCE {
        (1.0, "N")
    } else {
        (1e3, "mm")
    };
    let scaled = |v: &[f64]| v.iter().map(|x| x * scale).collect::<Vec<f64>>();
    let measured = scaled(&c.measured);
    let fitted = scaled(&c.fitted);
    let equation = c.equation_fitted.as_deref().map(scaled);
    let residual = scaled(&c.residuals());
    let fitted_label = format!("fitted ({})", report.recommended.replace('_', " "));
    let mut series = vec![
        Series {
            name: "measured",
            x: &c.time,
            y: &measured,
            dashed: false,
        },
        Series {
            name: &fitted_label,
            x: &c.time,
            y: &fitted,
            dashed: false,
        },
    ];
    if let (Some(eq), "output_error") = (&equation, report.recommended.as_str()) {
        series.push(Series {
            name: "simulated with the equation-error estimate",
            x: &c.time,
            y: eq,
            dashed: true,
        });
    }
    let signal = Chart::new(
        &format!(
            "{}: measured and fitted (alpha {})",
            c.output_name, report.alpha.chosen
        ),
        "time (s)",
        &format!("{} ({unit})", c.output_name),
        &series,
    )
    .draw(&signal, plots)?;
    let residuals = Chart::new(
        &format!("{}: residual measured − fitted", c.output_name),
        "time (s)",
        &format!("residual ({unit})"),
        &[Series {
            name: "residual",
            x: &c.time,
            y: &residual,
            dashed: false,
        }],
    )
    .draw(&residual_path, plots)?;
    Ok([signal, residuals].concat())
}
