//! The FMI 3.0 modelDescription.xml of every FMU's table: valid against the
//! standard's `fmi3ModelDescription.xsd` (fmpy's copy, `FMI3_XSD`), and the
//! same interface as the FMI 2.0 description of the same table (which the
//! 2.0 tests hold to fmpy and the 2.0 XSD): every variable with its value
//! reference, type, causality, variability, unit, start and range, and the
//! same outputs, derivatives, dependencies and initial unknowns, now by value
//! reference.

use fmu_core::table::{Description, Enumeration};
use model_description as md;
use quick_xml::events::Event;
use std::collections::BTreeMap;

/// The three tables, as their model libraries' build scripts see them:
/// Achilles' build script adds the enumeration `Preset`, `custom` and one
/// item per thesis fit read from `data/thesis/`; its first item is enough for
/// the shape of the interface.
fn tables() -> [&'static Description; 3] {
    let mut achilles = achilles_table::TABLE;
    let mut enumerations = achilles.enumerations.to_vec();
    enumerations.push(Enumeration {
        name: "Preset",
        description: "Thesis parameter sets",
        items: &[("custom", "the explicit parameters")],
    });
    achilles.enumerations = Vec::leak(enumerations);
    [
        Box::leak(Box::new(achilles)),
        &ankle_segment_table::TABLE,
        &balance_controller_table::TABLE,
    ]
}

#[test]
fn a_table_that_names_an_undeclared_enumeration_is_refused() {
    let error = fmi3::build::model_description(&achilles_table::TABLE, "0.1.0").unwrap_err();
    assert!(error.contains("unknown enumeration Preset"), "{error}");
}

/// An element of the 3.0 document: its tag and attributes.
type Element = (String, BTreeMap<String, String>);

/// The elements of `xml` in document order (start and empty tags).
fn elements(xml: &str) -> Vec<Element> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let tag = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attributes = e
                    .attributes()
                    .map(|a| {
                        let a = a.expect("attribute");
                        let key = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
                        (key, a.unescape_value().expect("value").into_owned())
                    })
                    .collect();
                out.push((tag, attributes));
            }
            Event::Eof => return out,
            _ => {}
        }
    }
}

fn lower_first(name: String) -> String {
    let mut c = name.chars();
    c.next()
        .map(|f| f.to_lowercase().chain(c).collect())
        .unwrap_or_default()
}

/// A 2.0 variable as the attributes its 3.0 element must carry.
fn expected_3_0(v: &md::ScalarVariable) -> Element {
    let mut a = BTreeMap::new();
    a.insert("name".into(), v.name.clone());
    a.insert("valueReference".into(), v.value_reference.to_string());
    let causality = v
        .causality
        .expect("the 2.0 generator writes every causality");
    a.insert("causality".into(), lower_first(format!("{causality:?}")));
    let variability = v.variability.expect("and every variability");
    a.insert(
        "variability".into(),
        lower_first(format!("{variability:?}")),
    );
    let mut put = |k: &str, value: Option<String>| {
        if let Some(value) = value {
            a.insert(k.into(), value);
        }
    };
    let tag = match &v.kind {
        md::VariableKind::Real(r) => {
            put("unit", r.unit.clone());
            put("displayUnit", r.display_unit.clone());
            put("start", r.start.map(|s| s.to_string()));
            put("min", r.min.map(|s| s.to_string()));
            put("max", r.max.map(|s| s.to_string()));
            put("nominal", r.nominal.map(|s| s.to_string()));
            "Float64"
        }
        md::VariableKind::Integer(i) => {
            put("start", i.start.map(|s| s.to_string()));
            put("min", i.min.map(|s| s.to_string()));
            put("max", i.max.map(|s| s.to_string()));
            "Int32"
        }
        md::VariableKind::Enumeration(e) => {
            put("declaredType", Some(e.declared_type.clone()));
            put("start", e.start.map(|s| s.to_string()));
            "Enumeration"
        }
        other => panic!("{}: no such type in the tables: {other:?}", v.name),
    };
    (tag.into(), a)
}

/// The tables' descriptions are shown in both versions' documents: none may
/// name a function or status of FMI 2.0 ("fmi2Error", "fmi2DoStep") in the
/// 3.0 one (its log categories, the layer's own, name 3.0's statuses).
#[test]
fn no_description_the_3_0_document_shows_names_an_fmi_2_0_function_or_status() {
    for table in tables() {
        let (_, xml) = fmi3::build::model_description(table, "0.1.0").expect("3.0 description");
        for (tag, attributes) in elements(&xml) {
            let Some(text) = attributes.get("description") else {
                continue;
            };
            assert!(
                !text.contains("fmi2"),
                "{}: {tag} {:?}: {text}",
                table.model_identifier,
                attributes.get("name")
            );
        }
    }
}

#[test]
fn every_table_gives_a_3_0_description_the_standard_xsd_accepts() {
    let Some(xsd) = test_support::conformance::fmi3_schema() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for table in tables() {
        let (token, xml) = fmi3::build::model_description(table, "0.1.0").unwrap();
        assert!(xml.contains(&format!("instantiationToken=\"{token}\"")));
        let file = dir.path().join(format!("{}.xml", table.model_identifier));
        std::fs::write(&file, &xml).unwrap();
        test_support::conformance::assert_schema_valid(&xsd, &file);
    }
    fmpy_reads(dir.path());
}

