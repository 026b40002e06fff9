//! The FMI 2.0 `modelDescription.xml` schema as serde types.
//!
//! Mapping conventions (quick-xml serde):
//! - a field renamed `@name` is the XML attribute `name`; every other field is a child element;
//! - every optional attribute carries `skip_serializing_if = "Option::is_none"`, because
//!   quick-xml would otherwise write `None` as an empty attribute (`name=""`);
//! - attributes are declared before child elements, and child elements in the order the
//!   FMI 2.0 XSD requires, because the serializer writes fields in declaration order;
//! - elements and attributes that are not modelled (e.g. `<VendorAnnotations>`, `<Annotations>`)
//!   are skipped on read and never written.

use serde::{Deserialize, Serialize};

pub use crate::fmi3::{Fmi3CoSimulation, Fmi3Facts, Fmi3ModelExchange, Fmi3Type};
use crate::index::Named;
pub use crate::index::VariableIndex;

/// The root element `<fmiModelDescription>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    /// `@fmiVersion`, always `"2.0"` for this schema.
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// `@modelName`.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// `@guid`, the fingerprint checked by `fmi2Instantiate`.
    #[serde(rename = "@guid")]
    pub guid: String,
    /// `@description`.
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `@author`.
    #[serde(rename = "@author", skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    /// `@version` of the model.
    #[serde(rename = "@version", skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    /// `@copyright`.
    #[serde(rename = "@copyright", skip_serializing_if = "Option::is_none")]
    pub copyright: Option<String>,
    /// `@license`.
    #[serde(rename = "@license", skip_serializing_if = "Option::is_none")]
    pub license: Option<String>,
    /// `@generationTool`.
    #[serde(rename = "@generationTool", skip_serializing_if = "Option::is_none")]
    pub generation_tool: Option<String>,
    /// `@generationDateAndTime` (xs:dateTime, e.g. `2024-01-31T12:00:00Z`).
    #[serde(
        rename = "@generationDateAndTime",
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_date_and_time: Option<String>,
    /// `@variableNamingConvention`: `"flat"` (default) or `"structured"`.
    #[serde(
        rename = "@variableNamingConvention",
        skip_serializing_if = "Option::is_none"
    )]
    pub variable_naming_convention: Option<String>,
    /// `@numberOfEventIndicators`.
    #[serde(
        rename = "@numberOfEventIndicators",
        skip_serializing_if = "Option::is_none"
    )]
    pub number_of_event_indicators: Option<u32>,
    /// `<ModelExchange>`: present if the FMU supports Model Exchange.
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    pub model_exchange: Option<ModelExchange>,
    /// `<CoSimulation>`: present if the FMU supports Co-Simulation.
    #[serde(rename = "CoSimulation", skip_serializing_if = "Option::is_none")]
    pub co_simulation: Option<CoSimulation>,
    /// `<UnitDefinitions>`.
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    pub unit_definitions: Option<UnitDefinitions>,
    /// `<TypeDefinitions>`.
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    pub type_definitions: Option<TypeDefinitions>,
    /// `<LogCategories>`.
    #[serde(rename = "LogCategories", skip_serializing_if = "Option::is_none")]
    pub log_categories: Option<LogCategories>,
    /// `<DefaultExperiment>`.
    #[serde(rename = "DefaultExperiment", skip_serializing_if = "Option::is_none")]
    pub default_experiment: Option<DefaultExperiment>,
    /// `<ModelVariables>`.
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    /// `<ModelStructure>`.
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
    /// What an FMI 3.0 description says beyond the 2.0 schema (`None` for 2.0): read from
    /// a 3.0 file, never written.
    #[serde(skip)]
    pub fmi3: Option<Fmi3Facts>,
    /// The variables by name, built when the description is read (empty for one built in
    /// code, whose lookups scan); not part of the XML, and equal in every description.
    #[serde(skip)]
    pub variable_index: VariableIndex,
}

