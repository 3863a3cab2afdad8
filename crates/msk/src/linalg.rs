//! Small dense linear algebra on row-major slices, without allocation: the Cholesky factorisation
//! the mass matrix and the static-optimisation dual Newton steps need.

/// Cholesky factor of `h + shift·I` (symmetric positive definite, `n × n` row-major) into the
/// lower triangle of `l` (row-major `n × n`; the upper triangle is not touched). Returns false if
/// the matrix is not positive definite (a pivot <= 0 or NaN).
pub fn cholesky_factor(h: &[f64], shift: f64, n: usize, l: &mut [f64]) -> bool {
    for i in 0..n {
        for j in 0..=i {
            let mut sum = h[i * n + j] + if i == j { shift } else { 0.0 };
            for k in 0..j {
                sum -= l[i * n + k] * l[j * n + k];
            }
            if i == j {
                if sum.is_nan() || sum <= 0.0 {
                    return false;
                }
                l[i * n + i] = sum.sqrt();
            } else {
                l[i * n + j] = sum / l[j * n + j];
            }
        }
    }
    true
}

/// Solves `L Lᵀ y = v` in place, `l` from [`cholesky_factor`].
pub fn cholesky_solve(l: &[f64], n: usize, v: &mut [f64]) {
    for i in 0..n {
        let mut sum = v[i];
        for k in 0..i {
            sum -= l[i * n + k] * v[k];
        }
        v[i] = sum / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut sum = v[i];
        for k in i + 1..n {
            sum -= l[k * n + i] * v[k];
        }
        v[i] = sum / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_spd_system() {
        let h = [4.0, 2.0, 0.6, 2.0, 5.0, 1.0, 0.6, 1.0, 3.0];
        let mut l = [0.0; 9];
        assert!(cholesky_factor(&h, 0.0, 3, &mut l));
        let x = [1.0, -2.0, 0.5];
        let mut v = [0.0; 3];
        for i in 0..3 {
            v[i] = (0..3).map(|j| h[i * 3 + j] * x[j]).sum();
        }
        cholesky_solve(&l, 3, &mut v);
        for i in 0..3 {
            assert!((v[i] - x[i]).abs() < 1e-14);
        }
        assert!(!cholesky_factor(&[1.0, 2.0, 2.0, 1.0], 0.0, 2, &mut [0.0; 4]));
    }
}
