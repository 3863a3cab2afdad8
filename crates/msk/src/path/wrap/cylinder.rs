//! WrapCylinder.wrapLine (spec §4): analytic tangent points, the axial plane adjustment and the
//! spiral (helix) path with its tangency refinement, as in SIMM/OpenSim (Delp et al. 2007, IEEE
//! TBME 54:1940, doi:10.1109/TBME.2007.901024).

use super::geometry::{
    V3, cross, dist_sq, dot, dsign, intersect_line_seg_plane, intersect_lines, intersect_lines_second,
    normalize_or_zero, projection, projection_along, unit,
};
use super::{Quadrant, WrapCode, WrapResult};
use std::cmp::Ordering;

/// Tangency threshold of the spiral refinement: 0.1 degree in rad.
const TANGENCY_THRESHOLD_RAD: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// Segment length that sets how many spiral segments the refinement looks at, m.
const SPIRAL_SEGMENT_M: f64 = 0.002;
/// Maximum number of refinement restarts.
const MAX_SPIRAL_RESTARTS: usize = 100;

/// A point of the cylinder axis (OpenSim's `p0`).
const P0: V3 = V3::new(0.0, 0.0, -1.0);
/// Cylinder axis direction (OpenSim's `dn`). A unit vector that normalising returns unchanged,
/// so projections along it skip the normalisation ([`projection_along`]).
const DN: V3 = V3::new(0.0, 0.0, 1.0);

/// Closest point of the axis line to `pt` (`projection(pt, P0, DN)`).
#[inline]
fn axis_point(pt: &V3) -> V3 {
    projection_along(pt, &P0, &DN).0
}

/// `acos(x).partial_cmp(&acos(y))` as the libm values compare, without evaluating acos when
/// `x` and `y` are far enough apart for the order to be certain: |acos'| >= 1, so the exact
/// values differ by at least |x - y| > 1e-14, far more than the libm error (< 1 ulp of π).
#[inline]
fn acos_cmp(x: f64, y: f64) -> Option<Ordering> {
    if x.abs() <= 1.0 && y.abs() <= 1.0 && (x - y).abs() > 1e-14 {
        return Some(if x > y { Ordering::Less } else { Ordering::Greater });
    }
    x.acos().partial_cmp(&y.acos())
}

/// `(acos(a) - acos(b)).abs() > threshold` as computed with libm, deciding from bounds where
/// that is certain: by the mean value theorem |a - b| <= |acos a - acos b| <=
/// |a - b| / sqrt(1 - m²), m = max(|a|, |b|); the margins (1e-13 absolute, 1e-9 relative) are
/// far above the rounding of acos, the subtraction and the bound. Otherwise acos is evaluated.
#[inline]
fn acos_differ_more_than(a: f64, b: f64, threshold: f64) -> bool {
    let m = a.abs().max(b.abs());
    let d = (a - b).abs();
    if m <= 1.0 {
        if d * (1.0 - 1e-9) > threshold + 1e-13 {
            return true;
        }
        let s = 1.0 - m * m;
        if s >= 1e-6 && d * (1.0 + 1e-9) < (threshold - 1e-13) * s.sqrt() * (1.0 - 1e-9) {
            return false;
        }
    }
    (a.acos() - b.acos()).abs() > threshold
}

/// `unit(v)·dn` for the uses above (acos and the bounds of [`acos_differ_more_than`], which do
/// not see the sign of a zero): for finite `v` the x and y terms of the dot product are zeros,
/// so it is the z component of `unit(v)`, without dividing the other two.
#[inline]
fn axial_cosine(v: &V3) -> f64 {
    let mag = dot(v, v).sqrt();
    if mag.is_finite() && mag >= super::geometry::EPS { v[2] / mag } else { dot(&unit(v), &DN) }
}

/// Squared distance of `pt` from the axis line (`dist_sq_point_to_line(pt, P0, DN)`).
#[inline]
fn dist_sq_to_axis(pt: &V3) -> f64 {
    dist_sq(pt, &axis_point(pt))
}

