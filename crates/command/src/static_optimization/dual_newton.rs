//! Several equalities: dual Newton with a regularised generalised Hessian A D Aᵀ, a Levenberg-Marquardt
//! shift for rank-deficient A and an exact line search. `solve_many` hands an
//! out-of-reach target to the saturation phase (`saturation.rs`), which reuses `dual_newton`.

use super::StaticOptimizer;
use super::problem::SoProblem;
use super::scalar::{col_dot, dot, pow_abs, primal_of};
use exo_msk::linalg::{cholesky_factor as cholesky, cholesky_solve};

/// Result of an inner dual Newton run.
#[derive(Debug, Clone, Copy)]
#[allow(dead_code)]
pub(super) struct NewtonRun {
    pub(super) converged: bool,
    pub(super) infeasible: bool,
    pub(super) iterations: usize,
}

impl StaticOptimizer {
    /// Several equalities. Returns (iterations, saturation phase ran, converged).
    pub(super) fn solve_many(&mut self, problem: &SoProblem, x: &mut [f64]) -> (usize, bool, bool) {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        let p = problem.exponent;
        let mut h_nom = 0.0f64;
        for i in 0..n_var {
            self.nominal[i] = 1.0 / (p * (p - 1.0) * problem.weight(i));
            self.fixed[i] = false;
        }
        for k in 0..n_eq {
            let row = problem.a_row(k);
            let d: f64 = (0..n_var).map(|i| row[i] * row[i] * self.nominal[i]).sum();
            h_nom = h_nom.max(d);
        }
        if h_nom == 0.0 {
            // A = 0: nothing can move A x; the objective alone decides
            for i in 0..n_var {
                x[i] = primal_of(0.0, problem, i).0;
            }
            self.lambda[..n_eq].fill(0.0);
            return (0, true, true);
        }
        self.target[..n_eq].copy_from_slice(problem.b);
        if !self.warm_start || self.lambda_valid_for != n_eq {
            self.cold_start(problem, h_nom);
        }
        let run = self.dual_newton(problem, x, 0.0, 1e-8, true, self.max_iterations);
        if run.converged {
            return (run.iterations, false, true);
        }
        self.saturation_phase(problem, x, h_nom, run.iterations)
    }

    /// Cold start: multipliers of the problem without bounds at nominal curvature, (A N Aᵀ) λ = b.
    pub(super) fn cold_start(&mut self, problem: &SoProblem, h_nom: f64) {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        for k in 0..n_eq {
            for m in k..n_eq {
                let (rk, rm) = (problem.a_row(k), problem.a_row(m));
                let h: f64 = (0..n_var).map(|i| rk[i] * rm[i] * self.nominal[i]).sum();
                self.hess[k * n_eq + m] = h;
                self.hess[m * n_eq + k] = h;
            }
        }
        self.lambda[..n_eq].copy_from_slice(problem.b);
        if cholesky(&self.hess[..n_eq * n_eq], 1e-10 * h_nom, n_eq, &mut self.chol[..n_eq * n_eq]) {
            cholesky_solve(&self.chol[..n_eq * n_eq], n_eq, &mut self.lambda[..n_eq]);
        } else {
            self.lambda[..n_eq].fill(0.0);
        }
    }

    /// Evaluate x(λ) for the free variables (fixed ones keep their x), the derivative D, the
    /// regularised dual value and gradient g = target - A x - eps·λ. Uses `lam` as λ.
    fn evaluate(
        problem: &SoProblem,
        lam: &[f64],
        target: &[f64],
        eps: f64,
        fixed: &[bool],
        x: &mut [f64],
        deriv: &mut [f64],
        clipped: &mut [bool],
        grad: &mut [f64],
    ) -> f64 {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        let p = problem.exponent;
        let mut value = 0.0;
        for i in 0..n_var {
            if fixed[i] {
                deriv[i] = 0.0;
                clipped[i] = false;
                continue;
            }
            let s = col_dot(problem, i, lam);
            let (xi, di, ci) = primal_of(s, problem, i);
            x[i] = xi;
            deriv[i] = di;
            clipped[i] = ci;
            value += problem.weight(i) * pow_abs(xi, p) - s * xi;
        }
        for k in 0..n_eq {
            let row = problem.a_row(k);
            let mut ax = 0.0;
            for i in 0..n_var {
                if !fixed[i] {
                    ax += row[i] * x[i];
                }
            }
            grad[k] = target[k] - ax - eps * lam[k];
            value += target[k] * lam[k] - 0.5 * eps * lam[k] * lam[k];
        }
        value
    }

