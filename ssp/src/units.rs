//! Units as SSP 1.0 (`ssc:Unit`/`ssc:BaseUnit`) and FMI 2.0 (`UnitDefinitions`) define
//! them: SI base-unit exponents (kg m s A K mol cd rad), and value_SI = factor·value +
//! offset. Two units convert into each other when their exponents are equal.

use super::namespace::SSC;
use super::xml::Element;
use super::SspError;
use std::fmt;

/// The base units, in the order of [`BaseUnit::exponents`].
const BASE: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A unit's definition: exponents of the SI base units and value_SI = factor·value + offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    /// kg, m, s, A, K, mol, cd, rad.
    pub exponents: [i32; 8],
    /// `@factor` (default 1).
    pub factor: f64,
    /// `@offset` (default 0).
    pub offset: f64,
}

impl fmt::Display for BaseUnit {
    /// `kg=1 m=1 s=-2`, or `dimensionless`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = BASE
            .iter()
            .zip(self.exponents)
            .filter(|(_, e)| *e != 0)
            .map(|(b, e)| format!("{b}={e}"))
            .collect();
        if parts.is_empty() {
            write!(f, "dimensionless")
        } else {
            write!(f, "{}", parts.join(" "))
        }
    }
}

/// A unit by name, with its definition when the file declaring it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The name (`unit="…"`).
    pub name: String,
    /// Its `BaseUnit`, `None` when no definition of the name was found.
    pub base: Option<BaseUnit>,
}

impl Unit {
    /// `mm (m=1, factor 0.001)`, for messages.
    pub fn described(&self) -> String {
        match &self.base {
            None => format!("{} (no definition)", self.name),
            Some(b) if b.factor == 1.0 && b.offset == 0.0 => format!("{} ({b})", self.name),
            Some(b) if b.offset == 0.0 => format!("{} ({b}, factor {})", self.name, b.factor),
            Some(b) => format!(
                "{} ({b}, factor {}, offset {})",
                self.name, b.factor, b.offset
            ),
        }
    }
}

/// A linear map between two units: to = factor·from + offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conversion {
    /// The factor.
    pub factor: f64,
    /// The offset.
    pub offset: f64,
}

impl Conversion {
    /// The identity.
    pub const NONE: Conversion = Conversion {
        factor: 1.0,
        offset: 0.0,
    };

    /// `value` converted.
    pub fn apply(self, value: f64) -> f64 {
        self.factor * value + self.offset
    }

    /// `self` after `first`.
    pub fn after(self, first: Conversion) -> Conversion {
        Conversion {
            factor: self.factor * first.factor,
            offset: self.factor * first.offset + self.offset,
        }
    }

    /// Whether it changes values.
    pub fn is_identity(self) -> bool {
        self == Conversion::NONE
    }
}

/// How a value in `from` is written in `to`: equal names need no definition; otherwise
/// both must be defined with equal exponents. The error says why not, naming both units.
pub fn conversion(from: &Unit, to: &Unit) -> Result<Conversion, String> {
    if from.name == to.name {
        return Ok(Conversion::NONE);
    }
    let (Some(a), Some(b)) = (&from.base, &to.base) else {
        let undefined: Vec<&str> = [from, to]
            .iter()
            .filter(|u| u.base.is_none())
            .map(|u| u.name.as_str())
            .collect();
        return Err(format!(
            "{} and {} differ, and {} has no definition (no <ssc:Unit> or FMI <Unit> with a \
             <BaseUnit> of that name), so they cannot be converted",
            from.described(),
            to.described(),
            undefined.join(" and ")
        ));
    };
    if a.exponents != b.exponents {
        return Err(format!(
            "{} and {} are not commensurable (their base-unit exponents differ)",
            from.described(),
            to.described()
        ));
    }
    // SI = f_a·x + o_a = f_b·y + o_b.
    Ok(Conversion {
        factor: a.factor / b.factor,
        offset: (a.offset - b.offset) / b.factor,
    })
}

