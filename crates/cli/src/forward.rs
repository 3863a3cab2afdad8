//! `exoloop forward`: forward dynamics of a model under piecewise-constant excitations.

use crate::common::{
    AdjustArgs, CliError, CliResult, ModelArgs, OutFormat, adjust_model, check_out, coord_value, load_model,
    out_format, read_table, write_table, write_text,
};
use exo_msk::State;
use exo_msk::forward::{ControlSchedule, ForwardSettings, simulate};
use exo_msk::ids::MuscleId;
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::workspace::{Workspace, equilibrate_muscles, realize_dynamics, realize_position, realize_velocity};
use std::path::{Path, PathBuf};

/// Arguments of `exoloop forward`.
#[derive(clap::Args, Debug)]
pub struct ForwardCmd {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    adjust: AdjustArgs,
    /// Initial value of a coordinate (rad or m): `--init r_elbow_flex=0.5`.
    #[arg(long = "init", value_name = "COORD=VALUE")]
    init: Vec<String>,
    /// Excitations: `time` and actuator-name columns, piecewise constant (a row holds until the
    /// next); actuators not named get 0.
    #[arg(long)]
    excitations: Option<PathBuf>,
    /// Simulated time, s.
    #[arg(long)]
    duration: f64,
    /// Integrator accuracy (Runge-Kutta-Merson, OpenSim's error norm).
    #[arg(long, default_value_t = 1e-5)]
    accuracy: f64,
    /// Report interval, s.
    #[arg(long = "report-interval", default_value_t = 0.01)]
    report_interval: f64,
    /// Output table (.csv, or .sto for an OpenSim states file).
    #[arg(long)]
    out: PathBuf,
    /// Optional JSON with wall time and integrator counters.
    #[arg(long)]
    stats: Option<PathBuf>,
}

/// Reads an excitation table into a control schedule for `model`.
pub fn read_excitations(model: &Model, path: &Path) -> CliResult<ControlSchedule> {
    let table = read_table(path)?;
    let time_col =
        table.column("time").ok_or_else(|| CliError::Input(format!("{}: missing column `time`", path.display())))?;
    let mut map = Vec::new();
    for (i, label) in table.labels.iter().enumerate() {
        if i == time_col {
            continue;
        }
        let name = label.strip_suffix(".excitation").unwrap_or(label);
        let a = model.names.actuator(name).ok_or_else(|| {
            CliError::Input(format!(
                "{}: column `{label}` names no actuator of the model (it has: {})",
                path.display(),
                model.names.actuators.join(", ")
            ))
        })?;
        map.push((i, a.index()));
    }
    let n = model.n_actuators();
    let mut times = Vec::with_capacity(table.rows.len());
    let mut rows = Vec::with_capacity(table.rows.len());
    for (r, row) in table.rows.iter().enumerate() {
        let t = row[time_col];
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(CliError::Input(format!(
                    "{}: data row {}: time {t} does not increase (previous {prev})",
                    path.display(),
                    r + 1
                )));
            }
        }
        times.push(t);
        let mut u = vec![0.0; n];
        for &(i, a) in &map {
            u[a] = row[i];
        }
        rows.push(u);
    }
    if times.is_empty() {
        return Err(CliError::Input(format!("{}: no data rows", path.display())));
    }
    ControlSchedule::new(times, rows, n).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

/// Column labels of the forward output.
fn labels(model: &Model, fmt: OutFormat) -> Vec<String> {
    let mut l = vec!["time".to_string()];
    match fmt {
        OutFormat::Csv => {
            l.extend(model.coordinates.iter().map(|c| c.name.clone()));
            l.extend(model.coordinates.iter().map(|c| format!("{}_speed", c.name)));
            for m in &model.muscles {
                for q in ["excitation", "activation", "fiber_length", "tendon_force"] {
                    l.push(format!("{}_{q}", m.name));
                }
            }
        }
        OutFormat::Sto => {
            // OpenSim 4.x state names, state order
            for c in &model.coordinates {
                l.push(format!("/jointset/{}/{}/value", model.joints[c.joint.index()].name, c.name));
            }
            for c in &model.coordinates {
                l.push(format!("/jointset/{}/{}/speed", model.joints[c.joint.index()].name, c.name));
            }
            for m in &model.muscles {
                l.push(format!("/forceset/{}/activation", m.name));
                l.push(format!("/forceset/{}/fiber_length", m.name));
            }
        }
    }
    l
}

