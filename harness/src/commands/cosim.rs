//! `harness cosim`: an SSP system co-simulated (`harness::cosim`).

use super::{code, megabytes};
use clap::{Args, ValueEnum};
use harness::cosim::{cosimulate, summary_text, CosimConfig, Scheme};
use harness::plot::{Plots, PLOTS_HELP};
use harness::run::MAX_MEMORY_BYTES;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness cosim`.
#[derive(Args)]
pub struct CosimArgs {
    /// The system: an `.ssp` archive, or a folder holding SystemStructure.ssd.
    system: PathBuf,
    /// Communication step h, s [default: the smallest DefaultExperiment stepSize of the FMUs]
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    /// Start time, s [default: the SSD's DefaultExperiment startTime, else 0]
    #[arg(long, value_name = "T")]
    start_time: Option<f64>,
    /// Stop time, s [default: the SSD's DefaultExperiment stopTime]
    #[arg(long, value_name = "T")]
    stop_time: Option<f64>,
    /// Coupling scheme: gauss-seidel (one FMU after the other in a dependency order) or
    /// jacobi (all from the values at the start of the step, as fmpy's simulate_ssp)
    #[arg(long, value_enum, default_value_t = SchemeArg::GaussSeidel)]
    scheme: SchemeArg,
    /// First-order input derivatives to FMUs that can interpolate inputs (auto), or inputs
    /// held over each step (off)
    #[arg(long, value_enum, default_value_t = InputDerivatives::Auto)]
    input_derivatives: InputDerivatives,
    /// Folder for results.csv, summary.txt and the plots.
    #[arg(long, value_name = "DIR", default_value = "out/cosim")]
    output: PathBuf,
    #[arg(long, value_name = "svg|png|none", default_value_t = Plots::Svg, help = PLOTS_HELP)]
    plots: Plots,
    /// Refuse a run that would hold more than this many MB (time base, connector values).
    #[arg(long, value_name = "MB", default_value_t = MAX_MEMORY_BYTES >> 20)]
    max_memory: u64,
    #[command(flatten)]
    solver: super::SolverArgs,
}

/// `--scheme`, [`Scheme`]'s values (the library knows no clap).
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SchemeArg {
    /// One after the other, each seeing the new outputs of those before it.
    GaussSeidel,
    /// All from the values at the start of the step.
    Jacobi,
}

impl From<SchemeArg> for Scheme {
    fn from(scheme: SchemeArg) -> Self {
        match scheme {
            SchemeArg::GaussSeidel => Scheme::GaussSeidel,
            SchemeArg::Jacobi => Scheme::Jacobi,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum InputDerivatives {
    Auto,
    Off,
}

/// Co-simulates the system, prints the summary, the files written and the FMUs'
/// messages; exit code 4 when an FMU stopped the run.
pub fn run(args: CosimArgs) -> Result<ExitCode, String> {
    let config = CosimConfig {
        step: args.step,
        start_time: args.start_time,
        stop_time: args.stop_time,
        scheme: args.scheme.into(),
        input_derivatives: args.input_derivatives == InputDerivatives::Auto,
        out: Some(args.output),
        plots: args.plots,
        max_memory: megabytes(args.max_memory)?,
        relative_tolerance: args.solver.relative_tolerance,
        absolute_tolerance: args.solver.absolute_tolerance,
        max_step: args.solver.max_step,
        ..CosimConfig::new(args.system)
    };
    let result = cosimulate(&config).map_err(|e| e.to_string())?;
    print!("{}", summary_text(&result));
    println!();
    super::print_files(&result.files, args.plots);
    for w in &result.warnings {
        eprintln!("harness: warning: {w}");
    }
    for (component, messages) in &result.messages {
        for kind in &messages.kinds {
            eprintln!("harness: {component}: {kind}");
        }
    }
    match &result.stopped {
        Some(why) => {
            eprintln!(
                "harness: {why}; the results end at t = {} s",
                result.time.last().unwrap_or(&0.0)
            );
            Ok(ExitCode::from(code::DISCARDED))
        }
        None => Ok(ExitCode::SUCCESS),
    }
}
