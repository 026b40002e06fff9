//! An input over one step, held or ramped (first-order hold): what the
//! stepper, the activation dynamics, the joint geometry and the segment all
//! take, in a module of its own so that none of them imports another for it.

/// An input over one step: u(s) = value + rate·s for s ∈ [0, h].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ramp {
    pub value: f64,
    /// du/dt, per second.
    pub rate: f64,
}

impl Ramp {
    /// A held (constant) input.
    pub fn held(value: f64) -> Self {
        Self { value, rate: 0.0 }
    }

    /// The line from `start` to `end` over `h` seconds: how the FMU ramps a
    /// sampled input from one sample to the next (fmi2SetRealInputDerivatives).
    pub fn between(start: f64, end: f64, h: f64) -> Self {
        Self {
            value: start,
            rate: (end - start) / h,
        }
    }

    /// u(s).
    pub fn at(&self, s: f64) -> f64 {
        self.value + self.rate * s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The line between two samples starts at the first and ends at the second.
    #[test]
    fn between_joins_the_samples() {
        let r = Ramp::between(2.0, 5.0, 0.5);
        assert_eq!((r.value, r.rate), (2.0, 6.0));
        assert_eq!(r.at(0.5), 5.0);
        assert_eq!(Ramp::held(3.0).at(10.0), 3.0);
    }
}
