//! `harness run` of an FMU's Model Exchange interface: the importer's event loop
//! around CVODE ([`crate::importer::model_exchange`]) over the run's communication
//! points, with the inputs interpolated between them and the outputs recorded at each
//! point and around each event.

use super::error::RunError;
use super::inputs::Inputs;
use super::simulate::{
    end_run, initialize, instantiate_logging_warnings, EventRow, Feeder, Readout, Stopped,
    Trajectory,
};
use crate::importer::model_exchange::{self, Failure, Master, Point, Tolerances};
use crate::importer::{Fmu, FmuMessages, Instance, Setting};

/// Which of the FMU's interfaces a run steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// `fmi2DoStep`: the FMU's own solver.
    CoSimulation,
    /// The harness integrates the FMU's derivatives with CVODE.
    ModelExchange,
}

impl Interface {
    /// `--interface`'s value: `co-simulation` or `model-exchange`.
    pub fn parse(text: &str) -> Result<Interface, String> {
        match text {
            "co-simulation" | "cs" => Ok(Interface::CoSimulation),
            "model-exchange" | "me" => Ok(Interface::ModelExchange),
            _ => Err(format!(
                "--interface {text}: must be co-simulation or model-exchange"
            )),
        }
    }

    /// The interface asked for, checked against `fmu`; without one, Co-Simulation when
    /// the FMU has it, unless the FMU also has Model Exchange and `continuous_inputs` (the
    /// run interpolates inputs between the points) would be held over each Co-Simulation
    /// step (`held_inputs`): then Model Exchange, whose integrator sees them as
    /// interpolated. Without `<CoSimulation>`, Model Exchange. Also says why, for the
    /// summary.
    pub fn choose(
        asked: Option<Interface>,
        fmu: &Fmu,
        continuous_inputs: bool,
    ) -> Result<(Interface, String), RunError> {
        let description = fmu.description();
        let (cs, me) = (
            description.co_simulation.is_some(),
            description.model_exchange.is_some(),
        );
        let held = held_inputs(fmu).filter(|_| continuous_inputs);
        match (asked, held) {
            (Some(Interface::CoSimulation), _) if !cs => Err(RunError::Config(
                "--interface co-simulation: the FMU has no <CoSimulation> element".into(),
            )),
            (Some(Interface::ModelExchange), _) if !me => Err(RunError::Config(
                "--interface model-exchange: the FMU has no <ModelExchange> element".into(),
            )),
            (Some(interface), _) => Ok((interface, "--interface".into())),
            (None, Some(reason)) if cs && me => Ok((
                Interface::ModelExchange,
                format!(
                    "the default for continuous inputs: {reason}, so the FMU's Co-Simulation \
                     would hold each over the step; --interface co-simulation to hold them"
                ),
            )),
            (None, _) if cs => Ok((
                Interface::CoSimulation,
                "the default when the FMU has it".into(),
            )),
            (None, _) => Ok((
                Interface::ModelExchange,
                "the FMU has no <CoSimulation>".into(),
            )),
        }
    }
}

/// Why `fmu`'s Co-Simulation holds each continuous input over a step, if it does: FMI
/// 3.0 has no input derivatives, and a 2.0 FMU takes them only with
/// `canInterpolateInputs="true"`.
pub(crate) fn held_inputs(fmu: &Fmu) -> Option<&'static str> {
    if fmu.fmi_version() == crate::importer::FmiVersion::V3 {
        Some("FMI 3.0 has no input derivatives")
    } else if !super::inputs::interpolates_inputs(fmu.description()) {
        Some("its canInterpolateInputs is not true")
    } else {
        None
    }
}

/// The harness as the importer's [`Master`]: inputs from the feeder, outputs into the
/// readout (grid points) and the event rows.
struct Recorder<'a, 'r> {
    feeder: &'r mut Feeder<'a>,
    readout: &'r mut Readout,
    messages: &'r mut FmuMessages,
    events: Vec<EventRow>,
    time: &'r [f64],
}

impl Master for Recorder<'_, '_> {
    type Error = RunError;

    fn set_inputs(&mut self, instance: &mut Instance, t: f64, k: usize) -> Result<(), RunError> {
        self.feeder.set_between(instance, self.time, k, t)
    }

