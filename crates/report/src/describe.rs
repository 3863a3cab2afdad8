//! What a run was, in words, from its scenario: the settings table and the report's method
//! section take their values from the runs, never from fixed strings.

use std::fmt::Write as _;

use exo_sim::closed_loop::ActivationInversion;
use exo_sim::scenario::{ControllerSection, Motion, Scenario};
use exo_sim::study::StudyResults;

use crate::format::{html_escape as esc, sig};

fn vec3(v: &[f64; 3]) -> String {
    format!("({}, {}, {})", v[0], v[1], v[2])
}

fn motion_text(coordinate: &str, m: &Motion) -> String {
    match m {
        Motion::MinimumJerk { start_rad, end_rad, duration_s } => {
            format!("{coordinate}: minimum jerk {start_rad} → {end_rad} rad over {duration_s} s")
        }
        Motion::File { file, column } => format!(
            "{coordinate}: column `{}` of {}",
            column.as_deref().unwrap_or(coordinate),
            file.as_ref().map_or_else(String::new, |f| f.display().to_string())
        ),
        Motion::Constant { value_rad, duration_s } => format!("{coordinate}: held at {value_rad} for {duration_s} s"),
        Motion::Bci(b) => format!(
            "{coordinate}: decoded from the EEG of {} ({}-{} Hz, CSP {} + LDA), minimum jerk to {} after each detection",
            b.file.display(),
            b.band_hz[0],
            b.band_hz[1],
            b.csp_components,
            b.targets.iter().map(|(k, v)| format!("{v} rad for {k}")).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// The controller in words.
pub(crate) fn controller_text(s: &Scenario) -> String {
    if !s.suit.enabled {
        return "none (suit not worn)".into();
    }
    let load = |l: Option<f64>| l.unwrap_or(s.model.load_kg);
    match &s.controller {
        ControllerSection::GravityCompensation(g) => format!(
            "gravity compensation (eq. 9): m {} kg, l_c {} m, M {} kg, l_l {} m, g {} m/s²",
            g.forearm_mass_kg,
            g.forearm_com_m,
            load(g.load_mass_kg),
            g.load_distance_m,
            g.g_m_per_s2
        ),
        ControllerSection::ScaledGravityCompensation(g) => format!(
            "{} × gravity compensation: m {} kg, l_c {} m, M {} kg, l_l {} m",
            g.gain,
            g.forearm_mass_kg,
            g.forearm_com_m,
            load(g.load_mass_kg),
            g.load_distance_m
        ),
        ControllerSection::Pd(p) => {
            format!("PD assistance: {} N m/rad, {} N m s/rad", p.kp_n_m_per_rad, p.kd_n_m_s_per_rad)
        }
        ControllerSection::Impedance(p) => format!(
            "impedance: {} N m/rad, {} N m s/rad, offset {} N m",
            p.stiffness_n_m_per_rad, p.damping_n_m_s_per_rad, p.offset_n_m
        ),
        ControllerSection::MyoelectricFraction(p) => format!(
            "{} × the activation-estimated muscle moment, {} s delay, {} relative noise",
            p.gain, p.delay_s, p.noise_relative
        ),
        ControllerSection::External(p) => format!("external process `{}`", p.command.join(" ")),
        ControllerSection::None => "none (cables slack)".into(),
    }
}

/// (setting, value) pairs describing one scenario.
pub(crate) fn scenario_settings(s: &Scenario) -> Vec<(String, String)> {
    let mut v = Vec::new();
    let locks: Vec<String> = s.model.lock.iter().map(|(c, q)| format!("{c} locked at {q}")).collect();
    v.push((
        "model".into(),
        if locks.is_empty() { s.model.source.clone() } else { format!("{}, {}", s.model.source, locks.join(", ")) },
    ));
    v.push((
        "hand load".into(),
        if s.model.load_kg > 0.0 {
            format!("{} kg on {} at {} m", s.model.load_kg, s.model.load_body, vec3(&s.model.load_location_m))
        } else {
            "none".into()
        },
    ));
    let refs: Vec<String> = s.reference.iter().map(|r| motion_text(&r.coordinate, &r.motion)).collect();
    v.push(("reference".into(), refs.join("; ")));
    v.push(("gains".into(), format!("kp {} s^-2, kv {} s^-1", s.loop_.kp, s.loop_.kv)));
    v.push(("control step".into(), format!("{:.6} s", s.loop_.control_step_s)));
    v.push((
        "activation bounds".into(),
        format!(
            "[{}, {}], {} inversion",
            s.loop_.min_activation,
            s.loop_.max_activation,
            match s.loop_.activation_inversion {
                ActivationInversion::Exact => "exact",
                ActivationInversion::Euler => "Euler",
            }
        ),
    ));
    v.push(("integrator".into(), format!("Runge-Kutta-Merson, accuracy {:e}", s.loop_.integrator_accuracy)));
    v.push((
        "suit".into(),
        if s.suit.enabled {
            format!(
                "cables between {} and {} about {}: flexor {} / {}, extensor {} / {} m from the joint centre",
                s.suit.arm_body,
                s.suit.forearm_body,
                s.suit.coordinate,
                vec3(&s.suit.flexor_arm_offset_m),
                vec3(&s.suit.flexor_forearm_offset_m),
                vec3(&s.suit.extensor_arm_offset_m),
                vec3(&s.suit.extensor_forearm_offset_m)
            )
        } else {
            "not worn".into()
        },
    ));
    v.push(("controller".into(), controller_text(s)));
    v
}

/// The distinct values of `f` over the runs, joined by " or ".
fn distinct(results: &StudyResults, f: impl Fn(&Scenario) -> String) -> String {
    let mut vals: Vec<String> = Vec::new();
    for r in &results.runs {
        let x = f(&r.scenario);
        if !vals.contains(&x) {
            vals.push(x);
        }
    }
    vals.join(" or ")
}

/// The method section (HTML) from the runs' scenarios.
pub(crate) fn method_html(results: &StudyResults) -> String {
    let Some(first) = results.runs.first().map(|r| &r.scenario) else { return String::new() };
    let mut h = String::from("<section><h2>Method</h2>\n");
    let locks: Vec<String> =
        first.model.lock.iter().map(|(c, q)| format!("<code>{}</code> locked at {q}", esc(c))).collect();
    let tracked: Vec<String> = first.reference.iter().map(|r| format!("<code>{}</code>", esc(&r.coordinate))).collect();
    let _ = writeln!(
        h,
        "<p><b>Model.</b> {}{}; tracked coordinate{}: {}. Hand load: {}.</p>",
        esc(&distinct(results, |s| s.model.source.clone())),
        if locks.is_empty() { String::new() } else { format!(", {}", locks.join(", ")) },
        if tracked.len() > 1 { "s" } else { "" },
        tracked.join(", "),
        esc(&distinct(results, |s| if s.model.load_kg > 0.0 {
            format!("{} kg on {} at {} m", s.model.load_kg, s.model.load_body, vec3(&s.model.load_location_m))
        } else {
            "none".into()
        }))
    );
    let _ = writeln!(
        h,
        "<p><b>Task.</b> {}, sampled every h = {} ms; {} simulations.</p>",
        esc(&distinct(results, |s| s
            .reference
            .iter()
            .map(|r| motion_text(&r.coordinate, &r.motion))
            .collect::<Vec<_>>()
            .join("; "))),
        sig(first.loop_.control_step_s * 1e3, 4),
        results.runs.len()
    );
    let _ = write!(
        h,
        "<p><b>The loop</b>, repeated every control step from the measured state (q, q̇) of the plant:</p>\n<ol>\
<li>desired acceleration q̈<sub>des</sub> = q̈<sub>ref</sub> + k<sub>p</sub>(q<sub>ref</sub> − q) + k<sub>v</sub>(q̇<sub>ref</sub> − q̇), \
k<sub>p</sub> = {} s⁻², k<sub>v</sub> = {} s⁻¹ (the paper's eq. 2);</li>\
<li>the device: {}; the actuator module turns the controller's moment into the flexor or extensor cable tension T = τ<sub>a</sub>/r \
(eqs. 10–13); the cables are straight two-point path actuators between the arm and forearm straps, giving the device moment \
A = T<sub>1</sub> r<sub>1</sub> − T<sub>2</sub> r<sub>2</sub>;</li>\
<li>inverse dynamics with the muscles inactive and the device applied: τ<sub>m</sub> = M(q) q̈<sub>des</sub> − G(q) − C(q, q̇) − A, \
load included (eq. 1);</li>\
<li>static optimisation of τ<sub>m</sub>: minimise Σ a<sub>i</sub>² subject to \
Σ r<sub>i</sub> F<sub>0,i</sub> (a<sub>i</sub> f<sub>L</sub> f<sub>V</sub> + f<sub>P</sub>) cos α<sub>i</sub> = τ<sub>m</sub> and \
{} ≤ a<sub>i</sub> ≤ {} at the current fibre state (eqs. 3–6); an out-of-reach target saturates and is counted as infeasible;</li>\
<li>activation-dynamics inversion ({}): the excitation held over the step that carries each activation to its target \
(first-order activation dynamics, eqs. 7–8);</li>\
<li>forward dynamics of the full musculoskeletal model with the excitations and cable tensions held over the step \
(Runge–Kutta–Merson, accuracy {}), integrating the coordinates, speeds, activations and fibre lengths;</li>\
<li>analyses at each sample: the joint reaction force, the strap normal and shear force, and the \
Umberger (2010) metabolic rate (activation/maintenance, shortening and work terms, basal 1.2 W/kg of the whole model mass).</li>\
</ol>\n",
        first.loop_.kp,
        first.loop_.kv,
        esc(&distinct(results, controller_text)),
        first.loop_.min_activation,
        first.loop_.max_activation,
        match first.loop_.activation_inversion {
            ActivationInversion::Exact => "exact",
            ActivationInversion::Euler => "one Euler step",
        },
        esc(&format!("{:e}", first.loop_.integrator_accuracy)),
    );
    h.push_str(
        "<p>The loop follows the paper's MATLAB–OpenSim platform, itself a computed-muscle-control scheme (Thelen, Anderson &amp; Delp 2003), \
re-implemented in Rust with the physics of OpenSim 4.6 (Delp et al. 2007; Seth et al. 2018).</p>\n",
    );
    h
}
