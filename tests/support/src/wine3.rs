//! A packaged FMI 3.0 FMU's Windows DLL under wine64 against its Linux library: one plain C
//! host (`tests/hosts/fmi3_host.c`, against the FMI 3.0 headers of `tests/fixtures/fmi3`),
//! compiled with MinGW-w64 to load `binaries/x86_64-windows/<id>.dll` with `LoadLibraryA`
//! under wine, and with the system's `cc` to load `binaries/x86_64-linux/<id>.so` with
//! `dlopen`, each run once with the same arguments. The wine prefix, the skips and
//! `ACHILLES_WINDOWS=required` are those of [`crate::wine`].

use crate::wine::{
    compile_stub, compile_with, first_that_runs, run_under_wine, tests_dir, unzip, windows_path,
    NotRun, WineRun, MINGW_GCC,
};
use model_description::ModelDescription;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;
use NotRun::{Fail, Skip};

/// What the host printed with each build of the FMU.
#[derive(Debug)]
pub struct Runs {
    /// Every line of the Windows DLL's run under wine.
    pub windows: Vec<String>,
    /// Every line of the Linux library's run.
    pub linux: Vec<String>,
    pub md: ModelDescription,
}

/// The FMU's `modelDescription.xml` if it is an FMI 3.0 description of `model_identifier`
/// with `token`, else why not (a stale FMU fails when `named`, skips when found by default).
pub fn description(
    fmu: &Path,
    model_identifier: &str,
    token: &str,
    named: bool,
) -> Result<ModelDescription, NotRun> {
    if !fmu.is_file() {
        return Err(Skip(format!(
            "{} does not exist: package the FMUs with `cargo run --release -p fmu`",
            fmu.display()
        )));
    }
    let xml = unzip(fmu, "modelDescription.xml")
        .map_err(Fail)?
        .ok_or_else(|| Fail(format!("{} has no modelDescription.xml", fmu.display())))?;
    let xml = String::from_utf8(xml).map_err(|e| Fail(format!("modelDescription.xml: {e}")))?;
    let md = ModelDescription::from_xml(&xml)
        .map_err(|e| Fail(format!("{}: modelDescription.xml: {e}", fmu.display())))?;
    if md.fmi_version != "3.0" || md.guid != token {
        let stale = format!(
            "{} is not the FMI 3.0 FMU of these sources (fmiVersion {}, instantiationToken {}, \
             not {token}): run `cargo run --release -p fmu` again",
            fmu.display(),
            md.fmi_version,
            md.guid
        );
        return Err(if named { Fail(stale) } else { Skip(stale) });
    }
    let cs = md
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.as_str());
    if cs != Some(model_identifier) {
        return Err(Fail(format!(
            "{}: the Co-Simulation model identifier is {cs:?}, not {model_identifier}",
            fmu.display()
        )));
    }
    Ok(md)
}

/// Unzips `binaries/<platform>/<id>.<ext>` of `fmu` into `dir/fmu`; a skip when it is not there.
fn unpack(fmu: &Path, dir: &Path, platform: &str, file: &str) -> Result<PathBuf, NotRun> {
    let entry = format!("binaries/{platform}/{file}");
    let Some(bytes) = unzip(fmu, &entry).map_err(Fail)? else {
        return Err(Skip(format!(
            "{} has no {entry}: the packager builds it when the Rust target \
             x86_64-pc-windows-gnu and {MINGW_GCC} are installed",
            fmu.display()
        )));
    };
    let io = |e: std::io::Error| Fail(e.to_string());
    let path = dir.join("fmu").join("binaries").join(platform).join(file);
    std::fs::create_dir_all(path.parent().unwrap_or(dir)).map_err(io)?;
    std::fs::write(&path, bytes).map_err(io)?;
    Ok(path)
}

/// The host compiled by `compiler` into `out`, with `extra` arguments after the source.
fn compile_host(compiler: &str, out: &Path, extra: &[&str]) -> Result<(), NotRun> {
    let source = tests_dir().join("hosts").join("fmi3_host.c");
    let headers = tests_dir().join("fixtures").join("fmi3");
    let mut args: Vec<&OsStr> = ["-O2", "-std=c11", "-Wall", "-Wextra", "-Werror", "-I"]
        .map(OsStr::new)
        .to_vec();
    args.extend([
        headers.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        source.as_os_str(),
    ]);
    args.extend(extra.iter().map(OsStr::new));
    compile_with(compiler, &args, "tests/hosts/fmi3_host.c")
}

/// The lines a run printed, or a failure with its output unless it ended with `done`.
fn lines_of(
    what: &str,
    ok: bool,
    stdout: &str,
    stderr: &str,
    kept: &Path,
) -> Result<Vec<String>, NotRun> {
    let lines: Vec<String> = stdout.lines().map(str::to_string).collect();
    if ok && lines.last().map(String::as_str) == Some("done") {
        return Ok(lines);
    }
    Err(Fail(format!(
        "fmi3_host failed on {what} (the FMU and the hosts are in {}):\n{stdout}\n--- stderr ---\n{stderr}",
        kept.display()
    )))
}

