//! `harness`: steps FMI 2.0 Co-Simulation FMUs through their C ABI.
//!
//! `harness run` (the default) drives an FMU with recorded data; `harness demo` runs the
//! thesis' closed-form responses. The work is done by `harness::run` and
//! `harness::demo`; this file only parses and prints.

use clap::{Args, Parser, Subcommand};
use harness::compare::Tolerance;
use harness::run::{
    default_trial, report, run, run_fmu, RunConfig, RunResult, Setting, MAX_MEMORY_BYTES,
};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// One exit code per outcome, the same for every subcommand, so that a script can tell a
/// typo from a regression: 2 stays clap's usage error (and bash's "misuse" convention).
mod code {
    /// An error: bad input, a file that cannot be read or written, an FMU that failed.
    pub const ERROR: u8 = 1;
    /// The FMU sent a warning or error message and `--strict` was given.
    pub const STRICT: u8 = 3;
    /// An FMU discarded a step: the results up to there are written.
    pub const DISCARDED: u8 = 4;
    /// Some trials of a batch failed (the others ran).
    pub const TRIALS_FAILED: u8 = 5;
    /// A `--tolerance-rms`/`--tolerance-max` was exceeded.
    pub const TOLERANCE: u8 = 6;
}

/// Every subcommand's `--help` ends with this (clap prints it after the options).
const EXIT_CODES: &str = "Exit codes (the same for every subcommand):
  0  done
  1  error (bad input, unreadable file, failed FMU, a trial that measured nothing)
  2  usage error (unknown option, bad option value)
  3  the FMU sent warnings or errors and --strict was given
  4  an FMU discarded a step (the results up to there are written)
  5  some trials of a batch failed (the others ran)
  6  a --tolerance-rms or --tolerance-max was exceeded";

