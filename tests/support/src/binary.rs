//! The packaged Linux libraries' portability, read with binutils' `objdump` independently
//! of the packager's own ELF reader: any x86_64 Linux with glibc 2.17 or newer (the
//! manylinux2014 baseline) can load them when they need no glibc symbol version newer
//! than GLIBC_2.17 and no shared library beyond the C runtime.

use std::path::Path;
use std::process::Command;

/// The newest glibc symbol version a library may need.
pub const GLIBC: [u32; 2] = [2, 17];

/// The shared libraries a library may need: the C runtime and the dynamic loader
/// (manylinux2014 allows them on every Linux).
pub const ALLOWED_LIBRARIES: [&str; 7] = [
    "libc.so.6",
    "libm.so.6",
    "libgcc_s.so.1",
    "libpthread.so.0",
    "libdl.so.2",
    "librt.so.1",
    "ld-linux-x86-64.so.2",
];

/// Runs a binutils tool (`objdump`, `nm`) with `args` on `library`; its standard output.
pub fn binutils(program: &str, args: &[&str], library: &Path) -> String {
    let out = Command::new(program)
        .args(args)
        .arg(library)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {program} (Debian's binutils): {e}"));
    assert!(
        out.status.success(),
        "{program} {args:?} {} failed: {}",
        library.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `2.2.5` as `[2, 2, 5]`, which compares as versions do.
fn numbers(version: &str) -> Option<Vec<u32>> {
    version.split('.').map(|n| n.parse().ok()).collect()
}

/// The glibc-versioned symbols `library` needs (`objdump -T`), as `symbol@GLIBC_x.y`:
/// all of them, and those newer than [`GLIBC`].
pub fn glibc_symbols(library: &Path) -> (Vec<String>, Vec<String>) {
    let table = binutils("objdump", &["-T"], library);
    // `0000000000000000      DF *UND*  0000000000000000 (GLIBC_2.14) memcpy`
    let (mut all, mut too_new) = (Vec::new(), Vec::new());
    for line in table.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let version = fields
            .iter()
            .map(|f| f.trim_start_matches('(').trim_end_matches(')'))
            .find_map(|f| f.strip_prefix("GLIBC_"));
        let (Some(version), Some(symbol)) = (version, fields.last()) else {
            continue;
        };
        let named = format!("{symbol}@GLIBC_{version}");
        match numbers(version) {
            Some(n) if n[..] <= GLIBC[..] => {}
            _ => too_new.push(named.clone()),
        }
        all.push(named);
    }
    (all, too_new)
}

/// The shared libraries `library` needs (DT_NEEDED of `objdump -p`).
pub fn needed_libraries(library: &Path) -> Vec<String> {
    binutils("objdump", &["-p"], library)
        .lines()
        // `  NEEDED               libc.so.6`
        .filter_map(|l| l.trim().strip_prefix("NEEDED"))
        .map(|n| n.trim().to_owned())
        .collect()
}

/// Asserts that `library` (named `what` in the messages) needs glibc symbols of at most
/// [`GLIBC`] and no library beyond [`ALLOWED_LIBRARIES`], the C runtime among them.
pub fn assert_portable(library: &Path, what: &str) {
    let (all, too_new) = glibc_symbols(library);
    assert!(
        !all.is_empty(),
        "{what}: objdump -T shows no GLIBC_ symbol versions at all"
    );
    assert!(
        too_new.is_empty(),
        "{what} needs glibc symbols newer than GLIBC_2.17: {} (package it with `cargo run \
         --release -p fmu`, which builds with cargo-zigbuild for glibc 2.17, not with --native)",
        too_new.join(", ")
    );
    let needed = needed_libraries(library);
    assert!(
        needed.iter().any(|n| n == "libc.so.6"),
        "{what}: DT_NEEDED {needed:?}"
    );
    let other: Vec<&String> = needed
        .iter()
        .filter(|n| !ALLOWED_LIBRARIES.contains(&n.as_str()))
        .collect();
    assert!(
        other.is_empty(),
        "{what} needs {other:?}, beyond the C runtime ({})",
        ALLOWED_LIBRARIES.join(", ")
    );
}
