//! Signal processing against independent references: gains measured on long
//! sines by least squares, derivatives against the analytic ones, gap filling
//! against the known truth, and the real recordings.

use std::f64::consts::{PI, TAU};
use std::path::Path;

use gait_data::recordings::Recording;
use gait_data::signal::{
    butterworth_lowpass, derivative, fill_gaps, second_derivative, unwrap_angle, GapError,
    SignalError, DEFAULT_CUTOFF_HZ, MAX_EDGE_GAP_SAMPLES,
};

fn sine(sample_rate: f64, frequency: f64, seconds: f64, phase: f64) -> (Vec<f64>, Vec<f64>) {
    let n = (sample_rate * seconds) as usize;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / sample_rate).collect();
    let x = t
        .iter()
        .map(|&t| (TAU * frequency * t + phase).sin())
        .collect();
    (t, x)
}

/// Amplitude and phase (rad) of the `frequency` component of `x` over the
/// middle half of the record.
fn fit(t: &[f64], x: &[f64], frequency: f64) -> (f64, f64) {
    test_support::sine_fit(t, x, frequency, t.len() / 4..3 * t.len() / 4)
}

fn gain(sample_rate: f64, cutoff: f64, frequency: f64) -> (f64, f64) {
    let (t, x) = sine(sample_rate, frequency, 40.0, 0.3);
    let y = butterworth_lowpass(&x, sample_rate, cutoff).expect("valid filter");
    let (input, input_phase) = fit(&t, &x, frequency);
    let (output, output_phase) = fit(&t, &y, frequency);
    (output / input, output_phase - input_phase)
}

// ---------------------------------------------------------------- Butterworth

#[test]
fn two_pass_gain_at_cutoff_is_minus_3_db() {
    for (rate, cutoff) in [
        (100.0, DEFAULT_CUTOFF_HZ),
        (600.0, 6.0),
        (60.0, 6.0),
        (100.0, 30.0),
    ] {
        let (g, _) = gain(rate, cutoff, cutoff);
        let error = g / std::f64::consts::FRAC_1_SQRT_2 - 1.0;
        assert!(
            error.abs() < 0.01,
            "{rate} Hz, {cutoff} Hz cutoff: gain {g}"
        );
    }
}

#[test]
fn passband_is_flat_and_stopband_is_down_by_100() {
    for rate in [100.0, 600.0] {
        let (g, _) = gain(rate, 6.0, 1.0);
        assert!((g - 1.0).abs() < 0.005, "{rate} Hz: gain at 1 Hz {g}");
        let (g, _) = gain(rate, 6.0, 30.0);
        assert!(g < 0.01, "{rate} Hz: gain at 30 Hz {g}");
    }
}

#[test]
fn the_filter_has_zero_phase() {
    let rate = 100.0;
    for frequency in [0.5, 2.0, 6.0] {
        let (_, phase) = gain(rate, 6.0, frequency);
        let one_sample = TAU * frequency / rate;
        assert!(
            phase.abs() < 0.01 * one_sample,
            "{frequency} Hz: phase {phase}"
        );
    }
    // The peak of a filtered 1 Hz sine sits on the input's peak (±1 sample).
    let (_, x) = sine(rate, 1.0, 10.0, 0.0);
    let y = butterworth_lowpass(&x, rate, 6.0).expect("valid");
    let peak = |v: &[f64]| {
        (400..500)
            .max_by(|&a, &b| v[a].total_cmp(&v[b]))
            .expect("non-empty")
    };
    assert!(
        peak(&x).abs_diff(peak(&y)) <= 1,
        "{} vs {}",
        peak(&x),
        peak(&y)
    );
}

#[test]
fn ends_have_small_transients_and_constants_pass_exactly() {
    let rate = 100.0;
    let constant = vec![3.25; 50];
    let y = butterworth_lowpass(&constant, rate, 6.0).expect("valid");
    assert!(y.iter().all(|v| (v - 3.25).abs() < 1e-12));
    // A 1 Hz sine passes with gain 0.9997; the odd reflection keeps the ends
    // within 1 % of the amplitude of the truth, also where the slope is steep.
    for phase in [0.0, 1.0, 2.5] {
        let (_, x) = sine(rate, 1.0, 3.0, phase);
        let y = butterworth_lowpass(&x, rate, 6.0).expect("valid");
        let worst = x
            .iter()
            .zip(&y)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.01, "phase {phase}: worst {worst}");
    }
}

