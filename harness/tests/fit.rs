//! `harness::fit`: parameter estimation of the muscle–tendon unit from data the
//! FMU itself produced through its C ABI (the importer), at 100 Hz.

use achilles_model::{presets, Preset, TendonExponent};
use harness::fit::{
    fit, read_start_values, write_outputs, AlphaChoice, ExcitationSpec, FitConfig, FitReport,
    Method, OutputPaths, StartValue, Trial,
};
use harness::importer::{Fmu, Instance};
use harness::plot::Plots;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

// ---------------------------------------------------------------- the FMU

/// The library under test laid out as an unzipped FMU (`test_support`).
fn fmu_dir() -> &'static std::path::Path {
    test_support::shared_achilles_fmu(achilles::GUID, achilles::MODEL_DESCRIPTION_XML)
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::open(fmu_dir()).expect("open the Achilles FMU"))
}

fn vr(name: &str) -> u32 {
    fmu()
        .value_reference(name)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// The parameter set the data are generated with.
#[derive(Debug, Clone, Copy)]
enum Truth {
    /// A thesis preset, selected through the FMU's `preset` parameter.
    Preset(&'static Preset),
    /// preset = custom with these SI values.
    Custom {
        b: f64,
        k2: f64,
        k1: f64,
        alpha: i32,
    },
}

impl Truth {
    fn preset(name: &str) -> Truth {
        Truth::Preset(presets::by_name(name).unwrap_or_else(|| panic!("no preset {name}")))
    }

    /// (b, k2, k1) in SI.
    fn values(&self) -> [f64; 3] {
        match *self {
            Truth::Preset(p) => [p.b, p.k2, p.k1],
            Truth::Custom { b, k2, k1, .. } => [b, k2, k1],
        }
    }

    fn alpha(&self) -> i32 {
        match *self {
            Truth::Preset(_) => 1,
            Truth::Custom { alpha, .. } => alpha,
        }
    }

    fn label(&self) -> String {
        match *self {
            Truth::Preset(p) => p.name.to_owned(),
            Truth::Custom { alpha, .. } => format!("custom alpha {alpha}"),
        }
    }
}

/// Sets the parameters of `truth` (and `drive`) in initialization mode.
fn apply(instance: &mut Instance, truth: Truth, drive: i32) {
    instance
        .set_integer(&[vr("drive")], &[drive])
        .expect("drive");
    match truth {
        Truth::Preset(p) => {
            let item = achilles_model::PRESETS
                .iter()
                .position(|q| q.name == p.name)
                .expect("preset") as i32
                + 2;
            instance
                .set_integer(&[vr("preset")], &[item])
                .expect("preset");
        }
        Truth::Custom { b, k2, k1, alpha } => {
            instance.set_integer(&[vr("preset")], &[1]).expect("preset");
            instance
                .set_real(
                    &[vr("muscle.b"), vr("muscle.k2"), vr("tendon.k1")],
                    &[b, k2, k1],
                )
                .expect("b, k2, k1");
            instance
                .set_integer(&[vr("tendon.alpha")], &[alpha])
                .expect("alpha");
        }
    }
}

/// What the FMU reports at every sample.
struct Generated {
    x1: Vec<f64>,
    x2: Vec<f64>,
    force: Vec<f64>,
}

/// Steps the FMU through its C ABI with inputs `driving` (into `driving_input`) and
/// `active` (F_CE), ramped between the samples with fmi2SetRealInputDerivatives.
fn run_fmu(
    setup: impl FnOnce(&mut Instance),
    time: &[f64],
    driving_input: &str,
    driving: &[f64],
    active: &[f64],
) -> Generated {
    let mut i = fmu().instantiate("fit-test", false).expect("instantiate");
    i.setup_experiment(None, time[0], None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    setup(&mut i);
    let inputs = [vr(driving_input), vr("muscle.activeForce")];
    i.set_real(&inputs, &[driving[0], active[0]])
        .expect("inputs");
    i.exit_initialization_mode().expect("exit init");
    let outputs = [
        vr("mtu.displacement"),
        vr("muscle.elongation"),
        vr("tendon.force"),
    ];
    let mut g = Generated {
        x1: Vec::new(),
        x2: Vec::new(),
        force: Vec::new(),
    };
    let mut values = [0.0; 3];
    for k in 0..time.len() {
        i.get_real(&outputs, &mut values).expect("outputs");
        g.x1.push(values[0]);
        g.x2.push(values[1]);
        g.force.push(values[2]);
        if k + 1 < time.len() {
            let h = time[k + 1] - time[k];
            i.set_real(&inputs, &[driving[k], active[k]])
                .expect("inputs");
            i.set_real_input_derivatives(
                &inputs,
                &[1, 1],
                &[
                    (driving[k + 1] - driving[k]) / h,
                    (active[k + 1] - active[k]) / h,
                ],
            )
            .expect("derivatives");
            i.do_step(time[k], h)
                .unwrap_or_else(|e| panic!("step at {}: {e}", time[k]));
        }
    }
    g
}

// ---------------------------------------------------------------- the trials

const RATE_HZ: f64 = 100.0;

fn times(duration: f64) -> Vec<f64> {
    let n = (duration * RATE_HZ).round() as usize + 1;
    (0..n).map(|k| k as f64 / RATE_HZ).collect()
}

/// A varying tendon force (N, always ≥ 50 N): a multisine of 0.7–6.1 Hz, spanning
/// the muscles' corner frequencies k2/(2π·b) ≈ 1.4–4 Hz, so that the damping shows.
fn varying_tendon_force(t: &[f64]) -> Vec<f64> {
    const FREQUENCIES_HZ: [f64; 5] = [0.7, 1.6, 2.9, 4.3, 6.1];
    t.iter()
        .map(|&t| {
            700.0
                + FREQUENCIES_HZ
                    .iter()
                    .enumerate()
                    .map(|(k, f)| 130.0 * (std::f64::consts::TAU * f * t + k as f64).sin())
                    .sum::<f64>()
        })
        .collect()
}

/// The thesis' two excitations in F_CE (N).
#[derive(Debug, Clone, Copy)]
enum Movement {
    /// Dorsiflexion: a step of 300 N between the samples at 0.99 s and 1.00 s.
    Dorsiflexion,
    /// Plantar flexion: a 0.15 s half-sine pulse of 400 N starting at 1.5 s.
    PlantarFlexion,
}

const STEP_ONSET: f64 = 0.99;
const STEP_HEIGHT: f64 = 300.0;
const PULSE_ONSET: f64 = 1.5;
const PULSE_PEAK: f64 = 400.0;
const PULSE_DURATION: f64 = 0.15;

fn active_force(t: &[f64], movement: Movement) -> Vec<f64> {
    t.iter()
        .map(|&t| match movement {
            Movement::Dorsiflexion => {
                if t >= STEP_ONSET + 0.5 / RATE_HZ {
                    STEP_HEIGHT
                } else {
                    0.0
                }
            }
            Movement::PlantarFlexion => {
                let s = t - PULSE_ONSET;
                if s > 0.0 && s < PULSE_DURATION {
                    PULSE_PEAK * (std::f64::consts::PI * s / PULSE_DURATION).sin()
                } else {
                    0.0
                }
            }
        })
        .collect()
}

/// A force-driven trial generated through the FMU.
struct Synthetic {
    truth: Truth,
    time: Vec<f64>,
    f_at: Vec<f64>,
    f_ce: Vec<f64>,
    out: Generated,
}

fn force_driven(truth: Truth, movement: Movement, duration: f64) -> Synthetic {
    let time = times(duration);
    let f_at = varying_tendon_force(&time);
    let f_ce = active_force(&time, movement);
    let out = run_fmu(
        |i| apply(i, truth, 1),
        &time,
        "tendon.forceIn",
        &f_at,
        &f_ce,
    );
    Synthetic {
        truth,
        time,
        f_at,
        f_ce,
        out,
    }
}

/// A small deterministic Gaussian generator (SplitMix64 + Box–Muller).
struct Gaussian(u64);

impl Gaussian {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn sample(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

fn range(v: &[f64]) -> f64 {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(*x), h.max(*x))
        });
    hi - lo
}

/// v + Gaussian noise of σ = `fraction` of v's range.
fn noisy(v: &[f64], fraction: f64, rng: &mut Gaussian) -> Vec<f64> {
    let sigma = fraction * range(v);
    v.iter().map(|x| x + sigma * rng.sample()).collect()
}

fn column(name: &str, v: &[f64]) -> (String, Vec<f64>) {
    (name.to_owned(), v.to_vec())
}

/// The trial as a fit would see it: F_AT and F_CE, x1 and x2 (noisy with `noise` of
/// their range, seed `seed`; `noise` = 0: exact).
fn trial_of(s: &Synthetic, noise: f64, seed: u64, with_x2: bool) -> Trial {
    let mut rng = Gaussian(seed.wrapping_mul(7919).wrapping_add(17));
    let x1 = if noise > 0.0 {
        noisy(&s.out.x1, noise, &mut rng)
    } else {
        s.out.x1.clone()
    };
    let mut columns = vec![
        column("tendon.force", &s.f_at),
        column("muscle.activeForce", &s.f_ce),
        column("mtu.displacement", &x1),
    ];
    if with_x2 {
        let x2 = if noise > 0.0 {
            noisy(&s.out.x2, noise, &mut rng)
        } else {
            s.out.x2.clone()
        };
        columns.push(column("muscle.elongation", &x2));
    }
    Trial::new(
        format!("{} seed {seed}", s.truth.label()),
        s.time.clone(),
        columns,
    )
    .expect("a valid trial")
}

const NAMES: [&str; 3] = ["muscle.b", "muscle.k2", "tendon.k1"];

/// The output-error estimates (b, k2, k1) and 95 % intervals.
fn output_estimates(report: &FitReport) -> Vec<(f64, Option<f64>, Option<f64>)> {
    let o = report.output_error.as_ref().expect("output-error fit");
    NAMES
        .iter()
        .map(|n| {
            let e = &o.parameters[*n];
            (e.value, e.ci95[0], e.ci95[1])
        })
        .collect()
}

fn equation_estimates(report: &FitReport) -> Vec<f64> {
    let e = report.equation_error.as_ref().expect("equation-error fit");
    NAMES.iter().map(|n| e.parameters[*n].value).collect()
}

fn relative_errors(estimates: &[f64], truth: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| (estimates[k] - truth[k]).abs() / truth[k])
}

/// The three parameter sets whose every estimate must land within 5 %: a
/// dorsiflexion step and two plantar-flexion impulses.
fn recovery_cases() -> Vec<(Truth, Movement)> {
    vec![
        (
            Truth::preset("V2_left_dorsiflexion"),
            Movement::Dorsiflexion,
        ),
        (
            Truth::preset("V2_right_plantarflexion"),
            Movement::PlantarFlexion,
        ),
        (
            Truth::preset("V5_left_plantarflexion"),
            Movement::PlantarFlexion,
        ),
    ]
}

/// V1 right dorsiflexion has the stiffest muscle relative to its tendon (k2 = 5.6·k1), so
/// its x2 is only ~15 % of x1 and b is the least determined (±6 % at 1 % noise): it is
/// checked for interval coverage, not for the 5 % bound.
fn coverage_only_case() -> (Truth, Movement) {
    (
        Truth::preset("V1_right_dorsiflexion"),
        Movement::Dorsiflexion,
    )
}

const SEEDS: u64 = 100;
const TRIAL_S: f64 = 4.0;

// ---------------------------------------------------------------- acceptance 1

/// Data from the FMU through the C ABI, 100 Hz, 4 s, force-driven, with 1 % noise on
/// x1 (and on x2, which only method 1 uses): every method-2 estimate within 5 %, and
/// the 95 % intervals cover the truth in 85–100 % of the seeds, per parameter.
#[test]
fn synthetic_recovery_and_interval_coverage() {
    let started = Instant::now();
    let mut cases = recovery_cases();
    cases.push(coverage_only_case());
    let mut pooled = [0usize; 3];
    let mut calibration = Vec::new();
    let mut pooled_n = 0usize;
    let mut worst = [0.0_f64; 3];
    let mut fits = 0;
    println!(
        "coverage of the 95 % intervals over {SEEDS} noise seeds (1 % of the range on x1 and x2):"
    );
    for (index, (truth, movement)) in cases.into_iter().enumerate() {
        let checks_bound = index < 3;
        let s = force_driven(truth, movement, TRIAL_S);
        let values = truth.values();
        let mut covered = [0usize; 3];
        let mut case_worst = [0.0_f64; 3];
        let mut logs = vec![Vec::new(); 3];
        let mut ses = [0.0; 3];
        for seed in 0..SEEDS {
            // Independent noise for every case.
            let trial = trial_of(&s, 0.01, 1000 * index as u64 + seed, true);
            let report = fit(&trial, &FitConfig::default())
                .unwrap_or_else(|e| panic!("{} seed {seed}: {e}", truth.label()));
            fits += 1;
            let estimates = output_estimates(&report);
            for k in 0..3 {
                let (value, lo, hi) = estimates[k];
                let error = (value - values[k]).abs() / values[k];
                case_worst[k] = case_worst[k].max(error);
                if checks_bound {
                    assert!(
                        error < 0.05,
                        "{} seed {seed}: {} = {value} is {:.2} % from the truth {}",
                        truth.label(),
                        NAMES[k],
                        100.0 * error,
                        values[k]
                    );
                }
                logs[k].push(value.ln());
                let o = report.output_error.as_ref().expect("output-error fit");
                ses[k] += o.parameters[NAMES[k]].standard_error.expect("finite") / value;
                let (lo, hi) = (lo.expect("bounded"), hi.expect("bounded"));
                if lo <= values[k] && values[k] <= hi {
                    covered[k] += 1;
                }
            }
            // Each parameter is identifiable from this trial.
            let o = report.output_error.as_ref().expect("output-error fit");
            assert!(
                o.identifiability.unidentifiable.is_empty(),
                "{:?}",
                o.identifiability
            );
        }
        println!(
            "  {:<26} {:?}: b {:>3}/{SEEDS}, k2 {:>3}/{SEEDS}, k1 {:>3}/{SEEDS}; worst relative error b {:.2} %, k2 {:.2} %, k1 {:.2} %{}",
            truth.label(),
            movement,
            covered[0],
            covered[1],
            covered[2],
            100.0 * case_worst[0],
            100.0 * case_worst[1],
            100.0 * case_worst[2],
            if checks_bound { "" } else { " (coverage only)" }
        );
        // Calibration: the spread of ln θ̂ over the seeds against the mean reported se.
        let spread: Vec<String> = (0..3)
            .map(|k| {
                let mean = logs[k].iter().sum::<f64>() / SEEDS as f64;
                let sd = (logs[k].iter().map(|v| (v - mean).powi(2)).sum::<f64>()
                    / (SEEDS - 1) as f64)
                    .sqrt();
                format!(
                    "{} sd {:.2e} / se {:.2e}",
                    NAMES[k],
                    sd,
                    ses[k] / SEEDS as f64
                )
            })
            .collect();
        calibration.push(format!(
            "  {:<26} ln θ̂: {}",
            truth.label(),
            spread.join(", ")
        ));
        for k in 0..3 {
            let coverage = covered[k] as f64 / SEEDS as f64;
            assert!(
                (0.85..=1.0).contains(&coverage),
                "{}: {} coverage {coverage}",
                truth.label(),
                NAMES[k]
            );
            pooled[k] += covered[k];
            if checks_bound {
                worst[k] = worst[k].max(case_worst[k]);
            }
        }
        pooled_n += SEEDS as usize;
    }
    println!(
        "  pooled: b {:.1} %, k2 {:.1} %, k1 {:.1} % of {pooled_n}; worst relative error of the 5 % cases: b {:.2} %, k2 {:.2} %, k1 {:.2} %",
        100.0 * pooled[0] as f64 / pooled_n as f64,
        100.0 * pooled[1] as f64 / pooled_n as f64,
        100.0 * pooled[2] as f64 / pooled_n as f64,
        100.0 * worst[0],
        100.0 * worst[1],
        100.0 * worst[2]
    );
    for line in calibration {
        println!("{line}");
    }
    println!(
        "  {fits} fits (methods 1 + 2) in {:.2} s",
        started.elapsed().as_secs_f64()
    );
}

// ---------------------------------------------------------------- acceptance 2

/// Noise-free data: method 2 recovers every parameter to 1e-6; method 1 is biased
/// only by the central differences of dx2/dt (Eqn 5.1).
#[test]
fn noise_free_recovery() {
    let mut cases = recovery_cases();
    cases.push(coverage_only_case());
    let mut worst_output = 0.0_f64;
    let mut worst_equation = [0.0_f64; 3];
    for (truth, movement) in cases {
        let s = force_driven(truth, movement, TRIAL_S);
        let report = fit(&trial_of(&s, 0.0, 0, true), &FitConfig::default()).expect("fit");
        let values = truth.values();
        let output: Vec<f64> = output_estimates(&report).iter().map(|e| e.0).collect();
        let out_err = relative_errors(&output, &values);
        let eq_err = relative_errors(&equation_estimates(&report), &values);
        println!(
            "  {:<26} output error: b {:.1e}, k2 {:.1e}, k1 {:.1e}; equation error: b {:.2e}, k2 {:.2e}, k1 {:.2e}",
            truth.label(),
            out_err[0],
            out_err[1],
            out_err[2],
            eq_err[0],
            eq_err[1],
            eq_err[2]
        );
        for k in 0..3 {
            worst_output = worst_output.max(out_err[k]);
            worst_equation[k] = worst_equation[k].max(eq_err[k]);
        }
    }
    println!(
        "worst: output error {worst_output:.1e}; equation error b {:.2e}, k2 {:.2e}, k1 {:.2e}",
        worst_equation[0], worst_equation[1], worst_equation[2]
    );
    assert!(worst_output < 1e-6, "output-error fit: {worst_output:e}");
    // Method 1: k1 comes from x1 − x2 and F_AT, both exact, so it is exact too. b and
    // k2 carry the central differences' error in dx2/dt: for a component of angular
    // frequency ω the three-point difference returns sin(ωh)/(ωh) of the slope, an
    // underestimate of (ωh)²/6, so b (the coefficient of dx2/dt) comes out too large
    // by at most that of the fastest component: 6.1 Hz at h = 10 ms gives ωh = 0.38,
    // (ωh)²/6 = 2.5 %. (Measured: ≤ 1.8 % for b and ≤ 1.2e-4 for k2, which is fixed
    // mostly by the slow components.)
    assert!(
        worst_equation[0] < 0.025,
        "equation-error b: {:e}",
        worst_equation[0]
    );
    assert!(
        worst_equation[1] < 1e-3,
        "equation-error k2: {:e}",
        worst_equation[1]
    );
    assert!(
        worst_equation[2] < 1e-9,
        "equation-error k1: {:e}",
        worst_equation[2]
    );
}

/// α = 2 and α = 3 data (custom parameters through the FMU): `--alpha auto` picks the
/// right α by AIC, reports all three, and recovers the parameters to 1e-6.
#[test]
fn alpha_auto_picks_the_generating_exponent() {
    for alpha in [1, 2, 3] {
        let truth = Truth::Custom {
            b: 5_000.0,
            k2: 60_000.0,
            k1: 50_000.0,
            alpha,
        };
        let s = force_driven(truth, Movement::PlantarFlexion, TRIAL_S);
        let config = FitConfig {
            alpha: AlphaChoice::Auto,
            ..FitConfig::default()
        };
        let report = fit(&trial_of(&s, 0.0, 0, true), &config).expect("fit");
        assert_eq!(report.alpha.chosen, truth.alpha(), "{:#?}", report.alpha);
        assert_eq!(report.alpha.candidates.len(), 3);
        let output: Vec<f64> = output_estimates(&report).iter().map(|e| e.0).collect();
        let err = relative_errors(&output, &truth.values());
        let deltas: Vec<String> = report
            .alpha
            .candidates
            .iter()
            .map(|c| format!("α={} ΔAIC {:.0}", c.alpha, c.delta_aic))
            .collect();
        println!(
            "  generated with α = {alpha}: chose {}, {}; worst relative error {:.1e}",
            report.alpha.chosen,
            deltas.join(", "),
            err.iter().fold(0.0_f64, |m, v| m.max(*v))
        );
        assert!(err.iter().all(|e| *e < 1e-6), "{err:?}");
    }
}

/// The length drive (x1 in, F_AT fitted; α = 1 exact, α = 2 adaptive Dormand–Prince).
#[test]
fn length_driven_recovery() {
    for alpha in [1, 2] {
        let truth = Truth::Custom {
            b: 8_000.0,
            k2: 70_000.0,
            k1: 45_000.0,
            alpha,
        };
        let time = times(TRIAL_S);
        // x1 (m): a stretch of 12 ± 7.5 mm with faster components, always taut.
        let x1: Vec<f64> = time
            .iter()
            .map(|&t| {
                use std::f64::consts::TAU;
                0.012
                    + 0.004 * (TAU * 0.8 * t).sin()
                    + 0.002 * (TAU * 2.1 * t + 1.0).sin()
                    + 0.0015 * (TAU * 4.4 * t + 2.0).sin()
            })
            .collect();
        let f_ce = active_force(&time, Movement::Dorsiflexion);
        let out = run_fmu(
            |i| apply(i, truth, 2),
            &time,
            "mtu.lengthChange",
            &x1,
            &f_ce,
        );
        let trial = Trial::new(
            "length-driven",
            time.clone(),
            vec![
                column("mtu.displacement", &x1),
                column("muscle.activeForce", &f_ce),
                column("tendon.force", &out.force),
                column("muscle.elongation", &out.x2),
            ],
        )
        .expect("trial");
        let config = FitConfig {
            drive: achilles_model::Drive::Length,
            alpha: AlphaChoice::Fixed(TendonExponent::from_int(alpha.into()).expect("alpha")),
            ..FitConfig::default()
        };
        let report = fit(&trial, &config).expect("fit");
        assert_eq!(report.measured, "tendon.force");
        let output: Vec<f64> = output_estimates(&report).iter().map(|e| e.0).collect();
        let err = relative_errors(&output, &truth.values());
        println!(
            "  length drive, α = {alpha}: worst relative error {:.1e}",
            err.iter().fold(0.0_f64, |m, v| m.max(*v))
        );
        assert!(err.iter().all(|e| *e < 1e-6), "α = {alpha}: {err:?}");
    }
}

/// No F_CE column: a named step (dorsiflexion) or impulse (plantar flexion) with onset
/// and magnitude fitted; and no x2 column (method 1 skipped, a grid of starts).
#[test]
fn named_excitations_and_missing_x2() {
    let cases = [
        (
            Truth::preset("V2_left_dorsiflexion"),
            Movement::Dorsiflexion,
            ExcitationSpec::Step {
                onset: None,
                magnitude: None,
            },
            (STEP_ONSET, STEP_HEIGHT),
        ),
        (
            Truth::preset("V5_left_plantarflexion"),
            Movement::PlantarFlexion,
            ExcitationSpec::Impulse {
                onset: None,
                magnitude: None,
                duration: PULSE_DURATION,
            },
            (PULSE_ONSET, PULSE_PEAK),
        ),
    ];
    for (truth, movement, excitation, (onset, magnitude)) in cases {
        let s = force_driven(truth, movement, TRIAL_S);
        let trial = Trial::new(
            "no F_CE",
            s.time.clone(),
            vec![
                column("tendon.force", &s.f_at),
                column("mtu.displacement", &s.out.x1),
                column("muscle.elongation", &s.out.x2),
            ],
        )
        .expect("trial");
        let config = FitConfig {
            excitation,
            ..FitConfig::default()
        };
        let report = fit(&trial, &config).expect("fit");
        let o = report.output_error.as_ref().expect("output-error fit");
        let fitted_onset = o.parameters["excitation.onset"].value;
        let fitted_magnitude = o.parameters["excitation.magnitude"].value;
        let err = relative_errors(
            &output_estimates(&report)
                .iter()
                .map(|e| e.0)
                .collect::<Vec<_>>(),
            &truth.values(),
        );
        println!(
            "  {movement:?} fitted: onset {fitted_onset:.9} s (truth {onset}), magnitude \
             {fitted_magnitude:.6} N (truth {magnitude}); worst parameter error {:.1e}",
            err.iter().fold(0.0_f64, |m, v| m.max(*v))
        );
        assert!((fitted_onset - onset).abs() < 1e-7, "onset {fitted_onset}");
        assert!((fitted_magnitude - magnitude).abs() < 1e-6 * magnitude);
        assert!(err.iter().all(|e| *e < 1e-6), "{err:?}");
    }

    // Without x2 the equation-error fit cannot run: a warning, and method 2 alone.
    let (truth, movement) = recovery_cases()[1];
    let s = force_driven(truth, movement, TRIAL_S);
    let report = fit(&trial_of(&s, 0.0, 0, false), &FitConfig::default()).expect("fit");
    assert!(report.equation_error.is_none());
    assert!(report
        .warnings
        .iter()
        .any(|w| w.contains("muscle.elongation")));
    let err = relative_errors(
        &output_estimates(&report)
            .iter()
            .map(|e| e.0)
            .collect::<Vec<_>>(),
        &truth.values(),
    );
    println!(
        "  without x2 (grid of starts): worst error {:.1e}, start: {}",
        err.iter().fold(0.0_f64, |m, v| m.max(*v)),
        report
            .output_error
            .as_ref()
            .map_or("", |o| o.solver.start.as_str())
    );
    assert!(err.iter().all(|e| *e < 1e-6), "{err:?}");
    // … and asking for method 1 alone is an error naming the column.
    let only_equation = FitConfig {
        method: Method::Equation,
        ..FitConfig::default()
    };
    let message = fit(&trial_of(&s, 0.0, 0, false), &only_equation)
        .expect_err("no x2")
        .to_string();
    assert!(message.contains("muscle.elongation"), "{message}");
}

// ---------------------------------------------------------------- acceptance 3

/// b cannot be seen: (1) F_CE and F_AT rise together over 50 ms and then stay
/// constant, so the muscle never changes length (x2 ≡ 0) and neither b nor k2 shows in
/// x1 (only k1 does); (2) F_AT rises over 50 ms and stays constant while the muscle's
/// time constant b/k2 = 0.2 ms is far below the 10 ms sampling, so x2 follows
/// F_AT/k2 with no visible lag. In (2) x1 = F_AT·(1/k1 + 1/k2) sees only the series
/// compliance, so the output-error fit (of x1 alone) must flag k1 and k2 as well;
/// the equation-error fit, which also has x2, separates k2 (Eqn 4.10) and k1
/// (Eqn 4.11) and flags only b. The report must flag b instead of printing a
/// confident number, and flag exactly what each method cannot see.
#[test]
fn unidentifiable_damping_is_flagged() {
    let time = times(3.0);
    let ramp = |t: f64, level: f64| level * (t / 0.05).clamp(0.0, 1.0);
    type Scenario<'a> = (
        &'a str,
        Truth,
        Vec<f64>,
        Vec<f64>,
        &'a [&'a str],
        &'a [&'a str],
    );
    let scenarios: [Scenario; 2] = [
        (
            "isometric hold (F_AT = F_CE)",
            Truth::preset("V1_right_dorsiflexion"),
            time.iter().map(|&t| ramp(t, 800.0)).collect(),
            time.iter().map(|&t| ramp(t, 800.0)).collect(),
            &["muscle.b", "muscle.k2"],
            &["muscle.b", "muscle.k2"],
        ),
        (
            "creep faster than the sampling (b/k2 = 0.2 ms)",
            Truth::Custom {
                b: 20.0,
                k2: 100_000.0,
                k1: 51_000.0,
                alpha: 1,
            },
            time.iter().map(|&t| ramp(t, 800.0)).collect(),
            vec![0.0; time.len()],
            &["muscle.b", "muscle.k2", "tendon.k1"],
            &["muscle.b"],
        ),
    ];
    for (label, truth, f_at, f_ce, flagged_output, flagged_equation) in scenarios {
        let out = run_fmu(
            |i| apply(i, truth, 1),
            &time,
            "tendon.forceIn",
            &f_at,
            &f_ce,
        );
        let mut rng = Gaussian(99);
        let trial = Trial::new(
            label,
            time.clone(),
            vec![
                column("tendon.force", &f_at),
                column("muscle.activeForce", &f_ce),
                column("mtu.displacement", &noisy(&out.x1, 0.01, &mut rng)),
                column("muscle.elongation", &noisy(&out.x2, 0.01, &mut rng)),
            ],
        )
        .expect("trial");
        let report = fit(&trial, &FitConfig::default()).expect("fit");
        let o = report.output_error.as_ref().expect("output-error fit");
        let e = report.equation_error.as_ref().expect("equation-error fit");
        println!("  {label}:");
        for (method, parameters, identifiability, flagged) in [
            (
                "output error",
                &o.parameters,
                &o.identifiability,
                flagged_output,
            ),
            (
                "equation error",
                &e.parameters,
                &e.identifiability,
                flagged_equation,
            ),
        ] {
            for name in NAMES {
                let p = &parameters[name];
                println!(
                    "    {method:<14} {name:<10} identifiable {:<5} relative 95 % half-width {}",
                    p.identifiable,
                    p.relative_ci_half_width
                        .map_or("unbounded".into(), |w| format!("{w:.2e}"))
                );
                assert_eq!(
                    !p.identifiable,
                    flagged.contains(&name),
                    "{label}, {method}: {name}: {p:#?}"
                );
                assert_eq!(p.warning.is_some(), flagged.contains(&name));
            }
            println!(
                "    {method:<14} condition number {:.2e}, rank {} of 3",
                identifiability.condition_number, identifiability.rank
            );
        }
        assert!(o.parameters["muscle.b"].warning.is_some());
        let warning = report
            .warnings
            .iter()
            .find(|w| w.contains("muscle.b is practically unidentifiable"))
            .expect("a warning about b");
        assert!(warning.contains("damping"), "{warning}");
        let text = report.summary_text();
        assert!(
            text.lines()
                .any(|l| l.contains("muscle.b") && l.contains("NOT IDENTIFIABLE")),
            "{text}"
        );
    }
}

