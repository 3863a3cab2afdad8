//! C²-continuous curves of quintic Bézier sections, as OpenSim 4.6's `SmoothSegmentedFunction`
//! builds and evaluates them (Millard, Uchida, Seth & Delp 2013, J Biomech Eng 135:021005,
//! doi:10.1115/1.4023390; spec `millard2012-muscle.md` §2).
//!
//! A [`SegmentedCurve`] is a list of sections that share end points, plus linear extrapolation
//! outside its domain. Evaluating it at `x` finds the section, inverts the section's `x(u)` by
//! Newton's method started from a natural cubic spline of `u` against `x` (100 samples, as
//! OpenSim's GCVSPL fit with zero smoothing), and returns `y(u)` and `dy/dx`. Curves are built
//! once (model compile time); evaluation does not allocate.

use super::SQRT_EPS;

/// Newton tolerance on `x(u) - x` (OpenSim's UTOL = 100 Eps).
const UTOL: f64 = 100.0 * f64::EPSILON;
/// Maximum Newton iterations on `u`.
const MAX_U_ITERATIONS: u32 = 20;
/// Samples of the spline that gives Newton's initial guess.
const GUESS_SAMPLES: usize = 100;

/// The control points of one section: X[0..6] and Y[0..6].
pub type ControlPoints = ([f64; 6], [f64; 6]);

/// A curve parameter or corner construction that OpenSim rejects when it builds a curve.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{curve}: expected {expected}, found {found}")]
pub struct CurveError {
    /// The curve (e.g. `ActiveForceLengthCurve`).
    pub curve: &'static str,
    /// The rule, naming the XML property where there is one.
    pub expected: String,
    /// The offending value(s).
    pub found: String,
}

/// Bernstein-form coefficients of one quintic, evaluated in OpenSim's expanded monomial order.
#[inline]
fn quintic(p: &[f64; 6], u: f64) -> f64 {
    let u2 = u * u;
    let u3 = u2 * u;
    let u4 = u3 * u;
    let u5 = u4 * u;
    p[0] * (-u5 + 5.0 * u4 - 10.0 * u3 + 10.0 * u2 - 5.0 * u + 1.0)
        + p[1] * (5.0 * u5 - 20.0 * u4 + 30.0 * u3 - 20.0 * u2 + 5.0 * u)
        + p[2] * (-10.0 * u5 + 30.0 * u4 - 30.0 * u3 + 10.0 * u2)
        + p[3] * (10.0 * u5 - 20.0 * u4 + 10.0 * u3)
        + p[4] * (-5.0 * u5 + 5.0 * u4)
        + p[5] * u5
}

/// d/du of [`quintic`], in OpenSim's order (u⁴ formed as (u²)²).
#[cfg(test)]
#[inline]
fn quintic_du(p: &[f64; 6], u: f64) -> f64 {
    let u2 = u * u;
    let u3 = u2 * u;
    let u4 = u2 * u2;
    p[0] * (-5.0 * u4 + 20.0 * u3 - 30.0 * u2 + 20.0 * u - 5.0)
        + p[1] * (25.0 * u4 - 80.0 * u3 + 90.0 * u2 - 40.0 * u + 5.0)
        + p[2] * (-50.0 * u4 + 120.0 * u3 - 90.0 * u2 + 20.0 * u)
        + p[3] * (50.0 * u4 - 80.0 * u3 + 30.0 * u2)
        + p[4] * (-25.0 * u4 + 20.0 * u3)
        + p[5] * 5.0 * u4
}

/// Monomial coefficients of a quintic in Bernstein form: x(u) = Σ_k c_k u^k.
fn monomial(p: &[f64; 6]) -> [f64; 6] {
    [
        p[0],
        5.0 * (p[1] - p[0]),
        10.0 * (p[0] - 2.0 * p[1] + p[2]),
        10.0 * (-p[0] + 3.0 * p[1] - 3.0 * p[2] + p[3]),
        5.0 * (p[0] - 4.0 * p[1] + 6.0 * p[2] - 4.0 * p[3] + p[4]),
        -p[0] + 5.0 * p[1] - 10.0 * p[2] + 10.0 * p[3] - 5.0 * p[4] + p[5],
    ]
}

/// Horner evaluation of Σ c_k u^k and of its derivative.
#[inline(always)]
fn horner(c: &[f64; 6], u: f64) -> f64 {
    c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))))
}

#[cfg(test)]
#[inline(always)]
fn horner_du(c: &[f64; 6], u: f64) -> f64 {
    c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * (5.0 * c[5]))))
}

