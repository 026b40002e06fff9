//! `ModelStructure` against the model itself: through a Model Exchange instance of
//! the real library, every input and the state is moved in turn, in every drive,
//! at an operating point where the tendon is taut and the foot loaded, and the
//! outputs that change are recorded. What `modelDescription.xml` declares must be
//! exactly the union over the drives of what was seen: no missing dependency (a
//! master would skip an update) and none that never acts.

mod common;
use achilles::model::drive::{Source, Uses};
use common::*;
use harness::importer::{Fmu, Instance};
use model_description::{Causality, ModelDescription};
use std::collections::{BTreeMap, BTreeSet};

/// An operating point: the tendon taut in every drive, the foot in push-off.
const POINT: [(&str, f64); 18] = [
    ("tendon.forceIn", 900.0),
    ("mtu.lengthChange", 0.006),
    // x1 = 0.05 m · 0.12 rad = 6 mm in the joint drive (gait2354: 8.6 mm)
    ("ankle.angle", 0.12),
    ("knee.angle", 0.1),
    ("muscle.activeForce", 120.0),
    // below the activation: deactivating (τ_deact), away from the switch at u = a
    ("muscle.excitation", 0.3),
    ("grf.x", 150.0),
    ("grf.y", 800.0),
    ("cop.x", 0.12),
    ("cop.y", -0.07),
    ("grf.torque", 2.0),
    ("ankle.x", 0.01),
    ("ankle.y", 0.08),
    ("foot.angle", -0.3),
    ("foot.omega", 2.0),
    ("foot.alpha", 15.0),
    ("foot.com.ax", 1.5),
    ("foot.com.ay", -2.0),
];
/// The states and their values at the point.
const STATES: [(&str, f64); 2] = [("muscle.elongation", 0.002), ("muscle.activation", 0.6)];

/// Sets the parameters of one drive, in initialization mode.
type Setup<'a> = Box<dyn Fn(&mut Instance) + 'a>;

/// The unknowns (outputs and the derivative) and their values at the point,
/// with one known moved by `delta` (a known of `POINT`, or the state).
fn evaluate(
    fmu: &Fmu,
    setup: &dyn Fn(&mut Instance),
    moved: Option<(&str, f64)>,
    unknowns: &[&str],
) -> Vec<f64> {
    let mut i = fmu.instantiate_model_exchange("structure", false).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    setup(&mut i);
    i.exit_initialization_mode().unwrap();
    i.new_discrete_states().unwrap();
    i.enter_continuous_time_mode().unwrap();
    let value = |name: &str, base: f64| match moved {
        Some((m, delta)) if m == name => base + delta,
        _ => base,
    };
    // only the inputs the configuration reads: the FMU refuses the others (achilles/tests/drive.rs)
    let uses = uses(fmu, &mut i);
    for (name, base) in POINT {
        if uses.unused(name).is_none() {
            set(fmu, &mut i, name, value(name, base));
        }
    }
    let x: Vec<f64> = STATES.iter().map(|(n, v)| value(n, *v)).collect();
    i.set_continuous_states(&x).unwrap();
    let mut out: Vec<f64> = unknowns.iter().map(|u| get(fmu, &mut i, u)).collect();
    let mut dx = [0.0; 2];
    i.get_derivatives(&mut dx).unwrap();
    out.extend(dx);
    out
}

/// What the instance's configuration reads, after initialization.
fn uses(fmu: &Fmu, i: &mut Instance) -> Uses {
    let mut int = |name: &str| {
        let mut v = [0];
        i.get_integer(&[vr(fmu, name)], &mut v).unwrap();
        v[0]
    };
    Uses {
        drive: Source::ALL[int("drive.used") as usize - 1],
        auto: int("drive") == 5,
        knee: int("mtu.geometry") == 2,
        excitation: int("muscle.activeForceSource") == 2,
    }
}