// ---------------------------------------------------------------- acceptance 4

/// Sets every start value through the importer (Reals with fmi2SetReal, Integers and
/// Enumerations with fmi2SetInteger), as `harness run --start-values` would.
fn apply_start_values(instance: &mut Instance, values: &[(String, StartValue)]) {
    for (name, value) in values {
        let (vr, kind) = fmu()
            .value_reference(name)
            .unwrap_or_else(|e| panic!("{e}"));
        match kind {
            harness::importer::VarType::Real => instance
                .set_real(&[vr], &[value.as_f64().expect("a number")])
                .unwrap_or_else(|e| panic!("{name}: {e}")),
            _ => instance
                .set_integer(&[vr], &[value.as_i32().expect("an integer")])
                .unwrap_or_else(|e| panic!("{name}: {e}")),
        };
    }
}

/// The fitted parameter file, fed back into the FMU through the importer with the
/// same inputs (read from the fitted-curve CSV), reproduces the fitted curve to
/// 1e-9 of its range; `harness run`'s reader and a TOML parser read the same file.
#[test]
fn start_values_reproduce_the_fitted_curve_through_the_fmu() {
    let dir = tempfile::tempdir().expect("temporary folder");
    // A noisy force-driven α = 1 fit and a length-driven α = 2 one.
    let force_case = force_driven(recovery_cases()[1].0, Movement::PlantarFlexion, TRIAL_S);
    let force_trial = trial_of(&force_case, 0.01, 5, true);
    let length_truth = Truth::Custom {
        b: 8_000.0,
        k2: 70_000.0,
        k1: 45_000.0,
        alpha: 2,
    };
    let time = times(TRIAL_S);
    let x1: Vec<f64> = time
        .iter()
        .map(|&t| 0.012 + 0.005 * (std::f64::consts::TAU * 1.3 * t).sin())
        .collect();
    let f_ce = active_force(&time, Movement::PlantarFlexion);
    let out = run_fmu(
        |i| apply(i, length_truth, 2),
        &time,
        "mtu.lengthChange",
        &x1,
        &f_ce,
    );
    let mut rng = Gaussian(3);
    let length_trial = Trial::new(
        "length",
        time.clone(),
        vec![
            column("mtu.displacement", &x1),
            column("muscle.activeForce", &f_ce),
            column("tendon.force", &noisy(&out.force, 0.01, &mut rng)),
            column("muscle.elongation", &noisy(&out.x2, 0.01, &mut rng)),
        ],
    )
    .expect("trial");
    let length_config = FitConfig {
        drive: achilles_model::Drive::Length,
        alpha: AlphaChoice::Auto,
        ..FitConfig::default()
    };
    for (label, trial, config, drive, output) in [
        (
            "force",
            force_trial,
            FitConfig::default(),
            1,
            "mtu.displacement",
        ),
        ("length", length_trial, length_config, 2, "tendon.force"),
    ] {
        let mut report = fit(&trial, &config).expect("fit");
        let paths = OutputPaths {
            plot_dir: Some(dir.path().join(format!("{label}-plots"))),
            ..OutputPaths::beside(&dir.path().join(format!("{label}.json")))
        };
        let files = write_outputs(&mut report, &paths).expect("write");
        assert_eq!(files.len(), 5, "{files:?}");
        for f in &files {
            assert!(f.is_file(), "{}", f.display());
        }
        let text = std::fs::read_to_string(&paths.start_values).expect("start values");
        let values = read_start_values(&paths.start_values).expect("read back");
        let names: Vec<&str> = values.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "preset",
                "drive",
                "muscle.b",
                "muscle.k2",
                "tendon.alpha",
                "tendon.k1"
            ],
            "{text}"
        );
        assert_eq!(values[0].1, StartValue::Integer(1));
        assert_eq!(values[1].1, StartValue::Integer(drive));
        let best = report.best.expect("parameters");
        assert_eq!(values[2].1, StartValue::Real(best.b));
        assert_eq!(values[3].1, StartValue::Real(best.k2));
        assert_eq!(values[4].1, StartValue::Integer(best.alpha.as_int().into()));
        assert_eq!(values[5].1, StartValue::Real(best.k1));
        // The run pipeline's reader takes the same file, and it is valid TOML.
        let settings =
            harness::run::Setting::read_file(&paths.start_values).expect("harness run reads it");
        let pairs: Vec<(String, String)> = settings
            .iter()
            .map(|s| (s.name.clone(), s.value.clone()))
            .collect();
        let expected: Vec<(String, String)> = values
            .iter()
            .map(|(n, v)| (n.clone(), v.to_text()))
            .collect();
        assert_eq!(pairs, expected);
        let table: toml::Table = text.parse().expect("valid TOML");
        assert!(table.contains_key("muscle") && table.contains_key("preset"));
        // The JSON report parses and carries the start values.
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&paths.json).expect("json"))
                .expect("valid JSON");
        assert_eq!(json["start_values"].as_array().map(Vec::len), Some(6));
        assert_eq!(json["drive"], label);

        // Feed the file back into the FMU with the fitted curve's inputs.
        let curve = harness::recordings::Recording::read(&paths.fitted_csv).expect("fitted CSV");
        let driving_input = if drive == 1 {
            "tendon.forceIn"
        } else {
            "mtu.lengthChange"
        };
        let driving = curve.column(driving_input).expect("driving input");
        let active = curve.column("muscle.activeForce").expect("F_CE");
        let fitted = curve.column(&format!("fitted.{output}")).expect("fitted");
        let generated = run_fmu(
            |i| apply_start_values(i, &values),
            &curve.time,
            driving_input,
            driving,
            active,
        );
        let replayed = if drive == 1 {
            &generated.x1
        } else {
            &generated.force
        };
        let worst = replayed
            .iter()
            .zip(fitted)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0_f64, f64::max)
            / range(fitted);
        println!(
            "  {label} drive, alpha {}: the FMU with the fitted start values reproduces fitted.{output} to {worst:.1e} of its range",
            best.alpha.as_int()
        );
        assert!(worst < 1e-9, "{label}: {worst:e}");
    }
}

