//! The harness stepping the embedded 2.5 s OpenSim trial through the packaged FMU:
//! µs per trial and ns per step, excluding process start and file reading (the inputs
//! are loaded once; each trial instantiates, applies the settings, initialises, sets
//! the 12 inputs and their derivatives, steps and reads every output at every sample).
//! At the ID's 60 Hz (151 samples) and resampled to the GRF's 600 Hz (1501 samples).
//!
//! Three loops do the same FMI calls, so their differences tell where the time goes:
//! - `simulate`: `harness::run::simulate`, as `harness run` does;
//! - `importer`: the same calls through `harness::importer::Instance` with buffers
//!   allocated once per trial (what `simulate` costs without its per-step allocations
//!   and formatting);
//! - `raw`: the same calls through the raw C function pointers (no importer at all):
//!   the FMU's own cost.
//!
//! Heap allocations per step are counted by this binary's global allocator (the
//! harness's; the dlopened FMU has its own).
//!
//! `cargo run --release -p fmu && cargo bench -p harness --bench trial`
//!
//! The FMU is `ACHILLES_FMU`, else `$CARGO_TARGET_DIR/fmu/Achilles.fmu`, else
//! `target/fmu/Achilles.fmu`. `trial --loop LOOP RATE N` runs only N trials of LOOP
//! (`simulate`, `importer` or `raw`) at RATE (`60` or `600`) Hz, for callgrind;
//! `trial --steps RATE` prints the number of steps of a trial. With
//! `PERF_RESULTS=FILE` every figure is also appended to FILE as a JSON line.

use harness::importer::{Fmu, Instance};
use harness::run::{default_trial, simulate, Inputs, ResolvedSetting, Value};
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;

/// `System`, counting allocations.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to `System`, only adding a counter.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// What one trial needs besides the `Fmu`: the inputs, the settings resolved, the
/// output value references.
struct Trial {
    inputs: Inputs,
    settings: Vec<harness::run::Setting>,
    resolved: Vec<ResolvedSetting>,
    outputs: Vec<u32>,
    input_vrs: Vec<u32>,
    orders: Vec<i32>,
}

impl Trial {
    fn load(fmu: &Fmu, step: Option<f64>) -> Trial {
        let mut config = default_trial::config().expect("default trial");
        config.step = step;
        let inputs = Inputs::load(fmu, &config).expect("inputs");
        let resolved = config
            .settings
            .iter()
            .map(|s| s.resolve(fmu).expect("setting"))
            .collect();
        let outputs = fmu
            .description()
            .variables()
            .iter()
            .filter(|v| v.causality == Some(model_description::Causality::Output))
            .filter(|v| matches!(v.kind, model_description::VariableKind::Real(_)))
            .map(|v| v.value_reference)
            .collect();
        let input_vrs: Vec<u32> = inputs.signals.iter().map(|s| s.vr).collect();
        let orders = vec![1; input_vrs.len()];
        Trial {
            inputs,
            settings: config.settings,
            resolved,
            outputs,
            input_vrs,
            orders,
        }
    }

    fn steps(&self) -> usize {
        self.inputs.time.len() - 1
    }

