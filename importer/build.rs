//! Compiles the C shim of `fmi_importer`: the variadic FMI 2.0 logger callback,
//! which stable Rust cannot define.

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("harness_fmi2_logger");
}
