//! Parameters and start values given as `name=value` (`--set`, a start-values file, or
//! built in), resolved against the FMU's model description: Real and Integer values as
//! numbers, Enumeration values by item name (from the FMU's TypeDefinitions) or number,
//! Boolean as `true`/`false`, String as text.

use crate::setup::SetupError;
use crate::{FmiError, Fmu, Instance, Status};
use harness_base::assignments::{read_assignments, split_assignment, unquoted};
use harness_base::names::close_names;
use model_description::{
    Causality, ModelDescription, ScalarVariable, SimpleTypeKind, Variability, VariableKind,
};
use std::path::Path;

/// One `name=value` assignment, the value still as text.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The FMU variable.
    pub name: String,
    /// The value as written (an Enumeration item name, a number, `true`, …).
    pub value: String,
    /// Where it was given, for errors: `--set name=value`, `file:line`, or `built-in`.
    pub origin: String,
}

/// A [`Setting`] checked against the FMU: the value reference and the typed value.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedSetting {
    /// The FMU variable.
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// The typed value.
    pub value: Value,
    /// The Enumeration item's name, for Enumerations.
    pub item: Option<String>,
    /// Where it was given.
    pub origin: String,
}

impl ResolvedSetting {
    /// Sets the value in `instance` (`fmi2SetReal`, `fmi2SetInteger`, …).
    pub fn apply(&self, instance: &mut Instance) -> Result<Status, FmiError> {
        match &self.value {
            Value::Real(v) => instance.set_real(&[self.vr], &[*v]),
            Value::Integer(v) => instance.set_integer(&[self.vr], &[*v]),
            Value::Boolean(v) => instance.set_boolean(&[self.vr], &[*v]),
            Value::String(v) => instance.set_string(&[self.vr], &[v.as_str()]),
        }
    }

    /// `value`, or `item (value)` for an Enumeration.
    pub fn shown(&self) -> String {
        match &self.item {
            Some(item) => format!("{item} ({})", self.value.to_text()),
            None => self.value.to_text(),
        }
    }
}

/// A value of one of the FMI 2.0 types.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `fmi2SetReal`.
    Real(f64),
    /// `fmi2SetInteger` (also Enumerations).
    Integer(i32),
    /// `fmi2SetBoolean`.
    Boolean(bool),
    /// `fmi2SetString`.
    String(String),
}

impl Value {
    /// The value as fmpy's `--start-values` takes it.
    pub fn to_text(&self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
            Value::String(v) => v.clone(),
        }
    }
}

impl Setting {
    /// `name=value` as given on the command line (`--set`).
    pub fn parse(text: &str) -> Result<Setting, SetupError> {
        Setting::parse_at(text, format!("--set {text}"))
    }

    /// `name=value` (or `name = value`, either side optionally in double quotes),
    /// `origin` naming where it was written.
    pub fn parse_at(text: &str, origin: String) -> Result<Setting, SetupError> {
        match split_assignment(text) {
            Ok((name, value)) => Ok(Setting {
                name: name.to_owned(),
                value: unquoted(value).to_owned(),
                origin,
            }),
            Err(message) => Err(SetupError::Setting { origin, message }),
        }
    }

    /// A built-in setting (`origin` names where the value comes from).
    pub fn new(name: &str, value: impl ToString, origin: &str) -> Setting {
        Setting {
            name: name.to_owned(),
            value: value.to_string(),
            origin: origin.to_owned(),
        }
    }

    /// A built-in Real setting, written so that it reads back to the same `f64`.
    pub fn real(name: &str, value: f64, origin: &str) -> Setting {
        Setting::new(name, format!("{value:?}"), origin)
    }

    /// Reads a start-values file: one `name = value` per line (the same as `--set`),
    /// blank lines and `#` comments ignored, each name once. So `foot.mass = 1.5131`
    /// and `drive = "inverseDynamics"` lines read as they would in TOML. The file
    /// format and its reader are `harness fit`'s ([`read_assignments`]).
    pub fn read_file(path: &Path) -> Result<Vec<Setting>, SetupError> {
        let assignments = read_assignments(path).map_err(|e| SetupError::Setting {
            origin: e.origin,
            message: e.message,
        })?;
        Ok(assignments
            .into_iter()
            .map(|a| Setting {
                value: unquoted(&a.value).to_owned(),
                origin: format!("{}:{}", path.display(), a.line),
                name: a.name,
            })
            .collect())
    }

    /// Checks the setting against `fmu`'s model description and types its value.
    pub fn resolve(&self, fmu: &Fmu) -> Result<ResolvedSetting, SetupError> {
        let error = |message: String| SetupError::Setting {
            origin: self.origin.clone(),
            message,
        };
        let description = fmu.description();
        let variable = self.settable_variable(description).map_err(error)?;
        let (value, item) = self.typed_value(description, variable).map_err(error)?;
        Ok(ResolvedSetting {
            name: self.name.clone(),
            vr: variable.value_reference,
            value,
            item,
            origin: self.origin.clone(),
        })
    }

