//! `harness versus`: an EMG-driven run of the FMU against an inverse-dynamics-driven one,
//! per stance (issue 13, part 3), from a small spec file ([`Spec`]).
//!
//! Two runs through the FMU's C ABI ([`crate::run::run_fmu`]), on one time base:
//!
//! - the **ID-driven** run (`[id]`), whose `tendon.force` is the reference, e.g. `drive =
//!   force` with `tendon.forceIn` = −M/r from OpenSim's inverse dynamics;
//! - the **EMG-driven** run (`[emg]`), e.g. `drive = joint` with the IK angles and
//!   `muscle.excitation` = an EMG envelope, whose `muscle.maxForce` is set a priori to the
//!   sum of the `max_isometric_force` of the muscles the lumped unit stands for (read from
//!   the `.osim`, [`osim`]) and then fitted.
//!
//! Per stance (explicit windows): both forces' peaks and their times, Pearson r, RMS, and
//! the least-squares `muscle.maxForce`. F_AT is not affine in F_max when the tendon goes
//! slack (x1 − x2 < 0, docs/model.md §2), so the LS F_max cannot come from two runs: a scan of
//! F_max over 0 … `scan_to` × the a priori one (one run per point, shared by every stance
//! and both quantities), then a golden section between the best point's neighbours, then a
//! check that 1 % either side costs more ([`Fit::minimum`]).
//!
//! With `[moment]`, the same for the EMG-driven run's `tendon.ankleMoment` (−r·F_AT with the
//! geometry's own moment arm r, `tendon.leverArm`) against the recorded ankle moment, which
//! removes the ID-driven force's one-moment-arm bias (−M/r with a fixed r). Both are in
//! OpenSim's sign (plantarflexion negative) and compared as the plantarflexing moment −M, so
//! that their peaks are maxima as the forces' are.
//!
//! [`report::write`] puts the curves (CSV), the charts and the tables (Markdown, JSON) in a
//! folder.

pub mod osim;
pub mod report;
pub mod spec;

pub use osim::MuscleForce;
pub use spec::{MaxForceSpec, MomentSpec, RunSpec, Spec};

use crate::compare::pearson;
use crate::importer::Fmu;
use crate::plot::Plots;
use crate::run::{open, run_fmu, RunConfig, RunResult, Setting};
use indicatif::ProgressBar;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The golden ratio's conjugate, (√5 − 1)/2: each golden-section step keeps this much of
/// the bracket.
const GOLDEN: f64 = 0.618_033_988_749_894_8;
/// The LS F_max is a minimum when this fraction of it either side costs more.
const MINIMUM_CHECK: f64 = 0.01;

/// A value and when it happens.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// In the quantity's unit (N or N·m).
    pub value: f64,
    /// s.
    pub time: f64,
}

/// One quantity (tendon force or ankle moment) over one stance: the reference against the
/// EMG-driven run at the a priori F_max and at the least-squares one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    /// The reference's peak (the ID-driven force, or the recorded plantarflexing moment).
    pub reference_peak: Peak,
    /// At the a priori F_max.
    pub prior_peak: Peak,
    pub prior_r: f64,
    pub prior_rms: f64,
    /// The F_max minimising the sum of squared differences over the stance, N.
    pub max_force: f64,
    /// At that F_max.
    pub fitted_peak: Peak,
    pub fitted_r: f64,
    pub fitted_rms: f64,
    /// 1 % of F_max either side costs more (false: the scan's edge, or a flat cost).
    pub minimum: bool,
}

/// What one stance gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StanceFigures {
    /// The window, s.
    pub start: f64,
    pub end: f64,
    /// Samples inside it.
    pub samples: usize,
    /// `tendon.force`, N.
    pub force: Fit,
    /// The plantarflexing ankle moment −M, N·m (with `[moment]`).
    pub moment: Option<Fit>,
    /// The EMG-driven run's `tendon.leverArm` over the stance at the a priori F_max, m
    /// (min, max).
    pub lever_arm: (f64, f64),
}

/// The curves on the runs' common time base.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Curves {
    /// s.
    pub time: Vec<f64>,
    /// The ID-driven `tendon.force`, N.
    pub id_force: Vec<f64>,
    /// The EMG-driven `tendon.force` at the a priori F_max, N.
    pub prior_force: Vec<f64>,
    /// … at each stance's LS F_max of the force, N.
    pub fitted_force: Vec<Vec<f64>>,
    /// The recorded plantarflexing moment −M, N·m (with `[moment]`).
    pub id_moment: Option<Vec<f64>>,
    /// The EMG-driven −`tendon.ankleMoment` at the a priori F_max, N·m.
    pub prior_moment: Vec<f64>,
    /// … at each stance's LS F_max of the moment, N·m (with `[moment]`).
    pub fitted_moment: Vec<Vec<f64>>,
    /// The EMG-driven `muscle.activation` (independent of F_max).
    pub activation: Vec<f64>,
}

