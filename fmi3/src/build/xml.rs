//! The table as an FMI 3.0 `modelDescription.xml` (the standard's
//! `fmi3ModelDescription.xsd`): the same variables, units, enumerations,
//! states and dependencies as the FMI 2.0 one, in 3.0's terms — `Float64`,
//! `Int32` and `Enumeration` variables, `EnumerationType`s, a `ModelStructure`
//! of value references.
//!
//! FMI 3.0 declares two kinds of variable a table does not: the independent
//! variable, `time` with value reference [`TIME_VR`], first; and, as FMI 3.0
//! gives an event indicator a variable of its own (FMI 2.0 only counts them),
//! each of the table's indicators as a `local` continuous Float64 named as in
//! the table, with the value reference [`event_indicator_vr`] gives it, beyond
//! every table variable's.

pub use crate::{event_indicator_vr, TIME_VR};
use fmu_core::logger::Category;
use fmu_core::table::{Causality, Description, Kind, Variable};
use std::fmt::Write as _;

/// An element's attributes, in order; `None` values are left out.
type Attributes = Vec<(&'static str, Option<String>)>;

/// The XML and its instantiation token: a name-based UUID (v5) of the
/// description without a token, so that any change to the interface gives a
/// new token and the same table always the same one.
pub fn model_description(table: &Description, version: &str) -> Result<(String, String), String> {
    table.check().map_err(|problems| {
        format!(
            "the variable table is inconsistent: {}",
            problems.join("; ")
        )
    })?;
    check_event_indicator_names(table)?;
    let unsalted = document(table, version, "");
    let token = format!(
        "{{{}}}",
        uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, unsalted.as_bytes())
    );
    Ok((token.clone(), document(table, version, &token)))
}

fn check_event_indicator_names(table: &Description) -> Result<(), String> {
    if let Some(v) = table
        .variables
        .iter()
        .find(|v| v.vr == TIME_VR || v.name == "time")
    {
        return Err(format!(
            "variable {} (valueReference {}): FMI 3.0's independent variable is time, value reference {TIME_VR}",
            v.name, v.vr
        ));
    }
    match table
        .event_indicators
        .iter()
        .find(|e| table.by_name(e.name).is_some())
    {
        Some(e) => Err(format!(
            "event indicator {}: FMI 3.0 makes it a variable, and a table variable has that name",
            e.name
        )),
        None => Ok(()),
    }
}

/// The text of an XML document, element by element.
struct Writer {
    text: String,
}

impl Writer {
    fn tag(&mut self, depth: usize, tag: &str, attributes: Attributes, end: &str) {
        let _ = write!(self.text, "{:indent$}<{tag}", "", indent = 2 * depth);
        for (name, value) in attributes {
            if let Some(value) = value {
                let _ = write!(self.text, " {name}=\"{}\"", escape(&value));
            }
        }
        self.text.push_str(end);
        self.text.push('\n');
    }

    /// `<tag …>`: children follow, then [`Writer::close`].
    fn open(&mut self, depth: usize, tag: &str, attributes: Attributes) {
        self.tag(depth, tag, attributes, ">");
    }

    /// `<tag …/>`.
    fn empty(&mut self, depth: usize, tag: &str, attributes: Attributes) {
        self.tag(depth, tag, attributes, "/>");
    }

    fn close(&mut self, depth: usize, tag: &str) {
        let _ = writeln!(self.text, "{:indent$}</{tag}>", "", indent = 2 * depth);
    }
}

/// `text` as an attribute value.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn some(value: impl ToString) -> Option<String> {
    Some(value.to_string())
}

fn flag(value: bool) -> Option<String> {
    some(value)
}

fn document(table: &Description, version: &str, token: &str) -> String {
    let mut w = Writer {
        text: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
    };
    let root = vec![
        ("fmiVersion", some("3.0")),
        ("modelName", some(table.model_name)),
        ("instantiationToken", some(token)),
        ("description", some(table.description)),
        ("author", some(table.author)),
        ("version", some(version)),
        ("license", some(table.license)),
        ("generationTool", some(format!("fmi3::build {version}"))),
        ("variableNamingConvention", some("structured")),
    ];
    w.open(0, "fmiModelDescription", root);
    interfaces(&mut w, table);
    units(&mut w, table);
    type_definitions(&mut w, table);
    log_categories(&mut w);
    let d = table.default_experiment;
    w.empty(
        1,
        "DefaultExperiment",
        vec![
            ("startTime", some(d.start_time)),
            ("stopTime", some(d.stop_time)),
            ("stepSize", some(d.step_size)),
        ],
    );
    variables(&mut w, table);
    model_structure(&mut w, table);
    w.close(0, "fmiModelDescription");
    w.text
}

