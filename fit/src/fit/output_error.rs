//! Method 2, the output-error fit: simulate the unit (the FMU's own model code,
//! [`super::model::simulate`]) through the measured inputs and minimise
//! Σ (y_measured − y_simulated)² over ln b, ln k2, ln k1 (and the F_CE shape's
//! ln magnitude and onset when they are fitted) by Levenberg–Marquardt.
//!
//! - force drive: F_AT and F_CE in, y = x1 (`mtu.displacement`, m);
//! - length drive: x1 and F_CE in, y = F_AT (`tendon.force`, N).
//!
//! The log scale keeps b, k2, k1 positive. Intervals: θ̂ ± t₀.₉₇₅(n − p)·se in the
//! fitted scale with Cov = σ²(JᵀJ)⁻¹, σ² = RSS/(n − p), mapped back (so
//! [b̂·e^(−t·se), b̂·e^(t·se)]); optionally profile-likelihood intervals, where
//! RSS(θ_j) with the others re-fitted reaches RSS_min·(1 + F₁,ₙ₋ₚ/(n − p)).

use super::equation::{apply_verdicts, ActiveSpec};
use super::error::FitError;
use super::estimate::{ParameterEstimate, Quantity};
use super::identifiability::{self, Identifiability};
use super::linear;
use super::lm;
use super::model::{self, Excitation, Shape, UnitParameters};
use super::stats::{self, FitStatistics};
use achilles_model::{Drive, TendonExponent};
use nalgebra::DVector;

/// The data and the model structure of one output-error fit.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    pub drive: Drive,
    pub alpha: TendonExponent,
    /// s.
    pub time: &'a [f64],
    /// F_AT (N, force drive) or x1 (m, length drive).
    pub driving: &'a [f64],
    /// x1 (m, force drive) or F_AT (N, length drive).
    pub measured: &'a [f64],
    pub active: ActiveSpec<'a>,
}

/// A starting point.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    pub parameters: UnitParameters,
    /// For a fitted shape onset, s.
    pub onset: Option<f64>,
    /// For a fitted shape magnitude, N.
    pub magnitude: Option<f64>,
    /// Where it comes from (reported).
    pub label: String,
}

/// The result of one output-error fit.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFit {
    pub alpha: TendonExponent,
    pub parameters: UnitParameters,
    /// The F_CE shape with its final values, when F_CE is a named shape.
    pub excitation: Option<Excitation>,
    pub estimates: Vec<(Quantity, ParameterEstimate)>,
    pub statistics: FitStatistics,
    pub identifiability: Identifiability,
    /// The simulated output at the estimate.
    pub fitted: Vec<f64>,
    /// measured − fitted.
    pub residuals: Vec<f64>,
    /// The F_CE the simulation used, N.
    pub active: Vec<f64>,
    pub iterations: usize,
    pub evaluations: usize,
    pub converged: bool,
    pub message: String,
    /// Which start the best fit came from.
    pub start: String,
}

impl<'a> Problem<'a> {
    /// The fitted quantities, in the order of θ.
    pub fn quantities(&self) -> Vec<Quantity> {
        let mut q = vec![Quantity::B, Quantity::K2, Quantity::K1];
        if let ActiveSpec::Shape {
            shape,
            onset,
            magnitude,
            ..
        } = self.active
        {
            if shape != Shape::Zero {
                if magnitude.is_none() {
                    q.push(Quantity::Magnitude);
                }
                if onset.is_none() {
                    q.push(Quantity::Onset);
                }
            }
        }
        q
    }

    fn rise(&self) -> f64 {
        match self.active {
            ActiveSpec::Shape { rise, .. } => rise,
            ActiveSpec::Column(_) => 0.0,
        }
    }

    /// θ for a start.
    pub fn encode(&self, start: &Start) -> DVector<f64> {
        let p = &start.parameters;
        let values: Vec<f64> = self
            .quantities()
            .iter()
            .map(|q| match q {
                Quantity::B => p.b.ln(),
                Quantity::K2 => p.k2.ln(),
                Quantity::K1 => p.k1.ln(),
                Quantity::Magnitude => start.magnitude.unwrap_or(1.0).max(1e-6).ln(),
                Quantity::Onset => start.onset.unwrap_or(self.time[0]),
            })
            .collect();
        DVector::from_vec(values)
    }

