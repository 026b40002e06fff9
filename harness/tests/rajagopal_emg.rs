//! EMG-driven against inverse dynamics on the Rajagopal walk (issue 13, part 3): what
//! `harness versus examples/rajagopal-walk/comparison.toml` computes ([`harness::versus`]),
//! through the FMU's C ABI with the run files of `examples/rajagopal-walk/`:
//!
//! - ID-driven: `drive = force`, `tendon.forceIn` = −`ankle_angle_r_moment` / 0.05 m
//!   (`id_walk.sto`, OpenSim's inverse dynamics);
//! - EMG-driven: `drive = joint`, `mtu.geometry = gait2354`, the IK ankle and knee angles
//!   (`coordinates.sto`), `muscle.excitation` = the `gastrocnemius` envelope
//!   (`electromyography.sto`), the lumped unit standing for the triceps surae, F_max a priori
//!   gasmed_r + gaslat_r + soleus_r of `subject_walk_scaled.osim`.
//!
//! Per right stance inside the coordinates' 0.45–1.799 s (stances from the GRF: 0.2815–1.003 s
//! and 1.426–2.146 s): both tendon forces' peaks and times, Pearson r, and the least-squares
//! `muscle.maxForce`. F_AT is not affine in F_max here (the tendon is slack where x1 − x2 < 0,
//! most of swing and part of stance), which the test measures, so the LS F_max is found by a
//! scan and a golden section over FMU runs, and checked to be a minimum. The same for the
//! ankle moment: the EMG-driven −`tendon.ankleMoment` (r·F_AT with gait2354's moment arm,
//! 45–53 mm) against OpenSim's −`ankle_angle_r_moment`, free of the ID-driven force's one
//! moment arm (0.05 m).
//!
//! Measured (release build; the bounds below are these figures with their margins):
//!
//! | stance | ID peak, N (s) | EMG peak at F_max = 10 885 N, N (s) | r | LS F_max, N | EMG peak at LS F_max, N (s) | r | RMS, N |
//! |---|---|---|---|---|---|---|---|
//! | 0.450–1.003 s | 2890 (0.845) | 6804 (0.829) | 0.981 | 4335 | 3110 (0.824) | 0.925 | 461 |
//! | 1.426–1.799 s | 989 (1.799, still rising) | 3112 (1.799) | 0.969 | 2627 | 1151 (1.799) | 0.925 | 144 |
//!
//! | stance | ID moment peak, N·m (s) | EMG peak at F_max = 10 885 N, N·m (s) | r | LS F_max, N | EMG peak at LS F_max, N·m (s) | r | RMS, N·m |
//! |---|---|---|---|---|---|---|---|
//! | 0.450–1.003 s | 144.5 (0.845) | 310.6 (0.827) | 0.980 | 4804 | 154.2 (0.822) | 0.929 | 22.1 |
//! | 1.426–1.799 s | 49.4 (1.799, still rising) | 149.8 (1.799) | 0.931 | 2775 | 57.1 (1.799) | 0.877 | 9.6 |
//!
//! The LS F_max is 0.40 and 0.24 of the triceps surae's 10 885 N (0.92 and 0.56 of the
//! gastrocnemii's 4691 N). A larger F_max keeps the tendon taut longer, so the shape agrees
//! better (r 0.98) while the amplitude is 2.4 times too large: amplitude and shape pull
//! F_max apart, the sign of a model that is slack where the leg is loaded. Fitted to the
//! moment, F_max is 11 % and 6 % larger: gait2354's moment arm is below 0.05 m over most of
//! the loaded stance.
//!
//! The files of `harness versus` are written to `target/tmp/rajagopal_emg/`
//! (`cargo test --release -p harness --test rajagopal_emg -- --nocapture` prints the tables).

use achilles_model::joint::med_gas_r::{ANKLE_RANGE, KNEE_RANGE};
use harness::plot::Plots;
use harness::recordings::{Mapping, Recording};
use harness::run::Setting;
use harness::versus::{self, Fit, Pair, Spec};
use std::path::{Path, PathBuf};
use std::process::Command;
mod common;

/// Rajagopal 2016 as scaled for example3DWalking: `max_isometric_force`, N, as the .osim
/// writes them.
#[allow(clippy::excessive_precision)]
const GASMED_R: f64 = 3115.5147540983598;
#[allow(clippy::excessive_precision)]
const GASLAT_R: f64 = 1575.0590163934401;
#[allow(clippy::excessive_precision)]
const SOLEUS_R: f64 = 6194.8426229508204;
/// The moment arm the ID-driven run divides by (`tendon.momentArm`, the mapping's −20 1/m).
const MOMENT_ARM_M: f64 = 0.05;

