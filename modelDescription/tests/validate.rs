//! `validate()`: one test per rule, each starting from the valid example and breaking one thing.

mod common;

use common::{real_mut, unknown, var_mut};
use model_description::*;

/// Asserts that `md` is rejected with a problem mentioning every one of `parts`.
fn assert_rejected(md: &ModelDescription, parts: &[&str]) {
    let problems = md.validate().expect_err("must be invalid");
    assert!(
        problems
            .iter()
            .any(|p| parts.iter().all(|part| p.contains(part))),
        "no problem mentions all of {parts:?}; problems: {problems:#?}"
    );
}

/// The example with `change` applied.
fn example_with(change: impl FnOnce(&mut ModelDescription)) -> ModelDescription {
    let mut md = common::example();
    change(&mut md);
    md
}

#[test]
fn the_unchanged_example_is_valid() {
    assert_eq!(common::example().validate(), Ok(()));
}

#[test]
fn fmi_version_must_be_2_0() {
    let md = example_with(|md| md.fmi_version = "2.0.4".into());
    assert_rejected(&md, &["fmiVersion", "2.0.4"]);
}

#[test]
fn variable_naming_convention_must_be_flat_or_structured() {
    let md = example_with(|md| md.variable_naming_convention = Some("tree".into()));
    assert_rejected(&md, &["variableNamingConvention", "tree"]);
}

#[test]
fn an_interface_must_be_present_with_a_model_identifier() {
    let md = example_with(|md| {
        md.model_exchange = None;
        md.co_simulation = None;
    });
    assert_rejected(&md, &["neither <ModelExchange> nor <CoSimulation>"]);
    let md = example_with(|md| {
        md.co_simulation
            .as_mut()
            .expect("cs")
            .model_identifier
            .clear()
    });
    assert_rejected(&md, &["<CoSimulation>", "modelIdentifier"]);
}

#[test]
fn floats_must_be_finite() {
    let md = example_with(|md| real_mut(md, "l_mt").nominal = Some(f64::INFINITY));
    assert_rejected(&md, &["variable \"l_mt\"", "nominal", "inf"]);
    let md = example_with(|md| {
        md.unit_definitions.as_mut().expect("units").units[0].display_units[0].factor =
            Some(f64::NAN)
    });
    assert_rejected(&md, &["unit \"N\"", "display unit \"kN\"", "factor"]);
}

#[test]
fn variable_names_must_be_unique() {
    let md = example_with(|md| var_mut(md, "pi").name = "l_mt".into());
    assert_rejected(&md, &["variable \"l_mt\"", "index 12", "index 4", "unique"]);
}

#[test]
fn unit_and_type_names_must_be_unique() {
    let md = example_with(|md| {
        let units = &mut md.unit_definitions.as_mut().expect("units").units;
        let copy = units[0].clone();
        units.push(copy);
    });
    assert_rejected(&md, &["unit \"N\"", "more than once"]);
    let md = example_with(|md| {
        let types = &mut md.type_definitions.as_mut().expect("types").simple_types;
        types[1].name = "Force".into();
    });
    assert_rejected(&md, &["type \"Force\"", "more than once"]);
}

#[test]
fn causality_variability_combination_must_be_allowed() {
    let md = example_with(|md| var_mut(md, "k_tendon").variability = Some(Variability::Continuous));
    assert_rejected(
        &md,
        &[
            "variable \"k_tendon\"",
            "causality=\"parameter\"",
            "variability=\"continuous\"",
            "not allowed",
        ],
    );
    let md = example_with(|md| var_mut(md, "excitation").variability = Some(Variability::Fixed));
    assert_rejected(
        &md,
        &[
            "variable \"excitation\"",
            "causality=\"input\"",
            "variability=\"fixed\"",
        ],
    );
    let md = example_with(|md| var_mut(md, "time").variability = Some(Variability::Discrete));
    assert_rejected(&md, &["variable \"time\"", "causality=\"independent\""]);
}