    /// The parameters and the F_CE shape θ describes.
    pub fn decode(&self, theta: &DVector<f64>) -> (UnitParameters, Option<Excitation>) {
        let quantities = self.quantities();
        let get = |wanted: Quantity| {
            quantities
                .iter()
                .position(|q| *q == wanted)
                .map(|k| theta[k])
        };
        let parameters = UnitParameters {
            b: get(Quantity::B).map_or(f64::NAN, f64::exp),
            k2: get(Quantity::K2).map_or(f64::NAN, f64::exp),
            k1: get(Quantity::K1).map_or(f64::NAN, f64::exp),
            alpha: self.alpha,
        };
        let excitation = match self.active {
            ActiveSpec::Column(_) => None,
            ActiveSpec::Shape {
                shape,
                onset,
                magnitude,
                rise,
            } => Some(Excitation {
                shape,
                onset: onset
                    .or_else(|| get(Quantity::Onset))
                    .unwrap_or(self.time[0]),
                magnitude: if shape == Shape::Zero {
                    0.0
                } else {
                    magnitude
                        .or_else(|| get(Quantity::Magnitude).map(f64::exp))
                        .unwrap_or(0.0)
                },
                rise,
            }),
        };
        (parameters, excitation)
    }

    /// F_CE at the samples for θ, N.
    pub fn active_force(&self, excitation: Option<&Excitation>) -> Vec<f64> {
        match (self.active, excitation) {
            (ActiveSpec::Column(c), _) => c.to_vec(),
            (_, Some(e)) => e.sample(self.time),
            _ => vec![0.0; self.time.len()],
        }
    }

    /// The simulated output for θ.
    pub fn simulate(&self, theta: &DVector<f64>) -> Result<model::Simulation, FitError> {
        let (parameters, excitation) = self.decode(theta);
        let active = self.active_force(excitation.as_ref());
        model::simulate(self.drive, &parameters, self.time, self.driving, &active)
    }

    /// measured − simulated for θ.
    pub fn residuals(&self, theta: &DVector<f64>) -> Result<DVector<f64>, String> {
        let simulation = self.simulate(theta).map_err(|e| e.to_string())?;
        Ok(DVector::from_iterator(
            self.measured.len(),
            self.measured
                .iter()
                .zip(&simulation.output)
                .map(|(m, s)| m - s),
        ))
    }

    /// LM settings around θ₀: log parameters within a factor e^25 of the start,
    /// the onset within the trial ± its duration.
    pub fn options(&self, theta0: &DVector<f64>, max_iterations: usize) -> lm::Options {
        let (t0, t1) = (self.time[0], self.time[self.time.len() - 1]);
        let rise = self.rise().max(1e-9);
        let quantities = self.quantities();
        let mut o = lm::Options {
            max_iterations,
            fd_steps: Vec::new(),
            scales: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
        };
        for (k, q) in quantities.iter().enumerate() {
            if q.logarithmic() {
                o.fd_steps.push(1e-6);
                o.scales.push(1.0);
                o.lower.push(theta0[k] - 25.0);
                o.upper.push(theta0[k] + 25.0);
            } else {
                o.fd_steps.push(1e-3 * rise);
                o.scales.push(rise);
                o.lower.push(t0 - (t1 - t0));
                o.upper.push(t1);
            }
        }
        o
    }
}

