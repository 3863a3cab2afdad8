//! `exoloop static-optimization`: OpenSim's Static Optimization (cmc.md §6) along a motion:
//! per row, the activations minimising `Σ a^p` whose forces (rigid-tendon force-length-velocity,
//! `use_muscle_physiology`) produce the inverse-dynamics forces of every unlocked coordinate.

use crate::common::{
    AdjustArgs, CliError, CliResult, ModelArgs, adjust_model, check_out, coord_value, load_model, write_table,
};
use crate::inverse_dynamics::load_motion;
use exo_command::so_problem::{
    CentralPathSolver, CentralPathStatus, OPENSIM_CONVERGENCE_CRITERION, Reserve, SoAssembly, opensim_barrier_parameter,
};
use exo_command::{SoStatus, StaticOptimizer};
use exo_msk::Workspace;
use exo_msk::workspace::{realize_position, realize_velocity};
use std::path::PathBuf;

/// Status codes of the `status` column.
pub const STATUS_OPTIMAL: f64 = 0.0;
/// The target is out of reach: activations saturate, `<coord>_residual` says by how much.
pub const STATUS_INFEASIBLE: f64 = 1.0;
/// The solver hit its iteration limit (best point written).
pub const STATUS_MAX_ITERATIONS: f64 = 2.0;
/// The problem could not be posed (non-finite moment arms or forces); activations are NaN.
pub const STATUS_INVALID: f64 = 3.0;

/// Arguments of `exoloop static-optimization`.
#[derive(clap::Args, Debug)]
pub struct StaticOptimizationCmd {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    adjust: AdjustArgs,
    /// Activation exponent p of the objective Σ a^p.
    #[arg(long, default_value_t = 2.0)]
    exponent: f64,
    /// An unbounded reserve actuator on a coordinate: `--reserve r_elbow_flex=1` (optimal force, N m or N).
    #[arg(long = "reserve", value_name = "COORD=OPTIMAL_FORCE")]
    reserve: Vec<String>,
    /// The motion: CSV, .mot or .sto with `time` and coordinate columns (`<coord>`, optionally
    /// `<coord>_speed`, `<coord>_acceleration`; otherwise differentiated by quintic splines).
    #[arg(long)]
    motion: PathBuf,
    /// Low-pass cutoff for the coordinates, Hz (OpenSim's pad + 3rd-order Butterworth forward-backward).
    #[arg(long = "lowpass", value_name = "HZ")]
    lowpass: Option<f64>,
    /// OpenSim's `optimizer_convergence_criterion`: by default the result is the interior-point
    /// (central-path) solution at barrier parameter tol/√10, where OpenSim's IPOPT stops, which
    /// differs from the exact optimum by up to a few 1e-3 at small activations.
    #[arg(long, default_value_t = OPENSIM_CONVERGENCE_CRITERION, value_name = "TOL")]
    convergence: f64,
    /// Return the exact optimum (KKT conditions to round-off) instead of OpenSim's interior-point result.
    #[arg(long)]
    exact: bool,
    /// Output table (.csv or .sto): `time`, `<actuator>_activation`, `<actuator>_force`,
    /// `<coord>_residual` (N m or N, target minus achieved), `status` (0 optimal, 1 out of reach
    /// (saturated), 2 iteration limit, 3 not posable).
    #[arg(long)]
    out: PathBuf,
}