/// Everything `harness versus` found.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The spec it ran.
    pub spec: Spec,
    /// The muscles of the a priori F_max, with their forces.
    pub muscles: Vec<MuscleForce>,
    /// Their sum, N: the EMG-driven run's a priori `muscle.maxForce`.
    pub prior_max_force: f64,
    /// The ID-driven run's `tendon.momentArm`, m, when it has one.
    pub id_moment_arm: Option<f64>,
    /// One per spec stance, in order.
    pub stances: Vec<StanceFigures>,
    pub curves: Curves,
    /// FMU runs done.
    pub runs: usize,
    /// The FMU's warnings in the ID-driven and the a priori EMG-driven runs, one line per
    /// kind.
    pub messages: Vec<String>,
}

/// `harness versus` without the files: reads the spec's model, does the runs and fits.
/// `progress` shows a bar on stderr for the scan and fits.
pub fn compare(spec: &Spec, fmu: &Path, progress: bool) -> Result<Outcome, String> {
    let muscles = osim::max_isometric_forces(&spec.max_force.osim, &spec.max_force.muscles)
        .map_err(|e| format!("{}: max_force: {e}", spec.source.display()))?;
    let prior_max_force: f64 = muscles.iter().map(|m| m.max_isometric_force).sum();
    let pair = Pair::new(spec, fmu)?;

    let id = pair.id()?;
    let time = id.time().to_vec();
    let id_force = output(&id, "tendon.force", "ID-driven")?.to_vec();
    let ranges = spec
        .stances
        .iter()
        .enumerate()
        .map(|(k, &stance)| window(&time, stance, k, &spec.source))
        .collect::<Result<Vec<_>, _>>()?;

    let prior_run = pair.emg(prior_max_force, true)?;
    check_grid(&time, prior_run.time(), spec)?;
    let mut messages = describe_messages("ID-driven", &id);
    messages.extend(describe_messages("EMG-driven (a priori F_max)", &prior_run));
    let prior = Run::of(&prior_run)?;
    let id_moment = recorded_moment(spec, &prior_run)?;

    // The scan: one run per point serves every stance and both quantities.
    let steps = spec.max_force.scan_steps;
    let step = spec.max_force.scan_to * prior_max_force / steps as f64;
    let bar = progress_bar(progress, fmu_runs(spec, step));
    let mut runs = 2;
    let mut emg = |max_force: f64| -> Result<Run, String> {
        runs += 1;
        bar.inc(1);
        let result = pair.emg(max_force, false)?;
        check_grid(&time, result.time(), spec)?;
        Run::of(&result)
    };
    let scan = (0..=steps)
        .map(|k| emg(k as f64 * step))
        .collect::<Result<Vec<_>, _>>()?;

    let fitting = Fitting {
        scan: &scan,
        step,
        tolerance: spec.max_force.tolerance,
        time: &time,
        id_force: &id_force,
        id_moment: id_moment.as_deref(),
        prior: &prior,
    };
    let mut stances = Vec::new();
    let mut fitted_force = Vec::new();
    let mut fitted_moment = Vec::new();
    for (&stance, range) in spec.stances.iter().zip(&ranges) {
        let fit = fitting.stance(&mut emg, stance, range.clone())?;
        stances.push(fit.figures);
        fitted_force.push(fit.force);
        fitted_moment.extend(fit.moment);
    }
    bar.finish_and_clear();
    Ok(Outcome {
        spec: spec.clone(),
        muscles,
        prior_max_force,
        id_moment_arm: id.trajectory.parameter("tendon.momentArm"),
        stances,
        curves: Curves {
            time,
            id_force,
            prior_force: prior.force,
            fitted_force,
            id_moment,
            prior_moment: prior.moment,
            fitted_moment,
            activation: prior.activation,
        },
        runs,
        messages,
    })
}

/// The recorded plantarflexing moment −M of the a priori EMG-driven run's reference
/// (with `[moment]`).
fn recorded_moment(spec: &Spec, prior_run: &RunResult) -> Result<Option<Vec<f64>>, String> {
    let Some(m) = &spec.moment else {
        return Ok(None);
    };
    let reference = prior_run
        .reference
        .as_ref()
        .ok_or_else(|| format!("{}: {} gave no values", m.file.display(), m.column))?;
    Ok(Some(reference.values.iter().map(|v| -v).collect()))
}

