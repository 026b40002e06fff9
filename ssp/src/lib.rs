//! The Modelica Association's System Structure and Parameterization (SSP 1.0) format: a
//! system of FMUs, their connections and their parameter values.
//!
//! [`Ssp::open`] takes an `.ssp` archive (unzipped within the importer's [`UnzipLimits`],
//! with the same refusals as a `.fmu`, each `.fmu` in it unzipped in place as a folder so
//! that no FMU is extracted twice) or an unpacked folder, and reads its
//! `SystemStructure.ssd` into a [`SystemStructure`]: the components (FMUs), their connectors,
//! the connections between them (with `ssc:LinearTransformation`s) and the parameter values
//! (`ssd:ParameterBindings` with inline `ssv:ParameterSet`s or `.ssv` files).
//!
//! What is read, and what is refused with an error naming the file, line, element and
//! attribute: one flat `ssd:System` of `ssd:Component`s of type
//! `application/x-fmu-sharedlibrary` whose sources lie inside the SSP; connections between
//! their connectors (connections to the system's own connectors are refused, since nothing
//! outside the system could feed them); parameter sets of Real, Integer, Boolean, String and
//! Enumeration values. Nested systems, signal dictionaries, parameter mappings and the
//! Boolean/Integer/Enumeration mapping transformations are refused as not supported.
//!
//! Units: `ssd:Units` and each parameter set's `ssv:Units` are read ([`units`]); a
//! connector's `ssc:Real/@unit` is resolved against the SSD's, an `ssv:Real/@unit` against
//! its own file's (an inline set's own, else the SSD's). A name without a definition is kept
//! as such: the master refuses it unless the FMU's unit has the same name.
//!
//! Names follow SSP 1.0 §5.6: a binding on the system names `component.variable`, a binding
//! on a component names the component's `variable`; a binding's `prefix` is prepended to
//! every name of its set. A later binding overrides an earlier one, and the system's
//! bindings override the components' own.

mod ssd;
pub mod units;
pub mod xml;

pub use ssd::{
    Component, Connection, Connector, ConnectorKind, DefaultExperiment, Endpoint, Implementation,
    LinearTransformation, Parameter, ParameterBinding, ParameterValue, System, SystemStructure,
};

use fmi_importer::UnzipLimits;
use harness_base::input_file::Limit;
use std::fmt;
use std::path::{Component as PathComponent, Path, PathBuf};
use tempfile::TempDir;

/// The SSD's file name inside the archive or folder (SSP 1.0 §3).
pub const SSD_FILE: &str = "SystemStructure.ssd";

/// The most bytes of the SSD, read whole: 64 MiB (an SSD of a hundred FMUs is some 100 KB).
pub const SSD_LIMIT: Limit = Limit::new("an SSD (SystemStructure.ssd)", 64 << 20);
/// The most bytes of a parameter-value file (`.ssv`), read whole: 64 MiB.
pub const SSV_LIMIT: Limit = Limit::new("a parameter-value file (.ssv)", 64 << 20);

/// The XML namespaces of SSP 1.0.
pub mod namespace {
    /// `ssd:` System Structure Description.
    pub const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
    /// `ssc:` common types (connector types, transformations).
    pub const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
    /// `ssv:` parameter values.
    pub const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
}

/// What is wrong with an SSP, and where: the file (as the user named it, or the entry of
/// the archive), the line, and the message (which names the element and attribute).
#[derive(Debug, Clone, PartialEq)]
pub struct SspError {
    /// The `.ssp`, the folder, or `<ssp>/<entry>`.
    pub file: String,
    /// 1-based line in that file, when the error is in one of its elements.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl SspError {
    /// An error at `line` of `file`.
    pub fn at(file: &str, line: usize, message: String) -> SspError {
        SspError {
            file: file.to_owned(),
            line: Some(line),
            message,
        }
    }

    /// An error about `file` as a whole.
    pub fn file(file: &str, message: String) -> SspError {
        SspError {
            file: file.to_owned(),
            line: None,
            message,
        }
    }
}

impl fmt::Display for SspError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for SspError {}

/// An opened SSP: its system structure and the folder its resources are read from.
#[derive(Debug)]
pub struct Ssp {
    /// The `.ssp` archive or folder, as the user named it.
    pub path: PathBuf,
    /// The system structure read from `SystemStructure.ssd`.
    pub structure: SystemStructure,
    root: PathBuf,
    /// The unzipped archive, removed when the `Ssp` is dropped.
    _unzipped: Option<TempDir>,
}