impl Default for ModelDescription {
    /// An empty description with `fmi_version` already set to `"2.0"`.
    fn default() -> Self {
        Self {
            fmi_version: "2.0".to_owned(),
            model_name: String::new(),
            guid: String::new(),
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: None,
            generation_date_and_time: None,
            variable_naming_convention: None,
            number_of_event_indicators: None,
            model_exchange: None,
            co_simulation: None,
            unit_definitions: None,
            type_definitions: None,
            log_categories: None,
            default_experiment: None,
            model_variables: ModelVariables::default(),
            model_structure: ModelStructure::default(),
            fmi3: None,
            variable_index: VariableIndex::default(),
        }
    }
}

/// `<ModelExchange>`: the Model Exchange interface and its capability flags.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelExchange {
    /// `@modelIdentifier`: the shared library's base name and C function prefix.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// `@needsExecutionTool`.
    #[serde(
        rename = "@needsExecutionTool",
        skip_serializing_if = "Option::is_none"
    )]
    pub needs_execution_tool: Option<bool>,
    /// `@completedIntegratorStepNotNeeded`.
    #[serde(
        rename = "@completedIntegratorStepNotNeeded",
        skip_serializing_if = "Option::is_none"
    )]
    pub completed_integrator_step_not_needed: Option<bool>,
    /// `@canBeInstantiatedOnlyOncePerProcess`.
    #[serde(
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    /// `@canNotUseMemoryManagementFunctions`.
    #[serde(
        rename = "@canNotUseMemoryManagementFunctions",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_not_use_memory_management_functions: Option<bool>,
    /// `@canGetAndSetFMUstate`.
    #[serde(
        rename = "@canGetAndSetFMUstate",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    /// `@canSerializeFMUstate`.
    #[serde(
        rename = "@canSerializeFMUstate",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    /// `@providesDirectionalDerivative`.
    #[serde(
        rename = "@providesDirectionalDerivative",
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivative: Option<bool>,
    /// `<SourceFiles>`.
    #[serde(rename = "SourceFiles", skip_serializing_if = "Option::is_none")]
    pub source_files: Option<SourceFiles>,
}

/// `<CoSimulation>`: the Co-Simulation interface and its capability flags.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CoSimulation {
    /// `@modelIdentifier`: the shared library's base name and C function prefix.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// `@needsExecutionTool`.
    #[serde(
        rename = "@needsExecutionTool",
        skip_serializing_if = "Option::is_none"
    )]
    pub needs_execution_tool: Option<bool>,
    /// `@canHandleVariableCommunicationStepSize`.
    #[serde(
        rename = "@canHandleVariableCommunicationStepSize",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_handle_variable_communication_step_size: Option<bool>,
    /// `@canInterpolateInputs`.
    #[serde(
        rename = "@canInterpolateInputs",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_interpolate_inputs: Option<bool>,
    /// `@maxOutputDerivativeOrder`.
    #[serde(
        rename = "@maxOutputDerivativeOrder",
        skip_serializing_if = "Option::is_none"
    )]
    pub max_output_derivative_order: Option<u32>,
    /// `@canRunAsynchronuously` (sic: the standard's spelling).
    #[serde(
        rename = "@canRunAsynchronuously",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_run_asynchronuously: Option<bool>,
    /// `@canBeInstantiatedOnlyOncePerProcess`.
    #[serde(
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    /// `@canNotUseMemoryManagementFunctions`.
    #[serde(
        rename = "@canNotUseMemoryManagementFunctions",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_not_use_memory_management_functions: Option<bool>,
    /// `@canGetAndSetFMUstate`.
    #[serde(
        rename = "@canGetAndSetFMUstate",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    /// `@canSerializeFMUstate`.
    #[serde(
        rename = "@canSerializeFMUstate",
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    /// `@providesDirectionalDerivative`.
    #[serde(
        rename = "@providesDirectionalDerivative",
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivative: Option<bool>,
    /// `<SourceFiles>`.
    #[serde(rename = "SourceFiles", skip_serializing_if = "Option::is_none")]
    pub source_files: Option<SourceFiles>,
}

