//! Installing the exosuit, cable geometry and moment arms on hand-built arm models.

mod common;

use common::*;
use exo_device::*;
use exo_msk::ids::{BodyId, CoordinateId};
use exo_msk::model::PathPointKind;
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// 2-D moment arm about +z through the origin of a cable from B (forearm) to A (arm): ŝ·(z × B).
fn planar_arm_m(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1]];
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    (d[0] * -b[1] + d[1] * b[0]) / l
}

#[test]
fn install_adds_two_cables_with_ids_and_anchors() {
    let mut model = planar_arm();
    let n0 = model.n_actuators();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).expect("install");
    assert_eq!(model.n_actuators(), n0 + 2);
    assert_eq!(suit.arm_body, BodyId(1));
    assert_eq!(suit.forearm_body, BodyId(2));
    assert_eq!(suit.coordinate, CoordinateId(1));
    assert_eq!(suit.flexor.actuator.index(), n0);
    assert_eq!(suit.extensor.actuator.index(), n0 + 1);
    assert_eq!(model.names.actuator("exo_flexor"), Some(suit.flexor.actuator));
    assert_eq!(model.names.actuator("exo_extensor"), Some(suit.extensor.actuator));
    let c = Vector3::new(0.0061, -0.2904, -0.0123);
    assert!((suit.flexor.arm_anchor_in_arm_body_m - (c + Vector3::new(0.04, 0.14, 0.0))).norm() < 1e-15);
    assert!((suit.extensor.arm_anchor_in_arm_body_m - (c + Vector3::new(-0.04, 0.14, 0.0))).norm() < 1e-15);
    assert_eq!(suit.flexor.forearm_anchor_in_forearm_body_m, Vector3::new(0.02, -0.15, 0.0));
    assert_eq!(suit.extensor.forearm_anchor_in_forearm_body_m, Vector3::new(-0.02, -0.15, 0.0));
    // the model's path actuator: 1 N optimal force, straight two-point fixed path arm -> forearm
    let pa = &model.path_actuators[suit.flexor.path_actuator];
    assert_eq!(pa.optimal_force_n, 1.0);
    assert_eq!(pa.path, suit.flexor.path);
    let path = &model.paths[suit.flexor.path.index()];
    assert_eq!(path.points.len(), 2);
    assert!(path.wraps.is_empty());
    assert_eq!(path.points[0].body, suit.arm_body);
    assert_eq!(path.points[1].body, suit.forearm_body);
    assert_eq!(path.points[0].location_in_body_m, suit.flexor.arm_anchor_in_arm_body_m);
    assert!(matches!(path.points[1].kind, PathPointKind::Fixed));
    // controls: tension / optimal force into the cable slots only
    let mut u = vec![-7.0; model.n_actuators()];
    let t = CableTensions { flexor_n: 12.5, extensor_n: 0.0, status: AllocationStatus::Allocated };
    suit.write_controls(&t, &mut u).expect("controls");
    assert_eq!((u[n0], u[n0 + 1]), (12.5, 0.0));
    assert_eq!(suit.write_controls(&t, &mut u[..1]), Err(DeviceError::ControlsTooShort { expected: n0 + 2, found: 1 }));
}

