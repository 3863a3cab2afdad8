//! Umberger 2010 metabolics, every branch against hand-computed values (metabolics-umberger.md).
//!
//! Base muscle: F_iso = 800 N, l_opt = 0.1 m, so m = 800/0.25e6·1059.7·0.1 = 0.339104 kg;
//! u = 0.6 > a = 0.4 so A = 0.6; v_max = 10 l_opt/s so α_ST = 100/(10/2.5) = 25,
//! α_FT = 15.3; Bhargava r at u = 0.6 with r0 = 0.5 is sin(0.3π)/(sin(0.3π) + 1 - cos(0.3π)).
//! Literals with many digits come from an independent Python transcription of the spec.

use exo_analysis::metabolics::{
    MetabolicInputs, MetabolicTerm, UmbergerMuscleParams, UmbergerSettings, basal_rate_w, muscle_rates, raw_components,
    slow_twitch_fraction, whole_body_rate_w,
};

const MASS: f64 = 0.33910400000000007;

fn base() -> MetabolicInputs {
    MetabolicInputs {
        excitation: 0.6,
        activation: 0.4,
        active_fiber_force_n: 300.0,
        normalized_fiber_length: 0.9,
        fiber_velocity_m_per_s: -0.05,
        optimal_fiber_length_m: 0.1,
        active_force_length_multiplier: 0.95,
        max_contraction_velocity: 10.0,
    }
}

fn close(got: f64, want: f64, what: &str) {
    let tol = 1e-12 * want.abs().max(1.0);
    assert!((got - want).abs() <= tol, "{what}: got {got:.17e}, want {want:.17e}");
}

fn run(s: &UmbergerSettings, p: &UmbergerMuscleParams, i: &MetabolicInputs) -> (f64, f64, f64, f64) {
    let r = muscle_rates(s, p, MASS, i);
    assert_eq!(r.mass_kg, MASS);
    (r.activation_maintenance_w_per_kg, r.shortening_w_per_kg, r.mechanical_work_w_per_kg, r.total_w)
}

#[test]
fn defaults_are_opensim_46() {
    let s = UmbergerSettings::default();
    assert!(s.activation_maintenance_rate_on && s.shortening_rate_on && s.basal_rate_on);
    assert!(s.mechanical_work_rate_on && s.enforce_minimum_heat_rate_per_muscle);
    assert!(s.use_bhargava_recruitment_model && s.include_negative_mechanical_work);
    assert!(s.forbid_negative_total_power);
    assert_eq!(
        (s.aerobic_factor, s.basal_coefficient, s.basal_exponent, s.muscle_effort_scaling_factor),
        (1.5, 1.2, 1.0, 1.0)
    );
    let p = UmbergerMuscleParams::default();
    assert_eq!((p.specific_tension_pa, p.density_kg_per_m3, p.ratio_slow_twitch_fibers), (0.25e6, 1059.7, 0.5));
    assert_eq!(p.provided_muscle_mass_kg, None);
    close(p.muscle_mass_kg(800.0, 0.1), MASS, "mass");
    let provided = UmbergerMuscleParams { provided_muscle_mass_kg: Some(0.42), ..p };
    assert_eq!(provided.muscle_mass_kg(800.0, 0.1), 0.42);
    // arm26 whole-model mass; the reference's metabolic_rate_basal column is 4.0786644
    close(basal_rate_w(&s, 3.398887), 4.0786644, "basal");
    let off = UmbergerSettings { basal_rate_on: false, ..s };
    assert_eq!(basal_rate_w(&off, 3.398887), 0.0);
    let pow = UmbergerSettings { basal_exponent: 0.5, ..s };
    close(basal_rate_w(&pow, 4.0), 2.4, "basal exponent");
}

#[test]
fn recruitment() {
    let s = UmbergerSettings::default();
    let u: f64 = 0.6;
    let (st, ft) = (0.5 * (0.3 * std::f64::consts::PI).sin(), 0.5 * (1.0 - (0.3 * std::f64::consts::PI).cos()));
    close(slow_twitch_fraction(&s, 0.5, u), st / (st + ft), "bhargava r");
    close(slow_twitch_fraction(&s, 0.5, u), 0.6624598481164532, "bhargava r literal");
    assert_eq!(slow_twitch_fraction(&s, 0.5, 0.0), 1.0);
    let off = UmbergerSettings { use_bhargava_recruitment_model: false, ..s };
    assert_eq!(slow_twitch_fraction(&off, 0.3, 0.6), 0.3);
}

