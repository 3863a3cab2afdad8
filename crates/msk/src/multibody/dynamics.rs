//! Mass matrix, forward and inverse dynamics, and the mapping of body forces to generalised forces.

use super::Kinematics;
use crate::ids::{BodyId, CoordinateId};
use crate::linalg::{cholesky_factor, cholesky_solve};
use crate::model::Model;
use nalgebra::{Matrix3, Vector3};

/// A force applied to a body: a force (N) and the moment about the body's ORIGIN (N m), both in ground.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyForce {
    /// Force, N, in ground.
    pub force: Vector3<f64>,
    /// Moment about the body origin, N m, in ground.
    pub moment: Vector3<f64>,
}

impl BodyForce {
    /// Add force `f` (N, ground) acting at the point `p_G` (ground) of a body whose origin is at `p_Bo`.
    #[inline]
    pub fn add_at_point(&mut self, f: &Vector3<f64>, p_G: &Vector3<f64>, p_Bo: &Vector3<f64>) {
        self.force += f;
        self.moment += (p_G - p_Bo).cross(f);
    }
}

/// Generalised forces `out[c] = Σ_b J_bᵀ F_b` of body forces (indexed by `BodyId`; ground's entry
/// is ignored). `out` is overwritten.
pub fn generalized_forces(model: &Model, kin: &Kinematics, forces: &[BodyForce], out: &mut [f64]) {
    out.iter_mut().for_each(|x| *x = 0.0);
    for b in 1..model.bodies.len() {
        let f = &forces[b];
        if f.force == Vector3::zeros() && f.moment == Vector3::zeros() {
            continue;
        }
        let p_Bo = kin.X_GB[b].p;
        // walk up the tree: every joint on the way moves this body
        let mut body = BodyId::from_index(b);
        while let Some(j) = model.bodies[body.index()].parent_joint {
            let joint = &model.joints[j.index()];
            let r = p_Bo - kin.p_GMo[j.index()];
            let m_at_M = f.moment + r.cross(&f.force);
            for &c in &joint.coordinates {
                out[c.index()] += kin.H_v[c.index()].dot(&f.force) + kin.H_w[c.index()].dot(&m_at_M);
            }
            body = joint.parent_body;
        }
    }
}

/// Preallocated buffers of the dynamics kernels.
#[derive(Clone, Debug)]
pub struct DynamicsScratch {
    /// Mass matrix of all coordinates, row-major nq × nq.
    pub mass_matrix: Vec<f64>,
    /// Right-hand side of all coordinates.
    pub rhs: Vec<f64>,
    free: Vec<usize>,
    factor: Vec<f64>,
    lower: Vec<f64>,
    y: Vec<f64>,
    col_v: Vec<Vector3<f64>>,
    col_w: Vec<Vector3<f64>>,
    col_index: Vec<usize>,
}

impl DynamicsScratch {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nq();
        Self {
            mass_matrix: vec![0.0; n * n],
            rhs: vec![0.0; n],
            free: Vec::with_capacity(n),
            factor: vec![0.0; n * n],
            lower: vec![0.0; n * n],
            y: vec![0.0; n],
            col_v: Vec::with_capacity(n),
            col_w: Vec::with_capacity(n),
            col_index: Vec::with_capacity(n),
        }
    }
}

/// Central inertia of body `b` in ground axes.
#[inline]
fn inertia_in_ground(model: &Model, kin: &Kinematics, b: usize) -> Matrix3<f64> {
    let R = kin.X_GB[b].R;
    R * model.bodies[b].inertia_about_com_kg_m2 * R.transpose()
}

/// Gravity on every body, as body forces (overwrites `forces`).
pub fn gravity_forces(model: &Model, kin: &Kinematics, forces: &mut [BodyForce]) {
    forces[0] = BodyForce::default();
    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let f = model.gravity * body.mass_kg;
        let r = kin.X_GB[b].R * body.com_in_body_m;
        forces[b] = BodyForce { force: f, moment: r.cross(&f) };
    }
}

