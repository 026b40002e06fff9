//! The fit's report: what is serialised as the JSON file, and its text summary.

use super::{FitStatistics, Identifiability};
use super::{ParameterEstimate, UnitParameters};
use achilles_model::Drive;
use serde::Serialize;
use std::collections::BTreeMap;

/// How F_CE was obtained, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExcitationReport {
    /// `column muscle.activeForce`, or `zero`, `step`, `impulse`.
    pub source: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub onset_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magnitude_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Which of onset and magnitude were fitted (their estimates are among the parameters).
    pub fitted: Vec<String>,
}

/// One α tried.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlphaCandidate {
    pub alpha: i32,
    /// `output_error` or `equation_error (Eqn 4.11)`: whose misfit is compared.
    pub compared_on: String,
    pub rss: f64,
    pub rmse: f64,
    pub aic: f64,
    pub bic: f64,
    /// AIC − min AIC.
    pub delta_aic: f64,
    /// exp(−ΔAIC/2), normalised over the candidates.
    pub akaike_weight: f64,
    /// The estimates with this α (SI).
    pub k1: f64,
    pub b: f64,
    pub k2: f64,
}

/// The choice of α.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlphaReport {
    /// `fixed` or `auto`.
    pub choice: String,
    pub chosen: i32,
    /// How `auto` chooses.
    pub criterion: String,
    pub candidates: Vec<AlphaCandidate>,
}

/// Method 1's report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EquationErrorReport {
    pub alpha: i32,
    /// By FMU variable name, SI.
    pub parameters: BTreeMap<String, ParameterEstimate>,
    /// Eqn 4.10, residual in N, interior samples.
    pub muscle_equation: FitStatistics,
    /// Eqn 4.11, residual in N.
    pub tendon_equation: FitStatistics,
    /// The model simulated with these parameters against the measured output
    /// (how well the thesis' method reproduces the signal).
    pub simulated_output: Option<FitStatistics>,
    pub identifiability: Identifiability,
}

/// How the minimiser ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverReport {
    pub iterations: usize,
    /// Simulations run.
    pub evaluations: usize,
    pub converged: bool,
    pub message: String,
    /// The starting point of the best fit.
    pub start: String,
}

/// Method 2's report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputErrorReport {
    pub alpha: i32,
    /// By FMU variable name, SI.
    pub parameters: BTreeMap<String, ParameterEstimate>,
    /// Residual of the measured output (m for x1, N for F_AT).
    pub statistics: FitStatistics,
    pub identifiability: Identifiability,
    pub solver: SolverReport,
}

/// One row of the start-value file, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartValueEntry {
    pub name: String,
    pub value: f64,
}

/// The measured and fitted signal, for the CSV and the plots.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FittedCurve {
    pub time: Vec<f64>,
    /// The FMU input that drives the unit (`tendon.forceIn` or `mtu.lengthChange`) and its values.
    pub driving_name: String,
    pub driving: Vec<f64>,
    /// F_CE as simulated, N.
    pub active: Vec<f64>,
    /// The FMU output fitted (`mtu.displacement` or `tendon.force`).
    pub output_name: String,
    pub measured: Vec<f64>,
    pub fitted: Vec<f64>,
    /// The output simulated with method 1's parameters, when it ran.
    pub equation_fitted: Option<Vec<f64>>,
}

impl FittedCurve {
    /// measured − fitted.
    pub fn residuals(&self) -> Vec<f64> {
        self.measured
            .iter()
            .zip(&self.fitted)
            .map(|(m, f)| m - f)
            .collect()
    }
}

/// Everything a fit found; serialised as the JSON report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    pub input: String,
    pub samples: usize,
    pub time_span_s: [f64; 2],
    /// When the samples are uniform.
    pub sample_rate_hz: Option<f64>,
    /// `force` or `length`.
    pub drive: String,
    /// The FMU inputs read from the trial.
    pub inputs: Vec<String>,
    /// The output the output-error fit compares (`mtu.displacement` or `tendon.force`).
    pub measured: String,
    pub excitation: ExcitationReport,
    pub alpha: AlphaReport,
    pub equation_error: Option<EquationErrorReport>,
    pub output_error: Option<OutputErrorReport>,
    /// Which method the start values come from.
    pub recommended: String,
    /// The FMU start values written (SI; Integers and Enumerations as numbers).
    pub start_values: Vec<StartValueEntry>,
    /// Every warning (identifiability, skipped methods, non-white residuals).
    pub warnings: Vec<String>,
    /// The files written (set by [`write_outputs`](super::write_outputs)).
    pub files: Vec<String>,
    /// Wall-clock time of the fit, s.
    pub runtime_s: f64,
    /// The parameter set of the start values.
    #[serde(skip)]
    pub best: Option<UnitParameters>,
    #[serde(skip)]
    pub curve: FittedCurve,
    #[serde(skip)]
    pub(crate) drive_kind: Option<Drive>,
}