    /// An instance with the settings applied, initialised with the inputs at t0.
    fn start<'a>(&self, fmu: &'a Fmu) -> Instance<'a> {
        let time = &self.inputs.time;
        let mut instance = fmu.instantiate("bench", false).expect("instantiate");
        for s in &self.resolved {
            match &s.value {
                Value::Real(v) => instance.set_real(&[s.vr], &[*v]),
                Value::Integer(v) => instance.set_integer(&[s.vr], &[*v]),
                Value::Boolean(v) => instance.set_boolean(&[s.vr], &[*v]),
                Value::String(v) => instance.set_string(&[s.vr], &[v.as_str()]),
            }
            .expect("setting");
        }
        instance
            .setup_experiment(None, time[0], Some(time[time.len() - 1]))
            .expect("setup");
        instance.enter_initialization_mode().expect("enter");
        instance
            .set_real(&self.input_vrs, self.inputs.feed().values(0))
            .expect("u0");
        instance.exit_initialization_mode().expect("exit");
        instance
    }

    /// One trial through `Instance`'s methods, from the inputs' feed (values and
    /// slopes laid out per step) into one row of outputs per point; returns the rows.
    fn importer(&self, fmu: &Fmu) -> Vec<f64> {
        let (time, feed) = (&self.inputs.time, self.inputs.feed());
        let (n, width) = (time.len(), self.outputs.len());
        let mut instance = self.start(fmu);
        let mut rows = vec![0.0; n * width];
        instance
            .get_real(&self.outputs, &mut rows[..width])
            .expect("outputs");
        for k in 0..n - 1 {
            let (t, h) = (time[k], time[k + 1] - time[k]);
            instance
                .set_real(&self.input_vrs, feed.values(k))
                .expect("inputs");
            instance
                .set_real_input_derivatives(&self.input_vrs, &self.orders, feed.slopes(k))
                .expect("derivatives");
            instance.do_step(t, h).expect("step");
            instance
                .get_real(&self.outputs, &mut rows[(k + 1) * width..(k + 2) * width])
                .expect("outputs");
            let _ = instance.take_messages();
        }
        instance.terminate().expect("terminate");
        rows
    }

    /// One trial with the same calls through the raw C function pointers.
    fn raw(&self, fmu: &Fmu) -> Vec<f64> {
        let (time, feed) = (&self.inputs.time, self.inputs.feed());
        let (n, width) = (time.len(), self.outputs.len());
        let mut instance = self.start(fmu);
        let (f, c) = (fmu.functions(), instance.component());
        let f = f.expect("an FMI 2.0 FMU");
        let cs = fmu
            .co_simulation_functions()
            .expect("an FMU with <CoSimulation>");
        // Rows written by fmi2GetReal only (not zeroed first: that is not the FMU's cost).
        let mut rows: Vec<f64> = Vec::with_capacity(n * width);
        let (vrs, nvr, outs) = (&self.input_vrs, self.input_vrs.len(), &self.outputs);
        let mut statuses = 0;
        // SAFETY: the component is live and initialised; every array holds its count
        // (a feed row holds nvr values, an output row `width` within the capacity);
        // the length is set once every row has been written, all calls fmi2OK.
        unsafe {
            let out = rows.as_mut_ptr();
            statuses |= (f.fmi2GetReal)(c, outs.as_ptr(), width, out);
            for k in 0..n - 1 {
                let (t, h) = (time[k], time[k + 1] - time[k]);
                statuses |= (f.fmi2SetReal)(c, vrs.as_ptr(), nvr, feed.values(k).as_ptr());
                statuses |= (cs.fmi2SetRealInputDerivatives)(
                    c,
                    vrs.as_ptr(),
                    nvr,
                    self.orders.as_ptr(),
                    feed.slopes(k).as_ptr(),
                );
                statuses |= (cs.fmi2DoStep)(c, t, h, 0);
                let row = out.add((k + 1) * width);
                statuses |= (f.fmi2GetReal)(c, outs.as_ptr(), width, row);
            }
            assert_eq!(statuses, 0, "a call did not return fmi2OK");
            rows.set_len(n * width);
        }
        instance.terminate().expect("terminate");
        rows
    }

    fn simulate(&self, fmu: &Fmu) -> usize {
        let trajectory = simulate(fmu, &self.inputs, &self.settings, false).expect("simulate");
        trajectory.outputs.len()
    }

    fn run(&self, fmu: &Fmu, which: &str) {
        match which {
            "simulate" => {
                black_box(self.simulate(fmu));
            }
            "importer" => {
                black_box(self.importer(fmu));
            }
            "raw" => {
                black_box(self.raw(fmu));
            }
            other => panic!("unknown loop {other}"),
        }
    }
}

/// Best µs per trial over batches of `repeats` trials (at least 5 batches, more within
/// about 1 s), and heap allocations per trial.
fn measure(trial: &Trial, fmu: &Fmu, which: &str, repeats: usize) -> (f64, f64) {
    trial.run(fmu, which);
    let (mut best, mut allocations) = (f64::INFINITY, f64::INFINITY);
    let budget = Instant::now();
    let mut batches = 0;
    while batches < 5 || (budget.elapsed().as_secs_f64() < 1.0 && batches < 500) {
        let before = ALLOCATIONS.load(Relaxed);
        let start = Instant::now();
        for _ in 0..repeats {
            trial.run(fmu, which);
        }
        best = best.min(start.elapsed().as_secs_f64() * 1e6 / repeats as f64);
        allocations = allocations.min((ALLOCATIONS.load(Relaxed) - before) as f64 / repeats as f64);
        batches += 1;
    }
    (best, allocations)
}

