//! The closed set of muscle models and the one kernel interface the engine, static
//! optimisation, metabolics and the closed loop use: [`MuscleModel`].

use super::equilibrium::{Equilibrium, EquilibriumError};
use super::millard2012::Millard2012;
use super::thelen2003::{MuscleState, Thelen2003};

/// The properties every muscle model has (OpenSim's Muscle base class and the first-order
/// activation model), in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleParams {
    /// Maximum isometric force F_iso (N).
    pub max_isometric_force_n: f64,
    /// Optimal fibre length l_opt (m).
    pub optimal_fiber_length_m: f64,
    /// Tendon slack length l_s (m).
    pub tendon_slack_length_m: f64,
    /// Pennation angle at the optimal fibre length φ_opt (rad).
    pub pennation_angle_at_optimal_rad: f64,
    /// Maximum contraction velocity v_max (optimal fibre lengths per second).
    pub max_contraction_velocity: f64,
    /// Activation time constant τ_a (s).
    pub activation_time_constant_s: f64,
    /// Deactivation time constant τ_d (s).
    pub deactivation_time_constant_s: f64,
    /// Maximum pennation angle φ_max (rad).
    pub maximum_pennation_angle_rad: f64,
    /// Minimum activation a_min (the clamp of the activation state).
    pub minimum_activation: f64,
}

/// Why a muscle could not be evaluated at a state (OpenSim throws there).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MuscleEvalError {
    /// The damped fibre-velocity Newton (Millard2012, spec §7.2) did not reach its tolerance in
    /// 20 iterations.
    #[error("fibre velocity Newton method did not converge: residual {residual_n} N, tolerance {tolerance_n} N")]
    FiberVelocityNotConverged {
        /// Last force residual (N).
        residual_n: f64,
        /// Tolerance (N).
        tolerance_n: f64,
    },
    /// The undamped force-velocity inversion (Millard2012, spec §7.1) needs cos φ, the
    /// activation and f_AL above SignificantReal.
    #[error("undamped fibre velocity: cos(pennation), activation or active force-length multiplier is ~0")]
    Singular,
}

/// A muscle model (a closed set: one variant per OpenSim class the engine supports).
#[derive(Clone, Debug)]
pub enum MuscleModel {
    /// Thelen2003Muscle (Thelen 2003, doi:10.1115/1.1531112).
    Thelen2003(Thelen2003),
    /// Millard2012EquilibriumMuscle (Millard et al. 2013, doi:10.1115/1.4023390).
    Millard2012(Millard2012),
}

impl From<Thelen2003> for MuscleModel {
    fn from(m: Thelen2003) -> Self {
        MuscleModel::Thelen2003(m)
    }
}

impl From<Millard2012> for MuscleModel {
    fn from(m: Millard2012) -> Self {
        MuscleModel::Millard2012(m)
    }
}

