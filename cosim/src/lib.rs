//! `harness cosim`: the FMUs of an SSP 1.0 system stepped together at a fixed
//! communication step, through their C ABI.
//!
//! [`cosimulate`] opens the SSP ([`crate::ssp`]), loads each component's FMU (one load per
//! file, one instance per component), checks every connector against the FMU's variables and
//! every connection's types and units (converting between commensurable units, see
//! [`crate::ssp::units`]), sets the parameter bindings (a Real with a unit converted into its
//! variable's), and refuses an algebraic loop ([`graph::algebraic_loop`]). Initialization sets each input from its source until
//! the values settle (the coupling is acyclic, so as many passes as it has connections
//! suffice). Then it steps on the grid t_k = t0 + k·h (fmpy's grid: the last step ends at the
//! stop time), with one of two schemes:
//!
//! - [`Scheme::GaussSeidel`] (the default): the components step one after the other in
//!   [`graph::gauss_seidel_order`]; a component whose source already stepped sees the
//!   source's output at t + h — held over the step, or with input derivatives the ramp from
//!   y(t) to y(t + h), so the input is continuous and exact at both ends. Sources not yet
//!   stepped give y(t), held or extrapolated along (y(t) − y(t − h))/h.
//! - [`Scheme::Jacobi`]: every component steps from the values at t (fmpy's `simulate_ssp`
//!   and fmu-manipulation-toolbox's containers do this without input derivatives).
//!
//! Input derivatives (`fmi2SetRealInputDerivatives`, order 1) go only to FMUs that declare
//! `canInterpolateInputs`, for Real connections, scaled by the connection's factor.
//! Without them (`input_derivatives = false`) both schemes are first order in h (the
//! splitting error); with them the coupling error of a smooth system shrinks as h².
//!
//! Every connector of every component is recorded at every communication point: outputs
//! and parameters as the FMU gives them, a connected input as its source's transformed
//! value at that time (what the coupling says it is there), an unconnected one as the FMU
//! gives it.

pub mod graph;
mod model_exchange;
mod outputs;
mod report;

pub use report::{summary_text, write_results};

// The crates under the names the master had in the harness (`crate::ssp`, …).
use fmi_importer as importer;
use harness_base::names;
use harness_report::{output, plot};
pub use plot::Plots;
use ssp_system as ssp;

use crate::importer::model_exchange::{self as me, Stepper, Tolerances};
use crate::importer::MAX_MEMORY_BYTES;
use crate::importer::{
    fmpy_grid, variable_steps, warning_categories, FmuMessages, Memory, Setting,
};
use crate::importer::{FmiError, Fmu, ImportError, Instance, SetupError, Status, VarType};
use crate::ssp::units::{self, Conversion, Unit};
use crate::ssp::{ConnectorKind, LinearTransformation, Ssp, SspError};
use graph::{Edge, Feedthrough};
use model_description::Causality;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How the components are stepped together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// One after the other, each seeing the new outputs of those before it.
    #[default]
    GaussSeidel,
    /// All from the values at the start of the step.
    Jacobi,
}

impl Scheme {
    /// The name `--scheme` takes.
    pub fn as_str(self) -> &'static str {
        match self {
            Scheme::GaussSeidel => "gauss-seidel",
            Scheme::Jacobi => "jacobi",
        }
    }
}

/// What `harness cosim` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct CosimConfig {
    /// The `.ssp` archive or unpacked folder.
    pub system: PathBuf,
    /// Communication step h, s [default: the smallest DefaultExperiment stepSize of the
    /// FMUs].
    pub step: Option<f64>,
    /// Start time, s [default: the SSD's DefaultExperiment, else 0].
    pub start_time: Option<f64>,
    /// Stop time, s [default: the SSD's DefaultExperiment, else the FMUs' smallest].
    pub stop_time: Option<f64>,
    /// The coupling scheme.
    pub scheme: Scheme,
    /// Pass first-order input derivatives to FMUs that can interpolate inputs.
    pub input_derivatives: bool,
    /// Folder for results.csv, summary.txt and the plots.
    pub out: Option<PathBuf>,
    /// The plots written there (`--plots`: SVG unless told).
    pub plots: Plots,
    /// The most bytes the run may hold (`--max-memory`; [`MAX_MEMORY_BYTES`] unless told
    /// otherwise).
    pub max_memory: u64,
    /// Model Exchange components: CVODE's relative tolerance [default: 1e-5, as fmpy].
    pub relative_tolerance: Option<f64>,
    /// Model Exchange components: one absolute tolerance for every state [default: the
    /// relative tolerance times each state's nominal].
    pub absolute_tolerance: Option<f64>,
    /// Model Exchange components: the solver's largest step, s [default: a fiftieth of
    /// the run].
    pub max_step: Option<f64>,
}

impl CosimConfig {
    /// The defaults for `system`: Gauss–Seidel with input derivatives, no output folder.
    pub fn new(system: PathBuf) -> CosimConfig {
        CosimConfig {
            system,
            step: None,
            start_time: None,
            stop_time: None,
            scheme: Scheme::GaussSeidel,
            input_derivatives: true,
            out: None,
            plots: Plots::Svg,
            max_memory: MAX_MEMORY_BYTES,
            relative_tolerance: None,
            absolute_tolerance: None,
            max_step: None,
        }
    }
}

/// One recorded connector.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// `component.connector`.
    pub name: String,
    /// The component (a dot in names makes `name` alone ambiguous: `a` + `b.x` and `a.b` + `x`).
    pub component: String,
    /// Its unit, when the FMU declares one.
    pub unit: Option<String>,
    /// The connector's kind.
    pub kind: ConnectorKind,
    /// One value per communication point (Integer and Boolean as numbers).
    pub values: Vec<f64>,
}

/// Refuses two connectors whose `component.connector` is one name (`a` + `b.x` and `a.b` +
/// `x`): results.csv would hold two columns a reader cannot tell apart.
fn refuse_shared_columns(columns: &[Column]) -> Result<(), CosimError> {
    let mut seen = HashMap::new();
    for c in columns {
        if let Some(first) = seen.insert(c.name.as_str(), c.component.as_str()) {
            return Err(CosimError::Config(format!(
                "components '{first}' and '{}' both have a connector named '{}' as \
                 component.connector: rename one of them",
                c.component, c.name
            )));
        }
    }
    Ok(())
}

