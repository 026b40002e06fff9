//! Method 3, the activation fit: `muscle.maxForce` F_max and the activation time
//! constants τ_act, τ_deact (`docs/model.md` §3: F_CE = F_max·a, a first-order in the
//! excitation) from a recorded excitation and the unit's length (the joint drive's
//! ankle and knee angles, or x1 itself), against a target: the tendon force (e.g. from
//! inverse dynamics, −M/r) or the tendon's ankle moment −r·F_AT.
//!
//! Output error over one or more time windows (the stances), by Levenberg–Marquardt
//! ([`lm`]) on ln F_max, ln τ_act, ln τ_deact (any subset; the others fixed). The
//! simulation is the FMU's: [`Problem::simulate`] steps the model crate's
//! [`Stepper`] through the samples as `harness run` steps Achilles.fmu (inputs ramped
//! from each sample to the next, x1 from the geometry at the step's start, the outputs
//! after the step from the inputs moved along their ramps), so the two agree to
//! rounding.
//!
//! F_AT is not smooth in F_max where the tendon goes slack (x1 − x2 crosses 0, which a
//! larger F_max moves), so the misfit may have several minima: a coarse scan of F_max
//! ([`SCAN_POINTS`] runs from 0 to twice the start value) picks the start of LM, and
//! the result is checked to be a minimum (±1 % of each estimate costs more).
//! Intervals: Wald on the log scale from Cov = σ²(JᵀJ)⁻¹ and, with `profile`,
//! profile-likelihood; the [`identifiability`] verdict per parameter (a slow envelope
//! sampled at 1 kHz hides τ_act: it is flagged, not reported as a confident number).

use super::estimate::{finite, Displayed, ParameterEstimate};
use super::identifiability::{self, Identifiability};
use super::report::SolverReport;
use super::{linear, lm, stats, FitError, FitStatistics};
use achilles_model::joint::{self, Geometry};
use achilles_model::names;
use achilles_model::sampled::{self, Interval};
use achilles_model::{
    ActivationDynamics, ActivationForm, ActiveForce, Drive, MuscleTendon, Ramp, Stepper,
    StepperInputs,
};
use nalgebra::DVector;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Points of the coarse F_max scan (0 to twice the start value, both included: 41 runs).
pub const SCAN_POINTS: usize = 41;

/// The range a time constant is searched in, s: from 0.1 ms (a tenth of a 1 kHz
/// sample) to 2 s (longer than a stride). An estimate on either end is reported as
/// unidentifiable: the data push it out of any physiological range.
pub const TIME_CONSTANT_RANGE_S: (f64, f64) = (1e-4, 2.0);

/// A parameter the activation fit can estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Parameter {
    /// F_max, N.
    MaxForce,
    /// τ_act, s.
    ActivationTime,
    /// τ_deact, s.
    DeactivationTime,
}

impl Parameter {
    /// All three, in the order they are reported.
    pub const ALL: [Parameter; 3] = [
        Parameter::MaxForce,
        Parameter::ActivationTime,
        Parameter::DeactivationTime,
    ];

    /// The FMU parameter.
    pub fn variable(self) -> &'static str {
        match self {
            Parameter::MaxForce => names::MUSCLE_MAX_FORCE,
            Parameter::ActivationTime => names::MUSCLE_ACTIVATION_TIME,
            Parameter::DeactivationTime => names::MUSCLE_DEACTIVATION_TIME,
        }
    }

    /// `maxForce` or `muscle.maxForce` (and so on), as `--estimate` takes them.
    pub fn parse(text: &str) -> Option<Parameter> {
        let name = text.trim();
        Parameter::ALL
            .into_iter()
            .find(|p| p.variable() == name || p.variable().strip_prefix("muscle.") == Some(name))
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Parameter::MaxForce => "N",
            _ => "s",
        }
    }

    /// The unit shown, and the factor from SI to it.
    fn display(self) -> (&'static str, f64) {
        match self {
            Parameter::MaxForce => ("N", 1.0),
            _ => ("ms", 1e3),
        }
    }

    /// What the data must show for the parameter to be seen.
    fn hint(self) -> &'static str {
        match self {
            Parameter::MaxForce => {
                "F_max scales the force only where the excitation is non-zero and the tendon \
                 taut: fit a window where both hold, or fix muscle.maxForce"
            }
            Parameter::ActivationTime => {
                "τ_act shows only where the excitation rises faster than the activation can \
                 follow (rises within a few τ_act): a slow or constant envelope hides it; fix \
                 muscle.activationTime (OpenSim's 10 ms) or record bursts"
            }
            Parameter::DeactivationTime => {
                "τ_deact shows only where the excitation falls faster than the activation can \
                 follow: a slow or constant envelope hides it; fix muscle.deactivationTime \
                 (OpenSim's 40 ms) or record bursts"
            }
        }
    }
}

