//! WrapSphere.wrapLine (spec §6): great-circle wrap in the plane through the two path points and
//! the centre, as in SIMM/OpenSim (Delp et al. 2007, IEEE TBME 54:1940,
//! doi:10.1109/TBME.2007.901024). Not used by arm26, so not checked against OpenSim numbers.

use super::geometry::{V3, cross, dist_sq, dot, dsign, in_unit_open, norm, unit};
use super::{Quadrant, WrapCode, WrapResult};

/// Wraps the segment `p1_w`-`p2_w` (wrap frame, m) over the sphere of radius `radius_m` centred at
/// the origin.
///
/// Returns `InsideRadius`, `NoWrap` (the straight segment misses the sphere), or `Wrapped` /
/// `MandatoryWrap` with the tangent points and the arc length, which is negative for a far-side
/// wrap (OpenSim behaviour). When p1, p2 and the centre are collinear to within 1e-5 OpenSim
/// reuses the previous call's tangent points; this stateless version returns `NoWrap` instead.
pub fn wrap_sphere(p1_w: &V3, p2_w: &V3, radius_m: f64, quadrant: &Quadrant) -> WrapResult {
    let p1 = *p1_w;
    let p2 = *p2_w;
    let radius = radius_m;
    if norm(&p1) < radius || norm(&p2) < radius {
        return WrapResult::without_points(WrapCode::InsideRadius);
    }

    // intersection of the segment with the sphere
    let ri = p1 - p2;
    let mp = -p2;
    let a = dot(&ri, &ri);
    let b = -2.0 * dot(&mp, &ri);
    let c = dot(&mp, &mp) - radius * radius;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return WrapResult::without_points(WrapCode::NoWrap);
    }
    let l1 = (-b + disc.sqrt()) / (2.0 * a);
    let l2 = (-b - disc.sqrt()) / (2.0 * a);
    if !(in_unit_open(l1) && in_unit_open(l2)) || l1 < l2 {
        return WrapResult::without_points(WrapCode::NoWrap);
    }

    // plane of the wrap
    let n_raw = cross(&unit(&ri), &unit(&p2));
    if norm(&n_raw) < 1e-5 {
        return WrapResult::without_points(WrapCode::NoWrap);
    }
    let n = unit(&n_raw);

    let (r1a, r1b) = tangent_candidates(&p1, &n, radius);
    let (r2a, r2b) = tangent_candidates(&p2, &n, radius);

    let r1am = unit(&r1a);
    let r1bm = unit(&r1b);
    let r2am = unit(&r2a);
    let r2bm = unit(&r2b);
    let j1 = dot(&r1am, &r2am);
    let j2 = dot(&r1am, &r2bm);
    let j3 = dot(&r1bm, &r2am);
    let j4 = dot(&r1bm, &r2bm);
    let (mut r1, mut r2) = if j1 > j2 && j1 > j3 && j1 > j4 {
        (r1a, r2a)
    } else if j2 > j3 && j2 > j4 {
        (r1a, r2b)
    } else if j3 > j4 {
        (r1b, r2a)
    } else {
        (r1b, r2b)
    };

    let mut code = WrapCode::Wrapped;
    let mut far_side_wrap = false;
    if let Some((k, s)) = quadrant.constraint() {
        if dsign(p1[k]) == s || dsign(p2[k]) == s {
            // closest point of the line p1p2 to the centre
            let d = p2 - p1;
            let tt = -dot(&p1, &d) / dot(&d, &d);
            let mm = p1 + d * tt;
            if dist_sq(&mm, &V3::zeros()) < radius * radius && tt > 0.0 && tt < 1.0 {
                code = WrapCode::MandatoryWrap;
            } else if dsign(p1[k]) != dsign(p2[k]) && dsign(mm[k]) != s {
                code = WrapCode::Wrapped;
            } else {
                return WrapResult::without_points(WrapCode::NoWrap);
            }
        }
        if dsign(r1[k]) != s || dsign(r2[k]) != s {
            // take the candidates facing away from the two path points
            let dir = unit(&(-p1 - p2));
            let (r1n, r11) = if dot(&r1a, &dir) > dot(&r1b, &dir) { (r1a, r1b) } else { (r1b, r1a) };
            let (r2n, r22) = if dot(&r2a, &dir) > dot(&r2b, &dir) { (r2a, r2b) } else { (r2b, r2a) };
            r1 = r1n;
            r2 = r2n;
            let mut wrap_axis = V3::zeros();
            wrap_axis[k] = s;
            if dot(&((r1 - p1) + (r2 - p2)), &wrap_axis) < 0.0 {
                r1 = r11;
                r2 = r22;
            }
            far_side_wrap = dot(&(r1 + r2), &((r1 - p1) + (r2 - p2))) < 0.0;
        }
    }

    let mut angle = dot(&unit(&r1), &unit(&r2)).acos();
    if far_side_wrap {
        angle = -(2.0 * std::f64::consts::PI - angle);
    }
    WrapResult { code, r1, r2, wrap_path_length_m: radius * angle, valid: true }
}

/// The two tangent points from `p` in the plane with unit normal `n` through the centre.
fn tangent_candidates(p: &V3, n: &V3, radius: f64) -> (V3, V3) {
    let pm = norm(p);
    let y = unit(&(-p));
    let z = cross(n, &y);
    let a1 = (radius / pm).asin();
    let (s, c) = a1.sin_cos();
    let len = pm * c;
    (p + (y * c + z * s) * len, p + (y * c - z * s) * len)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_sphere_wrap() {
        let r = 1.0;
        let res = wrap_sphere(&V3::new(-2.0, -0.1, 0.0), &V3::new(2.0, -0.1, 0.0), r, &Quadrant::ALL);
        assert_eq!(res.code, WrapCode::Wrapped);
        assert!((res.r1.norm() - r).abs() < 1e-14);
        assert!((res.r2.norm() - r).abs() < 1e-14);
        // tangency: (r - p)·r = 0
        assert!(dot(&(res.r1 - V3::new(-2.0, -0.1, 0.0)), &res.r1).abs() < 1e-13);
        let d = (4.0f64 + 0.01).sqrt();
        let arc = std::f64::consts::PI - 2.0 * (r / d).acos() - 2.0 * 0.1f64.atan2(2.0);
        assert!((res.wrap_path_length_m - arc).abs() < 1e-12);
    }
}
