//! `harness fit --estimate`: muscle.maxForce and the activation time constants by output
//! error (`harness::fit::activation`), on synthetic data of known parameters, on a held
//! excitation (the τ's flagged), against the FMU's own `harness run` output, and on the
//! Rajagopal walk (issue 13, part 3's last item).
//!
//! `cargo test --release -p harness --test fit_activation -- --nocapture` prints the
//! figures the assertions hold.

use achilles_model::joint::Geometry;
use achilles_model::{ActivationForm, Muscle, MuscleTendon, Tendon, TendonExponent};
use harness::fit::activation::{
    fit, Activation, ActivationFit, Kinematics, Options, Parameter, Problem, Target,
};
use harness::fit::recorded::{load, Recorded};
use harness::run::{run, RunConfig, Setting};
use std::path::{Path, PathBuf};
mod common;

/// The FMU's default unit: b = 13.5 N·s/mm, k2 = 90 N/mm, k1 = 188 N/mm, α = 1.
const UNIT: MuscleTendon = MuscleTendon {
    muscle: Muscle {
        b: 13_500.0,
        k2: 90_000.0,
        rest_length: 0.25,
    },
    tendon: Tendon {
        k1: 188_000.0,
        alpha: TendonExponent::Linear,
        rest_length: 0.1717,
    },
};

const TRUTH: Activation = Activation {
    max_force: 3000.0,
    activation_time: 0.015,
    deactivation_time: 0.060,
};

use common::{rajagopal_data as data, rajagopal_example as example, root};

/// Gaussian noise of standard deviation `sigma`, seeded (xorshift64*, Box–Muller).
fn noise(seed: u64, n: usize, sigma: f64) -> Vec<f64> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut uniform = || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (u1, u2) = (uniform(), uniform());
            sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

/// 1 s at 1 kHz, length-driven: the unit stretched 4 mm and slowly by 2 mm more (taut
/// throughout), excited by four 60–120 ms bursts that rise and fall in 5 ms.
fn synthetic(excitation: impl Fn(f64) -> f64) -> Problem {
    let time: Vec<f64> = (0..=1000).map(|k| k as f64 * 1e-3).collect();
    let x1 = time
        .iter()
        .map(|t| 0.004 + 0.002 * (2.0 * std::f64::consts::PI * t).sin())
        .collect();
    Problem {
        excitation: time.iter().map(|&t| excitation(t)).collect(),
        time,
        kinematics: Kinematics::Length { x1 },
        unit: UNIT,
        start: Activation {
            max_force: 2000.0,
            activation_time: 0.010,
            deactivation_time: 0.040,
        },
        form: ActivationForm::Constant,
        estimate: Parameter::ALL.to_vec(),
        target: Target::TendonForce,
        reference: Vec::new(),
        windows: Vec::new(),
    }
}

/// Trapezoids: 5 ms up to `height`, held, 5 ms down.
fn bursts(t: f64) -> f64 {
    let burst = |start: f64, length: f64, height: f64| {
        let up = ((t - start) / 0.005).clamp(0.0, 1.0);
        let down = ((start + length - t) / 0.005).clamp(0.0, 1.0);
        height * up.min(down)
    };
    burst(0.10, 0.08, 0.9)
        + burst(0.30, 0.12, 0.6)
        + burst(0.55, 0.06, 1.0)
        + burst(0.75, 0.10, 0.7)
}

fn estimate(f: &ActivationFit, p: Parameter) -> &harness::fit::ParameterEstimate {
    &f.parameters[p.variable()]
}

