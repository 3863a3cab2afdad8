//! Joint reaction loads (OpenSim JointReaction, joint-reaction.md; Steele et al. 2012,
//! Gait Posture 35:556, doi:10.1016/j.gaitpost.2011.11.023): the force and moment each joint's
//! mobilizer transmits to its child body, at the child joint frame origin, in ground and in the
//! child frame. Newton-Euler from the leaves in: the load on body B through its inboard joint is
//! the momentum rate of B's subtree minus every load applied to that subtree, so it includes the
//! joint's own mobility forces.
#![allow(non_snake_case)]

use exo_msk::model::Model;
use exo_msk::multibody::{BodyForce, Kinematics, body_accelerations};
use nalgebra::Vector3;

/// The reaction of one joint on its child body.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointReaction {
    /// Force on the child, N, in ground.
    pub force_in_ground_n: Vector3<f64>,
    /// Moment on the child about the child joint frame origin, N m, in ground.
    pub moment_in_ground_n_m: Vector3<f64>,
    /// Child joint frame origin, m, in ground.
    pub point_in_ground_m: Vector3<f64>,
    /// Force on the child, N, in the child joint frame.
    pub force_in_child_n: Vector3<f64>,
    /// Moment on the child, N m, in the child joint frame.
    pub moment_in_child_n_m: Vector3<f64>,
    /// The child joint frame origin in the child joint frame (zero), m.
    pub point_in_child_m: Vector3<f64>,
}

/// Buffers for [`joint_reactions`].
#[derive(Clone, Debug)]
pub struct ReactionScratch {
    alpha: Vec<Vector3<f64>>,
    a_Bo: Vec<Vector3<f64>>,
    // per body: (moment about ground origin, force) the inboard joint applies
    load: Vec<(Vector3<f64>, Vector3<f64>)>,
}

impl ReactionScratch {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.bodies.len();
        Self {
            alpha: vec![Vector3::zeros(); n],
            a_Bo: vec![Vector3::zeros(); n],
            load: vec![(Vector3::zeros(), Vector3::zeros()); n],
        }
    }
}

/// Reaction of every joint on its child (`out` by `JointId`), from the kinematics at the
/// velocity stage, the accelerations `udot` and every applied body force (gravity, muscle and
/// cable point forces; about each body's origin, in ground).
pub fn joint_reactions(
    model: &Model,
    kin: &Kinematics,
    udot: &[f64],
    applied: &[BodyForce],
    scratch: &mut ReactionScratch,
    out: &mut [JointReaction],
) {
    body_accelerations(model, kin, udot, &mut scratch.alpha, &mut scratch.a_Bo);
    // momentum rate minus applied loads of each body, as (moment about ground origin, force)
    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let X = &kin.X_GB[b];
        let R = X.R;
        let r_c = R * body.com_in_body_m;
        let p_com = X.p + r_c;
        let w = kin.w_GB[b];
        let al = scratch.alpha[b];
        let a_com = scratch.a_Bo[b] + al.cross(&r_c) + w.cross(&w.cross(&r_c));
        let I = R * body.inertia_about_com_kg_m2 * R.transpose();
        let f = a_com * body.mass_kg - applied[b].force;
        let n_com = I * al + w.cross(&(I * w));
        // applied moment about the origin -> about ground origin
        let m = n_com + p_com.cross(&(a_com * body.mass_kg)) - (applied[b].moment + X.p.cross(&applied[b].force));
        scratch.load[b] = (m, f);
    }
    scratch.load[0] = (Vector3::zeros(), Vector3::zeros());
    // leaves first: a child's inboard load acts back on its parent
    for j in (0..model.joints.len()).rev() {
        let joint = &model.joints[j];
        let (m, f) = scratch.load[joint.child_body.index()];
        let p = joint.parent_body.index();
        if p != 0 {
            scratch.load[p].0 += m;
            scratch.load[p].1 += f;
        }
        let X_GM = kin.X_GB[joint.child_body.index()].compose(&joint.X_BM);
        let p_M = X_GM.p;
        let moment_M = m - p_M.cross(&f);
        out[j] = JointReaction {
            force_in_ground_n: f,
            moment_in_ground_n_m: moment_M,
            point_in_ground_m: p_M,
            force_in_child_n: X_GM.R.tr_mul(&f),
            moment_in_child_n_m: X_GM.R.tr_mul(&moment_M),
            point_in_child_m: Vector3::zeros(),
        };
    }
}
