//! The step responses of the openSim activation form (`muscle.activationDynamics =
//! openSim`: OpenSim's FirstOrderMuscleActivationDynamics) in closed form, for an
//! excitation held at v (already clamped to [a_min, 1]); derived in
//! `achilles/tests/closed_forms.rs`.

/// Rising, v > a0: t(a) = τ_act·((0.5 + 1.5v)·ln((v − a0)/(v − a)) − 1.5·(a − a0)),
/// implicit in a: solved by bisection on [a0, v] (t(a) increases from 0 to ∞ there).
pub fn rising(t: f64, a0: f64, v: f64, tau_act: f64) -> f64 {
    let time = |a: f64| tau_act * ((0.5 + 1.5 * v) * ((v - a0) / (v - a)).ln() - 1.5 * (a - a0));
    let (mut lo, mut hi) = (a0, v);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if time(mid) < t {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Falling, v < a0: q(a) = (a − v)/(0.5 + 1.5a) decays as q(a0)·e^(−(0.5 + 1.5v)·t/τ_deact),
/// so a = (v + 0.5q)/(1 − 1.5q) (explicit).
pub fn falling(t: f64, a0: f64, v: f64, tau_deact: f64) -> f64 {
    let q = (a0 - v) / (0.5 + 1.5 * a0) * (-(0.5 + 1.5 * v) * t / tau_deact).exp();
    (v + 0.5 * q) / (1.0 - 1.5 * q)
}

/// Falling to v = a_min = 0: a/(0.5 + 1.5a) = (a0/(0.5 + 1.5a0))·e^(−t/(2τ_deact)).
pub fn falling_to_zero(t: f64, a0: f64, tau_deact: f64) -> f64 {
    let q = a0 / (0.5 + 1.5 * a0) * (-t / (2.0 * tau_deact)).exp();
    0.5 * q / (1.0 - 1.5 * q)
}
