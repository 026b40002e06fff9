//! First-order activation dynamics: the neural excitation u ∈ [0, 1] becomes
//! the muscle activation a ∈ [0, 1] that scales the contractile force,
//! F_CE = a·F_max (`docs/model.md` §3: "activation lags excitation, activation
//! faster than deactivation; OpenSim's first-order model uses 10 ms / 40 ms").
//! Two forms ([`Form`]), both with one time constant for each direction:
//!
//! ```text
//! constant (the default):  da/dt = (u − a)/τ,  τ = τ_act if u > a, else τ_deact,
//!                          u clamped to [0, 1], a(0) = 0
//! openSim:                 the same with u and a clamped to [a_min, 1] and
//!                          τ = τ_act·(0.5 + 1.5a) if u > a, else τ_deact/(0.5 + 1.5a),
//!                          a(0) = a_min
//! ```
//!
//! The openSim form is OpenSim's
//! `FirstOrderMuscleActivationDynamics::calcActivationDerivative`
//! (opensim-core, `OpenSim/Actuators/FirstOrderMuscleActivationDynamics.cpp`:
//! both u and a pass `clampToValidInterval`, [minimum_activation,
//! maximum_activation = 1], then τ as above; defaults
//! `activation_time_constant` 0.010 s, `deactivation_time_constant` 0.040 s),
//! which is Thelen 2003's (J Biomech Eng 125:70–77). Its effective τ_act runs
//! from 5 ms (a = 0) to 20 ms (a = 1), its τ_deact from 80 ms to 20 ms. The
//! minimum activation a_min defaults to 0.01, the `minimum_activation` of
//! OpenSim's Thelen2003Muscle and Millard2012EquilibriumMuscle and of the
//! Rajagopal model's gastrocnemii (the base class MuscleActivationDynamics
//! has 0): that floor keeps those equilibrium muscle models away from a
//! division by the activation. Here the activation starts at the floor,
//! a(0) = a_min (the gastrocnemii's `default_activation` is 0.01 too), where
//! OpenSim's clamp keeps a muscle at rest: so F_CE(0) = a_min·F_max with the
//! excitation source, not Eqn 4.12's 0.
//!
//! Why constant stays the default: with it the thesis' lumped unit stays
//! linear (F_CE = a·F_max, §3), so the step response is the exponential
//! a = 1 − e^(−t/τ_act) and the muscle–tendon response a sum of two
//! exponentials, both closed forms the tests hold the FMU to; Co-Simulation
//! integrates it exactly for held and ramped excitations (below);
//! a(0) = 0 keeps Eqn 4.12's zero initial conditions; and
//! the time constants keep their plain meaning (the 63 % rise and fall
//! times). The openSim form is for comparing with OpenSim (and with EMG-driven
//! studies that use Thelen's dynamics): its step responses are closed forms
//! too (the rise an implicit one; `achilles/tests/closed_forms.rs` derives both), but
//! coupled to the muscle–tendon unit it has none.
//!
//! Bounds, constant form: u is clamped to [0, 1] (as OpenSim clamps it), and
//! the minimum activation is 0. From a ∈ [0, 1] and u ∈ [0, 1] the solution
//! stays in [0, 1] (it moves monotonically towards u); likewise in [a_min, 1]
//! in the openSim form.
//!
//! Exact stepping, constant form. Over a step the excitation is a ramp
//! u(s) = v + r·s (first-order hold), clamped, so [0, h] falls into at most
//! three pieces on which u is affine. On each, the gap d = u − a obeys
//! d' = r − d/τ while its sign (and so τ) stays: d(s) = r·τ + (d0 − r·τ)·e^(−s/τ).
//! It changes sign at most once, when d0 and r have opposite signs, at
//! s* = τ·ln(1 + d0/(−r·τ)); from there (d = 0) it moves with the sign of r
//! and never returns (d(s) = r·τ'·(1 − e^(−s/τ'))). So a step is at most six
//! pieces, on each of which a(s) = q0 + q1·s + c·e^(−s/τ) exactly, and the
//! result does not depend on how an interval is cut into steps. With u held
//! a never crosses u: one piece, a(h) = u + (a0 − u)·e^(−h/τ).
//!
//! Stepping, openSim form: no closed form covers the ramped excitation or the
//! coupling to x2, so the stepper ([`super::stepper`]) integrates it with the
//! adaptive Dormand–Prince method, cut at [`clamp_cuts`] (where the clamped
//! excitation has a kink). Where a ramp crosses the activation, τ switches
//! and da/dt has a kink (it is 0 from both sides, its slope jumps from r/τ_1
//! to r/τ_2): that point is not located; the error control shortens the steps
//! around it.

