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
        Self { t_s, q_rad, qd_rad_per_s, q_ref_rad, qd_ref_rad_per_s, qdd_ref_rad_per_s2 }
    }
}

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
