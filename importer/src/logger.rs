//! The receiving end of the FMU's logger: each instance's messages, collected behind a
//! `Mutex` that the FMU reaches through `componentEnvironment`.
//!
//! Two atomic counters mirror the log so that the importer's hot path (a call that
//! returns `fmi2OK` without logging) never takes the lock: `received` counts every
//! message ever pushed (a call marks it before and compares after), `stored` the
//! messages in the log now (taking or copying an empty log is a load). Both are written
//! only while the lock is held, after the Vec changed, with `Release`; readers load
//! them with `Acquire`, so a count that moved is always backed by the messages.

use super::raw::{Fmi2ComponentEnvironment, Fmi2Status, Fmi2String};
use super::{FmiStatus, FmiVersion};
use std::ffi::{c_char, CStr};
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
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
    log: Mutex<Vec<LogMessage>>,
    /// Messages ever received, including those since taken out: marks calls' messages.
    received: AtomicU64,
    /// Messages in `log` now.
    stored: AtomicUsize,
    echo: AtomicBool,
    /// The instance's name, for the messages of FMI 3.0, whose logger does not pass it.
    instance_name: String,
}

impl Environment {
    /// An empty log of the instance `instance_name`; `echo` copies each message to stderr.
    pub(crate) fn new(echo: bool, instance_name: &str) -> Self {
        Self {
            sink: receive,
            log: Mutex::new(Vec::new()),
            received: AtomicU64::new(0),
            stored: AtomicUsize::new(0),
            echo: AtomicBool::new(echo),
            instance_name: instance_name.to_owned(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Vec<LogMessage>> {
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
    /// A load, no lock.
    #[inline]
    pub(crate) fn mark(&self) -> u64 {
        self.received.load(Ordering::Acquire)
    }

    /// The texts of the messages received after `mark` (and not taken out since).
    /// Without new messages: a load and an empty Vec, which does not allocate.
    pub(crate) fn since(&self, mark: u64) -> Vec<String> {
        if self.received.load(Ordering::Acquire) == mark {
            return Vec::new();
        }
        let log = self.lock();
        let received = self.received.load(Ordering::Acquire);
        let new = usize::try_from(received.saturating_sub(mark)).unwrap_or(usize::MAX);
        let start = log.len().saturating_sub(new);
        log[start..].iter().map(|m| m.message.clone()).collect()
    }

    /// A copy of all messages.
    pub(crate) fn messages(&self) -> Vec<LogMessage> {
        if self.stored.load(Ordering::Acquire) == 0 {
            return Vec::new();
        }
        self.lock().clone()
    }

    /// All messages, leaving the log empty. An empty log: a load, no lock.
    #[inline]
    pub(crate) fn take(&self) -> Vec<LogMessage> {
        if self.stored.load(Ordering::Acquire) == 0 {
            return Vec::new();
        }
        let mut log = self.lock();
        let messages = std::mem::take(&mut *log);
        self.stored.store(0, Ordering::Release);
        messages
    }

    /// Stores `message`, which an FMU of FMI `version` logged.
    fn push(&self, message: LogMessage, version: FmiVersion) {
        if self.echo.load(Ordering::Relaxed) {
            // Echoing is best effort: a closed stderr must not lose the message.
            let _ = writeln!(
                std::io::stderr().lock(),
                "[{}] {} {}: {}",
                message.instance_name,
                message.status.named(version),
                message.category,
                message.message
            );
        }
        let mut log = self.lock();
        log.push(message);
        // Under the lock and after the push: a reader that sees the new counts finds
        // the message when it locks.
        self.stored.store(log.len(), Ordering::Release);
        self.received.fetch_add(1, Ordering::Release);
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
    environment.push(
        LogMessage {
            status: FmiStatus::from_raw(status),
            category,
            message,
            instance_name,
        },
        FmiVersion::V2,
    );
}

/// FMI 3.0's `fmi3LogMessageCallback`: stores one message (formatted by the FMU).
///
/// # Safety
/// `environment` must be NULL or point to a live [`Environment`]; the strings must be
/// NULL or NUL-terminated.
pub(crate) unsafe extern "C" fn receive3(
    environment: *mut std::ffi::c_void,
    status: std::ffi::c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if environment.is_null() {
        return;
    }
    // SAFETY: per the contract, a live Environment; only shared access (Mutex, atomic).
    let environment = unsafe { &*(environment as *const Environment) };
    // SAFETY: per the contract, NULL or NUL-terminated.
    let (category, message) = unsafe { (text(category), text(message)) };
    environment.push(
        LogMessage {
            status: FmiStatus::from_raw_in(status, FmiVersion::V3),
            category,
            message,
            instance_name: environment.instance_name.clone(),
        },
        FmiVersion::V3,
    );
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
