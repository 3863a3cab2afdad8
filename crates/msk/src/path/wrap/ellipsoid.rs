//! WrapEllipsoid.wrapLine (spec §5): wrapping plane by Frans' most-parallel-axis technique and/or
//! the fan method, tangent points by damped Gauss-Newton, arc by a fan of rays in the plane, as in
//! SIMM/OpenSim (Delp et al. 2007, IEEE TBME 54:1940, doi:10.1109/TBME.2007.901024).

use super::geometry::{V3, cross, dot, dsign, equal_within_error, in_unit_open, norm, unit};
use super::{Quadrant, WrapCode, WrapMethod, WrapResult};

/// Below this value of the direction cosine, the fan method alone sets the plane.
const MU_BLEND_MIN: f64 = 0.7073;
/// Above this value, Frans' axial plane alone is used (hybrid method).
const MU_BLEND_MAX: f64 = 0.9;
/// Number of fan samples (the first and last are skipped).
const NUM_FAN_SAMPLES: usize = 300;
/// Convergence of calcTangentPoint (sum of squared residuals).
const ELLIPSOID_TINY: f64 = 1e-8;
/// Surface-arc segment length target, m.
const DESIRED_SEG_LENGTH_M: f64 = 0.001;
/// Maximum number of surface-arc segments.
const MAX_ARC_SEGMENTS: usize = 499;

