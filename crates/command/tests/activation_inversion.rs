//! Activation-dynamics inversion: integrate the ODE with the returned excitation by fine RK4.

mod common;

use common::Rng;
use exo_command::{ActivationDynamics, ActivationError, ExcitationSaturation};

fn rk4(dyn_: &ActivationDynamics, a0: f64, u: f64, h: f64, n: usize) -> f64 {
    let dt = h / n as f64;
    let mut a = a0;
    for _ in 0..n {
        let k1 = dyn_.derivative(a, u);
        let k2 = dyn_.derivative(a + 0.5 * dt * k1, u);
        let k3 = dyn_.derivative(a + 0.5 * dt * k2, u);
        let k4 = dyn_.derivative(a + dt * k3, u);
        a += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    a
}

#[test]
fn exact_inversion_hits_target_rising_and_falling() {
    let dynamics = ActivationDynamics::ARM26;
    let mut rng = Rng(0xac71_0001);
    let (mut worst, mut n_ok, mut n_sat, mut max_iter) = (0.0f64, 0, 0, 0);
    for case in 0..400 {
        let h = [0.004, 1.0 / 120.0, 0.02][case % 3];
        let a0 = rng.range(0.01, 1.0);
        // targets near a0 (typical closed-loop steps) and anywhere
        let a1 = if case % 2 == 0 { (a0 + rng.range(-0.3, 0.3)).clamp(0.01, 1.0) } else { rng.range(0.01, 1.0) };
        let cmd = dynamics.invert_exact(a0, a1, h).unwrap();
        assert!(cmd.excitation >= 0.01 && cmd.excitation <= 1.0);
        let a_end = rk4(&dynamics, a0, cmd.excitation, h, 4000);
        match cmd.saturation {
            ExcitationSaturation::None => {
                let err = (a_end - a1).abs();
                assert!(
                    err <= 1e-10,
                    "case {case}: a0 {a0} a1 {a1} h {h} u {} reached {a_end} (err {err:e})",
                    cmd.excitation
                );
                worst = worst.max(err);
                n_ok += 1;
                max_iter = max_iter.max(cmd.iterations);
                if a1 > a0 {
                    assert!(cmd.excitation > a1);
                } else if a1 < a0 {
                    assert!(cmd.excitation < a1);
                }
            }
            ExcitationSaturation::Upper => {
                assert_eq!(cmd.excitation, 1.0);
                assert!(a_end < a1, "case {case}");
                assert!(
                    (cmd.reached_activation - a_end).abs() <= 1e-10,
                    "case {case}: reported {} vs {a_end}",
                    cmd.reached_activation
                );
                n_sat += 1;
            }
            ExcitationSaturation::Lower => {
                assert_eq!(cmd.excitation, 0.01);
                assert!(a_end > a1, "case {case}");
                assert!(
                    (cmd.reached_activation - a_end).abs() <= 1e-10,
                    "case {case}: reported {} vs {a_end}",
                    cmd.reached_activation
                );
                n_sat += 1;
            }
        }
    }
    assert!(n_ok > 100 && n_sat > 20, "coverage: {n_ok} exact, {n_sat} saturated");
    eprintln!(
        "exact inversion: {n_ok} cases max |a(h) - a1| = {worst:.2e} (RK4, 4000 steps), {n_sat} saturated, max iterations {max_iter}"
    );
}

#[test]
fn long_steps_and_tiny_changes() {
    let dynamics = ActivationDynamics::ARM26;
    for &(a0, a1, h) in &[
        (0.2, 0.2 + 1e-9, 1.0 / 120.0),
        (0.2, 0.2 - 1e-9, 1.0 / 120.0),
        (0.05, 0.3, 0.2),
        (0.8, 0.3, 0.5),
        (0.5, 0.5, 0.01),
        (0.01, 0.011, 0.004),
        (0.99, 0.999, 0.1),
    ] {
        let cmd = dynamics.invert_exact(a0, a1, h).unwrap();
        assert_eq!(cmd.saturation, ExcitationSaturation::None, "{a0} {a1} {h}: {cmd:?}");
        let a_end = rk4(&dynamics, a0, cmd.excitation, h, 20000);
        assert!((a_end - a1).abs() <= 1e-10, "{a0} -> {a1} in {h}: reached {a_end}, u {}", cmd.excitation);
    }
    // clamping of out-of-range activations
    let cmd = dynamics.invert_exact(-0.5, 0.0, 0.01).unwrap();
    assert_eq!(cmd.excitation, 0.01);
    // forward closed form agrees with RK4
    for &(a0, u) in &[(0.1, 0.9), (0.9, 0.05), (0.3, 0.3)] {
        let a = dynamics.activation_after(a0, u, 0.01).unwrap();
        assert!((a - rk4(&dynamics, a0, u, 0.01, 20000)).abs() <= 1e-12);
    }
}

#[test]
fn euler_inversion() {
    let dynamics = ActivationDynamics::ARM26;
    let h = 1.0 / 120.0;
    // u = a + tau(a, a_des)(a_des - a)/h
    let (a, a_des) = (0.3, 0.35);
    let cmd = dynamics.invert_euler(a, a_des, h).unwrap();
    let tau = 0.01 * (0.5 + 1.5 * a);
    assert!((cmd.excitation - (a + tau * (a_des - a) / h)).abs() <= 1e-15);
    assert_eq!(cmd.saturation, ExcitationSaturation::None);
    let (a, a_des) = (0.3, 0.28);
    let cmd = dynamics.invert_euler(a, a_des, h).unwrap();
    let tau = 0.04 / (0.5 + 1.5 * a);
    assert!((cmd.excitation - (a + tau * (a_des - a) / h)).abs() <= 1e-15);
    let cmd = dynamics.invert_euler(0.5, 1.0, h).unwrap();
    assert_eq!((cmd.excitation, cmd.saturation), (1.0, ExcitationSaturation::Upper));
    let cmd = dynamics.invert_euler(0.9, 0.01, h).unwrap();
    assert_eq!((cmd.excitation, cmd.saturation), (0.01, ExcitationSaturation::Lower));
    // the exact inversion reaches the target, Euler does not (first-order error)
    let exact = dynamics.invert_exact(0.3, 0.35, h).unwrap();
    let euler = dynamics.invert_euler(0.3, 0.35, h).unwrap();
    assert!((exact.reached_activation - 0.35).abs() < 1e-12);
    assert!((euler.reached_activation - 0.35).abs() > 1e-4);
}

#[test]
fn invalid_inputs_are_errors() {
    assert!(matches!(ActivationDynamics::new(0.0, 0.04, 0.01), Err(ActivationError::TimeConstant { .. })));
    assert!(matches!(ActivationDynamics::new(0.01, 0.04, 1.0), Err(ActivationError::MinimumActivation(_))));
    let d = ActivationDynamics::ARM26;
    assert!(matches!(d.invert_exact(0.1, 0.2, 0.0), Err(ActivationError::Step(_))));
    assert!(matches!(d.invert_exact(f64::NAN, 0.2, 0.01), Err(ActivationError::Activation { .. })));
}
