//! The harness's flags in the refusals of the libraries below it, which word their limits
//! without flags (the importer knows no command line).

/// `excess`, what a run would hold beyond `limit_bytes` (the importer's `Memory::excess`),
/// with the flags that move it: `--max-memory`, `--step`, `--stop-time`.
pub fn over_max_memory(excess: &str, limit_bytes: u64) -> String {
    format!(
        "{excess} (--max-memory {} MB): use a larger --step or a shorter --stop-time, or raise \
         --max-memory",
        limit_bytes >> 20
    )
}
