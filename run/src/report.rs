//! The files a run writes into its output folder:
//!
//! | file | what |
//! |---|---|
//! | `results.csv` | `time`, then every output variable (fmpy's result layout); empty cells where a stance's load is unknown |
//! | `events.csv` | Model Exchange: `time`, every output, then `after_event` (0 just before an event, 1 just after): the rows besides the grid points that fmpy's result holds |
//! | `fmpy_input.csv` | `time`, then every FMU input as fed (fmpy's `--input-file` layout) |
//! | `summary.txt` | what was run, the peaks, the comparison, and the fmpy command repeating the run |
//! | `comparison.txt`, `comparison.json` | the output against the reference |
//! | `grf.svg`, `ankle_moment.svg`, `tendon_force.svg`, `tendon_strain.svg` | plots, for the signals the run has; with `--plots png` a `.png` beside each, with `--plots none` none |
//! | `comparison.svg` | the compared output against the reference, when it is not `ankle.moment` |

use super::error::RunError;
use super::inputs::InputSignal;
use super::{RunConfig, RunResult, StanceSpan};
use crate::names::readable;
use crate::output::{write_csv, write_csv_unknown, write_new};
use crate::plot::{Band, Chart, Series, Span};
use crate::summary::{
    ANKLE_MOMENT, STRAIN_RISK_HIGH, STRAIN_RISK_LOW, TENDON_FORCE, TENDON_STRAIN,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes every file of the table above into `out` (created if missing); returns
/// their paths.
pub fn write(out: &Path, config: &RunConfig, result: &RunResult) -> Result<Vec<PathBuf>, RunError> {
    write_fed(out, config, result, None)
}

/// A table already written as CSV by [`crate::output::write_csv_text`]: its time, columns
/// and the text.
pub struct WrittenTable<'a> {
    pub time: &'a [f64],
    pub columns: &'a [(&'a str, &'a [f64])],
    pub text: &'a str,
}

impl WrittenTable<'_> {
    /// Whether it is the table of `time` and `columns`, name for name and bit for bit (so
    /// its text is theirs).
    fn is(&self, time: &[f64], columns: &[(&str, &[f64])]) -> bool {
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        same(self.time, time)
            && self.columns.len() == columns.len()
            && (self.columns.iter().zip(columns)).all(|(a, b)| a.0 == b.0 && same(a.1, b.1))
    }
}

/// [`write()`], `fmpy_input.csv` written from the text of `fed` when `fed` is the table of
/// the inputs fed (a lab trial's `marker_inputs.csv`), rather than formatted again.
pub fn write_fed(
    out: &Path,
    config: &RunConfig,
    result: &RunResult,
    fed: Option<&WrittenTable>,
) -> Result<Vec<PathBuf>, RunError> {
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
    let unknown = unknown_rows(time, &config.stances);
    write_csv_unknown(&path, time, &columns, &unknown).map_err(RunError::Output)?;
    files.push(path);
    if !result.trajectory.events.is_empty() {
        files.push(write_events(out, result)?);
    }

    let path = out.join("fmpy_input.csv");
    write_fmpy_input(&path, time, &result.inputs.signals, fed)?;
    files.push(path);

    if let Some(comparison) = &result.comparison {
        let path = out.join("comparison.txt");
        write_text(&path, &format!("{comparison}\n"))?;
        files.push(path);
        let path = out.join("comparison.json");
        write_text(&path, &format!("{}\n", comparison.to_json()))?;
        files.push(path);
    }

    if config.plots.any() {
        files.extend(plots(out, config, result)?);
    }

    let path = out.join("summary.txt");
    write_text(&path, &summary_text(config, result, Some(out)))?;
    files.push(path);
    Ok(files)
}

