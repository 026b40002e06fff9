//! What both bench binaries (`do_step`, FMI 2.0; `do_step3`, FMI 3.0) feed the FMU:
//! the step, the trial's inputs, where the packaged FMU is.

// (each binary uses part of it)
#![allow(dead_code)]

use achilles::vr;
use std::ffi::c_int;
use std::path::{Path, PathBuf};

/// The step of the force and length drives (s).
pub const H: f64 = 1e-3;

/// Inputs set before every step, cycling through `rows`: values and first derivatives.
pub struct Feed {
    pub vrs: Vec<u32>,
    pub orders: Vec<c_int>,
    pub values: Vec<Vec<f64>>,
    pub slopes: Vec<Vec<f64>>,
    /// Whether the loop also steps (`false`: only the set calls, to subtract).
    pub step: bool,
    /// Model Exchange: the values only (a solver sets no derivatives).
    pub values_only: bool,
}

/// The workspace's `data/` trial: OpenSim subject01's right foot, 151 samples at 60 Hz.
pub fn trial_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(
        "../data/opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv",
    )
}

/// The trial's 12 inverse-dynamics inputs per sample, and their slopes to the next
/// sample (as `harness run` passes them), with the sample interval.
pub fn trial_feed(step: bool) -> (Feed, f64) {
    let columns = [
        (vr::GRF_X, "grf_r_fx_N"),
        (vr::GRF_Y, "grf_r_fy_N"),
        (vr::COP_X, "cop_r_x_m"),
        (vr::COP_Y, "cop_r_y_m"),
        (vr::GRF_TORQUE, "grf_r_torque_z_Nm"),
        (vr::ANKLE_X, "ankle_r_x_m"),
        (vr::ANKLE_Y, "ankle_r_y_m"),
        (vr::FOOT_ANGLE, "foot_r_angle_rad"),
        (vr::FOOT_OMEGA, "foot_r_omega_radps"),
        (vr::FOOT_ALPHA, "foot_r_alpha_radps2"),
        (vr::FOOT_COM_AX, "foot_r_com_ax_mps2"),
        (vr::FOOT_COM_AY, "foot_r_com_ay_mps2"),
    ];
    let path = trial_file();
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split('\t').collect();
    let index = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let time_column = index("time_s");
    let picks: Vec<usize> = columns.iter().map(|(_, name)| index(name)).collect();
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split('\t').map(|x| x.trim().parse().unwrap()).collect())
        .collect();
    let h = (rows[rows.len() - 1][time_column] - rows[0][time_column]) / (rows.len() - 1) as f64;
    let values: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| picks.iter().map(|&i| r[i]).collect())
        .collect();
    // Cycle through the intervals 0→1 … (n−2)→(n−1): n − 1 (value, slope) pairs.
    let slopes: Vec<Vec<f64>> = (0..values.len() - 1)
        .map(|k| {
            (0..columns.len())
                .map(|j| (values[k + 1][j] - values[k][j]) / h)
                .collect()
        })
        .collect();
    let values = values[..values.len() - 1].to_vec();
    let feed = Feed {
        vrs: columns.iter().map(|(vr, _)| *vr).collect(),
        orders: vec![1; columns.len()],
        values,
        slopes,
        step,
        values_only: false,
    };
    (feed, h)
}

/// The packaged Achilles FMU, if it exists.
pub fn packaged_fmu() -> Option<PathBuf> {
    Some(harness::run::RunConfig::measured_fmu()).filter(|p| p.exists())
}
