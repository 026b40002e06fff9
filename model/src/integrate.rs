//! Time integration: an exact exponential step for one scalar state with
//! linear dynamics and affine forcing, and an adaptive Dormand–Prince 5(4)
//! method for the non-linear case, scalar ([`dormand_prince`]) or for a system
//! of N states ([`dormand_prince_system`], which the segment uses).

/// φ1(z) = (1 − e^(−z))/z and φ2(z) = (z − 1 + e^(−z))/z², accurate for all z ≥ 0.
fn phi12(z: f64) -> (f64, f64) {
    if z.abs() < 0.1 {
        // Taylor series: φ1 = Σ (−z)^k/(k+1)!, φ2 = Σ (−z)^k/(k+2)!; 12 terms
        // leave a truncation error below 1e-16 relative for |z| < 0.1.
        let (mut phi1, mut phi2) = (0.0, 0.0);
        let mut term1 = 1.0; // (−z)^k/(k+1)!
        let mut term2 = 0.5; // (−z)^k/(k+2)!
        for k in 0..12 {
            phi1 += term1;
            phi2 += term2;
            let k = k as f64;
            term1 *= -z / (k + 2.0);
            term2 *= -z / (k + 3.0);
        }
        (phi1, phi2)
    } else {
        let em1 = (-z).exp_m1(); // e^(−z) − 1, without cancellation
        (-em1 / z, (z + em1) / (z * z))
    }
}

/// The coefficients of one exponential step of length h for decay rate λ.
///
/// They depend on λ and h only, so a stepper with a fixed communication step
/// computes them once ([`Exponential::prepare`] keeps the cached value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponential {
    pub lambda: f64,
    pub h: f64,
    phi1: f64,
    phi2: f64,
}

impl Exponential {
    pub fn new(lambda: f64, h: f64) -> Self {
        let (phi1, phi2) = phi12(lambda * h);
        Self {
            lambda,
            h,
            phi1,
            phi2,
        }
    }

    /// Makes these the coefficients for (λ, h), recomputing them only if they
    /// were made for other values.
    #[inline]
    pub fn prepare(&mut self, lambda: f64, h: f64) -> &Self {
        if self.lambda != lambda || self.h != h {
            *self = Self::new(lambda, h);
        }
        self
    }

    /// Exact solution at s = h of x' = a0 + a1·s − λ·x, x(0) = x0.
    ///
    /// Written as x0 + h·φ1·(a0 − λ·x0) + h²·φ2·a1 so that it is exact for
    /// λ → 0 too (then x0 + a0·h + a1·h²/2).
    pub fn step(&self, x0: f64, a0: f64, a1: f64) -> f64 {
        let h = self.h;
        x0 + h * self.phi1 * (a0 - self.lambda * x0) + h * h * self.phi2 * a1
    }
}

/// ∫₀ʰ e^(−λ(h−σ))·e^(−μσ) dσ = (e^(−μh) − e^(−λh))/(λ − μ): what a forcing
/// term c·e^(−μs) adds, times c, to [`Exponential::step`]'s x(h) for
/// x' = … + c·e^(−μs) − λx (h·e^(−λh) when λ = μ). Written as
/// h·e^(−min·h)·φ1((max − min)·h), which is symmetric in λ and μ, has no
/// cancellation and cannot overflow.
pub fn exponential_forcing(lambda: f64, mu: f64, h: f64) -> f64 {
    let (lo, hi) = if lambda <= mu {
        (lambda, mu)
    } else {
        (mu, lambda)
    };
    h * (-lo * h).exp() * phi12((hi - lo) * h).0
}

/// Error tolerances of the adaptive method: a step is accepted when
/// |x5 − x4| ≤ atol + rtol·max(|x|, |x_new|).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

/// Why the adaptive method gave up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegrationFailure {
    /// The right-hand side or the state became NaN or infinite at time s.
    NonFinite { s: f64 },
    /// More than the allowed number of internal steps.
    TooManySteps { s: f64, steps: usize },
}

