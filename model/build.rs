//! Generates `$OUT_DIR/presets.rs`, the thesis parameter sets of `PRESETS`,
//! from `data/thesis/` (read by `build/presets.rs`, which the FMU's build
//! script shares for its `Preset` enumeration).

#[path = "build/presets.rs"]
#[allow(dead_code)] // `summary` is for the FMU's enumeration
mod presets;

use std::path::{Path, PathBuf};

fn main() {
    if let Err(e) = run() {
        eprintln!("achilles-model build.rs: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    // This crate lives in the workspace, one level below the data.
    let workspace = Path::new("..");
    presets::rerun_if_changed(workspace);
    let out = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| e.to_string())?);
    let text = presets::table_rs(&presets::read(workspace)?);
    let path = out.join("presets.rs");
    // Unchanged output keeps its mtime, so nothing downstream rebuilds.
    if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}
