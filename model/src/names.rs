//! The names of the model's quantities as the Achilles FMU's variable table
//! spells them (`tendon.k1`, `grf.x`, …), for the ones code outside the table
//! names: the table (`achilles/table`) declares its variables with these
//! constants, and `harness fit`, which loads the FMU through its C ABI and
//! does not link the FMU crate, reads and writes the same variables by them.
//! So each name is written once.
//!
//! They live here, in the physics crate, rather than in the FMU crate because
//! the harness already depends on achilles-model and not on the FMU (whose
//! generated constants it cannot link); the names are those of the model's
//! quantities (docs/model.md), which the drives ([`crate::drive`]) and the
//! stepper's messages already use. The FMU's build script, which includes the
//! table, has achilles-model as a build-dependency for them. A constant is
//! the name's upper snake case, as the table's generated slot constants are
//! (`tendon.forceIn` → `TENDON_FORCE_IN`).

// ---- parameters ----
pub const DRIVE: &str = "drive";
pub const PRESET: &str = "preset";
pub const MUSCLE_B: &str = "muscle.b";
pub const MUSCLE_K2: &str = "muscle.k2";
pub const MUSCLE_REST_LENGTH: &str = "muscle.restLength";
pub const TENDON_K1: &str = "tendon.k1";
pub const TENDON_ALPHA: &str = "tendon.alpha";
pub const TENDON_REST_LENGTH: &str = "tendon.restLength";
pub const TENDON_MOMENT_ARM: &str = "tendon.momentArm";
pub const MTU_GEOMETRY: &str = "mtu.geometry";
pub const MUSCLE_ACTIVE_FORCE_SOURCE: &str = "muscle.activeForceSource";
pub const MUSCLE_MAX_FORCE: &str = "muscle.maxForce";
pub const MUSCLE_ACTIVATION_TIME: &str = "muscle.activationTime";
pub const MUSCLE_DEACTIVATION_TIME: &str = "muscle.deactivationTime";
pub const MUSCLE_ACTIVATION_DYNAMICS: &str = "muscle.activationDynamics";
pub const MUSCLE_MINIMUM_ACTIVATION: &str = "muscle.minimumActivation";

// ---- inputs ----
pub const TENDON_FORCE_IN: &str = "tendon.forceIn";
pub const MTU_LENGTH_CHANGE: &str = "mtu.lengthChange";
pub const ANKLE_ANGLE: &str = "ankle.angle";
pub const KNEE_ANGLE: &str = "knee.angle";
pub const MUSCLE_ACTIVE_FORCE: &str = "muscle.activeForce";
pub const MUSCLE_EXCITATION: &str = "muscle.excitation";
pub const GRF_X: &str = "grf.x";
pub const GRF_Y: &str = "grf.y";
pub const COP_X: &str = "cop.x";
pub const COP_Y: &str = "cop.y";
pub const GRF_TORQUE: &str = "grf.torque";
pub const ANKLE_X: &str = "ankle.x";
pub const ANKLE_Y: &str = "ankle.y";
pub const FOOT_ANGLE: &str = "foot.angle";
pub const FOOT_OMEGA: &str = "foot.omega";
pub const FOOT_ALPHA: &str = "foot.alpha";
pub const FOOT_COM_AX: &str = "foot.com.ax";
pub const FOOT_COM_AY: &str = "foot.com.ay";

// ---- outputs ----
pub const TENDON_FORCE: &str = "tendon.force";
pub const MTU_DISPLACEMENT: &str = "mtu.displacement";
pub const MUSCLE_ELONGATION: &str = "muscle.elongation";
pub const TENDON_ELONGATION: &str = "tendon.elongation";
pub const TENDON_STRAIN: &str = "tendon.strain";
pub const TENDON_ANKLE_MOMENT: &str = "tendon.ankleMoment";

/// The inputs the foot's inverse dynamics computes the ankle moment from
/// (§2). `foot.omega` is not one: the moment needs only the COM
/// acceleration ([`INVERSE_DYNAMICS_INPUTS`] adds it).
pub const INVERSE_DYNAMICS: [&str; 11] = [
    GRF_X,
    GRF_Y,
    COP_X,
    COP_Y,
    GRF_TORQUE,
    ANKLE_X,
    ANKLE_Y,
    FOOT_ANGLE,
    FOOT_ALPHA,
    FOOT_COM_AX,
    FOOT_COM_AY,
];

/// The inputs of the inverse-dynamics drive: [`INVERSE_DYNAMICS`] and
/// `foot.omega` (after `foot.angle`, as the foot's motion goes: angle, ω, α),
/// which the moment does not need but which comes with the foot's motion in a
/// recording, and is used or refused with it.
pub const INVERSE_DYNAMICS_INPUTS: [&str; 12] = insert(INVERSE_DYNAMICS, 8, FOOT_OMEGA);

/// `a` with `x` inserted at index `at` (`C` = `A + 1`, checked when the
/// constant is evaluated).
const fn insert<const A: usize, const C: usize>(
    a: [&'static str; A],
    at: usize,
    x: &'static str,
) -> [&'static str; C] {
    assert!(A + 1 == C && at <= A, "insert: C must be A + 1");
    let mut out = [x; C];
    let mut i = 0;
    while i < A {
        out[if i < at { i } else { i + 1 }] = a[i];
        i += 1;
    }
    out
}

/// `a` then `b` (`C` = `A + B`, checked when the constant is evaluated).
pub const fn concat<const A: usize, const B: usize, const C: usize>(
    a: [&'static str; A],
    b: [&'static str; B],
) -> [&'static str; C] {
    assert!(A + B == C, "concat: C must be A + B");
    let mut out = [""; C];
    let mut i = 0;
    while i < A {
        out[i] = a[i];
        i += 1;
    }
    while i < C {
        out[i] = b[i - A];
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drive's list is the moment's with `foot.omega` after `foot.angle`
    /// (the order `drive = auto` names the inputs given in).
    #[test]
    fn the_drive_reads_the_moments_inputs_and_the_foots_angular_velocity() {
        assert_eq!(
            INVERSE_DYNAMICS_INPUTS,
            [
                "grf.x",
                "grf.y",
                "cop.x",
                "cop.y",
                "grf.torque",
                "ankle.x",
                "ankle.y",
                "foot.angle",
                "foot.omega",
                "foot.alpha",
                "foot.com.ax",
                "foot.com.ay",
            ]
        );
        assert_eq!(
            concat([TENDON_K1], [MUSCLE_B, MUSCLE_K2]),
            ["tendon.k1", "muscle.b", "muscle.k2"]
        );
    }
}
