//! A packaged FMU's Windows binary under wine64: `binaries/win64/<model
//! identifier>.dll` loaded by a plain C host (`tests/hosts/win_host.c`, compiled
//! here with MinGW-w64's `x86_64-w64-mingw32-gcc` against the FMI 2.0.1 headers
//! of `tests/fixtures/fmi2`) with `LoadLibraryA`, as a Windows tool loads it.
//! The wine tests of the three FMUs (`fmu/tests/windows.rs`, with each model's
//! arguments and closed forms in `fmu/tests/windows/<fmu>.rs`) run the host once
//! per FMU and compare the records it prints with the closed forms.
//!
//! [`prepare`] unzips the DLL and `modelDescription.xml` into a temporary
//! folder (kept when the host fails) and compiles the host;
//! [`Host::run`] runs it with the test's arguments (see the host's comment),
//! and [`outcome`] turns a run that could not happen into a skip or a failure.
//! wine runs in its own prefix, `target/<profile>/wine-prefix` (made by the
//! first run, in about 3 s; 0.7 GB, mostly wine's DLLs), never the user's
//! `~/.wine`. Debian 12's wine 8.0 lacks `bcryptprimitives.dll`, which Rust's
//! std needs, so a stub of it (`tests/hosts/wine_bcryptprimitives.c`) is
//! compiled into the host's folder — never into the FMU.
//!
//! With `ACHILLES_WINDOWS=required` (tests/all.sh sets it when the Rust target
//! x86_64-pc-windows-gnu is installed, so the packager builds the DLLs) a test
//! fails when its FMU has no DLL or MinGW-w64 or wine is missing; otherwise it
//! prints why it skips and passes.

use model_description::{ModelDescription, SimpleTypeKind, VariableKind};
use std::collections::HashMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};
use tempfile::TempDir;

pub(crate) const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";
/// How long the host may take under wine (making the prefix takes a few seconds).
const WINE_TIMEOUT: Duration = Duration::from_secs(300);

/// The packaged FMU whose DLL is tested.
#[derive(Debug, Clone)]
pub struct Packaged {
    /// The `.fmu` file.
    pub fmu: PathBuf,
    /// The environment variable that names it (for messages).
    pub variable: &'static str,
    /// Whether that variable is set: a stale FMU (of other sources) that was
    /// named fails, one found by default skips.
    pub named: bool,
    /// The DLL's name, `modelDescription.xml`'s modelIdentifier.
    pub model_identifier: &'static str,
    /// The GUID the test crate was compiled with.
    pub guid: &'static str,
}

impl Packaged {
    /// The FMU at `$variable`, else where the packager writes it
    /// ([`crate::default_fmu_path`]).
    pub fn from_env(
        variable: &'static str,
        model_identifier: &'static str,
        guid: &'static str,
    ) -> Self {
        let named = std::env::var_os(variable);
        Packaged {
            fmu: named
                .clone()
                .map(PathBuf::from)
                .unwrap_or_else(|| crate::default_fmu_path(model_identifier)),
            variable,
            named: named.is_some(),
            model_identifier,
            guid,
        }
    }

    fn dll_entry(&self) -> String {
        format!("binaries/win64/{}.dll", self.model_identifier)
    }
}

/// Why the host did not run.
#[derive(Debug)]
pub enum NotRun {
    /// No DLL, MinGW-w64 or wine: a skip, unless ACHILLES_WINDOWS=required.
    Skip(String),
    /// Anything else.
    Fail(String),
}
use NotRun::{Fail, Skip};

/// Whether the DLLs must be tested (`ACHILLES_WINDOWS=required`).
pub fn required() -> bool {
    std::env::var("ACHILLES_WINDOWS").is_ok_and(|v| v == "required")
}

/// The run of a test file, `None` (each reason printed once) when its tests
/// skip; panics when the run failed, or when it cannot happen and
/// ACHILLES_WINDOWS=required.
#[track_caller]
pub fn outcome<T>(result: &Result<T, NotRun>) -> Option<&T> {
    match result {
        Ok(run) => Some(run),
        Err(Skip(why)) if required() => {
            panic!("ACHILLES_WINDOWS=required, but the win64 DLL cannot be tested: {why}")
        }
        Err(Skip(why)) => {
            // once per reason: one test file may run the host for several FMUs
            static SAID: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
            let mut said = SAID.lock().unwrap_or_else(|e| e.into_inner());
            if !said.contains(why) {
                eprintln!("skipped: {why} (ACHILLES_WINDOWS=required makes this a failure)");
                said.push(why.clone());
            }
            None
        }
        Err(Fail(why)) => panic!("{why}"),
    }
}

