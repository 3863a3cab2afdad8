//! SYNTHETIC TEST DATA for the report writers — not simulation output.
//!
//! The series below are made up to look physically plausible (a minimum-jerk reference, a small
//! tracking error, gravity plus inertia moments, activations that follow the moment, a gravity
//! compensator's cable tension and strap forces, a basal-plus-activation metabolic rate) so that
//! the figures and tables can be checked by eye and by value. Nothing here is physics of the
//! platform; the closed loop produces the real numbers.

#![allow(dead_code)]

use std::path::PathBuf;

use exo_sim::results::{Column, RunResult};
use exo_sim::study::{ConditionRun, Study, StudyResults, level_text};

pub const MUSCLES: [&str; 6] = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"];

/// Minimum-jerk q, qd, qdd for 0 -> 1.57 rad over t_end.
pub fn min_jerk(t: f64, t_end: f64) -> (f64, f64, f64) {
    let s = (t / t_end).clamp(0.0, 1.0);
    let q = 1.57 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
    let qd = 1.57 * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / t_end;
    let qdd = 1.57 * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (t_end * t_end);
    (q, qd, qdd)
}

/// The paper study's columns (names and units), as the loop records them.
pub fn columns() -> Vec<Column> {
    let mut v: Vec<(String, &str)> = vec![
        ("time".into(), "s"),
        ("q_ref".into(), "rad"),
        ("r_elbow_flex".into(), "rad"),
        ("r_elbow_flex_speed".into(), "rad/s"),
    ];
    v.extend(MUSCLES.iter().map(|m| (format!("{m}_activation"), "")));
    v.extend(MUSCLES.iter().map(|m| (format!("{m}_excitation"), "")));
    for (n, u) in [
        ("flexor_activation", ""),
        ("muscle_moment", "N·m"),
        ("device_moment", "N·m"),
        ("joint_reaction_force", "N"),
        ("flexor_tension", "N"),
        ("extensor_tension", "N"),
        ("strap_normal_force", "N"),
        ("strap_shear_force", "N"),
        ("metabolic_rate", "W"),
        ("so_status", "code"),
        ("biceps_activation", ""),
        ("metabolic_rate_no_basal", "W"),
    ] {
        v.push((n.into(), u));
    }
    // the probes' titles of the measures the tables name
    let title = |n: &str| match n {
        "flexor_activation" => "Flexor activation".to_string(),
        "muscle_moment" => "Joint (muscle) moment".to_string(),
        "joint_reaction_force" => "Joint reaction force".to_string(),
        "metabolic_rate" => "Metabolic rate".to_string(),
        other => other.to_string(),
    };
    v.into_iter().map(|(name, unit)| Column { title: title(&name), name, unit: unit.into() }).collect()
}

