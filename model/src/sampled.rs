//! A run of the [`Stepper`] through the sample times of a table of inputs:
//! the inputs ramped linearly from each sample to the next
//! ([`Ramp::between`]), as the harness feeds the FMU
//! (fmi2SetRealInputDerivatives) and the FMU's do_step then steps them. The
//! fits call it, so that what they simulate is what the FMU computes.

use crate::ramp::Ramp;
use crate::stepper::{StepError, Stepper, StepperInputs};

/// One interval of the run: from sample `k` to sample `k + 1`, `h` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub k: usize,
    pub h: f64,
}

impl Interval {
    /// The sampled signal `values` over this interval: the line from its
    /// value at sample `k` to that at `k + 1`.
    pub fn ramp(&self, values: &[f64]) -> Ramp {
        Ramp::between(values[self.k], values[self.k + 1], self.h)
    }
}

/// A step that failed: the interval's start time and length, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleError {
    /// The time of the interval's first sample, s.
    pub time: f64,
    pub h: f64,
    pub error: StepError,
}

/// Steps `stepper` from the first sample of `time` to the last. `inputs`
/// gives each interval's inputs (usually [`Interval::ramp`] of each signal);
/// `sample` sees the stepper at sample 0 (with no interval) and after each
/// step at sample k + 1 (with the interval that ended there).
pub fn run(
    stepper: &mut Stepper,
    time: &[f64],
    mut inputs: impl FnMut(Interval) -> StepperInputs,
    mut sample: impl FnMut(&Stepper, usize, Option<Interval>),
) -> Result<(), SampleError> {
    if time.is_empty() {
        return Ok(());
    }
    sample(stepper, 0, None);
    for k in 0..time.len() - 1 {
        let interval = Interval {
            k,
            h: time[k + 1] - time[k],
        };
        stepper
            .step(&inputs(interval), interval.h)
            .map_err(|error| SampleError {
                time: time[k],
                h: interval.h,
                error,
            })?;
        sample(stepper, k + 1, Some(interval));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stepper::tests::UNIT;
    use crate::stepper::Drive;

    /// F_AT = c·t sampled at uneven times and ramped between them is the
    /// ramp itself: b·x2' + k2·x2 = c·t, x2(0) = 0, gives
    /// x2 = c/k2·(t − (1 − e^(−λt))/λ), λ = k2/b, at every sample.
    #[test]
    fn a_sampled_ramp_is_stepped_exactly_and_seen_at_every_sample() {
        let c = 2000.0;
        let time = [0.0, 0.01, 0.025, 0.1, 0.3];
        let force: Vec<f64> = time.iter().map(|t| c * t).collect();
        let mut stepper = Stepper::new(UNIT, Drive::Force);
        let mut seen = Vec::new();
        let inputs = |i: Interval| StepperInputs {
            tendon_force: i.ramp(&force),
            ..StepperInputs::default()
        };
        run(&mut stepper, &time, inputs, |s, k, i| {
            seen.push((k, i.map(|i| i.k), s.x2))
        })
        .expect("run");
        let lambda = UNIT.muscle.k2 / UNIT.muscle.b;
        for (k, (at, from, x2)) in seen.iter().enumerate() {
            let t = time[k];
            let exact = c / UNIT.muscle.k2 * (t - (1.0 - (-lambda * t).exp()) / lambda);
            assert_eq!((*at, *from), (k, k.checked_sub(1)));
            assert!(
                (x2 - exact).abs() <= 1e-12 * exact.abs().max(1e-9),
                "t {t}: {x2} vs {exact}"
            );
        }
    }

    /// A step that fails is reported with its interval's start and length.
    #[test]
    fn a_failed_step_names_its_interval() {
        let time = [0.0, 0.1, 0.3];
        let force = [0.0, f64::NAN, 1.0];
        let mut stepper = Stepper::new(UNIT, Drive::Force);
        let inputs = |i: Interval| StepperInputs {
            tendon_force: i.ramp(&force),
            ..StepperInputs::default()
        };
        let Err(e) = run(&mut stepper, &time, inputs, |_, _, _| {}) else {
            panic!("a NaN input was stepped");
        };
        assert_eq!((e.time, e.h), (0.0, 0.1));
    }
}