/// The unzipped FMU and the compiled host, ready to run.
#[derive(Debug)]
pub struct Host {
    packaged: Packaged,
    /// The temporary folder of `fmu/` (the unzipped FMU), `host/` and the
    /// host's output.
    dir: TempDir,
    wine: PathBuf,
    md: ModelDescription,
    compiled: Duration,
}

/// What the host printed, and what it ran.
#[derive(Debug)]
pub struct Run {
    /// Every line of the host's standard output.
    pub lines: Vec<String>,
    /// The unzipped FMU's folder as the host saw it (`Z:\…`).
    pub windows_dir: String,
    pub md: ModelDescription,
}

/// The `key=value` fields of one record line.
pub type Record = HashMap<String, f64>;

/// One entry of a zip file, or `None` when it is not there.
pub(crate) fn unzip(fmu: &Path, entry: &str) -> Result<Option<Vec<u8>>, String> {
    let out = Command::new("unzip")
        .arg("-p")
        .arg(fmu)
        .arg(entry)
        .output()
        .map_err(|e| format!("cannot run unzip: {e}"))?;
    // unzip exits with 11 when the entry is not in the archive
    Ok((out.status.success() && !out.stdout.is_empty()).then_some(out.stdout))
}

/// The first program of `candidates` that runs with `--version`.
pub(crate) fn first_that_runs(candidates: &[PathBuf]) -> Option<PathBuf> {
    candidates.iter().find_map(|program| {
        Command::new(program)
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .ok()
            .filter(|s| s.success())
            .map(|_| program.clone())
    })
}

/// `$WINE`, else Debian's wine64 loader, else `wine64` or `wine` on the PATH.
pub(crate) fn wine() -> Option<PathBuf> {
    let mut candidates: Vec<PathBuf> = std::env::var_os("WINE")
        .map(PathBuf::from)
        .into_iter()
        .collect();
    candidates.extend(["/usr/lib/wine/wine64", "wine64", "wine"].map(PathBuf::from));
    first_that_runs(&candidates)
}

fn compile(args: &[&OsStr], what: &str) -> Result<(), NotRun> {
    compile_with(MINGW_GCC, args, what)
}

