//! Memory: a plain C host (`tests/hosts/host.c`, compiled here with `cc` from
//! the PATH against the FMI 2.0.1 headers of `tests/fixtures/fmi2`) dlopens the
//! library cargo built for this test run and runs complete instance lifecycles
//! the way a long-running simulation tool does: fmi2Instantiate with a C logger
//! (vsnprintf), parameters, initialization, 10,000 steps of 1 ms with outputs
//! read after each, an FMU state saved, serialized, deserialized and restored,
//! fmi2Terminate, fmi2FreeInstance. The force drive with a changing
//! tendon.forceIn, or (every fourth instance) the inverse-dynamics drive with a
//! ground reaction stance and a moving centre of pressure.
//!
//! - Two instances in three are Co-Simulation (fmi2DoStep; some with input
//!   derivatives).
//! - Every third is Model Exchange, driven by the host's own fixed-step solver
//!   (explicit Euler, or classical Runge–Kutta every other dozen instances):
//!   the event iteration, then at each evaluation fmi2SetTime, the inputs,
//!   fmi2SetContinuousStates and fmi2GetDerivatives, and after each step the
//!   event indicators, fmi2CompletedIntegratorStep and the outputs; Event Mode
//!   where an indicator changes sign (the tendon going slack or taut: the
//!   force drive's tendon.forceIn goes below zero in these instances, and the
//!   inverse dynamics' demand in the swing phase); the FMU state of step 50 restored at
//!   step 60, and steps 50 to 60 taken again to the same state; the nominals
//!   of the states read once. The numbers of states and event indicators and
//!   the value references of the states and derivatives come from the XML.
//!
//! - Natively, 1,000 instances: the heap in use after the last instance
//!   equals that after the first of each interface, and on one more instance
//!   of each interface the heap in use and the resident set after 100 steps
//!   equal those after 10,000 steps.
//! - Under `valgrind --leak-check=full --errors-for-leak-kinds=definite
//!   --error-exitcode=1`, 100 instances of 10,000 steps, 33 of them Model
//!   Exchange (about 29 s on the 2-core development machine, 22 s before Model
//!   Exchange was added); the full 1,000 instances take 246 s there, so that
//!   run is `#[ignore]`d: `cargo test --release -p achilles --test memory -- --ignored`.
//!   A self-test shows that a deliberate 64-byte leak in the host makes
//!   valgrind fail the run.
//!
//! Without valgrind on the PATH the valgrind tests print "skipped: valgrind
//! not found" and pass, except under `CI=true`, where they fail.

mod common;

use model_description::ModelDescription;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::Instant;

const STEPS: u32 = 10_000;

