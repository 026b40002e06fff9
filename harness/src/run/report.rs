//! The files a run writes into its output folder:
//!
//! | file | what |
//! |---|---|
//! | `results.csv` | `time`, then every output variable (fmpy's result layout) |
//! | `fmpy_input.csv` | `time`, then every FMU input as fed (fmpy's `--input-file` layout) |
//! | `summary.txt` | what was run, the peaks, the comparison, and the fmpy command repeating the run |
//! | `comparison.txt`, `comparison.json` | the output against the reference |
//! | `grf.svg`, `ankle_moment.svg`, `tendon_force.svg`, `tendon_strain.svg` | plots, for the signals the run has |
//! | `comparison.svg` | the compared output against the reference, when it is not `ankle.moment` |

use super::error::RunError;
use super::{RunConfig, RunResult};
use crate::names::readable;
use crate::output::write_csv;
use crate::plot::{Band, Chart, Series, Span};
use crate::summary::{
    ANKLE_MOMENT, STRAIN_RISK_HIGH, STRAIN_RISK_LOW, TENDON_FORCE, TENDON_STRAIN,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes every file of the table above into `out` (created if missing); returns
/// their paths.
pub fn write(out: &Path, config: &RunConfig, result: &RunResult) -> Result<Vec<PathBuf>, RunError> {
    std::fs::create_dir_all(out)
        .map_err(|e| RunError::Output(format!("cannot create {}: {e}", out.display())))?;
    let mut files = Vec::new();
    let time = result.time();

    let path = out.join("results.csv");
    let columns: Vec<(&str, &[f64])> = result
        .trajectory
        .outputs
        .iter()
        .map(|s| (s.name.as_str(), s.values.as_slice()))
        .collect();
    write_csv(&path, time, &columns).map_err(RunError::Output)?;
    files.push(path);

    let path = out.join("fmpy_input.csv");
    let columns: Vec<(&str, &[f64])> = result
        .inputs
        .signals
        .iter()
        .map(|s| (s.name.as_str(), s.values.as_slice()))
        .collect();
    write_csv(&path, time, &columns).map_err(RunError::Output)?;
    files.push(path);

    if let Some(comparison) = &result.comparison {
        let path = out.join("comparison.txt");
        write_text(&path, &format!("{comparison}\n"))?;
        files.push(path);
        let path = out.join("comparison.json");
        write_text(&path, &format!("{}\n", comparison.to_json()))?;
        files.push(path);
    }

    if config.plots {
        files.extend(plots(out, config, result)?);
    }

    let path = out.join("summary.txt");
    write_text(&path, &summary_text(config, result, Some(out)))?;
    files.push(path);
    Ok(files)
}

/// The text of `summary.txt`: what was run, the peaks, the comparison and how to repeat
/// the run with fmpy (when `out` is given).
pub fn summary_text(config: &RunConfig, result: &RunResult, out: Option<&Path>) -> String {
    let mut text = String::new();
    let time = result.time();
    // + 0.0 turns a -0 start (OpenSim writes -0.000000) into 0.
    let (t0, t1) = (time[0] + 0.0, time[time.len() - 1]);
    let _ = writeln!(text, "FMU      {}", config.fmu.display());
    for input in &config.inputs {
        let _ = writeln!(text, "input    {}", input.display());
    }
    if let Some(mapping) = &config.mapping {
        let _ = writeln!(text, "mapping  {}", mapping.display());
    }
    for s in &result.trajectory.settings {
        let _ = writeln!(text, "set      {} = {}  ({})", s.name, s.shown(), s.origin);
    }
    for c in &result.trajectory.calculated {
        let _ = writeln!(
            text,
            "chosen   {c}, calculated by the FMU at initialization"
        );
    }
    let _ = writeln!(
        text,
        "steps    {} from {t0} s to {t1} s ({} inputs, {} outputs)",
        time.len() - 1,
        result.inputs.signals.len(),
        result.trajectory.outputs.len()
    );
    for signal in &result.inputs.signals {
        if let Some(conversion) = signal.converted {
            let _ = writeln!(
                text,
                "units    {} <- {} ({conversion})",
                signal.name, signal.source
            );
        }
    }
    for gap in &result.inputs.filled_gaps {
        let _ = writeln!(text, "filled   {gap} (--fill-gaps)");
    }
    let summary = result.summary.to_string();
    if !summary.is_empty() {
        text.push('\n');
        text.push_str(&summary);
    }
    if let Some(comparison) = &result.comparison {
        let _ = writeln!(text);
        if let Some(reference) = &result.reference {
            let _ = writeln!(text, "reference: {}", reference.source);
        }
        let _ = writeln!(text, "{comparison}");
    }
    text.push('\n');
    text.push_str(&messages_text(result));
    if let Some(out) = out {
        let _ = writeln!(
            text,
            "\nThe same run with fmpy (which holds each input over a step instead of \
             extrapolating it, so outputs computed from the inputs come one step late):"
        );
        let _ = writeln!(text, "  {}", fmpy_command(config, result, out));
    }
    text
}

/// The FMU's messages by kind and, when it discarded a step, where the run stopped.
pub fn messages_text(result: &RunResult) -> String {
    use crate::importer::FmiStatus;
    let messages = &result.trajectory.messages;
    let mut text = String::new();
    if messages.is_empty() {
        text.push_str("FMU messages: none (no warning or error)\n");
    } else {
        let counts: Vec<String> = [
            (FmiStatus::Warning, "warning"),
            (FmiStatus::Discard, "discard"),
            (FmiStatus::Error, "error"),
            (FmiStatus::Fatal, "fatal"),
        ]
        .iter()
        .map(|&(status, name)| (messages.count(status), name))
        .filter(|&(n, _)| n > 0)
        .map(|(n, name)| format!("{n} {name}{}", if n == 1 { "" } else { "s" }))
        .collect();
        let _ = writeln!(
            text,
            "FMU messages: {} ({}), of {} kind(s):",
            messages.total(),
            counts.join(", "),
            messages.kinds.len()
        );
        for kind in &messages.kinds {
            let _ = writeln!(text, "  {kind}");
        }
        if messages.uncounted_kinds > 0 {
            let _ = writeln!(
                text,
                "  and {} message(s) of further kinds",
                messages.uncounted_kinds
            );
        }
    }
    if let Some(stopped) = &result.trajectory.stopped {
        let head = if stopped.terminated {
            "ended by the FMU"
        } else {
            "STOPPED EARLY"
        };
        let _ = writeln!(
            text,
            "{head}: {stopped}; the results end at t = {} s",
            stopped.time
        );
    }
    text
}

/// `fmpy simulate` with this run's inputs, start values and output interval.
fn fmpy_command(config: &RunConfig, result: &RunResult, out: &Path) -> String {
    let time = result.time();
    let (t0, t1) = (time[0] + 0.0, time[time.len() - 1]);
    let mut command = format!("fmpy simulate {}", config.fmu.display());
    if !result.inputs.signals.is_empty() {
        let _ = write!(
            command,
            " --input-file {}",
            out.join("fmpy_input.csv").display()
        );
    }
    let _ = write!(command, " --start-time {t0} --stop-time {t1}");
    let steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    let (lo, hi) = steps.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &h| {
        (lo.min(h), hi.max(h))
    });
    if let (true, Some(step)) = (config.inputs.is_empty(), steps.first()) {
        // fmpy's own grid (t0 + k·step, the last step shortened to the stop time).
        let _ = write!(command, " --output-interval {step}");
    } else if !steps.is_empty() && hi - lo <= 1e-3 * hi {
        // Uniform to the printed rounding of the times (OpenSim writes 6 decimals).
        let _ = write!(
            command,
            " --output-interval {}",
            (t1 - t0) / steps.len() as f64
        );
    }
    if !result.trajectory.settings.is_empty() {
        command.push_str(" --start-values");
        for s in &result.trajectory.settings {
            let _ = write!(command, " {} {}", s.name, s.value.to_text());
        }
    }
    let _ = write!(
        command,
        " --output-file {}",
        out.join("fmpy_results.csv").display()
    );
    command
}

