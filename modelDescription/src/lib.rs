//! FMI 2.0 `modelDescription.xml` as Rust types, which FMI 3.0 descriptions are read into.
//!
//! The schema is declared once, with serde derive, so the same types write our FMU's XML
//! ([`ModelDescription::to_xml`]) and read any FMI 2.0 FMU's XML ([`ModelDescription::from_xml`],
//! [`ModelDescription::from_bytes`], [`ModelDescription::from_path`]). [`ModelDescription::validate`] adds the structural rules of
//! the standard that the XSD cannot express.
//!
//! An FMI 3.0 file reads into the same types (`fmi_version` "3.0", value references turned
//! into the 1-based indices, `instantiationToken` into `guid`, each `<Alias>` a variable on
//! the aliased value reference, the 3.0 element in [`ScalarVariable::fmi3_type`] and the
//! 3.0-only facts in [`ModelDescription::fmi3`]; a Binary variable as a String whose
//! `fmi3_type` says Binary; an array as one variable whose shape is in
//! [`Fmi3Facts::shapes`], a structural parameter as a parameter listed in
//! [`Fmi3Facts::structural_parameters`]); clocks and integers beyond `i32` are refused
//! with the variable's name.
//! Such a description is not written back ([`ModelDescription::to_xml`] writes 2.0 only).
//!
//! ```
//! use model_description::*;
//!
//! let md = ModelDescription {
//!     model_name: "Demo".into(),
//!     guid: "{00000000-0000-0000-0000-000000000000}".into(),
//!     co_simulation: Some(CoSimulation { model_identifier: "demo".into(), ..Default::default() }),
//!     model_variables: ModelVariables {
//!         variables: vec![ScalarVariable {
//!             name: "y".into(),
//!             value_reference: 0,
//!             causality: Some(Causality::Output),
//!             kind: VariableKind::Real(RealAttributes::default()),
//!             ..Default::default()
//!         }],
//!     },
//!     model_structure: ModelStructure {
//!         outputs: vec![Unknown::new(1)],
//!         // an output with (default) initial="calculated" is also an initial unknown
//!         initial_unknowns: vec![Unknown::new(1)],
//!         ..Default::default()
//!     },
//!     ..Default::default()
//! };
//! md.validate().unwrap();
//! let xml = md.to_xml().unwrap();
//! assert_eq!(ModelDescription::from_xml(&xml).unwrap(), md);
//! ```

mod dimensions;
mod error;
mod fmi3;
mod index;
mod read3;
mod types;
mod validate;
mod xml;

use std::path::Path;

pub use dimensions::{element_names, MAX_ARRAY_ELEMENTS};
pub use error::{Error, ErrorKind};
pub use types::*;

impl ModelDescription {
    /// The complete XML document (`<?xml ...?>` declaration, 2-space indentation); absent
    /// optional attributes are omitted. Fails on NaN or infinite floats, naming the variable.
    ///
    /// Does not run [`validate`](Self::validate); call it first to check the FMI rules.
    pub fn to_xml(&self) -> Result<String, Error> {
        xml::write(self)
    }

    /// Parse a model description; unknown elements and attributes are ignored, a UTF-8 BOM and
    /// CRLF line ends are accepted. The root must be `<fmiModelDescription>` with
    /// `fmiVersion` "2.0" or "3.0" (see the crate documentation for what 3.0 becomes).
    pub fn from_xml(xml: &str) -> Result<Self, Error> {
        xml::read(xml)
    }

