//! An FMI 2.0 and 3.0 importer (Co-Simulation and Model Exchange) that loads any FMU
//! through its C ABI.
//!
//! [`Fmu::open`] takes a `.fmu` zip (unzipped into a temporary directory that lives as long
//! as the [`Fmu`]) or an unzipped directory, reads its `modelDescription.xml` (fmiVersion
//! 2.0 or 3.0), loads `binaries/<platform>/<modelIdentifier>.<so|dylib|dll>` (2.0's
//! `linux64`, 3.0's `x86_64-linux`, …) and resolves the functions every binary of its
//! version has, and those of each interface it declares (see [`raw`]).
//! [`Fmu::instantiate`] (or [`Fmu::instantiate_model_exchange`]) creates an [`Instance`]
//! whose methods make the C calls of the FMU's version behind one API: each returns
//! `Ok(`[`Status`]`)` for OK/Warning or an [`FmiError`] carrying the messages the FMU
//! logged during the call. FMI 2.0's logger is a C shim (`csrc/logger.c`, the callback is
//! variadic) that formats each message and stores it in the instance's log
//! ([`Instance::messages`]); 3.0's callback takes the formatted message.
//!
//! An FMU may come from anyone, so nothing of it is trusted before it is checked: the
//! `.fmu` is unzipped within [`UnzipLimits`] (no symlinks, no entry outside the folder, no
//! zip bombs), the model description must pass [`ModelDescription::validate`], and the
//! binary must be an ELF shared library of this machine whose segments lie inside the file
//! (a truncated one would kill the process inside `dlopen`). Every error names the user's
//! `.fmu` (or directory) and the entry in it, never the temporary folder, which is removed
//! on every exit path.
//!
//! What a run of any FMU needs around those calls, knowing nothing of the model or of gait
//! data: `name=value` settings typed and applied by the variable's type ([`Setting`]), the
//! FMU's warnings and errors grouped by kind ([`FmuMessages`]), fmpy's grid of
//! communication points ([`fmpy_grid`]) and the memory a run would hold ([`Memory`]), with
//! their error [`SetupError`].
//!
//! [`raw`] gives the C types and the resolved function pointers for calls the safe API
//! does not make (NULL pointers, bad arguments).
//!
//! ```no_run
//! use fmi_importer::Fmu;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let fmu = Fmu::open(std::path::Path::new("Achilles.fmu"))?;
//! let (force, _) = fmu.value_reference("tendon.forceIn")?;
//! let (x1, _) = fmu.value_reference("mtu.displacement")?;
//! let mut instance = fmu.instantiate("a", false)?;
//! instance.setup_experiment(None, 0.0, None)?;
//! instance.enter_initialization_mode()?;
//! instance.set_real(&[force], &[1.0])?;
//! instance.exit_initialization_mode()?;
//! instance.do_step(0.0, 1e-3)?;
//! let mut x = [0.0];
//! instance.get_real(&[x1], &mut x)?;
//! # Ok(()) }
//! ```

mod api;
mod directory;
#[cfg(all(unix, not(target_os = "macos")))]
mod elf;
mod error;
mod grid;
mod instance;
mod logger;
mod messages;
pub mod model_exchange;
pub mod raw;
mod settings;
mod setup;
mod unzip;
mod validate3;

pub use api::FmiVersion;
pub use directory::refuse_duplicates;
pub use error::{ErrorStatus, FmiError, FmiStatus, ImportError, Status, StatusName};
pub use grid::{
    fmpy_grid, grid_points, isclose, try_vec, variable_steps, Memory, MAX_MEMORY_BYTES,
};
pub use instance::{FmuState, Instance};
pub use logger::LogMessage;
pub use messages::{message_kind, warning_categories, FmuMessage, FmuMessages, MAX_MESSAGE_KINDS};
pub use settings::{enumeration_items, ResolvedSetting, Setting, Value};
pub use setup::SetupError;
pub use unzip::{unzip_archive, unzip_folders, unzip_system};
pub use unzip::{UnzipLimits, MAX_ENTRIES, MAX_RATIO, MAX_TOTAL_BYTES, RATIO_FLOOR};

use harness_base::input_file::Limit;
use harness_base::names::close_names;
use model_description::{ModelDescription, ScalarVariable, VariableKind};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use tempfile::TempDir;

/// A value reference (`fmi2ValueReference`).
pub type Vr = u32;

