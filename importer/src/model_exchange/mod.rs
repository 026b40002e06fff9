//! A Model Exchange master: the FMI 2.0 event loop around CVODE, as fmpy's `simulateME`
//! runs it (fmpy 0.3.32, `solver='CVode'`, `record_events=True`).
//!
//! After the caller's `fmi2ExitInitializationMode`: the initial event iteration
//! (`fmi2NewDiscreteStates` until no new discrete states are needed), continuous-time
//! mode, then from each point to the next of the communication grid, the next time event
//! (`nextEventTime`) or the stop time, whichever comes first (within Python's
//! `math.isclose`): CVODE integrates the states, locating state events as roots of the
//! event indicators; at the point reached `fmi2CompletedIntegratorStep` (unless the FMU
//! says it is not needed) may ask for a step event. At a time, state or step event the
//! outputs are recorded before the event, the event iteration runs in event mode, and
//! CVODE restarts from the states after it. `terminateSimulation` ends the run there.
//!
//! The [`Master`] sets the continuous inputs (at every evaluation and before every
//! record) and the discrete ones in event mode: a grid point where they change, or where
//! a continuous one jumps, is an input event, as in fmpy. It
//! records the outputs: at every grid point (after any event there) and before and after
//! every event off the grid, which are the rows fmpy's result holds.

mod cvode;
mod stepper;

use crate::error::FmiError;
use crate::{FmiVersion, Instance};
use cvode::{Cvode, Setup, System};
pub use stepper::Stepper;

/// The solver's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// CVODE's relative tolerance (fmpy's default: 1e-5).
    pub relative: f64,
    /// One absolute tolerance for every state; `None`: the relative tolerance times each
    /// state's nominal (`fmi2GetNominalsOfContinuousStates`), as fmpy.
    pub absolute: Option<f64>,
    /// The largest step, s; `None`: a fiftieth of the run, as fmpy.
    pub max_step: Option<f64>,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            relative: 1e-5,
            absolute: None,
            max_step: None,
        }
    }
}

/// fmpy's bound on CVODE's internal steps towards one output point.
pub const MAX_STEPS: i64 = 500;

/// Which row a [`Master::record`] call is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Point {
    /// Grid point `k`, after any event there.
    Grid(usize),
    /// Just before an event, at its time.
    BeforeEvent,
    /// Just after an event off the grid.
    AfterEvent,
}

/// What the master does between solver calls.
pub trait Master {
    /// The master's own error.
    type Error;
    /// Sets the continuous inputs at time `t`, which lies in `[grid[k], grid[k + 1]]`
    /// (in continuous-time mode: only what may be set there).
    fn set_inputs(&mut self, instance: &mut Instance, t: f64, k: usize) -> Result<(), Self::Error>;
    /// Whether an input changes at grid point `k` (a discrete one, or a continuous one
    /// that jumps): then an input event there.
    fn input_event(&self, k: usize) -> bool;
    /// Sets the inputs to their values from grid point `k` on (in event mode).
    fn set_event_inputs(&mut self, instance: &mut Instance, k: usize) -> Result<(), Self::Error>;
    /// Records the outputs at time `t`.
    fn record(&mut self, instance: &mut Instance, t: f64, point: Point) -> Result<(), Self::Error>;
    /// Whether CVODE must stop at each grid point instead of stepping past it: the
    /// continuous inputs are lines whose slope changes there, and a solver step across a
    /// point would integrate its interval's line beyond it (an error the tolerances do not
    /// bound: docs/importer.md).
    fn stops_at_grid(&self) -> bool {
        false
    }
}

