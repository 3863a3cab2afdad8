//! The closed loop of Sambhav et al. 2022 (doi:10.3389/frobt.2022.768841) as composable stages,
//! exactly as paper-platform.md §2 pins it down. One control step from `t_k` to `t_k + h`:
//!
//! 1. measure q, q̇ of the plant at `t_k`;
//! 2. desired accelerations `q̈_des = q̈_ref + kp (q_ref - q) + kv (q̇_ref - q̇)` (eq. 2);
//! 3. inverse dynamics with muscles and cables applying no force (eq. 1);
//! 4. the device controller's moment, turned into cable tensions by the actuator module (eqs. 9-13);
//! 5. the muscle target `τ_m = τ_ID - A` (A = what the cables apply);
//! 6. static optimisation `min Σ a²` with the muscles' force-length-velocity state (eqs. 3-6);
//! 7. activation-dynamics inversion to excitations held over the step (eqs. 7-8);
//! 8. forward dynamics over the step (Runge-Kutta-Merson), muscle states integrated;
//! 9. the per-step analyses (joint reaction, strap forces, metabolic rate) recorded at `t_k`.
//!
//! Each stage is a type with a contract: reference sources ([`TrajectorySource`]), device
//! controllers ([`exo_device::DeviceController`]), the static optimiser and activation
//! inversion of `exo-command`. Everything is preallocated when the loop is built; a step
//! allocates only the recorded row.

use crate::reference::{RefSample, TrajectorySource};
use exo_analysis::joint_reaction::{JointReaction, ReactionScratch, joint_reactions};
use exo_analysis::metabolics::{MetabolicInputs, UmbergerMuscleParams, UmbergerSettings, basal_rate_w, muscle_rates};
use exo_command::activation_inversion::ActivationDynamics;
use exo_command::{SoProblem, SoStatus, StaticOptimizer};
use exo_device::{CableTensions, ControllerInput, DeviceController, Exosuit, strap_forces};
use exo_msk::forward::{EngineSystem, integrator_for};
use exo_msk::ids::{CoordinateId, JointId, MuscleId};
use exo_msk::integrate::{Merson, MersonSettings};
use exo_msk::multibody::{BodyForce, gravity_forces, inverse_dynamics};
use exo_msk::path::apply_path_tension;
use exo_msk::workspace::{
    Workspace, equilibrate_muscles, realize_acceleration, realize_dynamics, realize_position, realize_velocity,
};
use exo_msk::{Model, State};

/// How excitations are obtained from the target activations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActivationInversion {
    /// Exact inversion of first-order activation dynamics over the step (paper-platform §2.7).
    Exact,
    /// One explicit Euler step, `u = a + τ(a, a*)(a* - a)/h`.
    Euler,
}

/// Settings of the loop (defaults = the paper's, pinned by paper-platform.md).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSettings {
    /// Position gain kp, s⁻² (paper: 900).
    pub kp: f64,
    /// Velocity gain kv, s⁻¹ (paper: 60).
    pub kv: f64,
    /// Control step h, s (paper: 1/120).
    pub control_step_s: f64,
    /// Lower activation bound of the optimisation (paper-platform: 0.01, the muscles' minimum).
    pub min_activation: f64,
    /// Upper activation bound (1).
    pub max_activation: f64,
    /// Excitation from target activation.
    pub activation_inversion: ActivationInversion,
    /// Forward-dynamics integrator accuracy (paper-platform: 1e-8).
    pub integrator_accuracy: f64,
    /// Muscles averaged as "flexor activation" (BIClong, BICshort, BRA).
    pub flexor_muscles: Vec<String>,
    /// Muscles averaged as "biceps activation" (BIClong, BICshort).
    pub biceps_muscles: Vec<String>,
    /// Joint whose reaction force is reported (r_elbow).
    pub reaction_joint: String,
    /// Metabolics settings (OpenSim 4.6 defaults).
    pub metabolics: UmbergerSettings,
}

