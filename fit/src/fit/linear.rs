//! Linear least squares with positivity: Lawson–Hanson NNLS on column-scaled
//! regressors, and the covariance of the estimate.

use nalgebra::{DMatrix, DVector};

/// A non-negative least-squares estimate and its uncertainty.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearFit {
    /// The estimate (every entry ≥ 0).
    pub x: DVector<f64>,
    /// Residuals y − A·x.
    pub residuals: DVector<f64>,
    /// Standard errors √diag(σ²(AᵀA)⁻¹), σ² = RSS/(m − p); ∞ for a column the data
    /// do not determine.
    pub standard_errors: Vec<f64>,
    /// Which entries ended on the bound x = 0.
    pub at_bound: Vec<bool>,
}

/// Solves min ‖A·x − y‖ subject to x ≥ 0 (Lawson & Hanson 1974, ch. 23), with
/// each column scaled to unit norm first (x is returned unscaled).
pub fn nnls(a: &DMatrix<f64>, y: &DVector<f64>) -> LinearFit {
    let (m, p) = a.shape();
    let norms: Vec<f64> = (0..p)
        .map(|j| {
            let n = a.column(j).norm();
            if n > 0.0 {
                n
            } else {
                1.0
            }
        })
        .collect();
    let mut s = a.clone();
    for (j, n) in norms.iter().enumerate() {
        s.column_mut(j).scale_mut(1.0 / n);
    }
    let tol = 1e-13 * y.norm().max(f64::MIN_POSITIVE);
    let mut passive = vec![false; p];
    let mut x = DVector::<f64>::zeros(p);
    let gradient = |x: &DVector<f64>| s.transpose() * (y - &s * x);
    let mut w = gradient(&x);
    let mut outer = 0;
    while outer < 3 * p + 3 {
        outer += 1;
        let candidate = (0..p)
            .filter(|&j| !passive[j] && w[j] > tol)
            .max_by(|&i, &j| w[i].total_cmp(&w[j]));
        let Some(j) = candidate else { break };
        passive[j] = true;
        loop {
            let z = solve_on(&s, y, &passive);
            if (0..p).all(|k| !passive[k] || z[k] > 0.0) {
                x = z;
                break;
            }
            let mut alpha = f64::INFINITY;
            for k in 0..p {
                if passive[k] && z[k] <= 0.0 {
                    let denom = x[k] - z[k];
                    if denom > 0.0 {
                        alpha = alpha.min(x[k] / denom);
                    }
                }
            }
            if !alpha.is_finite() {
                alpha = 0.0;
            }
            x += (z - &x) * alpha;
            for k in 0..p {
                if passive[k] && x[k] <= 1e-15 * (1.0 + x.amax()) {
                    passive[k] = false;
                    x[k] = 0.0;
                }
            }
            if !passive.iter().any(|&b| b) {
                break;
            }
        }
        w = gradient(&x);
    }
    let residuals = y - &s * &x;
    let rss = residuals.norm_squared();
    let dof = m.saturating_sub(p).max(1) as f64;
    let sigma2 = rss / dof;
    let scaled_se = standard_errors(&s, sigma2);
    let unscaled = DVector::from_iterator(p, x.iter().zip(&norms).map(|(v, n)| v / n));
    LinearFit {
        at_bound: (0..p).map(|j| !passive[j] || x[j] <= 0.0).collect(),
        standard_errors: scaled_se.iter().zip(&norms).map(|(e, n)| e / n).collect(),
        x: unscaled,
        residuals,
    }
}

/// Least squares on the passive columns only (the others held at 0).
fn solve_on(s: &DMatrix<f64>, y: &DVector<f64>, passive: &[bool]) -> DVector<f64> {
    let columns: Vec<usize> = (0..passive.len()).filter(|&j| passive[j]).collect();
    let sub = s.select_columns(&columns);
    let solution = sub
        .svd(true, true)
        .solve(y, 1e-14)
        .unwrap_or_else(|_| DVector::zeros(columns.len()));
    let mut z = DVector::zeros(passive.len());
    for (k, &j) in columns.iter().enumerate() {
        z[j] = solution[k];
    }
    z
}

/// √diag(σ²·(SᵀS)⁻¹) by the SVD of S; ∞ where S is rank-deficient.
pub fn standard_errors(s: &DMatrix<f64>, sigma2: f64) -> Vec<f64> {
    let (m, p) = s.shape();
    let svd = s.clone().svd(false, true);
    let Some(vt) = svd.v_t else {
        return vec![f64::INFINITY; p];
    };
    let smax = svd.singular_values.max();
    let tol = smax * (m.max(p) as f64) * f64::EPSILON;
    (0..p)
        .map(|j| {
            let mut var = 0.0;
            for (i, &sv) in svd.singular_values.iter().enumerate() {
                let v = vt[(i, j)];
                if sv <= tol {
                    if v.abs() > 1e-8 {
                        return f64::INFINITY;
                    }
                    continue;
                }
                var += (v / sv).powi(2);
            }
            (sigma2 * var).sqrt()
        })
        .collect()
}
