//! The EMG pipeline (`harness::signal::{Sos, emg_envelope}`, `harness emg`) against closed
//! forms: the bilinear Butterworth magnitudes (1/√2 per pass at a cutoff, so 1/2 after the
//! forward-backward run, at zero phase), DC gains, the rectified sine's mean 2/π; its errors;
//! and an envelope column fed to an FMU input through `harness run`'s mapping.
//! (The cross-check against scipy on walk.c3d is tests/python/test_emg.py.)

mod common;
use harness::emg::{run as emg_run, EmgConfig};
use harness::run::{run, RunConfig, Setting};
use harness::signal::{
    emg_envelope, rectify, Band, EmgOptions, Normalisation, SignalError, Sos, MAX_ORDER,
};
use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::fs;
use tempfile::TempDir;

/// The bilinear Butterworth's |H|² at `f`: 1/(1 + (Ω/Ωc)^2N) with Ω = tan(π f/fs) for a
/// low-pass; for a band-pass Ω/Ωc becomes (Ω² − Ω_lo·Ω_hi)/(Ω·(Ω_hi − Ω_lo)).
fn butterworth_power(order: usize, band: Band, fs: f64, f: f64) -> f64 {
    let w = |f: f64| (PI * f / fs).tan();
    let ratio = match band {
        Band::Lowpass(fc) => w(f) / w(fc),
        Band::Bandpass(lo, hi) => (w(f).powi(2) - w(lo) * w(hi)) / (w(f) * (w(hi) - w(lo))),
    };
    1.0 / (1.0 + ratio.powi(2 * order as i32))
}

#[test]
fn designs_have_the_butterworth_magnitude_at_every_frequency() {
    let fs = 2000.0;
    let cases = [
        (1, Band::Lowpass(6.0)),
        (4, Band::Lowpass(6.0)),
        (5, Band::Lowpass(5.0)),
        (8, Band::Lowpass(300.0)),
        (1, Band::Bandpass(20.0, 450.0)),
        (4, Band::Bandpass(20.0, 450.0)),
        (5, Band::Bandpass(20.0, 450.0)),
        (6, Band::Bandpass(80.0, 120.0)),
        // odd orders: the real prototype pole gives two real band-pass poles (wide band)
        // or a conjugate pair (narrow band)
        (3, Band::Bandpass(80.0, 120.0)),
    ];
    for (order, band) in cases {
        let sos = Sos::butterworth(order, band, fs).expect("a valid design");
        let poles = match band {
            Band::Lowpass(_) => order,
            Band::Bandpass(..) => 2 * order,
        };
        assert_eq!(sos.poles(), poles);
        assert_eq!(sos.padding(), 3 * (poles + 1), "scipy's default padlen");
        let mut worst: f64 = 0.0;
        for k in 1..200 {
            let f = k as f64 * 5.0 - 0.5; // 4.5 .. 994.5 Hz
            let expected = butterworth_power(order, band, fs, f);
            let got = sos.response(f).norm_sqr();
            worst = worst.max((got - expected).abs());
        }
        println!("{order} {band:?}: largest |H|² error {worst:.1e}");
        assert!(worst < 1e-12, "{order} {band:?}: |H|² off by {worst}");
        // −3 dB per pass at each edge
        let edges = match band {
            Band::Lowpass(fc) => vec![fc],
            Band::Bandpass(lo, hi) => vec![lo, hi],
        };
        for f in edges {
            let gain = sos.response(f).norm();
            assert!(
                (gain - FRAC_1_SQRT_2).abs() < 1e-12,
                "{band:?} at {f} Hz: {gain}"
            );
        }
    }
}

#[test]
fn filtfilt_gives_half_the_amplitude_at_a_cutoff_with_no_phase_shift() {
    let fs = 1000.0;
    let n = 20_000;
    for (order, band, f, expected) in [
        (4, Band::Lowpass(6.0), 6.0, 0.5),
        (5, Band::Lowpass(5.0), 5.0, 0.5),
        (4, Band::Bandpass(20.0, 450.0), 20.0, 0.5),
        (4, Band::Bandpass(20.0, 450.0), 450.0, 0.5),
        // the band-pass's centre, √(tan·tan) pre-warped: gain 1
        (
            4,
            Band::Bandpass(20.0, 450.0),
            1000.0 / PI * ((PI * 0.02).tan() * (PI * 0.45).tan()).sqrt().atan(),
            1.0,
        ),
    ] {
        let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
        let x: Vec<f64> = t.iter().map(|&t| (2.0 * PI * f * t).sin()).collect();
        let y = Sos::butterworth(order, band, fs)
            .expect("design")
            .filtfilt(&x)
            .expect("filtered");
        let (amplitude, phase) = test_support::sine_fit(&t, &y, f, 5000..15_000);
        println!("{order} {band:?} at {f:.3} Hz: amplitude {amplitude:.12}, phase {phase:.1e} rad");
        assert!(
            (amplitude - expected).abs() < 1e-9,
            "{band:?} at {f} Hz: {amplitude}"
        );
        assert!(phase.abs() < 1e-9, "{band:?} at {f} Hz: phase {phase} rad");
    }
}

