//! What an FMI 3.0 description holds beyond the 2.0 types it is read into.
//!
//! A 3.0 file is read into the same [`ModelDescription`](crate::ModelDescription) as a 2.0
//! one (value references turned into 1-based ModelStructure indices, `instantiationToken`
//! into `guid`), so callers do not fork on the version; the facts here are the ones a 3.0
//! importer needs and 2.0 has no place for.

use std::collections::BTreeMap;

use crate::types::Unknown;
use crate::ModelDescription;

/// The FMI 3.0 element a variable was declared with: it selects the `fmi3Get*`/`fmi3Set*`
/// function family (3.0 has one per type, where 2.0 has Real/Integer/Boolean/String).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fmi3Type {
    /// `<Float64>`, read as `Real`.
    Float64,
    /// `<Float32>`, read as `Real`.
    Float32,
    /// `<Int8>`, read as `Integer`.
    Int8,
    /// `<UInt8>`, read as `Integer`.
    UInt8,
    /// `<Int16>`, read as `Integer`.
    Int16,
    /// `<UInt16>`, read as `Integer`.
    UInt16,
    /// `<Int32>`, read as `Integer`.
    Int32,
    /// `<UInt32>`, read as `Integer` (attribute values beyond `i32` are refused).
    UInt32,
    /// `<Int64>`, read as `Integer` (attribute values beyond `i32` are refused).
    Int64,
    /// `<UInt64>`, read as `Integer` (attribute values beyond `i32` are refused).
    UInt64,
    /// `<Boolean>`.
    Boolean,
    /// `<String>`.
    String,
    /// `<Enumeration>` (accessed with `fmi3GetInt64`/`fmi3SetInt64`).
    Enumeration,
    /// `<Binary>`, read as `String` (its `<Start value>` the hex text): a master that
    /// cannot set or read bytes leaves it at its start, as fmpy does.
    Binary,
}

impl Fmi3Type {
    /// The XML element name, e.g. `"Float64"`.
    pub fn element_name(self) -> &'static str {
        match self {
            Self::Float64 => "Float64",
            Self::Float32 => "Float32",
            Self::Int8 => "Int8",
            Self::UInt8 => "UInt8",
            Self::Int16 => "Int16",
            Self::UInt16 => "UInt16",
            Self::Int32 => "Int32",
            Self::UInt32 => "UInt32",
            Self::Int64 => "Int64",
            Self::UInt64 => "UInt64",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration => "Enumeration",
            Self::Binary => "Binary",
        }
    }

    /// The smallest and largest value of an integer type (`None` for the others).
    pub fn integer_range(self) -> Option<(i128, i128)> {
        Some(match self {
            Self::Int8 => (i8::MIN.into(), i8::MAX.into()),
            Self::UInt8 => (0, u8::MAX.into()),
            Self::Int16 => (i16::MIN.into(), i16::MAX.into()),
            Self::UInt16 => (0, u16::MAX.into()),
            Self::Int32 => (i32::MIN.into(), i32::MAX.into()),
            Self::UInt32 => (0, u32::MAX.into()),
            Self::Int64 | Self::Enumeration => (i64::MIN.into(), i64::MAX.into()),
            Self::UInt64 => (0, u64::MAX.into()),
            _ => return None,
        })
    }
}

/// The 3.0-only content of a description read from an FMI 3.0 file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fmi3Facts {
    /// `<ModelStructure><EventIndicator>` in document order, by 1-based variable index
    /// (3.0 names its event indicators; their count is also `number_of_event_indicators`).
    pub event_indicators: Vec<Unknown>,
    /// The shape of each array variable (`<Dimension>`s resolved, row-major), by value
    /// reference; a scalar has none.
    pub shapes: BTreeMap<u32, Vec<usize>>,
    /// The value references of the structural parameters (read as parameters; their
    /// starts size the arrays).
    pub structural_parameters: Vec<u32>,
    /// The 3.0 attributes of `<ModelExchange>`, if present.
    pub model_exchange: Option<Fmi3ModelExchange>,
    /// The 3.0 attributes of `<CoSimulation>`, if present.
    pub co_simulation: Option<Fmi3CoSimulation>,
}

/// `<ModelExchange>` attributes that 2.0 lacks (`needsCompletedIntegratorStep` is read
/// into 2.0's `completedIntegratorStepNotNeeded`, negated).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fmi3ModelExchange {
    /// `@providesEvaluateDiscreteStates`.
    pub provides_evaluate_discrete_states: Option<bool>,
}

/// `<CoSimulation>` attributes that 2.0 lacks.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fmi3CoSimulation {
    /// `@hasEventMode`: the FMU can enter Event Mode between steps.
    pub has_event_mode: Option<bool>,
    /// `@providesIntermediateUpdate`.
    pub provides_intermediate_update: Option<bool>,
    /// `@mightReturnEarlyFromDoStep`.
    pub might_return_early_from_do_step: Option<bool>,
    /// `@canReturnEarlyAfterIntermediateUpdate`.
    pub can_return_early_after_intermediate_update: Option<bool>,
    /// `@fixedInternalStepSize` in seconds.
    pub fixed_internal_step_size: Option<f64>,
    /// `@recommendedIntermediateInputSmoothness`.
    pub recommended_intermediate_input_smoothness: Option<i32>,
    /// `@providesEvaluateDiscreteStates`.
    pub provides_evaluate_discrete_states: Option<bool>,
}

impl ModelDescription {
    /// The shape of the array variable on `vr` (`None`: a scalar, or a 2.0 description).
    pub fn shape(&self, vr: u32) -> Option<&[usize]> {
        self.fmi3.as_ref()?.shapes.get(&vr).map(Vec::as_slice)
    }

    /// The number of values of the variable on `vr`: its elements if an array, else 1.
    pub fn elements(&self, vr: u32) -> usize {
        self.shape(vr).map_or(1, |shape| shape.iter().product())
    }

    /// The variable on `vr` is an FMI 3.0 structural parameter.
    pub fn is_structural_parameter(&self, vr: u32) -> bool {
        self.fmi3
            .as_ref()
            .is_some_and(|f| f.structural_parameters.contains(&vr))
    }
}