#[test]
fn only_real_variables_may_be_continuous() {
    // Variability absent means continuous, which an Integer may not be.
    let md = example_with(|md| var_mut(md, "n_events").variability = None);
    assert_rejected(&md, &["variable \"n_events\"", "continuous", "Integer"]);
}

#[test]
fn initial_must_be_allowed_for_the_combination() {
    let md = example_with(|md| var_mut(md, "excitation").initial = Some(Initial::Exact));
    assert_rejected(
        &md,
        &[
            "variable \"excitation\"",
            "initial=\"exact\"",
            "initial must be absent",
        ],
    );
    let md = example_with(|md| {
        let v = var_mut(md, "k_tendon");
        v.initial = Some(Initial::Calculated);
    });
    assert_rejected(
        &md,
        &[
            "variable \"k_tendon\"",
            "initial=\"calculated\"",
            "allowed: exact",
        ],
    );
    let md = example_with(|md| var_mut(md, "slack_ratio").initial = Some(Initial::Exact));
    assert_rejected(
        &md,
        &["variable \"slack_ratio\"", "allowed: approx, calculated"],
    );
}

#[test]
fn start_is_required_for_parameters_inputs_and_exact_or_approx() {
    let md = example_with(|md| real_mut(md, "k_tendon").start = None);
    assert_rejected(
        &md,
        &[
            "variable \"k_tendon\" has no start value",
            "causality=\"parameter\"",
        ],
    );
    let md = example_with(|md| real_mut(md, "excitation").start = None);
    assert_rejected(
        &md,
        &[
            "variable \"excitation\" has no start value",
            "causality=\"input\"",
        ],
    );
    let md = example_with(|md| real_mut(md, "l_mt").start = None);
    assert_rejected(
        &md,
        &["variable \"l_mt\" has no start value", "initial=\"exact\""],
    );
    // A constant's default initial is exact.
    let md = example_with(|md| real_mut(md, "pi").start = None);
    assert_rejected(
        &md,
        &["variable \"pi\" has no start value", "initial=\"exact\""],
    );
}

#[test]
fn start_is_forbidden_for_calculated_and_independent() {
    let md = example_with(|md| real_mut(md, "F_tendon").start = Some(1.0));
    assert_rejected(
        &md,
        &[
            "variable \"F_tendon\" has a start value",
            "initial=\"calculated\"",
        ],
    );
    // der(l_mt) has no initial attribute: its default is calculated.
    let md = example_with(|md| real_mut(md, "der(l_mt)").start = Some(0.0));
    assert_rejected(
        &md,
        &["variable \"der(l_mt)\" has a start value", "calculated"],
    );
    let md = example_with(|md| real_mut(md, "time").start = Some(0.0));
    assert_rejected(&md, &["variable \"time\" has a start value", "independent"]);
}

#[test]
fn declared_type_must_exist_and_match_the_kind() {
    let md = example_with(|md| real_mut(md, "F_tendon").declared_type = Some("Torque".into()));
    assert_rejected(
        &md,
        &[
            "variable \"F_tendon\"",
            "declaredType=\"Torque\"",
            "not defined",
        ],
    );
    let md = example_with(|md| real_mut(md, "F_tendon").declared_type = Some("Count".into()));
    assert_rejected(
        &md,
        &[
            "variable \"F_tendon\" is Real",
            "declaredType=\"Count\" is Integer",
        ],
    );
    let md = example_with(|md| {
        let VariableKind::Enumeration(e) = &mut var_mut(md, "mode").kind else {
            panic!()
        };
        e.declared_type = "Modes".into();
    });
    assert_rejected(&md, &["variable \"mode\"", "declaredType=\"Modes\""]);
}

#[test]
fn unit_must_exist() {
    let md = example_with(|md| real_mut(md, "l_mt").unit = Some("ft".into()));
    assert_rejected(&md, &["variable \"l_mt\"", "unit=\"ft\"", "not defined"]);
    let md = example_with(|md| {
        let types = &mut md.type_definitions.as_mut().expect("types").simple_types;
        let SimpleTypeKind::Real(r) = &mut types[0].kind else {
            panic!()
        };
        r.unit = Some("lbf".into());
        r.display_unit = None;
    });
    assert_rejected(&md, &["type \"Force\"", "unit=\"lbf\""]);
}

