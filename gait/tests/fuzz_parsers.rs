//! Property-based fuzzing of the recording and mapping readers: whatever the
//! text, `Recording::parse` (OpenSim, TRC, delimited) and `Mapping::parse`
//! never panic, and every error names the file and, for a problem on one
//! line, that 1-based line as a `path:line:` prefix.
//!
//! Inputs: the real files of `data/` (OpenSim subject01's GRF `.mot`, inverse
//! dynamics `.sto`, kinematics `.mot`, marker `.trc`; csu-hmc `rawdata.txt`;
//! the derived `.tsv` and its `achilles_mapping.toml`), cut after any number
//! of lines and mutated: bytes deleted, inserted (delimiters, line ends, a
//! bare CR, quotes, BOM, comment marks, `endheader`), replaced; lines deleted,
//! duplicated (repeated times) or swapped (time going back); cells replaced
//! by NaN, inf, 1e999, huge or empty values; header counts changed; and
//! random bytes. Also read with the wrong reader.
//!
//! Checked for every parse:
//! - no panic (`catch_unwind`);
//! - `Ok`: time non-empty, finite and strictly increasing, every column as
//!   long as time, values finite or NaN (missing);
//! - `Err`: the message starts with the path; with a line, with
//!   `path:line: ` and 1 <= line <= the number of lines of the text; without
//!   a line, only for errors about the file as a whole.
//!
//! Recordings that were read are also resampled at random times and mapped
//! with random mappings: no panic, errors naming the file.
//!
//! Reproducible: ChaCha with a fixed seed (`FUZZ_SEED=<u64>` to vary),
//! `PROPTEST_CASES` cases (default 256) per property, no failure persistence.

use gait_data::recordings::{Format, Mapping, Recording, RecordingError};

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{TestCaseError, TestRunner};
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use test_support::fuzz::edits as fuzz;

/// A deterministic runner: ChaCha seeded from `FUZZ_SEED` (or a fixed
/// default) and `salt`, `PROPTEST_CASES` cases (default 256) at most `limit`.
fn runner_with(salt: u8, limit: u32) -> TestRunner {
    test_support::fuzz::runner(salt, 0x7265_636f_7264_696e, limit)
}

fn runner(salt: u8) -> TestRunner {
    runner_with(salt, u32::MAX)
}

thread_local! {
    /// Texts read (Ok) and refused (Err) on this test's thread.
    static READ: Cell<u64> = const { Cell::new(0) };
    static REFUSED: Cell<u64> = const { Cell::new(0) };
}

fn run<S: Strategy>(
    salt: u8,
    name: &str,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let mut runner = runner(salt);
    let start = std::time::Instant::now();
    let result = runner.run(&strategy, test);
    println!(
        "{name}: {} cases; {} texts read, {} refused (shrinking included); {:.2} s",
        runner.config().cases,
        READ.get(),
        REFUSED.get(),
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

// ---------------------------------------------------------------- the real files

struct Seed {
    /// As named in errors (the real relative path).
    path: PathBuf,
    format: Format,
    text: String,
}

fn seeds() -> &'static [Seed] {
    static SEEDS: OnceLock<Vec<Seed>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        [
            ("opensim-gait2354/gait10dof18musc/subject01_walk_grf.mot", Format::OpenSim),
            ("opensim-gait2354/gait10dof18musc/subject01_walk_ID.sto", Format::OpenSim),
            ("opensim-gait2354/gait10dof18musc/subject01_walk_IK.mot", Format::OpenSim),
            ("opensim-gait2354/gait2354/subject01_walk1.trc", Format::Trc),
            ("csu-hmc-leg2d/rawdata.txt", Format::Delimited),
            (
                "opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv",
                Format::Delimited,
            ),
        ]
        .into_iter()
        .map(|(relative, format)| {
            let path = data.join(relative);
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{relative}: {e}"));
            // every real file is read as it is
            if let Err(e) = Recording::parse(&text, format, &path) {
                panic!("{e}");
            }
            Seed {
                path: PathBuf::from("data").join(relative),
                format,
                text,
            }
        })
        .collect()
    })
}

fn mapping_seed() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data/opensim-gait2354/gait10dof18musc/achilles_mapping.toml");
        std::fs::read_to_string(path).expect("mapping")
    })
}

// ---------------------------------------------------------------- the checks

/// Number of lines as the readers count them: pieces between `\n`, a final
/// line end not starting another line.
fn line_count(text: &str) -> usize {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let pieces = text.split('\n').count();
    if text.ends_with('\n') {
        pieces - 1
    } else {
        pieces
    }
}

