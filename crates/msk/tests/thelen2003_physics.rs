//! Properties of the Thelen 2003 kernels (Thelen 2003, doi:10.1115/1.1531112; OpenSim's
//! version, Millard et al. 2013, doi:10.1115/1.4023390): curve continuity, force-velocity
//! inverse, equilibrium, activation dynamics, fibre clamp, load-time validation.

use exo_msk::muscle::{MuscleParamError, MuscleState, Thelen2003, Thelen2003Params};

/// Muscle `i` of the embedded arm26 (its parameters are the model's facts).
fn arm26(i: usize) -> Thelen2003 {
    *exo_msk::model::arm26().muscles[i].model.thelen().expect("arm26 muscles are Thelen2003")
}

fn arm26_params(i: usize) -> Thelen2003Params {
    *arm26(i).params()
}

fn all_models() -> Vec<Thelen2003> {
    let mut v: Vec<Thelen2003> = (0..6).map(arm26).collect();
    v.push(Thelen2003::new(Thelen2003Params::default()).expect("defaults are valid"));
    v
}

#[test]
fn tendon_curve_reaches_one_at_eps0_and_is_c1_at_toe() {
    for m in all_models() {
        let e0 = m.params().fmax_tendon_strain;
        assert!((m.tendon_force_length(e0) - 1.0).abs() < 1e-15, "f_T(eps0) = {}", m.tendon_force_length(e0));
        let et = m.tendon_toe_strain();
        assert!(et > 0.0 && et < e0);
        // value and slope from both sides of eps_toe
        let d = 1e-9 * et;
        let (f_lo, df_lo) = m.tendon_force_length_with_derivative(et);
        let (f_hi, df_hi) = m.tendon_force_length_with_derivative(et + d);
        assert!((f_lo - 0.33).abs() < 1e-14, "toe end value {f_lo}");
        assert!((f_hi - f_lo).abs() < 2.0 * df_hi * d, "value jump at eps_toe");
        assert_eq!(df_hi, m.tendon_linear_stiffness());
        assert!((df_lo - df_hi).abs() < 1e-12 * df_hi, "slope jump at eps_toe: {df_lo} vs {df_hi}");
        assert_eq!(m.tendon_force_length(0.0), 0.0);
        assert_eq!(m.tendon_force_length(-0.01), 0.0);
        // derivative against central differences in the toe and linear regions
        for x in [0.3 * et, 0.8 * et, 1.5 * et, 0.9 * e0] {
            let h = 1e-7 * e0;
            let fd = (m.tendon_force_length(x + h) - m.tendon_force_length(x - h)) / (2.0 * h);
            let an = m.tendon_force_length_derivative(x);
            assert!((fd - an).abs() < 1e-6 * an.abs().max(1.0), "tendon slope at {x}: {fd} vs {an}");
        }
    }
}

#[test]
fn force_length_curves_and_derivatives() {
    for m in all_models() {
        assert_eq!(m.active_force_length(1.0), 1.0);
        assert_eq!(m.passive_force_length(1.0), 0.0);
        assert_eq!(m.passive_force_length(0.7), 0.0);
        let e0m = m.params().fmax_muscle_strain;
        assert!((m.passive_force_length(1.0 + e0m) - 1.0).abs() < 1e-14);
        for l in [0.5, 0.9, 1.1, 1.4, 1.7] {
            let h = 1e-7;
            let fd = (m.active_force_length(l + h) - m.active_force_length(l - h)) / (2.0 * h);
            assert!((fd - m.active_force_length_derivative(l)).abs() < 1e-7);
            if l > 1.0 {
                let fd = (m.passive_force_length(l + h) - m.passive_force_length(l - h)) / (2.0 * h);
                let an = m.passive_force_length_derivative(l);
                assert!((fd - an).abs() < 1e-7 * an.max(1.0), "passive slope at {l}: {fd} vs {an}");
                assert_eq!(m.passive_force_length_with_derivative(l).0, m.passive_force_length(l));
            }
        }
    }
}

