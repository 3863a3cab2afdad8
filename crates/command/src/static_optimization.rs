//! Static optimisation: minimise Σ w_i |x_i|^p subject to A x = b and l <= x <= u.
//!
//! This is the per-time-step muscle-sharing problem of Static Optimization and of the fast CMC target
//! (Crowninshield & Brand 1981, J Biomech 14:793, doi:10.1016/0021-9290(81)90035-X; Anderson & Pandy 2001,
//! J Biomech Eng 123:381, doi:10.1115/1.1392310; OpenSim StaticOptimization, see spec cmc.md §6), written
//! for its structure: few equalities (one per coordinate), many variables (muscles and reserve actuators),
//! separable objective, box bounds.
//!
//! Method ([`SolverChoice::Fast`]): the Lagrangian L(x, λ) = Σ w_i |x_i|^p - λᵀ(A x - b) separates, so for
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

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT,
};
use exo_msk::linalg::{cholesky_factor as cholesky, cholesky_solve};

/// Default relative tolerance on the primal residual: |b_k - (A x)_k| <= tol · (|b_k| + Σ_i |A_ki x_i|).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;
/// Default iteration limit of the fast solver (per phase).
pub const DEFAULT_MAX_ITERATIONS: usize = 100;

/// Errors in the data of a static-optimisation problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SoError {
    /// A slice has the wrong length.
    #[error("{what}: expected length {expected}, found {found}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// A matrix or target entry is not finite.
    #[error("{what}[{index}]: expected a finite number, found {value}")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// Flat index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// A bound pair is not an interval.
    #[error(
        "bounds of variable {index}: expected lower <= upper, lower < +inf, upper > -inf, found [{lower}, {upper}]"
    )]
    Bounds {
        /// Variable index.
        index: usize,
        /// Lower bound found.
        lower: f64,
        /// Upper bound found.
        upper: f64,
    },
    /// A weight is not positive and finite.
    #[error("weight {index}: expected a finite value > 0, found {value}")]
    Weight {
        /// Variable index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// The exponent is not a finite number > 1.
    #[error("activation exponent: expected a finite p > 1, found {0}")]
    Exponent(f64),
}

/// One static-optimisation problem, borrowed from the caller (no copies).
///
/// `a_row_major` holds A (n_eq rows, n_var columns) row by row: A[k][i] = `a_row_major[k * n_var + i]`.
/// Units are the caller's: typically x is activation (dimensionless) and A is N·m per unit activation.
#[derive(Debug, Clone, Copy)]
pub struct SoProblem<'a> {
    n_eq: usize,
    n_var: usize,
    a: &'a [f64],
    b: &'a [f64],
    lower: &'a [f64],
    upper: &'a [f64],
    weights: Option<&'a [f64]>,
    exponent: f64,
}

