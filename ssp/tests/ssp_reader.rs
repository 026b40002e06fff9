//! The SSD reader on a system of many connections: every connection's ends are looked up
//! by name (a linear search per end made 20,000 connections quadratic). Built here: two
//! components, `a` with N outputs and `b` with N inputs, and N connections a.y<i> → b.u<i>.
//! Also the XML reader's line numbers for 40,000 sibling elements: right, and linear in time.
//! No timed assertion: the time is printed.

use ssp_system::{ConnectorKind, Ssp};
use std::fmt::Write;
use std::time::Instant;

const N: usize = 20_000;

/// The SSD of the system, with `last` as the end connector of the last connection.
fn many_connections(last: &str) -> String {
    let mut ssd = String::from(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    version="1.0" name="Many">
  <ssd:System name="Many">
    <ssd:Elements>
"#,
    );
    for (name, prefix, kind) in [("a", "y", "output"), ("b", "u", "input")] {
        writeln!(
            ssd,
            r#"      <ssd:Component name="{name}" source="{name}.fmu">"#
        )
        .unwrap();
        ssd += "        <ssd:Connectors>\n";
        for i in 0..N {
            writeln!(
                ssd,
                r#"          <ssd:Connector name="{prefix}{i}" kind="{kind}"/>"#
            )
            .unwrap();
        }
        ssd += "        </ssd:Connectors>\n      </ssd:Component>\n";
    }
    ssd += "    </ssd:Elements>\n    <ssd:Connections>\n";
    for i in 0..N {
        let end = if i + 1 == N {
            last.to_owned()
        } else {
            format!("u{i}")
        };
        writeln!(
            ssd,
            r#"      <ssd:Connection startElement="a" startConnector="y{i}" endElement="b" endConnector="{end}"/>"#
        )
        .unwrap();
    }
    ssd += "    </ssd:Connections>\n  </ssd:System>\n</ssd:SystemStructureDescription>\n";
    ssd
}

/// `Ssp::open` on a folder holding `ssd`, timed (printed).
fn open(ssd: &str) -> Result<Ssp, String> {
    let folder = tempfile::tempdir().expect("tempdir");
    std::fs::write(folder.path().join("SystemStructure.ssd"), ssd).expect("write the SSD");
    let started = Instant::now();
    let opened = Ssp::open(folder.path()).map_err(|e| e.to_string());
    println!(
        "{N} connections ({} bytes): read in {:.3} s",
        ssd.len(),
        started.elapsed().as_secs_f64()
    );
    opened
}

#[test]
fn twenty_thousand_connections_are_read_each_to_its_connectors() {
    let ssp = open(&many_connections(&format!("u{}", N - 1))).expect("the SSD");
    let system = &ssp.structure.system;
    assert_eq!(system.components.len(), 2);
    for (component, kind) in system
        .components
        .iter()
        .zip([ConnectorKind::Output, ConnectorKind::Input])
    {
        assert_eq!(component.connectors.len(), N, "{}", component.name);
        assert!(component.connectors.iter().all(|c| c.kind == kind));
    }
    assert_eq!(system.connections.len(), N);
    // Lines: 5 of header, then per component 1 + 1 + N + 2, then 2 before the first
    // connection.
    let first_line = 5 + 2 * (N + 4) + 2 + 1;
    for (i, c) in system.connections.iter().enumerate() {
        assert_eq!(
            (c.start.to_string(), c.end.to_string(), c.line),
            (format!("a.y{i}"), format!("b.u{i}"), first_line + i),
        );
    }
}

#[test]
fn a_wrong_connector_among_twenty_thousand_is_named() {
    let error = open(&many_connections("u20000")).expect_err("b declares no u20000");
    let line = 5 + 2 * (N + 4) + 2 + N;
    assert!(
        error.contains(&format!(
            "SystemStructure.ssd:{line}: <ssd:Connection> endConnector=\"u20000\": component 'b' \
             declares no such connector; did you mean "
        )) && error.contains("u2000"),
        "{error}"
    );
    // A second connection to one input is refused as before.
    let twice = open(&many_connections("u0")).expect_err("two connections end at b.u0");
    assert!(
        twice.ends_with(&format!(
            "SystemStructure.ssd:{line}: <ssd:Connection> to b.u0: a second connection ends at \
             that connector (an input takes one value)"
        )),
        "{twice}"
    );
}

/// An SSD-like document of `n` sibling elements, one a line after two header lines.
fn siblings(n: usize) -> String {
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<ssd:SystemStructureDescription xmlns:ssd=\"urn:ssd\">\n",
    );
    for i in 0..n {
        text += &format!("  <ssd:Connector name=\"c{i}\" kind=\"input\"/>\n");
    }
    text
}

#[test]
fn line_numbers_of_forty_thousand_siblings_are_right() {
    let n = 40_000;
    let mut text = siblings(n);
    text += "</ssd:SystemStructureDescription>\n";
    println!("{} bytes", text.len());
    let started = Instant::now();
    let root = ssp_system::xml::parse(&text, "big.ssd").expect("well-formed");
    println!(
        "parsed {n} siblings in {:.3} s",
        started.elapsed().as_secs_f64()
    );
    assert_eq!(root.line, 2);
    assert_eq!(root.children.len(), n);
    for i in [0, 1, 19_999, n - 1] {
        let child = &root.children[i];
        assert_eq!(child.attribute("name"), Some(format!("c{i}").as_str()));
        assert_eq!(child.line, i + 3, "element {i}");
    }
    // An error after them names its line: the undeclared prefix on line n + 3.
    let mut bad = siblings(n);
    bad += "  <x:Connector/>\n</ssd:SystemStructureDescription>\n";
    let error = ssp_system::xml::parse(&bad, "big.ssd").expect_err("undeclared prefix");
    assert_eq!(error.line, Some(n + 3), "{error}");
    assert!(error
        .to_string()
        .starts_with(&format!("big.ssd:{}: the namespace prefix 'x'", n + 3)));
}
