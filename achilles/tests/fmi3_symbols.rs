//! The FMI 3.0 shared library (achilles-fmu3, `fmi3::export!`) exports exactly
//! the functions the standard's `fmi3Functions.h` declares
//! (tests/fixtures/fmi3/), each a symbol `dlsym` finds, and no other `fmi3…`.

use std::ffi::CString;
use std::path::Path;

/// The function names `fmi3Functions.h` declares: its `#define fmi3X fmi3FullName(fmi3X)`.
fn standard_functions() -> Vec<String> {
    let header =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/fmi3/fmi3Functions.h");
    let text = std::fs::read_to_string(&header).expect("tests/fixtures/fmi3/fmi3Functions.h");
    text.lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            let name = words.next()?;
            let value = words.next()?;
            (value == format!("fmi3FullName({name})")).then(|| name.to_string())
        })
        .collect()
}

fn library() -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    let deps = exe.parent().expect("target/<profile>/deps");
    [
        deps.join("libachilles_fmu3.so"),
        deps.join("../libachilles_fmu3.so"),
    ]
    .into_iter()
    .find(|p| p.is_file())
    .expect("libachilles_fmu3.so: cargo build -p achilles-fmu3")
}

#[test]
fn the_library_exports_every_function_of_fmi3functions_h() {
    let names = standard_functions();
    assert!(
        names.len() >= 70,
        "{} names read from the header",
        names.len()
    );
    assert!(names.iter().any(|n| n == "fmi3DoStep") && names.iter().any(|n| n == "fmi3GetFloat64"));
    let path = CString::new(library().to_string_lossy().as_bytes()).unwrap();
    // SAFETY: a library of this workspace; RTLD_NOW resolves it fully.
    let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    assert!(!handle.is_null(), "dlopen {path:?}");
    let missing: Vec<_> = names
        .iter()
        .filter(|n| {
            let symbol = CString::new(n.as_str()).unwrap();
            // SAFETY: a live handle, a NUL-terminated name.
            unsafe { libc::dlsym(handle, symbol.as_ptr()) }.is_null()
        })
        .collect();
    assert!(missing.is_empty(), "not exported: {missing:?}");
    // and nothing the header does not declare (a wrong name is not an FMI function)
    for extra in ["fmi3SetInputDerivatives", "fmi2DoStep", "fmi2Instantiate"] {
        let symbol = CString::new(extra).unwrap();
        assert!(
            unsafe { libc::dlsym(handle, symbol.as_ptr()) }.is_null(),
            "{extra} exported"
        );
    }
}
