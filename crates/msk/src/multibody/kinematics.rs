//! Position, velocity and bias-acceleration kinematics.

use crate::ids::{BodyId, CoordinateId, JointId};
use crate::model::Model;
use crate::spatial::{Transform, rotation_about_axis};
use nalgebra::{Matrix3, Vector3};
use std::sync::atomic::{AtomicU64, Ordering};

/// Body and joint kinematics at one state (position, velocity and bias-acceleration stages).
///
/// All vectors are expressed in ground. Sized once by [`Kinematics::new`]; the kernels allocate nothing.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// Pose of each body in ground, by `BodyId`.
    pub X_GB: Vec<Transform>,
    /// Pose of each joint's parent frame F in ground, by `JointId`.
    pub X_GF: Vec<Transform>,
    /// Origin of each joint's child frame M in ground, by `JointId`, m.
    pub p_GMo: Vec<Vector3<f64>>,
    /// Angular-velocity Jacobian column of each coordinate (rad/s per unit u), in ground.
    pub H_w: Vec<Vector3<f64>>,
    /// Velocity of the owning joint's M origin per unit u (relative to F), in ground.
    pub H_v: Vec<Vector3<f64>>,
    /// The joint of each coordinate.
    pub joint_of: Vec<JointId>,
    /// Angular velocity of each body in ground, rad/s.
    pub w_GB: Vec<Vector3<f64>>,
    /// Velocity of each body origin in ground, m/s.
    pub v_GBo: Vec<Vector3<f64>>,
    /// Angular acceleration of each body with u̇ = 0 (velocity-product terms), rad/s².
    pub alpha_bias: Vec<Vector3<f64>>,
    /// Acceleration of each body origin with u̇ = 0, m/s².
    pub a_Bo_bias: Vec<Vector3<f64>>,
    // per-joint scratch for the velocity stage: relative angular and linear velocity in F
    w_FM_F: Vec<Vector3<f64>>,
    v_FM_F: Vec<Vector3<f64>>,
    // per-joint position-stage values kept for the bias accelerations
    p_FM_F: Vec<Vector3<f64>>,
    w_axes_F: Vec<[Vector3<f64>; 3]>,
    s_d1: Vec<[f64; 6]>,
    s_d2: Vec<[f64; 6]>,
    // reuse of the position stage (pure functions of unchanged inputs give the same bits)
    memo: PositionMemo,
}

/// What [`update_positions`] remembers to skip work whose inputs did not change: per joint the
/// axis arguments and values of the last call, each rotation axis's matrix, the joint
/// transform, and per body whether its pose changed in the current call.
#[derive(Clone, Debug)]
struct PositionMemo {
    /// Per joint: the memo holds this joint's values (false until it was computed once).
    valid: Vec<bool>,
    /// Per joint and axis: the argument of the axis function (bits), 0 without a coordinate.
    x_bits: Vec<[u64; 6]>,
    /// Per joint and axis: the axis value `s_k`.
    s: Vec<[f64; 6]>,
    /// Per joint: the three axis rotations `R_k = rotation_about_axis(s_k, axis_k)`.
    rot: Vec<[Matrix3<f64>; 3]>,
    /// Per joint: `X_FM`.
    X_FM: Vec<Transform>,
    /// Per joint: `X_BM⁻¹`.
    X_MB: Vec<Transform>,
    /// Per body: its pose was recomputed in the current call (ground never is).
    body_changed: Vec<bool>,
    /// Per body: a stamp that changes whenever its pose is recomputed, unique across all
    /// `Kinematics` (0 for ground, whose pose is always the identity).
    pose_stamp: Vec<u64>,
    /// Per body: a stamp that changes whenever its velocity and bias acceleration are
    /// recomputed and whenever its pose is (0 for ground: always at rest).
    vel_stamp: Vec<u64>,
    /// Per joint, for the velocity stage: the child's pose stamp, the parent's velocity stamp
    /// and the axis speeds (bits) of the last computation (`valid` once computed).
    vel_inputs: Vec<Option<(u64, u64, [u64; 6])>>,
}

/// Source of pose stamps.
static NEXT_POSE_STAMP: AtomicU64 = AtomicU64::new(1);

#[inline]
fn new_pose_stamp() -> u64 {
    NEXT_POSE_STAMP.fetch_add(1, Ordering::Relaxed)
}

