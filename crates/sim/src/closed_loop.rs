//! The closed loop of Sambhav et al. 2022 (doi:10.3389/frobt.2022.768841), generalised to any
//! model, any set of tracked coordinates and any number of devices, as composable stages exactly
//! as paper-platform.md §2 pins them down. One control step from `t_k` to `t_k + h`:
//!
//! 1. measure q, q̇ of the plant at `t_k`;
//! 2. desired accelerations of the tracked coordinates `q̈_des = q̈_ref + kp (q_ref - q) + kv (q̇_ref - q̇)`
//!    (eq. 2, per-coordinate gains);
//! 3. each device decides its step ([`exo_device::Device`]: the paper's suit turns its controller's
//!    moment into cable tensions, eqs. 9-13) and reports the generalised force A it applies;
//! 4. static optimisation `min Σ a²` of the muscles for `τ_m = τ_ID - A` at their current
//!    force-length-velocity state (eqs. 1, 3-6), assembled by [`exo_command::SoAssembly`] (the same
//!    assembly as OpenSim's Static Optimization tool, with the devices' actuators left out);
//! 5. activation-dynamics inversion to excitations held over the step (eqs. 7-8);
//! 6. the per-step analyses at `t_k` with the step's controls (joint reaction, metabolic rate) and
//!    the probes recorded;
//! 7. forward dynamics over the step (Runge-Kutta-Merson), muscle states integrated.
//!
//! [`ClosedLoop::step`] runs one control step and returns its [`StepRecord`]; between steps a caller
//! can read and change the state ([`ClosedLoop::state_mut`]). [`ClosedLoop::run`] is a loop over
//! `step`. Every buffer is sized when the loop is built or reset: a step allocates nothing (the
//! result's columns are reserved for the whole run), unless a user's controller or probe does.
//!
//! Numerical outcomes are recorded, never masked: each step's static-optimisation status
//! ([`SoStepStatus`]) and excitation saturation go into the record and the run summary; a
//! non-finite intermediate stops the run with the time, stage and quantity.

use crate::probe::{MuscleGroup, Probe, ProbeContext, ProbeLayout, standard_probes};
use crate::reference::{RefSample, TrajectorySource};
use crate::results::{Column, ResultsError, RunResult, TrackingError};
use exo_analysis::joint_reaction::{JointReaction, ReactionScratch, joint_reactions};
use exo_analysis::metabolics::{MetabolicInputs, UmbergerMuscleParams, UmbergerSettings, basal_rate_w, muscle_rates};
use exo_command::activation_inversion::{ActivationDynamics, ExcitationSaturation};
use exo_command::so_problem::{SoAssembly, SoVariableKind};
use exo_command::{SoStatus, StaticOptimizer, kkt_maxima};
use exo_device::{Device, DeviceContext, DeviceStatus};
use exo_msk::forward::{EngineSystem, integrator_for};
use exo_msk::ids::{ActuatorId, CoordinateId, JointId, MuscleId, PathId};
use exo_msk::integrate::{Merson, MersonSettings};
use exo_msk::multibody::BodyForce;
use exo_msk::path::apply_path_tension;
use exo_msk::workspace::{
    Workspace, equilibrate_muscles, realize_acceleration, realize_dynamics, realize_position, realize_velocity,
};
use exo_msk::{Model, State};

/// How excitations are obtained from the target activations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActivationInversion {
    /// Exact inversion of first-order activation dynamics over the step (paper-platform §2.7).
    Exact,
    /// One explicit Euler step, `u = a + τ(a, a*)(a* - a)/h`.
    Euler,
}

/// Settings of the loop (defaults = the paper's, pinned by paper-platform.md).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSettings {
    /// Default position gain kp of a tracked coordinate, s⁻² (paper: 900).
    pub kp: f64,
    /// Default velocity gain kv, s⁻¹ (paper: 60).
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
    /// Duration of the run, s; `None` = the longest reference's.
    pub duration_s: Option<f64>,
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
            duration_s: None,
            metabolics: UmbergerSettings::default(),
        }
    }
}

