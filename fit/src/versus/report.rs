//! The files of `harness versus`: `curves.csv`, `tendon_force.svg`, `ankle_moment.svg`
//! (with `[moment]`; each with a `.png` beside it under `--plots png`, neither under
//! `--plots none`), `comparison.md` and `comparison.json`.

use super::{Fit, MomentSpec, Outcome};
use crate::plot::{Chart, Plots, Series, Span, RIGHT};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes every file into `out` (created if need be), the charts as `plots` asks; returns
/// their paths, in order.
pub fn write(outcome: &Outcome, out: &Path, plots: Plots) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut files = Vec::new();
    let mut save = |name: &str, text: String| -> Result<(), String> {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        files.push(path);
        Ok(())
    };
    save("curves.csv", csv(outcome))?;
    save("comparison.md", markdown(outcome))?;
    save("comparison.json", json(outcome)?)?;
    if plots.any() {
        files.extend(charts(outcome, out, plots)?);
    }
    Ok(files)
}

/// The CSV: time, both forces, the moments (plantarflexing, −M), the activation.
pub fn csv(outcome: &Outcome) -> String {
    let c = &outcome.curves;
    let n = outcome.stances.len();
    let mut header = vec![
        "time".to_owned(),
        "tendon_force_id_N".into(),
        "tendon_force_emg_prior_N".into(),
    ];
    header.extend((1..=n).map(|k| format!("tendon_force_emg_ls_stance{k}_N")));
    if c.id_moment.is_some() {
        header.push("plantarflexion_moment_id_Nm".into());
    }
    header.push("plantarflexion_moment_emg_prior_Nm".into());
    if c.id_moment.is_some() {
        header.extend((1..=n).map(|k| format!("plantarflexion_moment_emg_ls_stance{k}_Nm")));
    }
    header.push("activation".into());
    let mut text = header.join(",") + "\n";
    for i in 0..c.time.len() {
        let mut row = vec![c.time[i], c.id_force[i], c.prior_force[i]];
        row.extend(c.fitted_force.iter().map(|f| f[i]));
        if let Some(m) = &c.id_moment {
            row.push(m[i]);
        }
        row.push(c.prior_moment[i]);
        row.extend(c.fitted_moment.iter().map(|m| m[i]));
        row.push(c.activation[i]);
        let cells: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

/// `path` with its `dir/..` pairs folded, for reading (`examples/x/../../data/f` is
/// `data/f`); the files are opened by the path as given.
fn tidy(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match (c, out.last()) {
            (Component::ParentDir, Some(Component::Normal(_))) => {
                out.pop();
            }
            (Component::CurDir, _) => {}
            _ => out.push(c),
        }
    }
    out.iter().collect()
}

/// `12 345` for a figure in N, as docs/emg.md writes them.
fn thousands(value: f64) -> String {
    let digits = format!("{:.0}", value.abs());
    let mut grouped = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k) % 3 == 0 {
            grouped.push(' ');
        }
        grouped.push(c);
    }
    if value < 0.0 && digits != "0" {
        grouped.insert(0, '−');
    }
    grouped
}

/// Decimals of a figure in `unit`: newtons to the newton, N·m to 0.1 N·m.
fn decimals(unit: &str) -> usize {
    usize::from(unit != "N")
}

/// One table: per stance the reference's peak, the a priori and LS runs' peaks, r, RMS.
fn table(outcome: &Outcome, unit: &str, pick: impl Fn(usize) -> Option<Fit>) -> String {
    let prior = thousands(outcome.prior_max_force);
    let mut text = format!(
        "| stance | reference peak, {unit} (s) | EMG peak at F_max = {prior} N, {unit} (s) \
         | r | RMS, {unit} | LS F_max, N | EMG peak at LS F_max, {unit} (s) | r | RMS, {unit} |\n\
         |---|---|---|---|---|---|---|---|---|\n"
    );
    for (k, s) in outcome.stances.iter().enumerate() {
        let Some(f) = pick(k) else { continue };
        let _ = writeln!(
            text,
            "| {:.3}–{:.3} s | {:.p$} ({:.3}) | {:.p$} ({:.3}) | {:.3} | {:.p$} | {}{} | {:.p$} ({:.3}) | {:.3} | {:.p$} |",
            s.start,
            s.end,
            f.reference_peak.value,
            f.reference_peak.time,
            f.prior_peak.value,
            f.prior_peak.time,
            f.prior_r,
            f.prior_rms,
            thousands(f.max_force),
            if f.minimum { "" } else { " (not a minimum: 1 % either side costs no more)" },
            f.fitted_peak.value,
            f.fitted_peak.time,
            f.fitted_r,
            f.fitted_rms,
            p = decimals(unit)
        );
    }
    text
}