/// Why a Model Exchange run failed.
#[derive(Debug)]
pub enum Failure<E> {
    /// The master's error.
    Master(E),
    /// An FMI call failed at simulation time `time`.
    Fmi {
        /// The time, s.
        time: f64,
        /// The call and its status.
        error: FmiError,
    },
    /// The FMU contradicts its model description (FMI 3.0: its own numbers of continuous
    /// states or event indicators are not the description's).
    Description {
        /// The time, s.
        time: f64,
        /// What the FMU said and what the description declares.
        message: String,
    },
    /// CVODE failed (or the settings are invalid).
    Solver {
        /// The time, s.
        time: f64,
        /// SUNDIALS' message.
        message: String,
    },
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The grid points recorded (all, unless the FMU terminated the run).
    pub reached: usize,
    /// The time events, state events and step events handled.
    pub events: usize,
    /// CVODE's internal steps.
    pub solver_steps: i64,
    /// Where and why the FMU ended the run (`terminateSimulation`).
    pub terminated: Option<(f64, &'static str)>,
}

/// Python's `math.isclose(a, b)` (relative 1e-9), as fmpy's loop compares times.
fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Where [`Run::advance`] ended.
enum Advanced {
    /// The next grid point, at this time.
    Reached(f64),
    /// The FMU ended the run at this time, for this reason.
    Terminated(f64, &'static str),
}

/// The event iteration's result: `terminateSimulation`, the next time event, and whether
/// the continuous states' nominals changed.
struct Iterated {
    terminate: bool,
    next_event: Option<f64>,
    nominals_changed: bool,
}

/// Why the run ended when the event iteration set `terminateSimulation`, in the words of
/// the FMU's version.
fn terminated_in_event_iteration(instance: &Instance) -> &'static str {
    match instance.fmi_version() {
        FmiVersion::V2 => "fmi2NewDiscreteStates set terminateSimulation",
        FmiVersion::V3 => "fmi3UpdateDiscreteStates set terminateSimulation",
    }
}

/// `fmi2NewDiscreteStates` until no new discrete states are needed (or termination).
fn event_iteration<E>(instance: &mut Instance, time: f64) -> Result<Iterated, Failure<E>> {
    let mut nominals_changed = false;
    loop {
        let info = instance
            .new_discrete_states()
            .map_err(|error| Failure::Fmi { time, error })?;
        nominals_changed |= info.nominals_of_continuous_states_changed != 0;
        if info.new_discrete_states_needed == 0 || info.terminate_simulation != 0 {
            return Ok(Iterated {
                terminate: info.terminate_simulation != 0,
                next_event: (info.next_event_time_defined != 0).then_some(info.next_event_time),
                nominals_changed,
            });
        }
    }
}

/// The FMU as CVODE's [`System`]: each evaluation sets the time, the inputs and the
/// states, then reads the derivatives or event indicators. The first failure is kept.
struct Equations<'i, 'fmu, M: Master> {
    instance: &'i mut Instance<'fmu>,
    master: &'i mut M,
    /// The FMU has no states: CVODE integrates one dummy state (dx/dt = 0), as fmpy.
    stateless: bool,
    /// The grid interval the integration is in.
    k: usize,
    failure: Option<Failure<M::Error>>,
}

impl<M: Master> Equations<'_, '_, M> {
    /// Sets time, inputs and (unless stateless) states; `false` after a failure.
    fn set(&mut self, t: f64, x: &[f64]) -> bool {
        if let Err(error) = self.instance.set_time(t) {
            self.failure = Some(Failure::Fmi { time: t, error });
            return false;
        }
        if let Err(error) = self.master.set_inputs(self.instance, t, self.k) {
            self.failure = Some(Failure::Master(error));
            return false;
        }
        if !self.stateless {
            if let Err(error) = self.instance.set_continuous_states(x) {
                self.failure = Some(Failure::Fmi { time: t, error });
                return false;
            }
        }
        true
    }
}

impl<M: Master> System for Equations<'_, '_, M> {
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> bool {
        if !self.set(t, x) {
            return false;
        }
        if self.stateless {
            dx.fill(0.0);
            return true;
        }
        match self.instance.get_derivatives(dx) {
            Ok(_) => true,
            Err(error) => {
                self.failure = Some(Failure::Fmi { time: t, error });
                false
            }
        }
    }