/// Runs the command.
pub fn run(cmd: ForwardCmd) -> CliResult<()> {
    let out = check_out(&cmd.out)?;
    if !(cmd.duration > 0.0 && cmd.duration.is_finite()) {
        return Err(CliError::Input(format!("--duration: expected a time > 0 s, found {}", cmd.duration)));
    }
    if !(cmd.accuracy > 0.0 && cmd.accuracy < 1.0) {
        return Err(CliError::Input(format!("--accuracy: expected a value in (0, 1), found {}", cmd.accuracy)));
    }
    if !(cmd.report_interval > 0.0 && cmd.report_interval.is_finite()) {
        return Err(CliError::Input(format!(
            "--report-interval: expected a time > 0 s, found {}",
            cmd.report_interval
        )));
    }
    let mut model = load_model(&cmd.model)?;
    adjust_model(&mut model, &cmd.adjust)?;
    let schedule = match &cmd.excitations {
        Some(p) => read_excitations(&model, p)?,
        None => ControlSchedule::constant(vec![0.0; model.n_actuators()]),
    };
    let mut state = State::default_for(&model);
    for spec in &cmd.init {
        let (c, v) = coord_value(&model, spec, "--init", true)?;
        if !model.coordinates[c.index()].locked {
            state.q_mut(&model)[c.index()] = v.unwrap_or_default();
        }
    }
    let fmt = out_format(&out);
    let labels = labels(&model, fmt);
    let mut ws = Workspace::new(&model);
    let start = std::time::Instant::now();
    equilibrate_muscles(&model, &mut state, &mut ws)
        .map_err(|e| CliError::Simulation(format!("initial equilibrium: {e}")))?;
    let equilibrium_s = start.elapsed().as_secs_f64();
    let settings = ForwardSettings {
        duration_s: cmd.duration,
        report_interval_s: cmd.report_interval,
        integrator: MersonSettings { accuracy: cmd.accuracy, ..Default::default() },
    };
    let n_rows = (cmd.duration / cmd.report_interval).ceil() as usize + 1;
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n_rows);
    let nq = model.nq();
    let stats = simulate(&model, &mut state, &schedule, &settings, &mut ws, |_, s, controls, ws| {
        let mut row = Vec::with_capacity(labels.len());
        row.push(s.t);
        match fmt {
            OutFormat::Csv => {
                row.extend_from_slice(&s.y[..2 * nq]);
                realize_position(&model, &s.y[..nq], ws);
                realize_velocity(&model, &s.y[nq..2 * nq], ws);
                realize_dynamics(&model, &s.y, controls, ws);
                for (m, muscle) in model.muscles.iter().enumerate() {
                    let ms = &ws.muscles[m];
                    row.push(controls[muscle.actuator.index()]);
                    row.push(ms.activation);
                    row.push(s.fiber_length(&model, MuscleId::from_index(m)));
                    row.push(ms.tendon_force_n);
                }
            }
            OutFormat::Sto => row.extend_from_slice(&s.y),
        }
        rows.push(row);
    })
    .map_err(|e| CliError::Simulation(format!("forward simulation: {e}")))?;
    write_table(&out, "exoloop_forward_states", &labels, &rows)?;
    if let Some(p) = &cmd.stats {
        let json = serde_json::json!({
            "wall_s": stats.wall_s + equilibrium_s,
            "steps_taken": stats.integrator.steps_taken,
            "steps_attempted": stats.integrator.steps_attempted,
            "rhs_evaluations": stats.integrator.rhs_evaluations,
        });
        write_text(p, &format!("{}\n", serde_json::to_string_pretty(&json).unwrap_or_default()))?;
    }
    Ok(())
}