/// Runs the host on the DLL under wine and on the Linux library of the FMI 3.0 FMU at `fmu`
/// (`named`: by an environment variable) with `args` (after LIBRARY, TOKEN and RESOURCE_PATH).
pub fn run(
    fmu: &Path,
    model_identifier: &str,
    token: &str,
    named: bool,
    args: &[String],
) -> Result<Runs, NotRun> {
    let md = description(fmu, model_identifier, token, named)?;
    let io = |e: std::io::Error| Fail(e.to_string());
    let dir = tempfile::Builder::new()
        .prefix(&format!(
            "{}-fmi3-windows-",
            model_identifier.to_lowercase()
        ))
        .tempdir()
        .map_err(io)?;
    let dll = unpack(
        fmu,
        dir.path(),
        "x86_64-windows",
        &format!("{model_identifier}.dll"),
    )?;
    let so = unpack(
        fmu,
        dir.path(),
        "x86_64-linux",
        &format!("{model_identifier}.so"),
    )?;
    let resources = dir.path().join("fmu").join("resources");
    std::fs::create_dir_all(&resources).map_err(io)?;
    if first_that_runs(&[PathBuf::from(MINGW_GCC)]).is_none() {
        return Err(Skip(format!(
            "{MINGW_GCC} does not run (Debian: apt-get install gcc-mingw-w64-x86-64)"
        )));
    }
    let wine = crate::wine::wine().ok_or_else(|| {
        Skip("wine does not run (Debian: apt-get install wine64 wine)".to_string())
    })?;
    let host_dir = dir.path().join("host");
    std::fs::create_dir_all(&host_dir).map_err(io)?;
    let (exe, native) = (host_dir.join("fmi3_host.exe"), host_dir.join("fmi3_host"));
    compile_host(MINGW_GCC, &exe, &[])?;
    compile_host("cc", &native, &["-ldl"])?;
    compile_stub(&host_dir)?;

    let mut windows_args = vec![
        windows_path(&dll),
        token.to_string(),
        format!("{}\\", windows_path(&resources)),
    ];
    windows_args.extend(args.iter().cloned());
    let WineRun {
        status,
        stdout,
        stderr,
        ..
    } = run_under_wine(&wine, &exe, &windows_args, dir.path())?;
    let windows = lines_of(
        "the DLL under wine",
        status.success(),
        &stdout,
        &stderr,
        dir.path(),
    );
    let linux_run = Command::new(&native)
        .arg(&so)
        .arg(token)
        .arg(format!("{}/", resources.display()))
        .args(args)
        .output()
        .map_err(|e| Fail(format!("cannot run {}: {e}", native.display())))?;
    let linux = lines_of(
        "the Linux library",
        linux_run.status.success(),
        &String::from_utf8_lossy(&linux_run.stdout),
        &String::from_utf8_lossy(&linux_run.stderr),
        dir.path(),
    );
    match (windows, linux) {
        (Ok(windows), Ok(linux)) => Ok(Runs { windows, linux, md }),
        (Err(e), _) | (_, Err(e)) => {
            let _ = dir.keep();
            Err(e)
        }
    }
}

/// The host's arguments for the 2.0 wine host's `args` (`tests/hosts/win_host.c`'s
/// `int:`, `real:`, `cs:`, `cs@K:`, `out:`, `cs.h=`, `cs.steps=`, `me.h=`, `me.steps=`
/// by name), by value reference and FMI 3.0 type from `md`: an Enumeration is set as Int64,
/// an Int32 as Int32. The 2.0 host's Model Exchange inputs (`me:`, `ramp:`, the states) have
/// no counterpart: both instances of the 3.0 host take the `cs:` values.
pub fn translate(md: &ModelDescription, args: &[String]) -> Vec<String> {
    let vr = |name: &str| {
        md.variable(name)
            .unwrap_or_else(|| panic!("no variable {name} in the FMI 3.0 description"))
            .value_reference
    };
    let mut out = Vec::new();
    for arg in args {
        let (key, value) = arg.split_once('=').unwrap_or((arg, ""));
        if let Some(name) = key.strip_prefix("out:") {
            out.push(format!("out:{}", vr(name)));
        } else if let Some(name) = key.strip_prefix("int:") {
            let variable = md
                .variable(name)
                .unwrap_or_else(|| panic!("no variable {name}"));
            let kind = match variable.kind {
                model_description::VariableKind::Enumeration(_) => "i64",
                _ => "i32",
            };
            out.push(format!("{kind}:{}={value}", vr(name)));
        } else if let Some(name) = key
            .strip_prefix("real:")
            .or_else(|| key.strip_prefix("cs:"))
        {
            out.push(format!("f64:{}={value}", vr(name)));
        } else if let Some((step, name)) = key.strip_prefix("cs@").and_then(|k| k.split_once(':')) {
            out.push(format!("at@{step}:{}={value}", vr(name)));
        } else if let Some(setting) = key.strip_prefix("cs.") {
            out.push(format!("{setting}={value}"));
        } else if key == "me.h" || key == "me.steps" {
            out.push(arg.clone());
        }
    }
    out
}