/// The `ssc:Unit`s of a `Units` element (of an SSD or an `.ssv`), refusing a name declared
/// twice and bad attributes.
pub(super) fn read_units(units: &Element, file: &str) -> Result<Vec<Unit>, SspError> {
    let mut read: Vec<Unit> = Vec::new();
    for u in units.children(SSC, "Unit") {
        let at = |message: String| SspError::at(file, u.line, message);
        let name = super::xml::required(u, "name", file)?.to_owned();
        if read.iter().any(|r| r.name == name) {
            return Err(at(format!(
                "<{} name=\"{name}\">: a second unit of that name",
                u.written
            )));
        }
        let Some(base) = u.child(SSC, "BaseUnit") else {
            return Err(at(format!(
                "<{} name=\"{name}\">: no <ssc:BaseUnit>",
                u.written
            )));
        };
        let mut exponents = [0; 8];
        for (e, b) in exponents.iter_mut().zip(BASE) {
            if let Some(text) = base.attribute(b) {
                *e = text.trim().parse().map_err(|_| {
                    SspError::at(
                        file,
                        base.line,
                        format!(
                            "<{}> of unit '{name}': {b}=\"{text}\" is not an integer",
                            base.written
                        ),
                    )
                })?;
            }
        }
        let factor = super::xml::optional_real(base, "factor", file)?.unwrap_or(1.0);
        let offset = super::xml::optional_real(base, "offset", file)?.unwrap_or(0.0);
        if !(factor.is_finite() && factor != 0.0 && offset.is_finite()) {
            return Err(SspError::at(
                file,
                base.line,
                format!(
                    "<{}> of unit '{name}': factor {factor}, offset {offset}: the factor must \
                     be finite and not 0, the offset finite",
                    base.written
                ),
            ));
        }
        read.push(Unit {
            name,
            base: Some(BaseUnit {
                exponents,
                factor,
                offset,
            }),
        });
    }
    Ok(read)
}

/// The unit `name` as `units` define it (`base` is `None` when they do not).
pub fn lookup(name: &str, units: &[Unit]) -> Unit {
    units
        .iter()
        .find(|u| u.name == name)
        .cloned()
        .unwrap_or_else(|| Unit {
            name: name.to_owned(),
            base: None,
        })
}

/// The unit of an FMU's Real variable, with its `UnitDefinitions` entry (a `Unit` without
/// `BaseUnit` has no definition to convert by).
pub fn of_variable(
    description: &model_description::ModelDescription,
    variable: &model_description::ScalarVariable,
) -> Option<Unit> {
    let name = description.unit_of(variable)?;
    let base = description
        .unit_definitions
        .iter()
        .flat_map(|d| &d.units)
        .find(|u| u.name == name)
        .and_then(|u| u.base_unit.as_ref())
        .map(|b| BaseUnit {
            exponents: [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad].map(|e| e.unwrap_or(0)),
            factor: b.factor.unwrap_or(1.0),
            offset: b.offset.unwrap_or(0.0),
        });
    Some(Unit {
        name: name.to_owned(),
        base,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(name: &str, exponents: [i32; 8], factor: f64, offset: f64) -> Unit {
        Unit {
            name: name.into(),
            base: Some(BaseUnit {
                exponents,
                factor,
                offset,
            }),
        }
    }

    const LENGTH: [i32; 8] = [0, 1, 0, 0, 0, 0, 0, 0];
    const TEMPERATURE: [i32; 8] = [0, 0, 0, 0, 1, 0, 0, 0];

    #[test]
    fn converts_through_si() {
        let mm = unit("mm", LENGTH, 1e-3, 0.0);
        let m = unit("m", LENGTH, 1.0, 0.0);
        assert_eq!(conversion(&mm, &m).unwrap().apply(50.0), 0.05);
        assert_eq!(conversion(&m, &mm).unwrap().apply(0.05), 50.0);
        // degC → degF: F = 1.8·C + 32.
        let c = unit("degC", TEMPERATURE, 1.0, 273.15);
        let f = unit("degF", TEMPERATURE, 5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0);
        let to_f = conversion(&c, &f).unwrap();
        assert!((to_f.apply(100.0) - 212.0).abs() < 1e-12);
        assert!((to_f.apply(-40.0) + 40.0).abs() < 1e-12);
    }

    #[test]
    fn refuses_what_cannot_convert() {
        let m = unit("m", LENGTH, 1.0, 0.0);
        let n = unit("N", [1, 1, -2, 0, 0, 0, 0, 0], 1.0, 0.0);
        let e = conversion(&n, &m).unwrap_err();
        assert_eq!(
            e,
            "N (kg=1 m=1 s=-2) and m (m=1) are not commensurable (their base-unit exponents \
             differ)"
        );
        let inch = Unit {
            name: "inch".into(),
            base: None,
        };
        let e = conversion(&inch, &m).unwrap_err();
        assert!(e.contains("inch has no definition"), "{e}");
        // The same name needs no definition.
        assert_eq!(conversion(&inch, &inch.clone()), Ok(Conversion::NONE));
    }
}