#[test]
fn force_velocity_inverse_in_every_branch() {
    let m = arm26(0);
    let p = *m.params();
    for a in [0.01, 0.2, 0.5, 1.0] {
        for f_al in [0.05, 0.6, 1.0] {
            let afl = a * f_al;
            let thresh = p.fv_linear_extrap_threshold * p.flen * afl;
            // extrapolation below 0, concentric, isometric, eccentric, extrapolation above
            let forces = [
                -0.5 * afl,
                -1e-3 * afl,
                0.05 * afl,
                0.5 * afl,
                afl,
                1.2 * afl,
                0.98 * thresh,
                1.02 * thresh,
                2.0 * thresh,
            ];
            for &f_m in &forces {
                let v = m.normalized_fiber_velocity(a, f_al, f_m);
                // slope against central differences (inside a branch)
                let h = 1e-7 * afl;
                let fd = (m.normalized_fiber_velocity(a, f_al, f_m + h)
                    - m.normalized_fiber_velocity(a, f_al, f_m - h))
                    / (2.0 * h);
                let an = m.normalized_fiber_velocity_derivative(a, f_al, f_m);
                assert!(an > 0.0, "velocity must increase with force");
                // (the curve has a kink at F_m = a f_AL: the eccentric slope is half the concentric one)
                if f_m != afl {
                    assert!((fd - an).abs() < 1e-5 * an, "a={a} f_al={f_al} F_m={f_m}: slope {fd} vs {an}");
                }
                let r = m.calc_fv_inv(a, f_al, v, 1e-12, 100).expect("fv inverse converges");
                let expected_fv = (f_m / afl).max(0.0);
                assert!(
                    (r.force_velocity_multiplier - expected_fv).abs() < 1e-9 * expected_fv.max(1.0),
                    "a={a} f_al={f_al} F_m={f_m}: f_V {} vs {expected_fv} ({} iterations)",
                    r.force_velocity_multiplier,
                    r.iterations
                );
            }
            // isometric: f_V = 1 and l̃̇ = 0; continuity at 0, a f_AL and the threshold
            assert_eq!(m.normalized_fiber_velocity(a, f_al, afl), 0.0);
            for f0 in [0.0, afl, thresh] {
                let d = 1e-10 * afl;
                let lo = m.normalized_fiber_velocity(a, f_al, f0 - d);
                let hi = m.normalized_fiber_velocity(a, f_al, f0 + d);
                assert!((hi - lo).abs() < 1e-6 * afl.max(1e-3), "jump at F_m = {f0}: {lo} vs {hi}");
            }
            // maximum shortening velocity at zero force: -(0.25 + 0.75 a)
            let v0 = m.normalized_fiber_velocity(a, f_al, 0.0);
            assert!((v0 + (0.25 + 0.75 * a)).abs() < 1e-15);
        }
    }
    // non-convergence is a status: a single iteration cannot reach a far target
    let err = m.calc_fv_inv(0.5, 1.0, -0.5, 1e-14, 1).unwrap_err();
    assert!(err.to_string().contains("force-velocity inverse"));
}

#[test]
fn evaluate_at_equilibrium_has_zero_fiber_velocity() {
    for (i, m) in all_models().iter().enumerate() {
        let p = *m.params();
        for stretch in [0.9, 1.0, 1.1, 1.25] {
            let l_mt = stretch * (p.optimal_fiber_length_m + p.tendon_slack_length_m);
            for a in [0.01, 0.3, 1.0] {
                let eq = m.equilibrate(l_mt, 0.0, a).expect("equilibrium");
                assert!(!eq.at_minimum_fiber_length);
                let mut s = MuscleState::default();
                m.evaluate(l_mt, 0.0, a, eq.fiber_length_m, a, &mut s);
                assert!(
                    s.fiber_velocity_m_per_s.abs() < 1e-7,
                    "muscle {i} L={l_mt} a={a}: fibre velocity {}",
                    s.fiber_velocity_m_per_s
                );
                assert!((s.force_velocity_multiplier - 1.0).abs() < 1e-6);
                assert!(eq.residual_n.abs() < m.equilibrium_tolerance_n());
                // force balance along the tendon
                assert!((s.fiber_force_along_tendon_n - s.tendon_force_n).abs() < 1e-6 * p.max_isometric_force_n);
                assert_eq!(s.fiber_length_derivative_m_per_s, s.fiber_velocity_m_per_s);
            }
        }
    }
}