/// Which `fmi2Get*`/`fmi2Set*` family a variable uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    /// `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// `fmi2GetInteger`/`fmi2SetInteger`.
    Integer,
    /// An enumeration: also `fmi2GetInteger`/`fmi2SetInteger`.
    Enumeration,
    /// `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
    /// `fmi2GetString`/`fmi2SetString`.
    String,
}

/// The `binaries/` subfolder for this platform in FMI 2.0 (§2.3).
const PLATFORM: &str = if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    "linux64"
} else if cfg!(target_os = "linux") {
    "linux32"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else if cfg!(all(windows, target_pointer_width = "64")) {
    "win64"
} else {
    "win32"
};

/// The `binaries/` subfolder for this platform in FMI 3.0 (§2.5.1.1: `<arch>-<sys>`).
const PLATFORM3: &str = if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    "x86_64-linux"
} else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    "aarch64-linux"
} else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
    "aarch64-darwin"
} else if cfg!(target_os = "macos") {
    "x86_64-darwin"
} else if cfg!(all(windows, target_pointer_width = "64")) {
    "x86_64-windows"
} else if cfg!(windows) {
    "x86-windows"
} else {
    "x86-linux"
};

/// A loaded FMU (FMI 2.0 or 3.0): its model description and resolved binary.
///
/// `Fmu` is `Send + Sync`; its [`Instance`]s borrow it and can be moved to other threads.
pub struct Fmu {
    api: api::Api,
    description: ModelDescription,
    directory: PathBuf,
    library_path: PathBuf,
    /// Set once any call returned Fatal: then no function of the FMU may be called.
    fatal: AtomicBool,
    live_instances: AtomicUsize,
    echo: AtomicBool,
    /// Unloaded after the fields above (declaration order), before the directory goes.
    _library: libloading::Library,
    /// The unzipped `.fmu`, removed last.
    _unzipped: Option<TempDir>,
    /// Each variable's position in `description.variables()`, by name: a system binds
    /// thousands of connectors by name, and a linear search per name made that quadratic.
    by_name: HashMap<String, usize>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("model_name", &self.description.model_name)
            .field("directory", &self.directory)
            .field("library_path", &self.library_path)
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// Opens the `.fmu` zip or unzipped FMU directory at `path` and loads its binary, with
    /// the default [`UnzipLimits`].
    pub fn open(path: &Path) -> Result<Fmu, ImportError> {
        Self::open_with_limits(path, &UnzipLimits::default())
    }

    /// Opens the FMU at `path` as [`Fmu::open`] does, unzipping a `.fmu` within `limits`.
    ///
    /// Before anything is loaded: the archive's entries are checked (see [`UnzipLimits`]),
    /// `modelDescription.xml` and the binary must not resolve outside the FMU (an unzipped
    /// directory may hold symlinks), the description must pass
    /// [`ModelDescription::validate`], and the binary must be an ELF shared library of this
    /// machine whose segments lie inside the file.
    pub fn open_with_limits(path: &Path, limits: &UnzipLimits) -> Result<Fmu, ImportError> {
        let metadata = std::fs::metadata(path).map_err(|source| ImportError::Io {
            path: path.to_path_buf(),
            action: "cannot open",
            source,
        })?;
        let unzipped = if metadata.is_dir() {
            None
        } else {
            Some(unzip::unzip(path, limits)?)
        };
        let root = unzipped.as_ref().map_or(path, |dir| dir.path());
        let directory = std::fs::canonicalize(root).map_err(|source| ImportError::Io {
            path: path.to_path_buf(),
            action: "cannot resolve",
            source,
        })?;

        let Some(xml) = inside(path, &directory, DESCRIPTION)? else {
            return Err(ImportError::NoModelDescription {
                path: path.to_path_buf(),
            });
        };
        let description = read_description(path, &xml)?;
        let model_identifier = model_identifier(path, &description)?;

        let platform = if description.fmi_version.trim() == "3.0" {
            PLATFORM3
        } else {
            PLATFORM
        };
        let entry = format!(
            "binaries/{platform}/{model_identifier}.{}",
            std::env::consts::DLL_EXTENSION
        );
        let Some(library_path) = inside(path, &directory, &entry)?.filter(|p| p.is_file()) else {
            return Err(ImportError::MissingBinary {
                path: path.to_path_buf(),
                found: list_dir(&directory.join("binaries").join(platform)),
                entry,
            });
        };
        #[cfg(all(unix, not(target_os = "macos")))]
        elf::check(&library_path).map_err(|reason| ImportError::BadBinary {
            path: path.to_path_buf(),
            entry: entry.clone(),
            reason,
        })?;
        let library = load_library(path, &entry, &library_path)?;
        let api = api::load((path, &entry), &library, &description)?;

        Ok(Fmu {
            api,
            directory,
            library_path,
            fatal: AtomicBool::new(false),
            live_instances: AtomicUsize::new(0),
            echo: AtomicBool::new(false),
            _library: library,
            _unzipped: unzipped,
            by_name: by_name(&description),
            description,
        })
    }