    fn indicators(&mut self, t: f64, x: &[f64], z: &mut [f64]) -> bool {
        if !self.set(t, x) {
            return false;
        }
        match self.instance.get_event_indicators(z) {
            Ok(_) => true,
            Err(error) => {
                self.failure = Some(Failure::Fmi { time: t, error });
                false
            }
        }
    }
}

/// The checks of `tolerances`; the message names the setting and its value.
pub fn check_tolerances(tolerances: &Tolerances) -> Result<(), String> {
    let Tolerances {
        relative,
        absolute,
        max_step,
    } = *tolerances;
    if !(relative.is_finite() && relative > 0.0 && relative < 1.0) {
        return Err(format!(
            "relative tolerance {relative}: must be a number above 0 and below 1"
        ));
    }
    if let Some(a) = absolute.filter(|a| !(a.is_finite() && *a > 0.0)) {
        return Err(format!("absolute tolerance {a}: must be a positive number"));
    }
    if let Some(h) = max_step.filter(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(format!(
            "maximum step {h} s: must be a positive number of seconds"
        ));
    }
    Ok(())
}

/// The settings of the options `--relative-tolerance`, `--absolute-tolerance` and
/// `--max-step` (fmpy's defaults for those not given), each checked: the message names
/// the option and its value.
pub fn from_options(
    relative: Option<f64>,
    absolute: Option<f64>,
    max_step: Option<f64>,
) -> Result<Tolerances, String> {
    let defaults = Tolerances::default();
    let checks = [
        (
            "--relative-tolerance",
            relative.map(|r| Tolerances {
                relative: r,
                ..defaults
            }),
        ),
        (
            "--absolute-tolerance",
            absolute.map(|a| Tolerances {
                absolute: Some(a),
                ..defaults
            }),
        ),
        (
            "--max-step",
            max_step.map(|h| Tolerances {
                max_step: Some(h),
                ..defaults
            }),
        ),
    ];
    for (option, alone) in checks.iter().filter_map(|(o, t)| Some((o, (*t)?))) {
        check_tolerances(&alone).map_err(|m| format!("{option}: {m}"))?;
    }
    Ok(Tolerances {
        relative: relative.unwrap_or(defaults.relative),
        absolute,
        max_step,
    })
}

/// The solver and its settings in words, for a summary (`t0`, `stop`: the run's start and
/// stop times, s, which give the default largest step).
pub fn describe(tolerances: &Tolerances, t0: f64, stop: f64) -> String {
    let absolute = match tolerances.absolute {
        Some(a) => format!("{a:e} for every state"),
        None => "relative × each state's nominal".into(),
    };
    let max_step = match tolerances.max_step {
        Some(h) => format!("{h} s"),
        None => format!("{} s (a fiftieth of the run)", (stop - t0) / 50.0),
    };
    format!(
        "CVODE (SUNDIALS 7, BDF, dense Newton) as fmpy runs it, relative tolerance {:e}, \
         absolute {absolute}, max step {max_step}",
        tolerances.relative
    )
}

/// The model description's numbers of continuous states and of event indicators, as
/// [`simulate`] and [`Stepper::start`] take them (an FMI 3.0 array derivative counts its
/// elements).
pub fn sizes(description: &model_description::ModelDescription) -> (usize, usize) {
    let elements = |u: &model_description::Unknown| {
        description
            .variable_at(u.index)
            .map_or(1, |v| description.elements(v.value_reference))
    };
    (
        description
            .model_structure
            .derivatives
            .iter()
            .map(elements)
            .sum(),
        description.number_of_event_indicators.unwrap_or(0) as usize,
    )
}

/// Runs the initialized Model Exchange `instance` (in event mode, after
/// `fmi2ExitInitializationMode`) over `grid` (increasing, at least two points) with
/// `tolerances`; `sizes` are the model description's numbers of continuous states and
/// of event indicators.
pub fn simulate<M: Master>(
    instance: &mut Instance,
    grid: &[f64],
    tolerances: &Tolerances,
    sizes: (usize, usize),
    master: &mut M,
) -> Result<Outcome, Failure<M::Error>> {
    let mut run = begin(instance, grid, tolerances, sizes)?;
    run.stop_at_grid = master.stops_at_grid();
    run.loop_over(instance, master)
}

/// FMI 3.0: `Err` naming both numbers unless the instance's own numbers of continuous
/// states and event indicators are the description's `sizes`, which the loop uses (with
/// an event indicator left out of the description, BouncingBall would fall through its
/// floor; fmpy does not check).
fn check_sizes<E>(
    instance: &mut Instance,
    (states, indicators): (usize, usize),
    time: f64,
) -> Result<(), Failure<E>> {
    let numbers = instance
        .numbers_of_states_and_indicators()
        .map_err(|error| Failure::Fmi { time, error })?;
    let Some((own_states, own_indicators)) = numbers else {
        return Ok(());
    };
    let differ = [
        (
            "fmi3GetNumberOfContinuousStates",
            own_states,
            states,
            "<ContinuousStateDerivative>",
        ),
        (
            "fmi3GetNumberOfEventIndicators",
            own_indicators,
            indicators,
            "<EventIndicator>",
        ),
    ]
    .into_iter()
    .filter(|&(_, own, declared, _)| own != declared)
    .map(|(function, own, declared, element)| {
        format!(
            "{function} returned {own} but modelDescription.xml declares {declared} \
             ({element} elements)"
        )
    })
    .collect::<Vec<_>>();
    if differ.is_empty() {
        return Ok(());
    }
    let message = format!(
        "the FMU contradicts its model description: {}",
        differ.join("; ")
    );
    Err(Failure::Description { time, message })
}

/// The initial event iteration, continuous-time mode and CVODE set up over `grid`.
fn begin<'g, E>(
    instance: &mut Instance,
    grid: &'g [f64],
    tolerances: &Tolerances,
    sizes: (usize, usize),
) -> Result<Run<'g>, Failure<E>> {
    let t0 = grid.first().copied().unwrap_or(0.0);
    let solver_error = |time: f64| move |message: String| Failure::Solver { time, message };
    if grid.len() < 2 {
        return Err(solver_error(t0)(
            "the grid needs two points at least".into(),
        ));
    }
    check_tolerances(tolerances).map_err(solver_error(t0))?;
    check_sizes(instance, sizes, t0)?;
    let init = event_iteration(instance, t0)?;
    if init.terminate {
        let message = "the FMU asked to terminate in the initial event iteration".into();
        return Err(solver_error(t0)(message));
    }
    instance
        .enter_continuous_time_mode()
        .map_err(|error| Failure::Fmi { time: t0, error })?;
    let mut run = Run::start(instance, grid, tolerances, sizes)?;
    run.next_event = init.next_event;
    Ok(run)
}

