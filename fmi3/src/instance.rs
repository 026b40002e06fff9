//! One FMI 3.0 instance: its state in the state machine, its logger, its
//! model, and the one place where a call's pointer and state are checked and
//! its status escalated ([`call`]).

use crate::sink::fmi3_status;
use crate::state::{Function, Interface, State};
use crate::types::{Fmi3Instance, Fmi3Status};
use fmu_core::fmu_state::Snapshots;
use fmu_core::input_tracks::InputTracks;
use fmu_core::logger::{Category, Logger};
use fmu_core::registry::Registry;
use fmu_core::{Context, Failure, Model, Status};
use std::path::PathBuf;

/// The live FMI 3.0 instances of this library (apart from FMI 2.0's, so that
/// a library exporting both never takes one version's pointer for the other's).
pub static INSTANCES: Registry = Registry::new();

/// An instance as the C API sees it: the master's logger, and the rest.
pub struct Instance<M: Model> {
    pub logger: Logger,
    pub core: Core<M>,
}

/// Everything of an instance but its logger.
pub struct Core<M: Model> {
    pub interface: Interface,
    pub state: State,
    pub model: M,
    /// Co-Simulation: the current communication point; Model Exchange: the
    /// time of `fmi3SetTime` (s).
    pub time: f64,
    pub stop_time: Option<f64>,
    pub resources: Option<PathBuf>,
    /// Model Exchange, when the model asks for it: the continuous inputs
    /// between the instants the master sets them.
    pub inputs: Option<InputTracks>,
    /// The instantiation token, which a serialized FMU state must carry.
    pub token: String,
    /// FMU states handed out by `fmi3GetFMUState`/`fmi3DeserializeFMUState`
    /// and not yet freed: only these are accepted back; freed with the instance.
    pub snapshots: Snapshots<M, State>,
}

/// A saved FMU state (`fmi3FMUState`). FMI 3.0 keeps no last successful time
/// apart from `time` (a discarded step leaves `time` at its start).
pub type Snapshot<M> = fmu_core::fmu_state::Snapshot<M, State>;

impl<M: Model> Instance<M> {
    pub fn new(
        logger: Logger,
        interface: Interface,
        token: &str,
        resources: Option<PathBuf>,
        model: M,
    ) -> Self {
        Self {
            logger,
            core: Core {
                interface,
                state: State::Instantiated,
                model,
                time: 0.0,
                stop_time: None,
                resources,
                inputs: Self::input_tracks(interface),
                token: token.to_owned(),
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
    /// A copy of the model and of where the instance is.
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            time: self.time,
            last_successful_time: self.time,
            state: self.state,
            inputs: self.inputs.clone(),
        }
    }

    /// Brings the model's continuous inputs to the present time (Model Exchange).
    #[inline]
    pub fn inputs_to_now(&mut self, cx: &mut Context) -> Result<(), Failure> {
        fmu_core::input_tracks::inputs_to_now(&mut self.model, self.inputs.as_mut(), self.time, cx)
    }
}

/// Runs `body` for the instance behind `c` as API function `function`.
///
/// # Safety
/// As [`call_named`].
#[inline(always)]
pub unsafe fn call<M: Model>(
    c: Fmi3Instance,
    function: Function,
    body: impl FnOnce(&mut Core<M>, &mut Context) -> Result<(), Failure>,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { call_named(c, function, function.name(), body) }
}

/// Runs `body` for the instance behind `c` as the C function `name`, whose
/// mask is `function`'s: checks the pointer against [`INSTANCES`] (NULL,
/// freed or foreign: fmi3Error, never dereferenced) and the state machine,
/// catches panics, logs the outcome and applies it to the state machine.
/// Every API function that takes an instance goes through here.
///
/// # Safety
/// No other call on the same instance may run at the same time.
pub unsafe fn call_named<M: Model>(
    c: Fmi3Instance,
    function: Function,
    name: &'static str,
    body: impl FnOnce(&mut Core<M>, &mut Context) -> Result<(), Failure>,
) -> Fmi3Status {
    if !INSTANCES.contains(c as usize) {
        // Not logged: a freed instance's logger may be gone with it.
        return Fmi3Status::Error;
    }
    // SAFETY: the registry holds the addresses of this library's live boxed
    // `Instance<M>`, and the caller makes no other call on it meanwhile.
    let instance = unsafe { &mut *(c as *mut Instance<M>) };
    if function
        .interface()
        .is_some_and(|i| i != instance.core.interface)
        || !function.allowed().contains(instance.core.state)
    {
        return illegal_call(instance, function, name);
    }
    let run = fmu_core::context::run_call(&mut instance.logger, &mut instance.core, name, body);
    match run {
        Ok(status) => fmi3_status(status),
        Err((status, message)) => fail(instance, status, &message),
    }
}

/// Refuses a call the state machine does not allow, logged as such.
#[cold]
#[inline(never)]
fn illegal_call<M: Model>(
    instance: &mut Instance<M>,
    function: Function,
    name: &str,
) -> Fmi3Status {
    let core = &instance.core;
    let message = match function.interface() {
        Some(i) if i != core.interface => format!(
            "{name}: illegal call sequence: it is a function of {}, and this instance was instantiated for {}",
            i.name(),
            core.interface.name()
        ),
        _ => format!(
            "{name}: illegal call sequence: not allowed in state {}",
            core.state.name()
        ),
    };
    fail(instance, Status::Error, &message)
}

/// Logs why a call failed and moves the state machine accordingly: Error and
/// Fatal put the instance in the Error or Fatal state.
fn fail<M: Model>(instance: &mut Instance<M>, status: Status, message: &str) -> Fmi3Status {
    instance.logger.log(Category::for_status(status), message);
    match status {
        Status::Error if instance.core.state != State::Fatal => instance.core.state = State::Error,
        Status::Fatal => instance.core.state = State::Fatal,
        _ => {}
    }
    fmi3_status(status)
}