#[test]
fn dc_passes_the_low_pass_exactly_and_not_the_band_pass() {
    let x = vec![3.25; 500];
    let low = Sos::butterworth(5, Band::Lowpass(5.0), 1000.0).expect("design");
    let y = low.filtfilt(&x).expect("filtered");
    let worst = y.iter().map(|v| (v - 3.25).abs()).fold(0.0, f64::max);
    assert!(
        worst < 1e-12,
        "a constant through the low-pass: off by {worst}"
    );
    let band = Sos::butterworth(4, Band::Bandpass(20.0, 450.0), 1000.0).expect("design");
    let y = band.filtfilt(&x).expect("filtered");
    let worst = y.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(
        worst < 1e-12,
        "a constant through the band-pass: {worst} left"
    );
    assert_eq!(low.response(0.0).norm(), 1.0);
    assert!(band.response(0.0).norm() < 1e-15);
}

#[test]
fn the_envelope_of_a_rectified_sine_is_two_over_pi_of_its_amplitude() {
    // 10 kHz and a carrier that is no simple fraction of it, so the samples of |sin| average
    // to its continuous mean 2/π
    let fs = 10_000.0;
    let amplitude = 0.004; // V
    let x: Vec<f64> = (0..30_000)
        .map(|k| amplitude * (2.0 * PI * 97.3 * k as f64 / fs).sin())
        .collect();
    assert!(rectify(&[-1.5, 0.0, 2.0]) == vec![1.5, 0.0, 2.0]);
    let raw = emg_envelope(&x, fs, &EmgOptions::default()).expect("envelope");
    // 1 s from the ends: their transient decays with the slowest pole of the 6 Hz low-pass,
    // exp(−2π·6·sin(π/8)·t) = exp(−14.4·t), 7e-4 at 0.5 s and 6e-7 at 1 s
    let middle = &raw.values[10_000..20_000];
    let worst = middle
        .iter()
        .map(|v| (v / amplitude - 2.0 / PI).abs())
        .fold(0.0, f64::max);
    println!("rectified sine: envelope / amplitude within {worst:.1e} of 2/π");
    assert!(worst < 2e-6, "{worst}");
    assert_eq!(raw.divisor, 1.0);

    let mvc = emg_envelope(
        &x,
        fs,
        &EmgOptions {
            normalisation: Normalisation::Mvc(amplitude),
            ..EmgOptions::default()
        },
    )
    .expect("envelope");
    for (n, r) in mvc.values.iter().zip(&raw.values) {
        assert_eq!(*n, r / amplitude);
    }
    let peak = emg_envelope(
        &x,
        fs,
        &EmgOptions {
            normalisation: Normalisation::Peak,
            ..EmgOptions::default()
        },
    )
    .expect("envelope");
    assert_eq!(peak.values[peak.peak_index], 1.0);
    assert_eq!(peak.divisor, raw.values[raw.peak_index]);
    assert!(peak.values.iter().all(|&v| v <= 1.0));
}

