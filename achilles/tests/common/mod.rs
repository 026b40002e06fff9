//! Shared by the integration tests: the Achilles library under test
//! (`test_support`), laid out as an unzipped FMU and opened with the harness's importer
//! (dlopen + the real C ABI, as any FMI tool would).
#![allow(dead_code)]

pub mod opensim_activation;

use harness::importer::{Fmu, Instance};
use std::path::{Path, PathBuf};

/// The library under test: the packaged portable one when `ACHILLES_FMU` names the
/// `.fmu` (as `tests/all.sh` does), else the cdylib cargo built for this test run.
pub fn library() -> PathBuf {
    test_support::achilles_library(achilles::GUID).to_path_buf()
}

/// The unzipped FMU: `modelDescription.xml` + `binaries/linux64/Achilles.so`, one
/// folder reused by every run (`test_support::shared_achilles_fmu`).
pub fn fmu_dir() -> &'static Path {
    test_support::shared_achilles_fmu(achilles::GUID, achilles::MODEL_DESCRIPTION_XML)
}

pub fn open() -> Fmu {
    Fmu::open(fmu_dir()).expect("open the Achilles FMU")
}

/// Value reference of `name` (the FMU's XML is the authority).
pub fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.value_reference(name)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// Instantiated, experiment set up from t = 0, in initialization mode.
pub fn initializing<'a>(fmu: &'a Fmu, name: &str) -> Instance<'a> {
    let mut i = fmu.instantiate(name, true).expect("instantiate");
    i.setup_experiment(None, 0.0, None).expect("setup");
    i.enter_initialization_mode().expect("enter init");
    i
}

pub fn get(fmu: &Fmu, instance: &mut Instance, name: &str) -> f64 {
    let mut v = [0.0];
    instance
        .get_real(&[vr(fmu, name)], &mut v)
        .unwrap_or_else(|e| panic!("get {name}: {e}"));
    v[0]
}

pub fn set(fmu: &Fmu, instance: &mut Instance, name: &str, value: f64) {
    instance
        .set_real(&[vr(fmu, name)], &[value])
        .unwrap_or_else(|e| panic!("set {name}: {e}"));
}

pub fn set_int(fmu: &Fmu, instance: &mut Instance, name: &str, value: i32) {
    instance
        .set_integer(&[vr(fmu, name)], &[value])
        .unwrap_or_else(|e| panic!("set {name}: {e}"));
}

/// Steps from 0 to `stop` with step `h`, sampling `output` at every point.
pub fn trajectory(
    fmu: &Fmu,
    instance: &mut Instance,
    output: &str,
    stop: f64,
    h: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = (stop / h).round() as usize;
    let (mut t, mut y) = (vec![0.0], vec![get(fmu, instance, output)]);
    for i in 0..n {
        instance
            .do_step(i as f64 * h, h)
            .unwrap_or_else(|e| panic!("step {i}: {e}"));
        t.push((i + 1) as f64 * h);
        y.push(get(fmu, instance, output));
    }
    (t, y)
}

// (not every test binary that includes this module uses it)
#[allow(unused_imports)]
pub use test_support::max_relative_error;

/// Enumeration item of the preset called `name` (item 1 is custom).
pub fn preset_item(name: &str) -> i32 {
    let index = achilles::model::PRESETS
        .iter()
        .position(|p| p.name == name)
        .expect("preset");
    index as i32 + 2
}
