//! Parameters, load-time validation, precomputed constants and the per-evaluation kernel of
//! OpenSim's Thelen2003Muscle (Thelen 2003, J Biomech Eng 125:70, doi:10.1115/1.1531112;
//! Millard et al. 2013, J Biomech Eng 135:021005, doi:10.1115/1.4023390).

use super::curves::FvInverseError;
use super::{EPS, SIGNIFICANT_REAL};
use std::f64::consts::FRAC_PI_2;

/// Properties of one Thelen2003Muscle as written in an .osim file. [`Default`] gives OpenSim
/// 4.x's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thelen2003Params {
    /// `max_isometric_force` F_iso (N).
    pub max_isometric_force_n: f64,
    /// `optimal_fiber_length` l_opt (m).
    pub optimal_fiber_length_m: f64,
    /// `tendon_slack_length` l_s (m).
    pub tendon_slack_length_m: f64,
    /// `pennation_angle_at_optimal` φ_opt (rad).
    pub pennation_angle_at_optimal_rad: f64,
    /// `max_contraction_velocity` v_max, in optimal fibre lengths per second.
    pub max_contraction_velocity: f64,
    /// `activation_time_constant` τ_a (s).
    pub activation_time_constant_s: f64,
    /// `deactivation_time_constant` τ_d (s).
    pub deactivation_time_constant_s: f64,
    /// `FmaxTendonStrain` ε0_T: tendon strain at F_iso (dimensionless).
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain` ε0_M: passive fibre strain at F_iso (dimensionless).
    pub fmax_muscle_strain: f64,
    /// `KshapeActive` γ: width of the Gaussian active force-length curve.
    pub kshape_active: f64,
    /// `KshapePassive` k_PE: exponential shape factor of the passive curve.
    pub kshape_passive: f64,
    /// `Af`: force-velocity shape factor.
    pub af: f64,
    /// `Flen`: maximum normalised eccentric force.
    pub flen: f64,
    /// `fv_linear_extrap_threshold` θ_ext: fraction of the eccentric asymptote where the
    /// force-velocity curve becomes linear.
    pub fv_linear_extrap_threshold: f64,
    /// `maximum_pennation_angle` φ_max (rad).
    pub maximum_pennation_angle_rad: f64,
    /// `minimum_activation` a_min (dimensionless, >= 0.01).
    pub minimum_activation: f64,
}

impl Default for Thelen2003Params {
    fn default() -> Self {
        Self {
            max_isometric_force_n: 1000.0,
            optimal_fiber_length_m: 0.1,
            tendon_slack_length_m: 0.2,
            pennation_angle_at_optimal_rad: 0.0,
            max_contraction_velocity: 10.0,
            activation_time_constant_s: 0.015,
            deactivation_time_constant_s: 0.050,
            fmax_tendon_strain: 0.04,
            fmax_muscle_strain: 0.6,
            kshape_active: 0.45,
            kshape_passive: 5.0,
            af: 0.25,
            flen: 1.4,
            fv_linear_extrap_threshold: 0.95,
            maximum_pennation_angle_rad: 0.1f64.acos(),
            minimum_activation: 0.01,
        }
    }
}

/// A Thelen2003Muscle property outside the range OpenSim accepts at load time.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MuscleParamError {
    /// The value violates the bound OpenSim checks.
    #[error("Thelen2003Muscle property `{parameter}` must be {expected}, found {found}")]
    OutOfRange {
        /// OpenSim's XML property name.
        parameter: &'static str,
        /// The bound, in words (e.g. "> 0").
        expected: &'static str,
        /// The offending value.
        found: f64,
    },
}

/// A validated Thelen2003Muscle with the constants every evaluation reuses.
#[derive(Clone, Copy, Debug)]
pub struct Thelen2003 {
    pub(super) p: Thelen2003Params,
    /// parallelogram height h = l_opt sin φ_opt (m).
    pub(super) height_m: f64,
    /// l_M,min (m).
    pub(super) min_fiber_length_m: f64,
    /// l_M,min cos φ_max (m).
    pub(super) min_fiber_length_along_tendon_m: f64,
    pub(super) sin_max_pennation: f64,
    pub(super) cos_max_pennation: f64,
    /// true when φ_opt > Eps (otherwise φ is identically 0).
    pub(super) pennate: bool,
    /// tendon toe strain ε_toe.
    pub(super) eps_toe: f64,
    /// linear tendon stiffness k_lin (normalised force per strain).
    pub(super) k_lin: f64,
    /// F_toe / (exp(k_toe) - 1).
    pub(super) toe_scale: f64,
    /// exp(k_PE) - 1.
    pub(super) passive_denominator: f64,
    /// 2 + 2/A_f.
    pub(super) ecc_factor: f64,
    /// F_len - 1.
    pub(super) flen_minus_one: f64,
    /// equilibrium force tolerance max(1e-8 F_iso, 10 SignificantReal) (N).
    pub(super) equilibrium_tolerance_n: f64,
}

/// Every derived quantity of one muscle evaluation (OpenSim's length, velocity and dynamics
/// infos) plus both state derivatives. Forces in N, lengths in m, velocities in m/s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MuscleState {
    /// Clamped activation a_c = clamp(a_min, a, 1) (what OpenSim reports as `activation`).
    pub activation: f64,
    /// Fibre length used: max(l_M,min, state fibre length) (m).
    pub fiber_length_m: f64,
    /// Fibre length along the tendon l_M cos φ (m).
    pub fiber_length_along_tendon_m: f64,
    /// Normalised fibre length l_M / l_opt.
    pub normalized_fiber_length: f64,
    /// Pennation angle φ (rad).
    pub pennation_angle_rad: f64,
    /// cos φ.
    pub cos_pennation_angle: f64,
    /// sin φ.
    pub sin_pennation_angle: f64,
    /// Tendon length l_T = L_MT - l_M cos φ (m).
    pub tendon_length_m: f64,
    /// Tendon strain ε_T = l_T / l_s - 1.
    pub tendon_strain: f64,
    /// Normalised tendon force f_T(ε_T).
    pub normalized_tendon_force: f64,
    /// Tendon force f_T F_iso (N): the path tension (actuation).
    pub tendon_force_n: f64,
    /// Active force-length multiplier f_AL.
    pub active_force_length_multiplier: f64,
    /// Passive force-length multiplier f_PE.
    pub passive_force_length_multiplier: f64,
    /// Force-velocity multiplier f_V = (f_T / cos φ - f_PE) / (a_c f_AL) (1 when clamped).
    pub force_velocity_multiplier: f64,
    /// Active fibre force a_c f_AL f_V F_iso (N) (0 when clamped).
    pub active_fiber_force_n: f64,
    /// Active fibre force along the tendon (N).
    pub active_fiber_force_along_tendon_n: f64,
    /// Passive fibre force f_PE F_iso (N).
    pub passive_fiber_force_n: f64,
    /// Passive fibre force along the tendon (N).
    pub passive_fiber_force_along_tendon_n: f64,
    /// Total fibre force (a_c f_AL f_V + f_PE) F_iso (N) (0 when clamped).
    pub fiber_force_n: f64,
    /// Total fibre force along the tendon (N).
    pub fiber_force_along_tendon_n: f64,
    /// Fibre velocity l̇_M (m/s, negative = shortening).
    pub fiber_velocity_m_per_s: f64,
    /// Normalised fibre velocity l̇_M / (v_max l_opt) (in units of v_max).
    pub normalized_fiber_velocity: f64,
    /// Fibre velocity along the tendon (m/s).
    pub fiber_velocity_along_tendon_m_per_s: f64,
    /// Pennation angular velocity φ̇ (rad/s).
    pub pennation_angular_velocity_rad_per_s: f64,
    /// Tendon velocity l̇_T (m/s).
    pub tendon_velocity_m_per_s: f64,
    /// Passive elastic fibre force f_PE F_iso (N) (Millard: 0 when clamped; Thelen: the passive force).
    pub passive_fiber_elastic_force_n: f64,
    /// Fibre damping force F_iso β ṽ (N) (Millard2012 only; 0 for Thelen2003).
    pub passive_fiber_damping_force_n: f64,
    /// Active fibre power -(active fibre force + damping force) l̇_M (W).
    pub fiber_active_power_w: f64,
    /// Fibre stiffness dF_M/dl_M (N/m) (Millard2012; NaN for Thelen2003, which does not compute it).
    pub fiber_stiffness_n_per_m: f64,
    /// Fibre stiffness along the tendon dF_M,AT/dl_M,AT (N/m) (Millard2012; NaN for Thelen2003).
    pub fiber_stiffness_along_tendon_n_per_m: f64,
    /// Tendon stiffness dF_T/dl_T (N/m) (Millard2012: infinite for a rigid tendon, 0 when clamped;
    /// NaN for Thelen2003).
    pub tendon_stiffness_n_per_m: f64,
    /// Why the evaluation failed, if it did (e.g. the damped fibre-velocity Newton of
    /// Millard2012 did not converge; OpenSim throws). The other fields are then not meaningful.
    pub error: Option<super::MuscleEvalError>,
    /// True when the fibre state sits at l_M,min and would shorten further (velocities zeroed).
    pub fiber_state_clamped: bool,
    /// Derivative of the raw activation state (1/s).
    pub activation_derivative_per_s: f64,
    /// Derivative of the fibre-length state (m/s).
    pub fiber_length_derivative_m_per_s: f64,
}

fn check(ok: bool, parameter: &'static str, expected: &'static str, found: f64) -> Result<(), MuscleParamError> {
    if ok { Ok(()) } else { Err(MuscleParamError::OutOfRange { parameter, expected, found }) }
}

impl Thelen2003 {
    /// Validates `params` exactly as OpenSim does at load time (plus finiteness of every value)
    /// and precomputes the pennation, tendon, passive and force-velocity constants.
    pub fn new(params: Thelen2003Params) -> Result<Self, MuscleParamError> {
        let p = params;
        let all = [
            ("max_isometric_force", p.max_isometric_force_n),
            ("optimal_fiber_length", p.optimal_fiber_length_m),
            ("tendon_slack_length", p.tendon_slack_length_m),
            ("pennation_angle_at_optimal", p.pennation_angle_at_optimal_rad),
            ("max_contraction_velocity", p.max_contraction_velocity),
            ("activation_time_constant", p.activation_time_constant_s),
            ("deactivation_time_constant", p.deactivation_time_constant_s),
            ("FmaxTendonStrain", p.fmax_tendon_strain),
            ("FmaxMuscleStrain", p.fmax_muscle_strain),
            ("KshapeActive", p.kshape_active),
            ("KshapePassive", p.kshape_passive),
            ("Af", p.af),
            ("Flen", p.flen),
            ("fv_linear_extrap_threshold", p.fv_linear_extrap_threshold),
            ("maximum_pennation_angle", p.maximum_pennation_angle_rad),
            ("minimum_activation", p.minimum_activation),
        ];
        for (name, v) in all {
            check(v.is_finite(), name, "finite", v)?;
        }
        check(p.fmax_tendon_strain > 0.0, "FmaxTendonStrain", "> 0", p.fmax_tendon_strain)?;
        check(p.fmax_muscle_strain > 0.0, "FmaxMuscleStrain", "> 0", p.fmax_muscle_strain)?;
        check(p.kshape_active > 0.0, "KshapeActive", "> 0", p.kshape_active)?;
        check(p.kshape_passive > 0.0, "KshapePassive", "> 0", p.kshape_passive)?;
        check(p.af > 0.0, "Af", "> 0", p.af)?;
        check(p.flen > 1.0, "Flen", "> 1", p.flen)?;
        check(
            p.fv_linear_extrap_threshold > 1.0 / p.flen,
            "fv_linear_extrap_threshold",
            "> 1/Flen",
            p.fv_linear_extrap_threshold,
        )?;
        check(p.minimum_activation >= 0.01, "minimum_activation", ">= 0.01", p.minimum_activation)?;
        check(p.minimum_activation < 1.0, "minimum_activation", "< 1", p.minimum_activation)?;
        check(
            p.pennation_angle_at_optimal_rad >= 0.0 && p.pennation_angle_at_optimal_rad < FRAC_PI_2,
            "pennation_angle_at_optimal",
            "in [0, pi/2)",
            p.pennation_angle_at_optimal_rad,
        )?;
        check(
            p.maximum_pennation_angle_rad >= 0.0 && p.maximum_pennation_angle_rad <= FRAC_PI_2,
            "maximum_pennation_angle",
            "in [0, pi/2]",
            p.maximum_pennation_angle_rad,
        )?;
        check(p.optimal_fiber_length_m > 0.0, "optimal_fiber_length", "> 0", p.optimal_fiber_length_m)?;
        check(
            p.activation_time_constant_s >= SIGNIFICANT_REAL,
            "activation_time_constant",
            ">= SignificantReal (2.0e-14)",
            p.activation_time_constant_s,
        )?;
        check(
            p.deactivation_time_constant_s >= SIGNIFICANT_REAL,
            "deactivation_time_constant",
            ">= SignificantReal (2.0e-14)",
            p.deactivation_time_constant_s,
        )?;

        // fixed-width pennation model (MuscleFixedWidthPennationModel)
        let height_m = p.optimal_fiber_length_m * p.pennation_angle_at_optimal_rad.sin();
        let sin_max_pennation = p.maximum_pennation_angle_rad.sin();
        let cos_max_pennation = p.maximum_pennation_angle_rad.cos();
        let min_fiber_length_m = if p.maximum_pennation_angle_rad > SIGNIFICANT_REAL {
            height_m / sin_max_pennation
        } else {
            0.01 * p.optimal_fiber_length_m
        };
        // tendon toe region with the exact constants (f_T(eps0) = 1, C1 at eps_toe)
        let e3 = 3.0f64.exp();
        let eps_toe = 99.0 * p.fmax_tendon_strain * e3 / (166.0 * e3 - 67.0);
        let k_lin = 0.67 / (p.fmax_tendon_strain - eps_toe);
        Ok(Self {
            p,
            height_m,
            min_fiber_length_m,
            min_fiber_length_along_tendon_m: min_fiber_length_m * cos_max_pennation,
            sin_max_pennation,
            cos_max_pennation,
            pennate: p.pennation_angle_at_optimal_rad > EPS,
            eps_toe,
            k_lin,
            toe_scale: super::curves::F_TOE / (e3 - 1.0),
            passive_denominator: p.kshape_passive.exp() - 1.0,
            ecc_factor: 2.0 + 2.0 / p.af,
            flen_minus_one: p.flen - 1.0,
            equilibrium_tolerance_n: (1e-8 * p.max_isometric_force_n).max(10.0 * SIGNIFICANT_REAL),
        })
    }

    /// Checks the actuator's `min_control` against `minimum_activation` (OpenSim requires
    /// min_control >= a_min; the bound is only validated, never applied to the control).
    pub fn check_min_control(&self, min_control: f64) -> Result<(), MuscleParamError> {
        check(min_control >= self.p.minimum_activation, "min_control", ">= minimum_activation", min_control)
    }

    /// The validated parameters.
    pub fn params(&self) -> &Thelen2003Params {
        &self.p
    }

    /// Parallelogram height h = l_opt sin φ_opt (m).
    pub fn parallelogram_height_m(&self) -> f64 {
        self.height_m
    }

    /// Minimum fibre length l_M,min (m); 0 for a non-pennate muscle.
    pub fn minimum_fiber_length_m(&self) -> f64 {
        self.min_fiber_length_m
    }

    /// Minimum fibre length along the tendon l_M,min cos φ_max (m).
    pub fn minimum_fiber_length_along_tendon_m(&self) -> f64 {
        self.min_fiber_length_along_tendon_m
    }

    /// Tendon toe strain ε_toe = 99 ε0_T e³ / (166 e³ - 67).
    pub fn tendon_toe_strain(&self) -> f64 {
        self.eps_toe
    }

    /// Linear tendon stiffness k_lin = 0.67 / (ε0_T - ε_toe) (normalised force per strain).
    pub fn tendon_linear_stiffness(&self) -> f64 {
        self.k_lin
    }

    /// Force tolerance of [`Thelen2003::equilibrate`]: max(1e-8 F_iso, 10 SignificantReal) (N).
    pub fn equilibrium_tolerance_n(&self) -> f64 {
        self.equilibrium_tolerance_n
    }

    /// Clamped activation a_c = clamp(a_min, a, 1).
    #[inline]
    pub fn clamp_activation(&self, activation: f64) -> f64 {
        activation.max(self.p.minimum_activation).min(1.0)
    }

    /// One full evaluation (OpenSim's length, velocity and dynamics infos and the state
    /// derivatives, spec §5) from the path length and lengthening speed, the raw activation and
    /// fibre-length states and the excitation (the actuator control, unclamped).
    ///
    /// Does not allocate; every intermediate is reused (one exp each for f_AL, f_PE and f_T at
    /// most, one asin for pennate muscles). The caller zeroes the derivatives of a disabled muscle
    /// or one whose actuation is overridden.
    pub fn evaluate(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation_state: f64,
        fiber_length_state_m: f64,
        excitation: f64,
        out: &mut MuscleState,
    ) {
        let p = &self.p;
        let f_iso = p.max_isometric_force_n;

        // length stage
        let l_m = self.clamp_fiber_length(fiber_length_state_m);
        let l_norm = l_m / p.optimal_fiber_length_m;
        let pen = self.pennation(l_m);
        let (sin_phi, cos_phi) = (pen.sin, pen.cos);
        let l_t = path_length_m - l_m * cos_phi;
        let strain = l_t / p.tendon_slack_length_m - 1.0;
        let f_al = self.active_force_length(l_norm);
        let f_pe = self.passive_force_length(l_norm);

        // velocity stage: fibre velocity from the force balance (inverted force-velocity)
        let a_c = self.clamp_activation(activation_state);
        let f_t = self.tendon_force_length(strain);
        let f_m = f_t / cos_phi - f_pe;
        let (mut v_norm, _) = self.fiber_velocity_fn(a_c, f_al, f_m, false);
        let v_scale = p.max_contraction_velocity * p.optimal_fiber_length_m;
        let mut v_m = v_norm * v_scale;
        let mut dphi = self.pennation_angular_velocity_impl(l_m, v_m, sin_phi, cos_phi);
        let mut v_m_at = v_m * cos_phi - l_m * sin_phi * dphi;
        let mut v_t = path_speed_m_per_s - v_m * cos_phi + l_m * sin_phi * dphi;
        let mut f_v = f_m / (a_c * f_al);

        // fibre-state clamp: uses the unclamped state value
        let clamped = fiber_length_state_m <= self.min_fiber_length_m && v_norm <= 0.0;
        if clamped {
            v_norm = 0.0;
            v_m = 0.0;
            v_m_at = 0.0;
            dphi = 0.0;
            v_t = path_speed_m_per_s;
            f_v = 1.0;
        }

        // dynamics stage
        let (active, fiber_force) = if clamped {
            (0.0, 0.0)
        } else {
            let active = a_c * f_al * f_v * f_iso;
            (active, active + f_pe * f_iso)
        };
        let passive = f_pe * f_iso;

        out.activation = a_c;
        out.fiber_length_m = l_m;
        out.fiber_length_along_tendon_m = l_m * cos_phi;
        out.normalized_fiber_length = l_norm;
        out.pennation_angle_rad = pen.angle_rad;
        out.cos_pennation_angle = cos_phi;
        out.sin_pennation_angle = sin_phi;
        out.tendon_length_m = l_t;
        out.tendon_strain = strain;
        out.normalized_tendon_force = f_t;
        out.tendon_force_n = f_t * f_iso;
        out.active_force_length_multiplier = f_al;
        out.passive_force_length_multiplier = f_pe;
        out.force_velocity_multiplier = f_v;
        out.active_fiber_force_n = active;
        out.active_fiber_force_along_tendon_n = active * cos_phi;
        out.passive_fiber_force_n = passive;
        out.passive_fiber_force_along_tendon_n = passive * cos_phi;
        out.fiber_force_n = fiber_force;
        out.fiber_force_along_tendon_n = fiber_force * cos_phi;
        out.fiber_velocity_m_per_s = v_m;
        out.normalized_fiber_velocity = v_norm;
        out.fiber_velocity_along_tendon_m_per_s = v_m_at;
        out.pennation_angular_velocity_rad_per_s = dphi;
        out.tendon_velocity_m_per_s = v_t;
        out.passive_fiber_elastic_force_n = passive;
        out.passive_fiber_damping_force_n = 0.0;
        out.fiber_active_power_w = -active * v_m;
        out.fiber_stiffness_n_per_m = f64::NAN;
        out.fiber_stiffness_along_tendon_n_per_m = f64::NAN;
        out.tendon_stiffness_n_per_m = f64::NAN;
        out.error = None;
        out.fiber_state_clamped = clamped;
        out.activation_derivative_per_s = self.activation_derivative_clamped(a_c, excitation);
        out.fiber_length_derivative_m_per_s = v_m;
    }

    /// Rigid-tendon active fibre force along the tendon (spec §9, OpenSim
    /// calcInextensibleTendonActiveFiberForce), the "optimal force" of static optimisation (N).
    /// Passive force is not included. If the force-velocity inverse fails to converge (OpenSim
    /// throws) the last Newton iterate is used; see
    /// [`Thelen2003::try_inextensible_tendon_active_fiber_force`] for the checked form.
    pub fn inextensible_tendon_active_fiber_force(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation: f64,
    ) -> f64 {
        match self.inextensible_impl(path_length_m, path_speed_m_per_s, activation) {
            Ok(f) => f,
            Err((f, _)) => f,
        }
    }

    /// [`Thelen2003::inextensible_tendon_active_fiber_force`] that reports a non-converged
    /// force-velocity inverse as an error.
    pub fn try_inextensible_tendon_active_fiber_force(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation: f64,
    ) -> Result<f64, FvInverseError> {
        self.inextensible_impl(path_length_m, path_speed_m_per_s, activation).map_err(|(_, e)| e)
    }

    fn inextensible_impl(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation: f64,
    ) -> Result<f64, (f64, FvInverseError)> {
        let p = &self.p;
        let l_m = self.fiber_length_from_tendon_length(path_length_m, p.tendon_slack_length_m);
        if l_m <= self.min_fiber_length_m {
            return Ok(0.0);
        }
        let a_c = self.clamp_activation(activation);
        let pen = self.pennation(l_m);
        let v_m = path_speed_m_per_s * pen.cos;
        let f_al = self.active_force_length(self.clamp_fiber_length(l_m) / p.optimal_fiber_length_m);
        let v_norm = v_m / (p.optimal_fiber_length_m * p.max_contraction_velocity);
        let force = |f_v: f64| p.max_isometric_force_n * a_c * f_al * f_v * pen.cos;
        match self.calc_fv_inv(a_c, f_al, v_norm, 1e-6, 100) {
            Ok(r) => Ok(force(r.force_velocity_multiplier)),
            Err(e) => {
                let f_v = match e {
                    FvInverseError::NotConverged { last_multiplier, .. } => last_multiplier,
                };
                Err((force(f_v), e))
            }
        }
    }
}