/// F_max and the time constants, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Activation {
    pub max_force: f64,
    pub activation_time: f64,
    pub deactivation_time: f64,
}

impl Activation {
    /// The value of `p`.
    pub fn get(&self, p: Parameter) -> f64 {
        match p {
            Parameter::MaxForce => self.max_force,
            Parameter::ActivationTime => self.activation_time,
            Parameter::DeactivationTime => self.deactivation_time,
        }
    }

    /// Sets `p` to `value`.
    pub fn set(&mut self, p: Parameter, value: f64) {
        match p {
            Parameter::MaxForce => self.max_force = value,
            Parameter::ActivationTime => self.activation_time = value,
            Parameter::DeactivationTime => self.deactivation_time = value,
        }
    }

    /// The activation dynamics of `form` with these time constants.
    fn dynamics(&self, form: ActivationForm) -> ActivationDynamics {
        ActivationDynamics {
            activation_time: self.activation_time,
            deactivation_time: self.deactivation_time,
            form,
        }
    }
}

/// Where the unit's length x1 comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Kinematics {
    /// The FMU's joint drive: x1 from `ankle.angle` and `knee.angle` (rad) through the
    /// geometry.
    Joint {
        geometry: Geometry,
        ankle: Vec<f64>,
        knee: Vec<f64>,
    },
    /// The length drive: `mtu.lengthChange` x1, m.
    Length { x1: Vec<f64> },
}

/// The fitted output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// `tendon.force` F_AT, N.
    TendonForce,
    /// `tendon.ankleMoment` −r·F_AT, N·m (joint drive).
    AnkleMoment,
}

impl Target {
    /// The FMU output.
    pub fn variable(self) -> &'static str {
        match self {
            Target::TendonForce => names::TENDON_FORCE,
            Target::AnkleMoment => names::TENDON_ANKLE_MOMENT,
        }
    }

    /// The FMU output named `name`, if it is one the fit can target.
    pub fn parse(name: &str) -> Option<Target> {
        [Target::TendonForce, Target::AnkleMoment]
            .into_iter()
            .find(|t| t.variable() == name)
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Target::TendonForce => "N",
            Target::AnkleMoment => "N.m",
        }
    }
}

/// One activation fit: the samples, the fixed unit, what is estimated, the target.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The samples, s (strictly increasing).
    pub time: Vec<f64>,
    pub kinematics: Kinematics,
    /// `muscle.excitation` u at the samples (the model clamps it to [0, 1]).
    pub excitation: Vec<f64>,
    /// b, k2, k1, α and the rest lengths, fixed.
    pub unit: MuscleTendon,
    /// The fixed values of the parameters not estimated, and the start of the others.
    pub start: Activation,
    /// The activation dynamics' form (`muscle.activationDynamics`,
    /// `muscle.minimumActivation`), fixed.
    pub form: ActivationForm,
    /// The parameters estimated (at least one, no repeats).
    pub estimate: Vec<Parameter>,
    pub target: Target,
    /// The target's recorded values at the samples.
    pub reference: Vec<f64>,
    /// The windows [start, end], s, whose samples the misfit sums (the whole record
    /// when empty). The simulation always runs from the first sample.
    pub windows: Vec<(f64, f64)>,
}

impl Problem {
    /// The target as the FMU computes it, at every sample, for `p`: a run of the
    /// unit from rest (x2 = 0, a at the form's rest: 0, or a_min in the openSim form) with
    /// the inputs ramped from sample to sample.
    pub fn simulate(&self, p: &Activation) -> Result<Vec<f64>, FitError> {
        let dynamics = p.dynamics(self.form);
        dynamics
            .validate()
            .map_err(|e| FitError::Model(e.to_string()))?;
        if !(p.max_force >= 0.0 && p.max_force.is_finite()) {
            return Err(FitError::Model(format!(
                "muscle.maxForce = {} is invalid: it must be finite and >= 0 N",
                p.max_force
            )));
        }
        let mut stepper = Stepper::new(self.unit, Drive::Length);
        stepper.dynamics = dynamics;
        stepper.activation = dynamics.rest_activation();
        stepper.active_force = ActiveForce::Activation {
            max_force: p.max_force,
        };
        let mut out = Vec::with_capacity(self.time.len());
        let inputs = |i: Interval| StepperInputs {
            mtu_displacement: match &self.kinematics {
                Kinematics::Joint {
                    geometry,
                    ankle,
                    knee,
                } => geometry.displacement(i.ramp(ankle), i.ramp(knee)),
                Kinematics::Length { x1 } => i.ramp(x1),
            },
            excitation: i.ramp(&self.excitation),
            ..StepperInputs::default()
        };
        let record = |stepper: &Stepper, k: usize, i: Option<Interval>| {
            out.push(self.output(stepper, k, i.map(|i| self.end_of(i))));
        };
        sampled::run(&mut stepper, &self.time, inputs, record).map_err(|e| {
            FitError::Model(format!("at t = {} s, h = {} s: {}", e.time, e.h, e.error))
        })?;
        Ok(out)
    }

