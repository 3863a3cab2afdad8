//! Physics of the Millard2012EquilibriumMuscle kernel (Millard et al. 2013,
//! doi:10.1115/1.4023390), on parameter sets built in code (no reference files): curve shape
//! and continuity, the force balance the fibre velocity solves, kinematic and power identities,
//! velocities against finite differences of lengths, stiffnesses against finite differences of
//! forces, the equilibrium residual, and the load-time mode rules.

use exo_msk::muscle::{
    ActiveForceLengthParams, Millard2012, Millard2012Params, MuscleState, SegmentedCurve, TendonForceLengthParams,
};

/// arm26_millard's BIClong-like and TRIlong-like (pennate) muscles, damped, undamped, rigid.
fn muscles() -> Vec<(&'static str, Millard2012)> {
    let tri = Millard2012Params {
        max_isometric_force_n: 798.52,
        optimal_fiber_length_m: 0.134,
        tendon_slack_length_m: 0.143,
        pennation_angle_at_optimal_rad: 0.20943951,
        ..Default::default()
    };
    let bic = Millard2012Params {
        max_isometric_force_n: 624.3,
        optimal_fiber_length_m: 0.1157,
        tendon_slack_length_m: 0.2723,
        ..Default::default()
    };
    let mut v = Vec::new();
    for (name, p) in [("TRIlong", tri), ("BIClong", bic)] {
        v.push((name, Millard2012::new(p).unwrap()));
        v.push((name, Millard2012::new(Millard2012Params { fiber_damping: 0.0, ..p }).unwrap()));
        v.push((name, Millard2012::new(Millard2012Params { ignore_tendon_compliance: true, ..p }).unwrap()));
    }
    v
}

fn eval(m: &Millard2012, l: f64, v: f64, a: f64, lm: f64, u: f64) -> MuscleState {
    let mut s = MuscleState::default();
    m.evaluate(l, v, a, lm, u, &mut s);
    assert!(s.error.is_none(), "{:?}", s.error);
    s
}

/// A path length that leaves the tendon near its slack length for a fibre near optimal.
fn nominal_length(m: &Millard2012) -> f64 {
    let p = m.params();
    p.tendon_slack_length_m * 1.02 + p.optimal_fiber_length_m * p.pennation_angle_at_optimal_rad.cos()
}

#[test]
fn curves_are_c1_and_monotonic_where_they_should_be() {
    let m = Millard2012::new(Millard2012Params::default()).unwrap();
    let c = m.curves();
    let check_c1 = |name: &str, curve: &SegmentedCurve| {
        let cp = curve.control_points();
        for w in cp.windows(2) {
            let x = w[0].0[5];
            assert_eq!(x, w[1].0[0], "{name}: sections share end points");
            let h = 1e-9;
            let (yl, dl) = curve.eval(x - h);
            let (yr, dr) = curve.eval(x + h);
            assert!((yl - yr).abs() < 1e-7, "{name}: value jumps at {x}");
            assert!((dl - dr).abs() < 1e-5 * dl.abs().max(1.0), "{name}: slope jumps at {x}: {dl} vs {dr}");
        }
        // continuous into the linear extrapolation at both ends
        let [x0, x1] = curve.domain();
        for x in [x0, x1] {
            let (a, da) = curve.eval(x - 1e-10);
            let (b, db) = curve.eval(x + 1e-10);
            assert!((a - b).abs() < 1e-8 && (da - db).abs() < 1e-5 * da.abs().max(1.0), "{name} at {x}");
        }
    };
    for (name, curve) in [
        ("f_AL", &c.active_force_length),
        ("f_V", &c.force_velocity),
        ("f_V inverse", &c.force_velocity_inverse),
        ("f_PE", &c.fiber_force_length),
        ("f_T", &c.tendon_force_length),
    ] {
        check_c1(name, curve);
    }
    // monotonic: f_V, f_V⁻¹, f_PE, f_T non-decreasing; f_AL peaks at 1 at l̃ = 1
    for (name, curve, lo, hi) in [
        ("f_V", &c.force_velocity, -1.2, 1.2),
        ("f_V inverse", &c.force_velocity_inverse, -0.1, 1.5),
        ("f_PE", &c.fiber_force_length, 0.8, 2.0),
        ("f_T", &c.tendon_force_length, 0.95, 1.1),
    ] {
        let mut prev = f64::NEG_INFINITY;
        for k in 0..=2000 {
            let x = lo + (hi - lo) * k as f64 / 2000.0;
            let (y, d) = curve.eval(x);
            assert!(y >= prev - 1e-15 && d >= -1e-12, "{name} not monotonic at {x}");
            prev = y;
        }
    }
    assert!((c.active_force_length.value(1.0) - 1.0).abs() < 1e-15);
    assert!(c.active_force_length.eval(1.0).1.abs() < 1e-12);
    // f_V(0) = 1 with slope k_iso; f_V⁻¹(1) = 0
    assert!((c.force_velocity.value(0.0) - 1.0).abs() < 1e-15);
    assert!((c.force_velocity.eval(0.0).1 - 5.0).abs() < 1e-9);
    assert!(c.force_velocity_inverse.value(1.0).abs() < 1e-14);
}

