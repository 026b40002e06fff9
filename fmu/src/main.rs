//! The packager: builds the shared library of every FMU of the workspace
//! ([`PACKAGES`]: the cdylibs `achilles-fmu`, `ankle-segment-fmu` and
//! `balance-controller-fmu`), takes each one's `modelDescription.xml`, GUID and
//! table from its model library (linked here: a model library exports no C
//! symbol, its thin cdylib does) and writes
//! `<model identifier>.fmu` for each (`modelDescription.xml`,
//! `binaries/linux64/<id>.so`, `binaries/win64/<id>.dll` when it can build
//! one, `documentation/index.html`).
//!
//! `cargo run --release -p fmu` writes `target/fmu/Achilles.fmu`,
//! `target/fmu/AnkleSegment.fmu` and `target/fmu/BalanceController.fmu` (FMI 2.0),
//! `target/fmu/3.0/` the same three as FMI 3.0 (from `achilles-fmu3`, `ankle-segment-fmu3`,
//! `balance-controller-fmu3`: each description
//! from `fmi3::build`, its binaries in `binaries/x86_64-linux/` and
//! `binaries/x86_64-windows/`, the same checks, its DLL's exports those of
//! `fmi3Functions.h`), then
//! `target/ssp/<Name>.ssp` for every example system
//! `examples/<name>/SystemStructure.ssd` ([`ssp`]). The six libraries of a platform are
//! built in one cargo run (their shared dependencies once, their links side by side) with the
//! profile `fmu-lib` (fat LTO, one codegen unit). Each library is
//! built with cargo-zigbuild for `x86_64-unknown-linux-gnu.2.17`, so that it runs
//! on any Linux with glibc 2.17 or newer (the manylinux2014 baseline), not only
//! on machines with this one's glibc. cargo-zigbuild and zig (the PyPI packages
//! `cargo-zigbuild` and `ziglang`, prebuilt wheels) are installed into one venv,
//! `<target>/tools/ziglang`, the first time they are missing.
//! `--native` builds with plain `cargo build` instead.
//!
//! Before packaging, the packager reads the library's ELF dynamic section and
//! symbol version requirements ([`elf`]) and refuses a library that needs a
//! glibc symbol newer than 2.17 or a shared library outside the C runtime.
//!
//! The Windows DLL is built for `x86_64-pc-windows-gnu`, linked by MinGW-w64's
//! `x86_64-w64-mingw32-gcc` (Debian's gcc-mingw-w64-x86-64), when both that Rust
//! target and that linker are installed; otherwise the FMU is Linux only, and the
//! packager says so in one line (`--windows` makes that an error, `--no-windows`
//! skips the build). It is a second `--target` of the Linux libraries' cargo-zigbuild
//! run, so that their build scripts and proc macros are built once, unless the caller
//! sets `RUSTFLAGS` (then, and with `--native`, `cargo build --target
//! x86_64-pc-windows-gnu` after the Linux run). (zig is no substitute for MinGW-w64's
//! linker: its windows-gnu link exports every Rust symbol, about 1750, instead of the
//! 44 functions.) The packager reads
//! the DLL's PE export and import tables ([`pe`]) and refuses one that does not
//! export exactly the 44 functions of the standard's `fmi2Functions.h` or that
//! imports a DLL other than Windows' own (such as MinGW's libwinpthread-1.dll,
//! which a Windows machine does not have).

mod bytes;
mod documentation;
mod elf;
mod pe;
mod ssp;

use clap::Parser;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::write::SimpleFileOptions;

/// The cargo-zigbuild release installed into `<target>/tools/ziglang` (PyPI package
/// `cargo-zigbuild`: a prebuilt wheel, seconds to install where `cargo install` compiles
/// for minutes).
const ZIGBUILD_VERSION: &str = "0.24.1";
/// The zig release installed into `<target>/tools/ziglang` (PyPI package `ziglang`).
const ZIGLANG_VERSION: &str = "0.17.1";
/// The Rust target the portable library is built for; cargo-zigbuild reads the
/// glibc version to link against from the suffix of the `--target` it is given.
const TARGET: &str = "x86_64-unknown-linux-gnu";
/// The oldest glibc the packaged library must load on (manylinux2014).
const GLIBC: &str = "2.17";
/// The newest symbol version of each versioned library the FMU may link, as
/// manylinux2014 allows them (glibc 2.17 and the libgcc_s of GCC 4.8).
const VERSION_LIMITS: [(&str, &str); 2] = [("GLIBC_", GLIBC), ("GCC_", "4.8.0")];
/// The shared libraries the FMU may need: the C runtime and the dynamic loader.
const ALLOWED_LIBRARIES: [&str; 7] = [
    "libc.so.6",
    "libm.so.6",
    "libgcc_s.so.1",
    "libpthread.so.0",
    "libdl.so.2",
    "librt.so.1",
    "ld-linux-x86-64.so.2",
];
/// The Rust target of the Windows DLL.
const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";
/// Its linker (Debian's gcc-mingw-w64-x86-64), unless
/// `CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER` names another.
const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";
const WINDOWS_LINKER_VARIABLE: &str = "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER";
/// The DLLs' target's rustflags: the caller's, read by [`windows_rustflags`]; and ours with
/// them when the DLLs share the Linux libraries' run.
const WINDOWS_RUSTFLAGS_VARIABLE: &str = "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS";
/// The DLLs the Windows DLL may import: Windows' own (lower case), and the
/// `api-ms-win-*` API sets. Rust's std imports the first six and
/// api-ms-win-core-synch-l1-2-0.dll.
const WINDOWS_SYSTEM_DLLS: [&str; 12] = [
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcryptprimitives.dll",
    "advapi32.dll",
    "bcrypt.dll",
    "ucrtbase.dll",
    "user32.dll",
    "shell32.dll",
    "ole32.dll",
];

