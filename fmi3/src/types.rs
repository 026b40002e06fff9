//! The C types of the FMI 3.0 API, shared with the importer: they live in `fmi-sys`.

pub use fmi_sys::fmi3::*;
