//! The preallocated workspace of derived quantities and the staged evaluation kernels
//! (position -> velocity -> dynamics -> acceleration) of the whole model.

use crate::ids::{MuscleId, PathId};
use crate::model::{Actuator, Model};
use crate::multibody::{
    BodyForce, DynamicsError, DynamicsScratch, Kinematics, generalized_forces, gravity_forces, mass_matrix_and_rhs,
    solve_accelerations, update_positions, update_velocities,
};
use crate::muscle::{EquilibriumError, MuscleEvalError, MuscleState};
use crate::path::{PathWorkspace, WrapCache, apply_path_tension, update_path_geometry, update_path_speed};
use crate::state::State;

/// How far the workspace has been computed for the current state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    /// Nothing valid.
    Empty,
    /// Body poses, path geometry and moment arms.
    Position,
    /// Body velocities and path lengthening speeds.
    Velocity,
    /// Muscle states, tensions and applied forces.
    Dynamics,
    /// Generalised accelerations.
    Acceleration,
}

/// Everything derived from a state, preallocated by [`Workspace::new`].
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Body and joint kinematics.
    pub kin: Kinematics,
    /// Per path: geometry, length and speed.
    pub paths: Vec<PathWorkspace>,
    /// Memo of wrap computations (shared by all paths).
    pub wrap_cache: WrapCache,
    /// Moment arms, m (or dimensionless for translations): row per path, `nq` columns;
    /// positive = the path shortens when the coordinate increases.
    pub moment_arms: Vec<f64>,
    /// Per muscle: everything the muscle model computed.
    pub muscles: Vec<MuscleState>,
    /// Tension of every path, N (muscle tendon force or path-actuator force).
    pub path_tension_n: Vec<f64>,
    /// Applied body forces other than paths (gravity), by body.
    pub body_forces: Vec<BodyForce>,
    /// Applied generalised forces: paths, coordinate actuators.
    pub mobility: Vec<f64>,
    /// Generalised accelerations.
    pub udot: Vec<f64>,
    /// Mass matrix and solver buffers.
    pub dynamics: DynamicsScratch,
    stage: Stage,
    /// Paths whose lengthening speed some state derivative needs (rigid-tendon muscles, path
    /// springs): [`derivatives`] computes only these.
    speed_paths: Vec<PathId>,
    unit_forces: Vec<BodyForce>,
    unit_mobility: Vec<f64>,
    generalized: Vec<f64>,
}

/// What can go wrong in an evaluation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// The accelerations could not be solved for.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// A muscle could not be evaluated (OpenSim throws there).
    #[error("muscle {muscle}: {source}")]
    Muscle {
        /// Muscle name.
        muscle: String,
        /// Why.
        source: MuscleEvalError,
    },
    /// A muscle could not be equilibrated.
    #[error("muscle {muscle}: {source}")]
    Equilibrium {
        /// Muscle name.
        muscle: String,
        /// Why.
        source: EquilibriumError,
    },
}

/// The paths whose lengthening speed a state derivative depends on.
fn speed_paths(model: &Model) -> Vec<PathId> {
    let mut v: Vec<PathId> = model.muscles.iter().filter(|m| m.model.needs_path_speed()).map(|m| m.path).collect();
    v.extend(model.force_elements.path_springs.iter().map(|s| s.path));
    v
}

impl Workspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let nq = model.nq();
        let np = model.paths.len();
        let nb = model.bodies.len();
        Self {
            kin: Kinematics::new(model),
            paths: (0..np).map(|p| PathWorkspace::new(model, PathId::from_index(p))).collect(),
            wrap_cache: WrapCache::new(model),
            moment_arms: vec![0.0; np * nq],
            muscles: vec![MuscleState::default(); model.n_muscles()],
            path_tension_n: vec![0.0; np],
            body_forces: vec![BodyForce::default(); nb],
            mobility: vec![0.0; nq],
            udot: vec![0.0; nq],
            dynamics: DynamicsScratch::new(model),
            stage: Stage::Empty,
            speed_paths: speed_paths(model),
            unit_forces: vec![BodyForce::default(); nb],
            unit_mobility: vec![0.0; nq],
            generalized: vec![0.0; nq],
        }
    }

    /// The stage computed so far.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Mark the workspace stale (after editing the state by hand).
    pub fn invalidate(&mut self) {
        self.stage = Stage::Empty;
    }

    /// Moment arm of path `p` about coordinate `c` (after the position stage), m.
    #[inline]
    pub fn moment_arm(&self, model: &Model, p: PathId, c: usize) -> f64 {
        debug_assert!(self.stage >= Stage::Position);
        self.moment_arms[p.index() * model.nq() + c]
    }

    /// Path length, m (after the position stage).
    #[inline]
    pub fn path_length(&self, p: PathId) -> f64 {
        self.paths[p.index()].length_m
    }
}

