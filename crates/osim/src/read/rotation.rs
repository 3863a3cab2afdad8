//! Minimal 3x3 rotation helpers for composing chained offset frames (body-fixed X-Y-Z angles).

/// Row-major 3x3 matrix.
pub(crate) type Mat3 = [[f64; 3]; 3];

/// R = Rx(a)·Ry(b)·Rz(c) for body-fixed X-Y-Z angles (a, b, c).
pub(crate) fn rot_xyz(o: [f64; 3]) -> Mat3 {
    let (sa, ca) = o[0].sin_cos();
    let (sb, cb) = o[1].sin_cos();
    let (sc, cc) = o[2].sin_cos();
    [
        [cb * cc, -cb * sc, sb],
        [sa * sb * cc + ca * sc, -sa * sb * sc + ca * cc, -sa * cb],
        [-ca * sb * cc + sa * sc, ca * sb * sc + sa * cc, ca * cb],
    ]
}

/// Matrix product a·b.
pub(crate) fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

/// Matrix-vector product a·v.
pub(crate) fn mul_vec(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

/// Body-fixed X-Y-Z angles of a rotation matrix (inverse of [`rot_xyz`]).
pub(crate) fn xyz_from(r: &Mat3) -> [f64; 3] {
    let sb = r[0][2].clamp(-1.0, 1.0);
    let b = sb.asin();
    if sb.abs() < 1.0 - 1e-12 {
        [(-r[1][2]).atan2(r[2][2]), b, (-r[0][1]).atan2(r[0][0])]
    } else {
        // gimbal lock: put the whole x-z rotation into a
        [r[2][1].atan2(r[1][1]), b, 0.0]
    }
}

/// Compose a parent offset (t_p, o_p) with a child offset (t_c, o_c) given in the parent frame.
pub(crate) fn compose(t_p: [f64; 3], o_p: [f64; 3], t_c: [f64; 3], o_c: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    if o_p == [0.0; 3] {
        // exact when the parent is not rotated
        return ([t_p[0] + t_c[0], t_p[1] + t_c[1], t_p[2] + t_c[2]], o_c);
    }
    let rp = rot_xyz(o_p);
    let d = mul_vec(&rp, t_c);
    let t = [t_p[0] + d[0], t_p[1] + d[1], t_p[2] + d[2]];
    let o = if o_c == [0.0; 3] { o_p } else { xyz_from(&mul(&rp, &rot_xyz(o_c))) };
    (t, o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xyz_round_trip() {
        for o in [[0.3, -0.2, 1.1], [-2.0, 1.0, 0.97], [3.0, -0.85, 2.57]] {
            let back = xyz_from(&rot_xyz(o));
            let (r1, r2) = (rot_xyz(o), rot_xyz(back));
            for i in 0..3 {
                for j in 0..3 {
                    assert!((r1[i][j] - r2[i][j]).abs() < 1e-12);
                }
            }
        }
    }
}
