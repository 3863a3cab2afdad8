//! OpenSim's Static Optimization problem assembled from the engine (spec cmc.md §6,
//! opensim-tools.md §5.1; Anderson & Pandy 2001, J Biomech Eng 123:381,
//! doi:10.1115/1.1392310).
//!
//! At one time with `q`, `u` and the target accelerations `u̇`: minimise `Σ_j |a_j|^p` subject
//! to `A a = b` over the unlocked coordinates, `min_control <= a_j <= max_control`, where
//! - `b` is the inverse-dynamics generalised force of each unlocked coordinate
//!   (`M u̇ + C - τ_gravity - τ_other`, locked coordinates with `u̇ = 0`): what the actuators
//!   must supply. OpenSim writes the same constraints as `q̈_target = q̈(a)` through forward
//!   dynamics; over the free coordinates that is `M_ff⁻¹ (A a - b) = 0`, the same feasible set.
//! - column `j` of `A` is actuator j's generalised force per unit activation: a muscle's moment
//!   arms times its optimal force, a path actuator's moment arms times its optimal force, a
//!   coordinate actuator's (or reserve's) optimal force on its coordinate.
//!
//! Two ways to get a muscle's optimal force:
//! - [`SoAssembly::assemble_rigid_tendon`] (OpenSim's StaticOptimization with
//!   `use_muscle_physiology`): `F_opt = calcInextensibleTendonActiveFiberForce(L, L̇, a = 1)
//!   = F_iso f_AL(l_M) f_V(v_M) cos φ` with a rigid tendon, no passive force;
//! - [`SoAssembly::assemble_muscle_state`] (the paper's closed loop): `F_opt = F_iso f_AL f_V
//!   cos φ` from the current compliant fibre state, and the passive fibre force along the tendon
//!   moved to the right-hand side: `b -= Σ r_i F_passive,i`.

use crate::static_optimization::{SoError, SoProblem};
use exo_msk::ids::{ActuatorId, CoordinateId, MuscleId};
use exo_msk::model::{Actuator, Model};
use exo_msk::multibody::{BodyForce, Kinematics, gravity_forces, inverse_dynamics};
use exo_msk::workspace::{Stage, Workspace};

/// A reserve actuator added for the optimisation only: an unbounded coordinate actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reserve {
    /// The coordinate it acts on (must be unlocked).
    pub coordinate: CoordinateId,
    /// Optimal force: generalised force per unit activation (N m or N).
    pub optimal_force: f64,
}

/// What an optimisation variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoVariableKind {
    /// A muscle's activation.
    Muscle(MuscleId),
    /// A path actuator's control (index into `Model::path_actuators`).
    PathActuator(usize),
    /// A coordinate actuator's control (index into `Model::coordinate_actuators`).
    CoordinateActuator(usize),
    /// A reserve (index into the reserves given to [`SoAssembly::new`]).
    Reserve(usize),
}

/// One optimisation variable.
#[derive(Clone, Debug, PartialEq)]
pub struct SoVariable {
    /// Output name: the actuator's name, or `<coord>_reserve` for a reserve.
    pub name: String,
    /// What it is.
    pub kind: SoVariableKind,
    /// Lower bound (`min_control`; `-inf` for reserves).
    pub lower: f64,
    /// Upper bound (`max_control`; `+inf` for reserves).
    pub upper: f64,
    /// The model actuator whose control this variable is (`None` for a reserve).
    pub actuator: Option<ActuatorId>,
}

