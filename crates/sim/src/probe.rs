//! Probes: every output of the loop is one value (name, unit, title) computed by one function of
//! the model, the workspace, the state and the step's record, declared once here. The recorder,
//! the CSV/.sto writers, the summary statistics and the report all read the probe list (as
//! OpenSim declares outputs once and reporters subscribe to them).
//!
//! [`standard_probes`] is the list every loop records (the paper's columns, generalised to any
//! model, any tracked coordinates, muscle groups and devices); [`crate::ClosedLoop::with_probe`]
//! adds your own.

use crate::closed_loop::StepRecord;
use exo_msk::ids::{CoordinateId, MuscleId};
use exo_msk::model::MotionType;
use exo_msk::workspace::Workspace;
use exo_msk::{Model, State};

/// What a probe reads at a sample time `t_k`, after the step's command is decided: the workspace is
/// realised to the acceleration stage at the measured state with the step's controls.
pub struct ProbeContext<'a> {
    /// The model.
    pub model: &'a Model,
    /// The workspace at `t_k` with the step's controls.
    pub ws: &'a Workspace,
    /// The state at `t_k`.
    pub state: &'a State,
    /// The controls held over the step (by actuator index).
    pub controls: &'a [f64],
    /// What the step decided and the analyses at `t_k`.
    pub step: &'a StepRecord,
}

type ProbeFn = dyn Fn(&ProbeContext) -> f64 + Send + Sync;

/// One recorded value.
pub struct Probe {
    /// Column name.
    pub name: String,
    /// Unit (`""` for dimensionless).
    pub unit: String,
    /// Display name for reports.
    pub title: String,
    eval: Box<ProbeFn>,
}

impl std::fmt::Debug for Probe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Probe").field("name", &self.name).field("unit", &self.unit).finish()
    }
}

impl Probe {
    /// A probe from its name, unit, title and function.
    pub fn new(
        name: impl Into<String>,
        unit: impl Into<String>,
        title: impl Into<String>,
        eval: impl Fn(&ProbeContext) -> f64 + Send + Sync + 'static,
    ) -> Self {
        Self { name: name.into(), unit: unit.into(), title: title.into(), eval: Box::new(eval) }
    }

    /// The value at `ctx`.
    pub fn eval(&self, ctx: &ProbeContext) -> f64 {
        (self.eval)(ctx)
    }
}

/// A named set of muscles whose mean activation is recorded as `<name>_activation`.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleGroup {
    /// Group name, e.g. `flexor`.
    pub name: String,
    /// Its muscles.
    pub muscles: Vec<MuscleId>,
}

/// What the standard probes need to know about the loop.
pub struct ProbeLayout<'a> {
    /// The model.
    pub model: &'a Model,
    /// Tracked coordinates, in track order.
    pub tracked: &'a [CoordinateId],
    /// Muscle groups, in order (the first is recorded right after the excitations, the others
    /// after `so_status`, as the paper's columns are).
    pub groups: &'a [MuscleGroup],
    /// Per device: its assisted coordinate (if any) and its outputs.
    pub devices: &'a [(Option<CoordinateId>, Vec<exo_device::DeviceOutput>)],
    /// Whether a joint reaction is recorded.
    pub reaction: bool,
}

fn units(model: &Model, c: CoordinateId) -> (&'static str, &'static str) {
    match model.coordinates[c.index()].motion_type {
        MotionType::Translational => ("m", "m/s"),
        _ => ("rad", "rad/s"),
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| f.to_uppercase().collect::<String>() + c.as_str())
}

fn group_probe(g: &MuscleGroup) -> Probe {
    let ids = g.muscles.clone();
    Probe::new(format!("{}_activation", g.name), "", format!("{} activation", capitalised(&g.name)), move |c| {
        if ids.is_empty() {
            0.0
        } else {
            ids.iter().map(|m| c.ws.muscles[m.index()].activation).sum::<f64>() / ids.len() as f64
        }
    })
}