#[derive(Parser)]
#[command(
    about = "Step FMI 2.0 Co-Simulation FMUs (Achilles.fmu by default) through their C ABI",
    after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Drive an FMU with recorded data, summarise the peaks and compare with a reference
    /// (the default). With no --input: OpenSim's subject01 right foot through the
    /// inverse-dynamics drive, against OpenSim's ankle moment (any other FMU runs to
    /// --stop-time or its DefaultExperiment stopTime).
    #[command(after_help = EXIT_CODES)]
    Run(Box<RunArgs>),
    /// The thesis' marker-driven inverse dynamics on the csu-hmc planar walking trial
    /// (markers RHEE, RLM, RMT5, plate FP2, 67.2 kg, Winter's foot) through the FMU.
    #[command(after_help = EXIT_CODES)]
    Markers {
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
        /// A TOML marker profile ([left]/[right] heel, ankle, toe, ankle_centre); the csu-hmc
        /// recording's plate FP2 is the right belt, so its [right] markers are used
        /// [default: the built-in csu-hmc profile, RHEE RLM RMT5; for a .c3d the built-in
        /// profile its markers fit]
        #[arg(long, value_name = "FILE")]
        marker_profile: Option<PathBuf>,
    },
    /// Estimate b, k2, k1 (and α) from a recorded trial: the thesis' equation-error fit and an
    /// output-error fit of the model, 95 % intervals, identifiability, FMU start values; with
    /// --estimate, muscle.maxForce and the activation time constants from recordings of the
    /// joint or length drive (the excitation) and a target force or moment.
    #[command(after_help = EXIT_CODES)]
    Fit(Box<harness::fit::cli::FitArgs>),
    /// Co-simulate the FMUs of an SSP 1.0 system (`.ssp` archive or unpacked folder) at a
    /// fixed communication step; writes results.csv (`time`, then `component.connector` for
    /// every connector), summary.txt and plots.
    #[command(after_help = EXIT_CODES)]
    Cosim(CosimArgs),
    /// Read a C3D file and write what it holds as CSV: info.csv, points.csv (with residuals
    /// and camera masks), analogs.csv (scaled), plates.csv (ground reaction on the foot,
    /// moment about the plate centre, centre of pressure, free moment; lab frame) and
    /// events.csv.
    #[command(after_help = EXIT_CODES)]
    C3d {
        /// The .c3d file.
        file: PathBuf,
        /// Folder for the CSV tables.
        #[arg(long, value_name = "DIR", default_value = "out/c3d")]
        output: PathBuf,
        /// The centre of pressure and free moment only while the force normal to the plate
        /// exceeds this, N.
        #[arg(long, value_name = "N", default_value_t = harness::c3d::DEFAULT_COP_THRESHOLD_N)]
        cop_threshold: f64,
    },
    /// Run a folder of gait-lab trials (.c3d, or .zip holding one) as `run --input` does,
    /// on all cores: one folder of results per trial and OUT/batch.csv with a row per
    /// stance; a bad file (or a trial that measured no stance) is listed with its error at
    /// the end.
    #[command(after_help = EXIT_CODES)]
    Batch {
        /// Glob patterns of the trials, e.g. 'lab/**/*.c3d' (quoted, so the harness
        /// expands them: `**` is any depth of folders).
        #[arg(required = true, value_name = "PATTERN")]
        patterns: Vec<String>,
        /// The FMU [default: <workspace>/target/fmu/Achilles.fmu]
        #[arg(long)]
        fmu: Option<PathBuf>,
        /// The folder of results.
        #[arg(long, value_name = "DIR", default_value = "out/batch")]
        output: PathBuf,
        /// Draw each trial's charts too (SVG and PNG; slower than the trials themselves).
        #[arg(long)]
        plots: bool,
        /// Low-pass the force plates at this cutoff, Hz, before inverse dynamics (as `run`)
        #[arg(long, value_name = "HZ")]
        plate_cutoff: Option<f64>,
    },
    /// Raw EMG to linear envelopes, as gait labs process it: zero-lag Butterworth band-pass,
    /// full-wave rectification, zero-lag low-pass, normalisation (scipy's butter + sosfiltfilt).
    /// Writes a CSV with `time` and one column per channel, for `harness run --input`.
    #[command(after_help = EXIT_CODES)]
    Emg(EmgArgs),
    /// An EMG-driven run against an ID-driven one, per stance, from a TOML spec (the two
    /// runs, the stances, the .osim muscles of the a priori muscle.maxForce): peaks and
    /// times, r, RMS and the least-squares muscle.maxForce of the tendon force and the ankle
    /// moment. Writes curves.csv, tendon_force.svg/.png, ankle_moment.svg/.png,
    /// comparison.md and comparison.json.
    #[command(after_help = EXIT_CODES)]
    Versus {
        /// The spec, e.g. examples/rajagopal-walk/comparison.toml (paths relative to it).
        spec: PathBuf,
        /// The FMU [default: <workspace>/target/fmu/Achilles.fmu]
        #[arg(long)]
        fmu: Option<PathBuf>,
        /// Folder for the results.
        #[arg(long, value_name = "DIR", default_value = "out/versus")]
        out: PathBuf,
    },
    /// The thesis' passive creep and isometric responses through the FMU, against their closed forms.
    #[command(after_help = EXIT_CODES)]
    Demo {
        /// The FMU to step.
        #[arg(long, default_value_os_t = default_fmu())]
        fmu: PathBuf,
        /// Folder for the CSV and SVG results.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
    },
}

#[derive(Args)]
struct CosimArgs {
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
    #[arg(long, value_enum, default_value_t = harness::cosim::Scheme::GaussSeidel)]
    scheme: harness::cosim::Scheme,
    /// First-order input derivatives to FMUs that can interpolate inputs (auto), or inputs
    /// held over each step (off)
    #[arg(long, value_enum, default_value_t = InputDerivatives::Auto)]
    input_derivatives: InputDerivatives,
    /// Folder for results.csv, summary.txt and the plots.
    #[arg(long, value_name = "DIR", default_value = "out/cosim")]
    output: PathBuf,
}