/// fmpy's own checks of a 3.0 description (`read_model_description` with
/// every validation: the XSD, the variable names, the model structure), run
/// on every `*.xml` in `dir` with the workspace's `.venv` (as tests/all.sh
/// makes it); each must give its number of variables.
fn fmpy_reads(dir: &std::path::Path) {
    let python = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    if !python.exists() {
        test_support::cannot_run(&format!("no {} with fmpy", python.display()));
        return;
    }
    let script = "import sys, glob\n\
        from fmpy.model_description import read_model_description as read\n\
        for f in sorted(glob.glob(sys.argv[1] + '/*.xml')):\n\
        \x20   md = read(f, validate=True, validate_variable_names=True, validate_model_structure=True)\n\
        \x20   print(md.fmiVersion, md.modelName, len(md.modelVariables))\n";
    let output = std::process::Command::new(&python)
        .args(["-c", script])
        .arg(dir)
        .output()
        .expect("run python");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "fmpy refuses a description:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let expected: Vec<String> = tables()
        .iter()
        .map(|t| {
            let n = 1 + t.variables.len() + t.event_indicators.len();
            (t.model_identifier, format!("3.0 {} {n}", t.model_name))
        })
        .collect::<BTreeMap<_, _>>()
        .into_values()
        .collect();
    assert_eq!(stdout.lines().collect::<Vec<_>>(), expected);
}

#[test]
fn the_3_0_variables_are_the_2_0_ones_with_the_same_attributes() {
    for table in tables() {
        let (_, xml2) = fmi2::build::xml::model_description(table, "0.1.0").unwrap();
        let md2 = md::ModelDescription::from_xml(&xml2).unwrap();
        let (_, xml3) = fmi3::build::model_description(table, "0.1.0").unwrap();
        let all = elements(&xml3);
        let variables: Vec<Element> = all
            .iter()
            .filter(|(tag, _)| ["Float64", "Int32", "Enumeration"].contains(&tag.as_str()))
            .map(|(tag, a)| {
                let mut a = a.clone();
                a.remove("description");
                a.remove("derivative");
                (tag.clone(), a)
            })
            .collect();
        // first the independent variable, time, at value reference 0
        let (tag, time) = &variables[0];
        assert_eq!((tag.as_str(), time["name"].as_str()), ("Float64", "time"));
        assert_eq!(time["causality"], "independent");
        assert_eq!(time["valueReference"], "0");
        let expected: Vec<Element> = md2.variables().iter().map(expected_3_0).collect();
        let n = expected.len() + 1;
        assert_eq!(variables[1..n], expected[..], "{}", table.model_name);
        // then one local Float64 per event indicator, beyond every table vr
        assert_eq!(variables.len() - n, table.event_indicators.len());
        for (i, (_, a)) in variables[n..].iter().enumerate() {
            assert_eq!(a["causality"], "local");
            assert_eq!(a["name"], table.event_indicators[i].name);
            let vr: u32 = a["valueReference"].parse().unwrap();
            assert!(md2.variables().iter().all(|v| v.value_reference < vr));
        }
    }
}

/// The value reference of 2.0 variable `index` (1-based).
fn vr_at(md2: &md::ModelDescription, index: u32) -> String {
    md2.variable_at(index).unwrap().value_reference.to_string()
}

/// `(valueReference, dependencies)` of a 2.0 `<Unknown>` in 3.0 terms.
fn unknown_by_vr(md2: &md::ModelDescription, u: &md::Unknown) -> (String, Option<String>) {
    let deps = u.dependencies.as_ref().map(|d| {
        let mut vrs: Vec<u32> = d
            .iter()
            .map(|i| md2.variable_at(*i).unwrap().value_reference)
            .collect();
        vrs.sort_unstable();
        let text: Vec<String> = vrs.iter().map(u32::to_string).collect();
        text.join(" ")
    });
    (vr_at(md2, u.index), deps)
}

fn of_tag(all: &[Element], tag: &str) -> Vec<(String, Option<String>)> {
    all.iter()
        .filter(|(t, _)| t == tag)
        .map(|(_, a)| (a["valueReference"].clone(), a.get("dependencies").cloned()))
        .collect()
}

#[test]
fn the_3_0_model_structure_is_the_2_0_one_by_value_reference() {
    for table in tables() {
        let (_, xml2) = fmi2::build::xml::model_description(table, "0.1.0").unwrap();
        let md2 = md::ModelDescription::from_xml(&xml2).unwrap();
        let (_, xml3) = fmi3::build::model_description(table, "0.1.0").unwrap();
        let all = elements(&xml3);
        let s = &md2.model_structure;
        let name = table.model_name;
        let outputs: Vec<_> = s.outputs.iter().map(|u| unknown_by_vr(&md2, u)).collect();
        assert_eq!(of_tag(&all, "Output"), outputs, "{name}");
        let derivatives: Vec<_> = s
            .derivatives
            .iter()
            .map(|u| unknown_by_vr(&md2, u))
            .collect();
        assert_eq!(
            of_tag(&all, "ContinuousStateDerivative"),
            derivatives,
            "{name}"
        );
        let initial: Vec<_> = s
            .initial_unknowns
            .iter()
            .map(|u| (vr_at(&md2, u.index), None))
            .collect();
        assert_eq!(of_tag(&all, "InitialUnknown"), initial, "{name}");
        let events = of_tag(&all, "EventIndicator");
        assert_eq!(
            events.len() as u32,
            md2.number_of_event_indicators.unwrap_or(0),
            "{name}"
        );
        // a derivative names its state by value reference (2.0: by index)
        for (state, derivative) in md2.continuous_states().unwrap() {
            let element = all
                .iter()
                .find(|(_, a)| a.get("name") == Some(&derivative.name))
                .unwrap();
            assert_eq!(element.1["derivative"], state.value_reference.to_string());
        }
    }
}