/// The state of the event loop between CVODE calls.
struct Run<'g> {
    grid: &'g [f64],
    cvode: Cvode,
    /// The FMU's continuous states (or the one dummy state).
    x: Vec<f64>,
    stateless: bool,
    relative: f64,
    absolute: Option<f64>,
    step_events: bool,
    next_event: Option<f64>,
    /// The grid point whose discrete inputs the event being handled sets.
    input_event: Option<usize>,
    events: usize,
    /// CVODE stops at each grid point instead of stepping past it (a [`Stepper`]'s
    /// master knows the inputs of one macro step at a time).
    stop_at_grid: bool,
}

impl<'g> Run<'g> {
    /// CVODE set up at the initialized FMU's states, as fmpy sets it up.
    fn start<E>(
        instance: &mut Instance,
        grid: &'g [f64],
        tolerances: &Tolerances,
        (states, indicators): (usize, usize),
    ) -> Result<Run<'g>, Failure<E>> {
        let (t0, stop) = (grid[0], grid[grid.len() - 1]);
        let fmi = |error| Failure::Fmi { time: t0, error };
        let stateless = states == 0;
        let mut x = vec![1.0; states.max(1)];
        if !stateless {
            instance.get_continuous_states(&mut x).map_err(fmi)?;
        }
        let absolute = absolute_tolerances(instance, tolerances, states).map_err(fmi)?;
        let setup = Setup {
            x0: &x,
            absolute: &absolute,
            roots: indicators,
            t0,
            relative: tolerances.relative,
            max_step: tolerances.max_step.unwrap_or((stop - t0) / 50.0),
            max_steps: MAX_STEPS,
        };
        let cvode = Cvode::new(&setup).map_err(|message| Failure::Solver { time: t0, message })?;
        let step_events = !instance
            .fmu()
            .description()
            .model_exchange
            .as_ref()
            .and_then(|me| me.completed_integrator_step_not_needed)
            .unwrap_or(false);
        Ok(Run {
            grid,
            cvode,
            x,
            stateless,
            relative: tolerances.relative,
            absolute: tolerances.absolute,
            step_events,
            next_event: None,
            input_event: None,
            events: 0,
            stop_at_grid: false,
        })
    }
}

