//! The device seam of the closed loop: anything worn by the human that applies forces during a
//! control step. The loop calls every [`Device`] once per step, at the sample time `t_k`, with the
//! measured state and the references; the device writes the controls of the actuators it drives
//! (held over the step) and says what generalised force it applies, so that the muscle command
//! generator asks the muscles only for the rest. Implement the trait to plug in your own device;
//! [`CableSuit`] is the paper's cable exosuit with any [`DeviceController`].

use crate::allocation::{AllocationStatus, CableTensions};
use crate::controller::{ControllerInput, DeviceController};
use crate::interaction::strap_forces;
use crate::rng::Rng;
use crate::sensors::SensorSpec;
use crate::suit::{DeviceError, Exosuit};
use exo_msk::ids::{ActuatorId, CoordinateId};
use exo_msk::model::Model;
use exo_msk::workspace::Workspace;

/// What a device sees at the sample time `t_k`.
pub struct DeviceContext<'a> {
    /// The model (with the device's actuators installed).
    pub model: &'a Model,
    /// The engine workspace at the measured state, realised to the dynamics stage with the
    /// controls at zero (body poses, path lengths, moment arms and the muscles' fibre state valid).
    pub ws: &'a Workspace,
    /// Sample time t_k, s.
    pub t_s: f64,
    /// Measured coordinate values, by coordinate index (rad or m).
    pub q: &'a [f64],
    /// Measured coordinate speeds (rad/s or m/s).
    pub u: &'a [f64],
    /// Reference values by coordinate index; an untracked coordinate's reference is its measured
    /// value.
    pub q_ref: &'a [f64],
    /// Reference speeds (0 for untracked coordinates).
    pub qd_ref: &'a [f64],
    /// Reference accelerations (0 for untracked coordinates).
    pub qdd_ref: &'a [f64],
}

/// One value a device reports at every step (it becomes a probe, i.e. an output column).
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceOutput {
    /// Column name, e.g. `flexor_tension`.
    pub name: String,
    /// Unit, e.g. `N`.
    pub unit: String,
    /// Display name for reports.
    pub title: String,
}

impl DeviceOutput {
    /// An output from its name, unit and title.
    pub fn new(name: &str, unit: &str, title: &str) -> Self {
        Self { name: name.into(), unit: unit.into(), title: title.into() }
    }
}

/// How a device's step went (data, not an error).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DeviceStatus {
    /// It applies what its controller asked.
    #[default]
    Nominal,
    /// It could not apply what its controller asked (e.g. no cable with a usable moment arm in
    /// the needed direction, a tension limit, slack): it applies less.
    Limited,
}

/// A device of the closed loop (implement it to plug in your own).
pub trait Device: Send {
    /// A short name for reports and errors.
    fn name(&self) -> &str;
    /// The coordinate the device assists, if any: its generalised force about it is reported as
    /// the device's moment.
    fn coordinate(&self) -> Option<CoordinateId>;
    /// The actuators the device drives: the muscle command generator leaves them out of its
    /// optimisation (their force is prescribed by the device).
    fn actuators(&self) -> Vec<ActuatorId>;
    /// The values it reports each step, in the order [`Device::command`] writes them.
    fn outputs(&self) -> Vec<DeviceOutput>;
    /// Forget any internal state before a new run.
    fn reset(&mut self) {}
    /// Decide the step starting at `ctx.t_s`: write the controls of its actuators into `controls`
    /// (by actuator index; other slots are left alone), ADD the generalised force it applies over
    /// the step to `generalized_force` (by coordinate index, N m or N), and write its reported
    /// values into `outputs` (length = `outputs().len()`). A numerical limit is a status; a
    /// non-finite command is an error.
    fn command(
        &mut self,
        ctx: &DeviceContext,
        controls: &mut [f64],
        generalized_force: &mut [f64],
        outputs: &mut [f64],
    ) -> Result<DeviceStatus, DeviceError>;
}

/// The paper's cable exosuit as a loop device (Sambhav et al. 2022, doi:10.3389/frobt.2022.768841,
/// §2.1.3, eqs. 9-13): the controller's moment from the measured assisted coordinate, turned
/// into flexor/extensor cable tensions by the actuator module, applied through the cables' path
/// actuators. A suit that is not worn (`suit: None`, the unassisted condition) applies nothing and
/// reports zeros, so assisted and unassisted runs have the same outputs.
///
/// Outputs: `flexor_tension`, `extensor_tension` (N, T1 and T2), `strap_normal_force`,
/// `strap_shear_force` (N, the forearm strap force in the forearm frame, x and y). A step whose
/// moment no cable can apply (moment arm below the minimum) is [`DeviceStatus::Limited`]; a
/// non-finite controller command stops the run.
pub struct CableSuit {
    suit: Option<Exosuit>,
    coordinate: CoordinateId,
    controller: Box<dyn DeviceController>,
    sensors: SensorSpec,
    rng: Rng,
}

