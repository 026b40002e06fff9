//! Generates, from the variable table (the build-dependency `achilles-table`)
//! and the thesis data in `data/thesis/`, through `fmi2::build`:
//! `$OUT_DIR/modelDescription.xml`, `$OUT_DIR/fmi2_generated.rs` (the GUID,
//! value-reference and slot constants, the access table, the description with
//! every enumeration) and `include/achilles.h` (the C header, cbindgen). Achilles
//! adds to the table the items of the `Preset` enumeration: the thesis parameter
//! sets of achilles-model's `PRESETS` table (a build-dependency, whose own build
//! script reads `data/thesis/`; Cargo reruns this one when it changes).

use achilles_model::presets::{Preset, PRESETS};
use fmi2::table::Enumeration;
use std::path::PathBuf;

fn main() {
    // The table, with the Preset items of the thesis data (a build script may
    // leak: it runs once).
    let mut table = achilles_table::TABLE;
    let mut enumerations = table.enumerations.to_vec();
    enumerations.push(preset_enumeration(PRESETS));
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
fn preset_enumeration(presets: &'static [Preset]) -> Enumeration {
    let mut items: Vec<(&'static str, &'static str)> = vec![(
        "custom",
        "the explicit parameters muscle.b, muscle.k2, tendon.k1, tendon.restLength",
    )];
    items.extend(presets.iter().map(|p| (p.name, p.summary)));
    Enumeration {
        name: "Preset",
        description: "Thesis parameter sets (linear tendon fits, Tables 5.3-5.6)",
        items: Vec::leak(items),
    }
}