/// One synthetic condition sampled every `h` seconds.
pub fn synthetic_run(name: &str, t_end: f64, load: f64, assisted: bool, h: f64) -> RunResult {
    let n = (t_end / h).round() as usize + 1;
    let mut c = RunResult::new(name, columns(), n).unwrap();
    let (m, lc, ll, g) = (1.53, 0.18, 0.35, 9.80665);
    let inertia = 0.02 + 1.53 * lc * lc + load * ll * ll;
    let mut err2 = 0.0;
    let mut err_max: f64 = 0.0;
    let mut infeasible = 0;
    for k in 0..n {
        let t = k as f64 * h;
        let (qr, qdr, qddr) = min_jerk(t, t_end);
        let s = t / t_end;
        let e = 4e-4 * (std::f64::consts::PI * s).sin() * if assisted { 1.3 } else { 1.0 };
        let q = qr - e;
        let qd = qdr - 4e-4 * std::f64::consts::PI / t_end * (std::f64::consts::PI * s).cos();
        err2 += e * e;
        err_max = err_max.max(e.abs());
        let gravity = (m * g * lc + load * g * ll) * q.sin();
        let tau_id = inertia * qddr + gravity;
        let device = if assisted { gravity * 0.97 } else { 0.0 };
        let tau_m = tau_id - device;
        let flex = (0.01 + tau_m.max(0.0) / 55.0).min(1.0);
        let ext = (0.01 + (-tau_m).max(0.0) / 70.0).min(1.0);
        let r1 = 0.030 + 0.094 * q / 1.57;
        let t1 = if assisted { device.max(0.0) / r1 } else { 0.0 };
        let phi = 0.07 + 0.75 * q / 1.57;
        let normal = t1 * phi.sin();
        let shear = t1 * phi.cos();
        let acts = [ext, ext * 0.9, ext * 0.95, flex, flex * 0.97, flex * 1.05];
        let acts: Vec<f64> = acts.iter().map(|a| a.clamp(0.01, 1.0)).collect();
        let excs: Vec<f64> = acts.iter().map(|a| (a * 1.04).clamp(0.01, 1.0)).collect();
        let flex_mean = (acts[3] + acts[4] + acts[5]) / 3.0;
        let jrf = (m + load) * g * (0.8 + 0.2 * q.cos()) + tau_m.abs() / 0.04 + 0.15 * t1;
        let basal = 1.2 * (4.0 + load);
        let metab = basal + 180.0 * acts.iter().map(|a| a * a).sum::<f64>();
        let status = if flex >= 1.0 { 1.0 } else { 0.0 };
        if status > 0.0 {
            infeasible += 1;
        }
        let mut row = vec![t, qr, q, qd];
        row.extend(&acts);
        row.extend(&excs);
        row.extend([flex_mean, tau_m, device, jrf, t1, 0.0, normal, shear, metab, status]);
        row.extend([(acts[3] + acts[4]) / 2.0, metab - basal]);
        c.push_row(&row).expect("synthetic row width");
    }
    let s = &mut c.summary;
    s.tracking = vec![exo_sim::results::TrackingError {
        coordinate: "r_elbow_flex".into(),
        rms: (err2 / n as f64).sqrt(),
        max: err_max,
    }];
    s.samples = n;
    s.infeasible_steps = infeasible;
    s.wall_s = 0.002 * t_end;
    c
}

/// The 12 synthetic conditions with the paper study's spec (tables and figures) and scenarios.
pub fn synthetic_study() -> StudyResults {
    let h = 1.0 / 120.0;
    let study = Study::paper().unwrap();
    let arm26 = exo_msk::Model::from_document(&exo_msk::model::arm26_document()).unwrap();
    let runs: Vec<ConditionRun> = study
        .spec
        .conditions
        .iter()
        .zip(&study.scenarios)
        .map(|(c, s)| {
            let level = |f: &str| c.factors.get(f).map(level_text).unwrap_or_default();
            let t_end = if level("speed") == "fast" { 1.0 } else { 2.0 };
            let load: f64 = level("load_kg").parse().unwrap();
            let assisted = level("assistance") == "assisted";
            let scenario = s.resolve(std::path::Path::new("."), Some(&arm26), "synthetic").unwrap();
            ConditionRun { spec: c.clone(), scenario, result: synthetic_run(&c.name, t_end, load, assisted, h) }
        })
        .collect();
    StudyResults {
        simulation_wall_s: runs.iter().map(|c| c.result.summary.wall_s).sum(),
        spec: study.spec,
        runs,
        jobs: 2,
    }
}

/// A fresh empty directory for one test (kept under $EXO_REPORT_KEEP if set, for looking at).
pub fn out_dir(name: &str) -> PathBuf {
    let base = match std::env::var_os("EXO_REPORT_KEEP") {
        Some(v) if !v.is_empty() => PathBuf::from(v),
        _ => std::env::temp_dir().join(format!("exo-report-test-{}", std::process::id())),
    };
    let d = base.join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create test dir");
    d
}
