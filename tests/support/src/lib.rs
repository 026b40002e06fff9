//! What the workspace's integration tests share: the Achilles library and FMU under
//! test, the standard's list of FMI 2.0 functions and the least-squares [`sine_fit`]; [`fmus`]: every FMU as the
//! checks all FMUs pass take it; [`by_name`]: variables by name through the C ABI;
//! [`wine`]: the packaged FMUs' win64 DLLs under wine64; [`binary`]: the packaged Linux libraries' portability;
//! [`conformance`]: the exports and the modelDescription.xml against the standard;
//! [`hang`]: hang guards for hostile inputs, which print their time instead of asserting it;
//! [`fuzz`]: the property-based fuzzers' runner and text edits; [`hostile_c3d`]: hostile C3D
//! files patched from the real ones of data/.
//!
//! With `ACHILLES_FMU` set (as `tests/all.sh` sets it), the library under test is the
//! binary packaged in that `.fmu` — the portable library users get; otherwise the
//! cdylib cargo built next to the test executable (`cargo test` alone).

pub mod binary;
pub mod by_name;
pub mod conformance;
pub mod fmus;
pub mod fuzz;
pub mod hang;
pub mod hostile_c3d;
pub mod wine;
pub mod wine3;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, OnceLock};
use tempfile::TempDir;

/// The library under test, and where it comes from (for messages).
///
/// `guid` is the GUID the test crate was compiled with: a packaged FMU from other
/// sources is refused, so that a stale `.fmu` is never what passes.
pub fn achilles_library(guid: &str) -> &'static Path {
    library_under_test("ACHILLES_FMU", "Achilles", "achilles_fmu", guid)
}

/// The library of `<model identifier>.fmu` under test: `binaries/linux64/<id>.so` of the
/// FMU at `$variable` when that is set, else `lib<stem>.so` cargo built; found once per
/// process.
pub(crate) fn library_under_test(
    variable: &str,
    model_identifier: &str,
    stem: &str,
    guid: &str,
) -> &'static Path {
    static LIBRARIES: Mutex<Vec<(String, &'static Path)>> = Mutex::new(Vec::new());
    let mut libraries = LIBRARIES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, path)) = libraries.iter().find(|(id, _)| id == model_identifier) {
        return path;
    }
    let path = match std::env::var_os(variable) {
        Some(fmu) => packaged(Path::new(&fmu), guid, model_identifier),
        None => built(stem),
    };
    let path: &'static Path = Box::leak(path.into_boxed_path());
    libraries.push((model_identifier.to_string(), path));
    path
}

/// The packaged FMU: `$ACHILLES_FMU`, else the one the packager writes,
/// `$CARGO_TARGET_DIR/fmu/Achilles.fmu` or `<workspace>/target/fmu/Achilles.fmu`
/// (which may not exist, or be of other sources: see [`achilles_library`]).
pub fn packaged_fmu_path() -> PathBuf {
    if let Some(path) = std::env::var_os("ACHILLES_FMU") {
        return PathBuf::from(path);
    }
    default_fmu_path("Achilles")
}

/// Where the packager writes `<model identifier>.fmu`:
/// `$CARGO_TARGET_DIR/fmu/` or `<workspace>/target/fmu/`.
pub fn default_fmu_path(model_identifier: &str) -> PathBuf {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(|dir| workspace.join(dir))
        .unwrap_or_else(|| workspace.join("target"));
    target.join("fmu").join(format!("{model_identifier}.fmu"))
}

/// The 44 function names of the FMI 2.0 standard's `fmi2Functions.h` (its
/// `FMI2_Export fmi2XxxTYPE fmi2Xxx;` lines), from `tests/fixtures/fmi2/`.
pub fn standard_fmi2_functions() -> Vec<String> {
    let header = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../fixtures/fmi2/fmi2Functions.h"
    );
    let text = std::fs::read_to_string(header).unwrap_or_else(|e| panic!("{header}: {e}"));
    let names: Vec<String> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("FMI2_Export "))
        .filter_map(|l| l.split_whitespace().nth(1))
        .map(|name| name.trim_end_matches(';').to_string())
        .collect();
    assert_eq!(names.len(), 44, "{header} declares 44 functions");
    names
}

