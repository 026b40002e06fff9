//! Levenberg–Marquardt for small nonlinear least-squares problems, with a
//! central finite-difference Jacobian and box bounds (projection).
//!
//! The damping follows Nielsen (1999) / Madsen, Nielsen & Tingleff (2004): the
//! step solves (JᵀJ + μ·D)·δ = −Jᵀr with D = diag(JᵀJ) (floored), μ shrinks by
//! max(1/3, 1 − (2ρ − 1)³) after a successful step and doubles (ν·μ) otherwise.

use nalgebra::{DMatrix, DVector};

/// Settings of one minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Iteration limit (each iteration is one Jacobian and one or more trial steps).
    pub max_iterations: usize,
    /// Finite-difference step of each parameter, in its own (transformed) unit.
    pub fd_steps: Vec<f64>,
    /// The scale a step is measured against (1 for log parameters).
    pub scales: Vec<f64>,
    /// Bounds of the transformed parameters.
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// The result of a minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The minimiser (transformed parameters).
    pub theta: DVector<f64>,
    /// Residuals at `theta`.
    pub residuals: DVector<f64>,
    /// ∂r/∂θ at `theta`.
    pub jacobian: DMatrix<f64>,
    /// ‖r‖².
    pub rss: f64,
    pub iterations: usize,
    /// Residual evaluations (simulations) used.
    pub evaluations: usize,
    /// A convergence test was met (not merely the iteration limit).
    pub converged: bool,
    /// Which test ended the iteration.
    pub message: String,
}

/// Central-difference Jacobian of `f` at `theta`.
pub fn jacobian<F>(
    f: &mut F,
    theta: &DVector<f64>,
    options: &Options,
    evaluations: &mut usize,
) -> Result<DMatrix<f64>, String>
where
    F: FnMut(&DVector<f64>) -> Result<DVector<f64>, String>,
{
    let p = theta.len();
    let mut columns = Vec::with_capacity(p);
    for j in 0..p {
        let h = options.fd_steps[j];
        let mut plus = theta.clone();
        let mut minus = theta.clone();
        plus[j] += h;
        minus[j] -= h;
        let rp = f(&plus)?;
        let rm = f(&minus)?;
        *evaluations += 2;
        columns.push((rp - rm) / (2.0 * h));
    }
    Ok(DMatrix::from_columns(&columns))
}

/// Minimises ‖f(θ)‖² from `theta0`. Fails only if f fails at `theta0`.
pub fn minimise<F>(mut f: F, theta0: DVector<f64>, options: &Options) -> Result<Outcome, String>
where
    F: FnMut(&DVector<f64>) -> Result<DVector<f64>, String>,
{
    let p = theta0.len();
    let mut theta = theta0;
    clamp(&mut theta, options);
    let mut evaluations = 1;
    let mut r = f(&theta)?;
    let mut rss = r.norm_squared();
    let mut j = jacobian(&mut f, &theta, options, &mut evaluations)?;
    let mut a = j.transpose() * &j;
    let mut g = j.transpose() * &r;
    let mut mu = 1e-3 * diagonal_max(&a).max(f64::MIN_POSITIVE);
    let mut nu = 2.0;
    let mut message = String::from("iteration limit reached");
    let mut converged = false;
    let mut iterations = 0;
    while iterations < options.max_iterations {
        iterations += 1;
        if let Some(why) = stationary(rss, &j, &g) {
            (message, converged) = (why.into(), true);
            break;
        }
        let Some(step) = damped_step(&a, &g, mu) else {
            message = "the damped normal equations could not be solved".into();
            break;
        };
        let mut trial = &theta + &step;
        clamp(&mut trial, options);
        let actual_step = &trial - &theta;
        let small_step = (0..p).all(|k| actual_step[k].abs() <= 1e-12 * options.scales[k]);
        if small_step {
            (message, converged) = ("step below 1e-12 of the parameter scale".into(), true);
            break;
        }
        evaluations += 1;
        let taken = f(&trial).ok().filter(|new_r| {
            let new_rss = new_r.norm_squared();
            take_step(new_rss, rss, &actual_step, &g, &a, (&mut mu, &mut nu))
        });
        if let Some(new_r) = taken {
            let new_rss = new_r.norm_squared();
            let relative_decrease = (rss - new_rss) / rss;
            let step_size = (0..p)
                .map(|k| actual_step[k].abs() / options.scales[k])
                .fold(0.0_f64, f64::max);
            theta = trial;
            r = new_r;
            rss = new_rss;
            j = jacobian(&mut f, &theta, options, &mut evaluations)?;
            a = j.transpose() * &j;
            g = j.transpose() * &r;
            if relative_decrease < 1e-15 && step_size < 1e-8 {
                message = "relative decrease of the misfit below 1e-15".into();
                converged = true;
                break;
            }
        } else {
            mu *= nu;
            nu *= 2.0;
            if !mu.is_finite() || mu > 1e30 * diagonal_max(&a).max(1.0) {
                message = "no step reduces the misfit further (damping exhausted)".into();
                converged = true;
                break;
            }
        }
    }
    Ok(Outcome {
        theta,
        residuals: r,
        jacobian: j,
        rss,
        iterations,
        evaluations,
        converged,
        message,
    })
}

