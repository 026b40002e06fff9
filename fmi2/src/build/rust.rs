//! `fmi2_generated.rs`: what the FMU crate needs from its table at compile
//! time, as Rust source.

use super::constant_name;
use crate::table::{Causality, Description, Enumeration, Kind, Variable};
use std::fmt::Write as _;

/// The group a variable's slot counts in: variables of the same causality and
/// access, in table order.
fn group(v: &Variable) -> &'static str {
    match (v.causality, v.kind) {
        (_, Kind::Integer { .. } | Kind::Enumeration { .. }) => "integer",
        (Causality::Parameter | Causality::CalculatedParameter, _) => "parameter",
        (Causality::Input, _) => "input",
        (Causality::Output, _) => "output",
    }
}

const GROUPS: [(&str, &str); 4] = [
    ("parameter", "Real parameters"),
    ("input", "Real inputs"),
    ("output", "Real outputs"),
    ("integer", "Integer and Enumeration variables"),
];

/// The slot of every variable (its position in its [`group`]).
fn slots(table: &Description) -> Vec<u16> {
    table
        .variables
        .iter()
        .enumerate()
        .map(|(i, v)| {
            table.variables[..i]
                .iter()
                .filter(|w| group(w) == group(v))
                .count() as u16
        })
        .collect()
}

fn literal_str(s: &str) -> String {
    format!("{s:?}")
}

fn option_f64(x: Option<f64>) -> String {
    match x {
        Some(v) => format!("Some({v:?})"),
        None => "None".into(),
    }
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "fmi2::table::Causality::Parameter",
        Causality::CalculatedParameter => "fmi2::table::Causality::CalculatedParameter",
        Causality::Input => "fmi2::table::Causality::Input",
        Causality::Output => "fmi2::table::Causality::Output",
    }
}

fn variability(v: crate::table::Variability) -> &'static str {
    match v {
        crate::table::Variability::Fixed => "fmi2::table::Variability::Fixed",
        crate::table::Variability::Continuous => "fmi2::table::Variability::Continuous",
    }
}

fn enumeration(e: &Enumeration) -> String {
    let mut s = format!(
        "    fmi2::table::Enumeration {{\n        name: {},\n        description: {},\n        items: &[\n",
        literal_str(e.name),
        literal_str(e.description)
    );
    for (name, description) in e.items {
        let _ = writeln!(
            s,
            "            ({}, {}),",
            literal_str(name),
            literal_str(description)
        );
    }
    s.push_str("        ],\n    },\n");
    s
}

/// `inverseDynamics` → `InverseDynamics`, `V1_right_dorsiflexion` →
/// `V1RightDorsiflexion`: an enumeration or item name as a Rust type or variant.
pub fn camel_case(name: &str) -> String {
    let mut s = String::new();
    for part in name.split(|c: char| !c.is_ascii_alphanumeric()) {
        let mut chars = part.chars();
        if let Some(first) = chars.next() {
            s.push(first.to_ascii_uppercase());
            s.extend(chars);
        }
    }
    s
}

