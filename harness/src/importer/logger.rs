//! The receiving end of the FMU's logger: each instance's messages, collected behind a
//! `Mutex` that the FMU reaches through `componentEnvironment`.

use super::raw::{Fmi2ComponentEnvironment, Fmi2Status, Fmi2String};
use super::FmiStatus;
use std::ffi::{c_char, CStr};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard};

/// One message the FMU sent through its logger callback.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogMessage {
    /// The status the FMU gave the message.
    pub status: FmiStatus,
    /// The log category (e.g. `logStatusError`); empty if the FMU passed NULL.
    pub category: String,
    /// The formatted text.
    pub message: String,
    /// The instance name the FMU passed; empty if NULL.
    pub instance_name: String,
}

/// The function the C shim calls with each finished message.
pub(crate) type Sink =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String);

/// What the FMU's `componentEnvironment` points to.
///
/// `#[repr(C)]` with `sink` first: `csrc/logger.c` reads that field and nothing else.
#[repr(C)]
pub(crate) struct Environment {
    sink: Sink,
    log: Mutex<Log>,
    echo: AtomicBool,
}

/// The messages received so far.
#[derive(Default)]
struct Log {
    messages: Vec<LogMessage>,
    /// Messages ever received, including those since taken out: marks calls' messages.
    received: u64,
}

impl Environment {
    /// An empty log; `echo` copies each message to stderr.
    pub(crate) fn new(echo: bool) -> Self {
        Self {
            sink: receive,
            log: Mutex::new(Log::default()),
            echo: AtomicBool::new(echo),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Log> {
        // A panic while holding the lock cannot leave the Vec inconsistent: keep going.
        self.log
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Switches the copy to stderr on or off.
    pub(crate) fn set_echo(&self, on: bool) {
        self.echo.store(on, Ordering::Relaxed);
    }

    /// A mark for [`since`](Self::since): the number of messages received so far.
    pub(crate) fn mark(&self) -> u64 {
        self.lock().received
    }

    /// The texts of the messages received after `mark` (and not taken out since).
    pub(crate) fn since(&self, mark: u64) -> Vec<String> {
        let log = self.lock();
        let new = usize::try_from(log.received.saturating_sub(mark)).unwrap_or(usize::MAX);
        let start = log.messages.len().saturating_sub(new);
        log.messages[start..]
            .iter()
            .map(|m| m.message.clone())
            .collect()
    }

    /// A copy of all messages.
    pub(crate) fn messages(&self) -> Vec<LogMessage> {
        self.lock().messages.clone()
    }

    /// All messages, leaving the log empty.
    pub(crate) fn take(&self) -> Vec<LogMessage> {
        std::mem::take(&mut self.lock().messages)
    }

    fn push(&self, message: LogMessage) {
        if self.echo.load(Ordering::Relaxed) {
            // Echoing is best effort: a closed stderr must not lose the message.
            let _ = writeln!(
                std::io::stderr().lock(),
                "[{}] {} {}: {}",
                message.instance_name,
                message.status,
                message.category,
                message.message
            );
        }
        let mut log = self.lock();
        log.messages.push(message);
        log.received += 1;
    }
}

/// The sink: stores one message formatted by the C shim.
///
/// # Safety
/// `environment` must be NULL or point to a live [`Environment`]; the strings must be
/// NULL or NUL-terminated.
unsafe extern "C" fn receive(
    environment: Fmi2ComponentEnvironment,
    instance_name: Fmi2String,
    status: Fmi2Status,
    category: Fmi2String,
    message: Fmi2String,
) {
    if environment.is_null() {
        return;
    }
    // SAFETY: per the contract, a live Environment; only shared access (Mutex, atomic).
    let environment = unsafe { &*(environment as *const Environment) };
    // SAFETY: per the contract, NULL or NUL-terminated.
    let (instance_name, category, message) =
        unsafe { (text(instance_name), text(category), text(message)) };
    environment.push(LogMessage {
        status: FmiStatus::from_raw(status),
        category,
        message,
        instance_name,
    });
}

/// A C string as (lossy UTF-8) text; NULL is empty.
///
/// # Safety
/// `s` must be NULL or NUL-terminated.
pub(crate) unsafe fn text(s: *const c_char) -> String {
    if s.is_null() {
        String::new()
    } else {
        // SAFETY: non-NULL and NUL-terminated per the contract.
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}
