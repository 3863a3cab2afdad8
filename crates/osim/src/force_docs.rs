//! Document types of the Millard2012EquilibriumMuscle, the passive force elements and body
//! actuators of the ForceSet, and the Umberger2010 metabolics probe of the ProbeSet.
//!
//! Defaults are OpenSim 4.6's (specs `millard2012-muscle.md` §1, `metabolics-umberger.md`);
//! units are SI and radians, except where a property keeps OpenSim's own unit (the
//! CoordinateLimitForce's degrees, documented on its fields).

use crate::document::GeometryPathDoc;

/// A Millard2012EquilibriumMuscle (Millard et al. 2013, J Biomech Eng 135:021005,
/// doi:10.1115/1.4023390), with the defaults of spec §1 filled in when absent.
#[derive(Debug, Clone, PartialEq)]
pub struct MillardMuscleDoc {
    /// Muscle name.
    pub name: String,
    /// Whether the muscle applies force; default true.
    pub applies_force: bool,
    /// Lower control bound as written (after the <30513 removal of 0); `None` = 0.01.
    pub min_control: Option<f64>,
    /// Upper control bound as written; `None` = 1.
    pub max_control: Option<f64>,
    /// The muscle's path.
    pub path: GeometryPathDoc,
    /// `max_isometric_force` (N); default 1000.
    pub max_isometric_force: f64,
    /// `optimal_fiber_length` (m); default 0.1.
    pub optimal_fiber_length: f64,
    /// `tendon_slack_length` (m); default 0.2.
    pub tendon_slack_length: f64,
    /// `pennation_angle_at_optimal` (rad); default 0.
    pub pennation_angle_at_optimal: f64,
    /// `max_contraction_velocity` (optimal fibre lengths/s); default 10.
    pub max_contraction_velocity: f64,
    /// `ignore_tendon_compliance` (rigid tendon); default false.
    pub ignore_tendon_compliance: bool,
    /// `ignore_activation_dynamics` (activation = excitation); default false.
    pub ignore_activation_dynamics: bool,
    /// `fiber_damping` β; default 0.1.
    pub fiber_damping: f64,
    /// `default_activation`; default 0.05.
    pub default_activation: f64,
    /// `default_fiber_length` (m); `None` = 0.1 m (not l_opt: spec §1.1).
    pub default_fiber_length: Option<f64>,
    /// `activation_time_constant` (s); default 0.010.
    pub activation_time_constant: f64,
    /// `deactivation_time_constant` (s); default 0.040.
    pub deactivation_time_constant: f64,
    /// `minimum_activation`; default 0.01.
    pub minimum_activation: f64,
    /// `maximum_pennation_angle` (rad); default acos(0.1).
    pub maximum_pennation_angle: f64,
    /// `optimal_force` (unused by the muscle); default 1.
    pub optimal_force: f64,
    /// `ActiveForceLengthCurve`.
    pub active_force_length: ActiveForceLengthCurveDoc,
    /// `ForceVelocityCurve`.
    pub force_velocity: ForceVelocityCurveDoc,
    /// `FiberForceLengthCurve`.
    pub fiber_force_length: FiberForceLengthCurveDoc,
    /// `TendonForceLengthCurve`.
    pub tendon_force_length: TendonForceLengthCurveDoc,
    /// Element path of the muscle in the source.
    pub element_path: String,
    /// 1-based line of the muscle element (0 for built-in documents).
    pub line: u32,
}

/// `ActiveForceLengthCurve` (normalised fibre lengths).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveForceLengthCurveDoc {
    /// `min_norm_active_fiber_length`; default 0.4441.
    pub min_norm_active_fiber_length: f64,
    /// `transition_norm_fiber_length`; default 0.73.
    pub transition_norm_fiber_length: f64,
    /// `max_norm_active_fiber_length`; default 1.8123.
    pub max_norm_active_fiber_length: f64,
    /// `shallow_ascending_slope`; default 0.8616.
    pub shallow_ascending_slope: f64,
    /// `minimum_value`; default 0.1.
    pub minimum_value: f64,
}

impl Default for ActiveForceLengthCurveDoc {
    fn default() -> Self {
        Self {
            min_norm_active_fiber_length: 0.47 - 0.0259,
            transition_norm_fiber_length: 0.73,
            max_norm_active_fiber_length: 1.8123,
            shallow_ascending_slope: 0.8616,
            minimum_value: 0.1,
        }
    }
}