use super::muscle_tendon::ParameterError;
use super::names;
use super::ramp::Ramp;

/// How the time constant depends on the activation (see the module's notes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Form {
    /// τ = τ_act while u > a, else τ_deact; u clamped to [0, 1].
    #[default]
    Constant,
    /// OpenSim's `FirstOrderMuscleActivationDynamics` (Thelen 2003): u and a
    /// clamped to [a_min, 1], τ = τ_act·(0.5 + 1.5a) while u > a, else
    /// τ_deact/(0.5 + 1.5a).
    OpenSim {
        /// a_min, 1, in [0, 1): the floor of u and a, and a(0).
        minimum_activation: f64,
    },
}

/// The activation dynamics: its time constants and its [`Form`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationDynamics {
    /// τ_act, s: the time constant while the excitation exceeds the activation
    /// (the openSim form scales it by 0.5 + 1.5a).
    pub activation_time: f64,
    /// τ_deact, s: the time constant while it does not (the openSim form
    /// divides it by 0.5 + 1.5a).
    pub deactivation_time: f64,
    /// Constant time constants, or OpenSim's scaled ones.
    pub form: Form,
}

impl Default for ActivationDynamics {
    /// OpenSim's defaults, 10 ms and 40 ms (`docs/model.md` §3), the constant form.
    fn default() -> Self {
        Self {
            activation_time: 0.010,
            deactivation_time: 0.040,
            form: Form::Constant,
        }
    }
}

/// Checks a minimum activation: in [0, 1) (at 1 the activation could not move).
pub fn validate_minimum_activation(value: f64) -> Result<(), ParameterError> {
    if (0.0..1.0).contains(&value) {
        Ok(())
    } else {
        Err(ParameterError {
            parameter: names::MUSCLE_MINIMUM_ACTIVATION,
            value,
            requirement: "in [0, 1)",
        })
    }
}

/// The excitation as the dynamics uses it: clamped to [0, 1] (NaN stays NaN).
#[inline]
pub fn clamp_excitation(u: f64) -> f64 {
    u.clamp(0.0, 1.0)
}

/// One piece of an activation trajectory: a(s) = q0 + q1·σ + c·e^(−σ/τ) for
/// σ = s − start, s ∈ [start, end].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Piece {
    /// Where the piece begins and ends in the step, s.
    pub start: f64,
    pub end: f64,
    /// The time constant in force on it, s.
    pub tau: f64,
    pub q0: f64,
    /// 1/s.
    pub q1: f64,
    pub c: f64,
}

impl Piece {
    /// The piece from `start` to `end` with activation `a0` at its start and
    /// excitation u0 + r·σ on it: the particular solution u0 + r·σ − r·τ
    /// (a' = r = (u − a)/τ), plus the decay of the initial gap.
    fn new(start: f64, end: f64, tau: f64, u0: f64, r: f64, a0: f64) -> Self {
        let q0 = u0 - r * tau;
        Self {
            start,
            end,
            tau,
            q0,
            q1: r,
            c: a0 - q0,
        }
    }

    /// a(s), for s in the step (not only on the piece).
    #[inline]
    pub fn at(&self, s: f64) -> f64 {
        let sigma = s - self.start;
        self.q0 + self.q1 * sigma + self.c * (-sigma / self.tau).exp()
    }