/// `<SourceFiles>`: the C sources shipped in the FMU's `sources/` folder.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SourceFiles {
    /// `<File>` elements (the XSD requires at least one).
    #[serde(rename = "File", default)]
    pub files: Vec<SourceFile>,
}

/// `<File name=".."/>` inside `<SourceFiles>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SourceFile {
    /// `@name`: path relative to `sources/`.
    #[serde(rename = "@name")]
    pub name: String,
}

/// `<UnitDefinitions>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct UnitDefinitions {
    /// `<Unit>` elements.
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit name="..">`: a unit, its SI base-unit exponents and display units.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unit {
    /// `@name`, referenced by the `unit` attribute of Real variables and types.
    #[serde(rename = "@name")]
    pub name: String,
    /// `<BaseUnit>`.
    #[serde(rename = "BaseUnit", skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    /// `<DisplayUnit>` elements.
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>`: SI exponents (absent = 0) and `value_SI = factor * value_unit + offset`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BaseUnit {
    /// `@kg` exponent.
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    /// `@m` exponent.
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    /// `@s` exponent.
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    /// `@A` exponent.
    #[serde(rename = "@A", skip_serializing_if = "Option::is_none")]
    pub a: Option<i32>,
    /// `@K` exponent.
    #[serde(rename = "@K", skip_serializing_if = "Option::is_none")]
    pub k: Option<i32>,
    /// `@mol` exponent.
    #[serde(rename = "@mol", skip_serializing_if = "Option::is_none")]
    pub mol: Option<i32>,
    /// `@cd` exponent.
    #[serde(rename = "@cd", skip_serializing_if = "Option::is_none")]
    pub cd: Option<i32>,
    /// `@rad` exponent.
    #[serde(rename = "@rad", skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
    /// `@factor` (default 1).
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    /// `@offset` (default 0).
    #[serde(rename = "@offset", skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

/// `<DisplayUnit>`: `value_display = factor * value_unit + offset`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DisplayUnit {
    /// `@name`, referenced by the `displayUnit` attribute.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@factor` (default 1).
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    /// `@offset` (default 0).
    #[serde(rename = "@offset", skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

/// `<TypeDefinitions>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TypeDefinitions {
    /// `<SimpleType>` elements.
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

/// `<SimpleType name="..">`: a reusable type referenced by `declaredType`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "RawSimpleType", into = "RawSimpleType")]
pub struct SimpleType {
    /// `@name`.
    pub name: String,
    /// `@description`.
    pub description: Option<String>,
    /// The one child element: `<Real>`, `<Integer>`, `<Boolean>`, `<String>` or `<Enumeration>`.
    pub kind: SimpleTypeKind,
}

/// The child element of a `<SimpleType>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SimpleTypeKind {
    /// `<Real>`.
    Real(RealType),
    /// `<Integer>`.
    Integer(IntegerType),
    /// `<Boolean/>`.
    Boolean,
    /// `<String/>`.
    String,
    /// `<Enumeration>` with its items.
    Enumeration(EnumerationType),
}

impl Default for SimpleTypeKind {
    /// `Real` with no attributes.
    fn default() -> Self {
        Self::Real(RealType::default())
    }
}