#[test]
fn bad_designs_and_signals_are_errors_not_panics() {
    let fs = 1000.0;
    assert_eq!(
        Sos::butterworth(4, Band::Lowpass(500.0), fs),
        Err(SignalError::InvalidCutoff {
            cutoff_hz: 500.0,
            nyquist_hz: 500.0
        })
    );
    for (low, high) in [
        (20.0, 500.0),
        (0.0, 450.0),
        (450.0, 20.0),
        (f64::NAN, 450.0),
    ] {
        let error = Sos::butterworth(4, Band::Bandpass(low, high), fs).expect_err("bad band");
        assert!(matches!(error, SignalError::InvalidBand { .. }), "{error}");
    }
    let error = Sos::butterworth(4, Band::Bandpass(20.0, 500.0), fs).expect_err("at Nyquist");
    assert!(
        error.to_string().contains("Nyquist frequency 500 Hz"),
        "{error}"
    );
    assert_eq!(
        Sos::butterworth(0, Band::Lowpass(6.0), fs),
        Err(SignalError::InvalidOrder(0))
    );
    assert_eq!(
        Sos::butterworth(MAX_ORDER + 1, Band::Lowpass(6.0), fs),
        Err(SignalError::InvalidOrder(MAX_ORDER + 1))
    );
    assert_eq!(
        Sos::butterworth(4, Band::Lowpass(6.0), -1.0),
        Err(SignalError::InvalidSampleRate(-1.0))
    );
    // scipy: "The length of the input vector x must be greater than padlen" (15 for 4 poles)
    let low = Sos::butterworth(4, Band::Lowpass(6.0), fs).expect("design");
    assert_eq!(
        low.filtfilt(&[0.0; 15]),
        Err(SignalError::TooFewSamples {
            needed: 16,
            got: 15
        })
    );
    assert!(low.filtfilt(&[0.0; 16]).is_ok());
    let mut x = vec![0.0; 100];
    x[42] = f64::NAN;
    assert_eq!(low.filtfilt(&x), Err(SignalError::NonFinite { index: 42 }));
    let options = |normalisation| EmgOptions {
        normalisation,
        ..EmgOptions::default()
    };
    for mvc in [0.0, -1.0, f64::NAN] {
        let error =
            emg_envelope(&[1.0; 100], fs, &options(Normalisation::Mvc(mvc))).expect_err("bad MVC");
        assert!(matches!(error, SignalError::InvalidMvc(_)), "{error}");
    }
    let error =
        emg_envelope(&[0.0; 100], fs, &options(Normalisation::Peak)).expect_err("silent channel");
    assert_eq!(error, SignalError::NoPeak { peak: 0.0 });
}

fn walk() -> std::path::PathBuf {
    harness::run::default_trial::workspace_root().join("data/kineticstoolkit-c3d/walk.c3d.zip")
}

fn config(input: std::path::PathBuf, channels: &[&str], output: std::path::PathBuf) -> EmgConfig {
    EmgConfig {
        input,
        channels: channels.iter().map(|c| c.to_string()).collect(),
        options: EmgOptions::default(),
        mvc: Vec::new(),
        clamp: false,
        output,
    }
}

#[test]
fn harness_emg_errors_name_the_file_channel_sample_and_value() {
    let dir = TempDir::new().expect("temp dir");
    let out = dir.path().join("env.csv");
    // a misspelt channel: the close labels
    let error = emg_run(&config(walk(), &["Sensor 7.IM EMG 7"], out.clone())).expect_err("no such");
    assert!(
        error.contains("walk.c3d.zip/walk.c3d: no analog channel 'Sensor 7.IM EMG 7'")
            && error.contains("'Sensor 7.IM EMG7'"),
        "{error}"
    );
    // a disconnected channel (all zeros in walk.c3d) cannot be normalised to its peak
    let mut silent = config(walk(), &["Sensor 9.IM EMG9"], out.clone());
    silent.options.normalisation = Normalisation::Peak;
    let error = emg_run(&silent).expect_err("silent");
    assert!(
        error.contains("channel 'Sensor 9.IM EMG9'") && error.contains("silent"),
        "{error}"
    );
    // MVC values: one, or one per channel, each positive
    let mut mvc = config(
        walk(),
        &["Sensor 7.IM EMG7", "Sensor 5.IM EMG5"],
        out.clone(),
    );
    mvc.mvc = vec![1e-4, 2e-4, 3e-4];
    assert!(emg_run(&mvc)
        .expect_err("3 for 2")
        .contains("3 --mvc values for 2 channels"));
    mvc.mvc = vec![1e-4, 0.0];
    let error = emg_run(&mvc).expect_err("zero MVC");
    assert!(
        error.contains("--mvc 0 for channel 'Sensor 5.IM EMG5'"),
        "{error}"
    );
    // walk.c3d is 2000 Hz: a band edge at 1000 Hz is the Nyquist frequency
    let mut band = config(walk(), &["Sensor 7.IM EMG7"], out.clone());
    band.options.band = Some((20.0, 1000.0));
    let error = emg_run(&band).expect_err("at Nyquist");
    assert!(
        error.contains("channel 'Sensor 7.IM EMG7': band 20-1000 Hz") && error.contains("1000 Hz"),
        "{error}"
    );

    // a CSV with a missing sample, and one too short for the padding
    let csv = dir.path().join("raw.csv");
    let mut text = String::from("time,emg\n");
    for k in 0..200 {
        let value = if k == 57 {
            String::new()
        } else {
            format!("{}", (k as f64).sin())
        };
        text += &format!("{},{value}\n", k as f64 / 1000.0);
    }
    fs::write(&csv, &text).expect("write");
    let error = emg_run(&config(csv.clone(), &["emg"], out.clone())).expect_err("NaN");
    assert!(
        error.contains("raw.csv: channel 'emg': sample 57 (t = 0.057 s) is NaN"),
        "{error}"
    );
    let short = dir.path().join("short.csv");
    let rows: String = (0..20)
        .map(|k| format!("{},1\n", k as f64 / 1000.0))
        .collect();
    fs::write(&short, format!("time,emg\n{rows}")).expect("write");
    let error = emg_run(&config(short, &["emg"], out.clone())).expect_err("short");
    assert!(
        error.contains("channel 'emg': 20 samples, but the filters pad each end with 27"),
        "{error}"
    );
    let uneven = dir.path().join("uneven.csv");
    fs::write(&uneven, "time,emg\n0,1\n0.001,1\n0.003,1\n").expect("write");
    let error = emg_run(&config(uneven, &["emg"], out.clone())).expect_err("uneven");
    assert!(error.contains("not uniformly spaced"), "{error}");
    assert!(!out.exists(), "nothing written on error");
}