/// `compiler args`: a failure naming `what` and quoting the compiler's errors unless it succeeds.
pub(crate) fn compile_with(compiler: &str, args: &[&OsStr], what: &str) -> Result<(), NotRun> {
    let out = Command::new(compiler)
        .args(args)
        .output()
        .map_err(|e| Fail(format!("cannot run {compiler}: {e}")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(Fail(format!(
            "{compiler} failed on {what}: {}",
            String::from_utf8_lossy(&out.stderr)
        )))
    }
}

/// `Z:\dir\…` for `/dir/…`: wine's drive Z: is the Unix root.
pub(crate) fn windows_path(path: &Path) -> String {
    format!("Z:{}", path.display()).replace('/', "\\")
}

/// `tests/` of the workspace (this crate is `tests/support`).
pub(crate) fn tests_dir() -> PathBuf {
    let support = Path::new(env!("CARGO_MANIFEST_DIR"));
    support.parent().unwrap_or(support).to_path_buf()
}

/// Unzips `modelDescription.xml` (checking the GUID and the model identifier)
/// and the DLL of `packaged`, and compiles the host and the stub; a skip when
/// there is no FMU, no DLL in it, no MinGW-w64 or no wine.
pub fn prepare(packaged: Packaged) -> Result<Host, NotRun> {
    let fmu = &packaged.fmu;
    let variable = packaged.variable;
    if !fmu.is_file() {
        return Err(Skip(format!(
            "{} does not exist: package the FMU with `cargo run --release -p fmu` \
             (or point {variable} at one)",
            fmu.display()
        )));
    }
    let xml = unzip(fmu, "modelDescription.xml")
        .map_err(Fail)?
        .ok_or_else(|| Fail(format!("{} has no modelDescription.xml", fmu.display())))?;
    let xml = String::from_utf8(xml).map_err(|e| Fail(format!("modelDescription.xml: {e}")))?;
    if !xml.contains(packaged.guid) {
        let stale = format!(
            "{} is not of these sources (its GUID is not {}): run `cargo run --release -p fmu` again",
            fmu.display(),
            packaged.guid
        );
        // (a stale FMU found by default, not named: as if there were none)
        return Err(if packaged.named {
            Fail(stale)
        } else {
            Skip(stale)
        });
    }
    let md =
        ModelDescription::from_xml(&xml).map_err(|e| Fail(format!("modelDescription.xml: {e}")))?;
    let identifiers = [
        md.co_simulation.as_ref().map(|cs| &cs.model_identifier),
        md.model_exchange.as_ref().map(|me| &me.model_identifier),
    ];
    if identifiers
        .iter()
        .any(|id| !matches!(id, Some(id) if *id == packaged.model_identifier))
    {
        return Err(Fail(format!(
            "{}: the model identifiers (Co-Simulation, Model Exchange) are {identifiers:?}, \
             not both {}",
            fmu.display(),
            packaged.model_identifier
        )));
    }
    let entry = packaged.dll_entry();
    let Some(dll) = unzip(fmu, &entry).map_err(Fail)? else {
        return Err(Skip(format!(
            "{} has no {entry}: the packager builds it when the Rust target \
             x86_64-pc-windows-gnu and {MINGW_GCC} are installed (its \"Windows skipped\" \
             line says what is missing)",
            fmu.display()
        )));
    };
    if first_that_runs(&[PathBuf::from(MINGW_GCC)]).is_none() {
        return Err(Skip(format!(
            "{MINGW_GCC} does not run (Debian: apt-get install gcc-mingw-w64-x86-64)"
        )));
    }
    let wine = wine().ok_or_else(|| {
        Skip("wine does not run (Debian: apt-get install wine64 wine)".to_string())
    })?;
    let io = |e: std::io::Error| Fail(e.to_string());

    // The unzipped FMU, the host and the stub.
    let dir = tempfile::Builder::new()
        .prefix(&format!(
            "{}-windows-",
            packaged.model_identifier.to_lowercase()
        ))
        .tempdir()
        .map_err(io)?;
    let unzipped = dir.path().join("fmu");
    let binaries = unzipped.join("binaries").join("win64");
    std::fs::create_dir_all(&binaries).map_err(io)?;
    std::fs::create_dir_all(unzipped.join("resources")).map_err(io)?;
    std::fs::write(
        binaries.join(format!("{}.dll", packaged.model_identifier)),
        &dll,
    )
    .map_err(io)?;
    std::fs::write(unzipped.join("modelDescription.xml"), &xml).map_err(io)?;

    let started = Instant::now();
    let hosts = tests_dir().join("hosts");
    let host_dir = dir.path().join("host");
    std::fs::create_dir_all(&host_dir).map_err(io)?;
    let host = host_dir.join("win_host.exe");
    let fixtures = tests_dir().join("fixtures").join("fmi2");
    let source = hosts.join("win_host.c");
    compile(
        &[
            "-O2".as_ref(),
            "-std=c11".as_ref(),
            "-Wall".as_ref(),
            "-Wextra".as_ref(),
            "-I".as_ref(),
            fixtures.as_os_str(),
            "-o".as_ref(),
            host.as_os_str(),
            source.as_os_str(),
        ],
        "tests/hosts/win_host.c",
    )?;
    compile_stub(&host_dir)?;
    Ok(Host {
        packaged,
        dir,
        wine,
        md,
        compiled: started.elapsed(),
    })
}

impl Host {
    /// The FMU's `modelDescription.xml`, for the host's arguments.
    pub fn model_description(&self) -> &ModelDescription {
        &self.md
    }

    /// Runs the host under wine with `args` (after FMU_DIR, MODEL_IDENTIFIER and
    /// GUID); a failure unless it exits with 0 and its last line is `done`.
    pub fn run(self, args: &[String]) -> Result<Run, NotRun> {
        let Host {
            packaged,
            dir,
            wine,
            md,
            compiled,
        } = self;
        let host_dir = dir.path().join("host");
        let windows_dir = windows_path(&dir.path().join("fmu"));
        let mut all: Vec<String> = vec![
            windows_dir.clone(),
            packaged.model_identifier.into(),
            packaged.guid.into(),
        ];
        all.extend(args.iter().cloned());
        let ran = Instant::now();
        let WineRun {
            status,
            stdout,
            stderr,
            prefix,
            new_prefix,
        } = run_under_wine(&wine, &host_dir.join("win_host.exe"), &all, dir.path())?;
        eprintln!(
            "win_host ({}.dll): compiled in {:.1} s, ran under {} in {:.1} s ({} prefix {})",
            packaged.model_identifier,
            compiled.as_secs_f64(),
            wine.display(),
            ran.elapsed().as_secs_f64(),
            if new_prefix { "making the" } else { "in the" },
            prefix.display()
        );
        let lines: Vec<String> = stdout.lines().map(str::to_string).collect();
        if !(status.success() && lines.last().map(String::as_str) == Some("done")) {
            return Err(Fail(format!(
                "win_host under {} failed on {}.dll ({status}; the FMU and the host are kept \
                 in {}; WINEPREFIX={}, delete it to have it made again):\n{stdout}\n--- stderr \
                 (with wine's err: lines) ---\n{stderr}",
                wine.display(),
                packaged.model_identifier,
                dir.keep().display(),
                prefix.display()
            )));
        }
        Ok(Run {
            lines,
            windows_dir,
            md,
        })
    }
}

/// The `bcryptprimitives.dll` stub, compiled into `host_dir`: beside the host, never in
/// the FMU (see the stub's comment).
pub(crate) fn compile_stub(host_dir: &Path) -> Result<(), NotRun> {
    let stub = host_dir.join("bcryptprimitives.dll");
    let stub_source = tests_dir().join("hosts").join("wine_bcryptprimitives.c");
    compile(
        &[
            "-shared".as_ref(),
            "-O2".as_ref(),
            "-Wall".as_ref(),
            "-o".as_ref(),
            stub.as_os_str(),
            stub_source.as_os_str(),
            "-ladvapi32".as_ref(),
        ],
        "tests/hosts/wine_bcryptprimitives.c",
    )
}

/// What a program printed under wine.
pub(crate) struct WineRun {
    pub status: ExitStatus,
    pub stdout: String,
    pub stderr: String,
    /// The prefix, and whether this run made it.
    pub prefix: PathBuf,
    pub new_prefix: bool,
}

/// Runs `exe` (in `host_dir`, beside the stub) with `args` under `wine` in the tests'
/// own prefix, its output in files of `dir`.
pub(crate) fn run_under_wine(
    wine: &Path,
    exe: &Path,
    args: &[impl AsRef<OsStr>],
    dir: &Path,
) -> Result<WineRun, NotRun> {
    let io = |e: std::io::Error| Fail(e.to_string());
    let host_dir = exe.parent().unwrap_or(dir);
    // target/<profile>/wine-prefix, beside the test executable's deps/
    let test = std::env::current_exe().map_err(io)?;
    let prefix = test
        .parent()
        .and_then(Path::parent)
        .ok_or_else(|| {
            Fail(format!(
                "{} is not in target/<profile>/deps",
                test.display()
            ))
        })?
        .join("wine-prefix");
    let new_prefix = !prefix.exists();
    // Files, not pipes: wineserver, which outlives the host by a few seconds,
    // inherits them.
    let (stdout_path, stderr_path) = (dir.join("stdout"), dir.join("stderr"));
    let mut command = Command::new(wine);
    command
        .current_dir(host_dir)
        .arg(exe)
        .args(args)
        .env("WINEPREFIX", &prefix)
        .env("WINEARCH", "win64")
        // errors yes (a missing DLL is one), wine's many "fixme" notes no
        .env("WINEDEBUG", "fixme-all")
        // no Mono and Gecko installer dialogs while the prefix is made, no
        // menu entries in $HOME
        .env("WINEDLLOVERRIDES", "mscoree,mshtml=;winemenubuilder.exe=d")
        // no windows on the developer's display
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&stdout_path).map_err(io)?)
        .stderr(std::fs::File::create(&stderr_path).map_err(io)?);
    let status = run_with_timeout(command, WINE_TIMEOUT)?;
    Ok(WineRun {
        status,
        stdout: std::fs::read_to_string(&stdout_path).map_err(io)?,
        stderr: std::fs::read_to_string(&stderr_path).map_err(io)?,
        prefix,
        new_prefix,
    })
}

