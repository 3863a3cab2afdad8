//! The actuator module (eqs. 10-13) and the device moment.

use exo_device::*;

const MIN: f64 = 1e-4;

#[test]
fn flexion_moment_goes_to_the_flexor() {
    let t = allocate(3.0, 0.05, -0.03, MIN);
    assert_eq!(t, CableTensions { flexor_n: 60.0, extensor_n: 0.0, status: AllocationStatus::Allocated });
    assert!((device_moment(&t, 0.05, -0.03) - 3.0).abs() < 1e-15);
}

#[test]
fn extension_moment_goes_to_the_extensor_with_a_signed_arm() {
    // eq. 13 with the signed r2: T2 = tau / r2 = -1.5 / -0.03 = 50 N
    let t = allocate(-1.5, 0.05, -0.03, MIN);
    assert_eq!(t.flexor_n, 0.0);
    assert!((t.extensor_n - 50.0).abs() < 1e-12);
    assert_eq!(t.status, AllocationStatus::Allocated);
    // the moment applied: T1 r1 + T2 r2 = T1 |r1| - T2 |r2|
    assert!((device_moment(&t, 0.05, -0.03) + 1.5).abs() < 1e-12);
}

#[test]
fn zero_moment_is_slack() {
    let t = allocate(0.0, 0.05, -0.03, MIN);
    assert_eq!(t, CableTensions::SLACK);
    assert_eq!(t.status, AllocationStatus::ZeroMoment);
    assert_eq!(allocate(-0.0, 0.05, -0.03, MIN).status, AllocationStatus::ZeroMoment);
}

#[test]
fn tiny_or_wrong_sign_arms_give_no_tension() {
    let t = allocate(2.0, 5e-5, -0.03, MIN);
    assert_eq!((t.flexor_n, t.extensor_n), (0.0, 0.0));
    assert_eq!(t.status, AllocationStatus::ArmTooSmall { cable: CableRole::Flexor, moment_arm_m: 5e-5 });
    let t = allocate(-2.0, 0.05, -5e-5, MIN);
    assert_eq!(t.status, AllocationStatus::ArmTooSmall { cable: CableRole::Extensor, moment_arm_m: -5e-5 });
    // an "extensor" whose arm became positive cannot extend
    let t = allocate(-2.0, 0.05, 0.01, MIN);
    assert_eq!(t.status, AllocationStatus::ArmTooSmall { cable: CableRole::Extensor, moment_arm_m: 0.01 });
    assert_eq!(t.extensor_n, 0.0);
    // with no minimum, a zero arm is still refused (no infinite tension)
    assert!(matches!(allocate(1.0, 0.0, -0.03, 0.0).status, AllocationStatus::ArmTooSmall { .. }));
    // exactly at the minimum is usable
    let t = allocate(1e-4, 1e-4, -0.03, MIN);
    assert_eq!(t.status, AllocationStatus::Allocated);
    assert!((t.flexor_n - 1.0).abs() < 1e-12);
    // the other cable's arm does not matter
    assert_eq!(allocate(1.0, 0.05, f64::NAN, MIN).status, AllocationStatus::Allocated);
}

#[test]
fn non_finite_inputs_are_a_status() {
    assert_eq!(allocate(f64::NAN, 0.05, -0.03, MIN).status, AllocationStatus::NonFinite);
    assert_eq!(allocate(f64::INFINITY, 0.05, -0.03, MIN).status, AllocationStatus::NonFinite);
    assert_eq!(allocate(1.0, f64::NAN, -0.03, MIN).status, AllocationStatus::NonFinite);
    let t = allocate(-1.0, 0.05, f64::NEG_INFINITY, MIN);
    assert_eq!((t.flexor_n, t.extensor_n, t.status), (0.0, 0.0, AllocationStatus::NonFinite));
}
