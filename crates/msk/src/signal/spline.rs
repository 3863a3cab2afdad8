//! The natural interpolating quintic spline: Woltring's GCVSPL with degree 5 (half-order m = 3)
//! and zero error variance, as OpenSim's `GCVSpline` fits coordinates (Woltring 1986, Adv Eng
//! Softw 8:104, doi:10.1016/0141-1195(86)90098-7).
//!
//! GCVSPL fits the natural spline of order 2m that minimises
//! `Σ w_i (y_i - s(t_i))² + p ∫ (s^(m))² dt`; with zero error variance the smoothing parameter
//! goes to zero and the fit is the natural interpolating spline of degree 2m - 1 = 5: a quintic on
//! each interval, C4 at the knots, through every sample, with the natural end conditions
//! `s''' = s'''' = 0` at both ends, and a quadratic (degree m - 1) outside the knot range.

use super::SignalError;
use super::banded::BandMatrix;

/// A natural interpolating quintic spline on strictly increasing knots.
///
/// Piece `k` of `coefficients` is the polynomial `Σ_j c_j (t - t_o)^j` with origin
/// `t_o = t[max(k, 1) - 1]`: piece 0 is the quadratic extension left of `t[0]`, pieces
/// `1..n-1` cover `[t[k-1], t[k])`, piece `n` is the quadratic extension from `t[n-1]` on.
#[derive(Clone, Debug, PartialEq)]
pub struct QuinticSpline {
    t: Vec<f64>,
    coefficients: Vec<[f64; 6]>,
}

impl QuinticSpline {
    /// Fits the natural interpolating quintic spline through `(t[i], y[i])`.
    ///
    /// Times must be finite and strictly increasing, values finite. Small samples: 2 points give
    /// the straight line through them (the natural spline of order 6 is not unique below m = 3
    /// points; the line is its lowest-degree member); 3 points give the interpolating parabola
    /// (the natural spline reproduces quadratics); 4 and 5 points give the unique natural quintic
    /// spline (GCVSPL itself refuses n < 2m = 6 points; see the module notes).
    /// Errors: fewer than 2 points, length mismatch, a non-finite value, or non-increasing times
    /// (naming the index).
    ///
    /// The system for the knot values of s'' and s'''' (C1 and C3 continuity at the interior
    /// knots plus the four end conditions; s, s'' and s'''' are continuous by construction) is
    /// banded with 3 sub- and 3 super-diagonals and is solved by LU with partial pivoting in time
    /// scaled by the mean knot spacing.
    pub fn fit(t: &[f64], y: &[f64]) -> Result<Self, SignalError> {
        let n = t.len();
        if y.len() != n {
            return Err(SignalError::LengthMismatch { times: n, values: y.len() });
        }
        if n < 2 {
            return Err(SignalError::TooFewPoints { needed: 2, found: n });
        }
        if !t[0].is_finite() {
            return Err(SignalError::NotFinite { what: "time", index: 0, value: t[0] });
        }
        for i in 1..n {
            if !t[i].is_finite() || t[i] <= t[i - 1] {
                return Err(SignalError::NotIncreasing { index: i, value: t[i], prev_index: i - 1, prev: t[i - 1] });
            }
        }
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(SignalError::NotFinite { what: "value", index: i, value: y[i] });
        }

        // knot values of s'' (m) and s'''' (q) in original units
        let (m, q) = if n == 2 { (vec![0.0; 2], vec![0.0; 2]) } else { solve_moments(t, y)? };

        let mut coefficients = Vec::with_capacity(n + 1);
        let first = interval_coefficients(t, y, &m, &q, 0);
        coefficients.push([y[0], first[1], m[0] / 2.0, 0.0, 0.0, 0.0]);
        coefficients.push(first);
        for i in 1..n - 1 {
            coefficients.push(interval_coefficients(t, y, &m, &q, i));
        }
        // slope at the last knot from the last interval
        let i = n - 2;
        let h = t[i + 1] - t[i];
        let d = (y[i + 1] - y[i]) / h;
        let slope_end = d + h * (m[i] / 6.0 + m[i + 1] / 3.0) - h * h * h * (7.0 * q[i] / 360.0 + q[i + 1] / 45.0);
        coefficients.push([y[n - 1], slope_end, m[n - 1] / 2.0, 0.0, 0.0, 0.0]);
        Ok(Self { t: t.to_vec(), coefficients })
    }

    /// The knots (sample times).
    pub fn knots(&self) -> &[f64] {
        &self.t
    }

    /// Polynomial coefficients of each piece (see the type's doc for the origins).
    pub fn coefficients(&self) -> &[[f64; 6]] {
        &self.coefficients
    }

    #[inline]
    fn piece(&self, x: f64) -> (usize, f64) {
        // binary search: number of knots <= x (right-continuous at knots)
        let k = self.t.partition_point(|&tk| tk <= x);
        (k, x - self.t[k.saturating_sub(1)])
    }

    /// Spline value at `x` (quadratic natural extrapolation outside the knot range).
    pub fn value(&self, x: f64) -> f64 {
        let (k, dx) = self.piece(x);
        let c = &self.coefficients[k];
        c[0] + dx * (c[1] + dx * (c[2] + dx * (c[3] + dx * (c[4] + dx * c[5]))))
    }

    /// Derivative of the given order at `x`: order 0 is the value, orders above 5 are 0.
    /// At a knot the right-hand limit is returned (matters only for the 5th derivative, which
    /// is piecewise constant); beyond the knot range derivatives of order 3 and up are 0.
    pub fn derivative(&self, x: f64, order: usize) -> f64 {
        if order > 5 {
            return 0.0;
        }
        let (k, dx) = self.piece(x);
        let c = &self.coefficients[k];
        let mut acc = 0.0;
        for j in (order..6).rev() {
            // j! / (j - order)!
            let mut f = 1.0;
            for r in (j - order + 1)..=j {
                f *= r as f64;
            }
            acc = acc * dx + f * c[j];
        }
        acc
    }
}