/// `<Real>` inside a `<SimpleType>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealType {
    /// `@quantity`.
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@unit`: name of a `<Unit>`.
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// `@displayUnit`: name of a `<DisplayUnit>` of `unit`.
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    /// `@relativeQuantity`.
    #[serde(rename = "@relativeQuantity", skip_serializing_if = "Option::is_none")]
    pub relative_quantity: Option<bool>,
    /// `@min`.
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// `@max`.
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// `@nominal`.
    #[serde(rename = "@nominal", skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
    /// `@unbounded`.
    #[serde(rename = "@unbounded", skip_serializing_if = "Option::is_none")]
    pub unbounded: Option<bool>,
}

/// `<Integer>` inside a `<SimpleType>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerType {
    /// `@quantity`.
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@min`.
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// `@max`.
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
}

/// `<Enumeration>` inside a `<SimpleType>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationType {
    /// `@quantity`.
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `<Item>` elements (the XSD requires at least one).
    #[serde(rename = "Item", default)]
    pub items: Vec<EnumerationItem>,
}

/// `<Item name value description/>` of an enumeration type.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationItem {
    /// `@name`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@value`.
    #[serde(rename = "@value")]
    pub value: i32,
    /// `@description`.
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

/// `<LogCategories>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LogCategories {
    /// `<Category>` elements.
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `<Category name description/>`: a log category accepted by `fmi2SetDebugLogging`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Category {
    /// `@name`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `@description`.
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

/// `<DefaultExperiment>`: suggested simulation settings.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DefaultExperiment {
    /// `@startTime`.
    #[serde(rename = "@startTime", skip_serializing_if = "Option::is_none")]
    pub start_time: Option<f64>,
    /// `@stopTime`.
    #[serde(rename = "@stopTime", skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<f64>,
    /// `@tolerance`.
    #[serde(rename = "@tolerance", skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// `@stepSize`.
    #[serde(rename = "@stepSize", skip_serializing_if = "Option::is_none")]
    pub step_size: Option<f64>,
}

/// `<ModelVariables>`: the variables, whose 1-based position is the ModelStructure `index`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelVariables {
    /// `<ScalarVariable>` elements in document order.
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `<ScalarVariable>`: one variable and its type element.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "RawScalarVariable", into = "RawScalarVariable")]
pub struct ScalarVariable {
    /// `@name`, unique within the model.
    pub name: String,
    /// `@valueReference`: the handle for `fmi2Get*`/`fmi2Set*` (unique per base type, except aliases).
    pub value_reference: u32,
    /// `@description`.
    pub description: Option<String>,
    /// `@causality` (absent means `local`).
    pub causality: Option<Causality>,
    /// `@variability` (absent means `continuous`).
    pub variability: Option<Variability>,
    /// `@initial` (absent means the default from causality and variability).
    pub initial: Option<Initial>,
    /// `@canHandleMultipleSetPerTimeInstant`.
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    /// The one type element: `<Real>`, `<Integer>`, `<Boolean>`, `<String>` or `<Enumeration>`.
    pub kind: VariableKind,
    /// The FMI 3.0 element the variable was read from (`None` in a 2.0 description): it
    /// picks the `fmi3Get*`/`fmi3Set*` function, e.g. `Float32` read into a `Real` kind.
    pub fmi3_type: Option<Fmi3Type>,
}

impl Named for ScalarVariable {
    fn name(&self) -> &str {
        &self.name
    }
}

/// `@causality` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// `parameter`: independent parameter, set by the environment.
    Parameter,
    /// `calculatedParameter`: computed from parameters during initialization.
    CalculatedParameter,
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `local` (the default).
    #[default]
    Local,
    /// `independent`: the independent variable, usually time.
    Independent,
}

/// `@variability` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    /// `constant`.
    Constant,
    /// `fixed`: does not change after initialization.
    Fixed,
    /// `tunable`: changes only at events or communication points, set by the environment.
    Tunable,
    /// `discrete`: changes only at events.
    Discrete,
    /// `continuous` (the default; only Real variables may have it).
    #[default]
    Continuous,
}

/// `@initial` of a variable: how its value at initialization is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    /// `exact`: initialized with the start value.
    Exact,
    /// `approx`: an iteration variable that starts at the start value.
    Approx,
    /// `calculated`: computed from other variables.
    Calculated,
}

/// The type element of a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VariableKind {
    /// `<Real>`.
    Real(RealAttributes),
    /// `<Integer>`.
    Integer(IntegerAttributes),
    /// `<Boolean>`.
    Boolean(BooleanAttributes),
    /// `<String>`.
    String(StringAttributes),
    /// `<Enumeration>`.
    Enumeration(EnumerationAttributes),
}