#[test]
fn bad_filter_inputs_are_errors() {
    let x = vec![0.0; 100];
    assert_eq!(
        butterworth_lowpass(&x, 100.0, 50.0),
        Err(SignalError::InvalidCutoff {
            cutoff_hz: 50.0,
            nyquist_hz: 50.0
        })
    );
    assert!(matches!(
        butterworth_lowpass(&x, 100.0, 0.0),
        Err(SignalError::InvalidCutoff { .. })
    ));
    assert!(matches!(
        butterworth_lowpass(&x, 100.0, f64::NAN),
        Err(SignalError::InvalidCutoff { .. })
    ));
    assert_eq!(
        butterworth_lowpass(&x, 0.0, 6.0),
        Err(SignalError::InvalidSampleRate(0.0))
    );
    assert_eq!(
        butterworth_lowpass(&x[..9], 100.0, 6.0),
        Err(SignalError::TooFewSamples { needed: 10, got: 9 })
    );
    let mut gap = x.clone();
    gap[42] = f64::NAN;
    assert_eq!(
        butterworth_lowpass(&gap, 100.0, 6.0),
        Err(SignalError::NonFinite { index: 42 })
    );
    // Short records (pad limited to len − 1) and a cutoff just below Nyquist.
    let short: Vec<f64> = (0..10).map(|i| i as f64).collect();
    let y = butterworth_lowpass(&short, 100.0, 49.9).expect("valid");
    assert!(y.iter().all(|v| v.is_finite()));
    let y = butterworth_lowpass(&short, 100.0, 0.01).expect("valid");
    assert!(y.iter().all(|v| v.is_finite()));
}

// ---------------------------------------------------------------- derivatives

/// Max error of the derivatives of sin on `t` (against cos and −sin).
fn derivative_errors(t: &[f64]) -> (f64, f64) {
    let x: Vec<f64> = t.iter().map(|t| t.sin()).collect();
    let d = derivative(t, &x);
    let dd = second_derivative(t, &x);
    let first = t
        .iter()
        .zip(&d)
        .map(|(t, d)| (d - t.cos()).abs())
        .fold(0.0, f64::max);
    let second = t
        .iter()
        .zip(&dd)
        .map(|(t, d)| (d + t.sin()).abs())
        .fold(0.0, f64::max);
    (first, second)
}

#[test]
fn derivatives_of_sin_on_a_uniform_grid_are_second_order() {
    let mut previous = None;
    for n in [101, 201, 401] {
        let h = 2.0 * PI / (n - 1) as f64;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
        let (first, second) = derivative_errors(&t);
        // Truncation terms: h²/6·|f'''| inside, h²/3·|f'''| at the ends for the
        // first derivative; h²/12 inside and 11h²/12 at the ends for the second.
        assert!(first <= h * h / 3.0 * 1.01, "n {n}: {first}");
        assert!(second <= 11.0 * h * h / 12.0 * 1.01, "n {n}: {second}");
        if let Some((f, s)) = previous {
            // Halving h divides the error by 4.
            let (rf, rs) = (f / first, s / second);
            assert!((3.6..4.4).contains(&rf), "first-derivative ratio {rf}");
            assert!((3.6..4.4).contains(&rs), "second-derivative ratio {rs}");
        }
        previous = Some((first, second));
    }
}

#[test]
fn first_derivative_on_a_non_uniform_grid_is_second_order() {
    let mut previous = None;
    for n in [101, 201, 401] {
        let h = 2.0 * PI / (n - 1) as f64;
        // Steps vary between 0.6 h and 1.4 h.
        let t: Vec<f64> = (0..n)
            .map(|i| i as f64 * h + 0.2 * h * (i as f64 * 1.7).sin())
            .collect();
        let h_max = t.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        let (first, second) = derivative_errors(&t);
        // Leading error terms: h1·h2/6·|f'''| inside, h1·(h1 + h2)/6·|f'''| at
        // the ends, both ≤ h_max²/3; allow h_max²/2 for the higher-order terms.
        assert!(
            first <= h_max * h_max / 2.0,
            "n {n}: {first} (h_max {h_max})"
        );
        // The three-point second derivative is first order where the step changes.
        assert!(second <= h_max, "n {n}: {second}");
        if let Some(f) = previous {
            let ratio = f / first;
            assert!((3.0..5.0).contains(&ratio), "ratio {ratio}");
        }
        previous = Some(first);
    }
}

