//! Reading an FMI 3.0 `modelDescription.xml` into the 2.0 types.
//!
//! The 3.0 wire form (one element per type, `<Float64 name=.. valueReference=..>`, a
//! ModelStructure by value reference) is declared here for reading only; [`convert`] maps
//! it onto [`ModelDescription`]: value references become the 1-based indices the 2.0 types
//! use, each `<Alias>` becomes a variable of its own with the aliased value reference (as
//! 2.0 spells aliases), and the 3.0 element of every variable is kept in
//! [`ScalarVariable::fmi3_type`]. A Binary variable is read as a String whose `fmi3_type`
//! says Binary (its start the hex text), so that an importer can leave it alone by name.
//! An array is one variable (its scalar `start` left empty) whose shape goes to
//! [`Fmi3Facts::shapes`](crate::Fmi3Facts); a structural parameter is read as a
//! parameter. What the 2.0 types cannot carry (clocks, integers beyond `i32`, String
//! arrays) is refused with the variable's name.

use std::collections::HashMap;

use serde::Deserialize;

use crate::dimensions::{self, RawDimension};
use crate::fmi3::{Fmi3CoSimulation, Fmi3Facts, Fmi3ModelExchange, Fmi3Type};
use crate::types::*;

/// The root `<fmiModelDescription fmiVersion="3.0">`.
#[derive(Deserialize)]
pub(crate) struct Root {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@author", default)]
    author: Option<String>,
    #[serde(rename = "@version", default)]
    version: Option<String>,
    #[serde(rename = "@copyright", default)]
    copyright: Option<String>,
    #[serde(rename = "@license", default)]
    license: Option<String>,
    #[serde(rename = "@generationTool", default)]
    generation_tool: Option<String>,
    #[serde(rename = "@generationDateAndTime", default)]
    generation_date_and_time: Option<String>,
    #[serde(rename = "@variableNamingConvention", default)]
    variable_naming_convention: Option<String>,
    #[serde(rename = "ModelExchange", default)]
    model_exchange: Option<Interface>,
    #[serde(rename = "CoSimulation", default)]
    co_simulation: Option<Interface>,
    #[serde(rename = "UnitDefinitions", default)]
    unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", default)]
    type_definitions: Option<TypeDefinitions3>,
    #[serde(rename = "LogCategories", default)]
    log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment", default)]
    default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables", default)]
    model_variables: Variables3,
    #[serde(rename = "ModelStructure", default)]
    model_structure: Structure3,
}

/// `<ModelExchange>` or `<CoSimulation>`: every attribute either may carry.
#[derive(Deserialize)]
struct Interface {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    needs_execution_tool: Option<bool>,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(rename = "@canGetAndSetFMUState", default)]
    can_get_and_set_fmu_state: Option<bool>,
    #[serde(rename = "@canSerializeFMUState", default)]
    can_serialize_fmu_state: Option<bool>,
    #[serde(rename = "@providesDirectionalDerivatives", default)]
    provides_directional_derivatives: Option<bool>,
    #[serde(rename = "@needsCompletedIntegratorStep", default)]
    needs_completed_integrator_step: Option<bool>,
    #[serde(rename = "@providesEvaluateDiscreteStates", default)]
    provides_evaluate_discrete_states: Option<bool>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    can_handle_variable_communication_step_size: Option<bool>,
    #[serde(rename = "@fixedInternalStepSize", default)]
    fixed_internal_step_size: Option<f64>,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    max_output_derivative_order: Option<u32>,
    #[serde(rename = "@recommendedIntermediateInputSmoothness", default)]
    recommended_intermediate_input_smoothness: Option<i32>,
    #[serde(rename = "@providesIntermediateUpdate", default)]
    provides_intermediate_update: Option<bool>,
    #[serde(rename = "@mightReturnEarlyFromDoStep", default)]
    might_return_early_from_do_step: Option<bool>,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate", default)]
    can_return_early_after_intermediate_update: Option<bool>,
    #[serde(rename = "@hasEventMode", default)]
    has_event_mode: Option<bool>,
}

/// `<TypeDefinitions>`: one element per type, in any order.
#[derive(Deserialize, Default)]
struct TypeDefinitions3 {
    #[serde(rename = "$value", default)]
    types: Vec<TypeDefinition3>,
}