/// Local polynomial of interval `i` from the knot moments.
fn interval_coefficients(t: &[f64], y: &[f64], m: &[f64], q: &[f64], i: usize) -> [f64; 6] {
    let h = t[i + 1] - t[i];
    let d = (y[i + 1] - y[i]) / h;
    let c1 = d - h * (m[i] / 3.0 + m[i + 1] / 6.0) + h * h * h * (q[i] / 45.0 + 7.0 * q[i + 1] / 360.0);
    let third = (m[i + 1] - m[i]) / h - h / 6.0 * (2.0 * q[i] + q[i + 1]);
    [y[i], c1, m[i] / 2.0, third / 6.0, q[i] / 24.0, (q[i + 1] - q[i]) / (120.0 * h)]
}

/// Solves for s'' and s'''' at the knots (n >= 3).
///
/// On `[t_i, t_i+1]` with `w = (t - t_i)/h`, s'''' is linear, s'' is the cubic with end values
/// M and second derivatives Q, and
/// `s = y_i (1-w) + y_i+1 w + h² (M_i φ(1-w) + M_i+1 φ(w)) + h⁴ (Q_i ψ(1-w) + Q_i+1 ψ(w))`,
/// `φ = (w³ - w)/6`, `ψ = (3w⁵ - 10w³ + 7w)/360`. Unknowns interleaved `[M_0, Q_0, M_1, ...]`.
fn solve_moments(t: &[f64], y: &[f64]) -> Result<(Vec<f64>, Vec<f64>), SignalError> {
    let n = t.len();
    let nu = 2 * n;
    // time scale: mean spacing, so that both equation kinds are O(1)
    let scale = (t[n - 1] - t[0]) / (n - 1) as f64;
    let hs: Vec<f64> = (0..n - 1).map(|i| (t[i + 1] - t[i]) / scale).collect();
    let ds: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / hs[i]).collect();
    let mut a = BandMatrix::zeros(nu, 3, 3);
    let mut rhs = vec![0.0; nu];

    // start: s'''(t_0) = 0, then Q_0 = 0
    let h = hs[0];
    a.set(0, 0, -1.0 / h);
    a.set(0, 1, -h / 3.0);
    a.set(0, 2, 1.0 / h);
    a.set(0, 3, -h / 6.0);
    a.set(1, 1, 1.0);
    for j in 1..n - 1 {
        let (ha, hb) = (hs[j - 1], hs[j]);
        let (r, c) = (2 * j, 2 * j - 2);
        // C1: s'(t_j-) - s'(t_j+) = 0
        a.set(r, c, ha / 6.0);
        a.set(r, c + 1, -7.0 * ha * ha * ha / 360.0);
        a.set(r, c + 2, (ha + hb) / 3.0);
        a.set(r, c + 3, -(ha * ha * ha + hb * hb * hb) / 45.0);
        a.set(r, c + 4, hb / 6.0);
        a.set(r, c + 5, -7.0 * hb * hb * hb / 360.0);
        rhs[r] = ds[j] - ds[j - 1];
        // C3: s'''(t_j-) - s'''(t_j+) = 0
        a.set(r + 1, c, -1.0 / ha);
        a.set(r + 1, c + 1, ha / 6.0);
        a.set(r + 1, c + 2, 1.0 / ha + 1.0 / hb);
        a.set(r + 1, c + 3, (ha + hb) / 3.0);
        a.set(r + 1, c + 4, -1.0 / hb);
        a.set(r + 1, c + 5, hb / 6.0);
    }
    // end: s'''(t_n-1) = 0, then Q_n-1 = 0
    let h = hs[n - 2];
    let (r, c) = (2 * n - 2, 2 * n - 4);
    a.set(r, c, -1.0 / h);
    a.set(r, c + 1, h / 6.0);
    a.set(r, c + 2, 1.0 / h);
    a.set(r, c + 3, h / 3.0);
    a.set(r + 1, c + 3, 1.0);

    a.factorize().map_err(SignalError::Singular)?;
    a.solve(&mut rhs);
    let s2 = scale * scale;
    let s4 = s2 * s2;
    let m = (0..n).map(|i| rhs[2 * i] / s2).collect();
    let q = (0..n).map(|i| rhs[2 * i + 1] / s4).collect();
    Ok((m, q))
}
