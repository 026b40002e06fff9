//! Property-based fuzzing of the reader: `ModelDescription::from_xml` (and
//! `from_path`, which also decodes the bytes) never panics, whatever it is
//! given, and says why it refuses.
//!
//! Inputs: the fixtures (BouncingBall.xml, Feedthrough-latin1.xml) and the
//! XML written from the round-trip example, truncated at any point and
//! mutated (bytes deleted, inserted, replaced; spans duplicated or moved;
//! attribute values replaced with huge, numeric-overflow or odd ones);
//! random bytes; elements nested tens of thousands deep in several places;
//! megabyte attribute values. Checked:
//! - no panic (`catch_unwind`), and no stack overflow (which would abort);
//! - an `Err` is of kind `Parse` (or `Io` for `from_path`) with a message;
//! - what is read can be written and read back to an equal value (when it can
//!   be written at all: non-finite floats are refused by the writer).
//!
//! Reproducible: ChaCha with a fixed seed (`FUZZ_SEED=<u64>` to vary),
//! `PROPTEST_CASES` cases (default 256) per property, no failure persistence.

mod common;

use model_description::{ErrorKind, ModelDescription};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{TestCaseError, TestRunner};
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use test_support::hang;

fn runner_with(salt: u8, limit: u32) -> TestRunner {
    test_support::fuzz::runner(salt, 0x6d6f_6465_6c44_6573, limit)
}

fn runner(salt: u8) -> TestRunner {
    runner_with(salt, u32::MAX)
}

thread_local! {
    /// Documents read (Ok) and refused (Err) by `check` on this test's thread.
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
        "{name}: {} cases; {} documents read, {} refused (shrinking included); {:.2} s",
        runner.config().cases,
        READ.get(),
        REFUSED.get(),
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// ISO-8859-1 bytes as text (each byte is the code point).
fn latin1(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| char::from(b)).collect()
}

/// The documents the mutations start from.
fn seeds() -> &'static [String] {
    static SEEDS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    SEEDS.get_or_init(|| {
        let read = |name: &str| std::fs::read(common::fixture(name)).expect(name);
        vec![
            String::from_utf8(read("BouncingBall.xml")).expect("UTF-8"),
            latin1(&read("Feedthrough-latin1.xml")),
            common::example().to_xml().expect("the example writes"),
        ]
    })
}

/// `from_xml` on `text`: no panic, a Parse error with a message, or a value
/// that survives writing and reading back.
fn check(text: &str) -> Result<(), TestCaseError> {
    let parsed = catch_unwind(AssertUnwindSafe(|| ModelDescription::from_xml(text)))
        .map_err(|_| TestCaseError::fail(format!("from_xml panicked on {}", preview(text))))?;
    match parsed {
        Err(e) => {
            REFUSED.set(REFUSED.get() + 1);
            prop_assert_eq!(e.kind(), ErrorKind::Parse, "{}", e);
            prop_assert!(!e.to_string().trim().is_empty(), "empty message");
        }
        Ok(md) => {
            READ.set(READ.get() + 1);
            let written = catch_unwind(AssertUnwindSafe(|| md.to_xml()))
                .map_err(|_| TestCaseError::fail(format!("to_xml panicked on {md:?}")))?;
            if let Ok(xml) = written {
                let back = ModelDescription::from_xml(&xml);
                prop_assert!(
                    back.as_ref() == Ok(&md),
                    "read {} then wrote {} which reads back as {:?}",
                    preview(text),
                    preview(&xml),
                    back.map(|_| "a different value")
                );
            }
        }
    }
    Ok(())
}

