//! The types an FMU's variable table is written in: one declaration per variable
//! (name, value reference, type, causality, variability, unit, start, description),
//! its units and enumerations, its continuous states and event indicators.
//!
//! An FMU crate declares one [`Description`] with these types; `fmi2::build`
//! (the `build` feature, for the crate's `build.rs`) writes `modelDescription.xml`,
//! the value-reference constants and the access table from it, and the FMI layer
//! checks every access against it. Nothing here knows any particular model.

/// How a variable is computed and seen from outside (FMI 2.0 `causality`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    /// Computed by the model from the parameters (and, at
    /// fmi2ExitInitializationMode, the inputs), read-only: no start value.
    CalculatedParameter,
    Input,
    Output,
}

impl Causality {
    /// The attribute's value in modelDescription.xml (the same in FMI 2.0 and 3.0).
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// When a variable may change (FMI 2.0 `variability`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Set before `fmi2ExitInitializationMode`, constant afterwards.
    Fixed,
    /// Changes at any time.
    Continuous,
}

impl Variability {
    /// The attribute's value in modelDescription.xml (the same in FMI 2.0 and 3.0).
    pub fn name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Continuous => "continuous",
        }
    }
}

/// The type of a variable and its type-specific attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    Real {
        /// SI unit (a name from [`Description::units`]); `None` for dimensionless counts.
        unit: Option<&'static str>,
        /// The unit tools show by default (a display unit of `unit`).
        display_unit: Option<&'static str>,
        /// Start value; `None` for outputs, which are calculated.
        start: Option<f64>,
        min: Option<f64>,
        max: Option<f64>,
        /// Typical magnitude (`nominal`): the scale of a continuous state for a solver.
        nominal: Option<f64>,
    },
    Integer {
        start: i32,
        min: i32,
        max: i32,
    },
    /// An Enumeration of the simple type `type_name`, accessed with fmi2Get/SetInteger.
    Enumeration {
        type_name: &'static str,
        start: i32,
    },
}

impl Kind {
    /// An Enumeration of the type `type_name` of `enumerations`, starting at
    /// the item called `start`: the start value by name, resolved when the
    /// table is compiled (an unknown type or item fails the build).
    pub const fn enumeration(
        enumerations: &[Enumeration],
        type_name: &'static str,
        start: &str,
    ) -> Kind {
        let mut i = 0;
        while i < enumerations.len() {
            if same(enumerations[i].name, type_name) {
                let items = enumerations[i].items;
                let mut k = 0;
                while k < items.len() {
                    if same(items[k].0, start) {
                        return Kind::Enumeration {
                            type_name,
                            start: k as i32 + 1,
                        };
                    }
                    k += 1;
                }
                panic!("Kind::enumeration: the enumeration has no such item");
            }
            i += 1;
        }
        panic!("Kind::enumeration: no such enumeration");
    }
}

/// `a == b`, in a `const fn`.
const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// One model variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// Structured name (`variableNamingConvention="structured"`).
    pub name: &'static str,
    pub vr: u32,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub description: &'static str,
}

/// A display unit: value_display = factor · value_SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
}

/// A unit and its SI base-unit exponents (kg, m, s, rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
    pub display_units: &'static [DisplayUnit],
}

/// An Enumeration type; items are numbered 1, 2, … in order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Enumeration {
    pub name: &'static str,
    pub description: &'static str,
    /// (item name, description)
    pub items: &'static [(&'static str, &'static str)],
}

impl Enumeration {
    /// The name of item `value` (numbered from 1).
    pub fn item(&self, value: i32) -> Option<&'static str> {
        let index = usize::try_from(value.checked_sub(1)?).ok()?;
        self.items.get(index).map(|(name, _)| *name)
    }

    /// "1 force, 2 length, …": every item with its value, for messages and documentation.
    pub fn item_list(&self) -> String {
        let items: Vec<String> = self
            .items
            .iter()
            .enumerate()
            .map(|(i, (name, _))| format!("{} {name}", i + 1))
            .collect();
        items.join(", ")
    }
}

/// A continuous state (Model Exchange) and the variable that is its time derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousState {
    /// Name of the state variable (a Real with a `nominal`).
    pub state: &'static str,
    /// Name of its derivative (a Real output or local).
    pub derivative: &'static str,
}

/// An event indicator (Model Exchange): a function of the states and inputs whose
/// sign changes exactly where the model's equations are not smooth, so that a
/// solver can locate that point. FMI 2.0 declares only their number; the
/// documentation and the model's code are written from this.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventIndicator {
    pub name: &'static str,
    pub description: &'static str,
}

/// Which of an output's or derivative's inputs and states it depends on
/// (`ModelStructure`): the union over every value of the fixed parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dependency {
    /// An output or a state derivative.
    pub unknown: &'static str,
    /// The inputs and continuous states it depends on, by name.
    pub knowns: &'static [&'static str],
}

/// What a Co-Simulation implementation offers beyond what the layer always does
/// (variable step size, FMU state get/set/serialize).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoSimulation {
    /// The model uses `fmi2SetRealInputDerivatives` (first order) over a step.
    pub can_interpolate_inputs: bool,
}

/// What a Model Exchange implementation offers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelExchange {
    /// The model does nothing in `fmi2CompletedIntegratorStep`, so a solver may skip it.
    pub completed_integrator_step_not_needed: bool,
    /// Between the instants the master sets them, the continuous inputs go on
    /// linearly from their last two values (see `input_tracks`).
    pub continues_inputs: bool,
}

