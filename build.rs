//! Generates, from the variable table in `src/variables.rs` and the thesis data
//! in `data/thesis/`, everything that must agree with them:
//! - through `fmi2::build`: `$OUT_DIR/modelDescription.xml`,
//!   `$OUT_DIR/fmi2_generated.rs` (the GUID, value-reference and slot
//!   constants, the access table, the description with every enumeration),
//!   `$OUT_DIR/fmi2_exports.rs` (the 44 C symbols) and `include/achilles.h`
//!   (the C header, cbindgen);
//! - the items of the `Preset` enumeration: the thesis parameter sets, read by
//!   `model/build/presets.rs`, the same code that makes achilles-model's
//!   `PRESETS` table.

#[path = "src/variables.rs"]
#[allow(dead_code)]
mod variables;

// Shared with achilles-model's build script (which also writes its table).
#[path = "model/build/presets.rs"]
#[allow(dead_code)]
mod presets;

use fmi2::table::Enumeration;
use presets::PresetRow;
use std::path::{Path, PathBuf};

fn main() {
    if let Err(e) = run() {
        eprintln!("build.rs: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    println!("cargo:rerun-if-changed=src/variables.rs");
    presets::rerun_if_changed(Path::new(""));
    let out = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| e.to_string())?);
    let crate_dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?);
    let presets = presets::read(Path::new(""))?;

    // The table, with the Preset items read from the thesis data (a build
    // script may leak: it runs once).
    let mut table = variables::TABLE;
    let mut enumerations = table.enumerations.to_vec();
    enumerations.push(preset_enumeration(&presets));
    table.enumerations = Vec::leak(enumerations);
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    fmi2::build::generate(
        &table,
        &fmi2::build::Options {
            out_dir: &out,
            table_path: "crate::variables::TABLE",
            version: &version,
            header: Some((&crate_dir.join("include/achilles.h"), "ACHILLES")),
        },
    )?;
    Ok(())
}

/// `Preset`: `custom`, then one item per thesis fit.
fn preset_enumeration(presets: &[PresetRow]) -> Enumeration {
    let mut items: Vec<(&'static str, &'static str)> = vec![(
        "custom",
        "the explicit parameters muscle.b, muscle.k2, tendon.k1, tendon.restLength",
    )];
    items.extend(presets.iter().map(|p| {
        let name: &'static str = String::leak(p.name.clone());
        let summary: &'static str = String::leak(p.summary.clone());
        (name, summary)
    }));
    Enumeration {
        name: "Preset",
        description: "Thesis parameter sets (linear tendon fits, Tables 5.3-5.6)",
        items: Vec::leak(items),
    }
}
