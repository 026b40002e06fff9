//! Errors and statuses of the importer.

use super::raw;
use crate::FmiVersion;
use std::ffi::c_int;
use std::fmt;
use std::path::{Path, PathBuf};

/// Any `fmi2Status` (or `fmi3Status`) value an FMU can return or log, including invalid
/// ones. It displays with FMI 2.0's names; [`FmiStatus::named`] gives the FMU's version's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FmiStatus {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`.
    Warning,
    /// `fmi2Discard`.
    Discard,
    /// `fmi2Error`.
    Error,
    /// `fmi2Fatal`.
    Fatal,
    /// `fmi2Pending`.
    Pending,
    /// A value outside the `fmi2Status` enumeration.
    Invalid(c_int),
}

impl FmiStatus {
    /// The status the C value stands for.
    pub fn from_raw(status: raw::Fmi2Status) -> Self {
        match status {
            raw::FMI2_OK => Self::Ok,
            raw::FMI2_WARNING => Self::Warning,
            raw::FMI2_DISCARD => Self::Discard,
            raw::FMI2_ERROR => Self::Error,
            raw::FMI2_FATAL => Self::Fatal,
            raw::FMI2_PENDING => Self::Pending,
            other => Self::Invalid(other),
        }
    }

    /// The status a function of FMI `version` returned or logged: `fmi3Status` has no
    /// Pending, so a 3.0 FMU's 5 is invalid.
    pub fn from_raw_in(status: c_int, version: FmiVersion) -> Self {
        match (Self::from_raw(status), version) {
            (Self::Pending, FmiVersion::V3) => Self::Invalid(status),
            (status, _) => status,
        }
    }

    /// The status as FMI `version` names it: `fmi3Discard` for a 3.0 FMU's Discard.
    pub fn named(self, version: FmiVersion) -> StatusName {
        StatusName {
            status: self,
            version,
        }
    }
}

/// A status with its FMI version, displayed by that version's name ([`FmiStatus::named`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StatusName {
    status: FmiStatus,
    version: FmiVersion,
}

impl fmt::Display for StatusName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self.status {
            FmiStatus::Ok => "OK",
            FmiStatus::Warning => "Warning",
            FmiStatus::Discard => "Discard",
            FmiStatus::Error => "Error",
            FmiStatus::Fatal => "Fatal",
            FmiStatus::Pending => "Pending",
            FmiStatus::Invalid(value) => return write!(f, "the invalid status {value}"),
        };
        write!(f, "{}{name}", self.version.prefix())
    }
}

impl fmt::Display for FmiStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.named(FmiVersion::V2).fmt(f)
    }
}

/// A successful call's status; a `Warning`'s messages are in [`Instance::messages`](super::Instance::messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`: the call did its work, with something to look at.
    Warning,
}

/// Why a call failed: the status the FMU returned, or that the importer did not call it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorStatus {
    /// `fmi2Discard`: e.g. the step was not done (a smaller step may succeed).
    Discard,
    /// `fmi2Error`: the instance is in the Error state (only reset or free it).
    Error,
    /// `fmi2Fatal`: every instance of this FMU is unusable; the importer makes no further calls.
    Fatal,
    /// `fmi2Pending`: asynchronous steps, which this importer never asks for.
    Pending,
    /// A value outside the `fmi2Status` enumeration.
    Invalid(c_int),
    /// The importer refused to call the function (bad arguments, or an earlier `fmi2Fatal`).
    NotCalled,
}

/// A failed FMI call: which function, what it returned and what the FMU logged meanwhile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmiError {
    /// The FMI function, e.g. `"fmi2DoStep"`.
    pub function: &'static str,
    /// What went wrong.
    pub status: ErrorStatus,
    /// The messages the FMU logged during the call (for `NotCalled`: the importer's reason).
    pub messages: Vec<String>,
}

impl FmiError {
    /// The FMI version whose status names the message uses: the function's (`fmi3…`).
    fn version(&self) -> FmiVersion {
        if self.function.starts_with(FmiVersion::V3.prefix()) {
            FmiVersion::V3
        } else {
            FmiVersion::V2
        }
    }

    /// The error of a call the importer refused, for `reason`.
    pub(crate) fn not_called(function: &'static str, reason: impl Into<String>) -> Self {
        Self {
            function,
            status: ErrorStatus::NotCalled,
            messages: vec![reason.into()],
        }
    }
}

impl fmt::Display for FmiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let status = match self.status {
            ErrorStatus::Discard => FmiStatus::Discard,
            ErrorStatus::Error => FmiStatus::Error,
            ErrorStatus::Fatal => FmiStatus::Fatal,
            ErrorStatus::Pending => FmiStatus::Pending,
            ErrorStatus::Invalid(value) => FmiStatus::Invalid(value),
            ErrorStatus::NotCalled => {
                return write!(
                    f,
                    "{} not called: {}",
                    self.function,
                    self.messages.join("; ")
                )
            }
        };
        let status = status.named(self.version());
        write!(f, "{} returned {status}", self.function)?;
        logged(f, &self.messages)
    }
}