/// Σ c_k u^k and its derivative in one Horner pass.
#[inline(always)]
fn horner_with_du(c: &[f64; 6], u: f64) -> (f64, f64) {
    let mut p = c[5];
    let mut d = 0.0;
    for k in (0..5).rev() {
        d = d * u + p;
        p = p * u + c[k];
    }
    (p, d)
}

/// Buckets of the spline's knot lookup (uniform in x).
const BUCKETS: usize = 1024;

/// The natural cubic interpolating spline (zero second derivative at both ends) of `u` against
/// `x` through the samples `u_j = j/99`, `x_j = x(u_j)`: OpenSim's initial guess for `u(x)`.
#[derive(Clone, Debug, PartialEq)]
struct GuessSpline {
    /// Knots x_j (strictly increasing).
    x: [f64; GUESS_SAMPLES],
    /// Per interval j: u = c0 + t(c1 + t(c2 + t c3)), t = x - x_j.
    c: [[f64; 4]; GUESS_SAMPLES - 1],
    /// Per bucket of width (x_99 - x_0)/BUCKETS: the last interval starting at or before the
    /// bucket's start (the interval search then only walks forward).
    first: [u8; BUCKETS],
    /// BUCKETS / (x_99 - x_0).
    inv_width: f64,
}

impl GuessSpline {
    fn new(px: &[f64; 6]) -> Self {
        let n = GUESS_SAMPLES;
        let mut x = [0.0; GUESS_SAMPLES];
        let mut u = [0.0; GUESS_SAMPLES];
        for j in 0..n {
            u[j] = j as f64 / (n - 1) as f64;
            x[j] = quintic(px, u[j]);
        }
        // second derivatives m_j: tridiagonal system with m_0 = m_{n-1} = 0 (Thomas algorithm)
        let mut h = [0.0; GUESS_SAMPLES - 1];
        for j in 0..n - 1 {
            h[j] = x[j + 1] - x[j];
        }
        let mut diag = [0.0; GUESS_SAMPLES];
        let mut rhs = [0.0; GUESS_SAMPLES];
        let mut m = [0.0; GUESS_SAMPLES];
        for j in 1..n - 1 {
            diag[j] = 2.0 * (h[j - 1] + h[j]);
            rhs[j] = 6.0 * ((u[j + 1] - u[j]) / h[j] - (u[j] - u[j - 1]) / h[j - 1]);
        }
        for j in 2..n - 1 {
            let w = h[j - 1] / diag[j - 1];
            diag[j] -= w * h[j - 1];
            rhs[j] -= w * rhs[j - 1];
        }
        for j in (1..n - 1).rev() {
            let next = if j + 1 < n - 1 { m[j + 1] } else { 0.0 };
            m[j] = (rhs[j] - h[j] * next) / diag[j];
        }
        let mut c = [[0.0; 4]; GUESS_SAMPLES - 1];
        for j in 0..n - 1 {
            let hj = h[j];
            c[j] = [
                u[j],
                (u[j + 1] - u[j]) / hj - hj * (2.0 * m[j] + m[j + 1]) / 6.0,
                m[j] / 2.0,
                (m[j + 1] - m[j]) / (6.0 * hj),
            ];
        }
        let inv_width = BUCKETS as f64 / (x[n - 1] - x[0]);
        let mut first = [0u8; BUCKETS];
        let mut j = 0usize;
        for (b, f) in first.iter_mut().enumerate() {
            let start = x[0] + b as f64 / inv_width;
            while j + 2 < n && x[j + 1] <= start {
                j += 1;
            }
            // step back so that rounding in the bucket index can never skip an interval
            *f = j.saturating_sub(1) as u8;
        }
        Self { x, c, first, inv_width }
    }

    #[inline(always)]
    fn eval(&self, x: f64) -> f64 {
        // interval j with x_j <= x < x_{j+1} (clamped to the end intervals)
        let b = ((x - self.x[0]) * self.inv_width) as usize;
        let mut j = self.first[b.min(BUCKETS - 1)] as usize;
        while j + 2 < GUESS_SAMPLES && self.x[j + 1] <= x {
            j += 1;
        }
        let t = x - self.x[j];
        let c = &self.c[j];
        c[0] + t * (c[1] + t * (c[2] + t * c[3]))
    }
}

/// One quintic Bézier section: control points, their monomial forms, and the spline guess of
/// its inverse.
#[derive(Clone, Debug, PartialEq)]
struct Section {
    x: [f64; 6],
    y: [f64; 6],
    /// Monomial coefficients of x(u) and y(u) (evaluated by Horner's rule).
    cx: [f64; 6],
    cy: [f64; 6],
    guess: Box<GuessSpline>,
}

