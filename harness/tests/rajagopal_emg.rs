//! EMG-driven against inverse dynamics on the Rajagopal walk (issue 13, part 3), through the
//! FMU's C ABI with the run files of `examples/rajagopal-walk/`:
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
//! golden-section search over FMU runs, and checked to be a minimum.
//!
//! Measured (release build; the bounds below are these figures with their margins):
//!
//! | stance | ID peak, N (s) | EMG peak at F_max = 10 885 N, N (s) | r | LS F_max, N | EMG peak at LS F_max, N (s) | r | RMS, N |
//! |---|---|---|---|---|---|---|---|
//! | 0.450–1.003 s | 2890 (0.845) | 6804 (0.829) | 0.981 | 4335 | 3110 (0.824) | 0.925 | 461 |
//! | 1.426–1.799 s | 989 (1.799, still rising) | 3112 (1.799) | 0.969 | 2627 | 1151 (1.799) | 0.925 | 144 |
//!
//! The LS F_max is 0.40 and 0.24 of the triceps surae's 10 885 N (0.92 and 0.56 of the
//! gastrocnemii's 4691 N). A larger F_max keeps the tendon taut longer, so the shape agrees
//! better (r 0.98) while the amplitude is 2.4 times too large: amplitude and shape pull
//! F_max apart, the sign of a model that is slack where the leg is loaded.
//!
//! The CSV of the curves and their plot are written to `target/tmp/rajagopal_emg/`
//! (`cargo test --release -p harness --test rajagopal_emg -- --nocapture` prints the table).

use achilles_model::joint::med_gas_r::{ANKLE_RANGE, KNEE_RANGE};
use harness::compare::pearson;
use harness::plot::{Chart, Series, Span, RIGHT};
use harness::recordings::{Mapping, Recording};
use harness::run::{run, RunConfig, Setting};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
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

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn data(name: &str) -> PathBuf {
    root().join("data/opensim-rajagopal-emg").join(name)
}

fn example(name: &str) -> PathBuf {
    root().join("examples/rajagopal-walk").join(name)
}

/// A run of `fmu` with the recordings `inputs` and the example's `kind` files (mapping and
/// start values), then the `extra` settings.
fn walk(fmu: &Path, inputs: &[&str], kind: &str, extra: &[Setting]) -> harness::run::RunResult {
    let mut config = RunConfig::new(fmu.to_path_buf());
    config.inputs = inputs.iter().map(|f| data(f)).collect();
    config.mapping = Some(example(&format!("{kind}_mapping.toml")));
    config.settings = Setting::read_file(&example(&format!("{kind}.start.toml")))
        .unwrap_or_else(|e| panic!("{e}"));
    config.settings.extend_from_slice(extra);
    run(&config).unwrap_or_else(|e| panic!("{e}"))
}

fn force(result: &harness::run::RunResult) -> Vec<f64> {
    result
        .output("tendon.force")
        .expect("tendon.force")
        .to_vec()
}

/// The samples of `time` in [start, end].
fn window(time: &[f64], (start, end): (f64, f64)) -> std::ops::Range<usize> {
    let first = time.iter().position(|&t| t >= start - 1e-9).unwrap();
    let last = time.iter().rposition(|&t| t <= end + 1e-9).unwrap();
    first..last + 1
}