    /// The angles, or x1 and 0, at the end of interval `i`, moved along their ramps
    /// as the FMU moves its inputs.
    fn end_of(&self, i: Interval) -> (f64, f64) {
        match &self.kinematics {
            Kinematics::Joint { ankle, knee, .. } => (i.ramp(ankle).at(i.h), i.ramp(knee).at(i.h)),
            Kinematics::Length { x1 } => (i.ramp(x1).at(i.h), 0.0),
        }
    }

    /// The target after a step, from the inputs at the step's end (`end`: the angles,
    /// or x1 and 0, moved along their ramps as the FMU moves its inputs), or at sample
    /// `k` itself (`None`, before the first step).
    fn output(&self, stepper: &Stepper, k: usize, end: Option<(f64, f64)>) -> f64 {
        let (x1, angles) = match (&self.kinematics, end) {
            (
                Kinematics::Joint {
                    geometry,
                    ankle,
                    knee,
                },
                _,
            ) => {
                let (a, q) = end.unwrap_or((ankle[k], knee[k]));
                let x1 = geometry.displacement(Ramp::held(a), Ramp::held(q)).value;
                (x1, Some((geometry, a, q)))
            }
            (Kinematics::Length { .. }, Some((x1, _))) => (x1, None),
            (Kinematics::Length { x1 }, None) => (x1[k], None),
        };
        let force = stepper.unit.tendon.force(x1 - stepper.x2);
        match (self.target, angles) {
            (Target::AnkleMoment, Some((geometry, a, q))) => {
                joint::ankle_moment(geometry.moment_arm(a, q), force)
            }
            _ => force,
        }
    }

    /// The samples inside the windows; errors name an empty window or one outside
    /// the record.
    pub fn samples(&self) -> Result<Vec<usize>, FitError> {
        let (t0, t1) = (self.time[0], self.time[self.time.len() - 1]);
        if self.windows.is_empty() {
            return Ok((0..self.time.len()).collect());
        }
        let mut chosen = vec![false; self.time.len()];
        for &(start, end) in &self.windows {
            if start >= end || start.is_nan() || end.is_nan() || end < t0 || start > t1 {
                return Err(FitError::Config(format!(
                    "--window {start}:{end}: a window must have start < end and overlap the \
                     record's {t0}..{t1} s"
                )));
            }
            let mut any = false;
            for (i, &t) in self.time.iter().enumerate() {
                if t >= start - 1e-9 && t <= end + 1e-9 {
                    chosen[i] = true;
                    any = true;
                }
            }
            if !any {
                return Err(FitError::Config(format!(
                    "--window {start}:{end} holds no sample"
                )));
            }
        }
        Ok((0..chosen.len()).filter(|&i| chosen[i]).collect())
    }

    /// The parameters at θ (the logs of the estimated ones).
    pub fn decode(&self, theta: &DVector<f64>) -> Activation {
        let mut p = self.start;
        for (k, &q) in self.estimate.iter().enumerate() {
            p.set(q, theta[k].exp());
        }
        p
    }

    /// Simulated − recorded at `samples`, for θ.
    fn residuals(&self, theta: &DVector<f64>, samples: &[usize]) -> Result<DVector<f64>, String> {
        let y = self
            .simulate(&self.decode(theta))
            .map_err(|e| e.to_string())?;
        Ok(DVector::from_iterator(
            samples.len(),
            samples.iter().map(|&i| y[i] - self.reference[i]),
        ))
    }