#[derive(Parser)]
#[command(
    version,
    about = "Build the workspace's FMU libraries and package them as Achilles.fmu, AnkleSegment.fmu and BalanceController.fmu (FMI 2.0) and the same three in 3.0/ (FMI 3.0)"
)]
struct Args {
    /// The folder to write the FMUs into (default: `<target>/fmu`).
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// Package a debug build of the library instead of a release build.
    #[arg(long)]
    debug: bool,
    /// Build the library with plain `cargo build` against this machine's glibc
    /// instead of cargo-zigbuild against glibc 2.17: no toolchain to install, but
    /// the FMU then loads only where glibc is as new as here.
    #[arg(long)]
    native: bool,
    /// Fail with the install commands instead of installing cargo-zigbuild and
    /// zig into `<target>/tools` when they are missing.
    #[arg(long, conflicts_with = "native")]
    no_install: bool,
    /// Fail unless `binaries/win64/<model identifier>.dll` is built too. Without this flag
    /// the DLL is built when the Rust target x86_64-pc-windows-gnu
    /// (`rustup target add x86_64-pc-windows-gnu`) and MinGW-w64's
    /// x86_64-w64-mingw32-gcc (Debian's gcc-mingw-w64-x86-64) are installed,
    /// and skipped with a note when not.
    #[arg(long)]
    windows: bool,
    /// Package the Linux library only, without trying the Windows build.
    #[arg(long, conflicts_with = "windows")]
    no_windows: bool,
    /// Write the three FMUs' variable tables as Markdown to this file (the book's
    /// docs/variables.md) and package nothing.
    #[arg(long, value_name = "FILE")]
    variables_page: Option<PathBuf>,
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
    if let Some(page) = &args.variables_page {
        return std::fs::write(page, documentation::variables_markdown())
            .map_err(|e| format!("{}: {e}", page.display()));
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|dir| {
            if dir.is_absolute() {
                dir
            } else {
                root.join(dir)
            }
        })
        .unwrap_or_else(|| root.join("target"));
    // Whether the Windows DLL can be built, known before any build starts.
    let windows = if args.no_windows {
        None
    } else {
        match Windows::find(&root) {
            Ok(windows) => Some(windows),
            Err(missing) if args.windows => {
                return Err(format!("--windows: cannot build binaries/win64: {missing}"))
            }
            Err(missing) => {
                eprintln!(
                    "fmu: Windows skipped, the FMUs are Linux only: {missing}; install what \
                     is missing to add binaries/win64 (--windows makes this an error)"
                );
                None
            }
        }
    };
    let toolchain = if args.native {
        None
    } else {
        Some(Toolchain::find_or_install(
            &target.join("tools"),
            !args.no_install,
        )?)
    };
    let out_dir = args.out_dir.clone().unwrap_or_else(|| target.join("fmu"));
    let build = Build {
        root: &root,
        target: &target,
        args: &args,
        toolchain: toolchain.as_ref(),
        windows: windows.as_ref(),
    };
    let libraries = build_libraries(&PACKAGES, &build)?;
    for package in &PACKAGES {
        package_fmu(package, &libraries, args.native, &out_dir)?;
    }
    // The example systems, with the FMUs just written (ssp.rs).
    let built: Vec<&str> = PACKAGES
        .iter()
        .filter(|p| p.fmi == Fmi::V2)
        .map(|p| p.model_identifier)
        .collect();
    for ssp in ssp::package_examples(
        &root.join("examples"),
        &out_dir,
        &target.join("ssp"),
        &built,
    )? {
        println!("fmu: wrote {}", ssp.display());
    }
    Ok(())
}

/// The FMI version of an FMU: where its archive and binaries go, and which
/// functions its DLL must export.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Fmi {
    V2,
    V3,
}

impl Fmi {
    /// The archive's folder under the output folder: the 2.0 FMUs at its top (as
    /// before), the 3.0 ones, under the same names, in `3.0/` (as the Reference
    /// FMUs' distribution keeps its versions).
    fn out_dir(self, out_dir: &Path) -> PathBuf {
        match self {
            Fmi::V2 => out_dir.to_path_buf(),
            Fmi::V3 => out_dir.join("3.0"),
        }
    }

    /// The platform folders under `binaries/`: FMI 2.0's names, FMI 3.0's
    /// platform tuples (FMI 3.0 §2.5.1.1).
    fn linux_dir(self) -> &'static str {
        match self {
            Fmi::V2 => "linux64",
            Fmi::V3 => "x86_64-linux",
        }
    }

    fn windows_dir(self) -> &'static str {
        match self {
            Fmi::V2 => "win64",
            Fmi::V3 => "x86_64-windows",
        }
    }

    /// The standard's header that declares the functions the DLL must export.
    fn header(self) -> &'static str {
        match self {
            Fmi::V2 => "fmi2Functions.h",
            Fmi::V3 => "fmi3Functions.h",
        }
    }

    /// The names of the functions the DLL must export, no more, no fewer.
    fn functions(self) -> Vec<&'static str> {
        match self {
            Fmi::V2 => standard_functions(),
            Fmi::V3 => fmi3_functions(),
        }
    }
}

/// What an archive holds besides its binaries.
struct Contents {
    /// The 2.0 GUID or the 3.0 instantiation token.
    token: String,
    model_description: String,
    /// `documentation/index.html`.
    documentation: String,
}

/// One FMU of the workspace: its shared library's package, its FMI version, and
/// what its model library's build script (2.0) or `fmi3::build` (3.0) generates.
struct Package {
    /// The cargo package of the shared library (`cargo build -p`).
    package: &'static str,
    /// The library's file stem: `lib<stem>.so`, `<stem>.dll`.
    library: &'static str,
    model_identifier: &'static str,
    fmi: Fmi,
    contents: fn() -> Result<Contents, String>,
}