/// (peak, its time) of `y` over `range`.
fn peak(time: &[f64], y: &[f64], range: std::ops::Range<usize>) -> (f64, f64) {
    range
        .map(|i| (y[i], time[i]))
        .fold(
            (f64::NEG_INFINITY, f64::NAN),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

fn sse(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

/// The F_max in [low, high] minimising `cost` by golden section, to `tol` N.
fn golden(mut low: f64, mut high: f64, tol: f64, mut cost: impl FnMut(f64) -> f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (high - g * (high - low), low + g * (high - low));
    let (mut fc, mut fd) = (cost(c), cost(d));
    while high - low > tol {
        if fc < fd {
            (high, d, fd) = (d, c, fc);
            c = high - g * (high - low);
            fc = cost(c);
        } else {
            (low, c, fc) = (c, d, fd);
            d = low + g * (high - low);
            fd = cost(d);
        }
    }
    (low + high) / 2.0
}

/// What one stance gives.
struct Figures {
    id_peak: (f64, f64),
    prior_peak: (f64, f64),
    prior_r: f64,
    fitted_max_force: f64,
    fitted_peak: (f64, f64),
    fitted_r: f64,
    fitted_rms: f64,
}

fn assert_near(what: &str, value: f64, expected: f64, margin: f64) {
    assert!(
        (value - expected).abs() <= margin,
        "{what}: {value} is not within {margin} of {expected}"
    );
}

#[test]
fn emg_driven_tendon_force_against_opensims_inverse_dynamics_on_the_rajagopal_walk() {
    let dir = common::fmu_dir();
    let fmu = dir.path();
    let triceps_surae = GASMED_R + GASLAT_R + SOLEUS_R;

    let id = walk(fmu, &["id_walk.sto"], "id_force", &[]);
    let time = id.time().to_vec();
    let f_id = force(&id);

    let emg_run = |max_force: f64| {
        let result = walk(
            fmu,
            &["coordinates.sto", "electromyography.sto"],
            "emg_joint",
            &[Setting::real("muscle.maxForce", max_force, "test")],
        );
        assert_eq!(
            result.time(),
            time.as_slice(),
            "both runs on the same 1 ms grid"
        );
        result
    };
    let prior_run = walk(
        fmu,
        &["coordinates.sto", "electromyography.sto"],
        "emg_joint",
        &[],
    );
    assert_eq!(
        prior_run.trajectory.parameter("muscle.maxForce"),
        Some(triceps_surae),
        "the example's F_max is the triceps surae's"
    );
    let prior = force(&prior_run);

    // The mapping's knee sign: with −1 the Rajagopal knee (flexion positive) lands inside
    // the range med_gas_r's polynomial was fitted on (gait2354, flexion negative); with +1
    // it would be up to 1.1 rad outside, where the FMU extrapolates without a word.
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
    let (f0, f1, f2) = (
        force(&emg_run(0.0)),
        force(&emg_run(GASMED_R + GASLAT_R)),
        force(&emg_run(2.0 * (GASMED_R + GASLAT_R))),
    );
    let curvature = (0..time.len())
        .map(|i| (f2[i] - 2.0 * f1[i] + f0[i]).abs())
        .fold(0.0, f64::max);
    println!("max |F(2F) - 2F(F) + F(0)| = {curvature:.1} N (F = gasmed_r + gaslat_r)");
    assert_near("second difference in F_max", curvature, 1525.5, 30.0);

    // A coarse scan of F_max first (the cost need not be unimodal over the whole range),
    // one run per point serving both stances; then golden section per stance between the
    // best point's neighbours.
    let step = 2.0 * triceps_surae / 40.0;
    let scan: Vec<Vec<f64>> = (0..=40).map(|k| force(&emg_run(k as f64 * step))).collect();
    let mut figures = Vec::new();
    let mut fitted_curves = Vec::new();
    for &stance in &STANCES {
        let range = window(&time, stance);
        let stance_sse = |f: &[f64]| sse(&f[range.clone()], &f_id[range.clone()]);
        let cost = |max_force: f64| stance_sse(&force(&emg_run(max_force)));
        let best = (0..scan.len())
            .map(|k| (k, stance_sse(&scan[k])))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
            .0 as f64;
        let fitted = golden((best - 1.0).max(0.0) * step, (best + 1.0) * step, 1.0, cost);
        // A minimum, not an edge of the bracket: 1 % either side costs more.
        let (below, at, above) = (cost(0.99 * fitted), cost(fitted), cost(1.01 * fitted));
        assert!(at < below && at < above, "{below} {at} {above}");
        let f = force(&emg_run(fitted));
        let r = range.clone();
        figures.push(Figures {
            id_peak: peak(&time, &f_id, r.clone()),
            prior_peak: peak(&time, &prior, r.clone()),
            prior_r: pearson(&prior[r.clone()], &f_id[r.clone()]),
            fitted_max_force: fitted,
            fitted_peak: peak(&time, &f, r.clone()),
            fitted_r: pearson(&f[r.clone()], &f_id[r.clone()]),
            fitted_rms: (sse(&f[r.clone()], &f_id[r.clone()]) / r.len() as f64).sqrt(),
        });
        fitted_curves.push(f);
    }

    let mut table = String::from(
        "| stance | ID peak, N (s) | EMG peak at a priori F_max, N (s) | r | LS F_max, N | \
         EMG peak at LS F_max, N (s) | r | RMS, N |\n|---|---|---|---|---|---|---|---|\n",
    );
    for (s, f) in STANCES.iter().zip(&figures) {
        writeln!(
            table,
            "| {:.3}–{:.3} s | {:.0} ({:.3}) | {:.0} ({:.3}) | {:.3} | {:.0} | {:.0} ({:.3}) | {:.3} | {:.0} |",
            s.0, s.1, f.id_peak.0, f.id_peak.1, f.prior_peak.0, f.prior_peak.1, f.prior_r,
            f.fitted_max_force, f.fitted_peak.0, f.fitted_peak.1, f.fitted_r, f.fitted_rms
        )
        .unwrap();
    }
    writeln!(
        table,
        "\nRajagopal max_isometric_force: gasmed_r {GASMED_R:.0} N, gaslat_r {GASLAT_R:.0} N, \
         soleus_r {SOLEUS_R:.0} N; gastrocnemii {:.0} N, triceps surae {triceps_surae:.0} N \
         (the a priori F_max); LS F_max / triceps surae: {}",
        GASMED_R + GASLAT_R,
        figures
            .iter()
            .map(|f| format!("{:.2}", f.fitted_max_force / triceps_surae))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .unwrap();
    println!("{table}");

    // The curves and their plot, for a reader to look at.
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rajagopal_emg");
    std::fs::create_dir_all(&out).unwrap();
    let activation = prior_run.output("muscle.activation").unwrap();
    let mut csv = String::from(
        "time,tendon_force_id_N,tendon_force_emg_prior_N,tendon_force_emg_ls_stance1_N,\
         tendon_force_emg_ls_stance2_N,activation\n",
    );
    for i in 0..time.len() {
        writeln!(
            csv,
            "{},{},{},{},{},{}",
            time[i], f_id[i], prior[i], fitted_curves[0][i], fitted_curves[1][i], activation[i]
        )
        .unwrap();
    }
    std::fs::write(out.join("tendon_force.csv"), csv).unwrap();
    std::fs::write(out.join("comparison.md"), &table).unwrap();
    let prior_name = format!("EMG-driven, F_max = {triceps_surae:.0} N (triceps surae)");
    let fitted_name = format!(
        "EMG-driven, F_max = {:.0} N (LS, first stance)",
        figures[0].fitted_max_force
    );
    let series = [
        Series {
            name: "ID-driven, -M/0.05 m (OpenSim ID)",
            x: &time,
            y: &f_id,
            dashed: true,
        },
        Series {
            name: &prior_name,
            x: &time,
            y: &prior,
            dashed: false,
        },
        Series {
            name: &fitted_name,
            x: &time,
            y: &fitted_curves[0],
            dashed: false,
        },
    ];
    let spans = STANCES.map(|(start, end)| Span {
        name: "right stance",
        start,
        end,
        colour: Some(RIGHT),
    });
    let png = Chart::new(
        "Rajagopal walk: Achilles tendon force, ID-driven and EMG-driven",
        "time, s",
        "tendon force, N",
        &series,
    )
    .spans(&spans)
    .draw(&out.join("tendon_force.svg"))
    .unwrap();
    println!(
        "wrote {} and {}",
        out.join("tendon_force.csv").display(),
        png.display()
    );

    // The measured figures, with their margins: peaks ±2 % (timing ±5 ms), r ±0.01,
    // LS F_max ±2 %, RMS ±5 %. OpenSim's ID peak is the data: exact to the newton.
    let expected = [
        // id peak, prior peak, prior r, LS F_max, fitted peak, fitted r, RMS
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
    for (f, e) in figures.iter().zip(expected) {
        assert_near("ID peak", f.id_peak.0, e.0 .0, 1.0);
        assert_near("ID peak time", f.id_peak.1, e.0 .1, 1e-9);
        assert_near("a priori EMG peak", f.prior_peak.0, e.1 .0, 0.02 * e.1 .0);
        assert_near("a priori EMG peak time", f.prior_peak.1, e.1 .1, 0.005);
        assert_near("a priori r", f.prior_r, e.2, 0.01);
        assert_near("LS F_max", f.fitted_max_force, e.3, 0.02 * e.3);
        assert_near("fitted EMG peak", f.fitted_peak.0, e.4 .0, 0.02 * e.4 .0);
        assert_near("fitted EMG peak time", f.fitted_peak.1, e.4 .1, 0.005);
        assert_near("fitted r", f.fitted_r, e.5, 0.01);
        assert_near("fitted RMS", f.fitted_rms, e.6, 0.05 * e.6);
    }
    // The independent part: the ID-driven force is OpenSim's moment over the lever, 0 N
    // where the moment dorsiflexes.
    let m_peak = 144.51897628;
    assert_near(
        "ID peak = 144.519 N·m / r",
        figures[0].id_peak.0,
        m_peak / MOMENT_ARM_M,
        1e-6,
    );
}