/// Runs `command` to its end, killing it (by its process id) if it takes
/// longer than `limit`.
fn run_with_timeout(mut command: Command, limit: Duration) -> Result<ExitStatus, NotRun> {
    let mut child = command
        .spawn()
        .map_err(|e| Fail(format!("cannot start {command:?}: {e}")))?;
    crate::hang::wait_within(&mut child, limit, &format!("{command:?}")).map_err(Fail)
}

impl Run {
    /// The `key=value` fields of the lines that start with `tag `; panics,
    /// naming the field, on one that is not `key=number`.
    pub fn records(&self, tag: &str) -> Vec<Record> {
        self.lines
            .iter()
            .filter_map(|l| l.strip_prefix(tag)?.strip_prefix(' '))
            .map(|fields| {
                fields
                    .split_whitespace()
                    .map(|field| {
                        let (key, value) = field
                            .split_once('=')
                            .unwrap_or_else(|| panic!("not key=value: {field}"));
                        let value: f64 = value
                            .parse()
                            .unwrap_or_else(|e| panic!("{key}={value}: {e}"));
                        (key.to_string(), value)
                    })
                    .collect()
            })
            .collect()
    }

    /// fmi2GetVersion is "2.0", fmi2GetTypesPlatform "default", and the host
    /// got to its end.
    pub fn assert_loads_as_fmi_2_0(&self) {
        for line in ["version 2.0", "platform default"] {
            assert!(
                self.lines.iter().any(|l| l == line),
                "no line {line:?}: {:?}",
                self.lines
            );
        }
        assert_eq!(self.lines.last().map(String::as_str), Some("done"));
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) after the Co-Simulation run is
    /// `expected` (its last communication point), to 1e-9 s.
    pub fn assert_last_successful_time(&self, expected: f64) {
        let end = self.records("cs-end");
        let last_time = field(&end[0], "lastSuccessfulTime");
        assert!((last_time - expected).abs() < 1e-9, "{last_time}");
    }

