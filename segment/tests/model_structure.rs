//! `ModelStructure` against the model itself, as `achilles/tests/model_structure.rs` does
//! for Achilles: through a Model Exchange instance of the real library, the input
//! and each state are moved in turn at an operating point where every term of
//! J·θ'' = m·g·d·sin θ − k·θ − c·θ' + τ acts, and the outputs and derivatives that
//! change are recorded. What `modelDescription.xml` declares must be exactly
//! what was seen: no missing dependency (a master such as `harness cosim` would
//! order the FMUs wrongly or miss an algebraic loop) and none that never acts.

use harness::importer::Fmu;
use model_description::ModelDescription;
use std::collections::{BTreeMap, BTreeSet};
use test_support::by_name::{set, vr};
use test_support::fmus::FmuUnderTest;

/// Parameters with every term nonzero (a leaning body with a passive joint).
const PARAMETERS: [(&str, f64); 6] = [
    ("segment.mass", 70.0),
    ("segment.comDistance", 0.9),
    ("segment.inertia", 61.2),
    ("gravity", 9.81),
    ("joint.stiffness", 500.0),
    ("joint.damping", 20.0),
];
const TORQUE: f64 = 30.0;
/// The continuous states in the order of `<Derivatives>`: angle, then omega.
const STATES: [(&str, f64); 2] = [("ankle.angle", 0.05), ("ankle.omega", -0.2)];

/// The outputs, then the derivatives (`der NAME`), with one known (the input or a
/// state) moved by `delta`.
fn evaluate(fmu: &Fmu, outputs: &[&str], moved: Option<(&str, f64)>) -> Vec<f64> {
    let shift = |name: &str, base: f64| match moved {
        Some((m, delta)) if m == name => base + delta,
        _ => base,
    };
    let mut i = fmu
        .instantiate_model_exchange("structure", false)
        .expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    for (name, value) in PARAMETERS {
        set(fmu, &mut i, name, value);
    }
    i.exit_initialization_mode().expect("exit init");
    i.new_discrete_states().expect("event iteration");
    i.enter_continuous_time_mode().expect("continuous time");
    set(fmu, &mut i, "ankle.torque", shift("ankle.torque", TORQUE));
    let x: Vec<f64> = STATES.iter().map(|(n, v)| shift(n, *v)).collect();
    i.set_continuous_states(&x).expect("states");
    let mut values: Vec<f64> = outputs
        .iter()
        .map(|name| {
            let mut v = [0.0];
            i.get_real(&[vr(fmu, name)], &mut v)
                .unwrap_or_else(|e| panic!("get {name}: {e}"));
            v[0]
        })
        .collect();
    let mut dx = [0.0; STATES.len()];
    i.get_derivatives(&mut dx).expect("derivatives");
    values.extend(dx);
    values
}

/// The declared dependencies by name: each output's and each derivative's.
fn declared(md: &ModelDescription) -> BTreeMap<String, BTreeSet<String>> {
    let name = |index: u32| {
        md.model_variables.variables[index as usize - 1]
            .name
            .clone()
    };
    let mut map = BTreeMap::new();
    let derivatives = md.model_structure.derivatives.iter().zip(STATES);
    let unknowns = md
        .model_structure
        .outputs
        .iter()
        .map(|u| (name(u.index), u))
        .chain(derivatives.map(|(u, (state, _))| (format!("der {state}"), u)));
    for (unknown, u) in unknowns {
        let deps = u
            .dependencies
            .as_ref()
            .unwrap_or_else(|| panic!("{unknown} declares no dependencies"));
        map.insert(unknown, deps.iter().map(|d| name(*d)).collect());
    }
    map
}

#[test]
fn declared_dependencies_are_exactly_those_the_model_shows() {
    let dir =
        FmuUnderTest::ankle_segment(ankle_segment::GUID, ankle_segment::MODEL_DESCRIPTION_XML)
            .unzipped();
    let fmu = Fmu::open(dir.path()).expect("open the AnkleSegment FMU");
    let md = fmu.description();
    // the states are the first two outputs, in the order of <Derivatives>
    let states: Vec<String> = md
        .continuous_states()
        .unwrap_or_else(|e| panic!("{e}"))
        .iter()
        .map(|(state, _)| state.name.clone())
        .collect();
    assert_eq!(states, STATES.map(|(n, _)| n.to_string()));
    let outputs: Vec<&str> = md
        .model_structure
        .outputs
        .iter()
        .map(|u| {
            md.model_variables.variables[u.index as usize - 1]
                .name
                .as_str()
        })
        .collect();
    let unknowns: Vec<String> = outputs
        .iter()
        .map(|s| s.to_string())
        .chain(STATES.iter().map(|(n, _)| format!("der {n}")))
        .collect();

    let base = evaluate(&fmu, &outputs, None);
    assert!(base.iter().all(|v| v.is_finite()), "{base:?}");
    let mut seen: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for known in ["ankle.torque", "ankle.angle", "ankle.omega"] {
        let moved = evaluate(&fmu, &outputs, Some((known, 1e-3)));
        for ((u, b), m) in unknowns.iter().zip(&base).zip(&moved) {
            if (m - b).abs() > 1e-9 * b.abs().max(1e-9) {
                seen.entry(u.clone()).or_default().insert(known.to_string());
            }
        }
    }
    let declared = declared(md);
    let keys: BTreeSet<&String> = declared.keys().collect();
    assert_eq!(
        keys,
        unknowns.iter().collect(),
        "every output and derivative declares its dependencies"
    );
    for u in &unknowns {
        let d = declared.get(u).cloned().unwrap_or_default();
        let s = seen.get(u).cloned().unwrap_or_default();
        assert_eq!(d, s, "{u}: declared (left) and seen (right) differ");
    }
    // the physics, to be sure the probe moved what it meant to: alpha (an output and
    // der omega) depends on all three, the angle and omega only on themselves
    assert_eq!(
        seen["ankle.alpha"],
        BTreeSet::from(["ankle.torque", "ankle.angle", "ankle.omega"].map(String::from))
    );
    assert_eq!(
        seen["der ankle.angle"],
        BTreeSet::from(["ankle.omega".to_string()])
    );
}
