//! `harness versus`: an EMG-driven run against an ID-driven one (`harness::versus`).

use clap::Args;
use harness::plot::{Plots, PLOTS_HELP};
use harness::run::RunConfig;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness versus`.
#[derive(Args)]
pub struct VersusArgs {
    /// The spec, e.g. examples/rajagopal-walk/comparison.toml (paths relative to it).
    spec: PathBuf,
    /// The FMU [default: <workspace>/target/fmu/Achilles.fmu]
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Folder for the results.
    #[arg(long, value_name = "DIR", default_value = "out/versus")]
    out: PathBuf,
    #[arg(long, value_name = "svg|png|none", default_value_t = Plots::Svg, help = PLOTS_HELP)]
    plots: Plots,
}

/// Runs the spec's comparison and prints its summary and the files written.
pub fn run(args: VersusArgs) -> Result<ExitCode, String> {
    let fmu = args.fmu.unwrap_or_else(RunConfig::default_fmu);
    let (outcome, files) =
        harness::versus::run(&args.spec, &fmu, &args.out, args.plots, super::progress())?;
    print!("{}", harness::versus::report::summary_text(&outcome));
    for m in &outcome.messages {
        eprintln!("harness: {m}");
    }
    super::print_files(&files, args.plots);
    Ok(ExitCode::SUCCESS)
}