impl LoopSettings {
    /// The one check of the loop's settings (the scenario reader and the CLI call it too): the
    /// offending key and what is allowed.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let h = self.control_step_s;
        if !(h > 0.0 && h.is_finite() && h <= 0.1) {
            return Err(("control_step_s", format!("expected 0 < h <= 0.1 s, found {h}")));
        }
        for (key, v) in [("kp", self.kp), ("kv", self.kv)] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err((key, format!("expected a gain >= 0, found {v}")));
            }
        }
        if !(self.min_activation >= 0.0 && self.min_activation < self.max_activation && self.max_activation <= 1.0) {
            return Err((
                "min_activation",
                format!("expected 0 <= min < max <= 1, found [{}, {}]", self.min_activation, self.max_activation),
            ));
        }
        if !(self.integrator_accuracy > 0.0 && self.integrator_accuracy < 1.0) {
            return Err((
                "integrator_accuracy",
                format!("expected a value in (0, 1), found {}", self.integrator_accuracy),
            ));
        }
        if let Some(d) = self.duration_s {
            if !(d > 0.0 && d.is_finite()) {
                return Err(("duration_s", format!("expected a time > 0 s, found {d}")));
            }
        }
        Ok(())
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
    /// A free coordinate has no reference (the loop would be open).
    #[error("coordinate `{0}` is free but has no reference motion: give it one or lock it")]
    Untracked(String),
    /// A coordinate is given two references, or a locked one is tracked.
    #[error("coordinate `{coordinate}`: {message}")]
    Tracking {
        /// The coordinate.
        coordinate: String,
        /// What is wrong.
        message: String,
    },
    /// The engine failed.
    #[error("engine at t = {t} s: {source}")]
    Engine {
        /// Time, s.
        t: f64,
        /// The engine's error.
        source: exo_msk::workspace::EngineError,
    },
    /// The integrator failed.
    #[error("forward dynamics at t = {t} s: {message}")]
    Integration {
        /// Time, s.
        t: f64,
        /// What happened.
        message: String,
    },
    /// A device failed.
    #[error("device `{device}` at t = {t} s: {message}")]
    Device {
        /// The device's name.
        device: String,
        /// Time, s.
        t: f64,
        /// What happened.
        message: String,
    },
    /// A non-finite intermediate.
    #[error("{stage} at t = {t} s: {quantity} is not finite")]
    NonFinite {
        /// Time, s.
        t: f64,
        /// The stage of the step.
        stage: &'static str,
        /// The quantity.
        quantity: String,
    },
    /// A row could not be recorded.
    #[error(transparent)]
    Results(#[from] ResultsError),
    /// `step` was called before `reset` or after the last sample.
    #[error("{0}")]
    Sequence(&'static str),
}

/// A reference motion for one coordinate, with its feedback gains.
pub struct Tracked {
    /// The coordinate.
    pub coordinate: CoordinateId,
    /// Its reference.
    pub reference: Box<dyn TrajectorySource>,
    /// Position gain kp, s⁻².
    pub kp: f64,
    /// Velocity gain kv, s⁻¹.
    pub kv: f64,
}

impl Tracked {
    /// A track with the loop's default gains.
    pub fn new(coordinate: CoordinateId, reference: Box<dyn TrajectorySource>, settings: &LoopSettings) -> Self {
        Self { coordinate, reference, kp: settings.kp, kv: settings.kv }
    }
}

/// Numerical outcome of one step's static optimisation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum SoStepStatus {
    /// KKT conditions hold to the tolerance.
    #[default]
    Optimal,
    /// The target was out of reach: activations saturated, the residual is left over.
    Infeasible {
        /// Largest absolute residual over the equations, N m (or N).
        max_residual: f64,
    },
    /// The solver stopped at its iteration limit (best point kept).
    MaxIterations,
    /// The solver could not run (an output length mismatch).
    Failed,
}

impl SoStepStatus {
    /// The `so_status` column code: 0 optimal, 1 infeasible, 2 iteration limit, 3 failed.
    pub fn code(&self) -> f64 {
        match self {
            SoStepStatus::Optimal => 0.0,
            SoStepStatus::Infeasible { .. } => 1.0,
            SoStepStatus::MaxIterations => 2.0,
            SoStepStatus::Failed => 3.0,
        }
    }