/// Wraps the segment `p1_w`-`p2_w` (wrap frame, m) over a cylinder of radius `radius_m` and length
/// `length_m` whose axis is the wrap frame's z axis, centred at the origin.
///
/// `single_wrap` is true when the path has exactly one wrap object; otherwise OpenSim refines the
/// tangent points so the straight segments meet the helix tangentially (spec §4 step 8b).
/// Returns `InsideRadius` if a point is inside the infinite cylinder, `NoWrap`, or
/// `Wrapped`/`MandatoryWrap` with the tangent points and the helix length.
pub fn wrap_cylinder(
    p1_w: &V3,
    p2_w: &V3,
    radius_m: f64,
    length_m: f64,
    quadrant: &Quadrant,
    single_wrap: bool,
) -> WrapResult {
    let p1 = *p1_w;
    let p2 = *p2_w;
    let radius = radius_m;
    let r_squared = radius * radius;
    let constraint = quadrant.constraint();
    let mut code = WrapCode::Wrapped;

    // abort if either point is inside the (infinite) cylinder
    if dist_sq_to_axis(&p1) < r_squared || dist_sq_to_axis(&p2) < r_squared {
        return WrapResult::without_points(WrapCode::InsideRadius);
    }

    // closest approach of the path segment and the cylinder's axis segment
    let cyl_start = V3::new(0.0, 0.0, -0.5 * length_m);
    let cyl_end = V3::new(0.0, 0.0, 0.5 * length_m);
    let (near12, t12, near00) = match intersect_lines(&p1, &p2, &cyl_start, &cyl_end) {
        Some(li) => (li.p_int1, li.s, li.p_int2),
        // parallel lines: OpenSim's t12 is NaN (every 0 < t12 < 1 test fails) and near12 is
        // undefined; NaN points make the remaining sign tests deterministic
        None => (V3::repeat(f64::NAN), f64::NAN, V3::repeat(f64::NAN)),
    };
    let crosses = dist_sq(&near12, &near00) < r_squared && t12 > 0.0 && t12 < 1.0;

    // unconstrained: wrap only if the segment passes through the cylinder
    if constraint.is_none() {
        if crosses {
            code = WrapCode::MandatoryWrap;
        } else {
            return WrapResult::without_points(WrapCode::NoWrap);
        }
    }

    // tangent point candidates
    let p11 = axis_point(&p1);
    let p22 = axis_point(&p2);
    let (r1a, r1b, p11_dist) = tangent_candidates(&p1, &p11, radius, r_squared);
    let (r2a, r2b, p22_dist) = tangent_candidates(&p2, &p22, radius, r_squared);

    let (mut r1, mut r2, far_side_wrap, long_wrap);
    if let Some((k, s)) = constraint {
        if dsign(p1[k]) == s || dsign(p2[k]) == s {
            if crosses {
                code = WrapCode::MandatoryWrap;
            } else if dsign(p1[k]) != dsign(p2[k]) && dsign(near12[k]) != s {
                code = WrapCode::Wrapped;
            } else {
                return WrapResult::without_points(WrapCode::NoWrap);
            }
        }
        // angles between the candidate radii of the two "crossed" pairings
        let r1am = unit(&(r1a - p11));
        let r1bm = unit(&(r1b - p11));
        let r2am = unit(&(r2a - p22));
        let r2bm = unit(&(r2b - p22));
        // alpha = acos(r1am·r2bm), beta = acos(r1bm·r2am), only compared
        let alpha_vs_beta = acos_cmp(dot(&r1am, &r2bm), dot(&r1bm, &r2am));
        let alpha_le_beta = matches!(alpha_vs_beta, Some(Ordering::Less | Ordering::Equal));
        let alpha_gt_beta = alpha_vs_beta == Some(Ordering::Greater);
        let on_side = |v: &V3| dsign(v[k]) == s;
        let pick_b_a = (r1b, r2a, alpha_le_beta);
        let pick_a_b = (r1a, r2b, alpha_gt_beta);
        let choice = if on_side(&r1a) && on_side(&r1b) {
            if on_side(&r2a) { pick_b_a } else { pick_a_b }
        } else if on_side(&r1a) {
            pick_a_b
        } else if on_side(&r1b) || on_side(&r2a) {
            // only r1b on side s, or neither r1 candidate and r2a on side s
            pick_b_a
        } else if on_side(&r2b) {
            pick_a_b
        } else if alpha_gt_beta {
            (r1a, r2b, true)
        } else {
            (r1b, r2a, true)
        };
        r1 = choice.0;
        r2 = choice.1;
        far_side_wrap = choice.2;
        let sum_radii = (r1 - p11) + (r2 - p22);
        let sum_musc = (r1 - p1) + (r2 - p2);
        long_wrap = dot(&sum_radii, &sum_musc) < 0.0;
    } else {
        // unconstrained: the pair of candidates whose radii point most alike
        let r1am = unit(&(r1a - p11));
        let r1bm = unit(&(r1b - p11));
        let r2am = unit(&(r2a - p22));
        let r2bm = unit(&(r2b - p22));
        let dot1 = dot(&r1am, &r2am);
        let dot2 = dot(&r1am, &r2bm);
        let dot3 = dot(&r1bm, &r2am);
        let dot4 = dot(&r1bm, &r2bm);
        (r1, r2) = if dot1 > dot2 && dot1 > dot3 && dot1 > dot4 {
            (r1a, r2a)
        } else if dot2 > dot3 && dot2 > dot4 {
            (r1a, r2b)
        } else if dot3 > dot4 {
            (r1b, r2a)
        } else {
            (r1b, r2b)
        };
        far_side_wrap = false;
        long_wrap = false;
    }

    // axial adjustment: slide r1, r2 along the axis onto the plane through p1, p2 and an apex
    {
        let t = p11_dist / (p11_dist + p22_dist);
        let mpt = p1 + (p2 - p1) * t;
        let axispt = axis_point(&mpt);
        let l1 = unit(&(p1 - axispt));
        let l2 = unit(&(p2 - axispt));
        let plane_normal = unit(&cross(&l1, &l2));
        let vert1 = unit(&cross(&DN, &plane_normal));
        let vert2 = unit(&cross(&plane_normal, &DN));
        let apex1 = axispt + vert1 * radius;
        let apex2 = axispt + vert2 * radius;
        let dist1 = dist_sq(&mpt, &apex1);
        let dist2 = dist_sq(&mpt, &apex2);
        let apex = if far_side_wrap {
            if dist1 < dist2 { apex2 } else { apex1 }
        } else if dist1 < dist2 {
            apex1
        } else {
            apex2
        };
        let l1 = unit(&(p1 - apex));
        let l2 = unit(&(p2 - apex));
        let n = unit(&cross(&l1, &l2));
        let d = -dot(&p1, &n);
        let r1_inter = intersect_line_seg_plane(&(r1 - DN * 10.0), &(r1 + DN * 10.0), &n, d);
        let r2_inter = intersect_line_seg_plane(&(r2 - DN * 10.0), &(r2 + DN * 10.0), &n, d);
        if let Some(r1p) = r1_inter {
            // OpenSim passes the point p22 as the line direction
            let (q, _) = projection(&r1p, &p11, &p22);
            if dist_sq(&q, &p22) < dist_sq(&p11, &p22) {
                r1 = r1p;
            }
        }
        if let Some(r2p) = r2_inter {
            let (q, _) = projection(&r2p, &p11, &p22);
            if dist_sq(&q, &p11) < dist_sq(&p22, &p11) {
                r2 = r2p;
            }
        }
    }

    // both tangent points beyond the cylinder's ends: no wrap
    let half = 0.5 * length_m;
    let outside = |z: f64| z < -half || z > half;
    if outside(r1[2]) && outside(r2[2]) {
        return WrapResult::without_points(WrapCode::NoWrap);
    }

    let wrap_path_length_m = spiral_path(&p1, &p2, &mut r1, &mut r2, radius, long_wrap, single_wrap);

    WrapResult { code, r1, r2, wrap_path_length_m, valid: true }
}