    fn check(&self) -> Result<(), FitError> {
        let n = self.time.len();
        if n < 2 {
            return Err(FitError::Config(
                "the activation fit needs at least two samples".into(),
            ));
        }
        let lengths: Vec<(&str, usize)> = match &self.kinematics {
            Kinematics::Joint { ankle, knee, .. } => {
                vec![
                    (names::ANKLE_ANGLE, ankle.len()),
                    (names::KNEE_ANGLE, knee.len()),
                ]
            }
            Kinematics::Length { x1 } => vec![(names::MTU_LENGTH_CHANGE, x1.len())],
        };
        for (name, len) in lengths.into_iter().chain([
            (names::MUSCLE_EXCITATION, self.excitation.len()),
            (self.target.variable(), self.reference.len()),
        ]) {
            if len != n {
                return Err(FitError::Config(format!(
                    "{name} has {len} samples, the time base {n}"
                )));
            }
        }
        if self.estimate.is_empty() {
            return Err(FitError::Config(
                "--estimate names no parameter: give maxForce, activationTime and/or \
                 deactivationTime"
                    .into(),
            ));
        }
        for (k, q) in self.estimate.iter().enumerate() {
            if self.estimate[..k].contains(q) {
                return Err(FitError::Config(format!(
                    "--estimate names {} twice",
                    q.variable()
                )));
            }
            let v = self.start.get(*q);
            if !(v > 0.0 && v.is_finite()) {
                return Err(FitError::Config(format!(
                    "{} = {v} cannot start the fit: it must be > 0 (it is fitted as its log)",
                    q.variable()
                )));
            }
        }
        if self.target == Target::AnkleMoment
            && matches!(self.kinematics, Kinematics::Length { .. })
        {
            return Err(FitError::Config(
                "tendon.ankleMoment is fitted with the joint drive (its moment arm comes from \
                 the joint angles); with the length drive fit tendon.force"
                    .into(),
            ));
        }
        Ok(())
    }
}

/// Settings of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Levenberg–Marquardt iteration limit.
    pub max_iterations: usize,
    /// Also compute profile-likelihood intervals.
    pub profile: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 200,
            profile: false,
        }
    }
}

/// The coarse scan of F_max that starts LM.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scan {
    /// The F_max scanned, N.
    pub max_force_n: Vec<f64>,
    /// The misfit (sum of squares over the windows) at each.
    pub rss: Vec<f64>,
    /// The F_max LM started from, N.
    pub best_n: f64,
}

/// The check that the estimate is a minimum: the misfit 1 % below and above each
/// estimate, the others held.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MinimumCheck {
    /// Each estimated parameter: [RSS at 0.99·θ, RSS at θ, RSS at 1.01·θ].
    pub rss: BTreeMap<String, [f64; 3]>,
    /// Every neighbour costs at least as much as the estimate.
    pub minimum: bool,
}

/// The activation fit's report (in `harness fit`'s JSON as `activation_fit`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActivationFit {
    /// The fitted output.
    pub target: String,
    /// The windows [start, end], s (the whole record when empty).
    pub windows: Vec<[f64; 2]>,
    /// Samples in the misfit.
    pub samples: usize,
    /// The estimates by FMU variable, SI.
    pub parameters: BTreeMap<String, ParameterEstimate>,
    /// The parameters held, by FMU variable, SI.
    pub fixed: BTreeMap<String, f64>,
    pub statistics: FitStatistics,
    /// Pearson's r of the fitted and recorded target over the windows.
    pub r: f64,
    /// Root-mean-square residual over the windows, in the target's unit.
    pub rms: f64,
    pub identifiability: Identifiability,
    /// The F_max scan (when F_max is estimated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scan: Option<Scan>,
    pub minimum: MinimumCheck,
    pub solver: SolverReport,
    pub warnings: Vec<String>,
    /// The fitted values (SI).
    #[serde(skip)]
    pub best: Activation,
    /// The simulated target at every sample, with `best`.
    #[serde(skip)]
    pub fitted: Vec<f64>,
}

/// Fits `problem` (see the module documentation).
pub fn fit(problem: &Problem, options: &Options) -> Result<ActivationFit, FitError> {
    let samples = problem.fit_samples(options)?;
    let p = problem.estimate.len();
    let mut warnings = Vec::new();
    let (start, scan) = problem.scan_max_force(&samples, &mut warnings)?;
    let (theta0, lm_options) = problem.lm_start(&start, options);
    let outcome = minimise(problem, &samples, theta0, &lm_options)?;
    if !outcome.converged {
        warnings.push(format!(
            "the activation fit did not converge: {} after {} iterations",
            outcome.message, outcome.iterations
        ));
    }
    let best = problem.decode(&outcome.theta);
    let minimum = problem.check_minimum(&samples, &best, &outcome, &lm_options, &mut warnings)?;
    // Intervals: Wald on the log scale, and the profile when asked for.
    let n = samples.len();
    let dof = n.saturating_sub(p).max(1);
    let sigma2 = outcome.rss / dof as f64;
    let se = linear::standard_errors(&outcome.jacobian, sigma2);
    let t = stats::t_quantile(0.975, dof as f64);
    let mut estimates = Vec::with_capacity(p);
    for (k, &q) in problem.estimate.iter().enumerate() {
        let mut e = wald_estimate(q, outcome.theta[k], se[k], t, &lm_options, k);
        if options.profile {
            let (lo, hi) = profile_interval(problem, &samples, &outcome, k, se[k], t, dof, options);
            e.profile_ci95 = Some([finite(lo.exp()), finite(hi.exp())]);
        }
        estimates.push((q, e));
    }
    let identifiability = problem.judge(&outcome, &lm_options, &mut estimates);
    warnings.extend(identifiability.warnings.iter().cloned());
    let fitted = problem.simulate(&best)?;
    let residuals: Vec<f64> = outcome.residuals.iter().copied().collect();
    let recorded: Vec<f64> = samples.iter().map(|&i| problem.reference[i]).collect();
    let simulated: Vec<f64> = samples.iter().map(|&i| fitted[i]).collect();
    let statistics = FitStatistics::new(&recorded, &residuals, p, problem.target.unit());
    warn_unless_white(&statistics, &mut warnings);
    Ok(ActivationFit {
        target: problem.target.variable().to_owned(),
        windows: problem.windows.iter().map(|&(a, b)| [a, b]).collect(),
        samples: n,
        parameters: estimates
            .into_iter()
            .map(|(q, e)| (q.variable().to_owned(), e))
            .collect(),
        fixed: problem.fixed(),
        r: crate::compare::pearson(&simulated, &recorded),
        rms: statistics.rmse,
        statistics,
        identifiability,
        scan,
        minimum,
        solver: problem.solver_report(outcome, &start),
        warnings,
        best,
        fitted,
    })
}

