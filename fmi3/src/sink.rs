//! The master's `fmi3LogMessageCallback` as the core logger's [`Sink`].

use crate::types::{Fmi3InstanceEnvironment, Fmi3LogMessageCallback, Fmi3Status, Fmi3String};
use fmu_core::logger::{Logger, Sink};
use fmu_core::Status;
use std::ffi::CStr;

/// The callback and the environment the master gave with it (FMI 3.0 passes
/// no instance name: the environment identifies the instance to the master).
struct Master {
    callback: unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String),
    environment: Fmi3InstanceEnvironment,
}

// The environment pointer is the master's; we only hand it back to it.
unsafe impl Send for Master {}

impl Sink for Master {
    /// The message is passed as it is: 3.0's callback takes no format string.
    fn send(&self, status: Status, category: &CStr, message: &CStr) {
        // SAFETY: both strings are NUL-terminated and live for the call.
        unsafe {
            (self.callback)(
                self.environment,
                fmi3_status(status),
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// The `fmi3Status` of a call's outcome (the same codes).
#[inline(always)]
pub fn fmi3_status(status: Status) -> Fmi3Status {
    match status {
        Status::Ok => Fmi3Status::Ok,
        Status::Warning => Fmi3Status::Warning,
        Status::Discard => Fmi3Status::Discard,
        Status::Error => Fmi3Status::Error,
        Status::Fatal => Fmi3Status::Fatal,
    }
}

/// The logger of an instance, sending to the master's `callback` (none:
/// nothing is logged).
pub fn master_logger(
    callback: Fmi3LogMessageCallback,
    environment: Fmi3InstanceEnvironment,
    logging_on: bool,
) -> Logger {
    let sink = callback.map(|callback| {
        Box::new(Master {
            callback,
            environment,
        }) as Box<dyn Sink>
    });
    Logger::new(sink, logging_on)
}