/// `<Item name value description/>` of an `<EnumerationType>`.
#[derive(Deserialize)]
struct RawItem {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@value")]
    value: String,
    #[serde(rename = "@description", default)]
    description: Option<String>,
}

/// `<ModelVariables>`: one element per variable, in document order.
#[derive(Deserialize, Default)]
struct Variables3 {
    #[serde(rename = "$value", default)]
    variables: Vec<Variable3>,
}

/// Declares, from one list of the 3.0 types, the variable elements (`Variable3`), the type
/// definition elements (`TypeDefinition3`) and their `split`s into type and content; the
/// type is `None` for the refused Clock.
macro_rules! elements {
    ($($variant:ident $definition:literal $fmi3:expr;)*) => {
        /// A variable, by its element.
        #[derive(Deserialize)]
        enum Variable3 {
            $($variant(RawVariable),)*
        }

        /// A type definition, by its element.
        #[derive(Deserialize)]
        enum TypeDefinition3 {
            $(#[serde(rename = $definition)] $variant(RawVariable),)*
        }

        impl Variable3 {
            /// The element name, its type and content.
            fn split(self) -> (&'static str, Option<Fmi3Type>, RawVariable) {
                match self {
                    $(Self::$variant(r) => (stringify!($variant), $fmi3, r),)*
                }
            }
        }

        impl TypeDefinition3 {
            /// The type and content.
            fn split(self) -> (Option<Fmi3Type>, RawVariable) {
                match self {
                    $(Self::$variant(r) => ($fmi3, r),)*
                }
            }
        }
    };
}

elements! {
    Float64 "Float64Type" Some(Fmi3Type::Float64);
    Float32 "Float32Type" Some(Fmi3Type::Float32);
    Int8 "Int8Type" Some(Fmi3Type::Int8);
    UInt8 "UInt8Type" Some(Fmi3Type::UInt8);
    Int16 "Int16Type" Some(Fmi3Type::Int16);
    UInt16 "UInt16Type" Some(Fmi3Type::UInt16);
    Int32 "Int32Type" Some(Fmi3Type::Int32);
    UInt32 "UInt32Type" Some(Fmi3Type::UInt32);
    Int64 "Int64Type" Some(Fmi3Type::Int64);
    UInt64 "UInt64Type" Some(Fmi3Type::UInt64);
    Boolean "BooleanType" Some(Fmi3Type::Boolean);
    String "StringType" Some(Fmi3Type::String);
    Enumeration "EnumerationType" Some(Fmi3Type::Enumeration);
    Binary "BinaryType" Some(Fmi3Type::Binary);
    Clock "ClockType" None;
}

/// Every attribute and child a variable or type definition element may carry; numbers as
/// text, so that an array start or an out-of-range integer is reported with its name.
#[derive(Deserialize)]
struct RawVariable {
    #[serde(rename = "@name", default)]
    name: Option<String>,
    #[serde(rename = "@valueReference", default)]
    value_reference: Option<u32>,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@causality", default)]
    causality: Option<String>,
    #[serde(rename = "@variability", default)]
    variability: Option<Variability>,
    #[serde(rename = "@initial", default)]
    initial: Option<Initial>,
    #[serde(rename = "@canHandleMultipleSetPerTimeInstant", default)]
    can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename = "@declaredType", default)]
    declared_type: Option<String>,
    #[serde(rename = "@quantity", default)]
    quantity: Option<String>,
    #[serde(rename = "@unit", default)]
    unit: Option<String>,
    #[serde(rename = "@displayUnit", default)]
    display_unit: Option<String>,
    #[serde(rename = "@relativeQuantity", default)]
    relative_quantity: Option<bool>,
    #[serde(rename = "@unbounded", default)]
    unbounded: Option<bool>,
    #[serde(rename = "@min", default)]
    min: Option<String>,
    #[serde(rename = "@max", default)]
    max: Option<String>,
    #[serde(rename = "@nominal", default)]
    nominal: Option<String>,
    #[serde(rename = "@start", default)]
    start: Option<String>,
    #[serde(rename = "@derivative", default)]
    derivative: Option<u32>,
    #[serde(rename = "@reinit", default)]
    reinit: Option<bool>,
    #[serde(rename = "@clocks", default)]
    clocks: Option<String>,
    #[serde(rename = "@previous", default)]
    previous: Option<u32>,
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<RawDimension>,
    #[serde(rename = "Start", default)]
    starts: Vec<RawStart>,
    #[serde(rename = "Alias", default)]
    aliases: Vec<RawAlias>,
    /// The items of an `<EnumerationType>`.
    #[serde(rename = "Item", default)]
    items: Vec<RawItem>,
}