/// Runs the command.
pub fn run(cmd: StaticOptimizationCmd) -> CliResult<()> {
    let out = check_out(&cmd.out)?;
    let mut model = load_model(&cmd.model)?;
    adjust_model(&mut model, &cmd.adjust)?;
    let mut reserves = Vec::new();
    for spec in &cmd.reserve {
        let (c, f) = coord_value(&model, spec, "--reserve", true)?;
        reserves.push(Reserve { coordinate: c, optimal_force: f.unwrap_or_default() });
    }
    let mut asm = SoAssembly::new(&model, &reserves, cmd.exponent).map_err(|e| CliError::Input(e.to_string()))?;
    let motion = load_motion(&model, &cmd.motion, cmd.lowpass)?;
    let (n_eq, n_var) = (asm.n_eq(), asm.n_var());
    if n_eq == 0 {
        return Err(CliError::Input("every coordinate is locked: there is nothing to optimise".into()));
    }

    let mut labels = vec!["time".to_string()];
    labels.extend(asm.variables().iter().map(|v| format!("{}_activation", v.name)));
    labels.extend(asm.variables().iter().map(|v| format!("{}_force", v.name)));
    labels.extend(asm.free_coordinates().iter().map(|c| format!("{}_residual", model.coordinates[c.index()].name)));
    labels.push("status".into());

    let mut ws = Workspace::new(&model);
    if !(cmd.convergence > 0.0 && cmd.convergence < 1.0) {
        return Err(CliError::Input(format!("--convergence: expected a value in (0, 1), found {}", cmd.convergence)));
    }
    let mu = opensim_barrier_parameter(cmd.convergence);
    let mut central = CentralPathSolver::new(n_eq, n_var);
    let mut opt = StaticOptimizer::new(n_eq, n_var);
    let mut x = vec![0.0; n_var];
    let mut forces = vec![0.0; n_var];
    let mut residual = vec![0.0; n_eq];
    let mut rows = Vec::with_capacity(motion.n_rows());
    let (mut n_infeasible, mut n_other, mut worst) = (0usize, 0usize, (0.0f64, 0.0f64));
    for r in 0..motion.n_rows() {
        let t = motion.times[r];
        realize_position(&model, motion.q_row(r), &mut ws);
        realize_velocity(&model, motion.u_row(r), &mut ws);
        asm.assemble_rigid_tendon(&model, &ws, motion.udot_row(r), None)
            .map_err(|e| CliError::Simulation(format!("t = {t} s: {e}")))?;
        let status = match asm.problem() {
            Ok(problem)
                if !cmd.exact && matches!(central.solve(&problem, mu, &mut x), CentralPathStatus::Converged { .. }) =>
            {
                STATUS_OPTIMAL
            }
            Ok(problem) => {
                // exact optimum, or the target is at or beyond the bounds' reach
                let outcome = opt.solve(&problem, &mut x);
                match outcome.status {
                    SoStatus::Optimal => STATUS_OPTIMAL,
                    SoStatus::Infeasible { max_residual } => {
                        n_infeasible += 1;
                        if max_residual > worst.0 {
                            worst = (max_residual, t);
                        }
                        STATUS_INFEASIBLE
                    }
                    SoStatus::MaxIterations => {
                        n_other += 1;
                        STATUS_MAX_ITERATIONS
                    }
                    SoStatus::InvalidOutputLength { .. } => {
                        n_other += 1;
                        x.iter_mut().for_each(|v| *v = f64::NAN);
                        STATUS_INVALID
                    }
                }
            }
            Err(e) => {
                eprintln!("exoloop: warning: t = {t} s: the static optimisation cannot be posed: {e}");
                n_other += 1;
                x.iter_mut().for_each(|v| *v = f64::NAN);
                STATUS_INVALID
            }
        };
        asm.forces(&x, &mut forces);
        asm.residual(&x, &mut residual);
        let mut row = Vec::with_capacity(labels.len());
        row.push(t);
        row.extend_from_slice(&x);
        row.extend_from_slice(&forces);
        row.extend_from_slice(&residual);
        row.push(status);
        rows.push(row);
    }
    if n_infeasible > 0 {
        eprintln!(
            "exoloop: warning: static optimisation: the target is out of reach at {n_infeasible} of {} rows \
             (activations saturate; worst residual {:.6e} at t = {} s; see the `_residual` and `status` columns; \
             add --reserve COORD=OPTIMAL_FORCE to cover it)",
            motion.n_rows(),
            worst.0,
            worst.1
        );
    }
    if n_other > 0 {
        eprintln!(
            "exoloop: warning: static optimisation: {n_other} rows did not converge or could not be posed (status 2 or 3)"
        );
    }
    write_table(&out, "Static Optimization", &labels, &rows)
}