#[test]
fn equilibrium_with_path_speed_and_kinematic_identities() {
    let m = arm26(0);
    let l_mt = 0.29;
    for speed in [-0.2, -0.05, 0.05, 0.2] {
        let eq = m.equilibrate(l_mt, speed, 0.5).expect("equilibrium with speed");
        let mut s = MuscleState::default();
        m.evaluate(l_mt, speed, 0.5, eq.fiber_length_m, 0.5, &mut s);
        // fibre along tendon + tendon velocity = path speed
        let sum = s.fiber_velocity_along_tendon_m_per_s + s.tendon_velocity_m_per_s;
        assert!((sum - speed).abs() < 1e-15, "velocity split {sum} vs {speed}");
        // the fibre moves with the path, in the same direction
        assert!(s.fiber_velocity_m_per_s * speed > 0.0);
        assert!(s.fiber_velocity_m_per_s.abs() < speed.abs());
        // eccentric force above, concentric below isometric
        if speed > 0.0 {
            assert!(s.force_velocity_multiplier > 1.0);
        } else {
            assert!(s.force_velocity_multiplier < 1.0);
        }
        // shortening pennate fibre rotates (φ̇ > 0)
        assert!(s.pennation_angular_velocity_rad_per_s * s.fiber_velocity_m_per_s < 0.0);
    }
}

#[test]
fn activation_derivative_below_minimum_is_constant() {
    for i in [0, 3] {
        let m = arm26(i);
        let p = *m.params();
        let expected =
            (0.0 - p.minimum_activation) * (0.5 + 1.5 * p.minimum_activation) / p.deactivation_time_constant_s;
        for a in [-1.0, -0.1, 0.0, 0.005, 0.01] {
            assert_eq!(m.activation_derivative(a, 0.0), expected);
        }
        assert!((expected + 0.12875).abs() < 1e-15);
        // rising excitation from a state below a_min climbs at the activation rate of a_min
        let up = m.activation_derivative(-0.1, 0.5);
        assert_eq!(up, (0.5 - 0.01) / (p.activation_time_constant_s * (0.5 + 1.5 * 0.01)));
        // above 1 the clamp holds a_c = 1
        assert_eq!(m.activation_derivative(1.3, 1.0), 0.0);
        let d = m.activation_derivative(0.3, 0.1);
        assert_eq!(d, (0.1 - 0.3) / (p.deactivation_time_constant_s / (0.5 + 1.5 * 0.3)));
        let mut s = MuscleState::default();
        m.evaluate(0.3, 0.0, -0.2, p.optimal_fiber_length_m, 0.0, &mut s);
        assert_eq!(s.activation, 0.01);
        assert_eq!(s.activation_derivative_per_s, expected);
    }
}

#[test]
fn fiber_state_clamp_at_minimum_length() {
    let m = arm26(0);
    let l_min = m.minimum_fiber_length_m();
    assert!((l_min - m.parallelogram_height_m() / 0.99f64.sqrt()).abs() < 1e-15);
    // a path so short that the tendon is slack: nothing resists shortening
    let l_mt = m.params().tendon_slack_length_m + 0.05 * l_min;
    let mut s = MuscleState::default();
    m.evaluate(l_mt, -0.1, 0.5, 0.5 * l_min, 0.5, &mut s);
    assert!(s.fiber_state_clamped);
    assert_eq!(s.fiber_length_m, l_min);
    assert_eq!(s.fiber_velocity_m_per_s, 0.0);
    assert_eq!(s.fiber_length_derivative_m_per_s, 0.0);
    assert_eq!(s.tendon_velocity_m_per_s, -0.1);
    assert_eq!(s.active_fiber_force_n, 0.0);
    assert_eq!(s.force_velocity_multiplier, 1.0);
    assert_eq!(s.pennation_angle_rad, m.params().maximum_pennation_angle_rad);
    // same pose with a state above l_M,min: not clamped, fibre shortens
    m.evaluate(l_mt, -0.1, 0.5, 1.001 * l_min, 0.5, &mut s);
    assert!(!s.fiber_state_clamped);
    assert!(s.fiber_velocity_m_per_s < 0.0);
}

#[test]
fn equilibrium_falls_back_to_minimum_fiber_length() {
    let m = arm26(0);
    let l_min = m.minimum_fiber_length_m();
    // slack tendon even at l_M,min: no balance exists, the search ends at l_M,min
    let l_mt = m.params().tendon_slack_length_m + 0.5 * l_min * 0.1;
    let eq = m.equilibrate(l_mt, 0.0, 0.5).expect("fallback to l_M,min");
    assert!(eq.at_minimum_fiber_length);
    assert_eq!(eq.fiber_length_m, l_min);
    assert_eq!(eq.tendon_force_n, 0.0);
    assert!((eq.tendon_length_m - (l_mt - l_min * 0.1)).abs() < 1e-15);
}