/// Fits from the best of `starts` (by misfit, the first `refine` of them refined by
/// LM; the first start is always refined) and reports; `profile` adds
/// profile-likelihood intervals.
pub fn fit(
    problem: &Problem,
    starts: &[Start],
    refine: usize,
    max_iterations: usize,
    profile: bool,
) -> Result<OutputFit, FitError> {
    let mut signals = vec![
        ("the driving input", problem.driving),
        ("the measured output", problem.measured),
    ];
    if let ActiveSpec::Column(c) = problem.active {
        signals.push(("F_CE", c));
    }
    model::check_lengths(problem.time, &signals)?;
    let p = problem.quantities().len();
    if problem.time.len() <= p {
        return Err(FitError::Config(format!(
            "{} samples cannot determine {p} parameters",
            problem.time.len()
        )));
    }
    let mut scored: Vec<(f64, usize)> = starts
        .iter()
        .enumerate()
        .filter_map(|(k, s)| {
            let theta = problem.encode(s);
            problem
                .residuals(&theta)
                .ok()
                .map(|r| (r.norm_squared(), k))
        })
        .filter(|(rss, _)| rss.is_finite())
        .collect();
    if scored.is_empty() {
        return Err(FitError::Model(
            "the model cannot be simulated from any starting point".into(),
        ));
    }
    let first_usable = scored.iter().any(|s| s.1 == 0);
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut chosen: Vec<usize> = scored.iter().take(refine.max(1)).map(|s| s.1).collect();
    if first_usable && !chosen.contains(&0) {
        chosen.push(0);
    }
    let mut best: Option<(lm::Outcome, usize)> = None;
    for k in chosen {
        let theta0 = problem.encode(&starts[k]);
        let options = problem.options(&theta0, max_iterations);
        let outcome =
            lm::minimise(|t| problem.residuals(t), theta0, &options).map_err(FitError::Model)?;
        let better = match &best {
            None => true,
            Some((b, _)) => outcome.rss < b.rss,
        };
        if better {
            best = Some((outcome, k));
        }
    }
    let Some((outcome, start_index)) = best else {
        return Err(FitError::Model("no fit".into()));
    };
    report(
        problem,
        outcome,
        &starts[start_index].label,
        max_iterations,
        profile,
    )
}

/// The fit's result from LM's `outcome`: the estimates with their Wald (and,
/// when asked, profile) intervals, their identifiability, the statistics.
fn report(
    problem: &Problem,
    outcome: lm::Outcome,
    start: &str,
    max_iterations: usize,
    profile: bool,
) -> Result<OutputFit, FitError> {
    let quantities = problem.quantities();
    let p = quantities.len();
    let n = problem.measured.len();
    let dof = n.saturating_sub(p).max(1);
    let sigma2 = outcome.rss / dof as f64;
    let se = linear::standard_errors(&outcome.jacobian, sigma2);
    let t = stats::t_quantile(0.975, dof as f64);
    let duration = problem.time[n - 1] - problem.time[0];
    let theta = &outcome.theta;
    let mut estimates = Vec::with_capacity(p);
    for (k, &q) in quantities.iter().enumerate() {
        let mut e = wald_estimate(q, theta[k], se[k], t, duration);
        if profile {
            let (lo, hi) = profile_interval(problem, &outcome, k, &se, t, dof, max_iterations);
            let map = |v: f64| if q.logarithmic() { v.exp() } else { v };
            e.profile_ci95 = Some([
                super::estimate::finite(map(lo)),
                super::estimate::finite(map(hi)),
            ]);
        }
        estimates.push((q, e));
    }
    let identifiability = judge(problem, &outcome, &mut estimates);
    let simulation = problem.simulate(theta)?;
    let (parameters, excitation) = problem.decode(theta);
    let residuals: Vec<f64> = outcome.residuals.iter().copied().collect();
    let unit = match problem.drive {
        Drive::Force => "m",
        Drive::Length => "N",
    };
    Ok(OutputFit {
        alpha: problem.alpha,
        parameters,
        excitation,
        statistics: FitStatistics::new(problem.measured, &residuals, p, unit),
        identifiability,
        active: problem.active_force(excitation.as_ref()),
        fitted: simulation.output,
        residuals,
        estimates,
        iterations: outcome.iterations,
        evaluations: outcome.evaluations,
        converged: outcome.converged,
        message: outcome.message,
        start: start.to_owned(),
    })
}

/// The estimate of `q` from θ = `theta` with standard error `se`, `t` =
/// t(0.975, n − p): on the log scale for a logarithmic quantity, else (the
/// onset) its relative width of the trial's `duration`.
fn wald_estimate(q: Quantity, theta: f64, se: f64, t: f64, duration: f64) -> ParameterEstimate {
    let half = t * se;
    if q.logarithmic() {
        let value = theta.exp();
        ParameterEstimate::new(
            q,
            value,
            ((theta - half).exp(), (theta + half).exp()),
            value * se,
            half.sinh(),
            "wald on the log scale: exp(ln θ ± t(0.975, n − p)·se), Cov = σ²(JᵀJ)⁻¹",
        )
    } else {
        ParameterEstimate::new(
            q,
            theta,
            (theta - half, theta + half),
            se,
            half / duration,
            "wald: θ ± t(0.975, n − p)·se, Cov = σ²(JᵀJ)⁻¹ (relative width: of the trial's duration)",
        )
    }
}

