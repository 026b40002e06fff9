//! Writing and reading back the same value, and what the written XML looks like.

mod common;

use model_description::*;

#[test]
fn example_is_valid() {
    assert_eq!(common::example().validate(), Ok(()));
}

#[test]
fn to_xml_then_from_xml_gives_an_equal_value() {
    let md = common::example();
    let xml = md.to_xml().expect("write");
    let back = ModelDescription::from_xml(&xml).expect("read back");
    assert_eq!(back, md);
    // Writing is deterministic: the second generation is byte-identical.
    assert_eq!(back.to_xml().expect("write again"), xml);
}

#[test]
fn floats_round_trip_exactly() {
    let mut md = common::example();
    let awkward = [
        0.1 + 0.2,
        1.0 / 3.0,
        -0.0,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -1.7976931348623157e308,
        123_456_789.123_456_79,
        1e21,
    ];
    common::real_mut(&mut md, "l_mt").min = None;
    common::real_mut(&mut md, "l_mt").max = None;
    for x in awkward {
        common::real_mut(&mut md, "l_mt").start = Some(x);
        let xml = md.to_xml().expect("write");
        let back = ModelDescription::from_xml(&xml).expect("read");
        let VariableKind::Real(b) = &back.variable("l_mt").expect("l_mt").kind else {
            panic!("l_mt is Real");
        };
        let y = b.start.expect("start");
        assert_eq!(y.to_bits(), x.to_bits(), "{x:e} came back as {y:e}");
    }
}

#[test]
fn xml_text_has_declaration_indentation_and_xsd_element_order() {
    let xml = common::example().to_xml().expect("write");
    assert!(
        xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription "),
        "{xml}"
    );
    assert!(xml.ends_with("</fmiModelDescription>\n"));
    assert!(xml.contains("\n  <CoSimulation modelIdentifier=\"achilles\""));
    assert!(xml.contains("\n    <ScalarVariable name=\"time\""));
    assert!(xml.contains("\n      <Real unit=\"s\"/>"));
    let order = [
        "<ModelExchange",
        "<CoSimulation",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment",
        "<ModelVariables>",
        "<ModelStructure>",
        "<Outputs>",
        "<Derivatives>",
        "<InitialUnknowns>",
    ];
    let positions: Vec<usize> = order
        .iter()
        .map(|tag| xml.find(tag).unwrap_or_else(|| panic!("{tag} missing")))
        .collect();
    assert!(
        positions.windows(2).all(|w| w[0] < w[1]),
        "order {positions:?}"
    );
}