/// The two tangent points from `p` (with axis foot `p_axis`) and |p - p_axis|.
fn tangent_candidates(p: &V3, p_axis: &V3, radius: f64, r_squared: f64) -> (V3, V3, f64) {
    let (vv, dist_axis) = normalize_or_zero(&(p - p_axis));
    let sin_theta = radius / dist_axis;
    let dist = radius * sin_theta;
    let pp = p_axis + vv * dist;
    let dist = (r_squared - dist * dist).sqrt();
    let uu = cross(&DN, &vv);
    (pp + uu * dist, pp - uu * dist, dist_axis)
}

/// Point of the spiral at fraction `t`: `Rot(angle_rad·t, z)·r1 + z·t·axial_m`.
#[inline]
fn spiral_point(r1: &V3, angle_rad: f64, axial_m: f64, t: f64) -> V3 {
    let (s, c) = (angle_rad * t).sin_cos();
    V3::new(c * r1[0] - s * r1[1], s * r1[0] + c * r1[1], r1[2] + t * axial_m)
}

/// Helix length between r1 and r2 (spec §4 step 8), refining r1 then r2 for tangency with the
/// helix when the path has several wrap objects.
fn spiral_path(p1: &V3, p2: &V3, r1: &mut V3, r2: &mut V3, radius: f64, long_wrap: bool, single_wrap: bool) -> f64 {
    let sense = if long_wrap { -1.0 } else { 1.0 };
    let mut restarts = 0;
    loop {
        let c1 = axis_point(r1);
        let c2 = axis_point(r2);
        let u = *r1 - c1;
        let v = *r2 - c2;
        let mut theta = dot(&cross(&u, &v), &DN).atan2(dot(&u, &v));
        if long_wrap {
            theta = 2.0 * std::f64::consts::PI - theta;
        }
        let axial = dot(&(c2 - c1), &DN);
        let x = radius * theta;
        let length = (x * x + axial * axial).sqrt();

        if single_wrap || restarts >= MAX_SPIRAL_RESTARTS {
            return length;
        }
        let nseg = (length / SPIRAL_SEGMENT_M).floor();
        if nseg < 2.0 {
            return length;
        }
        let t = 1.0 / nseg;
        let angle = sense * theta;
        // r1 first; the point for r2 uses the adjusted r1 (same angle and axial distance)
        let w1 = spiral_point(r1, angle, axial, t);
        let moved1 = adjust_tangent_point(p1, r1, &w1);
        let w2 = spiral_point(r1, angle, axial, 1.0 - t);
        let moved2 = adjust_tangent_point(p2, r2, &w2);
        if !(moved1 || moved2) {
            return length;
        }
        restarts += 1;
    }
}