#[test]
fn install_errors_name_what_is_missing_and_leave_the_model_alone() {
    let mut model = planar_arm();
    let mut d = ExosuitDesign::arm26();
    d.forearm_body = "r_forearm".into();
    let e = Exosuit::install(&mut model, &d).unwrap_err();
    let msg = e.to_string();
    eprintln!("{msg}");
    assert!(msg.contains("r_forearm") && msg.contains("r_ulna_radius_hand") && msg.contains("ground"), "{msg}");
    assert!(matches!(e, DeviceError::MissingBody { role: "forearm", .. }));

    let mut d = ExosuitDesign::arm26();
    d.assisted_coordinate = "elbow".into();
    let msg = Exosuit::install(&mut model, &d).unwrap_err().to_string();
    eprintln!("{msg}");
    assert!(msg.contains("`elbow`") && msg.contains("r_elbow_flex") && msg.contains("r_shoulder_elev"), "{msg}");

    // the shoulder moves both straps: no moment about it
    let mut d = ExosuitDesign::arm26();
    d.assisted_coordinate = "r_shoulder_elev".into();
    let e = Exosuit::install(&mut model, &d).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(e, DeviceError::CoordinateDoesNotSpan { moves_forearm: true, moves_arm: true, .. }));

    let mut d = ExosuitDesign::arm26();
    d.forearm_body = "r_humerus".into();
    assert!(matches!(Exosuit::install(&mut model, &d), Err(DeviceError::SameBody { .. })));

    let mut d = ExosuitDesign::arm26();
    d.optimal_force_n = 0.0;
    assert!(matches!(
        Exosuit::install(&mut model, &d),
        Err(DeviceError::InvalidDesign { field: "optimal_force_n", .. })
    ));
    let mut d = ExosuitDesign::arm26();
    d.flexor.forearm_offset_from_joint_centre_m.y = f64::NAN;
    assert!(matches!(Exosuit::install(&mut model, &d), Err(DeviceError::InvalidDesign { .. })));
    let mut d = ExosuitDesign::arm26();
    d.extensor.name = d.flexor.name.clone();
    assert!(matches!(Exosuit::install(&mut model, &d), Err(DeviceError::DuplicateActuator { .. })));

    assert_eq!(model.n_actuators(), 0, "failed installs must not touch the model");
    assert!(model.paths.is_empty());

    // a second suit with the same names is refused
    Exosuit::install(&mut model, &ExosuitDesign::arm26()).expect("first install");
    let e = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap_err();
    assert_eq!(e, DeviceError::DuplicateActuator { name: "exo_flexor".into() });
    assert_eq!(model.n_actuators(), 2);
}

#[test]
fn planar_moment_arms_match_hand_geometry() {
    let mut model = planar_arm();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap();
    // relative to the elbow centre, in humerus axes (= ground axes with the shoulder at 0)
    let (a1, a2) = ([0.04, 0.14], [-0.04, 0.14]);
    // q = 0: forearm axes = humerus axes
    let kin = kin_at(&model, 0.0, 0.0);
    let r = suit.moment_arms(&model, &kin);
    let (e1, e2) = (planar_arm_m(a1, [0.02, -0.15]), planar_arm_m(a2, [-0.02, -0.15]));
    eprintln!("q = 0: flexor {:.6} m (hand {:.6}), extensor {:.6} m (hand {:.6})", r.flexor_m, e1, r.extensor_m, e2);
    assert!((r.flexor_m - e1).abs() < 1e-14 && (e1 - 0.030272).abs() < 1e-6);
    assert!((r.extensor_m - e2).abs() < 1e-14 && e2 < 0.0);
    // q = pi/2: the forearm anchor (x, y) -> (-y, x)
    let kin = kin_at(&model, 0.0, FRAC_PI_2);
    let r = suit.moment_arms(&model, &kin);
    let (e1, e2) = (planar_arm_m(a1, [0.15, 0.02]), planar_arm_m(a2, [0.15, -0.02]));
    eprintln!("q = pi/2: flexor {:.6} m (hand {:.6}), extensor {:.6} m (hand {:.6})", r.flexor_m, e1, r.extensor_m, e2);
    assert!((r.flexor_m - e1).abs() < 1e-14 && (e1 - 0.124088).abs() < 1e-6);
    assert!((r.extensor_m - e2).abs() < 1e-14);
    // lengths by hand: |A - B|
    let l1 = suit.length_m(&kin, &suit.flexor);
    assert!((l1 - (0.11f64.powi(2) + 0.12f64.powi(2)).sqrt()).abs() < 1e-15);
}

