//! Every packaged FMU's Windows binary runs: `binaries/win64/<id>.dll` of the FMU
//! at `$ACHILLES_FMU`, `$ANKLE_SEGMENT_FMU`, `$BALANCE_CONTROLLER_FMU` (else
//! `target/fmu/<id>.fmu`), loaded under wine64 by the plain C host
//! `tests/hosts/win_host.c` with `LoadLibraryA`, as a Windows tool loads it
//! (`test_support::wine`): it loads as FMI 2.0 and its fmi2Instantiate logs the
//! Windows path of `file:///Z:/…/resources` (here, for every FMU), and it computes
//! its model's closed forms (`windows/<fmu>.rs`, with the host's arguments).
//!
//! The FMI 3.0 FMU of each (`3.0/<id>.fmu` beside the 2.0 one; `$ACHILLES_FMU3` for
//! Achilles) runs too: its `binaries/x86_64-windows/<id>.dll` under wine and its
//! `binaries/x86_64-linux/<id>.so`, each loaded by the same C host
//! (`tests/hosts/fmi3_host.c`, `test_support::wine3`) with the 2.0 test's settings, a few
//! Co-Simulation and Model Exchange steps: the DLL's outputs equal the Linux library's.
//!
//! The host runs once per FMU and version, one run at a time (one wine prefix).
//!
//! With `ACHILLES_WINDOWS=required` (tests/all.sh sets it when the Rust target
//! x86_64-pc-windows-gnu is installed, so the packager builds the DLL) every
//! test fails when the FMU has no DLL or MinGW-w64 or wine is missing;
//! otherwise they print why they skip and pass.

mod common;
mod windows {
    pub mod achilles;
    pub mod ankle_segment;
    pub mod balance_controller;
}

use common::FmuUnderTest;
use model_description::ModelDescription;
use std::sync::Mutex;
use test_support::wine::{self, NotRun, Run};
use test_support::wine3;

/// Held while a host runs under wine (2.0 or 3.0): one wine at a time in the one prefix.
static ONE_WINE: Mutex<()> = Mutex::new(());

/// The host's run for `fmu`, run once per FMU for all its tests; `None` (the reason
/// printed) when the tests skip.
fn run(fmu: FmuUnderTest) -> Option<&'static Run> {
    static RUNS: Runs<Run> = Mutex::new(Vec::new());
    wine::outcome(once(&RUNS, fmu, || prepare_and_run(fmu)))
}

/// The runs made so far, by model identifier.
type Runs<T> = Mutex<Vec<(&'static str, &'static Result<T, NotRun>)>>;

/// `fmu`'s entry of `runs`, made by `make` (holding [`ONE_WINE`]) the first time.
fn once<T: Sync>(
    runs: &Runs<T>,
    fmu: FmuUnderTest,
    make: impl FnOnce() -> Result<T, NotRun>,
) -> &'static Result<T, NotRun> {
    let mut runs = runs.lock().unwrap_or_else(|e| e.into_inner());
    let id = fmu.model_identifier;
    if let Some((_, result)) = runs.iter().find(|(done, _)| *done == id) {
        return result;
    }
    let _wine = ONE_WINE.lock().unwrap_or_else(|e| e.into_inner());
    let result: &'static _ = Box::leak(Box::new(make()));
    runs.push((id, result));
    result
}

/// The model's own host arguments.
fn arguments(fmu: FmuUnderTest) -> fn(&ModelDescription) -> Vec<String> {
    match fmu.model_identifier {
        "Achilles" => windows::achilles::arguments,
        "AnkleSegment" => windows::ankle_segment::arguments,
        "BalanceController" => windows::balance_controller::arguments,
        other => panic!("no host arguments for {other}"),
    }
}

fn prepare_and_run(fmu: FmuUnderTest) -> Result<Run, NotRun> {
    let host = wine::prepare(fmu.packaged())?;
    let md = host.model_description();
    let mut args = wine::value_references(md);
    args.extend(arguments(fmu)(md));
    args.extend(wine::model_exchange_arguments(md));
    host.run(&args)
}

fn loads_under_wine_as_fmi_2_0(fmu: FmuUnderTest) {
    let Some(run) = run(fmu) else { return };
    run.assert_loads_as_fmi_2_0();
}

fn the_resource_location_is_a_windows_path(fmu: FmuUnderTest) {
    let Some(run) = run(fmu) else { return };
    run.assert_the_resource_location_is_a_windows_path();
}

/// The DLL carries no link time (the packager links with `--no-insert-timestamp`), so
/// two packagings of the same sources give the same bytes: its COFF TimeDateStamp, read
/// here from the PE headers (`e_lfanew` at 0x3c, `PE\0\0`, machine, section count, then
/// the stamp), is 0.
fn the_dll_carries_no_link_time(fmu: FmuUnderTest) {
    let packaged = fmu.packaged_path();
    let entry = format!("binaries/win64/{}.dll", fmu.model_identifier);
    let dll = std::process::Command::new("unzip")
        .arg("-p")
        .arg(&packaged)
        .arg(&entry)
        .output()
        .ok()
        .filter(|out| out.status.success() && !out.stdout.is_empty());
    let Some(dll) = dll.map(|out| out.stdout) else {
        let why = format!(
            "{} has no {entry} (or unzip is missing)",
            packaged.display()
        );
        assert!(!wine::required(), "ACHILLES_WINDOWS=required, but {why}");
        eprintln!("skipped: {why} (ACHILLES_WINDOWS=required makes this a failure)");
        return;
    };
    let u32_at = |at: usize| u32::from_le_bytes(dll[at..at + 4].try_into().unwrap());
    let pe = u32_at(0x3c) as usize;
    assert_eq!(&dll[pe..pe + 4], b"PE\0\0", "{entry}");
    assert_eq!(u32_at(pe + 8), 0, "{entry}: COFF TimeDateStamp");
}

