//! Structural checks of FMI 2.0 that the XSD cannot express.
//!
//! Every problem is one message that names the variable (or element) concerned.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::types::{
    BaseType, Causality, Initial, ModelDescription, RealType, ScalarVariable, SimpleTypeKind, Unit,
    Unknown, Variability, VariableKind,
};

/// The values allowed in `dependenciesKind`.
const DEPENDENCY_KINDS: [&str; 5] = ["dependent", "constant", "fixed", "tunable", "discrete"];

/// All problems found in `md`; empty if it is valid.
pub(crate) fn problems(md: &ModelDescription) -> Vec<String> {
    let mut p = Vec::new();
    check_header(md, &mut p);
    p.extend(non_finite_floats(md));
    check_units_and_types(md, &mut p);
    check_variables(md, &mut p);
    check_aliases(md, &mut p);
    check_model_structure(md, &mut p);
    p
}

/// fmiVersion, naming convention and the presence of an interface.
fn check_header(md: &ModelDescription, p: &mut Vec<String>) {
    if md.fmi_version != "2.0" {
        p.push(format!(
            "fmiVersion is \"{}\" but must be \"2.0\"",
            md.fmi_version
        ));
    }
    if let Some(c) = &md.variable_naming_convention {
        if c != "flat" && c != "structured" {
            p.push(format!(
                "variableNamingConvention is \"{c}\" but must be \"flat\" or \"structured\""
            ));
        }
    }
    if md.model_exchange.is_none() && md.co_simulation.is_none() {
        p.push("neither <ModelExchange> nor <CoSimulation> is present".to_owned());
    }
    let identifiers = [
        md.model_exchange
            .as_ref()
            .map(|m| ("ModelExchange", &m.model_identifier)),
        md.co_simulation
            .as_ref()
            .map(|c| ("CoSimulation", &c.model_identifier)),
    ];
    for (element, id) in identifiers.into_iter().flatten() {
        if id.is_empty() {
            p.push(format!("<{element}> has an empty modelIdentifier"));
        }
    }
}

/// One message per NaN or infinite float; such values cannot be written as FMI XML.
pub(crate) fn non_finite_floats(md: &ModelDescription) -> Vec<String> {
    let mut p = Vec::new();
    let mut check = |owner: &str, attribute: &str, value: Option<f64>| {
        if let Some(x) = value.filter(|x| !x.is_finite()) {
            p.push(format!("{owner}: {attribute} is {x}, not a finite number"));
        }
    };
    if let Some(e) = &md.default_experiment {
        check("DefaultExperiment", "startTime", e.start_time);
        check("DefaultExperiment", "stopTime", e.stop_time);
        check("DefaultExperiment", "tolerance", e.tolerance);
        check("DefaultExperiment", "stepSize", e.step_size);
    }
    for unit in units(md) {
        let owner = format!("unit \"{}\"", unit.name);
        if let Some(b) = &unit.base_unit {
            check(&owner, "BaseUnit factor", b.factor);
            check(&owner, "BaseUnit offset", b.offset);
        }
        for d in &unit.display_units {
            let owner = format!("{owner}, display unit \"{}\"", d.name);
            check(&owner, "factor", d.factor);
            check(&owner, "offset", d.offset);
        }
    }
    for t in simple_types(md) {
        if let SimpleTypeKind::Real(r) = &t.kind {
            let owner = format!("type \"{}\"", t.name);
            check(&owner, "min", r.min);
            check(&owner, "max", r.max);
            check(&owner, "nominal", r.nominal);
        }
    }
    for v in variables(md) {
        if let VariableKind::Real(r) = &v.kind {
            let owner = format!("variable \"{}\"", v.name);
            check(&owner, "start", r.start);
            check(&owner, "min", r.min);
            check(&owner, "max", r.max);
            check(&owner, "nominal", r.nominal);
        }
    }
    p
}

