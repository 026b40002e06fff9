//! The FMI 3.0 build of Achilles in `do_step`'s loops, for callgrind
//! (`perf/callgrind.sh`): `do_step3 --loop CASE N` sets up CASE and runs it N times, CASE
//! one of `fmi3-linear`, `fmi3-id`, `fmi3-id-values`, `fmi3-me-cycle` (the exports linked
//! here) and `fmu3-…` of each (the packaged `target/fmu/3.0/Achilles.fmu`), as
//! `do_step/fmi3.rs` describes. A binary of its own: linked beside the FMI 2.0 exports in
//! `do_step`, the model's functions would have two callers, and LTO would inline them
//! differently into the 2.0 ones the 2.0 figures measure.

#[path = "do_step/trial.rs"]
mod trial;
#[path = "do_step/fmi3.rs"]
mod v3;

fmi3::export!(achilles::Achilles);

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "do_step3 --loop CASE N";
    let Some(at) = args.iter().position(|a| a == "--loop") else {
        // (as `cargo bench` runs it: it measures nothing by time)
        println!("do_step3: nothing to time; {usage} runs a case for perf/callgrind.sh");
        return;
    };
    let name = args.get(at + 1).expect(usage);
    let steps: usize = args.get(at + 2).and_then(|n| n.parse().ok()).expect(usage);
    let mut case = v3::prepare(name).unwrap_or_else(|| panic!("unknown case {name}"));
    case.run(steps);
}