impl Problem {
    /// The samples the misfit sums, after the checks of the problem and `options`.
    fn fit_samples(&self, options: &Options) -> Result<Vec<usize>, FitError> {
        self.check()?;
        if options.max_iterations == 0 {
            return Err(FitError::Config("max_iterations must be at least 1".into()));
        }
        let samples = self.samples()?;
        let p = self.estimate.len();
        if samples.len() <= p {
            return Err(FitError::Config(format!(
                "{} samples in the windows cannot determine {p} parameters",
                samples.len()
            )));
        }
        Ok(samples)
    }

    /// The misfit of `a`: the sum of squares over `samples`.
    fn rss(&self, a: &Activation, samples: &[usize]) -> Result<f64, FitError> {
        let y = self.simulate(a)?;
        Ok(samples
            .iter()
            .map(|&i| (y[i] - self.reference[i]).powi(2))
            .sum())
    }

    /// The start of LM: the parameters, with F_max at the best point of a scan
    /// from 0 to twice its start value when it is estimated (0 excluded: ln F_max).
    fn scan_max_force(
        &self,
        samples: &[usize],
        warnings: &mut Vec<String>,
    ) -> Result<(Activation, Option<Scan>), FitError> {
        let mut start = self.start;
        if !self.estimate.contains(&Parameter::MaxForce) {
            return Ok((start, None));
        }
        let step = 2.0 * self.start.max_force / (SCAN_POINTS - 1) as f64;
        let grid: Vec<f64> = (0..SCAN_POINTS).map(|k| k as f64 * step).collect();
        let mut rss = Vec::with_capacity(grid.len());
        for &f in &grid {
            let mut a = self.start;
            a.max_force = f;
            rss.push(self.rss(&a, samples)?);
        }
        let best = (0..grid.len())
            .min_by(|&a, &b| rss[a].total_cmp(&rss[b]))
            .unwrap_or(0);
        let best_n = if best == 0 { 0.5 * step } else { grid[best] };
        if best + 1 == grid.len() {
            warnings.push(format!(
                "the F_max scan's best point is its last, {best_n:.0} N (twice the start value): \
                 the least-squares F_max may be larger; start from a larger muscle.maxForce"
            ));
        }
        start.max_force = best_n;
        let scan = Scan {
            max_force_n: grid,
            rss,
            best_n,
        };
        Ok((start, Some(scan)))
    }

    /// ln θ at `start` (the time constants brought into their range) and LM's
    /// settings: F_max within e^±12 of its start, the time constants within
    /// [`TIME_CONSTANT_RANGE_S`].
    fn lm_start(&self, start: &Activation, options: &Options) -> (DVector<f64>, lm::Options) {
        let p = self.estimate.len();
        let theta0 = DVector::from_iterator(
            p,
            self.estimate.iter().map(|&q| {
                let v = start.get(q);
                match q {
                    Parameter::MaxForce => v.ln(),
                    _ => v
                        .clamp(TIME_CONSTANT_RANGE_S.0, TIME_CONSTANT_RANGE_S.1)
                        .ln(),
                }
            }),
        );
        let (lower, upper): (Vec<f64>, Vec<f64>) = self
            .estimate
            .iter()
            .zip(theta0.iter())
            .map(|(q, t)| match q {
                Parameter::MaxForce => (t - 12.0, t + 12.0),
                _ => (TIME_CONSTANT_RANGE_S.0.ln(), TIME_CONSTANT_RANGE_S.1.ln()),
            })
            .unzip();
        let lm_options = lm::Options {
            max_iterations: options.max_iterations,
            fd_steps: vec![1e-4; p],
            scales: vec![1.0; p],
            lower,
            upper,
        };
        (theta0, lm_options)
    }