/// `<ModelExchange>` and `<CoSimulation>`, as the table offers them. Inputs
/// are held over a step as FMI 2.0's `canInterpolateInputs` read them: FMI
/// 3.0 has no input derivatives, and no intermediate update is offered.
fn interfaces(w: &mut Writer, table: &Description) {
    let id = some(table.model_identifier);
    let common = |mut a: Attributes| {
        a.extend([
            ("canBeInstantiatedOnlyOncePerProcess", flag(false)),
            ("canGetAndSetFMUState", flag(true)),
            ("canSerializeFMUState", flag(true)),
            ("providesDirectionalDerivatives", flag(false)),
        ]);
        a
    };
    if let Some(me) = table.model_exchange {
        let needs_step = flag(!me.completed_integrator_step_not_needed);
        let a = vec![
            ("modelIdentifier", id.clone()),
            ("needsCompletedIntegratorStep", needs_step),
        ];
        w.empty(1, "ModelExchange", common(a));
    }
    if table.co_simulation.is_some() {
        let a = vec![
            ("modelIdentifier", id),
            ("canHandleVariableCommunicationStepSize", flag(true)),
            ("maxOutputDerivativeOrder", some(0)),
            ("providesIntermediateUpdate", flag(false)),
            ("hasEventMode", flag(false)),
        ];
        w.empty(1, "CoSimulation", common(a));
    }
}

fn units(w: &mut Writer, table: &Description) {
    // (the XSD wants at least one child: a table without units has no element)
    if table.units.is_empty() {
        return;
    }
    w.open(1, "UnitDefinitions", vec![]);
    for u in table.units {
        w.open(2, "Unit", vec![("name", some(u.name))]);
        let exponent = |e: i32| (e != 0).then(|| e.to_string());
        let base = vec![
            ("kg", exponent(u.kg)),
            ("m", exponent(u.m)),
            ("s", exponent(u.s)),
            ("rad", exponent(u.rad)),
        ];
        w.empty(3, "BaseUnit", base);
        for d in u.display_units {
            let a = vec![("name", some(d.name)), ("factor", some(d.factor))];
            w.empty(3, "DisplayUnit", a);
        }
        w.close(2, "Unit");
    }
    w.close(1, "UnitDefinitions");
}

fn type_definitions(w: &mut Writer, table: &Description) {
    if table.enumerations.is_empty() {
        return;
    }
    w.open(1, "TypeDefinitions", vec![]);
    for e in table.enumerations {
        let a = vec![("name", some(e.name)), ("description", some(e.description))];
        w.open(2, "EnumerationType", a);
        for (i, (name, description)) in e.items.iter().enumerate() {
            let item = vec![
                ("name", some(name)),
                ("value", some(i + 1)),
                ("description", some(description)),
            ];
            w.empty(3, "Item", item);
        }
        w.close(2, "EnumerationType");
    }
    w.close(1, "TypeDefinitions");
}

/// The core's categories; their descriptions name the 3.0 statuses.
fn log_categories(w: &mut Writer) {
    w.open(1, "LogCategories", vec![]);
    for c in Category::ALL {
        let description = c.description().replace("fmi2", "fmi3");
        let a = vec![("name", some(c.name())), ("description", some(description))];
        w.empty(2, "Category", a);
    }
    w.close(1, "LogCategories");
}