/// The FMU runs of the scan (with `step`) and of every fit: the progress bar's length.
fn fmu_runs(spec: &Spec, step: f64) -> u64 {
    let per_fit = golden_evaluations(2.0 * step, spec.max_force.tolerance) + 3;
    let fits = spec.stances.len() * (1 + usize::from(spec.moment.is_some()));
    (spec.max_force.scan_steps + 1 + fits * per_fit) as u64
}

/// The two runs of a spec, with the FMU opened once.
pub struct Pair<'a> {
    spec: &'a Spec,
    fmu: Fmu,
    id: RunConfig,
    emg: RunConfig,
}

impl<'a> Pair<'a> {
    /// Opens `fmu` and reads the start-value files of both runs.
    pub fn new(spec: &'a Spec, fmu: &Path) -> Result<Pair<'a>, String> {
        let config = |run: &RunSpec, key: &str| -> Result<RunConfig, String> {
            let mut config = RunConfig::new(fmu.to_path_buf());
            config.inputs = run.inputs.clone();
            config.mapping = run.mapping.clone();
            if let Some(path) = &run.start_values {
                config.settings = Setting::read_file(path)
                    .map_err(|e| format!("{}: {key}.start_values: {e}", spec.source.display()))?;
            }
            Ok(config)
        };
        let (id, emg) = (config(&spec.id, "id")?, config(&spec.emg, "emg")?);
        let fmu = open(fmu).map_err(|e| e.to_string())?;
        Ok(Pair { spec, fmu, id, emg })
    }

    /// The ID-driven run.
    pub fn id(&self) -> Result<RunResult, String> {
        finished(run_fmu(&self.fmu, &self.id), "ID-driven", self.spec)
    }

    /// The EMG-driven run with `muscle.maxForce` = `max_force`; with the recorded moment
    /// as its reference when `with_moment` (and the spec has one).
    pub fn emg(&self, max_force: f64, with_moment: bool) -> Result<RunResult, String> {
        let mut config = self.emg.clone();
        config.settings.push(Setting::real(
            "muscle.maxForce",
            max_force,
            &format!("{} (harness versus)", self.spec.source.display()),
        ));
        if let (true, Some(moment)) = (with_moment, &self.spec.moment) {
            config.reference = Some(moment.column.clone());
            config.reference_file = Some(moment.file.clone());
            config.compare = Some("tendon.ankleMoment".into());
        }
        finished(run_fmu(&self.fmu, &config), "EMG-driven", self.spec)
    }
}

/// A run's result, or why not: an error, or a step the FMU discarded.
fn finished(
    result: Result<RunResult, crate::run::RunError>,
    which: &str,
    spec: &Spec,
) -> Result<RunResult, String> {
    let result = result.map_err(|e| format!("{}: the {which} run: {e}", spec.source.display()))?;
    match &result.trajectory.stopped {
        Some(stopped) => Err(format!(
            "{}: the {which} run stopped at t = {} s: the FMU discarded a step",
            spec.source.display(),
            stopped.time
        )),
        None => Ok(result),
    }
}

/// What the fits need of an EMG-driven run.
struct Run {
    force: Vec<f64>,
    /// −`tendon.ankleMoment`, N·m.
    moment: Vec<f64>,
    lever_arm: Vec<f64>,
    activation: Vec<f64>,
}

impl Run {
    fn of(result: &RunResult) -> Result<Run, String> {
        let get = |name| output(result, name, "EMG-driven").map(<[f64]>::to_vec);
        Ok(Run {
            force: get("tendon.force")?,
            moment: get("tendon.ankleMoment")?.iter().map(|m| -m).collect(),
            lever_arm: get("tendon.leverArm")?,
            activation: get("muscle.activation")?,
        })
    }
}

fn output<'r>(result: &'r RunResult, name: &str, which: &str) -> Result<&'r [f64], String> {
    result
        .output(name)
        .ok_or_else(|| format!("the {which} run's FMU has no output {name} (is it Achilles.fmu?)"))
}

/// The FMU's messages of `result`, one line per kind.
fn describe_messages(which: &str, result: &RunResult) -> Vec<String> {
    result
        .trajectory
        .messages
        .kinds
        .iter()
        .map(|m| {
            format!(
                "{which} run: {} × {} from t = {} s: {}",
                m.count, m.status, m.time, m.text
            )
        })
        .collect()
}

