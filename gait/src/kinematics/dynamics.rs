//! The planar Newton–Euler ankle moment of docs/model.md §2 (Eqns 4.4–4.7), as a
//! cross-check of the FMU's inverse dynamics and of the inputs given to it.

use super::{cross, rotate, FmuInputTable, Vector2};

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.80665;

/// Mass and moment of inertia of the foot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootInertia {
    /// Foot mass m, kg.
    pub mass_kg: f64,
    /// Moment of inertia about the COM (z), I_com, kg·m².
    pub inertia_kgm2: f64,
}

impl FootInertia {
    /// Winter's foot (docs/model.md §2): m = 0.0145 × body mass, radius of
    /// gyration 0.475·L about the COM, I_com = m·(0.475·L)², for segment
    /// length L (m, ankle centre to the toe marker) and body mass in kg —
    /// the FMU's `anthropometry = winter`.
    /// The COM at 0.50·L is [`ComOffset::AnkleToeMidpoint`](super::ComOffset).
    pub fn winter(body_mass_kg: f64, segment_length_m: f64) -> FootInertia {
        let mass_kg = 0.0145 * body_mass_kg;
        let radius = 0.475 * segment_length_m;
        FootInertia {
            mass_kg,
            inertia_kgm2: mass_kg * radius * radius,
        }
    }
}

/// Newton–Euler results per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct AnkleDynamics {
    /// Force of the shank on the foot at the ankle, x (Rx), N.
    pub joint_force_x: Vec<f64>,
    /// Force of the shank on the foot at the ankle, y (Ry), N.
    pub joint_force_y: Vec<f64>,
    /// Net muscle moment on the foot about the ankle, M (z), N·m; negative
    /// is plantarflexion (OpenSim's `ankle_angle_r_moment` sign).
    pub moment: Vec<f64>,
}

/// The planar Newton–Euler ankle moment for the inputs `table` (docs/model.md §2):
///
/// ```text
/// Rx = m·ax − Fx
/// Ry = m·ay + m·g − Fy
/// M  = I_com·α − (r_cop − r_com) × F − (r_ank − r_com) × R − T
/// ```
///
/// with r_com = r_ank + R(θ)·c_local (c_local = `table.foot.com_local`), a the
/// COM acceleration, F the GRF at the CoP, T the ground torque and g =
/// [`GRAVITY`].
pub fn ankle_moment(table: &FmuInputTable, foot: &FootInertia) -> AnkleDynamics {
    let (g, k) = (&table.ground, &table.foot);
    let (m, inertia) = (foot.mass_kg, foot.inertia_kgm2);
    let n = table.len();
    let mut out = AnkleDynamics {
        joint_force_x: Vec::with_capacity(n),
        joint_force_y: Vec::with_capacity(n),
        moment: Vec::with_capacity(n),
    };
    for i in 0..n {
        let ankle = Vector2::new(k.ankle_x[i], k.ankle_y[i]);
        let com = ankle + rotate(k.angle[i], k.com_local);
        let cop = Vector2::new(g.cop_x[i], g.cop_y[i]);
        let force = Vector2::new(g.fx[i], g.fy[i]);
        let joint = Vector2::new(
            m * k.com_ax[i] - force.x,
            m * k.com_ay[i] + m * GRAVITY - force.y,
        );
        let moment = inertia * k.alpha[i]
            - cross(cop - com, force)
            - cross(ankle - com, joint)
            - g.torque[i];
        out.joint_force_x.push(joint.x);
        out.joint_force_y.push(joint.y);
        out.moment.push(moment);
    }
    out
}
