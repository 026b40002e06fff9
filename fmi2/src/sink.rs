//! The master's `fmi2CallbackLogger` as the core logger's [`Sink`].

use crate::logger::{c_string, Logger, Sink};
use crate::types::{Fmi2CallbackLogger, Fmi2ComponentEnvironment};
use fmu_core::Status;
use std::ffi::{c_int, CStr, CString};

/// The callback, the environment the master gave with it, and the instance's name.
struct Master {
    /// (never `None`: without a callback the logger has no sink)
    callback: Fmi2CallbackLogger,
    environment: Fmi2ComponentEnvironment,
    instance_name: CString,
}

// The environment pointer is the master's; we only hand it back to it.
unsafe impl Send for Master {}

impl Sink for Master {
    /// Sends with a `"%s"` format, so that a `%` in the message is printed,
    /// never interpreted.
    fn send(&self, status: Status, category: &CStr, message: &CStr) {
        let Some(callback) = self.callback else {
            return;
        };
        // SAFETY: every pointer is a valid NUL-terminated string that lives
        // for the duration of the call; the format consumes exactly one %s.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// The logger of an instance named `instance_name`, sending to the master's
/// `callback` (none: nothing is logged).
pub fn master_logger(
    callback: Fmi2CallbackLogger,
    environment: Fmi2ComponentEnvironment,
    instance_name: &str,
    logging_on: bool,
) -> Logger {
    let sink = callback.is_some().then(|| {
        Box::new(Master {
            callback,
            environment,
            instance_name: c_string(instance_name),
        }) as Box<dyn Sink>
    });
    Logger::new(sink, logging_on)
}