impl Section {
    fn new(x: [f64; 6], y: [f64; 6]) -> Self {
        Self { guess: Box::new(GuessSpline::new(&x)), cx: monomial(&x), cy: monomial(&y), x, y }
    }

    /// The parameter u in [0, 1] with x(u) = x (OpenSim's Newton from the spline guess), and
    /// dx/du there.
    #[inline(always)]
    fn u_at(&self, x: f64) -> (f64, f64) {
        let mut u = self.guess.eval(x).clamp(0.0, 1.0);
        let (mut f, mut d) = horner_with_du(&self.cx, u);
        f -= x;
        let mut iter = 0;
        while f.abs() > UTOL && iter < MAX_U_ITERATIONS {
            if d == 0.0 {
                break;
            }
            u = (u - f / d).clamp(0.0, 1.0);
            (f, d) = horner_with_du(&self.cx, u);
            f -= x;
            iter += 1;
        }
        (u, d)
    }
}

/// A curve made of quintic Bézier sections with linear extrapolation outside `[x0, x1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentedCurve {
    sections: Vec<Section>,
    /// X[5] of every section (the section search reads only these).
    ends: Vec<f64>,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    dydx0: f64,
    dydx1: f64,
}

/// The six control points of a C-shaped corner between two points with given slopes
/// (spec §2.2): the tangent lines' intersection, pulled towards by `curviness` c ∈ [0, 1]
/// (already mapped, c = 0.1 + 0.8·curviness), inner control points doubled.
pub(crate) fn corner(
    curve: &'static str,
    (x0, y0, s0): (f64, f64, f64),
    (x1, y1, s1): (f64, f64, f64),
    c: f64,
) -> Result<ControlPoints, CurveError> {
    if !(0.0..=1.0).contains(&c) {
        return Err(CurveError { curve, expected: "a curviness in [0, 1]".into(), found: format!("{c}") });
    }
    let xc = if (s0 - s1).abs() > SQRT_EPS { (y1 - y0 - x1 * s1 + x0 * s0) / (s0 - s1) } else { (x0 + x1) / 2.0 };
    let yc = (xc - x1) * s1 + y1;
    let a = (xc - x0) * (xc - x0) + (yc - y0) * (yc - y0);
    let b = (xc - x1) * (xc - x1) + (yc - y1) * (yc - y1);
    let d = (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0);
    if !(d > a && d > b) {
        return Err(CurveError {
            curve,
            expected: "a C-shaped corner (the tangent intersection between the end points)".into(),
            found: format!("points ({x0}, {y0}) slope {s0} and ({x1}, {y1}) slope {s1}"),
        });
    }
    let x0m = x0 + c * (xc - x0);
    let y0m = y0 + c * (yc - y0);
    let x1m = x1 + c * (xc - x1);
    let y1m = y1 + c * (yc - y1);
    Ok(([x0, x0m, x0m, x1m, x1m, x1], [y0, y0m, y0m, y1m, y1m, y1]))
}

impl SegmentedCurve {
    /// A curve from its sections' control points `(X_i, Y_i)` (consecutive sections share end
    /// points); outside the domain it continues linearly from the end values with the end
    /// slopes `dydx0`, `dydx1`.
    pub(crate) fn new(sections: &[ControlPoints], dydx0: f64, dydx1: f64) -> Self {
        let first = &sections[0];
        let last = &sections[sections.len() - 1];
        Self {
            x0: first.0[0],
            x1: last.0[5],
            y0: first.1[0],
            y1: last.1[5],
            dydx0,
            dydx1,
            ends: sections.iter().map(|(x, _)| x[5]).collect(),
            sections: sections.iter().map(|(x, y)| Section::new(*x, *y)).collect(),
        }
    }

    /// The same curve with x and y swapped in every section (the inverse of a monotonic
    /// curve), with the given end values and slopes.
    pub(crate) fn swapped(sections: &[ControlPoints], y0: f64, y1: f64, dydx0: f64, dydx1: f64) -> Self {
        let swapped: Vec<ControlPoints> = sections.iter().map(|(x, y)| (*y, *x)).collect();
        let mut c = Self::new(&swapped, dydx0, dydx1);
        c.y0 = y0;
        c.y1 = y1;
        c
    }

    /// Domain `[x0, x1]` of the Bézier part.
    pub fn domain(&self) -> [f64; 2] {
        [self.x0, self.x1]
    }

    /// Control points of every section, `(X_i, Y_i)`.
    pub fn control_points(&self) -> Vec<ControlPoints> {
        self.sections.iter().map(|s| (s.x, s.y)).collect()
    }