    /// The name of an `so_status` code.
    pub fn name_of(code: f64) -> &'static str {
        match code as i64 {
            0 => "optimal",
            1 => "infeasible",
            2 => "max_iterations",
            _ => "failed",
        }
    }
}

/// What one control step decided at `t_k`, and the analyses at `t_k` (preallocated, updated in place).
#[derive(Clone, Debug, Default)]
pub struct StepRecord {
    /// Sample index k.
    pub k: usize,
    /// Sample time t_k, s.
    pub t_s: f64,
    /// Reference of each tracked coordinate at t_k, in track order.
    pub references: Vec<RefSample>,
    /// Desired accelerations by coordinate index (0 for untracked ones).
    pub desired_udot: Vec<f64>,
    /// Generalised force the devices apply, by coordinate index (N m or N).
    pub device_force: Vec<f64>,
    /// Each device's moment about its coordinate (0 for a device without one), N m.
    pub device_moment: Vec<f64>,
    /// The devices' reported values, device after device, in their `outputs()` order.
    pub device_outputs: Vec<f64>,
    /// Number of devices that could not apply what their controller asked this step.
    pub limited_devices: usize,
    /// τ_ID - A by coordinate index: the generalised force the muscles must supply (N m or N).
    pub muscle_moment: Vec<f64>,
    /// The static optimisation's outcome.
    pub so_status: SoStepStatus,
    /// Relative KKT residual of an optimal step (max of stationarity and primal), else NaN.
    pub kkt_relative: f64,
    /// Target activation of each muscle (model order).
    pub activation_target: Vec<f64>,
    /// Excitation saturation of each muscle.
    pub saturation: Vec<ExcitationSaturation>,
    /// Number of muscles whose excitation saturated this step.
    pub saturated_excitations: usize,
    /// Magnitude of the reaction joint's force on its child body, N (0 without a reaction joint).
    pub reaction_force_n: f64,
    /// Whole-model metabolic rate, basal included, W.
    pub metabolic_rate_w: f64,
    /// The muscles' part of it (no basal), W.
    pub metabolic_muscles_w: f64,
}

/// The virtual augmented human: plant, muscle command generator, devices and analyses.
pub struct ClosedLoop {
    name: String,
    model: Model,
    settings: LoopSettings,
    tracked: Vec<Tracked>,
    devices: Vec<Box<dyn Device>>,
    groups: Vec<MuscleGroup>,
    reaction_joint: Option<JointId>,
    extra_probes: Vec<Probe>,
    probes: Vec<Probe>,
    state: State,
    ws: Workspace,
    integrator: Merson,
    so: SoAssembly,
    optimizer: StaticOptimizer,
    activation: Vec<ActivationDynamics>,
    metabolic_params: Vec<UmbergerMuscleParams>,
    muscle_mass_kg: Vec<f64>,
    device_output_offsets: Vec<usize>,
    // per step
    record: StepRecord,
    result: Option<RunResult>,
    next_k: usize,
    n_steps: usize,
    started: Option<std::time::Instant>,
    rhs0: u64,
    tracking_sq: Vec<f64>,
    tracking_max: Vec<f64>,
    // scratch
    controls: Vec<f64>,
    so_x: Vec<f64>,
    device_gf: Vec<f64>,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    qdd_ref: Vec<f64>,
    applied: Vec<BodyForce>,
    mobility: Vec<f64>,
    reaction_scratch: ReactionScratch,
    reactions: Vec<JointReaction>,
    row: Vec<f64>,
}

