//! Property-based fuzzing of the C3D reader: whatever the bytes, `C3d::parse` never panics,
//! and every error names the file first (`path: `), with a byte offset inside the file when
//! it gives one.
//!
//! Inputs: the real files (c3d.org's Eb015pi/vr/sr and TYPE-2/3/4 samples, walk.c3d) and
//! the hostile files of issue 21 built from them (`test_support::hostile_c3d`: NaN GEN_SCALE,
//! misshapen or NaN CAL_MATRIX, NaN CORNERS/ORIGIN, a duplicated label, NaN plate samples,
//! a marker 2·10¹¹ mm away, a zero ANALOG:SCALE on a plate's Fz and on an EMG channel), cut at any length, with bits flipped and bytes replaced anywhere (weighted towards the
//! header and the parameter section, where a flip changes counts, offsets, types and
//! dimensions), plus random bytes behind a valid header key.
//!
//! Reproducible: ChaCha with a fixed seed (`FUZZ_SEED=<u64>` to vary), `PROPTEST_CASES`
//! cases (default 256) per property, no failure persistence.

use gait_data::c3d::{C3d, ReadOptions};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::OnceLock;

const NAMES: [&str; 7] = [
    "Eb015pi.c3d",
    "Eb015vr.c3d",
    "Eb015sr.c3d",
    "TYPE-2.C3D",
    "TYPE-3.c3d",
    "TYPE-4.C3D",
    "walk.c3d",
];

fn seeds() -> &'static [(String, Vec<u8>)] {
    static FILES: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    FILES.get_or_init(|| {
        let mut out = hostile_c3d::real_files();
        for (name, bytes) in &out {
            // every real file is read as it is
            if let Err(e) = C3d::parse(bytes, Path::new(name), ReadOptions::default()) {
                panic!("{e}");
            }
        }
        assert_eq!(out.len(), NAMES.len());
        out.extend(hostile_c3d::all());
        out
    })
}

use test_support::hostile_c3d;

fn runner(salt: u8) -> TestRunner {
    test_support::fuzz::runner(salt, 0x6333_645f_6675_7a7a, u32::MAX)
}

/// Parses `bytes` as `name`: no panic; an error starts with the name and any offset lies in
/// the file.
fn check(name: &str, bytes: &[u8]) -> Result<(), TestCaseError> {
    let path = Path::new(name);
    let result = catch_unwind(AssertUnwindSafe(|| {
        C3d::parse(bytes, path, ReadOptions::default())
    }));
    let Ok(result) = result else {
        return Err(TestCaseError::fail(format!(
            "{name}: panicked on {} bytes",
            bytes.len()
        )));
    };
    match result {
        Ok(c3d) => {
            let n = c3d.points.labels.len();
            prop_assert_eq!(c3d.points.xyz.len(), n * c3d.points.frames);
            prop_assert_eq!(c3d.points.residual.len(), c3d.points.xyz.len());
            for plate in &c3d.plates {
                prop_assert_eq!(plate.force.len(), c3d.analogs.samples());
            }
        }
        Err(e) => {
            let text = e.to_string();
            prop_assert!(text.starts_with(&format!("{name}: ")), "{}", text);
            if let Some(offset) = e.offset {
                prop_assert!(offset <= bytes.len() as u64, "{}", text);
            }
        }
    }
    Ok(())
}

/// A file's bytes, cut and mutated.
#[derive(Debug, Clone)]
struct Mutation {
    file: usize,
    cut: Option<f64>,
    flips: Vec<(f64, u8, bool)>,
}

fn apply(m: &Mutation) -> (String, Vec<u8>) {
    let (name, seed) = &seeds()[m.file % seeds().len()];
    let mut bytes = seed.clone();
    for &(position, value, flip) in &m.flips {
        // two thirds of the changes in the first 8 KB (header and parameters)
        let span = if value % 3 == 0 {
            bytes.len()
        } else {
            bytes.len().min(8192)
        };
        let at = ((position * span as f64) as usize).min(bytes.len() - 1);
        if flip {
            bytes[at] ^= 1 << (value % 8);
        } else {
            bytes[at] = value;
        }
    }
    if let Some(cut) = m.cut {
        bytes.truncate((cut * bytes.len() as f64) as usize);
    }
    (name.clone(), bytes)
}

#[test]
fn mutated_c3d_files_never_panic() {
    let strategy = (
        0..seeds().len(),
        proptest::option::of(0.0f64..1.0),
        proptest::collection::vec((0.0f64..1.0, any::<u8>(), any::<bool>()), 0..12),
    )
        .prop_map(|(file, cut, flips)| Mutation { file, cut, flips });
    let mut runner = runner(1);
    let result = runner.run(&strategy, |m| {
        let (name, bytes) = apply(&m);
        check(&name, &bytes)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// The hostile seeds as they are: each read or refused naming the file, never a panic;
/// those whose garbage the reader can see (issue 21) are refused. A zero ANALOG:SCALE is
/// refused on a plate's channel (Fz1); on an EMG channel it is refused when that channel is
/// read ([`C3d::analog_channel`]), so the file reads.
#[test]
fn hostile_seeds_are_refused_by_name_or_read() {
    for (name, bytes) in &seeds()[NAMES.len()..] {
        check(name, bytes).unwrap();
        let read = C3d::parse(bytes, Path::new(name), ReadOptions::default()).is_ok();
        let refused = name.starts_with("gen_scale")
            || name.starts_with("cal_matrix")
            || name.ends_with("_nan.c3d") && !name.starts_with("plate4")
            || name == "scale_zero_fz1.c3d";
        assert_eq!(read, !refused, "{name}");
    }
}

#[test]
fn truncations_at_every_kilobyte_of_the_parameter_section_never_panic() {
    for (name, bytes) in seeds() {
        for cut in (0..bytes.len().min(16 * 1024)).step_by(97) {
            check(name, &bytes[..cut]).unwrap();
        }
    }
}

#[test]
fn random_bytes_behind_a_header_key_never_panic() {
    let strategy = proptest::collection::vec(any::<u8>(), 0..4096).prop_map(|mut bytes| {
        if bytes.len() > 2 {
            bytes[0] = 2;
            bytes[1] = 0x50;
        }
        if bytes.len() > 516 {
            bytes[515] = 84 + bytes[515] % 3;
        }
        bytes
    });
    let mut runner = runner(2);
    let result = runner.run(&strategy, |bytes| check("random.c3d", &bytes));
    if let Err(e) = result {
        panic!("{e}");
    }
}