impl Default for LoopSettings {
    fn default() -> Self {
        Self {
            kp: 900.0,
            kv: 60.0,
            control_step_s: 1.0 / 120.0,
            min_activation: 0.01,
            max_activation: 1.0,
            activation_inversion: ActivationInversion::Exact,
            integrator_accuracy: 1e-8,
            flexor_muscles: vec!["BIClong".into(), "BICshort".into(), "BRA".into()],
            biceps_muscles: vec!["BIClong".into(), "BICshort".into()],
            reaction_joint: "r_elbow".into(),
            metabolics: UmbergerSettings::default(),
        }
    }
}

/// Why a loop could not be built or run.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// A setting is out of range.
    #[error("invalid loop setting `{key}`: {message}")]
    Setting {
        /// The setting.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A name does not resolve.
    #[error("{what} `{name}` not found in the model (it has: {available})")]
    UnknownName {
        /// What kind of thing.
        what: &'static str,
        /// The name.
        name: String,
        /// What the model has.
        available: String,
    },
    /// A free coordinate has no reference (the loop would be open).
    #[error("coordinate `{0}` is free but has no reference motion: give it one or lock it")]
    Untracked(String),
    /// The engine failed.
    #[error("engine: {0}")]
    Engine(#[from] exo_msk::workspace::EngineError),
    /// The integrator failed.
    #[error("forward dynamics at t = {t} s: {message}")]
    Integration {
        /// Time, s.
        t: f64,
        /// What happened.
        message: String,
    },
}

/// A reference motion for one coordinate.
pub struct Tracked {
    /// The coordinate.
    pub coordinate: CoordinateId,
    /// Its reference.
    pub reference: Box<dyn TrajectorySource>,
}

/// The recorded samples of one run, in the column order of the study outputs.
#[derive(Clone, Debug, Default)]
pub struct LoopRecord {
    /// Column names.
    pub names: Vec<String>,
    /// Columns.
    pub columns: Vec<Vec<f64>>,
    /// Muscle names, in model order.
    pub muscle_names: Vec<String>,
    /// RMS of q_ref - q over the samples (first tracked coordinate), rad.
    pub tracking_rms_rad: f64,
    /// Max |q_ref - q|, rad.
    pub tracking_max_rad: f64,
    /// Control steps whose optimisation was infeasible or failed.
    pub infeasible_steps: usize,
    /// Worst relative KKT stationarity residual over the optimal steps.
    pub worst_kkt: f64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// Integrator right-hand-side evaluations.
    pub rhs_evaluations: u64,
}

impl LoopRecord {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|i| self.columns[i].as_slice())
    }
}

/// The virtual augmented human: plant, muscle command generator, device and analyses.
pub struct ClosedLoop {
    model: Model,
    settings: LoopSettings,
    tracked: Vec<Tracked>,
    suit: Option<Exosuit>,
    controller: Box<dyn DeviceController>,
    free: Vec<CoordinateId>,
    state: State,
    ws: Workspace,
    integrator: Merson,
    optimizer: StaticOptimizer,
    activation: Vec<ActivationDynamics>,
    metabolic_params: Vec<UmbergerMuscleParams>,
    muscle_mass_kg: Vec<f64>,
    flexors: Vec<MuscleId>,
    biceps: Vec<MuscleId>,
    reaction_joint: JointId,
    // scratch
    controls: Vec<f64>,
    udot: Vec<f64>,
    tau: Vec<f64>,
    zero_mobility: Vec<f64>,
    gravity: Vec<BodyForce>,
    inertial: Vec<BodyForce>,
    applied: Vec<BodyForce>,
    mobility: Vec<f64>,
    reaction_scratch: ReactionScratch,
    reactions: Vec<JointReaction>,
    so_a: Vec<f64>,
    so_b: Vec<f64>,
    so_lower: Vec<f64>,
    so_upper: Vec<f64>,
    so_x: Vec<f64>,
    refs: Vec<RefSample>,
}

