//! Out-of-reach targets with several equalities: the returned point minimises ||A x - b||² over the box
//! and, among those, the objective (lexicographic). A Tikhonov-regularised dual continuation identifies the
//! saturated variables, the remaining target is projected exactly onto the span of the free columns, and a
//! final reduced dual Newton solve shares it; the lexicographic KKT conditions are then verified.

use super::StaticOptimizer;
use super::problem::SoProblem;
use super::scalar::{col_dot, col_norm2, dot, grad_of, norm2, primal_of};

impl StaticOptimizer {
    /// The saturation phase after the feasible dual Newton run failed (`iterations` so far, `h_nom` the
    /// nominal dual curvature). Returns (iterations, saturation phase ran (always), converged).
    pub(super) fn saturation_phase(
        &mut self,
        problem: &SoProblem,
        x: &mut [f64],
        h_nom: f64,
        mut iterations: usize,
    ) -> (usize, bool, bool) {
        let n_eq = problem.n_eq;
        // regularised dual continuation, eps = h_nom * {1e-4, 1e-8, 1e-11}
        self.cold_start(problem, h_nom);
        let mut ok = false;
        for (level, &rel) in [1e-4, 1e-8, 1e-11].iter().enumerate() {
            let eps = rel * h_nom;
            self.target[..n_eq].copy_from_slice(problem.b);
            let run = self.dual_newton(problem, x, eps, (1e-2 * rel).min(1e-8), false, 30);
            iterations += run.iterations;
            if level == 0 {
                continue;
            }
            self.lambda_save[..n_eq].copy_from_slice(&self.lambda[..n_eq]);
            let (it, verified) = self.saturated_polish(problem, x);
            iterations += it;
            if verified {
                ok = true;
                break;
            }
            self.lambda[..n_eq].copy_from_slice(&self.lambda_save[..n_eq]);
        }
        (iterations, true, ok)
    }

    /// From the eps-regularised dual solution in `self.lambda`: saturated set, exact least-squares
    /// residual, reduced solve. Returns (iterations, verified).
    fn saturated_polish(&mut self, problem: &SoProblem, x: &mut [f64]) -> (usize, bool) {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        // r_eps = target - A x(lambda) (≈ eps·lambda), the least-squares residual direction
        for i in 0..n_var {
            let s = col_dot(problem, i, &self.lambda[..n_eq]);
            x[i] = primal_of(s, problem, i).0;
        }
        problem.residual_into(x, &mut self.work_eq[..n_eq]);
        let r_norm = norm2(&self.work_eq[..n_eq]);
        // saturated set S: |(Aᵀ r)_i| clearly non-zero; those sit at the bound that reduces the residual
        for k in 0..n_eq {
            self.target[k] = problem.b[k];
        }
        for i in 0..n_var {
            let t = col_dot(problem, i, &self.work_eq[..n_eq]);
            let col_norm = col_norm2(problem, i);
            self.fixed[i] = false;
            let (_, _, clipped) = primal_of(col_dot(problem, i, &self.lambda[..n_eq]), problem, i);
            if clipped && t.abs() > 1e-6 * col_norm * r_norm {
                let xb = if t > 0.0 { problem.upper[i] } else { problem.lower[i] };
                if xb.is_finite() {
                    self.fixed[i] = true;
                    x[i] = xb;
                    for k in 0..n_eq {
                        self.target[k] -= problem.a(k, i) * xb;
                    }
                }
            }
        }
        // orthonormal basis of span{A_i : i free} by twice-iterated modified Gram-Schmidt
        let mut rank = 0;
        for i in 0..n_var {
            if self.fixed[i] || rank == n_eq {
                continue;
            }
            let v = &mut self.work_eq[..n_eq];
            for k in 0..n_eq {
                v[k] = problem.a(k, i);
            }
            let norm0 = norm2(v);
            if norm0 == 0.0 {
                continue;
            }
            for _ in 0..2 {
                for j in 0..rank {
                    let q = &self.basis[j * n_eq..(j + 1) * n_eq];
                    let proj = dot(q, v);
                    for k in 0..n_eq {
                        v[k] -= proj * q[k];
                    }
                }
            }
            let norm = norm2(v);
            if norm > 1e-10 * norm0 {
                for k in 0..n_eq {
                    self.basis[rank * n_eq + k] = v[k] / norm;
                }
                rank += 1;
            }
        }
        // reachable part of the reduced target: its projection onto that span
        self.work_eq[..n_eq].fill(0.0);
        for j in 0..rank {
            let q = &self.basis[j * n_eq..(j + 1) * n_eq];
            let proj = dot(q, &self.target[..n_eq]);
            for k in 0..n_eq {
                self.work_eq[k] += proj * q[k];
            }
        }
        self.target[..n_eq].copy_from_slice(&self.work_eq[..n_eq]);
        // reduced problem over the free variables (target = projection), warm start from zero
        self.lambda[..n_eq].fill(0.0);
        let run = self.dual_newton(problem, x, 0.0, 1e-8, false, self.max_iterations);
        // verify the lexicographic KKT conditions: a variable pushed by the residual ((Aᵀ r)_i clearly
        // non-zero) sits at that bound; any other variable fixed at a bound has the right multiplier sign
        problem.residual_into(x, &mut self.work_eq[..n_eq]);
        let r_norm = norm2(&self.work_eq[..n_eq]);
        let mut verified = run.converged;
        for i in 0..n_var {
            let t = col_dot(problem, i, &self.work_eq[..n_eq]);
            let tol = 1e-8 * col_norm2(problem, i) * r_norm;
            if (t > tol && x[i] < problem.upper[i]) || (t < -tol && x[i] > problem.lower[i]) {
                verified = false;
            }
            if self.fixed[i] && t.abs() <= tol {
                let grad_f = grad_of(x[i], problem, i);
                let atl = col_dot(problem, i, &self.lambda[..n_eq]);
                let g = grad_f - atl;
                let g_tol = 1e-9 * (grad_f.abs() + atl.abs()) + f64::MIN_POSITIVE;
                if (x[i] <= problem.lower[i] && g < -g_tol) || (x[i] >= problem.upper[i] && g > g_tol) {
                    verified = false;
                }
            }
        }
        for i in 0..n_var {
            self.fixed[i] = false;
        }
        (run.iterations, verified)
    }
}