// ---------------------------------------------------------------- acceptance 5

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write test file");
    path
}

fn rows(n: usize, f: impl Fn(usize) -> String) -> String {
    (0..n).map(|i| f(i) + "\n").collect()
}

/// A missing column, time going back, a NaN or an empty cell: each error names the
/// file, the column and the row (as its 1-based line).
#[test]
fn bad_input_names_file_column_and_row() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let header = "time,tendon.force,muscle.activeForce,muscle.elongation,mtu.displacement\n";
    let good = |i: usize| {
        format!(
            "{},{},0,{},{}",
            i as f64 * 0.01,
            100.0 + i as f64,
            1e-4 * i as f64,
            3e-3 + 1e-4 * i as f64
        )
    };

    // Missing column: the trial reads, the fit names what is missing and why.
    let path = write(
        dir.path(),
        "missing.csv",
        &("time,tendon.force,muscle.activeForce,muscle.elongation\n".to_owned()
            + &rows(20, |i| {
                format!(
                    "{},{},0,{}",
                    i as f64 * 0.01,
                    100.0 + i as f64,
                    1e-4 * i as f64
                )
            })),
    );
    let trial = Trial::read(&path).expect("a readable trial");
    let message = fit(&trial, &FitConfig::default())
        .expect_err("no x1")
        .to_string();
    println!("  {message}");
    assert!(message.contains(&path.display().to_string()), "{message}");
    assert!(
        message.contains("mtu.displacement") && message.contains("missing column"),
        "{message}"
    );
    // … and F_CE without a named excitation.
    let path = write(
        dir.path(),
        "no_active.csv",
        &("time,tendon.force,muscle.elongation,mtu.displacement\n".to_owned()
            + &rows(20, |i| {
                format!(
                    "{},{},{},{}",
                    i as f64 * 0.01,
                    100.0 + i as f64,
                    1e-4 * i as f64,
                    2e-3
                )
            })),
    );
    let message = fit(
        &Trial::read(&path).expect("readable"),
        &FitConfig::default(),
    )
    .expect_err("no F_CE")
    .to_string();
    println!("  {message}");
    assert!(
        message.contains("muscle.activeForce") && message.contains("--excitation"),
        "{message}"
    );

    // Time going back at data row 5 (line 6).
    let path = write(
        dir.path(),
        "backwards.csv",
        &(header.to_owned()
            + &rows(20, |i| {
                if i == 4 {
                    "0.02,104,0,0.0004,0.0034".into()
                } else {
                    good(i)
                }
            })),
    );
    let message = Trial::read(&path).expect_err("time goes back").to_string();
    println!("  {message}");
    assert!(
        message.starts_with(&format!("{}:6:", path.display())),
        "{message}"
    );
    assert!(message.contains("time"), "{message}");

    // NaN in muscle.elongation at data row 3 (line 4), after a blank line and with CRLF.
    let mut text = header.replace('\n', "\r\n");
    text.push_str("\r\n");
    text.push_str(&rows(20, |i| {
        if i == 2 {
            "0.02,102,0,NaN,0.0032\r".into()
        } else {
            good(i) + "\r"
        }
    }));
    let path = write(dir.path(), "nan.csv", &text);
    let message = Trial::read(&path).expect_err("NaN").to_string();
    println!("  {message}");
    assert_eq!(
        message,
        format!(
            "{}:5: column 'muscle.elongation': row 3 is NaN (a missing sample); the fit needs every \
             sample: cut the trial or fill the gap",
            path.display()
        )
    );

    // An empty cell reads as NaN: the same error, in its column.
    let path = write(
        dir.path(),
        "empty.csv",
        &(header.to_owned()
            + &rows(20, |i| {
                if i == 7 {
                    "0.07,107,0,0.0007,".into()
                } else {
                    good(i)
                }
            })),
    );
    let message = Trial::read(&path).expect_err("empty cell").to_string();
    println!("  {message}");
    assert!(
        message.starts_with(&format!(
            "{}:9: column 'mtu.displacement': row 8 is NaN",
            path.display()
        )),
        "{message}"
    );

    // In-memory data: non-monotonic time and mismatched lengths name the row and column.
    let message = Trial::new(
        "memory",
        vec![0.0, 0.1, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
        vec![],
    )
    .expect_err("repeated time")
    .to_string();
    assert!(
        message.contains("column 'time'") && message.contains("row 3"),
        "{message}"
    );
    let message = Trial::new(
        "memory",
        (0..10).map(f64::from).collect(),
        vec![column("tendon.force", &[1.0; 9])],
    )
    .expect_err("short column")
    .to_string();
    assert!(message.contains("column 'tendon.force'"), "{message}");

    // A malformed start-values line is named by file and line.
    let path = write(dir.path(), "bad.toml", "preset = 1\nmuscle.b 1000.0\n");
    let message = read_start_values(&path).expect_err("no =").to_string();
    assert!(
        message.starts_with(&format!("{}:2:", path.display())),
        "{message}"
    );
}

