//! Small geometry helpers with OpenSim's `WrapMath` semantics (same operations in the same order,
//! so results agree to round-off).

use nalgebra::Vector3;

/// SimTK::Eps, the machine epsilon of f64.
pub(crate) const EPS: f64 = f64::EPSILON;
/// OpenSim's ROUNDOFF_ERROR used by EQUAL_WITHIN_ERROR.
pub(crate) const ROUNDOFF_ERROR: f64 = 2e-13;
/// WrapMath's LINE_EPSILON (IntersectLineSegPlane).
const LINE_EPSILON: f64 = 1e-5;

pub(crate) type V3 = Vector3<f64>;

/// Dot product summed in the order x, y, z.
#[inline]
pub(crate) fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product (SimTK `a % b`).
#[inline]
pub(crate) fn cross(a: &V3, b: &V3) -> V3 {
    V3::new(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
}

/// Euclidean norm.
#[inline]
pub(crate) fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}

/// Squared distance between two points.
#[inline]
pub(crate) fn dist_sq(a: &V3, b: &V3) -> f64 {
    let d = a - b;
    dot(&d, &d)
}

/// 0 < l < 1 (false for NaN).
#[inline]
pub(crate) fn in_unit_open(l: f64) -> bool {
    0.0 < l && l < 1.0
}

/// WrapMath::NormalizeOrZero: the unit vector and the magnitude; the zero vector if |v| < Eps.
#[inline]
pub(crate) fn normalize_or_zero(v: &V3) -> (V3, f64) {
    let mag = norm(v);
    if mag < EPS { (V3::zeros(), mag) } else { (V3::new(v[0] / mag, v[1] / mag, v[2] / mag), mag) }
}

/// Unit vector or zero (see [`normalize_or_zero`]).
#[inline]
pub(crate) fn unit(v: &V3) -> V3 {
    normalize_or_zero(v).0
}

/// OpenSim's DSIGN: 1 for v >= 0, else -1 (so NaN gives -1).
#[inline]
pub(crate) fn dsign(v: f64) -> f64 {
    if v >= 0.0 { 1.0 } else { -1.0 }
}

/// EQUAL_WITHIN_ERROR(a, b): |a - b| <= 2e-13.
#[inline]
pub(crate) fn equal_within_error(a: f64, b: f64) -> bool {
    (a - b).abs() <= ROUNDOFF_ERROR
}

/// WrapMath::GetClosestPointOnLineToPoint: projection of `pt` on the line through `line_pt` with
/// direction `dir` (normalised, or zero if |dir| < Eps); returns the point and its parameter.
#[inline]
pub(crate) fn projection(pt: &V3, line_pt: &V3, dir: &V3) -> (V3, f64) {
    let v1 = pt - line_pt;
    let v2 = unit(dir);
    let t = dot(&v1, &v2);
    (line_pt + v2 * t, t)
}

/// [`projection`] onto a line whose direction `dir` is already a unit vector that normalising
/// returns unchanged (e.g. a coordinate axis): the same operations without normalising it.
#[inline]
pub(crate) fn projection_along(pt: &V3, line_pt: &V3, dir: &V3) -> (V3, f64) {
    let v1 = pt - line_pt;
    let t = dot(&v1, dir);
    (line_pt + dir * t, t)
}

/// Result of [`intersect_lines`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct LineIntersection {
    /// Point of the first line closest to the second.
    pub p_int1: V3,
    /// Parameter of `p_int1` as a fraction of p1->p2.
    pub s: f64,
    /// Point of the second line closest to the first.
    pub p_int2: V3,
    /// Parameter of `p_int2` as a fraction of p3->p4.
    #[allow(dead_code)]
    pub t: f64,
}

/// Determinant of the 3x3 matrix with the given rows.
#[inline]
fn det3(r0: &V3, r1: &V3, r2: &V3) -> f64 {
    r0[0] * (r1[1] * r2[2] - r1[2] * r2[1]) - r0[1] * (r1[0] * r2[2] - r1[2] * r2[0])
        + r0[2] * (r1[0] * r2[1] - r1[1] * r2[0])
}

