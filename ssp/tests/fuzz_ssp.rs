//! Property-based fuzzing of the SSP reader: whatever the SystemStructure.ssd and the
//! parameter-value file (`.ssv`) hold, `Ssp::open` of the folder never panics, never
//! overflows its stack, and every error names the file at fault and, for a problem in one
//! element, a line inside that file.
//!
//! Inputs: the two example systems of `examples/` (the foot pulled by the calf, quiet
//! standing) and hostile seeds found by hand (issue 21): component names that climb out of
//! the output folder (`../../pwned`, `/abs/pwned`), components and connectors named twice,
//! 4,000 sibling connectors (the SSD line numbers were once quadratic), elements nested far
//! deeper than any system (a tree dropped recursively overflows the stack), a connector in
//! degrees on a variable in radians, an `.ssv` value in mm, entity declarations. Each is
//! read as it is, then cut and mutated: bytes deleted, inserted (XML markup, entities,
//! quotes, line ends), replaced; lines deleted, duplicated or swapped; attribute values
//! replaced by NaN, inf, 1e999, empty, huge or path-like values.
//!
//! Reproducible: ChaCha with a fixed seed (`FUZZ_SEED=<u64>` to vary), `PROPTEST_CASES`
//! cases (default 256) per property, no failure persistence.

use proptest::prelude::*;
use proptest::sample::Index;
use ssp_system::{Ssp, SspError};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use test_support::fuzz::edits as fuzz;

const SSD: &str = "SystemStructure.ssd";
const SSV: &str = "resources/parameters.ssv";

/// An SSP folder's two texts.
#[derive(Debug, Clone)]
struct System {
    ssd: String,
    ssv: String,
}

fn example(name: &str) -> System {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name);
    let read = |file: &str| {
        std::fs::read_to_string(root.join(file)).unwrap_or_else(|e| panic!("{name}/{file}: {e}"))
    };
    System {
        ssd: read(SSD),
        ssv: read(SSV),
    }
}

/// The first `<ssd:Connector …/>` line of `ssd` repeated `times` times in its place.
fn many_connectors(ssd: &str, times: usize) -> String {
    let line = ssd
        .lines()
        .find(|l| l.trim_start().starts_with("<ssd:Connector "))
        .expect("a connector line");
    ssd.replacen(line, &format!("{line}\n").repeat(times), 1)
}

/// The real systems and the hostile seeds, by name.
fn seeds() -> Vec<(&'static str, System)> {
    let foot = example("foot-pulled-by-calf");
    let standing = example("quiet-standing");
    let with_ssd = |ssd: String| System {
        ssd,
        ssv: foot.ssv.clone(),
    };
    let depth = 100_000;
    let nested = foot.ssd.replacen(
        "<ssd:Elements>",
        &format!(
            "<ssd:Elements>{}{}",
            "<a>".repeat(depth),
            "</a>".repeat(depth)
        ),
        1,
    );
    vec![
        ("foot", foot.clone()),
        ("standing", standing.clone()),
        ("climbing", with_ssd(foot.ssd.replace("name=\"foot\"", "name=\"../../pwned\""))),
        ("absolute", with_ssd(foot.ssd.replace("name=\"calf\"", "name=\"/abs/pwned\""))),
        ("twice", with_ssd(foot.ssd.replace("name=\"calf\"", "name=\"foot\""))),
        ("siblings", with_ssd(many_connectors(&foot.ssd, 4000))),
        ("nested", with_ssd(nested)),
        ("degrees", with_ssd(foot.ssd.replace("unit=\"rad\"", "unit=\"deg\""))),
        ("millimetres", System {
            ssv: foot.ssv.replacen("<ssv:Real value=", "<ssv:Real unit=\"mm\" value=", 1),
            ..foot.clone()
        }),
        ("entities", with_ssd(foot.ssd.replacen(
            "<ssd:SystemStructureDescription",
            "<!DOCTYPE d [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;\">]>\n<ssd:SystemStructureDescription",
            1,
        ))),
    ]
}

/// Opens `system` as an SSP folder: no panic; an error names SystemStructure.ssd or the
/// `.ssv` (or the folder) and a line inside the file it names.
fn check(system: &System) -> Result<(), TestCaseError> {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir(dir.path().join("resources")).expect("resources");
    std::fs::write(dir.path().join(SSD), &system.ssd).expect("ssd");
    std::fs::write(dir.path().join(SSV), &system.ssv).expect("ssv");
    let opened = catch_unwind(AssertUnwindSafe(|| Ssp::open(dir.path())))
        .map_err(|_| TestCaseError::fail("Ssp::open panicked"))?;
    match opened {
        Ok(_) => Ok(()),
        Err(e) => check_error(&e, system, dir.path()),
    }
}

