//! The functions an FMU binary was resolved to: one FMI version's three sets (those every
//! binary has, Co-Simulation's, Model Exchange's), the last two only for the interfaces
//! the model description declares, so that an ME-only binary loads without `fmi2DoStep`.

use crate::raw::{self, v3};
use crate::{error, logger, ImportError, Vr};
use model_description::{Fmi3Type, ModelDescription, VariableKind};
use std::collections::HashMap;
use std::path::Path;

/// The FMI version of a loaded FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FmiVersion {
    /// FMI 2.0.
    V2,
    /// FMI 3.0.
    V3,
}

impl FmiVersion {
    /// The prefix of the version's function names, `"fmi2"` or `"fmi3"`.
    pub fn prefix(self) -> &'static str {
        match self {
            Self::V2 => "fmi2",
            Self::V3 => "fmi3",
        }
    }

    /// The version's `DoStep` function, as messages name it.
    pub fn do_step(self) -> &'static str {
        match self {
            Self::V2 => "fmi2DoStep",
            Self::V3 => "fmi3DoStep",
        }
    }
}

/// FMI 2.0's functions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct V2 {
    pub(crate) common: raw::Functions,
    pub(crate) co_simulation: Option<raw::CoSimulationFunctions>,
    pub(crate) model_exchange: Option<raw::ModelExchangeFunctions>,
}

/// FMI 3.0's functions, and each value reference's 3.0 type (3.0 has one getter and setter
/// per type where the importer's API has 2.0's four families).
#[derive(Debug)]
pub(crate) struct V3 {
    pub(crate) common: v3::Functions,
    pub(crate) co_simulation: Option<v3::CoSimulationFunctions>,
    pub(crate) model_exchange: Option<v3::ModelExchangeFunctions>,
    pub(crate) typing: Typing,
}

/// Each value reference's 3.0 type.
#[derive(Debug)]
pub(crate) struct Typing {
    types: HashMap<Vr, Fmi3Type>,
    /// The number of values of each array variable (FMI 3.0 gets and sets an array as
    /// one value reference with all its values, row-major); a scalar is not listed.
    sizes: HashMap<Vr, usize>,
    /// No Real variable is a Float32: `set_real`/`get_real` are one `fmi3*Float64` call.
    pub(crate) all_float64: bool,
    /// Every Integer variable is an Int32 (no enumeration, an Int64 in 3.0): one call.
    pub(crate) all_int32: bool,
}

impl Typing {
    /// The 3.0 type of the variable on `vr` (`None`: no such variable).
    pub(crate) fn type_of(&self, vr: Vr) -> Option<Fmi3Type> {
        self.types.get(&vr).copied()
    }

    /// The number of values of the variable on `vr` (1 unless an array).
    pub(crate) fn size_of(&self, vr: Vr) -> usize {
        self.sizes.get(&vr).copied().unwrap_or(1)
    }

    /// The number of values of the variables on `vrs` together: `nValues` of a call.
    pub(crate) fn values_of(&self, vrs: &[Vr]) -> usize {
        if self.sizes.is_empty() {
            return vrs.len();
        }
        vrs.iter().map(|&vr| self.size_of(vr)).sum()
    }
}

/// The resolved functions of either version.
#[derive(Debug)]
pub(crate) enum Api {
    V2(V2),
    V3(V3),
}

impl Api {
    pub(crate) fn version(&self) -> FmiVersion {
        match self {
            Self::V2(_) => FmiVersion::V2,
            Self::V3(_) => FmiVersion::V3,
        }
    }

    /// Whether the interface's functions were resolved (the description declares it).
    pub(crate) fn has_co_simulation(&self) -> bool {
        match self {
            Self::V2(f) => f.co_simulation.is_some(),
            Self::V3(f) => f.co_simulation.is_some(),
        }
    }

    /// Whether Model Exchange's functions were resolved.
    pub(crate) fn has_model_exchange(&self) -> bool {
        match self {
            Self::V2(f) => f.model_exchange.is_some(),
            Self::V3(f) => f.model_exchange.is_some(),
        }
    }
}

