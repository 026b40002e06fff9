//! The Achilles tendon spring, `docs/model.md` Eqn 4.11.

/// Reference elongation δref of the tendon law, m.
///
/// Writing the law as `F = k1·δref·(δ/δref)^α` keeps `k1` in N/m for every α,
/// and with δref = 1 mm the thesis' N/mm values map over directly
/// (k1 [N/m] = 1000 · k1 [N/mm]).
pub const DELTA_REF_M: f64 = 1e-3;

/// The tendon law's exponent α ∈ {1, 2, 3} (1 = linear tendon).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TendonExponent {
    Linear = 1,
    Quadratic = 2,
    Cubic = 3,
}

impl TendonExponent {
    /// The exponent for `alpha`, or `None` outside 1–3.
    pub fn from_int(alpha: i64) -> Option<Self> {
        match alpha {
            1 => Some(Self::Linear),
            2 => Some(Self::Quadratic),
            3 => Some(Self::Cubic),
            _ => None,
        }
    }

    /// α as an integer.
    pub fn as_int(self) -> i32 {
        self as i32
    }
}

/// A tendon that pulls but never pushes: `F = k1·δref·(max(δ, 0)/δref)^α`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tendon {
    /// Stiffness k1, N/m.
    pub k1: f64,
    /// Exponent α of the tendon law.
    pub alpha: TendonExponent,
    /// Rest (slack) length l_AT0, m.
    pub rest_length: f64,
}

impl Tendon {
    /// Tendon force for an elongation δ = x1 − x2 (m), N (Eqn 4.11).
    pub fn force(&self, elongation: f64) -> f64 {
        let r = elongation.max(0.0) / DELTA_REF_M;
        let scale = self.k1 * DELTA_REF_M;
        match self.alpha {
            TendonExponent::Linear => scale * r,
            TendonExponent::Quadratic => scale * r * r,
            TendonExponent::Cubic => scale * r * r * r,
        }
    }

    /// The elongation (m) that carries a tension `force` (N), the physical
    /// branch `δ = δref·(F/(k1·δref))^(1/α)`; zero for `force ≤ 0` (slack).
    pub fn elongation(&self, force: f64) -> f64 {
        if force <= 0.0 {
            return 0.0;
        }
        let r = force / (self.k1 * DELTA_REF_M);
        let root = match self.alpha {
            TendonExponent::Linear => r,
            TendonExponent::Quadratic => r.sqrt(),
            // The single real root of the cubic, Eqn 5.5.
            TendonExponent::Cubic => r.cbrt(),
        };
        DELTA_REF_M * root
    }

    /// Tangent stiffness dF/dδ at elongation δ, N/m.
    pub fn stiffness(&self, elongation: f64) -> f64 {
        let r = elongation.max(0.0) / DELTA_REF_M;
        match self.alpha {
            TendonExponent::Linear => {
                if elongation >= 0.0 {
                    self.k1
                } else {
                    0.0
                }
            }
            TendonExponent::Quadratic => 2.0 * self.k1 * r,
            TendonExponent::Cubic => 3.0 * self.k1 * r * r,
        }
    }

    /// Tendon strain ε = δ / l_AT0 for elongation δ, dimensionless.
    pub fn strain(&self, elongation: f64) -> f64 {
        elongation / self.rest_length
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tendon(alpha: TendonExponent) -> Tendon {
        Tendon {
            k1: 51_000.0,
            alpha,
            rest_length: 0.1717,
        }
    }

    #[test]
    fn thesis_units_map_directly() {
        // 51 N/mm with α = 2: 2 mm of stretch carries 51·2² = 204 N.
        let t = tendon(TendonExponent::Quadratic);
        assert!((t.force(0.002) - 204.0).abs() < 1e-9);
        // and α = 3: 2 mm carries 51·8 = 408 N.
        let t = tendon(TendonExponent::Cubic);
        assert!((t.force(0.002) - 408.0).abs() < 1e-9);
    }

    #[test]
    fn elongation_inverts_force_and_never_pushes() {
        for alpha in [
            TendonExponent::Linear,
            TendonExponent::Quadratic,
            TendonExponent::Cubic,
        ] {
            let t = tendon(alpha);
            for f in [1e-3, 1.0, 250.0, 2600.0] {
                let d = t.elongation(f);
                assert!((t.force(d) - f).abs() <= 1e-12 * f, "{alpha:?} {f}");
            }
            assert_eq!(t.force(-0.01), 0.0);
            assert_eq!(t.elongation(-5.0), 0.0);
        }
    }
}