/// What one control step decided, at `t_k`.
#[derive(Clone, Copy, Debug, Default)]
struct StepCommand {
    tau_muscle: f64,
    device_moment: f64,
    tensions: (f64, f64),
    so_status: f64,
}

fn names_of<'a>(it: impl Iterator<Item = &'a String>) -> String {
    it.cloned().collect::<Vec<_>>().join(", ")
}

impl ClosedLoop {
    /// Builds the loop. `model` must already carry its locks, loads and (if assisted) the suit's
    /// cables (`Exosuit::install`); every free coordinate needs a reference.
    pub fn new(
        model: Model,
        settings: LoopSettings,
        tracked: Vec<Tracked>,
        suit: Option<Exosuit>,
        controller: Box<dyn DeviceController>,
    ) -> Result<Self, LoopError> {
        let h = settings.control_step_s;
        if !(h > 0.0 && h.is_finite() && h <= 0.1) {
            return Err(LoopError::Setting {
                key: "control_step_s",
                message: format!("expected 0 < h <= 0.1 s, found {h}"),
            });
        }
        if !(settings.integrator_accuracy > 0.0 && settings.integrator_accuracy < 1.0) {
            return Err(LoopError::Setting {
                key: "integrator_accuracy",
                message: format!("expected a value in (0, 1), found {}", settings.integrator_accuracy),
            });
        }
        if !(settings.min_activation >= 0.0
            && settings.min_activation < settings.max_activation
            && settings.max_activation <= 1.0)
        {
            return Err(LoopError::Setting {
                key: "min_activation",
                message: format!(
                    "expected 0 <= min < max <= 1, found [{}, {}]",
                    settings.min_activation, settings.max_activation
                ),
            });
        }
        let free: Vec<CoordinateId> =
            (0..model.nq()).filter(|&c| !model.coordinates[c].locked).map(CoordinateId::from_index).collect();
        for &c in &free {
            if !tracked.iter().any(|t| t.coordinate == c) {
                return Err(LoopError::Untracked(model.coordinates[c.index()].name.clone()));
            }
        }
        let resolve = |list: &[String]| -> Result<Vec<MuscleId>, LoopError> {
            list.iter()
                .map(|n| {
                    model.names.muscle(n).ok_or_else(|| LoopError::UnknownName {
                        what: "muscle",
                        name: n.clone(),
                        available: names_of(model.names.muscles.iter()),
                    })
                })
                .collect()
        };
        let flexors = resolve(&settings.flexor_muscles)?;
        let biceps = resolve(&settings.biceps_muscles)?;
        let reaction_joint = model.names.joint(&settings.reaction_joint).ok_or_else(|| LoopError::UnknownName {
            what: "joint",
            name: settings.reaction_joint.clone(),
            available: names_of(model.names.joints.iter()),
        })?;
        let activation = model
            .muscles
            .iter()
            .map(|m| {
                let p = m.model.params();
                ActivationDynamics {
                    activation_time_constant_s: p.activation_time_constant_s,
                    deactivation_time_constant_s: p.deactivation_time_constant_s,
                    minimum_activation: p.minimum_activation,
                }
            })
            .collect();
        let metabolic_params: Vec<UmbergerMuscleParams> =
            model.muscles.iter().map(|_| UmbergerMuscleParams::default()).collect();
        let muscle_mass_kg = model
            .muscles
            .iter()
            .zip(&metabolic_params)
            .map(|(m, p)| {
                p.muscle_mass_kg(m.model.params().max_isometric_force_n, m.model.params().optimal_fiber_length_m)
            })
            .collect();
        let nq = model.nq();
        let nm = model.n_muscles();
        let nb = model.bodies.len();
        let ws = Workspace::new(&model);
        let integrator = integrator_for(
            &model,
            MersonSettings {
                accuracy: settings.integrator_accuracy,
                initial_step_s: h.min(0.01),
                ..Default::default()
            },
        );
        let state = State::default_for(&model);
        Ok(Self {
            optimizer: StaticOptimizer::new(free.len(), nm),
            activation,
            metabolic_params,
            muscle_mass_kg,
            flexors,
            biceps,
            reaction_joint,
            controls: vec![0.0; model.n_actuators()],
            udot: vec![0.0; nq],
            tau: vec![0.0; nq],
            zero_mobility: vec![0.0; nq],
            gravity: vec![BodyForce::default(); nb],
            inertial: vec![BodyForce::default(); nb],
            applied: vec![BodyForce::default(); nb],
            mobility: vec![0.0; nq],
            reaction_scratch: ReactionScratch::new(&model),
            reactions: vec![JointReaction::default(); model.joints.len()],
            so_a: vec![0.0; free.len() * nm],
            so_b: vec![0.0; free.len()],
            so_lower: vec![settings.min_activation; nm],
            so_upper: vec![settings.max_activation; nm],
            so_x: vec![0.0; nm],
            refs: vec![RefSample::default(); tracked.len()],
            free,
            state,
            ws,
            integrator,
            model,
            settings,
            tracked,
            suit,
            controller,
        })
    }