/// The standard probes, in column order:
/// - `time` (s);
/// - per tracked coordinate: the reference (`q_ref` for the first, `<coord>_ref` for the others),
///   the measured value `<coord>` and speed `<coord>_speed`;
/// - `<muscle>_activation` for every muscle, then `<muscle>_excitation`;
/// - the first group's mean activation (`flexor_activation` for arm26);
/// - the muscle moment τ_ID - A about each tracked coordinate (`muscle_moment` for the first,
///   `<coord>_muscle_moment` for the others): what the muscles must supply;
/// - each device's moment about its coordinate (`device_moment` for the first device,
///   `device<i>_moment` for the i-th, 1-based, after it);
/// - `joint_reaction_force` (N, magnitude of the force the reaction joint applies on its child);
/// - the devices' own outputs (arm26's suit: `flexor_tension`, `extensor_tension`,
///   `strap_normal_force`, `strap_shear_force`);
/// - `metabolic_rate` (W, Umberger 2010, basal included), `so_status` (0 optimal, 1 infeasible,
///   2 iteration limit, 3 failed);
/// - the other groups' mean activations (`biceps_activation`);
/// - `metabolic_rate_no_basal` (W), `saturated_excitations` (count of muscles whose excitation
///   hit a limit this step), `device_limited` (count of devices that could not apply what their
///   controller asked).
pub fn standard_probes(l: &ProbeLayout) -> Vec<Probe> {
    let model = l.model;
    let nq = model.nq();
    let mut p = vec![Probe::new("time", "s", "Time", |c| c.step.t_s)];
    for (k, &coord) in l.tracked.iter().enumerate() {
        let name = model.coordinates[coord.index()].name.clone();
        let (u, us) = units(model, coord);
        let ci = coord.index();
        let ref_name = if k == 0 { "q_ref".to_string() } else { format!("{name}_ref") };
        p.push(Probe::new(ref_name, u, format!("Reference {name}"), move |c| c.step.references[k].q));
        p.push(Probe::new(name.clone(), u, name.clone(), move |c| c.state.y[ci]));
        p.push(Probe::new(format!("{name}_speed"), us, format!("{name} speed"), move |c| c.state.y[nq + ci]));
    }
    for (i, m) in model.muscles.iter().enumerate() {
        p.push(Probe::new(format!("{}_activation", m.name), "", format!("{} activation", m.name), move |c| {
            c.ws.muscles[i].activation
        }));
    }
    for m in &model.muscles {
        let a = m.actuator.index();
        p.push(Probe::new(format!("{}_excitation", m.name), "", format!("{} excitation", m.name), move |c| {
            c.controls[a]
        }));
    }
    if let Some(g) = l.groups.first() {
        p.push(group_probe(g));
    }
    for (k, &coord) in l.tracked.iter().enumerate() {
        let ci = coord.index();
        let name =
            if k == 0 { "muscle_moment".to_string() } else { format!("{}_muscle_moment", model.coordinates[ci].name) };
        let unit = if units(model, coord).0 == "m" { "N" } else { "N·m" };
        p.push(Probe::new(name, unit, "Joint (muscle) moment", move |c| c.step.muscle_moment[ci]));
    }
    for (d, (coord, _)) in l.devices.iter().enumerate() {
        if coord.is_some() {
            let name = if d == 0 { "device_moment".to_string() } else { format!("device{}_moment", d + 1) };
            p.push(Probe::new(name, "N·m", "Device moment", move |c| c.step.device_moment[d]));
        }
    }
    if l.reaction {
        p.push(Probe::new("joint_reaction_force", "N", "Joint reaction force", |c| c.step.reaction_force_n));
    }
    let mut offset = 0;
    for (_, outputs) in l.devices {
        for o in outputs {
            let k = offset;
            p.push(Probe::new(o.name.clone(), o.unit.clone(), o.title.clone(), move |c| c.step.device_outputs[k]));
            offset += 1;
        }
    }
    p.push(Probe::new("metabolic_rate", "W", "Metabolic rate", |c| c.step.metabolic_rate_w));
    p.push(Probe::new("so_status", "code", "Static-optimisation status", |c| c.step.so_status.code()));
    for g in l.groups.iter().skip(1) {
        p.push(group_probe(g));
    }
    p.push(Probe::new("metabolic_rate_no_basal", "W", "Metabolic rate without basal", |c| c.step.metabolic_muscles_w));
    p.push(Probe::new("saturated_excitations", "count", "Saturated excitations", |c| {
        c.step.saturated_excitations as f64
    }));
    if !l.devices.is_empty() {
        p.push(Probe::new("device_limited", "count", "Limited devices", |c| c.step.limited_devices as f64));
    }
    p
}