    /// The parsed `modelDescription.xml`.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// The (unzipped) FMU directory, absolute.
    pub fn directory(&self) -> &Path {
        &self.directory
    }

    /// The loaded binary.
    pub fn library_path(&self) -> &Path {
        &self.library_path
    }

    /// The FMU's FMI version.
    pub fn fmi_version(&self) -> FmiVersion {
        self.api.version()
    }

    /// The resolved FMI 2.0 functions every binary has, for calls the safe API does not
    /// make; `None` for an FMI 3.0 FMU.
    pub fn functions(&self) -> Option<&raw::Functions> {
        match &self.api {
            api::Api::V2(f) => Some(&f.common),
            api::Api::V3(_) => None,
        }
    }

    /// The resolved FMI 2.0 Co-Simulation functions, if the FMU declares `<CoSimulation>`.
    pub fn co_simulation_functions(&self) -> Option<&raw::CoSimulationFunctions> {
        match &self.api {
            api::Api::V2(f) => f.co_simulation.as_ref(),
            api::Api::V3(_) => None,
        }
    }

    /// The resolved FMI 2.0 Model Exchange functions, if the FMU declares `<ModelExchange>`.
    pub fn model_exchange_functions(&self) -> Option<&raw::ModelExchangeFunctions> {
        match &self.api {
            api::Api::V2(f) => f.model_exchange.as_ref(),
            api::Api::V3(_) => None,
        }
    }

    /// The resolved FMI 3.0 functions every binary has; `None` for an FMI 2.0 FMU.
    pub fn fmi3_functions(&self) -> Option<&raw::v3::Functions> {
        match &self.api {
            api::Api::V2(_) => None,
            api::Api::V3(f) => Some(&f.common),
        }
    }

    /// Whether a call of this FMU returned Fatal (then the importer calls nothing more).
    pub fn is_fatal(&self) -> bool {
        self.fatal.load(Ordering::SeqCst)
    }

    /// Sets whether instances created from now on copy their log messages to stderr.
    pub fn set_echo(&self, on: bool) {
        self.echo.store(on, Ordering::Relaxed);
    }

    /// The variable named `name` (as [`ModelDescription::variable`], found by its name's
    /// hash).
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        let &i = self.by_name.get(name)?;
        self.description.variables().get(i)
    }

    /// The 1-based ModelStructure index of the variable named `name` (as
    /// [`ModelDescription::index_of`]).
    pub fn index_of(&self, name: &str) -> Option<u32> {
        u32::try_from(self.by_name.get(name)? + 1).ok()
    }

    /// The value reference and type family of the variable `name`; the error lists close names.
    pub fn value_reference(&self, name: &str) -> Result<(Vr, VarType), ImportError> {
        match self.variable(name) {
            Some(v) => {
                let kind = match v.kind {
                    VariableKind::Real(_) => VarType::Real,
                    VariableKind::Integer(_) => VarType::Integer,
                    VariableKind::Enumeration(_) => VarType::Enumeration,
                    VariableKind::Boolean(_) => VarType::Boolean,
                    VariableKind::String(_) => VarType::String,
                };
                Ok((v.value_reference, kind))
            }
            None => Err(ImportError::UnknownVariable {
                name: name.to_owned(),
                close: close_names(name, self.description.variables().iter().map(|v| &*v.name)),
            }),
        }
    }

    /// `file:///…/resources` of the unzipped directory, percent-encoded (FMI 2.0's
    /// `fmuResourceLocation`).
    pub fn resource_uri(&self) -> String {
        file_uri(&self.directory.join("resources"))
    }

    /// The unzipped directory's `resources/` as a native path ending in the separator
    /// (FMI 3.0's `resourcePath`).
    pub fn resource_path(&self) -> String {
        let mut path = self.directory.join("resources").display().to_string();
        path.push(std::path::MAIN_SEPARATOR);
        path
    }
}

