//! Stepping the FMU through the inputs' communication points.
//!
//! At each point t_k (k < n − 1) the master sets every input to u(t_k) and, when the
//! FMU can interpolate inputs, its first derivative (u(t_{k+1}) − u(t_k)) / h_k, so the
//! FMU's extrapolated input reaches u(t_{k+1}) exactly at the end of the step; then
//! `fmi2DoStep(t_k, h_k)` and reads every output, which belongs to t_{k+1}. The outputs
//! at t_0 are read after initialization, with the inputs at u(t_0).

use super::error::RunError;
use super::inputs::Inputs;
use super::settings::{ResolvedSetting, Setting, Value};
use crate::importer::{Fmu, Instance};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use model_description::{Causality, VariableKind};

/// Runs with more steps than this show a progress bar (when asked to).
pub const PROGRESS_MIN_STEPS: usize = 5000;

/// One named signal on the run's time base.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// The FMU variable.
    pub name: String,
    /// Its unit, when the model description gives one.
    pub unit: Option<String>,
    /// One value per communication point.
    pub values: Vec<f64>,
}

/// What the FMU produced over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The communication points, s.
    pub time: Vec<f64>,
    /// Every output variable (Real, Integer, Enumeration and Boolean as 0/1), in the
    /// model description's order.
    pub outputs: Vec<Signal>,
    /// Every numeric parameter's value after initialization (presets applied).
    pub parameters: Vec<(String, f64)>,
    /// The settings as applied, typed (for repeating the run with another tool).
    pub settings: Vec<ResolvedSetting>,
    /// Messages of calls that returned fmi2Warning.
    pub warnings: Vec<String>,
}

impl Trajectory {
    /// The output called `name`.
    pub fn output(&self, name: &str) -> Option<&Signal> {
        self.outputs.iter().find(|s| s.name == name)
    }

    /// The value of parameter `name` after initialization.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
}

/// The numeric variables to read, by FMI type family: value references and buffers
/// built once, so that reading every output at every step allocates nothing.
#[derive(Default)]
struct Reads {
    real: Family<f64>,
    integer: Family<i32>,
    boolean: Family<bool>,
    /// Every variable is Real and goes to `into[k]` for the k-th pushed (as the
    /// Achilles FMU's outputs do): one fmi2GetReal straight into `into`.
    direct: bool,
}

/// One type family's variables: where each goes, its value reference, a value buffer.
#[derive(Default)]
struct Family<T> {
    index: Vec<usize>,
    vrs: Vec<u32>,
    values: Vec<T>,
}

impl<T: Default + Clone> Family<T> {
    fn push(&mut self, index: usize, vr: u32) {
        self.index.push(index);
        self.vrs.push(vr);
        self.values.push(T::default());
    }
}

impl Reads {
    /// Adds a numeric variable; String variables are not read.
    fn push(&mut self, index: usize, vr: u32, kind: &VariableKind) {
        let pushed = self.real.vrs.len() + self.integer.vrs.len() + self.boolean.vrs.len();
        self.direct = (pushed == 0 || self.direct)
            && matches!(kind, VariableKind::Real(_))
            && index == pushed;
        match kind {
            VariableKind::Real(_) => self.real.push(index, vr),
            VariableKind::Integer(_) | VariableKind::Enumeration(_) => self.integer.push(index, vr),
            VariableKind::Boolean(_) => self.boolean.push(index, vr),
            VariableKind::String(_) => {}
        }
    }

    /// Reads all into `into[index]` (one value per variable).
    fn read(
        &mut self,
        instance: &mut Instance,
        into: &mut [f64],
        time: f64,
    ) -> Result<(), RunError> {
        let failed = |error| RunError::Fmi {
            action: "reading the outputs".into(),
            time: Some(time),
            error,
        };
        let Reads {
            real,
            integer,
            boolean,
            direct,
        } = self;
        if *direct && real.vrs.len() == into.len() {
            instance.get_real(&real.vrs, into).map_err(failed)?;
            return Ok(());
        }
        if !real.vrs.is_empty() {
            instance
                .get_real(&real.vrs, &mut real.values)
                .map_err(failed)?;
            for (&i, &v) in real.index.iter().zip(&real.values) {
                into[i] = v;
            }
        }
        if !integer.vrs.is_empty() {
            instance
                .get_integer(&integer.vrs, &mut integer.values)
                .map_err(failed)?;
            for (&i, &v) in integer.index.iter().zip(&integer.values) {
                into[i] = f64::from(v);
            }
        }
        if !boolean.vrs.is_empty() {
            instance
                .get_boolean(&boolean.vrs, &mut boolean.values)
                .map_err(failed)?;
            for (&i, &v) in boolean.index.iter().zip(&boolean.values) {
                into[i] = f64::from(u8::from(v));
            }
        }
        Ok(())
    }
}