#[test]
fn moment_arm_is_minus_dl_dq_on_the_arm26_skeleton() {
    let mut model = arm26_skeleton();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap();
    let mut worst: f64 = 0.0;
    for &q_s in &[0.0, 0.7] {
        for i in 0..=11 {
            let q_e = 0.2 * i as f64;
            let kin = kin_at(&model, q_s, q_e);
            let r = suit.moment_arms(&model, &kin);
            assert!(r.flexor_m > 0.0, "flexor arm {} at q = {q_e}", r.flexor_m);
            for (cable, analytic) in [(&suit.flexor, r.flexor_m), (&suit.extensor, r.extensor_m)] {
                let fd = moment_arm_by_differences(&model, &suit, cable, q_s, q_e, 1, 1e-5);
                worst = worst.max((fd - analytic).abs());
                assert!((fd - analytic).abs() < 1e-8, "{} at q = {q_e}: analytic {analytic}, -dL/dq {fd}", cable.name);
                // the shoulder moves both straps rigidly: zero moment arm, and the length does not change
                let r_s = suit.moment_arm_about_m(&model, &kin, cable, CoordinateId(0));
                let fd_s = moment_arm_by_differences(&model, &suit, cable, q_s, q_e, 0, 1e-5);
                assert!(r_s.abs() < 1e-14 && fd_s.abs() < 1e-9, "shoulder arm {r_s}, {fd_s}");
            }
        }
    }
    eprintln!("max |r - (-dL/dq)| = {worst:.2e} m");
    let r0 = suit.moment_arms(&model, &kin_at(&model, 0.0, 0.0));
    let r90 = suit.moment_arms(&model, &kin_at(&model, 0.0, 1.57));
    eprintln!(
        "arm26 skeleton: flexor {:.5} m at q = 0, {:.5} m at q = 1.57; extensor {:.5} / {:.5} m",
        r0.flexor_m, r90.flexor_m, r0.extensor_m, r90.extensor_m
    );
    assert!((r0.flexor_m - 0.030).abs() < 1e-3);
    assert!((r90.flexor_m - 0.124).abs() < 1e-3);
}

#[test]
fn exosuit_allocate_uses_the_current_moment_arms() {
    let mut model = planar_arm();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap();
    let kin = kin_at(&model, 0.0, 0.2);
    let (t, r) = suit.allocate(&model, &kin, 4.0);
    assert_eq!(t.status, AllocationStatus::Allocated);
    assert!((t.flexor_n - 4.0 / r.flexor_m).abs() < 1e-12 && t.extensor_n == 0.0);
    assert!((device_moment(&t, r.flexor_m, r.extensor_m) - 4.0).abs() < 1e-12);
    let (t, r) = suit.allocate(&model, &kin, -2.0);
    assert!((device_moment(&t, r.flexor_m, r.extensor_m) + 2.0).abs() < 1e-12 && t.flexor_n == 0.0);
    // past the crossover the straight posterior cable flexes: it cannot extend
    let kin = kin_at(&model, 0.0, 1.0);
    let (t, r) = suit.allocate(&model, &kin, -2.0);
    assert!(r.extensor_m > 0.0);
    assert_eq!(t.status, AllocationStatus::ArmTooSmall { cable: CableRole::Extensor, moment_arm_m: r.extensor_m });
    assert_eq!((t.flexor_n, t.extensor_n), (0.0, 0.0));
}

/// The elbow angle (rad) in [0, 1.5] where the extensor's moment arm changes sign, by bisection.
fn extensor_crossover_rad(model: &exo_msk::model::Model, suit: &Exosuit) -> f64 {
    let r2 = |q: f64| suit.moment_arms(model, &kin_at(model, 0.0, q)).extensor_m;
    let (mut lo, mut hi) = (0.0, 1.5);
    assert!(r2(lo) < 0.0 && r2(hi) > 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if r2(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn straight_extensor_is_an_extensor_only_near_full_extension() {
    // without wrapping, the posterior cable's line crosses the elbow centre when the forearm anchor,
    // the centre and the arm anchor are collinear: in the plane, when the forearm anchor's angle
    // atan2(-0.15, -0.02) + q equals the arm anchor's atan2(0.14, -0.04) - pi
    let mut planar = planar_arm();
    let suit = Exosuit::install(&mut planar, &ExosuitDesign::arm26()).unwrap();
    let hand = (0.14f64.atan2(-0.04) - std::f64::consts::PI) - (-0.15f64).atan2(-0.02);
    let q_x = extensor_crossover_rad(&planar, &suit);
    eprintln!("planar: extensor moment arm < 0 only for q < {q_x:.6} rad (hand {hand:.6})");
    assert!((q_x - hand).abs() < 1e-12);
    let mut arm = arm26_skeleton();
    let suit = Exosuit::install(&mut arm, &ExosuitDesign::arm26()).unwrap();
    let q_x = extensor_crossover_rad(&arm, &suit);
    eprintln!("arm26 skeleton: extensor moment arm < 0 only for q < {q_x:.6} rad");
    for i in 0..=12 {
        let q = 0.2 * i as f64;
        let r = suit.moment_arms(&arm, &kin_at(&arm, 0.0, q));
        eprintln!("  q = {q:.1}: flexor {:+.5} m, extensor {:+.5} m", r.flexor_m, r.extensor_m);
    }
}