#[test]
fn derivative_edge_cases_do_not_panic() {
    assert!(derivative(&[], &[]).is_empty());
    assert!(derivative(&[0.0], &[1.0])[0].is_nan());
    assert_eq!(derivative(&[0.0, 0.5], &[1.0, 2.0]), vec![2.0, 2.0]);
    assert!(derivative(&[0.0, 1.0], &[1.0]).iter().all(|v| v.is_nan()));
    assert!(derivative(&[0.0, 0.0, 1.0], &[1.0, 2.0, 3.0])[0].is_nan());
    assert!(second_derivative(&[0.0, 1.0], &[1.0, 2.0])
        .iter()
        .all(|v| v.is_nan()));
    let parabola = second_derivative(&[0.0, 1.0, 3.0], &[0.0, 1.0, 9.0]);
    assert!(
        parabola.iter().all(|v| (v - 2.0).abs() < 1e-12),
        "{parabola:?}"
    );
}

// ---------------------------------------------------------------- angles

#[test]
fn unwrap_angle_removes_the_jumps_of_atan2() {
    let truth: Vec<f64> = (0..1000).map(|i| 0.02 * i as f64 - 7.0).collect();
    let wrapped: Vec<f64> = truth.iter().map(|a| a.sin().atan2(a.cos())).collect();
    assert!(wrapped.windows(2).any(|w| (w[1] - w[0]).abs() > PI));
    let unwrapped = unwrap_angle(&wrapped);
    let offset = unwrapped[0] - truth[0];
    assert!((offset / TAU - (offset / TAU).round()).abs() < 1e-12);
    for (u, t) in unwrapped.iter().zip(&truth) {
        assert!((u - t - offset).abs() < 1e-9, "{u} vs {t}");
    }
    let with_nan = unwrap_angle(&[3.0, f64::NAN, -3.0]);
    assert!(with_nan[1].is_nan());
    assert!((with_nan[2] - (TAU - 3.0)).abs() < 1e-12);
}

// ---------------------------------------------------------------- gaps

#[test]
fn a_five_sample_gap_in_a_smooth_signal_is_filled_within_the_cubic_bound() {
    let (t, truth) = sine(100.0, 1.0, 2.0, 0.4);
    let mut x = truth.clone();
    for value in &mut x[100..105] {
        *value = f64::NAN;
    }
    let (filled, gaps) = fill_gaps(&t, &x, 0.1).expect("a 0.06 s gap");
    assert_eq!(gaps.len(), 1);
    assert_eq!(
        (gaps[0].start_time, gaps[0].end_time, gaps[0].samples),
        (1.0, 1.04, 5)
    );
    // Cubic through t = 0.98, 0.99, 1.05, 1.06: the Lagrange remainder is at most
    // max|f''''|/4! · max|Π(t − tᵢ)| = (2π)⁴/24 · (0.04·0.03·0.03·0.04) ≈ 9.4e-5.
    let bound = TAU.powi(4) / 24.0 * (0.04 * 0.03 * 0.03 * 0.04);
    for i in 100..105 {
        assert!(
            (filled[i] - truth[i]).abs() <= bound,
            "t {}: {}",
            t[i],
            filled[i] - truth[i]
        );
    }
    let worst = (100..105)
        .map(|i| (filled[i] - truth[i]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "worst {worst}");
    assert_eq!(&filled[..100], &truth[..100]);
    assert_eq!(&filled[105..], &truth[105..]);
}

#[test]
fn a_long_gap_is_an_error_naming_its_time_span() {
    let (t, mut x) = sine(100.0, 1.0, 10.0, 0.0);
    for value in &mut x[743..762] {
        *value = f64::NAN;
    }
    let error = fill_gaps(&t, &x, 0.1).expect_err("0.2 s without data");
    let GapError::TooLong {
        gap,
        without_data_s,
        ..
    } = &error
    else {
        panic!("{error:?}");
    };
    assert_eq!(
        (gap.start_time, gap.end_time, gap.samples),
        (7.43, 7.61, 19)
    );
    assert!((without_data_s - 0.2).abs() < 1e-9);
    let message = format!("marker RLM.X {error}");
    assert!(
        message.starts_with("marker RLM.X missing from 7.43 s to 7.61 s"),
        "{message}"
    );
}

#[test]
fn edge_gaps_are_filled_only_when_short() {
    let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.01).collect();
    let line: Vec<f64> = t.iter().map(|t| 2.0 * t + 1.0).collect();
    let mut x = line.clone();
    x[0] = f64::NAN;
    x[19] = f64::NAN;
    x[18] = f64::NAN;
    let (filled, gaps) = fill_gaps(&t, &x, 0.05).expect("short edge gaps");
    assert_eq!(gaps.len(), 2);
    for (a, b) in filled.iter().zip(&line) {
        assert!((a - b).abs() < 1e-12, "a line extends exactly");
    }
    let mut long = line.clone();
    for value in &mut long[..MAX_EDGE_GAP_SAMPLES + 1] {
        *value = f64::NAN;
    }
    let error = fill_gaps(&t, &long, 1.0).expect_err("too long at the start");
    assert!(matches!(error, GapError::AtEdge { .. }), "{error:?}");
    assert_eq!(
        error.gap().map(|g| (g.start_time, g.end_time)),
        Some((0.0, 0.02))
    );
    assert_eq!(fill_gaps(&t, &[f64::NAN; 20], 1.0), Err(GapError::NoData));
    assert!(matches!(
        fill_gaps(&t, &line[..5], 1.0),
        Err(GapError::LengthMismatch { .. })
    ));
    let mut backwards = t.clone();
    backwards[5] = backwards[4];
    assert_eq!(
        fill_gaps(&backwards, &line, 1.0),
        Err(GapError::InvalidTime { index: 5 })
    );
    assert!(matches!(
        fill_gaps(&t, &line, f64::NAN),
        Err(GapError::InvalidLimit(limit)) if limit.is_nan()
    ));
    assert_eq!(
        fill_gaps(&t, &line, -1.0),
        Err(GapError::InvalidLimit(-1.0))
    );
}

