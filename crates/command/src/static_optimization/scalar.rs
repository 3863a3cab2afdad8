//! Scalar and vector kernels shared by the solver phases: the separable objective's pieces and the
//! column/row products of A.

use super::problem::SoProblem;

#[inline]
pub(super) fn pow_abs(x: f64, p: f64) -> f64 {
    if p == 2.0 { x * x } else { x.abs().powf(p) }
}

/// ∂/∂x of w |x|^p: p w |x|^(p-1) sign x.
#[inline]
pub(super) fn grad_of(x: f64, problem: &SoProblem, i: usize) -> f64 {
    let p = problem.exponent;
    let w = problem.weight(i);
    if p == 2.0 { 2.0 * w * x } else { (p * w * x.abs().powf(p - 1.0)).copysign(x) }
}

/// Box-constrained minimiser of w|x|^p - s x: (x, dx/ds, clipped).
#[inline]
pub(super) fn primal_of(s: f64, problem: &SoProblem, i: usize) -> (f64, f64, bool) {
    let p = problem.exponent;
    let w = problem.weight(i);
    let (xf, d) = if p == 2.0 {
        (s / (2.0 * w), 1.0 / (2.0 * w))
    } else {
        let m = (s.abs() / (p * w)).powf(1.0 / (p - 1.0));
        let xf = m.copysign(s);
        // dx/ds = x / ((p - 1) s), unbounded at s = 0 for p > 2: cap it
        let cap = 1e12 / (p * (p - 1.0) * w);
        let d = if s != 0.0 {
            (xf / ((p - 1.0) * s)).min(cap)
        } else if p < 2.0 {
            0.0
        } else {
            cap
        };
        (xf, d)
    };
    let (l, u) = (problem.lower[i], problem.upper[i]);
    if xf < l {
        (l, 0.0, true)
    } else if xf > u {
        (u, 0.0, true)
    } else {
        (xf, d, false)
    }
}

#[inline]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[inline]
pub(super) fn norm2(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// (Aᵀ v)_i.
#[inline]
pub(super) fn col_dot(problem: &SoProblem, i: usize, v: &[f64]) -> f64 {
    let mut s = 0.0;
    for (k, vk) in v.iter().enumerate() {
        s += problem.a[k * problem.n_var + i] * vk;
    }
    s
}

#[inline]
pub(super) fn col_norm2(problem: &SoProblem, i: usize) -> f64 {
    (0..problem.n_eq).map(|k| problem.a(k, i).powi(2)).sum::<f64>().sqrt()
}

pub(super) fn row_scale(problem: &SoProblem, k: usize, x: &[f64]) -> f64 {
    let row = problem.a_row(k);
    let s: f64 = problem.b[k].abs() + row.iter().zip(x).map(|(a, v)| (a * v).abs()).sum::<f64>();
    s.max(f64::MIN_POSITIVE)
}
