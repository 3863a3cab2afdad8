//! Rigid transforms and rotations, with the monogram names of Drake and Simbody.
//!
//! Glossary: `X_AB` is the pose of frame B in frame A (rotation `R_AB`, translation `p_AoBo_A`), so a
//! point with coordinates `p_B` in B has coordinates `X_AB * p_B` in A. `w_GB` is the angular velocity
//! of B in ground G, expressed in G. Everything is SI: metres, radians, seconds.
#![allow(non_snake_case)]

use nalgebra::{Matrix3, Vector3};

/// A rigid transform `X_AB`: rotation `R` (columns are B's axes in A) and translation `p` (B's
/// origin in A, metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation matrix `R_AB`.
    pub R: Matrix3<f64>,
    /// Translation `p_AoBo_A`, metres.
    pub p: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity transform.
    pub const IDENTITY: Transform =
        Transform { R: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), p: Vector3::new(0.0, 0.0, 0.0) };

    /// A transform from a rotation and a translation.
    pub fn new(R: Matrix3<f64>, p: Vector3<f64>) -> Self {
        Self { R, p }
    }

    /// OpenSim's offset-frame convention: body-fixed X-Y-Z angles (radians) and a translation (m).
    pub fn from_xyz_angles(angles_rad: [f64; 3], translation_m: [f64; 3]) -> Self {
        Self { R: body_fixed_xyz(angles_rad), p: Vector3::from(translation_m) }
    }

    /// `X_AC = X_AB * X_BC`.
    #[inline]
    pub fn compose(&self, X_BC: &Transform) -> Transform {
        Transform { R: self.R * X_BC.R, p: self.p + self.R * X_BC.p }
    }

    /// `X_BA` from `X_AB`.
    #[inline]
    pub fn inverse(&self) -> Transform {
        let Rt = self.R.transpose();
        Transform { R: Rt, p: -(Rt * self.p) }
    }

    /// A point's coordinates in A from its coordinates in B.
    #[inline]
    pub fn apply(&self, p_B: &Vector3<f64>) -> Vector3<f64> {
        self.p + self.R * p_B
    }

    /// A point's coordinates in B from its coordinates in A.
    #[inline]
    pub fn apply_inverse(&self, p_A: &Vector3<f64>) -> Vector3<f64> {
        self.R.tr_mul(&(p_A - self.p))
    }
}

/// Rotation by `angle_rad` about the unit axis `a` (right-hand rule):
/// `R = I cos θ + (1 - cos θ) a aᵀ + sin θ [a]×`, as Simbody builds it.
#[inline]
pub fn rotation_about_axis(angle_rad: f64, a: &Vector3<f64>) -> Matrix3<f64> {
    let (s, c) = angle_rad.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (a.x, a.y, a.z);
    Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    )
}

/// Body-fixed X-Y-Z rotation `R = Rx(a)·Ry(b)·Rz(c)` (OpenSim's `orientation` and
/// `xyz_body_rotation` convention), angles in radians.
pub fn body_fixed_xyz(angles_rad: [f64; 3]) -> Matrix3<f64> {
    let rx = rotation_about_axis(angles_rad[0], &Vector3::x());
    let ry = rotation_about_axis(angles_rad[1], &Vector3::y());
    let rz = rotation_about_axis(angles_rad[2], &Vector3::z());
    rx * ry * rz
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_inverse_is_identity() {
        let x = Transform::from_xyz_angles([0.3, -1.2, 2.0], [0.1, -0.2, 0.3]);
        let i = x.compose(&x.inverse());
        assert!((i.R - Matrix3::identity()).norm() < 1e-15);
        assert!(i.p.norm() < 1e-15);
        let p = Vector3::new(0.5, 0.25, -1.0);
        assert!((x.apply_inverse(&x.apply(&p)) - p).norm() < 1e-15);
    }

    #[test]
    fn axis_rotation_matches_right_hand_rule() {
        let r = rotation_about_axis(std::f64::consts::FRAC_PI_2, &Vector3::z());
        assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
    }
}