/// `<Start value=".."/>` of a String variable.
#[derive(Deserialize)]
struct RawStart {
    #[serde(rename = "@value")]
    value: String,
}

/// `<Alias name description displayUnit/>`: another name of the same variable.
#[derive(Deserialize)]
struct RawAlias {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@displayUnit", default)]
    display_unit: Option<String>,
}

/// `<ModelStructure>`: its unknowns in document order.
#[derive(Deserialize, Default)]
struct Structure3 {
    #[serde(rename = "$value", default)]
    unknowns: Vec<Unknown3>,
}

/// An unknown of the model structure, by its element.
#[derive(Deserialize)]
enum Unknown3 {
    Output(RawUnknown),
    ContinuousStateDerivative(RawUnknown),
    ClockedState(RawUnknown),
    InitialUnknown(RawUnknown),
    EventIndicator(RawUnknown),
}

/// `<Output valueReference dependencies dependenciesKind/>` and its siblings.
#[derive(Deserialize)]
struct RawUnknown {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies", default)]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", default)]
    dependencies_kind: Option<String>,
}

/// The 2.0-typed description of a 3.0 document; `Err` names what cannot be read.
pub(crate) fn convert(root: Root) -> Result<ModelDescription, String> {
    let mut variables = Vec::new();
    let (mut arrays, mut structural_parameters) = (Vec::new(), Vec::new());
    for v in root.model_variables.variables {
        let read = variable(v)?;
        if read.structural {
            structural_parameters.push(read.variables[0].value_reference);
        }
        arrays.extend(read.array);
        variables.extend(read.variables);
    }
    let shapes = dimensions::shapes(arrays, &variables, &structural_parameters)?;
    let indices = indices(&variables);
    for v in &mut variables {
        let what = format!("{} \"{}\"", kind_name(v), v.name);
        if let VariableKind::Real(real) = &mut v.kind {
            if let Some(vr) = real.derivative {
                let index = indices.get(&vr).ok_or_else(|| {
                    format!("{what}: derivative=\"{vr}\" is the value reference of no variable")
                })?;
                real.derivative = Some(*index);
            }
        }
    }
    let (model_structure, event_indicators) = structure(root.model_structure, &indices)?;
    let type_definitions = match root.type_definitions {
        Some(t) => Some(type_definitions(t)?),
        None => None,
    };
    let fmi3 = Fmi3Facts {
        event_indicators,
        shapes,
        structural_parameters,
        model_exchange: root.model_exchange.as_ref().map(|me| Fmi3ModelExchange {
            provides_evaluate_discrete_states: me.provides_evaluate_discrete_states,
        }),
        co_simulation: root.co_simulation.as_ref().map(co_simulation_3),
    };
    Ok(ModelDescription {
        fmi_version: root.fmi_version,
        model_name: root.model_name,
        guid: root.instantiation_token,
        description: root.description,
        author: root.author,
        version: root.version,
        copyright: root.copyright,
        license: root.license,
        generation_tool: root.generation_tool,
        generation_date_and_time: root.generation_date_and_time,
        variable_naming_convention: root.variable_naming_convention,
        number_of_event_indicators: Some(count(event_indicator_values(&fmi3, &variables))),
        model_exchange: root.model_exchange.map(model_exchange),
        co_simulation: root.co_simulation.map(co_simulation),
        unit_definitions: root.unit_definitions,
        type_definitions,
        log_categories: root.log_categories,
        default_experiment: root.default_experiment,
        model_variables: ModelVariables { variables },
        model_structure,
        fmi3: Some(fmi3),
        variable_index: VariableIndex::default(),
    })
}