/// An envelope column through `harness run --mapping` into an FMU input: walk.c3d's
/// `Sensor 7.IM EMG7`, peak-normalised, as `muscle.activeForce` = 1000 N × envelope + 10 N
/// (the stand-in for `muscle.excitation`, which the activation branch adds). Isometric
/// (length drive, x1 = 0): F_AT = k1/(k1 + k2 + b·s)·F_CE (docs/model.md Eqn 4.14), whose exact
/// solution for the piecewise-linear input the harness feeds is checked at every sample.
#[test]
fn an_envelope_column_feeds_an_fmu_input_through_the_mapping() {
    let fmu = common::fmu_dir();
    let dir = TempDir::new().expect("temp dir");
    let envelope = dir.path().join("envelope.csv");
    let mut emg = config(walk(), &["Sensor 7.IM EMG7"], envelope.clone());
    emg.options.normalisation = Normalisation::Peak;
    let processed = emg_run(&emg).expect("harness emg");
    let mapping = dir.path().join("emg.toml");
    fs::write(
        &mapping,
        "[columns]\n\"muscle.activeForce\" = { column = \"Sensor 7.IM EMG7\", scale = 1000.0, offset = 10.0 }\n",
    )
    .expect("write");
    let (b, k2, k1) = (13_500.0, 90_000.0, 188_000.0);
    let mut config = RunConfig::new(fmu.path().to_path_buf());
    config.inputs = vec![envelope.clone()];
    config.mapping = Some(mapping);
    config.settings = [
        "drive=length".to_string(),
        "tendon.alpha=1".into(),
        format!("muscle.b={b}"),
        format!("muscle.k2={k2}"),
        format!("tendon.k1={k1}"),
    ]
    .iter()
    .map(|s| Setting::parse(s).expect("setting"))
    .collect();
    config.out = Some(dir.path().join("out"));
    let result = run(&config).unwrap_or_else(|e| panic!("{e}"));

    let fed = result.inputs.signal("muscle.activeForce").expect("fed");
    assert!(
        fed.source.ends_with("envelope.csv column Sensor 7.IM EMG7"),
        "{}",
        fed.source
    );
    let values = &processed.channels[0].envelope.values;
    assert_eq!(fed.values.len(), values.len());
    for (f, e) in fed.values.iter().zip(values) {
        assert_eq!(*f, e * 1000.0 + 10.0);
    }
    let time = result.time();
    assert_eq!(time, processed.time.as_slice());
    let force = result.output("tendon.force").expect("tendon.force");
    // τ F' + F = g·F_CE with τ = b/(k1 + k2), g = k1/(k1 + k2), F(t0) = 0; exact over each
    // step for F_CE linear in between
    let (tau, g) = (b / (k1 + k2), k1 / (k1 + k2));
    let mut expected = 0.0;
    let mut worst: f64 = 0.0;
    for k in 1..time.len() {
        let h = time[k] - time[k - 1];
        let slope = (fed.values[k] - fed.values[k - 1]) / h;
        let decay = (-h / tau).exp();
        expected = g * (fed.values[k] - tau * slope)
            + (expected - g * (fed.values[k - 1] - tau * slope)) * decay;
        worst = worst.max((force[k] - expected).abs());
    }
    let peak = force.iter().copied().fold(0.0, f64::max);
    println!("EMG-fed isometric tendon force: peak {peak:.2} N, max error {worst:.1e} N");
    assert!(peak > 500.0 && peak < 1010.0 * g, "peak {peak} N");
    assert!(worst <= 1e-9 * peak, "{worst} N from the closed form");
}