/// Every FMU the packager writes, each as `<out-dir>/<model identifier>.fmu`
/// (FMI 2.0) or `<out-dir>/3.0/<model identifier>.fmu` (FMI 3.0: its `contents`
/// [`fmi3_contents`] of its table and [`documentation::fmi3_page`] of its 2.0 page).
const PACKAGES: [Package; 6] = [
    Package {
        package: "achilles-fmu",
        library: "achilles_fmu",
        model_identifier: achilles::variables::MODEL_IDENTIFIER,
        fmi: Fmi::V2,
        contents: || {
            Ok(Contents {
                token: achilles::GUID.into(),
                model_description: achilles::MODEL_DESCRIPTION_XML.into(),
                documentation: documentation::index_html(),
            })
        },
    },
    Package {
        package: "ankle-segment-fmu",
        library: "ankle_segment_fmu",
        model_identifier: ankle_segment::variables::MODEL_IDENTIFIER,
        fmi: Fmi::V2,
        contents: || {
            Ok(Contents {
                token: ankle_segment::GUID.into(),
                model_description: ankle_segment::MODEL_DESCRIPTION_XML.into(),
                documentation: documentation::ankle_segment_html(),
            })
        },
    },
    Package {
        package: "balance-controller-fmu",
        library: "balance_controller_fmu",
        model_identifier: balance_controller::variables::MODEL_IDENTIFIER,
        fmi: Fmi::V2,
        contents: || {
            Ok(Contents {
                token: balance_controller::GUID.into(),
                model_description: balance_controller::MODEL_DESCRIPTION_XML.into(),
                documentation: documentation::balance_controller_html(),
            })
        },
    },
    Package {
        package: "achilles-fmu3",
        library: "achilles_fmu3",
        model_identifier: achilles::variables::MODEL_IDENTIFIER,
        fmi: Fmi::V3,
        contents: || {
            fmi3_contents(&achilles::DESCRIPTION, |token| {
                documentation::fmi3_page(&documentation::index_html(), achilles::GUID, token)
            })
        },
    },
    Package {
        package: "ankle-segment-fmu3",
        library: "ankle_segment_fmu3",
        model_identifier: ankle_segment::variables::MODEL_IDENTIFIER,
        fmi: Fmi::V3,
        contents: || {
            fmi3_contents(&ankle_segment::DESCRIPTION, |token| {
                let page = documentation::ankle_segment_html();
                documentation::fmi3_page(&page, ankle_segment::GUID, token)
            })
        },
    },
    Package {
        package: "balance-controller-fmu3",
        library: "balance_controller_fmu3",
        model_identifier: balance_controller::variables::MODEL_IDENTIFIER,
        fmi: Fmi::V3,
        contents: || {
            fmi3_contents(&balance_controller::DESCRIPTION, |token| {
                let page = documentation::balance_controller_html();
                documentation::fmi3_page(&page, balance_controller::GUID, token)
            })
        },
    },
];

/// The FMI 3.0 description of `table` with its token, and the page `page` makes
/// for that token. The token must be the one the library computes from the same
/// table (`fmi3::exports::token`), which is why the packager can refuse a
/// description the library would not instantiate.
fn fmi3_contents(
    table: &'static fmi2::table::Description,
    page: fn(&str) -> Result<String, String>,
) -> Result<Contents, String> {
    let (token, model_description) =
        fmi3::build::model_description(table, env!("CARGO_PKG_VERSION"))?;
    let library_token = fmi3::exports::token(table);
    if token != library_token {
        return Err(format!(
            "the FMI 3.0 description's instantiationToken {token} is not the library's \
             {library_token}: the packager and fmi3 disagree on the version they describe"
        ));
    }
    Ok(Contents {
        documentation: page(&token)?,
        token,
        model_description,
    })
}

/// The cargo profile of the FMU libraries, Cargo.toml's `[profile.fmu-lib]`: release with fat
/// LTO and one codegen unit, what the inner loop needs; the packager and the harness are
/// lighter `release` builds. (Not named `fmu`: a `--native` build's folder would then be
/// `target/fmu/`, where the FMUs are written.)
const LIBRARY_PROFILE: &str = "fmu-lib";

/// How every package is built.
struct Build<'a> {
    root: &'a Path,
    target: &'a Path,
    args: &'a Args,
    toolchain: Option<&'a Toolchain>,
    windows: Option<&'a Windows>,
}

impl Build<'_> {
    /// The libraries' `--profile` and the name of its folder under the target's.
    fn profile(&self) -> (&'static str, &'static str) {
        if self.args.debug {
            ("dev", "debug")
        } else {
            (LIBRARY_PROFILE, LIBRARY_PROFILE)
        }
    }
}

/// The folders the libraries of every package were built into.
struct Libraries {
    linux: PathBuf,
    windows: Option<PathBuf>,
}

/// Builds the libraries of all `packages` in one cargo run for both platforms (or one per
/// platform, Linux then Windows: see the module's documentation), so that cargo builds
/// their shared dependencies once and links the libraries side by side, and says how long
/// each run took.
fn build_libraries(packages: &[Package], build: &Build) -> Result<Libraries, String> {
    let names: Vec<&str> = packages.iter().map(|p| p.package).collect();
    let (profile, dir) = build.profile();
    let count = names.len();
    let windows_dir = || build.target.join(WINDOWS_TARGET).join(dir);
    if let (Some(zig), Some(windows)) = (build.toolchain, build.windows) {
        if windows.shares_a_run() {
            let started = std::time::Instant::now();
            zig.build(&names, build.root, profile, Some(windows))?;
            println!(
                "fmu: built the {count} Linux libraries ({TARGET}, glibc {GLIBC}) and the {count} \
                 Windows DLLs ({WINDOWS_TARGET}), {profile} profile, in one cargo run, {:.1} s",
                started.elapsed().as_secs_f64()
            );
            let linux = build.target.join(TARGET).join(dir);
            return Ok(Libraries {
                linux,
                windows: Some(windows_dir()),
            });
        }
    }
    let started = std::time::Instant::now();
    let linux = match build.toolchain {
        None => {
            build_native(&names, build.root, profile)?;
            build.target.join(dir)
        }
        Some(zig) => {
            zig.build(&names, build.root, profile, None)?;
            build.target.join(TARGET).join(dir)
        }
    };
    let platform = match build.toolchain {
        None => "this machine's glibc (--native)".to_string(),
        Some(_) => format!("{TARGET}, glibc {GLIBC}"),
    };
    println!(
        "fmu: built the {count} Linux libraries ({platform}, {profile} profile) in one cargo run, {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let windows = match build.windows {
        None => None,
        Some(windows) => {
            let started = std::time::Instant::now();
            windows.build(&names, build.root, profile)?;
            println!(
                "fmu: built the {count} Windows DLLs ({WINDOWS_TARGET}, {profile} profile) in one cargo run, {:.1} s",
                started.elapsed().as_secs_f64()
            );
            Some(windows_dir())
        }
    };
    Ok(Libraries { linux, windows })
}

