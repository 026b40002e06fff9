//! Practical identifiability of a fit from the given data: the singular values of
//! the sensitivity matrix S (one column per parameter, ∂y/∂ln θ — the relative
//! sensitivity, so the columns are comparable whatever the units), its numerical
//! rank and condition number, the collinearity index of its unit-norm columns
//! (Brun et al. 2001), and per parameter a plain verdict.
//!
//! A parameter is flagged as practically unidentifiable when any of
//! - its 95 % interval's half-width exceeds [`RELATIVE_HALF_WIDTH_LIMIT`] of the estimate,
//! - its sensitivity column is (numerically) zero,
//! - S is ill-conditioned (condition number > [`CONDITION_LIMIT`]) or rank-deficient
//!   and the parameter takes part (|v_j| ≥ 0.1) in a right singular vector whose
//!   singular value is below s_max / [`CONDITION_LIMIT`].

use nalgebra::DMatrix;
use serde::Serialize;

/// A 95 % half-width above 100 % of the estimate means the data do not pin it down.
pub const RELATIVE_HALF_WIDTH_LIMIT: f64 = 1.0;

/// Condition numbers above this mean a direction in parameter space the data barely see.
pub const CONDITION_LIMIT: f64 = 1e8;

/// The identifiability report of one fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identifiability {
    /// The parameters, in the order of the columns.
    pub parameters: Vec<String>,
    /// Singular values of S, largest first (in the output's unit).
    pub singular_values: Vec<f64>,
    /// s_max / s_min of S (∞ when s_min = 0).
    pub condition_number: f64,
    /// The numerical rank of S (tolerance s_max·max(n, p)·ε).
    pub rank: usize,
    /// Collinearity index 1/s_min of S with unit-norm columns (≫ 10–15: near-collinear).
    pub collinearity_index: f64,
    /// The right singular vector of the smallest singular value: the parameter
    /// combination the data see least (one entry per parameter).
    pub weakest_direction: Vec<f64>,
    /// The parameters judged practically unidentifiable.
    pub unidentifiable: Vec<String>,
    /// Plain-language warnings, one per problem found.
    pub warnings: Vec<String>,
}

/// The verdict on one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub identifiable: bool,
    /// Why not, in words (empty when identifiable).
    pub reasons: Vec<String>,
}

/// Analyses sensitivity matrix `s` (n × p, columns ∂y/∂ln θ_j) given the relative
/// 95 % half-widths of the estimates (`None` = unbounded); `hints` adds a
/// parameter-specific explanation to its warning.
pub fn analyse(
    names: &[String],
    s: &DMatrix<f64>,
    relative_half_widths: &[Option<f64>],
    hint: impl Fn(&str) -> Option<String>,
) -> (Identifiability, Vec<Verdict>) {
    let (n, p) = s.shape();
    let svd = s.clone().svd(false, true);
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let singular_values: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
    let smax = singular_values.first().copied().unwrap_or(0.0);
    let smin = if singular_values.len() < p {
        0.0
    } else {
        singular_values.last().copied().unwrap_or(0.0)
    };
    let tol = smax * (n.max(p) as f64) * f64::EPSILON;
    let rank = singular_values.iter().filter(|&&v| v > tol).count();
    let condition_number = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    let vt = svd.v_t.unwrap_or_else(|| DMatrix::zeros(p, p));
    let weakest_direction: Vec<f64> = match order.last() {
        Some(&i) if singular_values.len() == p => (0..p).map(|j| vt[(i, j)]).collect(),
        _ => vec![f64::NAN; p],
    };

    // Collinearity index of the unit-norm columns.
    let mut normalized = s.clone();
    let column_norms: Vec<f64> = (0..p).map(|j| s.column(j).norm()).collect();
    let largest_column = column_norms.iter().fold(0.0_f64, |m, &v| m.max(v));
    for (j, &norm) in column_norms.iter().enumerate() {
        if norm > 0.0 {
            normalized.column_mut(j).scale_mut(1.0 / norm);
        }
    }
    let nsv = normalized.singular_values();
    let nmin = nsv.iter().fold(f64::INFINITY, |m, &v| m.min(v));
    let collinearity_index = if nmin > 0.0 && nsv.len() == p {
        1.0 / nmin
    } else {
        f64::INFINITY
    };

    let weak_limit = smax / CONDITION_LIMIT;
    let mut verdicts = Vec::with_capacity(p);
    for j in 0..p {
        let mut reasons = Vec::new();
        if column_norms[j] <= 1e-10 * largest_column || column_norms[j] == 0.0 {
            reasons
                .push("the measured signal does not depend on it (zero sensitivity)".to_string());
        }
        match relative_half_widths.get(j).copied().flatten() {
            None => reasons.push("its 95 % interval is unbounded".to_string()),
            Some(w) if w.is_nan() || w > RELATIVE_HALF_WIDTH_LIMIT => reasons.push(format!(
                "its 95 % interval is ±{} % of the estimate (limit {:.0} %)",
                // (e-notation for the widths of exp(ln θ ± huge), not 100 digits)
                if 100.0 * w < 1e6 {
                    format!("{:.0}", 100.0 * w)
                } else {
                    format!("{:.1e}", 100.0 * w)
                },
                100.0 * RELATIVE_HALF_WIDTH_LIMIT
            )),
            Some(_) => {}
        }
        let in_weak_direction = order.iter().enumerate().any(|(rank_pos, &i)| {
            let sv = singular_values[rank_pos];
            (sv < weak_limit || sv <= tol) && vt[(i, j)].abs() >= 0.1
        }) || (singular_values.len() < p);
        if in_weak_direction && (condition_number > CONDITION_LIMIT || rank < p) {
            reasons.push(format!(
                "it lies along a near-null direction of the sensitivity matrix \
                 (condition number {condition_number:.2e}, rank {rank} of {p})"
            ));
        }
        verdicts.push(Verdict {
            identifiable: reasons.is_empty(),
            reasons,
        });
    }
    let mut warnings = Vec::new();
    if condition_number > CONDITION_LIMIT || rank < p {
        warnings.push(format!(
            "the sensitivity matrix is ill-conditioned (condition number {condition_number:.2e}, \
             rank {rank} of {p}): this trial cannot separate all the parameters"
        ));
    }
    let mut unidentifiable = Vec::new();
    for (j, verdict) in verdicts.iter().enumerate() {
        if verdict.identifiable {
            continue;
        }
        unidentifiable.push(names[j].clone());
        let mut message = format!(
            "{} is practically unidentifiable from this trial: {}",
            names[j],
            verdict.reasons.join("; ")
        );
        if let Some(h) = hint(&names[j]) {
            message.push_str(&format!(". {h}"));
        }
        warnings.push(message);
    }
    (
        Identifiability {
            parameters: names.to_vec(),
            singular_values,
            condition_number,
            rank,
            collinearity_index,
            weakest_direction,
            unidentifiable,
            warnings,
        },
        verdicts,
    )
}