/// Why a problem cannot be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SoAssemblyError {
    /// A reserve on a locked coordinate.
    #[error("reserve on `{0}`: the coordinate is locked, so it has no equation to act on")]
    ReserveOnLocked(String),
    /// Two reserves on one coordinate.
    #[error("reserve on `{0}`: given twice")]
    DuplicateReserve(String),
    /// A reserve's optimal force is not positive and finite.
    #[error("reserve on `{coordinate}`: expected an optimal force > 0, found {value}")]
    ReserveForce {
        /// Coordinate name.
        coordinate: String,
        /// The value given.
        value: f64,
    },
    /// A bad exponent.
    #[error("activation exponent: expected a finite p > 1, found {0}")]
    Exponent(f64),
    /// A bound override that is not an interval.
    #[error("bounds of `{variable}`: expected lower <= upper (lower < +inf, upper > -inf), found [{lower}, {upper}]")]
    Bounds {
        /// Variable name.
        variable: String,
        /// Lower bound given.
        lower: f64,
        /// Upper bound given.
        upper: f64,
    },
    /// The workspace has not reached the stage the assembly needs.
    #[error("the workspace is at stage {found:?}, the assembly needs {needed:?} (realize the state first)")]
    Stage {
        /// Needed stage.
        needed: Stage,
        /// Stage found.
        found: Stage,
    },
    /// Slice lengths do not match the model.
    #[error("{what}: expected length {expected}, found {found}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
}

/// Inverse dynamics with gravity and given mobility forces (multibody.md §6), preallocated.
#[derive(Clone, Debug)]
pub struct InverseDynamics {
    gravity: Vec<BodyForce>,
    inertial: Vec<BodyForce>,
    udot: Vec<f64>,
    tau: Vec<f64>,
}

impl InverseDynamics {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies.len();
        let nq = model.nq();
        Self {
            gravity: vec![BodyForce::default(); nb],
            inertial: vec![BodyForce::default(); nb],
            udot: vec![0.0; nq],
            tau: vec![0.0; nq],
        }
    }

    /// The generalised forces (N m or N, by coordinate) the joints must supply so that the model
    /// at the velocity-stage kinematics `kin` moves with `udot` (locked coordinates' entries of
    /// `udot` are taken as 0), under gravity and the applied generalised forces
    /// `other_mobility` (e.g. a device; muscles apply nothing). Locked coordinates get a value
    /// too: what would hold them.
    pub fn compute(&mut self, model: &Model, kin: &Kinematics, udot: &[f64], other_mobility: &[f64]) -> &[f64] {
        for (i, c) in model.coordinates.iter().enumerate() {
            self.udot[i] = if c.locked { 0.0 } else { udot.get(i).copied().unwrap_or(0.0) };
        }
        gravity_forces(model, kin, &mut self.gravity);
        inverse_dynamics(model, kin, &self.udot, &self.gravity, other_mobility, &mut self.inertial, &mut self.tau);
        &self.tau
    }

    /// The result of the last [`InverseDynamics::compute`].
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }
}

/// The static-optimisation problem of one model, reassembled at every time (no allocation after
/// [`SoAssembly::new`]).
#[derive(Clone, Debug)]
pub struct SoAssembly {
    free: Vec<CoordinateId>,
    variables: Vec<SoVariable>,
    reserves: Vec<Reserve>,
    exponent: f64,
    a: Vec<f64>,
    b: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    optimal_force: Vec<f64>,
    passive_force: Vec<f64>,
    /// Muscle-state variant: per variable F_iso, f_AL, f_V, cos φ and the passive fibre force
    /// (multiplied out in the loop's order, so that the loop's numbers do not depend on the assembly).
    muscle_state: Vec<[f64; 5]>,
    zero_mobility: Vec<f64>,
    id: InverseDynamics,
}

impl SoAssembly {
    /// Variables: every actuator of the model that applies force, in control order (muscles,
    /// path actuators, coordinate actuators; OpenSim removes the others), then the `reserves`;
    /// equations: the unlocked coordinates in tree order; objective `Σ |a_j|^exponent`.
    pub fn new(model: &Model, reserves: &[Reserve], exponent: f64) -> Result<Self, SoAssemblyError> {
        Self::with_actuators(model, reserves, exponent, &|_| true)
    }

