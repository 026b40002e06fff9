//! AnkleSegment's table, and what `build.rs` generated from it (the GUID, the
//! description, `modelDescription.xml`): the same as the `ankle-segment`
//! crate's, without linking its exports (see `build.rs`).
#![allow(dead_code)]

#[path = "../../segment/src/variables.rs"]
pub mod variables;

include!(concat!(env!("OUT_DIR"), "/ankle_segment/fmi2_generated.rs"));

/// AnkleSegment's `modelDescription.xml`.
pub const MODEL_DESCRIPTION_XML: &str = include_str!(concat!(
    env!("OUT_DIR"),
    "/ankle_segment/modelDescription.xml"
));