impl Default for VariableKind {
    /// `Real` with no attributes.
    fn default() -> Self {
        Self::Real(RealAttributes::default())
    }
}

/// `<Real>` inside a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealAttributes {
    /// `@declaredType`: name of a Real `<SimpleType>`.
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// `@quantity`.
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@unit`: name of a `<Unit>`.
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// `@displayUnit`: name of a `<DisplayUnit>` of the unit.
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    /// `@relativeQuantity`.
    #[serde(rename = "@relativeQuantity", skip_serializing_if = "Option::is_none")]
    pub relative_quantity: Option<bool>,
    /// `@min`.
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// `@max`.
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// `@nominal`.
    #[serde(rename = "@nominal", skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
    /// `@unbounded`.
    #[serde(rename = "@unbounded", skip_serializing_if = "Option::is_none")]
    pub unbounded: Option<bool>,
    /// `@start`.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// `@derivative`: 1-based index of the variable this one is the derivative of.
    #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
    pub derivative: Option<u32>,
    /// `@reinit`: the state may be reinitialized at an event (Model Exchange).
    #[serde(rename = "@reinit", skip_serializing_if = "Option::is_none")]
    pub reinit: Option<bool>,
}

/// `<Integer>` inside a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerAttributes {
    /// `@declaredType`: name of an Integer `<SimpleType>`.
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// `@quantity`.
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@min`.
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// `@max`.
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    /// `@start`.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<Boolean>` inside a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BooleanAttributes {
    /// `@declaredType`: name of a Boolean `<SimpleType>`.
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// `@start` (read from `true`/`false`/`1`/`0`, written as `true`/`false`).
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// `<String>` inside a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringAttributes {
    /// `@declaredType`: name of a String `<SimpleType>`.
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// `@start`.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

/// `<Enumeration>` inside a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationAttributes {
    /// `@declaredType` (required): name of an Enumeration `<SimpleType>`.
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    /// `@quantity`.
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// `@min`.
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// `@max`.
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    /// `@start`.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<ModelStructure>`: outputs, state derivatives and initial unknowns with their dependencies.
///
/// An empty list is not written (the XSD forbids an empty `<Outputs/>`), and an absent
/// element reads as an empty list.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelStructure {
    /// `<Outputs>`: one `<Unknown>` per variable with causality `output`.
    #[serde(
        rename = "Outputs",
        default,
        skip_serializing_if = "Vec::is_empty",
        with = "unknown_list"
    )]
    pub outputs: Vec<Unknown>,
    /// `<Derivatives>`: one `<Unknown>` per continuous-state derivative.
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Vec::is_empty",
        with = "unknown_list"
    )]
    pub derivatives: Vec<Unknown>,
    /// `<InitialUnknowns>`: the unknowns of Initialization Mode.
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Vec::is_empty",
        with = "unknown_list"
    )]
    pub initial_unknowns: Vec<Unknown>,
}

/// `<Unknown index dependencies dependenciesKind/>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unknown {
    /// `@index`: 1-based position of the variable in `<ModelVariables>`.
    #[serde(rename = "@index")]
    pub index: u32,
    /// `@dependencies`: 1-based indices, space separated. `None` = absent (depends on
    /// everything), `Some(vec![])` = `""` (depends on nothing).
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    pub dependencies: Option<Vec<u32>>,
    /// `@dependenciesKind`: one of `dependent`, `constant`, `fixed`, `tunable`, `discrete`
    /// per entry of `dependencies`.
    #[serde(rename = "@dependenciesKind", skip_serializing_if = "Option::is_none")]
    pub dependencies_kind: Option<Vec<String>>,
}

impl Unknown {
    /// An `<Unknown>` without dependency information.
    pub fn new(index: u32) -> Self {
        Self {
            index,
            ..Self::default()
        }
    }
}