impl ClosedLoop {
    /// Builds the loop. `model` must already carry its locks, loads and the devices' actuators
    /// (e.g. [`exo_device::Exosuit::install`]); every free coordinate needs exactly one track.
    pub fn new(
        model: Model,
        settings: LoopSettings,
        tracked: Vec<Tracked>,
        devices: Vec<Box<dyn Device>>,
    ) -> Result<Self, LoopError> {
        settings.validate().map_err(|(key, message)| LoopError::Setting { key, message })?;
        let cname = |c: CoordinateId| model.coordinates[c.index()].name.clone();
        for (i, t) in tracked.iter().enumerate() {
            if t.coordinate.index() >= model.nq() {
                return Err(LoopError::Setting { key: "tracked", message: "coordinate id out of range".into() });
            }
            if model.coordinates[t.coordinate.index()].locked {
                return Err(LoopError::Tracking {
                    coordinate: cname(t.coordinate),
                    message: "is locked, so it cannot track a reference: unlock it or drop its track".into(),
                });
            }
            if tracked[..i].iter().any(|o| o.coordinate == t.coordinate) {
                return Err(LoopError::Tracking {
                    coordinate: cname(t.coordinate),
                    message: "is tracked twice".into(),
                });
            }
            for (key, v) in [("kp", t.kp), ("kv", t.kv)] {
                if !(v >= 0.0 && v.is_finite()) {
                    return Err(LoopError::Tracking {
                        coordinate: cname(t.coordinate),
                        message: format!("gain {key}: expected a finite value >= 0, found {v}"),
                    });
                }
            }
        }
        for c in (0..model.nq()).map(CoordinateId::from_index) {
            if !model.coordinates[c.index()].locked && !tracked.iter().any(|t| t.coordinate == c) {
                return Err(LoopError::Untracked(cname(c)));
            }
        }
        let device_actuators: Vec<ActuatorId> = devices.iter().flat_map(|d| d.actuators()).collect();
        let so = SoAssembly::with_actuators(&model, &[], 2.0, &|a| !device_actuators.contains(&a))
            .map_err(|e| LoopError::Setting { key: "static_optimization", message: e.to_string() })?;
        let mut so = so;
        for j in 0..so.n_var() {
            if matches!(so.variables()[j].kind, SoVariableKind::Muscle(_)) {
                so.set_bounds(j, settings.min_activation, settings.max_activation)
                    .map_err(|e| LoopError::Setting { key: "min_activation", message: e.to_string() })?;
            }
        }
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
        let mut device_output_offsets = Vec::with_capacity(devices.len());
        let mut n_out = 0;
        for d in &devices {
            device_output_offsets.push(n_out);
            n_out += d.outputs().len();
        }
        let (nq, nm, nb) = (model.nq(), model.n_muscles(), model.bodies.len());
        let integrator = Self::integrator(&model, &settings);
        let record = StepRecord {
            references: vec![RefSample::default(); tracked.len()],
            desired_udot: vec![0.0; nq],
            device_force: vec![0.0; nq],
            device_moment: vec![0.0; devices.len()],
            device_outputs: vec![0.0; n_out],
            muscle_moment: vec![0.0; nq],
            activation_target: vec![0.0; nm],
            saturation: vec![ExcitationSaturation::None; nm],
            ..Default::default()
        };
        let reaction_joint = tracked.first().map(|t| model.coordinates[t.coordinate.index()].joint);
        Ok(Self {
            name: model.name.clone(),
            optimizer: StaticOptimizer::new(so.n_eq(), so.n_var()),
            so_x: vec![0.0; so.n_var()],
            so,
            activation,
            metabolic_params,
            muscle_mass_kg,
            device_output_offsets,
            record,
            result: None,
            next_k: 0,
            n_steps: 0,
            started: None,
            rhs0: 0,
            tracking_sq: vec![0.0; tracked.len()],
            tracking_max: vec![0.0; tracked.len()],
            controls: vec![0.0; model.n_actuators()],
            device_gf: vec![0.0; nq],
            q_ref: vec![0.0; nq],
            qd_ref: vec![0.0; nq],
            qdd_ref: vec![0.0; nq],
            applied: vec![BodyForce::default(); nb],
            mobility: vec![0.0; nq],
            reaction_scratch: ReactionScratch::new(&model),
            reactions: vec![JointReaction::default(); model.joints.len()],
            row: Vec::new(),
            state: State::default_for(&model),
            ws: Workspace::new(&model),
            integrator,
            groups: Vec::new(),
            reaction_joint,
            extra_probes: Vec::new(),
            probes: Vec::new(),
            model,
            settings,
            tracked,
            devices,
        })
    }

    fn integrator(model: &Model, settings: &LoopSettings) -> Merson {
        let accuracy = settings.integrator_accuracy;
        integrator_for(
            model,
            MersonSettings { accuracy, initial_step_s: settings.control_step_s.min(0.01), ..Default::default() },
        )
    }

