//! Method 1, the thesis' equation-error fit (docs/model.md §5, thesis §5.3):
//!
//! - b and k2 (and the F_CE shape's magnitude, when it is fitted) by non-negative
//!   linear least squares on Eqn 4.10, F_AT − F_CE = b·dx2/dt + k2·x2, with dx2/dt
//!   by central differences (Eqn 5.1; the second-order three-point formula on a
//!   non-uniform grid) at the interior samples; an unknown onset by a grid search
//!   refined by golden sections, its interval from the profile of the misfit;
//! - k1 by least squares on Eqn 4.11, F_AT = k1·δref·((x1 − x2)/δref)^α, for each α asked.
//!
//! Intervals: estimate ± t₀.₉₇₅(n − p)·se with se from σ²(XᵀX)⁻¹, σ² = RSS/(n − p),
//! clipped at the positivity bound.
//!
//! The regressor dx2/dt is itself computed from data, so the estimates are biased
//! by the central differences' O(h²·x2''') error even without noise, and by the
//! noise of x2 (errors in variables) with it; the output-error fit removes both.

use super::error::FitError;
use super::estimate::{ParameterEstimate, Quantity};
use super::identifiability::{self, Identifiability};
use super::linear::{self, LinearFit};
use super::model::{check_lengths, Excitation, Shape, UnitParameters};
use super::stats::{self, FitStatistics};
use achilles_model::names;
use achilles_model::tendon::DELTA_REF_M;
use achilles_model::TendonExponent;
use nalgebra::{DMatrix, DVector};

/// Where F_CE comes from, for both methods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ActiveSpec<'a> {
    /// Measured (the `muscle.activeForce` column), N.
    Column(&'a [f64]),
    /// A named shape; `None` values are fitted.
    Shape {
        shape: Shape,
        onset: Option<f64>,
        magnitude: Option<f64>,
        /// The step's rise time (one sample interval), s.
        rise: f64,
    },
}

/// The data of the equation-error fit.
#[derive(Debug, Clone, Copy)]
pub struct EquationData<'a> {
    /// s.
    pub time: &'a [f64],
    /// F_AT, N.
    pub tendon_force: &'a [f64],
    /// x2, m.
    pub x2: &'a [f64],
    /// x1, m (needed for k1).
    pub x1: &'a [f64],
    pub active: ActiveSpec<'a>,
}

/// The k1 fit (Eqn 4.11) for one α.
#[derive(Debug, Clone, PartialEq)]
pub struct TendonFit {
    pub alpha: TendonExponent,
    /// N/m.
    pub k1: f64,
    pub estimate: ParameterEstimate,
    pub statistics: FitStatistics,
    /// The relative sensitivity g·k1 of the tendon equation, N.
    pub sensitivity: Vec<f64>,
}

/// The full equation-error result.
#[derive(Debug, Clone, PartialEq)]
pub struct EquationFit {
    /// N·s/m.
    pub b: f64,
    /// N/m.
    pub k2: f64,
    /// The F_CE shape with its final values, when F_CE is a named shape.
    pub excitation: Option<Excitation>,
    /// b, k2 and the fitted shape values (not k1).
    pub muscle_estimates: Vec<(Quantity, ParameterEstimate)>,
    /// Eqn 4.10's residual statistics (N), over the interior samples.
    pub muscle_statistics: FitStatistics,
    /// Eqn 4.10's relative sensitivities, one column per entry of `muscle_estimates`.
    muscle_sensitivity: DMatrix<f64>,
    /// One per α asked.
    pub tendon: Vec<TendonFit>,
    /// dx2/dt at the interior samples (Eqn 5.1), m/s.
    pub velocity: Vec<f64>,
}

impl EquationFit {
    /// The tendon fit for `alpha`, if it was made.
    pub fn tendon_fit(&self, alpha: TendonExponent) -> Option<&TendonFit> {
        self.tendon.iter().find(|t| t.alpha == alpha)
    }

    /// The parameter set for `alpha`.
    pub fn parameters(&self, alpha: TendonExponent) -> Option<UnitParameters> {
        self.tendon_fit(alpha).map(|t| UnitParameters {
            b: self.b,
            k2: self.k2,
            k1: t.k1,
            alpha,
        })
    }