#[test]
fn recovers_max_force_and_time_constants_from_fast_bursts_inside_its_intervals() {
    let sigma = 10.0;
    for seed in [1, 2] {
        let mut problem = synthetic(bursts);
        let clean = problem.simulate(&TRUTH).unwrap();
        problem.reference = clean
            .iter()
            .zip(noise(seed, clean.len(), sigma))
            .map(|(y, e)| y + e)
            .collect();
        let f = fit(&problem, &Options::default()).unwrap();
        print!("seed {seed}: {}", f.summary_text());
        assert!(f.solver.converged && f.minimum.minimum, "{f:?}");
        // The residual RMS is the noise's: the covariance's σ̂ is right.
        assert!((f.rms / sigma - 1.0).abs() < 0.1, "RMS {}", f.rms);
        assert!(f.warnings.is_empty(), "{:?}", f.warnings);
        for (p, truth, widest) in [
            (Parameter::MaxForce, TRUTH.max_force, 0.01),
            (Parameter::ActivationTime, TRUTH.activation_time, 0.05),
            (Parameter::DeactivationTime, TRUTH.deactivation_time, 0.05),
        ] {
            let e = estimate(&f, p);
            let [Some(low), Some(high)] = e.ci95 else {
                panic!("{p:?}: {e:?}")
            };
            let half = e.relative_ci_half_width.unwrap();
            println!(
                "  {}: {:.6} in [{low:.6}, {high:.6}] (truth {truth}), ±{:.3} %",
                p.variable(),
                e.value,
                100.0 * half
            );
            // Inside 2.58 standard errors (the 99 % interval: of six 95 % intervals one
            // may miss, as seed 1's F_max does by 0.2 N; the coverage test below counts).
            let z = (e.value - truth) / e.standard_error.unwrap();
            println!("    (estimate − truth)/se = {z:.2}");
            assert!(z.abs() < 2.58, "{p:?}: {e:?}");
            assert!(e.identifiable, "{p:?}");
            // Narrow: the bursts show every parameter.
            assert!(half < widest, "{p:?}: ±{half}");
        }
    }
}

#[test]
fn a_held_excitation_leaves_the_time_constants_unidentifiable() {
    // u = 0.6 throughout, the misfit from 0.3 s on: the activation has settled at u
    // (its rise from 0 is 30 τ_act old) and never falls, so τ_act barely and τ_deact
    // not at all moves the force; F_max still does.
    let mut problem = synthetic(|_| 0.6);
    problem.windows = vec![(0.3, 1.0)];
    let clean = problem.simulate(&TRUTH).unwrap();
    problem.reference = clean
        .iter()
        .zip(noise(3, clean.len(), 10.0))
        .map(|(y, e)| y + e)
        .collect();
    let f = fit(&problem, &Options::default()).unwrap();
    print!("{}", f.summary_text());
    let max_force = estimate(&f, Parameter::MaxForce);
    assert!(max_force.identifiable, "{max_force:?}");
    assert!((max_force.value / TRUTH.max_force - 1.0).abs() < 0.01);
    for p in [Parameter::ActivationTime, Parameter::DeactivationTime] {
        let e = estimate(&f, p);
        assert!(!e.identifiable, "{p:?}: {e:?}");
        assert!(
            f.identifiability
                .unidentifiable
                .contains(&p.variable().to_owned()),
            "{:?}",
            f.identifiability
        );
        assert!(
            f.warnings.iter().any(|w| w.contains(p.variable())),
            "{:?}",
            f.warnings
        );
    }
}

/// The Rajagopal walk's activation fit as the example's files give it.
fn rajagopal(fmu: &Path, estimate: &[Parameter], windows: &[(f64, f64)]) -> Problem {
    rajagopal_with(fmu, estimate, windows, &example("emg_joint.start.toml"))
}