    /// The model being simulated.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Duration of the run: the first reference's duration, s.
    pub fn duration_s(&self) -> f64 {
        self.tracked.first().map_or(0.0, |t| t.reference.duration_s())
    }

    fn reference_at(&mut self, t: f64) {
        for (i, tr) in self.tracked.iter().enumerate() {
            self.refs[i] = tr.reference.sample(t);
        }
    }

    /// Stages 1-7 at the current state: fills `self.controls` and returns what was decided.
    fn command(&mut self) -> StepCommand {
        let model = &self.model;
        let nq = model.nq();
        let t = self.state.t;
        let h = self.settings.control_step_s;
        // 1. measured state
        realize_position(model, &self.state.y[..nq], &mut self.ws);
        realize_velocity(model, &self.state.y[nq..2 * nq], &mut self.ws);
        // 2. desired accelerations of the tracked coordinates
        self.udot.iter_mut().for_each(|x| *x = 0.0);
        for (i, tr) in self.tracked.iter().enumerate() {
            let c = tr.coordinate.index();
            let r = self.refs[i];
            let (q, qd) = (self.state.y[c], self.state.y[nq + c]);
            self.udot[c] = r.qdd + self.settings.kp * (r.q - q) + self.settings.kv * (r.qd - qd);
        }
        // 3. inverse dynamics, muscles and cables applying no force
        gravity_forces(model, &self.ws.kin, &mut self.gravity);
        inverse_dynamics(
            model,
            &self.ws.kin,
            &self.udot,
            &self.gravity,
            &self.zero_mobility,
            &mut self.inertial,
            &mut self.tau,
        );
        // 4. device: controller moment -> cable tensions (eqs. 9-13)
        let mut tensions = CableTensions::SLACK;
        let mut device = [0.0; 64];
        if let Some(suit) = &self.suit {
            let c = suit.coordinate.index();
            let i = self.tracked.iter().position(|tr| tr.coordinate == suit.coordinate);
            let r = i.map(|i| self.refs[i]).unwrap_or_default();
            let input = ControllerInput::new(t, self.state.y[c], self.state.y[nq + c], r.q, r.qd, r.qdd);
            let cmd = self.controller.command(&input);
            let (tn, _arms) = suit.allocate(model, &self.ws.kin, cmd.moment_n_m);
            tensions = tn;
            // what the cables apply about every coordinate (engine moment arms of the cable paths)
            for (k, &fc) in self.free.iter().enumerate() {
                if k < device.len() {
                    device[k] = tensions.flexor_n * self.ws.moment_arm(model, suit.flexor.path, fc.index())
                        + tensions.extensor_n * self.ws.moment_arm(model, suit.extensor.path, fc.index());
                }
            }
        }
        // muscle force-length-velocity state at t_k
        self.controls.iter_mut().for_each(|x| *x = 0.0);
        realize_dynamics(model, &self.state.y, &self.controls, &mut self.ws);
        // 5-6. static optimisation: Σ_i r_ic F0_i (a_i fl_i fv_i + fp_i) cos α_i = τ_ID,c - A_c
        let nm = model.n_muscles();
        for (k, &fc) in self.free.iter().enumerate() {
            let mut passive = 0.0;
            for (i, m) in model.muscles.iter().enumerate() {
                let ms = &self.ws.muscles[i];
                let f0 = m.model.params().max_isometric_force_n;
                let r = self.ws.moment_arm(model, m.path, fc.index());
                let active = if m.applies_force {
                    r * f0 * ms.active_force_length_multiplier * ms.force_velocity_multiplier * ms.cos_pennation_angle
                } else {
                    0.0
                };
                self.so_a[k * nm + i] = active;
                if m.applies_force {
                    passive += r * ms.passive_fiber_force_n * ms.cos_pennation_angle;
                }
            }
            self.so_b[k] = self.tau[fc.index()] - device.get(k).copied().unwrap_or(0.0) - passive;
        }
        let so_status =
            match SoProblem::new(self.free.len(), nm, &self.so_a, &self.so_b, &self.so_lower, &self.so_upper) {
                Ok(problem) => {
                    let out = self.optimizer.solve(&problem, &mut self.so_x);
                    match out.status {
                        SoStatus::Optimal => crate::results::SO_STATUS_OPTIMAL,
                        SoStatus::Infeasible { .. } => crate::results::SO_STATUS_INFEASIBLE,
                        SoStatus::MaxIterations => crate::results::SO_STATUS_MAX_ITERATIONS,
                        SoStatus::InvalidOutputLength { .. } => crate::results::SO_STATUS_FAILED,
                    }
                }
                Err(_) => {
                    // non-finite state: keep the previous activations, mark the step
                    for (i, _) in model.muscles.iter().enumerate() {
                        self.so_x[i] = self.ws.muscles[i].activation;
                    }
                    crate::results::SO_STATUS_FAILED
                }
            };
        // 7. excitations that carry each activation to its target over the step
        for (i, m) in model.muscles.iter().enumerate() {
            let a0 = self.ws.muscles[i].activation;
            let target = self.so_x[i];
            let dyn_ = &self.activation[i];
            let u = match self.settings.activation_inversion {
                ActivationInversion::Exact => dyn_.invert_exact(a0, target, h),
                ActivationInversion::Euler => dyn_.invert_euler(a0, target, h),
            }
            .map(|c| c.excitation)
            .unwrap_or(target);
            self.controls[m.actuator.index()] = u;
        }
        if let Some(suit) = &self.suit {
            // tensions are N with optimal force 1 N: control = tension
            let _ = suit.write_controls(&tensions, &mut self.controls);
        }
        let tau_muscle = self.free.first().map_or(0.0, |fc| self.tau[fc.index()] - device[0]);
        StepCommand {
            tau_muscle,
            device_moment: device[0],
            tensions: (tensions.flexor_n, tensions.extensor_n),
            so_status,
        }
    }

