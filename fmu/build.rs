//! Generates, from the variable tables of the workspace's other FMU crates
//! (AnkleSegment's `segment/src/variables.rs`, BalanceController's
//! `controller/src/variables.rs`), what each crate's own build script
//! generates from it through `fmi2::build` — the same generator on the same
//! table, so the same `modelDescription.xml` and GUID — into
//! `$OUT_DIR/<crate>/`.
//!
//! The packager cannot link those crates for them, as it does `achilles`:
//! two FMU crates in one binary define the 44 `fmi2*` symbols twice. (The
//! packager still checks that each built library carries the GUID of the XML
//! it packages.)

#[path = "../segment/src/variables.rs"]
#[allow(dead_code)]
mod ankle_segment;

#[path = "../controller/src/variables.rs"]
#[allow(dead_code)]
mod balance_controller;

use std::path::PathBuf;

fn generate(name: &str, table: &fmi2::table::Description, table_path: &str) {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join(name);
    std::fs::create_dir_all(&out).expect("OUT_DIR/<crate>");
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let options = fmi2::build::Options {
        out_dir: &out,
        table_path,
        version: &version,
        header: None,
    };
    if let Err(e) = fmi2::build::generate(table, &options) {
        eprintln!("build.rs: {name}: {e}");
        std::process::exit(1);
    }
}

fn main() {
    println!("cargo:rerun-if-changed=../segment/src/variables.rs");
    println!("cargo:rerun-if-changed=../controller/src/variables.rs");
    generate(
        "ankle_segment",
        &ankle_segment::TABLE,
        "crate::ankle_segment::variables::TABLE",
    );
    generate(
        "balance_controller",
        &balance_controller::TABLE,
        "crate::balance_controller::variables::TABLE",
    );
}