/// Both runs on the same communication points, or an error saying how they differ.
fn check_grid(id: &[f64], emg: &[f64], spec: &Spec) -> Result<(), String> {
    if id == emg {
        return Ok(());
    }
    let span = |t: &[f64]| match (t.first(), t.last()) {
        (Some(a), Some(b)) => format!("{} points {a}–{b} s", t.len()),
        _ => "no points".into(),
    };
    Err(format!(
        "{}: the ID-driven run has {} and the EMG-driven one {}: their first inputs ({} and {}) \
         must share one time base",
        spec.source.display(),
        span(id),
        span(emg),
        spec.id.inputs[0].display(),
        spec.emg.inputs[0].display()
    ))
}

/// The samples of `time` in [start, end] (to 1e-9 s), or an error naming `stances[k]`.
pub fn window(
    time: &[f64],
    (start, end): (f64, f64),
    k: usize,
    source: &Path,
) -> Result<std::ops::Range<usize>, String> {
    let (t0, t1) = (time.first().copied(), time.last().copied());
    let first = time.iter().position(|&t| t >= start - 1e-9);
    let last = time.iter().rposition(|&t| t <= end + 1e-9);
    match (first, last, t0, t1) {
        (Some(first), Some(last), Some(t0), Some(t1))
            if start >= t0 - 1e-9 && end <= t1 + 1e-9 && last > first =>
        {
            Ok(first..last + 1)
        }
        _ => Err(format!(
            "{}: stances[{k}] = [{start}, {end}] is not inside the runs' {} s",
            source.display(),
            match (t0, t1) {
                (Some(a), Some(b)) => format!("{a}–{b}"),
                _ => "empty time base, 0".into(),
            }
        )),
    }
}

/// (peak, its time) of `y` over `range`.
fn peak(time: &[f64], y: &[f64], range: std::ops::Range<usize>) -> Peak {
    range
        .map(|i| Peak {
            value: y[i],
            time: time[i],
        })
        .fold(
            Peak {
                value: f64::NEG_INFINITY,
                time: f64::NAN,
            },
            |a, b| if b.value > a.value { b } else { a },
        )
}

fn sse(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

/// The cost evaluations [`golden`] makes on a bracket `width` wide to `tolerance`.
fn golden_evaluations(mut width: f64, tolerance: f64) -> usize {
    let mut n = 2;
    while width > tolerance {
        width *= GOLDEN;
        n += 1;
    }
    n
}

/// The x in [low, high] minimising `cost` by golden section, to `tolerance`.
pub fn golden(
    mut low: f64,
    mut high: f64,
    tolerance: f64,
    mut cost: impl FnMut(f64) -> Result<f64, String>,
) -> Result<f64, String> {
    let (mut c, mut d) = (high - GOLDEN * (high - low), low + GOLDEN * (high - low));
    let (mut fc, mut fd) = (cost(c)?, cost(d)?);
    while high - low > tolerance {
        if fc < fd {
            (high, d, fd) = (d, c, fc);
            c = high - GOLDEN * (high - low);
            fc = cost(c)?;
        } else {
            (low, c, fc) = (c, d, fd);
            d = low + GOLDEN * (high - low);
            fd = cost(d)?;
        }
    }
    Ok((low + high) / 2.0)
}

/// What every stance's fits share: the scan, the reference curves and the a priori run.
struct Fitting<'c> {
    scan: &'c [Run],
    /// The scan's F_max step, N.
    step: f64,
    /// The golden section's tolerance, N.
    tolerance: f64,
    time: &'c [f64],
    id_force: &'c [f64],
    /// The recorded plantarflexing moment −M (with `[moment]`).
    id_moment: Option<&'c [f64]>,
    prior: &'c Run,
}

/// One stance's figures and the curves at its LS F_max.
struct StanceFit {
    figures: StanceFigures,
    /// `tendon.force` at the force's LS F_max, N.
    force: Vec<f64>,
    /// −`tendon.ankleMoment` at the moment's LS F_max, N·m (with `[moment]`).
    moment: Option<Vec<f64>>,
}