/// `fmpy_input.csv`: `time`, then every input as fed; an FMI 3.0 array input's elements
/// (its consecutive signals `u[1]`, `u[2]`, … on one value reference) in one column `u`,
/// space-separated, the layout fmpy's `read_csv` reads into an array field.
fn write_fmpy_input(
    path: &Path,
    time: &[f64],
    signals: &[InputSignal],
    fed: Option<&WrittenTable>,
) -> Result<(), RunError> {
    let mut groups: Vec<(&str, Vec<&InputSignal>)> = Vec::new();
    for s in signals {
        let array = s.name.split_once('[').map(|(base, _)| base);
        match (groups.last_mut(), array) {
            (Some((base, group)), Some(name)) if *base == name && group[0].vr == s.vr => {
                group.push(s)
            }
            _ => groups.push((array.unwrap_or(&s.name), vec![s])),
        }
    }
    if groups.iter().all(|(_, g)| g.len() == 1) {
        let columns: Vec<(&str, &[f64])> = (signals.iter())
            .map(|s| (s.name.as_str(), s.values.as_slice()))
            .collect();
        return match fed.filter(|f| f.is(time, &columns)) {
            Some(fed) => write_new(path, fed.text.as_bytes())
                .map_err(|e| RunError::Output(format!("cannot write {}: {e}", path.display()))),
            None => write_csv(path, time, &columns).map_err(RunError::Output),
        };
    }
    let mut text = String::from("time");
    for (name, _) in &groups {
        let _ = write!(text, ",{name}");
    }
    for (k, t) in time.iter().enumerate() {
        let _ = write!(text, "\n{t:?}");
        for (_, group) in &groups {
            let cell: Vec<String> = group.iter().map(|s| format!("{:?}", s.values[k])).collect();
            let _ = write!(text, ",{}", cell.join(" "));
        }
    }
    text.push('\n');
    write_new(path, text.as_bytes())
        .map_err(|e| RunError::Output(format!("cannot write {}: {e}", path.display())))
}

/// `events.csv`: the outputs before and after each event of a Model Exchange run.
fn write_events(out: &Path, result: &RunResult) -> Result<PathBuf, RunError> {
    let events = &result.trajectory.events;
    let time: Vec<f64> = events.iter().map(|e| e.time).collect();
    let mut values: Vec<Vec<f64>> = (0..result.trajectory.outputs.len())
        .map(|i| events.iter().map(|e| e.values[i]).collect())
        .collect();
    values.push(
        events
            .iter()
            .map(|e| f64::from(u8::from(!e.before)))
            .collect(),
    );
    let names = result.trajectory.outputs.iter().map(|s| s.name.as_str());
    let columns: Vec<(&str, &[f64])> = names
        .chain(["after_event"])
        .zip(values.iter().map(Vec::as_slice))
        .collect();
    let path = out.join("events.csv");
    write_csv(&path, &time, &columns).map_err(RunError::Output)?;
    Ok(path)
}

