//! What an FMU crate's `build.rs` generates from its variable table for FMI
//! 3.0 (feature `build`): the 3.0 `modelDescription.xml` ([`xml`]), whose
//! instantiation token is a name-based UUID of the description itself, as the
//! FMI 2.0 layer's GUID is.

pub mod xml;

pub use xml::model_description;