impl Ssp {
    /// Opens the `.ssp` archive or unpacked folder at `path` and reads its system structure
    /// and parameter sets.
    pub fn open(path: &Path) -> Result<Ssp, SspError> {
        let shown = path.display().to_string();
        let metadata = std::fs::metadata(path)
            .map_err(|e| SspError::file(&shown, format!("cannot open: {e}")))?;
        let unzipped = if metadata.is_dir() {
            None
        } else {
            let limits = UnzipLimits::default();
            Some(
                fmi_importer::unzip_system(path, &limits, Some(SSD_FILE))
                    .map_err(|e| SspError::file(&shown, without_path(&e.to_string(), &shown)))?,
            )
        };
        let root = unzipped.as_ref().map_or(path, |d| d.path()).to_path_buf();
        let mut ssp = Ssp {
            path: path.to_path_buf(),
            structure: SystemStructure::default(),
            root,
            _unzipped: unzipped,
        };
        let text = ssp.read_resource(SSD_FILE, None)?;
        ssp.structure = ssd::read(&text, &ssp.entry_name(SSD_FILE), &|source, at| {
            ssp.read_resource(source, Some(at))
        })?;
        Ok(ssp)
    }

    /// The file `source` (a relative URI from the SSD, e.g. `resources/Achilles.fmu`) inside
    /// the SSP; `at` names the element that refers to it, for errors.
    pub fn resource(&self, source: &str, at: Option<(&str, usize)>) -> Result<PathBuf, SspError> {
        let error = |message: String| match at {
            Some((file, line)) => SspError::at(file, line, message),
            None => SspError::file(&self.path.display().to_string(), message),
        };
        let relative = relative_path(source).map_err(&error)?;
        let path = self.root.join(&relative);
        // An unpacked folder may hold symlinks: the resource must resolve inside it.
        let resolved = path.canonicalize().map_err(|e| {
            let why = if e.kind() == std::io::ErrorKind::NotFound {
                "no such file".to_owned()
            } else {
                format!("cannot read it ({e})")
            };
            error(format!(
                "source=\"{source}\": {why} in {}",
                self.path.display()
            ))
        })?;
        let root = self
            .root
            .canonicalize()
            .map_err(|e| error(format!("cannot read {}: {e}", self.path.display())))?;
        if !resolved.starts_with(&root) {
            return Err(error(format!(
                "source=\"{source}\" resolves outside {}",
                self.path.display()
            )));
        }
        Ok(resolved)
    }

    /// `<ssp>/<entry>`, as errors name a file of the SSP.
    pub fn entry_name(&self, entry: &str) -> String {
        format!("{}/{entry}", self.path.display())
    }

    fn read_resource(&self, source: &str, at: Option<(&str, usize)>) -> Result<String, SspError> {
        let path = self.resource(source, at)?;
        let name = self.entry_name(source);
        let limit = if source == SSD_FILE {
            SSD_LIMIT
        } else {
            SSV_LIMIT
        };
        let bytes = harness_base::input_file::read(&path, limit)
            .map_err(|e| SspError::file(&name, e.reason))?;
        String::from_utf8(bytes).map_err(|e| SspError::file(&name, format!("not UTF-8 text: {e}")))
    }
}

/// `source` as a path relative to the SSP's root: a relative URI without `..`, a scheme or a
/// query (SSP 1.0 §2.3 allows only relative URIs for resources inside the SSP).
fn relative_path(source: &str) -> Result<PathBuf, String> {
    let refuse = |why: &str| Err(format!("source=\"{source}\": {why}"));
    if source.is_empty() {
        return refuse("empty");
    }
    if source.contains(':') {
        return refuse("only a relative URI to a file inside the SSP is supported");
    }
    if source.contains(['?', '#', '\\']) || source.chars().any(char::is_control) {
        return refuse("not a plain relative path");
    }
    let path = Path::new(source);
    let mut relative = PathBuf::new();
    for part in path.components() {
        match part {
            PathComponent::Normal(p) => relative.push(p),
            PathComponent::CurDir => {}
            _ => return refuse("must stay inside the SSP (no absolute path, no '..')"),
        }
    }
    if relative.as_os_str().is_empty() {
        return refuse("names no file");
    }
    Ok(relative)
}

/// The importer's message about `path` without its leading `path: `.
fn without_path(message: &str, path: &str) -> String {
    message
        .strip_prefix(path)
        .and_then(|m| m.strip_prefix(": "))
        .unwrap_or(message)
        .to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_stay_inside() {
        assert_eq!(
            relative_path("resources/A.fmu").unwrap(),
            PathBuf::from("resources/A.fmu")
        );
        assert_eq!(relative_path("./A.fmu").unwrap(), PathBuf::from("A.fmu"));
        for bad in [
            "",
            "/etc/passwd",
            "../A.fmu",
            "a/../../b",
            "file:///A.fmu",
            "http://x/A.fmu",
            "a\\b",
            ".",
        ] {
            assert!(relative_path(bad).is_err(), "{bad}");
        }
    }
}