    /// Names the run (the result's name; default: the model's name).
    pub fn with_name(mut self, name: &str) -> Self {
        self.name = name.to_string();
        self
    }

    /// Records the mean activation of these muscle groups (`<name>_activation`).
    pub fn with_groups(mut self, groups: Vec<MuscleGroup>) -> Self {
        self.groups = groups;
        self
    }

    /// The joint whose reaction force is recorded (`joint_reaction_force`); default: the joint of
    /// the first tracked coordinate; `None` records none.
    pub fn with_reaction_joint(mut self, joint: Option<JointId>) -> Self {
        self.reaction_joint = joint;
        self
    }

    /// Records one more probe (after the standard ones).
    pub fn with_probe(mut self, probe: Probe) -> Self {
        self.extra_probes.push(probe);
        self
    }

    /// The model being simulated.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The loop's settings.
    pub fn settings(&self) -> &LoopSettings {
        &self.settings
    }

    /// The current state (at the next sample time between steps).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The state, for a caller that intervenes between steps (a perturbation, a reset of a
    /// coordinate); the next step measures it.
    pub fn state_mut(&mut self) -> &mut State {
        self.integrator.invalidate();
        &mut self.state
    }

    /// The probes recorded (after [`ClosedLoop::reset`]).
    pub fn probes(&self) -> &[Probe] {
        &self.probes
    }

    /// Duration of the run, s: the setting, else the longest reference's.
    pub fn duration_s(&self) -> f64 {
        self.settings
            .duration_s
            .unwrap_or_else(|| self.tracked.iter().map(|t| t.reference.duration_s()).fold(0.0, f64::max))
    }

    /// Number of samples of a run: ⌈T/h⌉ + 1.
    pub fn n_samples(&self) -> usize {
        self.n_steps_for() + 1
    }

    fn n_steps_for(&self) -> usize {
        (self.duration_s() / self.settings.control_step_s - 1e-9).ceil().max(0.0) as usize
    }

    /// True when every sample of the run has been recorded.
    pub fn is_done(&self) -> bool {
        self.result.is_some() && self.next_k > self.n_steps
    }

    /// The result recorded so far (after [`ClosedLoop::reset`]).
    pub fn result(&self) -> Option<&RunResult> {
        self.result.as_ref()
    }

    /// Takes the result out of the loop (a new [`ClosedLoop::reset`] starts another).
    pub fn take_result(&mut self) -> Option<RunResult> {
        self.result.take()
    }

    /// The static-optimisation assembly of the last command (the same [`SoAssembly`] OpenSim's
    /// Static Optimization tool uses, with the devices' actuators left out).
    pub fn static_optimization(&self) -> &SoAssembly {
        &self.so
    }

    /// The last step's record.
    pub fn last_step(&self) -> &StepRecord {
        &self.record
    }

    fn references_at(&mut self, t: f64) {
        let nq = self.model.nq();
        for c in 0..nq {
            self.q_ref[c] = self.state.y[c];
            self.qd_ref[c] = 0.0;
            self.qdd_ref[c] = 0.0;
        }
        for (i, tr) in self.tracked.iter_mut().enumerate() {
            let r = tr.reference.sample(t);
            self.record.references[i] = r;
            let c = tr.coordinate.index();
            self.q_ref[c] = r.q;
            self.qd_ref[c] = r.qd;
            self.qdd_ref[c] = r.qdd;
        }
    }