    /// As [`SoAssembly::new`], with only the force-applying actuators for which `include` is true
    /// as variables. The closed loop leaves out the actuators a device prescribes (its cables):
    /// their generalised forces go to `other_mobility` of the assembly instead.
    pub fn with_actuators(
        model: &Model,
        reserves: &[Reserve],
        exponent: f64,
        include: &dyn Fn(ActuatorId) -> bool,
    ) -> Result<Self, SoAssemblyError> {
        if !(exponent > 1.0 && exponent.is_finite()) {
            return Err(SoAssemblyError::Exponent(exponent));
        }
        let free: Vec<CoordinateId> =
            (0..model.nq()).filter(|&c| !model.coordinates[c].locked).map(CoordinateId::from_index).collect();
        let mut variables = Vec::new();
        for (i, act) in model.actuators.iter().enumerate() {
            let name = model.names.actuators.get(i).cloned().unwrap_or_default();
            let (kind, applies, lower, upper) = match *act {
                Actuator::Muscle(m) => {
                    let mu = &model.muscles[m.index()];
                    (SoVariableKind::Muscle(m), mu.applies_force, mu.min_control, mu.max_control)
                }
                Actuator::PathActuator(k) => {
                    let pa = &model.path_actuators[k];
                    (SoVariableKind::PathActuator(k), pa.applies_force, pa.min_control, pa.max_control)
                }
                Actuator::CoordinateActuator(k) => {
                    let ca = &model.coordinate_actuators[k];
                    (SoVariableKind::CoordinateActuator(k), ca.applies_force, ca.min_control, ca.max_control)
                }
            };
            let id = ActuatorId::from_index(i);
            if applies && include(id) {
                variables.push(SoVariable { name, kind, lower, upper, actuator: Some(id) });
            }
        }
        for (r, res) in reserves.iter().enumerate() {
            let cname = model.coordinates[res.coordinate.index()].name.clone();
            if model.coordinates[res.coordinate.index()].locked {
                return Err(SoAssemblyError::ReserveOnLocked(cname));
            }
            if reserves[..r].iter().any(|o| o.coordinate == res.coordinate) {
                return Err(SoAssemblyError::DuplicateReserve(cname));
            }
            if !(res.optimal_force > 0.0 && res.optimal_force.is_finite()) {
                return Err(SoAssemblyError::ReserveForce { coordinate: cname, value: res.optimal_force });
            }
            variables.push(SoVariable {
                name: format!("{cname}_reserve"),
                kind: SoVariableKind::Reserve(r),
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                actuator: None,
            });
        }
        let (n_eq, n_var) = (free.len(), variables.len());
        Ok(Self {
            lower: variables.iter().map(|v| v.lower).collect(),
            upper: variables.iter().map(|v| v.upper).collect(),
            free,
            variables,
            reserves: reserves.to_vec(),
            exponent,
            a: vec![0.0; n_eq * n_var],
            b: vec![0.0; n_eq],
            optimal_force: vec![0.0; n_var],
            passive_force: vec![0.0; n_var],
            muscle_state: vec![[0.0; 5]; n_var],
            zero_mobility: vec![0.0; model.nq()],
            id: InverseDynamics::new(model),
        })
    }

    /// Replaces the bounds of variable `j` (e.g. the loop's activation range instead of the
    /// muscle's `min_control`/`max_control`).
    pub fn set_bounds(&mut self, j: usize, lower: f64, upper: f64) -> Result<(), SoAssemblyError> {
        let n = self.variables.len();
        let v = self.variables.get_mut(j).ok_or(SoAssemblyError::Length {
            what: "variable index",
            expected: n,
            found: j,
        })?;
        if !(lower <= upper && lower < f64::INFINITY && upper > f64::NEG_INFINITY) {
            return Err(SoAssemblyError::Bounds { variable: v.name.clone(), lower, upper });
        }
        v.lower = lower;
        v.upper = upper;
        self.lower[j] = lower;
        self.upper[j] = upper;
        Ok(())
    }