/// `comparison.md`: both tables, the muscles' forces beside the LS F_max, the FMU's warnings.
pub fn markdown(outcome: &Outcome) -> String {
    let mut text = introduction(outcome);
    text += "### Tendon force\n\n";
    text += &table(outcome, "N", |k| Some(outcome.stances[k].force.clone()));
    if let Some(moment) = &outcome.spec.moment {
        text += &moment_introduction(outcome, moment);
        text += &table(outcome, "N·m", |k| outcome.stances[k].moment.clone());
    }
    text += &max_force_table(outcome);
    if !outcome.messages.is_empty() {
        text += "\n### The FMU's warnings\n\n";
        for m in &outcome.messages {
            let _ = writeln!(text, "- {m}");
        }
    }
    text
}

/// `comparison.md`'s title and what was compared with what.
fn introduction(outcome: &Outcome) -> String {
    let spec = &outcome.spec;
    let lever = match outcome.id_moment_arm {
        Some(r) => format!("−M / {r} m"),
        None => "its tendon.force".into(),
    };
    format!(
        "# EMG-driven against inverse dynamics\n\n\
         Spec `{}`; {} FMU runs. Reference: the ID-driven run ({lever}). The EMG-driven run at the \
         a priori `muscle.maxForce` = {} N (the muscles below) and at the least-squares one of \
         each stance (scan 0–{} N in {} steps, golden section to {} N).\n\n",
        tidy(&spec.source).display(),
        outcome.runs,
        thousands(outcome.prior_max_force),
        thousands(spec.max_force.scan_to * outcome.prior_max_force),
        spec.max_force.scan_steps,
        spec.max_force.tolerance,
    )
}

/// The ankle moment section's heading and what it compares, with each stance's lever arm.
fn moment_introduction(outcome: &Outcome, moment: &MomentSpec) -> String {
    format!(
        "\n### Ankle moment\n\nThe plantarflexing moment −M: `{}` of `{}` against the EMG-driven \
         −`tendon.ankleMoment` (r·F_AT with the geometry's own moment arm: {}).\n\n",
        moment.column,
        tidy(&moment.file).display(),
        outcome
            .stances
            .iter()
            .map(|s| format!(
                "{:.1}–{:.1} mm over {:.3}–{:.3} s",
                1e3 * s.lever_arm.0,
                1e3 * s.lever_arm.1,
                s.start,
                s.end
            ))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The muscles' maximum isometric forces, their sum and each stance's LS F_max beside it.
fn max_force_table(outcome: &Outcome) -> String {
    let mut text =
        "\n### Maximum isometric forces\n\n| muscle | max_isometric_force, N |\n|---|---|\n"
            .to_owned();
    for m in &outcome.muscles {
        let _ = writeln!(
            text,
            "| {} ({}) | {} |",
            m.name,
            m.kind,
            thousands(m.max_isometric_force)
        );
    }
    let _ = writeln!(
        text,
        "| sum (a priori F_max) | {} |",
        thousands(outcome.prior_max_force)
    );
    for (k, s) in outcome.stances.iter().enumerate() {
        let ratio = |f: &Fit| {
            format!(
                "{} N ({:.2} of the sum)",
                thousands(f.max_force),
                f.max_force / outcome.prior_max_force
            )
        };
        let _ = writeln!(
            text,
            "| LS F_max, stance {} ({:.3}–{:.3} s) | force: {}{} |",
            k + 1,
            s.start,
            s.end,
            ratio(&s.force),
            s.moment
                .as_ref()
                .map(|m| format!("; moment: {}", ratio(m)))
                .unwrap_or_default()
        );
    }
    text
}

#[derive(Serialize)]
struct Json<'a> {
    spec: String,
    runs: usize,
    muscles: &'a [super::MuscleForce],
    prior_max_force: f64,
    id_moment_arm: Option<f64>,
    stances: &'a [super::StanceFigures],
    messages: &'a [String],
}

/// `comparison.json`: the figures of `comparison.md`, as numbers.
pub fn json(outcome: &Outcome) -> Result<String, String> {
    serde_json::to_string_pretty(&Json {
        spec: tidy(&outcome.spec.source).display().to_string(),
        runs: outcome.runs,
        muscles: &outcome.muscles,
        prior_max_force: outcome.prior_max_force,
        id_moment_arm: outcome.id_moment_arm,
        stances: &outcome.stances,
        messages: &outcome.messages,
    })
    .map_err(|e| format!("cannot write comparison.json: {e}"))
}

/// The charts over time, the stances shaded: the forces, and the moments with `[moment]`.
fn charts(outcome: &Outcome, out: &Path, plots: Plots) -> Result<Vec<PathBuf>, String> {
    let c = &outcome.curves;
    let mut charts = Charts {
        out,
        plots,
        time: &c.time,
        spans: outcome
            .stances
            .iter()
            .map(|s| Span {
                name: "stance compared",
                start: s.start,
                end: s.end,
                colour: Some(RIGHT),
            })
            .collect(),
        prior: format!(
            "EMG-driven, F_max = {} N (a priori)",
            thousands(outcome.prior_max_force)
        ),
        files: Vec::new(),
    };
    let id_name = match outcome.id_moment_arm {
        Some(r) => format!("ID-driven, −M / {r} m"),
        None => "ID-driven".into(),
    };
    let first = outcome.stances.first();
    charts.draw(
        "tendon_force.svg",
        "Achilles tendon force, ID-driven and EMG-driven",
        "tendon force, N",
        (&id_name, &c.id_force),
        &c.prior_force,
        c.fitted_force
            .first()
            .zip(first)
            .map(|(y, s)| (y.as_slice(), s.force.max_force)),
    )?;
    if let (Some(id_moment), Some(moment)) = (&c.id_moment, &outcome.spec.moment) {
        let name = format!("inverse dynamics, −{}", moment.column);
        charts.draw(
            "ankle_moment.svg",
            "Plantarflexing ankle moment, inverse dynamics and EMG-driven",
            "plantarflexion moment, N·m",
            (&name, id_moment),
            &c.prior_moment,
            c.fitted_moment
                .first()
                .zip(first.and_then(|s| s.moment.as_ref()))
                .map(|(y, m)| (y.as_slice(), m.max_force)),
        )?;
    }
    Ok(charts.files)
}

/// What every chart of [`charts`] shares, and the files drawn so far.
struct Charts<'a> {
    out: &'a Path,
    plots: Plots,
    time: &'a [f64],
    /// The stances, shaded.
    spans: Vec<Span<'a>>,
    /// The a priori run's curve name.
    prior: String,
    files: Vec<PathBuf>,
}

