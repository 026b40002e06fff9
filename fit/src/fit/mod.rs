//! Subject-specific parameter estimation of the muscle–tendon unit (docs/model.md §3, §5):
//! b, k2 and k1 (and α) from one recorded trial.
//!
//! - **Method 1, equation error** ([`equation`]): the thesis' fit. b and k2 by
//!   non-negative linear least squares on Eqn 4.10 with dx2/dt from central
//!   differences (Eqn 5.1), k1 on Eqn 4.11; t-based 95 % intervals. Needs x2.
//! - **Method 2, output error** ([`output_error`]): simulates the unit with the
//!   FMU's own model code and fits the measured output (x1 when force-driven, F_AT
//!   when length-driven) by Levenberg–Marquardt on ln b, ln k2, ln k1, from the
//!   method-1 estimate; covariance (and optionally profile) 95 % intervals.
//! - **Method 3, activation** ([`activation`]): `muscle.maxForce` and the activation
//!   time constants (any subset) of the joint or length drive with F_CE = F_max·a, by
//!   output error on a recorded target (an ID-derived tendon force, or the ankle
//!   moment) over time windows, from recordings, a mapping and a parameter file read
//!   as `harness run` reads them ([`recorded`]); `harness fit --estimate`.
//! - α ∈ {1, 2, 3} fixed or chosen by AIC (`--alpha auto`, all three reported).
//! - An [identifiability] report: rank and condition number of the
//!   sensitivity matrix and a per-parameter verdict, so a parameter the trial cannot
//!   determine is flagged rather than reported as a confident number.
//!
//! Inputs are read by [`Trial::read`] under the FMU's variable names
//! (`tendon.force`, `muscle.activeForce`, `muscle.elongation`, `mtu.displacement`);
//! outputs are a JSON report ([`FitReport`]), an FMU start-value file
//! ([`start_values`], read back by [`read_start_values`]), the fitted curve as CSV
//! and SVG plots ([`write_outputs`]).
//!
//! ```no_run
//! use achilles_fit::fit::{fit, FitConfig, Trial};
//! let trial = Trial::read(std::path::Path::new("trial.csv"))?;
//! let report = fit(&trial, &FitConfig::default())?;
//! println!("{}", report.summary_text());
//! # Ok::<(), achilles_fit::fit::FitError>(())
//! ```

pub mod activation;
pub mod equation;
mod error;
pub mod estimate;
mod files;
pub mod identifiability;
pub mod linear;
pub mod lm;
pub mod model;
pub mod options;
pub mod output_error;
pub mod plot;
pub mod recorded;
mod report;
pub mod start_values;
pub mod stats;
mod trial;

pub use equation::ActiveSpec;
pub use error::FitError;
pub use estimate::{ParameterEstimate, Quantity};
pub use files::{write_outputs, OutputPaths};
pub use identifiability::Identifiability;
pub use model::{simulate, Excitation, Shape, Simulation, UnitParameters};
pub use report::{
    AlphaCandidate, AlphaReport, EquationErrorReport, ExcitationReport, FitReport, FittedCurve,
    OutputErrorReport, SolverReport, StartValueEntry,
};
pub use start_values::{
    read_start_values, start_value_lines, write_start_values, StartValue, StartValueLine,
};
pub use stats::{FitStatistics, Whiteness};
pub use trial::{Signal, Trial};

use achilles_model::{Drive, TendonExponent};
use indicatif::ProgressBar;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::time::Instant;

/// Which estimators to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Method 1 only (the thesis' equation-error fit; needs `muscle.elongation`).
    Equation,
    /// Method 2 only (output error).
    Output,
    /// Both; method 1 (when x2 is measured) gives method 2 its start. The start
    /// values come from method 2.
    Both,
}

/// The tendon exponent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AlphaChoice {
    Fixed(TendonExponent),
    /// Fit α = 1, 2, 3 and keep the lowest AIC.
    Auto,
}

/// Where F_CE comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExcitationSpec {
    /// The `muscle.activeForce` column.
    Column,
    /// F_CE ≡ 0.
    Zero,
    /// A step (dorsiflexion in the thesis); `None` values are fitted.
    Step {
        onset: Option<f64>,
        magnitude: Option<f64>,
    },
    /// A half-sine pulse of `duration` s (plantar flexion); `None` values are fitted.
    Impulse {
        onset: Option<f64>,
        magnitude: Option<f64>,
        duration: f64,
    },
}