/// `<program> <subcommand> -p <package> … --lib --profile <profile>` in `root`.
fn cargo_command(
    program: &std::ffi::OsStr,
    subcommand: &str,
    packages: &[&str],
    root: &Path,
    profile: &str,
) -> Command {
    let mut command = Command::new(program);
    command.current_dir(root).arg(subcommand);
    for package in packages {
        command.args(["-p", package]);
    }
    command.args(["--lib", "--profile", profile]);
    command
}

/// Runs a build `command`; `what` and `instead` name it and the way around it in the error.
fn run_build(mut command: Command, what: &str, instead: &str) -> Result<(), String> {
    let status = command
        .status()
        .map_err(|e| format!("cannot run {what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status}); {instead}"))
    }
}

/// Checks `package`'s built libraries in `libraries` and writes its `.fmu` into its
/// version's folder of `out_dir`.
fn package_fmu(
    package: &Package,
    libraries: &Libraries,
    native: bool,
    out_dir: &Path,
) -> Result<(), String> {
    let contents = (package.contents)()
        .map_err(|e| format!("{} ({:?}): {e}", package.package, package.fmi))?;
    let so = libraries.linux.join(format!("lib{}.so", package.library));
    let linux = linux_library(package, &contents.token, &so, native)?;
    let dll = match &libraries.windows {
        None => None,
        Some(dir) => {
            let path = dir.join(format!("{}.dll", package.library));
            Some(windows_dll(package, &contents.token, &path)?)
        }
    };
    let (identifier, fmi) = (package.model_identifier, package.fmi);
    let out_dir = fmi.out_dir(out_dir);
    std::fs::create_dir_all(&out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let out = out_dir.join(format!("{identifier}.fmu"));
    let mut entries: Vec<(String, &[u8], u32)> = vec![
        (
            "modelDescription.xml".into(),
            contents.model_description.as_bytes(),
            0o644,
        ),
        (
            format!("binaries/{}/{identifier}.so", fmi.linux_dir()),
            &linux.binary,
            0o755,
        ),
    ];
    if let Some(dll) = &dll {
        let name = format!("binaries/{}/{identifier}.dll", fmi.windows_dir());
        entries.push((name, dll, 0o755));
    }
    let html = contents.documentation.as_bytes();
    entries.push(("documentation/index.html".into(), html, 0o644));
    write_zip(&out, &entries)?;
    println!(
        "fmu: wrote {} ({}{}, {} bytes, {} {}, {})",
        out.display(),
        fmi.linux_dir(),
        if dll.is_some() {
            format!(" + {}", fmi.windows_dir())
        } else {
            " only".into()
        },
        std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0),
        match fmi {
            Fmi::V2 => "GUID",
            Fmi::V3 => "instantiationToken",
        },
        contents.token,
        linux.glibc,
    );
    Ok(())
}

/// A built and checked Linux library.
struct Linux {
    binary: Vec<u8>,
    /// What it needs of glibc, for the report (`needs glibc 2.14`, …).
    glibc: String,
}

/// `package`'s built Linux library at `library`, refused if it needs more than glibc 2.17
/// and the C runtime (a warning for a `--native` one).
fn linux_library(
    package: &Package,
    token: &str,
    library: &Path,
    native: bool,
) -> Result<Linux, String> {
    let binary = read_built(package, token, library)?;
    let linkage = check_linkage(&binary).map_err(|e| {
        format!(
            "{}: cannot read its ELF dynamic section: {e}",
            library.display()
        )
    })?;
    let glibc = match (&linkage.problems[..], native) {
        ([], _) => format!("needs glibc {}", linkage.newest_glibc()),
        (problems, false) => {
            return Err(format!(
                "refusing to package {}: it must load with glibc {GLIBC} and the C runtime only, but\n  {}",
                library.display(),
                problems.join("\n  ")
            ))
        }
        (problems, true) => {
            eprintln!(
                "fmu: warning: the --native library is not portable to glibc {GLIBC}:\n  {}",
                problems.join("\n  ")
            );
            format!("needs glibc {}, native build", linkage.newest_glibc())
        }
    };
    Ok(Linux { binary, glibc })
}

/// `package`'s built Windows DLL at `path`, refused if it does not export exactly the
/// standard's functions or imports a DLL other than Windows' own.
fn windows_dll(package: &Package, token: &str, path: &Path) -> Result<Vec<u8>, String> {
    let dll = read_built(package, token, path)?;
    let fmi = package.fmi;
    let expected = fmi.functions();
    let imports = check_dll(&dll, &expected).map_err(|problems| {
        format!(
            "refusing to package {}: it must export exactly the {} functions of \
             {} and import only Windows' own DLLs, but\n  {}",
            path.display(),
            expected.len(),
            fmi.header(),
            problems.join("\n  ")
        )
    })?;
    let identifier = package.model_identifier;
    println!(
        "fmu: {identifier}: binaries/{}/{identifier}.dll: {} bytes, exports the {} functions \
         of {}, imports {}",
        fmi.windows_dir(),
        dll.len(),
        expected.len(),
        fmi.header(),
        imports.join(", ")
    );
    Ok(dll)
}

/// The built library. A 2.0 library must carry the GUID of the XML we are about
/// to write: it and this packager are built from the same sources. (A 3.0
/// library computes its token from its table when first instantiated, so the
/// token is not in the binary; [`fmi3_contents`] checks it against the same
/// function of the same table instead.)
fn read_built(package: &Package, token: &str, library: &Path) -> Result<Vec<u8>, String> {
    let binary =
        std::fs::read(library).map_err(|e| format!("cannot read {}: {e}", library.display()))?;
    if package.fmi == Fmi::V2 && !contains(&binary, token.as_bytes()) {
        return Err(format!(
            "{} does not carry GUID {token}: it was built from other sources than this packager",
            library.display(),
        ));
    }
    Ok(binary)
}

/// `cargo build -p <package> … --lib` (`--native`).
fn build_native(packages: &[&str], root: &Path, profile: &str) -> Result<(), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let command = cargo_command(&cargo, "build", packages, root, profile);
    run_build(
        command,
        "cargo build",
        "the --native libraries were not built",
    )
}