/// What a co-simulation gives back.
#[derive(Debug, Clone)]
pub struct CosimResult {
    /// The SSD's name.
    pub name: String,
    /// The `.ssp` or folder.
    pub system: PathBuf,
    /// The scheme used.
    pub scheme: Scheme,
    /// Whether input derivatives were passed.
    pub input_derivatives: bool,
    /// The components, in the order they step (the SSD's order for Jacobi).
    pub order: Vec<String>,
    /// Each component's interface and why (with the solver of a Model Exchange one).
    pub interfaces: Vec<String>,
    /// Communication step, s.
    pub step: f64,
    /// The communication points, s.
    pub time: Vec<f64>,
    /// Every connector of every component, in the SSD's order.
    pub columns: Vec<Column>,
    /// Each component's warning and error messages.
    pub messages: Vec<(String, FmuMessages)>,
    /// Things the SSP asked for that were not done (parameters naming no variable).
    pub warnings: Vec<String>,
    /// The unit conversions of parameter values and connections, one line each.
    pub conversions: Vec<String>,
    /// Why the run ended before the stop time, if it did.
    pub stopped: Option<String>,
    /// Wall time of the stepping (initialization excluded).
    pub elapsed: Duration,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl CosimResult {
    /// The column `component.connector`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// Macro steps per second of wall time.
    pub fn steps_per_second(&self) -> f64 {
        (self.time.len().saturating_sub(1)) as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// Why a co-simulation could not be done.
#[derive(Debug)]
pub enum CosimError {
    /// The SSP is unreadable, or refers to variables, types or units that do not fit.
    Ssp(SspError),
    /// A component's FMU could not be loaded.
    Fmu {
        /// Where the component is declared (`<ssd>:<line>`) and its name.
        component: String,
        /// The importer's error.
        error: ImportError,
    },
    /// A parameter binding's value does not fit its variable.
    Setting(SetupError),
    /// A call into an FMU failed.
    Fmi {
        /// The component.
        component: String,
        /// What was being done.
        action: String,
        /// The error with the FMU's messages.
        error: FmiError,
    },
    /// The options do not make a run.
    Config(String),
    /// The results could not be written.
    Output(String),
}

impl fmt::Display for CosimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CosimError::Ssp(e) => write!(f, "{e}"),
            CosimError::Fmu { component, error } => write!(f, "{component}: {error}"),
            CosimError::Setting(e) => write!(f, "{e}"),
            CosimError::Fmi {
                component,
                action,
                error,
            } => write!(f, "component '{component}': {action}: {error}"),
            CosimError::Config(m) | CosimError::Output(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for CosimError {}

impl From<SspError> for CosimError {
    fn from(e: SspError) -> Self {
        CosimError::Ssp(e)
    }
}

/// A connector bound to its FMU variable.
#[derive(Debug, Clone)]
struct Port {
    name: String,
    kind: ConnectorKind,
    vr: u32,
    ty: VarType,
    /// The FMU variable's unit.
    unit: Option<Unit>,
    /// The connector's unit (`ssc:Real/@unit`), else the variable's.
    connector_unit: Option<Unit>,
}

/// A connection bound to ports: `to` takes factor·`from` + offset.
#[derive(Debug, Clone, Copy)]
struct Link {
    from: (usize, usize),
    to: (usize, usize),
    factor: f64,
    offset: f64,
    /// Pass the input's derivative (a Real input of an FMU that can interpolate).
    derivative: bool,
}

/// A component ready to instantiate.
struct Part {
    name: String,
    fmu: usize,
    ports: Vec<Port>,
    settings: Vec<Setting>,
    can_interpolate: bool,
    /// The master integrates the FMU's Model Exchange interface; why, for the summary.
    model_exchange: bool,
    why: String,
    /// Each port: set in event mode (a Model Exchange component's discrete inputs).
    discrete: Vec<bool>,
}

/// Runs the co-simulation `config` describes; see the module documentation.
pub fn cosimulate(config: &CosimConfig) -> Result<CosimResult, CosimError> {
    let ssp = Ssp::open(&config.system)?;
    let structure = &ssp.structure;
    let ssd = ssp.entry_name(crate::ssp::SSD_FILE);
    let (fmus, mut parts) = load_parts(&ssp, &ssd)?;
    let (links, mut conversions) = links(
        &structure.system.connections,
        &parts,
        &ssd,
        config.input_derivatives,
    )?;
    let (warnings, converted) = bind_parameters(structure, &mut parts, &fmus)?;
    conversions.splice(0..0, converted);
    let order = step_order(config.scheme, &fmus, &parts, &links, &ssd)?;
    let grid = grid(config, structure, &fmus, &parts)?;
    let step = grid.get(1).map_or(0.0, |t1| t1 - grid[0]);
    let mut master = Master::new(&fmus, &parts, &links, config, &grid)?;
    if let Some(out) = &config.out {
        let components: Vec<&str> = parts.iter().map(|p| p.name.as_str()).collect();
        master.stream(report::Results::start(
            out,
            &components,
            &master.columns,
            config.plots,
        )?);
    }
    let stopped = master.run(&order);
    let results = master.results.take();
    let mut result = CosimResult {
        name: structure.name.clone(),
        system: config.system.clone(),
        scheme: config.scheme,
        input_derivatives: config.input_derivatives,
        order: order.iter().map(|&c| parts[c].name.clone()).collect(),
        interfaces: interfaces(&master),
        step,
        time: std::mem::take(&mut master.time),
        columns: std::mem::take(&mut master.columns),
        messages: parts
            .iter()
            .zip(std::mem::take(&mut master.messages))
            .map(|(p, m)| (p.name.clone(), m))
            .collect(),
        warnings,
        conversions,
        stopped: None,
        elapsed: master.elapsed,
        files: Vec::new(),
    };
    drop(master);
    match stopped {
        Ok(()) => {}
        Err(Stop::Fatal(e)) => {
            if let Some(results) = results {
                results.abandon();
            }
            return Err(e);
        }
        Err(Stop::Discarded(why)) => result.stopped = Some(why),
    }
    if let Some(results) = results {
        result.files = results.finish(&result)?;
    }
    Ok(result)
}

/// Loads each component's FMU (one load per file; components sharing one are instances of
/// it) and binds its connectors to the FMU's variables.
fn load_parts(ssp: &Ssp, ssd: &str) -> Result<(Vec<Fmu>, Vec<Part>), CosimError> {
    let mut fmus: Vec<Fmu> = Vec::new();
    let mut loaded: HashMap<PathBuf, usize> = HashMap::new();
    let mut parts: Vec<Part> = Vec::new();
    for component in &ssp.structure.system.components {
        let at = (component.origin.0.as_str(), component.origin.1);
        let path = ssp.resource(&component.source, Some(at))?;
        let fmu = match loaded.get(&path) {
            Some(&i) => i,
            None => {
                let fmu = Fmu::open(&path).map_err(|error| CosimError::Fmu {
                    component: format!(
                        "{}:{}: component '{}' ({})",
                        at.0, at.1, component.name, component.source
                    ),
                    error,
                })?;
                fmus.push(fmu);
                loaded.insert(path, fmus.len() - 1);
                fmus.len() - 1
            }
        };
        let names = (component.name.as_str(), component.source.as_str());
        let (model_exchange, why) =
            model_exchange::choose(component.implementation, &fmus[fmu], names, at)?;
        let ports = component
            .connectors
            .iter()
            .map(|c| port(&fmus[fmu], c, &component.name, &component.source, ssd))
            .collect::<Result<Vec<_>, _>>()?;
        let cs = fmus[fmu].description().co_simulation.as_ref();
        // The master ramps a Model Exchange component's inputs itself.
        let can_interpolate =
            model_exchange || cs.and_then(|cs| cs.can_interpolate_inputs) == Some(true);
        parts.push(Part {
            name: component.name.clone(),
            fmu,
            discrete: (ports.iter())
                .map(|p| model_exchange && model_exchange::discrete(&fmus[fmu], p))
                .collect(),
            ports,
            settings: Vec::new(),
            can_interpolate,
            model_exchange,
            why,
        });
    }
    Ok((fmus, parts))
}

/// The order the components step in under `scheme`; refuses an algebraic loop of the
/// coupling (connections and the FMUs' direct dependencies), naming its connectors.
fn step_order(
    scheme: Scheme,
    fmus: &[Fmu],
    parts: &[Part],
    links: &[Link],
    ssd: &str,
) -> Result<Vec<usize>, CosimError> {
    let feedthrough: Vec<Feedthrough> = parts
        .iter()
        .map(|p| feedthrough(&fmus[p.fmu], &p.ports))
        .collect();
    let edges: Vec<Edge> = links
        .iter()
        .map(|l| Edge {
            from: l.from,
            to: l.to,
        })
        .collect();
    if let Some(cycle) = graph::algebraic_loop(&edges, &feedthrough) {
        let path: Vec<String> = cycle
            .iter()
            .map(|&(c, p)| format!("{}.{}", parts[c].name, parts[c].ports[p].name))
            .collect();
        return Err(SspError::file(
            ssd,
            format!(
                "algebraic loop: {} (each output depends directly on the input before it, by \
                 the FMUs' ModelStructure); this master cannot order it — break it with a \
                 component whose output does not depend directly on its input",
                path.join(" → ")
            ),
        )
        .into());
    }
    Ok(match scheme {
        Scheme::GaussSeidel => graph::gauss_seidel_order(parts.len(), &edges, &feedthrough),
        Scheme::Jacobi => (0..parts.len()).collect(),
    })
}

/// The connector `c` of component `component` bound to its FMU variable.
fn port(
    fmu: &Fmu,
    c: &crate::ssp::Connector,
    component: &str,
    source: &str,
    ssd: &str,
) -> Result<Port, SspError> {
    let description = fmu.description();
    let error = |message: String| {
        SspError::at(
            ssd,
            c.line,
            format!(
                "<ssd:Connector name=\"{}\"> of component '{component}': {message}",
                c.name
            ),
        )
    };
    let Some(variable) = fmu.variable(&c.name) else {
        let close =
            crate::names::close_names(&c.name, description.variables().iter().map(|v| &*v.name));
        let mut message = format!("{source} has no variable '{}'", c.name);
        if !close.is_empty() {
            message += &format!("; close names: {}", close.join(", "));
        }
        return Err(error(message));
    };
    let causality = variable.causality.unwrap_or_default();
    let expected = match c.kind {
        ConnectorKind::Input => Causality::Input,
        ConnectorKind::Output => Causality::Output,
        ConnectorKind::Parameter => Causality::Parameter,
        ConnectorKind::CalculatedParameter => Causality::CalculatedParameter,
        ConnectorKind::InOut => {
            return Err(error(
                "kind=\"inout\": FMI 2.0 variables are inputs or outputs".into(),
            ))
        }
    };
    if causality != expected {
        return Err(error(format!(
            "kind=\"{}\", but the FMU's variable has causality {}",
            c.kind.as_str(),
            causality.as_str()
        )));
    }
    let (vr, ty) = fmu
        .value_reference(&c.name)
        .map_err(|e| error(e.to_string()))?;
    if ty == VarType::String {
        return Err(error("String connectors are not supported".into()));
    }
    let unit = units::of_variable(description, variable);
    // A connector without a unit takes the variable's (SSP 1.0, ssc:Real/@unit); one with
    // a unit on a variable without one is taken at its word.
    let connector_unit = c.unit.clone().or_else(|| unit.clone());
    if let (Some(u), Some(k)) = (&unit, &c.unit) {
        units::conversion(k, u)
            .map_err(|e| error(format!("its unit, then the FMU variable's: {e}")))?;
    }
    Ok(Port {
        name: c.name.clone(),
        kind: c.kind,
        vr,
        ty,
        unit,
        connector_unit,
    })
}

/// What a connection does to its start variable's value to give its end variable's:
/// the start variable's unit into its connector's, the transformation (which works in the
/// connectors' units) or else the start connector's unit into the end's, then the end
/// connector's unit into its variable's; with a line for the summary when units are
/// converted.
fn link_conversion(
    a: &Port,
    b: &Port,
    transformation: Option<LinearTransformation>,
) -> Result<(Conversion, Option<String>), String> {
    let step = |from: &Option<Unit>, to: &Option<Unit>| match (from, to) {
        (Some(f), Some(t)) => units::conversion(f, t),
        _ => Ok(Conversion::NONE),
    };
    let out = step(&a.unit, &a.connector_unit)?;
    let across = match transformation {
        Some(t) => Conversion {
            factor: t.factor,
            offset: t.offset,
        },
        None => step(&a.connector_unit, &b.connector_unit)?,
    };
    let into = step(&b.connector_unit, &b.unit)?;
    let chain = into.after(across).after(out);
    let converted = !(out.is_identity() && into.is_identity())
        || (transformation.is_none() && !across.is_identity());
    if !converted {
        return Ok((chain, None));
    }
    let name = |u: &Option<Unit>| u.as_ref().map(|u| u.name.clone());
    let names = [&a.unit, &a.connector_unit, &b.connector_unit, &b.unit].map(name);
    // Units only: the direct conversion between the variables is the chain's, without
    // its round-off (rad → deg → rad is exactly 1).
    let direct = match transformation {
        None => step(&a.unit, &b.unit).unwrap_or(chain),
        Some(_) => chain,
    };
    let [ua, ca, cb, ub] = names.map(Option::unwrap_or_default);
    let through = if transformation.is_some() {
        format!("connectors {ca} → {cb} by the transformation")
    } else {
        format!("connectors {ca} → {cb}")
    };
    Ok((
        direct,
        Some(format!(
            "variable {ua} → {through} → variable {ub}: end = {:?}·start + {:?}",
            direct.factor, direct.offset
        )),
    ))
}

/// The connections bound to ports, with their types and units checked, and the unit
/// conversions they do, one line each.
fn links(
    connections: &[crate::ssp::Connection],
    parts: &[Part],
    ssd: &str,
    input_derivatives: bool,
) -> Result<(Vec<Link>, Vec<String>), SspError> {
    // By name, so that each connection's ends are found in constant time.
    let ports: HashMap<(&str, &str), (usize, usize)> = parts
        .iter()
        .enumerate()
        .flat_map(|(c, part)| {
            let name = part.name.as_str();
            (part.ports.iter().enumerate())
                .map(move |(p, port)| ((name, port.name.as_str()), (c, p)))
        })
        .collect();
    let find = |e: &crate::ssp::Endpoint| -> (usize, usize) {
        // The SSD reader checked that both exist.
        let key = (e.element.as_str(), e.connector.as_str());
        ports.get(&key).copied().unwrap_or((0, 0))
    };
    let mut links = Vec::with_capacity(connections.len());
    let mut conversions = Vec::new();
    for connection in connections {
        let (from, to) = (find(&connection.start), find(&connection.end));
        let (conversion, shown) = check_connection(
            connection,
            &parts[from.0].ports[from.1],
            &parts[to.0].ports[to.1],
            ssd,
        )?;
        if let Some(shown) = shown {
            conversions.push(format!(
                "connection {} → {}: {shown}",
                connection.start, connection.end
            ));
        }
        links.push(Link {
            from,
            to,
            factor: conversion.factor,
            offset: conversion.offset,
            derivative: input_derivatives
                && parts[to.0].ports[to.1].ty == VarType::Real
                && parts[to.0].can_interpolate,
        });
    }
    Ok((links, conversions))
}

/// Checks the kinds, types, transformation and units of `connection` from port `a` to
/// port `b`; gives its map from `a`'s value to `b`'s and, if units are converted, its line
/// for the summary.
fn check_connection(
    connection: &crate::ssp::Connection,
    a: &Port,
    b: &Port,
    ssd: &str,
) -> Result<(Conversion, Option<String>), SspError> {
    let error = |message: String| {
        SspError::at(
            ssd,
            connection.line,
            format!(
                "<ssd:Connection> {} → {}: {message}",
                connection.start, connection.end
            ),
        )
    };
    if !matches!(
        a.kind,
        ConnectorKind::Output | ConnectorKind::CalculatedParameter
    ) {
        return Err(error(format!(
            "it starts at {}, a connector of kind {}; a connection starts at an output",
            connection.start,
            a.kind.as_str()
        )));
    }
    if b.kind != ConnectorKind::Input {
        return Err(error(format!(
            "it ends at {}, a connector of kind {}; a connection ends at an input",
            connection.end,
            b.kind.as_str()
        )));
    }
    let integer = |t: VarType| matches!(t, VarType::Integer | VarType::Enumeration);
    if !(a.ty == b.ty || (integer(a.ty) && integer(b.ty))) {
        return Err(error(format!(
            "a {:?} output cannot feed a {:?} input",
            a.ty, b.ty
        )));
    }
    if let Some(LinearTransformation { factor, offset }) = connection.transformation {
        if a.ty != VarType::Real {
            return Err(error(
                "a linear transformation applies to Real connections only".into(),
            ));
        }
        if !(factor.is_finite() && offset.is_finite()) {
            return Err(error(format!(
                "the linear transformation factor {factor}, offset {offset} is not finite"
            )));
        }
    }
    link_conversion(a, b, connection.transformation).map_err(|e| {
        error(format!(
            "{e}; give both connectors commensurable units, or an \
             <ssc:LinearTransformation> between them"
        ))
    })
}

/// Distributes the bindings' parameters to the components (the components' own bindings
/// first, the system's after, so that they override); returns a warning for each name that
/// matches no component or variable (SSP 1.0 says such parameters are ignored), and a line
/// for each value converted into its variable's unit.
fn bind_parameters(
    structure: &crate::ssp::SystemStructure,
    parts: &mut [Part],
    fmus: &[Fmu],
) -> Result<(Vec<String>, Vec<String>), SspError> {
    let mut warnings = Vec::new();
    let mut conversions = Vec::new();
    let system = &structure.system;
    let mut assign = |parts: &mut [Part],
                      warnings: &mut Vec<String>,
                      part: usize,
                      variable: &str,
                      p: &crate::ssp::Parameter| {
        let fmu = &fmus[parts[part].fmu];
        let description = fmu.description();
        let Some(v) = fmu.variable(variable) else {
            let close = crate::names::close_names(
                variable,
                description.variables().iter().map(|v| &*v.name),
            );
            let mut w = format!(
                "{}: parameter '{}' ignored: component '{}' has no variable '{variable}'",
                p.origin(),
                p.name,
                parts[part].name
            );
            if !close.is_empty() {
                w += &format!(" (close names: {})", close.join(", "));
            }
            warnings.push(w);
            return Ok(());
        };
        let (text, converted) = parameter_value(p, units::of_variable(description, v))?;
        conversions.extend(converted);
        parts[part]
            .settings
            .push(Setting::new(variable, text, &p.origin()));
        Ok::<(), SspError>(())
    };
    for (i, component) in system.components.iter().enumerate() {
        for p in component.bindings.iter().flat_map(|b| &b.parameters) {
            assign(parts, &mut warnings, i, &p.name, p)?;
        }
    }
    for p in system.bindings.iter().flat_map(|b| &b.parameters) {
        // The longest component name followed by '.' (names may hold dots).
        let target = system
            .components
            .iter()
            .enumerate()
            .filter(|(_, c)| {
                p.name.len() > c.name.len() + 1
                    && p.name.starts_with(c.name.as_str())
                    && p.name.as_bytes()[c.name.len()] == b'.'
            })
            .max_by_key(|(_, c)| c.name.len());
        match target {
            Some((i, c)) => {
                let variable = p.name[c.name.len() + 1..].to_owned();
                assign(parts, &mut warnings, i, &variable, p)?;
            }
            None => warnings.push(format!(
                "{}: parameter '{}' ignored: it names no component of system '{}' \
                 (names are component.variable)",
                p.origin(),
                p.name,
                system.name
            )),
        }
    }
    Ok((warnings, conversions))
}

/// The value of `p` as its variable (in `unit`) takes it: a Real with a unit converted
/// into the variable's, with a line for the summary; a value without a unit, or on a
/// variable without one, as written.
fn parameter_value(
    p: &crate::ssp::Parameter,
    unit: Option<Unit>,
) -> Result<(String, Option<String>), SspError> {
    let (crate::ssp::ParameterValue::Real(value), Some(from), Some(to)) =
        (&p.value, &p.unit, &unit)
    else {
        return Ok((p.value.to_text(), None));
    };
    let conversion = units::conversion(from, to).map_err(|e| {
        SspError::at(
            &p.origin.0,
            p.origin.1,
            format!(
                "parameter '{}' = {value:?} {}: {e}; the FMU's variable is in {}",
                p.name, from.name, to.name
            ),
        )
    })?;
    if conversion.is_identity() {
        return Ok((p.value.to_text(), None));
    }
    let converted = conversion.apply(*value);
    Ok((
        format!("{converted:?}"),
        Some(format!(
            "parameter {}: {value:?} {} → {converted:?} {}",
            p.name, from.name, to.name
        )),
    ))
}

/// Which of `ports`' inputs act directly on which of its outputs, by the FMU's
/// `ModelStructure/Outputs` (an output without `dependencies` depends on every input).
fn feedthrough(fmu: &Fmu, ports: &[Port]) -> Feedthrough {
    // The first `Unknown` of each index, as a search in document order finds it.
    let mut outputs = HashMap::new();
    for unknown in &fmu.description().model_structure.outputs {
        outputs.entry(unknown.index).or_insert(unknown);
    }
    let mut pairs = Vec::new();
    for (y, output) in ports.iter().enumerate() {
        if output.kind != ConnectorKind::Output {
            continue;
        }
        let unknown = fmu.index_of(&output.name).and_then(|i| outputs.get(&i));
        for (u, input) in ports.iter().enumerate() {
            if input.kind != ConnectorKind::Input {
                continue;
            }
            let depends = match unknown.and_then(|u| u.dependencies.as_ref()) {
                None => true,
                Some(list) => fmu.index_of(&input.name).is_some_and(|i| list.contains(&i)),
            };
            if depends {
                pairs.push((u, y));
            }
        }
    }
    Feedthrough { pairs }
}

/// The communication points: fmpy's grid from the start to the stop time.
fn grid(
    config: &CosimConfig,
    structure: &crate::ssp::SystemStructure,
    fmus: &[Fmu],
    parts: &[Part],
) -> Result<Vec<f64>, CosimError> {
    let experiments: Vec<_> = parts
        .iter()
        .filter_map(|p| fmus[p.fmu].description().default_experiment.as_ref())
        .collect();
    let smallest = |f: fn(&model_description::DefaultExperiment) -> Option<f64>| {
        experiments
            .iter()
            .filter_map(|e| f(e))
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))))
    };
    let start = config
        .start_time
        .or(structure.default_experiment.start_time)
        .unwrap_or(0.0);
    let stop = config
        .stop_time
        .or(structure.default_experiment.stop_time)
        .or_else(|| smallest(|e| e.stop_time))
        .ok_or_else(|| {
            CosimError::Config(
                "no stop time: give --stop-time (the SSD has no DefaultExperiment stopTime, \
                 nor the FMUs)"
                    .into(),
            )
        })?;
    let step = config
        .step
        .or_else(|| smallest(|e| e.step_size))
        .ok_or_else(|| {
            CosimError::Config(
                "no step: give --step (no FMU has a DefaultExperiment stepSize)".into(),
            )
        })?;
    if !(start.is_finite() && stop.is_finite() && stop > start) {
        return Err(CosimError::Config(format!(
            "start time {start} s and stop time {stop} s: the stop time must be after the start"
        )));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(CosimError::Config(format!(
            "--step {step}: must be a positive number of s"
        )));
    }
    let points = ((stop - start) / step).ceil() + 2.0;
    if points > 1e9 {
        return Err(CosimError::Config(format!(
            "--step {step} s from {start} to {stop} s is {points:.3e} communication points; \
             at most 1e9"
        )));
    }
    // Refused before anything is allocated: the grid, the recorded times, every connector.
    let columns: usize = parts.iter().map(|p| p.ports.len()).sum();
    let held = format!("the time base twice, {columns} connector value(s)");
    if let Some(excess) = Memory::new(points, 2 + columns, held).excess(config.max_memory) {
        let message = harness_base::limits::over_max_memory(&excess, config.max_memory);
        return Err(CosimError::Config(message));
    }
    // The master integrates a Model Exchange component: any step suits it.
    let variable = (parts.iter()).all(|p| p.model_exchange || variable_steps(&fmus[p.fmu]));
    fmpy_grid(start, stop, step, variable, points).map_err(|e| CosimError::Config(e.to_string()))
}

