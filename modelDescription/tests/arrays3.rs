//! FMI 3.0 arrays and structural parameters: the Reference FMUs' StateSpace (`FMI3.xml`,
//! m = n = r = 3) read with each array's shape from its `<Dimension>`s, and what cannot
//! give a shape refused by name.

use model_description::*;
use std::path::Path;

fn state_space_xml() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/reference-fmus/StateSpace/FMI3.xml");
    std::fs::read_to_string(path).expect("StateSpace FMI3.xml")
}

/// The refusal of StateSpace with `from` replaced by `to` (once).
fn refusal(from: &str, to: &str) -> String {
    let xml = state_space_xml();
    assert!(xml.contains(from), "{from}");
    match ModelDescription::from_xml(&xml.replacen(from, to, 1)) {
        Ok(_) => panic!("{to}: read"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn state_space_arrays_take_their_shapes_from_the_structural_parameters() {
    let md = ModelDescription::from_xml(&state_space_xml()).expect("StateSpace");
    // A, B, C, D: 3 × 3 (n × n, n × m, r × n, r × m); x0, u, y, x, der(x): 3
    for (name, vr, shape) in [
        ("A", 4, vec![3, 3]),
        ("B", 5, vec![3, 3]),
        ("D", 7, vec![3, 3]),
        ("u", 9, vec![3]),
        ("y", 10, vec![3]),
        ("der(x)", 12, vec![3]),
    ] {
        let v = md.variable(name).expect(name);
        assert_eq!(v.value_reference, vr, "{name}");
        assert_eq!(md.shape(vr), Some(shape.as_slice()), "{name}");
        assert_eq!(md.elements(vr), shape.iter().product::<usize>(), "{name}");
    }
    // a scalar has no shape and one value
    assert_eq!(md.shape(0), None);
    assert_eq!(md.elements(0), 1);
    // m, n, r: structural parameters, read as parameters with their start
    let m = md.variable("m").expect("m");
    assert_eq!(m.causality, Some(Causality::Parameter));
    assert!(md.is_structural_parameter(1) && md.is_structural_parameter(3));
    assert!(!md.is_structural_parameter(4));
    match &m.kind {
        VariableKind::Integer(i) => assert_eq!(i.start, Some(3)),
        other => panic!("{other:?}"),
    }
    // an array's start list is not a scalar start
    match &md.variable("u").expect("u").kind {
        VariableKind::Real(r) => assert_eq!(r.start, None),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_smaller_structural_parameter_gives_smaller_arrays() {
    // n = 2 and the start lists shortened to match: A 2 × 2, B 2 × 3, C 3 × 2, x 2
    let xml = state_space_xml()
        .replace(
            r#"description="Number of states" causality="structuralParameter" variability="tunable" start="3""#,
            r#"description="Number of states" causality="structuralParameter" variability="tunable" start="2""#,
        )
        .replacen(r#"start="1 0 0 0 1 0 0 0 1""#, r#"start="1 0 0 1""#, 1)
        .replacen(r#"start="1 0 0 0 1 0 0 0 1""#, r#"start="1 0 0 0 1 0""#, 1)
        .replacen(r#"start="1 0 0 0 1 0 0 0 1""#, r#"start="1 0 0 1 0 0""#, 1)
        .replace(r#"start="0 0 0""#, r#"start="0 0""#);
    let md = ModelDescription::from_xml(&xml).expect("n = 2");
    assert_eq!(md.shape(4), Some([2, 2].as_slice()));
    assert_eq!(md.shape(5), Some([2, 3].as_slice()));
    assert_eq!(md.shape(6), Some([3, 2].as_slice()));
    assert_eq!(md.shape(11), Some([2].as_slice()));
    assert_eq!(md.shape(10), Some([3].as_slice()));
}

#[test]
fn element_names_are_row_major_and_one_based() {
    assert_eq!(element_names("y", &[3]), ["y[1]", "y[2]", "y[3]"]);
    assert_eq!(
        element_names("A", &[2, 3]),
        ["A[1,1]", "A[1,2]", "A[1,3]", "A[2,1]", "A[2,2]", "A[2,3]"]
    );
    assert_eq!(element_names("T", &[2, 1, 2]).len(), 4);
    assert_eq!(element_names("T", &[2, 1, 2])[1], "T[1,1,2]");
    assert_eq!(element_names("k", &[]), ["k"]);
    assert!(element_names("e", &[2, 0]).is_empty());
}

#[test]
fn an_array_without_a_usable_shape_is_refused_by_name() {
    let u_dimension = r#"description="Input vector" causality="input" start="1 2 3">
            <Dimension valueReference="1"/>"#;
    let u_with = |d: &str| {
        format!(
            r#"description="Input vector" causality="input" start="1 2 3">
            {d}"#
        )
    };
    let cases = [
        // a dimension naming a variable that is not a structural parameter (B)
        (
            u_with(r#"<Dimension valueReference="5"/>"#),
            r#"Float64 "u": <Dimension> 1 has valueReference="5", "B", which is not a structural parameter (causality="structuralParameter")"#.to_owned(),
        ),
        (
            u_with(r#"<Dimension valueReference="99"/>"#),
            r#"Float64 "u": <Dimension> 1 has valueReference="99", the value reference of no variable"#.to_owned(),
        ),
        (
            u_with(r#"<Dimension start="3" valueReference="1"/>"#),
            r#"Float64 "u": <Dimension> 1 must have exactly one of `start` and `valueReference`"#.to_owned(),
        ),
        (
            u_with(r#"<Dimension/>"#),
            r#"Float64 "u": <Dimension> 1 must have exactly one of `start` and `valueReference`"#.to_owned(),
        ),
        (
            u_with(r#"<Dimension start="three"/>"#),
            r#"Float64 "u": <Dimension> 1 has start="three", which is not a whole number of elements"#.to_owned(),
        ),
        (
            u_with(r#"<Dimension start="0"/>"#),
            r#"Float64 "u": <Dimension> 1 is 0 (start="0"): arrays without elements are not supported"#.to_owned(),
        ),
        (
            u_with(r#"<Dimension start="1048577"/>"#),
            r#"Float64 "u" is an array of [1048577] elements, more than the 1048576 an array may have here"#.to_owned(),
        ),
        // a product beyond usize is refused, not wrapped
        (
            u_with(r#"<Dimension start="4294967296"/><Dimension start="4294967296"/><Dimension start="4294967296"/>"#),
            r#"Float64 "u" is an array of [4294967296, 4294967296, 4294967296] elements, more than the 1048576"#.to_owned(),
        ),
        (
            u_with(r#"<Dimension start="2"/>"#),
            r#"Float64 "u" is an array of [2] = 2 elements but its start lists 3 values (one per element, row-major)"#.to_owned(),
        ),
    ];
    for (to, expected) in &cases {
        let e = refusal(u_dimension, to);
        assert!(
            e.contains(expected.as_str()),
            "{to}:\n{e}\nnot:\n{expected}"
        );
    }
    // a structural parameter of size 0, named with its value
    let e = refusal(
        r#"description="Number of inputs" causality="structuralParameter" variability="tunable" start="3""#,
        r#"description="Number of inputs" causality="structuralParameter" variability="tunable" start="0""#,
    );
    assert!(
        e.contains(r#"Float64 "B": <Dimension> 2 is 0 (valueReference="1", "m" = 0)"#),
        "{e}"
    );
    // a start value that is not a number
    let e = refusal(r#"start="1 2 3""#, r#"start="1 x 3""#);
    assert!(
        e.contains(r#"Float64 "u": start="x" is not one number"#),
        "{e}"
    );
    // String arrays are not read
    let e = refusal(
        r#"<Float64 name="y""#,
        r#"<String name="s" valueReference="20" causality="parameter" variability="fixed"><Dimension start="2"/></String><Float64 name="y""#,
    );
    assert!(
        e.contains(
            r#"String "s" is an array (<Dimension>): FMI 3.0 arrays of String are not supported"#
        ),
        "{e}"
    );
}