// ---------------------------------------------------------------- the command line

/// `harness fit` end to end: a trial written as the FMU's own output CSV, fitted with
/// --alpha auto and plots; and a clear error and exit code 1 for a bad file.
#[test]
fn command_line() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let s = force_driven(recovery_cases()[0].0, Movement::Dorsiflexion, TRIAL_S);
    let mut rng = Gaussian(11);
    let x1 = noisy(&s.out.x1, 0.01, &mut rng);
    let x2 = noisy(&s.out.x2, 0.01, &mut rng);
    let input = dir.path().join("trial.csv");
    harness::output::write_csv(
        &input,
        &s.time,
        &[
            ("tendon.force", &s.f_at),
            ("muscle.activeForce", &s.f_ce),
            ("muscle.elongation", &x2),
            ("mtu.displacement", &x1),
        ],
    )
    .expect("write trial");
    let json = dir.path().join("out/fit.json");
    let plots = dir.path().join("plots");
    let started = Instant::now();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["fit", "--input"])
        .arg(&input)
        .arg("--output")
        .arg(&json)
        .args(["--alpha", "auto", "--profile", "--plot"])
        .arg(&plots)
        .output()
        .expect("run harness");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    println!("{stdout}(in {:.2} s)", started.elapsed().as_secs_f64());
    assert!(output.status.success(), "{stdout}\n{stderr}");
    // stderr is not a terminal here, so no progress bar was drawn.
    assert!(stderr.is_empty(), "{stderr}");
    for f in [
        "out/fit.json",
        "out/fit.start.toml",
        "out/fit.fitted.csv",
        "plots/fit_signal.svg",
        "plots/fit_residuals.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("valid JSON");
    assert_eq!(report["alpha"]["chosen"], 1);
    assert_eq!(
        report["alpha"]["candidates"].as_array().map(Vec::len),
        Some(3)
    );
    let b = &report["output_error"]["parameters"]["muscle.b"];
    assert_eq!(b["unit"], "N.s/m");
    assert_eq!(b["display"]["unit"], "N.s/mm");
    let value = b["value"].as_f64().expect("b");
    assert!(
        (b["display"]["value"].as_f64().expect("display") - value * 1e-3).abs() < 1e-12 * value
    );
    let profile = b["profile_ci95"].as_array().expect("profile interval");
    let wald = b["ci95"].as_array().expect("interval");
    let (p_lo, p_hi) = (
        profile[0].as_f64().expect("lo"),
        profile[1].as_f64().expect("hi"),
    );
    let (w_lo, w_hi) = (wald[0].as_f64().expect("lo"), wald[1].as_f64().expect("hi"));
    println!("  b: Wald [{w_lo:.1}, {w_hi:.1}] N.s/m, profile [{p_lo:.1}, {p_hi:.1}] N.s/m");
    assert!(p_lo < value && value < p_hi);
    assert!((p_lo - w_lo).abs() < 0.2 * (w_hi - w_lo) && (p_hi - w_hi).abs() < 0.2 * (w_hi - w_lo));
    for key in ["rmse", "r_squared", "aic", "bic", "n", "dof", "whiteness"] {
        assert!(
            !report["output_error"]["statistics"][key].is_null(),
            "{key}"
        );
    }
    assert!(report["output_error"]["identifiability"]["condition_number"].is_number());
    assert!(stdout.contains("Method 2, output error"));
    let svg = std::fs::read_to_string(plots.join("fit_signal.svg")).expect("svg");
    assert!(svg.contains("<svg") && svg.contains("measured"));

    // `harness run` reads the start-value file back and, fed the fitted curve's inputs,
    // reproduces the fitted curve.
    let run_out = dir.path().join("run");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .arg("run")
        .arg("--fmu")
        .arg(fmu_dir())
        .arg("--input")
        .arg(dir.path().join("out/fit.fitted.csv"))
        .arg("--start-values")
        .arg(dir.path().join("out/fit.start.toml"))
        .arg("--out")
        .arg(&run_out)
        .output()
        .expect("run harness run");
    assert!(
        output.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let results =
        harness::recordings::Recording::read(&run_out.join("results.csv")).expect("results");
    let fitted = harness::recordings::Recording::read(&dir.path().join("out/fit.fitted.csv"))
        .expect("fitted");
    let replayed = results.column("mtu.displacement").expect("x1");
    let expected = fitted.column("fitted.mtu.displacement").expect("fitted x1");
    let worst = replayed
        .iter()
        .zip(expected)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max)
        / range(expected);
    println!(
        "  harness run --start-values reproduces the fitted curve to {worst:.1e} of its range"
    );
    assert!(worst < 1e-9, "{worst:e}");

    // Method 1 alone: its values go to the start-value file.
    let eq_json = dir.path().join("eq/fit.json");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["fit", "--method", "equation", "--input"])
        .arg(&input)
        .arg("--output")
        .arg(&eq_json)
        .output()
        .expect("run harness");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&eq_json).expect("json"))
            .expect("valid JSON");
    assert!(report["output_error"].is_null());
    assert_eq!(report["recommended"], "equation_error");
    let b_eq = report["equation_error"]["parameters"]["muscle.b"]["value"]
        .as_f64()
        .expect("b");
    let values = read_start_values(&dir.path().join("eq/fit.start.toml")).expect("start values");
    assert_eq!(values[2], ("muscle.b".to_owned(), StartValue::Real(b_eq)));

    // A bad file: the message names it, exit code 1.
    let bad = write(
        dir.path(),
        "bad.csv",
        "time,tendon.force\n0,1\n0.01,NaN\n0.02,1\n0.03,1\n0.04,1\n0.05,1\n0.06,1\n0.07,1\n",
    );
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["fit", "--input"])
        .arg(&bad)
        .args(["--output"])
        .arg(dir.path().join("bad.json"))
        .output()
        .expect("run harness");
    let stderr = String::from_utf8_lossy(&output.stderr);
    println!("  {}", stderr.trim());
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr.contains(&format!(
            "{}:3: column 'tendon.force': row 2 is NaN",
            bad.display()
        )),
        "{stderr}"
    );
}