impl std::error::Error for FmiError {}

/// Why an FMU could not be opened, a variable found or an instance created.
///
/// Errors about a file of the FMU carry `path`, the `.fmu` file or FMU directory the user
/// gave (never the temporary folder it was unzipped into), and `entry`, the file's path
/// inside the FMU; they display as `model.fmu: binaries/linux64/M.so: …`.
#[derive(Debug)]
#[non_exhaustive]
pub enum ImportError {
    /// A file or directory could not be read or written.
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What was being done, e.g. "cannot open".
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// The `.fmu` file is not a zip archive, or a corrupt one.
    NotAZip {
        /// The `.fmu` file.
        path: PathBuf,
        /// The zip reader's explanation.
        message: String,
    },
    /// An entry of the `.fmu` the importer refuses: a symlink, a path that is absolute or
    /// leaves the FMU, data shared with another entry, corrupt data, …
    BadEntry {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// The entry.
        entry: String,
        /// Why it is refused.
        reason: String,
    },
    /// Unzipping would cross a limit of [`UnzipLimits`](super::UnzipLimits) (a zip bomb).
    TooLarge {
        /// The `.fmu` file.
        path: PathBuf,
        /// The entry at which the limit was crossed.
        entry: String,
        /// Which limit, and by how much.
        reason: String,
    },
    /// An entry could not be written to the temporary folder.
    Extract {
        /// The `.fmu` file.
        path: PathBuf,
        /// The entry.
        entry: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The FMU has no `modelDescription.xml` at its root.
    NoModelDescription {
        /// The `.fmu` file or directory.
        path: PathBuf,
    },
    /// `modelDescription.xml` could not be parsed.
    ModelDescription {
        /// The message, which names the FMU and the file.
        message: String,
    },
    /// `modelDescription.xml` breaks rules of its FMI version ([`ModelDescription::validate`](model_description::ModelDescription::validate)).
    InvalidDescription {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// Every problem found, each naming the variable or element concerned.
        problems: Vec<String>,
        /// The description's `fmiVersion` ("2.0" or "3.0"), whose rules were checked.
        fmi_version: String,
    },
    /// `fmiVersion` is neither "2.0" nor "3.0".
    UnsupportedFmiVersion {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// The version found.
        version: String,
    },
    /// The model description has no `<CoSimulation>` element.
    NoCoSimulation {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
    },
    /// `binaries/<platform>/<modelIdentifier>.<ext>` does not exist.
    MissingBinary {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// The entry the binary should be.
        entry: String,
        /// What the platform folder holds instead (empty if it does not exist).
        found: Vec<String>,
    },
    /// The binary is not a shared library this machine can load safely (checked before
    /// it is loaded: ELF class, byte order, machine, type, segments inside the file).
    BadBinary {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// The binary's entry.
        entry: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The binary could not be loaded.
    LoadLibrary {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// The binary's entry.
        entry: String,
        /// The loader's message.
        message: String,
    },
    /// The binary lacks functions of its FMI version and declared interfaces.
    MissingSymbols {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// The binary's entry.
        entry: String,
        /// The functions not exported.
        symbols: Vec<&'static str>,
    },
    /// `fmi2GetVersion` or `fmi2GetTypesPlatform` returned an unexpected value.
    WrongVersion {
        /// The `.fmu` file or FMU directory.
        path: PathBuf,
        /// The binary's entry.
        entry: String,
        /// `"fmi2GetVersion"` (which must return "2.0") or `"fmi2GetTypesPlatform"`
        /// ("default").
        function: &'static str,
        /// The returned value (`None` for NULL).
        found: Option<String>,
    },
    /// No variable of that name.
    UnknownVariable {
        /// The name asked for.
        name: String,
        /// Variable names close to it.
        close: Vec<String>,
    },
    /// `fmi2Instantiate` (or `fmi3InstantiateCoSimulation`/`…ModelExchange`) returned NULL.
    Instantiate {
        /// The function called.
        function: &'static str,
        /// The instance name.
        instance_name: String,
        /// What the FMU logged during the call.
        messages: Vec<String>,
    },
    /// The FMU cannot be instantiated now (see the message).
    CannotInstantiate {
        /// The instance name.
        instance_name: String,
        /// The reason.
        reason: String,
    },
}

/// What `fmi2GetVersion`, `fmi3GetVersion` or `fmi2GetTypesPlatform` must return.
pub(crate) fn expected_return(function: &str) -> &'static str {
    match function {
        "fmi2GetVersion" => "2.0",
        "fmi3GetVersion" => "3.0",
        _ => "default",
    }
}

/// The model description's entry in an FMU.
const DESCRIPTION: &str = "modelDescription.xml";

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io {
                path,
                action,
                source,
            } => write!(f, "{}: {action}: {source}", path.display()),
            Self::NotAZip { path, message } => write!(
                f,
                "{}: not a zip archive or a corrupt one ({message}); an FMU must be a zip file or an unzipped directory",
                path.display()
            ),
            Self::BadEntry {
                path,
                entry,
                reason,
            }
            | Self::TooLarge {
                path,
                entry,
                reason,
            }
            | Self::BadBinary {
                path,
                entry,
                reason,
            } => write!(f, "{}: {entry}: {reason}", path.display()),
            Self::Extract {
                path,
                entry,
                source,
            } => write!(f, "{}: {entry}: cannot extract: {source}", path.display()),
            Self::NoModelDescription { path } => write!(
                f,
                "{}: no {DESCRIPTION} at the root of the FMU",
                path.display()
            ),
            Self::ModelDescription { message } => f.write_str(message),
            Self::InvalidDescription {
                path,
                problems,
                fmi_version,
            } => invalid(f, path, problems, fmi_version),
            Self::UnsupportedFmiVersion { path, version } => write!(
                f,
                "{}: {DESCRIPTION}: fmiVersion=\"{version}\": this importer handles FMI 2.0 and 3.0 only",
                path.display()
            ),
            Self::NoCoSimulation { path } => write!(
                f,
                "{}: {DESCRIPTION}: no <CoSimulation> and no <ModelExchange> element: the FMU implements neither interface the importer runs",
                path.display()
            ),
            Self::MissingBinary { .. }
            | Self::LoadLibrary { .. }
            | Self::MissingSymbols { .. }
            | Self::WrongVersion { .. }
            | Self::UnknownVariable { .. }
            | Self::Instantiate { .. }
            | Self::CannotInstantiate { .. } => self.fmt_binary_or_instance(f),
        }
    }
}