impl Kinematics {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies.len();
        let nj = model.joints.len();
        let nq = model.nq();
        let mut joint_of = vec![JointId(0); nq];
        for (j, joint) in model.joints.iter().enumerate() {
            for c in &joint.coordinates {
                joint_of[c.index()] = JointId::from_index(j);
            }
        }
        let z = Vector3::zeros();
        Self {
            X_GB: vec![Transform::IDENTITY; nb],
            X_GF: vec![Transform::IDENTITY; nj],
            p_GMo: vec![z; nj],
            H_w: vec![z; nq],
            H_v: vec![z; nq],
            joint_of,
            w_GB: vec![z; nb],
            v_GBo: vec![z; nb],
            alpha_bias: vec![z; nb],
            a_Bo_bias: vec![z; nb],
            w_FM_F: vec![z; nj],
            v_FM_F: vec![z; nj],
            p_FM_F: vec![z; nj],
            w_axes_F: vec![[z; 3]; nj],
            s_d1: vec![[0.0; 6]; nj],
            s_d2: vec![[0.0; 6]; nj],
            memo: PositionMemo {
                valid: vec![false; nj],
                x_bits: vec![[0; 6]; nj],
                s: vec![[0.0; 6]; nj],
                rot: vec![[Matrix3::identity(); 3]; nj],
                X_FM: vec![Transform::IDENTITY; nj],
                X_MB: vec![Transform::IDENTITY; nj],
                body_changed: vec![true; nb],
                pose_stamp: (0..nb).map(|b| if b == 0 { 0 } else { new_pose_stamp() }).collect(),
                vel_stamp: (0..nb).map(|b| if b == 0 { 0 } else { new_pose_stamp() }).collect(),
                vel_inputs: vec![None; nj],
            },
        }
    }

    /// True if coordinate `c` moves body `b` (its joint is `b`'s or an ancestor's).
    #[inline]
    pub fn moves(&self, model: &Model, c: CoordinateId, mut b: BodyId) -> bool {
        let j = self.joint_of[c.index()];
        while let Some(pj) = model.bodies[b.index()].parent_joint {
            if pj == j {
                return true;
            }
            b = model.joints[pj.index()].parent_body;
        }
        false
    }

    /// Velocity Jacobian column of coordinate `c` for a point at `p_G` (ground) fixed on a body it moves.
    #[inline]
    pub fn point_column(&self, c: CoordinateId, p_G: &Vector3<f64>) -> Vector3<f64> {
        let j = self.joint_of[c.index()].index();
        self.H_v[c.index()] + self.H_w[c.index()].cross(&(p_G - self.p_GMo[j]))
    }

    /// A stamp of body `b`'s pose: equal stamps (from any `Kinematics`) mean the same pose,
    /// bit for bit, as long as the poses are only set by [`update_positions`].
    #[inline]
    pub(crate) fn pose_stamp(&self, b: BodyId) -> u64 {
        self.memo.pose_stamp.get(b.index()).copied().unwrap_or(u64::MAX)
    }

    /// A stamp of body `b`'s motion (pose, angular and origin velocity, bias accelerations):
    /// equal stamps mean the same values, bit for bit, as long as they are only set by
    /// [`update_positions`] and [`update_velocities`].
    #[inline]
    pub(crate) fn vel_stamp(&self, b: BodyId) -> u64 {
        self.memo.vel_stamp.get(b.index()).copied().unwrap_or(u64::MAX)
    }

    /// Velocity in ground of a point at `p_G` (ground coordinates) fixed on body `b`, m/s.
    #[inline]
    pub fn point_velocity(&self, b: BodyId, p_G: &Vector3<f64>) -> Vector3<f64> {
        let bi = b.index();
        self.v_GBo[bi] + self.w_GB[bi].cross(&(p_G - self.X_GB[bi].p))
    }
}