// ---------------------------------------------------------------- outputs

/// A report path that is a folder or cannot be written (`/dev/full`) fails with
/// an error naming it, and no side file (start values, fitted curve, plots) is
/// written beside it; a good path writes all five files the report lists.
#[test]
fn side_files_only_after_the_report() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let s = force_driven(recovery_cases()[0].0, Movement::Dorsiflexion, 2.0);
    let config = FitConfig {
        method: Method::Equation,
        ..FitConfig::default()
    };
    let report = fit(&trial_of(&s, 0.0, 0, true), &config).expect("fit");
    let side_files = |paths: &OutputPaths| {
        let plot_dir = paths.plot_dir.clone().expect("a plot folder");
        [
            paths.start_values.clone(),
            paths.fitted_csv.clone(),
            plot_dir,
        ]
    };

    // The report path is a folder: refused by name, nothing beside it.
    let folder = dir.path().join("report");
    std::fs::create_dir(&folder).expect("create folder");
    let paths = OutputPaths {
        plot_dir: Some(dir.path().join("folder-plots")),
        ..OutputPaths::beside(&folder)
    };
    let message = write_outputs(&mut report.clone(), &paths)
        .expect_err("a folder is no report file")
        .to_string();
    assert!(
        message.starts_with(&format!("{}: cannot write", folder.display())),
        "{message}"
    );
    for f in side_files(&paths) {
        assert!(!f.exists(), "{} was written", f.display());
    }

    // The report cannot be written (/dev/full: no space left): nothing else is.
    let full = Path::new("/dev/full");
    if full.exists() {
        let paths = OutputPaths {
            json: full.to_path_buf(),
            start_values: dir.path().join("full.start.toml"),
            fitted_csv: dir.path().join("full.fitted.csv"),
            plot_dir: Some(dir.path().join("full-plots")),
            plots: Plots::Svg,
        };
        let message = write_outputs(&mut report.clone(), &paths)
            .expect_err("/dev/full is full")
            .to_string();
        assert!(message.starts_with("/dev/full: cannot write"), "{message}");
        for f in side_files(&paths) {
            assert!(!f.exists(), "{} was written", f.display());
        }
    }

    // A good path: the report lists exactly the files written.
    let paths = OutputPaths {
        plot_dir: Some(dir.path().join("plots")),
        ..OutputPaths::beside(&dir.path().join("out/fit.json"))
    };
    let mut written = report.clone();
    let files = write_outputs(&mut written, &paths).expect("write");
    assert_eq!(files.len(), 5, "{files:?}");
    for f in &files {
        assert!(f.is_file(), "{}", f.display());
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&paths.json).expect("json"))
            .expect("valid JSON");
    let listed: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    assert_eq!(json["files"], serde_json::json!(listed));

    // and the plot folder holds exactly the plots listed: the SVGs, and under
    // `--plots png` the PNG beside each (written before, not listed)
    for (plots, names) in [
        (Plots::Svg, vec!["fit_residuals.svg", "fit_signal.svg"]),
        (
            Plots::SvgAndPng,
            vec![
                "fit_residuals.png",
                "fit_residuals.svg",
                "fit_signal.png",
                "fit_signal.svg",
            ],
        ),
    ] {
        let folder = dir.path().join(format!("{plots}-plots"));
        let paths = OutputPaths {
            plot_dir: Some(folder.clone()),
            plots,
            ..OutputPaths::beside(&dir.path().join(format!("{plots}/fit.json")))
        };
        let files = write_outputs(&mut report.clone(), &paths).expect("write");
        let mut listed: Vec<PathBuf> = files
            .into_iter()
            .filter(|f| f.starts_with(&folder))
            .collect();
        listed.sort();
        let mut found: Vec<PathBuf> = std::fs::read_dir(&folder)
            .expect("plots")
            .map(|e| e.expect("entry").path())
            .collect();
        found.sort();
        assert_eq!(listed, found, "{plots}");
        let named: Vec<PathBuf> = names.iter().map(|n| folder.join(n)).collect();
        assert_eq!(found, named, "{plots}");
    }

    // The same through `harness fit --output <folder>`: exit code 1, the folder
    // named, no <folder>.start.toml or <folder>.fitted.csv.
    let input = dir.path().join("trial.csv");
    harness::output::write_csv(
        &input,
        &s.time,
        &[
            ("tendon.force", &s.f_at),
            ("muscle.activeForce", &s.f_ce),
            ("muscle.elongation", &s.out.x2),
            ("mtu.displacement", &s.out.x1),
        ],
    )
    .expect("write trial");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["fit", "--method", "equation", "--input"])
        .arg(&input)
        .arg("--output")
        .arg(&folder)
        .output()
        .expect("run harness");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains(&folder.display().to_string()), "{stderr}");
    for f in [
        folder.with_extension("start.toml"),
        folder.with_extension("fitted.csv"),
    ] {
        assert!(!f.exists(), "{} was written", f.display());
    }
}

