//! Device controllers: gravity compensation (eq. 9) and friends.

use exo_device::*;
use std::f64::consts::FRAC_PI_2;

const G: f64 = 9.80665;

fn at(q_rad: f64) -> ControllerInput {
    ControllerInput { t_s: 0.5, q_rad, ..Default::default() }
}

#[test]
fn gravity_compensation_is_eq_9() {
    let mut gc = GravityCompensation { load_mass_kg: 5.0, ..GravityCompensation::default() };
    assert_eq!(gc, GravityCompensation::paper(5.0));
    assert_eq!((gc.forearm_mass_kg, gc.forearm_com_m, gc.load_distance_m, gc.g_m_per_s2), (1.53, 0.18, 0.35, G));
    let expected = 1.53 * G * 0.18 + 5.0 * G * 0.35;
    let tau = gc.command(&at(FRAC_PI_2)).moment_n_m;
    eprintln!("GC 5 kg at 90 deg: {tau:.6} N m (expected {expected:.6})");
    assert!((tau - expected).abs() < 1e-12);
    assert!((gc.amplitude_n_m() - expected).abs() < 1e-12);
    // sin: 0 hanging, half at 30 deg, symmetric about 90 deg
    assert_eq!(gc.command(&at(0.0)).moment_n_m, 0.0);
    assert!((gc.command(&at(FRAC_PI_2 / 3.0)).moment_n_m - 0.5 * expected).abs() < 1e-12);
    assert!((gc.command(&at(1.2)).moment_n_m - gc.command(&at(std::f64::consts::PI - 1.2)).moment_n_m).abs() < 1e-12);
    // no load: the forearm only; it reads only the measured angle, not the reference
    let mut gc0 = GravityCompensation::paper(0.0);
    let input = ControllerInput::new(0.1, 1.0, 2.0, 0.3, 0.4, 0.5);
    assert!((gc0.command(&input).moment_n_m - 1.53 * G * 0.18 * 1.0f64.sin()).abs() < 1e-12);
    assert_eq!(gc0.name(), "gravity-compensation");
}

#[test]
fn other_controllers() {
    let input = ControllerInput::new(0.1, 1.0, 2.0, 1.1, 2.5, 9.0);
    assert_eq!(NoAssistance.command(&input).moment_n_m, 0.0);
    let mut half = ScaledGravityCompensation { gravity: GravityCompensation::paper(2.0), gain: 0.5 };
    assert!((half.command(&input).moment_n_m - 0.5 * GravityCompensation::paper(2.0).moment_n_m(1.0)).abs() < 1e-12);
    let mut pd = PdAssist { kp_n_m_per_rad: 10.0, kd_n_m_s_per_rad: 2.0 };
    assert!((pd.command(&input).moment_n_m - (10.0 * 0.1 + 2.0 * 0.5)).abs() < 1e-12);
    // controllers are usable as trait objects, and Send
    let mut all: Vec<Box<dyn DeviceController>> = vec![Box::new(NoAssistance), Box::new(half), Box::new(pd)];
    for c in all.iter_mut() {
        c.reset();
        assert!(c.command(&input).moment_n_m.is_finite(), "{}", c.name());
    }
    fn is_send<T: Send>(_: &T) {}
    is_send(&all);
}
