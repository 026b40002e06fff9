//! One FMU instance: its state in the FMI state machine, its logger, its model,
//! and the one place where a call's status is escalated and its consequence
//! for the state machine applied ([`call`]).

use super::context::Context;
use super::input_tracks::InputTracks;
use super::logger::{Category, Logger};
use super::model::{Failure, Model};
use super::registry::Registry;
use super::state::{Function, Interface, State};
use super::types::{Fmi2Component, Fmi2Status};
use fmu_core::fmu_state::Snapshots;
use fmu_core::Status;
use std::path::PathBuf;

/// The live FMI 2.0 instances of this library: every call's `fmi2Component`
/// is looked up here before it is dereferenced.
pub static INSTANCES: Registry = Registry::new();

/// A saved FMU state (`fmi2FMUstate`).
pub type Snapshot<M> = fmu_core::fmu_state::Snapshot<M, State>;

/// An instance as the C API sees it: the master's logger, and the rest.
pub struct Instance<M: Model> {
    pub logger: Logger,
    pub core: Core<M>,
}

/// Everything of an instance but its logger.
pub struct Core<M: Model> {
    /// Model Exchange or Co-Simulation, as instantiated.
    pub interface: Interface,
    pub state: State,
    pub model: M,
    /// Co-Simulation: the current communication point; Model Exchange: the
    /// time of `fmi2SetTime` (s).
    pub time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    pub resources: Option<PathBuf>,
    /// Model Exchange, when the model asks for it: the continuous inputs
    /// between the instants the master sets them.
    pub inputs: Option<InputTracks>,
    /// FMU states handed out by `fmi2GetFMUstate`/`fmi2DeSerializeFMUstate`
    /// and not yet freed: only these are accepted back, and all are freed
    /// with the instance.
    pub snapshots: Snapshots<M, State>,
}

impl<M: Model> Instance<M> {
    /// A new instance of `model`, just instantiated from `resources`.
    pub fn new(logger: Logger, interface: Interface, resources: Option<PathBuf>, model: M) -> Self {
        Self {
            logger,
            core: Core {
                interface,
                state: State::Instantiated,
                model,
                time: 0.0,
                stop_time: None,
                last_successful_time: 0.0,
                resources,
                inputs: Self::input_tracks(interface),
                snapshots: Snapshots::default(),
            },
        }
    }

    /// The input tracks of a Model Exchange instance whose model wants them.
    pub fn input_tracks(interface: Interface) -> Option<InputTracks> {
        fmu_core::input_tracks::for_model::<M>(interface == Interface::ModelExchange)
    }
}

impl<M: Model> Core<M> {
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            time: self.time,
            last_successful_time: self.last_successful_time,
            state: self.state,
            inputs: self.inputs.clone(),
        }
    }

    /// Brings the model's continuous inputs to the present time, where the
    /// model asked for it and they move (Model Exchange).
    #[inline]
    pub fn inputs_to_now(&mut self, cx: &mut Context) -> Result<(), Failure> {
        fmu_core::input_tracks::inputs_to_now(&mut self.model, self.inputs.as_mut(), self.time, cx)
    }
}

/// Runs `body` for the instance behind `c` as API function `function`:
/// checks the pointer and the state machine, catches panics, logs the outcome
/// and applies it to the state machine. Every API function goes through here.
///
/// A pointer that is not a live instance of this library (NULL, freed, never
/// one) gives `fmi2Error` without being dereferenced ([`INSTANCES`]).
///
/// # Safety
/// No other call on the same instance may run at the same time (FMI 2.0 allows
/// concurrent calls on different instances only).
pub unsafe fn call<M: Model>(
    c: Fmi2Component,
    function: Function,
    body: impl FnOnce(&mut Core<M>, &mut Context) -> Result<(), Failure>,
) -> Fmi2Status {
    if !INSTANCES.contains(c as usize) {
        // Not logged: the logger of a freed instance is the master's, which
        // may have released it with the instance (see `fmu_core::registry`).
        return Fmi2Status::Error;
    }
    // SAFETY: the registry holds the addresses of the live instances of this
    // library (boxed `Instance<M>`, the one model it is built for), and the
    // caller makes no other call on it meanwhile.
    let instance = unsafe { &mut *(c as *mut Instance<M>) };
    if function
        .interface()
        .is_some_and(|i| i != instance.core.interface)
        || !function.allowed().contains(instance.core.state)
    {
        return illegal_call(instance, function);
    }
    let run = fmu_core::context::run_call(
        &mut instance.logger,
        &mut instance.core,
        function.name(),
        body,
    );
    match run {
        Ok(status) => fmi2_status(status),
        Err((status, message)) => fail(instance, status, &message),
    }
}

/// Refuses a call the state machine does not allow, logged as such.
#[cold]
#[inline(never)]
fn illegal_call<M: Model>(instance: &mut Instance<M>, function: Function) -> Fmi2Status {
    let core = &instance.core;
    let message = match function.interface() {
        Some(i) if i != core.interface => format!(
            "{}: illegal call sequence: it is a function of {}, and this instance was instantiated for {}",
            function.name(),
            i.name(),
            core.interface.name()
        ),
        _ => format!(
            "{}: illegal call sequence: not allowed in state {}",
            function.name(),
            core.state.name()
        ),
    };
    fail(instance, Status::Error, &message)
}

/// The `fmi2Status` of a call's outcome (the same codes).
#[inline(always)]
pub fn fmi2_status(status: Status) -> Fmi2Status {
    match status {
        Status::Ok => Fmi2Status::Ok,
        Status::Warning => Fmi2Status::Warning,
        Status::Discard => Fmi2Status::Discard,
        Status::Error => Fmi2Status::Error,
        Status::Fatal => Fmi2Status::Fatal,
    }
}

/// Logs why a call failed and moves the state machine accordingly: Error and
/// Fatal put the instance in the Error or Fatal state (FMI 2.0 §2.1.3).
fn fail<M: Model>(instance: &mut Instance<M>, status: Status, message: &str) -> Fmi2Status {
    instance.logger.log(Category::for_status(status), message);
    match status {
        Status::Error if instance.core.state != State::Fatal => instance.core.state = State::Error,
        Status::Fatal => instance.core.state = State::Fatal,
        _ => {}
    }
    fmi2_status(status)
}
