//! One equality (one tracked coordinate, the paper's case): safeguarded Newton / secant / bisection on
//! the monotone scalar map λ ↦ c·x(λ), piecewise linear for p = 2 so that Newton is exact once in the
//! right segment; an out-of-reach target saturates every helping variable in closed form.

use super::StaticOptimizer;
use super::problem::SoProblem;
use super::scalar::{grad_of, primal_of};

impl StaticOptimizer {
    /// Returns (iterations, saturation phase ran, converged).
    pub(super) fn solve_one(&mut self, problem: &SoProblem, x: &mut [f64]) -> (usize, bool, bool) {
        let n = problem.n_var;
        let c = problem.a_row(0);
        let b = problem.b[0];
        // reachable range of c·x over the box
        let (mut reach_lo, mut reach_hi) = (0.0f64, 0.0f64);
        for i in 0..n {
            let (l, u) = (problem.lower[i], problem.upper[i]);
            if c[i] > 0.0 {
                reach_hi += c[i] * u;
                reach_lo += c[i] * l;
            } else if c[i] < 0.0 {
                reach_hi += c[i] * l;
                reach_lo += c[i] * u;
            }
        }
        if b >= reach_hi || b <= reach_lo {
            // saturate toward the target: the least-residual point; c_i = 0 variables minimise the objective
            let up = b >= reach_hi;
            let mut lam = if up { f64::NEG_INFINITY } else { f64::INFINITY };
            for i in 0..n {
                if c[i] == 0.0 {
                    x[i] = primal_of(0.0, problem, i).0;
                    continue;
                }
                let to_upper = (c[i] > 0.0) == up;
                x[i] = if to_upper { problem.upper[i] } else { problem.lower[i] };
                // multiplier at which this variable just saturates
                let l_i = grad_of(x[i], problem, i) / c[i];
                lam = if up { lam.max(l_i) } else { lam.min(l_i) };
            }
            self.lambda[0] = if lam.is_finite() { lam } else { 0.0 };
            return (0, true, true);
        }
        // bracket: at lam_hi (lam_lo) every variable with c_i != 0 saturates at the upper (lower) end of c·x
        let (mut lam_lo, mut lam_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        if reach_hi.is_finite() {
            lam_hi = f64::NEG_INFINITY;
            for i in 0..n {
                if c[i] != 0.0 {
                    let xb = if c[i] > 0.0 { problem.upper[i] } else { problem.lower[i] };
                    lam_hi = lam_hi.max(grad_of(xb, problem, i) / c[i]);
                }
            }
        }
        if reach_lo.is_finite() {
            lam_lo = f64::INFINITY;
            for i in 0..n {
                if c[i] != 0.0 {
                    let xb = if c[i] > 0.0 { problem.lower[i] } else { problem.upper[i] };
                    lam_lo = lam_lo.min(grad_of(xb, problem, i) / c[i]);
                }
            }
        }
        let (mut phi_lo, mut phi_hi) = (reach_lo, reach_hi);
        let mut lam = self.lambda[0];
        if !(lam > lam_lo && lam < lam_hi) {
            lam = if lam_lo.is_finite() && lam_hi.is_finite() {
                0.5 * (lam_lo + lam_hi)
            } else if lam_lo.is_finite() {
                lam_lo.max(0.0) + 1.0
            } else if lam_hi.is_finite() {
                lam_hi.min(0.0) - 1.0
            } else {
                0.0
            };
        }
        let mut last_was_secant = false;
        let mut converged = false;
        let mut iterations = 0;
        while iterations < self.max_iterations {
            iterations += 1;
            // evaluate phi(lam) = c·x(lam) and its slope
            let (mut phi, mut slope, mut scale) = (0.0, 0.0, b.abs());
            for i in 0..n {
                let (xi, di, _) = primal_of(lam * c[i], problem, i);
                x[i] = xi;
                phi += c[i] * xi;
                slope += c[i] * c[i] * di;
                scale += (c[i] * xi).abs();
            }
            let r = b - phi;
            if r.abs() <= self.tolerance * scale {
                converged = true;
                break;
            }
            if r > 0.0 {
                lam_lo = lam;
                phi_lo = phi;
            } else {
                lam_hi = lam;
                phi_hi = phi;
            }
            if lam_hi - lam_lo <= 4.0 * f64::EPSILON * lam.abs().max(f64::MIN_POSITIVE) {
                // bracket at round-off: nothing better is representable
                converged = r.abs() <= 1e3 * self.tolerance * scale;
                break;
            }
            let newton = if slope > 0.0 { lam + r / slope } else { f64::NAN };
            let next = if newton > lam_lo && newton < lam_hi {
                last_was_secant = false;
                newton
            } else if lam_lo.is_finite() && lam_hi.is_finite() {
                let secant = lam_lo + (b - phi_lo) * (lam_hi - lam_lo) / (phi_hi - phi_lo);
                let width = lam_hi - lam_lo;
                if !last_was_secant && secant > lam_lo + 1e-3 * width && secant < lam_hi - 1e-3 * width {
                    last_was_secant = true;
                    secant
                } else {
                    last_was_secant = false;
                    0.5 * (lam_lo + lam_hi)
                }
            } else {
                // one side open: step out geometrically
                let jump = 2.0 * (lam.abs() + 1.0);
                if r > 0.0 { lam + jump } else { lam - jump }
            };
            lam = next;
        }
        self.lambda[0] = lam;
        (iterations, false, converged)
    }
}