    /// Parse a model description from the bytes of its file, as [`from_xml`](Self::from_xml)
    /// does: UTF-8, or ISO-8859-1 where the XML declaration says so. For callers that read
    /// the file themselves (within a size limit, say); the error names no file.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        xml::decode(bytes).and_then(|text| xml::read(&text))
    }

    /// Read and parse the file at `path`; the error message names the file. The file is
    /// read whole: a caller reading untrusted paths bounds the read itself and calls
    /// [`from_bytes`](Self::from_bytes).
    pub fn from_path(path: &Path) -> Result<Self, Error> {
        let bytes = std::fs::read(path).map_err(|e| {
            Error::new(
                ErrorKind::Io,
                format!("cannot read {}: {e}", path.display()),
            )
        })?;
        Self::from_bytes(&bytes).map_err(|e| e.context(path.display()))
    }

    /// All variables, in document order (the ModelStructure index of `variables()[i]` is `i + 1`).
    pub fn variables(&self) -> &[ScalarVariable] {
        &self.model_variables.variables
    }

    /// The variable named `name` (the first, were names repeated), found through the index
    /// built when the description was read.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        let i = self.variable_index.position(self.variables(), name)?;
        self.variables().get(i)
    }

    /// The unit of a Real variable: its own `unit`, else its declared type's; `None` for
    /// other types and unit-less variables.
    pub fn unit_of<'a>(&'a self, variable: &'a ScalarVariable) -> Option<&'a str> {
        let VariableKind::Real(real) = &variable.kind else {
            return None;
        };
        real.unit.as_deref().or_else(|| {
            let declared = real.declared_type.as_deref()?;
            self.type_definitions
                .iter()
                .flat_map(|t| &t.simple_types)
                .find(|t| t.name == declared)
                .and_then(|t| match &t.kind {
                    SimpleTypeKind::Real(r) => r.unit.as_deref(),
                    _ => None,
                })
        })
    }

    /// The first variable (in document order) with value reference `vr` of base type `base`
    /// (`BaseType::Integer` also finds Enumeration variables). Value references are unique
    /// only per base type, and aliases share one, hence "first".
    pub fn variable_by_reference(&self, base: BaseType, vr: u32) -> Option<&ScalarVariable> {
        self.variables()
            .iter()
            .find(|v| v.value_reference == vr && v.kind.base_type() == base)
    }

    /// The 1-based ModelStructure index of the variable named `name`.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        let i = self.variable_index.position(self.variables(), name)?;
        u32::try_from(i + 1).ok()
    }

    /// The variable at 1-based ModelStructure `index`.
    pub fn variable_at(&self, index: u32) -> Option<&ScalarVariable> {
        let i = usize::try_from(index).ok()?.checked_sub(1)?;
        self.variables().get(i)
    }

    /// The continuous states, as (state, derivative) pairs in the order of
    /// `<ModelStructure><Derivatives>`; `Err` names a derivative that is not a Real
    /// with a `derivative` attribute pointing at a variable.
    pub fn continuous_states(&self) -> Result<Vec<(&ScalarVariable, &ScalarVariable)>, String> {
        self.model_structure
            .derivatives
            .iter()
            .map(|unknown| {
                let derivative = self
                    .variable_at(unknown.index)
                    .ok_or_else(|| format!("Derivatives: no variable {}", unknown.index))?;
                let state = match &derivative.kind {
                    VariableKind::Real(real) => real.derivative.and_then(|i| self.variable_at(i)),
                    _ => None,
                }
                .ok_or_else(|| format!("{} is the derivative of no variable", derivative.name))?;
                Ok((state, derivative))
            })
            .collect()
    }

    /// Check the FMI 2.0 rules the XSD cannot express; `Err` lists every problem, each naming
    /// the variable or element concerned.
    ///
    /// Checked: fmiVersion is "2.0"; variableNamingConvention; ModelExchange or CoSimulation
    /// present with a modelIdentifier; floats finite; unit and type names unique; variable
    /// names unique; causality/variability combination allowed, and `continuous` only for
    /// Real; `initial` allowed for the combination; `start` present for parameters, inputs and
    /// initial exact/approx, absent for initial calculated and the independent variable;
    /// declaredType defined and of the variable's kind; unit defined, displayUnit defined
    /// within that unit (the declared type's unit when the variable has none); min <= start
    /// <= max; `derivative` refers to a Real variable; ModelStructure indices and dependencies
    /// in range, no duplicates, dependenciesKind matching dependencies; Outputs exactly the
    /// causality="output" variables; Derivatives are Reals with `derivative`; InitialUnknowns
    /// exactly the set the standard prescribes.
    pub fn validate(&self) -> Result<(), Vec<String>> {
        let problems = validate::problems(self);
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }
}