#[test]
fn shortening_below_optimal_length() {
    let (am, sl, w, tot) = run(&UmbergerSettings::default(), &UmbergerMuscleParams::default(), &base());
    close(am, 75.30071681623866, "am");
    close(sl, 5.86598234221699, "sl");
    // w = -F v / m = 300·0.05/0.339104
    close(w, 15.0 / MASS, "w");
    close(tot, 42.52395235142895, "total");
    close(tot, MASS * (am + sl + w), "total = m·sum");
}

#[test]
fn lengthening_with_negative_work() {
    let i = MetabolicInputs { fiber_velocity_m_per_s: 0.05, ..base() };
    let (am, sl, w, tot) = run(&UmbergerSettings::default(), &UmbergerMuscleParams::default(), &i);
    close(am, 75.30071681623866, "am");
    // S·A·(4 α_ST)·ṽ = 1.5·0.6·100·0.5
    close(sl, 45.0, "sl");
    close(w, -15.0 / MASS, "w");
    close(tot, 25.794454275253806, "total");
}

#[test]
fn beyond_optimal_length_scales_by_force_length() {
    let i = MetabolicInputs { normalized_fiber_length: 1.2, active_force_length_multiplier: 0.8, ..base() };
    let (am, sl, _, tot) = run(&UmbergerSettings::default(), &UmbergerMuscleParams::default(), &i);
    // (0.4 + 0.6·0.8) of the l̃ <= 1 value, and ḣ_SL·f_AL
    close(am, 75.30071681623866 * 0.88, "am");
    close(sl, 5.86598234221699 * 0.8, "sl");
    close(tot, 39.06194382316347, "total");
}

#[test]
fn slow_twitch_cap_at_100() {
    // ṽ = -5 l_opt/s: -α_ST ṽ = 125 capped at 100; the fast term is not capped
    let i = MetabolicInputs { fiber_velocity_m_per_s: -0.5, ..base() };
    let (_, sl, _, tot) = run(&UmbergerSettings::default(), &UmbergerMuscleParams::default(), &i);
    let r = 0.6624598481164532;
    close(sl, 1.5 * 0.36 * (100.0 * r + 15.3 * 5.0 * (1.0 - r)), "sl");
    close(sl, 49.71661547259779, "sl literal");
    close(tot, 192.3938774484736, "total");
}

#[test]
fn forbid_negative_total_power() {
    // strong eccentric work: am + sl + w < 0, so ḣ_SL is raised to make the total zero
    let i = MetabolicInputs { fiber_velocity_m_per_s: 0.3, active_fiber_force_n: 600.0, ..base() };
    let s = UmbergerSettings::default();
    let p = UmbergerMuscleParams::default();
    let (am, sl, w, tot) = run(&s, &p, &i);
    close(w, -180.0 / MASS, "w");
    close(sl, 455.5098899592637, "sl corrected");
    close(am, 75.30071681623866, "am");
    assert!(tot.abs() < 1e-12, "total {tot}");
    // off: the raw sum is negative
    let free = UmbergerSettings { forbid_negative_total_power: false, ..s };
    let (_, sl, _, tot) = run(&free, &p, &i);
    close(sl, 1.5 * 0.6 * 100.0 * 3.0, "sl raw");
    close(tot, MASS * (75.30071681623866 + 270.0) - 180.0, "negative total");
    assert!(tot < 0.0);
    // the raw components of the reference are these unclamped terms
    let raw = raw_components(&s, &p, MASS, &i);
    close(raw.activation_maintenance_w, MASS * 75.30071681623866, "raw am");
    close(raw.shortening_w, MASS * 270.0, "raw sl");
    close(raw.mechanical_work_w, -180.0, "raw w");
}

