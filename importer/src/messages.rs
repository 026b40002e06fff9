//! An FMU's log as a run reports it: its messages of status fmi2Warning or worse grouped
//! by kind ([`FmuMessages`], the numbers of a text taken out by [`message_kind`]), and the
//! log categories to switch on for them ([`warning_categories`]: those an FMU declares
//! whose name contains `warning`, `error`, `discard` or `fatal`, case-insensitive, as
//! `logStatusWarning`, `logStatusError`; the chatty ones such as `logCalls` or
//! `logEvents` stay off).

use crate::{FmiStatus, Fmu, Instance, LogMessage};
use std::collections::HashMap;
use std::fmt;

/// Kinds of FMU messages kept at most; later new kinds are only counted.
pub const MAX_MESSAGE_KINDS: usize = 100;

/// One kind of FMU message: its status, category and text with the numbers taken
/// out ([`message_kind`]); the first one's text and time, and how many came.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuMessage {
    /// The status the FMU gave it (fmi2Warning, fmi2Discard, fmi2Error, …).
    pub status: FmiStatus,
    /// Its log category, e.g. `logStatusWarning`.
    pub category: String,
    /// The first message of this kind, as the FMU wrote it.
    pub text: String,
    /// The simulation time of the first: the communication point the step reached
    /// (the start time for messages of the set-up and initialization).
    pub time: f64,
    /// How many messages of this kind came.
    pub count: u64,
}

impl FmuMessage {
    /// `warning`, `error`, … as the user reads it.
    pub fn severity(&self) -> &'static str {
        match self.status {
            FmiStatus::Ok => "message",
            FmiStatus::Warning => "warning",
            FmiStatus::Discard => "discard",
            FmiStatus::Error => "error",
            FmiStatus::Fatal => "fatal error",
            FmiStatus::Pending | FmiStatus::Invalid(_) => "message",
        }
    }
}

impl fmt::Display for FmuMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FMU {} at t = {} s", self.severity(), self.time)?;
        if self.count > 1 {
            write!(f, " (\u{d7}{})", self.count)?;
        }
        write!(f, ": {}", self.text)
    }
}

/// The FMU's messages of status fmi2Warning or worse, one entry per kind.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FmuMessages {
    /// In order of first occurrence.
    pub kinds: Vec<FmuMessage>,
    /// Messages of kinds beyond [`MAX_MESSAGE_KINDS`], counted only.
    pub uncounted_kinds: u64,
    index: HashMap<String, usize>,
}

impl FmuMessages {
    /// Adds `message`, logged at simulation time `time`; messages of status fmi2OK
    /// (information) are left out.
    pub fn add(&mut self, message: LogMessage, time: f64) {
        if message.status == FmiStatus::Ok {
            return;
        }
        let key = format!(
            "{}\u{0}{}\u{0}{}",
            message.status,
            message.category,
            message_kind(&message.message)
        );
        if let Some(&i) = self.index.get(&key) {
            self.kinds[i].count += 1;
        } else if self.kinds.len() < MAX_MESSAGE_KINDS {
            self.index.insert(key, self.kinds.len());
            self.kinds.push(FmuMessage {
                status: message.status,
                category: message.category,
                text: message.message,
                time,
                count: 1,
            });
        } else {
            self.uncounted_kinds += 1;
        }
    }

    /// Moves `instance`'s log in, at time `time`.
    pub fn collect(&mut self, instance: &Instance, time: f64) {
        for message in instance.take_messages() {
            self.add(message, time);
        }
    }

    /// All messages counted.
    pub fn total(&self) -> u64 {
        self.kinds.iter().map(|k| k.count).sum::<u64>() + self.uncounted_kinds
    }

    /// The number of messages with status `status`.
    pub fn count(&self, status: FmiStatus) -> u64 {
        self.kinds
            .iter()
            .filter(|k| k.status == status)
            .map(|k| k.count)
            .sum()
    }

    /// No message came.
    pub fn is_empty(&self) -> bool {
        self.total() == 0
    }
}

/// A message's kind: its text with every number (digits with their sign, decimal
/// point and exponent) replaced by `#`, so that `strain 86913 %` and `strain 12 %`
/// are one kind.
pub fn message_kind(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut kind = String::with_capacity(text.len());
    let mut i = 0;
    let digit = |i: usize| chars.get(i).is_some_and(char::is_ascii_digit);
    while i < chars.len() {
        let c = chars[i];
        let starts = digit(i)
            || (matches!(c, '-' | '+' | '.') && digit(i + 1))
            || (matches!(c, '-' | '+') && chars.get(i + 1) == Some(&'.') && digit(i + 2));
        if !starts {
            kind.push(c);
            i += 1;
            continue;
        }
        i += 1;
        while i < chars.len() && (digit(i) || chars[i] == '.') {
            i += 1;
        }
        // An exponent: e, an optional sign, digits.
        if matches!(chars.get(i), Some('e' | 'E')) {
            let sign = usize::from(matches!(chars.get(i + 1), Some('-' | '+')));
            if digit(i + 1 + sign) {
                i += 1 + sign;
                while digit(i) {
                    i += 1;
                }
            }
        }
        kind.push('#');
    }
    kind
}

/// The declared log categories for warnings and errors (see the module documentation):
/// those to switch on with `fmi2SetDebugLogging`.
pub fn warning_categories(fmu: &Fmu) -> Vec<&str> {
    fmu.description()
        .log_categories
        .iter()
        .flat_map(|c| c.categories.iter())
        .map(|c| c.name.as_str())
        .filter(|name| {
            let name = name.to_ascii_lowercase();
            ["warning", "error", "discard", "fatal"]
                .iter()
                .any(|w| name.contains(w))
        })
        .collect()
}