/// The number of event indicator values (an array indicator counts its elements).
fn event_indicator_values(fmi3: &Fmi3Facts, variables: &[ScalarVariable]) -> usize {
    (fmi3.event_indicators.iter())
        .map(|u| {
            let i = usize::try_from(u.index).map_or(0, |i| i.saturating_sub(1));
            variables.get(i).map_or(1, |v| {
                fmi3.shapes
                    .get(&v.value_reference)
                    .map_or(1, |s| s.iter().product())
            })
        })
        .sum()
}

/// The element name of a variable read from 3.0 (for messages).
fn kind_name(v: &ScalarVariable) -> &'static str {
    v.fmi3_type
        .map_or(v.kind.element_name(), Fmi3Type::element_name)
}

/// `n` as a `u32` (a description has far fewer than 2^32 elements).
fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// The 1-based index of the first variable of each value reference (aliases share one).
fn indices(variables: &[ScalarVariable]) -> HashMap<u32, u32> {
    let mut map = HashMap::with_capacity(variables.len());
    for (i, v) in variables.iter().enumerate() {
        map.entry(v.value_reference).or_insert(count(i + 1));
    }
    map
}

/// What one variable element reads into.
struct Read {
    /// The variable followed by one per `<Alias>`.
    variables: Vec<ScalarVariable>,
    /// Its `<Dimension>`s and start list, when an array (its shape is resolved once every
    /// structural parameter is read).
    array: Option<dimensions::Declared>,
    /// It is a structural parameter (read as a parameter).
    structural: bool,
}

/// The variable of element `v`; `Err` refuses what the 2.0 types cannot hold, naming the
/// variable.
fn variable(v: Variable3) -> Result<Read, String> {
    let (element, fmi3_type, mut raw) = v.split();
    let name = raw
        .name
        .clone()
        .ok_or_else(|| format!("a <{element}> variable has no `name` attribute (required)"))?;
    let what = format!("{element} \"{name}\"");
    let value_reference = raw
        .value_reference
        .ok_or_else(|| format!("{what} has no `valueReference` attribute (required)"))?;
    let Some(fmi3_type) = fmi3_type else {
        return Err(format!(
            "{what} (valueReference {value_reference}): FMI 3.0 {element} variables are not supported"
        ));
    };
    refuse_unsupported(&what, &raw)?;
    let structural = raw.causality.as_deref() == Some("structuralParameter");
    let causality = causality(&what, raw.causality.as_deref())?;
    let array = array(&what, fmi3_type, value_reference, &mut raw)?;
    let kind = kind(&what, fmi3_type, &raw)?;
    // 3.0's defaults differ from 2.0's: discrete for all but Float, exact for inputs
    let variability = raw.variability.or(match kind {
        VariableKind::Real(_) => None,
        _ => Some(Variability::Discrete),
    });
    let initial = raw.initial.or(match causality {
        Some(Causality::Input) => Some(Initial::Exact),
        _ => None,
    });
    let primary = ScalarVariable {
        name,
        value_reference,
        description: raw.description,
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant: raw.can_handle_multiple_set_per_time_instant,
        kind,
        fmi3_type: Some(fmi3_type),
    };
    let mut out = vec![primary.clone()];
    for alias in raw.aliases {
        let mut a = primary.clone();
        a.name = alias.name;
        a.description = alias.description;
        if let (VariableKind::Real(real), Some(unit)) = (&mut a.kind, alias.display_unit) {
            real.display_unit = Some(unit);
        }
        out.push(a);
    }
    Ok(Read {
        variables: out,
        array,
        structural,
    })
}

/// The `<Dimension>`s of an array variable with its start list (taken out of `raw`, whose
/// scalar `start` an array has not), each value checked to be one of `t`; `None` for a
/// scalar. String and Binary arrays are refused.
fn array(
    what: &str,
    t: Fmi3Type,
    value_reference: u32,
    raw: &mut RawVariable,
) -> Result<Option<dimensions::Declared>, String> {
    if raw.dimensions.is_empty() {
        return Ok(None);
    }
    if matches!(t, Fmi3Type::String | Fmi3Type::Binary) {
        return Err(format!(
            "{what} is an array (<Dimension>): FMI 3.0 arrays of {} are not supported",
            t.element_name()
        ));
    }
    let start = match raw.start.take() {
        None => None,
        Some(text) => {
            let values: Vec<&str> = text.split_whitespace().collect();
            for value in &values {
                match t {
                    Fmi3Type::Float64 | Fmi3Type::Float32 => float(what, "start", Some(value))?,
                    Fmi3Type::Boolean => boolean(what, Some(value))?.map(f64::from),
                    _ => integer(what, t, "start", Some(value))?.map(f64::from),
                };
            }
            Some(values.len())
        }
    };
    Ok(Some(dimensions::Declared {
        what: what.to_owned(),
        value_reference,
        dimensions: std::mem::take(&mut raw.dimensions),
        start,
    }))
}