    /// Identifiability of the combined fit for `alpha` (Eqn 4.10 and 4.11 stacked;
    /// both residuals are forces, N), with verdicts applied to `estimates`.
    pub fn identifiability(
        &self,
        alpha: TendonExponent,
        estimates: &mut [(Quantity, ParameterEstimate)],
    ) -> Identifiability {
        let Some(tendon) = self.tendon_fit(alpha) else {
            return identifiability::analyse(&[], &DMatrix::zeros(0, 0), &[], |_| None).0;
        };
        let (m, p) = self.muscle_sensitivity.shape();
        let n = tendon.sensitivity.len();
        let mut s = DMatrix::zeros(m + n, p + 1);
        s.view_mut((0, 0), (m, p))
            .copy_from(&self.muscle_sensitivity);
        for (i, v) in tendon.sensitivity.iter().enumerate() {
            s[(m + i, p)] = *v;
        }
        let names: Vec<String> = estimates.iter().map(|(q, _)| q.name().to_owned()).collect();
        let widths: Vec<Option<f64>> = estimates
            .iter()
            .map(|(_, e)| e.relative_ci_half_width)
            .collect();
        let (report, verdicts) = identifiability::analyse(&names, &s, &widths, |name| {
            estimates
                .iter()
                .find(|(q, _)| q.name() == name)
                .map(|(q, _)| q.hint().to_owned())
        });
        apply_verdicts(estimates, &verdicts);
        report
    }
}

/// Marks the estimates the identifiability analysis flagged.
pub fn apply_verdicts(
    estimates: &mut [(Quantity, ParameterEstimate)],
    verdicts: &[identifiability::Verdict],
) {
    for ((q, e), v) in estimates.iter_mut().zip(verdicts) {
        e.identifiable = v.identifiable;
        e.warning = (!v.identifiable).then(|| {
            format!(
                "{} is practically unidentifiable from this trial: {}",
                q.name(),
                v.reasons.join("; ")
            )
        });
    }
}

/// dx2/dt by the three-point central difference at samples 1 … n−2 (Eqn 5.1).
pub fn central_differences(time: &[f64], x: &[f64]) -> Vec<f64> {
    (1..time.len().saturating_sub(1))
        .map(|i| {
            let (hm, hp) = (time[i] - time[i - 1], time[i + 1] - time[i]);
            (hm * hm * (x[i + 1] - x[i]) + hp * hp * (x[i] - x[i - 1])) / (hm * hp * (hm + hp))
        })
        .collect()
}

/// One regression of Eqn 4.10 for a given onset.
struct MuscleRegression {
    fit: LinearFit,
    /// The regressor columns (velocity, x2, [shape]).
    columns: DMatrix<f64>,
    /// The left-hand side F_AT − (known F_CE).
    y: DVector<f64>,
    rss: f64,
}

/// Eqn 4.10 on the interior samples, with what of the F_CE shape is fitted.
struct MuscleEquation<'a> {
    data: &'a EquationData<'a>,
    /// dx2/dt at the interior samples (Eqn 5.1).
    velocity: Vec<f64>,
    /// The interior samples 1 … n−2 and their times.
    rows: Vec<usize>,
    t_interior: Vec<f64>,
    /// The F_CE shape (none when F_CE is a column or the zero shape).
    shape: Option<Shape>,
    onset_given: Option<f64>,
    magnitude_given: Option<f64>,
    rise: f64,
    fit_magnitude: bool,
    fit_onset: bool,
}

impl<'a> MuscleEquation<'a> {
    fn new(data: &'a EquationData<'a>) -> Self {
        let n = data.time.len();
        let rows: Vec<usize> = (1..n - 1).collect();
        let t_interior: Vec<f64> = rows.iter().map(|&i| data.time[i]).collect();
        // The F_CE shape: which of its values are fitted.
        let (shape, onset_given, magnitude_given, rise) = match data.active {
            ActiveSpec::Column(_) => (None, None, None, 0.0),
            ActiveSpec::Shape {
                shape,
                onset,
                magnitude,
                rise,
            } => (Some(shape), onset, magnitude, rise),
        };
        let shape = shape.filter(|s| *s != Shape::Zero);
        MuscleEquation {
            data,
            velocity: central_differences(data.time, data.x2),
            rows,
            t_interior,
            shape,
            onset_given,
            magnitude_given,
            rise,
            fit_magnitude: shape.is_some() && magnitude_given.is_none(),
            fit_onset: shape.is_some() && onset_given.is_none(),
        }
    }

