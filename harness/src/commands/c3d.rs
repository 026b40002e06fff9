//! `harness c3d`: a C3D file's contents as CSV tables (`harness::c3d::export`).

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness c3d`.
#[derive(Args)]
pub struct C3dArgs {
    /// The .c3d file.
    file: PathBuf,
    /// Folder for the CSV tables.
    #[arg(long, value_name = "DIR", default_value = "out/c3d")]
    output: PathBuf,
    /// The centre of pressure and free moment only while the force normal to the plate
    /// exceeds this, N.
    #[arg(long, value_name = "N", default_value_t = harness::c3d::DEFAULT_COP_THRESHOLD_N)]
    cop_threshold: f64,
}

/// Reads the file, writes the tables and prints a one-line summary.
pub fn run(args: C3dArgs) -> Result<ExitCode, String> {
    let C3dArgs {
        file,
        output,
        cop_threshold,
    } = args;
    if !(cop_threshold.is_finite() && cop_threshold >= 0.0) {
        return Err(format!(
            "--cop-threshold must be a number >= 0, not {cop_threshold}"
        ));
    }
    let options = harness::c3d::ReadOptions {
        cop_threshold_n: cop_threshold,
        ..harness::c3d::ReadOptions::default()
    };
    let c3d = harness::c3d::C3d::read_with(&file, options).map_err(|e| e.to_string())?;
    harness::c3d::export::write_tables(&c3d, &output)?;
    println!(
        "{}: {} ({:?}), {} points x {} frames at {} Hz, {} analog channels at {} Hz, {} plates, {} events{}; tables in {}",
        file.display(),
        c3d.processor.name(),
        c3d.storage,
        c3d.points.labels.len(),
        c3d.points.frames,
        c3d.points.rate_hz,
        c3d.analogs.labels.len(),
        c3d.analogs.rate_hz,
        c3d.plates.len(),
        c3d.events.len(),
        c3d.mass.as_ref().map(|(m, p)| format!(", mass {m} kg ({p})")).unwrap_or_default(),
        output.display()
    );
    Ok(ExitCode::SUCCESS)
}
