//! What `harness cosim --output DIR` writes: `results.csv` (`time`, then
//! `component.connector` for every connector), `summary.txt`, and one SVG chart per
//! component of its Real connectors that share a unit, `{component}_{unit}.svg`: the
//! component's name made one safe file name ([`safe_name`]).

use super::{Column, CosimError, CosimResult};
use crate::output::{safe_name, OutputFiles};
use crate::plot::{Chart, Series};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes the results of `result` into `out` and returns the files written. Every file name
/// is claimed before anything is written: a component whose name gives no file name, or
/// two whose charts would be one file, are refused naming them.
pub fn write_results(result: &CosimResult, out: &Path) -> Result<Vec<PathBuf>, CosimError> {
    let mut names = OutputFiles::new(out);
    let csv = names
        .claim("results.csv", "the results table")
        .map_err(CosimError::Output)?;
    let summary = names
        .claim("summary.txt", "the summary")
        .map_err(CosimError::Output)?;
    let charts = charts(result, &mut names).map_err(CosimError::Output)?;
    std::fs::create_dir_all(out)
        .map_err(|e| CosimError::Output(format!("cannot create {}: {e}", out.display())))?;
    let mut files = Vec::new();
    let columns: Vec<(&str, &[f64])> = result
        .columns
        .iter()
        .map(|c| (c.name.as_str(), c.values.as_slice()))
        .collect();
    crate::output::write_csv(&csv, &result.time, &columns).map_err(CosimError::Output)?;
    files.push(csv);
    for chart in charts {
        let series: Vec<Series> = chart
            .columns
            .iter()
            .map(|c| Series {
                name: &c.name,
                x: &result.time,
                y: &c.values,
                dashed: false,
            })
            .collect();
        let png = Chart::new(
            &format!("{} — {} ({})", result.name, chart.component, chart.unit),
            "time [s]",
            chart.unit,
            &series,
        )
        .draw(&chart.svg)
        .map_err(CosimError::Output)?;
        files.push(chart.svg);
        files.push(png);
    }
    std::fs::write(&summary, summary_text(result))
        .map_err(|e| CosimError::Output(format!("cannot write {}: {e}", summary.display())))?;
    files.push(summary);
    Ok(files)
}

/// One chart: a component's Real connectors that share a unit.
struct ChartFile<'a> {
    component: &'a str,
    unit: &'a str,
    columns: Vec<&'a Column>,
    svg: PathBuf,
}

/// The charts of `result`, one per component and unit so that every curve is readable on
/// its axis, their `{component}_{unit}.svg` and `.png` claimed in `names`.
fn charts<'a>(
    result: &'a CosimResult,
    names: &mut OutputFiles,
) -> Result<Vec<ChartFile<'a>>, String> {
    let mut charts = Vec::new();
    for (component, _) in &result.messages {
        // by the component, not a `component.` prefix: `a.` would take `a.b`'s curves too
        let mut units: Vec<Option<&str>> = Vec::new();
        for c in result.columns.iter().filter(|c| c.component == *component) {
            if c.unit.is_some() && !units.contains(&c.unit.as_deref()) {
                units.push(c.unit.as_deref());
            }
        }
        for unit in units {
            let columns: Vec<&Column> = result
                .columns
                .iter()
                .filter(|c| c.component == *component && c.unit.as_deref() == unit)
                .collect();
            let unit = unit.unwrap_or("1");
            let stem = format!(
                "{}_{}",
                safe_name(component, "component")?,
                // bounded; a unit of dots only (no file name) is drawn as unitless
                safe_name(&file_safe(unit), "unit").unwrap_or_else(|_| "1".to_owned())
            );
            let what = format!(
                "the chart of component '{}' in {unit}",
                component.escape_debug()
            );
            let svg = names.claim(&format!("{stem}.svg"), &what)?;
            names.claim(&format!("{stem}.png"), &what)?;
            charts.push(ChartFile {
                component,
                unit,
                columns,
                svg,
            });
        }
    }
    Ok(charts)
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
    for line in &result.interfaces {
        let _ = writeln!(s, "{line}");
    }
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
    use super::*;

    fn column(component: &str, connector: &str) -> Column {
        Column {
            name: format!("{component}.{connector}"),
            component: component.to_owned(),
            unit: Some("m".to_owned()),
            kind: crate::ssp::ConnectorKind::Output,
            values: vec![0.0, 1.0],
        }
    }

    /// Components `a` and `a.b`: `a`'s chart held `a.b`'s curves too (its columns begin
    /// with `a.`), a silent wrong chart; each chart now holds its own component's.
    #[test]
    fn a_chart_holds_only_its_components_curves() {
        let result = CosimResult {
            name: "s".into(),
            system: PathBuf::from("s.ssp"),
            scheme: Default::default(),
            input_derivatives: false,
            order: vec!["a".into(), "a.b".into()],
            interfaces: Vec::new(),
            step: 1.0,
            time: vec![0.0, 1.0],
            columns: vec![column("a", "x"), column("a.b", "y")],
            messages: vec![
                ("a".into(), Default::default()),
                ("a.b".into(), Default::default()),
            ],
            warnings: Vec::new(),
            conversions: Vec::new(),
            stopped: None,
            elapsed: Default::default(),
            files: Vec::new(),
        };
        let dir = tempfile::tempdir().expect("temp dir");
        let mut names = OutputFiles::new(dir.path());
        let charts = charts(&result, &mut names).expect("charts");
        let curves: Vec<(&str, Vec<&str>)> = charts
            .iter()
            .map(|c| {
                (
                    c.component,
                    c.columns.iter().map(|c| c.name.as_str()).collect(),
                )
            })
            .collect();
        assert_eq!(curves, [("a", vec!["a.x"]), ("a.b", vec!["a.b.y"])]);
    }

    /// `a` + `b.x` and `a.b` + `x` are both `a.b.x`: two results.csv columns no reader can
    /// tell apart, refused naming both components.
    #[test]
    fn two_connectors_of_one_column_name_are_refused() {
        let shared = [column("a", "b.x"), column("a.b", "x")];
        let e = super::super::refuse_shared_columns(&shared)
            .unwrap_err()
            .to_string();
        assert!(e.contains("'a' and 'a.b'") && e.contains("'a.b.x'"), "{e}");
        assert!(
            super::super::refuse_shared_columns(&[column("a", "x"), column("a.b", "x")]).is_ok()
        );
    }

    #[test]
    fn file_names_of_units() {
        assert_eq!(super::file_safe("N.m/rad"), "N.m_per_rad");
        assert_eq!(super::file_safe("m/s2"), "m_per_s2");
    }
}