// ---------------------------------------------------------------- real data

fn data(relative: &str) -> Recording {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data")
        .join(relative);
    Recording::read(&path).unwrap_or_else(|error| panic!("{error}"))
}

#[test]
fn rawdata_marker_gaps_fill_and_filter() {
    let raw = data("csu-hmc-leg2d/rawdata.txt");
    let rate = raw.sample_rate().expect("100 Hz");
    let x = raw.column("RLM.PosX").expect("lateral malleolus");
    let (filled, gaps) = fill_gaps(&raw.time, x, 0.1).expect("gaps of at most 0.06 s");
    let spans: Vec<(f64, f64, usize)> = gaps
        .iter()
        .map(|g| (g.start_time, g.end_time, g.samples))
        .collect();
    assert_eq!(spans, [(7.38, 7.38, 1), (7.43, 7.46, 4)]);
    // The filled samples lie between their neighbours' range, give or take 1 cm.
    let (lo, hi) = (x[42].min(x[47]), x[42].max(x[47]));
    assert!(filled[43..47]
        .iter()
        .all(|v| (lo - 0.01..hi + 0.01).contains(v)));
    let smooth = butterworth_lowpass(&filled, rate, DEFAULT_CUTOFF_HZ).expect("finite now");
    assert_eq!(smooth.len(), 301);
    let error = fill_gaps(&raw.time, x, 0.03).expect_err("the 7.43–7.46 s gap is 0.05 s");
    assert_eq!(
        error.gap().map(|g| (g.start_time, g.end_time)),
        Some((7.43, 7.46))
    );
    // Every marker of the trial fills with 0.1 s allowed.
    for column in &raw.columns {
        fill_gaps(&raw.time, &column.values, 0.1)
            .unwrap_or_else(|error| panic!("{}: {error}", column.name));
    }
}

#[test]
fn grf_filtered_at_6_hz_keeps_the_stance_force() {
    let grf = data("opensim-gait2354/gait10dof18musc/subject01_walk_grf.mot");
    let rate = grf.sample_rate().expect("600 Hz");
    let fy = grf.column("ground_force_vy").expect("vertical force");
    let smooth = butterworth_lowpass(fy, rate, DEFAULT_CUTOFF_HZ).expect("valid");
    let peak = |v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max);
    // A 6 Hz low-pass rounds the double-hump peak a little but keeps its size.
    let (raw_peak, smooth_peak) = (peak(fy), peak(&smooth));
    assert!(
        smooth_peak < raw_peak && smooth_peak > 0.9 * raw_peak,
        "{smooth_peak} vs {raw_peak}"
    );
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(
        (mean(&smooth) / mean(fy) - 1.0).abs() < 0.01,
        "impulse preserved"
    );
}