/// Unique unit and type names, and the units referenced by Real types.
fn check_units_and_types(md: &ModelDescription, p: &mut Vec<String>) {
    let mut unit_names = BTreeSet::new();
    for u in units(md) {
        if !unit_names.insert(u.name.as_str()) {
            p.push(format!("unit \"{}\" is defined more than once", u.name));
        }
    }
    let mut type_names = BTreeSet::new();
    for t in simple_types(md) {
        if !type_names.insert(t.name.as_str()) {
            p.push(format!("type \"{}\" is defined more than once", t.name));
        }
        if let SimpleTypeKind::Real(r) = &t.kind {
            let owner = format!("type \"{}\"", t.name);
            check_unit(md, &owner, r.unit.as_deref(), r.display_unit.as_deref(), p);
        }
    }
}

/// Per-variable rules: names, causality/variability/initial, start, declaredType, units,
/// bounds and the `derivative` reference.
fn check_variables(md: &ModelDescription, p: &mut Vec<String>) {
    let vars = variables(md);
    let mut first_index: HashMap<&str, usize> = HashMap::new();
    for (i, v) in vars.iter().enumerate() {
        let who = format!("variable \"{}\"", v.name);
        if let Some(first) = first_index.insert(v.name.as_str(), i + 1) {
            p.push(format!(
                "{who} (index {}) has the same name as variable index {first}; names must be unique",
                i + 1
            ));
        }
        if let Some(c) = v.name.chars().find(|c| c.is_control()) {
            p.push(format!(
                "variable \"{}\" (index {}): its name contains the control character U+{:04X}; names must be printable",
                v.name.escape_debug(),
                i + 1,
                u32::from(c)
            ));
        }
        check_causality_variability_initial(v, &who, p);
        check_start(v, &who, p);
        let declared = check_declared_type(md, v, &who, p);
        if let VariableKind::Real(r) = &v.kind {
            let unit = r
                .unit
                .as_deref()
                .or(declared.and_then(|t| t.unit.as_deref()));
            check_unit(md, &who, unit, r.display_unit.as_deref(), p);
            check_bounds(&who, r.min, r.max, r.start, p);
            if let Some(d) = r.derivative {
                match index(vars, d) {
                    None => p.push(format!(
                        "{who}: derivative=\"{d}\" is not a variable index (1..={})",
                        vars.len()
                    )),
                    Some(state) if !matches!(state.kind, VariableKind::Real(_)) => p.push(format!(
                        "{who}: derivative=\"{d}\" refers to variable \"{}\", which is not Real",
                        state.name
                    )),
                    Some(_) => {}
                }
            }
        }
        match &v.kind {
            VariableKind::Integer(a) => check_bounds(&who, a.min, a.max, a.start, p),
            VariableKind::Enumeration(a) => check_bounds(&who, a.min, a.max, a.start, p),
            _ => {}
        }
    }
}

/// Variables of one base type sharing a value reference are aliases of one value (FMI 2.0
/// §2.2.7): at most one of them that is not a constant may have a start value. Two inputs or
/// parameters on one value reference (both need a start) would overwrite each other.
fn check_aliases(md: &ModelDescription, p: &mut Vec<String>) {
    let mut sets: BTreeMap<(u8, u32), Vec<&ScalarVariable>> = BTreeMap::new();
    for v in variables(md) {
        let base = match v.kind.base_type() {
            BaseType::Real => 0,
            BaseType::Integer => 1,
            BaseType::Boolean => 2,
            BaseType::String => 3,
        };
        sets.entry((base, v.value_reference)).or_default().push(v);
    }
    for ((_, vr), set) in sets {
        let started: Vec<String> = set
            .iter()
            .filter(|v| v.kind.has_start() && v.effective_variability() != Variability::Constant)
            .map(|v| format!("\"{}\"", v.name))
            .collect();
        if started.len() > 1 {
            let kind = set[0].kind.base_type();
            p.push(format!(
                "value reference {vr} ({kind:?}) is shared by {}, which all have a start value; variables sharing a value reference are aliases of one value, and at most one of them may have a start value",
                started.join(", ")
            ));
        }
    }
}

