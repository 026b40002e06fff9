//! The C types of the FMI API, one module per FMI version: [`fmi2`] (`fmi2TypesPlatform.h`,
//! `fmi2FunctionTypes.h`) and [`fmi3`] (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`). Both sides of the C ABI use them: the FMI layer an FMU exports
//! (`fmi2`, `fmi3`) and the importer that loads any FMU (`fmi-importer`), which does not depend on
//! that layer.

pub mod fmi2;
pub mod fmi3;