/// Clocked variables: what a 3.0 variable may be that the harness cannot use.
fn refuse_unsupported(what: &str, raw: &RawVariable) -> Result<(), String> {
    if let Some(clocks) = &raw.clocks {
        return Err(format!(
            "{what} is clocked (clocks=\"{clocks}\"): FMI 3.0 clocks are not supported"
        ));
    }
    if let Some(previous) = raw.previous {
        return Err(format!(
            "{what} has previous=\"{previous}\" (a clocked state): FMI 3.0 clocks are not supported"
        ));
    }
    Ok(())
}

/// The 2.0 causality of a 3.0 `causality` attribute.
fn causality(what: &str, text: Option<&str>) -> Result<Option<Causality>, String> {
    let Some(text) = text else { return Ok(None) };
    Ok(Some(match text {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        // told apart by `Fmi3Facts::structural_parameters`
        "structuralParameter" => Causality::Parameter,
        other => return Err(format!("{what} has an unknown causality=\"{other}\"")),
    }))
}

/// The 2.0 type element of a variable of 3.0 type `t`.
fn kind(what: &str, t: Fmi3Type, raw: &RawVariable) -> Result<VariableKind, String> {
    let int = |attr: &str, text: &Option<String>| integer(what, t, attr, text.as_deref());
    Ok(match t {
        Fmi3Type::Float64 | Fmi3Type::Float32 => VariableKind::Real(RealAttributes {
            declared_type: raw.declared_type.clone(),
            quantity: raw.quantity.clone(),
            unit: raw.unit.clone(),
            display_unit: raw.display_unit.clone(),
            relative_quantity: raw.relative_quantity,
            min: float(what, "min", raw.min.as_deref())?,
            max: float(what, "max", raw.max.as_deref())?,
            nominal: float(what, "nominal", raw.nominal.as_deref())?,
            unbounded: raw.unbounded,
            start: float(what, "start", raw.start.as_deref())?,
            // a value reference here; `convert` turns it into an index
            derivative: raw.derivative,
            reinit: raw.reinit,
        }),
        Fmi3Type::Boolean => VariableKind::Boolean(BooleanAttributes {
            declared_type: raw.declared_type.clone(),
            start: boolean(what, raw.start.as_deref())?,
        }),
        Fmi3Type::String | Fmi3Type::Binary => VariableKind::String(StringAttributes {
            declared_type: raw.declared_type.clone(),
            start: string_start(what, &raw.starts)?,
        }),
        Fmi3Type::Enumeration => VariableKind::Enumeration(EnumerationAttributes {
            declared_type: raw
                .declared_type
                .clone()
                .ok_or_else(|| format!("{what} has no `declaredType` attribute (required)"))?,
            quantity: raw.quantity.clone(),
            min: int("min", &raw.min)?,
            max: int("max", &raw.max)?,
            start: int("start", &raw.start)?,
        }),
        _ => VariableKind::Integer(IntegerAttributes {
            declared_type: raw.declared_type.clone(),
            quantity: raw.quantity.clone(),
            min: int("min", &raw.min)?,
            max: int("max", &raw.max)?,
            start: int("start", &raw.start)?,
        }),
    })
}

/// A float attribute; a list of values (an array start) is refused.
fn float(what: &str, attr: &str, text: Option<&str>) -> Result<Option<f64>, String> {
    let Some(text) = text else { return Ok(None) };
    let text = text.trim();
    let value = match text {
        "INF" => f64::INFINITY,
        "-INF" => f64::NEG_INFINITY,
        _ => text
            .parse()
            .map_err(|_| format!("{what}: {attr}=\"{text}\" is not one number"))?,
    };
    Ok(Some(value))
}