/// `harness fit` and `harness run --start-values` read start-value files with
/// one reader: the same values, and the same errors naming file and line (a
/// malformed line, a name given twice).
#[test]
fn one_start_value_reader() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let good = write(
        dir.path(),
        "good.toml",
        "# comment\n\npreset = 1 # custom\n\"drive\" = \"length\"\nmuscle.b = 1.5e4\n",
    );
    let values = read_start_values(&good).expect("fit reads it");
    assert_eq!(
        values,
        [
            ("preset".to_owned(), StartValue::Integer(1)),
            ("drive".to_owned(), StartValue::Text("length".into())),
            ("muscle.b".to_owned(), StartValue::Real(1.5e4)),
        ]
    );
    let settings = harness::run::Setting::read_file(&good).expect("run reads it");
    let read: Vec<(&str, &str, &str)> = settings
        .iter()
        .map(|s| (s.name.as_str(), s.value.as_str(), s.origin.as_str()))
        .collect();
    let origin = |line: usize| format!("{}:{line}", good.display());
    assert_eq!(
        read,
        [
            ("preset", "1", origin(3).as_str()),
            ("drive", "length", origin(4).as_str()),
            ("muscle.b", "1.5e4", origin(5).as_str()),
        ]
    );

    for (name, text, expected) in [
        (
            "twice.toml",
            "preset = 1\nmuscle.b = 1.0\nmuscle.b = 2.0\n",
            ":3: muscle.b is given twice (first on line 2)",
        ),
        (
            "no-equals.toml",
            "preset = 1\nmuscle.b 1000.0\n",
            ":2: expected `name = value`, found 'muscle.b 1000.0'",
        ),
        (
            "empty.toml",
            "preset = 1\n\ntendon.k1 = \"\"\n",
            ":3: expected `name = value` with neither empty, found 'tendon.k1 = \"\"'",
        ),
    ] {
        let path = write(dir.path(), name, text);
        let expected = format!("{}{expected}", path.display());
        let fit_error = read_start_values(&path).expect_err(name).to_string();
        let run_error = harness::run::Setting::read_file(&path)
            .expect_err(name)
            .to_string();
        assert_eq!(fit_error, expected);
        assert_eq!(run_error, expected);
    }
}