/// Steps `fmu` through `inputs` with `settings` applied before initialization.
/// `progress` shows a bar on stderr for runs of more than [`PROGRESS_MIN_STEPS`].
pub fn simulate(
    fmu: &Fmu,
    inputs: &Inputs,
    settings: &[Setting],
    progress: bool,
) -> Result<Trajectory, RunError> {
    let resolved = settings
        .iter()
        .map(|s| s.resolve(fmu))
        .collect::<Result<Vec<_>, _>>()?;
    let description = fmu.description();
    let time = &inputs.time;
    let n = time.len();
    let (t0, t_end) = (time[0], time[n - 1]);

    // Outputs and parameters to read.
    let mut outputs = Vec::new();
    let mut output_reads = Reads::default();
    let mut parameter_names = Vec::new();
    let mut parameter_reads = Reads::default();
    for v in description.variables() {
        if matches!(v.kind, VariableKind::String(_)) {
            continue;
        }
        match v.causality {
            Some(Causality::Output) => {
                output_reads.push(outputs.len(), v.value_reference, &v.kind);
                let unit = match &v.kind {
                    VariableKind::Real(r) => r.unit.clone(),
                    _ => None,
                };
                outputs.push(Signal {
                    name: v.name.clone(),
                    unit,
                    values: Vec::with_capacity(n),
                });
            }
            Some(Causality::Parameter) | Some(Causality::CalculatedParameter) => {
                parameter_reads.push(parameter_names.len(), v.value_reference, &v.kind);
                parameter_names.push(v.name.clone());
            }
            _ => {}
        }
    }

    let interpolates = description
        .co_simulation
        .as_ref()
        .and_then(|cs| cs.can_interpolate_inputs)
        .unwrap_or(false);
    let input_vrs: Vec<u32> = inputs.signals.iter().map(|s| s.vr).collect();
    let orders = vec![1; input_vrs.len()];

    let mut instance = fmu
        .instantiate("harness-run", false)
        .map_err(|error| RunError::Fmu {
            path: fmu.directory().to_path_buf(),
            error,
        })?;
    let mut warnings = Vec::new();
    // The error context is built only when a call fails: `action` is a closure.
    let fmi = |action: fn() -> String, time: Option<f64>| {
        move |error| RunError::Fmi {
            action: action(),
            time,
            error,
        }
    };

    for s in &resolved {
        let action = || format!("{}: setting {} = {}", s.origin, s.name, s.value.to_text());
        let status = match &s.value {
            Value::Real(v) => instance.set_real(&[s.vr], &[*v]),
            Value::Integer(v) => instance.set_integer(&[s.vr], &[*v]),
            Value::Boolean(v) => instance.set_boolean(&[s.vr], &[*v]),
            Value::String(v) => instance.set_string(&[s.vr], &[v.as_str()]),
        };
        status.map_err(|error| RunError::Fmi {
            action: action(),
            time: None,
            error,
        })?;
    }
    instance
        .setup_experiment(None, t0, Some(t_end))
        .map_err(fmi(|| "fmi2SetupExperiment".into(), None))?;
    instance
        .enter_initialization_mode()
        .map_err(fmi(|| "entering initialization mode".into(), None))?;
    let feed = inputs.feed();
    if !input_vrs.is_empty() {
        instance
            .set_real(&input_vrs, feed.values(0))
            .map_err(fmi(|| "setting the inputs".into(), Some(t0)))?;
    }
    instance
        .exit_initialization_mode()
        .map_err(fmi(|| "exiting initialization mode".into(), None))?;
    collect_warnings(&instance, &mut warnings);

    let mut parameters = vec![0.0; parameter_names.len()];
    parameter_reads.read(&mut instance, &mut parameters, t0)?;
    let mut row = vec![0.0; outputs.len()];
    output_reads.read(&mut instance, &mut row, t0)?;
    for (signal, &v) in outputs.iter_mut().zip(&row) {
        signal.values.push(v);
    }

    let bar = (progress && n > PROGRESS_MIN_STEPS).then(|| {
        let bar = ProgressBar::with_draw_target(Some(n as u64 - 1), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} stepping [{bar:40}] {pos}/{len} steps, {elapsed} (eta {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    });

    for k in 0..n - 1 {
        let (t, h) = (time[k], time[k + 1] - time[k]);
        if !input_vrs.is_empty() {
            instance
                .set_real(&input_vrs, feed.values(k))
                .map_err(fmi(|| "setting the inputs".into(), Some(t)))?;
            if interpolates {
                instance
                    .set_real_input_derivatives(&input_vrs, &orders, feed.slopes(k))
                    .map_err(fmi(|| "setting the input derivatives".into(), Some(t)))?;
            }
        }
        instance.do_step(t, h).map_err(|error| RunError::Fmi {
            action: format!("fmi2DoStep(t, h = {h} s)"),
            time: Some(t),
            error,
        })?;
        output_reads.read(&mut instance, &mut row, time[k + 1])?;
        for (signal, &v) in outputs.iter_mut().zip(&row) {
            signal.values.push(v);
        }
        collect_warnings(&instance, &mut warnings);
        if let Some(bar) = &bar {
            bar.inc(1);
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    instance
        .terminate()
        .map_err(fmi(|| "fmi2Terminate".into(), Some(t_end)))?;
    collect_warnings(&instance, &mut warnings);

    Ok(Trajectory {
        time: time.clone(),
        outputs,
        parameters: parameter_names.into_iter().zip(parameters).collect(),
        settings: resolved,
        warnings,
    })
}

/// Moves the instance's warning messages into `warnings` (at most 20 kept) and drops
/// the rest of its log.
fn collect_warnings(instance: &Instance, warnings: &mut Vec<String>) {
    for message in instance.take_messages() {
        if message.status == crate::importer::FmiStatus::Warning && warnings.len() < 20 {
            warnings.push(message.message);
        }
    }
}
