//! Broken input gives an `Err` with a useful message, never a panic.

mod common;

use model_description::*;

/// The parse error for `xml`, which must be an `Err` of kind `Parse`.
fn parse_error(xml: &str) -> String {
    match ModelDescription::from_xml(xml) {
        Ok(md) => panic!("accepted broken input, got {md:?}"),
        Err(e) => {
            assert_eq!(e.kind(), ErrorKind::Parse, "{e}");
            e.to_string()
        }
    }
}

fn example_xml() -> String {
    common::example().to_xml().expect("write")
}

/// Asserts that `message` contains every one of `parts`.
fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            message.contains(part),
            "{message:?} does not mention {part:?}"
        );
    }
}

#[test]
fn truncated_inside_a_tag() {
    let xml = example_xml();
    let cut = xml.find("<Unknown").expect("Unknown") + 12;
    let msg = parse_error(&xml[..cut]);
    assert_mentions(&msg, &["malformed XML", "not closed", "line 103"]);
}

#[test]
fn truncated_between_elements() {
    let xml = example_xml();
    let cut = xml
        .find("</ModelVariables>")
        .expect("end of ModelVariables");
    let msg = parse_error(&xml[..cut]);
    assert_mentions(&msg, &["truncated", "<ModelVariables>"]);
}

#[test]
fn every_prefix_fails_cleanly() {
    let xml = example_xml();
    let ends = xml.trim_end().len();
    for cut in (0..ends).step_by(13) {
        if xml.is_char_boundary(cut) {
            assert!(
                ModelDescription::from_xml(&xml[..cut]).is_err(),
                "prefix of {cut} bytes accepted"
            );
        }
    }
}

#[test]
fn wrong_root_element() {
    let msg = parse_error(
        r#"<?xml version="1.0"?><fmiModelDescriptionX fmiVersion="2.0" modelName="m" guid="g"/>"#,
    );
    assert_mentions(
        &msg,
        &[
            "root element is <fmiModelDescriptionX>",
            "expected <fmiModelDescription>",
        ],
    );
    let msg = parse_error("<html><body/></html>");
    assert_mentions(&msg, &["<html>"]);
}

