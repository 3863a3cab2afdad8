//! Device controllers: the moment the exosuit should apply at each control step.
//!
//! A controller sees only what a physical device could measure (the assisted coordinate's
//! measured angle and speed at the sample time) plus the reference motion, and returns the
//! desired device moment; the actuator module ([`crate::allocate`]) turns it into cable
//! tensions. Implement [`DeviceController`] to plug in your own.
//!
//! The default is the gravity compensation of Sambhav et al. 2022 (doi:10.3389/frobt.2022.768841)
//! eq. 9, "similar to that adopted by Dinh et al. 2017" (B. K. Dinh, M. Xiloyannis, C. W. Antuvan,
//! L. Cappello, L. Masia, "Hierarchical cascade controller for assistance modulation in a soft
//! wearable arm exoskeleton", IEEE Robotics and Automation Letters 2(3), 2017; cited by title,
//! the DOI could not be verified here).

/// What a controller sees at sample time `t_k` (the measured state, not the reference's).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerInput {
    /// Sample time t_k, s.
    pub t_s: f64,
    /// Measured assisted coordinate (elbow flexion angle), rad.
    pub q_rad: f64,
    /// Measured assisted coordinate speed, rad/s.
    pub qd_rad_per_s: f64,
    /// Reference angle at t_k, rad.
    pub q_ref_rad: f64,
    /// Reference speed at t_k, rad/s.
    pub qd_ref_rad_per_s: f64,
    /// Reference acceleration at t_k, rad/s².
    pub qdd_ref_rad_per_s2: f64,
    /// The biological (muscle) moment about the assisted coordinate estimated from the muscles'
    /// activations at t_k, N m: `Σ r F_iso a f_L f_V cos α` (what an EMG-driven estimator
    /// approximates; the estimator's own delay and noise are the controller's).
    pub muscle_moment_n_m: f64,
    /// The flexor cable's tension as its load cell measures it, N (0 without one).
    pub flexor_tension_n: f64,
    /// The extensor cable's measured tension, N (0 without a load cell).
    pub extensor_tension_n: f64,
}

impl ControllerInput {
    /// An input from its six values (s, rad, rad/s, rad, rad/s, rad/s²), in field order.
    pub fn new(
        t_s: f64,
        q_rad: f64,
        qd_rad_per_s: f64,
        q_ref_rad: f64,
        qd_ref_rad_per_s: f64,
        qdd_ref_rad_per_s2: f64,
    ) -> Self {
        Self { t_s, q_rad, qd_rad_per_s, q_ref_rad, qd_ref_rad_per_s, qdd_ref_rad_per_s2, ..Default::default() }
    }
}

/// Why a controller could not give a command (an external process that crashed, answered
/// nonsense or did not answer in time).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ControllerError(pub String);

/// What a controller asks of the device for one control step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DeviceCommand {
    /// Desired device moment about the assisted coordinate, N m (positive = flexion).
    pub moment_n_m: f64,
}

/// A device controller: called once per control step with the measured state at t_k.
pub trait DeviceController: Send {
    /// A short name for reports (e.g. `gravity-compensation`).
    fn name(&self) -> &str;
    /// Forget any internal state before a new run.
    fn reset(&mut self) {}
    /// The device moment for the step starting at `input.t_s`.
    fn command(&mut self, input: &ControllerInput) -> DeviceCommand;
    /// As [`DeviceController::command`], for controllers that can fail (the loop calls this one).
    fn try_command(&mut self, input: &ControllerInput) -> Result<DeviceCommand, ControllerError> {
        Ok(self.command(input))
    }
}

/// No assistance: always 0 N m (the unassisted condition).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoAssistance;

impl DeviceController for NoAssistance {
    fn name(&self) -> &str {
        "no-assistance"
    }
    fn command(&mut self, _input: &ControllerInput) -> DeviceCommand {
        DeviceCommand { moment_n_m: 0.0 }
    }
}

/// Gravity compensation, Sambhav et al. 2022 eq. 9: `τ_a = (m g l_c + M g l_l) sin θ`, θ = the
/// measured assisted coordinate (the forearm's angle from the vertical when the shoulder is at 0).
///
/// The parameters are the controller's own estimates of the forearm and the load; they are
/// deliberately not read from the simulated model (a real device does not know the arm exactly).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GravityCompensation {
    /// Estimated forearm (+ hand) mass m, kg (Table 1: 1.53).
    pub forearm_mass_kg: f64,
    /// Estimated distance of the forearm's centre of mass from the joint l_c, m (Table 1: 0.18).
    pub forearm_com_m: f64,
    /// Estimated hand load M, kg.
    pub load_mass_kg: f64,
    /// Estimated distance of the load from the joint l_l, m (Table 1: 0.35).
    pub load_distance_m: f64,
    /// Gravitational acceleration g, m/s² (standard gravity 9.80665).
    pub g_m_per_s2: f64,
}

impl Default for GravityCompensation {
    fn default() -> Self {
        Self::paper(0.0)
    }
}

impl GravityCompensation {
    /// Table 1's estimates (m = 1.53 kg, l_c = 0.18 m, l_l = 0.35 m, g = 9.80665 m/s²) with a
    /// hand load of `load_mass_kg`, kg.
    pub fn paper(load_mass_kg: f64) -> Self {
        Self { forearm_mass_kg: 1.53, forearm_com_m: 0.18, load_mass_kg, load_distance_m: 0.35, g_m_per_s2: 9.80665 }
    }