/// Position stage: body poses, every path's geometry and its moment arms (OpenSim's
/// MomentArmSolver: generalised force of a unit tension, locked coordinates included).
pub fn realize_position(model: &Model, q: &[f64], ws: &mut Workspace) {
    update_positions(model, q, &mut ws.kin);
    let nq = model.nq();
    for p in 0..model.paths.len() {
        let id = PathId::from_index(p);
        update_path_geometry(model, id, q, &ws.kin, &mut ws.paths[p], &mut ws.wrap_cache);
        ws.unit_forces.iter_mut().for_each(|f| *f = BodyForce::default());
        ws.unit_mobility.iter_mut().for_each(|x| *x = 0.0);
        apply_path_tension(model, id, &ws.paths[p], &ws.kin, 1.0, &mut ws.unit_forces, &mut ws.unit_mobility);
        generalized_forces(model, &ws.kin, &ws.unit_forces, &mut ws.generalized);
        for c in 0..nq {
            ws.moment_arms[p * nq + c] = ws.generalized[c] + ws.unit_mobility[c];
        }
    }
    ws.stage = Stage::Position;
}

/// Velocity stage: body velocities, velocity-product accelerations and path lengthening speeds.
pub fn realize_velocity(model: &Model, u: &[f64], ws: &mut Workspace) {
    debug_assert!(ws.stage >= Stage::Position);
    update_velocities(model, u, &mut ws.kin);
    for p in 0..model.paths.len() {
        update_path_speed(model, PathId::from_index(p), u, &ws.kin, &mut ws.paths[p]);
    }
    ws.stage = Stage::Velocity;
}

/// Dynamics stage: muscle states and tensions from `y` and the actuator `controls`
/// (excitations of muscles, controls of path and coordinate actuators), gravity, and the
/// applied generalised forces.
pub fn realize_dynamics(model: &Model, y: &[f64], controls: &[f64], ws: &mut Workspace) {
    realize_dynamics_impl(model, y, controls, ws, true);
}

/// [`realize_dynamics`]; `full` false skips muscle outputs no state derivative needs.
#[inline(always)]
fn realize_dynamics_impl(model: &Model, y: &[f64], controls: &[f64], ws: &mut Workspace, full: bool) {
    debug_assert!(ws.stage >= Stage::Velocity);
    let nq = model.nq();
    gravity_forces(model, &ws.kin, &mut ws.body_forces);
    ws.mobility.iter_mut().for_each(|x| *x = 0.0);
    for (m, muscle) in model.muscles.iter().enumerate() {
        let id = MuscleId::from_index(m);
        let pw = &ws.paths[muscle.path.index()];
        let out = &mut ws.muscles[m];
        let args = (
            pw.length_m,
            pw.speed_m_per_s,
            y[model.activation_index(id)],
            y[model.fiber_length_index(id)],
            controls[muscle.actuator.index()],
        );
        if full {
            muscle.model.evaluate(args.0, args.1, args.2, args.3, args.4, out);
        } else {
            muscle.model.evaluate_state_derivatives(args.0, args.1, args.2, args.3, args.4, out);
        }
        ws.path_tension_n[muscle.path.index()] = if muscle.applies_force { out.tendon_force_n } else { 0.0 };
    }
    for a in &model.path_actuators {
        ws.path_tension_n[a.path.index()] =
            if a.applies_force { controls[a.actuator.index()] * a.optimal_force_n } else { 0.0 };
    }
    let fe = &model.force_elements;
    for sp in &fe.path_springs {
        let pw = &ws.paths[sp.path.index()];
        ws.path_tension_n[sp.path.index()] =
            if sp.applies_force { sp.tension_n(pw.length_m, pw.speed_m_per_s) } else { 0.0 };
    }
    for p in 0..model.paths.len() {
        let t = ws.path_tension_n[p];
        if t != 0.0 {
            for c in 0..nq {
                ws.mobility[c] += t * ws.moment_arms[p * nq + c];
            }
        }
    }
    for (i, a) in model.actuators.iter().enumerate() {
        if let Actuator::CoordinateActuator(k) = *a {
            let ca = &model.coordinate_actuators[k];
            if ca.applies_force {
                ws.mobility[ca.coordinate.index()] += controls[i] * ca.optimal_force;
            }
        }
    }
    for f in &fe.coordinate_limit_forces {
        if f.applies_force {
            let c = f.coordinate.index();
            ws.mobility[c] += f.generalized_force(y[c], y[nq + c]);
        }
    }
    for a in &fe.body_actuators {
        if a.applies_force {
            a.apply(&ws.kin, controls[a.actuator.index()] * a.optimal_force, &mut ws.body_forces);
        }
    }
    ws.stage = Stage::Dynamics;
}

