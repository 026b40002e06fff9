//! `SystemStructure.ssd` and `.ssv` files read into [`SystemStructure`].

use super::namespace::{SSC, SSD, SSV};
use super::units::{self, Unit};
use super::xml::{self, optional_real, parse_double, required, Element};
use super::SspError;
use std::collections::{BTreeSet, HashMap, HashSet};

/// The contents of `SystemStructure.ssd`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SystemStructure {
    /// `@name` of `ssd:SystemStructureDescription`.
    pub name: String,
    /// The one system.
    pub system: System,
    /// `ssd:DefaultExperiment`.
    pub default_experiment: DefaultExperiment,
    /// `ssd:Units`: the units the SSD's connectors and inline parameter sets name.
    pub units: Vec<Unit>,
}

/// `ssd:DefaultExperiment`: the start and stop time the SSD suggests.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DefaultExperiment {
    /// `@startTime` (s).
    pub start_time: Option<f64>,
    /// `@stopTime` (s).
    pub stop_time: Option<f64>,
}

/// `ssd:System`: components, connections and parameter bindings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct System {
    /// `@name`.
    pub name: String,
    /// `ssd:Elements/ssd:Component`, in document order.
    pub components: Vec<Component>,
    /// `ssd:Connections/ssd:Connection`, in document order.
    pub connections: Vec<Connection>,
    /// `ssd:ParameterBindings/ssd:ParameterBinding` of the system (names `component.variable`).
    pub bindings: Vec<ParameterBinding>,
}

/// `ssd:Component`: one FMU instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// `@name`, unique in the system.
    pub name: String,
    /// `@source`: the FMU, a relative URI inside the SSP.
    pub source: String,
    /// `ssd:Connectors/ssd:Connector`, in document order.
    pub connectors: Vec<Connector>,
    /// The component's own bindings (names are its variables).
    pub bindings: Vec<ParameterBinding>,
    /// `@implementation`: which of the FMU's interfaces the master uses.
    pub implementation: Implementation,
    /// Where it is declared: `<ssd>:<line>`.
    pub origin: (String, usize),
}

/// `ssd:Component/@implementation` (SSP 1.0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Implementation {
    /// `any` (the default): the master's choice.
    #[default]
    Any,
    /// `ModelExchange`: the master integrates the FMU.
    ModelExchange,
    /// `CoSimulation`: the FMU steps itself.
    CoSimulation,
}

impl Implementation {
    /// The attribute's value.
    pub fn as_str(self) -> &'static str {
        match self {
            Implementation::Any => "any",
            Implementation::ModelExchange => "ModelExchange",
            Implementation::CoSimulation => "CoSimulation",
        }
    }
}

/// `ssd:Connector`: a variable of a component the SSD exposes.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// `@name`: the FMU variable's name.
    pub name: String,
    /// `@kind`.
    pub kind: ConnectorKind,
    /// `ssc:Real/@unit`, with its `ssd:Units` definition (`None`: the variable's unit).
    pub unit: Option<Unit>,
    /// Line of the element in the SSD.
    pub line: usize,
}

/// `ssd:Connector/@kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `inout`.
    InOut,
    /// `parameter`.
    Parameter,
    /// `calculatedParameter`.
    CalculatedParameter,
}

impl ConnectorKind {
    /// The attribute's value.
    pub fn as_str(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::InOut => "inout",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
        }
    }
}

/// One end of a connection.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// `@startElement`/`@endElement`: the component.
    pub element: String,
    /// `@startConnector`/`@endConnector`.
    pub connector: String,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.element, self.connector)
    }
}

/// `ssd:Connection`: the end connector takes the start connector's value.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    /// The source.
    pub start: Endpoint,
    /// The destination.
    pub end: Endpoint,
    /// `ssc:LinearTransformation`: end = factor·start + offset.
    pub transformation: Option<LinearTransformation>,
    /// Line of the element in the SSD.
    pub line: usize,
}

/// `ssc:LinearTransformation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTransformation {
    /// `@factor` (default 1).
    pub factor: f64,
    /// `@offset` (default 0).
    pub offset: f64,
}

/// `ssd:ParameterBinding`: a parameter set, inline or from an `.ssv` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBinding {
    /// `@prefix`, prepended to every name of the set.
    pub prefix: String,
    /// The parameters, names with the prefix prepended.
    pub parameters: Vec<Parameter>,
}

