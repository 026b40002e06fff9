//! `harness batch`: a folder of gait-lab trials on all cores (`harness::run::batch`).

use super::lab::{self, LabArgs};
use super::run::settings;
use super::{code, progress};
use clap::Args;
use harness::plot::Plots;
use harness::run::batch::{expand, run_batch, summary_text, BatchConfig};
use harness::run::lab::LabRunConfig;
use harness::run::RunConfig;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness batch`.
#[derive(Args)]
pub struct BatchArgs {
    /// Glob patterns of the trials, e.g. 'lab/**/*.c3d' (quoted, so the harness expands
    /// them: `**` is any depth of folders; a folder reached twice through links is walked
    /// once, a file reached twice runs once).
    #[arg(required = true, value_name = "PATTERN")]
    patterns: Vec<String>,
    /// The FMU [default: <workspace>/target/fmu/Achilles.fmu]
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// The folder of results.
    #[arg(long, value_name = "DIR", default_value = "out/batch")]
    output: PathBuf,
    /// Each trial's charts: none (the default: drawing them takes longer than the trials
    /// themselves), svg, or png (SVG and a PNG beside each).
    #[arg(long, value_name = "svg|png|none", default_value_t = Plots::None)]
    plots: Plots,
    /// A CSV of body masses, header `name,body_mass_kg`: a name is a trial's file stem or
    /// its path below the folder the trials share, else a subject's (SUBJECTS:NAMES). Per
    /// trial: its row, else its subject's, else --body-mass, else the C3D's mass, else the
    /// trial fails; a row that names no trial is an error.
    #[arg(long, value_name = "FILE")]
    masses: Option<PathBuf>,
    /// A parameter or start value of every trial's FMU, as `harness run --set` takes it
    /// (after the trial's own: drive, anthropometry, body mass, toe); repeatable, applied
    /// after --start-values. One that names no variable stops the batch before it runs.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A file of `name = value` lines for every trial's FMU, applied before the --set values.
    #[arg(long, value_name = "FILE")]
    start_values: Option<PathBuf>,
    /// Exit with code 3 if the FMU sent any warning or error message in any trial (code 5,
    /// a failed trial, comes first); the trials it warned in are listed.
    #[arg(long)]
    strict: bool,
    #[command(flatten)]
    lab: LabArgs,
}

/// Runs the trials, prints the batch summary; exit code 5 when some failed.
pub fn run(args: BatchArgs) -> Result<ExitCode, String> {
    let fmu = args.fmu.unwrap_or_else(RunConfig::default_fmu);
    let strict = args.strict;
    let config = BatchConfig {
        trial: LabRunConfig {
            plots: args.plots,
            settings: settings(args.start_values.as_deref(), &args.set)?,
            ..lab::config(args.lab, fmu, PathBuf::new())?
        },
        masses: args.masses,
        progress: progress(),
        ..BatchConfig::new(PathBuf::new(), expand(&args.patterns)?, args.output)
    };
    let result = run_batch(&config).map_err(|e| e.to_string())?;
    print!("{}", summary_text(&result));
    println!("{}", args.plots.note());
    if result.failed().next().is_some() {
        return Ok(ExitCode::from(code::TRIALS_FAILED));
    }
    let warned: Vec<(String, u64)> = result
        .trials
        .iter()
        .filter_map(|t| {
            let messages = lab::fmu_messages(t.result.as_ref().ok()?);
            (messages > 0).then(|| (t.file.display().to_string(), messages))
        })
        .collect();
    if strict && !warned.is_empty() {
        let total: u64 = warned.iter().map(|w| w.1).sum();
        eprintln!(
            "harness: --strict: the FMU sent {total} warning/error message(s), in {} of the \
             trials:",
            warned.len()
        );
        for (file, messages) in warned {
            eprintln!("harness:   {file}: {messages}");
        }
        return Ok(ExitCode::from(code::STRICT));
    }
    Ok(ExitCode::SUCCESS)
}