/// serde adapter: `Vec<Unknown>` <-> `<Wrapper><Unknown/>*</Wrapper>`.
mod unknown_list {
    use super::Unknown;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize)]
    struct ListRef<'a> {
        #[serde(rename = "Unknown")]
        unknowns: &'a [Unknown],
    }

    #[derive(Deserialize)]
    struct List {
        #[serde(rename = "Unknown", default)]
        unknowns: Vec<Unknown>,
    }

    pub fn serialize<S: Serializer>(unknowns: &[Unknown], s: S) -> Result<S::Ok, S::Error> {
        ListRef { unknowns }.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Unknown>, D::Error> {
        List::deserialize(d).map(|list| list.unknowns)
    }
}

/// Wire form of [`SimpleType`]: one optional field per possible child element.
#[derive(Serialize, Deserialize)]
struct RawSimpleType {
    #[serde(rename = "@name", default)]
    name: Option<String>,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    #[serde(rename = "Real", skip_serializing_if = "Option::is_none")]
    real: Option<RealType>,
    #[serde(rename = "Integer", skip_serializing_if = "Option::is_none")]
    integer: Option<IntegerType>,
    #[serde(rename = "Boolean", skip_serializing_if = "Option::is_none")]
    boolean: Option<Empty>,
    #[serde(rename = "String", skip_serializing_if = "Option::is_none")]
    string: Option<Empty>,
    #[serde(rename = "Enumeration", skip_serializing_if = "Option::is_none")]
    enumeration: Option<EnumerationType>,
}

/// An element whose attributes and content are not modelled, e.g. `<Boolean/>`.
#[derive(Serialize, Deserialize)]
struct Empty {}

impl TryFrom<RawSimpleType> for SimpleType {
    type Error = String;

    fn try_from(raw: RawSimpleType) -> Result<Self, String> {
        let name = raw
            .name
            .ok_or("a <SimpleType> has no `name` attribute (required)")?;
        let mut kinds = Vec::new();
        kinds.extend(raw.real.map(SimpleTypeKind::Real));
        kinds.extend(raw.integer.map(SimpleTypeKind::Integer));
        kinds.extend(raw.boolean.map(|_| SimpleTypeKind::Boolean));
        kinds.extend(raw.string.map(|_| SimpleTypeKind::String));
        kinds.extend(raw.enumeration.map(SimpleTypeKind::Enumeration));
        let kind = exactly_one(kinds, "SimpleType", &name)?;
        Ok(Self {
            name,
            description: raw.description,
            kind,
        })
    }
}

impl From<SimpleType> for RawSimpleType {
    fn from(t: SimpleType) -> Self {
        let mut raw = Self {
            name: Some(t.name),
            description: t.description,
            real: None,
            integer: None,
            boolean: None,
            string: None,
            enumeration: None,
        };
        match t.kind {
            SimpleTypeKind::Real(a) => raw.real = Some(a),
            SimpleTypeKind::Integer(a) => raw.integer = Some(a),
            SimpleTypeKind::Boolean => raw.boolean = Some(Empty {}),
            SimpleTypeKind::String => raw.string = Some(Empty {}),
            SimpleTypeKind::Enumeration(a) => raw.enumeration = Some(a),
        }
        raw
    }
}