#[test]
fn undamped_force_velocity_and_its_inverse_are_mutual_inverses() {
    // the undamped model's f_V has end slopes 0.5 k_NC and 0.5 k_NE, exactly the inverse's
    let m = Millard2012::new(Millard2012Params { fiber_damping: 0.0, ..Default::default() }).unwrap();
    let c = m.curves();
    for k in 0..=400 {
        let v = -1.5 + 3.0 * k as f64 / 400.0;
        let f = c.force_velocity.value(v);
        let back = c.force_velocity_inverse.value(f);
        assert!((back - v).abs() < 1e-11, "v {v}: f {f}, back {back}");
    }
}

#[test]
fn fiber_velocity_solves_the_force_balance() {
    for (name, m) in muscles() {
        if !m.has_fiber_length_state() {
            continue;
        }
        let p = *m.params();
        let l0 = nominal_length(&m);
        let tol = 1e-10 * p.max_isometric_force_n;
        for (i, lm_scale) in [0.6, 0.8, 1.0, 1.1, 1.3].iter().enumerate() {
            for a in [0.02, 0.3, 1.0] {
                let lm = lm_scale * p.optimal_fiber_length_m;
                let s = eval(&m, l0 + 0.005 * i as f64, 0.0, a, lm, a);
                // F_M cos φ = F_T, with F_M = F_iso(a f_AL f_V + f_PE + β ṽ)
                let balance = s.fiber_force_along_tendon_n - s.tendon_force_n;
                assert!(balance.abs() <= tol * 1.0001, "{name} β={}: residual {balance} N", p.fiber_damping);
                let f_m = p.max_isometric_force_n
                    * (s.activation * s.active_force_length_multiplier * s.force_velocity_multiplier
                        + s.passive_force_length_multiplier
                        + p.fiber_damping * s.normalized_fiber_velocity);
                if !s.fiber_state_clamped {
                    assert!((f_m - s.fiber_force_n).abs() < 1e-9 * p.max_isometric_force_n, "{name}");
                }
            }
        }
    }
}

