//! What an FMU crate's `build.rs` generates from its variable table (feature
//! `build`), so that nothing is kept in step by hand:
//!
//! - `$OUT_DIR/modelDescription.xml` ([`xml`]), with a GUID that is a
//!   name-based UUID of the description itself;
//! - `$OUT_DIR/fmi2_generated.rs` ([`rust`]): the GUID, the value-reference
//!   constants, the slot of every variable, the enumerations as Rust enums,
//!   the access table and the description the layer reads at run time;
//! - `$OUT_DIR/fmi2_exports.rs`: the template of the 44 C symbols;
//! - optionally a C header ([`header`], cbindgen) with the GUID, value
//!   references and enumeration items, for use with the official FMI headers.
//!
//! ```ignore
//! // build.rs
//! let generated = fmi2::build::generate(&TABLE, &fmi2::build::Options {
//!     out_dir: &out_dir,
//!     table_path: "crate::variables::TABLE",
//!     version: env!("CARGO_PKG_VERSION"),
//!     header: Some((&header_path, "MYMODEL")),
//! })?;
//! // lib.rs
//! include!(concat!(env!("OUT_DIR"), "/fmi2_generated.rs"));
//! ```

pub mod header;
pub mod rust;
pub mod xml;

use crate::table::Description;
use std::path::Path;

/// The exports template (see `exports.rs`).
pub const EXPORTS_RS: &str = include_str!("../exports.rs");

/// Where and how to write.
pub struct Options<'a> {
    /// The crate's `OUT_DIR`.
    pub out_dir: &'a Path,
    /// The Rust path of the table's `Description` constant in the crate, which
    /// the generated description takes every field but the enumerations from.
    pub table_path: &'a str,
    /// The FMU's version (the crate's), for `version` and `generationTool`.
    pub version: &'a str,
    /// Where to write the C header, and the prefix of its macros
    /// (`<PREFIX>_VR_<NAME>`, `<PREFIX>_<ENUMERATION>_<ITEM>`, …).
    pub header: Option<(&'a Path, &'a str)>,
}

/// What was generated.
pub struct Generated {
    pub guid: String,
    pub xml: String,
}

/// Writes everything listed in the module documentation.
///
/// `description` is the whole table: it may carry more enumerations than the
/// crate's constant (items a build script reads from data files); the
/// generated description has them all.
pub fn generate(description: &Description, options: &Options) -> Result<Generated, String> {
    description.check().map_err(|problems| {
        format!(
            "the variable table is inconsistent: {}",
            problems.join("; ")
        )
    })?;
    check_names(description)?;
    let (guid, xml) = xml::model_description(description, options.version)?;
    write(&options.out_dir.join("modelDescription.xml"), &xml)?;
    let generated = rust::generated(description, &guid, options.table_path)?;
    write(&options.out_dir.join("fmi2_generated.rs"), &generated)?;
    let exports = options.out_dir.join("fmi2_exports.rs");
    write(&exports, EXPORTS_RS)?;
    if let Some((path, prefix)) = options.header {
        let constants = options.out_dir.join("fmi2_c_constants.rs");
        let text = header::header(description, &guid, &constants, prefix)?;
        write(path, &text)?;
    }
    Ok(Generated { guid, xml })
}

/// The whole `build.rs` of an FMU's model library: [`generate`] from `table` (whose
/// Rust path in the library is `table_path`) into `$OUT_DIR`, with the crate's version
/// and no C header; a table that cannot be generated stops the build with its message.
pub fn model_library(table: &Description, table_path: &str) {
    model_library_with_header(table, table_path, None);
}

/// [`model_library`], and the C header too when `header` names its path and the
/// prefix of its macros (see [`Options::header`]).
pub fn model_library_with_header(
    table: &Description,
    table_path: &str,
    header: Option<(&Path, &str)>,
) {
    // The table is a dependency of the build script: cargo reruns it when that changes.
    println!("cargo:rerun-if-changed=build.rs");
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let options = Options {
        out_dir: &out,
        table_path,
        version: &version,
        header,
    };
    if let Err(e) = generate(table, &options) {
        eprintln!("build.rs: {e}");
        std::process::exit(1);
    }
}

/// Writes `text` to `path`, leaving an unchanged file alone so that its
/// timestamp does not trigger rebuilds.
pub fn write(path: &Path, text: &str) -> Result<(), String> {
    if std::fs::read_to_string(path).ok().as_deref() == Some(text) {
        return Ok(());
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Every variable, enumeration and item name gives a Rust and C constant
/// name ([`constant_name`]), and no two variables the same one.
fn check_names(table: &Description) -> Result<(), String> {
    let valid = |c: &str| {
        c.starts_with(|c: char| c.is_ascii_uppercase() || c == '_')
            && c.chars()
                .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
    };
    let mut seen: Vec<(String, &str)> = Vec::new();
    for v in table.variables {
        let c = constant_name(v.name);
        if !valid(&c) {
            return Err(format!(
                "variable '{}' cannot be named as a constant ('{c}'): use letters, digits, '.' and '_'",
                v.name
            ));
        }
        if let Some((_, other)) = seen.iter().find(|(d, _)| *d == c) {
            return Err(format!(
                "variables '{other}' and '{}' give the same constant {c}",
                v.name
            ));
        }
        seen.push((c, v.name));
    }
    for e in table.enumerations {
        for name in std::iter::once(e.name).chain(e.items.iter().map(|(item, _)| *item)) {
            let c = constant_name(name);
            if !valid(&c) {
                return Err(format!(
                    "enumeration {}: '{name}' cannot be named as a constant ('{c}')",
                    e.name
                ));
            }
        }
    }
    Ok(())
}

/// `tendon.restLength` → `TENDON_REST_LENGTH`: a variable name as a Rust or C constant.
pub fn constant_name(name: &str) -> String {
    let mut s = String::new();
    for (i, c) in name.chars().enumerate() {
        if c == '.' {
            s.push('_');
        } else if c.is_ascii_uppercase() && i > 0 {
            s.push('_');
            s.push(c);
        } else {
            s.push(c.to_ascii_uppercase());
        }
    }
    s
}
