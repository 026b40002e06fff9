//! `harness demo`: the thesis' closed-form responses through the FMU (`harness::demo`).

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness demo`.
#[derive(Args)]
pub struct DemoArgs {
    /// The FMU to step.
    #[arg(long, default_value_os_t = default_fmu())]
    fmu: PathBuf,
    /// Folder for the CSV and SVG results.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
}

fn default_fmu() -> PathBuf {
    PathBuf::from("target/fmu/Achilles.fmu")
}

/// Steps the FMU, prints each check's error and fails on one off its closed form.
pub fn run(args: DemoArgs) -> Result<ExitCode, String> {
    let (fmu, out) = (&args.fmu, &args.out);
    if !fmu.exists() {
        return Err(format!(
            "{} does not exist: build it with `cargo run --release -p fmu`",
            fmu.display()
        ));
    }
    println!(
        "Stepping {} through its C ABI ({}):",
        fmu.display(),
        harness::demo::PRESET
    );
    let checks = harness::demo::run(fmu, out)?;
    for c in &checks {
        println!(
            "  {:<32} max error {:.2e} of the signal's range",
            c.name, c.max_relative_error
        );
    }
    println!(
        "Results: {}/passive_creep.{{csv,svg}}, {}/isometric.{{csv,svg}}",
        out.display(),
        out.display()
    );
    if let Some(bad) = checks.iter().find(|c| c.max_relative_error > 1e-9) {
        return Err(format!(
            "{} deviates from its closed form by {:.2e}",
            bad.name, bad.max_relative_error
        ));
    }
    Ok(ExitCode::SUCCESS)
}