    /// The same piece, its coefficients taken from `s` on (s ≥ start): for
    /// splitting it at a point of the muscle's own.
    pub fn from(&self, s: f64) -> Self {
        let sigma = s - self.start;
        Self {
            start: s,
            q0: self.q0 + self.q1 * sigma,
            c: self.c * (-sigma / self.tau).exp(),
            ..*self
        }
    }
}

/// The activation over one step: at most six [`Piece`]s, contiguous from 0 to h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectory {
    pieces: [Piece; 6],
    len: usize,
    /// a(h).
    pub end: f64,
}

impl Trajectory {
    /// The pieces, in order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces[..self.len]
    }

    fn push(&mut self, piece: Piece) {
        // (at most 3 affine pieces of the excitation, each split at most once)
        if let Some(slot) = self.pieces.get_mut(self.len) {
            *slot = piece;
            self.len += 1;
        }
        self.end = piece.at(piece.end);
    }
}

/// Where the ramp `u` meets the clamp's bounds `lo` and `hi` inside the step
/// (0, h): the points `0 = cuts[0] < … < cuts[n] = h` between which the
/// clamped excitation is affine, and `n` (1 to 3).
pub fn clamp_cuts(u: Ramp, h: f64, (lo, hi): (f64, f64)) -> ([f64; 4], usize) {
    let mut cuts = [0.0, h, h, h];
    let mut n = 1;
    if u.rate != 0.0 {
        for level in [lo, hi] {
            let s = (level - u.value) / u.rate;
            if s > 0.0 && s < h {
                cuts[n] = s;
                n += 1;
            }
        }
        if n == 3 && cuts[1] > cuts[2] {
            cuts.swap(1, 2);
        }
    }
    cuts[n] = h;
    (cuts, n)
}