/// Why stepping ended early.
enum Stop {
    /// An FMU discarded a step: the results end there.
    Discarded(String),
    /// An FMU failed.
    Fatal(CosimError),
}

/// The FMU instance of `part`: instantiated, its log set to its warning categories, its
/// parameters set, its experiment from `t0` to `t_end` set up, in Initialization Mode.
fn instantiate<'f>(
    fmu: &'f Fmu,
    part: &Part,
    t0: f64,
    t_end: f64,
) -> Result<Instance<'f>, CosimError> {
    let resolved = part
        .settings
        .iter()
        .map(|s| s.resolve(fmu))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CosimError::Setting)?;
    let instance = if part.model_exchange {
        fmu.instantiate_model_exchange(&part.name, true)
    } else {
        fmu.instantiate(&part.name, true)
    };
    let mut instance = instance.map_err(|error| CosimError::Fmu {
        component: format!("component '{}'", part.name),
        error,
    })?;
    let fmi = |action: String| {
        let name = part.name.clone();
        move |error| CosimError::Fmi {
            component: name,
            action,
            error,
        }
    };
    if fmu.description().log_categories.is_some() {
        let categories = warning_categories(fmu);
        instance
            .set_debug_logging(false, &[])
            .map_err(fmi("switching the FMU's log off".into()))?;
        if !categories.is_empty() {
            instance
                .set_debug_logging(true, &categories)
                .map_err(fmi("switching on its warning categories".into()))?;
        }
    }
    for s in &resolved {
        s.apply(&mut instance).map_err(fmi(format!(
            "{}: setting {} = {}",
            s.origin,
            s.name,
            s.shown()
        )))?;
    }
    instance
        .setup_experiment(None, t0, Some(t_end))
        .map_err(fmi("fmi2SetupExperiment".into()))?;
    instance
        .enter_initialization_mode()
        .map_err(fmi("entering initialization mode".into()))?;
    Ok(instance)
}