/// The FMI 3.0 FMU of `fmu`: `$ACHILLES_FMU3` for Achilles, else `3.0/<id>.fmu` beside the
/// 2.0 one (where the packager writes it); whether a variable named it.
fn fmi3_fmu(fmu: FmuUnderTest) -> (std::path::PathBuf, bool) {
    let named = (fmu.model_identifier == "Achilles")
        .then(|| std::env::var_os("ACHILLES_FMU3"))
        .flatten();
    let beside = || {
        let two = fmu.packaged_path();
        let folder = two.parent().unwrap_or(std::path::Path::new("."));
        folder
            .join("3.0")
            .join(format!("{}.fmu", fmu.model_identifier))
    };
    match named {
        Some(path) => (path.into(), true),
        None => (beside(), std::env::var_os(fmu.variable).is_some()),
    }
}

/// The instantiation token the FMI 3.0 library of `fmu` computes from its table.
fn fmi3_token(fmu: FmuUnderTest) -> String {
    fmi3::exports::token(match fmu.model_identifier {
        // (`::`: every_fmu! makes modules of these names here)
        "Achilles" => &::achilles::DESCRIPTION,
        "AnkleSegment" => &::ankle_segment::DESCRIPTION,
        "BalanceController" => &::balance_controller::DESCRIPTION,
        other => panic!("no FMI 3.0 table for {other}"),
    })
}

/// The 3.0 host's runs of `fmu` (under wine and on Linux), once per FMU; `None` when skipped.
fn fmi3_runs(fmu: FmuUnderTest) -> Option<&'static wine3::Runs> {
    static RUNS: Runs<wine3::Runs> = Mutex::new(Vec::new());
    wine::outcome(once(&RUNS, fmu, || {
        let (path, named) = fmi3_fmu(fmu);
        let (id, token) = (fmu.model_identifier, fmi3_token(fmu));
        // the 2.0 test's settings, by name, from the 3.0 description
        let md = wine3::description(&path, id, &token, named)?;
        let args = wine3::translate(&md, &arguments(fmu)(&md));
        wine3::run(&path, id, &token, named, &args)
    }))
}

/// The FMI 3.0 DLL loads as 3.0 and computes, step for step, what the Linux library of the
/// same FMU computes: every Co-Simulation and Model Exchange record has the same time and
/// fields, each value within 1e-12 of that field's range over the Linux run (an exact
/// match where the range is 0), and some output moves.
fn the_fmi3_dll_under_wine_computes_what_the_linux_library_computes(fmu: FmuUnderTest) {
    let Some(runs) = fmi3_runs(fmu) else { return };
    for lines in [&runs.windows, &runs.linux] {
        assert!(lines.iter().any(|l| l == "version 3.0"), "{lines:?}");
    }
    let mut moving = 0;
    for tag in ["cs", "me"] {
        let (windows, linux) = (records(&runs.windows, tag), records(&runs.linux, tag));
        assert!(linux.len() > 1, "{tag}: {} records on Linux", linux.len());
        assert_eq!(
            windows.len(),
            linux.len(),
            "{tag}: records under wine and on Linux"
        );
        for (key, _) in &linux[0] {
            let column = |records: &[Vec<(String, f64)>]| -> Vec<f64> {
                records.iter().map(|r| value(r, key)).collect()
            };
            let (w, l) = (column(&windows), column(&linux));
            let max = l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let min = l.iter().copied().fold(f64::INFINITY, f64::min);
            let range = max - min;
            moving += usize::from(range > 0.0 && key != "t");
            for (k, (a, b)) in w.iter().zip(&l).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * range,
                    "{tag} record {k}, {key}: {a:e} under wine, {b:e} on Linux (range {range:e})"
                );
            }
        }
    }
    assert!(moving > 0, "no output moves: {:?}", runs.linux);
}

/// The `key=value` fields of the lines tagged `tag`, in order.
fn records(lines: &[String], tag: &str) -> Vec<Vec<(String, f64)>> {
    lines
        .iter()
        .filter_map(|l| l.strip_prefix(tag)?.strip_prefix(' '))
        .map(|fields| {
            fields
                .split_whitespace()
                .map(|f| {
                    let (k, v) = f.split_once('=').unwrap_or_else(|| panic!("{f}"));
                    (
                        k.to_string(),
                        v.parse().unwrap_or_else(|e| panic!("{f}: {e}")),
                    )
                })
                .collect()
        })
        .collect()
}

fn value(record: &[(String, f64)], key: &str) -> f64 {
    record
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| *v)
        .unwrap_or_else(|| panic!("no {key} in {record:?}"))
}

every_fmu!(
    loads_under_wine_as_fmi_2_0,
    the_resource_location_is_a_windows_path,
    the_dll_carries_no_link_time,
    the_fmi3_dll_under_wine_computes_what_the_linux_library_computes,
);