    /// Sets the initial state: coordinates at the references' start, speeds from them, fibre
    /// lengths at equilibrium and activations from the static optimisation at t = 0
    /// (alternated twice so the fibre state and the activations agree).
    fn initialise(&mut self) -> Result<(), LoopError> {
        self.state = State::default_for(&self.model);
        self.reference_at(0.0);
        let nq = self.model.nq();
        for (i, tr) in self.tracked.iter().enumerate() {
            self.state.y[tr.coordinate.index()] = self.refs[i].q;
            self.state.y[nq + tr.coordinate.index()] = self.refs[i].qd;
        }
        self.controller.reset();
        for _ in 0..2 {
            equilibrate_muscles(&self.model, &mut self.state, &mut self.ws)?;
            self.command();
            for i in 0..self.model.n_muscles() {
                let a = self.so_x[i];
                self.state.set_activation(&self.model, MuscleId::from_index(i), a);
            }
        }
        equilibrate_muscles(&self.model, &mut self.state, &mut self.ws)?;
        self.integrator.invalidate();
        Ok(())
    }

    fn column_names(&self) -> Vec<String> {
        let m = &self.model;
        let c = self.tracked.first().map(|t| m.coordinates[t.coordinate.index()].name.clone()).unwrap_or_default();
        let mut n = vec!["time".to_string(), "q_ref".to_string(), c.clone(), format!("{c}_speed")];
        n.extend(m.muscles.iter().map(|mu| format!("{}_activation", mu.name)));
        n.extend(m.muscles.iter().map(|mu| format!("{}_excitation", mu.name)));
        let extra = [crate::results::BICEPS_ACTIVATION, crate::results::METABOLIC_RATE_NO_BASAL];
        for s in crate::results::TRAILING_COLUMNS.iter().chain(&extra) {
            n.push(s.to_string());
        }
        n
    }