/// One line of documentation text (descriptions are meant as one line).
fn doc(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `e` as a Rust enum whose discriminants are the item values, with its item
/// names and `TryFrom<i32>` (the layer's checks name a bad value first; this
/// is the model's conversion of a checked one).
fn enumeration_enum(e: &Enumeration) -> Result<String, String> {
    let type_name = camel_case(e.name);
    if !type_name.starts_with(|c: char| c.is_ascii_alphabetic()) || type_name == "Self" {
        return Err(format!(
            "enumeration '{}' cannot be named in Rust ('{type_name}')",
            e.name
        ));
    }
    let mut variants: Vec<String> = Vec::new();
    for (item, _) in e.items {
        let variant = camel_case(item);
        if !variant.starts_with(|c: char| c.is_ascii_alphabetic()) || variant == "Self" {
            return Err(format!(
                "enumeration {}: item '{item}' cannot be a Rust variant ('{variant}')",
                e.name
            ));
        }
        if variants.contains(&variant) {
            return Err(format!(
                "enumeration {}: item '{item}' gives the variant {variant} twice",
                e.name
            ));
        }
        variants.push(variant);
    }
    let mut s = format!(
        "    /// `{}`: {}\n    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]\n    #[repr(i32)]\n    pub enum {type_name} {{\n",
        e.name,
        doc(e.description)
    );
    for (value, ((item, description), variant)) in (1..).zip(e.items.iter().zip(&variants)) {
        let _ = writeln!(
            s,
            "        /// `{item}`: {}\n        {variant} = {value},",
            doc(description)
        );
    }
    let _ = writeln!(
        s,
        "    }}\n\n    impl {type_name} {{\n        /// Every item, in the order of their values.\n        pub const ALL: [{type_name}; {}] = [{}];\n\n        /// The item's name in modelDescription.xml.\n        pub const fn name(self) -> &'static str {{\n            match self {{",
        variants.len(),
        variants
            .iter()
            .map(|v| format!("{type_name}::{v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for ((item, _), variant) in e.items.iter().zip(&variants) {
        let _ = writeln!(s, "                {type_name}::{variant} => {item:?},");
    }
    let _ = writeln!(
        s,
        "            }}\n        }}\n    }}\n\n    impl From<{type_name}> for i32 {{\n        fn from(item: {type_name}) -> i32 {{\n            item as i32\n        }}\n    }}\n\n    impl TryFrom<i32> for {type_name} {{\n        type Error = String;\n\n        /// The item of value `value`, or a message listing the items.\n        fn try_from(value: i32) -> Result<Self, String> {{\n            match value {{"
    );
    for (value, variant) in (1..).zip(&variants) {
        let _ = writeln!(s, "                {value} => Ok({type_name}::{variant}),");
    }
    let _ = writeln!(
        s,
        "                _ => Err(format!(\"{{value}} is not an item of {{}}: {{}}\", {:?}, {:?})),\n            }}\n        }}\n    }}\n",
        e.name,
        e.item_list()
    );
    Ok(s)
}

/// The generated source.
pub fn generated(table: &Description, guid: &str, table_path: &str) -> Result<String, String> {
    let mut s =
        String::from("// Generated by fmi2::build from the variable table; do not edit.\n\n");
    let _ = writeln!(
        s,
        "/// GUID of this build's modelDescription.xml (a UUID v5 of its contents).\npub const GUID: &str = {guid:?};\n"
    );
    value_references(&mut s, table);
    let slot = slots(table);
    slot_modules(&mut s, table, &slot);
    enumerations(&mut s, table)?;
    access_table(&mut s, table, &slot)?;
    description(&mut s, table, table_path);
    Ok(s)
}

/// `pub mod vr`: one constant per variable.
fn value_references(s: &mut String, table: &Description) {
    s.push_str("/// Value references, one per variable of the table.\npub mod vr {\n");
    for v in table.variables {
        let _ = writeln!(
            s,
            "    /// `{}`: {}\n    pub const {}: u32 = {};",
            v.name,
            v.description,
            constant_name(v.name),
            v.vr
        );
    }
    s.push_str("}\n\n");
}

/// One module per group of [`GROUPS`]: each variable's slot, and the count.
fn slot_modules(s: &mut String, table: &Description, slot: &[u16]) {
    for (name, what) in GROUPS {
        let _ = writeln!(
            s,
            "/// Slots of the {what}: each one's position among them, in table order.\npub mod {name} {{"
        );
        let mut count = 0;
        for (v, k) in table.variables.iter().zip(slot) {
            if group(v) == name {
                let _ = writeln!(
                    s,
                    "    /// `{}`\n    pub const {}: usize = {k};",
                    v.name,
                    constant_name(v.name)
                );
                count += 1;
            }
        }
        let _ = writeln!(
            s,
            "    /// How many there are.\n    pub const COUNT: usize = {count};\n}}\n"
        );
    }
}

/// `pub mod enumeration`: the enumeration types as Rust enums.
fn enumerations(s: &mut String, table: &Description) -> Result<(), String> {
    s.push_str("/// The enumeration types, as Rust enums whose values are the items'.\npub mod enumeration {\n");
    for (i, e) in table.enumerations.iter().enumerate() {
        if i > 0 {
            s.push('\n');
        }
        s.push_str(&enumeration_enum(e)?);
    }
    s.push_str("}\n\n");
    Ok(())
}

/// `ACCESS` (value reference -> entry, so that every access is one array load)
/// and `access(vr)`.
fn access_table(s: &mut String, table: &Description, slot: &[u16]) -> Result<(), String> {
    let max = table.variables.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
    if max > 1 << 16 {
        return Err(format!(
            "value reference {max} is too large for the access table (at most 65536)"
        ));
    }
    let mut entries = vec![String::from("fmi2::access::Entry::UNKNOWN"); max + 1];
    for (i, (v, k)) in table.variables.iter().zip(slot).enumerate() {
        entries[v.vr as usize] = access_entry(table, v, i, *k)?;
    }
    let _ = writeln!(
        s,
        "/// The resolved entry of every value reference (`Entry::UNKNOWN`: no variable has it).\npub static ACCESS: [fmi2::access::Entry; {}] = [",
        entries.len()
    );
    for e in entries {
        let _ = writeln!(s, "    {e},");
    }
    s.push_str("];\n\n");
    s.push_str(
        "/// The entry of value reference `vr`.\n#[inline(always)]\npub fn access(vr: u32) -> Option<&'static fmi2::access::Entry> {\n    table_entry(vr).filter(|e| e.known())\n}\n\n/// The entry `ACCESS` holds for `vr` (`Entry::UNKNOWN` where no variable has it; `None` beyond it).\n#[inline(always)]\npub fn table_entry(vr: u32) -> Option<&'static fmi2::access::Entry> {\n    ACCESS.get(vr as usize)\n}\n\n",
    );
    Ok(())
}

/// The `ACCESS` entry of variable `v`, the `i`th of the table and the `k`th of its group.
fn access_entry(table: &Description, v: &Variable, i: usize, k: u16) -> Result<String, String> {
    Ok(match v.kind {
        Kind::Real { min, max, .. } => format!(
            "fmi2::access::Entry::real({}, {i}, {k}, {}, {}, {}, {})",
            v.vr,
            causality(v.causality),
            variability(v.variability),
            option_f64(min),
            option_f64(max)
        ),
        Kind::Integer { min, max, .. } => format!(
            "fmi2::access::Entry::integer({}, {i}, {k}, {}, {}, {min}, {max})",
            v.vr,
            causality(v.causality),
            variability(v.variability)
        ),
        Kind::Enumeration { type_name, .. } => {
            let items = table
                .enumeration(type_name)
                .map(|e| e.items.len())
                .ok_or_else(|| format!("{}: unknown enumeration {type_name}", v.name))?;
            format!(
                "fmi2::access::Entry::integer({}, {i}, {k}, {}, {}, 1, {items})",
                v.vr,
                causality(v.causality),
                variability(v.variability)
            )
        }
    })
}

/// `DESCRIPTION`: the table with every enumeration, as the FMI layer reads it.
fn description(s: &mut String, table: &Description, table_path: &str) {
    s.push_str("/// The table with every enumeration, as the FMI layer reads it.\npub static DESCRIPTION: fmi2::table::Description = fmi2::table::Description {\n    enumerations: &[\n");
    for e in table.enumerations {
        for line in enumeration(e).lines() {
            let _ = writeln!(s, "    {line}");
        }
    }
    let _ = writeln!(s, "    ],\n    ..{table_path}\n}};");
}