fn check_error(e: &SspError, system: &System, dir: &Path) -> Result<(), TestCaseError> {
    let folder = dir.display().to_string();
    let text = if e.file.ends_with(SSD) {
        &system.ssd
    } else if e.file.ends_with("parameters.ssv") {
        &system.ssv
    } else if e.file == folder || e.file.ends_with(".fmu") {
        prop_assert!(e.line.is_none(), "{e}");
        return Ok(());
    } else {
        return Err(TestCaseError::fail(format!(
            "the error names no file of the SSP: {e}"
        )));
    };
    prop_assert!(e.file.starts_with(&folder), "{e}");
    if let Some(line) = e.line {
        let lines = text.bytes().filter(|&b| b == b'\n').count() + 1;
        prop_assert!((1..=lines).contains(&line), "line {line} of {lines}: {e}");
    }
    Ok(())
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("<".to_string()),
        Just(">".to_string()),
        Just("/>".to_string()),
        Just("</ssd:Component>".to_string()),
        Just("<ssd:Component name=\"x\" source=\"resources/x.fmu\">".to_string()),
        Just("\"".to_string()),
        Just("&".to_string()),
        Just("&amp;".to_string()),
        Just("&#0;".to_string()),
        Just("<!--".to_string()),
        Just("<![CDATA[".to_string()),
        Just("xmlns:ssd=\"urn:other\"".to_string()),
        Just("\n".to_string()),
        Just("\r".to_string()),
        Just("\u{feff}".to_string()),
        Just("\u{0}".to_string()),
        "[ -~]{1,8}",
        "\\PC{1,4}",
    ]
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e999".to_string()),
        Just(String::new()),
        Just("../../pwned".to_string()),
        Just("/etc/passwd".to_string()),
        Just("resources/../../x.fmu".to_string()),
        Just("deg".to_string()),
        Just("input".to_string()),
        (1usize..400).prop_map(|n| "9".repeat(n)),
        any::<f64>().prop_map(|x| x.to_string()),
        "[a-zA-Z._]{1,12}",
    ]
}

#[derive(Debug, Clone)]
enum Mutation {
    Edit(fuzz::Edit),
    /// Replaces the value of the `k`-th attribute (`name="value"`).
    Attribute(Index, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        13 => fuzz::edit(token()).prop_map(Mutation::Edit),
        6 => (any::<Index>(), value()).prop_map(|(i, v)| Mutation::Attribute(i, v)),
    ]
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut text = text.to_string();
    for m in mutations {
        text = match m {
            Mutation::Edit(edit) => fuzz::apply(text, edit),
            Mutation::Attribute(i, value) => {
                let starts: Vec<usize> = text.match_indices("=\"").map(|(at, _)| at + 2).collect();
                if starts.is_empty() {
                    text
                } else {
                    let start = starts[i.index(starts.len())];
                    let end = text[start..].find('"').map_or(text.len(), |n| start + n);
                    format!("{}{value}{}", &text[..start], &text[end..])
                }
            }
        };
    }
    text
}

#[test]
fn every_seed_is_read_or_refused_by_name() {
    for (name, system) in seeds() {
        if let Err(e) = check(&system) {
            panic!("seed {name}: {e}");
        }
    }
    // the examples are read as they are, the hostile ones named for what they are
    for (name, refused) in [
        ("foot", None),
        ("standing", None),
        ("twice", Some("foot")),
        ("nested", Some("deep")),
    ] {
        let system = seeds()
            .into_iter()
            .find(|(n, _)| *n == name)
            .expect("seed")
            .1;
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::create_dir(dir.path().join("resources")).expect("resources");
        std::fs::write(dir.path().join(SSD), &system.ssd).expect("ssd");
        std::fs::write(dir.path().join(SSV), &system.ssv).expect("ssv");
        match (Ssp::open(dir.path()), refused) {
            (Ok(_), None) => {}
            (Err(e), Some(word)) => assert!(e.to_string().contains(word), "{name}: {e}"),
            (Ok(_), Some(_)) => panic!("{name}: read"),
            (Err(e), None) => panic!("{name}: {e}"),
        }
    }
}

#[test]
fn mutated_systems_never_panic() {
    let seeds = seeds();
    let strategy = (
        any::<Index>(),
        any::<bool>(),
        proptest::collection::vec(mutation(), 1..6),
    );
    let mut runner = test_support::fuzz::runner(0x55, 0x7373_705f_6675_7a7a, u32::MAX);
    let started = std::time::Instant::now();
    let result = runner.run(&strategy, |(seed, in_ssd, mutations)| {
        let mut system = seeds[seed.index(seeds.len())].1.clone();
        if in_ssd {
            system.ssd = mutate(&system.ssd, &mutations);
        } else {
            system.ssv = mutate(&system.ssv, &mutations);
        }
        check(&system)
    });
    println!(
        "mutated systems: {} cases in {:.2} s",
        runner.config().cases,
        started.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}
