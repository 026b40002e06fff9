//! `harness fit`: the command-line front of [`super::fit`].

use super::activation::{self, ActivationFit, Parameter, Problem};
use super::recorded::{self, Recorded};
use super::{
    fit, write_outputs, AlphaChoice, ExcitationSpec, FitConfig, Method, OutputPaths, Trial,
};
use crate::run::{RunConfig, Setting};
use achilles_model::{Drive, TendonExponent};
use clap::{Args, ValueEnum};
use std::fmt::Write as _;
use std::path::Path;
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
    /// muscle.activeForce, muscle.elongation, mtu.displacement (SI). With --estimate:
    /// repeatable, the recordings as `harness run --input` takes them (the first one's
    /// times are the time base).
    #[arg(long, value_name = "FILE", required = true)]
    pub input: Vec<PathBuf>,
    /// The activation fit: estimate these of maxForce, activationTime,
    /// deactivationTime (comma-separated) for the joint or length drive with
    /// F_CE = F_max·a, by output error on the mapping's target (needs --mapping).
    #[arg(long, value_name = "LIST", value_parser = parse_estimate)]
    pub estimate: Option<Estimates>,
    /// With --estimate: the column → FMU input mapping of `harness run`, plus one entry
    /// for the target, tendon.force or tendon.ankleMoment.
    #[arg(long, value_name = "FILE")]
    pub mapping: Option<PathBuf>,
    /// With --estimate: the fixed FMU parameters, in the `harness run --start-values`
    /// format (drive, mtu.geometry, muscle.activeForceSource, the unit; the estimated
    /// ones' values start the fit).
    #[arg(long, value_name = "FILE")]
    pub parameters: Option<PathBuf>,
    /// With --estimate: a time window START:END (s) of the misfit; repeatable (the
    /// stances) [default: the whole record].
    #[arg(long, value_name = "START:END", value_parser = parse_window)]
    pub window: Vec<(f64, f64)>,
    /// With --estimate: the FMU whose model description names the inputs and start
    /// values [default: the workspace's target/fmu/Achilles.fmu].
    #[arg(long, value_name = "FILE")]
    pub fmu: Option<PathBuf>,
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

/// `--estimate`'s list (a type of its own: clap would take `Option<Vec<_>>` for a
/// repeated option).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Estimates(pub Vec<Parameter>);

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
    if args.estimate.is_some() {
        return run_activation(args);
    }
    for (given, option) in [
        (args.mapping.is_some(), "--mapping"),
        (args.parameters.is_some(), "--parameters"),
        (!args.window.is_empty(), "--window"),
        (args.fmu.is_some(), "--fmu"),
    ] {
        if given {
            return Err(format!(
                "{option} applies to the activation fit: add --estimate maxForce,... (or drop {option})"
            ));
        }
    }
    let [input] = args.input.as_slice() else {
        return Err(format!(
            "the muscle–tendon fit takes one --input trial, got {} (several recordings go \
             with --estimate)",
            args.input.len()
        ));
    };
    let config = args.config(progress)?;
    let trial = Trial::read(input).map_err(|e| e.to_string())?;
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