    /// The variable named, when it is a parameter or an input and not a constant.
    fn settable_variable<'d>(
        &self,
        description: &'d ModelDescription,
    ) -> Result<&'d ScalarVariable, String> {
        let Some(variable) = description.variable(&self.name) else {
            let close = close_names(&self.name, description.variables().iter().map(|v| &*v.name));
            let mut message = format!("the FMU has no variable '{}'", self.name);
            if !close.is_empty() {
                message += &format!("; close names: {}", close.join(", "));
            }
            return Err(message);
        };
        let causality = variable.causality.unwrap_or_default();
        if !matches!(causality, Causality::Parameter | Causality::Input) {
            return Err(format!(
                "'{}' is {} variable; only parameters and inputs can be set",
                self.name,
                match causality {
                    Causality::Output => "an output",
                    Causality::CalculatedParameter => "a calculated parameter",
                    Causality::Independent => "the independent",
                    _ => "a local",
                }
            ));
        }
        if variable.variability == Some(Variability::Constant) {
            return Err(format!("'{}' is a constant", self.name));
        }
        let vr = variable.value_reference;
        if description.is_structural_parameter(vr) {
            return Err(format!(
                "'{}' is an FMI 3.0 structural parameter (an array size): changing it needs \
                 Configuration Mode, which the harness does not enter; the arrays keep the \
                 sizes its start gives",
                self.name
            ));
        }
        if description.shape(vr).is_some() {
            return Err(format!(
                "'{}' is an array of {} values: a setting gives one value, and the harness \
                 sets no array from one",
                self.name,
                description.elements(vr)
            ));
        }
        Ok(variable)
    }

    /// The value as `variable`'s type, and an Enumeration's item name.
    fn typed_value(
        &self,
        description: &ModelDescription,
        variable: &ScalarVariable,
    ) -> Result<(Value, Option<String>), String> {
        let text = self.value.as_str();
        let value = match &variable.kind {
            VariableKind::Real(_) => match text.parse::<f64>() {
                Ok(v) => Value::Real(v),
                Err(_) => {
                    return Err(format!(
                        "'{text}' is not a number ('{}' is Real)",
                        self.name
                    ))
                }
            },
            VariableKind::Integer(_) => match text.parse::<i32>() {
                Ok(v) => Value::Integer(v),
                Err(_) => {
                    return Err(format!(
                        "'{text}' is not an integer ('{}' is Integer)",
                        self.name
                    ))
                }
            },
            VariableKind::Boolean(_) => match text {
                "true" | "1" => Value::Boolean(true),
                "false" | "0" => Value::Boolean(false),
                _ => return Err(format!("'{text}' is not true or false")),
            },
            VariableKind::String(_) => Value::String(text.to_owned()),
            VariableKind::Enumeration(e) => {
                let items = enumeration_items(description, &e.declared_type);
                let Some(v) = enumeration_value(&items, text) else {
                    return Err(self.not_an_item(&e.declared_type, &items));
                };
                let item = items.iter().find(|(_, i)| *i == v).map(|(n, _)| n.clone());
                return Ok((Value::Integer(v), item));
            }
        };
        Ok((value, None))
    }

    /// Why the value is no item of the Enumeration type `declared_type`: close names,
    /// and the items (the first ten of more than twelve).
    fn not_an_item(&self, declared_type: &str, items: &[(String, i32)]) -> String {
        let text = self.value.as_str();
        let names: Vec<&str> = items.iter().map(|(n, _)| n.as_str()).collect();
        let close = close_names(text, names.iter().copied());
        let mut message = format!("'{text}' is not an item of {} ({declared_type})", self.name);
        if !close.is_empty() {
            message += &format!("; did you mean {}?", close.join(" or "));
        }
        if names.len() <= 12 {
            message += &format!("; items: {}", names.join(", "));
        } else {
            message += &format!(
                "; items: {}, … ({} in all)",
                names[..10].join(", "),
                names.len()
            );
        }
        message
    }
}

/// The items (name, value) of the Enumeration type `type_name`, in declaration order.
pub fn enumeration_items(description: &ModelDescription, type_name: &str) -> Vec<(String, i32)> {
    description
        .type_definitions
        .iter()
        .flat_map(|t| &t.simple_types)
        .filter(|t| t.name == type_name)
        .find_map(|t| match &t.kind {
            SimpleTypeKind::Enumeration(e) => {
                Some(e.items.iter().map(|i| (i.name.clone(), i.value)).collect())
            }
            _ => None,
        })
        .unwrap_or_default()
}

/// The value of item `text` (its exact name, a unique case-insensitive match, or its
/// number).
fn enumeration_value(items: &[(String, i32)], text: &str) -> Option<i32> {
    if let Some((_, v)) = items.iter().find(|(n, _)| n == text) {
        return Some(*v);
    }
    let folded: Vec<&(String, i32)> = items
        .iter()
        .filter(|(n, _)| n.eq_ignore_ascii_case(text))
        .collect();
    if let [(_, v)] = folded.as_slice() {
        return Some(*v);
    }
    let number = text.parse::<i32>().ok()?;
    items.iter().any(|(_, v)| *v == number).then_some(number)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_name_value_forms() {
        let s = Setting::parse("foot.mass=1.5").unwrap();
        assert_eq!((s.name.as_str(), s.value.as_str()), ("foot.mass", "1.5"));
        assert_eq!(s.origin, "--set foot.mass=1.5");
        let s = Setting::parse_at(r#""drive" = "inverseDynamics""#, "f:3".into()).unwrap();
        assert_eq!(
            (s.name.as_str(), s.value.as_str()),
            ("drive", "inverseDynamics")
        );
        assert!(Setting::parse("foot.mass").is_err());
        assert!(Setting::parse("=1").is_err());
        let real = Setting::real("x", 0.1 + 0.2, "built-in");
        assert_eq!(real.value.parse::<f64>().unwrap(), 0.1 + 0.2);
    }

    #[test]
    fn enumeration_values_by_name_or_number() {
        let items = vec![("force".to_string(), 1), ("length".to_string(), 2)];
        assert_eq!(enumeration_value(&items, "length"), Some(2));
        assert_eq!(enumeration_value(&items, "Length"), Some(2));
        assert_eq!(enumeration_value(&items, "1"), Some(1));
        assert_eq!(enumeration_value(&items, "3"), None);
        assert_eq!(enumeration_value(&items, "torque"), None);
    }
}