/// One empty column per connector of every component, in the SSD's order.
fn columns(parts: &[Part]) -> Vec<Column> {
    parts
        .iter()
        .flat_map(|p| {
            p.ports.iter().map(|port| Column {
                name: format!("{}.{}", p.name, port.name),
                component: p.name.clone(),
                unit: port.unit.as_ref().map(|u| u.name.clone()),
                kind: port.kind,
                values: Vec::new(),
            })
        })
        .collect()
}

/// Sets `port` of `instance` to `value` (with a Real input's first derivative `slope`).
fn set_value(
    instance: &mut Instance,
    port: &Port,
    value: f64,
    slope: Option<f64>,
) -> Result<Status, FmiError> {
    let vr = [port.vr];
    match port.ty {
        VarType::Real => instance.set_real(&vr, &[value]).and_then(|s| match slope {
            Some(d) => instance.set_real_input_derivatives(&vr, &[1], &[d]),
            None => Ok(s),
        }),
        // Integer values travel as f64, which holds every i32 exactly.
        VarType::Integer | VarType::Enumeration => {
            instance.set_integer(&vr, &[value.round() as i32])
        }
        VarType::Boolean => instance.set_boolean(&vr, &[value != 0.0]),
        VarType::String => Ok(Status::Ok),
    }
}