/// The right stances as far as the coordinates and the ID cover them, s.
const STANCES: [(f64, f64); 2] = [(0.45, 1.003), (1.426, 1.799)];

use common::{rajagopal_data as data, rajagopal_example as example, root};

fn assert_near(what: &str, value: f64, expected: f64, margin: f64) {
    assert!(
        (value - expected).abs() <= margin,
        "{what}: {value} is not within {margin} of {expected}"
    );
}

/// A stance's figures, measured: (reference peak, its time), (a priori peak, time),
/// a priori r, LS F_max, (fitted peak, time), fitted r, fitted RMS.
type Expected = ((f64, f64), (f64, f64), f64, f64, (f64, f64), f64, f64);

/// `fit` against `expected` with the margins: peaks ±2 % (timing ±5 ms), r ±0.01, LS F_max
/// ±2 %, RMS ±5 %; the reference peak is the data, exact to `reference_margin`.
fn check(what: &str, fit: &Fit, e: Expected, reference_margin: f64) {
    let name = |figure: &str| format!("{what}: {figure}");
    assert_near(
        &name("reference peak"),
        fit.reference_peak.value,
        e.0 .0,
        reference_margin,
    );
    assert_near(
        &name("reference peak time"),
        fit.reference_peak.time,
        e.0 .1,
        1e-9,
    );
    let peak = |figure: &str, value: f64, expected: f64| {
        assert_near(&name(figure), value, expected, 0.02 * expected)
    };
    peak("a priori EMG peak", fit.prior_peak.value, e.1 .0);
    assert_near(
        &name("a priori EMG peak time"),
        fit.prior_peak.time,
        e.1 .1,
        0.005,
    );
    assert_near(&name("a priori r"), fit.prior_r, e.2, 0.01);
    peak("LS F_max", fit.max_force, e.3);
    assert!(
        fit.minimum,
        "{what}: the LS F_max {} is not a minimum",
        fit.max_force
    );
    peak("fitted EMG peak", fit.fitted_peak.value, e.4 .0);
    assert_near(
        &name("fitted EMG peak time"),
        fit.fitted_peak.time,
        e.4 .1,
        0.005,
    );
    assert_near(&name("fitted r"), fit.fitted_r, e.5, 0.01);
    assert_near(&name("fitted RMS"), fit.fitted_rms, e.6, 0.05 * e.6);
}