impl ActivationDynamics {
    /// Checks that both time constants are finite and > 0, and the openSim
    /// form's minimum activation in [0, 1).
    pub fn validate(&self) -> Result<(), ParameterError> {
        for (parameter, value) in [
            (names::MUSCLE_ACTIVATION_TIME, self.activation_time),
            (names::MUSCLE_DEACTIVATION_TIME, self.deactivation_time),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(ParameterError {
                    parameter,
                    value,
                    requirement: "finite and > 0 s",
                });
            }
        }
        match self.form {
            Form::Constant => Ok(()),
            Form::OpenSim { minimum_activation } => validate_minimum_activation(minimum_activation),
        }
    }

    /// The interval the excitation is clamped to, and the activation moves
    /// in: [0, 1], or [a_min, 1] in the openSim form.
    #[inline]
    pub fn bounds(&self) -> (f64, f64) {
        match self.form {
            Form::Constant => (0.0, 1.0),
            Form::OpenSim { minimum_activation } => (minimum_activation, 1.0),
        }
    }

    /// The activation of a muscle at rest, where it starts: 0 (Eqn 4.12's
    /// F_CE(0) = 0), or a_min in the openSim form (the floor of its clamp).
    #[inline]
    pub fn rest_activation(&self) -> f64 {
        self.bounds().0
    }

    /// The time constant in force for excitation `u` and activation `a`
    /// (both clamped as the form clamps them), s.
    #[inline]
    pub fn time_constant(&self, u: f64, a: f64) -> f64 {
        match self.form {
            Form::Constant => {
                if clamp_excitation(u) > a {
                    self.activation_time
                } else {
                    self.deactivation_time
                }
            }
            Form::OpenSim { minimum_activation } => {
                let (u, a) = clamped(u, a, minimum_activation);
                let scale = 0.5 + 1.5 * a;
                if u > a {
                    self.activation_time * scale
                } else {
                    self.deactivation_time / scale
                }
            }
        }
    }

    /// da/dt = (u − a)/τ, 1/s: with u clamped to [0, 1] (constant form), or
    /// u and a clamped to [a_min, 1] and τ scaled (openSim form). It is
    /// continuous where τ switches (it is 0 there), so a solver needs no
    /// event for it.
    #[inline]
    pub fn derivative(&self, u: f64, a: f64) -> f64 {
        match self.form {
            Form::Constant => {
                let u = clamp_excitation(u);
                (u - a) / self.time_constant(u, a)
            }
            Form::OpenSim { minimum_activation } => {
                self.scaled_derivative(u, a, minimum_activation)
            }
        }
    }

    /// The openSim form's da/dt, as `calcActivationDerivative` writes it.
    // (out of line and cold: the constant form's derivative is on the path of
    // every Model Exchange evaluation)
    #[inline(never)]
    #[cold]
    fn scaled_derivative(&self, u: f64, a: f64, minimum_activation: f64) -> f64 {
        let (u, a) = clamped(u, a, minimum_activation);
        let scale = 0.5 + 1.5 * a;
        if u > a {
            (u - a) / (self.activation_time * scale)
        } else {
            (u - a) * scale / self.deactivation_time
        }
    }

    /// The constant form's exact activation over a step of `h` s from `a0`
    /// with the excitation ramp `u` (clamped to [0, 1]); see the module's
    /// notes. (The openSim form has no such closed form: the stepper
    /// integrates it.)
    pub fn trajectory(&self, a0: f64, u: Ramp, h: f64) -> Trajectory {
        let mut out = Trajectory {
            pieces: [Piece::default(); 6],
            len: 0,
            end: a0,
        };
        let (cuts, n) = clamp_cuts(u, h, (0.0, 1.0));
        let mut a = a0;
        for k in 0..n {
            let (s0, s1) = (cuts[k], cuts[k + 1]);
            if s1 <= s0 {
                continue;
            }
            // The excitation on [s0, s1]: affine, or held at a bound.
            let middle = u.at(0.5 * (s0 + s1));
            let (u0, r) = if middle <= 0.0 {
                (0.0, 0.0)
            } else if middle >= 1.0 {
                (1.0, 0.0)
            } else {
                (clamp_excitation(u.at(s0)), u.rate)
            };
            let d0 = u0 - a;
            let activating = d0 > 0.0 || (d0 == 0.0 && r > 0.0);
            let (tau, other) = if activating {
                (self.activation_time, self.deactivation_time)
            } else {
                (self.deactivation_time, self.activation_time)
            };
            // The gap d0 closes against the ramp's pull only when they differ in sign.
            let switch = if (d0 > 0.0 && r < 0.0) || (d0 < 0.0 && r > 0.0) {
                s0 + tau * (d0 / (-r * tau)).ln_1p()
            } else {
                f64::INFINITY
            };
            if switch < s1 {
                out.push(Piece::new(s0, switch, tau, u0, r, a));
                a = out.end;
                // from the switch, the other time constant, for the rest of the piece
                let u_switch = u0 + r * (switch - s0);
                out.push(Piece::new(switch, s1, other, u_switch, r, a));
            } else {
                out.push(Piece::new(s0, s1, tau, u0, r, a));
            }
            a = out.end;
        }
        out
    }
}

/// u and a clamped to [a_min, 1], as OpenSim's `clampToValidInterval` does
/// (NaN stays NaN; comparisons, not `clamp`, which panics on a NaN bound).
#[inline]
fn clamped(u: f64, a: f64, minimum_activation: f64) -> (f64, f64) {
    let clamp = |x: f64| {
        if x < minimum_activation {
            minimum_activation
        } else if x > 1.0 {
            1.0
        } else {
            x
        }
    };
    (clamp(u), clamp(a))
}

#[cfg(test)]
mod tests {
    use super::*;

    const DYNAMICS: ActivationDynamics = ActivationDynamics {
        activation_time: 0.010,
        deactivation_time: 0.040,
        form: Form::Constant,
    };

    /// The activation at `t` from `a0` with excitation `u` given as a ramp,
    /// taking steps of `h`.
    fn stepped(a0: f64, u: Ramp, t: f64, h: f64) -> f64 {
        let n = (t / h).round() as usize;
        let mut a = a0;
        for k in 0..n {
            let ramp = Ramp {
                value: u.at(k as f64 * h),
                rate: u.rate,
            };
            a = DYNAMICS.trajectory(a, ramp, h).end;
        }
        a
    }

