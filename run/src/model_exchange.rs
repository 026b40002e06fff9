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
use crate::importer::{FmiVersion, Fmu, FmuMessages, Instance, Setting};
use model_description::ModelDescription;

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
        let version = fmu.fmi_version();
        Interface::choose_for(asked, fmu.description(), version, continuous_inputs)
    }

    /// [`Interface::choose`] of a description of FMI `version` (no binary needed).
    fn choose_for(
        asked: Option<Interface>,
        description: &ModelDescription,
        version: FmiVersion,
        continuous_inputs: bool,
    ) -> Result<(Interface, String), RunError> {
        let (cs, me) = (
            description.co_simulation.is_some(),
            description.model_exchange.is_some(),
        );
        let held = held_inputs_of(description, version).filter(|_| continuous_inputs);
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
    held_inputs_of(fmu.description(), fmu.fmi_version())
}

/// [`held_inputs`] of a description of FMI `version`.
fn held_inputs_of(description: &ModelDescription, version: FmiVersion) -> Option<&'static str> {
    if version == FmiVersion::V3 {
        Some("FMI 3.0 has no input derivatives")
    } else if !super::inputs::interpolates_inputs(description) {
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

    fn stops_at_grid(&self) -> bool {
        self.feeder.interpolates()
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
    use super::{FmiVersion, Interface, ModelDescription};
    use crate::error::RunError;
    use FmiVersion::{V2, V3};
    use Interface::{CoSimulation as Cs, ModelExchange as Me};

    /// A description of FMI `version` with one continuous input, `<CoSimulation>` (with
    /// `canInterpolateInputs` when `Some`) if `cs`, `<ModelExchange>` if `me`.
    fn description(
        version: FmiVersion,
        cs: bool,
        interpolates: Option<bool>,
        me: bool,
    ) -> ModelDescription {
        let (fmi, token, real) = match version {
            V2 => ("2.0", r#"guid="{x}""#, "<Real start=\"0\"/>"),
            V3 => ("3.0", r#"instantiationToken="{x}""#, ""),
        };
        let interpolates =
            interpolates.map_or(String::new(), |b| format!(r#" canInterpolateInputs="{b}""#));
        let cs = cs.then(|| format!(r#"<CoSimulation modelIdentifier="m"{interpolates}/>"#));
        let me = me.then_some(r#"<ModelExchange modelIdentifier="m"/>"#);
        let variable = match version {
            V2 => format!(
                r#"<ScalarVariable name="u" valueReference="1" causality="input">{real}</ScalarVariable>"#
            ),
            V3 => r#"<Float64 name="u" valueReference="1" causality="input" start="0"/>"#.into(),
        };
        let xml = format!(
            r#"<fmiModelDescription fmiVersion="{fmi}" modelName="m" {token}>{}{}<ModelVariables>{variable}</ModelVariables><ModelStructure/></fmiModelDescription>"#,
            me.unwrap_or_default(),
            cs.unwrap_or_default(),
        );
        ModelDescription::from_xml(&xml).expect("the test's description")
    }

    /// `Interface::choose_for`'s interface and reason, or its refusal's text.
    fn choose(
        asked: Option<Interface>,
        description: &ModelDescription,
        version: FmiVersion,
        continuous: bool,
    ) -> Result<(Interface, String), String> {
        Interface::choose_for(asked, description, version, continuous).map_err(|e| match e {
            RunError::Config(text) => text,
            other => panic!("not a configuration error: {other:?}"),
        })
    }

    const CONTINUOUS_3: &str = "the default for continuous inputs: FMI 3.0 has no input \
        derivatives, so the FMU's Co-Simulation would hold each over the step; --interface \
        co-simulation to hold them";
    const CONTINUOUS_2: &str = "the default for continuous inputs: its canInterpolateInputs is \
        not true, so the FMU's Co-Simulation would hold each over the step; --interface \
        co-simulation to hold them";
    const HAS_CS: &str = "the default when the FMU has it";
    const NO_CS: &str = "the FMU has no <CoSimulation>";

    #[test]
    fn the_interface_asked_for_is_taken_when_the_fmu_has_it() {
        for version in [V2, V3] {
            let both = description(version, true, None, true);
            for continuous in [false, true] {
                for asked in [Cs, Me] {
                    let chosen = choose(Some(asked), &both, version, continuous);
                    assert_eq!(chosen, Ok((asked, "--interface".into())), "{version:?}");
                }
            }
        }
    }

    #[test]
    fn the_interface_asked_for_is_refused_when_the_fmu_lacks_it() {
        for version in [V2, V3] {
            let cs_only = description(version, true, Some(true), false);
            let me_only = description(version, false, None, true);
            for continuous in [false, true] {
                assert_eq!(
                    choose(Some(Me), &cs_only, version, continuous),
                    Err(
                        "--interface model-exchange: the FMU has no <ModelExchange> element".into()
                    )
                );
                assert_eq!(
                    choose(Some(Cs), &me_only, version, continuous),
                    Err("--interface co-simulation: the FMU has no <CoSimulation> element".into())
                );
            }
        }
    }

    #[test]
    fn without_continuous_inputs_co_simulation_is_the_default() {
        for version in [V2, V3] {
            for interpolates in [None, Some(false), Some(true)] {
                let both = description(version, true, interpolates, true);
                let cs_only = description(version, true, interpolates, false);
                for d in [&both, &cs_only] {
                    assert_eq!(choose(None, d, version, false), Ok((Cs, HAS_CS.into())));
                }
            }
        }
    }

    #[test]
    fn continuous_inputs_go_to_model_exchange_when_co_simulation_would_hold_them() {
        // 3.0: no input derivatives at all
        let both3 = description(V3, true, None, true);
        assert_eq!(
            choose(None, &both3, V3, true),
            Ok((Me, CONTINUOUS_3.into()))
        );
        // 2.0 without canInterpolateInputs, or with it false
        for interpolates in [None, Some(false)] {
            let both2 = description(V2, true, interpolates, true);
            assert_eq!(
                choose(None, &both2, V2, true),
                Ok((Me, CONTINUOUS_2.into()))
            );
        }
        // 2.0 that interpolates its inputs: its Co-Simulation follows them
        let interpolating = description(V2, true, Some(true), true);
        assert_eq!(
            choose(None, &interpolating, V2, true),
            Ok((Cs, HAS_CS.into()))
        );
    }

    #[test]
    fn an_fmu_with_one_interface_gets_it_by_default() {
        for version in [V2, V3] {
            for continuous in [false, true] {
                // Co-Simulation only: held inputs or not, there is nothing else
                let cs_only = description(version, true, None, false);
                assert_eq!(
                    choose(None, &cs_only, version, continuous),
                    Ok((Cs, HAS_CS.into()))
                );
                let me_only = description(version, false, None, true);
                assert_eq!(
                    choose(None, &me_only, version, continuous),
                    Ok((Me, NO_CS.into()))
                );
            }
        }
    }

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
