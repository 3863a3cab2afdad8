//! `exoloop geometry`: muscle path lengths and moment arms at given poses.

use crate::common::{CliError, CliResult, ModelArgs, check_out, coordinate, load_model, read_table, write_table};
use exo_msk::State;
use exo_msk::workspace::{Workspace, realize_position};
use std::path::PathBuf;

/// Arguments of `exoloop geometry`.
#[derive(clap::Args, Debug)]
pub struct GeometryCmd {
    #[command(flatten)]
    model: ModelArgs,
    /// Poses: a CSV (or .sto/.mot) with coordinate-name columns, one pose per row; coordinates
    /// not named stay at their defaults.
    #[arg(long)]
    poses: PathBuf,
    /// Output: the pose columns, then `<muscle>_length` and `<muscle>_moment_arm_<coordinate>`.
    #[arg(long)]
    out: PathBuf,
}

/// Runs the command.
pub fn run(cmd: GeometryCmd) -> CliResult<()> {
    let out = check_out(&cmd.out)?;
    let model = load_model(&cmd.model)?;
    let poses = read_table(&cmd.poses)?;
    let mut cols = Vec::new();
    for (i, label) in poses.labels.iter().enumerate() {
        if label == "time" {
            continue;
        }
        let c = coordinate(&model, label, &format!("{}: column `{label}`", cmd.poses.display()))?;
        cols.push((i, c));
    }
    if cols.is_empty() {
        return Err(CliError::Input(format!("{}: no coordinate columns", cmd.poses.display())));
    }
    let deg = poses.in_degrees;
    let mut labels: Vec<String> = cols.iter().map(|(i, _)| poses.labels[*i].clone()).collect();
    for m in &model.muscles {
        labels.push(format!("{}_length", m.name));
        for c in &model.coordinates {
            labels.push(format!("{}_moment_arm_{}", m.name, c.name));
        }
    }
    let mut ws = Workspace::new(&model);
    let mut state = State::default_for(&model);
    let mut rows = Vec::with_capacity(poses.rows.len());
    for row in &poses.rows {
        let q = state.q_mut(&model);
        let mut out_row = Vec::with_capacity(labels.len());
        for &(i, c) in &cols {
            let v = if deg && model.coordinates[c.index()].motion_type == exo_msk::model::MotionType::Rotational {
                row[i].to_radians()
            } else {
                row[i]
            };
            q[c.index()] = v;
            out_row.push(v);
        }
        realize_position(&model, state.q(&model), &mut ws);
        for m in &model.muscles {
            out_row.push(ws.path_length(m.path));
            for c in 0..model.nq() {
                out_row.push(ws.moment_arm(&model, m.path, c));
            }
        }
        rows.push(out_row);
    }
    write_table(&out, "geometry", &labels, &rows)
}