/// cargo-zigbuild and the zig it links with, both at their pinned versions.
struct Toolchain {
    cargo_zigbuild: PathBuf,
    /// The Python whose `-m ziglang` is zig; `None` when the caller chose a zig
    /// through cargo-zigbuild's own `CARGO_ZIGBUILD_ZIG_PATH`/`_PYTHON_PATH`.
    python: Option<PathBuf>,
}

impl Toolchain {
    /// Finds the pinned toolchain in `tools`, installing what is missing there
    /// when `install` is set.
    fn find_or_install(tools: &Path, install: bool) -> Result<Toolchain, String> {
        let cargo_zigbuild = tools.join("ziglang").join("bin").join("cargo-zigbuild");
        let python = tools.join("ziglang").join("bin").join("python");
        let own_zig = ["CARGO_ZIGBUILD_ZIG_PATH", "CARGO_ZIGBUILD_PYTHON_PATH"]
            .iter()
            .any(|name| std::env::var_os(name).is_some_and(|v| !v.is_empty()));
        let zigbuild_ok = || {
            output(Command::new(&cargo_zigbuild).arg("--version")).as_deref()
                == Some(&format!("cargo-zigbuild {ZIGBUILD_VERSION}"))
        };
        let zig_ok = || {
            own_zig
                || output(Command::new(&python).args(["-m", "ziglang", "version"])).as_deref()
                    == Some(ZIGLANG_VERSION)
        };
        if !(zigbuild_ok() && zig_ok()) {
            if !install {
                return Err(missing_toolchain(
                    tools,
                    "they are not there, and --no-install installs nothing",
                ));
            }
            install_toolchain(tools).map_err(|e| missing_toolchain(tools, &e))?;
            if !(zigbuild_ok() && zig_ok()) {
                return Err(missing_toolchain(
                    tools,
                    "installing them did not give the pinned versions",
                ));
            }
        }
        Ok(Toolchain {
            cargo_zigbuild,
            python: (!own_zig).then_some(python),
        })
    }

    /// `cargo zigbuild -p <package> … --lib --target x86_64-unknown-linux-gnu.2.17`, and with
    /// `windows` `--target x86_64-pc-windows-gnu` in the same run: one cargo run builds the
    /// build scripts and proc macros both targets need once, where a second run built them
    /// again (cargo-zigbuild's host settings give them other hashes). The DLLs keep their
    /// MinGW-w64 linker and flags (set for their target alone: cargo-zigbuild sets a
    /// target's linker only where none is set).
    fn build(
        &self,
        packages: &[&str],
        root: &Path,
        profile: &str,
        windows: Option<&Windows>,
    ) -> Result<(), String> {
        let mut command = cargo_command(
            self.cargo_zigbuild.as_os_str(),
            "zigbuild",
            packages,
            root,
            profile,
        );
        command.args(["--target", &format!("{TARGET}.{GLIBC}")]);
        if let Some(windows) = windows {
            command
                .args(["--target", WINDOWS_TARGET])
                .env(WINDOWS_LINKER_VARIABLE, &windows.linker)
                .env(
                    WINDOWS_RUSTFLAGS_VARIABLE,
                    windows_rustflags(environment_variable).replace('\x1f', " "),
                );
        }
        if let Some(python) = &self.python {
            // cargo-zigbuild runs `$CARGO_ZIGBUILD_PYTHON_PATH -m ziglang` as zig.
            command.env("CARGO_ZIGBUILD_PYTHON_PATH", python);
        }
        run_build(
            command,
            &format!("cargo zigbuild --target {TARGET}.{GLIBC}"),
            "`cargo run --release -p fmu -- --native` builds without zig, for this machine's glibc",
        )
    }
}

/// What builds the Windows DLL: the Rust target and MinGW-w64's gcc.
struct Windows {
    linker: std::ffi::OsString,
}

impl Windows {
    /// The toolchain, or what of it is missing (with how to install it).
    fn find(root: &Path) -> Result<Windows, String> {
        let linker = std::env::var_os(WINDOWS_LINKER_VARIABLE)
            .filter(|l| !l.is_empty())
            .unwrap_or_else(|| MINGW_GCC.into());
        let mut missing = Vec::new();
        if !rust_target_installed(root, WINDOWS_TARGET) {
            missing.push(format!(
                "the Rust target {WINDOWS_TARGET} is not installed \
                 (`rustup target add {WINDOWS_TARGET}`)"
            ));
        }
        if output(Command::new(&linker).arg("--version")).is_none() {
            missing.push(format!(
                "{} does not run (Debian: `apt-get install gcc-mingw-w64-x86-64`)",
                linker.to_string_lossy()
            ));
        }
        if missing.is_empty() {
            Ok(Windows { linker })
        } else {
            Err(missing.join(", and "))
        }
    }

    /// Whether the DLLs can be built in the Linux libraries' cargo-zigbuild run: when the
    /// caller sets no `RUSTFLAGS` or `CARGO_ENCODED_RUSTFLAGS`, which would apply to both
    /// targets and hide the DLLs' own flags (cargo takes the first of them it finds).
    fn shares_a_run(&self) -> bool {
        ["RUSTFLAGS", "CARGO_ENCODED_RUSTFLAGS"]
            .iter()
            .all(|name| std::env::var_os(name).filter(|v| !v.is_empty()).is_none())
    }

    /// `cargo build -p <package> … --lib --target x86_64-pc-windows-gnu`, linked by
    /// MinGW-w64's gcc, with `-C strip=symbols -C link-arg=-Wl,--no-insert-timestamp` added
    /// to the target's flags ([`windows_rustflags`]): stripped of its symbol table, as the
    /// Linux library is (1.0 instead of 1.3 MB), and TimeDateStamp 0, so that the DLL
    /// depends on its sources only. (`cargo rustc`, which passes flags to the final crate
    /// alone, builds one package a run.)
    fn build(&self, packages: &[&str], root: &Path, profile: &str) -> Result<(), String> {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut command = cargo_command(&cargo, "build", packages, root, profile);
        command
            .args(["--target", WINDOWS_TARGET])
            .env(WINDOWS_LINKER_VARIABLE, &self.linker)
            .env(
                "CARGO_ENCODED_RUSTFLAGS",
                windows_rustflags(environment_variable),
            );
        run_build(
            command,
            &format!("cargo build --target {WINDOWS_TARGET}"),
            "`cargo run --release -p fmu -- --no-windows` packages the Linux libraries only",
        )
    }
}

