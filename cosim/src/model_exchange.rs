//! Components the master integrates: an SSP component whose FMU runs its Model Exchange
//! interface (`implementation="ModelExchange"`, or `any` for an FMU without
//! Co-Simulation), advanced over each macro step by the importer's CVODE event loop
//! ([`crate::importer::model_exchange::Stepper`]).
//!
//! The inputs are the ones a Co-Simulation component would get over the step: a
//! continuous Real input is its value at t, plus with input derivatives the slope times
//! the time into the step (the ramp `fmi2SetRealInputDerivatives` gives a CS FMU), set
//! at every evaluation; a discrete input (Integer, Boolean, Enumeration, or a Real of
//! discrete or tunable variability) that changes is an input event at t.

use crate::importer::model_exchange::{self as me, Failure, Master, Point, Stepper};
use crate::importer::{FmiError, Fmu, Instance};
use crate::ssp::{Implementation, SspError};
use crate::{set_value, CosimError, Port, Stop};

/// The interface a component runs: `Ok(true)` for Model Exchange, with why, for the
/// summary; a named implementation the FMU lacks is refused, naming the component.
pub(crate) fn choose(
    implementation: Implementation,
    fmu: &Fmu,
    (component, source): (&str, &str),
    at: (&str, usize),
) -> Result<(bool, String), SspError> {
    let description = fmu.description();
    let (cs, me) = (
        description.co_simulation.is_some(),
        description.model_exchange.is_some(),
    );
    let named = format!("implementation=\"{}\"", implementation.as_str());
    let refuse = |interface: &str| {
        let message =
            format!("component '{component}' {named}: {source} has no {interface} interface");
        Err(SspError::at(at.0, at.1, message))
    };
    match implementation {
        Implementation::ModelExchange if !me => refuse("Model Exchange"),
        Implementation::CoSimulation if !cs => refuse("Co-Simulation"),
        Implementation::Any if !cs && !me => refuse("Co-Simulation nor Model Exchange"),
        Implementation::ModelExchange => Ok((true, named)),
        Implementation::CoSimulation => Ok((false, named)),
        Implementation::Any if cs => Ok((false, format!("{named}: the default"))),
        Implementation::Any => Ok((true, format!("{named}: the FMU has no Co-Simulation"))),
    }
}

/// Whether the master must set `port` in event mode (not a continuous Real).
pub(crate) fn discrete(fmu: &Fmu, port: &Port) -> bool {
    use model_description::Variability;
    let continuous = fmu.variable(&port.name).is_some_and(|v| {
        matches!(
            v.variability.unwrap_or(Variability::Continuous),
            Variability::Continuous
        )
    });
    port.ty != crate::importer::VarType::Real || !continuous
}

/// One input over the macro step: the port, its value at the step's start `t` and its
/// slope.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Held {
    pub port: usize,
    pub t: f64,
    pub value: f64,
    pub slope: Option<f64>,
}

impl Held {
    /// The value at time `t`.
    fn at(&self, t: f64) -> f64 {
        self.value + self.slope.unwrap_or(0.0) * (t - self.t)
    }
}

/// What the start of a Model Exchange component's step needs.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Due {
    /// A discrete input changed: an input event.
    pub event: bool,
    /// A continuous input jumped: CVODE restarts.
    pub restart: bool,
}

/// The component's inputs over one macro step from `t`, as the importer's [`Master`].
pub(crate) struct Inputs<'a> {
    pub ports: &'a [Port],
    pub discrete: &'a [bool],
    pub held: &'a [Held],
}

impl Master for Inputs<'_> {
    type Error = FmiError;

    fn set_inputs(&mut self, instance: &mut Instance, t: f64, _: usize) -> Result<(), FmiError> {
        for h in self.held.iter().filter(|h| !self.discrete[h.port]) {
            set_value(instance, &self.ports[h.port], h.at(t), None)?;
        }
        Ok(())
    }

    /// The master knows a step's discrete inputs only at its start: it asks for the
    /// event then ([`crate::importer::model_exchange::Stepper::input_event`]).
    fn input_event(&self, _: usize) -> bool {
        false
    }

    /// Every input at its value at the step's start (the continuous ones too: event
    /// mode sees them at t).
    fn set_event_inputs(&mut self, instance: &mut Instance, _: usize) -> Result<(), FmiError> {
        for h in self.held {
            set_value(instance, &self.ports[h.port], h.value, None)?;
        }
        Ok(())
    }

    fn record(&mut self, _: &mut Instance, _: f64, _: Point) -> Result<(), FmiError> {
        Ok(())
    }
}