/// The Model Exchange settings of `config`, checked; refused when no component runs
/// Model Exchange, naming the option.
fn tolerances(config: &CosimConfig, parts: &[Part]) -> Result<Tolerances, CosimError> {
    let options = [
        ("--relative-tolerance", config.relative_tolerance),
        ("--absolute-tolerance", config.absolute_tolerance),
        ("--max-step", config.max_step),
    ];
    if !parts.iter().any(|p| p.model_exchange) {
        if let Some((option, _)) = options.iter().find(|(_, v)| v.is_some()) {
            return Err(CosimError::Config(format!(
                "{option} is for Model Exchange components (implementation=\"ModelExchange\" \
                 in the SSD); every component of this system steps its Co-Simulation interface"
            )));
        }
    }
    me::from_options(
        config.relative_tolerance,
        config.absolute_tolerance,
        config.max_step,
    )
    .map_err(CosimError::Config)
}

/// Each component's interface and why, for the summary; a Model Exchange one with its
/// solver, events and CVODE steps.
fn interfaces(master: &Master) -> Vec<String> {
    let (t0, stop) = (master.grid[0], master.grid[master.grid.len() - 1]);
    (master.parts.iter().zip(&master.steppers))
        .map(|(part, stepper)| match stepper {
            Some(stepper) => {
                let (events, steps) = stepper.counts();
                format!(
                    "component '{}': Model Exchange ({}): {}; {events} events, {steps} solver \
                     steps",
                    part.name,
                    part.why,
                    me::describe(&master.tolerances, t0, stop)
                )
            }
            None => format!(
                "component '{}': Co-Simulation ({}): the FMU's own solver",
                part.name, part.why
            ),
        })
        .collect()
}

