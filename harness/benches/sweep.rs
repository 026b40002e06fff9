//! A parameter sweep: 10,000 simulations of the embedded OpenSim trial (60 Hz, 150 steps,
//! inverse-dynamics drive), each with its own thesis preset (or `custom`), tendon law
//! exponent α ∈ {1, 2, 3} and foot mass (±10 % of the model's), on all cores with rayon.
//! One `Fmu` is opened and shared; every simulation instantiates its own instance in the
//! thread that runs it (`harness::run::simulate`, as `harness run` does). Prints trials
//! per second on all cores and on one, and the spread of the peak tendon strain.
//!
//! `cargo run --release -p fmu && cargo bench -p harness --bench sweep`
//!
//! `SWEEP_TRIALS` (default 10000) and `SWEEP_RATE` (`60` or `600` Hz) change the sweep;
//! the FMU is `ACHILLES_FMU`, else `$CARGO_TARGET_DIR/fmu/Achilles.fmu`, else
//! `target/fmu/Achilles.fmu`. With `PERF_RESULTS=FILE` the figures are also appended to
//! FILE as JSON lines.

use harness::importer::Fmu;
use harness::run::{default_trial, enumeration_items, simulate, Inputs, Setting};
use rayon::prelude::*;
use std::time::Instant;

/// CPU time (user + system) this process has used so far, s.
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage fills the struct it is given.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_SELF, &mut usage);
        usage
    };
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

fn figure(key: &str, label: &str, value: f64, unit: &str) {
    println!("{label:<66} {value:>10.1} {unit}");
    if let Some(file) = std::env::var_os("PERF_RESULTS") {
        use std::io::Write;
        let line = format!(
            "{{\"key\":\"{key}\",\"label\":\"{label}\",\"value\":{value},\"unit\":\"{unit}\",\"target\":null}}\n"
        );
        let _ = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(file)
            .and_then(|mut f| f.write_all(line.as_bytes()));
    }
}

/// The settings of simulation `i`: the trial's, then preset, α and foot mass.
fn settings(base: &[Setting], presets: &[String], foot_mass: f64, i: usize) -> Vec<Setting> {
    let mut settings = base.to_vec();
    let preset = &presets[i % presets.len()];
    let alpha = 1 + (i / presets.len()) % 3;
    let mass = foot_mass * (0.9 + 0.2 * (i % 101) as f64 / 100.0);
    settings.push(Setting::new("preset", preset, "sweep"));
    settings.push(Setting::new("tendon.alpha", alpha, "sweep"));
    settings.push(Setting::real("foot.mass", mass, "sweep"));
    settings
}

/// Peak tendon strain of one simulation.
fn peak_strain(fmu: &Fmu, inputs: &Inputs, settings: &[Setting]) -> f64 {
    let trajectory = simulate(fmu, inputs, settings, false).expect("simulate");
    trajectory
        .output("tendon.strain")
        .expect("tendon.strain")
        .values
        .iter()
        .fold(f64::NEG_INFINITY, |a, &b| a.max(b))
}

fn main() {
    let trials: usize = std::env::var("SWEEP_TRIALS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let step = match std::env::var("SWEEP_RATE").as_deref() {
        Ok("600") => Some(1.0 / 600.0),
        _ => None,
    };
    let path = harness::run::RunConfig::measured_fmu();
    let fmu = Fmu::open(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run `cargo run --release -p fmu` first)",
            path.display()
        )
    });
    let mut config = default_trial::config().expect("default trial");
    config.step = step;
    let inputs = Inputs::load(&fmu, &config).expect("inputs");
    let foot_mass = default_trial::FootParameters::default_trial()
        .expect("foot parameters")
        .foot_mass_kg;
    let presets: Vec<String> = enumeration_items(fmu.description(), "Preset")
        .into_iter()
        .map(|(name, _)| name)
        .collect();
    assert!(!presets.is_empty(), "the FMU declares no Preset items");
    // All settings built beforehand: the timed part is simulating.
    let all: Vec<Vec<Setting>> = (0..trials)
        .map(|i| settings(&config.settings, &presets, foot_mass, i))
        .collect();
    let steps = inputs.time.len() - 1;
    let threads = rayon::current_num_threads();
    println!(
        "parameter sweep: {trials} simulations of the trial ({steps} steps each; {} presets × α 1–3 × foot mass ±10 %), {threads} threads",
        presets.len()
    );

    // Warm-up, and the single-thread rate on a slice of the sweep.
    let sample = trials.min(1000);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    let start = Instant::now();
    one.install(|| {
        all[..sample].par_iter().for_each(|s| {
            std::hint::black_box(peak_strain(&fmu, &inputs, s));
        })
    });
    let single = sample as f64 / start.elapsed().as_secs_f64();

    let (start, cpu) = (Instant::now(), cpu_seconds());
    let peaks: Vec<f64> = all
        .par_iter()
        .map(|s| peak_strain(&fmu, &inputs, s))
        .collect();
    let elapsed = start.elapsed().as_secs_f64();
    let cpus = (cpu_seconds() - cpu) / elapsed;
    let rate = trials as f64 / elapsed;
    let (low, high) = peaks
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    figure(
        "sweep.trials_per_s",
        &format!("trials per second, {threads} threads"),
        rate,
        "1/s",
    );
    figure(
        "sweep.seconds",
        &format!("wall time for {trials} trials"),
        elapsed,
        "s",
    );
    figure(
        "sweep.trials_per_s_1thread",
        &format!("trials per second, 1 thread ({sample} trials)"),
        single,
        "1/s",
    );
    figure(
        "sweep.speedup",
        &format!("speed-up, {threads} threads : 1"),
        rate / single,
        "×",
    );
    figure(
        "sweep.cpus",
        &format!("CPUs this process kept busy meanwhile (of {threads})"),
        cpus,
        "",
    );
    figure(
        "sweep.cpu_ns_per_step",
        "CPU ns per step",
        elapsed * cpus * 1e9 / (trials * steps) as f64,
        "ns",
    );
    println!(
        "peak tendon strain over the sweep: {:.2} % … {:.2} %",
        low * 100.0,
        high * 100.0
    );
}
