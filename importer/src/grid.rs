//! What stepping any FMU on fmpy's grid needs before it starts: the communication points
//! ([`fmpy_grid`]) and the memory a run of them would hold ([`Memory`], refused above a
//! limit, [`MAX_MEMORY_BYTES`] unless told otherwise), allocated without aborting
//! ([`try_vec`]).

use crate::{Fmu, SetupError};

/// The most memory a run may hold unless told otherwise (`--max-memory`): 2 GiB for
/// the time base, the inputs (with their slopes), the outputs and the resampled
/// recordings (`harness run`'s estimate).
pub const MAX_MEMORY_BYTES: u64 = 2 << 30;

/// Python's `math.isclose(a, b)` with its defaults (relative 1e-9, no absolute
/// tolerance), which fmpy's stepping loop uses.
pub fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The FMU can take communication steps of different sizes: its Co-Simulation says so,
/// or it has none (a Model Exchange-only FMU is integrated by the master, which takes
/// any step; fmpy's Model Exchange loop ends at the stop time too).
pub fn variable_steps(fmu: &Fmu) -> bool {
    match &fmu.description().co_simulation {
        Some(cs) => cs.can_handle_variable_communication_step_size == Some(true),
        None => true,
    }
}

/// An upper bound on the points of [`fmpy_grid`], for the memory check (as f64: a
/// tiny step must not overflow).
pub fn grid_points(start: f64, stop: f64, step: f64) -> f64 {
    ((stop - start) / step).floor().max(0.0) + 2.0
}

/// fmpy's communication points (`simulate_fmu`, Co-Simulation): `t_k = start + k·step`
/// (a product, so no rounding accumulates) while `t_k` is short of `stop`; a `t_k`
/// within `math.isclose` of `stop` is the last point. When `stop` is not on the grid,
/// the last step is shortened to end at `stop` if the FMU can handle a variable step
/// (`canHandleVariableCommunicationStepSize`), else the run ends at the last `t_k`
/// before `stop`. `points` (from [`grid_points`]) is reserved up front.
pub fn fmpy_grid(
    start: f64,
    stop: f64,
    step: f64,
    variable: bool,
    points: f64,
) -> Result<Vec<f64>, SetupError> {
    let mut time = try_vec(points as usize)?;
    time.push(start);
    let mut k = 0u64;
    while let Some(&t) = time.last() {
        if t > stop || isclose(t, stop) {
            break;
        }
        let regular = start + (k + 1) as f64 * step;
        let next = if regular > stop && !isclose(regular, stop) {
            if !variable {
                break;
            }
            stop
        } else {
            regular
        };
        if next <= t {
            return Err(SetupError::Config(format!(
                "--step {step} s is too small to advance from t = {t} s in double precision"
            )));
        }
        time.push(next);
        k += 1;
    }
    if time.len() < 2 {
        return Err(SetupError::Config(format!(
            "--step {step} s is longer than the run ({start} s to {stop} s) and the FMU \
             cannot shorten its last step (canHandleVariableCommunicationStepSize is not \
             true)"
        )));
    }
    Ok(time)
}

/// An empty Vec with room for `n`, or an error instead of an abort.
pub fn try_vec<T>(n: usize) -> Result<Vec<T>, SetupError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|e| {
        SetupError::Config(format!(
            "cannot allocate room for {n} values ({e}): use a larger --step or a shorter \
             --stop-time"
        ))
    })?;
    Ok(v)
}

/// The memory a run needs: `harness run`'s estimate (its `memory_needed`), or
/// [`Memory::new`] for another kind of run, e.g. `harness cosim`.
#[derive(Debug, Clone, PartialEq)]
pub struct Memory {
    /// Communication points.
    pub points: f64,
    /// What is held per point, for the message: "time, 2 input(s) …".
    pub held: String,
    /// Bytes in all.
    pub bytes: f64,
}

impl Memory {
    /// `points` communication points of `per_point` values of 8 bytes; `held` says what
    /// they are.
    pub fn new(points: f64, per_point: usize, held: String) -> Memory {
        Memory {
            points,
            held,
            bytes: points * per_point as f64 * 8.0,
        }
    }

    /// `None` within `limit` bytes, else what is over it: "the run would hold 2.3 MiB for
    /// 10000 communication points (time, …, 8 bytes each), more than the limit of 2.0 MiB",
    /// for a program to add how its user moves the limit (the harness: `--max-memory`).
    pub fn excess(&self, limit: u64) -> Option<String> {
        (self.bytes > limit as f64).then(|| {
            format!(
                "the run would hold {} for {:.0} communication points ({}, 8 bytes each), more \
                 than the limit of {}",
                bytes_text(self.bytes),
                self.points,
                self.held,
                bytes_text(limit as f64),
            )
        })
    }

    /// An error naming the figures and the limit when more than `limit` bytes; what sets
    /// the limit is the caller's to say ([`Memory::excess`]).
    pub fn check(&self, limit: u64) -> Result<(), SetupError> {
        match self.excess(limit) {
            None => Ok(()),
            Some(excess) => Err(SetupError::Config(format!(
                "{excess}: fewer communication points (a larger step, a shorter run) or a \
                 higher limit"
            ))),
        }
    }
}

/// `bytes` in GiB from 1 GiB up, else in MiB, one decimal.
fn bytes_text(bytes: f64) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    if bytes >= GIB {
        format!("{:.1} GiB", bytes / GIB)
    } else {
        format!("{:.1} MiB", bytes / MIB)
    }
}