impl MuscleModel {
    /// OpenSim's class name (`Thelen2003Muscle`, `Millard2012EquilibriumMuscle`).
    pub fn class_name(&self) -> &'static str {
        match self {
            MuscleModel::Thelen2003(_) => "Thelen2003Muscle",
            MuscleModel::Millard2012(_) => "Millard2012EquilibriumMuscle",
        }
    }

    /// The properties common to every model.
    pub fn params(&self) -> MuscleParams {
        match self {
            MuscleModel::Thelen2003(m) => {
                let p = m.params();
                MuscleParams {
                    max_isometric_force_n: p.max_isometric_force_n,
                    optimal_fiber_length_m: p.optimal_fiber_length_m,
                    tendon_slack_length_m: p.tendon_slack_length_m,
                    pennation_angle_at_optimal_rad: p.pennation_angle_at_optimal_rad,
                    max_contraction_velocity: p.max_contraction_velocity,
                    activation_time_constant_s: p.activation_time_constant_s,
                    deactivation_time_constant_s: p.deactivation_time_constant_s,
                    maximum_pennation_angle_rad: p.maximum_pennation_angle_rad,
                    minimum_activation: p.minimum_activation,
                }
            }
            MuscleModel::Millard2012(m) => {
                let p = m.params();
                MuscleParams {
                    max_isometric_force_n: p.max_isometric_force_n,
                    optimal_fiber_length_m: p.optimal_fiber_length_m,
                    tendon_slack_length_m: p.tendon_slack_length_m,
                    pennation_angle_at_optimal_rad: p.pennation_angle_at_optimal_rad,
                    max_contraction_velocity: p.max_contraction_velocity,
                    activation_time_constant_s: p.activation_time_constant_s,
                    deactivation_time_constant_s: p.deactivation_time_constant_s,
                    maximum_pennation_angle_rad: p.maximum_pennation_angle_rad,
                    minimum_activation: m.clamp_activation(0.0),
                }
            }
        }
    }

    /// The Thelen2003 kernel, if this is one.
    pub fn thelen(&self) -> Option<&Thelen2003> {
        match self {
            MuscleModel::Thelen2003(m) => Some(m),
            MuscleModel::Millard2012(_) => None,
        }
    }

    /// The Millard2012 kernel, if this is one.
    pub fn millard(&self) -> Option<&Millard2012> {
        match self {
            MuscleModel::Millard2012(m) => Some(m),
            MuscleModel::Thelen2003(_) => None,
        }
    }

    /// True if the model integrates an activation state (false: activation = excitation).
    pub fn has_activation_state(&self) -> bool {
        match self {
            MuscleModel::Thelen2003(_) => true,
            MuscleModel::Millard2012(m) => m.has_activation_state(),
        }
    }

    /// True if the model integrates a fibre-length state (false: rigid tendon).
    pub fn has_fiber_length_state(&self) -> bool {
        match self {
            MuscleModel::Thelen2003(_) => true,
            MuscleModel::Millard2012(m) => m.has_fiber_length_state(),
        }
    }

    /// True if the state derivatives depend on the path's lengthening speed (rigid tendon:
    /// the fibre velocity is the path speed times cos φ); elastic-tendon models find the fibre
    /// velocity from the force balance.
    #[inline]
    pub fn needs_path_speed(&self) -> bool {
        match self {
            MuscleModel::Thelen2003(_) => false,
            MuscleModel::Millard2012(m) => !m.has_fiber_length_state(),
        }
    }

    /// Minimum fibre length l_M,min (m).
    pub fn minimum_fiber_length_m(&self) -> f64 {
        match self {
            MuscleModel::Thelen2003(m) => m.minimum_fiber_length_m(),
            MuscleModel::Millard2012(m) => m.minimum_fiber_length_m(),
        }
    }

    /// Clamped activation a_c = clamp(a_min, a, 1).
    #[inline]
    pub fn clamp_activation(&self, activation: f64) -> f64 {
        match self {
            MuscleModel::Thelen2003(m) => m.clamp_activation(activation),
            MuscleModel::Millard2012(m) => m.clamp_activation(activation),
        }
    }

    /// Derivative of the raw activation state (1/s) for excitation `excitation`.
    #[inline]
    pub fn activation_derivative(&self, activation_state: f64, excitation: f64) -> f64 {
        match self {
            MuscleModel::Thelen2003(m) => m.activation_derivative(activation_state, excitation),
            MuscleModel::Millard2012(m) => m.activation_derivative(activation_state, excitation),
        }
    }

    /// One full evaluation: every output of the muscle and both state derivatives, from the
    /// path length (m) and lengthening speed (m/s), the raw activation and fibre-length states
    /// and the excitation. States a model does not have are ignored (and get derivative 0).
    #[inline]
    pub fn evaluate(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation_state: f64,
        fiber_length_state_m: f64,
        excitation: f64,
        out: &mut MuscleState,
    ) {
        match self {
            MuscleModel::Thelen2003(m) => {
                m.evaluate(path_length_m, path_speed_m_per_s, activation_state, fiber_length_state_m, excitation, out)
            }
            MuscleModel::Millard2012(m) => {
                m.evaluate(path_length_m, path_speed_m_per_s, activation_state, fiber_length_state_m, excitation, out)
            }
        }
    }

    /// [`MuscleModel::evaluate`] for a right-hand side: the state derivatives and the tendon
    /// force exactly as `evaluate` gives them, but outputs no derivative needs may be skipped
    /// (Millard2012: pennation angle and stiffnesses NaN).
    #[inline]
    pub fn evaluate_state_derivatives(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation_state: f64,
        fiber_length_state_m: f64,
        excitation: f64,
        out: &mut MuscleState,
    ) {
        match self {
            MuscleModel::Thelen2003(m) => {
                m.evaluate(path_length_m, path_speed_m_per_s, activation_state, fiber_length_state_m, excitation, out)
            }
            MuscleModel::Millard2012(m) => m.evaluate_state_derivatives(
                path_length_m,
                path_speed_m_per_s,
                activation_state,
                fiber_length_state_m,
                excitation,
                out,
            ),
        }
    }

    /// Initial fibre equilibrium (OpenSim computeInitialFiberEquilibrium) at the path length
    /// and speed and the activation (clamped first). Millard2012 always solves the static
    /// problem (spec §10: 4.6 ignores the path speed there).
    pub fn equilibrate(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation: f64,
    ) -> Result<Equilibrium, EquilibriumError> {
        match self {
            MuscleModel::Thelen2003(m) => m.equilibrate(path_length_m, path_speed_m_per_s, activation),
            MuscleModel::Millard2012(m) => m.equilibrate(path_length_m, activation),
        }
    }

    /// Rigid-tendon active fibre force along the tendon at `activation` (OpenSim
    /// calcInextensibleTendonActiveFiberForce): each muscle's optimal force in static
    /// optimisation (N).
    pub fn inextensible_tendon_active_fiber_force(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation: f64,
    ) -> f64 {
        match self {
            MuscleModel::Thelen2003(m) => {
                m.inextensible_tendon_active_fiber_force(path_length_m, path_speed_m_per_s, activation)
            }
            MuscleModel::Millard2012(m) => {
                m.inextensible_tendon_active_fiber_force(path_length_m, path_speed_m_per_s, activation)
            }
        }
    }
}