fn write_text(path: &Path, text: &str) -> Result<(), RunError> {
    std::fs::write(path, text)
        .map_err(|e| RunError::Output(format!("cannot write {}: {e}", path.display())))
}

/// The plots of the signals the run has, as SVG and PNG, with readable labels and the
/// foot's stances shaded.
fn plots(out: &Path, config: &RunConfig, result: &RunResult) -> Result<Vec<PathBuf>, RunError> {
    let time = result.time();
    let spans: Vec<Span> = config
        .stances
        .iter()
        .map(|s| Span {
            name: if s.measured {
                "stance"
            } else {
                "stance, load not measured"
            },
            start: s.start,
            end: s.end,
            // the curve's blue for a measured stance, grey for one whose load is unknown
            colour: s.measured.then_some(0),
        })
        .collect();
    let mut files = Vec::new();
    let mut draw = |name: &str, chart: Chart| {
        let path = out.join(name);
        let png = chart.spans(&spans).draw(&path).map_err(RunError::Output)?;
        files.push(path);
        files.push(png);
        Ok::<(), RunError>(())
    };

    let grf_labels: Vec<(String, &[f64])> = ["grf.x", "grf.y"]
        .iter()
        .filter_map(|&name| {
            result
                .inputs
                .signal(name)
                .map(|s| (readable(name), s.values.as_slice()))
        })
        .collect();
    let grf: Vec<Series> = grf_labels
        .iter()
        .map(|(label, y)| Series {
            name: label,
            x: time,
            y,
            dashed: false,
        })
        .collect();
    if !grf.is_empty() {
        draw(
            "grf.svg",
            Chart::new(
                "Ground reaction force on the foot",
                "time (s)",
                "force (N)",
                &grf,
            ),
        )?;
    }

    let reference = result.reference.as_ref();
    let reference_label = reference.map(|r| readable(&r.name)).unwrap_or_default();
    if let Some(moment) = result.output(ANKLE_MOMENT) {
        let mut series = vec![Series {
            name: "ankle moment (FMU)",
            x: time,
            y: moment,
            dashed: false,
        }];
        if let (Some(r), true) = (reference, config.compare == ANKLE_MOMENT) {
            series.push(Series {
                name: &reference_label,
                x: time,
                y: &r.values,
                dashed: true,
            });
        }
        draw(
            "ankle_moment.svg",
            Chart::new(
                "Ankle moment on the foot (negative = plantarflexion)",
                "time (s)",
                "moment (N.m)",
                &series,
            ),
        )?;
    }
    if let (Some(r), Some(output)) = (reference, result.output(&config.compare)) {
        if config.compare != ANKLE_MOMENT {
            let compared = format!("{} (FMU)", readable(&config.compare));
            let series = [
                Series {
                    name: &compared,
                    x: time,
                    y: output,
                    dashed: false,
                },
                Series {
                    name: &reference_label,
                    x: time,
                    y: &r.values,
                    dashed: true,
                },
            ];
            let title = format!("{} against {}", readable(&config.compare), reference_label);
            draw(
                "comparison.svg",
                Chart::new(&title, "time (s)", &readable(&config.compare), &series),
            )?;
        }
    }
    if let Some(force) = result.output(TENDON_FORCE) {
        let series = [Series {
            name: "tendon force",
            x: time,
            y: force,
            dashed: false,
        }];
        draw(
            "tendon_force.svg",
            Chart::new("Achilles tendon force", "time (s)", "force (N)", &series),
        )?;
    }
    if let Some(strain) = result.output(TENDON_STRAIN) {
        let percent: Vec<f64> = strain.iter().map(|s| 100.0 * s).collect();
        let series = [Series {
            name: "tendon strain",
            x: time,
            y: &percent,
            dashed: false,
        }];
        let band = [Band {
            name: "6-10 %: tendons start to fail",
            low: 100.0 * STRAIN_RISK_LOW,
            high: 100.0 * STRAIN_RISK_HIGH,
        }];
        draw(
            "tendon_strain.svg",
            Chart::new("Achilles tendon strain", "time (s)", "strain (%)", &series).bands(&band),
        )?;
    }
    Ok(files)
}