    /// The unlocked coordinates, one equation each, in order.
    pub fn free_coordinates(&self) -> &[CoordinateId] {
        &self.free
    }
    /// The variables, in order.
    pub fn variables(&self) -> &[SoVariable] {
        &self.variables
    }
    /// Number of equations.
    pub fn n_eq(&self) -> usize {
        self.free.len()
    }
    /// Number of variables.
    pub fn n_var(&self) -> usize {
        self.variables.len()
    }
    /// The exponent p.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
    /// A, row-major `n_eq × n_var` (N m or N per unit activation).
    pub fn a(&self) -> &[f64] {
        &self.a
    }
    /// Lower bounds of the variables.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    /// Upper bounds of the variables.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    /// b: the generalised forces the variables must produce, per free coordinate.
    pub fn b(&self) -> &[f64] {
        &self.b
    }
    /// The optimal force of each variable at the last assembly (N, or N m / N for coordinate
    /// actuators and reserves): its force at activation 1.
    pub fn optimal_forces(&self) -> &[f64] {
        &self.optimal_force
    }
    /// The passive fibre force along the tendon of each muscle variable at the last assembly
    /// (N; 0 for the rigid-tendon problem and for other variables).
    pub fn passive_forces(&self) -> &[f64] {
        &self.passive_force
    }
    /// The inverse-dynamics generalised forces of every coordinate at the last assembly (gravity
    /// and the motion; muscles and `other_mobility` apply nothing: `b = τ_ID - other - passive`).
    pub fn inverse_dynamics_forces(&self) -> &[f64] {
        self.id.tau()
    }

