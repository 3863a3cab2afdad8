//! Multibody kinematics and dynamics of function-based mobilizer trees (multibody.md).
//!
//! Every joint is a Simbody `MobilizedBody::FunctionBased`: six transform axes whose values are
//! 1-D functions of the joint's coordinates, with `q̇ = u`. Kinematics are computed joint by joint
//! in tree order; the Jacobian column of coordinate `c` is kept as the pair (`H_w[c]`, `H_v[c]`):
//! the angular velocity and the velocity of the joint's M-frame origin per unit `u_c`, in ground.
//! A point `p` outboard of that joint then moves with `H_v[c] + H_w[c] × (p - p_GMo[joint])`.
//! Dynamics use the composite form `M(q) u̇ = τ_app + Σ_b J_bᵀ (F_b - Φ_b a_b,bias) - gyroscopic`
//! (equivalent to the articulated-body algorithm; Sherman, Seth & Delp 2011,
//! doi:10.1016/j.piutam.2011.04.023), solved with a Cholesky factorisation over the unlocked
//! coordinates.
#![allow(non_snake_case)]

mod dynamics;
mod kinematics;

pub use dynamics::*;
pub use kinematics::*;