/// WrapMath::IntersectLines: closest points of the lines p1p2 and p3p4. `None` when the lines are
/// parallel (|v1 x v2|² within 2e-13 of 0), where OpenSim returns NaN parameters.
pub(crate) fn intersect_lines(p1: &V3, p2: &V3, p3: &V3, p4: &V3) -> Option<LineIntersection> {
    let (vec1, mag1) = normalize_or_zero(&(p2 - p1));
    let (vec2, mag2) = normalize_or_zero(&(p4 - p3));
    let c = cross(&vec1, &vec2);
    let denom = dot(&c, &c);
    if equal_within_error(denom, 0.0) {
        return None;
    }
    let d31 = p3 - p1;
    let t = det3(&d31, &vec1, &c) / denom;
    let p_int2 = p3 + vec2 * t;
    let s = det3(&d31, &vec2, &c) / denom;
    let p_int1 = p1 + vec1 * s;
    Some(LineIntersection { p_int1, s: s / mag1, p_int2, t: t / mag2 })
}

/// The point `p_int2` of [`intersect_lines`] alone (the same operations), `None` for
/// parallel lines.
pub(crate) fn intersect_lines_second(p1: &V3, p2: &V3, p3: &V3, p4: &V3) -> Option<V3> {
    let (vec1, _) = normalize_or_zero(&(p2 - p1));
    let (vec2, _) = normalize_or_zero(&(p4 - p3));
    let c = cross(&vec1, &vec2);
    let denom = dot(&c, &c);
    if equal_within_error(denom, 0.0) {
        return None;
    }
    let d31 = p3 - p1;
    let t = det3(&d31, &vec1, &c) / denom;
    Some(p3 + vec2 * t)
}

/// WrapMath::IntersectLineSegPlane: intersection of segment a-b with the plane n·x + d = 0.
pub(crate) fn intersect_line_seg_plane(a: &V3, b: &V3, n: &V3, d: f64) -> Option<V3> {
    let v = b - a;
    let dotprod = dot(&v, n);
    if dotprod.abs() < LINE_EPSILON {
        return None;
    }
    let t = (-d - n[0] * a[0] - n[1] * a[1] - n[2] * a[2]) / dotprod;
    if !(-LINE_EPSILON..=1.0 + LINE_EPSILON).contains(&t) {
        return None;
    }
    Some(a + v * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intersect_lines_skew() {
        // x axis and a line parallel to y through (2, 0, 1)
        let r = intersect_lines(
            &V3::new(0.0, 0.0, 0.0),
            &V3::new(4.0, 0.0, 0.0),
            &V3::new(2.0, -1.0, 1.0),
            &V3::new(2.0, 1.0, 1.0),
        )
        .unwrap();
        assert!((r.p_int1 - V3::new(2.0, 0.0, 0.0)).norm() < 1e-15);
        assert!((r.p_int2 - V3::new(2.0, 0.0, 1.0)).norm() < 1e-15);
        assert!((r.s - 0.5).abs() < 1e-15);
        assert!((r.t - 0.5).abs() < 1e-15);
        assert!(intersect_lines(&V3::zeros(), &V3::x(), &V3::y(), &V3::new(2.0, 1.0, 0.0)).is_none());
    }

    #[test]
    fn segment_plane() {
        let n = V3::new(0.0, 0.0, 1.0);
        let p = intersect_line_seg_plane(&V3::new(1.0, 1.0, -1.0), &V3::new(1.0, 1.0, 3.0), &n, -1.0);
        assert!((p.unwrap() - V3::new(1.0, 1.0, 1.0)).norm() < 1e-15);
        assert!(intersect_line_seg_plane(&V3::new(0.0, 0.0, 2.0), &V3::new(0.0, 0.0, 3.0), &n, -1.0).is_none());
        assert!(intersect_line_seg_plane(&V3::zeros(), &V3::x(), &n, -1.0).is_none());
    }

    #[test]
    fn normalize_returns_zero_for_tiny() {
        assert_eq!(unit(&V3::new(1e-17, 0.0, 0.0)), V3::zeros());
        assert_eq!(dsign(0.0), 1.0);
        assert_eq!(dsign(-0.0), 1.0);
        assert_eq!(dsign(f64::NAN), -1.0);
    }
}
