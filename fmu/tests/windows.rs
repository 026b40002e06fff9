//! Every packaged FMU's Windows binary runs: `binaries/win64/<id>.dll` of the FMU
//! at `$ACHILLES_FMU`, `$ANKLE_SEGMENT_FMU`, `$BALANCE_CONTROLLER_FMU` (else
//! `target/fmu/<id>.fmu`), loaded under wine64 by the plain C host
//! `tests/hosts/win_host.c` with `LoadLibraryA`, as a Windows tool loads it
//! (`test_support::wine`): it loads as FMI 2.0 and its fmi2Instantiate logs the
//! Windows path of `file:///Z:/…/resources` (here, for every FMU), and it computes
//! its model's closed forms (`windows/<fmu>.rs`, with the host's arguments).
//!
//! The host runs once per FMU, one FMU at a time (one wine prefix).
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

/// The host's run for `fmu`, run once per FMU for all its tests; `None` (the reason
/// printed) when the tests skip.
fn run(fmu: FmuUnderTest) -> Option<&'static Run> {
    type Runs = Vec<(&'static str, &'static Result<Run, NotRun>)>;
    static RUNS: Mutex<Runs> = Mutex::new(Vec::new());
    // held while the host runs: one wine at a time
    let mut runs = RUNS.lock().unwrap_or_else(|e| e.into_inner());
    let id = fmu.model_identifier;
    let result = match runs.iter().find(|(done, _)| *done == id) {
        Some((_, result)) => *result,
        None => {
            let result: &'static _ = Box::leak(Box::new(prepare_and_run(fmu)));
            runs.push((id, result));
            result
        }
    };
    drop(runs);
    wine::outcome(result)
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

every_fmu!(
    loads_under_wine_as_fmi_2_0,
    the_resource_location_is_a_windows_path,
    the_dll_carries_no_link_time,
);