    /// Stages 1-5 at the current state and references: fills `controls` and the record.
    fn command(&mut self) -> Result<(), LoopError> {
        let model = &self.model;
        let nq = model.nq();
        let t = self.state.t;
        let h = self.settings.control_step_s;
        // 1. measured state
        realize_position(model, &self.state.y[..nq], &mut self.ws);
        realize_velocity(model, &self.state.y[nq..2 * nq], &mut self.ws);
        // 2. desired accelerations of the tracked coordinates
        self.record.desired_udot.iter_mut().for_each(|x| *x = 0.0);
        for (i, tr) in self.tracked.iter().enumerate() {
            let c = tr.coordinate.index();
            let r = self.record.references[i];
            let (q, qd) = (self.state.y[c], self.state.y[nq + c]);
            self.record.desired_udot[c] = r.qdd + tr.kp * (r.q - q) + tr.kv * (r.qd - qd);
        }
        // the muscles' force-length-velocity state at t_k (independent of the controls)
        self.controls.iter_mut().for_each(|x| *x = 0.0);
        realize_dynamics(model, &self.state.y, &self.controls, &mut self.ws);
        // 3. devices: controls of their actuators and the generalised force they apply
        self.record.device_force.iter_mut().for_each(|x| *x = 0.0);
        self.record.limited_devices = 0;
        for (d, dev) in self.devices.iter_mut().enumerate() {
            self.device_gf.iter_mut().for_each(|x| *x = 0.0);
            let ctx = DeviceContext {
                model,
                ws: &self.ws,
                t_s: t,
                q: &self.state.y[..nq],
                u: &self.state.y[nq..2 * nq],
                q_ref: &self.q_ref,
                qd_ref: &self.qd_ref,
                qdd_ref: &self.qdd_ref,
            };
            let off = self.device_output_offsets[d];
            let n_out = self.device_output_offsets.get(d + 1).copied().unwrap_or(self.record.device_outputs.len());
            let status = dev
                .command(&ctx, &mut self.controls, &mut self.device_gf, &mut self.record.device_outputs[off..n_out])
                .map_err(|e| LoopError::Device { device: dev.name().to_string(), t, message: e.to_string() })?;
            if status == DeviceStatus::Limited {
                self.record.limited_devices += 1;
            }
            self.record.device_moment[d] = dev.coordinate().map_or(0.0, |c| self.device_gf[c.index()]);
            for (a, b) in self.record.device_force.iter_mut().zip(&self.device_gf) {
                *a += b;
            }
        }
        if let Some(j) = self.record.device_force.iter().position(|x| !x.is_finite()) {
            return Err(LoopError::NonFinite {
                t,
                stage: "devices",
                quantity: format!("the generalised force about `{}`", model.coordinates[j].name),
            });
        }
        // 4. static optimisation at the muscles' force-length-velocity state at t_k
        self.so
            .assemble_muscle_state(model, &self.ws, &self.record.desired_udot, Some(&self.record.device_force))
            .map_err(|e| LoopError::Setting { key: "static_optimization", message: e.to_string() })?;
        let tau = self.so.inverse_dynamics_forces();
        for ((m, t), d) in self.record.muscle_moment.iter_mut().zip(tau).zip(&self.record.device_force) {
            *m = t - d;
        }
        let problem = self.so.problem().map_err(|e| LoopError::NonFinite {
            t,
            stage: "static optimisation",
            quantity: format!("the problem ({e})"),
        })?;
        let out = self.optimizer.solve(&problem, &mut self.so_x);
        self.record.so_status = match out.status {
            SoStatus::Optimal => SoStepStatus::Optimal,
            SoStatus::Infeasible { max_residual } => SoStepStatus::Infeasible { max_residual },
            SoStatus::MaxIterations => SoStepStatus::MaxIterations,
            SoStatus::InvalidOutputLength { .. } => SoStepStatus::Failed,
        };
        self.record.kkt_relative = if self.record.so_status == SoStepStatus::Optimal {
            let k = kkt_maxima(&problem, &self.so_x, self.optimizer.lambda());
            k.max_stationarity_relative.max(k.max_primal_residual_relative)
        } else {
            f64::NAN
        };
        // 5. excitations that carry each activation to its target over the step
        self.record.activation_target.iter_mut().for_each(|a| *a = self.settings.min_activation);
        for (j, v) in self.so.variables().iter().enumerate() {
            match v.kind {
                SoVariableKind::Muscle(m) => self.record.activation_target[m.index()] = self.so_x[j],
                _ => {
                    if let Some(a) = v.actuator {
                        self.controls[a.index()] = self.so_x[j];
                    }
                }
            }
        }
        self.record.saturated_excitations = 0;
        for (i, m) in model.muscles.iter().enumerate() {
            let a0 = self.ws.muscles[i].activation;
            let target = self.record.activation_target[i];
            let dynamics = &self.activation[i];
            let cmd = match self.settings.activation_inversion {
                ActivationInversion::Exact => dynamics.invert_exact(a0, target, h),
                ActivationInversion::Euler => dynamics.invert_euler(a0, target, h),
            }
            .map_err(|e| LoopError::NonFinite {
                t,
                stage: "activation inversion",
                quantity: format!("muscle `{}` ({e})", m.name),
            })?;
            self.record.saturation[i] = cmd.saturation;
            if cmd.saturation != ExcitationSaturation::None {
                self.record.saturated_excitations += 1;
            }
            self.controls[m.actuator.index()] = cmd.excitation;
        }
        Ok(())
    }