#[test]
fn display_unit_must_exist_within_the_unit() {
    let md = example_with(|md| real_mut(md, "l_mt").display_unit = Some("kN".into()));
    assert_rejected(
        &md,
        &["variable \"l_mt\"", "displayUnit=\"kN\"", "unit \"m\""],
    );
    // F_tendon has no unit of its own: the declared type's unit "N" is used.
    let md = example_with(|md| real_mut(md, "F_tendon").display_unit = Some("mm".into()));
    assert_rejected(
        &md,
        &["variable \"F_tendon\"", "displayUnit=\"mm\"", "unit \"N\""],
    );
    let md = example_with(|md| real_mut(md, "pi").display_unit = Some("deg".into()));
    assert_rejected(&md, &["variable \"pi\"", "displayUnit=\"deg\"", "no unit"]);
}

#[test]
fn bounds_must_hold() {
    let md = example_with(|md| real_mut(md, "l_mt").start = Some(1.5));
    assert_rejected(&md, &["variable \"l_mt\"", "start=1.5", "outside"]);
    let md = example_with(|md| real_mut(md, "l_mt").min = Some(2.0));
    assert_rejected(&md, &["variable \"l_mt\"", "min=2", "max=1"]);
    let md = example_with(|md| {
        let VariableKind::Enumeration(e) = &mut var_mut(md, "mode").kind else {
            panic!()
        };
        e.start = Some(4);
    });
    assert_rejected(&md, &["variable \"mode\"", "start=4", "[1, 3]"]);
}

#[test]
fn derivative_must_refer_to_a_real_variable() {
    let md = example_with(|md| real_mut(md, "der(l_mt)").derivative = Some(99));
    assert_rejected(
        &md,
        &["variable \"der(l_mt)\"", "derivative=\"99\"", "1..=12"],
    );
    let md = example_with(|md| real_mut(md, "der(l_mt)").derivative = Some(common::MODE));
    assert_rejected(
        &md,
        &["variable \"der(l_mt)\"", "variable \"mode\"", "not Real"],
    );
}

#[test]
fn outputs_must_list_exactly_the_output_variables() {
    let md = example_with(|md| {
        md.model_structure.outputs.remove(1);
    });
    assert_rejected(
        &md,
        &[
            "variable \"n_events\" (index 8)",
            "causality=\"output\"",
            "not listed in ModelStructure/Outputs",
        ],
    );
    let md = example_with(|md| md.model_structure.outputs.push(Unknown::new(common::L_MT)));
    assert_rejected(
        &md,
        &[
            "ModelStructure/Outputs lists variable \"l_mt\" (index 4)",
            "does not have causality=\"output\"",
        ],
    );
    let md = example_with(|md| var_mut(md, "pi").causality = Some(Causality::Output));
    assert_rejected(
        &md,
        &[
            "variable \"pi\" (index 12)",
            "not listed in ModelStructure/Outputs",
        ],
    );
}

#[test]
fn model_structure_indices_must_be_in_range_and_unique() {
    let md = example_with(|md| md.model_structure.outputs.push(Unknown::new(0)));
    assert_rejected(&md, &["ModelStructure/Outputs", "index=\"0\"", "1..=12"]);
    let md = example_with(|md| {
        md.model_structure
            .outputs
            .push(Unknown::new(common::F_TENDON))
    });
    assert_rejected(
        &md,
        &[
            "ModelStructure/Outputs",
            "variable \"F_tendon\"",
            "more than once",
        ],
    );
    let md = example_with(|md| md.model_structure.derivatives[0].dependencies = Some(vec![2, 40]));
    assert_rejected(&md, &["ModelStructure/Derivatives", "dependency 40"]);
}

