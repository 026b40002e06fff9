//! The rules of an FMI 3.0 description that a master relies on, checked on the 2.0 types it
//! is read into. 2.0's [`ModelDescription::validate`] does not fit it as a whole: 3.0's
//! aliases are variables of their own on one value reference, each with the start value,
//! its ModelStructure names an aliased output once, and its inputs may say initial="exact".

use model_description::{Causality, ModelDescription, VariableKind};
use std::collections::{HashMap, HashSet};

/// Every problem of `description` (read from a 3.0 file) that would make a run wrong:
/// names not unique or not printable, ModelStructure indices out of range, a derivative
/// that is not a Float variable, an output not listed in ModelStructure.
pub(crate) fn problems(description: &ModelDescription) -> Vec<String> {
    let vars = description.variables();
    let mut p = Vec::new();
    let mut names = HashMap::new();
    for (i, v) in vars.iter().enumerate() {
        if let Some(first) = names.insert(v.name.as_str(), i + 1) {
            p.push(format!(
                "variable \"{}\" (index {}) has the same name as variable index {first}; names must be unique",
                v.name,
                i + 1
            ));
        }
        if v.name.chars().any(char::is_control) {
            p.push(format!(
                "variable \"{}\": its name contains a control character; names must be printable",
                v.name.escape_debug()
            ));
        }
    }
    let in_range = |i: u32| (1..=vars.len()).contains(&(i as usize));
    let ms = &description.model_structure;
    let lists = [
        ("Output", &ms.outputs),
        ("ContinuousStateDerivative", &ms.derivatives),
        ("InitialUnknown", &ms.initial_unknowns),
    ];
    for (list, unknowns) in lists {
        for u in unknowns.iter().filter(|u| !in_range(u.index)) {
            p.push(format!(
                "ModelStructure/{list} refers to variable index {}, which does not exist",
                u.index
            ));
        }
    }
    for u in ms.derivatives.iter().filter(|u| in_range(u.index)) {
        let v = &vars[u.index as usize - 1];
        match &v.kind {
            VariableKind::Real(r) if r.derivative.is_some_and(in_range) => {}
            _ => p.push(format!(
                "ModelStructure/ContinuousStateDerivative lists \"{}\", which is not a Float variable with a `derivative` of an existing variable",
                v.name
            )),
        }
    }
    let listed: HashSet<u32> = ms
        .outputs
        .iter()
        .filter(|u| in_range(u.index))
        .map(|u| vars[u.index as usize - 1].value_reference)
        .collect();
    for v in vars
        .iter()
        .filter(|v| v.effective_causality() == Causality::Output)
    {
        if !listed.contains(&v.value_reference) {
            p.push(format!(
                "variable \"{}\" has causality=\"output\" but is not listed in ModelStructure/Output",
                v.name
            ));
        }
    }
    p
}
