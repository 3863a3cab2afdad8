//! `exoloop analyze`: analyses along a states trajectory (OpenSim's AnalyzeTool with a states
//! file): Umberger 2010 metabolics (metabolics-umberger.md) and joint reaction loads
//! (joint-reaction.md), per row.
//!
//! States: what `exoloop forward` writes (CSV `<coord>`, `<coord>_speed`,
//! `<muscle>_activation`, `<muscle>_fiber_length`, `<muscle>_excitation`), or an OpenSim states
//! `.sto` (4.x labels `/jointset/<joint>/<coord>/value`, `/speed`, `/forceset/<m>/activation`,
//! `/fiber_length`; 3.x labels `<coord>`, `<coord>_u`, `<m>.activation`, `<m>.fiber_length`).
//! Each row is realised with its excitations as controls; accelerations come from forward
//! dynamics with the muscle forces of the state.

use crate::common::{
    AdjustArgs, CliError, CliResult, ModelArgs, adjust_model, check_out, load_model, read_table, write_table,
};
use exo_analysis::joint_reaction::{JointReaction, ReactionScratch, joint_reactions};
use exo_analysis::metabolics::{
    MetabolicInputs, UmbergerMuscleParams, UmbergerSettings, basal_rate_w, muscle_rates, raw_components,
};
use exo_msk::Workspace;
use exo_msk::ids::{MuscleId, PathId};
use exo_msk::model::{Model, MotionType};
use exo_msk::multibody::BodyForce;
use exo_msk::path::apply_path_tension;
use exo_msk::workspace::{realize_acceleration, realize_dynamics, realize_position, realize_velocity};
use std::path::{Path, PathBuf};

/// Arguments of `exoloop analyze`.
#[derive(clap::Args, Debug)]
pub struct AnalyzeCmd {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    adjust: AdjustArgs,
    /// States: what `exoloop forward` writes, or an OpenSim states .sto (4.x or 3.x labels).
    #[arg(long)]
    states: PathBuf,
    /// Umberger 2010 metabolics with OpenSim 4.6's defaults: `metabolic_rate_total`,
    /// `metabolic_rate_basal`, `<muscle>_metabolic_rate` (W), and the raw component columns
    /// (`<muscle>_activation_maintenance_rate`, `_shortening_rate`, `_basal_rate`,
    /// `_mechanical_work_rate`, each term alone with the clamps off, and their `_total`/`_basal`).
    #[arg(long)]
    metabolics: bool,
    /// A metabolics setting, by its OpenSim property name: `KEY=VALUE` for the probe
    /// (e.g. `aerobic_factor=1.5`, `use_Bhargava_recruitment_model=false`) or
    /// `MUSCLE.KEY=VALUE` / `all.KEY=VALUE` per muscle (`specific_tension`, `density`,
    /// `ratio_slow_twitch_fibers`, `provided_muscle_mass`). Defaults: the model's own
    /// Umberger2010MuscleMetabolicsProbe (only the muscles it lists count), else OpenSim 4.6's.
    #[arg(long = "metabolics-option", value_name = "KEY=VALUE")]
    metabolics_option: Vec<String>,
    /// Joint reaction loads on each joint's child body at the child joint frame origin:
    /// `<joint>_reaction_{force,moment,point}_{x,y,z}_in_{ground,child}` (N, N m, m).
    #[arg(long = "joint-reaction")]
    joint_reaction: bool,
    /// Output table (.csv or .sto).
    #[arg(long)]
    out: PathBuf,
}

/// A states trajectory resolved against a model.
pub struct States {
    /// Row times, s.
    pub times: Vec<f64>,
    /// State vectors y, one per row.
    pub y: Vec<Vec<f64>>,
    /// Controls (excitations), one per row.
    pub controls: Vec<Vec<f64>>,
}

fn find_column(table: &exo_osim::Table, candidates: &[String]) -> Option<usize> {
    candidates.iter().find_map(|c| table.column(c))
}