/// The DLLs' rustflags, `\x1f`-separated as `CARGO_ENCODED_RUSTFLAGS` takes them: the
/// caller's (from `CARGO_ENCODED_RUSTFLAGS`, else `RUSTFLAGS`, else
/// `CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS`, cargo's order), then ours. (ld writes
/// the link time into the COFF header unless told not to: without it two packagings of
/// the same sources give different DLLs.)
/// `var` reads the environment ([`environment_variable`] outside the tests).
fn windows_rustflags(var: impl Fn(&str) -> Option<String>) -> String {
    let var = |name: &str| var(name).filter(|v| !v.is_empty());
    let mut flags: Vec<String> = if let Some(encoded) = var("CARGO_ENCODED_RUSTFLAGS") {
        encoded.split('\x1f').map(str::to_string).collect()
    } else {
        var("RUSTFLAGS")
            .or_else(|| var(WINDOWS_RUSTFLAGS_VARIABLE))
            .map(|f| f.split_whitespace().map(str::to_string).collect())
            .unwrap_or_default()
    };
    flags.extend(
        [
            "-C",
            "strip=symbols",
            "-C",
            "link-arg=-Wl,--no-insert-timestamp",
        ]
        .map(String::from),
    );
    flags.join("\x1f")
}

/// The environment variable `name`, when it is set and Unicode.
fn environment_variable(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

/// Whether the standard library of the Rust `target` is installed for the
/// toolchain that builds in `root`.
fn rust_target_installed(root: &Path, target: &str) -> bool {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let Some(libdir) = output(Command::new(rustc).current_dir(root).args([
        "--print",
        "target-libdir",
        "--target",
        target,
    ])) else {
        return false;
    };
    std::fs::read_dir(libdir).is_ok_and(|entries| {
        entries.filter_map(Result::ok).any(|entry| {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            name.starts_with("libstd-") && name.ends_with(".rlib")
        })
    })
}

/// The names of the 44 functions the DLL must export: the FMI layer's
/// ([`fmi2::api::exported_functions`]), which the tests hold to the standard's
/// `fmi2Functions.h` (its `FMI2_Export fmi2XxxTYPE fmi2Xxx;` lines).
fn standard_functions() -> Vec<&'static str> {
    fmi2::api::exported_functions().collect()
}

/// The names of the 75 functions the standard's `fmi3Functions.h` declares (its
/// `#define fmi3Xxx fmi3FullName(fmi3Xxx)` lines), which the 3.0 DLL must export.
fn fmi3_functions() -> Vec<&'static str> {
    FMI3_FUNCTIONS_H
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            let (name, value) = (words.next()?, words.next()?);
            let declared = value.strip_prefix("fmi3FullName(")?.strip_suffix(')')?;
            (declared == name).then_some(name)
        })
        .collect()
}

/// The standard's header (tests/fixtures/fmi3, from the FMI 3.0 release).
const FMI3_FUNCTIONS_H: &str = include_str!("../../tests/fixtures/fmi3/fmi3Functions.h");

/// The DLL's imports if it is an x86_64 DLL that exports exactly the standard's
/// functions by name and imports only Windows' own DLLs; else one line per problem.
fn check_dll(binary: &[u8], expected: &[&str]) -> Result<Vec<String>, Vec<String>> {
    let dll =
        pe::Dll::parse(binary).map_err(|e| vec![format!("its PE headers cannot be read: {e}")])?;
    let mut problems = Vec::new();
    if dll.machine != pe::MACHINE_AMD64 || !dll.is_dll {
        problems.push(format!(
            "it is not an x86_64 DLL (machine {:#x}, DLL flag {})",
            dll.machine, dll.is_dll
        ));
    }
    if dll.timestamp != 0 {
        problems.push(format!(
            "it carries its link time (COFF TimeDateStamp {:#x}), so two packagings differ",
            dll.timestamp
        ));
    }
    let missing: Vec<&str> = expected
        .iter()
        .filter(|f| !dll.exports.iter().any(|e| e == *f))
        .copied()
        .collect();
    let extra: Vec<&str> = dll
        .exports
        .iter()
        .filter(|e| !expected.contains(&e.as_str()))
        .map(String::as_str)
        .collect();
    if !missing.is_empty() {
        problems.push(format!("it does not export {}", missing.join(", ")));
    }
    if !extra.is_empty() {
        problems.push(format!(
            "it exports {} more names: {}{}",
            extra.len(),
            extra[..extra.len().min(5)].join(", "),
            if extra.len() > 5 { ", ..." } else { "" }
        ));
    }
    if dll.unnamed_exports > 0 {
        problems.push(format!(
            "it exports {} functions by ordinal only",
            dll.unnamed_exports
        ));
    }
    for import in &dll.imports {
        let lower = import.to_ascii_lowercase();
        if !(WINDOWS_SYSTEM_DLLS.contains(&lower.as_str()) || lower.starts_with("api-ms-win-")) {
            problems.push(format!(
                "it imports {import}, which is not one of Windows' own DLLs ({}, api-ms-win-*)",
                WINDOWS_SYSTEM_DLLS.join(", ")
            ));
        }
    }
    if problems.is_empty() {
        Ok(dll.imports)
    } else {
        Err(problems)
    }
}