/// `ssv:Parameter`: a name and a typed value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// `@name` (with the binding's prefix).
    pub name: String,
    /// The value.
    pub value: ParameterValue,
    /// `ssv:Real/@unit`, with its definition from the `Units` of the file that holds it
    /// (`None`: the variable's unit).
    pub unit: Option<Unit>,
    /// Where it is written: file and line.
    pub origin: (String, usize),
}

impl Parameter {
    /// `file:line`, for messages.
    pub fn origin(&self) -> String {
        format!("{}:{}", self.origin.0, self.origin.1)
    }
}

/// The value of an `ssv:Parameter`.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    /// `ssv:Real`.
    Real(f64),
    /// `ssv:Integer`.
    Integer(i32),
    /// `ssv:Boolean`.
    Boolean(bool),
    /// `ssv:String`.
    String(String),
    /// `ssv:Enumeration`: the item's name.
    Enumeration(String),
}

impl ParameterValue {
    /// The value as `harness run --set` takes it (an Enumeration by item name).
    pub fn to_text(&self) -> String {
        match self {
            ParameterValue::Real(v) => format!("{v:?}"),
            ParameterValue::Integer(v) => v.to_string(),
            ParameterValue::Boolean(v) => v.to_string(),
            ParameterValue::String(v) | ParameterValue::Enumeration(v) => v.clone(),
        }
    }
}

/// Reads a file the SSD refers to: `(source, (file, line))` → its text.
type Load<'a> = &'a dyn Fn(&str, (&str, usize)) -> Result<String, SspError>;

/// The component type this master runs (SSP 1.0 §5.3.2; the default when `@type` is absent).
const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
/// The parameter set type (the default of `ssd:ParameterBinding/@type`).
const SSV_TYPE: &str = "application/x-ssp-parameter-set";

/// Reads the SSD `text` (named `file` in errors); `load(source, (file, line))` reads a
/// referenced `.ssv`.
pub(super) fn read(text: &str, file: &str, load: Load) -> Result<SystemStructure, SspError> {
    let root = xml::parse(text, file)?;
    let at = |e: &Element, message: String| SspError::at(file, e.line, message);
    if root.namespace != SSD || root.name != "SystemStructureDescription" {
        return Err(at(
            &root,
            format!(
                "the root element is <{}> in namespace '{}', not SSP 1.0's \
                 <ssd:SystemStructureDescription> ({SSD})",
                root.written, root.namespace
            ),
        ));
    }
    let version = required(&root, "version", file)?;
    if version != "1.0" {
        return Err(at(
            &root,
            format!(
                "<{}> version=\"{version}\": only SSP 1.0 is supported",
                root.written
            ),
        ));
    }
    let name = required(&root, "name", file)?.to_owned();
    let systems: Vec<&Element> = root.children(SSD, "System").collect();
    let [system] = systems.as_slice() else {
        return Err(at(
            &root,
            format!(
                "<{}> must hold exactly one <ssd:System>, not {}",
                root.written,
                systems.len()
            ),
        ));
    };
    let default_experiment = match root.child(SSD, "DefaultExperiment") {
        Some(e) => DefaultExperiment {
            start_time: optional_real(e, "startTime", file)?,
            stop_time: optional_real(e, "stopTime", file)?,
        },
        None => DefaultExperiment::default(),
    };
    let units = match root.child(SSD, "Units") {
        Some(u) => units::read_units(u, file)?,
        None => Vec::new(),
    };
    let mut system = read_system(system, file, load)?;
    resolve_units(&mut system, &units, file);
    Ok(SystemStructure {
        name,
        system,
        default_experiment,
        units,
    })
}

/// Gives the connectors' units, and those of the SSD's inline parameter sets that their
/// own `ssv:Units` do not define, their definitions from the SSD's `ssd:Units`.
fn resolve_units(system: &mut System, units: &[Unit], file: &str) {
    let resolve = |unit: &mut Option<Unit>| {
        if let Some(u) = unit.as_mut().filter(|u| u.base.is_none()) {
            *u = units::lookup(&u.name, units);
        }
    };
    for c in &mut system.components {
        c.connectors.iter_mut().for_each(|k| resolve(&mut k.unit));
    }
    let components = system.components.iter_mut().flat_map(|c| &mut c.bindings);
    for b in components.chain(&mut system.bindings) {
        for p in b.parameters.iter_mut().filter(|p| p.origin.0 == file) {
            resolve(&mut p.unit);
        }
    }
}