    /// The gravitational moment amplitude `m g l_c + M g l_l`, N m (the moment at θ = π/2).
    pub fn amplitude_n_m(&self) -> f64 {
        self.g_m_per_s2 * (self.forearm_mass_kg * self.forearm_com_m + self.load_mass_kg * self.load_distance_m)
    }

    /// Eq. 9 at angle `theta_rad` (rad from the vertical), N m.
    pub fn moment_n_m(&self, theta_rad: f64) -> f64 {
        self.amplitude_n_m() * theta_rad.sin()
    }
}

impl DeviceController for GravityCompensation {
    fn name(&self) -> &str {
        "gravity-compensation"
    }
    fn command(&mut self, input: &ControllerInput) -> DeviceCommand {
        DeviceCommand { moment_n_m: self.moment_n_m(input.q_rad) }
    }
}

/// A fraction of gravity compensation: `τ = gain · τ_GC(θ)` (gain 1 = [`GravityCompensation`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaledGravityCompensation {
    /// The underlying eq. 9 estimate.
    pub gravity: GravityCompensation,
    /// Dimensionless gain.
    pub gain: f64,
}

impl DeviceController for ScaledGravityCompensation {
    fn name(&self) -> &str {
        "scaled-gravity-compensation"
    }
    fn command(&mut self, input: &ControllerInput) -> DeviceCommand {
        DeviceCommand { moment_n_m: self.gain * self.gravity.moment_n_m(input.q_rad) }
    }
}

/// Proportional-derivative tracking assistance: `τ = kp (q_ref - q) + kd (qd_ref - qd)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdAssist {
    /// Stiffness, N m/rad.
    pub kp_n_m_per_rad: f64,
    /// Damping, N m s/rad.
    pub kd_n_m_s_per_rad: f64,
}

impl DeviceController for PdAssist {
    fn name(&self) -> &str {
        "pd-assist"
    }
    fn command(&mut self, input: &ControllerInput) -> DeviceCommand {
        DeviceCommand {
            moment_n_m: self.kp_n_m_per_rad * (input.q_ref_rad - input.q_rad)
                + self.kd_n_m_s_per_rad * (input.qd_ref_rad_per_s - input.qd_rad_per_s),
        }
    }
}

/// Impedance assistance: a virtual spring-damper about the reference,
/// `τ = K (q_ref - q) + B (q̇_ref - q̇) + τ_0` (Hogan 1985, "Impedance control: an approach to
/// manipulation", J. Dyn. Syst. Meas. Control 107:1, doi:10.1115/1.3140702).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impedance {
    /// Stiffness K, N m/rad.
    pub stiffness_n_m_per_rad: f64,
    /// Damping B, N m s/rad.
    pub damping_n_m_s_per_rad: f64,
    /// Constant offset τ_0, N m.
    pub offset_n_m: f64,
}

impl DeviceController for Impedance {
    fn name(&self) -> &str {
        "impedance"
    }
    fn command(&mut self, input: &ControllerInput) -> DeviceCommand {
        DeviceCommand {
            moment_n_m: self.stiffness_n_m_per_rad * (input.q_ref_rad - input.q_rad)
                + self.damping_n_m_s_per_rad * (input.qd_ref_rad_per_s - input.qd_rad_per_s)
                + self.offset_n_m,
        }
    }
}

/// Assistance as a fraction of the biological joint moment, estimated from the muscles'
/// activations with a delay and multiplicative Gaussian noise, as proportional myoelectric
/// control of elbow exosuits does (e.g. Lotti et al. 2020, "Adaptive model-based myoelectric
/// control for a soft wearable arm exosuit", IEEE Robot. Autom. Mag. 27:43,
/// doi:10.1109/MRA.2019.2955669): `τ = g τ̂(t - d) (1 + σ ξ)`, τ̂ = [`ControllerInput::muscle_moment_n_m`].
/// The delay is applied on the control-step grid: the estimate used is the newest one at least
/// `delay_s` old (the first while none is).
#[derive(Clone, Debug)]
pub struct MyoelectricFraction {
    /// Gain g (fraction of the biological moment supplied).
    pub gain: f64,
    /// Estimation delay d, s.
    pub delay_s: f64,
    /// Relative noise σ of the estimate.
    pub noise_relative: f64,
    seed: u64,
    rng: crate::rng::Rng,
    history: std::collections::VecDeque<(f64, f64)>,
}

impl MyoelectricFraction {
    /// A controller with these settings and noise seed.
    pub fn new(gain: f64, delay_s: f64, noise_relative: f64, seed: u64) -> Self {
        Self {
            gain,
            delay_s,
            noise_relative,
            seed,
            rng: crate::rng::Rng::new(seed),
            history: std::collections::VecDeque::with_capacity(64),
        }
    }
}

impl DeviceController for MyoelectricFraction {
    fn name(&self) -> &str {
        "myoelectric-fraction"
    }
    fn reset(&mut self) {
        self.rng = crate::rng::Rng::new(self.seed);
        self.history.clear();
    }
    fn command(&mut self, input: &ControllerInput) -> DeviceCommand {
        let noise = if self.noise_relative > 0.0 { 1.0 + self.noise_relative * self.rng.normal() } else { 1.0 };
        self.history.push_back((input.t_s, input.muscle_moment_n_m * noise));
        // drop what no later step can need: keep the newest entry old enough
        while self.history.len() > 1 && self.history[1].0 <= input.t_s - self.delay_s + 1e-12 {
            self.history.pop_front();
        }
        let estimate = self.history.front().map_or(0.0, |e| e.1);
        DeviceCommand { moment_n_m: self.gain * estimate }
    }
}