/// Wire form of [`ScalarVariable`]: required attributes optional here so that a missing one
/// is reported with the variable's name, and one optional field per type element.
#[derive(Serialize, Deserialize)]
struct RawScalarVariable {
    #[serde(rename = "@name", default)]
    name: Option<String>,
    #[serde(rename = "@valueReference", default)]
    value_reference: Option<u32>,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    #[serde(rename = "@causality", skip_serializing_if = "Option::is_none")]
    causality: Option<Causality>,
    #[serde(rename = "@variability", skip_serializing_if = "Option::is_none")]
    variability: Option<Variability>,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<Initial>,
    #[serde(
        rename = "@canHandleMultipleSetPerTimeInstant",
        skip_serializing_if = "Option::is_none"
    )]
    can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename = "Real", skip_serializing_if = "Option::is_none")]
    real: Option<RealAttributes>,
    #[serde(rename = "Integer", skip_serializing_if = "Option::is_none")]
    integer: Option<IntegerAttributes>,
    #[serde(rename = "Boolean", skip_serializing_if = "Option::is_none")]
    boolean: Option<BooleanAttributes>,
    #[serde(rename = "String", skip_serializing_if = "Option::is_none")]
    string: Option<StringAttributes>,
    #[serde(rename = "Enumeration", skip_serializing_if = "Option::is_none")]
    enumeration: Option<EnumerationAttributes>,
}

impl TryFrom<RawScalarVariable> for ScalarVariable {
    type Error = String;

    fn try_from(raw: RawScalarVariable) -> Result<Self, String> {
        let name = raw
            .name
            .ok_or("a <ScalarVariable> has no `name` attribute (required)")?;
        let value_reference = raw.value_reference.ok_or_else(|| {
            format!("ScalarVariable \"{name}\" has no `valueReference` attribute (required)")
        })?;
        let mut kinds = Vec::new();
        kinds.extend(raw.real.map(VariableKind::Real));
        kinds.extend(raw.integer.map(VariableKind::Integer));
        kinds.extend(raw.boolean.map(VariableKind::Boolean));
        kinds.extend(raw.string.map(VariableKind::String));
        kinds.extend(raw.enumeration.map(VariableKind::Enumeration));
        let kind = exactly_one(kinds, "ScalarVariable", &name)?;
        Ok(Self {
            name,
            value_reference,
            description: raw.description,
            causality: raw.causality,
            variability: raw.variability,
            initial: raw.initial,
            can_handle_multiple_set_per_time_instant: raw.can_handle_multiple_set_per_time_instant,
            kind,
            fmi3_type: None,
        })
    }
}

impl From<ScalarVariable> for RawScalarVariable {
    fn from(v: ScalarVariable) -> Self {
        let mut raw = Self {
            name: Some(v.name),
            value_reference: Some(v.value_reference),
            description: v.description,
            causality: v.causality,
            variability: v.variability,
            initial: v.initial,
            can_handle_multiple_set_per_time_instant: v.can_handle_multiple_set_per_time_instant,
            real: None,
            integer: None,
            boolean: None,
            string: None,
            enumeration: None,
        };
        match v.kind {
            VariableKind::Real(a) => raw.real = Some(a),
            VariableKind::Integer(a) => raw.integer = Some(a),
            VariableKind::Boolean(a) => raw.boolean = Some(a),
            VariableKind::String(a) => raw.string = Some(a),
            VariableKind::Enumeration(a) => raw.enumeration = Some(a),
        }
        raw
    }
}

/// The single type element of `element` named `name`, or an error if there are none or several.
fn exactly_one<T>(mut kinds: Vec<T>, element: &str, name: &str) -> Result<T, String> {
    match kinds.len() {
        1 => Ok(kinds.remove(0)),
        0 => Err(format!(
            "{element} \"{name}\" has no type element (expected one of Real, Integer, Boolean, String, Enumeration)"
        )),
        n => Err(format!(
            "{element} \"{name}\" has {n} type elements (expected exactly one)"
        )),
    }
}

/// The base type that selects the `fmi2Get*`/`fmi2Set*` function family; value references
/// are unique per base type (Enumeration shares Integer's functions and references).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BaseType {
    /// `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// `fmi2GetInteger`/`fmi2SetInteger`, for Integer and Enumeration variables.
    Integer,
    /// `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
    /// `fmi2GetString`/`fmi2SetString`.
    String,
}

