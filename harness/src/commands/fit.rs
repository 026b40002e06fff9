//! `harness fit`: its arguments, parsed into [`harness::fit::options::FitOptions`] for
//! [`harness::fit::options::run`].

use super::progress;
use achilles_model::{Drive, TendonExponent};
use clap::{Args, ValueEnum};
use harness::fit::activation::Parameter;
use harness::fit::options::{Excitation, FitOptions};
use harness::fit::{AlphaChoice, Method};
use harness::plot::Plots;
use std::path::PathBuf;
use std::process::ExitCode;

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MethodArg {
    /// The thesis' equation-error fit (needs muscle.elongation).
    Equation,
    /// The output-error fit (simulates the model).
    Output,
    /// Both; the start values come from the output-error fit.
    Both,
}

/// `--drive`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum DriveArg {
    /// F_AT (tendon.force) in, x1 (mtu.displacement) fitted.
    Force,
    /// x1 (mtu.displacement) in, F_AT (tendon.force) fitted.
    Length,
}

/// `--excitation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ExcitationArg {
    /// The muscle.activeForce column.
    Column,
    /// F_CE = 0.
    Zero,
    /// A step in F_CE (dorsiflexion).
    Step,
    /// A half-sine pulse in F_CE (plantar flexion).
    Impulse,
}

/// The arguments of `harness fit`.
#[derive(Debug, Clone, Args)]
pub struct FitArgs {
    /// The trial (.csv, .tsv, .txt, .mot, .sto) with time and some of tendon.force,
    /// muscle.activeForce, muscle.elongation, mtu.displacement (SI). With --estimate:
    /// repeatable, the recordings as `harness run --input` takes them (the first one's
    /// times are the time base).
    #[arg(long, value_name = "FILE", required = true)]
    input: Vec<PathBuf>,
    /// The activation fit: estimate these of maxForce, activationTime,
    /// deactivationTime (comma-separated) for the joint or length drive with
    /// F_CE = F_max·a, by output error on the mapping's target (needs --mapping).
    #[arg(long, value_name = "LIST", value_parser = parse_estimate)]
    estimate: Option<Estimates>,
    /// With --estimate: the column → FMU input mapping of `harness run`, plus one entry
    /// for the target, tendon.force or tendon.ankleMoment.
    #[arg(long, value_name = "FILE")]
    mapping: Option<PathBuf>,
    /// With --estimate: the fixed FMU parameters, in the `harness run --start-values`
    /// format (drive, mtu.geometry, muscle.activeForceSource, the unit; the estimated
    /// ones' values start the fit).
    #[arg(long, value_name = "FILE")]
    parameters: Option<PathBuf>,
    /// With --estimate: a time window START:END (s) of the misfit; repeatable (the
    /// stances) [default: the whole record].
    #[arg(long, value_name = "START:END", value_parser = parse_window)]
    window: Vec<(f64, f64)>,
    /// With --estimate: the FMU whose model description names the inputs and start
    /// values [default: the workspace's target/fmu/Achilles.fmu].
    #[arg(long, value_name = "FILE")]
    fmu: Option<PathBuf>,
    /// The JSON report.
    #[arg(long, value_name = "FILE")]
    output: PathBuf,
    /// Tendon exponent: 1, 2, 3, or auto (all three, lowest AIC kept).
    #[arg(long, default_value = "1", value_parser = parse_alpha)]
    alpha: AlphaChoice,
    /// Which estimator(s).
    #[arg(long, value_enum, default_value_t = MethodArg::Both)]
    method: MethodArg,
    /// Which signal drives the model in the output-error fit.
    #[arg(long, value_enum, default_value_t = DriveArg::Force)]
    drive: DriveArg,
    /// Where F_CE comes from.
    #[arg(long, value_enum, default_value_t = ExcitationArg::Column)]
    excitation: ExcitationArg,
    /// Onset of the step or impulse, s [default: fitted].
    #[arg(long, value_name = "S")]
    onset: Option<f64>,
    /// Height of the step or peak of the impulse, N [default: fitted].
    #[arg(long, value_name = "N")]
    magnitude: Option<f64>,
    /// Duration of the impulse (half-sine), s.
    #[arg(long, value_name = "S", default_value_t = 0.15)]
    duration: f64,
    /// Also compute profile-likelihood intervals (slower).
    #[arg(long)]
    profile: bool,
    /// The FMU start-value file [default: the output's name with .start.toml].
    #[arg(long, value_name = "FILE")]
    start_values: Option<PathBuf>,
    /// Folder for fit_signal.svg and fit_residuals.svg (activation_fit.svg with --estimate).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// With --plot: svg (each chart as SVG) [default], png (as SVG and as a 1350 × 750 PNG
    /// beside it, for documents that take no SVG)
    #[arg(long, value_name = "svg|png")]
    plots: Option<Plots>,
}

/// `--estimate`'s list (a type of its own: clap would take `Option<Vec<_>>` for a
/// repeated option).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Estimates(Vec<Parameter>);

fn parse_estimate(text: &str) -> Result<Estimates, String> {
    text.split(',')
        .map(|name| {
            Parameter::parse(name).ok_or_else(|| {
                format!("'{name}' is not maxForce, activationTime or deactivationTime")
            })
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Estimates)
}

fn parse_window(text: &str) -> Result<(f64, f64), String> {
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match text.split_once(':') {
        Some((a, b)) => match (number(a), number(b)) {
            (Some(a), Some(b)) if a < b => Ok((a, b)),
            _ => Err(format!("'{text}' is not START:END with START < END, in s")),
        },
        None => Err(format!("'{text}' is not START:END, in s")),
    }
}

fn parse_alpha(text: &str) -> Result<AlphaChoice, String> {
    match text {
        "auto" => Ok(AlphaChoice::Auto),
        _ => text
            .parse::<i64>()
            .ok()
            .and_then(TendonExponent::from_int)
            .map(AlphaChoice::Fixed)
            .ok_or_else(|| format!("'{text}' is not 1, 2, 3 or auto")),
    }
}

impl From<FitArgs> for FitOptions {
    fn from(args: FitArgs) -> Self {
        FitOptions {
            input: args.input,
            estimate: args.estimate.map(|e| e.0),
            mapping: args.mapping,
            parameters: args.parameters,
            window: args.window,
            fmu: args.fmu,
            output: args.output,
            alpha: args.alpha,
            method: match args.method {
                MethodArg::Equation => Method::Equation,
                MethodArg::Output => Method::Output,
                MethodArg::Both => Method::Both,
            },
            drive: match args.drive {
                DriveArg::Force => Drive::Force,
                DriveArg::Length => Drive::Length,
            },
            excitation: match args.excitation {
                ExcitationArg::Column => Excitation::Column,
                ExcitationArg::Zero => Excitation::Zero,
                ExcitationArg::Step => Excitation::Step,
                ExcitationArg::Impulse => Excitation::Impulse,
            },
            onset: args.onset,
            magnitude: args.magnitude,
            duration: args.duration,
            profile: args.profile,
            start_values: args.start_values,
            plot: args.plot,
            plots: args.plots,
        }
    }
}

/// Fits, writes the report and prints its summary.
pub fn run(args: FitArgs) -> Result<ExitCode, String> {
    print!("{}", harness::fit::options::run(&args.into(), progress())?);
    Ok(ExitCode::SUCCESS)
}
