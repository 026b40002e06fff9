//! What a model's code gets from the FMI layer during a call ([`Context`]): the
//! logger and the function being run. Its own module, so that the instance
//! (which makes one per call) and the model trait (which takes one) both import
//! it and neither the other.

use crate::logger::{Category, Logger};
use crate::state::Function;
use crate::types::Fmi2Status;
use std::fmt::Display;

/// What a call has to say while it runs: information and warnings go to the
/// logger, and a warning raises the call's status.
pub struct Context<'a> {
    pub(crate) logger: &'a mut Logger,
    pub(crate) function: Function,
    /// The call's status so far: a warning raises it.
    pub(crate) status: Fmi2Status,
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