    /// The problem to hand to [`crate::StaticOptimizer::solve`].
    pub fn problem(&self) -> Result<SoProblem<'_>, SoError> {
        SoProblem::new(self.n_eq(), self.n_var(), &self.a, &self.b, &self.lower, &self.upper)?
            .with_exponent(self.exponent)
    }

    /// Actuator force of each variable at activations `x`: `x_j F_opt,j` (N; N m or N for
    /// coordinate actuators and reserves), without passive force, as OpenSim's `_force` output.
    pub fn forces(&self, x: &[f64], out: &mut [f64]) {
        for ((o, &xi), &f) in out.iter_mut().zip(x).zip(&self.optimal_force) {
            *o = xi * f;
        }
    }

    /// Residual `b - A x` per free coordinate (N m or N).
    pub fn residual(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n_var();
        for (k, o) in out.iter_mut().enumerate().take(self.n_eq()) {
            let row = &self.a[k * n..(k + 1) * n];
            *o = self.b[k] - row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
        }
    }

    fn check(
        &self,
        model: &Model,
        ws: &Workspace,
        needed: Stage,
        udot: &[f64],
        other_mobility: Option<&[f64]>,
    ) -> Result<(), SoAssemblyError> {
        if ws.stage() < needed {
            return Err(SoAssemblyError::Stage { needed, found: ws.stage() });
        }
        let nq = model.nq();
        if udot.len() != nq {
            return Err(SoAssemblyError::Length { what: "udot", expected: nq, found: udot.len() });
        }
        if let Some(m) = other_mobility {
            if m.len() != nq {
                return Err(SoAssemblyError::Length { what: "other_mobility", expected: nq, found: m.len() });
            }
        }
        Ok(())
    }

    /// OpenSim's StaticOptimization at one time (`use_muscle_physiology` true): `ws` realised to
    /// the velocity stage at the motion's `q`, `u`; `udot` the target accelerations;
    /// `other_mobility` generalised forces applied by something else (None: nothing).
    /// Muscle optimal force = rigid-tendon active fibre force along the tendon at activation 1.
    pub fn assemble_rigid_tendon(
        &mut self,
        model: &Model,
        ws: &Workspace,
        udot: &[f64],
        other_mobility: Option<&[f64]>,
    ) -> Result<(), SoAssemblyError> {
        self.check(model, ws, Stage::Velocity, udot, other_mobility)?;
        for (j, v) in self.variables.iter().enumerate() {
            self.passive_force[j] = 0.0;
            if let SoVariableKind::Muscle(m) = v.kind {
                let mu = &model.muscles[m.index()];
                let pw = &ws.paths[mu.path.index()];
                self.optimal_force[j] =
                    mu.model.inextensible_tendon_active_fiber_force(pw.length_m, pw.speed_m_per_s, 1.0);
            }
        }
        self.fill(model, ws, udot, other_mobility, false);
        Ok(())
    }

    /// The paper's closed-loop variant: `ws` realised to the dynamics stage at the current state
    /// (compliant fibres): muscle optimal force `F_iso f_AL f_V cos φ` from the current fibre
    /// length and velocity, and the passive fibre force along the tendon taken off `b`.
    pub fn assemble_muscle_state(
        &mut self,
        model: &Model,
        ws: &Workspace,
        udot: &[f64],
        other_mobility: Option<&[f64]>,
    ) -> Result<(), SoAssemblyError> {
        self.check(model, ws, Stage::Dynamics, udot, other_mobility)?;
        for (j, v) in self.variables.iter().enumerate() {
            self.passive_force[j] = 0.0;
            if let SoVariableKind::Muscle(m) = v.kind {
                let mu = &model.muscles[m.index()];
                let s = &ws.muscles[m.index()];
                self.optimal_force[j] = mu.model.params().max_isometric_force_n
                    * s.active_force_length_multiplier
                    * s.force_velocity_multiplier
                    * s.cos_pennation_angle;
                self.passive_force[j] = s.passive_fiber_force_along_tendon_n;
                self.muscle_state[j] = [
                    mu.model.params().max_isometric_force_n,
                    s.active_force_length_multiplier,
                    s.force_velocity_multiplier,
                    s.cos_pennation_angle,
                    s.passive_fiber_force_n,
                ];
            }
        }
        self.fill(model, ws, udot, other_mobility, true);
        Ok(())
    }

    /// Optimal forces of the non-muscle variables, A, and b (after the muscle forces are set):
    /// `b_k = τ_ID,k - other_k - Σ_muscles r F_passive`, with `A_kj = r F_opt,j`; in the
    /// muscle-state variant the products are taken as `r F_iso f_AL f_V cos φ` and
    /// `r F_passive,fibre cos φ`, left to right.
    fn fill(&mut self, model: &Model, ws: &Workspace, udot: &[f64], other_mobility: Option<&[f64]>, state: bool) {
        let nq = model.nq();
        let n = self.variables.len();
        let tau = self.id.compute(model, &ws.kin, udot, &self.zero_mobility);
        for (k, &c) in self.free.iter().enumerate() {
            let mut passive = 0.0;
            for (j, v) in self.variables.iter().enumerate() {
                let entry = match v.kind {
                    SoVariableKind::Muscle(m) => {
                        let p = model.muscles[m.index()].path.index();
                        let r = ws.moment_arms[p * nq + c.index()];
                        if state {
                            let [f0, fl, fv, cos, fp] = self.muscle_state[j];
                            passive += r * fp * cos;
                            r * f0 * fl * fv * cos
                        } else {
                            passive += r * self.passive_force[j];
                            r * self.optimal_force[j]
                        }
                    }
                    SoVariableKind::PathActuator(pa) => {
                        let p = model.path_actuators[pa].path.index();
                        let f = model.path_actuators[pa].optimal_force_n;
                        self.optimal_force[j] = f;
                        ws.moment_arms[p * nq + c.index()] * f
                    }
                    SoVariableKind::CoordinateActuator(ca) => {
                        let act = &model.coordinate_actuators[ca];
                        self.optimal_force[j] = act.optimal_force;
                        if c == act.coordinate { act.optimal_force } else { 0.0 }
                    }
                    SoVariableKind::Reserve(r) => {
                        let res = self.reserves[r];
                        self.optimal_force[j] = res.optimal_force;
                        if c == res.coordinate { res.optimal_force } else { 0.0 }
                    }
                };
                self.a[k * n + j] = entry;
            }
            let other = other_mobility.map_or(0.0, |m| m[c.index()]);
            self.b[k] = tau[c.index()] - other - passive;
        }
    }
}

