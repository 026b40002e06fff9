//! What `harness cosim --output DIR` writes: `results.csv` (`time`, then
//! `component.connector` for every connector), `summary.txt`, and one SVG chart per
//! component of its Real connectors that share a unit.

use super::{CosimError, CosimResult};
use crate::plot::{Chart, Series};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes the results of `result` into `out` and returns the files written.
pub fn write_results(result: &CosimResult, out: &Path) -> Result<Vec<PathBuf>, CosimError> {
    std::fs::create_dir_all(out)
        .map_err(|e| CosimError::Output(format!("cannot create {}: {e}", out.display())))?;
    let mut files = Vec::new();
    let csv = out.join("results.csv");
    let columns: Vec<(&str, &[f64])> = result
        .columns
        .iter()
        .map(|c| (c.name.as_str(), c.values.as_slice()))
        .collect();
    crate::output::write_csv(&csv, &result.time, &columns).map_err(CosimError::Output)?;
    files.push(csv);
    for (component, _) in &result.messages {
        // One chart per component and unit, so that every curve is readable on its axis.
        let prefix = format!("{component}.");
        let mut units: Vec<Option<&str>> = Vec::new();
        for c in result
            .columns
            .iter()
            .filter(|c| c.name.starts_with(&prefix))
        {
            if c.unit.is_some() && !units.contains(&c.unit.as_deref()) {
                units.push(c.unit.as_deref());
            }
        }
        for unit in units {
            let series: Vec<Series> = result
                .columns
                .iter()
                .filter(|c| c.name.starts_with(&prefix) && c.unit.as_deref() == unit)
                .map(|c| Series {
                    name: &c.name,
                    x: &result.time,
                    y: &c.values,
                    dashed: false,
                })
                .collect();
            let unit = unit.unwrap_or("1");
            let file = out.join(format!("{component}_{}.svg", file_safe(unit)));
            let png = Chart::new(
                &format!("{} — {component} ({unit})", result.name),
                "time [s]",
                unit,
                &series,
            )
            .draw(&file)
            .map_err(CosimError::Output)?;
            files.push(file);
            files.push(png);
        }
    }
    let summary = out.join("summary.txt");
    std::fs::write(&summary, summary_text(result))
        .map_err(|e| CosimError::Output(format!("cannot write {}: {e}", summary.display())))?;
    files.push(summary);
    Ok(files)
}

/// `N.m/rad` → `N.m_per_rad`.
fn file_safe(unit: &str) -> String {
    unit.replace('/', "_per_")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The summary: the system, the scheme and order, the speed, and each connector's range
/// and final value.
pub fn summary_text(result: &CosimResult) -> String {
    let mut s = String::new();
    let steps = result.time.len().saturating_sub(1);
    let _ = writeln!(
        s,
        "Co-simulation of {} ({})",
        result.name,
        result.system.display()
    );
    let _ = writeln!(
        s,
        "scheme: {}{}, order: {}",
        result.scheme.as_str(),
        if result.input_derivatives {
            " with first-order input derivatives"
        } else {
            ", inputs held over each step"
        },
        result.order.join(" → ")
    );
    let (t0, t1) = (
        result.time.first().copied().unwrap_or(0.0),
        result.time.last().copied().unwrap_or(0.0),
    );
    let _ = writeln!(
        s,
        "{steps} steps of {} s from {t0} to {t1} s in {:.3} ms ({:.0} steps/s)",
        result.step,
        result.elapsed.as_secs_f64() * 1e3,
        result.steps_per_second()
    );
    if let Some(why) = &result.stopped {
        let _ = writeln!(s, "stopped early: {why}");
    }
    if result.conversions.is_empty() {
        let _ = writeln!(
            s,
            "units: nothing converted (the values and connectors are in their variables' units)"
        );
    }
    for c in &result.conversions {
        let _ = writeln!(s, "unit conversion: {c}");
    }
    let _ = writeln!(
        s,
        "\n{:<40} {:>14} {:>14} {:>14}  unit",
        "connector", "min", "max", "final"
    );
    for c in &result.columns {
        let (lo, hi) = c
            .values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
        let last = c.values.last().copied().unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "{:<40} {lo:>14.6e} {hi:>14.6e} {last:>14.6e}  {}",
            format!("{} ({})", c.name, c.kind.as_str()),
            c.unit.as_deref().unwrap_or("")
        );
    }
    for w in &result.warnings {
        let _ = writeln!(s, "\nwarning: {w}");
    }
    for (component, messages) in &result.messages {
        for kind in &messages.kinds {
            let _ = writeln!(s, "{component}: {kind}");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn file_names_of_units() {
        assert_eq!(super::file_safe("N.m/rad"), "N.m_per_rad");
        assert_eq!(super::file_safe("m/s2"), "m_per_s2");
    }
}
