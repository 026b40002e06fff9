//! Variables by name through the importer (the C ABI of the real shared
//! library), as the closed-form tests of every FMU set them up: a test that names a
//! variable the FMU does not have fails naming it.

use fmi_importer::{Fmu, Instance};

/// The value reference of `name`.
pub fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.value_reference(name)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// The Real variable `name` of instance `i`.
pub fn get(fmu: &Fmu, i: &mut Instance, name: &str) -> f64 {
    let mut v = [0.0];
    i.get_real(&[vr(fmu, name)], &mut v)
        .unwrap_or_else(|e| panic!("get {name}: {e}"));
    v[0]
}

/// Sets the Real variable `name` of instance `i`.
pub fn set(fmu: &Fmu, i: &mut Instance, name: &str, value: f64) {
    i.set_real(&[vr(fmu, name)], &[value])
        .unwrap_or_else(|e| panic!("set {name}: {e}"));
}
