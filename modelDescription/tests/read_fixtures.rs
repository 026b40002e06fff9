//! Reading realistic third-party-style model descriptions from `tests/fixtures/`.

mod common;

use model_description::*;

fn bouncing_ball() -> ModelDescription {
    ModelDescription::from_path(&common::fixture("BouncingBall.xml")).expect("BouncingBall.xml")
}

#[test]
fn bouncing_ball_header_and_interfaces() {
    let md = bouncing_ball();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "BouncingBall");
    assert_eq!(md.guid, "{1b8f2a60-7c3e-4d59-a0f4-6e2d9c81b7a5}");
    assert_eq!(md.number_of_event_indicators, Some(1));
    assert_eq!(md.author, None);
    let me = md.model_exchange.as_ref().expect("ModelExchange");
    assert_eq!(me.model_identifier, "BouncingBall");
    assert_eq!(me.can_get_and_set_fmu_state, Some(true));
    assert_eq!(me.completed_integrator_step_not_needed, None);
    let cs = md.co_simulation.as_ref().expect("CoSimulation");
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
    // xs:boolean also allows 1 and 0.
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(false));
    let files = &cs.source_files.as_ref().expect("SourceFiles").files;
    assert_eq!(
        files,
        &[SourceFile {
            name: "all.c".into()
        }]
    );
    let ex = md.default_experiment.as_ref().expect("DefaultExperiment");
    assert_eq!(
        (ex.start_time, ex.stop_time, ex.tolerance, ex.step_size),
        (Some(0.0), Some(3.0), None, Some(0.001))
    );
    let categories: Vec<_> = md
        .log_categories
        .as_ref()
        .expect("LogCategories")
        .categories
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(categories, ["logEvents", "logStatusError"]);
}

#[test]
fn bouncing_ball_variables() {
    let md = bouncing_ball();
    let summary: Vec<_> = md
        .variables()
        .iter()
        .map(|v| (v.name.as_str(), v.value_reference, v.effective_causality()))
        .collect();
    use Causality::*;
    assert_eq!(
        summary,
        [
            ("time", 0, Independent),
            ("h", 1, Output),
            ("der(h)", 2, Local),
            ("v", 3, Output),
            ("der(v)", 4, Local),
            ("g", 5, Parameter),
            ("e", 6, Parameter),
            ("v_min", 7, Local),
        ]
    );
    let h = md.variable("h").expect("h");
    assert_eq!(h.initial, Some(Initial::Exact));
    assert_eq!(h.description.as_deref(), Some("Position of the ball"));
    let VariableKind::Real(r) = &h.kind else {
        panic!("h is Real")
    };
    assert_eq!(r.start, Some(1.0));
    assert_eq!(r.declared_type.as_deref(), Some("Position"));
    assert_eq!(r.display_unit.as_deref(), Some("cm"));
    let VariableKind::Real(dv) = &md.variable("der(v)").expect("der(v)").kind else {
        panic!()
    };
    assert_eq!(dv.derivative, Some(md.index_of("v").expect("v")));
    let v_min = md.variable("v_min").expect("v_min");
    assert_eq!(v_min.causality, None);
    assert_eq!(v_min.variability, Some(Variability::Constant));
    assert_eq!(v_min.effective_initial(), Some(Initial::Exact));
    assert_eq!(
        md.variable_by_reference(BaseType::Real, 5)
            .map(|v| v.name.as_str()),
        Some("g")
    );
}

#[test]
fn bouncing_ball_units_types_and_structure() {
    let md = bouncing_ball();
    let units = &md.unit_definitions.as_ref().expect("UnitDefinitions").units;
    let m = units.iter().find(|u| u.name == "m").expect("unit m");
    assert_eq!(m.base_unit.as_ref().and_then(|b| b.m), Some(1));
    assert_eq!(m.display_units[0].name, "cm");
    let acc = units.iter().find(|u| u.name == "m/s2").expect("unit m/s2");
    assert_eq!(
        acc.base_unit.as_ref().map(|b| (b.m, b.s, b.kg)),
        Some((Some(1), Some(-2), None))
    );
    let types = &md
        .type_definitions
        .as_ref()
        .expect("TypeDefinitions")
        .simple_types;
    assert_eq!(types.len(), 3);
    assert!(matches!(&types[1].kind, SimpleTypeKind::Real(r) if r.unit.as_deref() == Some("m/s")));

    let ms = &md.model_structure;
    let idx = |list: &[Unknown]| list.iter().map(|u| u.index).collect::<Vec<_>>();
    assert_eq!(idx(&ms.outputs), [2, 4]);
    assert_eq!(idx(&ms.derivatives), [3, 5]);
    assert_eq!(ms.outputs[0].dependencies, None);
    assert_eq!(ms.initial_unknowns[1].dependencies, Some(vec![6]));
    assert_eq!(
        ms.initial_unknowns[1].dependencies_kind,
        Some(vec!["constant".to_owned()])
    );
}

#[test]
fn bouncing_ball_is_valid_and_survives_a_rewrite() {
    let md = bouncing_ball();
    assert_eq!(md.validate(), Ok(()));
    let again = ModelDescription::from_xml(&md.to_xml().expect("write")).expect("read");
    assert_eq!(again, md);
}