    /// Stage 6 at t_k with the step's controls: the analyses into the record.
    fn analyse(&mut self) -> Result<(), LoopError> {
        let model = &self.model;
        let t = self.state.t;
        realize_dynamics(model, &self.state.y, &self.controls, &mut self.ws);
        realize_acceleration(model, &mut self.ws).map_err(|source| LoopError::Engine { t, source })?;
        if let Some(joint) = self.reaction_joint {
            // every applied body force: gravity + each path's point forces
            self.applied.copy_from_slice(&self.ws.body_forces);
            self.mobility.iter_mut().for_each(|x| *x = 0.0);
            for p in 0..model.paths.len() {
                let tension = self.ws.path_tension_n[p];
                if tension != 0.0 {
                    apply_path_tension(
                        model,
                        PathId::from_index(p),
                        &self.ws.paths[p],
                        &self.ws.kin,
                        tension,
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
            self.record.reaction_force_n = self.reactions[joint.index()].force_in_ground_n.norm();
        }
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
        self.record.metabolic_rate_w = basal + muscles_w;
        self.record.metabolic_muscles_w = muscles_w;
        Ok(())
    }

    /// Sets the initial state and starts a new result: coordinates at the references' start,
    /// speeds from them, fibre lengths at equilibrium and activations from the static optimisation
    /// at t = 0 (alternated twice so the fibre state and the activations agree).
    pub fn reset(&mut self) -> Result<(), LoopError> {
        // a run starts from scratch: no step size or cache carried over from a previous run
        self.integrator = Self::integrator(&self.model, &self.settings);
        self.ws = Workspace::new(&self.model);
        self.state = State::default_for(&self.model);
        for tr in &mut self.tracked {
            tr.reference.reset();
        }
        for d in &mut self.devices {
            d.reset();
        }
        self.references_at(0.0);
        let nq = self.model.nq();
        for (i, tr) in self.tracked.iter().enumerate() {
            self.state.y[tr.coordinate.index()] = self.record.references[i].q;
            self.state.y[nq + tr.coordinate.index()] = self.record.references[i].qd;
        }
        let t0 = self.state.t;
        for _ in 0..2 {
            equilibrate_muscles(&self.model, &mut self.state, &mut self.ws)
                .map_err(|source| LoopError::Engine { t: t0, source })?;
            self.command()?;
            for i in 0..self.model.n_muscles() {
                let a = self.record.activation_target[i];
                self.state.set_activation(&self.model, MuscleId::from_index(i), a);
            }
        }
        equilibrate_muscles(&self.model, &mut self.state, &mut self.ws)
            .map_err(|source| LoopError::Engine { t: t0, source })?;
        self.integrator.invalidate();
        // the probes and the result
        let tracked: Vec<CoordinateId> = self.tracked.iter().map(|t| t.coordinate).collect();
        let devices: Vec<_> = self.devices.iter().map(|d| (d.coordinate(), d.outputs())).collect();
        let layout = ProbeLayout {
            model: &self.model,
            tracked: &tracked,
            groups: &self.groups,
            devices: &devices,
            reaction: self.reaction_joint.is_some(),
        };
        self.probes = standard_probes(&layout);
        self.probes.append(&mut self.extra_probes);
        let columns = self
            .probes
            .iter()
            .map(|p| Column { name: p.name.clone(), unit: p.unit.clone(), title: p.title.clone() })
            .collect();
        self.n_steps = self.n_steps_for();
        let mut result = RunResult::new(&self.name, columns, self.n_steps + 1)?;
        result.summary.tracking = tracked
            .iter()
            .map(|c| TrackingError { coordinate: self.model.coordinates[c.index()].name.clone(), rms: 0.0, max: 0.0 })
            .collect();
        self.result = Some(result);
        self.row = vec![0.0; self.probes.len()];
        self.tracking_sq.iter_mut().for_each(|x| *x = 0.0);
        self.tracking_max.iter_mut().for_each(|x| *x = 0.0);
        self.next_k = 0;
        self.rhs0 = self.integrator.stats.rhs_evaluations;
        self.started = Some(std::time::Instant::now());
        Ok(())
    }

    /// One control step: the command at the next sample time t_k, the analyses and probes
    /// recorded at t_k, then forward dynamics to t_{k+1} (none after the last sample). Returns
    /// the step's record.
    pub fn step(&mut self) -> Result<&StepRecord, LoopError> {
        if self.result.is_none() {
            return Err(LoopError::Sequence("step before reset: call reset() first"));
        }
        if self.next_k > self.n_steps {
            return Err(LoopError::Sequence("the run is complete: call reset() to start another"));
        }
        let k = self.next_k;
        let h = self.settings.control_step_s;
        let duration = self.duration_s();
        let t_k = (k as f64 * h).min(duration);
        self.state.t = t_k;
        self.record.k = k;
        self.record.t_s = t_k;
        self.references_at(t_k);
        self.command()?;
        self.analyse()?;
        self.record_row()?;
        self.next_k += 1;
        if k < self.n_steps {
            // 7. forward dynamics over the step with the controls held
            let t_next = ((k + 1) as f64 * h).min(duration);
            self.integrator.invalidate();
            let mut sys = EngineSystem { model: &self.model, ws: &mut self.ws, controls: &self.controls };
            let mut t = self.state.t;
            self.integrator
                .advance_to(&mut sys, &mut t, &mut self.state.y, t_next)
                .map_err(|e| LoopError::Integration { t, message: e.to_string() })?;
            self.state.t = t_next;
        } else {
            self.finish();
        }
        Ok(&self.record)
    }

    fn record_row(&mut self) -> Result<(), LoopError> {
        let ctx = ProbeContext {
            model: &self.model,
            ws: &self.ws,
            state: &self.state,
            controls: &self.controls,
            step: &self.record,
        };
        for (v, p) in self.row.iter_mut().zip(&self.probes) {
            *v = p.eval(&ctx);
        }
        for (i, tr) in self.tracked.iter().enumerate() {
            let e = self.record.references[i].q - self.state.y[tr.coordinate.index()];
            self.tracking_sq[i] += e * e;
            self.tracking_max[i] = self.tracking_max[i].max(e.abs());
        }
        let result = self.result.as_mut().ok_or(LoopError::Sequence("step before reset: call reset() first"))?;
        result.push_row(&self.row)?;
        let s = &mut result.summary;
        match self.record.so_status {
            SoStepStatus::Optimal => {
                s.worst_kkt = s.worst_kkt.max(self.record.kkt_relative);
            }
            SoStepStatus::MaxIterations => s.max_iteration_steps += 1,
            _ => s.infeasible_steps += 1,
        }
        s.saturated_excitations += self.record.saturated_excitations;
        if self.record.limited_devices > 0 {
            s.device_limited_steps += 1;
        }
        Ok(())
    }

    fn finish(&mut self) {
        let wall = self.started.map_or(0.0, |s| s.elapsed().as_secs_f64());
        let rhs = self.integrator.stats.rhs_evaluations - self.rhs0;
        if let Some(r) = self.result.as_mut() {
            let n = r.n_samples();
            for (i, t) in r.summary.tracking.iter_mut().enumerate() {
                t.rms = if n > 0 { (self.tracking_sq[i] / n as f64).sqrt() } else { 0.0 };
                t.max = self.tracking_max[i];
            }
            r.summary.samples = n;
            r.summary.wall_s = wall;
            r.summary.rhs_evaluations = rhs;
        }
    }

    /// Runs the loop over its duration: [`ClosedLoop::reset`], then [`ClosedLoop::step`] until
    /// every sample is recorded; returns the result.
    pub fn run(&mut self) -> Result<RunResult, LoopError> {
        self.reset()?;
        while !self.is_done() {
            self.step()?;
        }
        self.take_result().ok_or(LoopError::Sequence("no result"))
    }
}
