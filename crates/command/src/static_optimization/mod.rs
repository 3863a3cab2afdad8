//! Static optimisation: minimise Σ w_i |x_i|^p subject to A x = b and l <= x <= u.
//!
//! This is the per-time-step muscle-sharing problem of Static Optimization and of the fast CMC target
//! (Crowninshield & Brand 1981, J Biomech 14:793, doi:10.1016/0021-9290(81)90035-X; Anderson & Pandy 2001,
//! J Biomech Eng 123:381, doi:10.1115/1.1392310; OpenSim StaticOptimization, see spec cmc.md §6), written
//! for its structure: few equalities (one per coordinate), many variables (muscles and reserve actuators),
//! separable objective, box bounds.
//!
//! Method: the Lagrangian L(x, λ) = Σ w_i |x_i|^p - λᵀ(A x - b) separates, so for
//! a given λ the box-constrained minimiser is x_i(λ) = clip(g_i⁻¹(s_i), l_i, u_i) with s = Aᵀλ and
//! g_i(x) = p w_i |x|^(p-1) sign x. The dual d(λ) = L(x(λ), λ) is concave with gradient b - A x(λ)
//! (piecewise quadratic for p = 2). Every iterate is therefore stationary and complementary by
//! construction; only the primal residual is iterated to zero.
//! - one equality: safeguarded Newton / secant / bisection on the monotone scalar map λ ↦ c·x(λ)
//!   (piecewise linear for p = 2, so Newton is exact once in the right segment);
//! - several equalities: dual Newton with a regularised generalised Hessian A D Aᵀ and a line search.
//!
//! Out-of-reach targets: the returned point minimises ||A x - b||² over the box and, among those, the
//! objective (lexicographic), found by a Tikhonov-regularised dual continuation that identifies the saturated
//! variables, an exact projection of the remaining target onto the span of the free columns, and a final
//! reduced dual Newton solve.
//!
//! Files: [`SoProblem`] and [`SoError`] in `problem.rs`; the solver phases in `one_equality.rs`,
//! `dual_newton.rs` (several equalities) and `saturation.rs` (out-of-reach targets); [`kkt_report`] and
//! [`kkt_maxima`] in `kkt.rs`; shared kernels in `scalar.rs`. Clarabel, an independent interior-point QP solver, is a test
//! oracle only (`tests/common/clarabel_oracle.rs`).

mod dual_newton;
mod kkt;
mod one_equality;
mod problem;
mod saturation;
mod scalar;

pub use kkt::{KktMaxima, KktReport, kkt_maxima, kkt_report};
pub use problem::{SoError, SoProblem};

use scalar::{primal_of, row_scale};

/// Default relative tolerance on the primal residual: |b_k - (A x)_k| <= tol · (|b_k| + Σ_i |A_ki x_i|).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;
/// Default iteration limit of the fast solver (per phase).
pub const DEFAULT_MAX_ITERATIONS: usize = 100;

/// Numerical outcome of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SoStatus {
    /// KKT conditions hold to the tolerance.
    Optimal,
    /// b is out of reach within the bounds: x minimises ||A x - b||² over the box (then the objective);
    /// `max_residual` = max_k |b_k - (A x)_k| (per equality: [`StaticOptimizer::residual`]).
    Infeasible {
        /// Largest absolute residual over the equalities (units of b).
        max_residual: f64,
    },
    /// The iteration limit was reached; x is the best point found (within bounds).
    MaxIterations,
    /// The output slice has the wrong length; nothing was computed.
    InvalidOutputLength {
        /// n_var of the problem.
        expected: usize,
        /// Length of the slice given.
        found: usize,
    },
}

/// Summary of one solve. Multipliers and residuals stay in the optimizer ([`StaticOptimizer::lambda`],
/// [`StaticOptimizer::residual`]) so that this summary is `Copy` and nothing is allocated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoOutcome {
    /// Status.
    pub status: SoStatus,
    /// Total iterations (Newton/secant steps).
    pub iterations: usize,
    /// Objective Σ w_i |x_i|^p at the returned x.
    pub objective: f64,
    /// max_k |b_k - (A x)_k|.
    pub max_abs_residual: f64,
    /// True when the out-of-reach (saturation) phase ran.
    pub saturation_phase: bool,
}

/// Preallocated solver for problems up to a given size. `solve` allocates nothing for problems within the
/// capacity given to `new` (a larger problem grows the buffers once).
#[derive(Debug, Clone)]
pub struct StaticOptimizer {
    tolerance: f64,
    max_iterations: usize,
    warm_start: bool,
    lambda_valid_for: usize,
    // equality-sized buffers
    lambda: Vec<f64>,
    lambda_trial: Vec<f64>,
    lambda_save: Vec<f64>,
    step: Vec<f64>,
    grad: Vec<f64>,
    grad_trial: Vec<f64>,
    target: Vec<f64>,
    residual: Vec<f64>,
    hess: Vec<f64>,
    chol: Vec<f64>,
    basis: Vec<f64>,
    work_eq: Vec<f64>,
    // variable-sized buffers
    x_trial: Vec<f64>,
    deriv: Vec<f64>,
    nominal: Vec<f64>,
    fixed: Vec<bool>,
    clipped: Vec<bool>,
}