    /// The shape at `onset` with `magnitude`.
    fn excitation(&self, onset: f64, magnitude: f64) -> Option<Excitation> {
        self.shape.map(|shape| Excitation {
            shape,
            onset,
            magnitude,
            rise: self.rise,
        })
    }

    /// The non-negative least-squares fit of b, k2 (and the magnitude) for `onset`.
    fn regress(&self, onset: f64) -> MuscleRegression {
        let (data, rows) = (self.data, &self.rows);
        let excitation = self.excitation(onset, self.magnitude_given.unwrap_or(1.0));
        let known_active: Vec<f64> = match (data.active, excitation) {
            (ActiveSpec::Column(c), _) => rows.iter().map(|&i| c[i]).collect(),
            (_, Some(e)) if !self.fit_magnitude => e.sample(&self.t_interior),
            _ => vec![0.0; rows.len()],
        };
        let y = DVector::from_iterator(
            rows.len(),
            rows.iter()
                .zip(&known_active)
                .map(|(&i, c)| data.tendon_force[i] - c),
        );
        let p = if self.fit_magnitude { 3 } else { 2 };
        let mut columns = DMatrix::zeros(rows.len(), p);
        for (k, &i) in rows.iter().enumerate() {
            columns[(k, 0)] = self.velocity[k];
            columns[(k, 1)] = data.x2[i];
        }
        if let (true, Some(e)) = (self.fit_magnitude, excitation) {
            for (k, v) in e.unit_shape(&self.t_interior).into_iter().enumerate() {
                // F_AT = b·v + k2·x2 + M·shape: the shape enters with a plus sign.
                columns[(k, 2)] = v;
            }
        }
        let fit = linear::nnls(&columns, &y);
        let rss = fit.residuals.norm_squared();
        MuscleRegression {
            fit,
            columns,
            y,
            rss,
        }
    }

    /// The record's first and last times.
    fn span(&self) -> (f64, f64) {
        let time = self.data.time;
        (time[0], time[time.len() - 1])
    }

    /// The onset: given, or searched on a grid and refined by golden sections,
    /// with its interval from the profile of the misfit (when searched).
    fn onset(&self) -> (f64, Option<(f64, f64)>) {
        let (t0, t1) = self.span();
        if !self.fit_onset {
            return (self.onset_given.unwrap_or(t0), None);
        }
        let grid = 400.min(4 * self.data.time.len());
        let spacing = (t1 - t0) / grid as f64;
        let candidates: Vec<f64> = (0..=grid).map(|k| t0 + k as f64 * spacing).collect();
        let mut best = (f64::INFINITY, t0);
        for &c in &candidates {
            let rss = self.regress(c).rss;
            if rss < best.0 {
                best = (rss, c);
            }
        }
        let refined = golden_section(
            |c| self.regress(c).rss,
            best.1 - spacing,
            best.1 + spacing,
            60,
        );
        let refined_rss = self.regress(refined).rss;
        // The misfit need not be unimodal between grid points: keep the better one.
        let (onset, best_rss) = if refined_rss <= best.0 {
            (refined, refined_rss)
        } else {
            (best.1, best.0)
        };
        let p = if self.fit_magnitude { 4 } else { 3 };
        let dof = self.rows.len().saturating_sub(p).max(1) as f64;
        let t = stats::t_quantile(0.975, dof);
        let threshold = best_rss * (1.0 + t * t / dof);
        let bound = |direction| self.onset_bound(onset, spacing, threshold, direction);
        (onset, Some((bound(-1.0), bound(1.0))))
    }

    /// Where the misfit crosses `threshold` from `onset` towards `direction`
    /// (doubling steps, then bisection); NaN when it does not within the
    /// record's length either side of it.
    fn onset_bound(&self, onset: f64, spacing: f64, threshold: f64, direction: f64) -> f64 {
        let (t0, t1) = self.span();
        let mut inner = onset;
        let mut step = spacing.max(self.rise).max(1e-9);
        loop {
            let outer = onset + direction * step;
            if outer < t0 - (t1 - t0) || outer > t1 + (t1 - t0) {
                return f64::NAN;
            }
            if self.regress(outer).rss > threshold {
                let (mut a, mut b) = (inner, outer);
                for _ in 0..60 {
                    let mid = 0.5 * (a + b);
                    if self.regress(mid).rss > threshold {
                        b = mid;
                    } else {
                        a = mid;
                    }
                }
                return 0.5 * (a + b);
            }
            inner = outer;
            step *= 2.0;
        }
    }

