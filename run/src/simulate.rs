//! Stepping the FMU through the inputs' communication points.
//!
//! At each point t_k (k < n − 1) the master sets every input to u(t_k) and, when the
//! FMU can interpolate inputs, its first derivative (u(t_{k+1}) − u(t_k)) / h_k, so the
//! FMU's extrapolated input reaches u(t_{k+1}) exactly at the end of the step; then
//! `fmi2DoStep(t_k, h_k)` and reads every output, which belongs to t_{k+1}. The outputs
//! at t_0 are read after initialization, with the inputs at u(t_0).
//!
//! The FMU is instantiated with logging on and, through `fmi2SetDebugLogging`, only
//! the log categories it declares for warnings and errors switched on (those whose
//! name contains `warning`, `error`, `discard` or `fatal`, case-insensitive, as
//! `logStatusWarning`, `logStatusError`; the chatty ones such as `logCalls` or
//! `logEvents` stay off). Its messages of status fmi2Warning or worse are grouped by
//! kind ([`FmuMessages`]). A step the FMU discards (`fmi2Discard`) ends the run at
//! the last communication point reached ([`Stopped`]).

use super::error::RunError;
use super::inputs::{variable_references, InputKind, InputSignal, EXACT_INTEGER};
use super::inputs::{Feed, Inputs};
use crate::importer::{enumeration_items, try_vec, warning_categories, FmuMessages};
use crate::importer::{ErrorStatus, FmiError, FmiVersion, Fmu, Instance, ResolvedSetting, Setting};
use indicatif::ProgressBar;
use model_description::{
    element_names, Causality, Fmi3Type, ModelDescription, ScalarVariable, VariableKind,
};
use std::fmt;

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
    /// What the FMU calculated at initialization (`calculated_text`), e.g.
    /// "drive.used = inverseDynamics (drive = auto)".
    pub calculated: Vec<String>,
    /// The FMU's warnings and errors, by kind.
    pub messages: FmuMessages,
    /// Set when the FMU discarded a step: the run ends at the last point reached.
    pub stopped: Option<Stopped>,
    /// How the FMU was run, for the summary: the interface, and for Model Exchange the
    /// solver and its settings.
    pub interface: String,
    /// Model Exchange: the outputs just before and just after each event, which fmpy's
    /// result holds besides the grid points (`events.csv`); empty for Co-Simulation.
    pub events: Vec<EventRow>,
    /// The String and Binary inputs and outputs, which the run neither sets nor records
    /// (left at their start values, as fmpy leaves them): `name (Type input|output)`.
    pub left_alone: Vec<String>,
}

/// The outputs at an event of a Model Exchange run.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    /// The event's time, s.
    pub time: f64,
    /// Recorded just before the event (else just after it).
    pub before: bool,
    /// One value per output, in [`Trajectory::outputs`]' order.
    pub values: Vec<f64>,
}

