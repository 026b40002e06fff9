//! FMI 3.0 descriptions read into the 2.0 types as fmpy 0.3.32's `read_model_description`
//! reads them (`fmi3_summary.py` prints fmpy's reading; [`summary`] builds the same from
//! ours): the Reference FMUs' `FMI3.xml` and the 3.0 descriptions `fmi3::build` writes
//! for Achilles and its companions. What the 2.0 types cannot carry is refused by name.

use model_description::*;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// A Reference FMU's 3.0 description in `tests/fixtures/reference-fmus/`.
fn reference(model: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/reference-fmus")
        .join(model)
        .join("FMI3.xml")
}

fn read(path: &Path) -> ModelDescription {
    ModelDescription::from_path(path).unwrap_or_else(|e| panic!("{e}"))
}

/// fmpy's summary of each file, or `None` (a skip, outside CI) without the workspace's
/// `.venv`.
fn fmpy_summaries(files: &[PathBuf]) -> Option<Vec<Value>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = root.join("../.venv/bin/python");
    if !python.exists() {
        test_support::cannot_run(&format!("no {} with fmpy", python.display()));
        return None;
    }
    let output = std::process::Command::new(&python)
        .arg(root.join("tests/fmi3_summary.py"))
        .args(files)
        .output()
        .expect("run python");
    assert!(
        output.status.success(),
        "fmpy: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8(output.stdout).expect("UTF-8");
    Some(
        stdout
            .lines()
            .map(|l| serde_json::from_str(l).expect("JSON"))
            .collect(),
    )
}

/// Our reading of `files` equals fmpy's, file by file.
fn assert_read_as_fmpy_reads(files: &[PathBuf]) {
    let Some(expected) = fmpy_summaries(files) else {
        return;
    };
    assert_eq!(expected.len(), files.len());
    for (file, expected) in files.iter().zip(expected) {
        let ours = summary(&read(file));
        for (key, value) in expected.as_object().expect("object") {
            if let (Some(a), Some(b)) = (ours[key].as_array(), value.as_array()) {
                for (a, b) in a.iter().zip(b) {
                    assert_eq!(a, b, "{}: {key}", file.display());
                }
            }
            assert_eq!(&ours[key], value, "{}: {key}", file.display());
        }
    }
}

/// A number as fmpy's JSON gives it.
fn num(x: Option<f64>) -> Value {
    x.map_or(Value::Null, |x| json!(x))
}

fn names(md: &ModelDescription, indices: &[u32]) -> Vec<String> {
    indices
        .iter()
        .map(|&i| md.variable_at(i).expect("index").name.clone())
        .collect()
}

fn unknowns(md: &ModelDescription, list: &[Unknown]) -> Value {
    list.iter()
        .map(|u| {
            json!([
                md.variable_at(u.index).expect("index").name,
                u.dependencies.as_ref().map(|d| names(md, d)),
                u.dependencies_kind
            ])
        })
        .collect()
}

/// A variable as `fmi3_summary.py`'s `variable()` writes it: start, min, max as numbers
/// of the variable's type, causality, variability and initial with the standard's defaults.
fn variable(md: &ModelDescription, v: &ScalarVariable) -> Value {
    let (start, min, max, nominal, derivative) = match &v.kind {
        VariableKind::Real(r) => (
            num(r.start),
            num(r.min),
            num(r.max),
            num(r.nominal),
            json!(r
                .derivative
                .map(|i| md.variable_at(i).expect("state").name.clone())),
        ),
        VariableKind::Integer(i) => (
            json!(i.start),
            json!(i.min),
            json!(i.max),
            Value::Null,
            Value::Null,
        ),
        VariableKind::Enumeration(e) => (
            json!(e.start),
            json!(e.min),
            json!(e.max),
            Value::Null,
            Value::Null,
        ),
        VariableKind::Boolean(b) => (
            json!(b.start),
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Null,
        ),
        VariableKind::String(s) => (
            json!(s.start),
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Null,
        ),
    };
    json!([
        v.name,
        v.value_reference,
        v.fmi3_type.expect("read from 3.0").element_name(),
        v.effective_causality().as_str(),
        v.effective_variability().as_str(),
        v.effective_initial().map(Initial::as_str),
        start,
        md.unit_of(v),
        v.kind.declared_type(),
        min,
        max,
        nominal,
        derivative,
        v.description
    ])
}

/// The variables and the aliases (a later variable on an earlier one's value reference).
fn variables(md: &ModelDescription) -> (Value, Value) {
    let (mut primary, mut aliases) = (Vec::new(), Vec::new());
    for (i, v) in md.variables().iter().enumerate() {
        let first = md.variables()[..i]
            .iter()
            .find(|p| p.value_reference == v.value_reference);
        match first {
            None => primary.push(variable(md, v)),
            Some(p) => {
                let Value::Array(mut a) = variable(md, v) else {
                    unreachable!()
                };
                let display = match &v.kind {
                    VariableKind::Real(r) => r.display_unit.clone(),
                    _ => None,
                };
                a.extend([json!(p.name), json!(display)]);
                aliases.push(Value::Array(a));
            }
        }
    }
    (primary.into(), aliases.into())
}