#[test]
fn xml_text_attributes() {
    let xml = common::example().to_xml().expect("write");
    for expected in [
        r#"fmiVersion="2.0""#,
        r#"guid="{3a0d8c2e-5b1f-4c7a-9e6d-2f4b8a1c0e93}""#,
        r#"variableNamingConvention="structured""#,
        r#"canHandleVariableCommunicationStepSize="true""#,
        r#"canRunAsynchronuously="false""#,
        r#"maxOutputDerivativeOrder="0""#,
        r#"<File name="model/tendon.c"/>"#,
        r#"<BaseUnit kg="1" m="1" s="-2"/>"#,
        r#"<DisplayUnit name="kN" factor="0.001"/>"#,
        r#"<Item name="isometric" value="1" description="constant length"/>"#,
        r#"<Boolean/>"#,
        r#"<Category name="logStatusError"/>"#,
        r#"<DefaultExperiment startTime="0" stopTime="1.5" tolerance="0.000001" stepSize="0.001"/>"#,
        r#"causality="calculatedParameter""#,
        r#"<Boolean declaredType="Flag" start="true"/>"#,
        r#"start="gastrocnemius &amp; &lt;Achilles&gt; &quot;tendon&quot;""#,
        r#"<Real unit="m/s" relativeQuantity="false" unbounded="false" derivative="4"/>"#,
        r#"<Unknown index="3" dependencies="2 4" dependenciesKind="dependent dependent"/>"#,
        r#"<Unknown index="8" dependencies=""/>"#,
        r#"<Unknown index="5"/>"#,
    ] {
        assert!(xml.contains(expected), "missing {expected} in\n{xml}");
    }
    // Absent optional attributes are omitted, never written as "".
    let input_line = xml
        .lines()
        .find(|l| l.contains(r#"name="excitation""#))
        .expect("excitation");
    assert!(!input_line.contains("initial"), "{input_line}");
    assert!(!input_line.contains("variability"), "{input_line}");
    assert_eq!(
        xml.matches(r#"="""#).count(),
        3,
        "only the deliberately empty dependencies/dependenciesKind lists are \"\""
    );
}

#[test]
fn empty_dependencies_and_absent_dependencies_stay_distinct() {
    let xml = common::example().to_xml().expect("write");
    let md = ModelDescription::from_xml(&xml).expect("read");
    let n_events = &md.model_structure.outputs[1];
    assert_eq!(n_events.dependencies, Some(vec![]));
    assert_eq!(n_events.dependencies_kind, None);
    let der = &md.model_structure.initial_unknowns[1];
    assert_eq!(der.dependencies, None);
}

#[test]
fn empty_model_structure_lists_are_omitted() {
    let mut md = common::example();
    md.model_structure.derivatives.clear();
    let xml = md.to_xml().expect("write");
    assert!(!xml.contains("<Derivatives"));
    assert_eq!(
        ModelDescription::from_xml(&xml)
            .expect("read")
            .model_structure,
        md.model_structure
    );
}

#[test]
fn non_finite_float_is_rejected_naming_the_variable() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut md = common::example();
        common::real_mut(&mut md, "k_tendon").start = Some(bad);
        let err = md.to_xml().expect_err("non-finite start must be rejected");
        assert_eq!(err.kind(), ErrorKind::Write);
        assert!(err.to_string().contains("variable \"k_tendon\""), "{err}");
        assert!(err.to_string().contains("start"), "{err}");
    }
    let mut md = common::example();
    md.default_experiment = Some(DefaultExperiment {
        step_size: Some(f64::NAN),
        ..Default::default()
    });
    let err = md.to_xml().expect_err("NaN stepSize");
    assert!(
        err.to_string().contains("DefaultExperiment: stepSize"),
        "{err}"
    );
}

#[test]
fn lookups() {
    let md = common::example();
    assert_eq!(md.variable("l_mt").map(|v| v.value_reference), Some(3));
    assert!(md.variable("nope").is_none());
    assert_eq!(md.index_of("der(l_mt)"), Some(common::DER_L_MT));
    assert_eq!(
        md.variable_at(common::PI).map(|v| v.name.as_str()),
        Some("pi")
    );
    assert!(md.variable_at(0).is_none());
    let name = |b, vr| md.variable_by_reference(b, vr).map(|v| v.name.as_str());
    assert_eq!(name(BaseType::Real, 0), Some("time"));
    assert_eq!(name(BaseType::Real, 3), Some("l_mt"));
    // Integer and Enumeration share value references.
    assert_eq!(name(BaseType::Integer, 0), Some("mode"));
    assert_eq!(name(BaseType::Integer, 1), Some("n_events"));
    assert_eq!(name(BaseType::Boolean, 0), Some("enabled"));
    assert_eq!(name(BaseType::String, 0), Some("label"));
    assert_eq!(name(BaseType::Boolean, 1), None);
}

#[test]
fn effective_attributes_follow_the_fmi_defaults() {
    let md = common::example();
    let v = |n| md.variable(n).expect(n);
    assert_eq!(v("pi").effective_causality(), Causality::Local);
    assert_eq!(v("pi").effective_initial(), Some(Initial::Exact));
    assert_eq!(
        v("der(l_mt)").effective_variability(),
        Variability::Continuous
    );
    assert_eq!(
        v("der(l_mt)").effective_initial(),
        Some(Initial::Calculated)
    );
    assert_eq!(v("k_tendon").effective_initial(), Some(Initial::Exact));
    assert_eq!(v("excitation").effective_initial(), None);
    assert_eq!(
        Causality::CalculatedParameter.to_string(),
        "calculatedParameter"
    );
}