/// The causality/variability combinations of the FMI 2.0 table, and the `initial` values
/// each allows (empty: `initial` must be absent). `None`: the combination is not allowed.
fn allowed_initials(c: Causality, v: Variability) -> Option<&'static [Initial]> {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::Output | C::Local, V::Constant) | (C::Parameter, V::Fixed | V::Tunable) => {
            Some(&[I::Exact])
        }
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => {
            Some(&[I::Approx, I::Calculated])
        }
        (C::Output | C::Local, V::Discrete | V::Continuous) => {
            Some(&[I::Exact, I::Approx, I::Calculated])
        }
        (C::Input, V::Discrete | V::Continuous) | (C::Independent, V::Continuous) => Some(&[]),
        _ => None,
    }
}

/// Causality/variability combination, `continuous` only for Real, `initial` allowed.
fn check_causality_variability_initial(v: &ScalarVariable, who: &str, p: &mut Vec<String>) {
    let (c, var) = (v.effective_causality(), v.effective_variability());
    if var == Variability::Continuous && !matches!(v.kind, VariableKind::Real(_)) {
        p.push(format!(
            "{who}: variability=\"continuous\" (the default when absent) is allowed only for Real, but the variable is {}",
            v.kind.element_name()
        ));
    }
    match allowed_initials(c, var) {
        None => p.push(format!(
            "{who}: causality=\"{}\" with variability=\"{}\" is not allowed by FMI 2.0",
            c, var
        )),
        Some(allowed) => {
            if let Some(i) = v.initial.filter(|i| !allowed.contains(i)) {
                let expected = if allowed.is_empty() {
                    "initial must be absent".to_owned()
                } else {
                    let names: Vec<_> = allowed.iter().map(|i| i.as_str()).collect();
                    format!("allowed: {}", names.join(", "))
                };
                p.push(format!(
                    "{who}: initial=\"{}\" is not allowed with causality=\"{}\" and variability=\"{}\" ({expected})",
                    i,
                    c,
                    var
                ));
            }
        }
    }
}

/// `start` is required for parameters, inputs and initial exact/approx, and forbidden for
/// initial calculated and the independent variable.
fn check_start(v: &ScalarVariable, who: &str, p: &mut Vec<String>) {
    let c = v.effective_causality();
    let initial = v.effective_initial();
    let has_start = v.kind.has_start();
    if !has_start {
        let reason = match (c, initial) {
            (Causality::Parameter | Causality::Input, _) => Some(format!("causality=\"{}\"", c)),
            (_, Some(i @ (Initial::Exact | Initial::Approx))) => Some(format!("initial=\"{}\"", i)),
            _ => None,
        };
        if let Some(reason) = reason {
            p.push(format!("{who} has no start value, required with {reason}"));
        }
    } else if c == Causality::Independent {
        p.push(format!(
            "{who} has a start value, not allowed with causality=\"independent\""
        ));
    } else if initial == Some(Initial::Calculated) {
        p.push(format!(
            "{who} has a start value, not allowed with initial=\"calculated\" (explicit or default)"
        ));
    }
}

/// `declaredType` names an existing `<SimpleType>` of the same kind; returns the Real type
/// for the unit lookup.
fn check_declared_type<'a>(
    md: &'a ModelDescription,
    v: &ScalarVariable,
    who: &str,
    p: &mut Vec<String>,
) -> Option<&'a RealType> {
    let name = v.kind.declared_type()?;
    let Some(t) = simple_types(md).iter().find(|t| t.name == name) else {
        p.push(format!(
            "{who}: declaredType=\"{name}\" is not defined in <TypeDefinitions>"
        ));
        return None;
    };
    if t.kind.element_name() != v.kind.element_name() {
        p.push(format!(
            "{who} is {} but its declaredType=\"{name}\" is {}",
            v.kind.element_name(),
            t.kind.element_name()
        ));
    }
    match &t.kind {
        SimpleTypeKind::Real(r) => Some(r),
        _ => None,
    }
}