/// WrapCylinder::_adjust_tangent_point: if the straight segment p-r and the first helix segment
/// r-w meet at an angle to the axis that differs by more than 0.1°, move r along the axis
/// (over-relaxed by 1.5). Returns whether r moved.
fn adjust_tangent_point(p: &V3, r: &mut V3, w: &V3) -> bool {
    // alpha = acos(unit(r - p)·dn), omega = acos(unit(w - r)·dn)
    if acos_differ_more_than(axial_cosine(&(*r - p)), axial_cosine(&(w - *r)), TANGENCY_THRESHOLD_RAD) {
        let (pa, _) = projection_along(p, r, &DN);
        let (wa, _) = projection_along(w, r, &DN);
        // OpenSim leaves the intersection undefined for parallel lines; keep r there
        if let Some(p_int2) = intersect_lines_second(p, w, &pa, &wa) {
            *r += (p_int2 - *r) * 1.5;
        }
        true
    } else {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_unconstrained_wrap_is_half_turn() {
        // points at (±d, -h, 0): tangent lengths and arc are analytic
        let r = 0.02;
        let d = 0.05;
        let res = wrap_cylinder(&V3::new(-d, -0.001, 0.0), &V3::new(d, -0.001, 0.0), r, 0.1, &Quadrant::ALL, true);
        assert_eq!(res.code, WrapCode::MandatoryWrap);
        assert!(res.valid);
        assert!((res.r1.xy().norm() - r).abs() < 1e-15);
        assert!((res.r2.xy().norm() - r).abs() < 1e-15);
        // the short (lower) arc: pi - 2 acos(r/|p|) - 2 atan(h/d)
        let d1 = (d * d + 0.001f64 * 0.001).sqrt();
        let a1 = (r / d1).acos();
        let phi1 = 0.001f64.atan2(d); // angle of p below the x axis
        let arc = std::f64::consts::PI - 2.0 * a1 - 2.0 * phi1;
        assert!((res.wrap_path_length_m - r * arc).abs() < 1e-12, "{}", res.wrap_path_length_m);
    }
}