// ---------------------------------------------------------------- statistics

/// Student's t and χ² against printed tables.
#[test]
fn distribution_quantiles_match_tables() {
    use harness::fit::stats::{chi_square_survival, t_cdf, t_quantile};
    for (dof, expected) in [
        (1.0, 12.706_204_7),
        (2.0, 4.302_652_7),
        (5.0, 2.570_581_8),
        (10.0, 2.228_138_9),
        (30.0, 2.042_272_5),
        (100.0, 1.983_971_5),
        // n − p of the 401-sample trials: z + (z³ + z)/(4ν) + (5z⁵ + 16z³ + 3z)/(96ν²).
        (398.0, 1.965_942_3),
        (1e7, 1.959_964_2),
    ] {
        let t = t_quantile(0.975, dof);
        assert!(
            (t - expected).abs() < 1e-7 * expected + 1e-7,
            "t(0.975, {dof}) = {t}, table {expected}"
        );
        assert!((t_cdf(t, dof) - 0.975).abs() < 1e-12);
    }
    assert!((t_quantile(0.995, 20.0) - 2.845_339_8).abs() < 1e-6);
    assert!((t_quantile(0.025, 10.0) + 2.228_138_852).abs() < 1e-6);
    // χ² upper tail at the tabulated 95 % points.
    for (dof, x) in [
        (1.0, 3.841_458_821),
        (10.0, 18.307_038_05),
        (20.0, 31.410_432_84),
    ] {
        let p = chi_square_survival(x, dof);
        assert!((p - 0.05).abs() < 1e-8, "χ²({dof}) at {x}: {p}");
    }
    // White noise passes the Ljung–Box test, a random walk does not.
    let mut rng = Gaussian(42);
    let white: Vec<f64> = (0..500).map(|_| rng.sample()).collect();
    let walk: Vec<f64> = white
        .iter()
        .scan(0.0, |s, v| {
            *s += v;
            Some(*s)
        })
        .collect();
    assert!(harness::fit::stats::whiteness(&white).white);
    assert!(!harness::fit::stats::whiteness(&walk).white);
}

