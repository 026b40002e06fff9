//! BalanceController's table, and what `build.rs` generated from it (the
//! GUID, the description, `modelDescription.xml`): the same as the
//! `balance-controller` crate's, without linking its exports (see `build.rs`).
#![allow(dead_code)]

#[path = "../../controller/src/variables.rs"]
pub mod variables;

include!(concat!(
    env!("OUT_DIR"),
    "/balance_controller/fmi2_generated.rs"
));

/// BalanceController's `modelDescription.xml`.
pub const MODEL_DESCRIPTION_XML: &str = include_str!(concat!(
    env!("OUT_DIR"),
    "/balance_controller/modelDescription.xml"
));