impl StaticOptimizer {
    /// Preallocate for `n_eq` equalities and `n_var` variables (tolerance
    /// [`DEFAULT_TOLERANCE`], warm start from the previous multipliers on).
    pub fn new(n_eq: usize, n_var: usize) -> Self {
        let e = n_eq.max(1);
        let v = n_var.max(1);
        Self {
            tolerance: DEFAULT_TOLERANCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            warm_start: true,
            lambda_valid_for: usize::MAX,
            lambda: vec![0.0; e],
            lambda_trial: vec![0.0; e],
            lambda_save: vec![0.0; e],
            step: vec![0.0; e],
            grad: vec![0.0; e],
            grad_trial: vec![0.0; e],
            target: vec![0.0; e],
            residual: vec![0.0; e],
            hess: vec![0.0; e * e],
            chol: vec![0.0; e * e],
            basis: vec![0.0; e * e],
            work_eq: vec![0.0; e],
            x_trial: vec![0.0; v],
            deriv: vec![0.0; v],
            nominal: vec![0.0; v],
            fixed: vec![false; v],
            clipped: vec![false; v],
        }
    }

    /// Relative primal tolerance (default [`DEFAULT_TOLERANCE`]).
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        if tolerance > 0.0 && tolerance.is_finite() {
            self.tolerance = tolerance;
        }
        self
    }
    /// Iteration limit per phase (default [`DEFAULT_MAX_ITERATIONS`]).
    pub fn with_max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations.max(1);
        self
    }
    /// Start each solve from the previous multipliers (default true; useful along a trajectory).
    pub fn with_warm_start(mut self, warm_start: bool) -> Self {
        self.warm_start = warm_start;
        self
    }
    /// Multipliers λ of the last solve (length n_eq), convention ∇f(x) = Aᵀλ + (bound multipliers).
    /// In the out-of-reach case they are those of the reduced problem over the unsaturated variables with
    /// the reachable target b - r (saturated variables have diverging multipliers).
    pub fn lambda(&self) -> &[f64] {
        let n = if self.lambda_valid_for == usize::MAX { 0 } else { self.lambda_valid_for };
        &self.lambda[..n]
    }
    /// Residual b - A x of the last solve, per equality.
    pub fn residual(&self) -> &[f64] {
        let n = if self.lambda_valid_for == usize::MAX { 0 } else { self.lambda_valid_for };
        &self.residual[..n]
    }

    fn ensure_capacity(&mut self, n_eq: usize, n_var: usize) {
        if self.lambda.len() < n_eq {
            let e = n_eq;
            for buf in [
                &mut self.lambda,
                &mut self.lambda_trial,
                &mut self.lambda_save,
                &mut self.step,
                &mut self.grad,
                &mut self.grad_trial,
                &mut self.target,
                &mut self.residual,
                &mut self.work_eq,
            ] {
                buf.resize(e, 0.0);
            }
            self.hess.resize(e * e, 0.0);
            self.chol.resize(e * e, 0.0);
            self.basis.resize(e * e, 0.0);
            self.lambda_valid_for = usize::MAX;
        }
        if self.x_trial.len() < n_var {
            self.x_trial.resize(n_var, 0.0);
            self.deriv.resize(n_var, 0.0);
            self.nominal.resize(n_var, 0.0);
            self.fixed.resize(n_var, false);
            self.clipped.resize(n_var, false);
        }
    }

    /// Solve `problem`, writing the solution into `x` (length n_var). Never panics; see [`SoStatus`].
    pub fn solve(&mut self, problem: &SoProblem, x: &mut [f64]) -> SoOutcome {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        if x.len() != n_var {
            return SoOutcome {
                status: SoStatus::InvalidOutputLength { expected: n_var, found: x.len() },
                iterations: 0,
                objective: f64::NAN,
                max_abs_residual: f64::NAN,
                saturation_phase: false,
            };
        }
        self.ensure_capacity(n_eq, n_var);
        if !self.warm_start || self.lambda_valid_for != n_eq {
            self.lambda[..n_eq].fill(0.0);
        }
        let (iterations, saturation_phase, converged) = match n_eq {
            0 => {
                for i in 0..n_var {
                    x[i] = primal_of(0.0, problem, i).0;
                }
                (0, false, true)
            }
            1 => self.solve_one(problem, x),
            _ => self.solve_many(problem, x),
        };
        self.lambda_valid_for = n_eq;
        self.finish(problem, x, iterations, saturation_phase, converged)
    }

    /// Residual, status and summary of the point `x` a phase returned.
    fn finish(
        &mut self,
        problem: &SoProblem,
        x: &[f64],
        iterations: usize,
        saturation_phase: bool,
        converged: bool,
    ) -> SoOutcome {
        let n_eq = problem.n_eq;
        problem.residual_into(x, &mut self.residual[..n_eq]);
        let mut max_abs = 0.0f64;
        let mut feasible = true;
        for k in 0..n_eq {
            let r = self.residual[k];
            max_abs = max_abs.max(r.abs());
            if r.abs() > self.tolerance * row_scale(problem, k, x) {
                feasible = false;
            }
        }
        let status = if feasible {
            SoStatus::Optimal
        } else if converged && saturation_phase {
            SoStatus::Infeasible { max_residual: max_abs }
        } else {
            SoStatus::MaxIterations
        };
        SoOutcome { status, iterations, objective: problem.objective(x), max_abs_residual: max_abs, saturation_phase }
    }
}