fn read_system(system: &Element, file: &str, load: Load) -> Result<System, SspError> {
    let at = |e: &Element, message: String| SspError::at(file, e.line, message);
    let name = required(system, "name", file)?.to_owned();
    if let Some(connectors) = system.child(SSD, "Connectors") {
        if !connectors.children.is_empty() {
            return Err(at(
                connectors,
                format!(
                    "<{}> of system '{name}': connectors of the system itself are not \
                     supported (nothing outside the system feeds them); connect the \
                     components' connectors directly",
                    connectors.written
                ),
            ));
        }
    }
    if let Some(d) = system.child(SSD, "SignalDictionaries") {
        return Err(at(
            d,
            format!("<{}>: signal dictionaries are not supported", d.written),
        ));
    }
    let mut components: Vec<Component> = Vec::new();
    let mut names: BTreeSet<String> = BTreeSet::new();
    if let Some(elements) = system.child(SSD, "Elements") {
        for element in &elements.children {
            if element.namespace != SSD || element.name != "Component" {
                return Err(at(
                    element,
                    format!(
                        "<{}> in <{}>: only <ssd:Component> elements are supported \
                         (no nested systems or signal dictionary references)",
                        element.written, elements.written
                    ),
                ));
            }
            let component = read_component(element, file, load)?;
            if !names.insert(component.name.clone()) {
                return Err(at(
                    element,
                    format!(
                        "<{}> name=\"{}\": a second component of that name",
                        element.written, component.name
                    ),
                ));
            }
            components.push(component);
        }
    }
    if components.is_empty() {
        return Err(at(
            system,
            format!("<{}> name=\"{name}\" has no components", system.written),
        ));
    }
    let connections = read_connections(system, &components, file)?;
    Ok(System {
        bindings: read_bindings(system, file, load)?,
        name,
        components,
        connections,
    })
}

/// The components by name, each with the names of its connectors: a connection's ends are
/// looked up in constant time (a linear search made 20,000 connections quadratic).
struct Index<'a> {
    components: &'a [Component],
    by_name: HashMap<&'a str, (&'a Component, HashSet<&'a str>)>,
}

