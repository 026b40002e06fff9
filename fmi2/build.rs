//! Writes `$OUT_DIR/export_macro.rs`: [`export!`](crate::export), the 44 C
//! symbols of `src/exports.rs` as a macro that a thin cdylib calls with its
//! model. `exports.rs` stays the one text of those symbols: cbindgen reads it
//! for a C header, a crate may still `include!` it, and `include!` inside a
//! macro would resolve against the calling crate's files, not this one's.

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=src/exports.rs");
    let exports = std::fs::read_to_string("src/exports.rs").expect("fmi2/src/exports.rs");
    let body = exports.replace("use fmi2::", "use $crate::");
    let text = format!(
        "/// The 44 C symbols of FMI 2.0 (Model Exchange and Co-Simulation) for `$model`,\n\
         /// in a module `fmi2_exports` of the calling crate: the whole source of an\n\
         /// FMU's cdylib is `fmi2::export!(my_model::MyModel);`.\n\
         #[macro_export]\n\
         macro_rules! export {{\n    ($model:ty) => {{\n\
         #[doc(hidden)]\npub mod fmi2_exports {{\n\
         #![allow(clippy::missing_safety_doc)]\n\
         type Model = $model;\n{body}\n}}\n    }};\n}}\n"
    );
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("export_macro.rs"), text).expect("OUT_DIR/export_macro.rs");
}