#[test]
fn emg_driven_tendon_force_and_ankle_moment_against_opensims_inverse_dynamics_on_the_rajagopal_walk(
) {
    let dir = common::fmu_dir();
    let fmu = dir.path();
    let triceps_surae = GASMED_R + GASLAT_R + SOLEUS_R;
    let spec = Spec::read(&example("comparison.toml")).unwrap();
    assert_eq!(spec.stances, STANCES);

    // The mapping's knee sign: with −1 the Rajagopal knee (flexion positive) lands inside
    // the range med_gas_r's polynomial was fitted on (gait2354, flexion negative); with +1
    // it would be up to 1.1 rad outside, where the FMU extrapolates (and warns).
    let mapping = Mapping::read(&example("emg_joint_mapping.toml")).unwrap();
    let coordinates = Recording::read(&data("coordinates.sto")).unwrap();
    for (input, (low, high)) in [("ankle.angle", ANKLE_RANGE), ("knee.angle", KNEE_RANGE)] {
        let entry = mapping.get(input).unwrap();
        let values = coordinates.column(&entry.column).unwrap();
        for &v in values {
            let angle = entry.convert(v);
            assert!(
                (low..=high).contains(&angle),
                "{input} = {angle} rad outside {low}..{high}"
            );
        }
    }

    // Affine in F_max would make F(2F) − 2F(F) + F(0) vanish; the slack tendon keeps it
    // far from zero, so the LS F_max cannot come from two runs.
    let pair = Pair::new(&spec, fmu).unwrap();
    let force = |max_force: f64| {
        pair.emg(max_force, false)
            .unwrap()
            .output("tendon.force")
            .unwrap()
            .to_vec()
    };
    let (f0, f1, f2) = (
        force(0.0),
        force(GASMED_R + GASLAT_R),
        force(2.0 * (GASMED_R + GASLAT_R)),
    );
    let curvature = (0..f0.len())
        .map(|i| (f2[i] - 2.0 * f1[i] + f0[i]).abs())
        .fold(0.0, f64::max);
    println!("max |F(2F) - 2F(F) + F(0)| = {curvature:.1} N (F = gasmed_r + gaslat_r)");
    assert_near("second difference in F_max", curvature, 1525.5, 30.0);

    let outcome = versus::compare(&spec, fmu, false).unwrap();
    // The .osim read gives the forces typed in above, and the example's start values the
    // same sum (what a plain `harness run` of the EMG-driven files uses).
    assert_eq!(outcome.prior_max_force, triceps_surae);
    let start = Setting::read_file(&example("emg_joint.start.toml")).unwrap();
    let written = start.iter().find(|s| s.name == "muscle.maxForce").unwrap();
    assert_eq!(written.value.parse::<f64>().unwrap(), triceps_surae);

    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rajagopal_emg");
    let files = versus::report::write(&outcome, &out, Plots::SvgAndPng).unwrap();
    print!("{}", versus::report::summary_text(&outcome));
    println!(
        "{}",
        std::fs::read_to_string(out.join("comparison.md")).unwrap()
    );
    for name in [
        "curves.csv",
        "comparison.md",
        "comparison.json",
        "tendon_force.svg",
        "tendon_force.png",
        "ankle_moment.svg",
        "ankle_moment.png",
    ] {
        assert!(files.contains(&out.join(name)), "{name} not in {files:?}");
    }
    let csv = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 1350,
        "a header and the 1 ms grid 0.45–1.799 s"
    );

    let force_expected: [Expected; 2] = [
        (
            (2890.4, 0.845),
            (6803.7, 0.829),
            0.981,
            4335.0,
            (3110.0, 0.824),
            0.925,
            461.0,
        ),
        (
            (989.0, 1.799),
            (3112.0, 1.799),
            0.969,
            2627.0,
            (1151.0, 1.799),
            0.925,
            144.0,
        ),
    ];
    let moment_expected: [Expected; 2] = [
        (
            (144.519, 0.845),
            (310.6, 0.827),
            0.980,
            4804.0,
            (154.2, 0.822),
            0.929,
            22.1,
        ),
        (
            (49.449, 1.799),
            (149.8, 1.799),
            0.931,
            2775.0,
            (57.1, 1.799),
            0.877,
            9.58,
        ),
    ];
    for (k, stance) in outcome.stances.iter().enumerate() {
        check(
            &format!("stance {} force", k + 1),
            &stance.force,
            force_expected[k],
            1.0,
        );
        let moment = stance.moment.as_ref().expect("the spec has [moment]");
        check(
            &format!("stance {} moment", k + 1),
            moment,
            moment_expected[k],
            1e-3,
        );
        // gait2354's med_gas_r moment arm over the stance, which the ID-driven force
        // replaces by 0.05 m
        let (low, high) = stance.lever_arm;
        assert!(
            (0.045..=0.0535).contains(&low) && (0.045..=0.0535).contains(&high),
            "stance {}: moment arm {low}–{high} m",
            k + 1
        );
    }

    // The independent part: the reference moment is OpenSim's ID itself (read here
    // straight from id_walk.sto), and the ID-driven force its moment over the lever.
    let id = Recording::read(&data("id_walk.sto")).unwrap();
    let moment = id.column("ankle_angle_r_moment").unwrap();
    for (k, &(start, end)) in STANCES.iter().enumerate() {
        let plantarflexing = (0..id.time.len())
            .filter(|&i| id.time[i] >= start - 1e-9 && id.time[i] <= end + 1e-9)
            .map(|i| -moment[i])
            .fold(f64::NEG_INFINITY, f64::max);
        let stance = &outcome.stances[k];
        assert_eq!(
            stance.moment.as_ref().unwrap().reference_peak.value,
            plantarflexing
        );
        assert_near(
            "ID force peak = ID moment peak / r",
            stance.force.reference_peak.value,
            plantarflexing / MOMENT_ARM_M,
            1e-6,
        );
    }
    assert_near(
        "ID peak = 144.519 N·m / r",
        outcome.stances[0].force.reference_peak.value,
        144.51897628 / MOMENT_ARM_M,
        1e-6,
    );
}