#[test]
fn kinematic_and_power_identities() {
    for (name, m) in muscles() {
        let p = *m.params();
        let l0 = nominal_length(&m);
        for (lm_scale, ldot) in [(0.9, -0.3), (1.05, 0.2), (1.2, 0.05)] {
            let s = eval(&m, l0, ldot, 0.4, lm_scale * p.optimal_fiber_length_m, 0.6);
            if s.fiber_state_clamped {
                continue;
            }
            // path speed = fibre velocity along the tendon + tendon velocity
            assert!(
                (s.fiber_velocity_along_tendon_m_per_s + s.tendon_velocity_m_per_s - ldot).abs() < 1e-12,
                "{name}: {} + {} vs {ldot}",
                s.fiber_velocity_along_tendon_m_per_s,
                s.tendon_velocity_m_per_s
            );
            // muscle power -F_T L̇ = fibre power along the tendon + tendon power
            let muscle_power = -s.tendon_force_n * ldot;
            let fibre_power = -s.fiber_force_along_tendon_n * s.fiber_velocity_along_tendon_m_per_s;
            let tendon_power = -s.tendon_force_n * s.tendon_velocity_m_per_s;
            assert!(
                (muscle_power - fibre_power - tendon_power).abs() < 1e-7 * s.tendon_force_n.abs().max(1.0),
                "{name}: {muscle_power} vs {fibre_power} + {tendon_power}"
            );
            // the active and passive powers add up to the fibre's (damping in the active power)
            let split = s.fiber_active_power_w - s.passive_fiber_elastic_force_n * s.fiber_velocity_m_per_s;
            assert!((split + s.fiber_force_n * s.fiber_velocity_m_per_s).abs() < 1e-9 * s.fiber_force_n.abs().max(1.0));
        }
    }
}

/// Along a motion (path length L(t) = L0 + L̇ t, fibre-length state advanced by its
/// derivative), the reported tendon velocity and pennation angular velocity are the time
/// derivatives of the reported tendon length and pennation angle.
#[test]
fn velocities_are_derivatives_of_lengths() {
    for (name, m) in muscles() {
        let p = *m.params();
        let l0 = nominal_length(&m);
        let ldot = 0.15;
        let lm = 1.05 * p.optimal_fiber_length_m;
        let s = eval(&m, l0, ldot, 0.5, lm, 0.5);
        let h = 1e-6;
        let at = |t: f64| eval(&m, l0 + ldot * t, ldot, 0.5, lm + s.fiber_length_derivative_m_per_s * t, 0.5);
        let (sp, sm) = (at(h), at(-h));
        let fd = |f: fn(&MuscleState) -> f64| (f(&sp) - f(&sm)) / (2.0 * h);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6 * b.abs().max(1e-3);
        assert!(close(fd(|s| s.tendon_length_m), s.tendon_velocity_m_per_s), "{name}: tendon velocity");
        assert!(close(fd(|s| s.pennation_angle_rad), s.pennation_angular_velocity_rad_per_s), "{name}: dφ/dt");
        assert!(close(fd(|s| s.fiber_length_m), s.fiber_velocity_m_per_s), "{name}: fibre velocity");
    }
}

#[test]
fn stiffnesses_are_derivatives_of_forces() {
    for (name, m) in muscles() {
        if !m.has_fiber_length_state() {
            continue;
        }
        let p = *m.params();
        let l0 = nominal_length(&m) + 0.01;
        let lm = 1.0 * p.optimal_fiber_length_m;
        let s = eval(&m, l0, 0.0, 0.5, lm, 0.5);
        // fixed fibre: dF_T/dL = dF_T/dl_T = K_T
        let h = 1e-7;
        let fd = (eval(&m, l0 + h, 0.0, 0.5, lm, 0.5).tendon_force_n
            - eval(&m, l0 - h, 0.0, 0.5, lm, 0.5).tendon_force_n)
            / (2.0 * h);
        assert!(
            (fd - s.tendon_stiffness_n_per_m).abs() < 1e-5 * fd.abs(),
            "{name}: K_T {} vs {fd}",
            s.tendon_stiffness_n_per_m
        );
    }
    // fibre stiffness: K_M = F_iso (a f_AL' f_V + f_PE') / l_opt at fixed f_V: check with the curves
    let m = Millard2012::new(Millard2012Params::default()).unwrap();
    let c = m.curves();
    let p = *m.params();
    let lm = 1.3 * p.optimal_fiber_length_m;
    let s = eval(&m, 0.2 * 1.03 + lm, 0.0, 0.7, lm, 0.7);
    let h = 1e-7;
    let d = |curve: &SegmentedCurve, x: f64| (curve.value(x + h) - curve.value(x - h)) / (2.0 * h);
    let k = p.max_isometric_force_n
        * (s.activation * d(&c.active_force_length, 1.3) * s.force_velocity_multiplier + d(&c.fiber_force_length, 1.3))
        / p.optimal_fiber_length_m;
    assert!((k - s.fiber_stiffness_n_per_m).abs() < 1e-6 * k.abs(), "K_M {} vs {k}", s.fiber_stiffness_n_per_m);
}

