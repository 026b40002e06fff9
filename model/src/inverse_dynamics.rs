//! Planar inverse dynamics of one rigid foot (`docs/model.md` §2, Eqns 4.1–4.7) and
//! the split of the net ankle moment into Achilles tendon force and
//! bone-on-bone ankle force.
//!
//! Ground frame: x forward, y up, z = x × y, angles counter-clockwise. The foot
//! frame rotates with the foot angle θ; segment geometry is given in it,
//! relative to the ankle joint centre.

use nalgebra::{UnitComplex, Vector2};

/// Winter's anthropometric table for the foot (segment: lateral malleolus to
/// head of the 2nd metatarsal, length L).
pub mod winter {
    /// Foot mass per body mass.
    pub const MASS_FRACTION: f64 = 0.0145;
    /// COM position along the segment from the ankle, per L.
    pub const COM_FRACTION: f64 = 0.5;
    /// Radius of gyration about the COM, per L.
    pub const GYRATION_FRACTION: f64 = 0.475;
}

/// Below this moment arm (m) the tendon is taken to carry no moment.
pub const MIN_LEVER_ARM: f64 = 1e-9;

/// 2-D cross product p × q = px·qy − py·qx (the z component).
pub fn cross(p: Vector2<f64>, q: Vector2<f64>) -> f64 {
    p.x * q.y - p.y * q.x
}

/// The foot's inertial properties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootSegment {
    /// Mass m, kg.
    pub mass: f64,
    /// Moment of inertia about the COM (z), kg·m².
    pub inertia: f64,
    /// COM relative to the ankle, foot frame, m.
    pub com: Vector2<f64>,
}

impl FootSegment {
    /// Winter's foot for a body of `body_mass` (kg) whose segment runs from
    /// the ankle to `toe` (foot frame, m): m = 0.0145·M, COM at 0.5·L,
    /// I_com = m·(0.475·L)² (Eqn 4.7).
    pub fn winter(body_mass: f64, toe: Vector2<f64>) -> Self {
        let mass = winter::MASS_FRACTION * body_mass;
        let length = toe.norm();
        let gyration = winter::GYRATION_FRACTION * length;
        Self {
            mass,
            inertia: mass * gyration * gyration,
            com: winter::COM_FRACTION * toe,
        }
    }
}

/// How the Achilles tendon's moment arm about the ankle is found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeverArm {
    /// A fixed moment arm, m.
    Fixed(f64),
    /// From the heel insertion (foot frame, relative to the ankle, m):
    /// r = |(r_H − r_ank) × u|.
    Geometry { heel: Vector2<f64> },
}

/// The tendon's line: its lever and its direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TendonLine {
    pub lever: LeverArm,
    /// Unit vector along the tendon (from the heel up) in the foot frame.
    pub direction: Vector2<f64>,
}

impl TendonLine {
    /// A tendon at angle `phi` (rad) to the foot's x axis.
    pub fn new(lever: LeverArm, phi: f64) -> Self {
        Self {
            lever,
            direction: Vector2::new(phi.cos(), phi.sin()),
        }
    }
}

/// The motion of the foot at one instant (ground frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootMotion {
    /// Ankle joint centre, m.
    pub ankle: Vector2<f64>,
    /// Foot angle θ, rad.
    pub angle: f64,
    /// Angular acceleration α, rad/s².
    pub alpha: f64,
    /// Acceleration of the foot's COM, m/s².
    pub com_acceleration: Vector2<f64>,
}

/// The ground reaction on the foot at one instant (ground frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GroundReaction {
    /// Force F1 of the ground on the foot, N.
    pub force: Vector2<f64>,
    /// Centre of pressure, m.
    pub cop: Vector2<f64>,
    /// Free torque T of the ground about z at the CoP, N·m.
    pub torque: f64,
}

/// What the inverse dynamics finds at the ankle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AnkleLoads {
    /// Net muscle moment M on the foot, N·m (negative = plantarflexion).
    pub moment: f64,
    /// Force R of the shank on the foot, N.
    pub joint_force: Vector2<f64>,
    /// Moment arm of the tendon in use, m.
    pub lever_arm: f64,
    /// −M / r: the tendon force the moment asks for, N. Negative when the
    /// moment is dorsiflexing (another muscle carries it).
    pub tendon_demand: f64,
    /// Tendon force F_AT = max(0, −M/r), N.
    pub tendon_force: f64,
    /// Unit vector u along the tendon, from the heel up.
    pub tendon_direction: Vector2<f64>,
    /// Bone-on-bone force F2 = R − F_AT·u, N.
    pub contact_force: Vector2<f64>,
}

/// The foot's rotation by θ (its cosine and sine).
pub type Turn = UnitComplex<f64>;

/// Below this angle (rad) [`turn_by`] sums series instead of calling sin and cos.
const SMALL_ANGLE: f64 = 1.0 / 16.0;

/// The rotation by a small angle δ, as a step turns the foot through (ω·h): by
/// their Taylor series, whose first omitted terms (δ¹¹/11!, δ¹⁰/10!) are below
/// 3e-19 for |δ| ≤ 1/16 — under half an ulp of sin δ and cos δ. Larger angles
/// go to sin and cos.
pub fn turn_by(delta: f64) -> Turn {
    // (NaN and inf go this way too)
    if delta.abs() > SMALL_ANGLE || delta.is_nan() {
        return Turn::new(delta);
    }
    let d2 = delta * delta;
    // sin δ = δ(1 − δ²/3! + δ⁴/5! − δ⁶/7! + δ⁸/9!), cos δ = 1 − δ²/2! + … + δ⁸/8!
    let sin = delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))));
    let cos = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
    Turn::from_cos_sin_unchecked(cos, sin)
}

