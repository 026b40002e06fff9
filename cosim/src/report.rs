//! What `harness cosim --output DIR` writes: `results.csv` (`time`, then
//! `component.connector` for every connector; each row written as it is computed, its
//! numbers as their shortest round-trip text), `summary.txt`, and one SVG chart per
//! component of its Real connectors that share a unit, `{component}_{unit}.svg` (and
//! `.png` under `--plots png`, none under `--plots none`): the component's name made one
//! safe file name ([`safe_name`]).

use super::{Column, CosimError, CosimResult};
use crate::output::{safe_name, OutputFiles};
use crate::plot::{Chart, Plots, Series};
use harness_report::rows::RowWriter;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes the results of `result` into `out` and returns the files written, as a run with
/// `--output` does (which streams results.csv's rows as it computes them: `Results`).
pub fn write_results(
    result: &CosimResult,
    out: &Path,
    plots: Plots,
) -> Result<Vec<PathBuf>, CosimError> {
    let components: Vec<&str> = result.messages.iter().map(|(c, _)| c.as_str()).collect();
    let mut results = Results::start(out, &components, &result.columns, plots)?;
    for (i, t) in result.time.iter().enumerate() {
        results.row(std::iter::once(*t).chain(result.columns.iter().map(|c| c.values[i])));
    }
    results.finish(result)
}

/// The output folder of a run: every file name claimed before the first step, results.csv
/// open and taking one row per communication point.
pub(crate) struct Results {
    rows: RowWriter,
    summary: PathBuf,
    charts: Vec<ChartFile>,
    plots: Plots,
}

impl Results {
    /// Claims the files of `components`' `columns` in `out` (a component whose name gives
    /// no file name, or two whose charts would be one file, are refused naming them),
    /// creates `out` and writes results.csv's header.
    pub(crate) fn start(
        out: &Path,
        components: &[&str],
        columns: &[Column],
        plots: Plots,
    ) -> Result<Results, CosimError> {
        let mut names = OutputFiles::new(out);
        let csv = names
            .claim("results.csv", "the results table")
            .map_err(CosimError::Output)?;
        let summary = names
            .claim("summary.txt", "the summary")
            .map_err(CosimError::Output)?;
        let charts = match plots.any() {
            true => charts(components, columns, &mut names, plots).map_err(CosimError::Output)?,
            false => Vec::new(),
        };
        std::fs::create_dir_all(out)
            .map_err(|e| CosimError::Output(format!("cannot create {}: {e}", out.display())))?;
        let header: Vec<&str> = std::iter::once("time")
            .chain(columns.iter().map(|c| c.name.as_str()))
            .collect();
        let rows = RowWriter::create(&csv, &header).map_err(CosimError::Output)?;
        Ok(Results {
            rows,
            summary,
            charts,
            plots,
        })
    }

    /// One row of results.csv: the time, then every column's value.
    pub(crate) fn row(&mut self, values: impl IntoIterator<Item = f64>) {
        self.rows.row(values);
    }

    /// One row of results.csv made of `parts` end to end (the time, then each
    /// component's values).
    pub(crate) fn row_of<'v>(&mut self, parts: impl IntoIterator<Item = &'v [f64]>) {
        self.rows.row_of(parts);
    }

    /// Removes the rows written so far: a run that failed leaves no results.csv.
    pub(crate) fn abandon(self) {
        let path = self.rows.path().to_path_buf();
        drop(self.rows);
        let _ = std::fs::remove_file(path);
    }

    /// Closes results.csv, draws the charts of `result` and writes its summary; returns
    /// the files written.
    pub(crate) fn finish(self, result: &CosimResult) -> Result<Vec<PathBuf>, CosimError> {
        let mut files = vec![self.rows.finish().map_err(CosimError::Output)?];
        files.extend(draw_charts(&self.charts, result, self.plots).map_err(CosimError::Output)?);
        harness_report::output::write_new(&self.summary, summary_text(result).as_bytes()).map_err(
            |e| CosimError::Output(format!("cannot write {}: {e}", self.summary.display())),
        )?;
        files.push(self.summary);
        Ok(files)
    }
}