/// Reads a states file for `model` (see the module docs); a missing muscle state or unlocked
/// coordinate is an error, a missing excitation is 0 with a warning.
pub fn read_states(model: &Model, path: &Path) -> CliResult<States> {
    let table = read_table(path)?;
    let file = path.display().to_string();
    let time = table.column("time").ok_or_else(|| {
        CliError::Input(format!("{file}: expected a `time` column, found {}", table.labels.join(", ")))
    })?;
    if table.rows.is_empty() {
        return Err(CliError::Input(format!("{file}: expected at least one data row, found none")));
    }
    let nq = model.nq();
    let mut used = vec![false; table.labels.len()];
    used[time] = true;
    // (state index, column, scale)
    let mut map: Vec<(usize, usize, f64)> = Vec::new();
    let mut warnings = Vec::new();
    for (i, c) in model.coordinates.iter().enumerate() {
        let joint = &model.joints[c.joint.index()].name;
        let scale = if table.in_degrees && c.motion_type == MotionType::Rotational {
            std::f64::consts::PI / 180.0
        } else {
            1.0
        };
        for (slot, names) in [
            (i, vec![c.name.clone(), format!("/jointset/{joint}/{}/value", c.name)]),
            (
                nq + i,
                vec![
                    format!("{}_speed", c.name),
                    format!("{}_u", c.name),
                    format!("/jointset/{joint}/{}/speed", c.name),
                ],
            ),
        ] {
            let col = find_column(&table, &names);
            if let Some(k) = col {
                used[k] = true;
            }
            match (col, c.locked) {
                (Some(k), false) => map.push((slot, k, scale)),
                (None, false) => {
                    return Err(CliError::Input(format!(
                        "{file}: missing the state `{}` of coordinate `{}` (expected a column {})",
                        if slot < nq { "value" } else { "speed" },
                        c.name,
                        names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(" or ")
                    )));
                }
                (Some(k), true) => {
                    let held = if slot < nq { c.default_value } else { 0.0 };
                    let worst = table.rows.iter().map(|r| (r[k] * scale - held).abs()).fold(0.0, f64::max);
                    if worst > 1e-9 * held.abs().max(1.0) {
                        warnings.push(format!(
                            "{file}: column `{}` is ignored: `{}` is locked at {held}, the column differs by up to {worst:e}",
                            table.labels[k], c.name
                        ));
                    }
                }
                (None, true) => {}
            }
        }
    }
    for (m, mu) in model.muscles.iter().enumerate() {
        let id = MuscleId::from_index(m);
        for (slot, what) in [(model.activation_index(id), "activation"), (model.fiber_length_index(id), "fiber_length")]
        {
            let names = vec![
                format!("{}_{what}", mu.name),
                format!("/forceset/{}/{what}", mu.name),
                format!("{}.{what}", mu.name),
            ];
            let k = find_column(&table, &names).ok_or_else(|| {
                CliError::Input(format!(
                    "{file}: missing the state `{what}` of muscle `{}` (expected a column {})",
                    mu.name,
                    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(" or ")
                ))
            })?;
            used[k] = true;
            map.push((slot, k, 1.0));
        }
    }
    let mut control_map = Vec::new();
    let mut missing_excitation = Vec::new();
    for (a, name) in model.names.actuators.iter().enumerate() {
        let names = vec![
            format!("{name}_excitation"),
            format!("{name}.excitation"),
            format!("/forceset/{name}/excitation"),
            format!("{name}_control"),
        ];
        match find_column(&table, &names) {
            Some(k) => {
                used[k] = true;
                control_map.push((a, k));
            }
            None => missing_excitation.push(name.clone()),
        }
    }
    if !missing_excitation.is_empty() {
        warnings.push(format!(
            "{file}: no excitation column for {} (`<name>_excitation`): their controls are 0",
            missing_excitation.join(", ")
        ));
    }
    // derived outputs of `exoloop forward` are expected and ignored; anything else is reported
    let unused: Vec<&str> = table
        .labels
        .iter()
        .enumerate()
        .filter(|(k, l)| !used[*k] && !l.ends_with("_tendon_force"))
        .map(|(_, l)| l.as_str())
        .collect();
    if !unused.is_empty() {
        warnings.push(format!("{file}: columns not used: {}", unused.join(", ")));
    }
    for w in &warnings {
        eprintln!("exoloop: warning: {w}");
    }

    let default = exo_msk::State::default_for(model);
    let mut states = States { times: Vec::new(), y: Vec::new(), controls: Vec::new() };
    for (r, row) in table.rows.iter().enumerate() {
        let t = row[time];
        if let Some(&prev) = states.times.last() {
            if t <= prev || t.is_nan() {
                return Err(CliError::Input(format!(
                    "{file}: data row {}: time {t} s does not come after the previous row's {prev} s",
                    r + 1
                )));
            }
        }
        let mut y = default.y.clone();
        for &(slot, k, scale) in &map {
            y[slot] = row[k] * scale;
        }
        let mut u = vec![0.0; model.n_actuators()];
        for &(a, k) in &control_map {
            u[a] = row[k];
        }
        if let Some(k) =
            map.iter().map(|&(_, k, _)| k).chain(control_map.iter().map(|&(_, k)| k)).find(|&k| !row[k].is_finite())
        {
            return Err(CliError::Input(format!(
                "{file}: data row {}, column `{}`: expected a finite number, found {}",
                r + 1,
                table.labels[k],
                row[k]
            )));
        }
        states.times.push(t);
        states.y.push(y);
        states.controls.push(u);
    }
    Ok(states)
}