    #[test]
    fn a_step_up_rises_with_the_activation_time_constant() {
        for h in [1e-4, 1e-3, 0.05] {
            for t in [0.05, 0.1, 0.2] {
                let a = stepped(0.0, Ramp::held(1.0), t, h);
                let exact = 1.0 - (-t / 0.010_f64).exp();
                assert!((a - exact).abs() < 1e-14, "h {h}, t {t}: {a} vs {exact}");
            }
        }
    }

    #[test]
    fn a_step_down_decays_with_the_deactivation_time_constant() {
        for h in [1e-4, 1e-3, 0.05] {
            for t in [0.05, 0.1, 0.2] {
                let a = stepped(1.0, Ramp::held(0.0), t, h);
                let exact = (-t / 0.040_f64).exp();
                assert!((a - exact).abs() < 1e-14, "h {h}, t {t}: {a} vs {exact}");
            }
        }
    }

    #[test]
    fn the_excitation_is_clamped_to_zero_and_one() {
        let over = DYNAMICS.trajectory(0.2, Ramp::held(1.7), 0.03).end;
        let one = DYNAMICS.trajectory(0.2, Ramp::held(1.0), 0.03).end;
        assert_eq!(over, one);
        let under = DYNAMICS.trajectory(0.6, Ramp::held(-0.4), 0.03).end;
        assert!((under - 0.6 * (-0.03 / 0.040_f64).exp()).abs() < 1e-15);
        assert_eq!(
            DYNAMICS.derivative(1.5, 0.25),
            DYNAMICS.derivative(1.0, 0.25)
        );
        assert_eq!(DYNAMICS.derivative(-2.0, 0.25), -0.25 / 0.040);
    }