/// Fills `scratch.mass_matrix` (all coordinates) and `scratch.rhs` = τ_app + Σ_b J_bᵀ(F_b - bias
/// inertial forces), so that `M u̇ = rhs`. `applied_body` holds every applied body force (gravity
/// included); `applied_mobility` the applied generalised forces.
pub fn mass_matrix_and_rhs(
    model: &Model,
    kin: &Kinematics,
    applied_body: &[BodyForce],
    applied_mobility: &[f64],
    scratch: &mut DynamicsScratch,
) {
    let n = model.nq();
    scratch.mass_matrix.iter_mut().for_each(|x| *x = 0.0);
    scratch.rhs.copy_from_slice(&applied_mobility[..n]);
    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let X = &kin.X_GB[b];
        let p_com = X.apply(&body.com_in_body_m);
        let I = inertia_in_ground(model, kin, b);
        let w = kin.w_GB[b];
        let r_c = p_com - X.p;
        // bias accelerations of the COM
        let al = kin.alpha_bias[b];
        let a_com = kin.a_Bo_bias[b] + al.cross(&r_c) + w.cross(&w.cross(&r_c));
        // net applied force and moment about the COM, minus bias inertial terms
        let F = applied_body[b].force - a_com * body.mass_kg;
        let N = applied_body[b].moment - r_c.cross(&applied_body[b].force) - I * al - w.cross(&(I * w));
        // Jacobian columns of this body's COM
        let (col_v, col_w, idx) = (&mut scratch.col_v, &mut scratch.col_w, &mut scratch.col_index);
        col_v.clear();
        col_w.clear();
        idx.clear();
        let mut cur = BodyId::from_index(b);
        while let Some(j) = model.bodies[cur.index()].parent_joint {
            let joint = &model.joints[j.index()];
            for &c in &joint.coordinates {
                col_w.push(kin.H_w[c.index()]);
                col_v.push(kin.H_v[c.index()] + kin.H_w[c.index()].cross(&(p_com - kin.p_GMo[j.index()])));
                idx.push(c.index());
            }
            cur = joint.parent_body;
        }
        let m = idx.len();
        for a in 0..m {
            scratch.rhs[idx[a]] += col_v[a].dot(&F) + col_w[a].dot(&N);
            let Iw = I * col_w[a];
            for c in 0..m {
                scratch.mass_matrix[idx[a] * n + idx[c]] += body.mass_kg * col_v[a].dot(&col_v[c]) + col_w[c].dot(&Iw);
            }
        }
    }
}

/// Why the accelerations could not be solved for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DynamicsError {
    /// The mass matrix of the unlocked coordinates is not positive definite (a massless chain).
    #[error("the mass matrix of the unlocked coordinates is singular (coordinate {0} has no inertia)")]
    SingularMassMatrix(usize),
}

/// Solves `M_ff u̇_f = rhs_f` over the unlocked coordinates (locked ones get u̇ = 0) after
/// [`mass_matrix_and_rhs`]. Cholesky factorisation in the preallocated scratch.
pub fn solve_accelerations(
    model: &Model,
    scratch: &mut DynamicsScratch,
    udot: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.nq();
    scratch.free.clear();
    for (i, c) in model.coordinates.iter().enumerate() {
        udot[i] = 0.0;
        if !c.locked {
            scratch.free.push(i);
        }
    }
    let nf = scratch.free.len();
    let (a, y) = (&mut scratch.factor, &mut scratch.y);
    for r in 0..nf {
        for c in 0..nf {
            a[r * nf + c] = scratch.mass_matrix[scratch.free[r] * n + scratch.free[c]];
        }
        y[r] = scratch.rhs[scratch.free[r]];
    }
    // M_ff = L Lᵀ, then forward and back substitution
    if !cholesky_factor(a, 0.0, nf, &mut scratch.lower) {
        let j = (0..nf).find(|&j| a[j * nf + j].is_nan() || a[j * nf + j] <= 0.0).unwrap_or(0);
        return Err(DynamicsError::SingularMassMatrix(scratch.free[j]));
    }
    cholesky_solve(&scratch.lower, nf, y);
    for r in 0..nf {
        udot[scratch.free[r]] = y[r];
    }
    Ok(())
}