/// Errors about a file as a whole, which have no line.
const WHOLE_FILE: [&str; 2] = ["file is empty", "missing [columns] table"];

fn check_error(e: &RecordingError, text: &str, path: &Path) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    let prefix = path.display().to_string();
    prop_assert!(
        shown.starts_with(&prefix),
        "does not name the file: {}",
        shown
    );
    prop_assert_eq!(&e.path, path);
    prop_assert!(!e.message.trim().is_empty(), "empty message: {}", shown);
    match e.line {
        Some(line) => {
            let lines = line_count(text).max(1);
            prop_assert!(
                shown.starts_with(&format!("{prefix}:{line}: ")),
                "no path:line: prefix: {}",
                shown
            );
            prop_assert!(
                (1..=lines).contains(&line),
                "line {} of a text of {} lines: {}",
                line,
                lines,
                shown
            );
        }
        None => {
            prop_assert!(
                WHOLE_FILE.contains(&e.message.as_str()),
                "an error without a line: {}",
                shown
            );
            prop_assert!(shown.starts_with(&format!("{prefix}: ")), "{}", shown);
        }
    }
    Ok(())
}

fn check_recording(r: &Recording) -> Result<(), TestCaseError> {
    prop_assert!(!r.time.is_empty(), "no samples");
    prop_assert!(r.time.iter().all(|t| t.is_finite()), "non-finite time");
    prop_assert!(
        r.time.windows(2).all(|w| w[0] < w[1]),
        "time not strictly increasing"
    );
    for c in &r.columns {
        prop_assert_eq!(c.values.len(), r.time.len(), "column {}", &c.name);
        prop_assert!(
            c.values.iter().all(|v| v.is_finite() || v.is_nan()),
            "column {} has an infinite value",
            &c.name
        );
    }
    Ok(())
}

/// Parses `text` as `format` and checks the outcome.
fn parse(text: &str, format: Format, path: &Path) -> Result<Option<Recording>, TestCaseError> {
    let outcome =
        catch_unwind(AssertUnwindSafe(|| Recording::parse(text, format, path))).map_err(|_| {
            TestCaseError::fail(format!("{format:?} reader panicked on {}", preview(text)))
        })?;
    match outcome {
        Ok(r) => {
            READ.set(READ.get() + 1);
            check_recording(&r)?;
            Ok(Some(r))
        }
        Err(e) => {
            REFUSED.set(REFUSED.get() + 1);
            check_error(&e, text, path)
                .map_err(|f| TestCaseError::fail(format!("{f} (text {})", preview(text))))?;
            Ok(None)
        }
    }
}

fn parse_mapping(text: &str, path: &Path) -> Result<Option<Mapping>, TestCaseError> {
    let outcome = catch_unwind(AssertUnwindSafe(|| Mapping::parse(text, path))).map_err(|_| {
        TestCaseError::fail(format!("mapping reader panicked on {}", preview(text)))
    })?;
    match outcome {
        Ok(m) => {
            READ.set(READ.get() + 1);
            let lines = line_count(text).max(1);
            for e in &m.entries {
                prop_assert!(e.scale.is_finite() && e.offset.is_finite(), "{:?}", e);
                prop_assert!(!e.column.is_empty(), "{:?}", e);
                prop_assert!((1..=lines).contains(&e.line), "{:?} of {} lines", e, lines);
            }
            prop_assert!(m.entries.windows(2).all(|w| w[0].line <= w[1].line));
            Ok(Some(m))
        }
        Err(e) => {
            REFUSED.set(REFUSED.get() + 1);
            check_error(&e, text, path)
                .map_err(|f| TestCaseError::fail(format!("{f} (text {})", preview(text))))?;
            Ok(None)
        }
    }
}

fn preview(text: &str) -> String {
    let mut end = text.len().min(400);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    if end == text.len() {
        format!("{text:?}")
    } else {
        format!("{:?}… ({} bytes)", &text[..end], text.len())
    }
}

// ---------------------------------------------------------------- mutations

#[derive(Debug, Clone)]
enum Mutation {
    /// An edit of bytes or lines (`test_support::fuzz::edits`).
    Edit(fuzz::Edit),
    /// Replaces cell `cell` of line `line` (cells split at tabs, commas or spaces).
    Cell(Index, Index, String),
    /// Replaces the value of a `key=value` or `key value` header line.
    Header(Index, String),
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("\t".to_string()),
        Just(",".to_string()),
        Just(" ".to_string()),
        Just("\n".to_string()),
        Just("\r".to_string()),
        Just("\r\n".to_string()),
        Just("\"".to_string()),
        Just("\u{feff}".to_string()),
        Just("%".to_string()),
        Just("#".to_string()),
        Just("=".to_string()),
        Just("endheader\n".to_string()),
        Just("\nendheader\n".to_string()),
        Just("[columns]\n".to_string()),
        Just("\u{0}".to_string()),
        Just("é".to_string()),
        "[ -~]{1,8}",
        "\\PC{1,4}",
    ]
}