/// The start of a long text, for messages.
fn preview(text: &str) -> String {
    if text.len() <= 300 {
        format!("{text:?}")
    } else {
        let mut end = 300;
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        format!("{:?}… ({} bytes)", &text[..end], text.len())
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(Index, u8),
    Insert(Index, Vec<u8>),
    Replace(Index, u8),
    /// Copies a span elsewhere (duplicated elements, attributes).
    Duplicate(Index, u16, Index),
    /// Replaces the value of the attribute after the i-th `="`.
    Attribute(Index, String),
    Truncate(Index),
}

/// Tokens that make mutations land on XML structure.
fn xml_bytes() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 1..8),
        prop_oneof![
            Just("<"),
            Just(">"),
            Just("/>"),
            Just("</"),
            Just("\""),
            Just("="),
            Just("&"),
            Just("&amp;"),
            Just("&#0;"),
            Just("&#x1F;"),
            Just("&#xD800;"),
            Just("&bogus;"),
            Just("<![CDATA["),
            Just("]]>"),
            Just("<!--"),
            Just("-->"),
            Just("<?"),
            Just("?>"),
            Just("<ScalarVariable>"),
            Just("</ScalarVariable>"),
            Just("<Real/>"),
            Just("<Unknown index=\"1\"/>"),
            Just("<fmiModelDescription fmiVersion=\"2.0\">"),
            Just("\u{feff}"),
            Just("\r"),
            Just("\u{0}"),
            Just("é"),
            Just("\u{10FFFF}"),
        ]
        .prop_map(|s| s.as_bytes().to_vec()),
    ]
}

fn attribute_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("-1".to_string()),
        Just("4294967296".to_string()),
        Just("99999999999999999999999999".to_string()),
        Just("1e999".to_string()),
        Just("-1e999".to_string()),
        Just("NaN".to_string()),
        Just("INF".to_string()),
        Just("0x10".to_string()),
        Just("true".to_string()),
        Just("2".to_string()),
        Just(" 2.0 ".to_string()),
        Just("&lt;&gt;&amp;&quot;".to_string()),
        (1usize..200_000).prop_map(|n| "9".repeat(n)),
        (1usize..200_000).prop_map(|n| "x".repeat(n)),
        (1usize..5_000).prop_map(|n| format!("1{}", "0".repeat(n))),
        (1usize..5_000).prop_map(|n| format!("0.{}1", "0".repeat(n))),
        "[ -~]{0,40}",
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), 1u8..16).prop_map(|(i, n)| Mutation::Delete(i, n)),
        3 => (any::<Index>(), xml_bytes()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        2 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Replace(i, b)),
        2 => (any::<Index>(), 1u16..400, any::<Index>()).prop_map(|(i, n, j)| Mutation::Duplicate(i, n, j)),
        4 => (any::<Index>(), attribute_value()).prop_map(|(i, v)| Mutation::Attribute(i, v)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
    ]
}

/// Applies byte-level mutations; the result is made text again lossily (the
/// reader takes `&str`; `from_path` gets the raw bytes).
fn mutate(bytes: &[u8], mutations: &[Mutation]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for m in mutations {
        let n = b.len();
        match m {
            Mutation::Delete(i, k) if n > 0 => {
                let at = i.index(n);
                b.drain(at..(at + *k as usize).min(n));
            }
            Mutation::Insert(i, bytes) => {
                let at = i.index(n + 1);
                b.splice(at..at, bytes.iter().copied());
            }
            Mutation::Replace(i, x) if n > 0 => b[i.index(n)] = *x,
            Mutation::Duplicate(i, k, j) if n > 0 => {
                let from = i.index(n);
                let span = b[from..(from + *k as usize).min(n)].to_vec();
                let to = j.index(n + 1);
                b.splice(to..to, span);
            }
            Mutation::Attribute(i, value) => {
                let starts: Vec<usize> = b
                    .windows(2)
                    .enumerate()
                    .filter(|(_, w)| w == b"=\"")
                    .map(|(k, _)| k + 2)
                    .collect();
                if !starts.is_empty() {
                    let start = starts[i.index(starts.len())];
                    if let Some(len) = b[start..].iter().position(|&c| c == b'"') {
                        b.splice(start..start + len, value.bytes());
                    }
                }
            }
            Mutation::Truncate(i) => b.truncate(i.index(n + 1)),
            _ => {}
        }
    }
    b
}

