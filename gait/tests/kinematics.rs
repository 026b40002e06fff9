//! Foot kinematics for the FMU's inverse-dynamics inputs, against analytic
//! rigid-body motion, OpenSim's own kinematics and inverse dynamics (subject01)
//! and the csu-hmc planar treadmill trial. The trial's table written by the harness's
//! CSV writer and read back: harness/tests/inputs_csv.rs.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use gait_data::kinematics::profile::MarkerProfile;
use gait_data::kinematics::{
    ankle_moment, csu_hmc_fmu_inputs, foot_kinematics_from_markers, foot_kinematics_from_recording,
    ground_reaction_from_origin_moment, rotate, ComOffset, Filter, FmuInputTable, FootInertia,
    FootKinematics, ForcePlateOptions, GroundReactionSeries, KinematicsError, Marker,
    MarkerOptions, Series, Vector2, CSU_HMC_BODY_MASS_KG, FMU_INPUT_NAMES,
};
use gait_data::recordings::Recording;
use gait_data::signal::GapError;

const TSV: &str =
    "opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv";
const RAW: &str = "csu-hmc-leg2d/rawdata.txt";
/// Foot COM minus ankle centre in calcn_r (derived_right_foot_parameters.json).
const OPENSIM_COM_LOCAL: [f64; 2] = [0.11572 - 0.05433, 0.02814 - 0.04673];
const OPENSIM_FOOT: FootInertia = FootInertia {
    mass_kg: 1.5131,
    inertia_kgm2: 0.008449,
};

fn data_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data")
        .join(relative)
}

fn data(relative: &str) -> Recording {
    Recording::read(&data_path(relative)).unwrap_or_else(|error| panic!("{error}"))
}

fn col<'a>(recording: &'a Recording, name: &str) -> &'a [f64] {
    recording
        .column(name)
        .unwrap_or_else(|| panic!("column {name}"))
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    let sum: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    (sum / a.len() as f64).sqrt()
}