fn cell_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("NaN".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("infinity".to_string()),
        Just("1e999".to_string()),
        Just("-1e308".to_string()),
        Just("1.7976931348623157e308".to_string()),
        Just("5e-324".to_string()),
        Just(String::new()),
        Just("-".to_string()),
        Just("0x10".to_string()),
        Just("1,5".to_string()),
        Just("\"7\"".to_string()),
        (1usize..400).prop_map(|n| "9".repeat(n)),
        (1usize..5000).prop_map(|n| format!("0.{}1", "0".repeat(n))),
        any::<f64>().prop_map(|x| x.to_string()),
        (-1e3..1e3f64).prop_map(|x| x.to_string()),
        "[a-zA-Z._]{1,12}",
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        13 => fuzz::edit(token()).prop_map(Mutation::Edit),
        5 => (any::<Index>(), any::<Index>(), cell_value()).prop_map(|(l, c, v)| Mutation::Cell(l, c, v)),
        2 => (any::<Index>(), prop_oneof![
            Just("0".to_string()), Just("-1".to_string()), Just("yes".to_string()), Just("maybe".to_string()),
            Just("99999999999999999999999".to_string()), Just("cm".to_string()), Just("in".to_string()),
            Just(String::new()), "[0-9]{1,4}",
        ]).prop_map(|(i, v)| Mutation::Header(i, v)),
    ]
}

/// Applies the mutations; byte-level ones may break UTF-8, repaired lossily
/// (the readers take text).
fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut text = text.to_string();
    for m in mutations {
        let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
        let n = lines.len();
        match m {
            Mutation::Edit(edit) => text = fuzz::apply(text, edit),
            Mutation::Cell(l, c, value) => {
                let line = &mut lines[l.index(n)];
                let separator = if line.contains('\t') {
                    '\t'
                } else if line.contains(',') {
                    ','
                } else {
                    ' '
                };
                let mut cells: Vec<String> = line.split(separator).map(str::to_string).collect();
                let k = c.index(cells.len());
                cells[k] = value.clone();
                *line = cells.join(&separator.to_string());
                text = lines.join("\n");
            }
            Mutation::Header(i, value) => {
                let headers: Vec<usize> = (0..n.min(12))
                    .filter(|&k| lines[k].contains('=') || lines[k].starts_with("datarows"))
                    .collect();
                if !headers.is_empty() {
                    let k = headers[i.index(headers.len())];
                    let key = lines[k]
                        .split(['=', ' '])
                        .next()
                        .unwrap_or_default()
                        .to_string();
                    lines[k] = format!("{key}={value}");
                    text = lines.join("\n");
                }
            }
        }
    }
    text
}

/// The first `keep` lines of `text` (at least 1), with their line ends.
fn first_lines(text: &str, keep: usize) -> &str {
    match text.match_indices('\n').nth(keep.max(1) - 1) {
        Some((at, _)) => &text[..at + 1],
        None => text,
    }
}

// ---------------------------------------------------------------- properties

#[test]
fn truncated_real_files_never_panic() {
    run(
        1,
        "truncated",
        (any::<Index>(), any::<Index>(), any::<bool>()),
        |(which, cut, lines)| {
            let seed = &seeds()[which.index(seeds().len())];
            let text = if lines {
                first_lines(&seed.text, cut.index(200) + 1)
            } else {
                let mut at = cut.index(seed.text.len() + 1);
                while !seed.text.is_char_boundary(at) {
                    at -= 1;
                }
                &seed.text[..at]
            };
            parse(text, seed.format, &seed.path).map(|_| ())
        },
    );
}

#[test]
fn mutated_real_files_never_panic() {
    run(
        2,
        "mutated",
        (
            any::<Index>(),
            1usize..160,
            prop::collection::vec(mutation(), 1..6),
        ),
        |(which, keep, mutations)| {
            let seed = &seeds()[which.index(seeds().len())];
            // a short cut most of the time keeps the cases fast; 160 lines include all of the header
            let text = mutate(first_lines(&seed.text, keep), &mutations);
            parse(&text, seed.format, &seed.path).map(|_| ())
        },
    );
}