#[derive(Args)]
struct EmgArgs {
    /// A .c3d (or a .zip of one: its analog channels) or a recording (.sto, .mot, .csv, .tsv,
    /// .txt: its columns), uniformly sampled.
    file: PathBuf,
    /// A raw EMG channel: the C3D analog label or the column name, exact; repeatable.
    #[arg(long = "channel", value_name = "NAME", required = true)]
    channels: Vec<String>,
    /// Band-pass edges LOW,HIGH in Hz, or `off` to rectify the signal as it is.
    #[arg(long, value_name = "LOW,HIGH", default_value = "20,450")]
    band: String,
    /// Band-pass order N, as butter(N, [LOW, HIGH]): 2N poles, run forward and backward.
    #[arg(long, value_name = "N", default_value_t = harness::signal::DEFAULT_BAND_ORDER)]
    band_order: usize,
    /// Envelope low-pass cutoff, Hz (−3 dB per pass, −6 dB after both).
    #[arg(long, value_name = "HZ", default_value_t = harness::signal::DEFAULT_ENVELOPE_HZ)]
    envelope: f64,
    /// Envelope low-pass order, run forward and backward.
    #[arg(long, value_name = "N", default_value_t = harness::signal::DEFAULT_ENVELOPE_ORDER)]
    envelope_order: usize,
    /// Divide by this MVC envelope value (raw unit): once for all channels, or once per
    /// --channel in order.
    #[arg(long, value_name = "V", conflicts_with = "peak")]
    mvc: Vec<f64>,
    /// Divide each envelope by its own peak.
    #[arg(long)]
    peak: bool,
    /// Clamp the normalised envelope to 0-1, for an excitation input (the low-pass dips
    /// below 0 next to bursts; a contraction can exceed its MVC); the summary counts them.
    #[arg(long)]
    clamp: bool,
    /// The envelope CSV.
    #[arg(long, value_name = "FILE", default_value = "out/emg/envelope.csv")]
    output: PathBuf,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum InputDerivatives {
    Auto,
    Off,
}

#[derive(Args, Default)]
struct RunArgs {
    /// The FMU (a .fmu file or an unzipped directory) [default: <workspace>/target/fmu/Achilles.fmu]
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// A recording (.mot, .sto, .trc, .csv, .tsv, .txt); repeat for several. The first
    /// one's times are the time base. Without any: the built-in OpenSim trial. A gait lab's
    /// .c3d (or a .zip holding one) runs both feet from its markers and force plates, each
    /// stance against the file's own ankle moment when it has one.
    #[arg(long = "input", value_name = "FILE")]
    inputs: Vec<PathBuf>,
    /// With a .c3d input: a TOML marker profile ([left]/[right] heel, ankle, toe,
    /// ankle_centre) [default: the built-in profile the file's markers fit: Plug-in Gait /
    /// CGM, csu-hmc, OpenSim's examples]
    #[arg(long, value_name = "FILE")]
    marker_profile: Option<PathBuf>,
    /// With a .c3d input: the lab's ankle moment to compare with, a point label
    /// (`LAnkleMoment_cgm2.4`; the other side's is the same with R/L) or a model suffix
    /// (`cgm2.4`) [default: the unsuffixed LAnkleMoment/RAnkleMoment, else the first; the
    /// summary names the others]
    #[arg(long, value_name = "LABEL|MODEL")]
    lab_moment: Option<String>,
    /// With a .c3d input holding several subjects (SUBJECTS:LABEL_PREFIXES): the one to run,
    /// by name or prefix
    #[arg(long, value_name = "NAME")]
    subject: Option<String>,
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
    /// Body mass for N.m/kg and body weights [default: the FMU's body.mass]
    #[arg(long, value_name = "KG")]
    body_mass: Option<f64>,
    /// Folder for results.csv, summary.txt, comparison.*, fmpy_input.csv and plots.
    #[arg(long, value_name = "DIR", default_value = "out/run")]
    out: PathBuf,
    /// Uniform communication step in s [default: the first input's sample times;
    /// without --input, the FMU's DefaultExperiment stepSize]
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    /// Start at T s, with --input: at the first input's first sample at or after T (with
    /// --step, at T), to crop a run to what every recording covers.
    #[arg(long, value_name = "T")]
    start_time: Option<f64>,
    /// Run until T s: without --input, from the FMU's start time with no inputs set
    /// (any FMU, as fmpy's simulate_fmu does) [default: the FMU's DefaultExperiment
    /// stopTime]; with --input, end there instead of at its last sample (a .c3d: its
    /// frames from --start-time to --stop-time; stances outside are skipped, said so).
    #[arg(long, value_name = "T")]
    stop_time: Option<f64>,
    /// Fill the gaps (empty cells, NaN) of every input whose valid neighbours are at most
    /// MAX s apart, with a cubic through two valid samples on each side; the summary lists
    /// them. Without it a missing input sample is an error. With a .c3d input: the longest
    /// marker gap filled [default: 0.1 s]; a longer one only matters in a measured stance
    /// (the foot runs over the frames around its stances, and the summary says so).
    #[arg(long, value_name = "MAX")]
    fill_gaps: Option<f64>,
    /// With a .c3d input: low-pass the force plates' force and moment at this cutoff, Hz
    /// (zero-lag Butterworth at the analog rate, before they are taken at the frames; pyCGM2
    /// uses 25 Hz) [default: as recorded]
    #[arg(long, value_name = "HZ")]
    plate_cutoff: Option<f64>,
    /// Exit with code 3 if the FMU sent any warning or error message.
    #[arg(long)]
    strict: bool,
    /// Refuse a run that would hold more than this many MB (time base, inputs, outputs).
    #[arg(long, value_name = "MB", default_value_t = MAX_MEMORY_BYTES >> 20)]
    max_memory: u64,
}

fn default_fmu() -> PathBuf {
    PathBuf::from("target/fmu/Achilles.fmu")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Run(Box::new(RunArgs {
        out: PathBuf::from("out/run"),
        max_memory: MAX_MEMORY_BYTES >> 20,
        ..RunArgs::default()
    })));
    let result = match command {
        Command::Run(args) => run_command(*args),
        Command::Markers {
            fmu,
            input,
            max_gap,
            cutoff,
            out,
            marker_profile,
        } => markers(fmu, input, max_gap, cutoff, &out, marker_profile),
        Command::Demo { fmu, out } => demo(&fmu, &out).map(|()| ExitCode::SUCCESS),
        Command::Emg(args) => emg_command(args).map(|()| ExitCode::SUCCESS),
        Command::Batch {
            patterns,
            fmu,
            output,
            plots,
            plate_cutoff,
        } => batch(&patterns, fmu, output, plots, plate_cutoff),
        Command::Cosim(args) => cosim(args),
        Command::Fit(args) => fit_command(&args),
        Command::Versus { spec, fmu, out } => versus(&spec, fmu, &out).map(|()| ExitCode::SUCCESS),
        Command::C3d {
            file,
            output,
            cop_threshold,
        } => c3d_command(&file, &output, cop_threshold).map(|()| ExitCode::SUCCESS),
    };
    result.unwrap_or_else(|message| {
        eprintln!("harness: {message}");
        ExitCode::from(code::ERROR)
    })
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
    if let Some(path) = &args.start_values {
        config
            .settings
            .extend(Setting::read_file(path).map_err(|e| e.to_string())?);
    }
    for text in &args.set {
        config
            .settings
            .push(Setting::parse(text).map_err(|e| e.to_string())?);
    }
    if args.reference.is_some() {
        config.reference = args.reference;
    }
    config.reference_file = args.reference_file;
    if let Some(compare) = args.compare {
        config.compare = compare;
    }
    config.tolerance = Tolerance {
        rms: args.tolerance_rms,
        max: args.tolerance_max,
    };
    if args.body_mass.is_some() {
        config.body_mass = args.body_mass;
    }
    config.out = Some(args.out);
    config.step = args.step;
    config.start_time = args.start_time;
    config.stop_time = args.stop_time;
    config.fill_gaps = args.fill_gaps;
    config.max_memory = args.max_memory.checked_mul(1 << 20).ok_or_else(|| {
        format!(
            "--max-memory {}: more megabytes than this machine can count",
            args.max_memory
        )
    })?;
    config.progress = std::io::stderr().is_terminal();
    Ok(config)
}