fn max_abs(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn range(a: &[f64]) -> f64 {
    let max = a.iter().copied().fold(f64::MIN, f64::max);
    let min = a.iter().copied().fold(f64::MAX, f64::min);
    max - min
}

fn opensim_ground(tsv: &Recording) -> GroundReactionSeries {
    let s = |name| Series::new(name, col(tsv, name));
    GroundReactionSeries::from_cop(
        &tsv.time,
        s("grf_r_fx_N"),
        s("grf_r_fy_N"),
        s("cop_r_x_m"),
        s("cop_r_y_m"),
        s("grf_r_torque_z_Nm"),
    )
    .unwrap_or_else(|error| panic!("{error}"))
}

fn opensim_com_local() -> Vector2<f64> {
    Vector2::new(OPENSIM_COM_LOCAL[0], OPENSIM_COM_LOCAL[1])
}

fn opensim_kinematics(tsv: &Recording, filter: Filter) -> FootKinematics {
    foot_kinematics_from_recording(
        tsv,
        "ankle_r_x_m",
        "ankle_r_y_m",
        "foot_r_angle_rad",
        opensim_com_local(),
        filter,
    )
    .unwrap_or_else(|error| panic!("{error}"))
}

// ------------------------------------------------------ 1. pose → kinematics

#[test]
fn com_position_matches_opensim_forward_kinematics() {
    let tsv = data(TSV);
    let foot = opensim_kinematics(&tsv, Filter::None);
    let ex = max_abs(&foot.com_x, col(&tsv, "foot_r_com_x_m"));
    let ey = max_abs(&foot.com_y, col(&tsv, "foot_r_com_y_m"));
    println!("COM position from ankle + R(θ)·c_local: max error x {ex:.2e} m, y {ey:.2e} m");
    // The TSV prints 6 decimals; the offset is given to 0.01 mm.
    assert!(ex < 2e-5 && ey < 2e-5, "{ex} {ey}");
}

#[test]
fn newton_euler_with_opensims_kinematics_reproduces_opensim_id() {
    let tsv = data(TSV);
    // The TSV's own kinematics, as the FMU would get them.
    let mut foot = opensim_kinematics(&tsv, Filter::None);
    foot.omega = col(&tsv, "foot_r_omega_radps").to_vec();
    foot.alpha = col(&tsv, "foot_r_alpha_radps2").to_vec();
    foot.com_ax = col(&tsv, "foot_r_com_ax_mps2").to_vec();
    foot.com_ay = col(&tsv, "foot_r_com_ay_mps2").to_vec();
    let table = FmuInputTable::new(opensim_ground(&tsv), foot).expect("same grid");
    let dynamics = ankle_moment(&table, &OPENSIM_FOOT);
    let reference = col(&tsv, "ankle_angle_r_moment_opensimID_Nm");
    let (r, m) = (
        rms(&dynamics.moment, reference),
        max_abs(&dynamics.moment, reference),
    );
    let own = max_abs(&dynamics.moment, col(&tsv, "ankle_r_moment_planarNE_Nm"));
    let rx = max_abs(
        &dynamics.joint_force_x,
        col(&tsv, "ankle_r_force_on_foot_x_N"),
    );
    println!(
        "Newton–Euler with the TSV's kinematics vs OpenSim ID: RMS {r:.4} N·m, max {m:.4} N·m \
         (vs the TSV's planar NE: max {own:.2e} N·m; Rx max diff {rx:.2e} N)"
    );
    // SOURCE.md: ≤ 0.002 N·m (the TSV prints 6 decimals).
    assert!(m <= 0.0025, "max {m} N·m");
    assert!(r <= 0.001, "RMS {r} N·m");
}

#[test]
fn derived_kinematics_match_opensims_spline_and_give_its_ankle_moment() {
    let tsv = data(TSV);
    let reference = col(&tsv, "ankle_angle_r_moment_opensimID_Nm");
    let mut figures = Vec::new();
    for (label, filter) in [
        ("6 Hz", Filter::default()),
        ("8 Hz", Filter::Butterworth { cutoff_hz: 8.0 }),
        ("none", Filter::None),
    ] {
        let foot = opensim_kinematics(&tsv, filter);
        let rel = |ours: &[f64], name: &str| {
            let theirs = col(&tsv, name);
            (
                rms(ours, theirs) / range(theirs),
                max_abs(ours, theirs) / range(theirs),
            )
        };
        let omega = rel(&foot.omega, "foot_r_omega_radps");
        let alpha = rel(&foot.alpha, "foot_r_alpha_radps2");
        let ax = rel(&foot.com_ax, "foot_r_com_ax_mps2");
        let ay = rel(&foot.com_ay, "foot_r_com_ay_mps2");
        let table = FmuInputTable::new(opensim_ground(&tsv), foot).expect("same grid");
        let moment = ankle_moment(&table, &OPENSIM_FOOT).moment;
        let (r, m) = (rms(&moment, reference), max_abs(&moment, reference));
        // Interior: leave out 5 samples (83 ms) at each end.
        let inner = 5..moment.len() - 5;
        let (ri, mi) = (
            rms(&moment[inner.clone()], &reference[inner.clone()]),
            max_abs(&moment[inner.clone()], &reference[inner]),
        );
        println!(
            "filter {label}: RMS/range (max/range) ω {:.1} % ({:.1} %), α {:.1} % ({:.1} %), \
             a_com,x {:.1} % ({:.1} %), a_com,y {:.1} % ({:.1} %); ankle moment vs OpenSim \
             RMS {r:.3} N·m, max {m:.3} N·m (interior RMS {ri:.3}, max {mi:.3})",
            100.0 * omega.0,
            100.0 * omega.1,
            100.0 * alpha.0,
            100.0 * alpha.1,
            100.0 * ax.0,
            100.0 * ax.1,
            100.0 * ay.0,
            100.0 * ay.1,
        );
        figures.push((label, omega, alpha, ax, ay, r, m));
    }
    // Default 6 Hz (measured: ω 0.8 %, α 1.5 %, a_com 0.9 % / 2.6 % RMS of
    // range; moment RMS 0.11 N·m, max 0.33 N·m). The TSV's pose is already
    // OpenSim-filtered, so filtering again only removes a little more.
    let (_, omega, alpha, ax, ay, r, m) = figures[0];
    assert!(omega.0 < 0.02, "ω {omega:?}");
    assert!(alpha.0 < 0.04, "α {alpha:?}");
    assert!(ax.0 < 0.05 && ay.0 < 0.05, "a_com {ax:?} {ay:?}");
    // The acceptance criterion is 2 N·m RMS; the honest bound is tighter.
    assert!(r <= 0.25, "ankle moment RMS {r} N·m");
    assert!(m <= 0.7, "ankle moment max {m} N·m");
    // Unfiltered differences of the spline-smoothed pose: RMS 0.012 N·m.
    let (_, _, alpha, _, _, r, _) = figures[2];
    assert!(alpha.0 < 0.01 && r <= 0.05, "{alpha:?} {r}");
}

#[test]
fn pose_errors_name_the_column_and_time() {
    let tsv = data(TSV);
    let mut angle = col(&tsv, "foot_r_angle_rad").to_vec();
    angle[30] = f64::NAN;
    let error = gait_data::kinematics::foot_kinematics_from_pose(
        &tsv.time,
        Series::new("ankle_r_x_m", col(&tsv, "ankle_r_x_m")),
        Series::new("ankle_r_y_m", col(&tsv, "ankle_r_y_m")),
        Series::new("foot_r_angle_rad", &angle),
        opensim_com_local(),
        Filter::default(),
    )
    .expect_err("NaN");
    let text = error.to_string();
    println!("{text}");
    assert!(
        text.contains("foot_r_angle_rad") && text.contains("t = 0.49"),
        "{text}"
    );

    let error = foot_kinematics_from_recording(
        &tsv,
        "ankle_x",
        "ankle_r_y_m",
        "foot_r_angle_rad",
        opensim_com_local(),
        Filter::None,
    )
    .expect_err("no such column");
    assert!(error.to_string().contains("no column 'ankle_x'"), "{error}");

    let error = opensim_kinematics_result(&tsv, Filter::Butterworth { cutoff_hz: 40.0 })
        .expect_err("above Nyquist");
    assert!(matches!(error, KinematicsError::Filter { .. }), "{error}");
}

fn opensim_kinematics_result(
    tsv: &Recording,
    filter: Filter,
) -> Result<FootKinematics, KinematicsError> {
    foot_kinematics_from_recording(
        tsv,
        "ankle_r_x_m",
        "ankle_r_y_m",
        "foot_r_angle_rad",
        opensim_com_local(),
        filter,
    )
}

// ---------------------------------------------------- 2. markers → kinematics

/// A rigid foot: ankle path and angle as smooth functions of time, with
/// markers fixed in the foot frame.
struct RigidFoot {
    time: Vec<f64>,
    heel: (Vec<f64>, Vec<f64>),
    ankle: (Vec<f64>, Vec<f64>),
    toe: (Vec<f64>, Vec<f64>),
}

const HEEL_LOCAL: [f64; 2] = [-0.06, -0.03];
const TOE_LOCAL: [f64; 2] = [0.14, -0.06];
const W: f64 = 2.0 * PI * 1.1;

fn pose(t: f64) -> (Vector2<f64>, f64) {
    let ankle = Vector2::new(
        0.9 - 0.95 * t + 0.05 * (W * t).sin(),
        0.09 + 0.04 * (W * t).cos(),
    );
    let angle = -0.15 + 0.5 * (W * t).sin();
    (ankle, angle)
}

/// ω, α and a_com analytically, for COM c_local.
fn exact(t: f64, c_local: Vector2<f64>) -> (f64, f64, Vector2<f64>) {
    let (_, theta) = pose(t);
    let omega = 0.5 * W * (W * t).cos();
    let alpha = -0.5 * W * W * (W * t).sin();
    let a_ankle = Vector2::new(-0.05 * W * W * (W * t).sin(), -0.04 * W * W * (W * t).cos());
    let r = rotate(theta, c_local);
    let a = a_ankle + alpha * Vector2::new(-r.y, r.x) - omega * omega * r;
    (omega, alpha, a)
}

fn rigid_foot(rate: f64, seconds: f64) -> RigidFoot {
    let n = (rate * seconds) as usize + 1;
    let time: Vec<f64> = (0..n).map(|i| 7.0 + i as f64 / rate).collect();
    let mut foot = RigidFoot {
        time: time.clone(),
        heel: (vec![], vec![]),
        ankle: (vec![], vec![]),
        toe: (vec![], vec![]),
    };
    for &t in &time {
        let (ankle, theta) = pose(t);
        let heel = ankle + rotate(theta, Vector2::new(HEEL_LOCAL[0], HEEL_LOCAL[1]));
        let toe = ankle + rotate(theta, Vector2::new(TOE_LOCAL[0], TOE_LOCAL[1]));
        foot.heel.0.push(heel.x);
        foot.heel.1.push(heel.y);
        foot.ankle.0.push(ankle.x);
        foot.ankle.1.push(ankle.y);
        foot.toe.0.push(toe.x);
        foot.toe.1.push(toe.y);
    }
    foot
}

/// The heel→toe direction in the foot frame, rad.
fn heel_toe_angle_local() -> f64 {
    (TOE_LOCAL[1] - HEEL_LOCAL[1]).atan2(TOE_LOCAL[0] - HEEL_LOCAL[0])
}

#[test]
fn markers_of_a_rigid_foot_give_the_exact_kinematics() {
    let foot = rigid_foot(1000.0, 1.5);
    let options = MarkerOptions {
        filter: Filter::None,
        // θ = heel→toe angle + offset: the frame the markers were made in.
        angle_offset_rad: -heel_toe_angle_local(),
        ..MarkerOptions::default()
    };
    let result = foot_kinematics_from_markers(
        &foot.time,
        Marker::new("HEEL", &foot.heel.0, &foot.heel.1),
        Marker::new("ANK", &foot.ankle.0, &foot.ankle.1),
        Marker::new("TOE", &foot.toe.0, &foot.toe.1),
        &options,
    )
    .unwrap_or_else(|error| panic!("{error}"));
    assert!(result.gaps.is_empty());
    assert_eq!(result.reference_time, 7.0);
    // Default COM: midpoint of ankle and toe, in the foot frame.
    let c = result.kinematics.com_local;
    assert!((c.x - TOE_LOCAL[0] / 2.0).abs() < 1e-12 && (c.y - TOE_LOCAL[1] / 2.0).abs() < 1e-12);
    assert!((result.segment_length_m - TOE_LOCAL[0].hypot(TOE_LOCAL[1])).abs() < 1e-12);
    let k = &result.kinematics;
    let (mut e_theta, mut e_omega, mut e_alpha, mut e_a) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, &t) in k.time.iter().enumerate() {
        let (omega, alpha, a) = exact(t, c);
        e_theta = e_theta.max((k.angle[i] - pose(t).1).abs());
        e_omega = e_omega.max((k.omega[i] - omega).abs());
        e_alpha = e_alpha.max((k.alpha[i] - alpha).abs());
        e_a = e_a.max((Vector2::new(k.com_ax[i], k.com_ay[i]) - a).norm());
    }
    println!(
        "rigid foot at 1 kHz, no filter: max error θ {e_theta:.1e} rad, ω {e_omega:.1e} rad/s, \
         α {e_alpha:.1e} rad/s², a_com {e_a:.1e} m/s²"
    );
    // Peak ω 3.5 rad/s, α 24 rad/s², a_com ~3 m/s².
    assert!(e_theta < 1e-12);
    assert!(e_omega < 1e-4);
    assert!(e_alpha < 5e-3);
    assert!(e_a < 5e-4);

    // An ankle offset in the foot frame moves the ankle centre with the foot;
    // the default COM is then midway between the ankle centre and the toe.
    let offset = Vector2::new(0.01, -0.02);
    let shifted = foot_kinematics_from_markers(
        &foot.time,
        Marker::new("HEEL", &foot.heel.0, &foot.heel.1),
        Marker::new("ANK", &foot.ankle.0, &foot.ankle.1),
        Marker::new("TOE", &foot.toe.0, &foot.toe.1),
        &MarkerOptions {
            ankle_offset: offset,
            ..options
        },
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let s = &shifted.kinematics;
    let (a0, theta0) = pose(k.time[100]);
    let centre = a0 + rotate(theta0, offset);
    assert!((s.ankle_x[100] - centre.x).abs() < 1e-12);
    assert!((s.ankle_y[100] - centre.y).abs() < 1e-12);
    let toe = Vector2::new(TOE_LOCAL[0], TOE_LOCAL[1]) - offset;
    assert!((shifted.toe_local - toe).norm() < 1e-12);
    assert!((s.com_local - toe / 2.0).norm() < 1e-12);
    assert!((shifted.segment_length_m - toe.norm()).abs() < 1e-12);
    let com = centre + rotate(theta0, toe / 2.0);
    assert!((s.com_x[100] - com.x).abs() < 1e-12 && (s.com_y[100] - com.y).abs() < 1e-12);
}

#[test]
fn filtered_marker_kinematics_stay_close_at_100_hz() {
    let foot = rigid_foot(100.0, 3.0);
    let result = foot_kinematics_from_markers(
        &foot.time,
        Marker::new("HEEL", &foot.heel.0, &foot.heel.1),
        Marker::new("ANK", &foot.ankle.0, &foot.ankle.1),
        Marker::new("TOE", &foot.toe.0, &foot.toe.1),
        &MarkerOptions {
            com: ComOffset::FootFrame(Vector2::new(0.05, -0.02)),
            angle_offset_rad: -heel_toe_angle_local(),
            ..MarkerOptions::default()
        },
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let k = &result.kinematics;
    assert_eq!(k.com_local, Vector2::new(0.05, -0.02));
    // A 1.1 Hz motion through a 6 Hz low-pass: interior within 1 %.
    let inner = 20..k.time.len() - 20;
    let mut worst = 0.0f64;
    for i in inner {
        let (_, alpha, _) = exact(k.time[i], k.com_local);
        worst = worst.max((k.alpha[i] - alpha).abs() / (0.5 * W * W));
    }
    println!(
        "rigid foot at 100 Hz, 6 Hz filter: interior α error {:.2} % of peak",
        100.0 * worst
    );
    assert!(worst < 0.01);
}

#[test]
fn short_marker_gaps_are_filled_and_reported_long_ones_name_marker_and_span() {
    let foot = rigid_foot(100.0, 1.0);
    let (mut ax, mut ay) = foot.ankle.clone();
    for i in 43..=46 {
        ax[i] = f64::NAN;
        ay[i] = f64::NAN;
    }
    ay[60] = f64::NAN;
    let mut tx = foot.toe.0.clone();
    tx[0] = f64::NAN;
    let options = MarkerOptions::default();
    let result = foot_kinematics_from_markers(
        &foot.time,
        Marker::new("RHEE", &foot.heel.0, &foot.heel.1),
        Marker::new("RLM", &ax, &ay),
        Marker::new("RMT5", &tx, &foot.toe.1),
        &options,
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let report: Vec<String> = result.gaps.iter().map(ToString::to_string).collect();
    println!("{report:#?}");
    let spans: Vec<(&str, &str, f64, f64, usize)> = result
        .gaps
        .iter()
        .map(|g| {
            (
                g.marker.as_str(),
                g.coordinates,
                g.start_time,
                g.end_time,
                g.samples,
            )
        })
        .collect();
    assert_eq!(
        spans,
        [
            ("RLM", "x, y", foot.time[43], foot.time[46], 4),
            ("RLM", "y", foot.time[60], foot.time[60], 1),
            ("RMT5", "x", 7.0, 7.0, 1),
        ]
    );
    // The default COM is taken at the first frame with every marker.
    assert_eq!(result.reference_time, foot.time[1]);
    assert!(result.kinematics.omega.iter().all(|v| v.is_finite()));

    // 19 samples missing, 0.2 s between valid ones: too long.
    ax[43..=61].fill(f64::NAN);
    let error = foot_kinematics_from_markers(
        &foot.time,
        Marker::new("RHEE", &foot.heel.0, &foot.heel.1),
        Marker::new("RLM", &ax, &ay),
        Marker::new("RMT5", &tx, &foot.toe.1),
        &options,
    )
    .expect_err("gap too long");
    let text = error.to_string();
    println!("{text}");
    assert!(
        text.starts_with("marker RLM missing from 7.43 s to 7.61 s (19 samples)"),
        "{text}"
    );
    assert!(matches!(
        error,
        KinematicsError::MarkerGap {
            axis: 'x',
            error: GapError::TooLong { .. },
            ..
        }
    ));
}

// ------------------------------------------------------------- 3. force plate

#[test]
fn cop_and_threshold_from_the_moment_about_the_origin() {
    let time: Vec<f64> = (0..50).map(|i| i as f64 * 0.01).collect();
    let fx: Vec<f64> = time.iter().map(|t| 50.0 * (t - 0.25)).collect();
    let fy: Vec<f64> = time
        .iter()
        .map(|&t| if t < 0.1 { 5.0 } else { 600.0 * (PI * t).sin() })
        .collect();
    let cop: Vec<f64> = time.iter().map(|t| 0.3 + 0.4 * t).collect();
    // M_O = x·Fy − y·Fx with y = 0.
    let moment: Vec<f64> = cop.iter().zip(&fy).map(|(x, f)| x * f).collect();
    let ground = ground_reaction_from_origin_moment(
        &time,
        Series::new("Fx", &fx),
        Series::new("Fy", &fy),
        Series::new("Mz", &moment),
        &ForcePlateOptions::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    for i in 0..time.len() {
        if fy[i] < 20.0 {
            assert!(ground.unloaded[i]);
            assert_eq!(
                (ground.fx[i], ground.fy[i], ground.cop_x[i]),
                (0.0, 0.0, 0.0)
            );
        } else {
            assert!(!ground.unloaded[i]);
            assert!((ground.cop_x[i] - cop[i]).abs() < 1e-12);
            assert_eq!(ground.fx[i], fx[i]);
        }
        assert_eq!((ground.cop_y[i], ground.torque[i]), (0.0, 0.0));
    }
    assert_eq!(ground.stance_phases(), [(0.1, 0.49)]);

    let mut bad = moment.clone();
    bad[7] = f64::NAN;
    let error = ground_reaction_from_origin_moment(
        &time,
        Series::new("FP2.ForX", &fx),
        Series::new("FP2.ForY", &fy),
        Series::new("FP2.MomZ", &bad),
        &ForcePlateOptions::default(),
    )
    .expect_err("NaN");
    assert!(error.to_string().contains("FP2.MomZ is missing"), "{error}");
    assert!(error.to_string().contains("t = 0.07 s"), "{error}");
}

#[test]
fn csu_plate_is_the_force_on_the_foot_with_the_cop_under_it() {
    let raw = data(RAW);
    let ground = ground_reaction_from_origin_moment(
        &raw.time,
        Series::new("FP2.ForX", col(&raw, "FP2.ForX")),
        Series::new("FP2.ForY", col(&raw, "FP2.ForY")),
        Series::new("FP2.MomZ", col(&raw, "FP2.MomZ")),
        &ForcePlateOptions::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let phases = ground.stance_phases();
    println!("FP2 stance (|Fy| ≥ 20 N): {phases:?}");
    assert_eq!(phases.len(), 3);
    let near = |a: f64, b: f64| (a - b).abs() <= 0.03;
    assert!(
        near(phases[0].0, 7.20) && near(phases[0].1, 7.96),
        "{phases:?}"
    );
    assert!(
        near(phases[1].0, 8.40) && near(phases[1].1, 9.15),
        "{phases:?}"
    );
    assert!(near(phases[2].0, 9.59) && phases[2].1 == 10.0, "{phases:?}");

    let heel = col(&raw, "RHEE.PosX");
    let toe = col(&raw, "RMT5.PosX");
    let fx = col(&raw, "FP2.ForX");
    let (mut min_fy, mut behind_heel, mut beyond_toe) = (f64::MAX, f64::MAX, f64::MIN);
    let (mut min_fx, mut max_fx) = (f64::MAX, f64::MIN);
    for (i, &t) in raw.time.iter().enumerate() {
        let in_stance = (7.22..=7.94).contains(&t) || (8.42..=9.13).contains(&t);
        if !in_stance {
            continue;
        }
        // Ground pushes up on the foot.
        min_fy = min_fy.min(ground.fy[i]);
        min_fx = min_fx.min(fx[i]);
        max_fx = max_fx.max(fx[i]);
        if ground.fy[i] > 100.0 {
            behind_heel = behind_heel.min(ground.cop_x[i] - heel[i]);
            beyond_toe = beyond_toe.max(ground.cop_x[i] - toe[i]);
        }
    }
    println!(
        "stance: min Fy {min_fy:.1} N, Fx {min_fx:.1}..{max_fx:.1} N, CoP from {behind_heel:.3} m \
         ahead of RHEE to {beyond_toe:.3} m beyond RMT5 (Fy > 100 N)"
    );
    assert!(min_fy > 20.0);
    assert!(min_fx < -50.0 && max_fx > 50.0, "braking then propulsion");
    // The CoP lies under the foot (the toes reach a few cm past RMT5).
    assert!(behind_heel > 0.0 && beyond_toe < 0.10);
}

// --------------------------------------------------------- 4. csu-hmc trial

#[test]
fn csu_trial_table_has_the_fmu_inputs_and_a_physiological_ankle_moment() {
    let trial = csu_hmc_fmu_inputs(
        &data_path(RAW),
        &MarkerProfile::csu_hmc_right(),
        &MarkerOptions::default(),
        &ForcePlateOptions::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let inputs = &trial.inputs;
    assert_eq!(inputs.len(), 301);
    let names: Vec<&str> = inputs.columns().iter().map(|(n, _)| *n).collect();
    assert_eq!(names, FMU_INPUT_NAMES);
    for (name, values) in inputs.columns() {
        assert!(values.iter().all(|v| v.is_finite()), "{name}");
    }
    for gap in &trial.gaps {
        println!("{gap}");
    }
    let rlm: Vec<(f64, f64, usize)> = trial
        .gaps
        .iter()
        .filter(|g| g.marker == "RLM")
        .map(|g| (g.start_time, g.end_time, g.samples))
        .collect();
    assert_eq!(rlm, [(7.38, 7.38, 1), (7.43, 7.46, 4)]);
    assert!(trial.gaps.iter().all(|g| g.marker == "RLM"));

    let k = &inputs.foot;
    println!(
        "Winter foot: toe_local = ({:.4}, {:.4}) m, L = {:.4} m at t = {} s, m = {:.4} kg, \
         I = {:.6} kg·m², c_local = ({:.4}, {:.4}) m",
        trial.toe_local.x,
        trial.toe_local.y,
        trial.segment_length_m,
        trial.reference_time,
        trial.foot.mass_kg,
        trial.foot.inertia_kgm2,
        k.com_local.x,
        k.com_local.y
    );
    assert!((trial.foot.mass_kg - 0.0145 * 67.2).abs() < 1e-12);
    assert!((trial.segment_length_m - trial.toe_local.norm()).abs() < 1e-15);
    // Skin and marker motion: the RLM–RMT5 distance is not quite constant.
    let raw = data(RAW);
    let lengths: Vec<f64> = (0..raw.len())
        .map(|i| {
            let dx = col(&raw, "RMT5.PosX")[i] - col(&raw, "RLM.PosX")[i];
            let dy = col(&raw, "RMT5.PosY")[i] - col(&raw, "RLM.PosY")[i];
            dx.hypot(dy)
        })
        .filter(|l| l.is_finite())
        .collect();
    let (lo, hi) = (
        lengths.iter().copied().fold(f64::MAX, f64::min),
        lengths.iter().copied().fold(f64::MIN, f64::max),
    );
    println!("RLM–RMT5 distance over the trial: {lo:.4}..{hi:.4} m");
    assert!(hi - lo < 0.02);

    let dynamics = ankle_moment(inputs, &trial.foot);
    let stance = |t: f64| (7.20..=7.96).contains(&t) || (8.40..=9.15).contains(&t);
    let mut peaks = Vec::new();
    for window in [(7.20, 7.96), (8.40, 9.15)] {
        let (i, m) = k
            .time
            .iter()
            .zip(&dynamics.moment)
            .enumerate()
            .filter(|(_, (t, _))| (window.0..=window.1).contains(*t))
            .map(|(i, (_, m))| (i, *m))
            .fold((0, f64::MAX), |a, b| if b.1 < a.1 { b } else { a });
        peaks.push((k.time[i], -m / CSU_HMC_BODY_MASS_KG));
    }
    let max_dorsi = k
        .time
        .iter()
        .zip(&dynamics.moment)
        .filter(|(t, _)| stance(**t))
        .map(|(_, m)| *m / CSU_HMC_BODY_MASS_KG)
        .fold(f64::MIN, f64::max);
    let swing_max = inputs
        .ground
        .unloaded
        .iter()
        .zip(&dynamics.moment)
        .filter(|(unloaded, _)| **unloaded)
        .map(|(_, m)| m.abs())
        .fold(0.0, f64::max);
    println!(
        "peak plantarflexion moment (−M/body mass): {:?} N·m/kg; max dorsiflexion in stance \
         {max_dorsi:.3} N·m/kg; max |M| in swing {swing_max:.2} N·m",
        peaks
    );
    for (t, peak) in &peaks {
        assert!((1.2..=2.0).contains(peak), "{peak} N·m/kg at {t} s");
    }
    assert!(max_dorsi < 0.3, "{max_dorsi}");

    // The same with the plate filtered like the kinematics (6 Hz): a little
    // lower peak, still physiological.
    let filtered = csu_hmc_fmu_inputs(
        &data_path(RAW),
        &MarkerProfile::csu_hmc_right(),
        &MarkerOptions::default(),
        &ForcePlateOptions {
            filter: Filter::default(),
            ..ForcePlateOptions::default()
        },
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let moment = ankle_moment(&filtered.inputs, &filtered.foot).moment;
    let peak = -moment.iter().copied().fold(f64::MAX, f64::min) / CSU_HMC_BODY_MASS_KG;
    println!("with the plate filtered at 6 Hz: peak plantarflexion {peak:.3} N·m/kg");
    assert!((1.2..=2.0).contains(&peak), "{peak}");

    // Written as CSV by the harness and read back: harness/tests/inputs_csv.rs.
}

#[test]
fn csu_trial_with_a_tight_gap_limit_names_the_marker() {
    let error = csu_hmc_fmu_inputs(
        &data_path(RAW),
        &MarkerProfile::csu_hmc_right(),
        &MarkerOptions {
            max_gap_s: 0.03,
            ..MarkerOptions::default()
        },
        &ForcePlateOptions::default(),
    )
    .expect_err("the 7.43–7.46 s gap spans 0.05 s");
    let text = error.to_string();
    println!("{text}");
    assert!(
        text.starts_with("marker RLM missing from 7.43 s to 7.46 s (4 samples)"),
        "{text}"
    );
}

#[test]
fn table_checks_the_grid_and_adds_the_active_force() {
    let tsv = data(TSV);
    let ground = opensim_ground(&tsv);
    let mut foot = opensim_kinematics(&tsv, Filter::None);
    let table = FmuInputTable::new(ground.clone(), foot.clone()).expect("same grid");
    assert!(table.column("muscle.activeForce").is_none());
    let table = table
        .with_active_force(vec![100.0; tsv.len()])
        .expect("one per sample");
    let names: Vec<&str> = table.columns().iter().map(|(n, _)| *n).collect();
    assert_eq!(names.len(), 13);
    assert_eq!(names[12], "muscle.activeForce");
    assert_eq!(table.column("cop.y"), Some(col(&tsv, "cop_r_y_m")));
    let error = FmuInputTable::new(ground.clone(), foot.clone())
        .and_then(|t| t.with_active_force(vec![0.0; 3]))
        .expect_err("wrong length");
    assert!(
        error
            .to_string()
            .contains("muscle.activeForce: 3 values for 151 times"),
        "{error}"
    );
    foot.time[10] += 0.001;
    let error = FmuInputTable::new(ground, foot).expect_err("different grid");
    assert!(
        matches!(error, KinematicsError::TimeMismatch { .. }),
        "{error}"
    );
}