/// The host program, compiled once per test run.
fn host() -> &'static PathBuf {
    static HOST: OnceLock<PathBuf> = OnceLock::new();
    HOST.get_or_init(|| {
        // the workspace root (this crate is `achilles/`)
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        let source = root.join("tests/hosts/host.c");
        // the FMI 2.0.1 standard headers
        let fixtures = root.join("tests/fixtures/fmi2");
        let dir = common::library()
            .parent()
            .expect("deps")
            .join(format!("memory-host-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("host folder");
        let binary = dir.join("host");
        let output = Command::new("cc")
            .args(["-O2", "-std=c11", "-Wall", "-Wextra"])
            .arg("-I")
            .arg(fixtures)
            .arg("-o")
            .arg(&binary)
            .arg(&source)
            .args(["-ldl", "-lm"])
            .output()
            .expect("cc is on the PATH");
        assert!(
            output.status.success(),
            "cc {}: {}",
            source.display(),
            String::from_utf8_lossy(&output.stderr)
        );
        binary
    })
}

/// Every variable as `name=vr`, for the host's look-ups; then, for its Model
/// Exchange solver, `:nx=` the number of continuous states (the
/// `<Derivatives>` of `<ModelStructure>`), `:ni=` the number of event
/// indicators, and per state, in order, `:state=vr` and `:derivative=vr`.
fn value_references() -> Vec<String> {
    let md = ModelDescription::from_xml(achilles::MODEL_DESCRIPTION_XML).expect("own XML");
    let mut args: Vec<String> = md
        .variables()
        .iter()
        .map(|v| format!("{}={}", v.name, v.value_reference))
        .collect();
    let derivatives = &md.model_structure.derivatives;
    args.push(format!(":nx={}", derivatives.len()));
    args.push(format!(
        ":ni={}",
        md.number_of_event_indicators.unwrap_or(0)
    ));
    for (state, derivative) in md.continuous_states().unwrap_or_else(|e| panic!("{e}")) {
        args.push(format!(":state={}", state.value_reference));
        args.push(format!(":derivative={}", derivative.value_reference));
    }
    args
}

/// `host LIBRARY GUID INSTANCES STEPS MODE name=vr... :nx=...`, under `wrapper` if any.
fn run_host(wrapper: &[&str], instances: u32, steps: u32, mode: &str) -> Output {
    let (program, wrapper_args) = match wrapper.split_first() {
        Some((program, args)) => (PathBuf::from(program), args.to_vec()),
        None => (host().clone(), vec![]),
    };
    let mut command = Command::new(program);
    command.args(wrapper_args);
    if !wrapper.is_empty() {
        command.arg(host());
    }
    command
        .arg(common::library())
        .arg(achilles::GUID)
        .arg(instances.to_string())
        .arg(steps.to_string())
        .arg(mode)
        .args(value_references())
        // mallinfo2 counts glibc's per-thread cache of free blocks as in use
        .env("GLIBC_TUNABLES", "glibc.malloc.tcache_count=0");
    command.output().expect("run the host")
}

fn describe(output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    let tail: Vec<&str> = stderr.lines().rev().take(40).collect();
    format!(
        "status {:?}\nstdout:\n{}\nstderr (last 40 lines):\n{}",
        output.status.code(),
        String::from_utf8_lossy(&output.stdout),
        tail.into_iter().rev().collect::<Vec<_>>().join("\n")
    )
}

/// The host's summary line must show Model Exchange instances that met events.
fn assert_model_exchange_ran(output: &Output) {
    let stdout = String::from_utf8_lossy(&output.stdout);
    let events = stdout
        .split_once("Model Exchange: ")
        .and_then(|(_, rest)| rest.split_once(" events"))
        .and_then(|(n, _)| n.parse::<u64>().ok());
    assert!(
        events.is_some_and(|n| n > 0),
        "no Model Exchange events: {stdout}"
    );
}

fn valgrind_found() -> bool {
    let found = Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        test_support::cannot_run("valgrind not found");
    }
    found
}

const VALGRIND: [&str; 5] = [
    "valgrind",
    "--error-exitcode=1",
    "--leak-check=full",
    "--errors-for-leak-kinds=definite",
    "--quiet",
];

fn under_valgrind(instances: u32) {
    if !valgrind_found() {
        return;
    }
    let start = Instant::now();
    let output = run_host(&VALGRIND, instances, STEPS, "valgrind");
    println!(
        "{}{instances} instances x {STEPS} steps under valgrind: {:.1} s",
        String::from_utf8_lossy(&output.stdout),
        start.elapsed().as_secs_f64()
    );
    assert_eq!(output.status.code(), Some(0), "{}", describe(&output));
    assert_model_exchange_ran(&output);
}

#[test]
fn memory_does_not_grow_with_instances_or_steps() {
    let start = Instant::now();
    let output = run_host(&[], 1000, STEPS, "measure");
    assert_eq!(output.status.code(), Some(0), "{}", describe(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("1000 instances x 10000 steps (333 Model Exchange"),
        "{stdout}"
    );
    assert_model_exchange_ran(&output);
    println!("{stdout}native: {:.1} s", start.elapsed().as_secs_f64());
}

#[test]
fn valgrind_sees_a_deliberate_leak_of_the_host() {
    if !valgrind_found() {
        return;
    }
    let output = run_host(&VALGRIND, 1, 100, "leak");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    assert!(
        stderr.contains("64 bytes in 1 blocks are definitely lost"),
        "{stderr}"
    );
}

#[test]
fn no_memory_errors_or_leaks_under_valgrind_100_instances() {
    under_valgrind(100);
}

#[test]
#[ignore = "about 250 s under valgrind on the 2-core machine: cargo test --release -p achilles --test memory -- --ignored"]
fn no_memory_errors_or_leaks_under_valgrind_1000_instances() {
    under_valgrind(1000);
}