    /// A minimum: 1 % either side of each estimate costs more (except beyond
    /// the end of its search range the estimate sits on).
    fn check_minimum(
        &self,
        samples: &[usize],
        best: &Activation,
        outcome: &lm::Outcome,
        lm_options: &lm::Options,
        warnings: &mut Vec<String>,
    ) -> Result<MinimumCheck, FitError> {
        let mut minimum = MinimumCheck {
            rss: BTreeMap::new(),
            minimum: true,
        };
        for (k, &q) in self.estimate.iter().enumerate() {
            let at = |factor: f64| {
                let mut a = *best;
                a.set(q, best.get(q) * factor);
                self.rss(&a, samples)
            };
            let theta = outcome.theta[k];
            let (low_bound, high_bound) = (
                at_bound(theta, lm_options.lower[k], f64::INFINITY),
                at_bound(theta, f64::NEG_INFINITY, lm_options.upper[k]),
            );
            let costs = [at(0.99)?, outcome.rss, at(1.01)?];
            // (a flat direction is no failure of the minimiser: identifiability reports it;
            // nor is a lower cost beyond the search range's end the estimate sits on)
            let tolerance = 1e-12 * outcome.rss;
            if (!low_bound && costs[0] < costs[1] - tolerance)
                || (!high_bound && costs[2] < costs[1] - tolerance)
            {
                minimum.minimum = false;
                warnings.push(format!(
                    "{} = {:.6e} is not a minimum of the misfit: RSS {:.6e} at −1 %, {:.6e} at \
                     the estimate, {:.6e} at +1 %",
                    q.variable(),
                    best.get(q),
                    costs[0],
                    costs[1],
                    costs[2]
                ));
            }
            minimum.rss.insert(q.variable().to_owned(), costs);
        }
        Ok(minimum)
    }

    /// The identifiability of the estimates from the Jacobian, with its
    /// verdicts (and an estimate at an end of its search range) applied to them.
    fn judge(
        &self,
        outcome: &lm::Outcome,
        lm_options: &lm::Options,
        estimates: &mut [(Parameter, ParameterEstimate)],
    ) -> Identifiability {
        let names: Vec<String> = self
            .estimate
            .iter()
            .map(|q| q.variable().to_owned())
            .collect();
        let widths: Vec<Option<f64>> = estimates
            .iter()
            .map(|(_, e)| e.relative_ci_half_width)
            .collect();
        let sensitivity = -outcome.jacobian.clone();
        let (mut identifiability, verdicts) =
            identifiability::analyse(&names, &sensitivity, &widths, |name| {
                Parameter::parse(name).map(|q| q.hint().to_owned())
            });
        for (k, ((q, e), v)) in estimates.iter_mut().zip(&verdicts).enumerate() {
            let mut reasons = v.reasons.clone();
            if e.at_bound {
                let (low, high) = match q {
                    Parameter::MaxForce => (lm_options.lower[k].exp(), lm_options.upper[k].exp()),
                    _ => TIME_CONSTANT_RANGE_S,
                };
                reasons.push(format!(
                    "it ran to an end of its search range {low:e}..{high:e} {}",
                    q.unit()
                ));
                if v.identifiable {
                    identifiability.unidentifiable.push(q.variable().to_owned());
                    identifiability.warnings.push(format!(
                        "{} is practically unidentifiable from these windows: {}. {}",
                        q.variable(),
                        reasons.join("; "),
                        q.hint()
                    ));
                }
            }
            e.identifiable = reasons.is_empty();
            e.warning = (!e.identifiable).then(|| {
                format!(
                    "{} is practically unidentifiable from these windows: {}",
                    q.variable(),
                    reasons.join("; ")
                )
            });
        }
        identifiability
    }

    /// The parameters held, by FMU variable.
    fn fixed(&self) -> BTreeMap<String, f64> {
        Parameter::ALL
            .into_iter()
            .filter(|q| !self.estimate.contains(q))
            .map(|q| (q.variable().to_owned(), self.start.get(q)))
            .collect()
    }

    /// What LM did, and where it started from.
    fn solver_report(&self, outcome: lm::Outcome, start: &Activation) -> SolverReport {
        SolverReport {
            iterations: outcome.iterations,
            evaluations: outcome.evaluations,
            converged: outcome.converged,
            message: outcome.message,
            start: match self.estimate.contains(&Parameter::MaxForce) {
                true => format!(
                    "F_max {:.1} N from the scan, the time constants from the parameters",
                    start.max_force
                ),
                false => "the parameters' values".to_owned(),
            },
        }
    }
}