/// `unit` names an existing `<Unit>`, and `displayUnit` one of that unit's display units.
fn check_unit(
    md: &ModelDescription,
    who: &str,
    unit: Option<&str>,
    display_unit: Option<&str>,
    p: &mut Vec<String>,
) {
    let defined = unit.map(|u| (u, units(md).iter().find(|d| d.name == u)));
    match (defined, display_unit) {
        (Some((u, None)), _) => p.push(format!(
            "{who}: unit=\"{u}\" is not defined in <UnitDefinitions>"
        )),
        (Some((u, Some(def))), Some(du)) if !def.display_units.iter().any(|d| d.name == du) => p
            .push(format!(
                "{who}: displayUnit=\"{du}\" is not a DisplayUnit of unit \"{u}\""
            )),
        (None, Some(du)) => p.push(format!(
            "{who}: displayUnit=\"{du}\" is given but there is no unit"
        )),
        _ => {}
    }
}

/// `min <= max` and `min <= start <= max` where given.
fn check_bounds<T: PartialOrd + std::fmt::Display + Copy>(
    who: &str,
    min: Option<T>,
    max: Option<T>,
    start: Option<T>,
    p: &mut Vec<String>,
) {
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            p.push(format!("{who}: min={lo} is greater than max={hi}"));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi) {
            let show = |b: Option<T>| b.map_or("-".to_owned(), |b| b.to_string());
            p.push(format!(
                "{who}: start={s} is outside [min, max] = [{}, {}]",
                show(min),
                show(max)
            ));
        }
    }
}

/// Outputs, Derivatives and InitialUnknowns against the variables.
fn check_model_structure(md: &ModelDescription, p: &mut Vec<String>) {
    let vars = variables(md);
    let ms = &md.model_structure;
    let lists = [
        ("Outputs", &ms.outputs),
        ("Derivatives", &ms.derivatives),
        ("InitialUnknowns", &ms.initial_unknowns),
    ];
    for (list, unknowns) in lists {
        check_unknowns(vars, list, unknowns, p);
    }

    let expected: BTreeSet<u32> = (1..)
        .zip(vars)
        .filter(|(_, v)| v.effective_causality() == Causality::Output)
        .map(|(i, _)| i)
        .collect();
    let listed: BTreeSet<u32> = ms.outputs.iter().map(|u| u.index).collect();
    for i in expected.difference(&listed) {
        p.push(format!(
            "{} has causality=\"output\" but is not listed in ModelStructure/Outputs",
            describe(vars, *i)
        ));
    }
    for i in listed.difference(&expected) {
        if index(vars, *i).is_some() {
            p.push(format!(
                "ModelStructure/Outputs lists {}, which does not have causality=\"output\"",
                describe(vars, *i)
            ));
        }
    }

    for u in &ms.derivatives {
        if let Some(v) = index(vars, u.index) {
            if !matches!(&v.kind, VariableKind::Real(r) if r.derivative.is_some()) {
                p.push(format!(
                    "ModelStructure/Derivatives lists {}, which is not a Real with a `derivative` attribute",
                    describe(vars, u.index)
                ));
            }
        }
    }

    check_initial_unknowns(md, p);
}