    /// The F_CE shape with its final values (the zero shape at the first time).
    fn final_excitation(&self, onset: f64, magnitude: f64) -> Option<Excitation> {
        match self.data.active {
            ActiveSpec::Shape {
                shape: Shape::Zero, ..
            } => Some(Excitation {
                shape: Shape::Zero,
                onset: self.span().0,
                magnitude: 0.0,
                rise: self.rise,
            }),
            _ => self.excitation(onset, magnitude),
        }
    }

    /// The onset's estimate, its interval from the misfit's profile.
    fn onset_estimate(
        &self,
        onset: f64,
        interval: Option<(f64, f64)>,
        t: f64,
    ) -> ParameterEstimate {
        let (t0, t1) = self.span();
        let (lo, hi) = interval.unwrap_or((f64::NAN, f64::NAN));
        let duration = t1 - t0;
        let lo_ = if lo.is_finite() {
            lo
        } else {
            f64::NEG_INFINITY
        };
        let hi_ = if hi.is_finite() { hi } else { f64::INFINITY };
        let half = 0.5 * (hi_ - lo_);
        ParameterEstimate::new(
            Quantity::Onset,
            onset,
            (lo_, hi_),
            half / t,
            half / duration,
            "profile of the Eqn 4.10 misfit (F test)",
        )
    }

    /// ∂(model)/∂onset·rise by central differences of the shape.
    fn onset_sensitivity(&self, excitation: Excitation, onset: f64) -> DVector<f64> {
        let h = 1e-3 * self.rise.max(1e-9);
        let plus = Excitation {
            onset: onset + h,
            ..excitation
        }
        .sample(&self.t_interior);
        let minus = Excitation {
            onset: onset - h,
            ..excitation
        }
        .sample(&self.t_interior);
        DVector::from_iterator(
            self.rows.len(),
            plus.iter()
                .zip(&minus)
                .map(|(a, b)| (a - b) / (2.0 * h) * self.rise),
        )
    }
}

/// b, k2 or the magnitude, the `k`th coefficient of the regression: a Wald
/// interval with `t` = t(0.975, n − p), clipped at 0.
fn linear_estimate(
    regression: &MuscleRegression,
    q: Quantity,
    k: usize,
    t: f64,
) -> ParameterEstimate {
    let value = regression.fit.x[k];
    let se = regression.fit.standard_errors[k];
    let half = t * se;
    let mut e = ParameterEstimate::new(
        q,
        value,
        ((value - half).max(0.0), value + half),
        se,
        if value > 0.0 {
            half / value
        } else {
            f64::INFINITY
        },
        "wald: estimate ± t(0.975, n − p)·se, clipped at 0",
    );
    e.at_bound = regression.fit.at_bound[k];
    e
}

/// Relative sensitivities of Eqn 4.10: column·estimate (unit-norm column when 0).
fn relative_sensitivities(regression: &MuscleRegression) -> DMatrix<f64> {
    let x = &regression.fit.x;
    let mut sensitivity = regression.columns.clone();
    for k in 0..regression.columns.ncols() {
        let scale = if x[k] > 0.0 {
            x[k]
        } else {
            let norm = regression.columns.column(k).norm();
            if norm > 0.0 {
                regression.y.norm() / norm
            } else {
                0.0
            }
        };
        sensitivity.column_mut(k).scale_mut(scale);
    }
    sensitivity
}

/// Refuses data the equation-error fit cannot use.
fn check_equation_data(data: &EquationData) -> Result<(), FitError> {
    let mut signals = vec![
        (names::TENDON_FORCE, data.tendon_force),
        (names::MUSCLE_ELONGATION, data.x2),
        (names::MTU_DISPLACEMENT, data.x1),
    ];
    if let ActiveSpec::Column(c) = data.active {
        signals.push((names::MUSCLE_ACTIVE_FORCE, c));
    }
    check_lengths(data.time, &signals)?;
    if data.time.len() < 5 {
        return Err(FitError::Config(
            "the equation-error fit needs at least 5 samples".into(),
        ));
    }
    Ok(())
}