impl Charts<'_> {
    /// Draws `file` (as `plots` asks): the reference (dashed), the a priori curve and, when
    /// given, the curve at the first stance's LS F_max.
    fn draw(
        &mut self,
        file: &str,
        title: &str,
        y_label: &str,
        reference: (&str, &[f64]),
        prior_curve: &[f64],
        fitted: Option<(&[f64], f64)>,
    ) -> Result<(), String> {
        let fitted_name = fitted
            .map(|(_, f)| format!("EMG-driven, F_max = {} N (LS, first stance)", thousands(f)));
        let mut series = vec![
            Series {
                name: reference.0,
                x: self.time,
                y: reference.1,
                dashed: true,
            },
            Series {
                name: &self.prior,
                x: self.time,
                y: prior_curve,
                dashed: false,
            },
        ];
        if let (Some((y, _)), Some(name)) = (fitted, &fitted_name) {
            series.push(Series {
                name,
                x: self.time,
                y,
                dashed: false,
            });
        }
        let svg = self.out.join(file);
        let drawn = Chart::new(title, "time, s", y_label, &series)
            .spans(&self.spans)
            .draw(&svg, self.plots)?;
        self.files.extend(drawn);
        Ok(())
    }
}

/// The summary `harness versus` prints: one line per stance and quantity.
pub fn summary_text(outcome: &Outcome) -> String {
    let mut text = format!(
        "a priori muscle.maxForce = {} N ({}); {} FMU runs\n",
        thousands(outcome.prior_max_force),
        outcome
            .muscles
            .iter()
            .map(|m| format!("{} {:.0}", m.name, m.max_isometric_force))
            .collect::<Vec<_>>()
            .join(" + "),
        outcome.runs
    );
    let line = |what: &str, unit: &str, s: &super::StanceFigures, f: &Fit| {
        format!(
            "{:.3}–{:.3} s {what}: reference peak {:.p$} {unit} at {:.3} s; a priori {:.p$} at {:.3} s, \
             r {:.3}; LS F_max {} N: {:.p$} at {:.3} s, r {:.3}, RMS {:.p$} {unit}{}\n",
            s.start,
            s.end,
            f.reference_peak.value,
            f.reference_peak.time,
            f.prior_peak.value,
            f.prior_peak.time,
            f.prior_r,
            thousands(f.max_force),
            f.fitted_peak.value,
            f.fitted_peak.time,
            f.fitted_r,
            f.fitted_rms,
            if f.minimum { "" } else { " (not a minimum)" },
            p = decimals(unit)
        )
    };
    for s in &outcome.stances {
        text += &line("force", "N", s, &s.force);
        if let Some(m) = &s.moment {
            text += &line("moment", "N·m", s, m);
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_in_thousands_and_paths_folded() {
        assert_eq!(thousands(10_885.416), "10 885");
        assert_eq!(thousands(999.6), "1 000");
        assert_eq!(thousands(-4335.0), "−4 335");
        assert_eq!(
            tidy(Path::new("examples/r/../../data/f.sto")),
            PathBuf::from("data/f.sto")
        );
        assert_eq!(tidy(Path::new("../a/./b")), PathBuf::from("../a/b"));
    }
}