/// Result of [`dormand_prince`]: the state at s = h and the last step size
/// the error control chose (a good first guess for the next call).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptive {
    pub x: f64,
    pub next_step: f64,
}

// Dormand–Prince 5(4) tableau (Dormand & Prince 1980), FSAL.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights minus the embedded fourth-order ones: the error estimate.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Integrates x' = f(s, x) from s = 0 to s = h with error control (one
/// scalar state: [`dormand_prince_system`] with N = 1).
pub fn dormand_prince<F: FnMut(f64, f64) -> f64>(
    mut f: F,
    x0: f64,
    h: f64,
    first_step: f64,
    tol: Tolerance,
    max_steps: usize,
) -> Result<Adaptive, IntegrationFailure> {
    let r = dormand_prince_system(
        |s, x: &[f64; 1]| [f(s, x[0])],
        [x0],
        h,
        first_step,
        tol,
        max_steps,
    )?;
    Ok(Adaptive {
        x: r.x[0],
        next_step: r.next_step,
    })
}

/// Result of [`dormand_prince_system`]: the state at s = h and the last step
/// size the error control chose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveSystem<const N: usize> {
    pub x: [f64; N],
    pub next_step: f64,
}

/// Integrates the system x' = f(s, x), x ∈ ℝᴺ, from s = 0 to s = h with error
/// control: a step is accepted when every component satisfies the
/// [`Tolerance`] (the maximum norm of the scaled error is ≤ 1).
///
/// `first_step` is the initial trial step (clamped to (0, h]). The step grid
/// is chosen by the error control alone, not by h, apart from the last step
/// that lands on h.
pub fn dormand_prince_system<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]>(
    mut f: F,
    x0: [f64; N],
    h: f64,
    first_step: f64,
    tol: Tolerance,
    max_steps: usize,
) -> Result<AdaptiveSystem<N>, IntegrationFailure> {
    let mut s = 0.0;
    let mut x = x0;
    let mut dt = if first_step > 0.0 && first_step.is_finite() {
        first_step.min(h)
    } else {
        h
    };
    let mut next_step = dt;
    let mut k = [[0.0; N]; 7];
    k[0] = f(s, &x);
    let mut steps = 0;
    while s < h {
        if steps >= max_steps {
            return Err(IntegrationFailure::TooManySteps { s, steps });
        }
        // Land exactly on h; a last step within 1e-12·h of it is stretched to it.
        let last = s + dt >= h * (1.0 - 1e-12);
        let dt_try = if last { h - s } else { dt };
        for i in 1..7 {
            let mut xi = x;
            for (n, xin) in xi.iter_mut().enumerate() {
                for (j, kj) in k.iter().enumerate().take(i) {
                    *xin += dt_try * A[i][j] * kj[n];
                }
            }
            k[i] = f(s + C[i] * dt_try, &xi);
        }
        // Stage 7 is evaluated at the 5th-order solution (FSAL).
        let mut x_new = x;
        let mut err = 0.0_f64;
        for n in 0..N {
            for (j, kj) in k.iter().enumerate().take(6) {
                x_new[n] += dt_try * A[6][j] * kj[n];
            }
            let err_abs = dt_try * E.iter().zip(&k).map(|(e, kj)| e * kj[n]).sum::<f64>();
            if !x_new[n].is_finite() || !err_abs.is_finite() {
                return Err(IntegrationFailure::NonFinite { s });
            }
            let scale = tol.atol + tol.rtol * x[n].abs().max(x_new[n].abs());
            err = err.max(err_abs.abs() / scale);
        }
        // Standard step-size controller, safety factor 0.9, growth in [0.2, 5].
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        steps += 1;
        if err <= 1.0 {
            s = if last { h } else { s + dt_try };
            x = x_new;
            k[0] = k[6];
            if !last {
                dt = dt_try * factor;
                next_step = dt;
            } else {
                // Keep the controller's own step (not the stub that landed on h).
                next_step = if dt_try < dt { dt } else { dt_try * factor };
            }
        } else {
            dt = dt_try * factor;
        }
    }
    Ok(AdaptiveSystem { x, next_step })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_functions_are_continuous_across_the_series_switch() {
        for z in [0.0999999_f64, 0.1, 0.1000001] {
            let (p1, p2) = phi12(z);
            let exact1 = (1.0 - (-z).exp()) / z;
            let exact2 = (z - 1.0 + (-z).exp()) / (z * z);
            assert!((p1 - exact1).abs() < 1e-14);
            assert!((p2 - exact2).abs() < 1e-12);
        }
        assert_eq!(phi12(0.0), (1.0, 0.5));
    }

    #[test]
    fn exponential_step_matches_the_closed_form() {
        // x' = a0 + a1 s − λ x, x(0) = x0; closed form with particular solution.
        let (x0, lambda, a0, a1): (f64, f64, f64, f64) = (0.3, 7.0, 2.0, -5.0);
        for h in [1e-6, 1e-3, 0.05, 1.0, 10.0] {
            let p1 = a1 / lambda;
            let p0 = (a0 - p1) / lambda;
            let exact = p0 + p1 * h + (x0 - p0) * (-lambda * h).exp();
            let got = Exponential::new(lambda, h).step(x0, a0, a1);
            assert!((got - exact).abs() < 1e-14, "h={h}: {got} vs {exact}");
        }
        // λ = 0 is plain quadrature.
        assert!((Exponential::new(0.0, 0.5).step(1.0, 2.0, 4.0) - 2.5).abs() < 1e-15);
    }

    #[test]
    fn exponential_forcing_matches_the_closed_form() {
        // x' = a0 + c·e^(−μs) − λx, x(0) = x0: particular solution c·e^(−μs)/(λ − μ)
        let (x0, lambda, a0, c) = (0.3_f64, 7.0_f64, 2.0_f64, -5.0_f64);
        for mu in [0.5, 6.99, 7.0, 100.0, 1e5] {
            for h in [1e-6, 1e-3, 0.05, 1.0] {
                let got = Exponential::new(lambda, h).step(x0, a0, 0.0)
                    + c * exponential_forcing(lambda, mu, h);
                let p = a0 / lambda;
                let exact = if mu == lambda {
                    p + (x0 - p) * (-lambda * h).exp() + c * h * (-lambda * h).exp()
                } else {
                    let k = c / (lambda - mu);
                    p + k * (-mu * h).exp() + (x0 - p - k) * (-lambda * h).exp()
                };
                assert!(
                    (got - exact).abs() < 1e-12 * (1.0 + exact.abs()),
                    "mu {mu}, h {h}: {got} vs {exact}"
                );
            }
        }
        assert_eq!(
            exponential_forcing(3.0, 1e300, 1.0),
            exponential_forcing(1e300, 3.0, 1.0)
        );
    }

    #[test]
    fn dormand_prince_solves_a_nonlinear_ode_to_tolerance() {
        // x' = −x², x(0) = 1 → x(t) = 1/(1 + t).
        let tol = Tolerance {
            rtol: 1e-12,
            atol: 1e-15,
        };
        let r = dormand_prince(|_, x| -x * x, 1.0, 2.0, 1e-3, tol, 100_000).unwrap();
        assert!((r.x - 1.0 / 3.0).abs() < 1e-11, "{}", r.x);
    }

    #[test]
    fn dormand_prince_system_solves_a_harmonic_oscillator_to_tolerance() {
        // x'' = −x, x(0) = 1, x'(0) = 0 → x = cos t, x' = −sin t.
        let tol = Tolerance {
            rtol: 1e-12,
            atol: 1e-15,
        };
        let r = dormand_prince_system(|_, x| [x[1], -x[0]], [1.0, 0.0], 10.0, 1e-3, tol, 100_000)
            .unwrap();
        assert!((r.x[0] - 10.0_f64.cos()).abs() < 1e-10, "{:?}", r.x);
        assert!((r.x[1] + 10.0_f64.sin()).abs() < 1e-10, "{:?}", r.x);
    }
}