    /// True if direction v certifies that `self.target` is out of reach of the free variables:
    /// vᵀtarget > max over the box of vᵀ A x (then the dual is unbounded along v).
    fn certifies_infeasible(&self, problem: &SoProblem, v: &[f64]) -> bool {
        let n_var = problem.n_var;
        let (mut sup, mut scale) = (0.0, 0.0);
        for i in 0..n_var {
            if self.fixed[i] {
                continue;
            }
            let c = col_dot(problem, i, v);
            let xb = if c > 0.0 {
                problem.upper[i]
            } else if c < 0.0 {
                problem.lower[i]
            } else {
                continue;
            };
            if !xb.is_finite() {
                return false;
            }
            sup += c * xb;
            scale += (c * xb).abs();
        }
        let vt = dot(v, &self.target[..problem.n_eq]);
        vt - sup > 1e-9 * (scale + vt.abs())
    }

    /// Dual Newton on max_λ d(λ) - eps/2 ||λ||² with target `self.target`, free variables only, with an
    /// exact line search (a monotone 1-D root along the Newton direction). `delta` adds delta·nominal
    /// curvature for clipped variables (keeps the step finite in saturated directions). With
    /// `check_infeasible` (eps = 0) the run stops as soon as the residual or the step direction certifies
    /// that the target is out of reach.
    pub(super) fn dual_newton(
        &mut self,
        problem: &SoProblem,
        x: &mut [f64],
        eps: f64,
        delta: f64,
        check_infeasible: bool,
        max_iter: usize,
    ) -> NewtonRun {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        let mut iterations = 0;
        loop {
            Self::evaluate(
                problem,
                &self.lambda[..n_eq],
                &self.target[..n_eq],
                eps,
                &self.fixed[..n_var],
                x,
                &mut self.deriv[..n_var],
                &mut self.clipped[..n_var],
                &mut self.grad[..n_eq],
            );
            // convergence: primal residual (eps = 0) or regularised gradient small against the row scale
            let mut done = true;
            let mut near = true;
            for k in 0..n_eq {
                let mut scale = self.target[k].abs();
                let row = problem.a_row(k);
                for i in 0..n_var {
                    if !self.fixed[i] {
                        scale += (row[i] * x[i]).abs();
                    }
                }
                scale += (eps * self.lambda[k]).abs();
                if self.grad[k].abs() > self.tolerance * scale.max(f64::MIN_POSITIVE) {
                    done = false;
                }
                if self.grad[k].abs() > 1e3 * self.tolerance * scale.max(f64::MIN_POSITIVE) {
                    near = false;
                }
            }
            if done {
                return NewtonRun { converged: true, infeasible: false, iterations };
            }
            if iterations >= max_iter {
                return NewtonRun { converged: false, infeasible: false, iterations };
            }
            iterations += 1;
            if check_infeasible && self.certifies_infeasible(problem, &self.grad[..n_eq]) {
                return NewtonRun { converged: false, infeasible: true, iterations };
            }
            // generalised Hessian H = A (D + delta N[clipped]) Aᵀ + eps I (upper triangle, then mirror)
            let mut trace = 0.0;
            for k in 0..n_eq {
                for m in k..n_eq {
                    let (rk, rm) = (problem.a_row(k), problem.a_row(m));
                    let mut h = 0.0;
                    for i in 0..n_var {
                        if self.fixed[i] {
                            continue;
                        }
                        let d = if self.clipped[i] { delta * self.nominal[i] } else { self.deriv[i] };
                        h += rk[i] * rm[i] * d;
                    }
                    self.hess[k * n_eq + m] = h;
                    self.hess[m * n_eq + k] = h;
                }
                self.hess[k * n_eq + k] += eps;
                trace += self.hess[k * n_eq + k];
            }
            // Cholesky with Levenberg-Marquardt shift for rank-deficient A
            let mut mu = 1e-11 * trace.max(f64::MIN_POSITIVE);
            let mut factored = false;
            for _ in 0..40 {
                if cholesky(&self.hess[..n_eq * n_eq], mu, n_eq, &mut self.chol[..n_eq * n_eq]) {
                    factored = true;
                    break;
                }
                mu *= 100.0;
            }
            if !factored {
                return NewtonRun { converged: false, infeasible: false, iterations };
            }
            self.step[..n_eq].copy_from_slice(&self.grad[..n_eq]);
            cholesky_solve(&self.chol[..n_eq * n_eq], n_eq, &mut self.step[..n_eq]);
            if check_infeasible && self.certifies_infeasible(problem, &self.step[..n_eq]) {
                return NewtonRun { converged: false, infeasible: true, iterations };
            }
            let t = self.exact_line_search(problem, x, eps);
            if t.is_nan() || t <= 0.0 {
                // no representable ascent: converged to round-off if the residual is nearly there
                return NewtonRun { converged: near, infeasible: false, iterations };
            }
            for k in 0..n_eq {
                self.lambda[k] += t * self.step[k];
            }
        }
    }