fn units(md: &ModelDescription) -> Value {
    let units = md.unit_definitions.iter().flat_map(|u| &u.units);
    units
        .map(|u| {
            let base = u.base_unit.as_ref().map(|b| {
                let e =
                    [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad].map(|x| json!(x.unwrap_or(0)));
                let mut e = e.to_vec();
                e.extend([
                    json!(b.factor.unwrap_or(1.0)),
                    json!(b.offset.unwrap_or(0.0)),
                ]);
                e
            });
            let display: Vec<Value> = u
                .display_units
                .iter()
                .map(|d| json!([d.name, d.factor.unwrap_or(1.0), d.offset.unwrap_or(0.0)]))
                .collect();
            json!([u.name, base, display])
        })
        .collect()
}

/// The 3.0 element of a type definition read into `kind` (the Reference FMUs and our
/// FMUs declare Float64 and Enumeration types only).
fn types(md: &ModelDescription) -> Value {
    let types = md.type_definitions.iter().flat_map(|t| &t.simple_types);
    types
        .map(|t| match &t.kind {
            SimpleTypeKind::Real(r) => json!([t.name, "Float64", r.unit, []]),
            SimpleTypeKind::Enumeration(e) => {
                let items: Vec<Value> = e.items.iter().map(|i| json!([i.name, i.value])).collect();
                json!([t.name, "Enumeration", null, items])
            }
            other => panic!(
                "{}: a {} type in the fixtures",
                t.name,
                other.element_name()
            ),
        })
        .collect()
}

/// Our reading in the shape of `fmi3_summary.py`'s `summary()`.
fn summary(md: &ModelDescription) -> Value {
    let fmi3 = md.fmi3.as_ref().expect("3.0 facts");
    let cs3 = fmi3.co_simulation.clone().unwrap_or_default();
    let yes = |b: Option<bool>| b.unwrap_or(false);
    let (primary, aliases) = variables(md);
    let experiment = md.default_experiment.as_ref().map(|d| {
        json!([
            num(d.start_time),
            num(d.stop_time),
            num(d.tolerance),
            num(d.step_size)
        ])
    });
    json!({
        "version": md.fmi_version, "name": md.model_name, "token": md.guid,
        "me": md.model_exchange.as_ref().map(|m| &m.model_identifier),
        "me_needs_completed_integrator_step": md.model_exchange.as_ref()
            .map(|m| !m.completed_integrator_step_not_needed.unwrap_or(true)),
        "cs": md.co_simulation.as_ref().map(|c| &c.model_identifier),
        "cs_flags": md.co_simulation.as_ref().map(|c| [
            yes(c.can_handle_variable_communication_step_size), yes(cs3.has_event_mode),
            yes(cs3.provides_intermediate_update), yes(cs3.might_return_early_from_do_step),
            yes(cs3.can_return_early_after_intermediate_update)]),
        "cs_fixed_step": num(cs3.fixed_internal_step_size),
        "experiment": experiment,
        "units": units(md),
        "types": types(md),
        "variables": primary,
        "aliases": aliases,
        "outputs": unknowns(md, &md.model_structure.outputs),
        "derivatives": unknowns(md, &md.model_structure.derivatives),
        "initial_unknowns": unknowns(md, &md.model_structure.initial_unknowns),
        "event_indicators": unknowns(md, &fmi3.event_indicators),
        "categories": md.log_categories.iter().flat_map(|l| &l.categories)
            .map(|c| &c.name).collect::<Vec<_>>(),
    })
}