const COMPONENTS: [&str; 5] =
    ["metabolic_rate", "activation_maintenance_rate", "shortening_rate", "basal_rate", "mechanical_work_rate"];

/// Runs the command.
pub fn run(cmd: AnalyzeCmd) -> CliResult<()> {
    let out = check_out(&cmd.out)?;
    if !cmd.metabolics && !cmd.joint_reaction {
        return Err(CliError::Input("nothing to analyze: give --metabolics and/or --joint-reaction".into()));
    }
    let mut model = load_model(&cmd.model)?;
    adjust_model(&mut model, &cmd.adjust)?;
    let states = read_states(&model, &cmd.states)?;

    let mut labels = vec!["time".to_string()];
    if cmd.metabolics {
        for comp in COMPONENTS {
            labels.push(format!("{comp}_total"));
            labels.push(format!("{comp}_basal"));
            labels.extend(model.muscles.iter().map(|m| format!("{}_{comp}", m.name)));
        }
    }
    if cmd.joint_reaction {
        for j in &model.joints {
            for frame in ["ground", "child"] {
                for what in ["force", "moment", "point"] {
                    for axis in ["x", "y", "z"] {
                        labels.push(format!("{}_reaction_{what}_{axis}_in_{frame}", j.name));
                    }
                }
            }
        }
    }

    let (settings, muscle_params, listed) = metabolics_settings(&model, &cmd.metabolics_option)?;
    let basal = basal_rate_w(&settings, model.total_mass_kg());
    let masses: Vec<f64> = model
        .muscles
        .iter()
        .zip(&muscle_params)
        .map(|(m, params)| {
            let p = m.model.params();
            params.muscle_mass_kg(p.max_isometric_force_n, p.optimal_fiber_length_m)
        })
        .collect();
    let nq = model.nq();
    let nm = model.n_muscles();
    let mut ws = Workspace::new(&model);
    let mut applied = vec![BodyForce::default(); model.bodies.len()];
    let mut mobility = vec![0.0; nq];
    let mut scratch = ReactionScratch::new(&model);
    let mut reactions = vec![JointReaction::default(); model.joints.len()];
    let mut per_muscle = vec![[0.0; 5]; nm];
    let mut rows = Vec::with_capacity(states.times.len());
    for r in 0..states.times.len() {
        let t = states.times[r];
        let y = &states.y[r];
        let controls = &states.controls[r];
        realize_position(&model, &y[..nq], &mut ws);
        realize_velocity(&model, &y[nq..2 * nq], &mut ws);
        realize_dynamics(&model, y, controls, &mut ws);
        realize_acceleration(&model, &mut ws).map_err(|e| CliError::Simulation(format!("t = {t} s: {e}")))?;
        let mut row = Vec::with_capacity(labels.len());
        row.push(t);
        if cmd.metabolics {
            let mut total = basal;
            for (m, mu) in model.muscles.iter().enumerate() {
                if !listed[m] {
                    // not in the model's probe: contributes nothing
                    per_muscle[m] = [0.0; 5];
                    continue;
                }
                let s = &ws.muscles[m];
                let p = mu.model.params();
                let inputs = MetabolicInputs {
                    excitation: controls[mu.actuator.index()],
                    activation: s.activation,
                    active_fiber_force_n: s.active_fiber_force_n,
                    normalized_fiber_length: s.normalized_fiber_length,
                    fiber_velocity_m_per_s: s.fiber_velocity_m_per_s,
                    optimal_fiber_length_m: p.optimal_fiber_length_m,
                    active_force_length_multiplier: s.active_force_length_multiplier,
                    max_contraction_velocity: p.max_contraction_velocity,
                };
                let rates = muscle_rates(&settings, &muscle_params[m], masses[m], &inputs);
                let raw = raw_components(&settings, &muscle_params[m], masses[m], &inputs);
                per_muscle[m] =
                    [rates.total_w, raw.activation_maintenance_w, raw.shortening_w, 0.0, raw.mechanical_work_w];
                total += rates.total_w;
            }
            for (c, _) in COMPONENTS.iter().enumerate() {
                // the component probes run with only that term on: basal only in `basal_rate`
                let (b, sum): (f64, f64) = match c {
                    0 => (basal, total - basal),
                    3 => (basal, 0.0),
                    _ => (0.0, per_muscle.iter().map(|v| v[c]).sum()),
                };
                row.push(b + sum);
                row.push(b);
                row.extend(per_muscle.iter().map(|v| v[c]));
            }
        }
        if cmd.joint_reaction {
            applied.copy_from_slice(&ws.body_forces);
            for p in 0..model.paths.len() {
                let tension = ws.path_tension_n[p];
                if tension != 0.0 {
                    apply_path_tension(
                        &model,
                        PathId::from_index(p),
                        &ws.paths[p],
                        &ws.kin,
                        tension,
                        &mut applied,
                        &mut mobility,
                    );
                }
            }
            joint_reactions(&model, &ws.kin, &ws.udot, &applied, &mut scratch, &mut reactions);
            for jr in &reactions {
                for v in [
                    jr.force_in_ground_n,
                    jr.moment_in_ground_n_m,
                    jr.point_in_ground_m,
                    jr.force_in_child_n,
                    jr.moment_in_child_n_m,
                    jr.point_in_child_m,
                ] {
                    row.extend_from_slice(v.as_slice());
                }
            }
        }
        rows.push(row);
    }
    write_table(&out, "exoloop_analyze", &labels, &rows)
}

