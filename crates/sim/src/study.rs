//! The paper's study: {fast, slow} × {0, 2, 5 kg} × {unassisted, assisted}, run in parallel.

use crate::closed_loop::{LoopError, LoopRecord};
use crate::results::{ConditionKey, ConditionResult, Speed, StudyResults};
use crate::scenario::{Scenario, ScenarioError};
use exo_msk::Model;
use rayon::prelude::*;
use std::path::Path;

/// Runs one condition of the study on a copy of `base_model` (arm26 as loaded).
pub fn run_condition(key: &ConditionKey, base_model: &Model, control_step_s: f64) -> Result<LoopRecord, ScenarioError> {
    let mut s = Scenario::paper(key.speed.duration_s(), key.load_kg, key.assisted);
    s.loop_.control_step_s = control_step_s;
    let mut lp = s.build(Path::new("."), Some(base_model.clone()), "study")?;
    Ok(lp.run()?)
}

/// A study condition's record as the report's result type.
pub fn to_condition_result(key: ConditionKey, rec: LoopRecord) -> Result<ConditionResult, ScenarioError> {
    let mut r = ConditionResult::new(key, rec.muscle_names.clone(), rec.columns.first().map_or(0, |c| c.len()));
    for (name, col) in rec.names.iter().zip(rec.columns) {
        match r.column_mut(name) {
            Some(c) => *c = col,
            None => r.columns.push((name.clone(), col)),
        }
    }
    r.tracking_rms_rad = rec.tracking_rms_rad;
    r.tracking_max_rad = rec.tracking_max_rad;
    r.infeasible_steps = rec.infeasible_steps;
    r.wall_s = rec.wall_s;
    r.validate().map_err(|e| ScenarioError::Loop(LoopError::Setting { key: "results", message: e.to_string() }))?;
    Ok(r)
}

/// Runs the 12 conditions on `jobs` threads (0 = all cores), calling `progress` after each.
pub fn run_study<F>(
    base_model: &Model,
    control_step_s: f64,
    jobs: usize,
    progress: F,
) -> Result<StudyResults, ScenarioError>
where
    F: Fn(&ConditionKey) + Sync,
{
    let keys = ConditionKey::study();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| ScenarioError::Loop(LoopError::Setting { key: "jobs", message: e.to_string() }))?;
    let start = std::time::Instant::now();
    let records: Vec<Result<ConditionResult, ScenarioError>> = pool.install(|| {
        keys.par_iter()
            .map(|k| {
                let r = run_condition(k, base_model, control_step_s).and_then(|rec| to_condition_result(*k, rec));
                progress(k);
                r
            })
            .collect()
    });
    let simulation_wall_s = start.elapsed().as_secs_f64();
    let conditions = records.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(StudyResults {
        conditions,
        simulation_wall_s,
        control_step_s,
        jobs: pool.current_num_threads(),
        settings: vec![
            ("model".into(), "builtin:arm26, r_shoulder_elev locked at 0".into()),
            ("reference".into(), "minimum jerk 0 -> 1.57 rad over 1 s (fast) and 2 s (slow)".into()),
            ("gains".into(), "kp 900 s^-2, kv 60 s^-1".into()),
            ("control step".into(), format!("{control_step_s:.6} s")),
            ("integrator".into(), "Runge-Kutta-Merson, accuracy 1e-8".into()),
            ("speeds".into(), Speed::ALL.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")),
        ],
    })
}