/// The profile misfit at θ_j = c, minimised over the others from a warm start:
/// (RSS, the others' values), `None` when the model cannot be simulated there.
pub type ProfileAt<'a> = dyn Fn(f64, &DVector<f64>) -> Option<(f64, DVector<f64>)> + 'a;

/// Where the profile misfit crosses `threshold` between `inner` (θ_j below it,
/// with the others' values there) and `outer` (above it): at most 30 bisections,
/// each warm-started from the last point below, until the bracket is within
/// `tolerance`; a point that cannot be simulated counts as above.
pub fn bisect_profile(
    profile_at: &ProfileAt,
    inner: &(f64, DVector<f64>),
    outer: f64,
    threshold: f64,
    tolerance: f64,
) -> f64 {
    let (mut a, mut b) = (inner.0, outer);
    let mut warm = inner.1.clone();
    for _ in 0..30 {
        let mid = 0.5 * (a + b);
        match profile_at(mid, &warm) {
            Some((r, _)) if r > threshold => b = mid,
            Some((_, rest)) => {
                a = mid;
                warm = rest;
            }
            None => b = mid,
        }
        if (b - a).abs() <= tolerance {
            break;
        }
    }
    0.5 * (a + b)
}

/// θ brought within the bounds.
fn clamp(theta: &mut DVector<f64>, options: &Options) {
    for j in 0..theta.len() {
        theta[j] = theta[j].clamp(options.lower[j], options.upper[j]);
    }
}

/// The largest diagonal element of `a` (0 at least).
fn diagonal_max(a: &DMatrix<f64>) -> f64 {
    (0..a.nrows()).map(|k| a[(k, k)]).fold(0.0_f64, f64::max)
}

/// Why θ is a stationary point already, if it is: a zero residual, or the
/// scale-free gradient test (the residual orthogonal to every column of J).
fn stationary(rss: f64, j: &DMatrix<f64>, g: &DVector<f64>) -> Option<&'static str> {
    if rss == 0.0 {
        return Some("exact fit (zero residual)");
    }
    let r_norm = rss.sqrt();
    let orthogonal = (0..g.len()).all(|k| {
        let c = j.column(k).norm();
        c == 0.0 || g[k].abs() <= 1e-12 * c * r_norm
    });
    orthogonal.then_some("residual orthogonal to the sensitivities (gradient test)")
}

/// The step of the damped normal equations (A + μ·diag(max(A_kk, floor)))·δ = −g
/// (Cholesky, else the SVD); `None` when neither solves them.
fn damped_step(a: &DMatrix<f64>, g: &DVector<f64>, mu: f64) -> Option<DVector<f64>> {
    let floor = 1e-12 * diagonal_max(a).max(f64::MIN_POSITIVE);
    let mut damped = a.clone();
    for k in 0..g.len() {
        damped[(k, k)] += mu * a[(k, k)].max(floor);
    }
    match damped.clone().cholesky() {
        Some(ch) => Some(ch.solve(&(-g))),
        None => damped.svd(true, true).solve(&(-g), 1e-15).ok(),
    }
}

/// Whether the step `step` to a misfit `new_rss` (from `rss`) is taken; when it
/// is, the damping μ and its factor ν are updated from the ratio of the actual to
/// the predicted reduction (Nielsen's rule).
fn take_step(
    new_rss: f64,
    rss: f64,
    step: &DVector<f64>,
    g: &DVector<f64>,
    a: &DMatrix<f64>,
    (mu, nu): (&mut f64, &mut f64),
) -> bool {
    // Predicted reduction of ½‖r‖² for the step actually taken.
    let predicted = -(step.dot(g) + 0.5 * step.dot(&(a * step)));
    let rho = if predicted > 0.0 {
        0.5 * (rss - new_rss) / predicted
    } else {
        -1.0
    };
    if new_rss < rss && rho > 0.0 {
        *mu *= (1.0 / 3.0_f64).max(1.0 - (2.0 * rho - 1.0).powi(3));
        *nu = 2.0;
        true
    } else if new_rss < rss {
        // A decrease the quadratic model did not predict: take it, damp more.
        *mu *= *nu;
        *nu *= 2.0;
        true
    } else {
        false
    }
}