/// The instances and the values the coupling carries.
struct Master<'f> {
    parts: &'f [Part],
    links: &'f [Link],
    /// The links into each component, in `links`' order (a search of all links for each
    /// component at every step grew with components × connections).
    into: Vec<Vec<usize>>,
    instances: Vec<Instance<'f>>,
    /// The CVODE event loop of each Model Exchange component.
    steppers: Vec<Option<Stepper<'f>>>,
    /// A Model Exchange component's inputs over the current step, and whether one of
    /// its discrete inputs changed (an input event at the step's start).
    held: Vec<(Vec<model_exchange::Held>, model_exchange::Due)>,
    tolerances: Tolerances,
    scheme: Scheme,
    grid: &'f [f64],
    /// The current value of every port, per component.
    values: Vec<Vec<f64>>,
    /// Each component's Real outputs and parameters, read in one call.
    reals: Vec<outputs::RealOutputs>,
    /// Each link's source value at the previous communication point (for extrapolation).
    previous: Vec<Option<f64>>,
    /// Each link's source value at the start of the current step.
    at_t: Vec<f64>,
    /// The communication point of `previous`.
    previous_time: Option<f64>,
    /// Each component: stepped already in the current Gauss–Seidel step (kept, not
    /// allocated at every step).
    stepped: Vec<bool>,
    time: Vec<f64>,
    columns: Vec<Column>,
    messages: Vec<FmuMessages>,
    elapsed: Duration,
    /// results.csv, taking a row at each communication point recorded.
    results: Option<report::Results>,
}