/// Position stage: body poses, joint frames and Jacobian columns from `q`.
///
/// Work whose inputs are bitwise unchanged since the previous call on the same `kin` is skipped
/// (a joint whose coordinates and parent pose are unchanged, an axis whose argument is
/// unchanged, e.g. the constant axes and locked coordinates): the results are the same bits as a
/// full recomputation. The model's joints must not change between calls on one `Kinematics`
/// (build a new one with [`Kinematics::new`] after editing them).
pub fn update_positions(model: &Model, q: &[f64], kin: &mut Kinematics) {
    kin.X_GB[0] = Transform::IDENTITY;
    kin.memo.body_changed[0] = false;
    for (j, joint) in model.joints.iter().enumerate() {
        let child = joint.child_body.index();
        let parent_changed = kin.memo.body_changed[joint.parent_body.index()];
        // the axis arguments
        let mut x = [0.0; 6];
        let mut x_bits = [0u64; 6];
        for k in 0..6 {
            x[k] = joint.axes[k].coordinate.map_or(0.0, |c| q[c.index()]);
            x_bits[k] = x[k].to_bits();
        }
        let valid = kin.memo.valid[j];
        let same_q = valid && x_bits == kin.memo.x_bits[j];
        if same_q && !parent_changed {
            // every output of this joint would come out the same
            kin.memo.body_changed[child] = false;
            continue;
        }
        kin.memo.body_changed[child] = true;
        kin.memo.pose_stamp[child] = new_pose_stamp();
        // the velocity stage of a moved body is stale: its stamp changes too
        kin.memo.vel_stamp[child] = new_pose_stamp();
        if !same_q {
            // axis values and derivatives (unchanged arguments keep their values)
            let mut s = kin.memo.s[j];
            let mut d1 = kin.s_d1[j];
            let mut d2 = kin.s_d2[j];
            for k in 0..6 {
                if valid && x_bits[k] == kin.memo.x_bits[j][k] {
                    continue;
                }
                let ax = &joint.axes[k];
                let v = ax.function.eval(x[k]);
                s[k] = v[0];
                if ax.coordinate.is_some() {
                    d1[k] = v[1];
                    d2[k] = v[2];
                } else {
                    d1[k] = 0.0;
                    d2[k] = 0.0;
                }
            }
            let mut rot = kin.memo.rot[j];
            for k in 0..3 {
                if !valid || s[k].to_bits() != kin.memo.s[j][k].to_bits() {
                    rot[k] = rotation_about_axis(s[k], &joint.axes[k].axis);
                }
            }
            let [R1, R2, R3] = rot;
            let R12 = R1 * R2;
            let R_FM: Matrix3<f64> = R12 * R3;
            let w_axes = [joint.axes[0].axis, R1 * joint.axes[1].axis, R12 * joint.axes[2].axis];
            let p_FM = joint.axes[3].axis * s[3] + joint.axes[4].axis * s[4] + joint.axes[5].axis * s[5];
            kin.memo.X_FM[j] = Transform::new(R_FM, p_FM);
            if !valid {
                kin.memo.X_MB[j] = joint.X_BM.inverse();
            }
            kin.memo.x_bits[j] = x_bits;
            kin.memo.s[j] = s;
            kin.memo.rot[j] = rot;
            kin.memo.valid[j] = true;
            kin.p_FM_F[j] = p_FM;
            kin.w_axes_F[j] = w_axes;
            kin.s_d1[j] = d1;
            kin.s_d2[j] = d2;
        }
        let X_FM = kin.memo.X_FM[j];
        let X_GP = kin.X_GB[joint.parent_body.index()];
        let X_GF = X_GP.compose(&joint.X_PF);
        let X_GM = X_GF.compose(&X_FM);
        kin.X_GB[child] = X_GM.compose(&kin.memo.X_MB[j]);
        kin.X_GF[j] = X_GF;
        kin.p_GMo[j] = X_GM.p;
        // Jacobian columns of this joint's coordinates
        let w_axes = kin.w_axes_F[j];
        let d1 = kin.s_d1[j];
        for &c in &joint.coordinates {
            let mut hw = Vector3::zeros();
            let mut hv = Vector3::zeros();
            for k in 0..6 {
                if joint.axes[k].coordinate == Some(c) {
                    if k < 3 {
                        hw += w_axes[k] * d1[k];
                    } else {
                        hv += joint.axes[k].axis * d1[k];
                    }
                }
            }
            kin.H_w[c.index()] = X_GF.R * hw;
            kin.H_v[c.index()] = X_GF.R * hv;
        }
    }
}

