//! Motions in CSV / .mot / .sto: derivative columns used as given, quintic-spline derivatives
//! otherwise, degrees, OpenSim 4.x labels, locked and absent coordinates, filtering, and the
//! errors for unknown columns and non-monotonic time.

use exo_msk::model::{Model, compile};
use exo_msk::motion::{DerivativeSource, MotionError, MotionOptions, read_motion};
use std::path::PathBuf;

/// The embedded arm26 (proven equal to ../shared/models/arm26.osim): these tests need no file.
fn arm26() -> Option<Model> {
    Some(compile(&exo_msk::model::arm26_document()).expect("arm26 compiles"))
}

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("exoloop-motion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const SH: usize = 0; // r_shoulder_elev
const EL: usize = 1; // r_elbow_flex

fn sampled(n: usize, dt: f64, f: impl Fn(f64) -> String) -> String {
    (0..n).map(|i| f(i as f64 * dt) + "\n").collect()
}

#[test]
fn given_derivative_columns_are_used_as_given() {
    let Some(model) = arm26() else { return };
    assert_eq!(model.coordinates[EL].name, "r_elbow_flex");
    let text = String::from("time,r_elbow_flex,r_elbow_flex_speed,r_elbow_flex_acceleration\n")
        + &sampled(11, 0.1, |t| format!("{t},{},{},{}", t * t, 7.0, -3.0));
    let m = read_motion(&model, &temp("given.csv", &text), &MotionOptions::default()).unwrap();
    assert_eq!(m.n_rows(), 11);
    for r in 0..11 {
        assert_eq!(m.u_row(r)[EL], 7.0);
        assert_eq!(m.udot_row(r)[EL], -3.0);
        // absent shoulder: held at its default with zero rates
        assert_eq!(m.q_row(r)[SH], model.coordinates[SH].default_value);
        assert_eq!((m.u_row(r)[SH], m.udot_row(r)[SH]), (0.0, 0.0));
    }
    assert_eq!(m.speed_source[EL], DerivativeSource::Given);
    assert_eq!(m.speed_source[SH], DerivativeSource::Held);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn spline_derivatives_of_smooth_motion() {
    let Some(model) = arm26() else { return };
    let dt = 0.01;
    let text = String::from("time,r_elbow_flex\n") + &sampled(101, dt, |t| format!("{t},{}", (2.0 * t).sin()));
    let m = read_motion(&model, &temp("spline.csv", &text), &MotionOptions::default()).unwrap();
    assert_eq!(m.speed_source[EL], DerivativeSource::Spline);
    let (mut du, mut da) = (0.0f64, 0.0f64);
    for r in 10..91 {
        let t = m.times[r];
        du = du.max((m.u_row(r)[EL] - 2.0 * (2.0 * t).cos()).abs());
        da = da.max((m.udot_row(r)[EL] + 4.0 * (2.0 * t).sin()).abs());
    }
    assert!(du < 1e-7 && da < 1e-5, "speed error {du:e}, acceleration error {da:e}");
    // speeds given, accelerations from a spline of the speeds
    let text = String::from("time,r_elbow_flex,r_elbow_flex_speed\n")
        + &sampled(101, dt, |t| format!("{t},{},{}", (2.0 * t).sin(), 2.0 * (2.0 * t).cos()));
    let m = read_motion(&model, &temp("speeds.csv", &text), &MotionOptions::default()).unwrap();
    assert_eq!(m.acceleration_source[EL], DerivativeSource::Spline);
    let da = (10..91).map(|r| (m.udot_row(r)[EL] + 4.0 * (2.0 * m.times[r]).sin()).abs()).fold(0.0, f64::max);
    assert!(da < 1e-7, "acceleration from speeds error {da:e}");
}

#[test]
fn mot_in_degrees_and_sto_with_state_paths() {
    let Some(model) = arm26() else { return };
    let rows = sampled(21, 0.05, |t| format!("{t}\t{}\t{}", 10.0 * t, 90.0 * t));
    let mot = format!(
        "arm\nversion=1\nnRows=21\nnColumns=3\ninDegrees=yes\nendheader\ntime\tr_shoulder_elev\tr_elbow_flex\n{rows}"
    );
    let m = read_motion(&model, &temp("deg.mot", &mot), &MotionOptions::default()).unwrap();
    let d2r = std::f64::consts::PI / 180.0;
    for r in 0..21 {
        let t = m.times[r];
        assert!((m.q_row(r)[EL] - 90.0 * t * d2r).abs() < 1e-14);
        assert!((m.u_row(r)[EL] - 90.0 * d2r).abs() < 1e-9, "row {r}: {}", m.u_row(r)[EL]);
        assert!((m.q_row(r)[SH] - 10.0 * t * d2r).abs() < 1e-14);
    }
    // a .mot without a version line is in degrees (SIMM convention); a .sto with inDegrees=no is not
    let legacy = format!("arm\nnRows=21\nnColumns=3\nendheader\ntime\tr_shoulder_elev\tr_elbow_flex\n{rows}");
    let m = read_motion(&model, &temp("legacy.mot", &legacy), &MotionOptions::default()).unwrap();
    assert!((m.q_row(20)[EL] - 90.0 * d2r).abs() < 1e-12);
    let sto = format!(
        "states\nversion=1\ninDegrees=no\nendheader\ntime\t/jointset/r_shoulder/r_shoulder_elev/value\t/jointset/r_elbow/r_elbow_flex/value\t/jointset/r_elbow/r_elbow_flex/speed\n{}",
        sampled(21, 0.05, |t| format!("{t}\t0.1\t{}\t0.5", 0.5 * t))
    );
    let m = read_motion(&model, &temp("paths.sto", &sto), &MotionOptions::default()).unwrap();
    assert_eq!(m.speed_source[EL], DerivativeSource::Given);
    assert!((m.q_row(20)[EL] - 0.5).abs() < 1e-14 && m.q_row(3)[SH] == 0.1);
}

#[test]
fn locked_coordinate_columns_are_ignored_with_a_warning_if_they_disagree() {
    let Some(mut model) = arm26() else { return };
    model.lock_coordinate(exo_msk::ids::CoordinateId::from_index(SH), Some(0.0));
    let agree = String::from("time,r_shoulder_elev,r_shoulder_elev_speed,r_elbow_flex\n")
        + &sampled(11, 0.1, |t| format!("{t},0,0,{t}"));
    let m = read_motion(&model, &temp("agree.csv", &agree), &MotionOptions::default()).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let disagree = String::from("time,r_shoulder_elev,r_elbow_flex\n") + &sampled(11, 0.1, |t| format!("{t},0.3,{t}"));
    let m = read_motion(&model, &temp("disagree.csv", &disagree), &MotionOptions::default()).unwrap();
    assert_eq!(m.warnings.len(), 1);
    assert!(m.warnings[0].contains("r_shoulder_elev") && m.warnings[0].contains("locked"), "{}", m.warnings[0]);
    assert!((0..11).all(|r| m.q_row(r)[SH] == 0.0 && m.u_row(r)[SH] == 0.0 && m.udot_row(r)[SH] == 0.0));
}

#[test]
fn unknown_column_is_an_error_naming_file_and_column() {
    let Some(model) = arm26() else { return };
    let p = temp("unknown.csv", "time,r_elbow_flex,r_wrist_flex\n0,0,0\n0.1,0.1,0\n");
    let e = read_motion(&model, &p, &MotionOptions::default()).unwrap_err();
    assert!(matches!(e, MotionError::UnknownColumn { .. }));
    let msg = e.to_string();
    assert!(msg.contains("unknown.csv") && msg.contains("`r_wrist_flex`") && msg.contains("r_elbow_flex"), "{msg}");
}

#[test]
fn non_monotonic_time_is_an_error_naming_the_row() {
    let Some(model) = arm26() else { return };
    let p = temp("time.csv", "time,r_elbow_flex\n0,0\n0.1,0.1\n0.2,0.2\n0.15,0.3\n");
    let e = read_motion(&model, &p, &MotionOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, MotionError::TimeNotIncreasing { row: 4, .. }), "{msg}");
    assert!(msg.contains("time.csv") && msg.contains("data row 4"), "{msg}");
    let p = temp("notime.csv", "t,r_elbow_flex\n0,0\n");
    assert!(matches!(read_motion(&model, &p, &MotionOptions::default()), Err(MotionError::NoTime { .. })));
    let p = temp("nan.csv", "time,r_elbow_flex\n0,0\n0.1,nan\n");
    assert!(matches!(read_motion(&model, &p, &MotionOptions::default()), Err(MotionError::NotFinite { row: 2, .. })));
}

#[test]
fn lowpass_filter_removes_noise_and_keeps_the_rows() {
    let Some(model) = arm26() else { return };
    let dt = 0.01;
    // a slow movement plus a 40 Hz ripple; a 6 Hz cutoff keeps the first and removes the second
    let f = |t: f64| 0.5 * (1.0 - (std::f64::consts::PI * t).cos());
    let text = String::from("time,r_elbow_flex,r_elbow_flex_speed\n")
        + &sampled(101, dt, |t| format!("{t},{},1", f(t) + 0.01 * (2.0 * std::f64::consts::PI * 40.0 * t).sin()));
    let m = read_motion(&model, &temp("noisy.csv", &text), &MotionOptions { lowpass_cutoff_hz: Some(6.0) }).unwrap();
    assert_eq!(m.n_rows(), 101);
    assert_eq!(m.warnings.len(), 1, "speed column ignored with filtering: {:?}", m.warnings);
    let err = (10..91).map(|r| (m.q_row(r)[EL] - f(m.times[r])).abs()).fold(0.0, f64::max);
    assert!(err < 1e-3, "filtered error {err:e}");
    assert!(read_motion(&model, &temp("noisy2.csv", &text), &MotionOptions { lowpass_cutoff_hz: Some(-1.0) }).is_err());
}