/// The model description's entry in an FMU.
const DESCRIPTION: &str = "modelDescription.xml";

/// The most bytes of a `modelDescription.xml`, read whole: 256 MiB (the largest FMUs'
/// descriptions, of tens of thousands of variables, have some tens of MB).
pub const DESCRIPTION_LIMIT: Limit =
    Limit::new("a model description (modelDescription.xml)", 256 << 20);

/// The file `entry` of the FMU unzipped in (or being) `directory` (canonical), resolved;
/// `None` if it is absent or a directory (a FIFO or a device is returned, for its reader
/// to refuse by name). `Err` if it resolves outside `directory`: an unzipped FMU may hold
/// symlinks (a `.fmu` may not: `unzip` refuses them).
fn inside(fmu: &Path, directory: &Path, entry: &str) -> Result<Option<PathBuf>, ImportError> {
    let joined = directory.join(entry);
    if std::fs::symlink_metadata(&joined).is_err() {
        return Ok(None);
    }
    let refuse = |reason: String| ImportError::BadEntry {
        path: fmu.to_path_buf(),
        entry: entry.to_owned(),
        reason,
    };
    let resolved = std::fs::canonicalize(&joined)
        .map_err(|e| refuse(format!("cannot resolve (a dangling symbolic link?): {e}")))?;
    if !resolved.starts_with(directory) {
        return Err(refuse(format!(
            "is a symbolic link to {}, outside the FMU; the importer reads nothing outside it",
            resolved.display()
        )));
    }
    Ok((!resolved.is_dir()).then_some(resolved))
}

/// The bytes of `xml`, the model description of the FMU at `fmu`: a regular file of at
/// most [`DESCRIPTION_LIMIT`] (an unzipped FMU's may be a FIFO, a device or a sparse file
/// of gigabytes); the error names the FMU and the entry.
fn description_bytes(fmu: &Path, xml: &Path) -> Result<Vec<u8>, ImportError> {
    harness_base::input_file::read(xml, DESCRIPTION_LIMIT).map_err(|error| ImportError::BadEntry {
        path: fmu.to_path_buf(),
        entry: DESCRIPTION.to_owned(),
        reason: error.reason,
    })
}

/// The versions the importer runs.
const VERSIONS: [&str; 2] = ["2.0", "3.0"];

/// Parses `xml`, the model description of the FMU at `fmu`, and checks it: fmiVersion 2.0
/// or 3.0 and the rules of its version ([`validate`]).
fn read_description(fmu: &Path, xml: &Path) -> Result<ModelDescription, ImportError> {
    let version_error = |version| ImportError::UnsupportedFmiVersion {
        path: fmu.to_path_buf(),
        version,
    };
    let bytes = description_bytes(fmu, xml)?;
    match ModelDescription::from_bytes(&bytes) {
        Ok(description) if VERSIONS.contains(&description.fmi_version.trim()) => {
            validate(&description).map_err(|problems| ImportError::InvalidDescription {
                path: fmu.to_path_buf(),
                problems,
                fmi_version: description.fmi_version.trim().to_owned(),
            })?;
            Ok(description)
        }
        Ok(description) => Err(version_error(description.fmi_version)),
        Err(error) => match sniff_fmi_version(&bytes) {
            Some(version) if !VERSIONS.contains(&version.trim()) => Err(version_error(version)),
            _ => Err(ImportError::ModelDescription {
                message: format!("{}: {DESCRIPTION}: {error}", fmu.display()),
            }),
        },
    }
}