/// `ForceVelocityCurve` (normalised fibre velocity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceVelocityCurveDoc {
    /// `concentric_slope_at_vmax`; default 0.
    pub concentric_slope_at_vmax: f64,
    /// `concentric_slope_near_vmax`; default 0.25.
    pub concentric_slope_near_vmax: f64,
    /// `isometric_slope`; default 5.
    pub isometric_slope: f64,
    /// `eccentric_slope_at_vmax`; default 0.
    pub eccentric_slope_at_vmax: f64,
    /// `eccentric_slope_near_vmax`; default 0.15.
    pub eccentric_slope_near_vmax: f64,
    /// `max_eccentric_velocity_force_multiplier`; default 1.4.
    pub max_eccentric_velocity_force_multiplier: f64,
    /// `concentric_curviness`; default 0.6.
    pub concentric_curviness: f64,
    /// `eccentric_curviness`; default 0.9.
    pub eccentric_curviness: f64,
}

impl Default for ForceVelocityCurveDoc {
    fn default() -> Self {
        Self {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

/// `FiberForceLengthCurve`; the optional properties are `None` when absent or empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiberForceLengthCurveDoc {
    /// `strain_at_zero_force`; default 0.
    pub strain_at_zero_force: f64,
    /// `strain_at_one_norm_force`; default 0.7.
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_low_force`.
    pub stiffness_at_low_force: Option<f64>,
    /// `stiffness_at_one_norm_force`.
    pub stiffness_at_one_norm_force: Option<f64>,
    /// `curviness`.
    pub curviness: Option<f64>,
}

impl Default for FiberForceLengthCurveDoc {
    fn default() -> Self {
        Self {
            strain_at_zero_force: 0.0,
            strain_at_one_norm_force: 0.7,
            stiffness_at_low_force: None,
            stiffness_at_one_norm_force: None,
            curviness: None,
        }
    }
}

/// `TendonForceLengthCurve`; the optional properties are `None` when absent or empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TendonForceLengthCurveDoc {
    /// `strain_at_one_norm_force`; default 0.049.
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_one_norm_force`.
    pub stiffness_at_one_norm_force: Option<f64>,
    /// `norm_force_at_toe_end`.
    pub norm_force_at_toe_end: Option<f64>,
    /// `curviness`.
    pub curviness: Option<f64>,
}

impl Default for TendonForceLengthCurveDoc {
    fn default() -> Self {
        Self {
            strain_at_one_norm_force: 0.049,
            stiffness_at_one_norm_force: None,
            norm_force_at_toe_end: None,
            curviness: None,
        }
    }
}

/// A CoordinateLimitForce: a one-sided spring-damper that engages beyond a coordinate's limits.
/// Values are as written: for a rotational coordinate stiffnesses are N·m/degree, limits and
/// transition degrees, damping N·m/(degree/s) (the compile step converts); for a translational
/// one N/m, m and N/(m/s).
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateLimitForceDoc {
    /// Name.
    pub name: String,
    /// Whether it applies force; default true.
    pub applies_force: bool,
    /// The coordinate.
    pub coordinate: String,
    /// `upper_stiffness`; default 1.
    pub upper_stiffness: f64,
    /// `upper_limit`; default 0.
    pub upper_limit: f64,
    /// `lower_stiffness`; default 1.
    pub lower_stiffness: f64,
    /// `lower_limit`; default 0.
    pub lower_limit: f64,
    /// `damping`; default 0.001.
    pub damping: f64,
    /// `transition` width; default 0.1.
    pub transition: f64,
    /// `compute_dissipation_energy`; default false (an extra state in OpenSim; not integrated here).
    pub compute_dissipation_energy: bool,
}

/// A PathSpring: tension = stiffness·max(0, L - resting_length)·(1 + dissipation·L̇) along a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathSpringDoc {
    /// Name.
    pub name: String,
    /// Whether it applies force; default true.
    pub applies_force: bool,
    /// The path.
    pub path: GeometryPathDoc,
    /// `resting_length` (m).
    pub resting_length: f64,
    /// `stiffness` (N/m).
    pub stiffness: f64,
    /// `dissipation` (s/m).
    pub dissipation: f64,
}

/// A TorqueActuator: torque = control·optimal_force about `axis`, on body A, and its opposite on body B.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueActuatorDoc {
    /// Name.
    pub name: String,
    /// Whether it applies force; default true.
    pub applies_force: bool,
    /// Body A (or ground) that the torque acts on.
    pub body_a: String,
    /// Body B (or ground) that the reaction torque acts on.
    pub body_b: String,
    /// Axis (normalised by the compile step); default (0, 0, 1).
    pub axis: [f64; 3],
    /// `torque_is_global`: axis in ground (true, default) or in body A.
    pub torque_is_global: bool,
    /// Torque per unit control (N·m); default 1.
    pub optimal_force: f64,
    /// Lower control bound; default -inf.
    pub min_control: f64,
    /// Upper control bound; default +inf.
    pub max_control: f64,
}