/// An integer attribute of type `t`: within `t`'s range, and within `i32`, which the 2.0
/// types hold (a larger value is refused, never truncated).
fn integer(what: &str, t: Fmi3Type, attr: &str, text: Option<&str>) -> Result<Option<i32>, String> {
    let Some(text) = text else { return Ok(None) };
    let text = text.trim();
    let value: i128 = text
        .parse()
        .map_err(|_| format!("{what}: {attr}=\"{text}\" is not one integer"))?;
    if let Some((lo, hi)) = t.integer_range() {
        if value < lo || value > hi {
            return Err(format!(
                "{what}: {attr}=\"{text}\" is outside the range of {} ({lo}..={hi})",
                t.element_name()
            ));
        }
    }
    i32::try_from(value).map(Some).map_err(|_| {
        format!("{what}: {attr}=\"{text}\" is beyond the 32-bit integers this reader holds")
    })
}

/// A Boolean `start`: `true`/`false` or `1`/`0`.
fn boolean(what: &str, text: Option<&str>) -> Result<Option<bool>, String> {
    match text.map(str::trim) {
        None => Ok(None),
        Some("true" | "1") => Ok(Some(true)),
        Some("false" | "0") => Ok(Some(false)),
        Some(other) => Err(format!("{what}: start=\"{other}\" is not one Boolean")),
    }
}

/// The `<Start value>` child of a String variable (more than one is an array).
fn string_start(what: &str, starts: &[RawStart]) -> Result<Option<String>, String> {
    match starts {
        [] => Ok(None),
        [one] => Ok(Some(one.value.clone())),
        _ => Err(format!(
            "{what} has {} <Start> values: FMI 3.0 arrays are not supported",
            starts.len()
        )),
    }
}

/// The 2.0 model structure and the event indicators, by index.
fn structure(
    s: Structure3,
    indices: &HashMap<u32, u32>,
) -> Result<(ModelStructure, Vec<Unknown>), String> {
    let mut out = ModelStructure::default();
    let mut event_indicators = Vec::new();
    for u in s.unknowns {
        let (element, list, raw) = match u {
            Unknown3::Output(r) => ("Output", &mut out.outputs, r),
            Unknown3::ContinuousStateDerivative(r) => {
                ("ContinuousStateDerivative", &mut out.derivatives, r)
            }
            Unknown3::InitialUnknown(r) => ("InitialUnknown", &mut out.initial_unknowns, r),
            Unknown3::EventIndicator(r) => ("EventIndicator", &mut event_indicators, r),
            Unknown3::ClockedState(r) => {
                return Err(format!(
                    "<ClockedState valueReference=\"{}\">: FMI 3.0 clocks are not supported",
                    r.value_reference
                ))
            }
        };
        list.push(unknown(element, raw, indices)?);
    }
    Ok((out, event_indicators))
}

/// One unknown with its value references turned into indices.
fn unknown(element: &str, raw: RawUnknown, indices: &HashMap<u32, u32>) -> Result<Unknown, String> {
    let vr = raw.value_reference;
    let at = |r: u32| {
        indices.get(&r).copied().ok_or_else(|| {
            format!(
                "<{element} valueReference=\"{vr}\">: {r} is the value reference of no variable"
            )
        })
    };
    let dependencies = match &raw.dependencies {
        None => None,
        Some(text) => Some(
            text.split_whitespace()
                .map(|d| {
                    d.parse().map_err(|_| {
                        format!("<{element} valueReference=\"{vr}\">: dependency \"{d}\" is not a value reference")
                    })
                    .and_then(at)
                })
                .collect::<Result<Vec<u32>, String>>()?,
        ),
    };
    Ok(Unknown {
        index: at(vr)?,
        dependencies,
        dependencies_kind: raw
            .dependencies_kind
            .map(|k| k.split_whitespace().map(str::to_owned).collect()),
    })
}

/// The 2.0 `<ModelExchange>` of a 3.0 one.
fn model_exchange(i: Interface) -> ModelExchange {
    ModelExchange {
        model_identifier: i.model_identifier,
        needs_execution_tool: i.needs_execution_tool,
        completed_integrator_step_not_needed: i.needs_completed_integrator_step.map(|n| !n),
        can_be_instantiated_only_once_per_process: i.can_be_instantiated_only_once_per_process,
        can_not_use_memory_management_functions: None,
        can_get_and_set_fmu_state: i.can_get_and_set_fmu_state,
        can_serialize_fmu_state: i.can_serialize_fmu_state,
        provides_directional_derivative: i.provides_directional_derivatives,
        source_files: None,
    }
}