/// The importer's failure in component `component` as the master's stop.
pub(crate) fn stop(component: &str, failure: Failure<FmiError>, t: f64) -> Stop {
    let fmi = |time: f64, error| {
        Stop::Fatal(CosimError::Fmi {
            component: component.to_owned(),
            action: format!("Model Exchange at t = {time} s"),
            error,
        })
    };
    match failure {
        Failure::Master(error) => fmi(t, error),
        Failure::Fmi { time, error } => fmi(time, error),
        Failure::Solver { time, message } => Stop::Fatal(CosimError::Config(format!(
            "component '{component}': CVODE at t = {time} s: {message}"
        ))),
        Failure::Description { time, message } => Stop::Fatal(CosimError::Config(format!(
            "component '{component}': Model Exchange at t = {time} s: {message}"
        ))),
    }
}

impl crate::Master<'_> {
    /// The event loop of each Model Exchange component started (after
    /// `fmi2ExitInitializationMode`): its initial event iteration, CVODE set up.
    pub(crate) fn start_model_exchange(&mut self) -> Result<(), Stop> {
        let t0 = self.grid[0];
        for c in 0..self.parts.len() {
            if !self.parts[c].model_exchange {
                continue;
            }
            let instance = &mut self.instances[c];
            let sizes = me::sizes(instance.fmu().description());
            let started = Stepper::start(instance, self.grid, &self.tolerances, sizes);
            self.collect(c, t0);
            let stepper = started.map_err(|f| stop(&self.parts[c].name, f, t0))?;
            self.steppers[c] = Some(stepper);
        }
        Ok(())
    }

    /// An input of port `p` of component `c` for the step from `t`: set now on a
    /// Co-Simulation component, held for the integration of a Model Exchange one (a
    /// discrete input that changes makes an input event at `t`).
    pub(crate) fn feed(
        &mut self,
        (c, p): (usize, usize),
        value: f64,
        slope: Option<f64>,
        t: f64,
    ) -> Result<(), Stop> {
        if !self.parts[c].model_exchange {
            return self.set_port(c, p, value, slope, t);
        }
        let (held, due) = &mut self.held[c];
        // The value set last: the previous step's at `t`, else initialization's.
        let last = held.iter_mut().find(|h| h.port == p);
        let before = last.as_ref().map_or(self.values[c][p], |h| h.at(t));
        if self.parts[c].discrete[p] {
            due.event |= before.to_bits() != value.to_bits();
        } else {
            // Round-off of the ramps' ends is no jump.
            due.restart |= (before - value).abs() > 1e-12 * (before.abs() + value.abs());
        }
        let now = Held {
            port: p,
            t,
            value,
            slope,
        };
        match last {
            Some(h) => *h = now,
            None => held.push(now),
        }
        Ok(())
    }

    /// Model Exchange component `c` integrated from `t` to `t + h` with its held inputs,
    /// after the input event at `t` if one is due; its outputs read at `t + h`. The FMU
    /// ending the run (`terminateSimulation`) ends the results at `t`.
    pub(crate) fn integrate(&mut self, c: usize, t: f64, h: f64) -> Result<(), Stop> {
        let part = &self.parts[c];
        let stepper = match self.steppers[c].as_mut() {
            Some(s) if self.grid[s.point()] == t => s,
            _ => {
                let message = format!("component '{}': not at t = {t} s", part.name);
                return Err(Stop::Fatal(CosimError::Config(message)));
            }
        };
        let (held, due) = &mut self.held[c];
        let mut inputs = Inputs {
            ports: &part.ports,
            discrete: &part.discrete,
            held,
        };
        let instance = &mut self.instances[c];
        let mut result = Ok(None);
        let due = std::mem::take(due);
        if due.event {
            // The event's restart covers a jump as well.
            result = stepper.input_event(instance, &mut inputs);
        } else if due.restart {
            result = stepper.restart().map(|()| None);
        }
        if let Ok(None) = result {
            result = stepper.advance(instance, &mut inputs);
        }
        self.collect(c, t + h);
        match result.map_err(|f| stop(&part.name, f, t))? {
            None => self.read_outputs(c, t + h),
            Some((at, reason)) => Err(Stop::Discarded(format!(
                "component '{}' ended the simulation at t = {at} s ({reason})",
                part.name
            ))),
        }
    }
}