/// The FMU's warnings and errors, one line per kind, on stderr.
fn print_fmu_messages(result: &RunResult) {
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

fn run_command(args: RunArgs) -> Result<ExitCode, String> {
    if let [input] = args.inputs.as_slice() {
        if harness::run::lab::is_c3d(input) {
            return c3d_run(args);
        }
    }
    if let Some(c3d) = args.inputs.iter().find(|i| harness::run::lab::is_c3d(i)) {
        return Err(format!(
            "{}: a C3D trial is run on its own (one --input), not with other recordings",
            c3d.display()
        ));
    }
    if args.marker_profile.is_some() {
        return Err("--marker-profile is for a .c3d --input".into());
    }
    if args.lab_moment.is_some() || args.subject.is_some() {
        return Err("--lab-moment and --subject are for a .c3d --input".into());
    }
    let path = args.fmu.clone().unwrap_or_else(RunConfig::default_fmu);
    let fmu = harness::run::open(&path).map_err(|e| e.to_string())?;
    // Without --input and --stop-time the built-in trial, if this FMU takes it; any
    // other FMU runs to its DefaultExperiment stopTime.
    let built_in = args.inputs.is_empty() && args.stop_time.is_none() && default_trial::fits(&fmu);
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
    for file in &result.files {
        println!("wrote {}", file.display());
    }
    print_fmu_messages(&result);
    if let Some(stopped) = &result.trajectory.stopped {
        eprintln!(
            "harness: {stopped}; the results end at t = {} s",
            stopped.time
        );
        if !stopped.terminated {
            return Ok(ExitCode::from(code::DISCARDED));
        }
    }
    if let Some(c) = &result.comparison {
        for e in &result.exceeded {
            eprintln!("harness: {} vs {}: {e}", c.output, c.reference);
        }
    }
    if !result.exceeded.is_empty() {
        return Ok(ExitCode::from(code::TOLERANCE));
    }
    if strict && !result.trajectory.messages.is_empty() {
        eprintln!(
            "harness: --strict: the FMU sent {} warning/error message(s)",
            result.trajectory.messages.total()
        );
        return Ok(ExitCode::from(code::STRICT));
    }
    Ok(ExitCode::SUCCESS)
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
    ];
    if let Some((option, _)) = unused.iter().find(|(_, given)| *given) {
        return Err(format!(
            "{option} is not used with a .c3d input (its markers and plates feed the FMU, \
             its own ankle moment is the reference)"
        ));
    }
    if let Some(v) = args.fill_gaps.filter(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(format!(
            "--fill-gaps {v}: the longest gap filled is a number of s, 0 or more"
        ));
    }
    let mut settings = Vec::new();
    if let Some(path) = &args.start_values {
        settings.extend(Setting::read_file(path).map_err(|e| e.to_string())?);
    }
    for text in &args.set {
        settings.push(Setting::parse(text).map_err(|e| e.to_string())?);
    }
    let config = harness::run::lab::LabRunConfig {
        profile: args.marker_profile,
        lab_moment: args.lab_moment,
        subject: args.subject,
        body_mass: args.body_mass,
        settings,
        options: harness::kinematics::lab::LabOptions {
            plate_filter: plate_filter(args.plate_cutoff),
            start_s: args.start_time,
            stop_s: args.stop_time,
            markers: harness::kinematics::MarkerOptions {
                max_gap_s: args
                    .fill_gaps
                    .unwrap_or(harness::kinematics::DEFAULT_MAX_GAP_S),
                ..Default::default()
            },
            ..Default::default()
        },
        out: Some(args.out),
        progress: std::io::stderr().is_terminal(),
        ..harness::run::lab::LabRunConfig::new(
            args.fmu.unwrap_or_else(RunConfig::default_fmu),
            args.inputs[0].clone(),
        )
    };
    lab_run(&config, args.strict)
}

