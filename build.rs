//! Generates, from the variable table in `src/variables.rs` and the thesis data
//! in `data/thesis/`, everything that must agree with them:
//! - `$OUT_DIR/modelDescription.xml` (through the `model-description` types),
//! - `$OUT_DIR/generated.rs`: the GUID and the value-reference constants,
//! - `$OUT_DIR/presets.rs`: the thesis parameter sets,
//! - `include/achilles.h`: the C header (cbindgen) with the value references.

#[path = "src/variables.rs"]
#[allow(dead_code)]
mod variables;

use model_description as md;
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use variables::{Causality, Kind, Variability};

const FITTED: &str = "data/thesis/fitted_parameters.csv";
const LENGTHS: &str = "data/thesis/tendon_lengths.csv";

fn main() {
    if let Err(e) = run() {
        eprintln!("build.rs: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    for path in [
        "src/variables.rs",
        FITTED,
        LENGTHS,
        "cbindgen.toml",
        "src/fmi2",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| e.to_string())?);
    check_table()?;
    let presets = read_presets()?;
    write(&out.join("presets.rs"), &presets_rs(&presets))?;

    let mut description = model_description(&presets)?;
    // The GUID is a name-based UUID of the description itself: any change to
    // the interface gives a new GUID, and the same sources always the same one.
    description.guid = String::new();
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
    write(&out.join("modelDescription.xml"), &xml)?;
    write(&out.join("generated.rs"), &generated_rs(&guid))?;
    header()?;
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    // Leave an unchanged file alone so its timestamp does not trigger rebuilds.
    if std::fs::read_to_string(path).ok().as_deref() == Some(text) {
        return Ok(());
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The table's own consistency: unique names and value references, known units.
fn check_table() -> Result<(), String> {
    let mut names = BTreeSet::new();
    let mut vrs = BTreeSet::new();
    for v in variables::VARIABLES {
        if !names.insert(v.name) {
            return Err(format!("variable name {} is declared twice", v.name));
        }
        if !vrs.insert(v.vr) {
            return Err(format!(
                "value reference {} is used twice ({})",
                v.vr, v.name
            ));
        }
        if let Kind::Real {
            unit: Some(unit),
            display_unit,
            ..
        } = v.kind
        {
            let u = variables::UNITS
                .iter()
                .find(|u| u.name == unit)
                .ok_or_else(|| format!("{}: unknown unit {unit}", v.name))?;
            if let Some(d) = display_unit {
                if !u.display_units.iter().any(|du| du.name == d) {
                    return Err(format!("{}: unit {unit} has no display unit {d}", v.name));
                }
            }
        }
    }
    Ok(())
}

/// One row of `fitted_parameters.csv` joined with its ultrasound rest length.
struct PresetRow {
    name: String,
    volunteer: u8,
    foot: String,
    movement: String,
    /// (value, ci low, ci high) in SI, as decimal literals.
    b: [String; 3],
    k2: [String; 3],
    k1: [String; 3],
    rest_length: String,
    /// The thesis' own figures for the item description.
    summary: String,
}

/// `text` (a decimal in thesis units) scaled by 10^exp, as an exact Rust literal.
fn scaled(text: &str, exp: i32, file: &str, line: usize) -> Result<String, String> {
    let v: f64 = format!("{}e{exp}", text.trim())
        .parse()
        .map_err(|_| format!("{file}:{line}: '{text}' is not a number"))?;
    if !v.is_finite() || v < 0.0 {
        return Err(format!(
            "{file}:{line}: '{text}' must be a finite non-negative number"
        ));
    }
    Ok(format!("{v:?}"))
}

fn read_csv(file: &str) -> Result<Vec<csv::StringRecord>, String> {
    let mut reader = csv::Reader::from_path(file).map_err(|e| format!("{file}: {e}"))?;
    reader
        .records()
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("{file}: {e}"))
}

fn read_presets() -> Result<Vec<PresetRow>, String> {
    let lengths = read_csv(LENGTHS)?;
    let mut rows = Vec::new();
    for (i, r) in read_csv(FITTED)?.iter().enumerate() {
        let line = i + 2;
        let field = |k: usize| {
            r.get(k)
                .ok_or_else(|| format!("{FITTED}:{line}: missing column {}", k + 1))
        };
        let (volunteer, foot, movement) = (field(0)?, field(1)?, field(2)?);
        let triple = |k: usize, exp: i32| -> Result<[String; 3], String> {
            Ok([
                scaled(field(k)?, exp, FITTED, line)?,
                scaled(field(k + 1)?, exp, FITTED, line)?,
                scaled(field(k + 2)?, exp, FITTED, line)?,
            ])
        };
        let rest = lengths
            .iter()
            .find(|l| {
                l.get(0) == Some(volunteer)
                    && l.get(1) == Some(foot)
                    && l.get(2) == Some("ultrasound")
            })
            .and_then(|l| l.get(3))
            .ok_or_else(|| {
                format!("{LENGTHS}: no ultrasound rest length for volunteer {volunteer} {foot}")
            })?;
        rows.push(PresetRow {
            name: format!("V{volunteer}_{foot}_{movement}"),
            volunteer: volunteer.parse().map_err(|_| format!("{FITTED}:{line}: bad volunteer '{volunteer}'"))?,
            foot: foot.to_string(),
            movement: movement.to_string(),
            b: triple(3, 3)?,
            k2: triple(6, 3)?,
            k1: triple(10, 3)?,
            rest_length: scaled(rest, -3, LENGTHS, line)?,
            summary: format!(
                "Volunteer {volunteer}, {foot} foot, {movement} fit: b = {} N.s/mm, k2 = {} N/mm, k1 = {} N/mm, l_AT0 = {rest} mm",
                field(3)?, field(6)?, field(10)?
            ),
        });
    }
    if rows.is_empty() {
        return Err(format!("{FITTED} has no parameter sets"));
    }
    Ok(rows)
}

fn presets_rs(rows: &[PresetRow]) -> String {
    let mut s = String::from("/// The thesis presets, in the order of `fitted_parameters.csv` (generated by build.rs).\npub static PRESETS: &[Preset] = &[\n");
    for r in rows {
        let _ = writeln!(
            s,
            "    Preset {{ name: {:?}, volunteer: {}, foot: {:?}, movement: {:?}, b: {}, b_ci: ({}, {}), k2: {}, k2_ci: ({}, {}), k1: {}, k1_ci: ({}, {}), tendon_rest_length: {} }},",
            r.name, r.volunteer, r.foot, r.movement, r.b[0], r.b[1], r.b[2], r.k2[0], r.k2[1], r.k2[2], r.k1[0], r.k1[1], r.k1[2], r.rest_length
        );
    }
    s.push_str("];\n");
    s
}

/// `tendon.restLength` → `TENDON_REST_LENGTH`.
fn constant_name(name: &str) -> String {
    let mut s = String::new();
    for (i, c) in name.chars().enumerate() {
        if c == '.' {
            s.push('_');
        } else if c.is_ascii_uppercase() && i > 0 {
            s.push('_');
            s.push(c);
        } else {
            s.push(c.to_ascii_uppercase());
        }
    }
    s
}

fn generated_rs(guid: &str) -> String {
    let mut s = format!(
        "/// GUID of this build's modelDescription.xml (a UUID v5 of its contents).\npub const GUID: &str = {guid:?};\n\n\
         /// Value references, one per variable of `variables::VARIABLES`.\npub mod vr {{\n"
    );
    for v in variables::VARIABLES {
        let _ = writeln!(
            s,
            "    /// `{}`: {}\n    pub const {}: u32 = {};",
            v.name,
            v.description,
            constant_name(v.name),
            v.vr
        );
    }
    s.push_str("}\n\n");
    // vr -> position in VARIABLES, so value access is one array load.
    let max = variables::VARIABLES.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
    let mut index = vec![-1i16; max + 1];
    for (i, v) in variables::VARIABLES.iter().enumerate() {
        index[v.vr as usize] = i as i16;
    }
    let _ = writeln!(
        s,
        "/// Position in `variables::VARIABLES` of each value reference (-1: none).\npub const VR_INDEX: [i16; {}] = {:?};",
        index.len(),
        index
    );
    s
}

fn causality(c: Causality) -> md::Causality {
    match c {
        Causality::Parameter => md::Causality::Parameter,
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

/// An enumeration item: (name, description).
type Item = (String, String);

fn model_description(presets: &[PresetRow]) -> Result<md::ModelDescription, String> {
    let units = variables::UNITS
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
        .collect();

    let mut enumerations: Vec<(String, String, Vec<Item>)> = variables::ENUMERATIONS
        .iter()
        .map(|e| {
            let items = e
                .items
                .iter()
                .map(|(n, d)| (n.to_string(), d.to_string()))
                .collect();
            (e.name.to_string(), e.description.to_string(), items)
        })
        .collect();
    let mut preset_items = vec![(
        "custom".to_string(),
        "the explicit parameters muscle.b, muscle.k2, tendon.k1, tendon.restLength".to_string(),
    )];
    preset_items.extend(presets.iter().map(|p| (p.name.clone(), p.summary.clone())));
    enumerations.push((
        "Preset".into(),
        "Thesis parameter sets (linear tendon fits, Tables 5.3-5.6)".into(),
        preset_items,
    ));
    let simple_types = enumerations
        .into_iter()
        .map(|(name, description, items)| md::SimpleType {
            name,
            description: Some(description),
            kind: md::SimpleTypeKind::Enumeration(md::EnumerationType {
                items: items
                    .into_iter()
                    .enumerate()
                    .map(|(i, (name, description))| md::EnumerationItem {
                        name,
                        value: i as i32 + 1,
                        description: Some(description),
                    })
                    .collect(),
                ..Default::default()
            }),
        })
        .collect();

    let mut scalar_variables = Vec::new();
    let mut outputs = Vec::new();
    for (index, v) in variables::VARIABLES.iter().enumerate() {
        let kind = match v.kind {
            Kind::Real {
                unit,
                display_unit,
                start,
                min,
                max,
            } => md::VariableKind::Real(md::RealAttributes {
                unit: unit.map(String::from),
                display_unit: display_unit.map(String::from),
                start,
                min,
                max,
                ..Default::default()
            }),
            Kind::Integer { start, min, max } => md::VariableKind::Integer(md::IntegerAttributes {
                start: Some(start),
                min: Some(min),
                max: Some(max),
                ..Default::default()
            }),
            Kind::Enumeration { type_name, start } => {
                md::VariableKind::Enumeration(md::EnumerationAttributes {
                    declared_type: type_name.to_string(),
                    start: Some(start),
                    ..Default::default()
                })
            }
        };
        if v.causality == Causality::Output {
            outputs.push(md::Unknown {
                index: index as u32 + 1,
                dependencies: None,
                dependencies_kind: None,
            });
        }
        scalar_variables.push(md::ScalarVariable {
            name: v.name.to_string(),
            value_reference: v.vr,
            description: Some(v.description.to_string()),
            causality: Some(causality(v.causality)),
            variability: Some(variability(v.variability)),
            initial: None,
            can_handle_multiple_set_per_time_instant: None,
            kind,
        });
    }

    let (start, stop, step) = variables::DEFAULT_EXPERIMENT;
    Ok(md::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: variables::MODEL_NAME.into(),
        guid: String::new(),
        description: Some(variables::MODEL_DESCRIPTION.into()),
        author: Some("The Achilles developers".into()),
        version: Some(std::env::var("CARGO_PKG_VERSION").unwrap_or_default()),
        license: Some("Apache-2.0".into()),
        generation_tool: Some(format!(
            "Achilles build.rs {}",
            std::env::var("CARGO_PKG_VERSION").unwrap_or_default()
        )),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        co_simulation: Some(md::CoSimulation {
            model_identifier: variables::MODEL_IDENTIFIER.into(),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(true),
            max_output_derivative_order: Some(0),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
            ..Default::default()
        }),
        unit_definitions: Some(md::UnitDefinitions { units }),
        type_definitions: Some(md::TypeDefinitions { simple_types }),
        log_categories: Some(md::LogCategories {
            categories: variables::LOG_CATEGORIES
                .iter()
                .map(|c| md::Category {
                    name: c.name.into(),
                    description: Some(c.description.into()),
                })
                .collect(),
        }),
        default_experiment: Some(md::DefaultExperiment {
            start_time: Some(start),
            stop_time: Some(stop),
            step_size: Some(step),
            tolerance: None,
        }),
        model_variables: md::ModelVariables {
            variables: scalar_variables,
        },
        model_structure: md::ModelStructure {
            outputs: outputs.clone(),
            derivatives: Vec::new(),
            initial_unknowns: outputs,
        },
        ..Default::default()
    })
}

/// The C header for C users: the 34 FMI functions as this library exports
/// them, and the value references as `#define`s.
fn header() -> Result<(), String> {
    let crate_dir = std::env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?;
    let mut trailer = String::from("\n/* Value references (generated from src/variables.rs). */\n");
    for v in variables::VARIABLES {
        let _ = writeln!(
            trailer,
            "#define ACHILLES_VR_{} {}u /* {} */",
            constant_name(v.name),
            v.vr,
            v.name
        );
    }
    let mut config = cbindgen::Config::from_file(Path::new(&crate_dir).join("cbindgen.toml"))
        .map_err(|e| format!("cbindgen.toml: {e}"))?;
    config.trailer = Some(trailer);
    let bindings = cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
        .map_err(|e| format!("cbindgen: {e}"))?;
    let mut text = Vec::new();
    bindings.write(&mut text);
    let text = String::from_utf8(text).map_err(|e| e.to_string())?;
    write(&Path::new(&crate_dir).join("include/achilles.h"), &text)
}