/// `binaries/linux64/<model identifier>.so` of `fmu`, unzipped beside the test executable.
fn packaged(fmu: &Path, guid: &str, model_identifier: &str) -> PathBuf {
    let unzip = |entry: &str| {
        let out = Command::new("unzip")
            .arg("-p")
            .arg(fmu)
            .arg(entry)
            .output()
            .unwrap_or_else(|e| panic!("cannot run unzip on {}: {e}", fmu.display()));
        assert!(
            out.status.success() && !out.stdout.is_empty(),
            "{}: no {entry} in it ({})",
            fmu.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let xml = String::from_utf8_lossy(&unzip("modelDescription.xml")).into_owned();
    assert!(
        xml.contains(guid),
        "{} is not of these sources (its GUID is not {guid}): run `cargo run --release -p fmu` again",
        fmu.display()
    );
    // One folder per GUID, reused by every run of these sources: nothing piles up.
    let dir = executable_dir().join(format!("packaged-{}", folder_name(guid)));
    std::fs::create_dir_all(&dir).expect("a folder beside the test executable");
    let library = dir.join(format!("{model_identifier}.so"));
    replace_file(
        &library,
        &unzip(&format!("binaries/linux64/{model_identifier}.so")),
    );
    library
}

/// `lib<crate>.so` cargo built for this test run (`target/<profile>/deps/`, or
/// `target/<profile>/`).
pub(crate) fn built(crate_name: &str) -> PathBuf {
    let deps = executable_dir();
    let file = format!("lib{crate_name}.so");
    let candidates = [
        deps.join(&file),
        deps.parent().map(|p| p.join(&file)).unwrap_or_default(),
    ];
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .unwrap_or_else(|| {
            panic!(
                "{file} not found in {candidates:?}: run `cargo build -p {}`",
                crate_name.replace('_', "-")
            )
        })
}

fn executable_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    exe.parent().expect("target/<profile>/deps").to_path_buf()
}

/// An unzipped FMU: `modelDescription.xml` (the text `xml`), `binaries/linux64/<model
/// identifier>.so` (a copy of `library`) and an empty `resources/`, in a fresh
/// temporary folder that is removed when the returned [`TempDir`] is dropped.
pub fn unzipped_fmu(library: &Path, model_identifier: &str, xml: &str) -> TempDir {
    let dir = TempDir::new().expect("a temporary folder");
    lay_out(dir.path(), library, model_identifier, xml);
    dir
}

/// The Achilles FMU under test (the library of [`achilles_library`]) unzipped once per
/// test process, for tests that share one `Fmu`: in `target/<profile>/test-fmu-<GUID>/`,
/// the same folder on every run of these sources, rewritten at the start of each
/// process, so that runs leave nothing behind.
pub fn shared_achilles_fmu(guid: &str, xml: &str) -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = executable_dir()
            .parent()
            .expect("target/<profile>")
            .join(format!("test-fmu-{}", folder_name(guid)));
        lay_out(&dir, achilles_library(guid), "Achilles", xml);
        dir
    })
}

/// max |a − e| over the range of e: how far a run is from its closed form.
pub fn relative_to_range(actual: &[f64], expected: &[f64]) -> f64 {
    let (lo, hi) = expected
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    actual
        .iter()
        .zip(expected)
        .map(|(a, e)| (a - e).abs())
        .fold(0.0, f64::max)
        / (hi - lo)
}

/// Amplitude and phase (rad) of the `frequency` Hz component of `y(t)` over the samples
/// `range`, by least squares on sin and cos: y ≈ a·sin(2πft) + b·cos(2πft) gives
/// amplitude √(a² + b²) and phase atan2(b, a).
pub fn sine_fit(t: &[f64], y: &[f64], frequency: f64, range: std::ops::Range<usize>) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in range {
        let (s, c) = (std::f64::consts::TAU * frequency * t[k]).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y[k] * s;
        yc += y[k] * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
}

/// Whether this is a CI run (`CI=true`): then a test whose tool is missing fails.
pub fn is_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// A check that cannot run because `reason` (a tool or a setting is missing): under
/// `CI=true` a failure, elsewhere a skip that says so on stdout.
pub fn cannot_run(reason: &str) {
    assert!(
        !is_ci(),
        "{reason}: under CI=true this is a failure, not a skip"
    );
    println!("skipped: {reason}");
}

fn lay_out(dir: &Path, library: &Path, model_identifier: &str, xml: &str) {
    let binaries = dir.join("binaries").join("linux64");
    std::fs::create_dir_all(&binaries).expect("binaries/linux64");
    std::fs::create_dir_all(dir.join("resources")).expect("resources");
    let bytes =
        std::fs::read(library).unwrap_or_else(|e| panic!("cannot read {}: {e}", library.display()));
    replace_file(&binaries.join(format!("{model_identifier}.so")), &bytes);
    replace_file(&dir.join("modelDescription.xml"), xml.as_bytes());
}

/// Writes `bytes` to a temporary name beside `path`, then renames it over `path`: a
/// process that has the old library mapped keeps its (unlinked) copy intact.
fn replace_file(path: &Path, bytes: &[u8]) {
    let temporary = path.with_extension(format!("new-{}", std::process::id()));
    std::fs::write(&temporary, bytes)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", temporary.display()));
    std::fs::rename(&temporary, path)
        .unwrap_or_else(|e| panic!("cannot rename to {}: {e}", path.display()));
}

/// `{8-4-4-4-12}` as a folder name: the hex digits.
fn folder_name(guid: &str) -> String {
    guid.chars().filter(char::is_ascii_alphanumeric).collect()
}

/// max |a − e| relative to the range of e (of |e|, at least 1, when e is constant):
/// the error measure of the closed-form tests.
pub fn max_relative_error(actual: &[f64], expected: &[f64]) -> f64 {
    assert_eq!(actual.len(), expected.len());
    let (lo, hi) = expected
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    let scale = if hi > lo { hi - lo } else { hi.abs().max(1.0) };
    actual
        .iter()
        .zip(expected)
        .map(|(a, e)| (a - e).abs())
        .fold(0.0, f64::max)
        / scale
}
