//! `harness markers`: the thesis' marker-driven inverse dynamics on the csu-hmc trial
//! (`harness::run::markers`); a .c3d `--input` runs as `harness run --input` does.

use super::{code, lab, progress};
use clap::Args;
use harness::kinematics::lab::LabOptions;
use harness::kinematics::profile::{FootMarkers, MarkerProfile};
use harness::kinematics::{Filter, ForcePlateOptions, MarkerOptions};
use harness::plot::{Plots, PLOTS_HELP};
use harness::run::lab::{is_c3d, LabRunConfig};
use harness::run::{report, RunConfig};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness markers`.
#[derive(Args)]
pub struct MarkersArgs {
    /// The FMU [default: <workspace>/target/fmu/Achilles.fmu]
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// The recording [default: <workspace>/data/csu-hmc-leg2d/rawdata.txt]; a .c3d (or a
    /// .zip of one) runs as `harness run --input FILE` does, with these options.
    #[arg(long, value_name = "FILE")]
    input: Option<PathBuf>,
    /// Longest marker gap filled by interpolation, s; a longer one is an error.
    #[arg(long, value_name = "S", default_value_t = 0.1)]
    max_gap: f64,
    /// Low-pass cutoff of the marker trajectories, Hz (zero-lag Butterworth).
    #[arg(long, value_name = "HZ", default_value_t = harness::signal::DEFAULT_CUTOFF_HZ)]
    cutoff: f64,
    /// Folder for marker_inputs.csv, results.csv, summary.txt and plots.
    #[arg(long, value_name = "DIR", default_value = "out/markers")]
    out: PathBuf,
    #[arg(long, value_name = "svg|png|none", default_value_t = Plots::Svg, help = PLOTS_HELP)]
    plots: Plots,
    /// A TOML marker profile ([left]/[right] heel, ankle, toe, ankle_centre); the csu-hmc
    /// recording's plate FP2 is the right belt, so its [right] markers are used
    /// [default: the built-in csu-hmc profile, RHEE RLM RMT5; for a .c3d the built-in
    /// profile its markers fit]
    #[arg(long, value_name = "FILE")]
    marker_profile: Option<PathBuf>,
}

/// Derives the FMU inputs from the markers and the plate, runs the FMU, prints the
/// summary and the files written.
pub fn run(args: MarkersArgs) -> Result<ExitCode, String> {
    let options = MarkerOptions {
        max_gap_s: args.max_gap,
        filter: Filter::Butterworth {
            cutoff_hz: args.cutoff,
        },
        ..MarkerOptions::default()
    };
    let fmu = args.fmu.unwrap_or_else(RunConfig::default_fmu);
    if let Some(c3d) = args.input.as_ref().filter(|i| is_c3d(i)) {
        let config = LabRunConfig {
            out: Some(args.out.clone()),
            progress: progress(),
            options: LabOptions {
                markers: options,
                ..Default::default()
            },
            profile: args.marker_profile,
            plots: args.plots,
            ..LabRunConfig::new(fmu, c3d.clone())
        };
        return lab::run(&config, false);
    }
    let foot = right_foot(args.marker_profile.as_ref())?;
    let mut prepared = harness::run::markers::csu_hmc(
        fmu,
        args.input.as_deref(),
        &args.out,
        &foot,
        &options,
        &ForcePlateOptions::default(),
    )
    .map_err(|e| e.to_string())?;
    prepared.config.progress = progress();
    prepared.config.plots = args.plots;
    println!(
        "Marker-driven inverse dynamics ({}, {}, {}; plate FP2), Winter's foot for {} kg",
        foot.heel,
        foot.ankle_centre.as_deref().unwrap_or(&foot.ankle),
        foot.toe,
        prepared.body_mass
    );
    if prepared.gaps.is_empty() {
        println!("marker gaps: none");
    }
    for gap in &prepared.gaps {
        println!("marker gap filled: {gap}");
    }
    println!("derived inputs: {}\n", prepared.input_table.display());
    let result = harness::run::run(&prepared.config).map_err(|e| e.to_string())?;
    print!("{}", report::summary_text(&prepared.config, &result, None));
    super::print_files(&result.files, args.plots);
    super::run::print_fmu_messages(&result);
    match &result.trajectory.stopped {
        Some(stopped) if !stopped.terminated => {
            eprintln!(
                "harness: {stopped}; the results end at t = {} s",
                stopped.time
            );
            Ok(ExitCode::from(code::DISCARDED))
        }
        _ => Ok(ExitCode::SUCCESS),
    }
}

/// The profile's [right] markers (plate FP2 is the csu-hmc recording's right belt), or
/// the built-in csu-hmc ones.
fn right_foot(profile: Option<&PathBuf>) -> Result<FootMarkers, String> {
    match profile {
        None => Ok(MarkerProfile::csu_hmc_right()),
        Some(path) => MarkerProfile::read_toml(path)?.right.ok_or_else(|| {
            format!(
                "{}: has no [right] markers, and the csu-hmc recording's plate FP2 is the \
                 right belt",
                path.display()
            )
        }),
    }
}