/// The trimmed standard output of a command that succeeded.
fn output(command: &mut Command) -> Option<String> {
    let out = command.output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The commands that install the pinned toolchain into `tools` (as tests/all.sh does):
/// one venv and one `pip install` of two prebuilt wheels, nothing compiled.
fn install_commands(tools: &Path) -> [String; 2] {
    let tools = tools.display();
    [
        format!("python3 -m venv {tools}/ziglang"),
        format!(
            "{tools}/ziglang/bin/python -m pip install cargo-zigbuild=={ZIGBUILD_VERSION} ziglang=={ZIGLANG_VERSION}"
        ),
    ]
}

fn missing_toolchain(tools: &Path, why: &str) -> String {
    format!(
        "the portable build needs cargo-zigbuild {ZIGBUILD_VERSION} and zig {ZIGLANG_VERSION} \
         in {}: {why}.\nInstall them with\n  {}\n(python3 -m venv needs Debian's python3-venv), \
         or package a library for this machine's glibc only with\n  cargo run --release -p fmu -- --native",
        tools.display(),
        install_commands(tools).join("\n  ")
    )
}

fn install_toolchain(tools: &Path) -> Result<(), String> {
    let [make_venv, install] = install_commands(tools);
    let venv = tools.join("ziglang");
    let mut steps = Vec::new();
    if !venv.join("bin").join("python").is_file() {
        let mut command = Command::new("python3");
        command.args(["-m", "venv"]).arg(&venv);
        steps.push((make_venv, command));
    }
    // `python -m pip`, not `bin/pip`: pip's script names the venv's path it was made at, so
    // a copied target dir's pip installs into the original's venv.
    let mut command = Command::new(venv.join("bin").join("python"));
    command.args([
        "-m",
        "pip",
        "install",
        "-q",
        "--disable-pip-version-check",
        &format!("cargo-zigbuild=={ZIGBUILD_VERSION}"),
        &format!("ziglang=={ZIGLANG_VERSION}"),
    ]);
    steps.push((install, command));
    for (line, mut command) in steps {
        eprintln!("fmu: installing the glibc {GLIBC} build's toolchain (once, seconds): {line}");
        let status = command
            .status()
            .map_err(|e| format!("`{line}` could not start: {e}"))?;
        if !status.success() {
            return Err(format!("`{line}` failed ({status})"));
        }
    }
    Ok(())
}

/// What the library links against, and what of it is not allowed.
struct Linkage {
    /// The versioned symbols it imports, each with its version (`GLIBC_2.14`).
    imports: Vec<elf::Import>,
    /// One line per symbol or library over the limits.
    problems: Vec<String>,
}

impl Linkage {
    /// The newest glibc version among the imports (`2.14`).
    fn newest_glibc(&self) -> String {
        self.imports
            .iter()
            .filter_map(|i| i.version.strip_prefix("GLIBC_"))
            .filter_map(|v| version_numbers(v).map(|n| (n, v)))
            .max()
            .map_or_else(|| "(none)".to_string(), |(_, v)| v.to_string())
    }
}

fn check_linkage(binary: &[u8]) -> Result<Linkage, String> {
    let dynamic = elf::Dynamic::parse(binary)?;
    let mut problems = Vec::new();
    for library in &dynamic.needed {
        if !ALLOWED_LIBRARIES.contains(&library.as_str()) {
            problems.push(format!(
                "it needs {library}, which is not one of {}",
                ALLOWED_LIBRARIES.join(", ")
            ));
        }
    }
    for import in &dynamic.imports {
        if let Err(why) = check_version(&import.version) {
            problems.push(format!(
                "{}@{} (from {}): {why}",
                import.symbol, import.version, import.file
            ));
        }
    }
    Ok(Linkage {
        imports: dynamic.imports,
        problems,
    })
}

/// Whether a symbol version (`GLIBC_2.14`, `GCC_3.0`) is within [`VERSION_LIMITS`].
fn check_version(version: &str) -> Result<(), String> {
    for (prefix, limit) in VERSION_LIMITS {
        if let Some(number) = version.strip_prefix(prefix) {
            let Some(numbers) = version_numbers(number) else {
                return Err(format!("{version} is not a public release version"));
            };
            return if numbers > version_numbers(limit).unwrap_or_default() {
                Err(format!("newer than {prefix}{limit}"))
            } else {
                Ok(())
            };
        }
    }
    Err(format!(
        "{version} is not a version of glibc or libgcc_s, the only versioned libraries allowed"
    ))
}

/// `2.2.5` as `[2, 2, 5]`, which compares as versions do.
fn version_numbers(version: &str) -> Option<Vec<u32>> {
    version.split('.').map(|n| n.parse().ok()).collect()
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle)
}

