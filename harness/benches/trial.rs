//! The harness's step loop on the embedded 2.5 s OpenSim trial: µs per trial
//! and ns per step, excluding process start and file reading (the inputs are
//! loaded once; each trial instantiates, initialises, steps and reads every
//! output). At the ID's 60 Hz (151 samples) and resampled to the GRF's
//! 600 Hz (1501 samples).
//!
//! `cargo run --release -p fmu && cargo bench -p harness --bench trial`

use harness::importer::Fmu;
use harness::run::{default_trial, simulate, Inputs};
use std::time::Instant;

fn main() {
    let config = default_trial::config().expect("default trial");
    let fmu = Fmu::open(&config.fmu)
        .unwrap_or_else(|e| panic!("{e} (run `cargo run --release -p fmu` first)"));
    for (label, step) in [
        ("60 Hz, 151 samples", None),
        ("600 Hz, 1501 samples", Some(1.0 / 600.0)),
    ] {
        let inputs =
            Inputs::load(&fmu, &config.inputs, config.mapping.as_deref(), step).expect("inputs");
        let steps = inputs.time.len() - 1;
        // warm up, then take the best of several batches (shared machines are noisy)
        simulate(&fmu, &inputs, &config.settings, false).expect("simulate");
        let repeats = 200;
        let best = (0..5)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..repeats {
                    std::hint::black_box(
                        simulate(&fmu, &inputs, &config.settings, false).expect("simulate"),
                    );
                }
                start.elapsed().as_secs_f64() / repeats as f64
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "harness trial, {label}: {:8.1} µs per trial, {:6.0} ns per step (set 12 inputs + derivatives, fmi2DoStep, get 14 outputs)",
            best * 1e6,
            best * 1e9 / steps as f64
        );
    }
}
