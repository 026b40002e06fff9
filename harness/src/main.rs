//! `harness`: steps FMI 2.0 and 3.0 FMUs (Co-Simulation, or Model Exchange with CVODE)
//! through their C ABI.
//!
//! `harness run` (the default) drives an FMU with recorded data; `harness demo` runs the
//! thesis' closed-form responses. This file parses the command line and hands each
//! subcommand to its `commands::<name>::run`, which calls the library and prints.

mod commands;

use clap::{Parser, Subcommand};
use commands::batch::BatchArgs;
use commands::c3d::C3dArgs;
use commands::cosim::CosimArgs;
use commands::demo::DemoArgs;
use commands::emg::EmgArgs;
use commands::fit::FitArgs;
use commands::markers::MarkersArgs;
use commands::run::RunArgs;
use commands::versus::VersusArgs;
use commands::{code, EXIT_CODES};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    version,
    about = "Step FMI 2.0 and 3.0 FMUs (Co-Simulation, or Model Exchange with CVODE) through \
             their C ABI; Achilles.fmu by default",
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
    Markers(MarkersArgs),
    /// Estimate b, k2, k1 (and α) from a recorded trial: the thesis' equation-error fit and an
    /// output-error fit of the model, 95 % intervals, identifiability, FMU start values; with
    /// --estimate, muscle.maxForce and the activation time constants from recordings of the
    /// joint or length drive (the excitation) and a target force or moment.
    #[command(after_help = EXIT_CODES)]
    Fit(Box<FitArgs>),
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
    C3d(C3dArgs),
    /// Run a folder of gait-lab trials (.c3d, or .zip holding one) as `run --input` does,
    /// on all cores: one folder of results per trial and OUT/batch.csv with a row per
    /// stance; a bad file (or a trial that measured no stance) is listed with its error at
    /// the end.
    #[command(after_help = EXIT_CODES)]
    Batch(BatchArgs),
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
    Versus(VersusArgs),
    /// The thesis' passive creep and isometric responses through the FMU, against their closed forms.
    #[command(after_help = EXIT_CODES)]
    Demo(DemoArgs),
}

/// Restores the default action of SIGPIPE (the Rust runtime ignores it, so a write to a
/// closed pipe fails and `println!` panics): `harness … | head` then ends quietly when
/// `head` stops reading, as `cat`, `cargo` and ripgrep do.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: at the start of main, before any thread; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    quiet_on_closed_pipe();
    let cli = Cli::parse();
    let command = cli
        .command
        .unwrap_or_else(|| Command::Run(Box::new(RunArgs::defaults())));
    let result = match command {
        Command::Run(args) => commands::run::run(*args),
        Command::Markers(args) => commands::markers::run(args),
        Command::Fit(args) => commands::fit::run(*args),
        Command::Cosim(args) => commands::cosim::run(args),
        Command::C3d(args) => commands::c3d::run(args),
        Command::Batch(args) => commands::batch::run(args),
        Command::Emg(args) => commands::emg::run(args),
        Command::Versus(args) => commands::versus::run(args),
        Command::Demo(args) => commands::demo::run(args),
    };
    result.unwrap_or_else(|message| {
        eprintln!("harness: {message}");
        ExitCode::from(code::ERROR)
    })
}