    /// Step length t > 0 along `self.step` from `self.lambda` where the directional derivative
    /// φ'(t) = Δᵀ(target - A x(λ + tΔ)) - eps Δᵀ(λ + tΔ) (monotone decreasing) is small and >= 0,
    /// so the dual increases. Returns 0 if no ascent exists.
    fn exact_line_search(&mut self, problem: &SoProblem, x0: &[f64], eps: f64) -> f64 {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        // s_i(t) = s_base_i + t c_i for the free variables
        for i in 0..n_var {
            if self.fixed[i] {
                self.x_trial[i] = 0.0;
                self.deriv[i] = 0.0;
                continue;
            }
            self.x_trial[i] = col_dot(problem, i, &self.lambda[..n_eq]);
            self.deriv[i] = col_dot(problem, i, &self.step[..n_eq]);
        }
        let step = &self.step[..n_eq];
        // difference form against x0 = x(λ) keeps φ accurate when the step is tiny
        let f0 = dot(step, &self.grad[..n_eq]);
        let beta = eps * dot(step, step);
        let (s_base, c_dir, fixed) = (&self.x_trial, &self.deriv, &self.fixed);
        let phi = |t: f64| -> (f64, f64) {
            let (mut v, mut dv) = (f0 - beta * t, -beta);
            for i in 0..n_var {
                if fixed[i] || c_dir[i] == 0.0 {
                    continue;
                }
                let (xi, di, _) = primal_of(s_base[i] + t * c_dir[i], problem, i);
                v -= c_dir[i] * (xi - x0[i]);
                dv -= c_dir[i] * c_dir[i] * di;
            }
            (v, dv)
        };
        if f0.is_nan() || f0 <= 0.0 {
            return 0.0;
        }
        // a tiny overshoot (f slightly < 0) loses at most 1e-6·f0·t of dual ascent: accept it (round-off)
        let accept = |f: f64| f >= -1e-6 * f0 && f <= 0.25 * f0;
        let (f1, d1) = phi(1.0);
        if accept(f1) {
            return 1.0;
        }
        // bracket [lo, hi] with phi(lo) > 0 > phi(hi)
        let (mut lo, mut f_lo, mut hi, mut f_hi);
        if f1 > 0.0 {
            lo = 1.0;
            f_lo = f1;
            hi = 4.0;
            loop {
                let (f, _) = phi(hi);
                if f <= 0.0 || accept(f) {
                    f_hi = f;
                    break;
                }
                lo = hi;
                f_lo = f;
                hi *= 4.0;
                if hi > 1e40 {
                    // ascent without bound along this direction (out of reach): take a long step
                    return lo;
                }
            }
            if accept(f_hi) {
                return hi;
            }
        } else {
            lo = 0.0;
            f_lo = f0;
            hi = 1.0;
            f_hi = f1;
        }
        let mut t = if d1 < 0.0 && f1 < 0.0 { 1.0 - f1 / d1 } else { f64::NAN };
        let mut last_secant = false;
        let (mut best_t, mut best_f) = (hi, f_hi.abs());
        for _ in 0..100 {
            if !(t > lo && t < hi) {
                let sec = lo + f_lo * (hi - lo) / (f_lo - f_hi);
                let w = hi - lo;
                if !last_secant && sec > lo + 1e-3 * w && sec < hi - 1e-3 * w {
                    t = sec;
                    last_secant = true;
                } else {
                    t = 0.5 * (lo + hi);
                    last_secant = false;
                }
            } else {
                last_secant = false;
            }
            let (f, df) = phi(t);
            if accept(f) {
                return t;
            }
            if f.abs() < best_f {
                best_t = t;
                best_f = f.abs();
            }
            if f > 0.0 {
                lo = t;
                f_lo = f;
            } else {
                hi = t;
                f_hi = f;
            }
            if hi - lo <= 4.0 * f64::EPSILON * hi {
                break;
            }
            t = if df < 0.0 { t - f / df } else { f64::NAN };
        }
        if lo > 0.0 { lo } else { best_t }
    }
}