/// The absolute tolerance of each state: the one given, or relative × nominal (one for
/// the dummy state of an FMU without states).
fn absolute_tolerances(
    instance: &mut Instance,
    tolerances: &Tolerances,
    states: usize,
) -> Result<Vec<f64>, FmiError> {
    if let Some(a) = tolerances.absolute {
        return Ok(vec![a; states.max(1)]);
    }
    let mut nominals = vec![1.0; states.max(1)];
    if states > 0 {
        instance.get_nominals_of_continuous_states(&mut nominals)?;
    }
    Ok(nominals.iter().map(|n| n * tolerances.relative).collect())
}

impl Run<'_> {
    /// fmpy's `while True` loop, from the start time to the stop time: the grid points
    /// recorded, each interval advanced with its events.
    fn loop_over<M: Master>(
        &mut self,
        instance: &mut Instance,
        master: &mut M,
    ) -> Result<Outcome, Failure<M::Error>> {
        let grid = self.grid;
        let mut time = grid[0];
        for k in 0..grid.len() {
            master
                .set_inputs(instance, time, k.min(grid.len() - 2))
                .map_err(Failure::Master)?;
            master
                .record(instance, time, Point::Grid(k))
                .map_err(Failure::Master)?;
            if k + 1 >= grid.len() {
                break;
            }
            match self.advance(instance, master, time, k)? {
                Advanced::Reached(t) => time = t,
                Advanced::Terminated(at, reason) => {
                    return Ok(self.outcome(k + 1, Some((at, reason))))
                }
            }
        }
        Ok(self.outcome(grid.len(), None))
    }

    /// From `time` in interval `k` to grid point `k + 1`: CVODE's steps to it, to each
    /// time event and root on the way, the step events, and each event handled (the
    /// outputs recorded just before it, and just after it when it is off the grid).
    fn advance<M: Master>(
        &mut self,
        instance: &mut Instance,
        master: &mut M,
        mut time: f64,
        k: usize,
    ) -> Result<Advanced, Failure<M::Error>> {
        loop {
            let (reached, event) = self.step(instance, master, time, k)?;
            time = reached;
            let (step_event, terminate) = self.completed_step(instance, time)?;
            if terminate {
                let reason = match instance.fmi_version() {
                    FmiVersion::V2 => "fmi2CompletedIntegratorStep set terminateSimulation",
                    FmiVersion::V3 => "fmi3CompletedIntegratorStep set terminateSimulation",
                };
                return Ok(Advanced::Terminated(time, reason));
            }
            if event || step_event {
                master
                    .record(instance, time, Point::BeforeEvent)
                    .map_err(Failure::Master)?;
                if self.handle_event(instance, master, time)? {
                    let reason = terminated_in_event_iteration(instance);
                    return Ok(Advanced::Terminated(time, reason));
                }
            }
            if isclose(time, self.grid[k + 1]) {
                return Ok(Advanced::Reached(time));
            }
            master
                .set_inputs(instance, time, k)
                .map_err(Failure::Master)?;
            master
                .record(instance, time, Point::AfterEvent)
                .map_err(Failure::Master)?;
        }
    }

    /// Integrates from `time` to the next grid point `k + 1`, time event or root; sets
    /// the FMU to the point reached. Returns its time and whether a time or state event
    /// is there.
    fn step<M: Master>(
        &mut self,
        instance: &mut Instance,
        master: &mut M,
        time: f64,
        k: usize,
    ) -> Result<(f64, bool), Failure<M::Error>> {
        let stop = self.grid[self.grid.len() - 1];
        let mut next = self.grid[k + 1];
        if let Some(event) = self.next_event.filter(|&e| next > e && !isclose(next, e)) {
            next = event;
        }
        if next > stop && !isclose(next, stop) {
            next = stop;
        }
        let time_event = self.next_event.is_some_and(|e| isclose(next, e));
        let mut equations = Equations {
            instance: &mut *instance,
            master: &mut *master,
            stateless: self.stateless,
            k,
            failure: None,
        };
        if self.stop_at_grid {
            self.cvode
                .stop_at(next)
                .map_err(|message| Failure::Solver { time, message })?;
        }
        let reached = self.cvode.advance(&mut equations, next);
        if let Some(failure) = equations.failure.take() {
            return Err(failure);
        }
        let reached = reached.map_err(|message| Failure::Solver { time, message })?;
        let t = reached.time;
        let fmi = |error| Failure::Fmi { time: t, error };
        if !self.stateless {
            self.x.copy_from_slice(self.cvode.state());
            instance.set_continuous_states(&self.x).map_err(fmi)?;
        }
        instance.set_time(t).map_err(fmi)?;
        master.set_inputs(instance, t, k).map_err(Failure::Master)?;
        let input_event = isclose(t, self.grid[k + 1]) && master.input_event(k + 1);
        self.input_event = input_event.then_some(k + 1);
        Ok((t, time_event || reached.root || input_event))
    }

    /// `fmi2CompletedIntegratorStep` unless the FMU does not need it: (step event,
    /// terminate).
    fn completed_step<E>(
        &self,
        instance: &mut Instance,
        time: f64,
    ) -> Result<(bool, bool), Failure<E>> {
        if !self.step_events {
            return Ok((false, false));
        }
        instance
            .completed_integrator_step()
            .map_err(|error| Failure::Fmi { time, error })
    }

    /// The event at `time`: event mode, the event iteration, continuous-time mode and
    /// CVODE restarted at the states after it. `true` when the FMU terminated the run.
    fn handle_event<M: Master>(
        &mut self,
        instance: &mut Instance,
        master: &mut M,
        time: f64,
    ) -> Result<bool, Failure<M::Error>> {
        let fmi = |error| Failure::Fmi { time, error };
        self.events += 1;
        instance.enter_event_mode().map_err(fmi)?;
        if let Some(k) = self.input_event.take() {
            master
                .set_event_inputs(instance, k)
                .map_err(Failure::Master)?;
        }
        let iterated = event_iteration(instance, time)?;
        if iterated.terminate {
            return Ok(true);
        }
        instance.enter_continuous_time_mode().map_err(fmi)?;
        self.next_event = iterated.next_event;
        if !self.stateless {
            instance.get_continuous_states(&mut self.x).map_err(fmi)?;
        }
        let absolute = if iterated.nominals_changed && self.absolute.is_none() {
            let tolerances = Tolerances {
                relative: self.relative,
                absolute: None,
                max_step: None,
            };
            let states = if self.stateless { 0 } else { self.x.len() };
            Some(absolute_tolerances(instance, &tolerances, states).map_err(fmi)?)
        } else {
            None
        };
        self.cvode
            .restart(time, &self.x, absolute.as_deref())
            .map_err(|message| Failure::Solver { time, message })?;
        Ok(false)
    }

    fn outcome(&self, reached: usize, terminated: Option<(f64, &'static str)>) -> Outcome {
        Outcome {
            reached,
            events: self.events,
            solver_steps: self.cvode.steps(),
            terminated,
        }
    }
}