#[test]
fn bom_crlf_unknown_attributes_and_elements_are_tolerated() {
    let text = std::fs::read_to_string(common::fixture("BouncingBall.xml")).expect("fixture");
    let quirky = format!(
        "\u{feff}{}",
        text.replace('\n', "\r\n")
            .replace(
                "<ModelVariables>",
                "<ModelVariables vendor:extra=\"1\" xmlns:vendor=\"urn:x\">"
            )
            .replace(
                "<Real start=\"0.7\"",
                "<Real futureAttribute=\"x\" start=\"0.7\""
            )
            .replace(
                "</ModelStructure>",
                "  <EventIndicators><Unknown index=\"2\"/></EventIndicators>\r\n</ModelStructure>"
            )
            .replace(
                "description=\"Trajectory",
                "description=\"Multi-line\r\ndescription. Trajectory"
            )
    );
    let md = ModelDescription::from_xml(&quirky).expect("quirky BouncingBall");
    let plain = bouncing_ball();
    assert_eq!(md.model_variables, plain.model_variables);
    assert_eq!(md.model_structure, plain.model_structure);
    assert_eq!(
        md.description
            .as_deref()
            .map(|d| d.starts_with("Multi-line\ndescription.")),
        Some(true),
        "CRLF is normalized to LF"
    );
}

#[test]
fn namespaces_comments_and_empty_lists_are_tolerated() {
    let md = ModelDescription::from_xml(
        r#"<?xml version="1.0" encoding="UTF-8"?>
           <!DOCTYPE fmiModelDescription>
           <fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
               xsi:noNamespaceSchemaLocation="fmi2ModelDescription.xsd"
               fmiVersion="2.0" modelName="Q" guid="{q}">
             <CoSimulation modelIdentifier="q"/>
             <ModelVariables>
               <!-- index 1 -->
               <ScalarVariable name="a&amp;b" valueReference="0" description="line&#10;break"><Real/></ScalarVariable>
               <!-- index 2 -->
               <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
             </ModelVariables>
             <ModelStructure>
               <Outputs></Outputs>
               <Derivatives/>
               <InitialUnknowns>
                 <Unknown index="2"/>
               </InitialUnknowns>
             </ModelStructure>
           </fmiModelDescription>"#,
    )
    .expect("quirky but readable");
    let names: Vec<_> = md.variables().iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["a&b", "y"]);
    assert_eq!(
        md.variables()[0].description.as_deref(),
        Some("line\nbreak")
    );
    assert!(md.model_structure.outputs.is_empty());
    assert!(md.model_structure.derivatives.is_empty());
    assert_eq!(md.model_structure.initial_unknowns, [Unknown::new(2)]);
    // The empty Outputs list is exactly what validate() then complains about.
    assert!(md
        .validate()
        .expect_err("y is not in Outputs")
        .iter()
        .any(|p| p.contains("variable \"y\" (index 2)")));
}

#[test]
fn minimal_description_without_optional_sections() {
    let md = ModelDescription::from_xml(
        r#"<fmiModelDescription guid="g" modelName="M" fmiVersion="2.0">
             <CoSimulation modelIdentifier="m"/>
             <ModelVariables>
               <ScalarVariable name="x" valueReference="0"><Real/></ScalarVariable>
             </ModelVariables>
             <ModelStructure/>
           </fmiModelDescription>"#,
    )
    .expect("minimal");
    assert_eq!(md.model_name, "M");
    assert!(md.model_exchange.is_none() && md.unit_definitions.is_none());
    assert!(md.type_definitions.is_none() && md.log_categories.is_none());
    assert!(md.default_experiment.is_none());
    assert_eq!(md.variables().len(), 1);
    assert_eq!(md.model_structure, ModelStructure::default());
}

#[test]
fn latin1_feedthrough_with_every_type() {
    let md = ModelDescription::from_path(&common::fixture("Feedthrough-latin1.xml"))
        .expect("Feedthrough-latin1.xml");
    assert_eq!(md.model_name, "Feedthrough");
    assert_eq!(md.variable_naming_convention.as_deref(), Some("flat"));
    let kinds: Vec<_> = md
        .variables()
        .iter()
        .map(|v| v.kind.element_name())
        .collect();
    assert_eq!(
        kinds,
        [
            "Real",
            "Real",
            "Real",
            "Real",
            "Real",
            "Real",
            "Real",
            "Integer",
            "Integer",
            "Boolean",
            "Boolean",
            "String",
            "Enumeration",
            "Enumeration"
        ]
    );
    let input = md.variable("Float64_continuous_input").expect("input");
    assert_eq!(input.description.as_deref(), Some("temperature in \u{b0}C"));
    assert_eq!(input.effective_variability(), Variability::Continuous);
    let VariableKind::Real(r) = &input.kind else {
        panic!()
    };
    assert_eq!(
        (r.start, r.display_unit.as_deref()),
        (Some(293.15), Some("\u{b0}C"))
    );
    let VariableKind::Boolean(b) = &md.variable("Boolean_input").expect("bool").kind else {
        panic!()
    };
    assert_eq!(b.start, Some(false));
    let VariableKind::String(s) = &md.variable("String_parameter").expect("string").kind else {
        panic!()
    };
    assert_eq!(s.start.as_deref(), Some("Set me!"));
    let VariableKind::Enumeration(e) = &md.variable("Enumeration_input").expect("enum").kind else {
        panic!()
    };
    assert_eq!((e.declared_type.as_str(), e.start), ("Option", Some(1)));
    assert_eq!(
        md.variable_by_reference(BaseType::Integer, 13)
            .map(|v| v.name.as_str()),
        Some("Enumeration_output")
    );
    let types = &md.type_definitions.as_ref().expect("types").simple_types;
    let SimpleTypeKind::Enumeration(items) = &types[0].kind else {
        panic!()
    };
    assert_eq!(items.items[1].name, "Option 2");
    assert_eq!(items.items[1].value, 2);
    assert_eq!(md.validate(), Ok(()));
}