/// Everything a fit can be told.
#[derive(Debug, Clone, PartialEq)]
pub struct FitConfig {
    pub method: Method,
    pub alpha: AlphaChoice,
    /// Force drive: F_AT in, x1 fitted. Length drive: x1 in, F_AT fitted.
    pub drive: Drive,
    pub excitation: ExcitationSpec,
    /// Also compute profile-likelihood intervals (method 2).
    pub profile: bool,
    /// Show a progress bar on stderr (only when stderr is a terminal).
    pub progress: bool,
    /// Levenberg–Marquardt iteration limit per fit.
    pub max_iterations: usize,
}

impl Default for FitConfig {
    fn default() -> Self {
        FitConfig {
            method: Method::Both,
            alpha: AlphaChoice::Fixed(TendonExponent::Linear),
            drive: Drive::Force,
            excitation: ExcitationSpec::Column,
            profile: false,
            progress: false,
            max_iterations: 200,
        }
    }
}

fn progress_bar(enabled: bool, stages: u64) -> ProgressBar {
    if !(enabled && std::io::stderr().is_terminal()) {
        return ProgressBar::hidden();
    }
    crate::progress::bar(
        stages,
        "{spinner} fit [{bar:30}] {pos}/{len} {msg} ({elapsed})",
    )
}

fn alpha_list(choice: AlphaChoice) -> Vec<TendonExponent> {
    match choice {
        AlphaChoice::Fixed(a) => vec![a],
        AlphaChoice::Auto => vec![
            TendonExponent::Linear,
            TendonExponent::Quadratic,
            TendonExponent::Cubic,
        ],
    }
}

fn to_map(estimates: &[(Quantity, ParameterEstimate)]) -> BTreeMap<String, ParameterEstimate> {
    estimates
        .iter()
        .map(|(q, e)| (q.name().to_owned(), e.clone()))
        .collect()
}

/// Replaces non-positive or non-finite parameters by the thesis medians.
fn sanitized(p: UnitParameters) -> UnitParameters {
    let m = UnitParameters::thesis_medians(p.alpha);
    let ok = |v: f64| v.is_finite() && v > 0.0;
    UnitParameters {
        b: if ok(p.b) { p.b } else { m.b },
        k2: if ok(p.k2) { p.k2 } else { m.k2 },
        k1: if ok(p.k1) { p.k1 } else { m.k1 },
        alpha: p.alpha,
    }
}

/// Fits `trial` as `config` says. Errors name the missing column or the option at fault.
///
/// The stages, in order: `prepare` (the trial's signals, F_CE, what runs),
/// `equation_error_stage` (method 1), `output_error_stage` (method 2, per α),
/// `choose_alpha`, the intervals and identifiability of the chosen α
/// (`equation_error_report`, `output_error_report`, `method_warnings`), then
/// `recommend` and `assemble` (the start values, the curve, the report).
pub fn fit(trial: &Trial, config: &FitConfig) -> Result<FitReport, FitError> {
    let started = Instant::now();
    let mut prepared = prepare(trial, config)?;
    let stages = u64::from(prepared.x2.is_some())
        + if prepared.run_output {
            prepared.alphas.len() as u64
        } else {
            0
        };
    let bar = progress_bar(config.progress, stages.max(1));
    let equation_fit = equation_error_stage(&prepared, &bar)?;
    let output_fits = output_error_stage(&mut prepared, config, equation_fit.as_ref(), &bar)?;
    bar.finish_and_clear();

    let (candidates, chosen) = choose_alpha(&prepared.alphas, equation_fit.as_ref(), &output_fits);
    let equation_report = equation_fit
        .as_ref()
        .and_then(|e| equation_error_report(&prepared, e, chosen));
    let output_fit = output_fits.iter().find(|o| o.alpha == chosen);
    let output_report = output_fit.map(output_error_report);
    method_warnings(
        output_report.as_ref(),
        equation_report.as_ref(),
        &mut prepared.warnings,
    );
    let recommendation = recommend(&prepared, output_fit, equation_fit.as_ref(), chosen)?;
    Ok(assemble(
        prepared,
        config,
        Fitted {
            candidates,
            chosen,
            equation: equation_report,
            output: output_report,
        },
        recommendation,
        started,
    ))
}