/// Index range, duplicates and the dependency attributes of one list of `<Unknown>`.
fn check_unknowns(vars: &[ScalarVariable], list: &str, unknowns: &[Unknown], p: &mut Vec<String>) {
    let mut seen = BTreeSet::new();
    for u in unknowns {
        let who = format!("ModelStructure/{list}: Unknown index=\"{}\"", u.index);
        if index(vars, u.index).is_none() {
            p.push(format!(
                "{who} is not a variable index (1..={})",
                vars.len()
            ));
        } else if !seen.insert(u.index) {
            p.push(format!(
                "{who} ({}) is listed more than once",
                describe(vars, u.index)
            ));
        }
        for d in u.dependencies.iter().flatten() {
            if index(vars, *d).is_none() {
                p.push(format!(
                    "{who}: dependency {d} is not a variable index (1..={})",
                    vars.len()
                ));
            }
        }
        if let Some(kinds) = &u.dependencies_kind {
            match &u.dependencies {
                None => p.push(format!(
                    "{who}: dependenciesKind is given without dependencies"
                )),
                Some(deps) if deps.len() != kinds.len() => p.push(format!(
                    "{who}: {} dependencies but {} dependenciesKind entries",
                    deps.len(),
                    kinds.len()
                )),
                Some(_) => {}
            }
            for k in kinds
                .iter()
                .filter(|k| !DEPENDENCY_KINDS.contains(&k.as_str()))
            {
                p.push(format!(
                    "{who}: dependenciesKind \"{k}\" is not one of {}",
                    DEPENDENCY_KINDS.join(", ")
                ));
            }
        }
    }
}

/// InitialUnknowns must be exactly: outputs with initial approx/calculated, calculated
/// parameters, and the states and derivatives with initial approx/calculated.
fn check_initial_unknowns(md: &ModelDescription, p: &mut Vec<String>) {
    let vars = variables(md);
    let not_exact = |i: u32| {
        index(vars, i).is_some_and(|v| {
            matches!(
                v.effective_initial(),
                Some(Initial::Approx | Initial::Calculated)
            )
        })
    };
    let mut expected: BTreeSet<u32> = (1..)
        .zip(vars)
        .filter(|(i, v)| match v.effective_causality() {
            Causality::Output => not_exact(*i),
            Causality::CalculatedParameter => true,
            _ => false,
        })
        .map(|(i, _)| i)
        .collect();
    for u in &md.model_structure.derivatives {
        let state = match index(vars, u.index).map(|v| &v.kind) {
            Some(VariableKind::Real(r)) => r.derivative,
            _ => None,
        };
        for i in std::iter::once(u.index).chain(state) {
            if not_exact(i) {
                expected.insert(i);
            }
        }
    }
    let listed: BTreeSet<u32> = md
        .model_structure
        .initial_unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    for i in expected.difference(&listed) {
        p.push(format!(
            "{} must be listed in ModelStructure/InitialUnknowns",
            describe(vars, *i)
        ));
    }
    for i in listed.difference(&expected) {
        if index(vars, *i).is_some() {
            p.push(format!(
                "ModelStructure/InitialUnknowns lists {}, which is not an initial unknown (an output, calculated parameter, state or derivative with initial approx/calculated)",
                describe(vars, *i)
            ));
        }
    }
}

/// The variable at 1-based `i`.
fn index(vars: &[ScalarVariable], i: u32) -> Option<&ScalarVariable> {
    let i = usize::try_from(i).ok()?.checked_sub(1)?;
    vars.get(i)
}

/// `variable "name" (index i)` for messages.
fn describe(vars: &[ScalarVariable], i: u32) -> String {
    match index(vars, i) {
        Some(v) => format!("variable \"{}\" (index {i})", v.name),
        None => format!("index {i}"),
    }
}

fn variables(md: &ModelDescription) -> &[ScalarVariable] {
    &md.model_variables.variables
}

fn units(md: &ModelDescription) -> &[Unit] {
    md.unit_definitions.as_ref().map_or(&[], |u| &u.units)
}

fn simple_types(md: &ModelDescription) -> &[crate::types::SimpleType] {
    md.type_definitions
        .as_ref()
        .map_or(&[], |t| &t.simple_types)
}
