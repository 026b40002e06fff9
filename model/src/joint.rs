//! The joint drive's geometry: the muscle–tendon displacement x1 and the
//! Achilles moment arm r = ∂l/∂θ_ankle from the ankle and knee angles, in
//! OpenSim gait2354's conventions (ankle dorsiflexion positive, 0 = neutral;
//! knee as `knee_angle_r`). With x1 from the angles the unit is length-driven
//! (`docs/model.md` §3 mode 2), and the tendon puts −r·F_AT on the foot.

use super::ramp::Ramp;

pub mod med_gas_r;

/// How the muscle–tendon length follows the joint angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// A constant moment arm r, m: x1 = r·θ_ankle, the knee ignored
    /// (dorsiflexion stretches the unit).
    MomentArm(f64),
    /// OpenSim gait2354's `med_gas_r`: its path length l(θ_ankle, θ_knee), a
    /// polynomial fitted to OpenSim's path ([`med_gas_r`]), with the unit at rest
    /// in the neutral pose: x1 = l(θ_ankle, θ_knee) − l(0, 0).
    Gait2354,
}

impl Geometry {
    /// x1, m, over the step from the angles' ramps (rad, rad/s): exact for a
    /// constant moment arm (x1 is then linear in θ_ankle).
    /// constant moment arm (x1 is then linear in θ_ankle); for gait2354 the
    /// tangent at the step's start, dx1/dt = ∂l/∂θ_ankle·θ_ankle' + ∂l/∂θ_knee·θ_knee'.
    #[inline]
    pub fn displacement(&self, ankle: Ramp, knee: Ramp) -> Ramp {
        match *self {
            Geometry::MomentArm(r) => Ramp {
                value: r * ankle.value,
                rate: r * ankle.rate,
            },
            Geometry::Gait2354 => {
                let p = Polynomial::at(ankle.value, knee.value);
                Ramp {
                    value: p.change,
                    rate: p.d_ankle * ankle.rate + p.d_knee * knee.rate,
                }
            }
        }
    }

    /// The moment arm r = ∂l/∂θ_ankle, m, at the angles (rad).
    #[inline]
    pub fn moment_arm(&self, ankle: f64, knee: f64) -> f64 {
        match *self {
            Geometry::MomentArm(r) => r,
            Geometry::Gait2354 => Polynomial::at(ankle, knee).d_ankle,
        }
    }

    /// The muscle–tendon length at rest (x1 = 0), m: the rest lengths' sum
    /// l_GM0 + l_AT0 (`rest_lengths`) for a constant moment arm, OpenSim's
    /// length in the neutral pose l(0, 0) for gait2354.
    #[inline]
    pub fn rest_length(&self, rest_lengths: f64) -> f64 {
        match *self {
            Geometry::MomentArm(_) => rest_lengths,
            Geometry::Gait2354 => med_gas_r::COEFFICIENTS[0].2,
        }
    }
}

/// The gait2354 polynomial at one pose: l − l(0, 0) and its partial derivatives.
struct Polynomial {
    change: f64,
    d_ankle: f64,
    d_knee: f64,
}

impl Polynomial {
    fn at(ankle: f64, knee: f64) -> Self {
        const N: usize = 5;
        let (mut a, mut k) = ([1.0; N], [1.0; N]);
        for n in 1..N {
            a[n] = a[n - 1] * ankle;
            k[n] = k[n - 1] * knee;
        }
        let mut p = Polynomial {
            change: 0.0,
            d_ankle: 0.0,
            d_knee: 0.0,
        };
        for &(i, j, c) in &med_gas_r::COEFFICIENTS {
            let (i, j) = (usize::from(i), usize::from(j));
            // (the constant term is l(0, 0): left out of the change, not subtracted)
            if i + j > 0 {
                p.change += c * a[i] * k[j];
            }
            if i > 0 {
                p.d_ankle += c * i as f64 * a[i - 1] * k[j];
            }
            if j > 0 {
                p.d_knee += c * j as f64 * a[i] * k[j - 1];
            }
        }
        p
    }
}

/// The moment the tendon puts on the foot about the ankle, N·m: −r·F_AT
/// (negative = plantarflexion, OpenSim's sign, §2).
#[inline]
pub fn ankle_moment(moment_arm: f64, tendon_force: f64) -> f64 {
    -moment_arm * tendon_force
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_moment_arm_turns_the_ankle_ramp_into_x1() {
        let g = Geometry::MomentArm(0.05);
        let x1 = g.displacement(
            Ramp {
                value: 0.2,
                rate: -1.0,
            },
            Ramp::held(0.7),
        );
        assert_eq!((x1.value, x1.rate), (0.05 * 0.2, -0.05));
        assert_eq!(g.moment_arm(0.2, 0.7), 0.05);
        assert_eq!(ankle_moment(0.05, 1000.0), -50.0);
        assert_eq!(g.rest_length(0.42), 0.42);
    }

    #[test]
    fn the_gait2354_constants_are_the_csv_of_the_fit() {
        let csv = include_str!("../../data/opensim-gait2354/gait2354/med_gas_r_polynomial.csv");
        let rows: Vec<(u8, u8, f64)> = csv
            .lines()
            .skip(1)
            .map(|line| {
                let f: Vec<&str> = line.split(',').collect();
                (
                    f[0].parse().unwrap(),
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                )
            })
            .collect();
        assert_eq!(rows, med_gas_r::COEFFICIENTS);
        // (0, 0) first: the neutral pose's length
        assert_eq!(
            med_gas_r::COEFFICIENTS[0].0 + med_gas_r::COEFFICIENTS[0].1,
            0
        );
    }

    #[test]
    fn gait2354_derivatives_are_the_polynomials() {
        let g = Geometry::Gait2354;
        let length = |a: f64, k: f64| {
            g.rest_length(0.0) + g.displacement(Ramp::held(a), Ramp::held(k)).value
        };
        let (a, k, e) = (0.2, -0.6, 1e-6);
        let r = (length(a + e, k) - length(a - e, k)) / (2.0 * e);
        assert!((g.moment_arm(a, k) - r).abs() < 1e-9, "{r}");
        // dorsiflexion and knee extension stretch the gastrocnemius; r ≈ 5 cm
        assert!(r > 0.04 && r < 0.06, "{r}");
        let x1 = g.displacement(
            Ramp {
                value: a,
                rate: 2.0,
            },
            Ramp {
                value: k,
                rate: -1.0,
            },
        );
        let dk = (length(a, k + e) - length(a, k - e)) / (2.0 * e);
        assert!((x1.rate - (2.0 * r - dk)).abs() < 1e-9);
        assert!(dk > 0.0);
        assert_eq!(g.displacement(Ramp::held(0.0), Ramp::held(0.0)).value, 0.0);
    }
}