/// Why and where a run ended before its last communication point: the FMU
/// discarded a step. As fmpy's `simulate_fmu` does, when the FMU then says it
/// terminated (`fmi2GetBooleanStatus(fmi2Terminated)`), the run ends at its last
/// successful time with the outputs there (the FMU's own end, as Stair's at 9 s);
/// otherwise at the start of the discarded step.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopped {
    /// Where the results end, s.
    pub time: f64,
    /// The start of the discarded step, s.
    pub from: f64,
    /// The step asked for from there, s.
    pub step: f64,
    /// The FMU said it terminated the simulation.
    pub terminated: bool,
    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`, when the FMU gives it.
    pub last_successful_time: Option<f64>,
    /// The call and the FMU's message.
    pub reason: String,
}

impl fmt::Display for Stopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terminated && self.step == 0.0 {
            // Model Exchange: no step was discarded, the FMU asked to terminate.
            return write!(
                f,
                "the FMU ended the simulation at t = {} s ({})",
                self.from, self.reason
            );
        }
        if self.terminated {
            return write!(
                f,
                "the FMU ended the simulation at t = {} s: it discarded the step from t = {} s \
                 (h = {} s) and set fmi2Terminated ({})",
                self.time, self.from, self.step, self.reason
            );
        }
        write!(
            f,
            "the FMU discarded the step from t = {} s (h = {} s), so the run stopped there: {}",
            self.from, self.step, self.reason
        )?;
        match self.last_successful_time {
            Some(t) if t != self.from => write!(f, " (its last successful time: {t} s)"),
            _ => Ok(()),
        }
    }
}

/// Every calculated parameter's value after initialization, Enumerations by
/// their item names; followed by the parameter it is calculated from when the
/// names say so (`drive` of `drive.used`), so that a summary shows both what
/// was asked for and what the FMU chose.
pub(super) fn calculated_text(
    description: &ModelDescription,
    parameters: &[(String, f64)],
) -> Vec<String> {
    let text = |name: &str| -> Option<String> {
        let v = description.variable(name)?;
        let value = parameters.iter().find(|(n, _)| n == name)?.1;
        Some(match &v.kind {
            VariableKind::Enumeration(e) => enumeration_items(description, &e.declared_type)
                .into_iter()
                .find(|(_, code)| f64::from(*code) == value)
                .map_or(value.to_string(), |(item, _)| item),
            _ => value.to_string(),
        })
    };
    description
        .variables()
        .iter()
        .filter(|v| v.causality == Some(Causality::CalculatedParameter))
        .filter_map(|v| {
            let shown = format!("{} = {}", v.name, text(&v.name)?);
            let base = v
                .name
                .rsplit_once('.')
                .and_then(|(base, _)| Some((base, text(base)?)));
            Some(match base {
                Some((base, value)) => format!("{shown} ({base} = {value})"),
                None => shown,
            })
        })
        .collect()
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
    integer: Family<i64>,
    /// The integer variables' names, for a value no double holds exactly.
    integer_names: Vec<String>,
    boolean: Family<bool>,
    /// Every variable is Real and goes to `into[k]` for the k-th pushed (as the
    /// Achilles FMU's outputs do): one fmi2GetReal straight into `into`.
    direct: bool,
}

/// One type family's variables: where each value goes, the value references, a value
/// buffer (an FMI 3.0 array has one value reference and a value per element).
#[derive(Default)]
struct Family<T> {
    index: Vec<usize>,
    vrs: Vec<u32>,
    values: Vec<T>,
}

impl<T: Default + Clone> Family<T> {
    fn push(&mut self, index: usize, vr: u32, elements: usize) {
        self.index.extend(index..index + elements);
        self.vrs.push(vr);
        self.values
            .resize(self.values.len() + elements, T::default());
    }
}

impl Reads {
    /// Adds a numeric variable whose values (1 unless an array) are named `names`, the
    /// first going to `into[index]`; String variables are not read.
    fn push(&mut self, index: usize, v: &ScalarVariable, names: &[String]) {
        let (vr, kind, elements) = (v.value_reference, &v.kind, names.len());
        let pushed = self.real.values.len() + self.integer.values.len() + self.boolean.values.len();
        self.direct = (pushed == 0 || self.direct)
            && matches!(kind, VariableKind::Real(_))
            && index == pushed;
        match kind {
            VariableKind::Real(_) => self.real.push(index, vr, elements),
            VariableKind::Integer(_) | VariableKind::Enumeration(_) => {
                self.integer.push(index, vr, elements);
                self.integer_names.extend_from_slice(names);
            }
            VariableKind::Boolean(_) => self.boolean.push(index, vr, elements),
            VariableKind::String(_) => {}
        }
    }

    /// Reads all into `into[index]` (one value per scalar and array element).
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
            integer_names,
            boolean,
            direct,
        } = self;
        if *direct && real.values.len() == into.len() {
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
                .get_integer64(&integer.vrs, &mut integer.values)
                .map_err(failed)?;
            for ((&i, &v), name) in integer
                .index
                .iter()
                .zip(&integer.values)
                .zip(&*integer_names)
            {
                into[i] = exact_double(v).ok_or_else(|| inexact_integer(name, v, time))?;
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

/// `v` as a double, if it is one exactly (|v| ≤ [`EXACT_INTEGER`]).
fn exact_double(v: i64) -> Option<f64> {
    (v.unsigned_abs() <= EXACT_INTEGER as u64).then_some(v as f64)
}

/// The refusal of integer variable `name`'s value `v` at `time`, which no double holds.
fn inexact_integer(name: &str, v: i64, time: f64) -> RunError {
    RunError::Config(format!(
        "FMU variable '{name}' = {v} at t = {time} s: beyond ±{EXACT_INTEGER} (2^53 − 1), the \
         integers the harness's results (doubles) hold exactly"
    ))
}

/// The held inputs (discrete Real, Integer, Boolean), by FMI type, with buffers
/// made once: each step sets their values at the step's start, no derivatives.
struct Held<'a> {
    real: Vec<&'a InputSignal>,
    integer: Vec<&'a InputSignal>,
    boolean: Vec<&'a InputSignal>,
    vrs: [Vec<u32>; 3],
    reals: Vec<f64>,
    integers: Vec<i64>,
    booleans: Vec<bool>,
}

impl<'a> Held<'a> {
    fn new(description: &ModelDescription, signals: &'a [InputSignal]) -> Held<'a> {
        let of =
            |kind| -> Vec<&InputSignal> { signals.iter().filter(|s| s.kind == kind).collect() };
        let (real, integer, boolean) = (
            of(InputKind::DiscreteReal),
            of(InputKind::Integer),
            of(InputKind::Boolean),
        );
        let vrs = |s: &[&InputSignal]| variable_references(description, s.iter().copied());
        Held {
            vrs: [vrs(&real), vrs(&integer), vrs(&boolean)],
            reals: vec![0.0; real.len()],
            integers: vec![0; integer.len()],
            booleans: vec![false; boolean.len()],
            real,
            integer,
            boolean,
        }
    }

    /// Sets every held input to its value at point `k`.
    fn set(&mut self, instance: &mut Instance, k: usize) -> Result<(), FmiError> {
        if !self.real.is_empty() {
            for (v, s) in self.reals.iter_mut().zip(&self.real) {
                *v = s.values[k];
            }
            instance.set_real(&self.vrs[0], &self.reals)?;
        }
        if !self.integer.is_empty() {
            // Whole numbers within ±(2^53 − 1): checked when the inputs were loaded.
            for (v, s) in self.integers.iter_mut().zip(&self.integer) {
                *v = s.values[k] as i64;
            }
            instance.set_integer64(&self.vrs[1], &self.integers)?;
        }
        if !self.boolean.is_empty() {
            for (v, s) in self.booleans.iter_mut().zip(&self.boolean) {
                *v = s.values[k] != 0.0;
            }
            instance.set_boolean(&self.vrs[2], &self.booleans)?;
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
    let mut readout = Readout::new(description, n)?;
    let mut feeder = Feeder::new(description, inputs);

    let mut instance = instantiate_logging_warnings(fmu, false)?;
    let mut messages = FmuMessages::default();
    initialize(&mut instance, &resolved, &mut feeder, t0, t_end)?;
    messages.collect(&instance, t0);
    let parameters = readout.parameters(&mut instance, t0)?;
    readout.record(&mut instance, t0)?;

    let bar = progress_bar(progress, n);
    let mut stepping = Stepping {
        instance: &mut instance,
        feeder: &mut feeder,
        readout: &mut readout,
        messages: &mut messages,
        time,
    };
    let (stopped, reached) = stepping.run(bar.as_ref())?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let t_last = stopped.as_ref().map_or(t_end, |s| s.time);
    Ok(Trajectory {
        time: reached_time(time, reached, stopped.as_ref()),
        stopped,
        interface: "Co-Simulation (the FMU's own solver)".into(),
        ..end_run(
            instance,
            description,
            readout,
            parameters,
            resolved,
            messages,
            t_last,
        )?
    })
}

/// The end both interfaces' runs share: fmi2Terminate at `t_last`, the FMU's last
/// messages, and the trajectory of what was read, its parameters by name. The caller
/// sets the time base, the stop, the interface and the events.
pub(super) fn end_run(
    mut instance: Instance,
    description: &ModelDescription,
    readout: Readout,
    parameters: Vec<f64>,
    settings: Vec<ResolvedSetting>,
    mut messages: FmuMessages,
    t_last: f64,
) -> Result<Trajectory, RunError> {
    let terminate: fn() -> String = match instance.fmi_version() {
        FmiVersion::V2 => || "fmi2Terminate".into(),
        FmiVersion::V3 => || "fmi3Terminate".into(),
    };
    instance.terminate().map_err(fmi(terminate, Some(t_last)))?;
    messages.collect(&instance, t_last);
    let parameters: Vec<(String, f64)> = readout
        .parameter_names
        .into_iter()
        .zip(parameters)
        .collect();
    Ok(Trajectory {
        time: Vec::new(),
        outputs: readout.outputs,
        calculated: calculated_text(description, &parameters),
        parameters,
        settings,
        messages,
        stopped: None,
        interface: String::new(),
        events: Vec::new(),
        left_alone: readout.left_alone,
    })
}

/// The error of a failed FMI call: `action` (a closure, so that the context is
/// built only when a call fails) at simulation time `time`.
pub(super) fn fmi(action: fn() -> String, time: Option<f64>) -> impl FnOnce(FmiError) -> RunError {
    move |error| RunError::Fmi {
        action: action(),
        time,
        error,
    }
}

/// The outputs and parameters to read, with the signals the outputs go to.
pub(super) struct Readout {
    pub(super) outputs: Vec<Signal>,
    output_reads: Reads,
    /// One value per output: the buffer of one communication point.
    pub(super) row: Vec<f64>,
    pub(super) parameter_names: Vec<String>,
    parameter_reads: Reads,
    /// See [`Trajectory::left_alone`].
    left_alone: Vec<String>,
}

impl Readout {
    /// Every numeric output (room for `n` points each) and parameter of `description`.
    pub(super) fn new(description: &ModelDescription, n: usize) -> Result<Readout, RunError> {
        let mut outputs = Vec::new();
        let mut output_reads = Reads::default();
        let mut parameter_names = Vec::new();
        let mut parameter_reads = Reads::default();
        let mut left_alone = Vec::new();
        for v in description.variables() {
            if matches!(v.kind, VariableKind::String(_)) {
                if let Some(role @ ("input" | "output")) = v.causality.map(|c| c.as_str()) {
                    left_alone.push(format!("{} ({} {role})", v.name, v.type_name()));
                }
                continue;
            }
            // an array's elements are columns of their own: y[1], y[2], …
            let names = element_names(&v.name, description.shape(v.value_reference).unwrap_or(&[]));
            match v.causality {
                Some(Causality::Output) => {
                    output_reads.push(outputs.len(), v, &names);
                    let unit = match &v.kind {
                        VariableKind::Real(r) => r.unit.clone(),
                        _ => None,
                    };
                    for name in names {
                        outputs.push(Signal {
                            name,
                            unit: unit.clone(),
                            values: try_vec(n)?,
                        });
                    }
                }
                Some(Causality::Parameter) | Some(Causality::CalculatedParameter) => {
                    parameter_reads.push(parameter_names.len(), v, &names);
                    parameter_names.extend(names);
                }
                _ => {}
            }
        }
        Ok(Readout {
            row: vec![0.0; outputs.len()],
            outputs,
            output_reads,
            parameter_names,
            parameter_reads,
            left_alone,
        })
    }

    /// Every parameter's value, in `parameter_names`' order.
    pub(super) fn parameters(
        &mut self,
        instance: &mut Instance,
        time: f64,
    ) -> Result<Vec<f64>, RunError> {
        let mut parameters = vec![0.0; self.parameter_names.len()];
        self.parameter_reads.read(instance, &mut parameters, time)?;
        Ok(parameters)
    }

    /// Reads every output at `time` into `row`.
    pub(super) fn read_row(&mut self, instance: &mut Instance, time: f64) -> Result<(), RunError> {
        self.output_reads.read(instance, &mut self.row, time)
    }

    /// Reads every output at `time` and appends it to its signal.
    pub(super) fn record(&mut self, instance: &mut Instance, time: f64) -> Result<(), RunError> {
        self.output_reads.read(instance, &mut self.row, time)?;
        for (signal, &v) in self.outputs.iter_mut().zip(&self.row) {
            signal.values.push(v);
        }
        Ok(())
    }
}

/// The inputs as the FMU is given them: the continuous ones (with their slopes
/// when the FMU can interpolate inputs) and the held ones.
pub(super) struct Feeder<'a> {
    vrs: Vec<u32>,
    orders: Vec<i32>,
    interpolates: bool,
    feed: &'a Feed,
    held: Held<'a>,
    /// The continuous inputs between two points (Model Exchange).
    between: Vec<f64>,
    /// Per continuous input, whether it is a Float32 (empty when none is).
    float32: Vec<bool>,
}

impl<'a> Feeder<'a> {
    pub(super) fn new(description: &ModelDescription, inputs: &'a Inputs) -> Feeder<'a> {
        let interpolates = super::inputs::interpolates_inputs(description);
        let continuous = || (inputs.signals.iter()).filter(|s| s.kind == InputKind::Continuous);
        // one per value (an array input's elements each), `vrs` one per variable
        let values: Vec<u32> = continuous().map(|s| s.vr).collect();
        let vrs = variable_references(description, continuous());
        let is_float32 = |vr: &u32| {
            (description.variables().iter())
                .any(|v| v.value_reference == *vr && v.fmi3_type == Some(Fmi3Type::Float32))
        };
        let mut float32: Vec<bool> = values.iter().map(is_float32).collect();
        if !float32.contains(&true) {
            float32.clear();
        }
        Feeder {
            float32,
            between: vec![0.0; values.len()],
            orders: vec![1; vrs.len()],
            vrs,
            interpolates,
            feed: inputs.feed(),
            held: Held::new(description, &inputs.signals),
        }
    }

    /// Sets every input to its value at point `k` (time `t`), and the continuous
    /// ones' slopes when `slopes` and the FMU can interpolate inputs.
    fn set(
        &mut self,
        instance: &mut Instance,
        k: usize,
        t: f64,
        slopes: bool,
    ) -> Result<(), RunError> {
        if !self.vrs.is_empty() {
            instance
                .set_real(&self.vrs, self.feed.values(k))
                .map_err(fmi(|| "setting the inputs".into(), Some(t)))?;
            if slopes && self.interpolates {
                instance
                    .set_real_input_derivatives(&self.vrs, &self.orders, self.feed.slopes(k))
                    .map_err(fmi(|| "setting the input derivatives".into(), Some(t)))?;
            }
        }
        self.held
            .set(instance, k)
            .map_err(fmi(|| "setting the held inputs".into(), Some(t)))
    }

    /// Sets the continuous inputs at time `t` of step `k` (Model Exchange), interpolated
    /// linearly between t_k and t_{k+1} (towards the values just before a jump there);
    /// the held ones, and a jump's values after it, are set only in event mode
    /// ([`Feeder::set_event_inputs`]).
    pub(super) fn set_between(
        &mut self,
        instance: &mut Instance,
        time: &[f64],
        k: usize,
        t: f64,
    ) -> Result<(), RunError> {
        if self.vrs.is_empty() {
            return Ok(());
        }
        let (values, slopes) = (self.feed.values(k), self.feed.slopes(k));
        for ((u, v), s) in self.between.iter_mut().zip(values).zip(slopes) {
            *u = v + s * (t - time[k]);
        }
        // the line between two Float32 values is the harness's own: the nearest Float32
        // of it, as fmpy sets it (the points' values are the user's, checked to be ones)
        for (u, _) in (self.between.iter_mut().zip(&self.float32)).filter(|(_, &f)| f) {
            *u = f64::from(*u as f32);
        }
        instance
            .set_real(&self.vrs, &self.between)
            .map_err(fmi(|| "setting the inputs".into(), Some(t)))?;
        Ok(())
    }

    /// Whether any input is interpolated between the grid points (a continuous one).
    pub(super) fn interpolates(&self) -> bool {
        !self.vrs.is_empty()
    }

    /// Whether point `k` is an input event: a held input has another value there than
    /// at `k − 1`, or a continuous one jumps there.
    pub(super) fn input_event(&self, k: usize) -> bool {
        let held = &self.held;
        self.feed.jumps_at(k)
            || k > 0
                && [&held.real, &held.integer, &held.boolean]
                    .iter()
                    .flat_map(|signals| signals.iter())
                    .any(|s| s.values[k] != s.values[k - 1])
    }

    /// Sets the inputs of the event at point `k` (time `t`): the held ones at their
    /// values there, and the continuous ones at their values from there on when one
    /// jumps there.
    pub(super) fn set_event_inputs(
        &mut self,
        instance: &mut Instance,
        k: usize,
        t: f64,
    ) -> Result<(), RunError> {
        if !self.vrs.is_empty() && self.feed.jumps_at(k) {
            instance
                .set_real(&self.vrs, self.feed.values(k))
                .map_err(fmi(
                    || "setting the inputs after their jump".into(),
                    Some(t),
                ))?;
        }
        self.held
            .set(instance, k)
            .map_err(fmi(|| "setting the held inputs".into(), Some(t)))
    }
}

/// Instantiates `fmu` with logging on, then keeps only its warning and error log
/// categories on (see the module documentation).
pub(super) fn instantiate_logging_warnings(
    fmu: &Fmu,
    model_exchange: bool,
) -> Result<Instance<'_>, RunError> {
    let instance = if model_exchange {
        fmu.instantiate_model_exchange("harness-run", true)
    } else {
        fmu.instantiate("harness-run", true)
    };
    let mut instance = instance.map_err(|error| RunError::Fmu {
        path: fmu.directory().to_path_buf(),
        error,
    })?;
    // loggingOn switched every category on: keep the warning and error ones only.
    if fmu.description().log_categories.is_some() {
        let categories = warning_categories(fmu);
        instance
            .set_debug_logging(false, &[])
            .map_err(fmi(|| "switching the FMU's log off".into(), None))?;
        if !categories.is_empty() {
            instance
                .set_debug_logging(true, &categories)
                .map_err(|error| RunError::Fmi {
                    action: format!(
                        "switching on the FMU's log categories {}",
                        categories.join(", ")
                    ),
                    time: None,
                    error,
                })?;
        }
    }
    Ok(instance)
}

/// Applies the settings, sets the experiment up and initializes the FMU with the
/// inputs at their first point.
pub(super) fn initialize(
    instance: &mut Instance,
    resolved: &[ResolvedSetting],
    feeder: &mut Feeder,
    t0: f64,
    t_end: f64,
) -> Result<(), RunError> {
    for s in resolved {
        let action = || format!("{}: setting {} = {}", s.origin, s.name, s.value.to_text());
        s.apply(instance).map_err(|error| RunError::Fmi {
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
    feeder.set(instance, 0, t0, false)?;
    instance
        .exit_initialization_mode()
        .map_err(fmi(|| "exiting initialization mode".into(), None))?;
    Ok(())
}

/// A progress bar on stderr over the `n − 1` steps, when asked for and the run
/// has more than [`PROGRESS_MIN_STEPS`] points.
fn progress_bar(progress: bool, n: usize) -> Option<ProgressBar> {
    (progress && n > PROGRESS_MIN_STEPS).then(|| {
        crate::progress::bar(
            n as u64 - 1,
            "{spinner} stepping [{bar:40}] {pos}/{len} steps, {elapsed} (eta {eta})",
        )
    })
}

/// The initialized FMU stepped through the communication points.
struct Stepping<'r, 'a, 'fmu> {
    instance: &'r mut Instance<'fmu>,
    feeder: &'r mut Feeder<'a>,
    readout: &'r mut Readout,
    messages: &'r mut FmuMessages,
    time: &'r [f64],
}

impl Stepping<'_, '_, '_> {
    /// Steps from every point to the next, recording the outputs; returns where a
    /// discarded step stopped the run and how many points were reached.
    fn run(&mut self, bar: Option<&ProgressBar>) -> Result<(Option<Stopped>, usize), RunError> {
        let (time, n) = (self.time, self.time.len());
        for k in 0..n - 1 {
            let (t, h) = (time[k], time[k + 1] - time[k]);
            self.feeder.set(self.instance, k, t, true)?;
            match self.instance.do_step(t, h) {
                Ok(_) => {}
                Err(error) if error.status == ErrorStatus::Discard => {
                    return Ok((Some(self.discarded(k, error)?), k + 1));
                }
                Err(error) => {
                    return Err(RunError::Fmi {
                        action: format!("{}(t, h = {h} s)", self.instance.fmi_version().do_step()),
                        time: Some(t),
                        error,
                    })
                }
            }
            self.readout.record(self.instance, time[k + 1])?;
            self.messages.collect(self.instance, time[k + 1]);
            if self.instance.step_requested_termination() && k + 2 < n {
                // FMI 3.0: the step succeeded and the FMU ends the simulation at its end
                // (fmpy's loop records that point and stops).
                let stopped = Stopped {
                    time: time[k + 1],
                    from: time[k + 1],
                    step: 0.0,
                    terminated: true,
                    last_successful_time: None,
                    reason: "fmi3DoStep set terminateSimulation".to_owned(),
                };
                return Ok((Some(stopped), k + 2));
            }
            if let Some(bar) = bar {
                bar.inc(1);
            }
        }
        Ok((None, n))
    }

    /// Where the run ends after the FMU discarded the step from point `k`.
    fn discarded(&mut self, k: usize, error: FmiError) -> Result<Stopped, RunError> {
        let (t, h) = (self.time[k], self.time[k + 1] - self.time[k]);
        self.messages.collect(self.instance, t);
        // fmpy's rule: a discarded step with fmi2Terminated set is the FMU's
        // end of the simulation, at its last successful time. (An FMU that
        // does not give the status has not terminated.)
        let terminated = self
            .instance
            .get_boolean_status_terminated()
            .unwrap_or(false);
        let last_successful_time = self
            .instance
            .get_real_status_last_successful_time()
            .ok()
            .filter(|l| l.is_finite());
        self.messages.collect(self.instance, t);
        let mut end = t;
        if let Some(last) =
            last_successful_time.filter(|&l| terminated && l > t && l <= self.time[k + 1])
        {
            self.readout.record(self.instance, last)?;
            end = last;
        }
        Ok(Stopped {
            time: end,
            from: t,
            step: h,
            terminated,
            last_successful_time,
            reason: error.to_string(),
        })
    }
}

/// The communication points reached: the first `reached`, and the FMU's own
/// end when it stopped inside the discarded step.
fn reached_time(time: &[f64], reached: usize, stopped: Option<&Stopped>) -> Vec<f64> {
    let mut time = time[..reached].to_vec();
    if let Some(s) = stopped {
        if s.time > s.from {
            time.push(s.time);
        }
    }
    time
}

#[cfg(test)]
mod tests {
    use super::{exact_double, inexact_integer, EXACT_INTEGER};

    #[test]
    fn an_integer_is_recorded_only_when_a_double_holds_it_exactly() {
        let limit: i64 = 9_007_199_254_740_991; // 2^53 − 1
        assert_eq!(EXACT_INTEGER, limit);
        assert_eq!(exact_double(limit), Some(9_007_199_254_740_991.0));
        assert_eq!(exact_double(-limit), Some(-9_007_199_254_740_991.0));
        assert_eq!(exact_double(-2_147_483_649), Some(-2_147_483_649.0));
        // 2^53 is a double, but so is 2^53 + 1 read back: neither is recorded
        assert_eq!(exact_double(limit + 1), None);
        assert_eq!(exact_double(limit + 2), None);
        assert_eq!(exact_double(i64::MIN), None);
        let message = inexact_integer("Int64_output", limit + 2, 0.5).to_string();
        assert!(
            message.contains(
                "FMU variable 'Int64_output' = 9007199254740993 at t = 0.5 s: beyond \
                 ±9007199254740991 (2^53 − 1)"
            ),
            "{message}"
        );
    }
}