/// Newton–Euler for the foot (Eqns 4.4–4.6) and the tendon split (§2).
pub fn solve(
    foot: &FootSegment,
    tendon: &TendonLine,
    gravity: f64,
    motion: &FootMotion,
    ground: &GroundReaction,
) -> AnkleLoads {
    solve_turned(
        foot,
        tendon,
        gravity,
        motion,
        ground,
        &Turn::new(motion.angle),
    )
}

/// [`solve`] with the foot's rotation given: `rotation` must turn by
/// `motion.angle` (a caller that follows the angle along a step has it without
/// a sine and cosine; see [`turn_by`]).
pub fn solve_turned(
    foot: &FootSegment,
    tendon: &TendonLine,
    gravity: f64,
    motion: &FootMotion,
    ground: &GroundReaction,
    rotation: &Turn,
) -> AnkleLoads {
    let r_com = motion.ankle + rotation * foot.com;
    let m = foot.mass;
    // Rx = m·ax − F1x,  Ry = m·ay + m·g − F1y
    let joint_force = Vector2::new(
        m * motion.com_acceleration.x - ground.force.x,
        m * motion.com_acceleration.y + m * gravity - ground.force.y,
    );
    // M = I·α − (r_cop − r_com) × F1 − (r_ank − r_com) × R − T
    let moment = foot.inertia * motion.alpha
        - cross(ground.cop - r_com, ground.force)
        - cross(motion.ankle - r_com, joint_force)
        - ground.torque;
    let direction = rotation * tendon.direction;
    let lever_arm = match tendon.lever {
        LeverArm::Fixed(r) => r,
        LeverArm::Geometry { heel } => cross(rotation * heel, direction).abs(),
    };
    // A tendon line through the ankle has no lever and can carry no moment
    // (the FMU refuses such parameters before the inverse dynamics runs).
    let tendon_demand = if lever_arm > MIN_LEVER_ARM {
        -moment / lever_arm
    } else {
        0.0
    };
    let tendon_force = tendon_demand.max(0.0);
    AnkleLoads {
        moment,
        joint_force,
        lever_arm,
        tendon_demand,
        tendon_force,
        tendon_direction: direction,
        contact_force: joint_force - tendon_force * direction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_still_on_the_heel() {
        // A foot at rest, flat, loaded straight up under the ankle: the ground
        // force balances gravity, R carries the rest, and the moment is the
        // lever of the COM weight about the ankle.
        let foot = FootSegment {
            mass: 1.0,
            inertia: 0.01,
            com: Vector2::new(0.05, 0.0),
        };
        let tendon = TendonLine::new(LeverArm::Fixed(0.05), std::f64::consts::FRAC_PI_2);
        let ground = GroundReaction {
            force: Vector2::new(0.0, 700.0),
            cop: Vector2::new(0.0, -0.08),
            torque: 0.0,
        };
        let loads = solve(&foot, &tendon, 9.81, &FootMotion::default(), &ground);
        assert!((loads.joint_force - Vector2::new(0.0, 9.81 - 700.0)).norm() < 1e-12);
        // −(r_cop − r_com) × F = −(−0.05·700) = 35; −(r_ank − r_com) × R = 0.05·(9.81−700)
        let expected = 35.0 + 0.05 * (9.81 - 700.0);
        assert!((loads.moment - expected).abs() < 1e-12, "{}", loads.moment);
    }

    #[test]
    fn forefoot_push_off_loads_the_tendon() {
        let foot = FootSegment::winter(72.6, Vector2::new(0.13, -0.05));
        let tendon = TendonLine::new(
            LeverArm::Geometry {
                heel: Vector2::new(-0.0543, -0.0149),
            },
            std::f64::consts::FRAC_PI_2,
        );
        let ground = GroundReaction {
            force: Vector2::new(150.0, 800.0),
            cop: Vector2::new(0.12, -0.07),
            torque: 2.0,
        };
        let loads = solve(&foot, &tendon, 9.80665, &FootMotion::default(), &ground);
        assert!(
            loads.moment < -80.0,
            "push-off is plantarflexion: {}",
            loads.moment
        );
        assert!((loads.lever_arm - 0.0543).abs() < 1e-12);
        assert!((loads.tendon_force * loads.lever_arm + loads.moment).abs() < 1e-9);
        // the tendon pulls the heel up, so the bone-on-bone force presses the
        // shank down harder than R alone
        assert!(loads.contact_force.y < loads.joint_force.y);
    }

    #[test]
    fn small_turns_match_sine_and_cosine() {
        // against libm (to two ulps), and composed: turning by θ then δ is turning by θ + δ
        for k in -2000..=2000 {
            let delta = k as f64 * (SMALL_ANGLE / 2000.0);
            let t = turn_by(delta);
            assert!(
                (t.sin_angle() - delta.sin()).abs() <= 2.3e-16 * delta.abs(),
                "sin {delta}"
            );
            assert!(
                (t.cos_angle() - delta.cos()).abs() <= 2.3e-16,
                "cos {delta}"
            );
            let theta = 0.7 - delta;
            let composed = Turn::new(theta) * t;
            assert!((composed.cos_angle() - 0.7f64.cos()).abs() < 4e-16);
            assert!((composed.sin_angle() - 0.7f64.sin()).abs() < 4e-16);
        }
        // beyond the series' range, sin and cos themselves
        assert_eq!(turn_by(0.5), Turn::new(0.5));
        assert!(turn_by(f64::NAN).cos_angle().is_nan());
    }
}