/// The identifiability of the estimates from the sensitivities ∂y/∂θ = −∂r/∂θ
/// (the onset's column per sample interval), its verdicts applied to them.
fn judge(
    problem: &Problem,
    outcome: &lm::Outcome,
    estimates: &mut [(Quantity, ParameterEstimate)],
) -> Identifiability {
    let quantities = problem.quantities();
    let rise = problem.rise().max(1e-9);
    let mut s = -outcome.jacobian.clone();
    for (k, q) in quantities.iter().enumerate() {
        if !q.logarithmic() {
            s.column_mut(k).scale_mut(rise);
        }
    }
    let names: Vec<String> = quantities.iter().map(|q| q.name().to_owned()).collect();
    let widths: Vec<Option<f64>> = estimates
        .iter()
        .map(|(_, e)| e.relative_ci_half_width)
        .collect();
    let (identifiability, verdicts) = identifiability::analyse(&names, &s, &widths, |name| {
        quantities
            .iter()
            .find(|q| q.name() == name)
            .map(|q| q.hint().to_owned())
    });
    apply_verdicts(estimates, &verdicts);
    identifiability
}

/// LM's settings for the parameters other than θ_j.
fn without(options: &lm::Options, j: usize, max_iterations: usize) -> lm::Options {
    let sub = |v: &[f64]| {
        v.iter()
            .enumerate()
            .filter(|(k, _)| *k != j)
            .map(|(_, x)| *x)
            .collect::<Vec<f64>>()
    };
    lm::Options {
        max_iterations,
        fd_steps: sub(&options.fd_steps),
        scales: sub(&options.scales),
        lower: sub(&options.lower),
        upper: sub(&options.upper),
    }
}

/// The profile-likelihood 95 % interval of θ_j (in the fitted scale): where the
/// misfit, minimised over the other parameters, reaches RSS_min·(1 + t²/(n − p)).
/// NaN for a side that does not reach it within the bounds.
fn profile_interval(
    problem: &Problem,
    best: &lm::Outcome,
    j: usize,
    se: &[f64],
    t: f64,
    dof: usize,
    max_iterations: usize,
) -> (f64, f64) {
    let threshold = best.rss * (1.0 + t * t / dof as f64);
    let p = best.theta.len();
    let full_options = problem.options(&best.theta, max_iterations);
    let others: Vec<usize> = (0..p).filter(|&k| k != j).collect();
    let options = without(&full_options, j, max_iterations);
    // The profile misfit at θ_j = c, warm-started from `start` (the others).
    let profile_at = |c: f64, start: &DVector<f64>| -> Option<(f64, DVector<f64>)> {
        let embed = |rest: &DVector<f64>| {
            let mut full = best.theta.clone();
            full[j] = c;
            for (k, &o) in others.iter().enumerate() {
                full[o] = rest[k];
            }
            full
        };
        if others.is_empty() {
            let r = problem.residuals(&embed(start)).ok()?;
            return Some((r.norm_squared(), start.clone()));
        }
        let outcome = lm::minimise(
            |rest| problem.residuals(&embed(rest)),
            start.clone(),
            &options,
        )
        .ok()?;
        Some((outcome.rss, outcome.theta))
    };
    let rest0 = DVector::from_iterator(others.len(), others.iter().map(|&k| best.theta[k]));
    let step0 = if se[j].is_finite() && se[j] > 0.0 {
        t * se[j]
    } else {
        full_options.scales[j]
    };
    let side = |direction: f64| -> f64 {
        let mut inner = (best.theta[j], rest0.clone());
        let mut step = 0.5 * step0;
        for _ in 0..40 {
            let c = best.theta[j] + direction * step;
            if c < full_options.lower[j] || c > full_options.upper[j] {
                return f64::NAN;
            }
            let Some((rss, rest)) = profile_at(c, &inner.1) else {
                return f64::NAN;
            };
            if rss > threshold {
                return lm::bisect_profile(
                    &profile_at,
                    &inner,
                    c,
                    threshold,
                    1e-6 * step0.max(1e-12),
                );
            }
            inner = (c, rest);
            step *= 1.6;
        }
        f64::NAN
    };
    (side(-1.0), side(1.0))
}
