//! The table as `modelDescription.xml`, through the `model-description` types
//! (the same ones the harness reads FMUs with).

use crate::logger::Category;
use crate::table::{Causality, Description, Kind, Variability};
use model_description as md;

/// The XML and its GUID: a name-based UUID (v5) of the description without a
/// GUID, so any change to the interface gives a new GUID, and the same table
/// always the same one.
pub fn model_description(table: &Description, version: &str) -> Result<(String, String), String> {
    let mut description = description(table, version);
    let unsalted = description.to_xml().map_err(|e| e.to_string())?;
    let guid = format!(
        "{{{}}}",
        uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, unsalted.as_bytes())
    );
    description.guid = guid.clone();
    description
        .validate()
        .map_err(|problems| format!("modelDescription is invalid: {}", problems.join("; ")))?;
    let xml = description.to_xml().map_err(|e| e.to_string())?;
    Ok((guid, xml))
}

fn causality(c: Causality) -> md::Causality {
    match c {
        Causality::Parameter => md::Causality::Parameter,
        Causality::CalculatedParameter => md::Causality::CalculatedParameter,
        Causality::Input => md::Causality::Input,
        Causality::Output => md::Causality::Output,
    }
}

fn variability(v: Variability) -> md::Variability {
    match v {
        Variability::Fixed => md::Variability::Fixed,
        Variability::Continuous => md::Variability::Continuous,
    }
}

/// The 1-based `<ModelVariables>` index of the variable called `name`.
fn index_of(table: &Description, name: &str) -> Option<u32> {
    let i = table.variables.iter().position(|v| v.name == name)?;
    u32::try_from(i + 1).ok()
}

/// The `<Unknown>` of variable `index`, with the dependencies the table gives
/// it (none declared: "depends on every known", as the standard reads it).
fn unknown(table: &Description, index: u32) -> md::Unknown {
    let name = table.variables[index as usize - 1].name;
    let dependencies = table
        .dependencies
        .iter()
        .find(|d| d.unknown == name)
        .map(|d| {
            let mut indices: Vec<u32> =
                d.knowns.iter().filter_map(|k| index_of(table, k)).collect();
            indices.sort_unstable();
            indices.dedup();
            indices
        });
    md::Unknown {
        index,
        dependencies,
        dependencies_kind: None,
    }
}

fn units(table: &Description) -> Vec<md::Unit> {
    table
        .units
        .iter()
        .map(|u| md::Unit {
            name: u.name.to_string(),
            base_unit: Some(md::BaseUnit {
                kg: (u.kg != 0).then_some(u.kg),
                m: (u.m != 0).then_some(u.m),
                s: (u.s != 0).then_some(u.s),
                rad: (u.rad != 0).then_some(u.rad),
                ..Default::default()
            }),
            display_units: u
                .display_units
                .iter()
                .map(|d| md::DisplayUnit {
                    name: d.name.to_string(),
                    factor: Some(d.factor),
                    ..Default::default()
                })
                .collect(),
        })
        .collect()
}

fn simple_types(table: &Description) -> Vec<md::SimpleType> {
    table
        .enumerations
        .iter()
        .map(|e| md::SimpleType {
            name: e.name.to_string(),
            description: Some(e.description.to_string()),
            kind: md::SimpleTypeKind::Enumeration(md::EnumerationType {
                items: e
                    .items
                    .iter()
                    .enumerate()
                    .map(|(i, (name, description))| md::EnumerationItem {
                        name: name.to_string(),
                        value: i as i32 + 1,
                        description: Some(description.to_string()),
                    })
                    .collect(),
                ..Default::default()
            }),
        })
        .collect()
}

