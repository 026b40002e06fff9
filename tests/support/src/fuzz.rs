//! The property-based fuzzers' runner: reproducible (ChaCha seeded from `FUZZ_SEED`, or
//! each fuzzer's own default, and a salt per property), `PROPTEST_CASES` cases (default
//! 256), no failure persistence (a failure prints its input; nothing is written).
//!
//! [`edits`]: the edits of a text that know nothing of its format.

pub mod edits;

use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// `PROPTEST_CASES` (default 256), at most `limit`.
pub fn cases(limit: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256u32)
        .min(limit)
}

/// A runner of `config` (its cases and shrinking; no failure persistence, ChaCha) seeded
/// from `FUZZ_SEED` (or `default_seed`) and `salt`.
pub fn seeded(config: Config, salt: u8, default_seed: u64) -> TestRunner {
    let config = Config {
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..config
    };
    let seed: u64 = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_seed);
    let mut bytes = [salt; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

/// A runner of [`cases`]`(limit)` cases, seeded as [`seeded`] says.
pub fn runner(salt: u8, default_seed: u64, limit: u32) -> TestRunner {
    let config = Config {
        cases: cases(limit),
        ..Config::default()
    };
    seeded(config, salt, default_seed)
}