#[test]
fn forbid_negative_applies_even_with_terms_off() {
    // the terms are computed for the check though only mechanical work is reported
    let i = MetabolicInputs { fiber_velocity_m_per_s: 0.3, active_fiber_force_n: 600.0, ..base() };
    let s = UmbergerSettings {
        activation_maintenance_rate_on: false,
        shortening_rate_on: false,
        ..UmbergerSettings::default()
    };
    let (am, sl, w, tot) = run(&s, &UmbergerMuscleParams::default(), &i);
    assert_eq!((am, sl), (0.0, 0.0));
    close(tot, MASS * w, "only work in the total");
    close(tot, -180.0, "work");
}

#[test]
fn minimum_heat_rate_floor() {
    // u = a = 0.001, isometric: ḣ_AM ≈ 0.597 W/kg < 1, floored to 1 W/kg of heat
    let i = MetabolicInputs { excitation: 0.001, activation: 0.001, fiber_velocity_m_per_s: 0.0, ..base() };
    let s = UmbergerSettings::default();
    let p = UmbergerMuscleParams::default();
    let (am, sl, w, tot) = run(&s, &p, &i);
    close(am, 0.5967230346932927, "am");
    close(am + sl, 1.0, "heat floor");
    assert_eq!(w, 0.0);
    close(tot, MASS, "total = m·1 W/kg");
    // needs both heat terms on and the flag
    for s2 in [
        UmbergerSettings { enforce_minimum_heat_rate_per_muscle: false, ..s },
        UmbergerSettings { shortening_rate_on: false, ..s },
    ] {
        let (_, _, _, tot) = run(&s2, &p, &i);
        close(tot, MASS * 0.5967230346932927, "no floor");
    }
}

#[test]
fn zero_excitation_recruits_slow_twitch_only() {
    // u = 0: r = 1, A = (0 + 0.2)/2 = 0.1, h0 = 25
    let i = MetabolicInputs { excitation: 0.0, activation: 0.2, ..base() };
    let (am, sl, _, tot) = run(&UmbergerSettings::default(), &UmbergerMuscleParams::default(), &i);
    close(am, 1.5 * 0.1f64.powf(0.6) * 25.0, "am");
    // S·A²·(α_ST·0.5·r) = 1.5·0.01·12.5
    close(sl, 0.1875, "sl");
    close(tot, 18.257797261764843, "total");
}

#[test]
fn constant_fibre_type_without_bhargava() {
    let s = UmbergerSettings { use_bhargava_recruitment_model: false, ..UmbergerSettings::default() };
    let p = UmbergerMuscleParams { ratio_slow_twitch_fibers: 0.3, ..UmbergerMuscleParams::default() };
    let (am, sl, _, tot) = run(&s, &p, &base());
    // h0 = 128·0.7 + 25 = 114.6
    close(am, 1.5 * 0.6f64.powf(0.6) * 114.6, "am");
    // 1.5·0.36·(12.5·0.3 + 15.3·0.5·0.7)
    close(sl, 4.9167, "sl");
    close(tot, 59.57144607480607, "total");
}

#[test]
fn without_negative_mechanical_work() {
    let s = UmbergerSettings { include_negative_mechanical_work: false, ..UmbergerSettings::default() };
    let p = UmbergerMuscleParams::default();
    let i = MetabolicInputs { fiber_velocity_m_per_s: 0.05, ..base() };
    let (_, sl, w, tot) = run(&s, &p, &i);
    // α_L = 0.3 α_ST = 7.5: 1.5·0.6·7.5·0.5; no negative work
    close(sl, 3.375, "sl");
    assert_eq!(w, 0.0);
    close(tot, 26.6792502752538, "total");
    // shortening is unchanged by the flag
    let (_, _, _, tot) = run(&s, &p, &base());
    close(tot, 42.52395235142895, "shortening total");
}