/// `harness versus SPEC` from an unrelated working directory.
fn versus_cli(spec: &Path) -> (Option<i32>, String) {
    let cwd = tempfile::TempDir::new().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(cwd.path())
        .arg("versus")
        .arg(spec)
        .arg("--out")
        .arg(cwd.path().join("out"))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The example spec with `edit` applied, in a folder of its own (its data paths made
/// absolute; the errors tested come before any run file is read).
fn edited_spec(name: &str, edit: impl Fn(String) -> String) -> (tempfile::TempDir, PathBuf) {
    let text = std::fs::read_to_string(example("comparison.toml")).unwrap();
    let edited = edit(text.clone());
    assert_ne!(edited, text, "the edit changed nothing");
    let edited = edited.replace(
        "\"../../data/",
        &format!("\"{}/", root().join("data").display()),
    );
    let dir = tempfile::TempDir::new().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, edited).unwrap();
    (dir, path)
}

#[test]
fn a_bad_spec_is_refused_naming_the_file_the_key_or_the_muscle() {
    let (_dir, missing) = edited_spec("missing.toml", |t| {
        t.replace(
            "inputs = [\n    \"../../data/opensim-rajagopal-emg/coordinates.sto\",\n    \
             \"../../data/opensim-rajagopal-emg/electromyography.sto\",\n]\n",
            "",
        )
    });
    let (code, stderr) = versus_cli(&missing);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("{}: missing key emg.inputs", missing.display())),
        "{stderr}"
    );

    let (_dir, unknown) = edited_spec("unknown.toml", |t| {
        t.replace("\"soleus_r\"", "\"soleus_l2\"")
    });
    let (code, stderr) = versus_cli(&unknown);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("{}: max_force: ", unknown.display()))
            && stderr.contains("subject_walk_scaled.osim: no muscle named 'soleus_l2'"),
        "{stderr}"
    );
    assert!(stderr.contains("did you mean soleus_l"), "{stderr}");

    let (_dir, typo) = edited_spec("typo.toml", |t| {
        t.replace("scan_steps = 40", "scan_step = 40")
    });
    let (code, stderr) = versus_cli(&typo);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("unknown key max_force.scan_step (expected max_force.osim"),
        "{stderr}"
    );
}

/// The same comparison with OpenSim's activation dynamics (`comparison_opensim.toml`:
/// τ scaled by 0.5 + 1.5a, a ≥ a_min = 0.01, a(0) = a_min), the form Rajagopal's
/// gastrocnemii are simulated with in OpenSim. Measured: the LS F_max moves by +4 % / −1 %
/// and the fitted r by −0.013 / +0.004 from the constant-τ form's (4335 / 2627 N, 0.925 /
/// 0.925): at a 6 Hz envelope the form of the activation dynamics matters far less than
/// the lumped unit's slack and its one path.
#[test]
fn with_opensims_activation_dynamics_the_figures_move_little() {
    let dir = common::fmu_dir();
    let fmu = dir.path();
    let spec = Spec::read(&example("comparison_opensim.toml")).unwrap();
    let constant = Spec::read(&example("comparison.toml")).unwrap();
    assert_eq!(spec.stances, constant.stances);
    let start = Setting::read_file(&example("emg_joint_opensim.start.toml")).unwrap();
    let value = |name: &str| {
        start
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.value.clone())
    };
    assert_eq!(
        value("muscle.activationDynamics").as_deref(),
        Some("openSim")
    );
    let osim = std::fs::read_to_string(data("subject_walk_scaled.osim")).unwrap();
    assert!(
        osim.contains("<minimum_activation>0.01</minimum_activation>"),
        "the .osim's gastrocnemii hold a >= 0.01"
    );
    assert_eq!(value("muscle.minimumActivation").as_deref(), Some("0.01"));

    let outcome = versus::compare(&spec, fmu, false).unwrap();
    print!("{}", versus::report::summary_text(&outcome));
    let force_expected: [Expected; 2] = [
        (
            (2890.4, 0.845),
            (6548.6, 0.826),
            0.972,
            4525.7,
            (3116.9, 0.822),
            0.912,
            482.4,
        ),
        (
            (989.0, 1.799),
            (3121.1, 1.799),
            0.972,
            2600.5,
            (1147.3, 1.799),
            0.929,
            140.6,
        ),
    ];
    let moment_expected: [Expected; 2] = [
        (
            (144.519, 0.845),
            (299.24, 0.824),
            0.970,
            5004.6,
            (154.41, 0.820),
            0.916,
            23.28,
        ),
        (
            (49.449, 1.799),
            (150.23, 1.799),
            0.936,
            2744.5,
            (56.89, 1.799),
            0.881,
            9.47,
        ),
    ];
    for (k, stance) in outcome.stances.iter().enumerate() {
        check(
            &format!("openSim form, stance {} force", k + 1),
            &stance.force,
            force_expected[k],
            1.0,
        );
        check(
            &format!("openSim form, stance {} moment", k + 1),
            stance.moment.as_ref().expect("the spec has [moment]"),
            moment_expected[k],
            1e-3,
        );
    }
}
