//! Generates, from the variable table in `src/variables.rs`, through
//! `fmi2::build`: `$OUT_DIR/modelDescription.xml`, `$OUT_DIR/fmi2_generated.rs`
//! (the GUID, value-reference and slot constants, the access table, the
//! description) and `$OUT_DIR/fmi2_exports.rs` (the 44 C symbols).

#[path = "src/variables.rs"]
#[allow(dead_code)]
mod variables;

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=src/variables.rs");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let options = fmi2::build::Options {
        out_dir: &out,
        table_path: "crate::variables::TABLE",
        version: &version,
        header: None,
    };
    if let Err(e) = fmi2::build::generate(&variables::TABLE, &options) {
        eprintln!("build.rs: {e}");
        std::process::exit(1);
    }
}