impl VariableKind {
    /// The XML element name: `"Real"`, `"Integer"`, `"Boolean"`, `"String"` or `"Enumeration"`.
    pub fn element_name(&self) -> &'static str {
        match self {
            Self::Real(_) => "Real",
            Self::Integer(_) => "Integer",
            Self::Boolean(_) => "Boolean",
            Self::String(_) => "String",
            Self::Enumeration(_) => "Enumeration",
        }
    }

    /// The base type whose `fmi2Get*`/`fmi2Set*` functions access the variable.
    pub fn base_type(&self) -> BaseType {
        match self {
            Self::Real(_) => BaseType::Real,
            Self::Integer(_) | Self::Enumeration(_) => BaseType::Integer,
            Self::Boolean(_) => BaseType::Boolean,
            Self::String(_) => BaseType::String,
        }
    }

    /// The `declaredType` attribute, if any.
    pub fn declared_type(&self) -> Option<&str> {
        match self {
            Self::Real(a) => a.declared_type.as_deref(),
            Self::Integer(a) => a.declared_type.as_deref(),
            Self::Boolean(a) => a.declared_type.as_deref(),
            Self::String(a) => a.declared_type.as_deref(),
            Self::Enumeration(a) => Some(&a.declared_type),
        }
    }

    /// Whether the `start` attribute is present.
    pub fn has_start(&self) -> bool {
        match self {
            Self::Real(a) => a.start.is_some(),
            Self::Integer(a) => a.start.is_some(),
            Self::Boolean(a) => a.start.is_some(),
            Self::String(a) => a.start.is_some(),
            Self::Enumeration(a) => a.start.is_some(),
        }
    }
}

impl SimpleTypeKind {
    /// The XML element name: `"Real"`, `"Integer"`, `"Boolean"`, `"String"` or `"Enumeration"`.
    pub fn element_name(&self) -> &'static str {
        match self {
            Self::Real(_) => "Real",
            Self::Integer(_) => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration(_) => "Enumeration",
        }
    }
}

impl ScalarVariable {
    /// The name of its type element as its own version spells it (`Float32`, `Int8` for a
    /// 3.0 variable; `Real`, `Integer` for a 2.0 one).
    pub fn type_name(&self) -> &'static str {
        self.fmi3_type
            .map_or(self.kind.element_name(), |t| t.element_name())
    }

    /// The causality, with the standard's default `local` when the attribute is absent.
    pub fn effective_causality(&self) -> Causality {
        self.causality.unwrap_or_default()
    }

    /// The variability, with the standard's default `continuous` when the attribute is absent.
    pub fn effective_variability(&self) -> Variability {
        self.variability.unwrap_or_default()
    }

    /// The `initial` attribute, or the default the standard derives from causality and
    /// variability; `None` where `initial` is not defined (inputs, independent variable).
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial
            .or_else(|| default_initial(self.effective_causality(), self.effective_variability()))
    }
}

/// The default `initial` of the FMI 2.0 table for a causality/variability combination.
pub fn default_initial(causality: Causality, variability: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) | (C::Parameter, V::Fixed | V::Tunable) => {
            Some(Initial::Exact)
        }
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable)
        | (C::Output | C::Local, V::Discrete | V::Continuous) => Some(Initial::Calculated),
        _ => None,
    }
}

/// `as_str` (the XML spelling) and `Display` for the attribute enums.
macro_rules! xml_names {
    ($($ty:ident { $($variant:ident => $xml:literal),* $(,)? })*) => {$(
        impl $ty {
            /// The value as written in the XML attribute.
            pub fn as_str(self) -> &'static str {
                match self { $(Self::$variant => $xml),* }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    )*};
}

xml_names! {
    Causality {
        Parameter => "parameter",
        CalculatedParameter => "calculatedParameter",
        Input => "input",
        Output => "output",
        Local => "local",
        Independent => "independent",
    }
    Variability {
        Constant => "constant",
        Fixed => "fixed",
        Tunable => "tunable",
        Discrete => "discrete",
        Continuous => "continuous",
    }
    Initial {
        Exact => "exact",
        Approx => "approx",
        Calculated => "calculated",
    }
}
