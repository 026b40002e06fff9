//! Lookups by name go through the index built when a description is read: every one of
//! 100,000 variables is found where it is, and a description changed after reading still
//! answers as a scan would.

use model_description::*;
use std::time::Instant;

const N: usize = 100_000;

fn name(i: usize) -> String {
    format!("v{i}")
}

/// A description of `N` Real locals named `v0`, `v1`, … with value reference i, read back
/// from its XML (so indexed as any file is).
fn read_large() -> ModelDescription {
    let md = ModelDescription {
        model_name: "Large".into(),
        guid: "{0}".into(),
        model_variables: ModelVariables {
            variables: (0..N)
                .map(|i| ScalarVariable {
                    name: name(i),
                    value_reference: u32::try_from(i).unwrap(),
                    ..Default::default()
                })
                .collect(),
        },
        ..Default::default()
    };
    ModelDescription::from_xml(&md.to_xml().unwrap()).unwrap()
}

#[test]
fn every_name_of_100000_variables_is_found_where_it_is() {
    let md = read_large();
    let names: Vec<String> = (0..N).map(name).collect();
    let started = Instant::now();
    for (i, name) in names.iter().enumerate() {
        assert_eq!(
            md.index_of(name),
            Some(u32::try_from(i + 1).unwrap()),
            "{name}"
        );
        let v = md.variable(name).unwrap_or_else(|| panic!("{name}"));
        assert_eq!(v.value_reference, u32::try_from(i).unwrap(), "{name}");
    }
    let indexed = started.elapsed();
    // the same through a scan (a description built in code has no index), for 1 in 100
    let scanned = ModelDescription {
        fmi3: None,
        variable_index: VariableIndex::default(),
        ..md.clone()
    };
    let started = Instant::now();
    for name in names.iter().step_by(100) {
        assert!(scanned.variable(name).is_some(), "{name}");
    }
    let scan = started.elapsed();
    println!(
        "{N} variables: index_of + variable of every name {:.1} ms indexed; \
         variable of every 100th name {:.1} ms scanned",
        indexed.as_secs_f64() * 1e3,
        scan.as_secs_f64() * 1e3
    );
    assert!(md.variable("v100000").is_none());
    assert_eq!(md.index_of("nope"), None);
}

#[test]
fn a_description_changed_after_reading_is_looked_up_as_it_is_now() {
    let mut md = read_large();
    md.model_variables.variables[5].name = "renamed".into();
    md.model_variables.variables.remove(0);
    // "v5" is indexed at 5: no longer there, nor anywhere
    assert!(md.variable("v5").is_none());
    assert_eq!(md.index_of("renamed"), Some(5));
    // every other variable moved up by one
    assert_eq!(md.index_of("v7"), Some(7));
    assert_eq!(md.variable("v7").map(|v| v.value_reference), Some(7));
}