impl<'a> SoProblem<'a> {
    /// Validate and wrap a problem with unit weights and exponent p = 2.
    pub fn new(
        n_eq: usize,
        n_var: usize,
        a_row_major: &'a [f64],
        b: &'a [f64],
        lower: &'a [f64],
        upper: &'a [f64],
    ) -> Result<Self, SoError> {
        let check_len = |what, expected: usize, found: usize| {
            if expected == found { Ok(()) } else { Err(SoError::Length { what, expected, found }) }
        };
        check_len("A (row-major n_eq x n_var)", n_eq * n_var, a_row_major.len())?;
        check_len("b", n_eq, b.len())?;
        check_len("lower", n_var, lower.len())?;
        check_len("upper", n_var, upper.len())?;
        for (index, &value) in a_row_major.iter().enumerate() {
            if !value.is_finite() {
                return Err(SoError::NotFinite { what: "A", index, value });
            }
        }
        for (index, &value) in b.iter().enumerate() {
            if !value.is_finite() {
                return Err(SoError::NotFinite { what: "b", index, value });
            }
        }
        for index in 0..n_var {
            let (l, u) = (lower[index], upper[index]);
            // nan fails every comparison, so `!(l <= u)` also rejects nan
            if l.is_nan() || u.is_nan() || l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(SoError::Bounds { index, lower: l, upper: u });
            }
        }
        Ok(Self { n_eq, n_var, a: a_row_major, b, lower, upper, weights: None, exponent: 2.0 })
    }

    /// Use per-variable weights w_i > 0 (objective Σ w_i |x_i|^p).
    pub fn with_weights(mut self, weights: &'a [f64]) -> Result<Self, SoError> {
        if weights.len() != self.n_var {
            return Err(SoError::Length { what: "weights", expected: self.n_var, found: weights.len() });
        }
        for (index, &value) in weights.iter().enumerate() {
            if !(value > 0.0 && value.is_finite()) {
                return Err(SoError::Weight { index, value });
            }
        }
        self.weights = Some(weights);
        Ok(self)
    }

    /// Use the exponent p > 1 (OpenSim's `activation_exponent`, default 2).
    pub fn with_exponent(mut self, p: f64) -> Result<Self, SoError> {
        if !(p > 1.0 && p.is_finite()) {
            return Err(SoError::Exponent(p));
        }
        self.exponent = p;
        Ok(self)
    }

    /// Number of equality constraints.
    pub fn n_eq(&self) -> usize {
        self.n_eq
    }
    /// Number of variables.
    pub fn n_var(&self) -> usize {
        self.n_var
    }
    /// Entry A[k][i].
    #[inline]
    pub fn a(&self, k: usize, i: usize) -> f64 {
        self.a[k * self.n_var + i]
    }
    /// Row k of A.
    #[inline]
    pub fn a_row(&self, k: usize) -> &[f64] {
        &self.a[k * self.n_var..(k + 1) * self.n_var]
    }
    /// Target b.
    pub fn b(&self) -> &[f64] {
        self.b
    }
    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        self.lower
    }
    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        self.upper
    }
    /// Weight w_i (1 if no weights were given).
    #[inline]
    pub fn weight(&self, i: usize) -> f64 {
        match self.weights {
            Some(w) => w[i],
            None => 1.0,
        }
    }
    /// Exponent p.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
    /// Objective Σ w_i |x_i|^p.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let p = self.exponent;
        (0..self.n_var.min(x.len())).map(|i| self.weight(i) * pow_abs(x[i], p)).sum()
    }
    /// Residual b_k - (A x)_k written into `out` (length n_eq).
    pub fn residual_into(&self, x: &[f64], out: &mut [f64]) {
        for k in 0..self.n_eq.min(out.len()) {
            let row = self.a_row(k);
            out[k] = self.b[k] - dot(row, x);
        }
    }
}

/// Which algorithm [`StaticOptimizer::solve`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverChoice {
    /// The structured dual solver of this module (allocation-free).
    #[default]
    Fast,
    /// Clarabel interior-point QP (p = 2 only; p != 2 falls back to `Fast`, see [`SoOutcome::solver`]).
    /// Allocates; meant as a general fallback and as a test oracle.
    Clarabel,
}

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
    /// Total iterations (Newton/secant steps; interior-point iterations for Clarabel).
    pub iterations: usize,
    /// Objective Σ w_i |x_i|^p at the returned x.
    pub objective: f64,
    /// max_k |b_k - (A x)_k|.
    pub max_abs_residual: f64,
    /// True when the out-of-reach (saturation) phase ran.
    pub saturation_phase: bool,
    /// Solver actually used.
    pub solver: SolverChoice,
}

