//! One FMU instance: its state in the FMI state machine, its logger, its model,
//! and the one place where a call's status is escalated and its consequence
//! for the state machine applied ([`call`]).

use super::logger::{Category, Logger};
use super::model::{Failure, Model};
use super::state::{Function, State};
use super::types::{Fmi2Component, Fmi2Status};
use std::fmt::Display;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// Marks a live instance, so that a stale or foreign pointer is recognised
/// (as far as reading it is possible) instead of being used.
const MAGIC: u64 = 0x4143_4849_4c4c_4553; // "ACHILLES"

/// A saved FMU state (`fmi2FMUstate`).
#[derive(Clone)]
pub struct Snapshot<M> {
    pub model: M,
    pub time: f64,
    pub last_successful_time: f64,
    pub state: State,
}

/// An instance as the C API sees it: a marker, the master's logger, and the rest.
pub struct Instance<M: Model> {
    magic: u64,
    pub logger: Logger,
    pub core: Core<M>,
}

/// Everything of an instance but its logger.
pub struct Core<M: Model> {
    pub state: State,
    pub model: M,
    /// Current communication point, s.
    pub time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    pub resources: Option<PathBuf>,
    /// FMU states handed out by `fmi2GetFMUstate`/`fmi2DeSerializeFMUstate`
    /// and not yet freed: only these are accepted back, and all are freed
    /// with the instance.
    pub snapshots: Vec<*mut Snapshot<M>>,
}

// The raw snapshot pointers are owned by the instance and never shared.
unsafe impl<M: Model> Send for Core<M> {}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, resources: Option<PathBuf>) -> Self {
        let model = M::instantiate(resources.as_deref());
        Self {
            magic: MAGIC,
            logger,
            core: Core {
                state: State::Instantiated,
                model,
                time: 0.0,
                stop_time: None,
                last_successful_time: 0.0,
                resources,
                snapshots: Vec::new(),
            },
        }
    }

    /// Marks the instance as dead before it is freed.
    pub fn invalidate(&mut self) {
        self.magic = 0;
    }
}

impl<M: Model> Core<M> {
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            time: self.time,
            last_successful_time: self.last_successful_time,
            state: self.state,
        }
    }

    /// Whether `ptr` is a snapshot this instance handed out and still owns.
    pub fn owns_snapshot(&self, ptr: *mut Snapshot<M>) -> bool {
        !ptr.is_null() && self.snapshots.contains(&ptr)
    }

    /// Frees every snapshot still owned (at `fmi2FreeInstance`).
    pub fn free_snapshots(&mut self) {
        for ptr in self.snapshots.drain(..) {
            // SAFETY: every pointer in the list came from Box::into_raw and
            // was removed from the list when freed individually.
            drop(unsafe { Box::from_raw(ptr) });
        }
    }
}

/// What a call has to say while it runs: information and warnings go to the
/// logger, and a warning raises the call's status.
pub struct Context<'a> {
    logger: &'a mut Logger,
    function: Function,
    status: Fmi2Status,
}

impl Context<'_> {
    /// The logger itself, for `fmi2SetDebugLogging`.
    pub fn logger(&mut self) -> &mut Logger {
        self.logger
    }

    /// The API function being run.
    pub fn function(&self) -> Function {
        self.function
    }

    /// Whether model information would be logged (to skip formatting it).
    pub fn wants_info(&self) -> bool {
        self.logger.wants(Category::Model)
    }

    /// Logs information under `logModel`.
    pub fn info(&mut self, message: impl Display) {
        if self.logger.wants(Category::Model) {
            self.logger.log(
                Category::Model,
                &format!("{}: {message}", self.function.name()),
            );
        }
    }

    /// Logs a warning; the call returns at least fmi2Warning.
    pub fn warning(&mut self, message: impl Display) {
        self.status = self.status.max(Fmi2Status::Warning);
        if self.logger.wants(Category::Warning) {
            self.logger.log(
                Category::Warning,
                &format!("{}: {message}", self.function.name()),
            );
        }
    }
}

/// Runs `body` for the instance behind `c` as API function `function`:
/// checks the pointer and the state machine, catches panics, logs the outcome
/// and applies it to the state machine. Every API function goes through here.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `fmi2Instantiate` of this library.
pub unsafe fn call<M: Model>(
    c: Fmi2Component,
    function: Function,
    body: impl FnOnce(&mut Core<M>, &mut Context) -> Result<(), Failure>,
) -> Fmi2Status {
    let ptr = c as *mut Instance<M>;
    if ptr.is_null() || !ptr.is_aligned() {
        return Fmi2Status::Error;
    }
    // SAFETY: per the contract above the pointer is one of ours; the magic
    // number catches freed or foreign ones as far as possible.
    let instance = unsafe { &mut *ptr };
    if instance.magic != MAGIC {
        return Fmi2Status::Error;
    }
    if !function.allowed().contains(instance.core.state) {
        let message = format!(
            "{}: illegal call sequence: not allowed in state {}",
            function.name(),
            instance.core.state.name()
        );
        return fail(instance, Fmi2Status::Error, &message);
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let mut cx = Context {
            logger: &mut instance.logger,
            function,
            status: Fmi2Status::Ok,
        };
        let result = body(&mut instance.core, &mut cx);
        (result, cx.status)
    }));
    if let Ok((Ok(()), status)) = outcome {
        return status;
    }
    let name = function.name();
    match outcome {
        Ok((Ok(()), status)) => status,
        Ok((Err(Failure::Discard(message)), _)) => {
            fail(instance, Fmi2Status::Discard, &format!("{name}: {message}"))
        }
        Ok((Err(Failure::Error(message)), _)) => {
            fail(instance, Fmi2Status::Error, &format!("{name}: {message}"))
        }
        Err(_) => fail(
            instance,
            Fmi2Status::Fatal,
            &format!("{name}: internal error (a bug in the FMU); the instance is unusable"),
        ),
    }
}

/// Logs why a call failed and moves the state machine accordingly: Error and
/// Fatal put the instance in the Error or Fatal state (FMI 2.0 §2.1.3).
fn fail<M: Model>(instance: &mut Instance<M>, status: Fmi2Status, message: &str) -> Fmi2Status {
    instance.logger.log(Category::for_status(status), message);
    match status {
        Fmi2Status::Error if instance.core.state != State::Fatal => {
            instance.core.state = State::Error
        }
        Fmi2Status::Fatal => instance.core.state = State::Fatal,
        _ => {}
    }
    status
}