    /// fmi2Instantiate was given `file:///Z:/…/resources` and logs (logCalls)
    /// the Windows path `Z:/…/resources` it resolved, with no `/` before the
    /// drive.
    pub fn assert_the_resource_location_is_a_windows_path(&self) {
        let uri = self
            .lines
            .iter()
            .find_map(|l| l.strip_prefix("location "))
            .expect("the host prints the location");
        let path = format!("{}\\resources", self.windows_dir).replace('\\', "/");
        assert!(uri.starts_with("file:///Z:/"), "{uri}");
        let logged: Vec<&String> = self
            .lines
            .iter()
            .filter(|l| l.starts_with("log ") && l.contains("resources"))
            .collect();
        assert!(
            logged.iter().any(|l| l.contains(&format!("\"{path}\""))),
            "fmi2Instantiate does not log the resource folder {path}: {logged:?}"
        );
        assert!(
            !logged.iter().any(|l| l.contains("\"/Z:")),
            "a '/' before the drive: {logged:?}"
        );
    }
}

/// The value of `key` in `record`; panics naming it when it is not there.
pub fn field(record: &Record, key: &str) -> f64 {
    *record
        .get(key)
        .unwrap_or_else(|| panic!("no {key} in {record:?}"))
}

/// The host's `vr:NAME=VR` for every variable.
pub fn value_references(md: &ModelDescription) -> Vec<String> {
    md.variables()
        .iter()
        .map(|v| format!("vr:{}={}", v.name, v.value_reference))
        .collect()
}

/// The code of enumeration item `item` of the enumeration variable `name`;
/// panics, naming them, when there is none.
pub fn enumeration_item(md: &ModelDescription, name: &str, item: &str) -> i32 {
    let variable = md
        .variable(name)
        .unwrap_or_else(|| panic!("no variable {name}"));
    let VariableKind::Enumeration(e) = &variable.kind else {
        panic!("{name} is not an Enumeration");
    };
    md.type_definitions
        .iter()
        .flat_map(|t| &t.simple_types)
        .filter(|t| t.name == e.declared_type)
        .find_map(|t| match &t.kind {
            SimpleTypeKind::Enumeration(e) => e.items.iter().find(|i| i.name == item),
            _ => None,
        })
        .unwrap_or_else(|| panic!("{name} has no item {item}"))
        .value
}

/// The host's Model Exchange arguments: `nx=`, `ni=`, then per state, in the
/// order of `<Derivatives>`, `state=VR` and `derivative=VR`; panics when
/// `<Derivatives>` names no state.
pub fn model_exchange_arguments(md: &ModelDescription) -> Vec<String> {
    let derivatives = &md.model_structure.derivatives;
    let mut args = vec![
        format!("nx={}", derivatives.len()),
        format!("ni={}", md.number_of_event_indicators.unwrap_or(0)),
    ];
    for (state, derivative) in md.continuous_states().unwrap_or_else(|e| panic!("{e}")) {
        args.push(format!("state={}", state.value_reference));
        args.push(format!("derivative={}", derivative.value_reference));
    }
    args
}