/// Fits Eqn 4.10 (and its F_CE shape) and Eqn 4.11 for each α in `alphas`.
pub fn fit(data: &EquationData, alphas: &[TendonExponent]) -> Result<EquationFit, FitError> {
    check_equation_data(data)?;
    let muscle = MuscleEquation::new(data);
    let (onset, onset_interval) = muscle.onset();
    let regression = muscle.regress(onset);
    let p_linear = regression.columns.ncols();
    let p_total = p_linear + usize::from(muscle.fit_onset);
    let dof = muscle.rows.len().saturating_sub(p_total).max(1) as f64;
    let t = stats::t_quantile(0.975, dof);
    let x = &regression.fit.x;
    let magnitude = if muscle.fit_magnitude {
        x[2]
    } else {
        muscle.magnitude_given.unwrap_or(0.0)
    };
    let excitation = muscle.final_excitation(onset, magnitude);
    let mut muscle_estimates = vec![
        (Quantity::B, linear_estimate(&regression, Quantity::B, 0, t)),
        (
            Quantity::K2,
            linear_estimate(&regression, Quantity::K2, 1, t),
        ),
    ];
    if muscle.fit_magnitude {
        let e = linear_estimate(&regression, Quantity::Magnitude, 2, t);
        muscle_estimates.push((Quantity::Magnitude, e));
    }
    let mut sensitivity = relative_sensitivities(&regression);
    if muscle.fit_onset {
        let e = muscle.onset_estimate(onset, onset_interval, t);
        muscle_estimates.push((Quantity::Onset, e));
        if let Some(exc) = excitation {
            sensitivity = sensitivity.insert_column(p_linear, 0.0);
            sensitivity.set_column(p_linear, &muscle.onset_sensitivity(exc, onset));
        }
    }
    let muscle_statistics = FitStatistics::new(
        regression.y.as_slice(),
        regression.fit.residuals.as_slice(),
        p_total,
        "N",
    );
    let tendon = alphas
        .iter()
        .map(|&alpha| fit_tendon(data, alpha))
        .collect();
    Ok(EquationFit {
        b: x[0],
        k2: x[1],
        excitation,
        muscle_estimates,
        muscle_statistics,
        muscle_sensitivity: sensitivity,
        tendon,
        velocity: muscle.velocity,
    })
}

/// k1 on Eqn 4.11 for `alpha`: F_AT = k1·g with g = δref·(max(x1 − x2, 0)/δref)^α.
fn fit_tendon(data: &EquationData, alpha: TendonExponent) -> TendonFit {
    let g: Vec<f64> = data
        .x1
        .iter()
        .zip(data.x2)
        .map(|(x1, x2)| DELTA_REF_M * ((x1 - x2).max(0.0) / DELTA_REF_M).powi(alpha.as_int()))
        .collect();
    let a = DMatrix::from_column_slice(g.len(), 1, &g);
    let y = DVector::from_column_slice(data.tendon_force);
    let fit = linear::nnls(&a, &y);
    let k1 = fit.x[0];
    let n = g.len();
    let dof = n.saturating_sub(1).max(1) as f64;
    let t = stats::t_quantile(0.975, dof);
    let se = fit.standard_errors[0];
    let half = t * se;
    let mut estimate = ParameterEstimate::new(
        Quantity::K1,
        k1,
        ((k1 - half).max(0.0), k1 + half),
        se,
        if k1 > 0.0 { half / k1 } else { f64::INFINITY },
        "wald: estimate ± t(0.975, n − p)·se, clipped at 0",
    );
    estimate.at_bound = fit.at_bound[0];
    let statistics = FitStatistics::new(data.tendon_force, fit.residuals.as_slice(), 1, "N");
    let sensitivity = g.iter().map(|v| v * k1).collect();
    TendonFit {
        alpha,
        k1,
        estimate,
        statistics,
        sensitivity,
    }
}

/// Minimises a unimodal f on [a, b] by golden sections (`iterations` steps).
fn golden_section(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, iterations: usize) -> f64 {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..iterations {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - ratio * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + ratio * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}
