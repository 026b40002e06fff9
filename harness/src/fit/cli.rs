//! `harness fit`: the command-line front of [`super::fit`].

use super::{
    fit, write_outputs, AlphaChoice, ExcitationSpec, FitConfig, Method, OutputPaths, Trial,
};
use achilles_model::{Drive, TendonExponent};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// The thesis' equation-error fit (needs muscle.elongation).
    Equation,
    /// The output-error fit (simulates the model).
    Output,
    /// Both; the start values come from the output-error fit.
    Both,
}

/// `--drive`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DriveArg {
    /// F_AT (tendon.force) in, x1 (mtu.displacement) fitted.
    Force,
    /// x1 (mtu.displacement) in, F_AT (tendon.force) fitted.
    Length,
}

/// `--excitation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExcitationArg {
    /// The muscle.activeForce column.
    Column,
    /// F_CE = 0.
    Zero,
    /// A step in F_CE (dorsiflexion).
    Step,
    /// A half-sine pulse in F_CE (plantar flexion).
    Impulse,
}

/// The options of `harness fit`.
#[derive(Debug, Clone, Args)]
pub struct FitArgs {
    /// The trial (.csv, .tsv, .txt, .mot, .sto) with time and some of tendon.force,
    /// muscle.activeForce, muscle.elongation, mtu.displacement (SI).
    #[arg(long, value_name = "FILE")]
    pub input: PathBuf,
    /// The JSON report.
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
    /// Tendon exponent: 1, 2, 3, or auto (all three, lowest AIC kept).
    #[arg(long, default_value = "1", value_parser = parse_alpha)]
    pub alpha: AlphaChoice,
    /// Which estimator(s).
    #[arg(long, value_enum, default_value_t = MethodArg::Both)]
    pub method: MethodArg,
    /// Which signal drives the model in the output-error fit.
    #[arg(long, value_enum, default_value_t = DriveArg::Force)]
    pub drive: DriveArg,
    /// Where F_CE comes from.
    #[arg(long, value_enum, default_value_t = ExcitationArg::Column)]
    pub excitation: ExcitationArg,
    /// Onset of the step or impulse, s [default: fitted].
    #[arg(long, value_name = "S")]
    pub onset: Option<f64>,
    /// Height of the step or peak of the impulse, N [default: fitted].
    #[arg(long, value_name = "N")]
    pub magnitude: Option<f64>,
    /// Duration of the impulse (half-sine), s.
    #[arg(long, value_name = "S", default_value_t = 0.15)]
    pub duration: f64,
    /// Also compute profile-likelihood intervals (slower).
    #[arg(long)]
    pub profile: bool,
    /// The FMU start-value file [default: the output's name with .start.toml].
    #[arg(long, value_name = "FILE")]
    pub start_values: Option<PathBuf>,
    /// Folder for fit_signal.svg and fit_residuals.svg.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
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

impl FitArgs {
    /// The library configuration these options describe.
    pub fn config(&self, progress: bool) -> Result<FitConfig, String> {
        let (onset, magnitude) = (self.onset, self.magnitude);
        if matches!(self.excitation, ExcitationArg::Column | ExcitationArg::Zero)
            && (onset.is_some() || magnitude.is_some())
        {
            return Err("--onset and --magnitude apply to --excitation step or impulse".into());
        }
        Ok(FitConfig {
            method: match self.method {
                MethodArg::Equation => Method::Equation,
                MethodArg::Output => Method::Output,
                MethodArg::Both => Method::Both,
            },
            alpha: self.alpha,
            drive: match self.drive {
                DriveArg::Force => Drive::Force,
                DriveArg::Length => Drive::Length,
            },
            excitation: match self.excitation {
                ExcitationArg::Column => ExcitationSpec::Column,
                ExcitationArg::Zero => ExcitationSpec::Zero,
                ExcitationArg::Step => ExcitationSpec::Step { onset, magnitude },
                ExcitationArg::Impulse => ExcitationSpec::Impulse {
                    onset,
                    magnitude,
                    duration: self.duration,
                },
            },
            profile: self.profile,
            progress,
            ..FitConfig::default()
        })
    }
}

/// Runs `harness fit`: reads, fits, writes, and returns the text to print.
pub fn run(args: &FitArgs, progress: bool) -> Result<String, String> {
    let config = args.config(progress)?;
    let trial = Trial::read(&args.input).map_err(|e| e.to_string())?;
    let mut report = fit(&trial, &config).map_err(|e| e.to_string())?;
    let mut paths = OutputPaths::beside(&args.output);
    if let Some(p) = &args.start_values {
        paths.start_values = p.clone();
    }
    paths.plot_dir = args.plot.clone();
    let files = write_outputs(&mut report, &paths).map_err(|e| e.to_string())?;
    let mut text = report.summary_text();
    text.push('\n');
    for f in files {
        text.push_str(&format!("wrote {}\n", f.display()));
    }
    Ok(text)
}