#[test]
fn other_fmi_versions_are_rejected() {
    let msg = parse_error(&example_xml().replace(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#));
    assert_mentions(&msg, &["fmiVersion=\"1.0\"", "FMI 2.0 and 3.0"]);
    // a 2.0 body labelled 3.0 is read as 3.0, whose type definitions are not <SimpleType>
    let msg = parse_error(&example_xml().replace(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#));
    assert_mentions(
        &msg,
        &["unknown variant `SimpleType`", "Float64Type", "line 36"],
    );
}

#[test]
fn missing_required_root_attribute() {
    let xml = example_xml().replace(r#" guid="{3a0d8c2e-5b1f-4c7a-9e6d-2f4b8a1c0e93}""#, "");
    let msg = parse_error(&xml);
    assert_mentions(
        &msg,
        &["missing required attribute `guid`", "<fmiModelDescription>"],
    );
}

#[test]
fn missing_value_reference_names_the_variable() {
    let xml = example_xml().replace(r#"name="l_mt" valueReference="3""#, r#"name="l_mt""#);
    let msg = parse_error(&xml);
    assert_mentions(
        &msg,
        &["ScalarVariable \"l_mt\"", "valueReference", "line "],
    );
}

#[test]
fn missing_required_element() {
    let xml = example_xml();
    let head = xml.split("<ModelVariables>").next().expect("head");
    let msg = parse_error(&format!("{head}</fmiModelDescription>"));
    assert_mentions(&msg, &["missing required element <ModelVariables>"]);
}

#[test]
fn missing_enumeration_item_value() {
    let msg = parse_error(&example_xml().replace(r#" value="2""#, ""));
    assert_mentions(
        &msg,
        &[
            "missing required attribute `value`",
            "<Item name=\"concentric\"",
        ],
    );
}

#[test]
fn variable_without_or_with_two_type_elements() {
    let xml = example_xml();
    let msg = parse_error(&xml.replace(r#"<Real start="3.141592653589793"/>"#, ""));
    assert_mentions(&msg, &["ScalarVariable \"pi\" has no type element"]);
    let msg =
        parse_error(&xml.replace(r#"<Real start="3.141592653589793"/>"#, "<Real/><Integer/>"));
    assert_mentions(&msg, &["ScalarVariable \"pi\" has 2 type elements"]);
}

#[test]
fn bad_attribute_values_point_at_the_element() {
    let xml = example_xml();
    let msg = parse_error(&xml.replace(r#"valueReference="3""#, r#"valueReference="three""#));
    assert_mentions(&msg, &["\"three\"", "u32", "line ", "name=\"l_mt\""]);
    let msg = parse_error(&xml.replace(r#"start="0.30000000000000004""#, r#"start="abc""#));
    assert_mentions(&msg, &["\"abc\"", "f64", "line 74", "start=\"abc\""]);
    let msg = parse_error(&xml.replace(
        r#"causality="calculatedParameter""#,
        r#"causality="structuralParameter""#,
    ));
    assert_mentions(&msg, &["structuralParameter", "name=\"slack_ratio\""]);
    let msg = parse_error(&xml.replace(r#"start="true""#, r#"start="yes""#));
    assert_mentions(&msg, &["\"yes\"", "boolean", "declaredType=\"Flag\""]);
    let msg = parse_error(&xml.replace(r#"dependencies="2 4 6""#, r#"dependencies="2 x 6""#));
    assert_mentions(&msg, &["\"x\"", "<Unknown index=\"5\""]);
}

#[test]
fn not_well_formed() {
    let xml = example_xml();
    let msg = parse_error(&xml.replace("</ModelVariables>", "</ModelVariablez>"));
    assert_mentions(&msg, &["malformed XML", "</ModelVariablez>", "line 100"]);
    assert_mentions(&parse_error(""), &["no <fmiModelDescription>"]);
    assert_mentions(&parse_error("hello"), &["malformed XML", "text outside"]);
    assert_mentions(
        &parse_error(&format!("{xml}<fmiModelDescription/>")),
        &["second root"],
    );
    assert_mentions(
        &parse_error("<fmiModelDescription fmiVersion=\"2.0\" a=\"1></fmiModelDescription>"),
        &["malformed XML"],
    );
}

#[test]
fn from_path_errors_name_the_file() {
    let missing = std::path::Path::new("/nonexistent/dir/modelDescription.xml");
    let e = ModelDescription::from_path(missing).expect_err("missing file");
    assert_eq!(e.kind(), ErrorKind::Io);
    assert_mentions(&e.to_string(), &["/nonexistent/dir/modelDescription.xml"]);

    let dir = tempfile::tempdir().expect("tempdir");
    let bad = dir.path().join("broken.xml");
    std::fs::write(
        &bad,
        "<fmiModelDescription fmiVersion=\"2.0\">\n  <ModelVariables>\n",
    )
    .expect("write");
    let e = ModelDescription::from_path(&bad).expect_err("truncated file");
    assert_eq!(e.kind(), ErrorKind::Parse);
    assert_mentions(&e.to_string(), &[&bad.display().to_string(), "truncated"]);

    let binary = dir.path().join("binary.xml");
    std::fs::write(&binary, [0x3c, 0xff, 0xfe, 0x00]).expect("write");
    let e = ModelDescription::from_path(&binary).expect_err("not UTF-8");
    assert_mentions(&e.to_string(), &["binary.xml", "UTF-8"]);
}

/// `from_bytes` reads what `from_path` reads (UTF-8 and declared ISO-8859-1 alike), and
/// its errors are `from_path`'s without the file name.
#[test]
fn from_bytes_reads_the_bytes_from_path_reads() {
    for fixture in ["Feedthrough-latin1.xml", "BouncingBall.xml"] {
        let path = common::fixture(fixture);
        let bytes = std::fs::read(&path).expect("fixture");
        assert_eq!(
            ModelDescription::from_bytes(&bytes).expect(fixture),
            ModelDescription::from_path(&path).expect(fixture),
            "{fixture}"
        );
    }
    let e = ModelDescription::from_bytes(&[0x3c, 0xff, 0xfe, 0x00]).expect_err("not UTF-8");
    assert_eq!(e.kind(), ErrorKind::Parse);
    assert_eq!(e.to_string(), "not valid UTF-8 (byte offset 1)");
    let e = ModelDescription::from_bytes(
        b"<fmiModelDescription fmiVersion=\"2.0\">\n  <ModelVariables>\n",
    )
    .expect_err("truncated");
    assert!(!e.to_string().starts_with('/'), "names no file: {e}");
    assert_mentions(&e.to_string(), &["truncated"]);
}