impl<'a> Index<'a> {
    fn new(components: &'a [Component]) -> Index<'a> {
        let by_name = components
            .iter()
            .map(|c| {
                let connectors = c.connectors.iter().map(|k| k.name.as_str()).collect();
                (c.name.as_str(), (c, connectors))
            })
            .collect();
        Index {
            components,
            by_name,
        }
    }
}

/// `ssd:Connections/ssd:Connection` of `system`, their ends checked against `components`;
/// refuses two connections ending at one connector.
fn read_connections(
    system: &Element,
    components: &[Component],
    file: &str,
) -> Result<Vec<Connection>, SspError> {
    let index = Index::new(components);
    let mut connections = Vec::new();
    if let Some(list) = system.child(SSD, "Connections") {
        for element in list.children(SSD, "Connection") {
            connections.push(read_connection(element, &index, file)?);
        }
    }
    let mut ends = HashSet::new();
    for c in &connections {
        if !ends.insert((c.end.element.as_str(), c.end.connector.as_str())) {
            return Err(SspError::at(
                file,
                c.line,
                format!(
                    "<ssd:Connection> to {}: a second connection ends at that connector \
                     (an input takes one value)",
                    c.end
                ),
            ));
        }
    }
    Ok(connections)
}

fn read_component(element: &Element, file: &str, load: Load) -> Result<Component, SspError> {
    let name = required(element, "name", file)?.to_owned();
    let source = required(element, "source", file)?.to_owned();
    let kind = element.attribute("type").unwrap_or(FMU_TYPE);
    if kind != FMU_TYPE {
        return Err(SspError::at(
            file,
            element.line,
            format!(
                "<{}> name=\"{name}\" type=\"{kind}\": only FMUs ({FMU_TYPE}) are supported",
                element.written
            ),
        ));
    }
    let implementation = match element.attribute("implementation") {
        None | Some("any") => Implementation::Any,
        Some("ModelExchange") => Implementation::ModelExchange,
        Some("CoSimulation") => Implementation::CoSimulation,
        Some(other) => {
            return Err(SspError::at(
                file,
                element.line,
                format!(
                    "<{}> name=\"{name}\" implementation=\"{other}\": SSP 1.0 knows \
                     any, ModelExchange and CoSimulation",
                    element.written
                ),
            ))
        }
    };
    let mut connectors: Vec<Connector> = Vec::new();
    let mut names: BTreeSet<String> = BTreeSet::new();
    if let Some(list) = element.child(SSD, "Connectors") {
        for c in list.children(SSD, "Connector") {
            let connector = read_connector(c, file)?;
            if !names.insert(connector.name.clone()) {
                return Err(SspError::at(
                    file,
                    c.line,
                    format!(
                        "<{}> name=\"{}\": component '{name}' declares it twice",
                        c.written, connector.name
                    ),
                ));
            }
            connectors.push(connector);
        }
    }
    Ok(Component {
        bindings: read_bindings(element, file, load)?,
        implementation,
        name,
        source,
        connectors,
        origin: (file.to_owned(), element.line),
    })
}

fn read_connector(element: &Element, file: &str) -> Result<Connector, SspError> {
    let name = required(element, "name", file)?.to_owned();
    let kind = match required(element, "kind", file)? {
        "input" => ConnectorKind::Input,
        "output" => ConnectorKind::Output,
        "inout" => ConnectorKind::InOut,
        "parameter" => ConnectorKind::Parameter,
        "calculatedParameter" => ConnectorKind::CalculatedParameter,
        other => {
            return Err(SspError::at(
                file,
                element.line,
                format!(
                    "<{}> name=\"{name}\" kind=\"{other}\": not one of input, output, inout, \
                     parameter, calculatedParameter",
                    element.written
                ),
            ))
        }
    };
    // The connector's type (ssc:Real, …) carries the unit; only Real has one.
    let unit = element
        .child(SSC, "Real")
        .and_then(|r| r.attribute("unit"))
        .map(|name| Unit {
            name: name.to_owned(),
            base: None,
        });
    Ok(Connector {
        name,
        kind,
        unit,
        line: element.line,
    })
}

fn read_connection(element: &Element, index: &Index, file: &str) -> Result<Connection, SspError> {
    let at = |message: String| SspError::at(file, element.line, message);
    let endpoint = |side: &str| -> Result<Endpoint, SspError> {
        let connector = required(element, &format!("{side}Connector"), file)?.to_owned();
        let Some(name) = element.attribute(&format!("{side}Element")) else {
            return Err(at(format!(
                "<{}> {side}Connector=\"{connector}\" without {side}Element: connections to \
                 the system's own connectors are not supported",
                element.written
            )));
        };
        let Some((component, connectors)) = index.by_name.get(name) else {
            let names: Vec<&str> = index.components.iter().map(|c| c.name.as_str()).collect();
            return Err(at(format!(
                "<{}> {side}Element=\"{name}\": no such component (the components are {})",
                element.written,
                names.join(", ")
            )));
        };
        if !connectors.contains(connector.as_str()) {
            let names: Vec<&str> = component
                .connectors
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            let close = harness_base::names::close_names(&connector, names.iter().copied());
            let mut message = format!(
                "<{}> {side}Connector=\"{connector}\": component '{name}' declares no such \
                 connector",
                element.written
            );
            if !close.is_empty() {
                message += &format!("; did you mean {}?", close.join(" or "));
            }
            return Err(at(message));
        }
        Ok(Endpoint {
            element: name.to_owned(),
            connector,
        })
    };
    let start = endpoint("start")?;
    let end = endpoint("end")?;
    let mut transformation = None;
    for child in &element.children {
        match (child.namespace.as_str(), child.name.as_str()) {
            (SSC, "LinearTransformation") => {
                transformation = Some(LinearTransformation {
                    factor: optional_real(child, "factor", file)?.unwrap_or(1.0),
                    offset: optional_real(child, "offset", file)?.unwrap_or(0.0),
                });
            }
            (SSC, other) if other.ends_with("MappingTransformation") => {
                return Err(SspError::at(
                    file,
                    child.line,
                    format!(
                        "<{}>: only linear transformations are supported",
                        child.written
                    ),
                ))
            }
            _ => {}
        }
    }
    Ok(Connection {
        start,
        end,
        transformation,
        line: element.line,
    })
}

/// The `ssd:ParameterBindings` of `element` (a system or a component).
fn read_bindings(
    element: &Element,
    file: &str,
    load: Load,
) -> Result<Vec<ParameterBinding>, SspError> {
    let mut bindings = Vec::new();
    let Some(list) = element.child(SSD, "ParameterBindings") else {
        return Ok(bindings);
    };
    for binding in list.children(SSD, "ParameterBinding") {
        let at = |message: String| SspError::at(file, binding.line, message);
        let kind = binding.attribute("type").unwrap_or(SSV_TYPE);
        if kind != SSV_TYPE {
            return Err(at(format!(
                "<{}> type=\"{kind}\": only parameter sets ({SSV_TYPE}) are supported",
                binding.written
            )));
        }
        if binding.child(SSD, "ParameterMapping").is_some() {
            return Err(at(format!(
                "<{}>: parameter mappings are not supported",
                binding.written
            )));
        }
        let prefix = binding.attribute("prefix").unwrap_or("").to_owned();
        let inline = binding
            .child(SSD, "ParameterValues")
            .and_then(|v| v.child(SSV, "ParameterSet"));
        let parameters = match (binding.attribute("source"), inline) {
            (Some(_), Some(_)) => {
                return Err(at(format!(
                    "<{}>: both a source and inline ParameterValues",
                    binding.written
                )))
            }
            (Some(source), None) => {
                let text = load(source, (file, binding.line))?;
                let ssv_file = format!(
                    "{}{source}",
                    file.strip_suffix(super::SSD_FILE).unwrap_or("")
                );
                let root = xml::parse(&text, &ssv_file)?;
                read_parameter_set(&root, &ssv_file)?
            }
            (None, Some(set)) => read_parameter_set(set, file)?,
            (None, None) => {
                return Err(at(format!(
                    "<{}>: neither a source nor inline <ssd:ParameterValues><ssv:ParameterSet>",
                    binding.written
                )))
            }
        };
        bindings.push(ParameterBinding {
            parameters: parameters
                .into_iter()
                .map(|p| Parameter {
                    name: format!("{prefix}{}", p.name),
                    ..p
                })
                .collect(),
            prefix,
        });
    }
    Ok(bindings)
}

/// `ssv:ParameterSet` (the root of an `.ssv`, or inline).
fn read_parameter_set(set: &Element, file: &str) -> Result<Vec<Parameter>, SspError> {
    if set.namespace != SSV || set.name != "ParameterSet" {
        return Err(SspError::at(
            file,
            set.line,
            format!(
                "the root element is <{}> in namespace '{}', not <ssv:ParameterSet> ({SSV})",
                set.written, set.namespace
            ),
        ));
    }
    let mut parameters = Vec::new();
    let Some(list) = set.child(SSV, "Parameters") else {
        return Ok(parameters);
    };
    let defined = match set.child(SSV, "Units") {
        Some(u) => units::read_units(u, file)?,
        None => Vec::new(),
    };
    for p in list.children(SSV, "Parameter") {
        let name = required(p, "name", file)?.to_owned();
        let typed: Vec<&Element> = p.children.iter().filter(|c| c.namespace == SSV).collect();
        let [value] = typed.as_slice() else {
            return Err(SspError::at(
                file,
                p.line,
                format!(
                    "<{}> name=\"{name}\": exactly one typed value expected",
                    p.written
                ),
            ));
        };
        let value = read_value(value, &name, file)?;
        let unit = match value {
            ParameterValue::Real(_) => typed[0]
                .attribute("unit")
                .map(|u| units::lookup(u, &defined)),
            _ => None,
        };
        parameters.push(Parameter {
            name,
            value,
            unit,
            origin: (file.to_owned(), p.line),
        });
    }
    Ok(parameters)
}

/// The typed value `value` (`ssv:Real`, …) of the parameter `name`.
fn read_value(value: &Element, name: &str, file: &str) -> Result<ParameterValue, SspError> {
    let text = required(value, "value", file)?;
    let bad = |what: &str| {
        SspError::at(
            file,
            value.line,
            format!(
                "<{}> of parameter '{name}': value=\"{text}\" is not {what}",
                value.written
            ),
        )
    };
    Ok(match value.name.as_str() {
        "Real" => ParameterValue::Real(parse_double(text).ok_or_else(|| bad("a number"))?),
        "Integer" => {
            ParameterValue::Integer(text.trim().parse().map_err(|_| bad("a 32-bit integer"))?)
        }
        "Boolean" => ParameterValue::Boolean(match text.trim() {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad("true, false, 1 or 0")),
        }),
        "String" => ParameterValue::String(text.to_owned()),
        "Enumeration" => ParameterValue::Enumeration(text.to_owned()),
        other => {
            return Err(SspError::at(
                file,
                value.line,
                format!(
                    "<{}> of parameter '{name}': {other} values are not supported",
                    value.written
                ),
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SSD_TEXT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    version="1.0" name="pair">
  <ssd:System name="root">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/A.fmu">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="output"/>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="b" source="resources/B.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"/>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u">
        <ssc:LinearTransformation factor="2" offset="-1"/>
      </ssd:Connection>
    </ssd:Connections>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding prefix="a.">
        <ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="p">
            <ssv:Parameters>
              <ssv:Parameter name="k"><ssv:Real value="1.5"/></ssv:Parameter>
              <ssv:Parameter name="mode"><ssv:Enumeration value="fast"/></ssv:Parameter>
            </ssv:Parameters>
          </ssv:ParameterSet>
        </ssd:ParameterValues>
      </ssd:ParameterBinding>
      <ssd:ParameterBinding source="resources/b.ssv"/>
    </ssd:ParameterBindings>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"#;

    const SSV_TEXT: &str = r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="b">
  <ssv:Parameters>
    <ssv:Parameter name="b.n"><ssv:Integer value="3"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#;

    fn load(source: &str, _: (&str, usize)) -> Result<String, SspError> {
        assert_eq!(source, "resources/b.ssv");
        Ok(SSV_TEXT.to_owned())
    }

    #[test]
    fn reads_components_connections_and_bindings() {
        let s = read(SSD_TEXT, "x.ssp/SystemStructure.ssd", &load).unwrap();
        assert_eq!(s.name, "pair");
        assert_eq!(s.default_experiment.stop_time, Some(2.0));
        let names: Vec<&str> = s
            .system
            .components
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        assert_eq!(names, ["a", "b"]);
        let c = &s.system.connections[0];
        assert_eq!(
            (c.start.to_string(), c.end.to_string()),
            ("a.y".into(), "b.u".into())
        );
        assert_eq!(
            c.transformation,
            Some(LinearTransformation {
                factor: 2.0,
                offset: -1.0
            })
        );
        let [inline, file] = s.system.bindings.as_slice() else {
            panic!()
        };
        assert_eq!(inline.parameters[0].name, "a.k");
        assert_eq!(inline.parameters[0].value, ParameterValue::Real(1.5));
        assert_eq!(
            inline.parameters[1].value,
            ParameterValue::Enumeration("fast".into())
        );
        assert_eq!(file.parameters[0].value, ParameterValue::Integer(3));
        assert_eq!(file.parameters[0].origin(), "x.ssp/resources/b.ssv:3");
    }

    fn error_of(ssd: &str) -> String {
        read(ssd, "s.ssd", &load).unwrap_err().to_string()
    }

    #[test]
    fn errors_name_line_element_and_attribute() {
        let e = error_of(&SSD_TEXT.replace("endConnector=\"u\"", "endConnector=\"v\""));
        assert!(
            e.starts_with("s.ssd:20: <ssd:Connection> endConnector=\"v\": component 'b'"),
            "{e}"
        );
        let e = error_of(&SSD_TEXT.replace("endElement=\"b\"", "endElement=\"c\""));
        assert!(
            e.contains("endElement=\"c\": no such component (the components are a, b)"),
            "{e}"
        );
        let e = error_of(&SSD_TEXT.replace(" source=\"resources/B.fmu\"", ""));
        assert!(
            e.starts_with("s.ssd:13: <ssd:Component name=\"b\">: the attribute source is missing"),
            "{e}"
        );
        let e = error_of(&SSD_TEXT.replace("value=\"1.5\"", "value=\"1,5\""));
        assert!(
            e.contains("s.ssd:29: <ssv:Real> of parameter 'k': value=\"1,5\" is not a number"),
            "{e}"
        );
        let e = error_of(&SSD_TEXT.replace("kind=\"input\"", "kind=\"in\""));
        assert!(e.contains("kind=\"in\": not one of input"), "{e}");
        let e = error_of(&SSD_TEXT.replace(
            "version=\"1.0\" name=\"pair\"",
            "version=\"2.0\" name=\"pair\"",
        ));
        assert!(e.contains("only SSP 1.0 is supported"), "{e}");
        let e = error_of(&SSD_TEXT.replace("factor=\"2\"", "factor=\"two\""));
        assert!(
            e.contains("s.ssd:21: <ssc:LinearTransformation> factor=\"two\": not a number"),
            "{e}"
        );
        let e = error_of(&SSD_TEXT.replace("name=\"b\" source", "name=\"a\" source"));
        assert!(e.contains("a second component of that name"), "{e}");
    }

    #[test]
    fn doubles_as_xml_schema_writes_them() {
        assert_eq!(parse_double(" 1e-3 "), Some(1e-3));
        assert_eq!(parse_double("-INF"), Some(f64::NEG_INFINITY));
        assert_eq!(parse_double("inf"), None);
        assert_eq!(parse_double("0x10"), None);
    }
}