fn rajagopal_with(
    fmu: &Path,
    estimate: &[Parameter],
    windows: &[(f64, f64)],
    parameters: &Path,
) -> Problem {
    load(&Recorded {
        fmu: fmu.to_path_buf(),
        inputs: ["coordinates.sto", "electromyography.sto", "id_walk.sto"]
            .map(data)
            .to_vec(),
        mapping: example("fit_mapping.toml"),
        parameters: Some(parameters.to_path_buf()),
        estimate: estimate.to_vec(),
        windows: windows.to_vec(),
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// In both activation forms: the example's parameters, and the same with OpenSim's scaled
/// time constants (a(0) = a_min = 0.02), read from one parameter file by the fit and by
/// `harness run`.
#[test]
fn the_fits_simulation_is_the_fmus_harness_run() {
    let dir = common::fmu_dir();
    let fmu = dir.path();
    let files = tempfile::tempdir().unwrap();
    let example_parameters = std::fs::read_to_string(example("emg_joint.start.toml")).unwrap();
    for (extra, form) in [
        ("", ActivationForm::Constant),
        (
            "muscle.activationDynamics = \"openSim\"\nmuscle.minimumActivation = 0.02\n",
            ActivationForm::OpenSim {
                minimum_activation: 0.02,
            },
        ),
    ] {
        let parameters = files.path().join("parameters.toml");
        std::fs::write(&parameters, format!("{example_parameters}\n{extra}")).unwrap();
        let mut problem = rajagopal_with(fmu, &[Parameter::MaxForce], &[], &parameters);
        assert_eq!(problem.form, form, "the form as the parameter file sets it");
        let p = Activation {
            max_force: 4335.0,
            activation_time: 0.012,
            deactivation_time: 0.055,
        };
        let mut config = RunConfig::new(fmu.to_path_buf());
        config.inputs = ["coordinates.sto", "electromyography.sto"]
            .map(data)
            .to_vec();
        config.mapping = Some(example("emg_joint_mapping.toml"));
        config.settings = Setting::read_file(&parameters).unwrap();
        for (name, value) in [
            ("muscle.maxForce", p.max_force),
            ("muscle.activationTime", p.activation_time),
            ("muscle.deactivationTime", p.deactivation_time),
        ] {
            config.settings.push(Setting::real(name, value, "test"));
        }
        let result = run(&config).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(result.time(), problem.time.as_slice());
        for target in [Target::TendonForce, Target::AnkleMoment] {
            problem.target = target;
            let fitted = problem.simulate(&p).unwrap();
            let fmu_output = result.output(target.variable()).unwrap();
            let scale = fmu_output.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let worst = fitted
                .iter()
                .zip(fmu_output)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            println!(
                "{form:?}, {}: max |fit − FMU| = {worst:.3e} (peak {scale:.1})",
                target.variable()
            );
            assert!(scale > 100.0, "{scale}");
            assert!(worst <= 1e-9 * scale, "{worst} of {scale}");
        }
    }
}

/// The right stances of `rajagopal_emg.rs`.
const STANCES: [(f64, f64); 2] = [(0.45, 1.003), (1.426, 1.799)];

#[test]
fn on_the_rajagopal_walk_with_the_time_constants_fixed_max_force_is_the_golden_sections() {
    let dir = common::fmu_dir();
    // rajagopal_emg.rs: the LS F_max by scan + golden section over FMU runs, to 1 N.
    for (stance, golden) in STANCES.iter().zip([4335.0, 2627.0]) {
        let problem = rajagopal(dir.path(), &[Parameter::MaxForce], &[*stance]);
        let f = fit(&problem, &Options::default()).unwrap();
        print!("{}", f.summary_text());
        let e = estimate(&f, Parameter::MaxForce);
        assert!(
            (e.value / golden - 1.0).abs() < 0.01,
            "{stance:?}: {} vs {golden}",
            e.value
        );
        assert!(f.minimum.minimum && e.identifiable);
        assert_eq!(f.fixed["muscle.activationTime"], 0.010);
        assert_eq!(f.fixed["muscle.deactivationTime"], 0.040);
    }
}

fn assert_near(what: &str, value: f64, expected: f64, margin: f64) {
    assert!(
        (value - expected).abs() <= margin,
        "{what}: {value} is not within {margin} of {expected}"
    );
}

/// (F_max N, τ_act s, τ_deact s, which are identifiable, RMS N, r), as measured.
type Figures = ([f64; 3], [bool; 3], f64, f64);

fn check(f: &ActivationFit, expected: Figures) {
    let ([max_force, act, deact], identifiable, rms, r) = expected;
    // Margins: F_max, the identifiable τ's and the RMS ±3 %, r ±0.005; the τ's on the
    // ends of their range are held there.
    for (p, value, ok) in [
        (Parameter::MaxForce, max_force, identifiable[0]),
        (Parameter::ActivationTime, act, identifiable[1]),
        (Parameter::DeactivationTime, deact, identifiable[2]),
    ] {
        let e = estimate(f, p);
        assert_eq!(e.identifiable, ok, "{}: {e:?}", p.variable());
        assert_near(p.variable(), e.value, value, 0.03 * value);
    }
    assert_near("RMS", f.rms, rms, 0.03 * rms);
    assert_near("r", f.r, r, 0.005);
    assert!(f.minimum.minimum, "{:?}", f.minimum);
    // The model misses structure (the residuals' lag-1 autocorrelation is ≥ 0.95): said.
    assert!(!f.statistics.whiteness.white);
    assert!(f.warnings.iter().any(|w| w.contains("not white")));
}

#[test]
fn on_the_rajagopal_walk_with_everything_free_the_figures_and_verdicts() {
    let dir = common::fmu_dir();
    let cases: [(&[(f64, f64)], Figures); 3] = [
        // first stance: τ_deact runs to 2 s (the envelope falls while the tendon is
        // slack, so nothing sees it)
        (
            &STANCES[..1],
            ([9167.0, 0.2023, 2.0], [true, true, false], 277.3, 0.985),
        ),
        // second stance: τ_act runs to 0.1 ms (its envelope rises slower than any τ_act)
        (
            &STANCES[1..],
            ([1439.5, 1e-4, 0.5254], [true, false, true], 96.89, 0.954),
        ),
        // both stances, one set of parameters
        (
            &STANCES,
            ([13560.0, 0.3660, 0.09033], [true, true, true], 245.7, 0.971),
        ),
    ];
    for (windows, expected) in cases {
        let problem = rajagopal(dir.path(), &Parameter::ALL, windows);
        let f = fit(&problem, &Options::default()).unwrap();
        print!("{}", f.summary_text());
        check(&f, expected);
    }
}

/// The `harness fit` command of the Rajagopal walk in docs/fitting.md, run as written (with the
/// test's FMU and output folder): its figures are the both-stances case above.
#[test]
fn the_readme_command_fits_the_rajagopal_walk() {
    let page = std::fs::read_to_string(root().join("docs").join("fitting.md")).unwrap();
    let line = page
        .lines()
        .find(|l| l.starts_with("harness fit ") && l.contains("--estimate"))
        .expect("the harness fit --estimate command of docs/fitting.md");
    let dir = common::fmu_dir();
    let out = tempfile::tempdir().unwrap();
    let mut words: Vec<String> = line
        .split_whitespace()
        .skip(1)
        .map(|w| {
            // (the page runs from the repository root; the outputs go to a temporary folder)
            if let Some(rest) = w.strip_prefix("out/") {
                out.path().join(rest).display().to_string()
            } else if w.starts_with("data/") || w.starts_with("examples/") {
                root().join(w).display().to_string()
            } else {
                w.to_owned()
            }
        })
        .collect();
    words.extend(["--fmu".to_owned(), dir.path().display().to_string()]);
    // (the binary parses the command: the library knows no clap)
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(&words)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let text = String::from_utf8_lossy(&run.stdout);
    print!("{text}");
    let option = |name: &str| {
        let i = words.iter().position(|w| w == name)?;
        Some(PathBuf::from(&words[i + 1]))
    };
    let output = option("--output").expect("the README command's --output");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap();
    let fit = &json["activation_fit"];
    let value = |name: &str| fit["parameters"][name]["value"].as_f64().unwrap();
    assert_near("F_max", value("muscle.maxForce"), 13560.0, 0.03 * 13560.0);
    assert_near("τ_act", value("muscle.activationTime"), 0.366, 0.03 * 0.366);
    assert_near(
        "τ_deact",
        value("muscle.deactivationTime"),
        0.0903,
        0.03 * 0.0903,
    );
    assert_eq!(fit["windows"].as_array().unwrap().len(), 2);
    let profile = &fit["parameters"]["muscle.maxForce"]["profile_ci95"];
    assert_near(
        "profile low",
        profile[0].as_f64().unwrap(),
        11720.0,
        0.03 * 11720.0,
    );
    assert_near(
        "profile high",
        profile[1].as_f64().unwrap(),
        15652.0,
        0.03 * 15652.0,
    );
    assert_near("RMS", fit["rms"].as_f64().unwrap(), 245.7, 0.03 * 245.7);
    assert_near("r", fit["r"].as_f64().unwrap(), 0.971, 0.005);
    assert!(text.contains("not white"), "{text}");
    // The start values read back as `harness run --start-values` reads them.
    let start = option("--start-values").unwrap_or_else(|| output.with_extension("start.toml"));
    let settings = Setting::read_file(&start).unwrap();
    let set = |name: &str| {
        settings
            .iter()
            .rfind(|s| s.name == name)
            .map(|s| s.value.parse::<f64>().unwrap())
    };
    assert_eq!(set("muscle.maxForce"), Some(value("muscle.maxForce")));
    assert_eq!(
        set("muscle.activationTime"),
        Some(value("muscle.activationTime"))
    );
    assert!(settings
        .iter()
        .any(|s| s.name == "drive" && s.value == "joint"));
}

#[test]
fn refusals_name_what_is_wrong() {
    let dir = common::fmu_dir();
    // the force drive: the excitation does not move F_AT
    let mut recorded = Recorded {
        fmu: dir.path().to_path_buf(),
        inputs: vec![data("id_walk.sto")],
        mapping: example("id_force_mapping.toml"),
        parameters: Some(example("id_force.start.toml")),
        estimate: vec![Parameter::MaxForce],
        windows: Vec::new(),
    };
    let e = load(&recorded).unwrap_err().to_string();
    assert!(
        e.contains("exactly one of tendon.force, tendon.ankleMoment"),
        "{e}"
    );
    recorded.inputs = ["coordinates.sto", "electromyography.sto", "id_walk.sto"]
        .map(data)
        .to_vec();
    recorded.mapping = example("fit_mapping.toml");
    let e = load(&recorded).unwrap_err().to_string();
    assert!(
        e.contains("drive = force") && e.contains("joint or length"),
        "{e}"
    );
    // a window outside the record
    recorded.parameters = Some(example("emg_joint.start.toml"));
    recorded.windows = vec![(3.0, 4.0)];
    let problem = load(&recorded).unwrap();
    let e = fit(&problem, &Options::default()).unwrap_err().to_string();
    assert!(e.contains("--window 3:4"), "{e}");
    // a jump in an input (its row at 1 s given twice): the fit's inputs are lines
    let text = std::fs::read_to_string(data("electromyography.sto")).expect("the EMG");
    let row = text
        .lines()
        .find(|l| l.starts_with("1.000000000000000000e+00"))
        .expect("a row at 1 s");
    let text = text
        .replace("nRows=4780", "nRows=4781")
        .replacen(row, &format!("{row}\n{row}"), 1);
    let temp = tempfile::tempdir().expect("temp dir");
    let jumps = temp.path().join("electromyography.sto");
    std::fs::write(&jumps, text).expect("written");
    let mut jumped = recorded.clone();
    jumped.inputs[1] = jumps;
    let e = load(&jumped).unwrap_err().to_string();
    assert!(
        e.contains("electromyography.sto column") && e.contains("two rows at t = 1 s"),
        "{e}"
    );
    // the geometry of the joint drive is the FMU's
    assert!(matches!(
        problem.kinematics,
        Kinematics::Joint {
            geometry: Geometry::Gait2354,
            ..
        }
    ));
}

/// The intervals are of the right size: over 40 noise seeds each 95 % interval holds
/// the truth 34 times or more (binomial: 38 expected, P(≤ 33) = 0.3 %), and the errors
/// in standard errors have a standard deviation of 0.75–1.25 (measured: 39, 38, 37 of
/// 40; 0.89, 1.03, 0.98).
#[test]
fn coverage_of_the_intervals_over_forty_seeds() {
    let mut inside = [0; 3];
    let mut z = [Vec::new(), Vec::new(), Vec::new()];
    for seed in 100..140 {
        let mut problem = synthetic(bursts);
        let clean = problem.simulate(&TRUTH).unwrap();
        problem.reference = clean
            .iter()
            .zip(noise(seed, clean.len(), 10.0))
            .map(|(y, e)| y + e)
            .collect();
        let f = fit(&problem, &Options::default()).unwrap();
        for (k, p) in Parameter::ALL.into_iter().enumerate() {
            let e = estimate(&f, p);
            let truth = TRUTH.get(p);
            if e.ci95[0].unwrap() <= truth && truth <= e.ci95[1].unwrap() {
                inside[k] += 1;
            }
            z[k].push((e.value - truth) / e.standard_error.unwrap());
        }
    }
    for (k, p) in Parameter::ALL.into_iter().enumerate() {
        let n = z[k].len() as f64;
        let mean = z[k].iter().sum::<f64>() / n;
        let sd = (z[k].iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        println!(
            "{}: {} of 40 inside; (estimate − truth)/se: mean {mean:.2}, sd {sd:.2}",
            p.variable(),
            inside[k]
        );
        assert!(inside[k] >= 34, "{p:?}: {} of 40", inside[k]);
        assert!((0.75..=1.25).contains(&sd), "{p:?}: sd {sd}");
        assert!(mean.abs() < 0.5, "{p:?}: mean {mean}");
    }
}

/// The length drive too: a CSV of x1, the excitation bursts and a target, through
/// [`load`] (mapping, parameter file, the FMU's start values for the rest) and through
/// `harness run` of the same files.
#[test]
fn the_length_drives_simulation_is_the_fmus_harness_run_too() {
    let dir = common::fmu_dir();
    let files = tempfile::tempdir().unwrap();
    let problem = synthetic(bursts);
    let mut csv = String::from("time,x1_mm,u,force_N\n");
    let Kinematics::Length { x1 } = &problem.kinematics else {
        unreachable!()
    };
    for ((t, x), u) in problem.time.iter().zip(x1).zip(&problem.excitation) {
        csv += &format!("{t},{},{u},500\n", 1e3 * x);
    }
    let trial = files.path().join("trial.csv");
    std::fs::write(&trial, csv).unwrap();
    let mapping = files.path().join("mapping.toml");
    let inputs = "[columns]\n\"mtu.lengthChange\" = { column = \"x1_mm\", scale = 0.001 }\n\
                  \"muscle.excitation\" = \"u\"\n";
    std::fs::write(
        &mapping,
        format!("{inputs}\"tendon.force\" = \"force_N\"\n"),
    )
    .unwrap();
    let run_mapping = files.path().join("run_mapping.toml");
    std::fs::write(&run_mapping, inputs).unwrap();
    let parameters = files.path().join("parameters.toml");
    std::fs::write(
        &parameters,
        "drive = \"length\"\nmuscle.activeForceSource = \"excitation\"\nmuscle.maxForce = 3000\n\
         muscle.activationTime = 0.015\nmuscle.deactivationTime = 0.06\ntendon.k1 = 150000\n",
    )
    .unwrap();
    let loaded = load(&Recorded {
        fmu: dir.path().to_path_buf(),
        inputs: vec![trial.clone()],
        mapping,
        parameters: Some(parameters.clone()),
        estimate: vec![Parameter::MaxForce],
        windows: Vec::new(),
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.unit.tendon.k1, 150_000.0);
    assert_eq!(loaded.unit.muscle.b, UNIT.muscle.b, "the FMU's start value");
    assert_eq!(loaded.start, TRUTH);
    assert!(loaded.reference.iter().all(|&f| f == 500.0));
    let mut config = RunConfig::new(dir.path().to_path_buf());
    config.inputs = vec![trial];
    config.mapping = Some(run_mapping);
    config.settings = Setting::read_file(&parameters).unwrap();
    let result = run(&config).unwrap_or_else(|e| panic!("{e}"));
    let fmu_force = result.output("tendon.force").unwrap();
    let fitted = loaded.simulate(&loaded.start).unwrap();
    let scale = fmu_force.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let worst = fitted
        .iter()
        .zip(fmu_force)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("length drive: max |fit − FMU| = {worst:.3e} (peak {scale:.1})");
    assert!(scale > 1000.0, "{scale}");
    assert!(worst <= 1e-9 * scale, "{worst} of {scale}");
}