/// The trial's signals as the fit uses them, and what will run: [`prepare`]'s result.
struct Prepared<'a> {
    trial: &'a Trial,
    drive: Drive,
    /// `force` or `length`.
    drive_text: &'static str,
    driving_signal: Signal,
    measured_signal: Signal,
    /// The model's input (F_AT or x1).
    driving: &'a [f64],
    /// The fitted output (x1 or F_AT).
    measured: &'a [f64],
    tendon_force: &'a [f64],
    x1: &'a [f64],
    /// x2, when the equation-error fit runs (asked for and measured).
    x2: Option<&'a [f64]>,
    active: ActiveSpec<'a>,
    /// The excitation as reported, before the fitted onset and magnitude are known.
    excitation: ExcitationReport,
    alphas: Vec<TendonExponent>,
    run_output: bool,
    /// Every warning so far, in the order they are reported.
    warnings: Vec<String>,
}

/// Stage 1, read and prepare the trial: checks the configuration, takes the
/// columns the drive and the methods need (errors name the missing one and
/// what it is for), and sets up F_CE (the column or a named shape).
fn prepare<'a>(trial: &'a Trial, config: &FitConfig) -> Result<Prepared<'a>, FitError> {
    if config.max_iterations == 0 {
        return Err(FitError::Config("max_iterations must be at least 1".into()));
    }
    let mut warnings = Vec::new();
    let drive = config.drive;
    let (driving_signal, measured_signal) = match drive {
        Drive::Force => (Signal::TendonForce, Signal::MtuDisplacement),
        Drive::Length => (Signal::MtuDisplacement, Signal::TendonForce),
    };
    let drive_text = match drive {
        Drive::Force => "force",
        Drive::Length => "length",
    };
    let driving = trial.require(
        driving_signal,
        &format!("the {drive_text} drive (it is the model's input)"),
    )?;
    let measured = trial.require(
        measured_signal,
        &format!("the {drive_text} drive (it is the fitted output)"),
    )?;
    let tendon_force = trial.require(Signal::TendonForce, "the fit")?;
    let x1 = trial.require(Signal::MtuDisplacement, "the fit")?;
    let (active, excitation) = excitation(trial, config.excitation, &mut warnings)?;
    let run_equation = matches!(config.method, Method::Equation | Method::Both);
    let run_output = matches!(config.method, Method::Output | Method::Both);
    let x2 = trial.get(Signal::MuscleElongation);
    if run_equation && x2.is_none() {
        if config.method == Method::Equation {
            trial.require(
                Signal::MuscleElongation,
                "the equation-error fit (Eqns 4.10 and 4.11 need the measured x2)",
            )?;
        }
        warnings.push(
            "no muscle.elongation (x2) column: the equation-error fit (method 1) is skipped and the \
             output-error fit starts from the thesis' median parameters and a grid around them"
                .to_string(),
        );
    }
    Ok(Prepared {
        trial,
        drive,
        drive_text,
        driving_signal,
        measured_signal,
        driving,
        measured,
        tendon_force,
        x1,
        x2: x2.filter(|_| run_equation),
        active,
        excitation,
        alphas: alpha_list(config.alpha),
        run_output,
        warnings,
    })
}