    /// Value and first derivative at `x` (both from one Newton solve for u).
    #[inline(always)]
    pub fn eval(&self, x: f64) -> (f64, f64) {
        if !(x >= self.x0 && x <= self.x1) {
            return self.extrapolate(x);
        }
        let s = self.section_at(x);
        let (u, dx_du) = s.u_at(x);
        let (y, dy_du) = horner_with_du(&s.cy, u);
        (y, dy_du / dx_du)
    }

    /// Value at `x`.
    #[inline(always)]
    pub fn value(&self, x: f64) -> f64 {
        if !(x >= self.x0 && x <= self.x1) {
            return self.extrapolate(x).0;
        }
        let s = self.section_at(x);
        horner(&s.cy, s.u_at(x).0)
    }

    /// Outside the domain (or NaN): the linear continuation and its slope.
    #[cold]
    fn extrapolate(&self, x: f64) -> (f64, f64) {
        if x < self.x0 {
            (self.y0 + self.dydx0 * (x - self.x0), self.dydx0)
        } else if x > self.x1 {
            (self.y1 + self.dydx1 * (x - self.x1), self.dydx1)
        } else {
            (f64::NAN, f64::NAN)
        }
    }

    /// The first section with X[0] <= x < X[5] (x in the domain; sections are contiguous, so
    /// the first whose end exceeds x); the last one at x = x1.
    #[inline(always)]
    fn section_at(&self, x: f64) -> &Section {
        let last = self.ends.len() - 1;
        let mut i = 0;
        while i < last && x >= self.ends[i] {
            i += 1;
        }
        &self.sections[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monomial_form_is_the_bernstein_form() {
        let p = [0.3, 0.35, 0.35, 0.9, 0.9, 1.2];
        let c = monomial(&p);
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            assert!((horner(&c, u) - quintic(&p, u)).abs() < 1e-14, "{} vs {}", horner(&c, u), quintic(&p, u));
            let d = quintic_du(&p, u);
            assert!((horner_du(&c, u) - d).abs() < 1e-13 * d.abs().max(1.0), "{} vs {d}", horner_du(&c, u));
            let (v, dv) = horner_with_du(&c, u);
            assert!((v - horner(&c, u)).abs() < 1e-15 && (dv - d).abs() < 1e-13 * d.abs().max(1.0));
        }
    }

    #[test]
    fn spline_guess_interpolates_its_samples() {
        let x = [0.0, 0.1, 0.1, 0.8, 0.8, 1.0];
        let g = GuessSpline::new(&x);
        for j in 0..GUESS_SAMPLES {
            let u = j as f64 / 99.0;
            assert!((g.eval(quintic(&x, u)) - u).abs() < 1e-14, "sample {j}");
        }
    }

    #[test]
    fn section_inverse_is_exact_to_utol() {
        let (x, y) = corner("test", (0.0, 0.0, 0.0), (1.0, 1.0, 3.0), 0.5).unwrap();
        let c = SegmentedCurve::new(&[(x, y)], 0.0, 3.0);
        for k in 0..=200 {
            let xq = k as f64 / 200.0;
            let s = c.section_at(xq);
            let (u, _) = s.u_at(xq);
            assert!((horner(&s.cx, u) - xq).abs() <= UTOL, "x = {xq}");
            assert!((quintic(&s.x, u) - xq).abs() <= 2.0 * UTOL, "x = {xq}");
        }
        // linear outside, continuous at the ends
        assert_eq!(c.eval(-1.0), (0.0, 0.0));
        assert!((c.eval(2.0).0 - 4.0).abs() < 1e-15);
        assert!((c.value(1.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn derivative_matches_finite_differences() {
        let (x, y) = corner("test", (0.0, 0.0, 0.2), (1.0, 1.0, 5.0), 0.7).unwrap();
        let c = SegmentedCurve::new(&[(x, y)], 0.2, 5.0);
        for k in 1..100 {
            let xq = k as f64 / 100.0;
            let h = 1e-6;
            let fd = (c.value(xq + h) - c.value(xq - h)) / (2.0 * h);
            let (_, d) = c.eval(xq);
            assert!((fd - d).abs() < 1e-6 * d.abs().max(1.0), "x = {xq}: {fd} vs {d}");
        }
    }

    #[test]
    fn non_c_shaped_corner_is_rejected() {
        // tangent intersection far beyond the end points
        let e = corner("TestCurve", (0.0, 0.0, 1.0), (1.0, 1.0, 1.0 + 1e-3), 0.5).unwrap_err();
        assert!(e.to_string().contains("TestCurve") && e.to_string().contains("C-shaped"), "{e}");
        assert!(corner("TestCurve", (0.0, 0.0, 0.0), (1.0, 1.0, 2.0), 1.5).is_err());
    }
}