/// Velocity stage: body angular and origin velocities, and the velocity-product (bias)
/// accelerations, from `u` (requires [`update_positions`] at the same q).
///
/// A joint whose inputs (its child's pose, its parent's velocity stage and its axis speeds) are
/// bitwise those of its previous computation is skipped: its outputs would be the same bits.
pub fn update_velocities(model: &Model, u: &[f64], kin: &mut Kinematics) {
    kin.w_GB[0] = Vector3::zeros();
    kin.v_GBo[0] = Vector3::zeros();
    kin.alpha_bias[0] = Vector3::zeros();
    kin.a_Bo_bias[0] = Vector3::zeros();
    for (j, joint) in model.joints.iter().enumerate() {
        let mut u_bits = [0u64; 6];
        for k in 0..6 {
            if let Some(c) = joint.axes[k].coordinate {
                u_bits[k] = u[c.index()].to_bits();
            }
        }
        let inputs =
            (kin.memo.pose_stamp[joint.child_body.index()], kin.memo.vel_stamp[joint.parent_body.index()], u_bits);
        if let Some((a, b, c)) = kin.memo.vel_inputs[j] {
            let mut diff = (a ^ inputs.0) | (b ^ inputs.1);
            for k in 0..6 {
                diff |= c[k] ^ inputs.2[k];
            }
            if diff == 0 {
                continue;
            }
        }
        kin.memo.vel_inputs[j] = Some(inputs);
        kin.memo.vel_stamp[joint.child_body.index()] = new_pose_stamp();
        let (d1, d2) = (kin.s_d1[j], kin.s_d2[j]);
        // rates of the six axis values
        let mut sdot = [0.0; 6];
        let mut sddot_bias = [0.0; 6];
        for k in 0..6 {
            if let Some(c) = joint.axes[k].coordinate {
                let uc = u[c.index()];
                sdot[k] = d1[k] * uc;
                sddot_bias[k] = d2[k] * uc * uc;
            }
        }
        let w_axes = kin.w_axes_F[j];
        let w1 = w_axes[0] * sdot[0];
        let w12 = w1 + w_axes[1] * sdot[1];
        let w_FM = w12 + w_axes[2] * sdot[2];
        let v_FM = joint.axes[3].axis * sdot[3] + joint.axes[4].axis * sdot[4] + joint.axes[5].axis * sdot[5];
        // relative accelerations with u̇ = 0, in F
        let wdot_FM = w_axes[0] * sddot_bias[0]
            + w_axes[1] * sddot_bias[1]
            + w_axes[2] * sddot_bias[2]
            + w1.cross(&w_axes[1]) * sdot[1]
            + w12.cross(&w_axes[2]) * sdot[2];
        let a_FM = joint.axes[3].axis * sddot_bias[3]
            + joint.axes[4].axis * sddot_bias[4]
            + joint.axes[5].axis * sddot_bias[5];
        kin.w_FM_F[j] = w_FM;
        kin.v_FM_F[j] = v_FM;

        let p = joint.parent_body.index();
        let b = joint.child_body.index();
        let R_GF = kin.X_GF[j].R;
        let (w_P, v_Po, al_P, a_Po) = (kin.w_GB[p], kin.v_GBo[p], kin.alpha_bias[p], kin.a_Bo_bias[p]);
        let p_Po = kin.X_GB[p].p;
        let p_Fo = kin.X_GF[j].p;
        let p_Mo = kin.p_GMo[j];
        let p_Bo = kin.X_GB[b].p;
        let w_FM_G = R_GF * w_FM;
        let v_FM_G = R_GF * v_FM;
        // velocities
        let w_B = w_P + w_FM_G;
        let r_PF = p_Fo - p_Po;
        let r_FM = p_Mo - p_Fo;
        let r_MB = p_Bo - p_Mo;
        let v_Fo = v_Po + w_P.cross(&r_PF);
        let v_Mo = v_Fo + w_P.cross(&r_FM) + v_FM_G;
        let v_Bo = v_Mo + w_B.cross(&r_MB);
        // bias accelerations
        let al_B = al_P + w_P.cross(&w_FM_G) + R_GF * wdot_FM;
        let a_Fo = a_Po + al_P.cross(&r_PF) + w_P.cross(&w_P.cross(&r_PF));
        let a_Mo = a_Fo + al_P.cross(&r_FM) + w_P.cross(&w_P.cross(&r_FM)) + 2.0 * w_P.cross(&v_FM_G) + R_GF * a_FM;
        let a_Bo = a_Mo + al_B.cross(&r_MB) + w_B.cross(&w_B.cross(&r_MB));
        kin.w_GB[b] = w_B;
        kin.v_GBo[b] = v_Bo;
        kin.alpha_bias[b] = al_B;
        kin.a_Bo_bias[b] = a_Bo;
    }
}