fn write_zip(out: &Path, entries: &[(String, &[u8], u32)]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", out.display());
    // Write to a temporary name first so a failed run never leaves half an FMU.
    let mut partial = out.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    let file = std::fs::File::create(&partial).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, data, mode) in entries {
        // The library is stored, not deflated: every importer unpacks it on each
        // load, and inflating it was nearly half of a short `harness run`; the
        // .fmu grows from about 250 KB to 600 KB. An SSP's FMUs are stored too: they
        // are zips already (their libraries stored), and inflating them was a fifth of
        // `harness cosim`'s instructions.
        let method = if name.starts_with("binaries/") || name.ends_with(".fmu") {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The DLLs' flags keep the caller's, taken in cargo's order (CARGO_ENCODED_RUSTFLAGS,
    /// then RUSTFLAGS, then the target's), and add the stripping and the zero timestamp.
    #[test]
    fn the_windows_rustflags_keep_the_callers_and_add_ours() {
        let ours = "-C\x1fstrip=symbols\x1f-C\x1flink-arg=-Wl,--no-insert-timestamp";
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(windows_rustflags(env(&[])), ours);
        const TARGET_FLAGS: &str = "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS";
        assert_eq!(
            windows_rustflags(env(&[(TARGET_FLAGS, "-C  opt-level=2")])),
            format!("-C\x1fopt-level=2\x1f{ours}")
        );
        assert_eq!(
            windows_rustflags(env(&[
                (TARGET_FLAGS, "-Dx"),
                ("RUSTFLAGS", "-C target-cpu=native")
            ])),
            format!("-C\x1ftarget-cpu=native\x1f{ours}")
        );
        assert_eq!(
            windows_rustflags(env(&[
                ("RUSTFLAGS", "-Dx"),
                ("CARGO_ENCODED_RUSTFLAGS", "--cfg\x1ffoo bar")
            ])),
            format!("--cfg\x1ffoo bar\x1f{ours}")
        );
    }

    /// One cargo run builds every package's library with the given profile.
    #[test]
    fn the_cargo_command_names_every_package_and_the_profile() {
        let command = cargo_command("cargo".as_ref(), "build", &["a", "b"], Path::new("/r"), "p");
        let args: Vec<_> = command.get_args().map(|a| a.to_str().unwrap()).collect();
        assert_eq!(
            args,
            ["build", "-p", "a", "-p", "b", "--lib", "--profile", "p"]
        );
        assert_eq!(command.get_current_dir(), Some(Path::new("/r")));
    }

    /// The functions the DLL is checked for are the 44 of the standard's own header
    /// (`tests/fixtures/fmi2/fmi2Functions.h`, its `FMI2_Export` lines), no more, no fewer.
    #[test]
    fn the_standard_header_declares_44_functions() {
        let functions = standard_functions();
        assert_eq!(functions.len(), 44, "{functions:?}");
        for f in ["fmi2GetTypesPlatform", "fmi2DoStep", "fmi2GetDerivatives"] {
            assert!(functions.contains(&f), "{f}");
        }
        let mut declared = test_support::standard_fmi2_functions();
        declared.sort_unstable();
        let mut exported = functions.clone();
        exported.sort_unstable();
        assert_eq!(exported, declared, "tests/fixtures/fmi2/fmi2Functions.h");
    }

    #[test]
    fn accepts_only_a_dll_of_the_44_functions_and_windows_own_imports() {
        let functions = standard_functions();
        let imports = [
            "KERNEL32.dll",
            "msvcrt.dll",
            "api-ms-win-core-synch-l1-2-0.dll",
        ];
        let good = pe::tests::dll(&functions, &imports, 0);
        assert_eq!(
            check_dll(&good, &functions),
            Ok(imports.map(String::from).to_vec())
        );

        let mut more = functions.clone();
        more.push("_ZN4core3fmt5write17h0123456789abcdefE");
        let problems = check_dll(&pe::tests::dll(&more, &imports, 0), &functions).unwrap_err();
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].contains("exports 1 more names: _ZN4core3fmt5write"));

        let fewer = &functions[1..];
        let problems = check_dll(
            &pe::tests::dll(fewer, &["libwinpthread-1.dll"], 2),
            &functions,
        )
        .unwrap_err();
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert!(problems[0].contains(&format!("does not export {}", functions[0])));
        assert!(problems[1].contains("2 functions by ordinal only"));
        assert!(problems[2].contains("imports libwinpthread-1.dll"));

        assert!(check_dll(b"MZ, but no more", &functions).is_err());
    }

    /// The 3.0 DLL is checked for the 75 functions of the standard's `fmi3Functions.h`;
    /// a DLL of the 44 FMI 2.0 functions is refused under that list, naming what it lacks.
    #[test]
    fn the_fmi3_dll_must_export_the_75_functions_of_fmi3functions_h() {
        let functions = Fmi::V3.functions();
        assert_eq!(functions.len(), 75, "{functions:?}");
        for f in [
            "fmi3GetVersion",
            "fmi3InstantiateCoSimulation",
            "fmi3DoStep",
            "fmi3GetFloat64",
            "fmi3SerializeFMUState",
        ] {
            assert!(functions.contains(&f), "{f}");
        }
        let imports = ["KERNEL32.dll"];
        let good = pe::tests::dll(&functions, &imports, 0);
        assert_eq!(
            check_dll(&good, &functions),
            Ok(vec!["KERNEL32.dll".to_string()])
        );
        let fmi2 = pe::tests::dll(&Fmi::V2.functions(), &imports, 0);
        let problems = check_dll(&fmi2, &functions).unwrap_err();
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(problems[0].starts_with("it does not export fmi3GetVersion, "));
        assert!(problems[1].starts_with("it exports 44 more names: fmi2"));
    }

    #[test]
    fn refuses_a_dll_that_carries_its_link_time() {
        let functions = standard_functions();
        let mut stamped = pe::tests::dll(&functions, &["KERNEL32.dll"], 0);
        // the COFF header's TimeDateStamp (the test DLL's COFF header is at 0x84)
        stamped[0x88..0x8c].copy_from_slice(&0x6b2c_afe2u32.to_le_bytes());
        let problems = check_dll(&stamped, &functions).unwrap_err();
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(
            problems[0].contains("COFF TimeDateStamp 0x6b2cafe2"),
            "{problems:?}"
        );
    }

    #[test]
    fn versions_compare_as_numbers() {
        assert!(check_version("GLIBC_2.2.5").is_ok());
        assert!(check_version("GLIBC_2.14").is_ok());
        assert!(check_version("GLIBC_2.17").is_ok());
        assert!(check_version("GLIBC_2.18").is_err());
        assert!(check_version("GLIBC_2.34").is_err());
        assert!(check_version("GLIBC_PRIVATE").is_err());
        assert!(check_version("GCC_3.0").is_ok());
        assert!(check_version("GCC_7.0.0").is_err());
        assert!(check_version("GLIBCXX_3.4").is_err());
    }

    /// tests/all.sh installs the same toolchain versions that this packager checks for.
    #[test]
    fn tests_all_sh_installs_the_pinned_toolchain() {
        let script = std::fs::read_to_string(workspace_root().join("tests/all.sh")).unwrap();
        for pin in [
            format!("cargo-zigbuild=={ZIGBUILD_VERSION}"),
            format!("\"cargo-zigbuild {ZIGBUILD_VERSION}\""),
            format!("ziglang=={ZIGLANG_VERSION}"),
            format!("= {ZIGLANG_VERSION} ]"),
        ] {
            assert!(script.contains(&pin), "tests/all.sh does not install {pin}");
        }
        assert!(
            !script.contains("cargo install"),
            "tests/all.sh compiles a tool instead of installing its wheel"
        );
    }

    /// The toolchain installs from two prebuilt wheels into one venv: nothing is compiled
    /// (`cargo install cargo-zigbuild` took minutes of a fresh machine's first run).
    #[test]
    fn toolchain_installs_prebuilt_wheels_into_one_venv() {
        let commands = install_commands(Path::new("t"));
        assert_eq!(
            commands,
            [
                "python3 -m venv t/ziglang".to_string(),
                format!(
                    "t/ziglang/bin/python -m pip install cargo-zigbuild=={ZIGBUILD_VERSION} ziglang=={ZIGLANG_VERSION}"
                ),
            ]
        );
        assert_eq!(ZIGBUILD_VERSION, "0.24.1");
    }
}
