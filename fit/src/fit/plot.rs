//! SVG plots of a fit: the measured and fitted output, and the residuals.

use super::FitReport;
use crate::plot::{Chart, Series};
use achilles_model::names;
use std::path::{Path, PathBuf};

/// The files [`write()`] writes into `dir`: the signal plot, then the residuals.
pub fn paths(dir: &Path) -> [PathBuf; 2] {
    [dir.join("fit_signal.svg"), dir.join("fit_residuals.svg")]
}

/// Writes `fit_signal.svg` (measured vs fitted, and method 1's simulation when it
/// ran) and `fit_residuals.svg` into `dir` ([`paths`]); lengths are drawn in mm.
pub fn write(report: &FitReport, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let [signal, residual_path] = paths(dir);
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
    let residuals = scaled(&c.residuals());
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
    Chart::new(
        &format!(
            "{}: measured and fitted (alpha {})",
            c.output_name, report.alpha.chosen
        ),
        "time (s)",
        &format!("{} ({unit})", c.output_name),
        &series,
    )
    .draw(&signal)?;
    Chart::new(
        &format!("{}: residual measured − fitted", c.output_name),
        "time (s)",
        &format!("residual ({unit})"),
        &[Series {
            name: "residual",
            x: &c.time,
            y: &residuals,
            dashed: false,
        }],
    )
    .draw(&residual_path)?;
    Ok(vec![signal, residual_path])
}