/// A 1000-seed calibration run (about 20 s): `cargo test --release -p harness --test
/// fit -- --ignored --nocapture`. Measured 2026-12-13, V2_left_dorsiflexion, method 2
/// alone (no x2, so from the grid of starts): coverage b 94.4 %, k2 95.5 %, k1 95.3 %;
/// the spread of ln θ̂ matched the mean reported se to within 4 %.
#[test]
#[ignore]
fn interval_calibration_over_1000_seeds() {
    let (truth, movement) = recovery_cases()[0];
    let s = force_driven(truth, movement, TRIAL_S);
    let values = truth.values();
    let n = 1000;
    let config = FitConfig {
        method: Method::Output,
        ..FitConfig::default()
    };
    let mut logs = vec![Vec::new(); 3];
    let mut ses = [0.0; 3];
    let mut covered = [0; 3];
    for seed in 0..n {
        let report = fit(&trial_of(&s, 0.01, seed + 1_000_000, false), &config).expect("fit");
        let o = report.output_error.as_ref().expect("output-error fit");
        for k in 0..3 {
            let e = &o.parameters[NAMES[k]];
            logs[k].push(e.value.ln());
            ses[k] += e.standard_error.expect("se") / e.value;
            if e.ci95[0].expect("lo") <= values[k] && values[k] <= e.ci95[1].expect("hi") {
                covered[k] += 1;
            }
        }
    }
    for k in 0..3 {
        let mean = logs[k].iter().sum::<f64>() / n as f64;
        let sd = (logs[k].iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        println!(
            "{}: coverage {}/{n}, bias of ln θ̂ {:.1e}, sd {:.3e}, mean se {:.3e}",
            NAMES[k],
            covered[k],
            mean - values[k].ln(),
            sd,
            ses[k] / n as f64
        );
        assert!((0.93..=0.97).contains(&(covered[k] as f64 / n as f64)));
    }
}