/// `--plate-cutoff`: a zero-lag Butterworth at that cutoff, or the plates as recorded.
fn plate_filter(cutoff: Option<f64>) -> harness::kinematics::Filter {
    cutoff.map_or(harness::kinematics::Filter::None, |cutoff_hz| {
        harness::kinematics::Filter::Butterworth { cutoff_hz }
    })
}

/// Runs a C3D trial and prints its summary.
fn lab_run(config: &harness::run::lab::LabRunConfig, strict: bool) -> Result<ExitCode, String> {
    let result = harness::run::lab::run_c3d(config).map_err(|e| e.to_string())?;
    print!("{}", harness::run::lab::summary_text(&result));
    println!();
    for file in &result.files {
        println!("wrote {}", file.display());
    }
    for note in &result.trial.notes {
        eprintln!("harness: {note}");
    }
    let mut messages = 0;
    for (side, _, run) in &result.runs {
        for kind in &run.trajectory.messages.kinds {
            eprintln!("harness: {side} foot: {kind}");
        }
        messages += run.trajectory.messages.total();
        if let Some(stopped) = &run.trajectory.stopped {
            eprintln!(
                "harness: {side} foot: {stopped}; the results end at t = {} s",
                stopped.time
            );
            if !stopped.terminated {
                return Ok(ExitCode::from(code::DISCARDED));
            }
        }
    }
    if strict && messages > 0 {
        eprintln!("harness: --strict: the FMU sent {messages} warning/error message(s)");
        return Ok(ExitCode::from(code::STRICT));
    }
    Ok(ExitCode::SUCCESS)
}