/// OpenSim's `optimizer_convergence_criterion` default (IPOPT `tol`).
pub const OPENSIM_CONVERGENCE_CRITERION: f64 = 1e-4;

/// The barrier parameter of [`CentralPathSolver`] that stands in for IPOPT stopped at
/// convergence tolerance `tol`: `μ = tol/√10`, the geometric middle of the last barrier interval
/// `[tol/10, tol]` of IPOPT's monotone μ schedule (it floors μ at `tol/10` and stops as soon as
/// the complementarity `z_i (a_i - l_i)` is below `tol`).
pub fn opensim_barrier_parameter(tol: f64) -> f64 {
    tol / 10f64.sqrt()
}

/// Outcome of [`CentralPathSolver::solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CentralPathStatus {
    /// `A x = b` holds to round-off with every bounded variable strictly inside its bounds.
    Converged {
        /// Dual Newton iterations.
        iterations: usize,
    },
    /// No interior point reaches `b` (the target is at or beyond the bounds' reach), or the dual
    /// Newton iteration did not converge; `x` is not meaningful: use the exact solver.
    NotInterior,
}

/// The central-path point of a static-optimisation problem: minimise
/// `Σ w_i |x_i|^p - μ Σ_i [ln(x_i - l_i) + ln(u_i - x_i)]` (finite bounds only) subject to
/// `A x = b`, the point an interior-point optimiser (OpenSim's IPOPT) returns when it stops at
/// barrier parameter μ. At small activations it differs from the exact optimum by a few 1e-3:
/// variables near their bounds are pushed inside by about `μ / (w p |x|^(p-1))`.
///
/// Dual Newton: for given multipliers λ each `x_i` solves the scalar strictly increasing equation
/// `w p |x|^(p-1) sign x - μ/(x - l) + μ/(u - x) = (Aᵀλ)_i` (safeguarded Newton); λ follows
/// Newton steps on `A x(λ) = b` with Hessian `A D Aᵀ`, `D_i = dx_i/ds_i`, and backtracking on the
/// concave dual function. Allocation-free after `new`; warm-started from the previous λ.
#[derive(Clone, Debug)]
pub struct CentralPathSolver {
    lambda: Vec<f64>,
    trial: Vec<f64>,
    step: Vec<f64>,
    residual: Vec<f64>,
    hess: Vec<f64>,
    chol: Vec<f64>,
    d: Vec<f64>,
    d_trial: Vec<f64>,
    x_trial: Vec<f64>,
    valid: bool,
}

impl CentralPathSolver {
    /// Buffers for `n_eq` equations and `n_var` variables.
    pub fn new(n_eq: usize, n_var: usize) -> Self {
        Self {
            lambda: vec![0.0; n_eq],
            trial: vec![0.0; n_eq],
            step: vec![0.0; n_eq],
            residual: vec![0.0; n_eq],
            hess: vec![0.0; n_eq * n_eq],
            chol: vec![0.0; n_eq * n_eq],
            d: vec![0.0; n_var],
            d_trial: vec![0.0; n_var],
            x_trial: vec![0.0; n_var],
            valid: false,
        }
    }

    /// Multipliers of the last converged solve.
    pub fn lambda(&self) -> &[f64] {
        &self.lambda
    }