    /// Stage 9 at t_k with the step's controls: analyses, appended to `rec`.
    fn record(&mut self, cmd: &StepCommand, rec: &mut LoopRecord) -> Result<(), LoopError> {
        let model = &self.model;
        let nq = model.nq();
        realize_dynamics(model, &self.state.y, &self.controls, &mut self.ws);
        realize_acceleration(model, &mut self.ws)?;
        // every applied body force: gravity + each path's point forces
        self.applied.copy_from_slice(&self.ws.body_forces);
        self.mobility.iter_mut().for_each(|x| *x = 0.0);
        for p in 0..model.paths.len() {
            let t = self.ws.path_tension_n[p];
            if t != 0.0 {
                let id = exo_msk::ids::PathId::from_index(p);
                apply_path_tension(
                    model,
                    id,
                    &self.ws.paths[p],
                    &self.ws.kin,
                    t,
                    &mut self.applied,
                    &mut self.mobility,
                );
            }
        }
        joint_reactions(
            model,
            &self.ws.kin,
            &self.ws.udot,
            &self.applied,
            &mut self.reaction_scratch,
            &mut self.reactions,
        );
        let reaction = self.reactions[self.reaction_joint.index()].force_in_ground_n.norm();
        // metabolics (Umberger 2010 as OpenSim 4.6)
        let mut muscles_w = 0.0;
        for (i, m) in model.muscles.iter().enumerate() {
            let ms = &self.ws.muscles[i];
            let p = m.model.params();
            let inputs = MetabolicInputs {
                excitation: self.controls[m.actuator.index()],
                activation: ms.activation,
                active_fiber_force_n: ms.active_fiber_force_n,
                normalized_fiber_length: ms.normalized_fiber_length,
                fiber_velocity_m_per_s: ms.fiber_velocity_m_per_s,
                optimal_fiber_length_m: p.optimal_fiber_length_m,
                active_force_length_multiplier: ms.active_force_length_multiplier,
                max_contraction_velocity: p.max_contraction_velocity,
            };
            muscles_w +=
                muscle_rates(&self.settings.metabolics, &self.metabolic_params[i], self.muscle_mass_kg[i], &inputs)
                    .total_w;
        }
        let basal = basal_rate_w(&self.settings.metabolics, model.total_mass_kg());
        let (normal, shear) = match &self.suit {
            Some(suit) => {
                let t = CableTensions { flexor_n: cmd.tensions.0, extensor_n: cmd.tensions.1, ..CableTensions::SLACK };
                let s = strap_forces(&self.ws.kin, suit, &t);
                (s.normal_n, s.shear_n)
            }
            None => (0.0, 0.0),
        };
        let mean = |ids: &[MuscleId]| -> f64 {
            if ids.is_empty() {
                0.0
            } else {
                ids.iter().map(|m| self.ws.muscles[m.index()].activation).sum::<f64>() / ids.len() as f64
            }
        };
        let c = self.tracked.first().map_or(0, |t| t.coordinate.index());
        let mut row = Vec::with_capacity(rec.names.len());
        row.push(self.state.t);
        row.push(self.refs.first().map_or(0.0, |r| r.q));
        row.push(self.state.y[c]);
        row.push(self.state.y[nq + c]);
        row.extend(self.ws.muscles.iter().map(|m| m.activation));
        row.extend(model.muscles.iter().map(|m| self.controls[m.actuator.index()]));
        row.push(mean(&self.flexors));
        row.push(cmd.tau_muscle);
        row.push(cmd.device_moment);
        row.push(reaction);
        row.push(cmd.tensions.0);
        row.push(cmd.tensions.1);
        row.push(normal);
        row.push(shear);
        row.push(basal + muscles_w);
        row.push(cmd.so_status);
        row.push(mean(&self.biceps));
        row.push(muscles_w);
        for (col, v) in rec.columns.iter_mut().zip(row) {
            col.push(v);
        }
        Ok(())
    }

