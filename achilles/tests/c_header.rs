//! `include/achilles.h` works from C: `tests/hosts/c_header.c` includes the
//! official FMI 2.0 `fmi2Functions.h` (tests/fixtures/fmi2) and the header,
//! compiles with `cc -Wall -Werror -std=c99`, dlopens the library under test,
//! instantiates it with `ACHILLES_GUID`, sets parameters, enumerations and
//! inputs by the header's defines, steps, and checks the outputs against
//! closed forms; then it calls with a freed instance and with foreign
//! pointers, which must be refused. With valgrind on the PATH it runs again
//! under valgrind, which fails on any read of freed memory.
//!
//! Without `cc` (or valgrind, for that run) the test prints why and passes,
//! except under `CI=true`, where a missing tool is a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (this crate is `achilles/`).
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn header() -> PathBuf {
    root().join("include/achilles.h")
}

/// Whether `tool` runs; if not, panics under CI and returns false otherwise.
fn have(tool: &str, what: &str) -> bool {
    let found = Command::new(tool).arg("--version").output().is_ok();
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{tool} not found: CI=true requires it ({what})"
        );
        println!("skipped: {tool} not found ({what})");
    }
    found
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// The program, compiled into `dir`.
fn compile(dir: &Path) -> PathBuf {
    let program = dir.join("c_header");
    let out = Command::new("cc")
        .args(["-Wall", "-Werror", "-std=c99", "-O1", "-o"])
        .arg(&program)
        .arg("-I")
        .arg(root().join("tests/fixtures/fmi2"))
        .arg("-I")
        .arg(root().join("include"))
        .arg(root().join("tests/hosts/c_header.c"))
        .args(["-ldl", "-lm"])
        .output()
        .expect("cc runs");
    assert!(out.status.success(), "cc failed:\n{}", text(&out));
    program
}

fn library() -> &'static Path {
    test_support::achilles_library(achilles::GUID)
}

fn check_run(out: &Output, how: &str) {
    let log = text(out);
    assert!(out.status.success(), "{how}: the C program failed:\n{log}");
    // the closed forms it checked, as it read them
    for line in [
        "tendon.force = 500\n",
        "ankle.moment = -80\n",
        "tendon.force = 1600\n",
        "model exchange: 2 state(s), 1 event indicator(s)\n",
        "ok\n",
    ] {
        assert!(log.contains(line), "{how}: no '{}' in:\n{log}", line.trim());
    }
}

#[test]
fn a_c_program_runs_the_fmu_through_the_official_headers_and_this_header() {
    if !have("cc", "the C program") {
        return;
    }
    let dir = tempfile::tempdir().expect("a temporary folder");
    let program = compile(dir.path());
    let out = Command::new(&program)
        .arg(library())
        .output()
        .expect("the C program runs");
    check_run(&out, "natively");

    if !have("valgrind", "the run that shows no freed memory is read") {
        return;
    }
    let out = Command::new("valgrind")
        .args(["--error-exitcode=99", "--leak-check=no", "-q"])
        .arg(&program)
        .arg(library())
        .output()
        .expect("valgrind runs");
    check_run(&out, "under valgrind");
}

/// The header is this build's, and defines nothing outside its prefix (so it
/// cannot clash with the FMI headers or a program's own names).
#[test]
fn the_header_is_of_this_build_and_all_prefixed() {
    let text = std::fs::read_to_string(header()).expect("include/achilles.h");
    assert!(
        text.contains(&format!("#define ACHILLES_GUID \"{}\"", achilles::GUID)),
        "include/achilles.h is not of this build's table (GUID {})",
        achilles::GUID
    );
    let defines: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("#define "))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    let unprefixed: Vec<&&str> = defines
        .iter()
        .filter(|d| !d.starts_with("ACHILLES_"))
        .collect();
    assert!(unprefixed.is_empty(), "unprefixed: {unprefixed:?}");
    // one value reference per variable, and the items of every enumeration
    let vrs = defines
        .iter()
        .filter(|d| d.starts_with("ACHILLES_VR_"))
        .count();
    assert_eq!(vrs, achilles::DESCRIPTION.variables.len());
    for d in [
        "ACHILLES_VR_TENDON_FORCE",
        "ACHILLES_DRIVE_INVERSE_DYNAMICS",
        "ACHILLES_LEVER_GEOMETRY",
        "ACHILLES_ANTHROPOMETRY_WINTER",
        "ACHILLES_PRESET_CUSTOM",
    ] {
        assert!(defines.contains(&d), "no {d}");
    }
    for forbidden in ["typedef", "Fmi2Status", "fmi2Status"] {
        assert!(!text.contains(forbidden), "the header mentions {forbidden}");
    }
}