    fn input_event(&self, k: usize) -> bool {
        self.feeder.input_event(k)
    }

    fn set_event_inputs(&mut self, instance: &mut Instance, k: usize) -> Result<(), RunError> {
        self.feeder.set_event_inputs(instance, k, self.time[k])
    }

    fn record(&mut self, instance: &mut Instance, t: f64, point: Point) -> Result<(), RunError> {
        self.messages.collect(instance, t);
        match point {
            Point::Grid(_) => self.readout.record(instance, t),
            Point::BeforeEvent | Point::AfterEvent => {
                self.readout.read_row(instance, t)?;
                self.events.push(EventRow {
                    time: t,
                    before: point == Point::BeforeEvent,
                    values: self.readout.row.clone(),
                });
                Ok(())
            }
        }
    }
}

/// The importer's failure as the run's error.
fn run_error(failure: Failure<RunError>) -> RunError {
    match failure {
        Failure::Master(error) => error,
        Failure::Fmi { time, error } => RunError::Fmi {
            action: "Model Exchange".into(),
            time: Some(time),
            error,
        },
        Failure::Solver { time, message } => {
            RunError::Config(format!("CVODE at t = {time} s: {message}"))
        }
        Failure::Description { time, message } => {
            RunError::Config(format!("Model Exchange at t = {time} s: {message}"))
        }
    }
}

/// The summary's line for a Model Exchange run.
fn interface_text(tolerances: &Tolerances, why: &str, stop: f64, t0: f64) -> String {
    let solver = model_exchange::describe(tolerances, t0, stop);
    format!("Model Exchange ({why}): {solver}")
}

/// Runs `fmu`'s Model Exchange interface through `inputs` with `settings` applied before
/// initialization (`why`: why this interface, for the summary).
pub fn simulate_model_exchange(
    fmu: &Fmu,
    inputs: &Inputs,
    settings: &[Setting],
    tolerances: &Tolerances,
    why: &str,
) -> Result<Trajectory, RunError> {
    model_exchange::check_tolerances(tolerances).map_err(RunError::Config)?;
    let resolved = settings
        .iter()
        .map(|s| s.resolve(fmu))
        .collect::<Result<Vec<_>, _>>()?;
    let description = fmu.description();
    let time = &inputs.time;
    let (t0, t_end) = (time[0], time[time.len() - 1]);
    let mut readout = Readout::new(description, time.len())?;
    let mut feeder = Feeder::new(description, inputs);
    let mut instance = instantiate_logging_warnings(fmu, true)?;
    let mut messages = FmuMessages::default();
    initialize(&mut instance, &resolved, &mut feeder, t0, t_end)?;
    messages.collect(&instance, t0);
    let parameters = readout.parameters(&mut instance, t0)?;

    let sizes = model_exchange::sizes(description);
    let mut recorder = Recorder {
        feeder: &mut feeder,
        readout: &mut readout,
        messages: &mut messages,
        events: Vec::new(),
        time,
    };
    let outcome = model_exchange::simulate(&mut instance, time, tolerances, sizes, &mut recorder)
        .map_err(run_error)?;
    let events = std::mem::take(&mut recorder.events);
    let reached = outcome.reached.max(1);
    let stopped = outcome.terminated.map(|(at, reason)| Stopped {
        time: time[reached - 1],
        from: at,
        step: 0.0,
        terminated: true,
        last_successful_time: None,
        reason: reason.into(),
    });
    let t_last = stopped.as_ref().map_or(t_end, |s| s.from);
    Ok(Trajectory {
        time: time[..reached].to_vec(),
        stopped,
        interface: format!(
            "{}; {} events, {} solver steps",
            interface_text(tolerances, why, t_end, t0),
            outcome.events,
            outcome.solver_steps
        ),
        events,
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

#[cfg(test)]
mod tests {
    use super::Interface;

    #[test]
    fn parses_the_interface_by_name() {
        assert_eq!(
            Interface::parse("model-exchange"),
            Ok(Interface::ModelExchange)
        );
        assert_eq!(
            Interface::parse("co-simulation"),
            Ok(Interface::CoSimulation)
        );
        let error = Interface::parse("ModelExchange").unwrap_err();
        assert!(error.starts_with("--interface ModelExchange: "), "{error}");
    }
}