fn variables(w: &mut Writer, table: &Description) {
    w.open(1, "ModelVariables", vec![]);
    let time = vec![
        ("name", some("time")),
        ("valueReference", some(TIME_VR)),
        ("description", some("Simulation time")),
        ("causality", some("independent")),
        ("variability", some("continuous")),
        (
            "unit",
            table
                .units
                .iter()
                .any(|u| u.name == "s")
                .then(|| "s".into()),
        ),
    ];
    w.empty(2, "Float64", time);
    for v in table.variables {
        let (tag, a) = variable(table, v);
        w.empty(2, tag, a);
    }
    for (i, e) in table.event_indicators.iter().enumerate() {
        let a = vec![
            ("name", some(e.name)),
            ("valueReference", some(event_indicator_vr(table, i))),
            ("description", some(e.description)),
            ("causality", some("local")),
            ("variability", some("continuous")),
        ];
        w.empty(2, "Float64", a);
    }
    w.close(1, "ModelVariables");
}

/// The element of table variable `v` and its attributes.
fn variable(table: &Description, v: &Variable) -> (&'static str, Attributes) {
    let mut a = vec![
        ("name", some(v.name)),
        ("valueReference", some(v.vr)),
        ("description", some(v.description)),
        ("causality", some(v.causality.name())),
        ("variability", some(v.variability.name())),
    ];
    // (a calculated parameter's table start is its value before
    // initialization; the standard allows it no start attribute)
    let exact = v.causality != Causality::CalculatedParameter;
    let tag = match v.kind {
        Kind::Real {
            unit,
            display_unit,
            start,
            min,
            max,
            nominal,
        } => {
            // A state derivative names its state's value reference.
            let derivative = table.state_of(v.name).map(|s| s.vr);
            a.extend([
                ("unit", unit.map(String::from)),
                ("displayUnit", display_unit.map(String::from)),
                ("start", start.map(|s| s.to_string())),
                ("min", min.map(|m| m.to_string())),
                ("max", max.map(|m| m.to_string())),
                ("nominal", nominal.map(|n| n.to_string())),
                ("derivative", derivative.map(|d| d.to_string())),
            ]);
            "Float64"
        }
        Kind::Integer { start, min, max } => {
            a.extend([
                ("min", some(min)),
                ("max", some(max)),
                ("start", exact.then(|| start.to_string())),
            ]);
            "Int32"
        }
        Kind::Enumeration { type_name, start } => {
            a.insert(1, ("declaredType", some(type_name)));
            a.push(("start", exact.then(|| start.to_string())));
            "Enumeration"
        }
    };
    (tag, a)
}

/// The value references of the knowns the table says `name` depends on,
/// sorted (none declared: the attribute is left out, "depends on every known").
fn dependencies(table: &Description, name: &str) -> Option<String> {
    let d = table.dependencies.iter().find(|d| d.unknown == name)?;
    let mut vrs: Vec<u32> = d
        .knowns
        .iter()
        .filter_map(|k| table.by_name(k).map(|v| v.vr))
        .collect();
    vrs.sort_unstable();
    vrs.dedup();
    let text: Vec<String> = vrs.iter().map(u32::to_string).collect();
    Some(text.join(" "))
}

/// `<ModelStructure>`: every output, every state derivative, the initial
/// unknowns (the outputs, the calculated parameters, and the states and
/// derivatives, none of which has `initial="exact"`), in the order of
/// `<ModelVariables>`, and the event indicators.
fn model_structure(w: &mut Writer, table: &Description) {
    w.open(1, "ModelStructure", vec![]);
    let unknown = |v: &Variable| {
        vec![
            ("valueReference", some(v.vr)),
            ("dependencies", dependencies(table, v.name)),
        ]
    };
    let is_state = |v: &Variable| table.continuous_states.iter().any(|s| s.state == v.name);
    let is_derivative = |v: &Variable| {
        table
            .continuous_states
            .iter()
            .any(|s| s.derivative == v.name)
    };
    for v in table
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        w.empty(2, "Output", unknown(v));
    }
    for s in table.continuous_states {
        if let Some(v) = table.by_name(s.derivative) {
            w.empty(2, "ContinuousStateDerivative", unknown(v));
        }
    }
    for v in table.variables.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        ) || is_state(v)
            || is_derivative(v)
    }) {
        w.empty(2, "InitialUnknown", vec![("valueReference", some(v.vr))]);
    }
    for i in 0..table.event_indicators.len() {
        let vr = event_indicator_vr(table, i);
        w.empty(2, "EventIndicator", vec![("valueReference", some(vr))]);
    }
    w.close(1, "ModelStructure");
}