/// Spatial acceleration of every body for given `udot`: angular acceleration and origin
/// acceleration in ground (requires the velocity stage).
pub fn body_accelerations(
    model: &Model,
    kin: &Kinematics,
    udot: &[f64],
    alpha: &mut [Vector3<f64>],
    a_Bo: &mut [Vector3<f64>],
) {
    alpha[0] = Vector3::zeros();
    a_Bo[0] = Vector3::zeros();
    for b in 1..model.bodies.len() {
        (alpha[b], a_Bo[b]) = body_acceleration(model, kin, udot, b);
    }
}

/// Angular acceleration and origin acceleration of body `b` (index ≥ 1) for `udot`, in ground:
/// the velocity-product terms plus every ancestor coordinate's Jacobian column times its `u̇`.
#[inline]
fn body_acceleration(model: &Model, kin: &Kinematics, udot: &[f64], b: usize) -> (Vector3<f64>, Vector3<f64>) {
    let p_Bo = kin.X_GB[b].p;
    let mut al = kin.alpha_bias[b];
    let mut a = kin.a_Bo_bias[b];
    let mut cur = BodyId::from_index(b);
    while let Some(j) = model.bodies[cur.index()].parent_joint {
        let joint = &model.joints[j.index()];
        for &c in &joint.coordinates {
            let ud = udot[c.index()];
            al += kin.H_w[c.index()] * ud;
            a += kin.point_column(c, &p_Bo) * ud;
        }
        cur = joint.parent_body;
    }
    (al, a)
}

/// Inverse dynamics (multibody.md §6): the generalised forces `tau` that, with the applied body
/// forces `applied_body` (gravity included) and mobility forces `applied_mobility`, produce `udot`:
/// `τ = M u̇ + C - τ_app`, ignoring constraints (locked coordinates get a value too: what would hold them).
pub fn inverse_dynamics(
    model: &Model,
    kin: &Kinematics,
    udot: &[f64],
    applied_body: &[BodyForce],
    applied_mobility: &[f64],
    inertial: &mut [BodyForce],
    tau: &mut [f64],
) {
    // inertial minus applied forces per body, as body forces about the origin
    inertial[0] = BodyForce::default();
    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let X = &kin.X_GB[b];
        let r_c = X.R * body.com_in_body_m;
        let I = inertia_in_ground(model, kin, b);
        let w = kin.w_GB[b];
        let (al, a) = body_acceleration(model, kin, udot, b);
        let a_com = a + al.cross(&r_c) + w.cross(&w.cross(&r_c));
        let f = a_com * body.mass_kg;
        let n_com = I * al + w.cross(&(I * w));
        inertial[b] =
            BodyForce { force: f - applied_body[b].force, moment: n_com + r_c.cross(&f) - applied_body[b].moment };
    }
    generalized_forces(model, kin, inertial, tau);
    for (t, m) in tau.iter_mut().zip(applied_mobility) {
        *t -= m;
    }
}

/// Kinetic energy of the model, J (requires the velocity stage).
pub fn kinetic_energy(model: &Model, kin: &Kinematics) -> f64 {
    let mut e = 0.0;
    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let X = &kin.X_GB[b];
        let r_c = X.R * body.com_in_body_m;
        let w = kin.w_GB[b];
        let v = kin.v_GBo[b] + w.cross(&r_c);
        let I = inertia_in_ground(model, kin, b);
        e += 0.5 * body.mass_kg * v.dot(&v) + 0.5 * w.dot(&(I * w));
    }
    e
}

/// Gravitational potential energy `-Σ m g·p_com`, J.
pub fn potential_energy(model: &Model, kin: &Kinematics) -> f64 {
    let mut e = 0.0;
    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let p = kin.X_GB[b].apply(&body.com_in_body_m);
        e -= body.mass_kg * model.gravity.dot(&p);
    }
    e
}

/// Whether coordinate `c` is free (not locked).
#[inline]
pub fn is_free(model: &Model, c: CoordinateId) -> bool {
    !model.coordinates[c.index()].locked
}