#[test]
fn equilibrium_is_static_and_balanced() {
    for (name, m) in muscles() {
        let p = *m.params();
        for dl in [-0.02, 0.0, 0.02, 0.05] {
            let l = nominal_length(&m) + dl;
            for a in [0.01, 0.3, 1.0] {
                let eq = m.equilibrate(l, a).unwrap();
                let s = eval(&m, l, 0.0, a, eq.fiber_length_m, a);
                if !m.has_fiber_length_state() {
                    assert_eq!(eq.fiber_length_m, s.fiber_length_m);
                    continue;
                }
                assert!(eq.residual_n.abs() < m.equilibrium_tolerance_n(), "{name}: {eq:?}");
                // at the equilibrated state the fibre barely moves with the path at rest: the
                // residual force (< 1e-8 F_iso) over the damping (β F_iso per unit ṽ) at most
                let bound = if m.is_damped() { 1e-8 / p.fiber_damping * 1.0001 } else { 1e-6 };
                assert!(s.normalized_fiber_velocity.abs() < bound, "{name}: {}", s.normalized_fiber_velocity);
                assert!((s.tendon_force_n - eq.tendon_force_n).abs() < 1e-9 * p.max_isometric_force_n);
            }
        }
    }
}

#[test]
fn rigid_tendon_fiber_never_pushes_and_clamp_stops_shortening() {
    let p = Millard2012Params { ignore_tendon_compliance: true, ..Default::default() };
    let m = Millard2012::new(p).unwrap();
    let l0 = 0.2 + 0.1;
    // fast shortening: f_V = 0, damping would push: saturated so that F_M >= 0
    let s = eval(&m, l0, -3.0, 0.5, f64::NAN, 0.5);
    assert!(s.fiber_force_n >= 0.0 && s.tendon_force_n >= 0.0, "{s:?}");
    assert_eq!(s.fiber_length_derivative_m_per_s, 0.0);
    // a path so short that the fibre sits at l_M,min: shortening is clamped
    let short = 0.2 + 0.3 * m.minimum_fiber_length_m();
    let s = eval(&m, short, -0.5, 0.5, f64::NAN, 0.5);
    assert!(s.fiber_state_clamped && s.fiber_velocity_m_per_s == 0.0 && s.fiber_force_n == 0.0);
    // elastic: the state at l_M,min with a shortening fibre is clamped too
    let e = Millard2012::new(Millard2012Params::default()).unwrap();
    // (a slack tendon and nothing in the fibre: it would not lengthen)
    let s = eval(&e, 0.2, 0.0, 1.0, 0.9 * e.minimum_fiber_length_m(), 1.0);
    assert!(s.fiber_state_clamped && s.fiber_length_derivative_m_per_s == 0.0);
    assert_eq!(s.fiber_length_m, e.minimum_fiber_length_m());
}

