//! The packager: builds the Achilles shared library and writes `Achilles.fmu`
//! (`modelDescription.xml`, `binaries/linux64/Achilles.so`,
//! `documentation/index.html`).
//!
//! `cargo run --release -p fmu` writes `target/fmu/Achilles.fmu`.

mod documentation;

use clap::Parser;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::write::SimpleFileOptions;

#[derive(Parser)]
#[command(about = "Build the Achilles shared library and package it as Achilles.fmu")]
struct Args {
    /// Where to write the FMU (default: <workspace>/target/fmu/Achilles.fmu).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Package a debug build of the library instead of a release build.
    #[arg(long)]
    debug: bool,
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("fmu: {message}");
            ExitCode::FAILURE
        }
    }
}

fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).to_path_buf()
}

fn run(args: Args) -> Result<(), String> {
    let root = workspace_root();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let profile = if args.debug { "debug" } else { "release" };
    let library = build_library(&root, args.debug, &target.join(profile))?;
    let binary =
        std::fs::read(&library).map_err(|e| format!("cannot read {}: {e}", library.display()))?;
    // The library and this packager are built from the same sources, so the
    // library must carry the GUID of the XML we are about to write.
    if !contains(&binary, achilles::GUID.as_bytes()) {
        return Err(format!(
            "{} does not carry GUID {}: it was built from other sources than this packager",
            library.display(),
            achilles::GUID
        ));
    }
    let out = args
        .out
        .unwrap_or_else(|| target.join("fmu").join("Achilles.fmu"));
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let identifier = achilles::variables::MODEL_IDENTIFIER;
    let html = documentation::index_html();
    let entries: [(String, &[u8], u32); 3] = [
        (
            "modelDescription.xml".into(),
            achilles::MODEL_DESCRIPTION_XML.as_bytes(),
            0o644,
        ),
        (format!("binaries/linux64/{identifier}.so"), &binary, 0o755),
        ("documentation/index.html".into(), html.as_bytes(), 0o644),
    ];
    write_zip(&out, &entries)?;
    println!(
        "fmu: wrote {} ({} bytes, GUID {}, {profile} library)",
        out.display(),
        std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0),
        achilles::GUID
    );
    Ok(())
}

/// Runs `cargo build -p achilles --lib` and returns the shared library's path.
fn build_library(root: &Path, debug: bool, profile_dir: &Path) -> Result<PathBuf, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command
        .current_dir(root)
        .args(["build", "-p", "achilles", "--lib"]);
    if !debug {
        command.arg("--release");
    }
    let status = command
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build -p achilles failed ({status})"));
    }
    let library = profile_dir.join("libachilles.so");
    if !library.is_file() {
        return Err(format!("cargo built no {}", library.display()));
    }
    Ok(library)
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle)
}

fn write_zip(out: &Path, entries: &[(String, &[u8], u32)]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", out.display());
    // Write to a temporary name first so a failed run never leaves half an FMU.
    let partial = out.with_extension("fmu.partial");
    let file = std::fs::File::create(&partial).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, data, mode) in entries {
        // The library is stored, not deflated: every importer unpacks it on each
        // load, and inflating it was nearly half of a short `harness run`; the
        // .fmu grows from about 250 KB to 600 KB.
        let method = if name.starts_with("binaries/") {
            zip::CompressionMethod::Stored
        } else {
            zip::CompressionMethod::Deflated
        };
        let options = SimpleFileOptions::default()
            .compression_method(method)
            .unix_permissions(*mode);
        zip.start_file(name.as_str(), options)
            .map_err(|e| err(&e))?;
        zip.write_all(data).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    std::fs::rename(&partial, out).map_err(|e| err(&e))
}