impl FitReport {
    /// The estimates whose values are written to the start-value file.
    pub fn recommended_parameters(&self) -> Option<&BTreeMap<String, ParameterEstimate>> {
        match self.recommended.as_str() {
            "output_error" => self.output_error.as_ref().map(|o| &o.parameters),
            _ => self.equation_error.as_ref().map(|e| &e.parameters),
        }
    }

    /// A human-readable summary: the estimates in the thesis' units, their
    /// intervals, the fit statistics and every warning.
    pub fn summary_text(&self) -> String {
        let mut s = format!(
            "Fit of {} ({} samples, {} … {} s), drive {}, fitted output {}, alpha {} ({})\n",
            self.input,
            self.samples,
            self.time_span_s[0],
            self.time_span_s[1],
            self.drive,
            self.measured,
            self.alpha.chosen,
            self.alpha.choice
        );
        if self.alpha.candidates.len() > 1 {
            for c in &self.alpha.candidates {
                s.push_str(&format!(
                    "  alpha {}: AIC {:.1} (ΔAIC {:.1}, weight {:.3}), BIC {:.1}, RMSE {:.4e}\n",
                    c.alpha, c.aic, c.delta_aic, c.akaike_weight, c.bic, c.rmse
                ));
            }
        }
        if let Some(e) = &self.equation_error {
            self.equation_error_lines(&mut s, e);
        }
        if let Some(o) = &self.output_error {
            output_error_lines(&mut s, o);
        }
        for w in &self.warnings {
            s.push_str(&format!("warning: {w}\n"));
        }
        s
    }

    /// Method 1's part of the summary: its estimates, the two equations' fits
    /// and the output simulated with its values.
    fn equation_error_lines(&self, s: &mut String, e: &EquationErrorReport) {
        estimates_table(s, "Method 1, equation error (thesis §5.3):", &e.parameters);
        s.push_str(&format!(
            "  Eqn 4.10 RMSE {:.4} N (R² {:.4}), Eqn 4.11 RMSE {:.4} N (R² {:.4})\n",
            e.muscle_equation.rmse,
            e.muscle_equation.r_squared,
            e.tendon_equation.rmse,
            e.tendon_equation.r_squared
        ));
        if let Some(o) = &e.simulated_output {
            s.push_str(&format!(
                "  simulated {} with these values: RMSE {:.4e} {}\n",
                self.measured, o.rmse, o.unit
            ));
        }
    }
}

/// The estimates under `title`, one line each in the thesis' units with the
/// 95 % interval, or marked NOT IDENTIFIABLE.
fn estimates_table(s: &mut String, title: &str, parameters: &BTreeMap<String, ParameterEstimate>) {
    s.push_str(&format!("{title}\n"));
    for (name, e) in parameters {
        let d = &e.display;
        let bound = |v: Option<f64>| v.map_or("unbounded".to_string(), |v| format!("{v:.4}"));
        if e.identifiable {
            s.push_str(&format!(
                "  {name:<22} {:>12.4} {:<7} 95 % CI [{}, {}]{}\n",
                d.value,
                d.unit,
                bound(d.ci95[0]),
                bound(d.ci95[1]),
                if e.at_bound { "  (at the bound 0)" } else { "" }
            ));
        } else {
            s.push_str(&format!(
                "  {name:<22} NOT IDENTIFIABLE from this trial (value {:.4} {} is arbitrary; 95 % CI [{}, {}])\n",
                d.value,
                d.unit,
                bound(d.ci95[0]),
                bound(d.ci95[1])
            ));
        }
    }
}

/// Method 2's part of the summary: its estimates, statistics, identifiability
/// and solver.
fn output_error_lines(s: &mut String, o: &OutputErrorReport) {
    estimates_table(s, "Method 2, output error:", &o.parameters);
    let st = &o.statistics;
    s.push_str(&format!(
        "  RMSE {:.4e} {} (R² {:.6}), AIC {:.1}, BIC {:.1}, n {}, dof {}; residual lag-1 r {:.3}, \
         Ljung–Box p {:.3} ({})\n",
        st.rmse,
        st.unit,
        st.r_squared,
        st.aic,
        st.bic,
        st.n,
        st.dof,
        st.whiteness.lag1_autocorrelation,
        st.whiteness.p_value,
        if st.whiteness.white {
            "white"
        } else {
            "NOT white"
        }
    ));
    s.push_str(&format!(
        "  identifiability: rank {} of {}, condition number {:.3e}; solver: {} ({} iterations, from the {})\n",
        o.identifiability.rank,
        o.identifiability.parameters.len(),
        o.identifiability.condition_number,
        o.solver.message,
        o.solver.iterations,
        o.solver.start
    ));
}