/// A PointActuator: force = control·optimal_force along `direction` at `point` of `body`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointActuatorDoc {
    /// Name.
    pub name: String,
    /// Whether it applies force; default true.
    pub applies_force: bool,
    /// The body the force acts on.
    pub body: String,
    /// Point of application (m): in the body (default) or in ground if `point_is_global`.
    pub point: [f64; 3],
    /// `point_is_global`; default false.
    pub point_is_global: bool,
    /// Force direction (normalised by the compile step): in the body (default) or ground.
    pub direction: [f64; 3],
    /// `force_is_global`; default false.
    pub force_is_global: bool,
    /// Force per unit control (N); default 1.
    pub optimal_force: f64,
    /// Lower control bound; default -inf.
    pub min_control: f64,
    /// Upper control bound; default +inf.
    pub max_control: f64,
}

/// A probe of the ProbeSet that the engine reads.
#[derive(Debug, Clone, PartialEq)]
pub enum ProbeDoc {
    /// Umberger2010MuscleMetabolicsProbe.
    Umberger2010(UmbergerProbeDoc),
}

/// Umberger2010MuscleMetabolicsProbe settings (Umberger 2010, J R Soc Interface 7:1329,
/// doi:10.1098/rsif.2010.0084), OpenSim 4.6 defaults when absent.
#[derive(Debug, Clone, PartialEq)]
pub struct UmbergerProbeDoc {
    /// Probe name.
    pub name: String,
    /// `enabled`; default true.
    pub enabled: bool,
    /// `probe_operation` (`value`, `integrate`, ...); default `value`.
    pub probe_operation: String,
    /// `gain`; default 1.
    pub gain: f64,
    /// `activation_maintenance_rate_on`; default true.
    pub activation_maintenance_rate_on: bool,
    /// `shortening_rate_on`; default true.
    pub shortening_rate_on: bool,
    /// `basal_rate_on`; default true.
    pub basal_rate_on: bool,
    /// `mechanical_work_rate_on`; default true.
    pub mechanical_work_rate_on: bool,
    /// `enforce_minimum_heat_rate_per_muscle`; default true.
    pub enforce_minimum_heat_rate_per_muscle: bool,
    /// `aerobic_factor`; default 1.5.
    pub aerobic_factor: f64,
    /// `basal_coefficient` (W/kg); default 1.2.
    pub basal_coefficient: f64,
    /// `basal_exponent`; default 1.
    pub basal_exponent: f64,
    /// `muscle_effort_scaling_factor`; default 1.
    pub muscle_effort_scaling_factor: f64,
    /// `use_Bhargava_recruitment_model`; default true.
    pub use_bhargava_recruitment_model: bool,
    /// `include_negative_mechanical_work`; default true.
    pub include_negative_mechanical_work: bool,
    /// `forbid_negative_total_power`; default true.
    pub forbid_negative_total_power: bool,
    /// `report_total_metabolics_only`; default true.
    pub report_total_metabolics_only: bool,
    /// Per-muscle parameters, in set order (only listed muscles count).
    pub muscles: Vec<UmbergerMuscleDoc>,
}

/// `Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter`.
#[derive(Debug, Clone, PartialEq)]
pub struct UmbergerMuscleDoc {
    /// The muscle's name.
    pub muscle: String,
    /// `specific_tension` (Pa); default 0.25e6.
    pub specific_tension: f64,
    /// `density` (kg/m³); default 1059.7.
    pub density: f64,
    /// `ratio_slow_twitch_fibers` in [0, 1]; default 0.5.
    pub ratio_slow_twitch_fibers: f64,
    /// `provided_muscle_mass` (kg) when `use_provided_muscle_mass` is true.
    pub provided_muscle_mass: Option<f64>,
}