#[test]
fn mutated_whole_files_never_panic() {
    // the whole files are up to 220 kB: at most 48 cases
    let mut runner = runner_with(3, 48);
    let cases = runner.config().cases;
    let strategy = (any::<Index>(), prop::collection::vec(mutation(), 1..4));
    let result = runner.run(&strategy, |(which, mutations)| {
        let seed = &seeds()[which.index(seeds().len())];
        let text = mutate(&seed.text, &mutations);
        parse(&text, seed.format, &seed.path).map(|_| ())
    });
    println!("whole files: {cases} cases");
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn the_wrong_reader_and_random_text_never_panic() {
    let formats = [Format::OpenSim, Format::Trc, Format::Delimited];
    let text = prop_oneof![
        (any::<Index>(), 1usize..40).prop_map(|(i, keep)| {
            let seed = &seeds()[i.index(seeds().len())];
            first_lines(&seed.text, keep).to_string()
        }),
        prop::collection::vec(any::<u8>(), 0..600)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        "(time|endheader|PathFileType|Frame#|Time|%|#|[0-9.eE+-]{1,6}|nan|[\t ,\r\n]){0,200}",
    ];
    run(
        4,
        "wrong reader / random",
        (text, any::<Index>()),
        |(text, format)| {
            let format = formats[format.index(formats.len())];
            parse(&text, format, Path::new("recordings/odd.file")).map(|_| ())
        },
    );
}

#[test]
fn mutated_mappings_never_panic() {
    let text = prop_oneof![
        3 => prop::collection::vec(mutation(), 1..6).prop_map(|m| mutate(mapping_seed(), &m)),
        1 => "(\\[columns\\]|\\[other\\]|\"[a-z.]{1,8}\"|[a-z.]{1,8}| = |\\{|\\}|column|scale|offset|=|,|[0-9.e+-]{1,8}|nan|inf|true|\\[|\\]|\n|#){0,60}",
        1 => prop::collection::vec(any::<u8>(), 0..300).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ];
    run(5, "mappings", text, |text| {
        parse_mapping(&text, Path::new("maps/achilles_mapping.toml")).map(|_| ())
    });
}

#[test]
fn read_recordings_resample_and_map_without_panic() {
    let times = prop::collection::vec(
        prop_oneof![
            4 => 0.0..1.0f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(-1e300),
            1 => -5.0..10.0f64,
        ],
        0..20,
    );
    let mapping = prop::collection::vec(
        (
            "[a-z.]{1,10}",
            any::<Index>(),
            prop_oneof![Just(1.0), Just(-0.001), Just(1e300), Just(0.0)],
        ),
        0..4,
    );
    run(
        6,
        "resample and map",
        (
            any::<Index>(),
            2usize..120,
            prop::collection::vec(mutation(), 0..3),
            times,
            mapping,
        ),
        |(which, keep, mutations, times, mapping)| {
            let seed = &seeds()[which.index(seeds().len())];
            let text = mutate(first_lines(&seed.text, keep), &mutations);
            let Some(mut recording) = parse(&text, seed.format, &seed.path)? else {
                return Ok(());
            };
            let _ = recording.sample_rate();
            let _ = recording.time_resolution();
            let resampled = catch_unwind(AssertUnwindSafe(|| recording.resample(&times)))
                .map_err(|_| TestCaseError::fail("resample panicked"))?;
            match resampled {
                Ok(r) => prop_assert_eq!(r.time.len(), times.len()),
                Err(e) => prop_assert!(
                    e.to_string().starts_with(&seed.path.display().to_string()),
                    "{}",
                    e
                ),
            }
            // a mapping onto existing (or missing) columns
            let names: Vec<String> = recording.names().map(str::to_string).collect();
            let mut toml = String::from("[columns]\n");
            for (variable, column, scale) in &mapping {
                let column = if names.is_empty() {
                    "missing".to_string()
                } else {
                    names[column.index(names.len())].replace('"', "")
                };
                toml.push_str(&format!(
                    "\"{variable}\" = {{ column = \"{column}\", scale = {scale:e} }}\n"
                ));
            }
            let path = Path::new("maps/generated.toml");
            if let Some(mapping) = parse_mapping(&toml, path)? {
                let before = recording.clone();
                let applied = catch_unwind(AssertUnwindSafe(|| recording.apply_mapping(&mapping)))
                    .map_err(|_| TestCaseError::fail("apply_mapping panicked"))?;
                if let Err(e) = applied {
                    check_error(&e, &toml, path)?;
                    prop_assert_eq!(recording, before, "changed on error");
                }
            }
            Ok(())
        },
    );
}
