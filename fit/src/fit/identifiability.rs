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
    let spectrum = Spectrum::of(s);
    let columns = Columns::of(s);
    let verdicts: Vec<Verdict> = (0..s.ncols())
        .map(|j| {
            let reasons =
                spectrum.reasons(j, &columns, relative_half_widths.get(j).copied().flatten());
            Verdict {
                identifiable: reasons.is_empty(),
                reasons,
            }
        })
        .collect();
    let (unidentifiable, warnings) = spectrum.warnings(names, &verdicts, hint);
    (
        Identifiability {
            parameters: names.to_vec(),
            singular_values: spectrum.singular_values,
            condition_number: spectrum.condition_number,
            rank: spectrum.rank,
            collinearity_index: columns.collinearity_index,
            weakest_direction: spectrum.weakest_direction,
            unidentifiable,
            warnings,
        },
        verdicts,
    )
}

/// The singular values of the sensitivity matrix, largest first, and what they say.
struct Spectrum {
    p: usize,
    /// The SVD's indices of `singular_values`, in their order.
    order: Vec<usize>,
    singular_values: Vec<f64>,
    /// The right singular vectors, by the SVD's index (rows).
    vt: DMatrix<f64>,
    smax: f64,
    /// Below it a singular value counts as zero.
    tol: f64,
    rank: usize,
    condition_number: f64,
    weakest_direction: Vec<f64>,
}

impl Spectrum {
    fn of(s: &DMatrix<f64>) -> Spectrum {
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
        Spectrum {
            p,
            order,
            singular_values,
            vt,
            smax,
            tol,
            rank,
            condition_number,
            weakest_direction,
        }
    }

    /// The matrix cannot separate all the parameters.
    fn ill_conditioned(&self) -> bool {
        self.condition_number > CONDITION_LIMIT || self.rank < self.p
    }

    /// Why parameter `j` is not identifiable (empty when it is), from its column,
    /// its relative half-width and its share of the weak directions.
    fn reasons(&self, j: usize, columns: &Columns, half_width: Option<f64>) -> Vec<String> {
        let mut reasons = Vec::new();
        let norm = columns.norms[j];
        if norm <= 1e-10 * columns.largest || norm == 0.0 {
            reasons
                .push("the measured signal does not depend on it (zero sensitivity)".to_string());
        }
        match half_width {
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
        let weak_limit = self.smax / CONDITION_LIMIT;
        let in_weak_direction = self.order.iter().enumerate().any(|(rank_pos, &i)| {
            let sv = self.singular_values[rank_pos];
            (sv < weak_limit || sv <= self.tol) && self.vt[(i, j)].abs() >= 0.1
        }) || (self.singular_values.len() < self.p);
        if in_weak_direction && self.ill_conditioned() {
            reasons.push(format!(
                "it lies along a near-null direction of the sensitivity matrix \
                 (condition number {:.2e}, rank {} of {})",
                self.condition_number, self.rank, self.p
            ));
        }
        reasons
    }

    /// The unidentifiable parameters' names and the warnings: the matrix's
    /// conditioning, then one per unidentifiable parameter (with its `hint`).
    fn warnings(
        &self,
        names: &[String],
        verdicts: &[Verdict],
        hint: impl Fn(&str) -> Option<String>,
    ) -> (Vec<String>, Vec<String>) {
        let mut warnings = Vec::new();
        if self.ill_conditioned() {
            warnings.push(format!(
                "the sensitivity matrix is ill-conditioned (condition number {:.2e}, rank {} \
                 of {}): this trial cannot separate all the parameters",
                self.condition_number, self.rank, self.p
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
        (unidentifiable, warnings)
    }
}

/// The columns' norms and the collinearity index of the unit-norm columns.
struct Columns {
    norms: Vec<f64>,
    largest: f64,
    collinearity_index: f64,
}

impl Columns {
    fn of(s: &DMatrix<f64>) -> Columns {
        let p = s.ncols();
        let mut normalized = s.clone();
        let norms: Vec<f64> = (0..p).map(|j| s.column(j).norm()).collect();
        let largest = norms.iter().fold(0.0_f64, |m, &v| m.max(v));
        for (j, &norm) in norms.iter().enumerate() {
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
        Columns {
            norms,
            largest,
            collinearity_index,
        }
    }
}