impl ImportError {
    /// The messages of the errors about the binary and about instances.
    fn fmt_binary_or_instance(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MissingBinary { path, entry, found } => missing_binary(f, path, entry, found),
            Self::LoadLibrary {
                path,
                entry,
                message,
            } => write!(f, "{}: {entry}: cannot load: {message}", path.display()),
            Self::MissingSymbols {
                path,
                entry,
                symbols,
            } => write!(
                f,
                "{}: {entry}: does not export {} (an FMU exports every function of the FMI version and interfaces its model description declares)",
                path.display(),
                symbols.join(", ")
            ),
            Self::WrongVersion {
                path,
                entry,
                function,
                found,
            } => {
                let expected = expected_return(function);
                let found = found
                    .as_ref()
                    .map_or_else(|| "NULL".to_owned(), |found| format!("\"{found}\""));
                write!(
                    f,
                    "{}: {entry}: {function}() returned {found}, expected \"{expected}\"",
                    path.display()
                )
            }
            Self::UnknownVariable { name, close } => {
                write!(f, "no variable named \"{name}\"")?;
                if close.is_empty() {
                    Ok(())
                } else {
                    write!(f, "; close names: {}", close.join(", "))
                }
            }
            Self::Instantiate {
                function,
                instance_name,
                messages,
            } => {
                write!(f, "{function}(\"{instance_name}\") returned NULL")?;
                logged(f, messages)
            }
            Self::CannotInstantiate {
                instance_name,
                reason,
            } => write!(f, "cannot instantiate \"{instance_name}\": {reason}"),
            // The errors about the archive and the model description are `fmt`'s: never here.
            _ => write!(f, "{self:?}"),
        }
    }
}

/// `: message; message` after a failed call, or that the FMU logged none.
fn logged(f: &mut fmt::Formatter<'_>, messages: &[String]) -> fmt::Result {
    if messages.is_empty() {
        f.write_str(" (the FMU logged no message)")
    } else {
        write!(f, ": {}", messages.join("; "))
    }
}

/// The message of [`ImportError::InvalidDescription`].
fn invalid(
    f: &mut fmt::Formatter<'_>,
    path: &Path,
    problems: &[String],
    fmi_version: &str,
) -> fmt::Result {
    write!(
        f,
        "{}: {DESCRIPTION}: {} FMI {fmi_version} rule{} broken: {}",
        path.display(),
        problems.len(),
        if problems.len() == 1 { "" } else { "s" },
        problems.join("; ")
    )
}

/// The message of [`ImportError::MissingBinary`].
fn missing_binary(
    f: &mut fmt::Formatter<'_>,
    path: &Path,
    entry: &str,
    found: &[String],
) -> fmt::Result {
    write!(f, "{}: missing binary {entry}", path.display())?;
    if found.is_empty() {
        f.write_str(" (its folder is empty or absent)")
    } else {
        write!(f, " (its folder holds: {})", found.join(", "))
    }
}

