//! `harness`: steps FMI 2.0 Co-Simulation FMUs through their C ABI.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "Step FMI 2.0 Co-Simulation FMUs (Achilles.fmu by default) through their C ABI")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The thesis' passive creep and isometric responses through the FMU, against their closed forms.
    Demo {
        /// The FMU to step.
        #[arg(long, default_value_os_t = default_fmu())]
        fmu: PathBuf,
        /// Folder for the CSV and SVG results.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
    },
}

fn default_fmu() -> PathBuf {
    PathBuf::from("target/fmu/Achilles.fmu")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Demo {
        fmu: default_fmu(),
        out: PathBuf::from("out/demo"),
    });
    let result = match command {
        Command::Demo { fmu, out } => demo(&fmu, &out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("harness: {message}");
            ExitCode::FAILURE
        }
    }
}

fn demo(fmu: &std::path::Path, out: &std::path::Path) -> Result<(), String> {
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
    Ok(())
}