#[test]
fn inextensible_tendon_active_force() {
    for i in 0..6 {
        let m = arm26(i);
        let p = *m.params();
        let l_mt = p.tendon_slack_length_m + 1.05 * p.optimal_fiber_length_m;
        let a = 0.4;
        let f0 = m.inextensible_tendon_active_fiber_force(l_mt, 0.0, a);
        let x = l_mt - p.tendon_slack_length_m;
        let h = m.parallelogram_height_m();
        let l_m = (h * h + x * x).sqrt();
        let cos_phi = x / l_m;
        let expected = p.max_isometric_force_n * a * m.active_force_length(l_m / p.optimal_fiber_length_m) * cos_phi;
        assert!((f0 - expected).abs() < 1e-9 * expected, "{} vs {expected}", f0);
        let shortening = m.try_inextensible_tendon_active_fiber_force(l_mt, -0.3, a).expect("converges");
        let lengthening = m.try_inextensible_tendon_active_fiber_force(l_mt, 0.3, a).expect("converges");
        assert!(shortening < f0 && lengthening > f0);
        // below the minimum fibre length: no force
        assert_eq!(m.inextensible_tendon_active_fiber_force(0.5 * p.tendon_slack_length_m, 0.0, a), 0.0);
    }
}

#[test]
fn load_time_validation_names_the_parameter() {
    let base = arm26_params(0);
    let cases: [(Thelen2003Params, &str); 9] = [
        (Thelen2003Params { flen: 1.0, ..base }, "Flen"),
        (Thelen2003Params { fv_linear_extrap_threshold: 0.5, ..base }, "fv_linear_extrap_threshold"),
        (Thelen2003Params { minimum_activation: 0.005, ..base }, "minimum_activation"),
        (Thelen2003Params { af: 0.0, ..base }, "Af"),
        (Thelen2003Params { fmax_tendon_strain: -0.1, ..base }, "FmaxTendonStrain"),
        (Thelen2003Params { pennation_angle_at_optimal_rad: 1.6, ..base }, "pennation_angle_at_optimal"),
        (Thelen2003Params { optimal_fiber_length_m: 0.0, ..base }, "optimal_fiber_length"),
        (Thelen2003Params { activation_time_constant_s: 0.0, ..base }, "activation_time_constant"),
        (Thelen2003Params { kshape_passive: f64::NAN, ..base }, "KshapePassive"),
    ];
    for (params, name) in cases {
        match Thelen2003::new(params) {
            Err(MuscleParamError::OutOfRange { parameter, .. }) => assert_eq!(parameter, name),
            Ok(_) => panic!("{name}: accepted invalid value"),
        }
    }
    let e = Thelen2003::new(Thelen2003Params { flen: 0.9, ..base }).unwrap_err();
    assert_eq!(e.to_string(), "Thelen2003Muscle property `Flen` must be > 1, found 0.9");
    // defaults: non-pennate, so there is no minimum fibre length
    let d = Thelen2003::new(Thelen2003Params::default()).expect("defaults");
    assert_eq!(d.minimum_fiber_length_m(), 0.0);
    let m = arm26(0);
    assert!(m.check_min_control(0.01).is_ok());
    assert!(m.check_min_control(0.0).is_err());
}

#[test]
fn evaluate_timing() {
    // not a benchmark gate: prints the cost of one full evaluation
    let models: Vec<Thelen2003> = (0..6).map(arm26).collect();
    let eqs: Vec<f64> =
        models.iter().map(|m| m.equilibrate(0.3, 0.0, 0.3).map(|e| e.fiber_length_m).unwrap_or(0.1)).collect();
    let mut s = MuscleState::default();
    let n = 200_000;
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    for k in 0..n {
        let j = k % 6;
        let l = eqs[j] * (1.0 + 1e-7 * (k % 13) as f64);
        models[j].evaluate(0.3, 0.01, 0.3, l, 0.5, &mut s);
        acc += s.fiber_length_derivative_m_per_s;
    }
    let ns = t0.elapsed().as_nanos() as f64 / n as f64;
    eprintln!("Thelen2003::evaluate: {ns:.1} ns per call (checksum {acc:e})");
    assert!(acc.is_finite());
}