impl CableSuit {
    /// A worn suit driven by `controller`.
    pub fn new(suit: Exosuit, controller: Box<dyn DeviceController>) -> Self {
        Self {
            coordinate: suit.coordinate,
            suit: Some(suit),
            controller,
            sensors: SensorSpec::default(),
            rng: Rng::new(0),
        }
    }

    /// A suit that is not worn, reporting zeros about `coordinate`.
    pub fn not_worn(coordinate: CoordinateId) -> Self {
        Self {
            suit: None,
            coordinate,
            controller: Box::new(crate::controller::NoAssistance),
            sensors: SensorSpec::default(),
            rng: Rng::new(0),
        }
    }

    /// The same suit whose controller sees the joint through these sensors (default: ideal).
    pub fn with_sensors(mut self, sensors: SensorSpec) -> Self {
        self.rng = Rng::new(sensors.seed);
        self.sensors = sensors;
        self
    }

    /// The muscles' moment about the assisted coordinate from their state at t_k:
    /// `Σ r (a F_iso f_L f_V + F_passive) cos α` (what an activation-driven estimator sees).
    fn muscle_moment_n_m(&self, ctx: &DeviceContext) -> f64 {
        let c = self.coordinate.index();
        ctx.model
            .muscles
            .iter()
            .enumerate()
            .filter(|(_, m)| m.applies_force)
            .map(|(i, m)| {
                let s = &ctx.ws.muscles[i];
                let active = s.activation
                    * m.model.params().max_isometric_force_n
                    * s.active_force_length_multiplier
                    * s.force_velocity_multiplier;
                ctx.ws.moment_arm(ctx.model, m.path, c) * (active + s.passive_fiber_force_n) * s.cos_pennation_angle
            })
            .sum()
    }

    /// The installed suit, if worn.
    pub fn suit(&self) -> Option<&Exosuit> {
        self.suit.as_ref()
    }
}

impl Device for CableSuit {
    fn name(&self) -> &str {
        "cable-suit"
    }

    fn coordinate(&self) -> Option<CoordinateId> {
        Some(self.coordinate)
    }

    fn actuators(&self) -> Vec<ActuatorId> {
        self.suit.as_ref().map_or_else(Vec::new, |s| vec![s.flexor.actuator, s.extensor.actuator])
    }

    fn outputs(&self) -> Vec<DeviceOutput> {
        vec![
            DeviceOutput::new("flexor_tension", "N", "Flexor cable tension"),
            DeviceOutput::new("extensor_tension", "N", "Extensor cable tension"),
            DeviceOutput::new("strap_normal_force", "N", "Strap normal force"),
            DeviceOutput::new("strap_shear_force", "N", "Strap shear force"),
        ]
    }

    fn reset(&mut self) {
        self.controller.reset();
        self.rng = Rng::new(self.sensors.seed);
    }

    fn command(
        &mut self,
        ctx: &DeviceContext,
        controls: &mut [f64],
        generalized_force: &mut [f64],
        outputs: &mut [f64],
    ) -> Result<DeviceStatus, DeviceError> {
        let Some(suit) = &self.suit else {
            outputs.iter_mut().for_each(|o| *o = 0.0);
            return Ok(DeviceStatus::Nominal);
        };
        let c = suit.coordinate.index();
        let mut input = ControllerInput::new(
            ctx.t_s,
            self.sensors.angle.measure(ctx.q[c], &mut self.rng),
            self.sensors.speed.measure(ctx.u[c], &mut self.rng),
            ctx.q_ref[c],
            ctx.qd_ref[c],
            ctx.qdd_ref[c],
        );
        input.muscle_moment_n_m = self.muscle_moment_n_m(ctx);
        let cmd = self.controller.try_command(&input).map_err(|e| DeviceError::Controller(e.0))?;
        let (tensions, _arms) = suit.allocate(ctx.model, &ctx.ws.kin, cmd.moment_n_m);
        let status = match tensions.status {
            AllocationStatus::NonFinite => {
                return Err(DeviceError::NonFiniteCommand {
                    controller: self.controller.name().to_string(),
                    moment_n_m: cmd.moment_n_m,
                });
            }
            AllocationStatus::ArmTooSmall { .. } => DeviceStatus::Limited,
            AllocationStatus::Allocated | AllocationStatus::ZeroMoment => DeviceStatus::Nominal,
        };
        // what the cables apply about every coordinate (the engine's moment arms of the cable paths)
        for (j, gf) in generalized_force.iter_mut().enumerate() {
            *gf += tensions.flexor_n * ctx.ws.moment_arm(ctx.model, suit.flexor.path, j)
                + tensions.extensor_n * ctx.ws.moment_arm(ctx.model, suit.extensor.path, j);
        }
        suit.write_controls(&tensions, controls)?;
        let t = CableTensions { flexor_n: tensions.flexor_n, extensor_n: tensions.extensor_n, ..CableTensions::SLACK };
        let s = strap_forces(&ctx.ws.kin, suit, &t);
        outputs[0] = tensions.flexor_n;
        outputs[1] = tensions.extensor_n;
        outputs[2] = s.normal_n;
        outputs[3] = s.shear_n;
        Ok(status)
    }
}
