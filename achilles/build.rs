//! Generates, from the variable table (the build-dependency `achilles-table`)
//! and the thesis data in `data/thesis/`, through `fmi2::build`:
//! `$OUT_DIR/modelDescription.xml`, `$OUT_DIR/fmi2_generated.rs` (the GUID,
//! value-reference and slot constants, the access table, the description with
//! every enumeration) and `include/achilles.h` (the C header, cbindgen). Achilles
//! adds to the table the items of the `Preset` enumeration: the thesis parameter
//! sets, read by `model/build/presets.rs`, the same code that makes
//! achilles-model's `PRESETS` table.

// Shared with achilles-model's build script (which also writes its table).
#[path = "../model/build/presets.rs"]
#[allow(dead_code)]
mod presets;

use fmi2::table::Enumeration;
use presets::PresetRow;
use std::path::{Path, PathBuf};

fn main() {
    // This crate lives in the workspace, one level below the data.
    let workspace = Path::new("..");
    presets::rerun_if_changed(workspace);
    let presets = match presets::read(workspace) {
        Ok(presets) => presets,
        Err(e) => {
            eprintln!("build.rs: {e}");
            std::process::exit(1);
        }
    };
    // The table, with the Preset items read from the thesis data (a build
    // script may leak: it runs once).
    let mut table = achilles_table::TABLE;
    let mut enumerations = table.enumerations.to_vec();
    enumerations.push(preset_enumeration(&presets));
    table.enumerations = Vec::leak(enumerations);
    let crate_dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    // At the workspace root, where C users look for it (docs/fmu.md).
    let header = crate_dir.join("../include/achilles.h");
    fmi2::build::model_library_with_header(
        &table,
        "crate::variables::TABLE",
        Some((&header, "ACHILLES")),
    );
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