/// Prints a figure, with its ratio to `target` (the goal is `≤ target`), and appends it
/// to `$PERF_RESULTS`.
fn figure(key: &str, label: &str, value: f64, unit: &str, target: Option<f64>) {
    let comparison = target.map_or(String::new(), |t| {
        let verdict = if value <= t { "met" } else { "MISSED" };
        format!("{:6.2}× target ≤ {t} {unit} ({verdict})", value / t)
    });
    println!("{label:<66} {value:>9.1} {unit:<5} {comparison}");
    if let Some(file) = std::env::var_os("PERF_RESULTS") {
        use std::io::Write;
        let target = target.map_or("null".to_owned(), |t| t.to_string());
        let line = format!(
            "{{\"key\":\"{key}\",\"label\":\"{label}\",\"value\":{value},\"unit\":\"{unit}\",\"target\":{target}}}\n"
        );
        let _ = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(file)
            .and_then(|mut f| f.write_all(line.as_bytes()));
    }
}

fn main() {
    let path = harness::run::RunConfig::measured_fmu();
    let fmu = Fmu::open(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run `cargo run --release -p fmu` first)",
            path.display()
        )
    });
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--steps") {
        let step = (args.get(i + 1).map(String::as_str) == Some("600")).then_some(1.0 / 600.0);
        println!("{}", Trial::load(&fmu, step).steps());
        return;
    }
    if let Some(i) = args.iter().position(|a| a == "--loop") {
        let which = args.get(i + 1).expect("--loop LOOP RATE N");
        let rate = args.get(i + 2).expect("--loop LOOP RATE N");
        let n: usize = args
            .get(i + 3)
            .and_then(|n| n.parse().ok())
            .expect("--loop LOOP RATE N");
        let step = (rate == "600").then_some(1.0 / 600.0);
        let trial = Trial::load(&fmu, step);
        for _ in 0..n {
            trial.run(&fmu, which);
        }
        return;
    }

    // The three loops must agree (same calls, same FMU).
    let check = Trial::load(&fmu, None);
    let trajectory = simulate(&fmu, &check.inputs, &check.settings, false).expect("simulate");
    let lean = check.importer(&fmu);
    let raw = check.raw(&fmu);
    for (k, &vr) in check.outputs.iter().enumerate() {
        let name = &fmu
            .description()
            .variables()
            .iter()
            .find(|v| v.value_reference == vr && v.causality.is_some())
            .expect("output")
            .name;
        let signal = trajectory.output(name).expect("output of simulate");
        let width = check.outputs.len();
        let column =
            |rows: &[f64]| -> Vec<f64> { rows.iter().skip(k).step_by(width).copied().collect() };
        assert_eq!(
            signal.values,
            column(&lean),
            "{name}: simulate and the importer loop differ"
        );
        assert_eq!(
            column(&lean),
            column(&raw),
            "{name}: importer and raw loops differ"
        );
    }

    println!(
        "harness stepping the 2.5 s OpenSim trial ({}), best batch, excluding process start and file reading",
        path.display()
    );
    for (rate, step, repeats) in [(60, None, 50), (600, Some(1.0 / 600.0), 5)] {
        let trial = Trial::load(&fmu, step);
        let steps = trial.steps();
        println!(
            "-- {rate} Hz: {steps} steps of set {} inputs + {} derivatives, fmi2DoStep, get {} outputs",
            trial.input_vrs.len(),
            trial.input_vrs.len(),
            trial.outputs.len()
        );
        let target = (rate == 600).then_some(300.0);
        let mut results = Vec::new();
        for (which, what) in [
            ("simulate", "harness::run::simulate (as `harness run`)"),
            ("importer", "importer::Instance calls, buffers reused"),
            ("raw", "raw C function pointers (the FMU alone)"),
        ] {
            let (us, allocations) = measure(&trial, &fmu, which, repeats);
            figure(
                &format!("trial{rate}.{which}.us"),
                &format!("{what}, µs per trial"),
                us,
                "µs",
                target,
            );
            figure(
                &format!("trial{rate}.{which}.ns_per_step"),
                "  ns per step",
                us * 1e3 / steps as f64,
                "ns",
                None,
            );
            figure(
                &format!("trial{rate}.{which}.allocs_per_step"),
                "  harness heap allocations per step (per-trial ones spread)",
                allocations / steps as f64,
                "",
                None,
            );
            results.push(us);
        }
        figure(
            &format!("trial{rate}.importer_overhead.ns_per_step"),
            "importer overhead per step (importer − raw, 4 calls)",
            (results[1] - results[2]) * 1e3 / steps as f64,
            "ns",
            None,
        );
        figure(
            &format!("trial{rate}.simulate_overhead.ns_per_step"),
            "simulate's own per-step work (simulate − importer)",
            (results[0] - results[1]) * 1e3 / steps as f64,
            "ns",
            None,
        );
    }
}
