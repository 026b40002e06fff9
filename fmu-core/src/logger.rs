//! Messages to the master through its logger callback (a [`Sink`] of the
//! version's layer: `fmi2CallbackLogger`, `fmi3LogMessageCallback`), filtered by
//! the log categories the master switched on with `fmi2SetDebugLogging`.

use crate::Status;
use std::ffi::{CStr, CString};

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

    fn status(self) -> Status {
        match self {
            Category::Calls | Category::Model => Status::Ok,
            Category::Warning => Status::Warning,
            Category::Discard => Status::Discard,
            Category::Error => Status::Error,
            Category::Fatal => Status::Fatal,
        }
    }

    /// The category of a message that explains a returned status.
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::Ok => Category::Model,
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
        }
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// Where a version's layer sends a message: the master's callback, in the
/// form its version of the standard gives it.
pub trait Sink: Send {
    /// Sends `message` of `category`, explaining a call's `status`.
    fn send(&self, status: Status, category: &CStr, message: &CStr);
}

/// The master's logger and which categories it wants.
pub struct Logger {
    /// `None`: the master gave no callback.
    sink: Option<Box<dyn Sink>>,
    enabled: [bool; Category::ALL.len()],
}

impl Logger {
    pub fn new(sink: Option<Box<dyn Sink>>, logging_on: bool) -> Self {
        Self {
            sink,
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
        self.sink.is_some()
            && (self.enabled[category as usize]
                || matches!(category, Category::Error | Category::Fatal))
    }

    /// Sends `message` under `category`.
    pub fn log(&self, category: Category, message: &str) {
        if !self.wants(category) {
            return;
        }
        if let Some(sink) = &self.sink {
            let text = c_string(message);
            let name = c_string(category.name());
            sink.send(category.status(), &name, &text);
        }
    }
}

/// `text` as a C string; interior NULs (which C cannot carry) become `?`.
pub fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "?")).unwrap_or_default()
}