/// Draws `charts` of `result`, shared among as many threads as there are cores (each
/// chart drawn whole by one), and returns their files in the charts' order, or the error
/// of the first that failed.
fn draw_charts(
    charts: &[ChartFile],
    result: &CosimResult,
    plots: Plots,
) -> Result<Vec<PathBuf>, String> {
    let draw = |share: &[ChartFile]| -> Result<Vec<PathBuf>, String> {
        let mut files = Vec::new();
        for chart in share {
            files.extend(draw_chart(chart, result, plots)?);
        }
        Ok(files)
    };
    let draw = &draw;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let per_thread = charts.len().div_ceil(cores).max(1);
    std::thread::scope(|scope| {
        let threads: Vec<_> = charts
            .chunks(per_thread)
            .map(|share| {
                let thread = std::thread::Builder::new().spawn_scoped(scope, move || draw(share));
                (share, thread)
            })
            .collect();
        let mut files = Vec::new();
        for (share, thread) in threads {
            let drawn = match thread {
                Ok(thread) => thread.join().unwrap_or_else(|_| {
                    let first = share.first().map(|c| c.svg.display().to_string());
                    Err(format!(
                        "cannot draw {}: its thread stopped",
                        first.unwrap_or_default()
                    ))
                }),
                // a thread the system refuses: that share drawn here
                Err(_) => draw(share),
            };
            files.extend(drawn?);
        }
        Ok(files)
    })
}

/// Draws `chart` of `result`'s curves; returns the files written.
fn draw_chart(
    chart: &ChartFile,
    result: &CosimResult,
    plots: Plots,
) -> Result<Vec<PathBuf>, String> {
    let series: Vec<Series> = chart
        .columns
        .iter()
        .map(|&c| Series {
            name: &result.columns[c].name,
            x: &result.time,
            y: &result.columns[c].values,
            dashed: false,
        })
        .collect();
    Chart::new(
        &format!("{} — {} ({})", result.name, chart.component, chart.unit),
        "time [s]",
        &chart.unit,
        &series,
    )
    .draw(&chart.svg, plots)
}

/// One chart: a component's Real connectors that share a unit (their indices in the
/// columns).
struct ChartFile {
    component: String,
    unit: String,
    columns: Vec<usize>,
    svg: PathBuf,
}

/// The charts of `components`' `columns`, one per component and unit so that every curve
/// is readable on its axis, the files `plots` asks for (`{component}_{unit}.svg`, `.png`)
/// claimed in `names`.
fn charts(
    components: &[&str],
    columns: &[Column],
    names: &mut OutputFiles,
    plots: Plots,
) -> Result<Vec<ChartFile>, String> {
    let mut charts = Vec::new();
    for &component in components {
        // by the component, not a `component.` prefix: `a.` would take `a.b`'s curves too
        let mut units: Vec<Option<&str>> = Vec::new();
        for c in columns.iter().filter(|c| c.component == component) {
            if c.unit.is_some() && !units.contains(&c.unit.as_deref()) {
                units.push(c.unit.as_deref());
            }
        }
        for unit in units {
            let of_unit: Vec<usize> = (0..columns.len())
                .filter(|&i| {
                    columns[i].component == component && columns[i].unit.as_deref() == unit
                })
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
            if plots == Plots::SvgAndPng {
                names.claim(&format!("{stem}.png"), &what)?;
            }
            charts.push(ChartFile {
                component: component.to_owned(),
                unit: unit.to_owned(),
                columns: of_unit,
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
        "{steps} steps of {} s from {t0} to {t1} s in {:.3} ms ({:.0} steps/s; \
         initialization excluded, recording every point included)",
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
        let charts =
            charts(&["a", "a.b"], &result.columns, &mut names, Plots::Svg).expect("charts");
        let curves: Vec<(&str, Vec<&str>)> = charts
            .iter()
            .map(|c| {
                (
                    c.component.as_str(),
                    c.columns
                        .iter()
                        .map(|&i| result.columns[i].name.as_str())
                        .collect(),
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