#[test]
fn dependencies_kind_must_match_dependencies() {
    let md = example_with(|md| {
        md.model_structure.outputs[0] = unknown(common::F_TENDON, &[2, 4], &["dependent"])
    });
    assert_rejected(
        &md,
        &[
            "ModelStructure/Outputs",
            "index=\"3\"",
            "2 dependencies but 1 dependenciesKind",
        ],
    );
    let md = example_with(|md| {
        md.model_structure.outputs[0] = unknown(common::F_TENDON, &[2], &["linear"])
    });
    assert_rejected(&md, &["ModelStructure/Outputs", "\"linear\""]);
    let md = example_with(|md| md.model_structure.outputs[0].dependencies = None);
    assert_rejected(
        &md,
        &[
            "ModelStructure/Outputs",
            "dependenciesKind is given without dependencies",
        ],
    );
}

#[test]
fn derivatives_must_be_reals_with_a_derivative_attribute() {
    let md = example_with(|md| {
        md.model_structure
            .derivatives
            .push(Unknown::new(common::L_MT))
    });
    assert_rejected(
        &md,
        &[
            "ModelStructure/Derivatives lists variable \"l_mt\"",
            "`derivative`",
        ],
    );
}

#[test]
fn initial_unknowns_must_be_exactly_the_prescribed_set() {
    let md = example_with(|md| {
        md.model_structure
            .initial_unknowns
            .retain(|u| u.index != common::SLACK_RATIO)
    });
    assert_rejected(
        &md,
        &[
            "variable \"slack_ratio\"",
            "must be listed in ModelStructure/InitialUnknowns",
        ],
    );
    let md = example_with(|md| {
        md.model_structure
            .initial_unknowns
            .push(Unknown::new(common::K_TENDON))
    });
    assert_rejected(
        &md,
        &[
            "ModelStructure/InitialUnknowns lists variable \"k_tendon\"",
            "not an initial unknown",
        ],
    );
    // A state with initial="approx" becomes an initial unknown.
    let md = example_with(|md| var_mut(md, "l_mt").initial = Some(Initial::Approx));
    assert_rejected(
        &md,
        &[
            "variable \"l_mt\"",
            "must be listed in ModelStructure/InitialUnknowns",
        ],
    );
}

#[test]
fn all_problems_are_reported_at_once() {
    let md = example_with(|md| {
        md.fmi_version = "1.0".into();
        real_mut(md, "k_tendon").start = None;
        var_mut(md, "pi").name = "l_mt".into();
    });
    let problems = md.validate().expect_err("invalid");
    assert!(problems.len() >= 3, "{problems:#?}");
}

#[test]
fn aliases_may_have_only_one_start_value() {
    // k_tendon (a parameter) on the value reference of excitation (an input): both have a start.
    let md = example_with(|md| var_mut(md, "k_tendon").value_reference = 1);
    assert_rejected(
        &md,
        &[
            "value reference 1 (Real)",
            "\"excitation\", \"k_tendon\"",
            "at most one of them may have a start value",
        ],
    );
    // Integer and Enumeration share value references.
    let md = example_with(|md| {
        let v = var_mut(md, "n_events");
        v.value_reference = 0;
        if let VariableKind::Integer(a) = &mut v.kind {
            a.start = Some(3);
        }
    });
    assert_rejected(
        &md,
        &["value reference 0 (Integer)", "\"mode\", \"n_events\""],
    );
    // An alias without a start value, a constant alias, and one value reference used by
    // several base types (time, mode, enabled and label share 0) are fine.
    let md = example_with(|md| {
        var_mut(md, "F_tendon").value_reference = 1;
        var_mut(md, "pi").value_reference = 5;
    });
    assert_eq!(md.validate(), Ok(()));
}

#[test]
fn variable_names_must_be_printable() {
    let md = example_with(|md| var_mut(md, "l_mt").name = "l_\u{7}mt".into());
    assert_rejected(
        &md,
        &[
            "variable \"l_\\u{7}mt\" (index 4)",
            "control character U+0007",
            "names must be printable",
        ],
    );
    let md = example_with(|md| var_mut(md, "label").name = "label\n".into());
    assert_rejected(&md, &["variable \"label\\n\"", "U+000A"]);
}
