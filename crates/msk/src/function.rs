//! 1-D functions of OpenSim models, evaluated with their first two derivatives.
//!
//! `SimmSpline` (also read for `NaturalCubicSpline`) is SIMM's cubic spline with its own end
//! conditions and linear extrapolation, as OpenSim computes it (osim-format.md §3).

/// A function of one argument, as used by joint transform axes and moving path points.
#[derive(Clone, Debug, PartialEq)]
pub enum Function {
    /// `f = value`.
    Constant(f64),
    /// `f = slope·x + intercept`.
    Linear {
        /// Slope.
        slope: f64,
        /// Value at 0.
        intercept: f64,
    },
    /// SIMM cubic spline through the knots, extrapolated linearly.
    SimmSpline(CubicSpline),
    /// Piecewise-linear interpolation, extrapolated linearly.
    PiecewiseLinear(CubicSpline),
    /// Polynomial, coefficients highest order first.
    Polynomial(Vec<f64>),
    /// `scale · inner(x)`.
    Multiplier(Box<Function>, f64),
}

/// Knots and per-interval cubic coefficients: on `[x_k, x_{k+1}]`,
/// `f = y_k + dx (b_k + dx (c_k + dx d_k))`, `dx = x - x_k`.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

/// Why a spline could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FunctionError {
    /// `x` and `y` differ in length, or there are fewer than two knots.
    #[error("a spline needs at least 2 knots with as many y values as x values (found {nx} x and {ny} y)")]
    BadKnots {
        /// Number of x values.
        nx: usize,
        /// Number of y values.
        ny: usize,
    },
    /// A knot is not finite or the knots do not increase.
    #[error("spline knots must be finite and strictly increasing (knot {index}: {value})")]
    NotIncreasing {
        /// Index of the offending knot.
        index: usize,
        /// Its value.
        value: f64,
    },
}

const TINY: f64 = 1e-7;

fn check_knots(x: &[f64], y: &[f64]) -> Result<(), FunctionError> {
    if x.len() != y.len() || x.len() < 2 {
        return Err(FunctionError::BadKnots { nx: x.len(), ny: y.len() });
    }
    for i in 0..x.len() {
        let bad = !x[i].is_finite() || !y[i].is_finite() || (i > 0 && x[i] <= x[i - 1]);
        if bad {
            return Err(FunctionError::NotIncreasing { index: i, value: x[i] });
        }
    }
    Ok(())
}