impl Fitting<'_> {
    /// The figures of the stance `(start, end)` over `range`, the force's curve at its
    /// LS F_max and, with `[moment]`, the moment's at its own.
    fn stance(
        &self,
        emg: &mut impl FnMut(f64) -> Result<Run, String>,
        (start, end): (f64, f64),
        range: std::ops::Range<usize>,
    ) -> Result<StanceFit, String> {
        let prior = self.prior;
        let (force, force_curve) = self.fit(
            emg,
            |run: &Run| &run.force,
            self.id_force,
            &prior.force,
            range.clone(),
        )?;
        let (moment, moment_curve) = match self.id_moment {
            None => (None, None),
            Some(reference) => {
                let (moment, curve) = self.fit(
                    emg,
                    |run: &Run| &run.moment,
                    reference,
                    &prior.moment,
                    range.clone(),
                )?;
                (Some(moment), Some(curve))
            }
        };
        let lever = &prior.lever_arm[range.clone()];
        let figures = StanceFigures {
            start,
            end,
            samples: range.len(),
            force,
            moment,
            lever_arm: (
                lever.iter().copied().fold(f64::INFINITY, f64::min),
                lever.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
        };
        Ok(StanceFit {
            figures,
            force: force_curve,
            moment: moment_curve,
        })
    }

    /// The LS F_max of one quantity (`of` a run) against `reference` over `range`: the best
    /// scan point, golden section between its neighbours, the minimum check. Returns the
    /// figures and the quantity's curve at the LS F_max.
    fn fit(
        &self,
        emg: &mut impl FnMut(f64) -> Result<Run, String>,
        of: impl Fn(&Run) -> &Vec<f64>,
        reference: &[f64],
        prior: &[f64],
        range: std::ops::Range<usize>,
    ) -> Result<(Fit, Vec<f64>), String> {
        let (scan, step, time) = (self.scan, self.step, self.time);
        let r = range.clone();
        let cost_of = |y: &[f64]| sse(&y[r.clone()], &reference[r.clone()]);
        let best = (0..scan.len())
            .map(|k| (k, cost_of(of(&scan[k]))))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
            .0 as f64;
        let max_force = golden(
            (best - 1.0).max(0.0) * step,
            (best + 1.0) * step,
            self.tolerance,
            |f| Ok(cost_of(of(&emg(f)?))),
        )?;
        let fitted = of(&emg(max_force)?).clone();
        let at = cost_of(&fitted);
        let below = cost_of(of(&emg((1.0 - MINIMUM_CHECK) * max_force)?));
        let above = cost_of(of(&emg((1.0 + MINIMUM_CHECK) * max_force)?));
        let n = range.len() as f64;
        let figures = Fit {
            reference_peak: peak(time, reference, range.clone()),
            prior_peak: peak(time, prior, range.clone()),
            prior_r: pearson(&prior[range.clone()], &reference[range.clone()]),
            prior_rms: (cost_of(prior) / n).sqrt(),
            max_force,
            fitted_peak: peak(time, &fitted, range.clone()),
            fitted_r: pearson(&fitted[range.clone()], &reference[range.clone()]),
            fitted_rms: (at / n).sqrt(),
            minimum: at < below && at < above,
        };
        Ok((figures, fitted))
    }
}

fn progress_bar(enabled: bool, runs: u64) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    crate::progress::bar(
        runs,
        "{spinner} F_max scan and fits [{bar:40}] {pos}/{len} FMU runs, {elapsed} (eta {eta})",
    )
}

/// The spec at `spec`, its comparison through `fmu`, and the files in `out`: what `harness
/// versus` does. Returns the outcome and the files written.
pub fn run(
    spec: &Path,
    fmu: &Path,
    out: &Path,
    plots: Plots,
    progress: bool,
) -> Result<(Outcome, Vec<PathBuf>), String> {
    let spec = Spec::read(spec)?;
    let outcome = compare(&spec, fmu, progress)?;
    let files = report::write(&outcome, out, plots)?;
    Ok((outcome, files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_section_finds_a_parabolas_minimum_in_the_evaluations_counted() {
        let mut evaluations = 0;
        let x = golden(0.0, 10.0, 1e-3, |x| {
            evaluations += 1;
            Ok((x - 3.7f64).powi(2))
        })
        .unwrap();
        assert!((x - 3.7).abs() < 1e-3, "{x}");
        assert_eq!(evaluations, golden_evaluations(10.0, 1e-3));
    }

    #[test]
    fn a_window_outside_the_time_base_names_the_stance() {
        let time: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
        assert_eq!(window(&time, (0.2, 0.5), 0, Path::new("s.toml")), Ok(2..6));
        let error = window(&time, (0.5, 1.2), 1, Path::new("s.toml")).unwrap_err();
        assert!(
            error.starts_with("s.toml: stances[1] = [0.5, 1.2]"),
            "{error}"
        );
    }
}