fn scalar_variables(table: &Description) -> Vec<md::ScalarVariable> {
    table
        .variables
        .iter()
        .map(|v| {
            // (a calculated parameter's table start is its value before
            // initialization; the standard allows it no start attribute)
            let exact = v.causality != Causality::CalculatedParameter;
            let kind = match v.kind {
                Kind::Real {
                    unit,
                    display_unit,
                    start,
                    min,
                    max,
                    nominal,
                } => {
                    // A state derivative names its state (1-based index).
                    let derivative = table
                        .continuous_states
                        .iter()
                        .find(|s| s.derivative == v.name)
                        .and_then(|s| index_of(table, s.state));
                    md::VariableKind::Real(md::RealAttributes {
                        unit: unit.map(String::from),
                        display_unit: display_unit.map(String::from),
                        start,
                        min,
                        max,
                        nominal,
                        derivative,
                        ..Default::default()
                    })
                }
                Kind::Integer { start, min, max } => {
                    md::VariableKind::Integer(md::IntegerAttributes {
                        start: exact.then_some(start),
                        min: Some(min),
                        max: Some(max),
                        ..Default::default()
                    })
                }
                Kind::Enumeration { type_name, start } => {
                    md::VariableKind::Enumeration(md::EnumerationAttributes {
                        declared_type: type_name.to_string(),
                        start: exact.then_some(start),
                        ..Default::default()
                    })
                }
            };
            md::ScalarVariable {
                name: v.name.to_string(),
                value_reference: v.vr,
                description: Some(v.description.to_string()),
                causality: Some(causality(v.causality)),
                variability: Some(variability(v.variability)),
                initial: None,
                can_handle_multiple_set_per_time_instant: None,
                kind,
                fmi3_type: None,
            }
        })
        .collect()
}

/// `<ModelStructure>`: every output, every state derivative, and as initial
/// unknowns the outputs, the calculated parameters and the states and
/// derivatives that are calculated (all of them here: none has `initial="exact"`).
fn model_structure(table: &Description) -> md::ModelStructure {
    let outputs: Vec<u32> = (1..=table.variables.len() as u32)
        .filter(|i| table.variables[*i as usize - 1].causality == Causality::Output)
        .collect();
    let derivatives: Vec<u32> = table
        .continuous_states
        .iter()
        .filter_map(|s| index_of(table, s.derivative))
        .collect();
    let mut initial: Vec<u32> = outputs.clone();
    initial.extend(
        (1..=table.variables.len() as u32).filter(|i| {
            table.variables[*i as usize - 1].causality == Causality::CalculatedParameter
        }),
    );
    for s in table.continuous_states {
        initial.extend(index_of(table, s.state));
        initial.extend(index_of(table, s.derivative));
    }
    initial.sort_unstable();
    initial.dedup();
    md::ModelStructure {
        outputs: outputs.iter().map(|i| unknown(table, *i)).collect(),
        derivatives: derivatives.iter().map(|i| unknown(table, *i)).collect(),
        // In Initialization Mode the knowns include every parameter; the
        // dependencies are left to the standard's default (all knowns).
        initial_unknowns: initial.into_iter().map(md::Unknown::new).collect(),
    }
}

fn description(table: &Description, version: &str) -> md::ModelDescription {
    let d = table.default_experiment;
    md::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: table.model_name.into(),
        guid: String::new(),
        description: Some(table.description.into()),
        author: Some(table.author.into()),
        version: Some(version.into()),
        license: Some(table.license.into()),
        generation_tool: Some(format!("fmi2::build {version}")),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(table.event_indicators.len() as u32),
        model_exchange: table.model_exchange.map(|me| md::ModelExchange {
            model_identifier: table.model_identifier.into(),
            completed_integrator_step_not_needed: Some(me.completed_integrator_step_not_needed),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
            ..Default::default()
        }),
        co_simulation: table.co_simulation.map(|cs| md::CoSimulation {
            model_identifier: table.model_identifier.into(),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(cs.can_interpolate_inputs),
            max_output_derivative_order: Some(0),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
            ..Default::default()
        }),
        // (the XSD wants at least one child in each: a table without units or
        // enumerations has neither element)
        unit_definitions: (!table.units.is_empty()).then(|| md::UnitDefinitions {
            units: units(table),
        }),
        type_definitions: (!table.enumerations.is_empty()).then(|| md::TypeDefinitions {
            simple_types: simple_types(table),
        }),
        log_categories: Some(md::LogCategories {
            categories: Category::ALL
                .iter()
                .map(|c| md::Category {
                    name: c.name().into(),
                    description: Some(c.description().into()),
                })
                .collect(),
        }),
        default_experiment: Some(md::DefaultExperiment {
            start_time: Some(d.start_time),
            stop_time: Some(d.stop_time),
            step_size: Some(d.step_size),
            tolerance: None,
        }),
        model_variables: md::ModelVariables {
            variables: scalar_variables(table),
        },
        model_structure: model_structure(table),
        ..Default::default()
    }
}