impl CubicSpline {
    /// SIMM's natural-ish cubic spline (osim-format.md §3, "SimmSpline coefficients").
    pub fn simm(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        check_knots(x, y)?;
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n == 2 {
            let t = (y[1] - y[0]) / (x[1] - x[0]).max(TINY);
            b[0] = t;
            b[1] = t;
            return Ok(Self { x: x.to_vec(), y: y.to_vec(), b, c, d });
        }
        let nm1 = n - 1;
        // tridiagonal system
        d[0] = (x[1] - x[0]).max(TINY);
        c[1] = (y[1] - y[0]) / d[0];
        for i in 1..nm1 {
            d[i] = (x[i + 1] - x[i]).max(TINY);
            b[i] = 2.0 * (d[i - 1] + d[i]);
            c[i + 1] = (y[i + 1] - y[i]) / d[i];
            c[i] = c[i + 1] - c[i];
        }
        // end conditions
        b[0] = -d[0];
        b[nm1] = -d[n - 2];
        c[0] = 0.0;
        c[nm1] = 0.0;
        if n > 3 {
            let d31 = (x[3] - x[1]).max(TINY);
            let d20 = (x[2] - x[0]).max(TINY);
            let d1 = (x[nm1] - x[n - 3]).max(TINY);
            let d2 = (x[n - 2] - x[n - 4]).max(TINY);
            let d30 = (x[3] - x[0]).max(TINY);
            let d3 = (x[nm1] - x[n - 4]).max(TINY);
            c[0] = c[2] / d31 - c[1] / d20;
            c[nm1] = c[n - 2] / d1 - c[n - 3] / d2;
            c[0] = c[0] * d[0] * d[0] / d30;
            c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / d3;
        }
        // forward elimination
        for i in 1..n {
            let t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        // back substitution
        c[nm1] /= b[nm1];
        for i in (0..nm1).rev() {
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
        }
        // coefficients
        b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1]);
        for i in 0..nm1 {
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
            d[i] = (c[i + 1] - c[i]) / d[i];
            c[i] *= 3.0;
        }
        c[nm1] *= 3.0;
        d[nm1] = d[n - 2];
        Ok(Self { x: x.to_vec(), y: y.to_vec(), b, c, d })
    }

    /// Piecewise-linear interpolation through the knots (OpenSim PiecewiseLinearFunction).
    pub fn piecewise_linear(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        check_knots(x, y)?;
        let n = x.len();
        let mut b = vec![0.0; n];
        for i in 0..n - 1 {
            b[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]).max(TINY);
        }
        b[n - 1] = b[n - 2];
        Ok(Self { x: x.to_vec(), y: y.to_vec(), b, c: vec![0.0; n], d: vec![0.0; n] })
    }

    /// The knots.
    pub fn knots(&self) -> (&[f64], &[f64]) {
        (&self.x, &self.y)
    }

    /// Value and first two derivatives at `x`.
    pub fn eval(&self, x: f64) -> [f64; 3] {
        let n = self.x.len();
        let (x0, xn) = (self.x[0], self.x[n - 1]);
        // linear extrapolation with the end slopes
        if x < x0 {
            if (x - x0).abs() <= 2e-13 {
                return [self.y[0], self.b[0], 0.0];
            }
            return [self.y[0] + (x - x0) * self.b[0], self.b[0], 0.0];
        }
        if x > xn {
            if (x - xn).abs() <= 2e-13 {
                return [self.y[n - 1], self.b[n - 1], 0.0];
            }
            return [self.y[n - 1] + (x - xn) * self.b[n - 1], self.b[n - 1], 0.0];
        }
        if (x - x0).abs() <= 2e-13 {
            return [self.y[0], self.b[0], 2.0 * self.c[0]];
        }
        if (x - xn).abs() <= 2e-13 {
            return [self.y[n - 1], self.b[n - 1], 2.0 * self.c[n - 1]];
        }
        // bisection for the interval
        let (mut lo, mut hi) = (0usize, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if x >= self.x[mid] {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let k = lo;
        let dx = x - self.x[k];
        let (b, c, d) = (self.b[k], self.c[k], self.d[k]);
        [self.y[k] + dx * (b + dx * (c + dx * d)), b + 2.0 * c * dx + 3.0 * d * dx * dx, 2.0 * c + 6.0 * d * dx]
    }
}

impl Function {
    /// Value and first two derivatives `[f, f', f'']` at `x`.
    pub fn eval(&self, x: f64) -> [f64; 3] {
        match self {
            Function::Constant(v) => [*v, 0.0, 0.0],
            Function::Linear { slope, intercept } => [slope * x + intercept, *slope, 0.0],
            Function::SimmSpline(s) | Function::PiecewiseLinear(s) => s.eval(x),
            Function::Polynomial(c) => {
                // Horner for value and derivatives
                let (mut f, mut d1, mut d2) = (0.0, 0.0, 0.0);
                for &a in c {
                    d2 = d2 * x + 2.0 * d1;
                    d1 = d1 * x + f;
                    f = f * x + a;
                }
                [f, d1, d2]
            }
            Function::Multiplier(inner, scale) => {
                let v = inner.eval(x);
                [scale * v[0], scale * v[1], scale * v[2]]
            }
        }
    }

    /// Value at `x`.
    #[inline]
    pub fn value(&self, x: f64) -> f64 {
        match self {
            Function::Constant(v) => *v,
            Function::Linear { slope, intercept } => slope * x + intercept,
            _ => self.eval(x)[0],
        }
    }

    /// True if this is `x ↦ ±x` (OpenSim then calls the coordinate rotational or translational).
    pub fn is_unit_linear(&self) -> bool {
        matches!(self, Function::Linear { slope, intercept } if slope.abs() == 1.0 && *intercept == 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simm_spline_interpolates_and_extrapolates_linearly() {
        let x = [0.0, 0.5, 1.0, 1.7, 2.0, 3.0];
        let y = [0.0, 0.3, 0.1, -0.4, 0.2, 1.0];
        let s = CubicSpline::simm(&x, &y).unwrap();
        for i in 0..x.len() {
            assert!((s.eval(x[i])[0] - y[i]).abs() < 1e-12);
        }
        // continuity of value and slope at an interior knot
        let a = s.eval(1.0 - 1e-9);
        let b = s.eval(1.0 + 1e-9);
        assert!((a[0] - b[0]).abs() < 1e-8 && (a[1] - b[1]).abs() < 1e-6);
        let e = s.eval(4.0);
        let end = s.eval(3.0);
        assert!((e[0] - (end[0] + end[1])).abs() < 1e-12);
    }

    #[test]
    fn polynomial_derivatives() {
        // 2x^3 - x + 4
        let p = Function::Polynomial(vec![2.0, 0.0, -1.0, 4.0]);
        let v = p.eval(1.5);
        assert!((v[0] - (2.0 * 3.375 - 1.5 + 4.0)).abs() < 1e-14);
        assert!((v[1] - (6.0 * 2.25 - 1.0)).abs() < 1e-14);
        assert!((v[2] - 18.0).abs() < 1e-14);
    }

    #[test]
    fn bad_knots_are_errors() {
        assert!(CubicSpline::simm(&[0.0], &[1.0]).is_err());
        assert!(CubicSpline::simm(&[0.0, 0.0, 1.0], &[1.0, 2.0, 3.0]).is_err());
    }
}