    /// The ODE itself by classical RK4 with a fine fixed step (the τ switch
    /// is where da/dt = 0, so the right-hand side is continuous).
    fn rk4(a0: f64, u: Ramp, t_end: f64) -> f64 {
        let n = 200_000;
        let dt = t_end / n as f64;
        let f = |t: f64, a: f64| DYNAMICS.derivative(u.at(t), a);
        let mut a = a0;
        for k in 0..n {
            let t = k as f64 * dt;
            let k1 = f(t, a);
            let k2 = f(t + dt / 2.0, a + dt / 2.0 * k1);
            let k3 = f(t + dt / 2.0, a + dt / 2.0 * k2);
            let k4 = f(t + dt, a + dt * k3);
            a += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        a
    }

    /// A ramp up from below 0, then one down past the activation (the lag
    /// makes u fall below a) and below 0: exact against the ODE, and
    /// independent of the step.
    #[test]
    fn a_ramp_that_crosses_the_activation_and_the_bounds_is_exact_and_independent_of_the_step() {
        // u = −0.2 + 14 t: clamped at 0 until 1/70 s
        let up = Ramp {
            value: -0.2,
            rate: 14.0,
        };
        let a_up = stepped(0.0, up, 0.06, 1e-3);
        let expected = rk4(0.0, up, 0.06);
        assert!((a_up - expected).abs() < 1e-10, "{a_up} vs {expected}");
        for h in [1e-4, 2e-3, 0.03, 0.06] {
            assert!((stepped(0.0, up, 0.06, h) - a_up).abs() < 1e-14, "h {h}");
        }
        // u = 1 − 8 t: above a, then below it, then clamped at 0 from 0.125 s
        let down = Ramp {
            value: 1.0,
            rate: -8.0,
        };
        let expected = rk4(a_up, down, 0.15);
        for h in [1e-4, 5e-3, 0.15] {
            let got = stepped(a_up, down, 0.15, h);
            assert!((got - expected).abs() < 1e-10, "h {h}: {got} vs {expected}");
        }
        // one step of 0.15 s holds the switch and the clamp at 0
        let one = DYNAMICS.trajectory(a_up, down, 0.15);
        let taus: Vec<f64> = one.pieces().iter().map(|p| p.tau).collect();
        assert_eq!(taus, [0.010, 0.040, 0.040], "{:?}", one.pieces());
        assert_eq!(one.pieces()[2].start, 0.125);
    }

    #[test]
    fn pieces_are_contiguous_and_continuous() {
        let t = DYNAMICS.trajectory(
            0.3,
            Ramp {
                value: 0.9,
                rate: -30.0,
            },
            0.05,
        );
        let pieces = t.pieces();
        assert_eq!(pieces[0].start, 0.0);
        assert_eq!(pieces.last().map(|p| p.end), Some(0.05));
        for w in pieces.windows(2) {
            assert_eq!(w[0].end, w[1].start);
            assert!((w[0].at(w[0].end) - w[1].at(w[1].start)).abs() < 1e-15);
            // and from() re-bases without changing the values
            let mid = 0.5 * (w[0].start + w[0].end);
            assert!((w[0].from(mid).at(w[0].end) - w[0].at(w[0].end)).abs() < 1e-15);
        }
    }

    #[test]
    fn time_constants_must_be_positive() {
        let bad = ActivationDynamics {
            deactivation_time: 0.0,
            ..DYNAMICS
        };
        let e = bad.validate().expect_err("zero");
        assert_eq!(
            e.to_string(),
            "muscle.deactivationTime = 0 is invalid: it must be finite and > 0 s"
        );
        let nan = ActivationDynamics {
            activation_time: f64::NAN,
            ..DYNAMICS
        };
        assert_eq!(
            nan.validate().map_err(|e| e.parameter),
            Err("muscle.activationTime")
        );
        assert!(DYNAMICS.validate().is_ok());
    }

    const OPENSIM: ActivationDynamics = ActivationDynamics {
        form: Form::OpenSim {
            minimum_activation: 0.01,
        },
        ..DYNAMICS
    };

    /// OpenSim's calcActivationDerivative, by hand: u and a clamped to [0.01, 1],
    /// τ = τ_act·(0.5 + 1.5a) while u > a, else τ_deact/(0.5 + 1.5a).
    #[test]
    fn the_opensim_form_is_calc_activation_derivative() {
        for (u, a, rate) in [
            (0.8, 0.3, 0.5 / (0.010 * 0.95)),
            (0.3, 0.8, -0.5 * 1.7 / 0.040),
            (0.5, 0.5, 0.0),
            // u clamped to 1 and to a_min; a below a_min counts as a_min
            (1.4, 0.5, 0.5 / (0.010 * 1.25)),
            (-0.2, 0.5, -0.49 * 1.25 / 0.040),
            (0.0, 0.01, 0.0),
            (0.0, 0.002, 0.0),
            (0.6, 0.002, 0.59 / (0.010 * 0.515)),
        ] {
            let got = OPENSIM.derivative(u, a);
            assert!(
                (got - rate).abs() <= 1e-13 * rate.abs(),
                "u {u}, a {a}: {got} vs {rate}"
            );
        }
        assert_eq!(
            OPENSIM.time_constant(1.0, 1.0 - 1e-9),
            0.010 * (2.0 - 1.5e-9)
        );
        assert_eq!(OPENSIM.time_constant(0.0, 1.0), 0.040 / 2.0);
        assert_eq!(
            (OPENSIM.bounds(), OPENSIM.rest_activation()),
            ((0.01, 1.0), 0.01)
        );
        assert_eq!(
            (DYNAMICS.bounds(), DYNAMICS.rest_activation()),
            ((0.0, 1.0), 0.0)
        );
        assert!(OPENSIM.derivative(f64::NAN, 0.5).is_nan());
    }

    #[test]
    fn the_minimum_activation_must_be_in_zero_to_one() {
        for bad in [1.0, -0.01, f64::NAN, 2.0] {
            let d = ActivationDynamics {
                form: Form::OpenSim {
                    minimum_activation: bad,
                },
                ..DYNAMICS
            };
            let e = d.validate().expect_err("out of range");
            assert_eq!(
                e.to_string(),
                format!("muscle.minimumActivation = {bad} is invalid: it must be in [0, 1)")
            );
        }
        for good in [0.0, 0.01, 0.99] {
            assert!(validate_minimum_activation(good).is_ok());
        }
    }
}