/// Feedthrough's description without its Binary variables (which the reader refuses).
fn feedthrough_without_binary() -> String {
    let xml = std::fs::read_to_string(reference("Feedthrough")).expect("Feedthrough");
    xml.lines()
        .filter(|l| {
            !l.contains("Binary") && !l.contains("666f6f") && !l.contains("valueReference=\"32\"")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_reference_fmus_3_0_descriptions_read_as_fmpy_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let feedthrough = dir.path().join("Feedthrough.xml");
    std::fs::write(&feedthrough, feedthrough_without_binary()).unwrap();
    let mut files: Vec<PathBuf> = ["BouncingBall", "Dahlquist", "Stair", "VanDerPol"]
        .map(reference)
        .to_vec();
    files.push(feedthrough);
    assert_read_as_fmpy_reads(&files);
}

/// The three tables, Achilles' with the `Preset` items its build script adds.
fn tables() -> [&'static fmu_core::table::Description; 3] {
    [
        &achilles::DESCRIPTION,
        &ankle_segment_table::TABLE,
        &balance_controller_table::TABLE,
    ]
}

#[test]
fn our_fmus_3_0_descriptions_read_as_fmpy_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<PathBuf> = tables()
        .iter()
        .map(|table| {
            let (_, xml) = fmi3::build::model_description(table, "0.1.0").expect("3.0 XML");
            let file = dir.path().join(format!("{}.xml", table.model_identifier));
            std::fs::write(&file, xml).unwrap();
            file
        })
        .collect();
    assert_read_as_fmpy_reads(&files);
    // the facts the importer dispatches on, independent of fmpy
    let md = read(&files[0]);
    assert_eq!(md.fmi_version, "3.0");
    let table = tables()[0];
    assert_eq!(
        md.number_of_event_indicators,
        Some(table.event_indicators.len() as u32)
    );
    assert!(md.variables().iter().all(|v| v.fmi3_type.is_some()));
}

/// `err` of reading BouncingBall's 3.0 description with `from` replaced by `to`.
fn bouncing_ball_with(from: &str, to: &str) -> String {
    let xml = std::fs::read_to_string(reference("BouncingBall")).expect("BouncingBall");
    assert!(xml.contains(from), "{from}");
    match ModelDescription::from_xml(&xml.replacen(from, to, 1)) {
        Ok(_) => panic!("{to}: read"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_binary_variable_reads_as_a_string_typed_binary() {
    let md = ModelDescription::from_path(&reference("Feedthrough")).expect("Feedthrough");
    let input = md.variable("Binary_input").expect("Binary_input");
    assert_eq!(input.value_reference, 31);
    assert_eq!(input.fmi3_type, Some(Fmi3Type::Binary));
    assert_eq!(input.causality, Some(Causality::Input));
    match &input.kind {
        VariableKind::String(s) => assert_eq!(s.start.as_deref(), Some("666f6f")),
        other => panic!("{other:?}"),
    }
    let output = md.variable("Binary_output").expect("Binary_output");
    assert_eq!(output.fmi3_type, Some(Fmi3Type::Binary));
    // the output stays one of the model structure's outputs, by its index
    let index = md
        .variables()
        .iter()
        .position(|v| v.name == "Binary_output");
    assert!(md
        .model_structure
        .outputs
        .iter()
        .any(|u| Some(u.index as usize - 1) == index));
}

#[test]
fn what_the_harness_cannot_use_is_refused_by_name() {
    let h = r#"<Float64 name="h" valueReference="1""#;
    let cases = [
        (
            h,
            r#"<Float64 clocks="9" name="h" valueReference="1""#,
            "Float64 \"h\" is clocked (clocks=\"9\")",
        ),
        (
            r#"<Float64 name="v_min""#,
            r#"<Clock name="tick" valueReference="9"/><Float64 name="v_min""#,
            "Clock \"tick\" (valueReference 9)",
        ),
        (
            r#"<EventIndicator valueReference="1"/>"#,
            r#"<ClockedState valueReference="1"/>"#,
            "<ClockedState valueReference=\"1\">",
        ),
        (
            r#"derivative="3""#,
            r#"derivative="42""#,
            "Float64 \"der(v)\": derivative=\"42\" is the value reference of no variable",
        ),
        (
            r#"<Output valueReference="3" dependencies="""#,
            r#"<Output valueReference="3" dependencies="77""#,
            "<Output valueReference=\"3\">: 77 is the value reference of no variable",
        ),
        (
            r#"<Float64 name="v_min""#,
            r#"<Int8 name="n" valueReference="9" causality="parameter" variability="fixed" start="300"/><Float64 name="v_min""#,
            "Int8 \"n\": start=\"300\" is outside the range of Int8 (-128..=127)",
        ),
        (
            r#"<Float64 name="v_min""#,
            r#"<UInt64 name="n" valueReference="9" causality="parameter" variability="fixed" start="4294967296"/><Float64 name="v_min""#,
            "UInt64 \"n\": start=\"4294967296\" is beyond the 32-bit integers",
        ),
        (
            r#"start="-9.81""#,
            r#"start="-9.81 1""#,
            "Float64 \"g\": start=\"-9.81 1\" is not one number",
        ),
    ];
    for (from, to, expected) in cases {
        let e = bouncing_ball_with(from, to);
        assert!(e.contains(expected), "{to}:\n{e}");
    }
}

#[test]
fn a_3_0_description_keeps_its_version_and_is_not_written_as_2_0() {
    let md = read(&reference("BouncingBall"));
    assert_eq!(md.fmi_version, "3.0");
    assert_eq!(md.guid, "{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}");
    // the value references of the 3.0 file became the indices of the 2.0 types
    let (state, derivative) = md.continuous_states().expect("states")[1];
    assert_eq!(
        (state.name.as_str(), derivative.name.as_str()),
        ("v", "der(v)")
    );
    assert_eq!(md.variable("h_ft").map(|v| v.value_reference), Some(1));
    let e = md.to_xml().unwrap_err().to_string();
    assert!(
        e.contains("fmiVersion=\"3.0\"") && e.contains("FMI 2.0 schema only"),
        "{e}"
    );
}