/// `harness fit --estimate`: the activation fit of recordings, a mapping and a
/// parameter file ([`recorded::load`]), its report (JSON, `activation_fit`), the
/// start-value file (the parameter file with the estimates) and the fitted curve.
fn run_activation(args: &FitArgs) -> Result<String, String> {
    let Some(mapping) = args.mapping.clone() else {
        return Err("--estimate needs --mapping FILE: the inputs' columns and the target's".into());
    };
    for (given, option) in [
        (args.method != MethodArg::Both, "--method"),
        (
            args.drive != DriveArg::Force,
            "--drive (the drive is the --parameters file's)",
        ),
        (args.excitation != ExcitationArg::Column, "--excitation"),
        (
            args.onset.is_some() || args.magnitude.is_some(),
            "--onset/--magnitude",
        ),
    ] {
        if given {
            return Err(format!(
                "{option} does not apply to the activation fit (--estimate)"
            ));
        }
    }
    let recorded = Recorded {
        fmu: args.fmu.clone().unwrap_or_else(RunConfig::default_fmu),
        inputs: args.input.clone(),
        mapping,
        parameters: args.parameters.clone(),
        estimate: args.estimate.clone().map(|e| e.0).unwrap_or_default(),
        windows: args.window.clone(),
    };
    let problem = recorded::load(&recorded).map_err(|e| e.to_string())?;
    let options = activation::Options {
        profile: args.profile,
        ..activation::Options::default()
    };
    let result = activation::fit(&problem, &options).map_err(|e| e.to_string())?;
    let paths = OutputPaths::beside(&args.output);
    let start_values = args.start_values.clone().unwrap_or(paths.start_values);
    let mut files = vec![
        args.output.clone(),
        start_values.clone(),
        paths.fitted_csv.clone(),
    ];
    let report = serde_json::json!({
        "inputs": args.input.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "mapping": recorded.mapping.display().to_string(),
        "parameters": recorded.parameters.as_ref().map(|p| p.display().to_string()),
        "activation_fit": &result,
    });
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    write(&args.output, &json)?;
    let settings = match &recorded.parameters {
        Some(p) => Setting::read_file(p).map_err(|e| e.to_string())?,
        None => Vec::new(),
    };
    write(
        &start_values,
        &start_value_text(&settings, &result, &recorded),
    )?;
    write(&paths.fitted_csv, &curve_csv(&problem, &result))?;
    if let Some(dir) = &args.plot {
        files.push(plot_curve(dir, &problem, &result)?);
    }
    let mut text = result.summary_text();
    text.push('\n');
    for f in files {
        let _ = writeln!(text, "wrote {}", f.display());
    }
    Ok(text)
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| format!("{}: cannot create the folder: {e}", parent.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// The parameter file's assignments with the estimates in place of their values (and
/// appended when the file did not set them): `harness run --start-values` reads it.
fn start_value_text(settings: &[Setting], fit: &ActivationFit, recorded: &Recorded) -> String {
    let mut text = format!(
        "# harness fit --estimate: {} fitted to {} over {} samples (RMS {:.6e}, r {:.4});\n\
         # the other lines are {}'s.\n",
        fit.parameters
            .keys()
            .cloned()
            .collect::<Vec<_>>()
            .join(", "),
        fit.target,
        fit.samples,
        fit.rms,
        fit.r,
        recorded
            .parameters
            .as_ref()
            .map_or("the FMU's defaults".to_owned(), |p| p.display().to_string()),
    );
    let quoted = |v: &str| {
        if v.parse::<f64>().is_ok() || v == "true" || v == "false" {
            v.to_owned()
        } else {
            format!("\"{v}\"")
        }
    };
    for s in settings {
        if let Some(e) = fit.parameters.get(&s.name) {
            let _ = writeln!(text, "{} = {:?}", s.name, e.value);
        } else {
            let _ = writeln!(text, "{} = {}", s.name, quoted(&s.value));
        }
    }
    for (name, e) in &fit.parameters {
        if !settings.iter().any(|s| &s.name == name) {
            let _ = writeln!(text, "{name} = {:?}", e.value);
        }
    }
    text
}

/// time, the recorded and fitted target, and whether the sample is in a window.
fn curve_csv(problem: &Problem, fit: &ActivationFit) -> String {
    let target = problem.target.variable();
    let mut text = format!("time,recorded.{target},fitted.{target},in_window\n");
    let samples = problem.samples().unwrap_or_default();
    let mut inside = vec![false; problem.time.len()];
    for i in samples {
        inside[i] = true;
    }
    for (i, t) in problem.time.iter().enumerate() {
        let _ = writeln!(
            text,
            "{t},{},{},{}",
            problem.reference[i],
            fit.fitted[i],
            u8::from(inside[i])
        );
    }
    text
}

/// `activation_fit.svg` in `dir`: the recorded and fitted target, the windows shaded.
fn plot_curve(dir: &Path, problem: &Problem, fit: &ActivationFit) -> Result<PathBuf, String> {
    use crate::plot::{Chart, Series, Span};
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
    let target = problem.target.variable();
    let series = [
        Series {
            name: "recorded",
            x: &problem.time,
            y: &problem.reference,
            dashed: true,
        },
        Series {
            name: "fitted",
            x: &problem.time,
            y: &fit.fitted,
            dashed: false,
        },
    ];
    let spans: Vec<Span> = problem
        .windows
        .iter()
        .map(|&(start, end)| Span {
            name: "window",
            start,
            end,
            colour: None,
        })
        .collect();
    let y_label = format!("{target}, {}", problem.target.unit());
    Chart::new("harness fit --estimate", "time, s", &y_label, &series)
        .spans(&spans)
        .draw(&dir.join("activation_fit.svg"))
}