/// [`ModelDescription::validate`] for a 2.0 description, [`validate3::problems`] for a 3.0
/// one.
fn validate(description: &ModelDescription) -> Result<(), Vec<String>> {
    if description.fmi_version.trim() == "2.0" {
        return description.validate();
    }
    let problems = validate3::problems(description);
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

/// The first `fmiVersion="…"` attribute value in the document, if any (for error messages).
fn sniff_fmi_version(bytes: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(bytes);
    let start = text.find("fmiVersion")? + "fmiVersion".len();
    let rest = text[start..].trim_start().strip_prefix('=')?.trim_start();
    let quote = rest.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = &rest[1..];
    let end = value.find(quote)?;
    Some(value[..end].to_owned())
}

/// The `modelIdentifier` of `description`'s `<CoSimulation>`, else of its
/// `<ModelExchange>` (the FMU at `fmu`), which must be a C identifier.
fn model_identifier(fmu: &Path, description: &ModelDescription) -> Result<String, ImportError> {
    let model_identifier = match (&description.co_simulation, &description.model_exchange) {
        (Some(cs), _) => cs.model_identifier.clone(),
        (None, Some(me)) => me.model_identifier.clone(),
        (None, None) => {
            return Err(ImportError::NoCoSimulation {
                path: fmu.to_path_buf(),
            })
        }
    };
    if !is_c_identifier(&model_identifier) {
        return Err(ImportError::ModelDescription {
            message: format!(
                "{}: {DESCRIPTION}: modelIdentifier \"{model_identifier}\" is not a C identifier",
                fmu.display()
            ),
        });
    }
    Ok(model_identifier)
}

/// Each variable's position in the document, by name; of two of one name (which
/// `validate` refuses) the first, as [`ModelDescription::variable`] finds it.
fn by_name(description: &ModelDescription) -> HashMap<String, usize> {
    let mut index = HashMap::with_capacity(description.variables().len());
    for (i, v) in description.variables().iter().enumerate() {
        index.entry(v.name.clone()).or_insert(i);
    }
    index
}

/// Whether `name` is a C identifier (so it is also a safe file name).
fn is_c_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The names in `directory`, sorted; empty if it cannot be read.
fn list_dir(directory: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(directory)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Loads the binary at `path` (the `entry` of the FMU at `fmu`), resolving its own
/// dependencies now (`RTLD_NOW`).
fn load_library(fmu: &Path, entry: &str, path: &Path) -> Result<libloading::Library, ImportError> {
    let error = |e: libloading::Error| ImportError::LoadLibrary {
        path: fmu.to_path_buf(),
        entry: entry.to_owned(),
        // The loader names the file it loaded, which may be a deleted temporary one.
        message: e.to_string().replace(&path.display().to_string(), entry),
    };
    #[cfg(unix)]
    {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        // SAFETY: loading runs the FMU binary's initialisers; an FMU is trusted code, as it
        // must be for any of its functions to be called.
        unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) }
            .map(libloading::Library::from)
            .map_err(error)
    }
    #[cfg(not(unix))]
    {
        // SAFETY: as above.
        unsafe { libloading::Library::new(path) }.map_err(error)
    }
}

/// A `file:///…` URI of the absolute `path`, every byte but unreserved ones and `/` %-encoded.
fn file_uri(path: &Path) -> String {
    #[cfg(unix)]
    let bytes = {
        use std::os::unix::ffi::OsStrExt;
        path.as_os_str().as_bytes().to_vec()
    };
    #[cfg(not(unix))]
    let bytes = path.to_string_lossy().replace('\\', "/").into_bytes();
    let mut uri = String::from("file://");
    if bytes.first() != Some(&b'/') {
        uri.push('/');
    }
    for &b in &bytes {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/') {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thread_safety() {
        fn send_sync<T: Send + Sync>() {}
        fn send<T: Send>() {}
        send_sync::<Fmu>();
        send::<Instance<'static>>();
        send::<FmuState>();
    }

    #[test]
    fn uri_is_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/my fmu/résources")),
            "file:///tmp/my%20fmu/r%C3%A9sources"
        );
    }

    #[test]
    fn close_names_rank_by_distance() {
        let names = [
            "mtu.displacement",
            "muscle.b",
            "tendon.force",
            "tendon.forceIn",
        ];
        assert_eq!(
            close_names("mtu.displacment", names.into_iter()),
            vec!["mtu.displacement"]
        );
        assert_eq!(
            close_names("tendon.forcein", names.into_iter()),
            vec!["tendon.forceIn", "tendon.force"]
        );
        assert!(close_names("zzz", names.into_iter()).is_empty());
    }

    #[test]
    fn sniffs_the_version() {
        let xml = br#"<?xml version="1.0"?><fmiModelDescription fmiVersion = '1.0' x="y">"#;
        assert_eq!(sniff_fmi_version(xml).as_deref(), Some("1.0"));
        assert_eq!(sniff_fmi_version(b"<a/>"), None);
    }

    #[test]
    fn c_identifiers() {
        assert!(is_c_identifier("Achilles_2"));
        assert!(!is_c_identifier("../evil"));
        assert!(!is_c_identifier("2x"));
        assert!(!is_c_identifier(""));
    }
}