/// F_CE for both methods, and how it is reported: the `muscle.activeForce`
/// column, or a named shape whose missing onset and magnitude are fitted.
fn excitation<'a>(
    trial: &'a Trial,
    spec: ExcitationSpec,
    warnings: &mut Vec<String>,
) -> Result<(ActiveSpec<'a>, ExcitationReport), FitError> {
    if let ExcitationSpec::Column = spec {
        let c = trial.require(
            Signal::ActiveForce,
            "F_CE (or give a named excitation: --excitation zero|step|impulse)",
        )?;
        return Ok((
            ActiveSpec::Column(c),
            ExcitationReport {
                source: format!(
                    "column {}",
                    trial.column_name(Signal::ActiveForce).unwrap_or("")
                ),
                onset_s: None,
                magnitude_n: None,
                duration_s: None,
                fitted: Vec::new(),
            },
        ));
    }
    let (shape, onset, magnitude) = shape_spec(spec, trial.time[0])?;
    if let Some(o) = onset.filter(|o| !o.is_finite()) {
        return Err(FitError::Config(format!(
            "the excitation onset must be finite, got {o}"
        )));
    }
    if let Some(m) = magnitude {
        if !(m >= 0.0 && m.is_finite()) {
            return Err(FitError::Config(format!(
                "the excitation magnitude must be ≥ 0 N (F_CE pulls only), got {m}"
            )));
        }
    }
    if trial.get(Signal::ActiveForce).is_some() {
        warnings.push(format!(
            "the trial has a muscle.activeForce column, but the {} excitation was asked for: the column is ignored",
            shape.name()
        ));
    }
    let mut fitted = Vec::new();
    if shape != Shape::Zero {
        if onset.is_none() {
            fitted.push("onset".to_string());
        }
        if magnitude.is_none() {
            fitted.push("magnitude".to_string());
        }
    }
    Ok((
        ActiveSpec::Shape {
            shape,
            onset,
            magnitude,
            rise: trial.median_step(),
        },
        ExcitationReport {
            source: shape.name().to_owned(),
            onset_s: onset,
            magnitude_n: magnitude,
            duration_s: match shape {
                Shape::Impulse { duration } => Some(duration),
                _ => None,
            },
            fitted,
        },
    ))
}

/// Stage 2, method 1: the thesis' equation-error fit of Eqns 4.10 and 4.11 for
/// every α, when x2 is measured and the method was asked for.
fn equation_error_stage(
    p: &Prepared,
    bar: &ProgressBar,
) -> Result<Option<equation::EquationFit>, FitError> {
    let Some(x2) = p.x2 else {
        return Ok(None);
    };
    bar.set_message("equation-error fit (Eqns 4.10, 4.11)");
    let data = equation::EquationData {
        time: &p.trial.time,
        tendon_force: p.tendon_force,
        x2,
        x1: p.x1,
        active: p.active,
    };
    let f = equation::fit(&data, &p.alphas)?;
    bar.inc(1);
    Ok(Some(f))
}

/// Stage 3, method 2: the output-error fit for each α, started from method 1's
/// estimate when there is one ([`starting_points`]). A fit that did not
/// converge is kept, with a warning.
fn output_error_stage(
    p: &mut Prepared,
    config: &FitConfig,
    equation_fit: Option<&equation::EquationFit>,
    bar: &ProgressBar,
) -> Result<Vec<output_error::OutputFit>, FitError> {
    let mut output_fits = Vec::new();
    if !p.run_output {
        return Ok(output_fits);
    }
    for &alpha in &p.alphas {
        bar.set_message(format!("output-error fit, α = {}", alpha.as_int()));
        let problem = output_error::Problem {
            drive: p.drive,
            alpha,
            time: &p.trial.time,
            driving: p.driving,
            measured: p.measured,
            active: p.active,
        };
        let starts = starting_points(&problem, equation_fit, p.trial);
        let refine = if equation_fit.is_some() { 2 } else { 4 };
        let f = output_error::fit(
            &problem,
            &starts,
            refine,
            config.max_iterations,
            config.profile,
        )?;
        if !f.converged {
            p.warnings.push(format!(
                "output-error fit with α = {}: {} after {} iterations",
                alpha.as_int(),
                f.message,
                f.iterations
            ));
        }
        output_fits.push(f);
        bar.inc(1);
    }
    Ok(output_fits)
}