/// The estimate of `q` from ln θ = `theta` with standard error `se` (of ln θ):
/// the Wald interval on the log scale, `t` = t(0.975, n − p); `k` is its index
/// in LM's bounds.
fn wald_estimate(
    q: Parameter,
    theta: f64,
    se: f64,
    t: f64,
    lm_options: &lm::Options,
    k: usize,
) -> ParameterEstimate {
    let value = theta.exp();
    let half = t * se;
    let ci = ((theta - half).exp(), (theta + half).exp());
    let (unit, factor) = q.display();
    ParameterEstimate {
        value,
        unit: q.unit().to_owned(),
        ci95: [finite(ci.0), finite(ci.1)],
        interval: "wald on the log scale: exp(ln θ ± t(0.975, n − p)·se), Cov = σ²(JᵀJ)⁻¹"
            .to_owned(),
        standard_error: finite(value * se),
        relative_ci_half_width: finite(half.sinh()),
        profile_ci95: None,
        display: Displayed {
            unit: unit.to_owned(),
            value: value * factor,
            ci95: [finite(ci.0 * factor), finite(ci.1 * factor)],
        },
        at_bound: at_bound(theta, lm_options.lower[k], lm_options.upper[k]),
        identifiable: true,
        warning: None,
    }
}

/// Warns when the residuals are not white (Ljung–Box).
fn warn_unless_white(statistics: &FitStatistics, warnings: &mut Vec<String>) {
    if !statistics.whiteness.white {
        warnings.push(format!(
            "the residuals are not white (Ljung–Box p = {:.2e}, lag-1 r = {:.2}): the model \
             misses structure in the data, and the covariance intervals are too narrow (the \
             profile ones too: both assume independent errors)",
            statistics.whiteness.p_value, statistics.whiteness.lag1_autocorrelation
        ));
    }
}

/// Whether ln θ sits within 0.01 of an end of its search range.
fn at_bound(theta: f64, lower: f64, upper: f64) -> bool {
    theta - 0.01 < lower || theta + 0.01 > upper
}

/// LM from `theta0`; a parameter that runs to an end of its range is held there and
/// the others are fitted again (projected steps stall against a bound), at most once
/// per parameter. The outcome's Jacobian and residuals are the full ones at the end.
fn minimise(
    problem: &Problem,
    samples: &[usize],
    theta0: DVector<f64>,
    options: &lm::Options,
) -> Result<lm::Outcome, FitError> {
    let p = theta0.len();
    let mut theta = theta0;
    let mut free: Vec<usize> = (0..p).collect();
    let (mut iterations, mut evaluations) = (0, 0);
    let (mut converged, mut message);
    loop {
        let embed = |sub: &DVector<f64>| {
            let mut full = theta.clone();
            for (k, &j) in free.iter().enumerate() {
                full[j] = sub[k];
            }
            full
        };
        let pick = |v: &[f64]| free.iter().map(|&j| v[j]).collect::<Vec<f64>>();
        let sub_options = lm::Options {
            max_iterations: options.max_iterations,
            fd_steps: pick(&options.fd_steps),
            scales: pick(&options.scales),
            lower: pick(&options.lower),
            upper: pick(&options.upper),
        };
        let start = DVector::from_iterator(free.len(), free.iter().map(|&j| theta[j]));
        let outcome = lm::minimise(
            |sub| problem.residuals(&embed(sub), samples),
            start,
            &sub_options,
        )
        .map_err(FitError::Model)?;
        theta = embed(&outcome.theta);
        iterations += outcome.iterations;
        evaluations += outcome.evaluations;
        converged = outcome.converged;
        message = outcome.message;
        let pinned: Vec<usize> = free
            .iter()
            .copied()
            .filter(|&j| at_bound(theta[j], options.lower[j], options.upper[j]))
            .collect();
        if pinned.is_empty() || pinned.len() == free.len() {
            break;
        }
        free.retain(|j| !pinned.contains(j));
    }
    if free.len() < p {
        message = format!("{message} (the parameters at an end of their range held there)");
    }
    let mut f = |t: &DVector<f64>| problem.residuals(t, samples);
    let residuals = f(&theta).map_err(FitError::Model)?;
    let jacobian =
        lm::jacobian(&mut f, &theta, options, &mut evaluations).map_err(FitError::Model)?;
    Ok(lm::Outcome {
        rss: residuals.norm_squared(),
        theta,
        residuals,
        jacobian,
        iterations,
        evaluations: evaluations + 1,
        converged,
        message,
    })
}