/// Wraps the segment `p1_w`-`p2_w` (wrap frame, m) over the ellipsoid centred at the origin with
/// semi-axes `dimensions_m` along the wrap frame's axes.
///
/// Returns `InsideRadius` if a point is inside, `NoWrap` if the straight segment misses the
/// ellipsoid, else `MandatoryWrap` with the tangent points and the arc length (ellipsoids never
/// return `Wrapped`).
pub fn wrap_ellipsoid(p1_w: &V3, p2_w: &V3, dimensions_m: &V3, quadrant: &Quadrant, method: WrapMethod) -> WrapResult {
    // work in units where the mean semi-axis is 1
    let factor = 3.0 / (dimensions_m[0] + dimensions_m[1] + dimensions_m[2]);
    let p1 = p1_w * factor;
    let p2 = p2_w * factor;
    let a = dimensions_m * factor;
    let ctx = Ellipsoid { a, dims: *dimensions_m };

    let mut p1e = -1.0;
    let mut p2e = -1.0;
    for i in 0..3 {
        p1e += (p1[i] / a[i]) * (p1[i] / a[i]);
        p2e += (p2[i] / a[i]) * (p2[i] / a[i]);
    }
    if p1e < -0.0001 || p2e < -0.0001 {
        return WrapResult::without_points(WrapCode::InsideRadius);
    }

    // p1 and p2 seen in the same direction from the centre: no wrap
    let ppm = dot(&unit(&p1), &unit(&p2)) - 1.0;
    if ppm.abs() < 0.0001 {
        return WrapResult::without_points(WrapCode::NoWrap);
    }

    // intersections of the line with the ellipsoid
    let p1p2 = p1 - p2;
    let f1 = p1p2.component_div(&a);
    let f2 = p2.component_div(&a);
    let aa = dot(&f1, &f1);
    let bb = 2.0 * dot(&f1, &f2);
    let cc = dot(&f2, &f2) - 1.0;
    let disc = bb * bb - 4.0 * aa * cc;
    if disc < 0.0 {
        return WrapResult::without_points(WrapCode::NoWrap);
    }
    let l1 = (-bb + disc.sqrt()) / (2.0 * aa);
    let l2 = (-bb - disc.sqrt()) / (2.0 * aa);
    if !(in_unit_open(l1) && in_unit_open(l2)) {
        return WrapResult::without_points(WrapCode::NoWrap);
    }
    let mut r1 = p2 + p1p2 * l1;
    let mut r2 = p2 + p1p2 * l2;

    // wrapping plane. (1) Frans: where the chord crosses each coordinate plane
    let r1r2 = r2 - r1;
    let mut mu = unit(&p1p2).abs();
    let mut t = V3::zeros();
    let mut t_sv = [V3::zeros(); 3];
    let mut t_c1 = [V3::zeros(); 3];
    for i in 0..3 {
        t[i] = (0.0 - r1[i]) / r1r2[i];
        t_sv[i] = r1 + r1r2 * t[i];
        ctx.find_closest_point(&t_sv[i], Some(i), &mut t_c1[i]);
    }
    let mut best = 0;
    for i in 1..3 {
        if mu[i] > mu[best] {
            best = i;
        }
    }

    // c1 and sv start from OpenSim's stale previous-wrap values; they are always overwritten
    // before use except after a non-converged closest-point search
    let mut c1 = V3::zeros();
    let mut sv = V3::zeros();
    let mut fan_weight = f64::NEG_INFINITY;

    if method == WrapMethod::Midpoint {
        sv = r1 + (r2 - r1) * 0.5;
        ctx.find_closest_point(&sv, None, &mut c1);
    } else {
        if method == WrapMethod::Hybrid && mu[best] > MU_BLEND_MIN {
            // rely on the fan when Frans' sv is (nearly) outside the r1-r2 chord
            let tb = t[best];
            // written as OpenSim does (a NaN t keeps s = 1)
            #[allow(clippy::manual_range_contains)]
            let s = if tb < 0.0 || tb > 1.0 {
                0.0
            } else if tb < 0.3 {
                tb / 0.3
            } else if tb > 0.7 {
                (1.0 - tb) / 0.3
            } else {
                1.0
            };
            if s < 1.0 {
                mu[best] = MU_BLEND_MIN + s * (mu[best] - MU_BLEND_MIN);
            }
        }
        if method == WrapMethod::Axial || mu[best] > MU_BLEND_MIN {
            c1 = t_c1[best];
            sv = t_sv[best];
        }
        if method == WrapMethod::Hybrid && mu[best] < MU_BLEND_MAX {
            // (2) fan: average direction from chord samples to their closest surface points
            let mid = r1 + r1r2 * 0.5;
            let mut v_sum = V3::zeros();
            let mut sample_c = t_c1[0];
            for k in 1..NUM_FAN_SAMPLES - 1 {
                let tt = k as f64 / NUM_FAN_SAMPLES as f64;
                let sample = r1 + r1r2 * tt;
                ctx.find_closest_point(&sample, None, &mut sample_c);
                v_sum += unit(&(sample_c - sample));
            }
            let v_sum = unit(&v_sum);
            let tc = mid + v_sum;
            if mu[best] <= MU_BLEND_MIN {
                ctx.find_closest_point(&tc, None, &mut c1);
                sv = mid;
                fan_weight = 1.0;
            } else {
                let tau = (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                let one_minus = 1.0 - tau;
                let mut c1_fan = t_c1[1];
                ctx.find_closest_point(&tc, None, &mut c1_fan);
                let blend = c1 * tau + c1_fan * one_minus;
                sv = sv * tau + mid * one_minus;
                ctx.find_closest_point(&blend, None, &mut c1);
                fan_weight = one_minus;
            }
        }
    }
    // sv is part of OpenSim's result record but not used further
    let _ = sv;

    // start the tangent-point search from c1 so it stays on c1's side
    let use_c1 = method != WrapMethod::Axial || (t[best] > 0.0 && t[best] < 1.0);
    if use_c1 {
        r1 = c1;
        r2 = c1;
    }

    // constrained: mirror c1 onto the active side, then pull it back toward the bisection
    let constraint = quadrant.constraint();
    if let Some((k, s)) = constraint {
        if dsign(c1[k]) != s {
            let orig_k = c1[k];
            c1[k] = -c1[k];
            r1 = c1;
            r2 = c1;
            if fan_weight == f64::NEG_INFINITY {
                fan_weight = 1.0 - (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
            }
            if fan_weight > 1.0 {
                fan_weight = 1.0;
            }
            if fan_weight > 0.0 {
                let bisection = (orig_k + c1[k]) / 2.0;
                c1[k] += fan_weight * (bisection - c1[k]);
                let tc1 = c1;
                ctx.find_closest_point(&tc1, None, &mut c1);
            }
        }
    }

    // plane through p1, p2 and c1
    let vs = unit(&cross(&p1p2, &(p1 - c1)));
    let vs4 = -dot(&vs, &c1);

    ctx.calc_tangent_point(p1e, &mut r1, &p1, &vs, vs4);
    ctx.calc_tangent_point(p2e, &mut r2, &p2, &vs, vs4);

    let mut arc = ctx.distance_on_ellipsoid(&r1, &r2, &vs, vs4, false, factor);
    if constraint.is_some() {
        if let Some((w1, w2)) = arc.inner_ends {
            // wrong-way wrap: the first or last arc segment turns back toward its path point
            let r1p1 = unit(&(p1 - r1));
            let r1w1 = unit(&(w1 - r1));
            let r2p2 = unit(&(p2 - r2));
            let r2w2 = unit(&(w2 - r2));
            if dot(&r1p1, &r1w1) > 0.0 || dot(&r2p2, &r2w2) > 0.0 {
                arc = ctx.distance_on_ellipsoid(&r1, &r2, &vs, vs4, true, factor);
            }
        }
    }

    WrapResult {
        code: WrapCode::MandatoryWrap,
        r1: r1 / factor,
        r2: r2 / factor,
        wrap_path_length_m: arc.length / factor,
        valid: true,
    }
}

/// Arc on the surface: its length (scaled units) and the second and second-to-last points when
/// the arc has more than two points.
struct Arc {
    length: f64,
    inner_ends: Option<(V3, V3)>,
}

/// The ellipsoid in scaled units plus its unscaled dimensions (used by findClosestPoint's choice
/// of special axis, as in OpenSim).
struct Ellipsoid {
    a: V3,
    dims: V3,
}

impl Ellipsoid {
    /// WrapEllipsoid::findClosestPoint: closest surface point to `pt`. Writes `out` unless the
    /// 3-D Newton iteration fails to converge (then `out` keeps its previous value, as in OpenSim).
    /// Returns whether `out` was written.
    fn find_closest_point(&self, pt: &V3, special_axis: Option<usize>, out: &mut V3) -> bool {
        let (a, b, c) = (self.a[0], self.a[1], self.a[2]);
        let (u, v, w) = (pt[0], pt[1], pt[2]);
        let mut axis = special_axis;
        if axis.is_none() {
            // point on a principal plane: use the plane whose ellipse has the smallest radii
            let mut min_sum = f64::INFINITY;
            for i in 0..3 {
                if equal_within_error(0.0, pt[i]) {
                    let mut sum = 0.0;
                    for j in 0..3 {
                        if j != i {
                            sum += self.dims[j];
                        }
                    }
                    if min_sum > sum {
                        axis = Some(i);
                        min_sum = sum;
                    }
                }
            }
        }
        match axis {
            Some(0) => {
                let (y, z) = closest_point_to_ellipse(b, c, v, w);
                *out = V3::new(u, y, z);
                true
            }
            Some(1) => {
                let (z, x) = closest_point_to_ellipse(c, a, w, u);
                *out = V3::new(x, v, z);
                true
            }
            Some(_) => {
                let (x, y) = closest_point_to_ellipse(a, b, u, v);
                *out = V3::new(x, y, w);
                true
            }
            None => {
                let (a2, b2, c2) = (a * a, b * b, c * c);
                let (u2, v2, w2) = (u * u, v * v, w * w);
                let (a2u2, b2v2, c2w2) = (a2 * u2, b2 * v2, c2 * w2);
                let mut t = if u2 / a2 + v2 / b2 + w2 / c2 < 1.0 {
                    0.0
                } else {
                    a.max(b).max(c) * (u * u + v * v + w * w).sqrt()
                };
                for _ in 0..64 {
                    let p = t + a2;
                    let q = t + b2;
                    let r = t + c2;
                    let (p2, q2, r2) = (p * p, q * q, r * r);
                    let f = p2 * q2 * r2 - a2u2 * q2 * r2 - b2v2 * p2 * r2 - c2w2 * p2 * q2;
                    if f.abs() < 1e-9 {
                        *out = V3::new(a2 * u / p, b2 * v / q, c2 * w / r);
                        return true;
                    }
                    let (pq, pr, qr, pqr) = (p * q, p * r, q * r, p * q * r);
                    let fp =
                        2.0 * (pqr * (qr + pr + pq) - a2u2 * qr * (q + r) - b2v2 * pr * (p + r) - c2w2 * pq * (p + q));
                    t -= f / fp;
                }
                false
            }
        }
    }

    /// WrapEllipsoid::calcTangentPoint: moves `r` (start: c1) to the point of the ellipsoid in
    /// the plane vs·x + vs4 = 0 whose tangent plane contains `p` (damped Gauss-Newton, 4 unknowns).
    fn calc_tangent_point(&self, pe: f64, r: &mut V3, p: &V3, vs: &V3, vs4: f64) {
        if pe.abs() < 0.0001 {
            *r = *p;
            return;
        }
        let a = &self.a;
        let a_sq = V3::new(a[0] * a[0], a[1] * a[1], a[2] * a[2]);
        let residuals = |r: &V3, d: f64| -> [f64; 4] {
            let nr = V3::new(2.0 * r[0] / a_sq[0], 2.0 * r[1] / a_sq[1], 2.0 * r[2] / a_sq[2]);
            let mut e1 = -1.0;
            for i in 0..3 {
                e1 += (r[i] / a[i]) * (r[i] / a[i]);
            }
            [dot(vs, r) + vs4, e1, dot(&nr, r) + d, dot(&nr, p) + d]
        };
        let sum_sq = |e: &[f64; 4]| e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3];

        let nr0 = V3::new(2.0 * r[0] / a_sq[0], 2.0 * r[1] / a_sq[1], 2.0 * r[2] / a_sq[2]);
        let mut d = -dot(&nr0, r);
        let mut ee = residuals(r, d);
        let mut ssqo = sum_sq(&ee);
        let mut ssq = ssqo;
        let mut alpha = 0.01;
        let mut nit = 0;
        let p_dir = unit(p);
        while ssq > ELLIPSOID_TINY && nit < 50 {
            nit += 1;
            // dedth[i][j]: derivative of residual j with respect to unknown i
            let mut dedth = [[0.0f64; 4]; 4];
            for i in 0..3 {
                dedth[i][0] = vs[i];
                dedth[i][1] = 2.0 * r[i] / a_sq[i];
                dedth[i][2] = 2.0 * (2.0 * r[i]) / a_sq[i];
                dedth[i][3] = 2.0 * p[i] / a_sq[i];
            }
            dedth[3] = [0.0, 0.0, 1.0, 1.0];

            let pcos = dot(&unit(&(p - *r)), &p_dir);
            let dd = if pcos > 0.1 { 1.0 - pcos.powi(100) } else { 1.0 };

            let mut v = [0.0f64; 4];
            for i in 0..4 {
                for j in 0..4 {
                    v[i] -= dedth[i][j] * ee[j];
                }
            }
            let mut m = [[0.0f64; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    for k in 0..4 {
                        m[i][j] += dedth[i][k] * dedth[j][k];
                    }
                }
            }
            let diag = [m[0][0], m[1][1], m[2][2], m[3][3]];

            let mut vt = [0.0f64; 4];
            let mut nit2 = 0;
            while ssq >= ssqo && nit2 < 1000 {
                for i in 0..4 {
                    m[i][i] = diag[i] * (1.0 + alpha);
                }
                let x = solve4(&m, &v);
                for i in 0..4 {
                    vt[i] = dd * x[i] / 16.0;
                }
                for i in 0..3 {
                    r[i] += vt[i];
                }
                d += vt[3];
                ee = residuals(r, d);
                ssqo = ssq;
                ssq = sum_sq(&ee);
                alpha *= 4.0;
                nit2 += 1;
            }
            alpha /= 8.0;

            // line search: keep doubling the step while the residual decreases
            let mut fakt = 0.5;
            nit2 = 0;
            while ssq <= ssqo && nit2 < 1000 {
                fakt *= 2.0;
                for i in 0..3 {
                    r[i] += vt[i] * fakt;
                }
                d += vt[3] * fakt;
                ee = residuals(r, d);
                ssqo = ssq;
                ssq = sum_sq(&ee);
                nit2 += 1;
            }
            for i in 0..3 {
                r[i] -= vt[i] * fakt;
            }
            d -= vt[3] * fakt;
            ee = residuals(r, d);
            ssq = sum_sq(&ee);
            ssqo = ssq;
        }
    }

    /// WrapEllipsoid::CalcDistanceOnEllipsoid: length of the polyline r1, s_1..s_{n-1}, r2 where
    /// the s_i are where rays from a point a0 of the plane's intersection with the most normal
    /// axis, at evenly spaced angles, leave the ellipsoid. Computed on the fly (no point storage).
    fn distance_on_ellipsoid(&self, r1: &V3, r2: &V3, vs: &V3, vs4: f64, far_side_wrap: bool, factor: f64) -> Arc {
        let a = &self.a;
        let len = norm(&(r1 - r2)) / factor;
        if len < DESIRED_SEG_LENGTH_M {
            return Arc { length: len * factor, inner_ends: None };
        }
        let nseg = ((len / DESIRED_SEG_LENGTH_M) as usize).min(MAX_ARC_SEGMENTS);

        let mut imax = 0;
        for i in 1..3 {
            if vs[i].abs() > vs[imax].abs() {
                imax = i;
            }
        }
        let mut u = V3::zeros();
        u[imax] = 1.0;
        let mu = (-dot(vs, &V3::zeros()) - vs4) / dot(vs, &u);
        let a0 = u * mu;
        let ar1 = unit(&(r1 - a0));
        let ar2 = unit(&(r2 - a0));
        let phi0 = dot(&ar1, &ar2).acos();
        let dphi = if far_side_wrap { -(2.0 * std::f64::consts::PI - phi0) / nseg as f64 } else { phi0 / nseg as f64 };
        let vsz = unit(&cross(&ar1, &ar2));
        let vsy = cross(&vsz, &ar1);
        let f2 = a0.component_div(a);
        let cc = dot(&f2, &f2) - 1.0;

        let mut length = 0.0;
        let mut prev = *r1;
        let mut first_inner = None;
        let mut last_inner = *r1;
        for i in 1..nseg {
            let phi = i as f64 * dphi;
            let (sphi, cphi) = phi.sin_cos();
            let ray = ar1 * cphi + vsy * sphi;
            let f1 = ray.component_div(a);
            let aa = dot(&f1, &f1);
            let bb = 2.0 * dot(&f1, &f2);
            let mu3 = (-bb + (bb * bb - 4.0 * aa * cc).sqrt()) / (2.0 * aa);
            let s = a0 + ray * mu3;
            length += norm(&(s - prev));
            if first_inner.is_none() {
                first_inner = Some(s);
            }
            last_inner = s;
            prev = s;
        }
        length += norm(&(r2 - prev));
        Arc { length, inner_ends: first_inner.map(|f| (f, last_inner)) }
    }
}

/// WrapEllipsoid::closestPointToEllipse (Graphics Gems IV): closest point of the ellipse
/// (x/a)² + (y/b)² = 1 to (u, v).
fn closest_point_to_ellipse(a: f64, b: f64, u: f64, v: f64) -> (f64, f64) {
    let (a2, b2) = (a * a, b * b);
    let (u2, v2) = (u * u, v * v);
    let (a2u2, b2v2) = (a2 * u2, b2 * v2);
    let near_x_origin = equal_within_error(0.0, u);
    let near_y_origin = equal_within_error(0.0, v);

    if near_x_origin && near_y_origin {
        return if a < b { (if u < 0.0 { -a } else { a }, v) } else { (u, if v < 0.0 { -b } else { b }) };
    }
    if near_x_origin {
        return if a >= b || v.abs() >= b - a2 / b {
            (u, if v >= 0.0 { b } else { -b })
        } else {
            let y = b2 * v / (b2 - a2);
            let ydb = y / b;
            (a * (1.0 - ydb * ydb).abs().sqrt(), y)
        };
    }
    if near_y_origin {
        return if b >= a || u.abs() >= a - b2 / a {
            (if u >= 0.0 { a } else { -a }, v)
        } else {
            let x = a2 * u / (a2 - b2);
            let xda = x / a;
            (x, b * (1.0 - xda * xda).abs().sqrt())
        };
    }

    let mut t = if (u / a) * (u / a) + (v / b) * (v / b) < 1.0 { 0.0 } else { a.max(b) * (u * u + v * v).sqrt() };
    let mut p = t + a2;
    let mut q = t + b2;
    for _ in 0..64 {
        p = t + a2;
        let p2 = p * p;
        q = t + b2;
        let q2 = q * q;
        let f = p2 * q2 - a2u2 * q2 - b2v2 * p2;
        if f.abs() < 1e-9 {
            break;
        }
        let fp = 2.0 * (p * q * (p + q) - a2u2 * q - b2v2 * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

/// Solves the 4x4 system `m x = v` by Gaussian elimination with partial pivoting (a singular
/// system gives non-finite values, as OpenSim's inversion would).
fn solve4(m: &[[f64; 4]; 4], v: &[f64; 4]) -> [f64; 4] {
    let mut a = *m;
    let mut b = *v;
    for col in 0..4 {
        let mut piv = col;
        for row in col + 1..4 {
            if a[row][col].abs() > a[piv][col].abs() {
                piv = row;
            }
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let d = a[col][col];
        for row in col + 1..4 {
            let f = a[row][col] / d;
            for k in col..4 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0f64; 4];
    for i in (0..4).rev() {
        let mut s = b[i];
        for k in i + 1..4 {
            s -= a[i][k] * x[k];
        }
        x[i] = s / a[i][i];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_to_circle() {
        let (x, y) = closest_point_to_ellipse(1.0, 1.0, 3.0, 4.0);
        assert!((x - 0.6).abs() < 1e-9 && (y - 0.8).abs() < 1e-9, "{x} {y}");
        let (x, y) = closest_point_to_ellipse(2.0, 1.0, 0.0, 5.0);
        assert_eq!((x, y), (0.0, 1.0));
    }

    #[test]
    fn closest_point_3d_on_sphere() {
        let e = Ellipsoid { a: V3::new(1.0, 1.0, 1.0), dims: V3::new(1.0, 1.0, 1.0) };
        let mut out = V3::zeros();
        assert!(e.find_closest_point(&V3::new(1.0, 2.0, 2.0), None, &mut out));
        assert!((out - V3::new(1.0, 2.0, 2.0) / 3.0).norm() < 1e-9);
    }

    #[test]
    fn solve4_matches() {
        let m = [[4.0, 1.0, 0.0, 0.5], [1.0, 3.0, 0.2, 0.0], [0.0, 0.2, 2.0, 0.1], [0.5, 0.0, 0.1, 1.0]];
        let x0 = [1.0, -2.0, 0.5, 3.0];
        let mut v = [0.0; 4];
        for i in 0..4 {
            for j in 0..4 {
                v[i] += m[i][j] * x0[j];
            }
        }
        let x = solve4(&m, &v);
        for i in 0..4 {
            assert!((x[i] - x0[i]).abs() < 1e-14);
        }
    }
}