/// Stage 4, α: every candidate with its AIC and Akaike weight, compared on the
/// output-error misfit when method 2 ran for it, else on Eqn 4.11; the chosen
/// α has the lowest AIC (the first α when there is no candidate).
fn choose_alpha(
    alphas: &[TendonExponent],
    equation_fit: Option<&equation::EquationFit>,
    output_fits: &[output_error::OutputFit],
) -> (Vec<AlphaCandidate>, TendonExponent) {
    let mut candidates: Vec<AlphaCandidate> = alphas
        .iter()
        .filter_map(|&alpha| {
            if let Some(o) = output_fits.iter().find(|o| o.alpha == alpha) {
                Some(AlphaCandidate {
                    alpha: alpha.as_int(),
                    compared_on: "output_error".into(),
                    rss: o.statistics.rss,
                    rmse: o.statistics.rmse,
                    aic: o.statistics.aic,
                    bic: o.statistics.bic,
                    delta_aic: 0.0,
                    akaike_weight: 0.0,
                    k1: o.parameters.k1,
                    b: o.parameters.b,
                    k2: o.parameters.k2,
                })
            } else {
                let e = equation_fit?;
                let t = e.tendon_fit(alpha)?;
                Some(AlphaCandidate {
                    alpha: alpha.as_int(),
                    compared_on: "equation_error (Eqn 4.11)".into(),
                    rss: t.statistics.rss,
                    rmse: t.statistics.rmse,
                    aic: t.statistics.aic,
                    bic: t.statistics.bic,
                    delta_aic: 0.0,
                    akaike_weight: 0.0,
                    k1: t.k1,
                    b: e.b,
                    k2: e.k2,
                })
            }
        })
        .collect();
    let min_aic = candidates
        .iter()
        .map(|c| c.aic)
        .fold(f64::INFINITY, f64::min);
    let total: f64 = candidates
        .iter()
        .map(|c| (-(c.aic - min_aic) / 2.0).exp())
        .sum();
    for c in &mut candidates {
        c.delta_aic = c.aic - min_aic;
        c.akaike_weight = (-(c.delta_aic) / 2.0).exp() / total;
    }
    let chosen = candidates
        .iter()
        .min_by(|a, b| a.aic.total_cmp(&b.aic))
        .and_then(|c| TendonExponent::from_int(c.alpha.into()))
        .unwrap_or(alphas[0]);
    (candidates, chosen)
}

/// Stage 5a, method 1's intervals and identifiability at the chosen α, and how
/// well its parameters reproduce the measured output when simulated.
fn equation_error_report(
    p: &Prepared,
    e: &equation::EquationFit,
    chosen: TendonExponent,
) -> Option<EquationErrorReport> {
    let t = e.tendon_fit(chosen)?;
    let mut estimates = e.muscle_estimates.clone();
    estimates.push((Quantity::K1, t.estimate.clone()));
    let identifiability = e.identifiability(chosen, &mut estimates);
    let parameters = e.parameters(chosen)?;
    let problem_active = active_samples(p.active, e.excitation, &p.trial.time);
    let simulated_output = simulate(
        p.drive,
        &sanitized(parameters),
        &p.trial.time,
        p.driving,
        &problem_active,
    )
    .ok()
    .map(|s| {
        let residuals: Vec<f64> = p
            .measured
            .iter()
            .zip(&s.output)
            .map(|(m, f)| m - f)
            .collect();
        FitStatistics::new(
            p.measured,
            &residuals,
            estimates.len(),
            p.measured_signal.unit(),
        )
    });
    Some(EquationErrorReport {
        alpha: chosen.as_int(),
        parameters: to_map(&estimates),
        muscle_equation: e.muscle_statistics.clone(),
        tendon_equation: t.statistics.clone(),
        simulated_output,
        identifiability,
    })
}

/// Stage 5b, method 2's report at the chosen α: its intervals,
/// identifiability and how the minimiser ended.
fn output_error_report(o: &output_error::OutputFit) -> OutputErrorReport {
    OutputErrorReport {
        alpha: o.alpha.as_int(),
        parameters: to_map(&o.estimates),
        statistics: o.statistics.clone(),
        identifiability: o.identifiability.clone(),
        solver: SolverReport {
            iterations: o.iterations,
            evaluations: o.evaluations,
            converged: o.converged,
            message: o.message.clone(),
            start: o.start.clone(),
        },
    }
}

/// Stage 5c, the warnings of the methods reported: identifiability of each,
/// and non-white output-error residuals (the intervals are then too narrow).
fn method_warnings(
    output: Option<&OutputErrorReport>,
    equation: Option<&EquationErrorReport>,
    warnings: &mut Vec<String>,
) {
    if let Some(o) = output {
        warnings.extend(
            o.identifiability
                .warnings
                .iter()
                .map(|w| format!("output-error fit: {w}")),
        );
        if !o.statistics.whiteness.white {
            warnings.push(format!(
                "output-error fit: the residuals are not white (Ljung–Box p = {:.2e}, lag-1 r = {:.2}): \
                 the model misses structure in the data, and the intervals are too narrow",
                o.statistics.whiteness.p_value, o.statistics.whiteness.lag1_autocorrelation
            ));
        }
    }
    if let Some(e) = equation {
        warnings.extend(
            e.identifiability
                .warnings
                .iter()
                .map(|w| format!("equation-error fit: {w}")),
        );
    }
}