impl<'f> Master<'f> {
    /// Instantiates every component, sets its parameters and initializes the system.
    fn new(
        fmus: &'f [Fmu],
        parts: &'f [Part],
        links: &'f [Link],
        config: &CosimConfig,
        grid: &'f [f64],
    ) -> Result<Master<'f>, CosimError> {
        let tolerances = tolerances(config, parts)?;
        let t0 = grid[0];
        let t_end = *grid.last().unwrap_or(&t0);
        let mut instances = Vec::with_capacity(parts.len());
        for part in parts {
            instances.push(instantiate(&fmus[part.fmu], part, t0, t_end)?);
        }
        let messages = vec![FmuMessages::default(); parts.len()];
        let mut columns = columns(parts);
        refuse_shared_columns(&columns)?;
        // every point of the grid, which `grid` checked against the memory limit
        for column in &mut columns {
            column.values.reserve_exact(grid.len());
        }
        let mut into = vec![Vec::new(); parts.len()];
        for (l, link) in links.iter().enumerate() {
            into[link.to.0].push(l);
        }
        let mut master = Master {
            parts,
            links,
            into,
            values: parts.iter().map(|p| vec![0.0; p.ports.len()]).collect(),
            reals: parts.iter().map(outputs::RealOutputs::of).collect(),
            previous: vec![None; links.len()],
            at_t: vec![0.0; links.len()],
            previous_time: None,
            stepped: vec![false; parts.len()],
            instances,
            steppers: parts.iter().map(|_| None).collect(),
            held: vec![(Vec::new(), model_exchange::Due::default()); parts.len()],
            tolerances,
            scheme: config.scheme,
            grid,
            time: Vec::with_capacity(grid.len()),
            columns,
            messages,
            elapsed: Duration::ZERO,
            results: None,
        };
        master.initialize().map_err(|stop| match stop {
            Stop::Fatal(e) => e,
            Stop::Discarded(why) => CosimError::Config(why),
        })?;
        Ok(master)
    }

    /// Sets every input from its source until nothing changes (the coupling is acyclic,
    /// so one pass per connection suffices), then leaves Initialization Mode and records
    /// the start values.
    fn initialize(&mut self) -> Result<(), Stop> {
        let t0 = self.grid[0];
        for pass in 0..=self.links.len() {
            for c in 0..self.parts.len() {
                self.read_outputs(c, t0)?;
            }
            let mut changed = false;
            for l in 0..self.links.len() {
                let link = self.links[l];
                let value = self.source(&link);
                let (c, p) = link.to;
                if pass == 0 || self.values[c][p].to_bits() != value.to_bits() {
                    changed = true;
                    self.values[c][p] = value;
                    self.set_port(c, p, value, None, t0)?;
                }
            }
            if !changed {
                break;
            }
        }
        for c in 0..self.parts.len() {
            let part = &self.parts[c];
            let result = self.instances[c].exit_initialization_mode();
            self.collect(c, t0);
            result.map_err(|error| {
                Stop::Fatal(CosimError::Fmi {
                    component: part.name.clone(),
                    action: "exiting initialization mode".into(),
                    error,
                })
            })?;
        }
        self.start_model_exchange()?;
        let fed: HashSet<(usize, usize)> = self.links.iter().map(|l| l.to).collect();
        for c in 0..self.parts.len() {
            self.read_outputs(c, t0)?;
            self.read_unconnected_inputs(c, &fed, t0)?;
        }
        for l in 0..self.links.len() {
            let link = self.links[l];
            self.values[link.to.0][link.to.1] = self.source(&link);
        }
        self.record(t0);
        Ok(())
    }

    /// Steps from the first to the last communication point.
    fn run(&mut self, order: &[usize]) -> Result<(), Stop> {
        let started = Instant::now();
        let result = (|| {
            for k in 0..self.grid.len() - 1 {
                let (t, t_next) = (self.grid[k], self.grid[k + 1]);
                self.step(order, t, t_next)?;
                self.record(t_next);
            }
            Ok(())
        })();
        self.elapsed = started.elapsed();
        result
    }

    /// One macro step from `t` to `t_next`.
    fn step(&mut self, order: &[usize], t: f64, t_next: f64) -> Result<(), Stop> {
        let h = t_next - t;
        // The sources' values at t, for the slopes of the next step.
        let values = &self.values;
        for (slot, l) in self.at_t.iter_mut().zip(self.links) {
            *slot = l.factor * values[l.from.0][l.from.1] + l.offset;
        }
        self.stepped.fill(false);
        for &c in order {
            for i in 0..self.into[c].len() {
                let l = self.into[c][i];
                let link = self.links[l];
                let (value, slope) =
                    if self.scheme == Scheme::GaussSeidel && self.stepped[link.from.0] {
                        // The source is at t_next already: ramp from its value at t to it, or hold
                        // the new value.
                        let new = self.source(&link);
                        if link.derivative {
                            (self.at_t[l], Some((new - self.at_t[l]) / h))
                        } else {
                            (new, None)
                        }
                    } else {
                        // Extrapolated along the last step's secant (none before the first).
                        let slope = match (self.previous[l], self.previous_time) {
                            (Some(before), Some(t_before)) if link.derivative => {
                                Some((self.at_t[l] - before) / (t - t_before))
                            }
                            _ if link.derivative => Some(0.0),
                            _ => None,
                        };
                        (self.at_t[l], slope)
                    };
                self.feed(link.to, value, slope, t)?;
            }
            if self.scheme == Scheme::GaussSeidel {
                self.do_step(c, t, h)?;
                self.stepped[c] = true;
            }
        }
        if self.scheme == Scheme::Jacobi {
            for c in 0..self.parts.len() {
                self.do_step(c, t, h)?;
            }
        }
        for (previous, value) in self.previous.iter_mut().zip(&self.at_t) {
            *previous = Some(*value);
        }
        self.previous_time = Some(t);
        for l in 0..self.links.len() {
            let link = self.links[l];
            self.values[link.to.0][link.to.1] = self.source(&link);
        }
        Ok(())
    }

    /// `link`'s value: its source's current value, transformed.
    fn source(&self, link: &Link) -> f64 {
        let (c, p) = link.from;
        link.factor * self.values[c][p] + link.offset
    }

    fn do_step(&mut self, c: usize, t: f64, h: f64) -> Result<(), Stop> {
        if self.parts[c].model_exchange {
            return self.integrate(c, t, h);
        }
        let result = self.instances[c].do_step(t, h);
        self.collect(c, t + h);
        match result {
            Ok(_) => self.read_outputs(c, t + h),
            Err(error) if error.status == crate::importer::ErrorStatus::Discard => {
                Err(Stop::Discarded(format!(
                    "component '{}' discarded the step from t = {t} s (h = {h} s): {error}",
                    self.parts[c].name
                )))
            }
            Err(error) => Err(Stop::Fatal(CosimError::Fmi {
                component: self.parts[c].name.clone(),
                action: format!(
                    "{} from t = {t} s, h = {h} s",
                    self.instances[c].fmi_version().do_step()
                ),
                error,
            })),
        }
    }

    /// Reads every output and parameter port of component `c` into `values`: the Real
    /// ones in one call; if it fails, one port at a time, so that the error names the
    /// port at fault.
    fn read_outputs(&mut self, c: usize, t: f64) -> Result<(), Stop> {
        let batch = self.reals[c].read(&mut self.instances[c], &mut self.values[c]);
        if batch.is_err() {
            for i in 0..self.reals[c].ports.len() {
                let p = self.reals[c].ports[i];
                self.values[c][p] = self.get_port(c, p, t)?;
            }
        }
        for i in 0..self.reals[c].others.len() {
            let p = self.reals[c].others[i];
            self.values[c][p] = self.get_port(c, p, t)?;
        }
        self.fmi(c, batch, || {
            format!("getting the Real outputs and parameters at t = {t} s")
        })
    }

    /// Reads the inputs no connection feeds (they keep their start values); `fed` holds
    /// the ports connections end at.
    fn read_unconnected_inputs(
        &mut self,
        c: usize,
        fed: &HashSet<(usize, usize)>,
        t: f64,
    ) -> Result<(), Stop> {
        for p in 0..self.parts[c].ports.len() {
            if self.parts[c].ports[p].kind == ConnectorKind::Input && !fed.contains(&(c, p)) {
                self.values[c][p] = self.get_port(c, p, t)?;
            }
        }
        Ok(())
    }

    fn get_port(&mut self, c: usize, p: usize, t: f64) -> Result<f64, Stop> {
        let port = &self.parts[c].ports[p];
        let instance = &mut self.instances[c];
        let vr = [port.vr];
        let result = match port.ty {
            VarType::Real => {
                let mut v = [0.0];
                instance.get_real(&vr, &mut v).map(|_| v[0])
            }
            VarType::Integer | VarType::Enumeration => {
                let mut v = [0];
                instance.get_integer(&vr, &mut v).map(|_| f64::from(v[0]))
            }
            VarType::Boolean => {
                let mut v = [false];
                instance
                    .get_boolean(&vr, &mut v)
                    .map(|_| if v[0] { 1.0 } else { 0.0 })
            }
            VarType::String => Ok(0.0),
        };
        self.fmi(c, result, || format!("getting {} at t = {t} s", port.name))
    }

    fn set_port(
        &mut self,
        c: usize,
        p: usize,
        value: f64,
        slope: Option<f64>,
        t: f64,
    ) -> Result<(), Stop> {
        let port = &self.parts[c].ports[p];
        let result = set_value(&mut self.instances[c], port, value, slope);
        self.fmi(c, result, || {
            format!("setting {} = {value} at t = {t} s", port.name)
        })
        .map(|_| ())
    }

    /// Maps an FMI error of component `c` to a fatal stop, keeping its messages.
    fn fmi<T>(
        &mut self,
        c: usize,
        result: Result<T, FmiError>,
        action: impl FnOnce() -> String,
    ) -> Result<T, Stop> {
        result.map_err(|error| {
            Stop::Fatal(CosimError::Fmi {
                component: self.parts[c].name.clone(),
                action: action(),
                error,
            })
        })
    }

    fn collect(&mut self, c: usize, t: f64) {
        self.messages[c].collect(&self.instances[c], t);
    }

    /// Streams the points recorded so far, and every later one, into `results`.
    fn stream(&mut self, mut results: report::Results) {
        for (i, t) in self.time.iter().enumerate() {
            results.row(std::iter::once(*t).chain(self.columns.iter().map(|c| c.values[i])));
        }
        self.results = Some(results);
    }

    /// Appends the values at `t` to the columns, and its row to results.csv.
    fn record(&mut self, t: f64) {
        self.time.push(t);
        let mut column = 0;
        for values in &self.values {
            for v in values {
                self.columns[column].values.push(*v);
                column += 1;
            }
        }
        if let Some(results) = &mut self.results {
            let time = std::slice::from_ref(&t);
            results.row_of(std::iter::once(time).chain(self.values.iter().map(Vec::as_slice)));
        }
    }
}

impl Drop for Master<'_> {
    fn drop(&mut self) {
        for instance in &mut self.instances {
            let _ = instance.terminate();
        }
    }
}