/// Default experiment: start, stop, communication step or output interval (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Everything `modelDescription.xml` says of an FMU, as one constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Description {
    pub model_name: &'static str,
    /// The shared library's base name, shared by both interfaces.
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub license: &'static str,
    pub default_experiment: DefaultExperiment,
    pub model_exchange: Option<ModelExchange>,
    pub co_simulation: Option<CoSimulation>,
    pub units: &'static [Unit],
    pub enumerations: &'static [Enumeration],
    /// Every variable, in the order of `modelDescription.xml`.
    pub variables: &'static [Variable],
    pub continuous_states: &'static [ContinuousState],
    pub event_indicators: &'static [EventIndicator],
    /// The dependencies of every output and derivative (`ModelStructure`).
    pub dependencies: &'static [Dependency],
}

impl Description {
    /// The variable called `name`, if any.
    pub fn by_name(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The continuous state whose derivative is the variable called `derivative`, if any.
    pub fn state_of(&self, derivative: &str) -> Option<&'static Variable> {
        let s = self
            .continuous_states
            .iter()
            .find(|s| s.derivative == derivative)?;
        self.by_name(s.state)
    }

    /// The Enumeration type called `name`, if any.
    pub fn enumeration(&self, name: &str) -> Option<&'static Enumeration> {
        self.enumerations.iter().find(|e| e.name == name)
    }

    /// Checks the table's own consistency: unique names and value references,
    /// known units and display units, known enumerations, starts inside their
    /// ranges, states with a nominal and a derivative, dependencies on inputs
    /// and states only. Every problem, each naming the variable.
    pub fn check(&self) -> Result<(), Vec<String>> {
        let mut problems = Vec::new();
        for (i, v) in self.variables.iter().enumerate() {
            if self.variables[..i].iter().any(|w| w.name == v.name) {
                problems.push(format!("variable name {} is declared twice", v.name));
            }
            if let Some(w) = self.variables[..i].iter().find(|w| w.vr == v.vr) {
                problems.push(format!(
                    "value reference {} is used by both {} and {}",
                    v.vr, w.name, v.name
                ));
            }
            problems.extend(self.check_variable(v));
        }
        for s in self.continuous_states {
            match self.by_name(s.state) {
                Some(Variable {
                    kind:
                        Kind::Real {
                            nominal: Some(n), ..
                        },
                    ..
                }) if n.is_finite() && *n > 0.0 => {}
                _ => problems.push(format!(
                    "continuous state {}: no such Real variable with a finite nominal > 0",
                    s.state
                )),
            }
            if !matches!(
                self.by_name(s.derivative),
                Some(Variable {
                    kind: Kind::Real { .. },
                    ..
                })
            ) {
                problems.push(format!(
                    "derivative {} of state {}: no such Real variable",
                    s.derivative, s.state
                ));
            }
        }
        for d in self.dependencies {
            let is_unknown = self
                .by_name(d.unknown)
                .is_some_and(|v| v.causality == Causality::Output)
                || self
                    .continuous_states
                    .iter()
                    .any(|s| s.derivative == d.unknown);
            if !is_unknown {
                problems.push(format!(
                    "dependencies of {}: it is neither an output nor a state derivative",
                    d.unknown
                ));
            }
            for k in d.knowns {
                let is_known = self
                    .by_name(k)
                    .is_some_and(|v| v.causality == Causality::Input)
                    || self.continuous_states.iter().any(|s| s.state == *k);
                if !is_known {
                    problems.push(format!(
                        "{} depends on {k}, which is neither an input nor a continuous state",
                        d.unknown
                    ));
                }
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }

    fn check_variable(&self, v: &Variable) -> Vec<String> {
        let mut problems = Vec::new();
        match v.kind {
            Kind::Real {
                unit,
                display_unit,
                start,
                min,
                max,
                ..
            } => {
                if let Some(unit) = unit {
                    match self.units.iter().find(|u| u.name == unit) {
                        None => problems.push(format!("{}: unknown unit {unit}", v.name)),
                        Some(u) => {
                            if let Some(d) = display_unit {
                                if !u.display_units.iter().any(|du| du.name == d) {
                                    problems.push(format!(
                                        "{}: unit {unit} has no display unit {d}",
                                        v.name
                                    ));
                                }
                            }
                        }
                    }
                }
                match (v.causality, start) {
                    (Causality::Output | Causality::CalculatedParameter, Some(_)) => problems.push(
                        format!("{}: a calculated variable has no start value", v.name),
                    ),
                    (Causality::Parameter | Causality::Input, None) => {
                        problems.push(format!("{}: a start value is needed", v.name))
                    }
                    _ => {}
                }
                if let Some(s) = start {
                    if min.is_some_and(|m| s < m) || max.is_some_and(|m| s > m) || !s.is_finite() {
                        problems.push(format!("{}: start {s} is outside its range", v.name));
                    }
                }
            }
            Kind::Integer { start, min, max } => {
                if !(min..=max).contains(&start) {
                    problems.push(format!("{}: start {start} is outside {min}..{max}", v.name));
                }
            }
            Kind::Enumeration { type_name, start } => match self.enumeration(type_name) {
                None => problems.push(format!("{}: unknown enumeration {type_name}", v.name)),
                Some(e) if e.item(start).is_none() => problems.push(format!(
                    "{}: start {start} is not an item of {type_name}",
                    v.name
                )),
                Some(_) => {}
            },
        }
        problems
    }
}
