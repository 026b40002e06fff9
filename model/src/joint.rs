//! The joint drive's geometry: the muscle–tendon displacement x1 and the
//! Achilles moment arm r = ∂l/∂θ_ankle from the ankle and knee angles, in
//! OpenSim gait2354's conventions (ankle dorsiflexion positive, 0 = neutral;
//! knee as `knee_angle_r`). With x1 from the angles the unit is length-driven
//! (`MODEL.md` §3 mode 2), and the tendon puts −r·F_AT on the foot.

use super::stepper::Ramp;

/// How the muscle–tendon length follows the joint angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// A constant moment arm r, m: x1 = r·θ_ankle, the knee ignored
    /// (dorsiflexion stretches the unit).
    MomentArm(f64),
}

impl Geometry {
    /// x1, m, over the step from the angles' ramps (rad, rad/s): exact for a
    /// constant moment arm (x1 is then linear in θ_ankle).
    #[inline]
    pub fn displacement(&self, ankle: Ramp, _knee: Ramp) -> Ramp {
        match *self {
            Geometry::MomentArm(r) => Ramp {
                value: r * ankle.value,
                rate: r * ankle.rate,
            },
        }
    }

    /// The moment arm r = ∂l/∂θ_ankle, m, at the angles (rad).
    #[inline]
    pub fn moment_arm(&self, _ankle: f64, _knee: f64) -> f64 {
        match *self {
            Geometry::MomentArm(r) => r,
        }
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
    }
}