/// The text of `summary.txt`: what was run, the peaks, the comparison and how to repeat
/// the run with fmpy (when `out` is given).
pub fn summary_text(config: &RunConfig, result: &RunResult, out: Option<&Path>) -> String {
    let mut text = String::new();
    let time = result.time();
    // + 0.0 turns a -0 start (OpenSim writes -0.000000) into 0.
    let (t0, t1) = (time[0] + 0.0, time[time.len() - 1]);
    let _ = writeln!(text, "FMU      {}", config.fmu.display());
    let in_memory = config.recordings.iter().map(|r| r.source.as_path());
    for input in in_memory.chain(config.inputs.iter().map(PathBuf::as_path)) {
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
    let _ = writeln!(text, "stepped  {}", result.trajectory.interface);
    if !result.trajectory.left_alone.is_empty() {
        let _ = writeln!(
            text,
            "not set, not recorded: {} (left at their start values: the harness sets and \
             records numbers and Booleans only)",
            result.trajectory.left_alone.join(", ")
        );
    }
    text.push_str(&inputs_text(result));
    text.push_str(&unmeasured_text(&config.stances));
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
        let _ = match result.trajectory.interface.starts_with("Model Exchange") {
            true => writeln!(text, "\nThe same run with fmpy:"),
            false => writeln!(
                text,
                "\nThe same run with fmpy (which holds each input over a step instead of \
                 extrapolating it, so outputs computed from the inputs come one step late):"
            ),
        };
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

/// The summary's lines on the inputs: each recording's units, the conversions, the columns
/// not fed and the gaps filled.
fn inputs_text(result: &RunResult) -> String {
    let mut text = String::new();
    for recording in &result.inputs.recordings {
        let _ = writeln!(
            text,
            "units    {}: {}",
            recording.source.display(),
            recording.units_text()
        );
    }
    for signal in &result.inputs.signals {
        if let Some(conversion) = signal.converted {
            let _ = writeln!(
                text,
                "units    {} <- {} ({conversion})",
                signal.name, signal.source
            );
        }
    }
    for line in &result.inputs.not_fed {
        let _ = writeln!(text, "not fed  {line}");
    }
    for gap in &result.inputs.filled_gaps {
        let _ = writeln!(text, "filled   {gap} (--fill-gaps)");
    }
    for jump in &result.inputs.jumps {
        let _ = writeln!(
            text,
            "jump     {jump} (the first row's values just before t, the second's from t on)"
        );
    }
    text
}

/// The summary's line per stance not measured: its load unknown, or its results refused.
fn unmeasured_text(stances: &[StanceSpan]) -> String {
    let mut text = String::new();
    for s in stances.iter().filter(|s| !s.measured) {
        let end = match s.end.is_finite() {
            true => format!("to {:.3} s", s.end),
            false => "to the end".to_owned(),
        };
        let _ = match &s.refused {
            Some(why) => writeln!(
                text,
                "refused  results from {:.3} s {end} ({why}): results.csv's cells are empty \
                 there and the peaks leave it out",
                s.start
            ),
            None => writeln!(
                text,
                "unknown  load from {:.3} s {end} (a stance not measured): results.csv's cells \
                 are empty there and the peaks leave it out; the inputs hold the 0 N fed to the \
                 FMU",
                s.start
            ),
        };
    }
    text
}

/// `fmpy simulate` with this run's inputs, start values and output interval.
fn fmpy_command(config: &RunConfig, result: &RunResult, out: &Path) -> String {
    let time = result.time();
    let (t0, t1) = (time[0] + 0.0, time[time.len() - 1]);
    let mut command = format!("fmpy simulate {}", config.fmu.display());
    if result.trajectory.interface.starts_with("Model Exchange") {
        let relative = config.relative_tolerance.unwrap_or(1e-5);
        let _ = write!(
            command,
            " --interface-type ModelExchange --relative-tolerance {relative}"
        );
    }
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
    let no_inputs = config.inputs.is_empty() && config.recordings.is_empty();
    if let (true, Some(step)) = (no_inputs, steps.first()) {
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
    write_new(path, text.as_bytes())
        .map_err(|e| RunError::Output(format!("cannot write {}: {e}", path.display())))
}

/// `values` (sampled at `time`) with NaN inside every stance whose load is unknown (a
/// plate shared by both feet): the plots draw no line there, for unknown is not zero.
pub(super) fn blank_unknown(time: &[f64], values: &[f64], stances: &[StanceSpan]) -> Vec<f64> {
    unknown_rows(time, stances)
        .into_iter()
        .zip(values)
        .map(|(unknown, &v)| if unknown { f64::NAN } else { v })
        .collect()
}

/// Whether each sample of `time` lies inside a stance whose load is unknown, its ends
/// included to 1 µs (a C3D's event times are f32: 2.74 s reads as 2.7400000095 s).
pub(super) fn unknown_rows(time: &[f64], stances: &[StanceSpan]) -> Vec<bool> {
    const ROUNDING_S: f64 = 1e-6;
    time.iter()
        .map(|&t| {
            stances
                .iter()
                .any(|s| !s.measured && t >= s.start - ROUNDING_S && t <= s.end + ROUNDING_S)
        })
        .collect()
}

/// The foot's stances shaded: a measured one in `colour`, one whose load is unknown grey.
fn stance_spans(stances: &[StanceSpan], colour: usize) -> Vec<Span<'static>> {
    stances
        .iter()
        .map(|s| Span {
            name: match (s.measured, &s.refused) {
                (true, _) => "stance",
                (false, Some(_)) => REFUSED,
                (false, None) => UNKNOWN_LOAD,
            },
            start: s.start,
            end: s.end,
            colour: s.measured.then_some(colour),
        })
        .collect()
}

/// The legend of a stance whose load is unknown, on every plot over time.
pub(super) const UNKNOWN_LOAD: &str = "stance, load unknown (no line)";
/// The legend of a stance whose outputs the output guard refused (no line: not a result).
pub(super) const REFUSED: &str = "stance, refused: not a result (no line)";

/// The plots of the signals the run has, as `--plots` asks, with readable labels and the
/// foot's stances shaded (a gait trial's foot in its report's convention:
/// [`FootPlots`](super::FootPlots)).
fn plots(out: &Path, config: &RunConfig, result: &RunResult) -> Result<Vec<PathBuf>, RunError> {
    let time = result.time();
    let colour = config.foot.as_ref().map(|f| f.colour);
    let spans = stance_spans(&config.stances, colour.unwrap_or(0));
    let colours: Vec<usize> = colour.into_iter().collect();
    let blank = |values: &[f64]| blank_unknown(time, values, &config.stances);
    let mut files = Vec::new();
    let mut draw = |name: &str, chart: Chart| {
        let path = out.join(name);
        let drawn = chart.spans(&spans).draw(&path, config.plots);
        files.extend(drawn.map_err(RunError::Output)?);
        Ok::<(), RunError>(())
    };

    let grf: Vec<(String, Vec<f64>)> = ["grf.x", "grf.y"]
        .iter()
        .filter_map(|&name| {
            let signal = result.inputs.signal(name)?;
            Some((readable(name), blank(&signal.values)))
        })
        .collect();
    let series: Vec<Series> = grf
        .iter()
        .map(|(label, y)| Series {
            name: label,
            x: time,
            y,
            dashed: false,
        })
        .collect();
    if !series.is_empty() {
        let title = "Ground reaction force on the foot";
        draw(
            "grf.svg",
            Chart::new(title, "time (s)", "force (N)", &series),
        )?;
    }
    if let Some(moment) = moment_chart(config, result) {
        let series = lines(time, &moment.series);
        let chart = Chart::new(&moment.title, "time (s)", &moment.y_label, &series);
        draw("ankle_moment.svg", chart.colours(&colours))?;
    }
    if let Some((title, y_label, series)) = comparison_series(config, result) {
        let series = lines(time, &series);
        draw(
            "comparison.svg",
            Chart::new(&title, "time (s)", &y_label, &series),
        )?;
    }
    if let Some(force) = result.output(TENDON_FORCE) {
        let force = blank(force);
        let series = [Series {
            name: "tendon force",
            x: time,
            y: &force,
            dashed: false,
        }];
        let chart = Chart::new("Achilles tendon force", "time (s)", "force (N)", &series);
        draw("tendon_force.svg", chart.colours(&colours))?;
    }
    if let Some(strain) = result.output(TENDON_STRAIN) {
        let percent: Vec<f64> = blank(strain).iter().map(|s| 100.0 * s).collect();
        let series = [Series {
            name: "tendon strain",
            x: time,
            y: &percent,
            dashed: false,
        }];
        let chart = Chart::new("Achilles tendon strain", "time (s)", "strain (%)", &series);
        draw(
            "tendon_strain.svg",
            chart.bands(&STRAIN_BAND).colours(&colours),
        )?;
    }
    Ok(files)
}

/// The lines (name, values, dashed) of a plot over `time`.
fn lines<'a>(time: &'a [f64], lines: &'a [(String, Vec<f64>, bool)]) -> Vec<Series<'a>> {
    lines
        .iter()
        .map(|(name, y, dashed)| Series {
            name,
            x: time,
            y,
            dashed: *dashed,
        })
        .collect()
}

/// The 6–10 % band of the strain plots, in %: the literature's, a reference for any
/// tendon, not a limit of this subject's.
pub(super) const STRAIN_BAND: [Band<'static>; 1] = [Band {
    name: "6-10 %: where tendons start to fail (literature)",
    low: 100.0 * STRAIN_RISK_LOW,
    high: 100.0 * STRAIN_RISK_HIGH,
}];

/// The ankle moment plot's title, axis label and lines (name, values, dashed).
struct MomentChart {
    title: String,
    y_label: String,
    series: Vec<(String, Vec<f64>, bool)>,
}

/// The ankle moment over time with the reference when it is the output compared, in the
/// report's convention: −`ankle.moment` (plantarflexion positive) per kg of the body mass
/// (`--body-mass`, else the FMU's `body.mass`, the label saying when that is the FMU's
/// default), in N·m without one; nothing drawn where a stance's load is unknown. A gait
/// trial's foot ([`FootPlots`](super::FootPlots)) is named in the title.
fn moment_chart(config: &RunConfig, result: &RunResult) -> Option<MomentChart> {
    let moment = result.output(ANKLE_MOMENT)?;
    let reference = result
        .reference
        .as_ref()
        .filter(|_| config.compared() == ANKLE_MOMENT);
    let mut lines = vec![("ankle moment (FMU)".to_owned(), moment)];
    lines.extend(reference.map(|r| (readable(&r.name), r.values.as_slice())));
    let title = match &config.foot {
        Some(foot) => format!(
            "Ankle moment of the {} foot (plantarflexion positive)",
            foot.name
        ),
        None => "Ankle moment on the foot (plantarflexion positive)".to_owned(),
    };
    let mass = result.summary.body_mass_kg;
    let y_label = match mass {
        Some(m) if result.summary.body_mass_default => {
            format!("ankle moment (N.m/kg of the FMU's default {m} kg, plantarflexion +)")
        }
        Some(_) => "ankle moment (N.m/kg, plantarflexion +)".to_owned(),
        None => "ankle moment (N.m, plantarflexion +)".to_owned(),
    };
    let time = result.time();
    let series = lines
        .into_iter()
        .enumerate()
        .map(|(i, (name, y))| {
            let scaled: Vec<f64> = y.iter().map(|m| -m / mass.unwrap_or(1.0)).collect();
            (name, blank_unknown(time, &scaled, &config.stances), i > 0)
        })
        .collect();
    Some(MomentChart {
        title,
        y_label,
        series,
    })
}

/// The compared output against the reference, when the output is not `ankle.moment`:
/// title, axis label and lines (name, values, dashed).
#[allow(clippy::type_complexity)]
fn comparison_series(
    config: &RunConfig,
    result: &RunResult,
) -> Option<(String, String, Vec<(String, Vec<f64>, bool)>)> {
    let reference = result.reference.as_ref()?;
    let output = result.output(config.compared())?;
    if config.compared() == ANKLE_MOMENT {
        return None;
    }
    let label = readable(config.compared());
    let reference_label = readable(&reference.name);
    Some((
        format!("{label} against {reference_label}"),
        label.clone(),
        vec![
            (format!("{label} (FMU)"), output.to_vec(), false),
            (reference_label, reference.values.clone(), true),
        ],
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `fmpy_input.csv` is written from a table's text only when the inputs fed are that
    /// table bit for bit: a value of another sign of zero, another name or one row less
    /// is formatted anew.
    #[test]
    fn a_written_table_is_reused_only_when_it_is_the_same() {
        let (time, x) = ([0.0, 0.01], [1.5, 0.0]);
        let columns = [("grf.x", &x[..])];
        let table = WrittenTable {
            time: &time,
            columns: &columns,
            text: "time,grf.x\n0.0,1.5\n0.01,0.0\n",
        };
        assert!(table.is(&time, &columns));
        assert!(!table.is(&time, &[("grf.x", &[1.5, -0.0][..])]));
        assert!(!table.is(&time, &[("grf.y", &x[..])]));
        assert!(!table.is(&time[..1], &[("grf.x", &x[..1])]));
        assert!(!table.is(&time, &[]));
    }
}
