//! `exoloop model`: what a model contains.

use crate::common::{AdjustArgs, CliResult, ModelArgs, adjust_model, load_model};
use exo_msk::model::{Model, WrapShape};
use serde_json::json;

/// Arguments of `exoloop model`.
#[derive(clap::Args, Debug)]
pub struct ModelCmd {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    adjust: AdjustArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(cmd: ModelCmd) -> CliResult<()> {
    let mut model = load_model(&cmd.model)?;
    adjust_model(&mut model, &cmd.adjust)?;
    if cmd.json {
        println!("{}", serde_json::to_string_pretty(&describe_json(&model)).unwrap_or_default());
    } else {
        print!("{}", describe_text(&model));
    }
    Ok(())
}

fn shape_json(s: &WrapShape) -> serde_json::Value {
    match s {
        WrapShape::Cylinder { radius_m, length_m } => {
            json!({"type": "WrapCylinder", "radius_m": radius_m, "length_m": length_m})
        }
        WrapShape::Ellipsoid { dimensions_m } => {
            json!({"type": "WrapEllipsoid", "dimensions_m": [dimensions_m.x, dimensions_m.y, dimensions_m.z]})
        }
        WrapShape::Sphere { radius_m } => json!({"type": "WrapSphere", "radius_m": radius_m}),
    }
}

/// The model as JSON.
pub fn describe_json(m: &Model) -> serde_json::Value {
    let bodies: Vec<_> = m
        .bodies
        .iter()
        .map(|b| {
            json!({"name": b.name, "mass_kg": b.mass_kg,
                   "com_m": [b.com_in_body_m.x, b.com_in_body_m.y, b.com_in_body_m.z],
                   "inertia_about_com_kg_m2": [b.inertia_about_com_kg_m2[(0,0)], b.inertia_about_com_kg_m2[(1,1)], b.inertia_about_com_kg_m2[(2,2)],
                                               b.inertia_about_com_kg_m2[(0,1)], b.inertia_about_com_kg_m2[(0,2)], b.inertia_about_com_kg_m2[(1,2)]]})
        })
        .collect();
    let joints: Vec<_> = m
        .joints
        .iter()
        .map(|j| {
            json!({"name": j.name, "type": format!("{:?}", j.joint_type),
                   "parent": m.bodies[j.parent_body.index()].name, "child": m.bodies[j.child_body.index()].name,
                   "coordinates": j.coordinates.iter().map(|c| m.coordinates[c.index()].name.clone()).collect::<Vec<_>>()})
        })
        .collect();
    let coords: Vec<_> = m
        .coordinates
        .iter()
        .map(|c| {
            json!({"name": c.name, "joint": m.joints[c.joint.index()].name, "motion_type": format!("{:?}", c.motion_type),
                   "default_value": c.default_value, "default_speed": c.default_speed, "range": c.range,
                   "clamped": c.clamped, "locked": c.locked})
        })
        .collect();
    let muscles: Vec<_> = m
        .muscles
        .iter()
        .map(|mu| {
            let p = mu.model.params();
            let path = &m.paths[mu.path.index()];
            json!({"name": mu.name, "type": "Thelen2003Muscle",
                   "max_isometric_force_n": p.max_isometric_force_n, "optimal_fiber_length_m": p.optimal_fiber_length_m,
                   "tendon_slack_length_m": p.tendon_slack_length_m, "pennation_angle_at_optimal_rad": p.pennation_angle_at_optimal_rad,
                   "path_points": path.points.iter().map(|pp| json!({"name": pp.name, "body": m.bodies[pp.body.index()].name})).collect::<Vec<_>>(),
                   "wraps": path.wraps.iter().map(|w| m.wrap_objects[w.wrap.index()].name.clone()).collect::<Vec<_>>()})
        })
        .collect();
    let wraps: Vec<_> = m
        .wrap_objects
        .iter()
        .map(|w| json!({"name": w.name, "body": m.bodies[w.body.index()].name, "active": w.active, "shape": shape_json(&w.shape)}))
        .collect();
    let actuators: Vec<_> = m.names.actuators.clone();
    json!({"name": m.name, "source": m.source, "gravity": [m.gravity.x, m.gravity.y, m.gravity.z],
           "total_mass_kg": m.total_mass_kg(),
           "bodies": bodies, "joints": joints, "coordinates": coords, "muscles": muscles,
           "wrap_objects": wraps, "actuators": actuators,
           "point_masses": m.point_masses.iter().map(|p| json!({"body": m.bodies[p.body.index()].name, "mass_kg": p.mass_kg,
               "location_m": [p.location_in_body_m.x, p.location_in_body_m.y, p.location_in_body_m.z]})).collect::<Vec<_>>()})
}

/// The model as text.
pub fn describe_text(m: &Model) -> String {
    let mut s = String::new();
    s += &format!(
        "model {} ({}), total mass {:.6} kg, gravity {:?} m/s^2\n",
        m.name,
        m.source,
        m.total_mass_kg(),
        [m.gravity.x, m.gravity.y, m.gravity.z]
    );
    s += &format!("bodies ({}):\n", m.bodies.len());
    for b in &m.bodies {
        s += &format!(
            "  {:<24} mass {:.6} kg, com ({:.6}, {:.6}, {:.6}) m\n",
            b.name, b.mass_kg, b.com_in_body_m.x, b.com_in_body_m.y, b.com_in_body_m.z
        );
    }
    s += &format!("joints ({}):\n", m.joints.len());
    for j in &m.joints {
        let coords: Vec<_> = j.coordinates.iter().map(|c| m.coordinates[c.index()].name.as_str()).collect();
        s += &format!(
            "  {:<24} {:?}, {} -> {}, coordinates [{}]\n",
            j.name,
            j.joint_type,
            m.bodies[j.parent_body.index()].name,
            m.bodies[j.child_body.index()].name,
            coords.join(", ")
        );
    }
    s += &format!("coordinates ({}):\n", m.coordinates.len());
    for c in &m.coordinates {
        s += &format!(
            "  {:<24} {:?}, default {}, range [{}, {}]{}{}\n",
            c.name,
            c.motion_type,
            c.default_value,
            c.range[0],
            c.range[1],
            if c.clamped { ", clamped" } else { "" },
            if c.locked { ", locked" } else { "" }
        );
    }
    s += &format!("muscles ({}):\n", m.muscles.len());
    for mu in &m.muscles {
        let p = mu.model.params();
        let path = &m.paths[mu.path.index()];
        let wraps: Vec<_> = path.wraps.iter().map(|w| m.wrap_objects[w.wrap.index()].name.as_str()).collect();
        s += &format!(
            "  {:<24} Thelen2003Muscle, F_iso {} N, l_opt {} m, l_s {} m, {} path points, wraps [{}]\n",
            mu.name,
            p.max_isometric_force_n,
            p.optimal_fiber_length_m,
            p.tendon_slack_length_m,
            path.points.len(),
            wraps.join(", ")
        );
    }
    s += &format!("wrap objects ({}):\n", m.wrap_objects.len());
    for w in &m.wrap_objects {
        s += &format!(
            "  {:<24} on {}, {:?}{}\n",
            w.name,
            m.bodies[w.body.index()].name,
            w.shape,
            if w.active { "" } else { " (inactive)" }
        );
    }
    if !m.path_actuators.is_empty() || !m.coordinate_actuators.is_empty() {
        s += &format!(
            "other actuators: {}\n",
            m.path_actuators
                .iter()
                .map(|a| a.name.as_str())
                .chain(m.coordinate_actuators.iter().map(|a| a.name.as_str()))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for p in &m.point_masses {
        s += &format!(
            "point mass {} kg on {} at ({}, {}, {}) m\n",
            p.mass_kg,
            m.bodies[p.body.index()].name,
            p.location_in_body_m.x,
            p.location_in_body_m.y,
            p.location_in_body_m.z
        );
    }
    s
}
