//! Generates, from AnkleSegment's variable table (`segment/src/variables.rs`),
//! what that crate's own build script generates from it through
//! `fmi2::build` — the same generator on the same table, so the same
//! `modelDescription.xml` and GUID — into `$OUT_DIR/ankle_segment/`.
//!
//! The packager cannot link the `ankle-segment` crate for them, as it does
//! `achilles`: two FMU crates in one binary define the 44 `fmi2*` symbols
//! twice. (The packager still checks that each built library carries the
//! GUID of the XML it packages.)

#[path = "../segment/src/variables.rs"]
#[allow(dead_code)]
mod variables;

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=../segment/src/variables.rs");
    let out =
        PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("ankle_segment");
    std::fs::create_dir_all(&out).expect("OUT_DIR/ankle_segment");
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let options = fmi2::build::Options {
        out_dir: &out,
        table_path: "crate::ankle_segment::variables::TABLE",
        version: &version,
        header: None,
    };
    if let Err(e) = fmi2::build::generate(&variables::TABLE, &options) {
        eprintln!("build.rs: {e}");
        std::process::exit(1);
    }
}