#[test]
fn provided_mass_and_effort_scaling() {
    let p = UmbergerMuscleParams { provided_muscle_mass_kg: Some(0.5), ..UmbergerMuscleParams::default() };
    let m = p.muscle_mass_kg(800.0, 0.1);
    let r = muscle_rates(&UmbergerSettings::default(), &p, m, &base());
    assert_eq!(r.mass_kg, 0.5);
    close(r.mechanical_work_w_per_kg, 15.0 / 0.5, "w per kg");
    close(r.total_w, 0.5 * (75.30071681623866 + 5.86598234221699 + 30.0), "total");
    let s = UmbergerSettings { muscle_effort_scaling_factor: 0.5, ..UmbergerSettings::default() };
    let (am, sl, w, tot) = run(&s, &UmbergerMuscleParams::default(), &base());
    close(am, 36.25980326993029, "am k");
    close(sl, 1.5607406580173102, "sl k");
    close(w, 7.5 / MASS, "w k");
    close(tot, 20.325097728142744, "total k");
    // negative active force does no work
    let i = MetabolicInputs { active_fiber_force_n: -10.0, ..base() };
    let (_, _, w, tot) = run(&UmbergerSettings::default(), &UmbergerMuscleParams::default(), &i);
    assert_eq!(w, 0.0);
    close(tot, 27.523952351428953, "total F < 0");
}

#[test]
fn raw_components_are_single_terms_without_clamps() {
    let s = UmbergerSettings::default();
    let only = s.only(MetabolicTerm::Shortening);
    assert!(only.shortening_rate_on && !only.activation_maintenance_rate_on);
    assert!(!only.mechanical_work_rate_on && !only.basal_rate_on);
    assert!(!only.forbid_negative_total_power && !only.enforce_minimum_heat_rate_per_muscle);
    assert_eq!(only.aerobic_factor, s.aerobic_factor);
    let p = UmbergerMuscleParams::default();
    let raw = raw_components(&s, &p, MASS, &base());
    close(raw.activation_maintenance_w, MASS * 75.30071681623866, "am");
    close(raw.shortening_w, MASS * 5.86598234221699, "sl");
    close(raw.mechanical_work_w, 15.0, "w");
    // the floor is off in the raw columns
    let tiny = MetabolicInputs { excitation: 0.001, activation: 0.001, fiber_velocity_m_per_s: 0.0, ..base() };
    let raw = raw_components(&s, &p, MASS, &tiny);
    close(raw.activation_maintenance_w, MASS * 0.5967230346932927, "am raw tiny");
    assert_eq!(raw.shortening_w, 0.0);
    // basal column of the raw basal probe
    close(basal_rate_w(&s.only(MetabolicTerm::Basal), 3.398887), 4.0786644, "basal");
    assert_eq!(basal_rate_w(&s.only(MetabolicTerm::Shortening), 3.398887), 0.0);
    // whole body
    let r = muscle_rates(&s, &p, MASS, &base());
    close(whole_body_rate_w(&s, 3.398887, &[r, r]), 4.0786644 + 2.0 * 42.52395235142895, "whole body");
}

#[test]
fn mechanical_work_is_active_fibre_power() {
    // m·ẇ = -F_CE·v_CE for every force >= 0 and velocity, whatever the other inputs
    let p = UmbergerMuscleParams::default();
    for settings in [UmbergerSettings::default(), UmbergerSettings::default().only(MetabolicTerm::MechanicalWork)] {
        for fi in 0..=10 {
            for vi in -10..=10 {
                for (u, a, l) in [(0.6, 0.4, 0.9), (0.05, 0.3, 1.3), (1.0, 1.0, 1.0)] {
                    let f = 100.0 * fi as f64;
                    let v = 0.1 * vi as f64;
                    let i = MetabolicInputs {
                        excitation: u,
                        activation: a,
                        active_fiber_force_n: f,
                        normalized_fiber_length: l,
                        fiber_velocity_m_per_s: v,
                        ..base()
                    };
                    let r = muscle_rates(&settings, &p, MASS, &i);
                    let power = -f * v;
                    assert!(
                        (r.mechanical_work_w_per_kg * r.mass_kg - power).abs() <= 1e-12 * power.abs().max(1.0),
                        "F {f} v {v}"
                    );
                    if !settings.activation_maintenance_rate_on {
                        assert!((r.total_w - power).abs() <= 1e-12 * power.abs().max(1.0));
                    }
                }
            }
        }
    }
}