/// The FMI functions of `library` (the entry `binary.1` of the FMU at `binary.0`) for
/// `description`'s version and interfaces; `Err` names every function it lacks, or a
/// `GetVersion` (or `fmi2GetTypesPlatform`) that returns another version.
pub(crate) fn load(
    binary: (&Path, &str),
    library: &libloading::Library,
    description: &ModelDescription,
) -> Result<Api, ImportError> {
    let (cs, me) = (
        description.co_simulation.is_some(),
        description.model_exchange.is_some(),
    );
    let mut missing = Vec::new();
    let api = if description.fmi_version.trim() == "3.0" {
        // SAFETY: an FMI 3.0 binary exports its fmi3 functions with the standard's
        // signatures, which `raw::v3` declares.
        let (common, co, model) = unsafe {
            (
                gather(&mut missing, v3::Functions::load(library)),
                gather_if(cs, &mut missing, || {
                    v3::CoSimulationFunctions::load(library)
                }),
                gather_if(me, &mut missing, || {
                    v3::ModelExchangeFunctions::load(library)
                }),
            )
        };
        common.map(|common| {
            Api::V3(V3 {
                common,
                co_simulation: co,
                model_exchange: model,
                typing: typing(description),
            })
        })
    } else {
        // SAFETY: as above, for FMI 2.0 and `raw`.
        let (common, co, model) = unsafe {
            (
                gather(&mut missing, raw::Functions::load(library)),
                gather_if(cs, &mut missing, || {
                    raw::CoSimulationFunctions::load(library)
                }),
                gather_if(me, &mut missing, || {
                    raw::ModelExchangeFunctions::load(library)
                }),
            )
        };
        common.map(|common| {
            Api::V2(V2 {
                common,
                co_simulation: co,
                model_exchange: model,
            })
        })
    };
    let api = match api {
        Some(api) if missing.is_empty() => api,
        _ => {
            return Err(ImportError::MissingSymbols {
                path: binary.0.to_path_buf(),
                entry: binary.1.to_owned(),
                symbols: missing,
            })
        }
    };
    check_versions(binary, &api)?;
    Ok(api)
}

/// The loaded set, or `None` with the names it lacks added to `missing`.
fn gather<T>(missing: &mut Vec<&'static str>, loaded: Result<T, Vec<&'static str>>) -> Option<T> {
    loaded.map_err(|names| missing.extend(names)).ok()
}

/// [`gather`] of `load()` if the interface is `declared`, else `None`.
fn gather_if<T>(
    declared: bool,
    missing: &mut Vec<&'static str>,
    load: impl FnOnce() -> Result<T, Vec<&'static str>>,
) -> Option<T> {
    if declared {
        gather(missing, load())
    } else {
        None
    }
}

/// The 3.0 type of each value reference of `description`.
fn typing(description: &ModelDescription) -> Typing {
    let mut types = HashMap::with_capacity(description.variables().len());
    let mut sizes = HashMap::new();
    let (mut all_float64, mut all_int32) = (true, true);
    for v in description.variables() {
        let Some(t) = v.fmi3_type else { continue };
        types.insert(v.value_reference, t);
        if description.shape(v.value_reference).is_some() {
            sizes.insert(v.value_reference, description.elements(v.value_reference));
        }
        match (&v.kind, t) {
            (VariableKind::Real(_), Fmi3Type::Float64) => {}
            (VariableKind::Real(_), _) => all_float64 = false,
            (VariableKind::Integer(_), Fmi3Type::Int32) => {}
            (VariableKind::Integer(_) | VariableKind::Enumeration(_), _) => all_int32 = false,
            _ => {}
        }
    }
    Typing {
        types,
        sizes,
        all_float64,
        all_int32,
    }
}

/// `Err` unless `fmi2GetVersion` (or `fmi3GetVersion`) and `fmi2GetTypesPlatform` of
/// `binary` return what the standard requires ([`error::expected_return`]).
fn check_versions(binary: (&Path, &str), api: &Api) -> Result<(), ImportError> {
    match api {
        Api::V2(f) => {
            check_string(binary, "fmi2GetVersion", f.common.fmi2GetVersion)?;
            check_string(
                binary,
                "fmi2GetTypesPlatform",
                f.common.fmi2GetTypesPlatform,
            )
        }
        Api::V3(f) => check_string(binary, "fmi3GetVersion", f.common.fmi3GetVersion),
    }
}

/// `Err` unless `function()` of `binary` (the FMU and the entry) returns the string the
/// standard requires ([`error::expected_return`]).
fn check_string(
    binary: (&Path, &str),
    function: &'static str,
    f: unsafe extern "C" fn() -> *const std::ffi::c_char,
) -> Result<(), ImportError> {
    let expected = error::expected_return(function);
    // SAFETY: an FMI function without arguments returning a static C string or NULL.
    let found = unsafe {
        let p = f();
        (!p.is_null()).then(|| logger::text(p))
    };
    if found.as_deref() == Some(expected) {
        Ok(())
    } else {
        Err(ImportError::WrongVersion {
            path: binary.0.to_path_buf(),
            entry: binary.1.to_owned(),
            function,
            found,
        })
    }
}