impl std::error::Error for ImportError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } | Self::Extract { source, .. } => Some(source),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages whose formatting moved into helpers, as they were written before.
    #[test]
    fn messages_of_the_binary_and_instances() {
        let path = PathBuf::from("m.fmu");
        let entry = "binaries/linux64/M.so".to_owned();
        let wrong = |function, found: Option<&str>| ImportError::WrongVersion {
            path: path.clone(),
            entry: entry.clone(),
            function,
            found: found.map(str::to_owned),
        };
        assert_eq!(
            wrong("fmi2GetVersion", Some("3.0")).to_string(),
            "m.fmu: binaries/linux64/M.so: fmi2GetVersion() returned \"3.0\", expected \"2.0\""
        );
        assert_eq!(
            wrong("fmi2GetTypesPlatform", None).to_string(),
            "m.fmu: binaries/linux64/M.so: fmi2GetTypesPlatform() returned NULL, expected \"default\""
        );
        let strings = |list: &[&str]| list.iter().map(|s| s.to_string()).collect();
        let missing = |found: &[&str]| ImportError::MissingBinary {
            path: path.clone(),
            entry: entry.clone(),
            found: strings(found),
        };
        let instantiate = |messages: &[&str]| ImportError::Instantiate {
            function: "fmi2Instantiate",
            instance_name: "a".to_owned(),
            messages: strings(messages),
        };
        for (error, expected) in [
            (
                missing(&["A.so", "B.so"]),
                "m.fmu: missing binary binaries/linux64/M.so (its folder holds: A.so, B.so)",
            ),
            (
                missing(&[]),
                "m.fmu: missing binary binaries/linux64/M.so (its folder is empty or absent)",
            ),
            (
                instantiate(&["x", "y"]),
                "fmi2Instantiate(\"a\") returned NULL: x; y",
            ),
            (
                instantiate(&[]),
                "fmi2Instantiate(\"a\") returned NULL (the FMU logged no message)",
            ),
        ] {
            assert_eq!(error.to_string(), expected);
        }
        let invalid = ImportError::InvalidDescription {
            path: path.clone(),
            problems: vec!["p".to_owned(), "q".to_owned()],
            fmi_version: "2.0".to_owned(),
        };
        assert_eq!(
            invalid.to_string(),
            "m.fmu: modelDescription.xml: 2 FMI 2.0 rules broken: p; q"
        );
        let failed = FmiError {
            function: "fmi2DoStep",
            status: ErrorStatus::Error,
            messages: Vec::new(),
        };
        assert_eq!(
            failed.to_string(),
            "fmi2DoStep returned fmi2Error (the FMU logged no message)"
        );
    }

    /// A 3.0 function's failure names 3.0's statuses (it said fmi2Discard before).
    #[test]
    fn a_fmi3_error_names_fmi3_statuses() {
        let failed = |function, status| FmiError {
            function,
            status,
            messages: vec!["m".to_owned()],
        };
        for (status, name) in [
            (ErrorStatus::Discard, "fmi3Discard"),
            (ErrorStatus::Error, "fmi3Error"),
            (ErrorStatus::Fatal, "fmi3Fatal"),
        ] {
            assert_eq!(
                failed("fmi3DoStep", status).to_string(),
                format!("fmi3DoStep returned {name}: m")
            );
        }
        assert_eq!(
            failed("fmi2DoStep", ErrorStatus::Discard).to_string(),
            "fmi2DoStep returned fmi2Discard: m"
        );
        assert_eq!(
            failed("fmi3DoStep", ErrorStatus::Invalid(7)).to_string(),
            "fmi3DoStep returned the invalid status 7: m"
        );
    }

    /// Each status by each version's name; fmi3Status has no Pending (its 5 is invalid).
    #[test]
    fn statuses_are_named_by_their_version() {
        let names = |version| {
            (0..7)
                .map(|raw| {
                    FmiStatus::from_raw_in(raw, version)
                        .named(version)
                        .to_string()
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(
            names(FmiVersion::V2),
            [
                "fmi2OK",
                "fmi2Warning",
                "fmi2Discard",
                "fmi2Error",
                "fmi2Fatal",
                "fmi2Pending",
                "the invalid status 6"
            ]
        );
        assert_eq!(
            names(FmiVersion::V3),
            [
                "fmi3OK",
                "fmi3Warning",
                "fmi3Discard",
                "fmi3Error",
                "fmi3Fatal",
                "the invalid status 5",
                "the invalid status 6"
            ]
        );
        assert_eq!(FmiStatus::Discard.to_string(), "fmi2Discard");
    }
}
