//! Strap normal and shear forces at known poses, computed by hand.

mod common;

use common::*;
use exo_device::*;
use std::f64::consts::FRAC_PI_2;

fn tensions(flexor_n: f64, extensor_n: f64) -> CableTensions {
    CableTensions { flexor_n, extensor_n, status: AllocationStatus::Allocated }
}

#[test]
fn forearm_strap_at_90_degrees() {
    let mut model = planar_arm();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap();
    let kin = kin_at(&model, 0.0, FRAC_PI_2);
    // flexor: forearm anchor at (0.15, 0.02), arm anchor at (0.04, 0.14) from the elbow centre in
    // ground; unit vector B->A = (-0.11, 0.12)/|.|; in the forearm frame (rotated +90 deg about z),
    // (x, y) -> (y, -x) = (0.12, 0.11)/|.|
    let l = (0.11f64 * 0.11 + 0.12 * 0.12).sqrt();
    let f = strap_forces(&kin, &suit, &tensions(10.0, 0.0));
    eprintln!("forearm strap at 90 deg, T1 = 10 N: normal {:.6} N, shear {:.6} N", f.normal_n, f.shear_n);
    assert!((f.normal_n - 10.0 * 0.12 / l).abs() < 1e-12);
    assert!((f.shear_n - 10.0 * 0.11 / l).abs() < 1e-12);
    assert!(f.force_in_forearm_n.z.abs() < 1e-15);
    assert!((f.force_in_ground_n - nalgebra::Vector3::new(-0.11, 0.12, 0.0) * (10.0 / l)).norm() < 1e-12);
    // the arm strap feels the opposite, in humerus axes (= ground with the shoulder at 0)
    let a = arm_strap_forces(&kin, &suit, &tensions(10.0, 0.0));
    assert!((a.normal_n - 10.0 * 0.11 / l).abs() < 1e-12);
    assert!((a.shear_n + 10.0 * 0.12 / l).abs() < 1e-12);
    assert!((a.force_in_ground_n + f.force_in_ground_n).norm() < 1e-15);
}

#[test]
fn forearm_strap_at_0_degrees_with_both_cables() {
    let mut model = planar_arm();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap();
    let kin = kin_at(&model, 0.0, 0.0);
    // flexor B->A = (0.02, 0.29)/|.|, extensor (-0.02, 0.29)/|.|: equal tensions cancel the normal parts
    let l = (0.02f64 * 0.02 + 0.29 * 0.29).sqrt();
    let f = strap_forces(&kin, &suit, &tensions(5.0, 5.0));
    assert!(f.normal_n.abs() < 1e-14);
    assert!((f.shear_n - 10.0 * 0.29 / l).abs() < 1e-12);
    let f = strap_forces(&kin, &suit, &tensions(0.0, 3.0));
    assert!((f.normal_n + 3.0 * 0.02 / l).abs() < 1e-12);
    assert!((f.shear_n - 3.0 * 0.29 / l).abs() < 1e-12);
    // slack cables: nothing
    let f = strap_forces(&kin, &suit, &CableTensions::SLACK);
    assert_eq!((f.normal_n, f.shear_n), (0.0, 0.0));
}

#[test]
fn strap_force_frames_follow_the_shoulder() {
    // with the shoulder raised, the forearm-frame force must not change (it is relative geometry)
    let mut model = planar_arm();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap();
    let f0 = strap_forces(&kin_at(&model, 0.0, 0.8), &suit, &tensions(7.0, 1.0));
    let f1 = strap_forces(&kin_at(&model, 0.9, 0.8), &suit, &tensions(7.0, 1.0));
    assert!((f0.force_in_forearm_n - f1.force_in_forearm_n).norm() < 1e-12);
    assert!((f0.force_in_ground_n - f1.force_in_ground_n).norm() > 1.0);
}
