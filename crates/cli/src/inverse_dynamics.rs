//! `exoloop inverse-dynamics`: the generalised forces that reproduce a motion (multibody.md §6,
//! OpenSim's InverseDynamicsTool with muscles excluded).

use crate::common::{AdjustArgs, CliError, CliResult, ModelArgs, adjust_model, check_out, load_model, write_table};
use exo_command::so_problem::InverseDynamics;
use exo_msk::model::Model;
use exo_msk::motion::{Motion, MotionOptions, read_motion};
use exo_msk::multibody::{Kinematics, update_positions, update_velocities};
use std::path::{Path, PathBuf};

/// Arguments of `exoloop inverse-dynamics`.
#[derive(clap::Args, Debug)]
pub struct InverseDynamicsCmd {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    adjust: AdjustArgs,
    /// The motion: CSV, .mot or .sto with `time` and coordinate columns (`<coord>`, optionally
    /// `<coord>_speed`, `<coord>_acceleration`; otherwise differentiated by quintic splines).
    #[arg(long)]
    motion: PathBuf,
    /// Low-pass cutoff for the coordinates, Hz (OpenSim's pad + 3rd-order Butterworth forward-backward).
    #[arg(long = "lowpass", value_name = "HZ")]
    lowpass: Option<f64>,
    /// Output table (.csv, or .sto): `time`, then `<coord>_force` (N m or N) per unlocked coordinate.
    #[arg(long)]
    out: PathBuf,
}

/// Reads a motion for `model`, printing its warnings.
pub fn load_motion(model: &Model, path: &Path, lowpass: Option<f64>) -> CliResult<Motion> {
    let motion = read_motion(model, path, &MotionOptions { lowpass_cutoff_hz: lowpass })
        .map_err(|e| CliError::Input(e.to_string()))?;
    for w in &motion.warnings {
        eprintln!("exoloop: warning: {w}");
    }
    Ok(motion)
}

/// Runs the command.
pub fn run(cmd: InverseDynamicsCmd) -> CliResult<()> {
    let out = check_out(&cmd.out)?;
    let mut model = load_model(&cmd.model)?;
    adjust_model(&mut model, &cmd.adjust)?;
    let motion = load_motion(&model, &cmd.motion, cmd.lowpass)?;
    let free: Vec<usize> = (0..model.nq()).filter(|&c| !model.coordinates[c].locked).collect();
    let mut labels = vec!["time".to_string()];
    labels.extend(free.iter().map(|&c| format!("{}_force", model.coordinates[c].name)));
    let mut kin = Kinematics::new(&model);
    let mut id = InverseDynamics::new(&model);
    let zero = vec![0.0; model.nq()];
    let mut rows = Vec::with_capacity(motion.n_rows());
    for r in 0..motion.n_rows() {
        update_positions(&model, motion.q_row(r), &mut kin);
        update_velocities(&model, motion.u_row(r), &mut kin);
        let tau = id.compute(&model, &kin, motion.udot_row(r), &zero);
        let mut row = Vec::with_capacity(labels.len());
        row.push(motion.times[r]);
        row.extend(free.iter().map(|&c| tau[c]));
        if let Some(k) = row.iter().position(|v| !v.is_finite()) {
            return Err(CliError::Simulation(format!(
                "inverse dynamics at t = {} s: `{}` is not finite (check the motion's values)",
                motion.times[r], labels[k]
            )));
        }
        rows.push(row);
    }
    write_table(&out, "Inverse Dynamics Generalized Forces", &labels, &rows)
}
