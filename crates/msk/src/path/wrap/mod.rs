//! Wrap surfaces (cylinder, ellipsoid, sphere) as OpenSim 4.6 computes them.
//!
//! A muscle path is a polyline through its path points; where a straight segment would pass through
//! a bone or another structure, an *obstacle* (wrap surface) replaces the segment by two straight
//! pieces tangent to the surface plus an arc on it. This obstacle-set idea follows Garner & Pandy
//! 2000 (Comput Methods Biomech Biomed Engin 3:1, doi:10.1080/10255840008915251); the concrete
//! algorithms (and all their heuristics) are the ones of SIMM/OpenSim (Delp et al. 2007, IEEE TBME
//! 54:1940, doi:10.1109/TBME.2007.901024), reproduced branch by branch from
//! `shared/spec/geometry-path.md` §3-§6.
//!
//! Every function here is pure and allocation-free and works in the **wrap frame** W of the
//! surface (centre at the origin, cylinder axis along z). The caller transforms the two path points
//! from the wrap object's body frame B into W (`p_W = R_BWᵀ (p_B - t_BW)`, with
//! `R_BW = body_xyz_rotation(xyz_body_rotation)`) and the tangent points back.

mod cylinder;
mod ellipsoid;
mod geometry;
mod sphere;

use nalgebra::{Matrix3, Vector3};

pub use cylinder::wrap_cylinder;
pub use ellipsoid::wrap_ellipsoid;
pub use sphere::wrap_sphere;

/// Outcome of one wrap test, with OpenSim's integer values (`WrapObject::WrapAction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WrapCode {
    /// The segment does not touch the surface: no wrap points.
    NoWrap = 0,
    /// One of the two path points lies inside the surface: no wrap points.
    InsideRadius = 1,
    /// The segment wraps (constrained quadrant heuristics); competes with the other segments.
    Wrapped = 2,
    /// The segment passes through the surface: this wrap is taken without comparing segments.
    MandatoryWrap = 3,
}

/// The active side of a wrap surface (OpenSim `quadrant`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadrant {
    /// Constrained wrap-frame axis (0 = x, 1 = y, 2 = z), or `None` for `all` (unconstrained).
    pub axis: Option<usize>,
    /// Active side along `axis`: +1 or -1 (ignored when `axis` is `None`).
    pub sign: f64,
}

impl Quadrant {
    /// The unconstrained quadrant `all`.
    pub const ALL: Quadrant = Quadrant { axis: None, sign: 0.0 };

    /// A constrained quadrant: `axis` 0/1/2 for x/y/z and `positive` for the `+` side.
    pub fn constrained(axis: usize, positive: bool) -> Quadrant {
        Quadrant { axis: Some(axis.min(2)), sign: if positive { 1.0 } else { -1.0 } }
    }

    /// Parses an OpenSim quadrant name: `all`, `x`/`+x`, `-x`, and likewise for y and z
    /// (case-insensitive, surrounding whitespace ignored). `None` for anything else.
    pub fn from_name(name: &str) -> Option<Quadrant> {
        let n = name.trim().to_ascii_lowercase();
        let (positive, rest) = match n.strip_prefix('-') {
            Some(r) => (false, r),
            None => (true, n.strip_prefix('+').unwrap_or(&n)),
        };
        match rest {
            "all" if n == "all" => Some(Quadrant::ALL),
            "x" => Some(Quadrant::constrained(0, positive)),
            "y" => Some(Quadrant::constrained(1, positive)),
            "z" => Some(Quadrant::constrained(2, positive)),
            _ => None,
        }
    }

    /// The constrained axis and sign, or `None` when unconstrained.
    pub(crate) fn constraint(&self) -> Option<(usize, f64)> {
        match self.axis {
            Some(k) if self.sign != 0.0 => Some((k.min(2), if self.sign > 0.0 { 1.0 } else { -1.0 })),
            _ => None,
        }
    }
}

/// How WrapEllipsoid picks its wrapping plane (OpenSim `method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WrapMethod {
    /// Blend of Frans' most-parallel-axis plane and the fan method (OpenSim default).
    Hybrid,
    /// Plane through the closest surface point to the chord midpoint.
    Midpoint,
    /// Frans' most-parallel-axis plane only.
    Axial,
}

/// Result of one wrap computation, in the wrap frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapResult {
    /// What happened (see [`WrapCode`]).
    pub code: WrapCode,
    /// First tangent point (the one joined to `p1`), wrap frame, m. Zero unless `valid`.
    pub r1: Vector3<f64>,
    /// Second tangent point (joined to `p2`), wrap frame, m. Zero unless `valid`.
    pub r2: Vector3<f64>,
    /// Length of the path on the surface between `r1` and `r2`, m (frame invariant; a WrapSphere
    /// far-side wrap reports a negative value, as OpenSim does).
    pub wrap_path_length_m: f64,
    /// OpenSim's `aFlag`: the tangent points were computed (only then may they be used).
    pub valid: bool,
}

impl WrapResult {
    /// A result without tangent points carrying `code`.
    pub(crate) fn without_points(code: WrapCode) -> WrapResult {
        WrapResult { code, r1: Vector3::zeros(), r2: Vector3::zeros(), wrap_path_length_m: 0.0, valid: false }
    }

    /// Whether this result inserts wrap points into the path (`valid` and code wrapped/mandatory).
    pub fn wraps(&self) -> bool {
        self.valid && matches!(self.code, WrapCode::Wrapped | WrapCode::MandatoryWrap)
    }
}

/// Rotation matrix of a body-fixed X-Y-Z rotation sequence (Simbody `BodyRotationSequence`,
/// OpenSim `xyz_body_rotation`): `R = Rx(a)·Ry(b)·Rz(c)` for `angles = [a, b, c]` in rad.
/// `R` maps wrap-frame coordinates to body-frame coordinates.
pub fn body_xyz_rotation(angles: &[f64; 3]) -> Matrix3<f64> {
    let (s1, c1) = angles[0].sin_cos();
    let (s2, c2) = angles[1].sin_cos();
    let (s3, c3) = angles[2].sin_cos();
    // same products and order as Simbody's Rotation::setRotationFromThreeAnglesThreeAxes
    let s1s3 = s1 * s3;
    let s1c3 = s1 * c3;
    let c1s3 = c1 * s3;
    let c1c3 = c1 * c3;
    Matrix3::new(
        c2 * c3,
        -c2 * s3,
        s2,
        s2 * s1c3 + c1s3,
        -s2 * s1s3 + c1c3,
        -s1 * c2,
        -s2 * c1c3 + s1s3,
        s2 * c1s3 + s1c3,
        c1 * c2,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_xyz_rotation_is_product_of_elementary_rotations() {
        let a = [0.3, -1.1, 2.4];
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a[0]);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), a[1]);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), a[2]);
        let expected = (rx * ry * rz).into_inner();
        let got = body_xyz_rotation(&a);
        assert!((got - expected).abs().max() < 1e-15, "{got} vs {expected}");
    }

    #[test]
    fn quadrant_names() {
        assert_eq!(Quadrant::from_name("all"), Some(Quadrant::ALL));
        assert_eq!(Quadrant::from_name("-y"), Some(Quadrant::constrained(1, false)));
        assert_eq!(Quadrant::from_name("+z"), Some(Quadrant::constrained(2, true)));
        assert_eq!(Quadrant::from_name("x"), Some(Quadrant::constrained(0, true)));
        assert_eq!(Quadrant::from_name("-all"), None);
        assert_eq!(Quadrant::from_name("w"), None);
    }
}
