//! Messages to the master through its `fmi2CallbackLogger`, filtered by the
//! log categories the master switched on with `fmi2SetDebugLogging`.

use super::types::{Fmi2CallbackLogger, Fmi2ComponentEnvironment, Fmi2Status};
use std::ffi::{c_int, CString};

/// What a message is about; each maps to one declared log category.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Calls,
    Model,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Category {
    pub const ALL: [Category; 6] = [
        Category::Calls,
        Category::Model,
        Category::Warning,
        Category::Discard,
        Category::Error,
        Category::Fatal,
    ];

    /// The category's name in modelDescription.xml.
    pub fn name(self) -> &'static str {
        match self {
            Category::Calls => "logCalls",
            Category::Model => "logModel",
            Category::Warning => "logStatusWarning",
            Category::Discard => "logStatusDiscard",
            Category::Error => "logStatusError",
            Category::Fatal => "logStatusFatal",
        }
    }

    /// What the category holds, for `<LogCategories>` in modelDescription.xml.
    pub fn description(self) -> &'static str {
        match self {
            Category::Calls => "Every FMI function call",
            Category::Model => "Model information: parameters in use, presets, solver",
            Category::Warning => "Messages of calls that return fmi2Warning",
            Category::Discard => "Messages of calls that return fmi2Discard",
            Category::Error => "Messages of calls that return fmi2Error",
            Category::Fatal => "Messages of calls that return fmi2Fatal",
        }
    }

    fn status(self) -> Fmi2Status {
        match self {
            Category::Calls | Category::Model => Fmi2Status::Ok,
            Category::Warning => Fmi2Status::Warning,
            Category::Discard => Fmi2Status::Discard,
            Category::Error => Fmi2Status::Error,
            Category::Fatal => Fmi2Status::Fatal,
        }
    }

    /// The category of a message that explains a returned status.
    pub fn for_status(status: Fmi2Status) -> Category {
        match status {
            Fmi2Status::Ok | Fmi2Status::Pending => Category::Model,
            Fmi2Status::Warning => Category::Warning,
            Fmi2Status::Discard => Category::Discard,
            Fmi2Status::Error => Category::Error,
            Fmi2Status::Fatal => Category::Fatal,
        }
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The master's logger and which categories it wants.
pub struct Logger {
    callback: Fmi2CallbackLogger,
    environment: Fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; Category::ALL.len()],
}

// The environment pointer is the master's; we only hand it back to it.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(
        callback: Fmi2CallbackLogger,
        environment: Fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Self {
            callback,
            environment,
            instance_name: c_string(instance_name),
            enabled: [logging_on; Category::ALL.len()],
        }
    }

    /// Switches `category` on or off.
    pub fn set(&mut self, category: Category, on: bool) {
        self.enabled[category as usize] = on;
    }

    /// Switches every category on or off.
    pub fn set_all(&mut self, on: bool) {
        self.enabled = [on; Category::ALL.len()];
    }

    /// Whether a message of `category` would reach the master. Errors always do:
    /// a master that switched debug logging off still needs to know why a call failed.
    pub fn wants(&self, category: Category) -> bool {
        self.callback.is_some()
            && (self.enabled[category as usize]
                || matches!(category, Category::Error | Category::Fatal))
    }

    /// Sends `message` under `category`, with a `"%s"` format so that a `%` in
    /// the message is printed, never interpreted.
    pub fn log(&self, category: Category, message: &str) {
        if !self.wants(category) {
            return;
        }
        if let Some(callback) = self.callback {
            let text = c_string(message);
            let name = c_string(category.name());
            // SAFETY: every pointer is a valid NUL-terminated string that lives
            // for the duration of the call; the format consumes exactly one %s.
            unsafe {
                callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    category.status() as c_int,
                    name.as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                );
            }
        }
    }
}

/// `text` as a C string; interior NULs (which C cannot carry) become `?`.
fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "?")).unwrap_or_default()
}