#[test]
fn truncated_documents_are_refused_without_panic() {
    run(
        1,
        "truncated",
        (any::<Index>(), any::<Index>()),
        |(which, cut)| {
            let text = &seeds()[which.index(seeds().len())];
            let mut at = cut.index(text.len() + 1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            check(&text[..at])
        },
    );
}

#[test]
fn mutated_documents_never_panic() {
    run(
        2,
        "mutated",
        (any::<Index>(), prop::collection::vec(mutation(), 1..6)),
        |(which, mutations)| {
            let text = &seeds()[which.index(seeds().len())];
            let bytes = mutate(text.as_bytes(), &mutations);
            check(&String::from_utf8_lossy(&bytes))
        },
    );
}

#[test]
fn documents_with_odd_attribute_values_read_back_equal() {
    // only attribute values change, so that many documents stay readable and
    // the write-and-read-back check gets exercised
    let value = prop_oneof![
        2 => attribute_value(),
        1 => "[ -~]{0,20}",
        1 => any::<f64>().prop_map(|x| x.to_string()),
        1 => any::<i64>().prop_map(|x| x.to_string()),
        1 => "\\PC{0,12}",
    ];
    run(
        4,
        "attributes",
        (
            any::<Index>(),
            prop::collection::vec((any::<Index>(), value), 1..4),
        ),
        |(which, edits)| {
            let text = &seeds()[which.index(seeds().len())];
            let mutations: Vec<Mutation> = edits
                .into_iter()
                .map(|(i, v)| Mutation::Attribute(i, v))
                .collect();
            let bytes = mutate(text.as_bytes(), &mutations);
            check(&String::from_utf8_lossy(&bytes))
        },
    );
}

#[test]
fn random_bytes_never_panic() {
    let noise = prop_oneof![
        prop::collection::vec(any::<u8>(), 0..2000),
        prop::collection::vec(
            prop_oneof![
                Just(b'<'),
                Just(b'>'),
                Just(b'/'),
                Just(b'"'),
                Just(b'='),
                Just(b' '),
                Just(b'a'),
                Just(b'&'),
                Just(b';'),
                Just(b'?'),
                Just(b'!')
            ],
            0..2000
        ),
    ];
    run(3, "random bytes", noise, |bytes| {
        check(&String::from_utf8_lossy(&bytes))?;
        // the same bytes behind a valid root
        let wrapped = format!(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">{}</fmiModelDescription>",
            String::from_utf8_lossy(&bytes)
        );
        check(&wrapped)
    });
}

/// Elements nested `depth` deep at one of several places of a valid document.
fn nested(place: usize, depth: usize, name: &str) -> String {
    let base = &seeds()[2];
    let anchors = [
        "<ModelVariables>",
        "<ScalarVariable name=\"time\" valueReference=\"0\" causality=\"independent\" variability=\"continuous\">",
        "<ModelStructure>",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<fmiModelDescription ",
    ];
    let anchor = anchors[place % anchors.len()];
    let at = base.find(anchor).expect("anchor") + anchor.len();
    // for the root the insertion goes after its start tag
    let at = if anchor.ends_with(' ') {
        at + base[at..].find('>').expect("root end") + 1
    } else {
        at
    };
    let open = format!("<{name}>");
    let close = format!("</{name}>");
    let mut text = String::with_capacity(base.len() + depth * (open.len() + close.len()));
    text.push_str(&base[..at]);
    for _ in 0..depth {
        text.push_str(&open);
    }
    for _ in 0..depth {
        text.push_str(&close);
    }
    text.push_str(&base[at..]);
    text
}

#[test]
fn deeply_nested_elements_neither_panic_nor_overflow_the_stack() {
    // deterministic depths first, on a thread with the default 2 MiB stack of
    // test threads (a stack overflow aborts the whole test binary)
    for place in 0..6 {
        for depth in [1_000, 50_000] {
            for name in ["x", "ScalarVariable", "Real", "Unit"] {
                check(&nested(place, depth, name))
                    .unwrap_or_else(|e| panic!("place {place}, depth {depth}, <{name}>: {e}"));
            }
        }
    }
    // and unbalanced: opened and never closed
    let open = "<a>".repeat(200_000);
    check(&format!("<fmiModelDescription fmiVersion=\"2.0\">{open}")).unwrap();
}

#[test]
fn huge_attribute_values_never_panic() {
    let strategy = (
        any::<Index>(),
        any::<Index>(),
        prop_oneof![
            (100_000usize..2_000_000).prop_map(|n| "A".repeat(n)),
            (10_000usize..400_000).prop_map(|n| "9".repeat(n)),
            (1_000usize..100_000).prop_map(|n| format!("-0.{}", "0".repeat(n))),
            (1_000usize..100_000).prop_map(|n| "&amp;".repeat(n)),
        ],
    );
    // megabytes per case: at most 32 cases
    let mut runner = runner_with(5, 32);
    let result = runner.run(&strategy, |(which, attribute, value)| {
        let text = &seeds()[which.index(seeds().len())];
        let bytes = mutate(text.as_bytes(), &[Mutation::Attribute(attribute, value)]);
        check(&String::from_utf8_lossy(&bytes))
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn entity_declarations_are_not_expanded() {
    // a billion-laughs document: refused or read, quickly and without memory blow-up
    let mut doctype = String::from("<!DOCTYPE fmiModelDescription [<!ENTITY a0 \"lol\">");
    for i in 1..10 {
        let prev = format!("&a{};", i - 1).repeat(10);
        doctype.push_str(&format!("<!ENTITY a{i} \"{prev}\">"));
    }
    doctype.push(']');
    doctype.push('>');
    let text = format!(
        "<?xml version=\"1.0\"?>{doctype}<fmiModelDescription fmiVersion=\"2.0\" modelName=\"&a9;\" guid=\"g\"/>"
    );
    // a hang guard (the time is printed, not asserted) around what must not expand
    let read = hang::guarded("the billion laughs", move || {
        check(&text).map_err(|e| e.to_string())?;
        Ok::<_, String>(
            ModelDescription::from_xml(&text)
                .ok()
                .map(|md| md.model_name),
        )
    });
    // 10⁹ "lol"s expanded would be 3 GB: a name read is at most the document's
    if let Some(name) = read.unwrap() {
        assert!(name.len() < 1000, "{} bytes", name.len());
    }
}

#[test]
fn mutated_files_never_panic_from_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let latin1 = std::fs::read(common::fixture("Feedthrough-latin1.xml")).expect("fixture");
    let path = dir.path().join("modelDescription.xml");
    run(
        6,
        "from_path",
        (prop::collection::vec(mutation(), 0..6), any::<bool>()),
        |(mutations, from_latin1)| {
            // the raw bytes: invalid UTF-8, a latin1 declaration or not
            let bytes = if from_latin1 {
                mutate(&latin1, &mutations)
            } else {
                mutate(seeds()[0].as_bytes(), &mutations)
            };
            std::fs::write(&path, &bytes).expect("write");
            let parsed = catch_unwind(|| ModelDescription::from_path(&path))
                .map_err(|_| TestCaseError::fail("from_path panicked"))?;
            if parsed.is_ok() {
                READ.set(READ.get() + 1);
            }
            if let Err(e) = parsed {
                REFUSED.set(REFUSED.get() + 1);
                prop_assert!(
                    matches!(e.kind(), ErrorKind::Parse | ErrorKind::Io),
                    "{}",
                    e
                );
                prop_assert!(
                    e.to_string().contains(&path.display().to_string()),
                    "the message does not name the file: {}",
                    e
                );
            }
            Ok(())
        },
    );
}