/// `--clamp`: walk.c3d's EMG5 undershoots after its burst (to −0.039 of its peak at 1.76 s);
/// clamped, every value is in 0–1 and the rest are unchanged.
#[test]
fn clamping_keeps_an_excitation_within_zero_and_one() {
    let dir = TempDir::new().expect("temp dir");
    let mut emg = config(walk(), &["Sensor 5.IM EMG5"], dir.path().join("raw.csv"));
    emg.options.normalisation = Normalisation::Peak;
    let raw = emg_run(&emg).expect("harness emg");
    emg.clamp = true;
    emg.output = dir.path().join("clamped.csv");
    let clamped = emg_run(&emg).expect("harness emg --clamp");
    let (before, after) = (&raw.channels[0], &clamped.channels[0]);
    let lowest = before
        .envelope
        .values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    println!(
        "EMG5 peak-normalised: lowest {lowest:.4}, clamped {:?}",
        after.clamped
    );
    assert!(lowest < -0.03, "{lowest}");
    let below = before.envelope.values.iter().filter(|&&v| v < 0.0).count();
    assert_eq!(after.clamped, (below, 0));
    for (b, a) in before.envelope.values.iter().zip(&after.envelope.values) {
        assert_eq!(*a, b.clamp(0.0, 1.0));
    }
    assert!(harness::emg::summary_text(&clamped)
        .contains(&format!("clamped to 0-1: {below} samples below")));
}

/// The same samples as an OpenSim `.sto` column and a CSV column give the same envelope,
/// with the file's times.
#[test]
fn an_opensim_storage_column_is_processed_like_a_csv_column() {
    let dir = TempDir::new().expect("temp dir");
    let rows: Vec<(f64, f64)> = (0..2000)
        .map(|k| {
            let t = k as f64 / 1000.0;
            (
                t,
                (2.0 * PI * 61.8 * t).sin() * (1.0 + (2.0 * PI * t).sin()),
            )
        })
        .collect();
    let body: String = rows.iter().map(|(t, x)| format!("{t}\t{x}\n")).collect();
    let sto = dir.path().join("emg.sto");
    fs::write(
        &sto,
        format!(
            "EMG\nversion=1\nnRows=2000\nnColumns=2\ninDegrees=no\nendheader\ntime\tgas\n{body}"
        ),
    )
    .expect("write");
    let csv = dir.path().join("emg.csv");
    fs::write(&csv, format!("time,gas\n{}", body.replace('\t', ","))).expect("write");
    let from_sto = emg_run(&config(sto, &["gas"], dir.path().join("a.csv"))).expect("sto");
    let from_csv = emg_run(&config(csv, &["gas"], dir.path().join("b.csv"))).expect("csv");
    assert_eq!(from_sto.sample_rate, 1000.0);
    assert_eq!(from_sto.time, from_csv.time);
    assert_eq!(from_sto.channels[0].envelope, from_csv.channels[0].envelope);
    assert_eq!(
        fs::read_to_string(dir.path().join("a.csv")).expect("written"),
        fs::read_to_string(dir.path().join("b.csv")).expect("written")
    );
}

use test_support::hostile_c3d;

/// Issue 21: walk.c3d with EMG7's ANALOG:SCALE 0 gave an envelope of zeros; `harness emg`
/// now refuses the channel by index, label and parameter (walk.c3d's ANALOG:SCALE record is
/// at byte 15805).
#[test]
fn an_emg_channel_of_scale_zero_is_refused() {
    let dir = TempDir::new().expect("temp dir");
    let input = dir.path().join("scale0.c3d");
    let emg7 = hostile_c3d::walk_channel("Sensor 7.IM EMG7");
    fs::write(&input, hostile_c3d::analog_scale(emg7, 0.0)).unwrap();
    let out = dir.path().join("env.csv");
    let error = emg_run(&config(input, &["Sensor 7.IM EMG7"], out.clone())).expect_err("0");
    assert!(
        error.contains(&format!(
            "scale0.c3d: byte 15805: parameter ANALOG:SCALE: channel {} 'Sensor 7.IM EMG7' (an \
             EMG channel): the scale is 0",
            emg7 + 1
        )),
        "{error}"
    );
    assert!(!out.exists());
}