/// The probe settings and per-muscle parameters from `--metabolics-option` (OpenSim 4.6's
/// defaults otherwise).
/// Settings, per-muscle parameters and which muscles count: the model's own
/// Umberger2010MuscleMetabolicsProbe if it has one (only the muscles it lists), else OpenSim
/// 4.6's defaults for every muscle; then the command-line options.
fn metabolics_settings(
    model: &Model,
    options: &[String],
) -> CliResult<(UmbergerSettings, Vec<UmbergerMuscleParams>, Vec<bool>)> {
    let probe = exo_analysis::metabolics::ModelMetabolics::from_model(model)
        .unwrap_or_else(|| exo_analysis::metabolics::ModelMetabolics::defaults(model));
    let listed: Vec<bool> = probe.muscles.iter().map(Option::is_some).collect();
    let mut settings = probe.settings;
    let mut params: Vec<UmbergerMuscleParams> = probe.muscles.iter().map(|p| p.unwrap_or_default()).collect();
    for opt in options {
        let (key, value) = opt
            .split_once('=')
            .ok_or_else(|| CliError::Input(format!("--metabolics-option {opt}: expected KEY=VALUE")))?;
        let err = |e: String| CliError::Input(format!("--metabolics-option {opt}: {e}"));
        match key.split_once('.') {
            Some(("all", k)) => {
                for p in &mut params {
                    p.set(k, value).map_err(err)?;
                }
            }
            Some((muscle, k)) => {
                let m = model.names.muscle(muscle).ok_or_else(|| {
                    CliError::Input(format!(
                        "--metabolics-option {opt}: the model has no muscle `{muscle}` (it has: {})",
                        model.names.muscles.join(", ")
                    ))
                })?;
                params[m.index()].set(k, value).map_err(err)?;
            }
            None => settings.set(key, value).map_err(err)?,
        }
    }
    Ok((settings, params, listed))
}