fn markers(
    fmu: Option<PathBuf>,
    input: Option<PathBuf>,
    max_gap: f64,
    cutoff: f64,
    out: &std::path::Path,
    marker_profile: Option<PathBuf>,
) -> Result<ExitCode, String> {
    use harness::kinematics::profile::MarkerProfile;
    use harness::kinematics::{Filter, ForcePlateOptions, MarkerOptions};
    let options = MarkerOptions {
        max_gap_s: max_gap,
        filter: Filter::Butterworth { cutoff_hz: cutoff },
        ..MarkerOptions::default()
    };
    let fmu = fmu.unwrap_or_else(RunConfig::default_fmu);
    if let Some(c3d) = input.as_ref().filter(|i| harness::run::lab::is_c3d(i)) {
        let config = harness::run::lab::LabRunConfig {
            out: Some(out.to_path_buf()),
            progress: std::io::stderr().is_terminal(),
            options: harness::kinematics::lab::LabOptions {
                markers: options,
                ..Default::default()
            },
            profile: marker_profile,
            ..harness::run::lab::LabRunConfig::new(fmu, c3d.clone())
        };
        return lab_run(&config, false);
    }
    let foot = match &marker_profile {
        None => MarkerProfile::csu_hmc_right(),
        Some(path) => MarkerProfile::read_toml(path)?.right.ok_or_else(|| {
            format!(
                "{}: has no [right] markers, and the csu-hmc recording's plate FP2 is the \
                 right belt",
                path.display()
            )
        })?,
    };
    let mut prepared = harness::run::markers::csu_hmc(
        fmu,
        input.as_deref(),
        out,
        &foot,
        &options,
        &ForcePlateOptions::default(),
    )
    .map_err(|e| e.to_string())?;
    prepared.config.progress = std::io::stderr().is_terminal();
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
    let result = run(&prepared.config).map_err(|e| e.to_string())?;
    print!("{}", report::summary_text(&prepared.config, &result, None));
    for file in &result.files {
        println!("wrote {}", file.display());
    }
    print_fmu_messages(&result);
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

fn demo(fmu: &std::path::Path, out: &std::path::Path) -> Result<(), String> {
    if !fmu.exists() {
        return Err(format!(
            "{} does not exist: build it with `cargo run --release -p fmu`",
            fmu.display()
        ));
    }
    println!(
        "Stepping {} through its C ABI ({}):",
        fmu.display(),
        harness::demo::PRESET
    );
    let checks = harness::demo::run(fmu, out)?;
    for c in &checks {
        println!(
            "  {:<32} max error {:.2e} of the signal's range",
            c.name, c.max_relative_error
        );
    }
    println!(
        "Results: {}/passive_creep.{{csv,svg}}, {}/isometric.{{csv,svg}}",
        out.display(),
        out.display()
    );
    if let Some(bad) = checks.iter().find(|c| c.max_relative_error > 1e-9) {
        return Err(format!(
            "{} deviates from its closed form by {:.2e}",
            bad.name, bad.max_relative_error
        ));
    }
    Ok(())
}

/// `harness batch`: the work is done by `harness::run::batch::run_batch`.
fn batch(
    patterns: &[String],
    fmu: Option<PathBuf>,
    output: PathBuf,
    plots: bool,
    plate_cutoff: Option<f64>,
) -> Result<ExitCode, String> {
    use harness::run::batch::{expand, run_batch, summary_text, BatchConfig};
    let config = BatchConfig {
        fmu: fmu.unwrap_or_else(RunConfig::default_fmu),
        trials: expand(patterns)?,
        out: output,
        plots,
        plate_filter: plate_filter(plate_cutoff),
        progress: std::io::stderr().is_terminal(),
    };
    let result = run_batch(&config).map_err(|e| e.to_string())?;
    print!("{}", summary_text(&result));
    Ok(if result.failed().next().is_some() {
        ExitCode::from(code::TRIALS_FAILED)
    } else {
        ExitCode::SUCCESS
    })
}

/// `harness cosim`: the work is done by `harness::cosim::cosimulate`.
fn cosim(args: CosimArgs) -> Result<ExitCode, String> {
    use harness::cosim::{cosimulate, summary_text, CosimConfig};
    let config = CosimConfig {
        step: args.step,
        start_time: args.start_time,
        stop_time: args.stop_time,
        scheme: args.scheme,
        input_derivatives: args.input_derivatives == InputDerivatives::Auto,
        out: Some(args.output),
        ..CosimConfig::new(args.system)
    };
    let result = cosimulate(&config).map_err(|e| e.to_string())?;
    print!("{}", summary_text(&result));
    println!();
    for file in &result.files {
        println!("wrote {}", file.display());
    }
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

/// `harness fit`: the work is done by `harness::fit::cli::run`.
fn fit_command(args: &harness::fit::cli::FitArgs) -> Result<ExitCode, String> {
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    print!("{}", harness::fit::cli::run(args, progress)?);
    Ok(ExitCode::SUCCESS)
}

/// `harness emg`: the work is done by `harness::emg::run`.
fn emg_command(args: EmgArgs) -> Result<(), String> {
    use harness::signal::{EmgOptions, Normalisation};
    let band = match args.band.trim() {
        "off" | "none" => None,
        text => {
            let parts: Vec<&str> = text.split(',').map(str::trim).collect();
            let number = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
            match parts.as_slice() {
                [low, high] => Some(
                    number(low)
                        .zip(number(high))
                        .ok_or_else(|| band_error(text))?,
                ),
                _ => return Err(band_error(text)),
            }
        }
    };
    let config = harness::emg::EmgConfig {
        input: args.file,
        channels: args.channels,
        options: EmgOptions {
            band,
            band_order: args.band_order,
            envelope_hz: args.envelope,
            envelope_order: args.envelope_order,
            normalisation: if args.peak {
                Normalisation::Peak
            } else {
                Normalisation::None
            },
        },
        mvc: args.mvc,
        clamp: args.clamp,
        output: args.output.clone(),
    };
    let result = harness::emg::run(&config)?;
    print!("{}", harness::emg::summary_text(&result));
    println!("wrote {}", args.output.display());
    Ok(())
}

fn band_error(text: &str) -> String {
    format!("--band {text}: expected LOW,HIGH in Hz (e.g. 20,450) or off")
}

/// `harness c3d`: read, print a one-line summary, write the tables.
fn c3d_command(
    file: &std::path::Path,
    output: &std::path::Path,
    cop_threshold: f64,
) -> Result<(), String> {
    if !(cop_threshold.is_finite() && cop_threshold >= 0.0) {
        return Err(format!(
            "--cop-threshold must be a number >= 0, not {cop_threshold}"
        ));
    }
    let options = harness::c3d::ReadOptions {
        cop_threshold_n: cop_threshold,
        ..harness::c3d::ReadOptions::default()
    };
    let c3d = harness::c3d::C3d::read_with(file, options).map_err(|e| e.to_string())?;
    harness::c3d::export::write_tables(&c3d, output)?;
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
    Ok(())
}

/// `harness versus`: the work is done by `harness::versus::run`.
fn versus(
    spec: &std::path::Path,
    fmu: Option<PathBuf>,
    out: &std::path::Path,
) -> Result<(), String> {
    let fmu = fmu.unwrap_or_else(RunConfig::default_fmu);
    let progress = std::io::stderr().is_terminal();
    let (outcome, files) = harness::versus::run(spec, &fmu, out, progress)?;
    print!("{}", harness::versus::report::summary_text(&outcome));
    for m in &outcome.messages {
        eprintln!("harness: {m}");
    }
    for file in &files {
        println!("wrote {}", file.display());
    }
    Ok(())
}