/// The parameter set recommended as start values, and its curve.
struct Recommendation {
    /// `output_error` or `equation_error`.
    method: &'static str,
    best: UnitParameters,
    /// The F_CE shape with its fitted values (None for the column).
    excitation: Option<Excitation>,
    curve: FittedCurve,
}

/// Stage 6a, the recommendation: method 2's fit at the chosen α when it ran,
/// else method 1's parameters; the measured, fitted (and method-1 simulated)
/// curves.
fn recommend(
    p: &Prepared,
    output_fit: Option<&output_error::OutputFit>,
    equation_fit: Option<&equation::EquationFit>,
    chosen: TendonExponent,
) -> Result<Recommendation, FitError> {
    let (method, best, excitation) = match (output_fit, equation_fit) {
        (Some(o), _) => ("output_error", o.parameters, o.excitation),
        (None, Some(e)) => (
            "equation_error",
            sanitized(
                e.parameters(chosen)
                    .unwrap_or_else(|| UnitParameters::thesis_medians(chosen)),
            ),
            e.excitation,
        ),
        (None, None) => return Err(FitError::Config(
            "no method could run on this trial (the equation-error fit needs muscle.elongation)"
                .into(),
        )),
    };
    let time = &p.trial.time;
    let active_used = active_samples(p.active, excitation, time);
    let fitted = match output_fit {
        Some(o) => o.fitted.clone(),
        None => simulate(p.drive, &best, time, p.driving, &active_used)?.output,
    };
    let equation_fitted = equation_fit.and_then(|e| {
        let parameters = sanitized(e.parameters(chosen)?);
        let a = active_samples(p.active, e.excitation, time);
        simulate(p.drive, &parameters, time, p.driving, &a)
            .ok()
            .map(|s| s.output)
    });
    let curve = FittedCurve {
        time: time.clone(),
        driving_name: model::driving_input_name(p.drive).to_owned(),
        driving: p.driving.to_vec(),
        active: active_used,
        output_name: model::output_name(p.drive).to_owned(),
        measured: p.measured.to_vec(),
        fitted,
        equation_fitted,
    };
    Ok(Recommendation {
        method,
        best,
        excitation,
        curve,
    })
}

/// What the fits found, for [`assemble`].
struct Fitted {
    candidates: Vec<AlphaCandidate>,
    chosen: TendonExponent,
    equation: Option<EquationErrorReport>,
    output: Option<OutputErrorReport>,
}

/// Stage 6b, the report: the trial's description, the final excitation, the
/// α choice, both methods, the start values and every warning.
fn assemble(
    p: Prepared,
    config: &FitConfig,
    fitted: Fitted,
    recommendation: Recommendation,
    started: Instant,
) -> FitReport {
    let trial = p.trial;
    let mut excitation = p.excitation;
    if let Some(e) = recommendation.excitation {
        if e.shape != Shape::Zero {
            excitation.onset_s = Some(e.onset);
            excitation.magnitude_n = Some(e.magnitude);
        }
    }
    let start_values = start_value_lines(&recommendation.best, p.drive)
        .into_iter()
        .filter_map(|l| {
            l.value.as_f64().map(|value| StartValueEntry {
                name: l.name,
                value,
            })
        })
        .collect();
    let mut inputs = vec![trial.column_name(p.driving_signal).unwrap_or("").to_owned()];
    if let ActiveSpec::Column(_) = p.active {
        inputs.push(
            trial
                .column_name(Signal::ActiveForce)
                .unwrap_or("")
                .to_owned(),
        );
    }
    FitReport {
        input: trial.source.display().to_string(),
        samples: trial.len(),
        time_span_s: [trial.time[0], trial.time[trial.len() - 1]],
        sample_rate_hz: sample_rate(&trial.time),
        drive: p.drive_text.to_owned(),
        inputs,
        measured: trial
            .column_name(p.measured_signal)
            .unwrap_or("")
            .to_owned(),
        excitation,
        alpha: AlphaReport {
            choice: match config.alpha {
                AlphaChoice::Fixed(_) => "fixed".into(),
                AlphaChoice::Auto => "auto".into(),
            },
            chosen: fitted.chosen.as_int(),
            criterion:
                "lowest AIC (BIC ranks the α the same: each has the same number of parameters); \
                        compared on the output-error misfit when it ran, else on Eqn 4.11"
                    .into(),
            candidates: fitted.candidates,
        },
        equation_error: fitted.equation,
        output_error: fitted.output,
        recommended: recommendation.method.to_owned(),
        start_values,
        warnings: p.warnings,
        files: Vec::new(),
        runtime_s: started.elapsed().as_secs_f64(),
        best: Some(recommendation.best),
        curve: recommendation.curve,
        drive_kind: Some(p.drive),
    }
}