/// Acceleration stage: `u̇` of the unlocked coordinates (locked ones 0).
pub fn realize_acceleration(model: &Model, ws: &mut Workspace) -> Result<(), EngineError> {
    debug_assert!(ws.stage >= Stage::Dynamics);
    mass_matrix_and_rhs(model, &ws.kin, &ws.body_forces, &ws.mobility, &mut ws.dynamics);
    solve_accelerations(model, &mut ws.dynamics, &mut ws.udot)?;
    ws.stage = Stage::Acceleration;
    Ok(())
}

/// All stages at `y`, then the state derivative `ydot`: `q̇ = u` (0 for locked coordinates),
/// `u̇`, and each muscle's activation and fibre-length rates (0 if it applies no force).
///
/// The path lengthening speeds are computed only where a state derivative depends on them
/// (rigid-tendon muscles, path springs): elastic-tendon fibre velocities come from the force
/// balance (thelen2003-muscle.md §4-§5, millard2012-muscle.md §7), where the path speed only
/// gives the reported tendon velocity. The others are set to NaN, so those muscles' tendon
/// velocities after this call are NaN; call [`realize_velocity`] for them. Muscle outputs no
/// derivative depends on are skipped too (Millard2012: pennation angle and stiffnesses NaN);
/// [`realize_dynamics`] computes them. A muscle that cannot be evaluated (Millard's damped
/// fibre-velocity Newton failing) is an error.
pub fn derivatives(
    model: &Model,
    y: &[f64],
    controls: &[f64],
    ws: &mut Workspace,
    ydot: &mut [f64],
) -> Result<(), EngineError> {
    let nq = model.nq();
    realize_position(model, &y[..nq], ws);
    update_velocities(model, &y[nq..2 * nq], &mut ws.kin);
    for pw in &mut ws.paths {
        pw.speed_m_per_s = f64::NAN;
    }
    for &p in &ws.speed_paths {
        update_path_speed(model, p, &y[nq..2 * nq], &ws.kin, &mut ws.paths[p.index()]);
    }
    ws.stage = Stage::Velocity;
    realize_dynamics_impl(model, y, controls, ws, false);
    for (m, s) in ws.muscles.iter().enumerate() {
        if let Some(source) = s.error {
            if model.muscles[m].applies_force {
                return Err(EngineError::Muscle { muscle: model.muscles[m].name.clone(), source });
            }
        }
    }
    realize_acceleration(model, ws)?;
    for (i, c) in model.coordinates.iter().enumerate() {
        ydot[i] = if c.locked { 0.0 } else { y[nq + i] };
        ydot[nq + i] = ws.udot[i];
    }
    for (m, muscle) in model.muscles.iter().enumerate() {
        let id = MuscleId::from_index(m);
        let s = &ws.muscles[m];
        let (ad, ld) = if muscle.applies_force {
            (s.activation_derivative_per_s, s.fiber_length_derivative_m_per_s)
        } else {
            (0.0, 0.0)
        };
        ydot[model.activation_index(id)] = ad;
        ydot[model.fiber_length_index(id)] = ld;
    }
    Ok(())
}

/// Set every muscle's fibre length to its equilibrium at the state's q, u and activation
/// (OpenSim `equilibrateMuscles`, thelen2003-muscle.md §7).
pub fn equilibrate_muscles(model: &Model, state: &mut State, ws: &mut Workspace) -> Result<(), EngineError> {
    let nq = model.nq();
    realize_position(model, &state.y[..nq], ws);
    realize_velocity(model, &state.y[nq..2 * nq], ws);
    for (m, muscle) in model.muscles.iter().enumerate() {
        let id = MuscleId::from_index(m);
        let pw = &ws.paths[muscle.path.index()];
        let eq = muscle
            .model
            .equilibrate(pw.length_m, pw.speed_m_per_s, state.activation(model, id))
            .map_err(|source| EngineError::Equilibrium { muscle: muscle.name.clone(), source })?;
        state.set_fiber_length(model, id, eq.fiber_length_m);
    }
    ws.invalidate();
    Ok(())
}