/// The profile-likelihood 95 % interval of ln θ_j: where the misfit, minimised over
/// the other estimates, reaches RSS_min·(1 + t²/(n − p)); NaN for a side that does not
/// reach it within a factor e^12.
#[allow(clippy::too_many_arguments)]
fn profile_interval(
    problem: &Problem,
    samples: &[usize],
    best: &lm::Outcome,
    j: usize,
    se: f64,
    t: f64,
    dof: usize,
    options: &Options,
) -> (f64, f64) {
    let threshold = best.rss * (1.0 + t * t / dof as f64);
    let p = best.theta.len();
    let others: Vec<usize> = (0..p).filter(|&k| k != j).collect();
    let embed = |c: f64, rest: &DVector<f64>| {
        let mut full = best.theta.clone();
        full[j] = c;
        for (k, &o) in others.iter().enumerate() {
            full[o] = rest[k];
        }
        full
    };
    let rest0 = DVector::from_iterator(others.len(), others.iter().map(|&k| best.theta[k]));
    let sub_options = lm::Options {
        max_iterations: options.max_iterations,
        fd_steps: vec![1e-4; others.len()],
        scales: vec![1.0; others.len()],
        lower: rest0.iter().map(|v| v - 12.0).collect(),
        upper: rest0.iter().map(|v| v + 12.0).collect(),
    };
    let profile_at = |c: f64, warm: &DVector<f64>| -> Option<(f64, DVector<f64>)> {
        if others.is_empty() {
            let r = problem.residuals(&embed(c, warm), samples).ok()?;
            return Some((r.norm_squared(), warm.clone()));
        }
        let o = lm::minimise(
            |rest| problem.residuals(&embed(c, rest), samples),
            warm.clone(),
            &sub_options,
        )
        .ok()?;
        Some((o.rss, o.theta))
    };
    let step0 = first_profile_step(se, t);
    let side = |direction: f64| -> f64 {
        let mut inner = (best.theta[j], rest0.clone());
        let mut step = 0.5 * step0;
        while step <= 12.0 {
            let c = best.theta[j] + direction * step;
            let Some((rss, rest)) = profile_at(c, &inner.1) else {
                return f64::NAN;
            };
            if rss > threshold {
                return lm::bisect_profile(&profile_at, &inner, c, threshold, 1e-5 * step0);
            }
            inner = (c, rest);
            step *= 1.6;
        }
        f64::NAN
    };
    (side(-1.0), side(1.0))
}

/// The scale of the profile's first steps in ln θ: the Wald half-width
/// t·se (at most 2), or 0.5 without a usable se.
fn first_profile_step(se: f64, t: f64) -> f64 {
    if se.is_finite() && se > 0.0 {
        (t * se).min(2.0)
    } else {
        0.5
    }
}

impl ActivationFit {
    /// The report in words: each estimate with its interval and verdict, the misfit,
    /// the minimum check, the warnings.
    pub fn summary_text(&self) -> String {
        let mut s = String::new();
        let windows = if self.windows.is_empty() {
            "the whole record".to_owned()
        } else {
            self.windows
                .iter()
                .map(|w| format!("{}–{} s", w[0], w[1]))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            s,
            "activation fit (output error on {}, {} samples in {windows}):",
            self.target, self.samples
        );
        for (name, e) in &self.parameters {
            let interval = |ci: &[Option<f64>; 2]| match ci {
                [Some(a), Some(b)] => format!("[{}, {}]", significant(*a), significant(*b)),
                _ => "unbounded".to_owned(),
            };
            let _ = write!(
                s,
                "  {name} = {} {} (95 % {})",
                significant(e.display.value),
                e.display.unit,
                interval(&e.display.ci95)
            );
            if let Some(p) = &e.profile_ci95 {
                let factor = e.display.value / e.value;
                let shown = [p[0].map(|v| v * factor), p[1].map(|v| v * factor)];
                let _ = write!(s, ", profile {}", interval(&shown));
            }
            let _ = writeln!(
                s,
                ": {}",
                if e.identifiable {
                    "identifiable"
                } else {
                    "UNIDENTIFIABLE from these data (do not trust the value)"
                }
            );
        }
        for (name, v) in &self.fixed {
            let _ = writeln!(s, "  {name} = {v} (fixed)");
        }
        let unit = &self.statistics.unit;
        let _ = writeln!(
            s,
            "  RMS {:.4} {unit}, r {:.4}, R² {:.4}; {}; minimum check: {}",
            self.rms,
            self.r,
            self.statistics.r_squared,
            self.solver.message,
            if self.minimum.minimum {
                "±1 % of each estimate costs more"
            } else {
                "FAILED"
            }
        );
        for w in &self.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
        s
    }
}

/// `v` to five significant digits, in e-notation beyond 1e6 or below 1e-3.
fn significant(v: f64) -> String {
    let magnitude = v.abs();
    if v != 0.0 && !(1e-3..1e6).contains(&magnitude) {
        return format!("{v:.4e}");
    }
    let digits = if v == 0.0 {
        4
    } else {
        (4 - magnitude.log10().floor() as i32).max(0) as usize
    };
    format!("{v:.digits$}")
}