/// The declared dependencies, by name: each output's and the derivative's.
fn declared(md: &ModelDescription) -> BTreeMap<String, BTreeSet<String>> {
    let name = |index: u32| {
        md.model_variables.variables[index as usize - 1]
            .name
            .clone()
    };
    let mut map = BTreeMap::new();
    for (unknowns, tag) in [
        (&md.model_structure.outputs, ""),
        (&md.model_structure.derivatives, "der "),
    ] {
        for u in unknowns {
            let deps = u
                .dependencies
                .as_ref()
                .unwrap_or_else(|| panic!("{} declares no dependencies", name(u.index)));
            map.insert(
                format!("{tag}{}", name(u.index)),
                deps.iter().map(|d| name(*d)).collect(),
            );
        }
    }
    map
}

#[test]
fn declared_dependencies_are_exactly_those_the_model_shows() {
    let fmu = open();
    let md = fmu.description();
    let outputs: Vec<&str> = md
        .model_variables
        .variables
        .iter()
        .filter(|v| v.causality == Some(Causality::Output))
        .map(|v| v.name.as_str())
        .collect();
    let mut unknowns: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
    unknowns.push("der muscle.velocity".into());
    unknowns.push("der muscle.activationRate".into());
    let knowns: Vec<(&str, f64)> = POINT
        .iter()
        .map(|(n, v)| (*n, 1e-3 * v.abs().max(1.0)))
        .chain(STATES.iter().map(|(n, _)| (*n, 1e-5)))
        .collect();

    let mut seen: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let drives: [(&str, Setup); 11] = [
        ("force", Box::new(|i| set_int(&fmu, i, "drive", 1))),
        (
            "length α = 3",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 2);
                set_int(&fmu, i, "tendon.alpha", 3);
            }),
        ),
        (
            "inverse dynamics, fixed lever",
            Box::new(|i| set_int(&fmu, i, "drive", 3)),
        ),
        (
            "inverse dynamics, geometric lever",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 3);
                set_int(&fmu, i, "tendon.lever", 2);
            }),
        ),
        (
            "joint, momentArm, α = 1",
            Box::new(|i| set_int(&fmu, i, "drive", 4)),
        ),
        (
            "joint, momentArm, α = 3",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 4);
                set_int(&fmu, i, "tendon.alpha", 3);
            }),
        ),
        (
            "joint, gait2354",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 4);
                set_int(&fmu, i, "mtu.geometry", 2);
            }),
        ),
        // F_CE = F_max·a: the activation state moves the muscle instead of muscle.activeForce
        (
            "force, excitation",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 1);
                set_int(&fmu, i, "muscle.activeForceSource", 2);
            }),
        ),
        (
            "length α = 3, excitation",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 2);
                set_int(&fmu, i, "tendon.alpha", 3);
                set_int(&fmu, i, "muscle.activeForceSource", 2);
            }),
        ),
        (
            "inverse dynamics, excitation",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 3);
                set_int(&fmu, i, "muscle.activeForceSource", 2);
            }),
        ),
        // OpenSim's scaled activation form: da/dt still of u and a alone
        (
            "length, excitation, openSim activation",
            Box::new(|i| {
                set_int(&fmu, i, "drive", 2);
                set_int(&fmu, i, "muscle.activeForceSource", 2);
                set_int(&fmu, i, "muscle.activationDynamics", 2);
            }),
        ),
    ];
    for (drive, setup) in &drives {
        let base = evaluate(&fmu, setup.as_ref(), None, &outputs);
        for (known, delta) in &knowns {
            let moved = evaluate(&fmu, setup.as_ref(), Some((known, *delta)), &outputs);
            for ((u, b), m) in unknowns.iter().zip(&base).zip(&moved) {
                // far above rounding (x1 − x2 of the force drive moves with x2 in its last bits)
                // (a state output is itself, and depends on no other known: the
                // Reference FMUs' convention, and the standard's)
                if (m - b).abs() > 1e-9 * b.abs().max(1e-9) && u != known {
                    seen.entry(u.clone()).or_default().insert(known.to_string());
                }
            }
        }
        assert!(base.iter().all(|v| v.is_finite()), "{drive}: {base:?}");
    }
    let declared = declared(md);
    for u in &unknowns {
        let d = declared.get(u).cloned().unwrap_or_default();
        let s = seen.get(u).cloned().unwrap_or_default();
        assert_eq!(d, s, "{u}: declared (left) and seen (right) differ");
    }
}
