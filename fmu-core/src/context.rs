//! What a model's code gets from the FMI layer during a call ([`Context`]): the
//! logger and the function being run. Its own module, so that the instance
//! (which makes one per call) and the model trait (which takes one) both import
//! it and neither the other.

use crate::logger::{Category, Logger};
use crate::Status;
use std::fmt::Display;

/// What a call has to say while it runs: information and warnings go to the
/// logger, and a warning raises the call's status.
pub struct Context<'a> {
    logger: &'a mut Logger,
    /// The name of the API function being run (`fmi2DoStep`), which starts
    /// every message.
    function: &'static str,
    /// The call's status so far: a warning raises it.
    status: Status,
}

impl<'a> Context<'a> {
    /// The context of a call of `function` (its C name), logging to `logger`.
    pub fn new(logger: &'a mut Logger, function: &'static str) -> Self {
        Self {
            logger,
            function,
            status: Status::Ok,
        }
    }
}

impl Context<'_> {
    /// The logger itself, for `fmi2SetDebugLogging`.
    pub fn logger(&mut self) -> &mut Logger {
        self.logger
    }

    /// The C name of the API function being run.
    pub fn function(&self) -> &'static str {
        self.function
    }

    /// The call's status so far (Ok, or Warning after a warning).
    pub fn status(&self) -> Status {
        self.status
    }

    /// Whether model information would be logged (to skip formatting it).
    pub fn wants_info(&self) -> bool {
        self.logger.wants(Category::Model)
    }

    /// Logs information under `logModel`.
    pub fn info(&mut self, message: impl Display) {
        if self.logger.wants(Category::Model) {
            self.logger
                .log(Category::Model, &format!("{}: {message}", self.function));
        }
    }

    /// Logs a warning; the call returns at least Warning.
    pub fn warning(&mut self, message: impl Display) {
        self.status = self.status.max(Status::Warning);
        if self.logger.wants(Category::Warning) {
            self.logger
                .log(Category::Warning, &format!("{}: {message}", self.function));
        }
    }
}

/// Runs the body of a layer's call of `name` on its instance's `core`, with a
/// [`Context`] logging to `logger`, panics caught: the call's status, or the
/// status and message of its failure (a panic: Fatal), for the layer to log
/// and apply to its state machine.
#[inline(always)]
pub fn run_call<C>(
    logger: &mut Logger,
    core: &mut C,
    name: &'static str,
    body: impl FnOnce(&mut C, &mut Context) -> Result<(), crate::Failure>,
) -> Result<Status, (Status, String)> {
    use std::panic::{catch_unwind, AssertUnwindSafe};
    let mut cx = Context::new(logger, name);
    // Only a unit crosses `catch_unwind` (a failure is kept aside): a Result
    // returned through it makes the success path build it in memory and
    // switch on it (≈ 15 instructions a call, callgrind).
    let mut failure = None;
    let caught = catch_unwind(AssertUnwindSafe(|| {
        if let Err(f) = body(core, &mut cx) {
            failure = Some(f);
        }
    }));
    match (caught, failure) {
        (Ok(()), None) => Ok(cx.status()),
        (Ok(()), Some(f)) => Err(failed(name, f)),
        (Err(_), _) => Err(panicked(name)),
    }
}

/// The status and message of a call of `name` that failed with `failure`.
#[cold]
#[inline(never)]
fn failed(name: &'static str, failure: crate::Failure) -> (Status, String) {
    match failure {
        crate::Failure::Discard(message) => (Status::Discard, format!("{name}: {message}")),
        crate::Failure::Error(message) => (Status::Error, format!("{name}: {message}")),
    }
}

/// The status and message of a call of `name` that panicked.
#[cold]
#[inline(never)]
fn panicked(name: &'static str) -> (Status, String) {
    (
        Status::Fatal,
        format!("{name}: internal error (a bug in the FMU); the instance is unusable"),
    )
}
