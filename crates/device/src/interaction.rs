//! Strap interaction forces: what the cables press into the straps (`paper-platform.md` §4).
//!
//! Each cable's tension acts on its forearm anchor along the unit vector from the forearm anchor
//! toward the arm anchor, and equally and oppositely on its arm anchor. A strap's force is the sum
//! over both cables, expressed in the strap body's frame (arm26: +x anterior, +y proximal along the
//! segment): normal = x component (perpendicular to the segment), shear = y component (along it).
//! Sambhav et al. 2022 (doi:10.3389/frobt.2022.768841) report the forearm strap's.

use crate::allocation::CableTensions;
use crate::suit::Exosuit;
use exo_msk::multibody::Kinematics;
use nalgebra::Vector3;

/// The cable force on the forearm strap at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrapForces {
    /// Sum of the cable forces on the forearm anchors, in the forearm body frame, N.
    pub force_in_forearm_n: Vector3<f64>,
    /// The same force in ground, N.
    pub force_in_ground_n: Vector3<f64>,
    /// Normal component: x of `force_in_forearm_n` (perpendicular to the forearm, + anterior), N.
    pub normal_n: f64,
    /// Shear component: y of `force_in_forearm_n` (along the forearm, + proximal), N.
    pub shear_n: f64,
}

/// The cable force on the arm (upper-arm) strap at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmStrapForces {
    /// Sum of the cable forces on the arm anchors, in the arm body frame, N.
    pub force_in_arm_n: Vector3<f64>,
    /// The same force in ground, N.
    pub force_in_ground_n: Vector3<f64>,
    /// Normal component: x of `force_in_arm_n` (perpendicular to the arm, + anterior), N.
    pub normal_n: f64,
    /// Shear component: y of `force_in_arm_n` (along the arm, + proximal), N.
    pub shear_n: f64,
}

/// Sum over the cables of tension × unit vector from the forearm anchor toward the arm anchor, in ground, N.
fn force_on_forearm_in_ground_n(kin: &Kinematics, suit: &Exosuit, tensions: &CableTensions) -> Vector3<f64> {
    let g1 = suit.geometry(kin, &suit.flexor);
    let g2 = suit.geometry(kin, &suit.extensor);
    g1.unit_forearm_to_arm_in_ground * tensions.flexor_n + g2.unit_forearm_to_arm_in_ground * tensions.extensor_n
}

/// The cable force on the forearm strap at the pose in `kin` (position stage done) with these tensions.
pub fn strap_forces(kin: &Kinematics, suit: &Exosuit, tensions: &CableTensions) -> StrapForces {
    let f_g = force_on_forearm_in_ground_n(kin, suit, tensions);
    let f_b = kin.X_GB[suit.forearm_body.index()].R.tr_mul(&f_g);
    StrapForces { force_in_forearm_n: f_b, force_in_ground_n: f_g, normal_n: f_b.x, shear_n: f_b.y }
}

/// The cable force on the arm strap at the pose in `kin` (position stage done) with these
/// tensions: the opposite of the forearm strap's force, expressed in the arm body frame.
pub fn arm_strap_forces(kin: &Kinematics, suit: &Exosuit, tensions: &CableTensions) -> ArmStrapForces {
    let f_g = -force_on_forearm_in_ground_n(kin, suit, tensions);
    let f_b = kin.X_GB[suit.arm_body.index()].R.tr_mul(&f_g);
    ArmStrapForces { force_in_arm_n: f_b, force_in_ground_n: f_g, normal_n: f_b.x, shear_n: f_b.y }
}
