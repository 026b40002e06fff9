//! `harness run`: an FMU driven by recordings (`harness::run`), or by a gait-lab trial
//! (a .c3d `--input`: `harness::run::lab`, through [`super::lab`]).

use super::lab::{self, LabArgs};
use super::{code, megabytes, print_files, progress};
use clap::Args;
use harness::compare::Tolerance;
use harness::plot::{Plots, PLOTS_HELP};
use harness::run::lab::{is_c3d, LabRunConfig};
use harness::run::MAX_MEMORY_BYTES;
use harness::run::{default_trial, report, run_fmu, RunConfig, RunResult, Setting};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness run`.
#[derive(Args, Default)]
pub struct RunArgs {
    /// The FMU (a .fmu file or an unzipped directory) [default: <workspace>/target/fmu/Achilles.fmu]
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// A recording (.mot, .sto, .trc, .csv, .tsv, .txt); repeat for several. The first
    /// one's times are the time base. Without any: the built-in OpenSim trial. A gait lab's
    /// .c3d (or a .zip holding one) runs both feet from its markers and force plates, each
    /// stance against the file's own ankle moment when it has one.
    #[arg(long = "input", value_name = "FILE")]
    inputs: Vec<PathBuf>,
    /// TOML file assigning recording columns to FMU inputs ([columns] "grf.x" = "col").
    /// Without one, columns named like FMU inputs feed them.
    #[arg(long, value_name = "FILE")]
    mapping: Option<PathBuf>,
    /// A parameter or start value, applied before initialization; Enumerations by item
    /// name (drive=inverseDynamics). Repeatable; applied after --start-values.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A file of `name = value` lines, applied before the --set values.
    #[arg(long, value_name = "FILE")]
    start_values: Option<PathBuf>,
    /// Reference column to compare with, from the inputs or --reference-file.
    #[arg(long, value_name = "COLUMN")]
    reference: Option<String>,
    /// A recording holding the reference column.
    #[arg(long, value_name = "FILE")]
    reference_file: Option<PathBuf>,
    /// The FMU output compared with the reference [default: ankle.moment]
    #[arg(long, value_name = "OUTPUT")]
    compare: Option<String>,
    /// Exit with code 6 if the RMS error exceeds this (output's unit).
    #[arg(long, value_name = "X")]
    tolerance_rms: Option<f64>,
    /// Exit with code 6 if the largest |error| exceeds this (output's unit).
    #[arg(long, value_name = "X")]
    tolerance_max: Option<f64>,
    /// Folder for results.csv, summary.txt, comparison.*, fmpy_input.csv and plots.
    #[arg(long, value_name = "DIR", default_value = "out/run")]
    out: PathBuf,
    #[arg(long, value_name = "svg|png|none", default_value_t = Plots::Svg, help = PLOTS_HELP)]
    plots: Plots,
    /// Uniform communication step in s [default: the first input's sample times;
    /// without --input, the FMU's DefaultExperiment stepSize]
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    #[command(flatten)]
    lab: LabArgs,
    /// The FMU interface to step: co-simulation or model-exchange [default: co-simulation
    /// when the FMU has it, else model-exchange]
    #[arg(long, value_name = "INTERFACE")]
    interface: Option<String>,
    #[command(flatten)]
    solver: super::SolverArgs,
    /// Exit with code 3 if the FMU sent any warning or error message.
    #[arg(long)]
    strict: bool,
    /// Refuse a run that would hold more than this many MB (time base, inputs, outputs).
    #[arg(long, value_name = "MB", default_value_t = MAX_MEMORY_BYTES >> 20)]
    max_memory: u64,
}

impl RunArgs {
    /// `harness` with no subcommand: `harness run` with its defaults.
    pub fn defaults() -> Self {
        RunArgs {
            out: PathBuf::from("out/run"),
            max_memory: MAX_MEMORY_BYTES >> 20,
            ..RunArgs::default()
        }
    }
}

/// Runs the FMU (a .c3d input: both feet of the trial), prints the summary and the
/// files written, and picks the exit code.
pub fn run(args: RunArgs) -> Result<ExitCode, String> {
    if let [input] = args.inputs.as_slice() {
        if is_c3d(input) {
            return c3d_run(args);
        }
    }
    refuse_lab_options(&args)?;
    let path = args.fmu.clone().unwrap_or_else(RunConfig::default_fmu);
    let fmu = harness::run::open(&path).map_err(|e| e.to_string())?;
    // Without --input and --stop-time the built-in trial, if this FMU takes it; any
    // other FMU runs to its DefaultExperiment stopTime.
    let built_in =
        args.inputs.is_empty() && args.lab.stop_time.is_none() && default_trial::fits(&fmu);
    let strict = args.strict;
    let config = config(args, path, built_in)?;
    if built_in {
        println!(
            "Default trial: OpenSim subject01 walking, right foot, through {} \
             (drive = inverseDynamics, the OpenSim model's foot), against OpenSim's ankle moment.\n",
            config.fmu.display()
        );
    }
    let result: RunResult = run_fmu(&fmu, &config).map_err(|e| e.to_string())?;
    print!("{}", report::summary_text(&config, &result, None));
    println!();
    print_files(&result.files, config.plots);
    print_fmu_messages(&result);
    Ok(exit_code(&result, strict))
}

/// Refuses a C3D among other recordings, and the C3D-only options without a C3D.
fn refuse_lab_options(args: &RunArgs) -> Result<(), String> {
    if let Some(c3d) = args.inputs.iter().find(|i| is_c3d(i)) {
        return Err(format!(
            "{}: a C3D trial is run on its own (one --input), not with other recordings",
            c3d.display()
        ));
    }
    if args.lab.marker_profile.is_some() {
        return Err("--marker-profile is for a .c3d --input".into());
    }
    if args.lab.plate_cutoff.is_some() {
        return Err("--plate-cutoff is for a .c3d --input".into());
    }
    if args.lab.lab_moment.is_some() || args.lab.subject.is_some() {
        return Err("--lab-moment and --subject are for a .c3d --input".into());
    }
    Ok(())
}

/// The exit code of a finished run, after saying on stderr why it is not 0: a discarded
/// step, an exceeded tolerance, FMU messages under `--strict`.
fn exit_code(result: &RunResult, strict: bool) -> ExitCode {
    if let Some(stopped) = &result.trajectory.stopped {
        eprintln!(
            "harness: {stopped}; the results end at t = {} s",
            stopped.time
        );
        if !stopped.terminated {
            return ExitCode::from(code::DISCARDED);
        }
    }
    if let Some(c) = &result.comparison {
        for e in &result.exceeded {
            eprintln!("harness: {} vs {}: {e}", c.output, c.reference);
        }
    }
    if !result.exceeded.is_empty() {
        return ExitCode::from(code::TOLERANCE);
    }
    if strict && !result.trajectory.messages.is_empty() {
        eprintln!(
            "harness: --strict: the FMU sent {} warning/error message(s)",
            result.trajectory.messages.total()
        );
        return ExitCode::from(code::STRICT);
    }
    ExitCode::SUCCESS
}

/// `harness run --input trial.c3d`: both feet, done by `harness::run::lab::run_c3d`.
fn c3d_run(args: RunArgs) -> Result<ExitCode, String> {
    let unused = [
        ("--mapping", args.mapping.is_some()),
        ("--reference", args.reference.is_some()),
        ("--reference-file", args.reference_file.is_some()),
        ("--compare", args.compare.is_some()),
        ("--tolerance-rms", args.tolerance_rms.is_some()),
        ("--tolerance-max", args.tolerance_max.is_some()),
        ("--step", args.step.is_some()),
        ("--interface", args.interface.is_some()),
        (
            "--relative-tolerance",
            args.solver.relative_tolerance.is_some(),
        ),
        (
            "--absolute-tolerance",
            args.solver.absolute_tolerance.is_some(),
        ),
        ("--max-step", args.solver.max_step.is_some()),
    ];
    if let Some((option, _)) = unused.iter().find(|(_, given)| *given) {
        return Err(format!(
            "{option} is not used with a .c3d input (its markers and plates feed the FMU, \
             its own ankle moment is the reference)"
        ));
    }
    let fmu = args.fmu.unwrap_or_else(RunConfig::default_fmu);
    let config = LabRunConfig {
        settings: settings(args.start_values.as_deref(), &args.set)?,
        out: Some(args.out),
        progress: progress(),
        plots: args.plots,
        ..lab::config(args.lab, fmu, args.inputs[0].clone())?
    };
    lab::run(&config, args.strict)
}

/// `--start-values FILE`'s assignments, then each `--set NAME=VALUE` (`harness run`'s
/// and `harness batch`'s).
pub(super) fn settings(
    start_values: Option<&std::path::Path>,
    set: &[String],
) -> Result<Vec<Setting>, String> {
    let mut settings = Vec::new();
    if let Some(path) = start_values {
        settings.extend(Setting::read_file(path).map_err(|e| e.to_string())?);
    }
    for text in set {
        settings.push(Setting::parse(text).map_err(|e| e.to_string())?);
    }
    Ok(settings)
}

/// The configuration the options describe for `fmu`: the built-in trial when
/// `built_in`, with the options given laid over it.
fn config(args: RunArgs, fmu: PathBuf, built_in: bool) -> Result<RunConfig, String> {
    let mut config = if built_in {
        default_trial::config().map_err(|e| e.to_string())?
    } else {
        let mut config = RunConfig::new(fmu.clone());
        config.inputs = args.inputs;
        config
    };
    config.fmu = fmu;
    if args.mapping.is_some() {
        config.mapping = args.mapping;
    }
    config
        .settings
        .extend(settings(args.start_values.as_deref(), &args.set)?);
    if args.reference.is_some() {
        config.reference = args.reference;
    }
    config.reference_file = args.reference_file;
    if args.compare.is_some() {
        config.compare = args.compare;
    }
    config.tolerance = Tolerance {
        rms: args.tolerance_rms,
        max: args.tolerance_max,
    };
    if args.lab.body_mass.is_some() {
        config.body_mass = args.lab.body_mass;
    }
    config.out = Some(args.out);
    config.plots = args.plots;
    config.step = args.step;
    config.start_time = args.lab.start_time;
    config.stop_time = args.lab.stop_time;
    config.fill_gaps = args.lab.fill_gaps;
    config.interface = args
        .interface
        .as_deref()
        .map(harness::run::Interface::parse)
        .transpose()?;
    config.relative_tolerance = args.solver.relative_tolerance;
    config.absolute_tolerance = args.solver.absolute_tolerance;
    config.max_step = args.solver.max_step;
    config.max_memory = megabytes(args.max_memory)?;
    config.progress = progress();
    Ok(config)
}

/// The FMU's warnings and errors, one line per kind, on stderr.
pub fn print_fmu_messages(result: &RunResult) {
    let messages = &result.trajectory.messages;
    for kind in &messages.kinds {
        eprintln!("harness: {kind}");
    }
    if messages.uncounted_kinds > 0 {
        eprintln!(
            "harness: and {} more FMU message(s) of further kinds",
            messages.uncounted_kinds
        );
    }
}
