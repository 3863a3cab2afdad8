//! SYNTHETIC TEST DATA for the report writers — not simulation output.
//!
//! The series below are made up to look physically plausible (a minimum-jerk reference, a small
//! tracking error, gravity plus inertia moments, activations that follow the moment, a gravity
//! compensator's cable tension and strap forces, a basal-plus-activation metabolic rate) so that
//! the figures and tables can be checked by eye and by value. Nothing here is physics of the
//! platform; the closed loop produces the real numbers.

#![allow(dead_code)]

use std::path::PathBuf;

use exo_sim::results::{ConditionKey, ConditionResult, StudyResults, required_columns};

pub const MUSCLES: [&str; 6] = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"];

/// Minimum-jerk q, qd, qdd for 0 -> 1.57 rad over t_end.
pub fn min_jerk(t: f64, t_end: f64) -> (f64, f64, f64) {
    let s = (t / t_end).clamp(0.0, 1.0);
    let q = 1.57 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
    let qd = 1.57 * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / t_end;
    let qdd = 1.57 * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (t_end * t_end);
    (q, qd, qdd)
}

/// One synthetic condition sampled every `h` seconds.
pub fn synthetic_condition(key: ConditionKey, h: f64) -> ConditionResult {
    let t_end = key.speed.duration_s();
    let n = (t_end / h).round() as usize + 1;
    let muscles: Vec<String> = MUSCLES.iter().map(|s| s.to_string()).collect();
    let mut c = ConditionResult::new(key, muscles.clone(), n);
    // the two optional columns, after the required ones
    c.columns.push(("biceps_activation".into(), Vec::with_capacity(n)));
    c.columns.push(("metabolic_rate_no_basal".into(), Vec::with_capacity(n)));
    let (m, lc, ll, g) = (1.53, 0.18, 0.35, 9.80665);
    let load = key.load_kg;
    let inertia = 0.02 + 1.53 * lc * lc + load * ll * ll;
    let mut err2 = 0.0;
    let mut err_max: f64 = 0.0;
    let mut infeasible = 0;
    for k in 0..n {
        let t = k as f64 * h;
        let (qr, qdr, qddr) = min_jerk(t, t_end);
        let s = t / t_end;
        let e = 4e-4 * (std::f64::consts::PI * s).sin() * if key.assisted { 1.3 } else { 1.0 };
        let q = qr - e;
        let qd = qdr - 4e-4 * std::f64::consts::PI / t_end * (std::f64::consts::PI * s).cos();
        err2 += e * e;
        err_max = err_max.max(e.abs());
        let gravity = (m * g * lc + load * g * ll) * q.sin();
        let tau_id = inertia * qddr + gravity;
        let device = if key.assisted { gravity * 0.97 } else { 0.0 };
        let tau_m = tau_id - device;
        let flex = (0.01 + tau_m.max(0.0) / 55.0).min(1.0);
        let ext = (0.01 + (-tau_m).max(0.0) / 70.0).min(1.0);
        let r1 = 0.030 + 0.094 * q / 1.57;
        let t1 = if key.assisted { device.max(0.0) / r1 } else { 0.0 };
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
        c.push_sample(&row).expect("synthetic row width");
    }
    c.tracking_rms_rad = (err2 / n as f64).sqrt();
    c.tracking_max_rad = err_max;
    c.infeasible_steps = infeasible;
    c.wall_s = 0.002 * t_end;
    debug_assert_eq!(c.columns.len(), required_columns(&muscles).len() + 2);
    c
}

/// The 12 synthetic conditions.
pub fn synthetic_study() -> StudyResults {
    let h = 1.0 / 120.0;
    let conditions: Vec<ConditionResult> =
        ConditionKey::study().into_iter().map(|k| synthetic_condition(k, h)).collect();
    StudyResults {
        simulation_wall_s: conditions.iter().map(|c| c.wall_s).sum(),
        conditions,
        control_step_s: h,
        jobs: 2,
        settings: vec![
            ("data".into(), "SYNTHETIC test data for the report writers (not simulation output)".into()),
            ("kp, kv".into(), "900 s^-2, 60 s^-1".into()),
        ],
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
