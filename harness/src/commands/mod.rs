//! One module per subcommand: its clap arguments and the code that turns them into a
//! library call, prints the result and picks the exit code. The libraries below know no
//! clap.

pub mod batch;
pub mod c3d;
pub mod cosim;
pub mod demo;
pub mod emg;
pub mod fit;
pub mod lab;
pub mod markers;
pub mod run;
pub mod versus;

/// One exit code per outcome, the same for every subcommand, so that a script can tell a
/// typo from a regression: 2 stays clap's usage error (and bash's "misuse" convention).
pub mod code {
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
pub const EXIT_CODES: &str = "Exit codes (the same for every subcommand):
  0  done
  1  error (bad input, unreadable file, failed FMU, a trial that measured nothing)
  2  usage error (unknown option, bad option value)
  3  the FMU sent warnings or errors and --strict was given
  4  an FMU discarded a step (the results up to there are written)
  5  some trials of a batch failed (the others ran)
  6  a --tolerance-rms or --tolerance-max was exceeded";

/// `--max-memory` in bytes.
fn megabytes(max_memory: u64) -> Result<u64, String> {
    max_memory.checked_mul(1 << 20).ok_or_else(|| {
        format!("--max-memory {max_memory}: more megabytes than this machine can count")
    })
}

/// Prints `wrote FILE` for each of `files`, then which plots they hold and how to get the
/// others ([`Plots::note`]).
fn print_files(files: &[std::path::PathBuf], plots: harness::plot::Plots) {
    for file in files {
        println!("wrote {}", file.display());
    }
    println!("{}", plots.note());
}

/// Whether progress bars are drawn: only when stderr is a terminal.
fn progress() -> bool {
    std::io::IsTerminal::is_terminal(&std::io::stderr())
}

/// The Model Exchange solver's options of `harness run` and `harness cosim`.
#[derive(clap::Args, Default)]
pub struct SolverArgs {
    /// Model Exchange: CVODE's relative tolerance [default: 1e-5, as fmpy]
    #[arg(long, value_name = "X")]
    pub relative_tolerance: Option<f64>,
    /// Model Exchange: one absolute tolerance for every state [default: the relative
    /// tolerance times each state's nominal, as fmpy]
    #[arg(long, value_name = "X")]
    pub absolute_tolerance: Option<f64>,
    /// Model Exchange: the solver's largest step in s [default: a fiftieth of the run, as fmpy]
    #[arg(long, value_name = "S")]
    pub max_step: Option<f64>,
}
