//! `harness fit`'s options and run: the plain front of [`super::fit`] and of the
//! activation fit that the binary's `harness fit` parses its arguments into.

use super::activation::{self, ActivationFit, Parameter, Problem};
use super::recorded::{self, Recorded};
use super::{
    fit, write_outputs, AlphaChoice, ExcitationSpec, FitConfig, Method, OutputPaths, Trial,
};
use crate::plot::Plots;
use crate::run::{RunConfig, Setting};
use achilles_model::Drive;
use std::fmt::Write as _;
use std::path::Path;
use std::path::PathBuf;

/// `--excitation`: where F_CE comes from (the step's or impulse's onset and magnitude are
/// [`FitOptions::onset`] and [`FitOptions::magnitude`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Excitation {
    /// The muscle.activeForce column.
    Column,
    /// F_CE = 0.
    Zero,
    /// A step in F_CE (dorsiflexion).
    Step,
    /// A half-sine pulse in F_CE (plantar flexion).
    Impulse,
}

/// The options of `harness fit`, each named in the errors by its option (`--method`, …).
#[derive(Debug, Clone)]
pub struct FitOptions {
    /// `--input`: the trial; with `estimate`, the recordings (the first one's times are
    /// the time base).
    pub input: Vec<PathBuf>,
    /// `--estimate`: the activation fit of these parameters.
    pub estimate: Option<Vec<Parameter>>,
    /// `--mapping`: with `estimate`, the column → FMU input mapping plus the target.
    pub mapping: Option<PathBuf>,
    /// `--parameters`: with `estimate`, the fixed FMU parameters.
    pub parameters: Option<PathBuf>,
    /// `--window`: with `estimate`, the time windows (s) of the misfit.
    pub window: Vec<(f64, f64)>,
    /// `--fmu`: with `estimate`, the FMU [default: [`RunConfig::default_fmu`]].
    pub fmu: Option<PathBuf>,
    /// `--output`: the JSON report.
    pub output: PathBuf,
    /// `--alpha`: the tendon exponent.
    pub alpha: AlphaChoice,
    /// `--method`: which estimator(s).
    pub method: Method,
    /// `--drive`: which signal drives the model in the output-error fit.
    pub drive: Drive,
    /// `--excitation`.
    pub excitation: Excitation,
    /// `--onset`: of the step or impulse, s [default: fitted].
    pub onset: Option<f64>,
    /// `--magnitude`: of the step or impulse, N [default: fitted].
    pub magnitude: Option<f64>,
    /// `--duration`: of the impulse, s.
    pub duration: f64,
    /// `--profile`: profile-likelihood intervals too.
    pub profile: bool,
    /// `--start-values`: the FMU start-value file [default: beside the output].
    pub start_values: Option<PathBuf>,
    /// `--plot`: folder for the charts.
    pub plot: Option<PathBuf>,
    /// `--plots`: the charts' files in `--plot`'s folder [default: SVG].
    pub plots: Option<Plots>,
}

impl FitOptions {
    /// The charts `--plot DIR` writes (`--plots`, SVG unless told): `--plots` without a
    /// folder, or `--plots none` with one, is refused rather than ignored.
    pub fn plots(&self) -> Result<Plots, String> {
        match (&self.plot, self.plots) {
            (None, Some(plots)) => Err(format!(
                "--plots {plots} applies with --plot DIR (the folder of the charts)"
            )),
            (Some(dir), Some(Plots::None)) => Err(format!(
                "--plots none with --plot {}: drop one of them",
                dir.display()
            )),
            (_, plots) => Ok(plots.unwrap_or_default()),
        }
    }

    /// The library configuration these options describe.
    pub fn config(&self, progress: bool) -> Result<FitConfig, String> {
        let (onset, magnitude) = (self.onset, self.magnitude);
        if matches!(self.excitation, Excitation::Column | Excitation::Zero)
            && (onset.is_some() || magnitude.is_some())
        {
            return Err("--onset and --magnitude apply to --excitation step or impulse".into());
        }
        Ok(FitConfig {
            method: self.method,
            alpha: self.alpha,
            drive: self.drive,
            excitation: match self.excitation {
                Excitation::Column => ExcitationSpec::Column,
                Excitation::Zero => ExcitationSpec::Zero,
                Excitation::Step => ExcitationSpec::Step { onset, magnitude },
                Excitation::Impulse => ExcitationSpec::Impulse {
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
pub fn run(args: &FitOptions, progress: bool) -> Result<String, String> {
    let plots = args.plots()?;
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
    paths.plots = plots;
    let files = write_outputs(&mut report, &paths).map_err(|e| e.to_string())?;
    let mut text = report.summary_text();
    text.push('\n');
    for f in files {
        text.push_str(&format!("wrote {}\n", f.display()));
    }
    if args.plot.is_some() {
        let _ = writeln!(text, "{}", paths.plots.note());
    }
    Ok(text)
}

/// `harness fit --estimate`: the activation fit of recordings, a mapping and a
/// parameter file ([`recorded::load`]), its report (JSON, `activation_fit`), the
/// start-value file (the parameter file with the estimates) and the fitted curve.
fn run_activation(args: &FitOptions) -> Result<String, String> {
    let Some(mapping) = args.mapping.clone() else {
        return Err("--estimate needs --mapping FILE: the inputs' columns and the target's".into());
    };
    for (given, option) in [
        (args.method != Method::Both, "--method"),
        (
            args.drive != Drive::Force,
            "--drive (the drive is the --parameters file's)",
        ),
        (args.excitation != Excitation::Column, "--excitation"),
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
        estimate: args.estimate.clone().unwrap_or_default(),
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
        files.extend(plot_curve(dir, &problem, &result, args.plots()?)?);
    }
    let mut text = result.summary_text();
    text.push('\n');
    for f in files {
        let _ = writeln!(text, "wrote {}", f.display());
    }
    if args.plot.is_some() {
        let _ = writeln!(text, "{}", args.plots()?.note());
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

/// `activation_fit.svg` in `dir` (and its PNG when `plots` asks): the recorded and fitted
/// target, the windows shaded; the files written.
fn plot_curve(
    dir: &Path,
    problem: &Problem,
    fit: &ActivationFit,
    plots: Plots,
) -> Result<Vec<PathBuf>, String> {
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
        .draw(&dir.join("activation_fit.svg"), plots)
}