/// The sample rate, when the samples are uniform (to 1e-6 of the step).
fn sample_rate(time: &[f64]) -> Option<f64> {
    let n = time.len();
    let span = time[n - 1] - time[0];
    let mean_step = span / (n - 1) as f64;
    time.windows(2)
        .all(|w| ((w[1] - w[0]) - mean_step).abs() <= 1e-6 * mean_step)
        .then(|| (n - 1) as f64 / span)
}

/// F_CE at the samples: the measured column, or the shape with its final values.
fn active_samples(active: ActiveSpec, excitation: Option<Excitation>, time: &[f64]) -> Vec<f64> {
    match (active, excitation) {
        (ActiveSpec::Column(c), _) => c.to_vec(),
        (_, Some(e)) => e.sample(time),
        _ => vec![0.0; time.len()],
    }
}

/// The shape, onset and magnitude of a named excitation (`Column` reads as zero:
/// callers match it first).
fn shape_spec(
    spec: ExcitationSpec,
    t0: f64,
) -> Result<(Shape, Option<f64>, Option<f64>), FitError> {
    Ok(match spec {
        ExcitationSpec::Zero | ExcitationSpec::Column => (Shape::Zero, Some(t0), Some(0.0)),
        ExcitationSpec::Step { onset, magnitude } => (Shape::Step, onset, magnitude),
        ExcitationSpec::Impulse {
            onset,
            magnitude,
            duration,
        } => {
            if !(duration > 0.0 && duration.is_finite()) {
                return Err(FitError::Config(format!(
                    "the impulse duration must be > 0 s (got {duration})"
                )));
            }
            (Shape::Impulse { duration }, onset, magnitude)
        }
    })
}

/// Starting points for method 2: the method-1 estimate, the thesis medians and,
/// without method 1, a grid around the medians (b ×0.1/1/10, k2 and k1 ×0.3/1/3);
/// a fitted onset is started on a grid of 8 times across the trial.
fn starting_points(
    problem: &output_error::Problem,
    equation_fit: Option<&equation::EquationFit>,
    trial: &Trial,
) -> Vec<output_error::Start> {
    let alpha = problem.alpha;
    let medians = UnitParameters::thesis_medians(alpha);
    let (t0, t1) = (trial.time[0], trial.time[trial.len() - 1]);
    let eq_exc = equation_fit.and_then(|e| e.excitation);
    let peak_force = problem
        .driving
        .iter()
        .chain(problem.measured.iter())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let magnitude0 = eq_exc
        .map(|e| e.magnitude)
        .filter(|m| *m > 0.0)
        .unwrap_or(0.5 * peak_force.max(1.0));
    let onsets: Vec<f64> = match eq_exc {
        Some(e) => vec![e.onset],
        None => (0..8)
            .map(|k| t0 + (k as f64 + 0.5) / 8.0 * (t1 - t0))
            .collect(),
    };
    let mut starts = Vec::new();
    let mut push = |parameters: UnitParameters, label: &str| {
        for &onset in &onsets {
            starts.push(output_error::Start {
                parameters,
                onset: Some(onset),
                magnitude: Some(magnitude0),
                label: label.to_owned(),
            });
        }
    };
    if let Some(p) = equation_fit.and_then(|e| e.parameters(alpha)) {
        push(sanitized(p), "equation-error estimate");
    }
    push(medians, "thesis medians");
    if equation_fit.is_none() {
        for fb in [0.1, 1.0, 10.0] {
            for f2 in [0.3, 1.0, 3.0] {
                for f1 in [0.3, 1.0, 3.0] {
                    push(
                        UnitParameters {
                            b: medians.b * fb,
                            k2: medians.k2 * f2,
                            k1: medians.k1 * f1,
                            alpha,
                        },
                        "grid around the thesis medians",
                    );
                }
            }
        }
    }
    starts
}