    /// Runs the loop over the references' duration and returns the record.
    pub fn run(&mut self) -> Result<LoopRecord, LoopError> {
        let start = std::time::Instant::now();
        self.initialise()?;
        let names = self.column_names();
        let h = self.settings.control_step_s;
        let n_steps = (self.duration_s() / h - 1e-9).ceil().max(0.0) as usize;
        let mut rec = LoopRecord {
            columns: vec![Vec::with_capacity(n_steps + 1); names.len()],
            names,
            muscle_names: self.model.names.muscles.clone(),
            ..Default::default()
        };
        let (mut se, mut emax, mut n) = (0.0, 0.0f64, 0usize);
        let rhs0 = self.integrator.stats.rhs_evaluations;
        for k in 0..=n_steps {
            let t_k = (k as f64 * h).min(self.duration_s());
            self.state.t = t_k;
            self.reference_at(t_k);
            let cmd = self.command();
            if cmd.so_status != crate::results::SO_STATUS_OPTIMAL {
                rec.infeasible_steps += 1;
            } else if let Some(kkt) = self.last_kkt() {
                rec.worst_kkt = rec.worst_kkt.max(kkt.max_stationarity_relative).max(kkt.max_primal_residual_relative);
            }
            self.record(&cmd, &mut rec)?;
            if let Some(tr) = self.tracked.first() {
                let e = self.refs[0].q - self.state.y[tr.coordinate.index()];
                se += e * e;
                emax = emax.max(e.abs());
                n += 1;
            }
            if k == n_steps {
                break;
            }
            // 8. forward dynamics over the step with the controls held
            let t_next = ((k + 1) as f64 * h).min(self.duration_s());
            self.integrator.invalidate();
            let mut sys = EngineSystem { model: &self.model, ws: &mut self.ws, controls: &self.controls };
            let mut t = self.state.t;
            self.integrator
                .advance_to(&mut sys, &mut t, &mut self.state.y, t_next)
                .map_err(|e| LoopError::Integration { t, message: e.to_string() })?;
            self.state.t = t_next;
        }
        rec.tracking_rms_rad = if n > 0 { (se / n as f64).sqrt() } else { 0.0 };
        rec.tracking_max_rad = emax;
        rec.rhs_evaluations = self.integrator.stats.rhs_evaluations - rhs0;
        rec.wall_s = start.elapsed().as_secs_f64();
        Ok(rec)
    }

    /// The KKT report of the last optimisation.
    pub fn last_kkt(&self) -> Option<exo_command::KktReport> {
        let nm = self.model.n_muscles();
        SoProblem::new(self.free.len(), nm, &self.so_a, &self.so_b, &self.so_lower, &self.so_upper)
            .ok()
            .map(|p| exo_command::kkt_report(&p, &self.so_x, self.optimizer.lambda()))
    }
}
