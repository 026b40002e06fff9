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