/// The 2.0 `<CoSimulation>` of a 3.0 one.
fn co_simulation(i: Interface) -> CoSimulation {
    CoSimulation {
        model_identifier: i.model_identifier,
        needs_execution_tool: i.needs_execution_tool,
        can_handle_variable_communication_step_size: i.can_handle_variable_communication_step_size,
        can_interpolate_inputs: None,
        max_output_derivative_order: i.max_output_derivative_order,
        can_run_asynchronuously: None,
        can_be_instantiated_only_once_per_process: i.can_be_instantiated_only_once_per_process,
        can_not_use_memory_management_functions: None,
        can_get_and_set_fmu_state: i.can_get_and_set_fmu_state,
        can_serialize_fmu_state: i.can_serialize_fmu_state,
        provides_directional_derivative: i.provides_directional_derivatives,
        source_files: None,
    }
}

/// The 3.0-only attributes of `<CoSimulation>`.
fn co_simulation_3(i: &Interface) -> Fmi3CoSimulation {
    Fmi3CoSimulation {
        has_event_mode: i.has_event_mode,
        provides_intermediate_update: i.provides_intermediate_update,
        might_return_early_from_do_step: i.might_return_early_from_do_step,
        can_return_early_after_intermediate_update: i.can_return_early_after_intermediate_update,
        fixed_internal_step_size: i.fixed_internal_step_size,
        recommended_intermediate_input_smoothness: i.recommended_intermediate_input_smoothness,
        provides_evaluate_discrete_states: i.provides_evaluate_discrete_states,
    }
}

/// The 2.0 `<TypeDefinitions>` of the 3.0 ones (Clock types left out).
fn type_definitions(t: TypeDefinitions3) -> Result<TypeDefinitions, String> {
    let mut simple_types = Vec::new();
    for d in t.types {
        // no variable of a Clock type can be read, so none refers to one
        let (Some(t), raw) = d.split() else { continue };
        simple_types.push(simple_type(t, raw)?);
    }
    Ok(TypeDefinitions { simple_types })
}

/// One type definition as a 2.0 `<SimpleType>`.
fn simple_type(t: Fmi3Type, raw: RawVariable) -> Result<SimpleType, String> {
    let element = t.element_name();
    let name = raw
        .name
        .ok_or_else(|| format!("a <{element}Type> has no `name` attribute (required)"))?;
    let what = format!("{element}Type \"{name}\"");
    let int = |attr: &str, text: &Option<String>| integer(&what, t, attr, text.as_deref());
    let kind = match t {
        Fmi3Type::Float64 | Fmi3Type::Float32 => SimpleTypeKind::Real(RealType {
            quantity: raw.quantity,
            unit: raw.unit,
            display_unit: raw.display_unit,
            relative_quantity: raw.relative_quantity,
            min: float(&what, "min", raw.min.as_deref())?,
            max: float(&what, "max", raw.max.as_deref())?,
            nominal: float(&what, "nominal", raw.nominal.as_deref())?,
            unbounded: raw.unbounded,
        }),
        Fmi3Type::Boolean => SimpleTypeKind::Boolean,
        Fmi3Type::String | Fmi3Type::Binary => SimpleTypeKind::String,
        Fmi3Type::Enumeration => SimpleTypeKind::Enumeration(EnumerationType {
            quantity: raw.quantity,
            items: raw
                .items
                .into_iter()
                .map(|item| {
                    let value = integer(&what, t, "Item value", Some(&item.value))?.unwrap_or(0);
                    Ok(EnumerationItem {
                        name: item.name,
                        value,
                        description: item.description,
                    })
                })
                .collect::<Result<_, String>>()?,
        }),
        _ => SimpleTypeKind::Integer(IntegerType {
            quantity: raw.quantity,
            min: int("min", &raw.min)?,
            max: int("max", &raw.max)?,
        }),
    };
    Ok(SimpleType {
        name,
        description: raw.description,
        kind,
    })
}