    /// Solves the barrier problem at `mu > 0` into `x` (length n_var).
    pub fn solve(&mut self, problem: &SoProblem, mu: f64, x: &mut [f64]) -> CentralPathStatus {
        let (ne, nv) = (problem.n_eq(), problem.n_var());
        if x.len() != nv || !(mu > 0.0 && mu.is_finite()) {
            return CentralPathStatus::NotInterior;
        }
        if self.lambda.len() != ne || self.d.len() != nv {
            *self = Self::new(ne, nv);
        }
        if !self.valid {
            self.lambda.iter_mut().for_each(|l| *l = 0.0);
        }
        let mut dual = evaluate(problem, mu, &self.lambda, x, &mut self.d);
        for it in 0..100 {
            // residual b - A x against its scale
            let mut converged = true;
            for k in 0..ne {
                let row = problem.a_row(k);
                let ax: f64 = row.iter().zip(x.iter()).map(|(a, v)| a * v).sum();
                let scale: f64 =
                    problem.b()[k].abs() + row.iter().zip(x.iter()).map(|(a, v)| (a * v).abs()).sum::<f64>();
                self.residual[k] = problem.b()[k] - ax;
                if self.residual[k].is_nan() || self.residual[k].abs() > 1e-12 * scale.max(1e-300) {
                    converged = false;
                }
            }
            if converged {
                self.valid = true;
                return CentralPathStatus::Converged { iterations: it };
            }
            // Newton step on λ: (A D Aᵀ) Δλ = b - A x
            for i in 0..ne {
                for j in 0..=i {
                    let (ri, rj) = (problem.a_row(i), problem.a_row(j));
                    let h: f64 = (0..nv).map(|v| ri[v] * self.d[v] * rj[v]).sum();
                    self.hess[i * ne + j] = h;
                    self.hess[j * ne + i] = h;
                }
            }
            self.step.copy_from_slice(&self.residual);
            if !solve_spd(&self.hess, &mut self.chol, ne, &mut self.step) {
                break;
            }
            // backtracking (Armijo) on the concave dual
            let slope: f64 = self.step.iter().zip(&self.residual).map(|(s, r)| s * r).sum();
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                for k in 0..ne {
                    self.trial[k] = self.lambda[k] + t * self.step[k];
                }
                self.x_trial.copy_from_slice(x);
                let value = evaluate(problem, mu, &self.trial, &mut self.x_trial, &mut self.d_trial);
                if value.is_finite() && value >= dual + 1e-4 * t * slope - 1e-15 * dual.abs() {
                    self.lambda.copy_from_slice(&self.trial);
                    x.copy_from_slice(&self.x_trial);
                    self.d.copy_from_slice(&self.d_trial);
                    dual = value;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        self.valid = false;
        CentralPathStatus::NotInterior
    }
}

/// x(λ) into `x` (whose values on entry are the starting guesses), dx/ds into `d`, and the dual
/// value L(x(λ), λ).
fn evaluate(problem: &SoProblem, mu: f64, lambda: &[f64], x: &mut [f64], d: &mut [f64]) -> f64 {
    let p = problem.exponent();
    let mut value = 0.0;
    for i in 0..problem.n_var() {
        let s: f64 = (0..problem.n_eq()).map(|k| problem.a(k, i) * lambda[k]).sum();
        let w = problem.weight(i);
        let (l, u) = (problem.lower()[i], problem.upper()[i]);
        let (xi, di) = barrier_minimiser(w, p, mu, l, u, s, x[i]);
        x[i] = xi;
        d[i] = di;
        let mut f = w * xi.abs().powf(p) - s * xi;
        if l.is_finite() {
            f -= mu * (xi - l).ln();
        }
        if u.is_finite() {
            f -= mu * (u - xi).ln();
        }
        value += f;
    }
    value + lambda.iter().zip(problem.b()).map(|(l, b)| l * b).sum::<f64>()
}

/// The minimiser over (l, u) of `w|x|^p - μ ln(x - l) - μ ln(u - x) - s x` and dx/ds.
/// `guess` (e.g. the previous solution) starts the safeguarded Newton iteration if it is inside.
fn barrier_minimiser(w: f64, p: f64, mu: f64, l: f64, u: f64, s: f64, guess: f64) -> (f64, f64) {
    let smooth = |x: f64| if p == 2.0 { 2.0 * w * x } else { w * p * x.abs().powf(p - 1.0) * x.signum() };
    let g = |x: f64| -> (f64, f64) {
        let mut v = smooth(x);
        let mut dv = w * p * (p - 1.0) * if p == 2.0 { 1.0 } else { x.abs().powf(p - 2.0) };
        if l.is_finite() {
            v -= mu / (x - l);
            dv += mu / ((x - l) * (x - l));
        }
        if u.is_finite() {
            v += mu / (u - x);
            dv += mu / ((u - x) * (u - x));
        }
        (v - s, dv)
    };
    // bracket
    let (mut lo, mut hi) = (l, u);
    if !lo.is_finite() || !hi.is_finite() {
        let mut span = 1.0f64;
        if !lo.is_finite() {
            lo = if hi.is_finite() { hi - span } else { -span };
            while g(lo).0 > 0.0 && span < 1e300 {
                span *= 4.0;
                lo = if hi.is_finite() { hi - span } else { -span };
            }
        }
        span = 1.0;
        if !hi.is_finite() {
            hi = if l.is_finite() { l + span } else { span };
            while g(hi).0 < 0.0 && span < 1e300 {
                span *= 4.0;
                hi = if l.is_finite() { l + span } else { span };
            }
        }
    }
    // start: the guess, else the unconstrained minimiser pushed inside by the barrier's first-order offset
    let inside = |x: f64| x > lo && x < hi;
    let mut x = if inside(guess) {
        guess
    } else {
        let free = if p == 2.0 { s / (2.0 * w) } else { (s.abs() / (w * p)).powf(1.0 / (p - 1.0)).copysign(s) };
        let half = 0.5 * (hi - lo);
        let x0 = if l.is_finite() && free <= l {
            l + (mu / (smooth(l) - s).max(f64::MIN_POSITIVE)).min(half)
        } else if u.is_finite() && free >= u {
            u - (mu / (s - smooth(u)).max(f64::MIN_POSITIVE)).min(half)
        } else {
            free
        };
        if inside(x0) { x0 } else { 0.5 * (lo + hi) }
    };
    // Newton on h = g·(x - l)(u - x) (finite bounds only): same sign as g inside, but no pole, so
    // no slow doubling steps next to a bound
    let h = |x: f64| -> (f64, f64) {
        let (f, df) = g(x);
        let (mut prod, mut dprod) = (1.0, 0.0);
        if l.is_finite() {
            dprod = dprod * (x - l) + prod;
            prod *= x - l;
        }
        if u.is_finite() {
            dprod = dprod * (u - x) - prod;
            prod *= u - x;
        }
        (f * prod, df * prod + f * dprod)
    };
    for _ in 0..100 {
        let (f, df) = h(x);
        if f == 0.0 {
            break;
        }
        if f > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let newton = x - f / df;
        // converged when the Newton correction is at round-off (it may then fall just outside the bracket)
        if (newton - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1e-300) {
            if newton > lo && newton < hi {
                x = newton;
            }
            break;
        }
        x = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if hi - lo <= 4.0 * f64::EPSILON * x.abs() {
            break;
        }
    }
    let (_, df) = g(x);
    (x, 1.0 / df)
}

/// Solves the symmetric positive definite system `h y = v` in place by Cholesky into `l`
/// (a tiny relative shift is added if needed). False if it fails.
fn solve_spd(h: &[f64], l: &mut [f64], n: usize, v: &mut [f64]) -> bool {
    let trace: f64 = (0..n).map(|i| h[i * n + i]).sum();
    for attempt in 0..3 {
        let shift = if attempt == 0 { 0.0 } else { trace * 1e-14 * 100f64.powi(attempt) };
        if exo_msk::linalg::cholesky_factor(h, shift, n, l) {
            exo_msk::linalg::cholesky_solve(l, n, v);
            return true;
        }
    }
    false
}