/// Preallocated solver for problems up to a given size. `solve` allocates nothing for problems within the
/// capacity given to `new` (a larger problem grows the buffers once).
#[derive(Debug, Clone)]
pub struct StaticOptimizer {
    choice: SolverChoice,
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

/// Result of an inner dual Newton run.
#[derive(Debug, Clone, Copy)]
#[allow(dead_code)]
struct NewtonRun {
    converged: bool,
    infeasible: bool,
    iterations: usize,
}

impl StaticOptimizer {
    /// Preallocate for `n_eq` equalities and `n_var` variables (fast solver, tolerance
    /// [`DEFAULT_TOLERANCE`], warm start from the previous multipliers on).
    pub fn new(n_eq: usize, n_var: usize) -> Self {
        let e = n_eq.max(1);
        let v = n_var.max(1);
        Self {
            choice: SolverChoice::Fast,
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

    /// Choose the algorithm.
    pub fn with_solver(mut self, choice: SolverChoice) -> Self {
        self.choice = choice;
        self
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
    /// Current algorithm.
    pub fn solver(&self) -> SolverChoice {
        self.choice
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
                solver: self.choice,
            };
        }
        self.ensure_capacity(n_eq, n_var);
        if self.choice == SolverChoice::Clarabel && problem.exponent == 2.0 {
            return self.solve_clarabel(problem, x);
        }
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
        SoOutcome {
            status,
            iterations,
            objective: problem.objective(x),
            max_abs_residual: max_abs,
            saturation_phase,
            solver: SolverChoice::Fast,
        }
    }

    // ---------------------------------------------------------------- one equality
    /// Returns (iterations, saturation phase ran, converged).
    fn solve_one(&mut self, problem: &SoProblem, x: &mut [f64]) -> (usize, bool, bool) {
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

    // ---------------------------------------------------------------- several equalities
    fn solve_many(&mut self, problem: &SoProblem, x: &mut [f64]) -> (usize, bool, bool) {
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
        let mut iterations = run.iterations;
        // saturation phase: regularised dual continuation, eps = h_nom * {1e-4, 1e-8, 1e-11}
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

    /// Cold start: multipliers of the problem without bounds at nominal curvature, (A N Aᵀ) λ = b.
    fn cold_start(&mut self, problem: &SoProblem, h_nom: f64) {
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
    fn dual_newton(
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

    // ---------------------------------------------------------------- clarabel
    fn solve_clarabel(&mut self, problem: &SoProblem, x: &mut [f64]) -> SoOutcome {
        let (n_eq, n_var) = (problem.n_eq, problem.n_var);
        let first = clarabel_qp(problem, None);
        let mut iterations = first.iterations;
        let mut saturation_phase = false;
        let mut converged = first.solved;
        if first.solved {
            x.copy_from_slice(&first.x[..n_var]);
            for k in 0..n_eq {
                // clarabel: P x + Aᵀ z = 0, so λ = -z for the equality rows
                self.lambda[k] = -first.z[k];
            }
        } else {
            // least-squares phase: variables (x, r), min ½||r||² + 1e-10·f(x), A x + r = b
            saturation_phase = true;
            let second = clarabel_qp(problem, Some(1e-10));
            iterations += second.iterations;
            converged = second.solved;
            for i in 0..n_var {
                x[i] = second.x[i].clamp(problem.lower[i], problem.upper[i]);
            }
            for k in 0..n_eq {
                self.lambda[k] = -second.z[k] / 1e-10;
            }
        }
        self.lambda_valid_for = n_eq;
        problem.residual_into(x, &mut self.residual[..n_eq]);
        let max_abs_residual = max_abs(&self.residual[..n_eq]);
        let status = if !converged {
            SoStatus::MaxIterations
        } else if saturation_phase {
            SoStatus::Infeasible { max_residual: max_abs_residual }
        } else {
            SoStatus::Optimal
        };
        SoOutcome {
            status,
            iterations,
            objective: problem.objective(x),
            max_abs_residual,
            saturation_phase,
            solver: SolverChoice::Clarabel,
        }
    }
}

struct ClarabelRun {
    x: Vec<f64>,
    z: Vec<f64>,
    solved: bool,
    iterations: usize,
}

/// p = 2 QP through clarabel. `least_squares = Some(reg)`: variables (x, r), objective
/// ½||r||² + reg·Σ w x², constraint A x + r = b (always feasible).
fn clarabel_qp(problem: &SoProblem, least_squares: Option<f64>) -> ClarabelRun {
    let (n_eq, n_var) = (problem.n_eq, problem.n_var);
    let n_tot = n_var + if least_squares.is_some() { n_eq } else { 0 };
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n_var {
        // objective w x² = ½ (2w) x²
        let scale = least_squares.unwrap_or(1.0);
        pi.push(i);
        pj.push(i);
        pv.push(2.0 * problem.weight(i) * scale);
    }
    if least_squares.is_some() {
        for k in 0..n_eq {
            pi.push(n_var + k);
            pj.push(n_var + k);
            pv.push(1.0);
        }
    }
    let p_mat = CscMatrix::new_from_triplets(n_tot, n_tot, pi, pj, pv);
    let q = vec![0.0; n_tot];
    let (mut ai, mut aj, mut av, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..n_eq {
        for i in 0..n_var {
            let v = problem.a(k, i);
            if v != 0.0 {
                ai.push(k);
                aj.push(i);
                av.push(v);
            }
        }
        if least_squares.is_some() {
            ai.push(k);
            aj.push(n_var + k);
            av.push(1.0);
        }
        rhs.push(problem.b[k]);
    }
    let mut row = n_eq;
    for i in 0..n_var {
        if problem.upper[i].is_finite() {
            ai.push(row);
            aj.push(i);
            av.push(1.0);
            rhs.push(problem.upper[i]);
            row += 1;
        }
        if problem.lower[i].is_finite() {
            ai.push(row);
            aj.push(i);
            av.push(-1.0);
            rhs.push(-problem.lower[i]);
            row += 1;
        }
    }
    let a_mat = CscMatrix::new_from_triplets(row, n_tot, ai, aj, av);
    let cones: Vec<SupportedConeT<f64>> =
        if row > n_eq { vec![ZeroConeT(n_eq), NonnegativeConeT(row - n_eq)] } else { vec![ZeroConeT(n_eq)] };
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        max_iter: 200,
        ..DefaultSettings::default()
    };
    let fail = |iterations| ClarabelRun { x: vec![0.0; n_tot], z: vec![0.0; row], solved: false, iterations };
    let mut solver = match DefaultSolver::new(&p_mat, &q, &a_mat, &rhs, &cones, settings) {
        Ok(s) => s,
        Err(_) => return fail(0),
    };
    solver.solve();
    let sol = &solver.solution;
    let solved = matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    if !solved {
        return fail(sol.iterations as usize);
    }
    ClarabelRun { x: sol.x.clone(), z: sol.z.clone(), solved, iterations: sol.iterations as usize }
}

// ---------------------------------------------------------------- KKT report

/// First-order optimality measures of a candidate (x, λ) for a [`SoProblem`]
/// (convention ∇f(x) = Aᵀλ + μ_lower - μ_upper, μ >= 0).
#[derive(Debug, Clone, PartialEq)]
pub struct KktReport {
    /// Per variable: |g_i| if strictly inside the bounds, max(0, -g_i) at a lower bound, max(0, g_i) at an
    /// upper bound, with g = ∇f(x) - Aᵀλ.
    pub stationarity: Vec<f64>,
    /// max of `stationarity`.
    pub max_stationarity: f64,
    /// max_i stationarity_i / (|∇f_i| + |(Aᵀλ)_i|) (0 where both vanish).
    pub max_stationarity_relative: f64,
    /// b - A x per equality.
    pub primal_residual: Vec<f64>,
    /// max_k |b_k - (A x)_k|.
    pub max_primal_residual: f64,
    /// max_k |b_k - (A x)_k| / (|b_k| + Σ_i |A_ki x_i|).
    pub max_primal_residual_relative: f64,
    /// max_i of the bound violations max(0, l_i - x_i, x_i - u_i).
    pub max_bound_violation: f64,
    /// max_i of max(μ_lower,i (x_i - l_i), μ_upper,i (u_i - x_i)) with μ_lower = max(g, 0),
    /// μ_upper = max(-g, 0) (finite bounds only).
    pub max_complementarity: f64,
}

/// The maxima of a [`KktReport`] without its per-variable vectors (allocates nothing: for use at
/// every step of a loop).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct KktMaxima {
    /// max of the per-variable stationarity residuals.
    pub max_stationarity: f64,
    /// max_i stationarity_i / (|∇f_i| + |(Aᵀλ)_i|).
    pub max_stationarity_relative: f64,
    /// max_k |b_k - (A x)_k|.
    pub max_primal_residual: f64,
    /// max_k |b_k - (A x)_k| / (|b_k| + Σ_i |A_ki x_i|).
    pub max_primal_residual_relative: f64,
    /// max_i of the bound violations.
    pub max_bound_violation: f64,
    /// max_i of the complementarity products.
    pub max_complementarity: f64,
}

/// KKT maxima of (x, λ) for `problem` (see [`KktReport`]; allocates nothing).
pub fn kkt_maxima(problem: &SoProblem, x: &[f64], lambda: &[f64]) -> KktMaxima {
    kkt_core(problem, x, lambda, |_, _| {}, |_, _| {})
}

/// KKT measures of (x, λ) for `problem` (allocates the per-variable vectors; for tests and checks).
pub fn kkt_report(problem: &SoProblem, x: &[f64], lambda: &[f64]) -> KktReport {
    let mut stationarity = vec![0.0; problem.n_var];
    let mut primal_residual = vec![0.0; problem.n_eq];
    let m = kkt_core(problem, x, lambda, |i, v| stationarity[i] = v, |k, v| primal_residual[k] = v);
    KktReport {
        stationarity,
        max_stationarity: m.max_stationarity,
        max_stationarity_relative: m.max_stationarity_relative,
        primal_residual,
        max_primal_residual: m.max_primal_residual,
        max_primal_residual_relative: m.max_primal_residual_relative,
        max_bound_violation: m.max_bound_violation,
        max_complementarity: m.max_complementarity,
    }
}

/// The KKT measures, handing each variable's stationarity and each equality's residual to the
/// callbacks.
fn kkt_core(
    problem: &SoProblem,
    x: &[f64],
    lambda: &[f64],
    mut stationarity: impl FnMut(usize, f64),
    mut primal: impl FnMut(usize, f64),
) -> KktMaxima {
    let (n_eq, n_var) = (problem.n_eq, problem.n_var);
    let n = n_var.min(x.len());
    let (mut max_st, mut max_st_rel, mut max_bv, mut max_comp) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let grad_f = grad_of(x[i], problem, i);
        let atl: f64 = (0..n_eq.min(lambda.len())).map(|k| problem.a(k, i) * lambda[k]).sum();
        let g = grad_f - atl;
        let (l, u) = (problem.lower[i], problem.upper[i]);
        let st = if x[i] <= l {
            (-g).max(0.0)
        } else if x[i] >= u {
            g.max(0.0)
        } else {
            g.abs()
        };
        stationarity(i, st);
        max_st = max_st.max(st);
        let denom = grad_f.abs() + atl.abs();
        if denom > 0.0 {
            max_st_rel = max_st_rel.max(st / denom);
        }
        max_bv = max_bv.max((l - x[i]).max(x[i] - u).max(0.0));
        let mut comp = 0.0f64;
        if l.is_finite() {
            comp = comp.max(g.max(0.0) * (x[i] - l).abs());
        }
        if u.is_finite() {
            comp = comp.max((-g).max(0.0) * (u - x[i]).abs());
        }
        max_comp = max_comp.max(comp);
    }
    let (mut max_pr, mut max_pr_rel) = (0.0f64, 0.0f64);
    for k in 0..n_eq {
        let row = problem.a_row(k);
        let ax: f64 = (0..n).map(|i| row[i] * x[i]).sum();
        let scale: f64 = problem.b[k].abs() + (0..n).map(|i| (row[i] * x[i]).abs()).sum::<f64>();
        let r = problem.b[k] - ax;
        primal(k, r);
        max_pr = max_pr.max(r.abs());
        if scale > 0.0 {
            max_pr_rel = max_pr_rel.max(r.abs() / scale);
        }
    }
    KktMaxima {
        max_stationarity: max_st,
        max_stationarity_relative: max_st_rel,
        max_primal_residual: max_pr,
        max_primal_residual_relative: max_pr_rel,
        max_bound_violation: max_bv,
        max_complementarity: max_comp,
    }
}

// ---------------------------------------------------------------- scalar helpers

#[inline]
fn pow_abs(x: f64, p: f64) -> f64 {
    if p == 2.0 { x * x } else { x.abs().powf(p) }
}

/// ∂/∂x of w |x|^p: p w |x|^(p-1) sign x.
#[inline]
fn grad_of(x: f64, problem: &SoProblem, i: usize) -> f64 {
    let p = problem.exponent;
    let w = problem.weight(i);
    if p == 2.0 { 2.0 * w * x } else { (p * w * x.abs().powf(p - 1.0)).copysign(x) }
}

/// Box-constrained minimiser of w|x|^p - s x: (x, dx/ds, clipped).
#[inline]
fn primal_of(s: f64, problem: &SoProblem, i: usize) -> (f64, f64, bool) {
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
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[inline]
fn norm2(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[inline]
fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// (Aᵀ v)_i.
#[inline]
fn col_dot(problem: &SoProblem, i: usize, v: &[f64]) -> f64 {
    let mut s = 0.0;
    for (k, vk) in v.iter().enumerate() {
        s += problem.a[k * problem.n_var + i] * vk;
    }
    s
}

#[inline]
fn col_norm2(problem: &SoProblem, i: usize) -> f64 {
    (0..problem.n_eq).map(|k| problem.a(k, i).powi(2)).sum::<f64>().sqrt()
}

fn row_scale(problem: &SoProblem, k: usize, x: &[f64]) -> f64 {
    let row = problem.a_row(k);
    let s: f64 = problem.b[k].abs() + row.iter().zip(x).map(|(a, v)| (a * v).abs()).sum::<f64>();
    s.max(f64::MIN_POSITIVE)
}