#[test]
fn mode_rules_and_load_time_validation() {
    // damped: f_min forced to 0, f_V end slopes to 0; undamped: f_min >= 0.1, end slopes >= half the near slopes
    let d = Millard2012::new(Millard2012Params::default()).unwrap();
    assert_eq!(d.params().active_force_length.minimum_value, 0.0);
    let u = Millard2012::new(Millard2012Params { fiber_damping: 0.0005, ..Default::default() }).unwrap();
    assert_eq!(u.params().fiber_damping, 0.0, "β < 0.001 is replaced by 0");
    assert_eq!(u.params().active_force_length.minimum_value, 0.1);
    assert_eq!(u.params().force_velocity.concentric_slope_at_vmax, 0.125);
    assert_eq!(u.params().force_velocity.eccentric_slope_at_vmax, 0.075);
    // the undamped elastic model needs a_min >= 0.01
    let e = Millard2012::new(Millard2012Params { fiber_damping: 0.0, minimum_activation: 0.0, ..Default::default() })
        .unwrap_err();
    assert!(e.to_string().contains("minimum_activation"), "{e}");
    // a curve that cannot be built is a load error naming the curve
    let bad = Millard2012Params {
        active_force_length: ActiveForceLengthParams { transition_norm_fiber_length: 0.3, ..Default::default() },
        ..Default::default()
    };
    assert!(Millard2012::new(bad).unwrap_err().to_string().contains("ActiveForceLengthCurve"));
    let bad = Millard2012Params {
        tendon_force_length: TendonForceLengthParams { norm_force_at_toe_end: Some(0.5), ..Default::default() },
        ..Default::default()
    };
    assert!(Millard2012::new(bad).unwrap_err().to_string().contains("TendonForceLengthCurve"));
    // min_control must not be below a_min
    assert!(d.check_min_control(0.0).is_err() && d.check_min_control(0.01).is_ok());
    // l_M,min = 0.4441 l_opt
    assert!((d.minimum_fiber_length_m() - 0.04441).abs() < 1e-15);
}

#[test]
fn inextensible_force_uses_opensims_normalised_pennation() {
    // spec §11: TRIlong at elbow 1 rad, 0.5 rad/s, a = 0.7 gives 481.879 N in OpenSim (φ of l̃);
    // here: the pennation of the cosine is that of l̃, not of l_M, so for a pennate muscle the
    // force exceeds F_iso a f_AL f_V cos φ(l_M)
    let p = Millard2012Params {
        max_isometric_force_n: 798.52,
        optimal_fiber_length_m: 0.134,
        tendon_slack_length_m: 0.143,
        pennation_angle_at_optimal_rad: 0.20943951,
        ..Default::default()
    };
    let m = Millard2012::new(p).unwrap();
    let c = m.curves();
    let l = 0.143 + 0.134 * 0.20943951f64.cos();
    let f = m.inextensible_tendon_active_fiber_force(l, 0.0, 0.7);
    let lm = m.fiber_length_from_tendon_length(l, 0.143);
    let with_lm = 798.52 * 0.7 * c.active_force_length.value(lm / 0.134) * m.pennation(lm).cos;
    assert!(f > with_lm && (f - with_lm / m.pennation(lm).cos * m.pennation(lm / 0.134).cos).abs() < 1e-9);
    // a path too short for the fibre: no force
    assert_eq!(m.inextensible_tendon_active_fiber_force(0.143, 0.0, 1.0), 0.0);
}

/// The right-hand-side evaluation skips only outputs: every other field is bitwise the same.
#[test]
fn state_derivative_evaluation_is_the_full_evaluation_minus_outputs() {
    for (name, m) in muscles() {
        let p = *m.params();
        for (lm, ldot, a, u) in [(0.9, -0.3, 0.2, 0.8), (1.1, 0.2, 0.7, 0.1), (0.5, 0.0, 1.0, 1.0)] {
            let l = nominal_length(&m);
            let mut full = MuscleState::default();
            let mut fast = MuscleState::default();
            m.evaluate(l, ldot, a, lm * p.optimal_fiber_length_m, u, &mut full);
            m.evaluate_state_derivatives(l, ldot, a, lm * p.optimal_fiber_length_m, u, &mut fast);
            assert!(fast.fiber_stiffness_n_per_m.is_nan() || fast.fiber_state_clamped, "{name}");
            fast.pennation_angle_rad = full.pennation_angle_rad;
            fast.fiber_stiffness_n_per_m = full.fiber_stiffness_n_per_m;
            fast.fiber_stiffness_along_tendon_n_per_m = full.fiber_stiffness_along_tendon_n_per_m;
            fast.tendon_stiffness_n_per_m = full.tendon_stiffness_n_per_m;
            assert_eq!(format!("{fast:?}"), format!("{full:?}"), "{name}");
        }
    }
}
