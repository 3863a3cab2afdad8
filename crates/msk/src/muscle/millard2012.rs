//! OpenSim 4.6's Millard2012EquilibriumMuscle (Millard, Uchida, Seth & Delp 2013, "Flexing
//! computational muscle: modeling and simulation of musculotendon dynamics", J Biomech Eng
//! 135:021005, doi:10.1115/1.4023390), exactly as spec `millard2012-muscle.md` describes it.
//!
//! A Hill muscle with an elastic (or rigid) tendon, fixed-width pennation, first-order
//! activation dynamics and five quintic-Bézier curves. With an elastic tendon the fibre velocity
//! comes from the force balance `F_iso(a f_AL f_V(ṽ) + f_PE + β ṽ) cos φ = F_iso f_T`: inverted
//! through f_V⁻¹ when undamped (β = 0), solved by Newton when damped (β >= 0.001, the default
//! 0.1). With a rigid tendon the fibre length follows from the path and the velocity from the
//! path speed. [`Millard2012::evaluate`] fills a [`MuscleState`] with every output and both state
//! derivatives; [`Millard2012::equilibrate`] is OpenSim's static fibre equilibrium.

use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

use super::bezier::{CurveError, SegmentedCurve};
use super::equilibrium::{Equilibrium, EquilibriumError};
use super::millard2012_curves::{
    ActiveForceLengthParams, FiberForceLengthParams, ForceVelocityParams, TendonForceLengthParams, active_force_length,
    fiber_force_length, force_velocity, force_velocity_inverse, tendon_force_length,
};
use super::pennation::Pennation;
use super::{EPS, MuscleEvalError, MuscleState, SIGNIFICANT_REAL, SQRT_EPS};

/// Properties of one Millard2012EquilibriumMuscle as written in an .osim file. [`Default`] gives
/// OpenSim 4.6's defaults (spec §1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Millard2012Params {
    /// `max_isometric_force` F_iso (N), default 1000.
    pub max_isometric_force_n: f64,
    /// `optimal_fiber_length` l_opt (m), default 0.1, > 0.
    pub optimal_fiber_length_m: f64,
    /// `tendon_slack_length` l_s (m), default 0.2.
    pub tendon_slack_length_m: f64,
    /// `pennation_angle_at_optimal` φ_opt (rad), default 0, in [0, π/2 - SignificantReal].
    pub pennation_angle_at_optimal_rad: f64,
    /// `max_contraction_velocity` v_max (optimal fibre lengths per second), default 10.
    pub max_contraction_velocity: f64,
    /// `ignore_tendon_compliance`: rigid tendon, no fibre-length state (default false).
    pub ignore_tendon_compliance: bool,
    /// `ignore_activation_dynamics`: activation = excitation, no activation state (default false).
    pub ignore_activation_dynamics: bool,
    /// `fiber_damping` β (dimensionless), default 0.1; below 0.001 it is replaced by 0 (undamped).
    pub fiber_damping: f64,
    /// `activation_time_constant` τ_a (s), default 0.010.
    pub activation_time_constant_s: f64,
    /// `deactivation_time_constant` τ_d (s), default 0.040.
    pub deactivation_time_constant_s: f64,
    /// `minimum_activation` a_min, default 0.01.
    pub minimum_activation: f64,
    /// `maximum_pennation_angle` φ_max (rad), default acos(0.1), in [0, π/2].
    pub maximum_pennation_angle_rad: f64,
    /// `ActiveForceLengthCurve`.
    pub active_force_length: ActiveForceLengthParams,
    /// `ForceVelocityCurve`.
    pub force_velocity: ForceVelocityParams,
    /// `FiberForceLengthCurve`.
    pub fiber_force_length: FiberForceLengthParams,
    /// `TendonForceLengthCurve`.
    pub tendon_force_length: TendonForceLengthParams,
}

impl Default for Millard2012Params {
    fn default() -> Self {
        Self {
            max_isometric_force_n: 1000.0,
            optimal_fiber_length_m: 0.1,
            tendon_slack_length_m: 0.2,
            pennation_angle_at_optimal_rad: 0.0,
            max_contraction_velocity: 10.0,
            ignore_tendon_compliance: false,
            ignore_activation_dynamics: false,
            fiber_damping: 0.1,
            activation_time_constant_s: 0.010,
            deactivation_time_constant_s: 0.040,
            minimum_activation: 0.01,
            maximum_pennation_angle_rad: 0.1f64.acos(),
            active_force_length: ActiveForceLengthParams::default(),
            force_velocity: ForceVelocityParams::default(),
            fiber_force_length: FiberForceLengthParams::default(),
            tendon_force_length: TendonForceLengthParams::default(),
        }
    }
}

/// The five curves of one muscle (shared between muscles with identical curve parameters).
#[derive(Clone, Debug, PartialEq)]
pub struct Millard2012Curves {
    /// Active force-length f_AL(l̃).
    pub active_force_length: SegmentedCurve,
    /// Force-velocity f_V(ṽ).
    pub force_velocity: SegmentedCurve,
    /// Inverse force-velocity f_V⁻¹(f) (used by both elastic modes).
    pub force_velocity_inverse: SegmentedCurve,
    /// Passive fibre force-length f_PE(l̃).
    pub fiber_force_length: SegmentedCurve,
    /// Tendon force-length f_T(l̃_T).
    pub tendon_force_length: SegmentedCurve,
}

/// Curves already built for other muscles of a model, reused when the (mode-adjusted) curve
/// parameters are identical (compile-time only).
#[derive(Clone, Debug, Default)]
pub struct CurveCache {
    entries: Vec<(CurveKey, Arc<Millard2012Curves>)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct CurveKey {
    al: ActiveForceLengthParams,
    fv: ForceVelocityParams,
    pe: FiberForceLengthParams,
    t: TendonForceLengthParams,
}

/// A validated Millard2012EquilibriumMuscle with its curves and the constants every evaluation
/// reuses. Parameters are stored after OpenSim's load-time mode rules (spec §4).
#[derive(Clone, Debug)]
pub struct Millard2012 {
    p: Millard2012Params,
    curves: Arc<Millard2012Curves>,
    damped: bool,
    /// a_min used to clamp activation (the file's, or 0.01 without activation dynamics).
    clamp_min_activation: f64,
    height_m: f64,
    /// pennation model's minimum fibre length l_P,min (m) and l_P,min cos φ_max.
    pennation_min_length_m: f64,
    pennation_min_length_along_tendon_m: f64,
    sin_max_pennation: f64,
    cos_max_pennation: f64,
    pennate: bool,
    /// the muscle's minimum fibre length l_M,min (m).
    min_fiber_length_m: f64,
    /// l_opt v_max (m/s).
    velocity_scale_m_per_s: f64,
    /// damped velocity Newton tolerance max(1e-10 F_iso, 100 SR) (N).
    velocity_tolerance_n: f64,
    /// equilibrium tolerance max(1e-8 F_iso, 10 SR) (N).
    equilibrium_tolerance_n: f64,
}

/// A Millard2012EquilibriumMuscle property (or curve) that OpenSim rejects at load time.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Millard2012ParamError {
    /// The value violates the bound OpenSim checks.
    #[error("Millard2012EquilibriumMuscle property `{parameter}` must be {expected}, found {found}")]
    OutOfRange {
        /// OpenSim's XML property name.
        parameter: &'static str,
        /// The bound, in words.
        expected: &'static str,
        /// The offending value.
        found: f64,
    },
    /// A curve cannot be built from its parameters.
    #[error("Millard2012EquilibriumMuscle {0}")]
    Curve(#[from] CurveError),
}

fn check(ok: bool, parameter: &'static str, expected: &'static str, found: f64) -> Result<(), Millard2012ParamError> {
    if ok { Ok(()) } else { Err(Millard2012ParamError::OutOfRange { parameter, expected, found }) }
}

impl Millard2012 {
    /// Validates `params`, applies OpenSim's mode rules (spec §4) and builds the curves.
    pub fn new(params: Millard2012Params) -> Result<Self, Millard2012ParamError> {
        Self::new_cached(params, &mut CurveCache::default())
    }

    /// [`Millard2012::new`], reusing curves of `cache` when their parameters are identical.
    pub fn new_cached(params: Millard2012Params, cache: &mut CurveCache) -> Result<Self, Millard2012ParamError> {
        let mut p = params;
        let scalars = [
            ("max_isometric_force", p.max_isometric_force_n),
            ("optimal_fiber_length", p.optimal_fiber_length_m),
            ("tendon_slack_length", p.tendon_slack_length_m),
            ("pennation_angle_at_optimal", p.pennation_angle_at_optimal_rad),
            ("max_contraction_velocity", p.max_contraction_velocity),
            ("fiber_damping", p.fiber_damping),
            ("activation_time_constant", p.activation_time_constant_s),
            ("deactivation_time_constant", p.deactivation_time_constant_s),
            ("minimum_activation", p.minimum_activation),
            ("maximum_pennation_angle", p.maximum_pennation_angle_rad),
        ];
        for (name, v) in scalars {
            check(v.is_finite(), name, "finite", v)?;
        }
        // 1. damping
        if p.fiber_damping < 0.001 {
            p.fiber_damping = 0.0;
        }
        let damped = p.fiber_damping > 0.0;
        let elastic = !p.ignore_tendon_compliance;
        // 2. near-vmax slopes
        let fv = &mut p.force_velocity;
        check(
            fv.concentric_slope_near_vmax >= SQRT_EPS,
            "concentric_slope_near_vmax",
            ">= SqrtEps (1.5e-8)",
            fv.concentric_slope_near_vmax,
        )?;
        check(
            fv.eccentric_slope_near_vmax >= SQRT_EPS,
            "eccentric_slope_near_vmax",
            ">= SqrtEps (1.5e-8)",
            fv.eccentric_slope_near_vmax,
        )?;
        // 3. the classic undamped elastic model keeps a floor on f_AL and nonzero end slopes of f_V
        if elastic && !damped {
            check(
                p.minimum_activation >= 0.01,
                "minimum_activation",
                ">= 0.01 (undamped elastic-tendon model)",
                p.minimum_activation,
            )?;
            if p.active_force_length.minimum_value < 0.1 {
                p.active_force_length.minimum_value = 0.1;
            }
            if fv.concentric_slope_at_vmax < 0.5 * fv.concentric_slope_near_vmax {
                fv.concentric_slope_at_vmax = 0.5 * fv.concentric_slope_near_vmax;
            }
            if fv.eccentric_slope_at_vmax < 0.5 * fv.eccentric_slope_near_vmax {
                fv.eccentric_slope_at_vmax = 0.5 * fv.eccentric_slope_near_vmax;
            }
        } else {
            if p.minimum_activation > 1.0 {
                p.minimum_activation = 1.0;
            }
            if p.active_force_length.minimum_value > 0.0 {
                p.active_force_length.minimum_value = 0.0;
            }
            if fv.concentric_slope_at_vmax > 0.0 {
                fv.concentric_slope_at_vmax = 0.0;
            }
            if fv.eccentric_slope_at_vmax > 0.0 {
                fv.eccentric_slope_at_vmax = 0.0;
            }
            check(p.minimum_activation >= 0.0, "minimum_activation", ">= 0", p.minimum_activation)?;
        }
        // 5. pennation and activation models
        check(p.optimal_fiber_length_m > 0.0, "optimal_fiber_length", "> 0", p.optimal_fiber_length_m)?;
        check(
            p.pennation_angle_at_optimal_rad >= 0.0 && p.pennation_angle_at_optimal_rad <= FRAC_PI_2 - SIGNIFICANT_REAL,
            "pennation_angle_at_optimal",
            "in [0, pi/2 - SignificantReal]",
            p.pennation_angle_at_optimal_rad,
        )?;
        check(
            p.maximum_pennation_angle_rad >= 0.0 && p.maximum_pennation_angle_rad <= FRAC_PI_2,
            "maximum_pennation_angle",
            "in [0, pi/2]",
            p.maximum_pennation_angle_rad,
        )?;
        let clamp_min_activation = if p.ignore_activation_dynamics {
            0.01
        } else {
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
            check(
                p.minimum_activation >= 0.0 && p.minimum_activation <= 1.0 - SIGNIFICANT_REAL,
                "minimum_activation",
                "in [0, 1 - SignificantReal]",
                p.minimum_activation,
            )?;
            p.minimum_activation
        };
        check(p.max_contraction_velocity > 0.0, "max_contraction_velocity", "> 0", p.max_contraction_velocity)?;
        check(p.tendon_slack_length_m > 0.0, "tendon_slack_length", "> 0", p.tendon_slack_length_m)?;

        // 4. curves (f_V⁻¹ always from 0.5 k_NC, 0.5 k_NE)
        let key = CurveKey {
            al: p.active_force_length,
            fv: p.force_velocity,
            pe: p.fiber_force_length,
            t: p.tendon_force_length,
        };
        let curves = match cache.entries.iter().find(|(k, _)| *k == key) {
            Some((_, c)) => c.clone(),
            None => {
                let c = Arc::new(Millard2012Curves {
                    active_force_length: active_force_length(&key.al)?,
                    force_velocity: force_velocity(&key.fv)?,
                    force_velocity_inverse: force_velocity_inverse(&key.fv)?,
                    fiber_force_length: fiber_force_length(&key.pe)?,
                    tendon_force_length: tendon_force_length(&key.t)?,
                });
                cache.entries.push((key, c.clone()));
                c
            }
        };

        // fixed-width pennation model and the minimum fibre length (§5)
        let height_m = p.optimal_fiber_length_m * p.pennation_angle_at_optimal_rad.sin();
        let sin_max_pennation = p.maximum_pennation_angle_rad.sin();
        let cos_max_pennation = p.maximum_pennation_angle_rad.cos();
        let pennation_min_length_m = if p.maximum_pennation_angle_rad > SIGNIFICANT_REAL {
            height_m / sin_max_pennation
        } else {
            0.01 * p.optimal_fiber_length_m
        };
        let min_fiber_length_m = SIGNIFICANT_REAL.max(
            (p.active_force_length.min_norm_active_fiber_length * p.optimal_fiber_length_m).max(pennation_min_length_m),
        );
        let f_iso = p.max_isometric_force_n;
        Ok(Self {
            curves,
            damped,
            clamp_min_activation,
            height_m,
            pennation_min_length_m,
            pennation_min_length_along_tendon_m: pennation_min_length_m * cos_max_pennation,
            sin_max_pennation,
            cos_max_pennation,
            pennate: p.pennation_angle_at_optimal_rad > EPS,
            min_fiber_length_m,
            velocity_scale_m_per_s: p.optimal_fiber_length_m * p.max_contraction_velocity,
            velocity_tolerance_n: (1e-10 * f_iso).max(100.0 * SIGNIFICANT_REAL),
            equilibrium_tolerance_n: (1e-8 * f_iso).max(10.0 * SIGNIFICANT_REAL),
            p,
        })
    }

    /// Checks the actuator's `min_control` against `minimum_activation` (OpenSim requires
    /// min_control >= a_min; the bound is not applied to the control in dynamics).
    pub fn check_min_control(&self, min_control: f64) -> Result<(), Millard2012ParamError> {
        check(min_control >= self.p.minimum_activation, "min_control", ">= minimum_activation", min_control)
    }

    /// The parameters after the mode rules (β < 0.001 set to 0, f_min, k_C, k_E adjusted).
    pub fn params(&self) -> &Millard2012Params {
        &self.p
    }

    /// The curves.
    pub fn curves(&self) -> &Millard2012Curves {
        &self.curves
    }

    /// True for the damped model (β >= 0.001).
    pub fn is_damped(&self) -> bool {
        self.damped
    }

    /// True with an elastic tendon (a fibre-length state).
    pub fn has_fiber_length_state(&self) -> bool {
        !self.p.ignore_tendon_compliance
    }

    /// True with activation dynamics (an activation state).
    pub fn has_activation_state(&self) -> bool {
        !self.p.ignore_activation_dynamics
    }

    /// The muscle's minimum fibre length l_M,min = max(SR, l̃0 l_opt, l_P,min) (m).
    pub fn minimum_fiber_length_m(&self) -> f64 {
        self.min_fiber_length_m
    }

    /// Force tolerance of [`Millard2012::equilibrate`]: max(1e-8 F_iso, 10 SignificantReal) (N).
    pub fn equilibrium_tolerance_n(&self) -> f64 {
        self.equilibrium_tolerance_n
    }

    /// Clamped activation a_c = clamp(a_min, a, 1) (a_min = 0.01 without activation dynamics).
    #[inline]
    pub fn clamp_activation(&self, activation: f64) -> f64 {
        activation.max(self.clamp_min_activation).min(1.0)
    }

    /// Fibre length clamped from below: max(l_M,min, l) (m).
    #[inline]
    pub fn clamp_fiber_length(&self, fiber_length_m: f64) -> f64 {
        self.min_fiber_length_m.max(fiber_length_m)
    }

    /// Pennation angle of a fibre of length `fiber_length_m` (fixed-width model, §5.1).
    #[inline]
    pub fn pennation(&self, fiber_length_m: f64) -> Pennation {
        if !self.pennate {
            return Pennation { angle_rad: 0.0, sin: 0.0, cos: 1.0 };
        }
        if fiber_length_m > self.pennation_min_length_m {
            let s = self.height_m / fiber_length_m;
            if s < self.sin_max_pennation {
                return Pennation { angle_rad: s.asin(), sin: s, cos: (1.0 - s * s).sqrt() };
            }
        }
        Pennation {
            angle_rad: self.p.maximum_pennation_angle_rad,
            sin: self.sin_max_pennation,
            cos: self.cos_max_pennation,
        }
    }

    /// [`Millard2012::pennation`] without the angle itself (NaN where it would need an asin).
    #[inline(always)]
    fn pennation_without_angle(&self, fiber_length_m: f64) -> Pennation {
        if self.pennate && fiber_length_m > self.pennation_min_length_m {
            let s = self.height_m / fiber_length_m;
            if s < self.sin_max_pennation {
                return Pennation { angle_rad: f64::NAN, sin: s, cos: (1.0 - s * s).sqrt() };
            }
        }
        self.pennation(fiber_length_m)
    }

    /// dφ/dl = -(h/l)/l / sqrt(1 - (h/l)²) (rad/m); 0 for a non-pennate muscle.
    #[inline]
    fn pennation_derivative(&self, l: f64) -> f64 {
        let w = self.height_m / l;
        -w / l / (1.0 - w * w).sqrt()
    }

    /// Fibre length that leaves `tendon_length_m` of tendon on a path of `path_length_m`
    /// (§5.1): sqrt(h² + x²) with x = L - l_T, or l_P,min when x < l_P,min cos φ_max (m).
    #[inline]
    pub fn fiber_length_from_tendon_length(&self, path_length_m: f64, tendon_length_m: f64) -> f64 {
        let x = path_length_m - tendon_length_m;
        if x >= self.pennation_min_length_along_tendon_m {
            (self.height_m * self.height_m + x * x).sqrt()
        } else {
            self.pennation_min_length_m
        }
    }

    /// Derivative of the raw activation state (1/s), spec §6: τ = τ_a(0.5 + 1.5 a_c) if
    /// u > a_c, else τ_d/(0.5 + 1.5 a_c); ȧ = (u - a_c)/τ. 0 without activation dynamics.
    #[inline]
    pub fn activation_derivative(&self, activation_state: f64, excitation: f64) -> f64 {
        if self.p.ignore_activation_dynamics {
            return 0.0;
        }
        self.activation_derivative_clamped(self.clamp_activation(activation_state), excitation)
    }

    #[inline]
    fn activation_derivative_clamped(&self, a_c: f64, u: f64) -> f64 {
        let k = 0.5 + 1.5 * a_c;
        let tau = if u > a_c { self.p.activation_time_constant_s * k } else { self.p.deactivation_time_constant_s / k };
        (u - a_c) / tau
    }

    /// Damped fibre-velocity Newton (§7.2): the normalised velocity ṽ and f_V(ṽ).
    #[inline]
    fn damped_velocity(
        &self,
        a_c: f64,
        f_al: f64,
        f_pe: f64,
        f_t: f64,
        cos_phi: f64,
    ) -> Result<(f64, f64), MuscleEvalError> {
        let c = &*self.curves;
        let f_iso = self.p.max_isometric_force_n;
        let beta = self.p.fiber_damping;
        let tol = self.velocity_tolerance_n;
        let f0 = (f_t / cos_phi.max(0.01) - f_pe) / (a_c.max(0.01) * f_al.max(0.01));
        let mut v = c.force_velocity_inverse.value(f0).clamp(-1.0, 1.0);
        let mut e = 1e10f64;
        let mut f_v = 1.0;
        let mut iter = 0;
        while e.abs() > tol && iter < 20 {
            let (fv, dfv) = c.force_velocity.eval(v);
            f_v = fv;
            let f_m = f_iso * (a_c * f_al * fv) + (f_iso * f_pe + f_iso * beta * v);
            e = f_m * cos_phi - f_iso * f_t;
            let de = f_iso * (a_c * f_al * dfv + beta) * cos_phi;
            if e.abs() > tol && de.abs() > SIGNIFICANT_REAL {
                v -= e / de;
            }
            iter += 1;
        }
        if e.abs() > tol {
            return Err(MuscleEvalError::FiberVelocityNotConverged { residual_n: e, tolerance_n: tol });
        }
        Ok((v, f_v))
    }

    /// One full evaluation (spec §7-§9) from the path length and lengthening speed, the raw
    /// activation and fibre-length states and the excitation (the control, unclamped). The
    /// fibre-length state is ignored with a rigid tendon, the activation state without
    /// activation dynamics. A failed fibre-velocity solve is reported in `out.error` (OpenSim
    /// throws); the other fields are then not meaningful.
    pub fn evaluate(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation_state: f64,
        fiber_length_state_m: f64,
        excitation: f64,
        out: &mut MuscleState,
    ) {
        self.evaluate_impl(
            path_length_m,
            path_speed_m_per_s,
            activation_state,
            fiber_length_state_m,
            excitation,
            out,
            true,
        )
    }

    /// [`Millard2012::evaluate`] without the outputs no state derivative needs: the pennation
    /// angle and the three stiffnesses are set to NaN (and the curves' slopes are not
    /// computed). Every other field, and both derivatives, are bitwise those of `evaluate`.
    pub fn evaluate_state_derivatives(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation_state: f64,
        fiber_length_state_m: f64,
        excitation: f64,
        out: &mut MuscleState,
    ) {
        self.evaluate_impl(
            path_length_m,
            path_speed_m_per_s,
            activation_state,
            fiber_length_state_m,
            excitation,
            out,
            false,
        )
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn evaluate_impl(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation_state: f64,
        fiber_length_state_m: f64,
        excitation: f64,
        out: &mut MuscleState,
        full: bool,
    ) {
        let p = &self.p;
        let c = &*self.curves;
        let f_iso = p.max_isometric_force_n;
        let l_opt = p.optimal_fiber_length_m;
        let elastic = !p.ignore_tendon_compliance;
        out.error = None;

        // activation (§6)
        let a_c = if p.ignore_activation_dynamics {
            self.clamp_activation(excitation)
        } else {
            self.clamp_activation(activation_state)
        };

        // lengths (§8.1)
        let l_m = if elastic {
            self.clamp_fiber_length(fiber_length_state_m)
        } else {
            self.clamp_fiber_length(self.fiber_length_from_tendon_length(path_length_m, p.tendon_slack_length_m))
        };
        let pen = if full { self.pennation(l_m) } else { self.pennation_without_angle(l_m) };
        let (sin_phi, cos_phi) = (pen.sin, pen.cos);
        let l_t = path_length_m - l_m * cos_phi;
        let l_norm = l_m / l_opt;
        let t_norm = l_t / p.tendon_slack_length_m;
        let ((f_pe, df_pe), (f_al, df_al)) = if full {
            (c.fiber_force_length.eval(l_norm), c.active_force_length.eval(l_norm))
        } else {
            ((c.fiber_force_length.value(l_norm), f64::NAN), (c.active_force_length.value(l_norm), f64::NAN))
        };

        // velocities (§7, §8.2)
        let (f_t, mut k_t) = if elastic {
            let (f, df) =
                if full { c.tendon_force_length.eval(t_norm) } else { (c.tendon_force_length.value(t_norm), f64::NAN) };
            (f, df * f_iso / p.tendon_slack_length_m)
        } else {
            (f64::NAN, f64::INFINITY)
        };
        let (mut v_norm, mut f_v, mut v_m) = if elastic {
            let (v, f_v) = if self.damped {
                match self.damped_velocity(a_c, f_al, f_pe, f_t, cos_phi) {
                    Ok(r) => r,
                    Err(e) => {
                        out.error = Some(e);
                        (f64::NAN, f64::NAN)
                    }
                }
            } else {
                if !(cos_phi > SIGNIFICANT_REAL && a_c > SIGNIFICANT_REAL && f_al > SIGNIFICANT_REAL) {
                    out.error = Some(MuscleEvalError::Singular);
                }
                // the reported multiplier is this f_V, not f_V(f_V⁻¹(f_V))
                let f_v = (f_t / cos_phi - f_pe) / (a_c * f_al);
                (c.force_velocity_inverse.value(f_v), f_v)
            };
            (v, f_v, v * self.velocity_scale_m_per_s)
        } else if l_t < p.tendon_slack_length_m - SIGNIFICANT_REAL {
            // buckled tendon: the clamped fibre cannot reach
            (0.0, 1.0, 0.0)
        } else {
            let v_m = path_speed_m_per_s * cos_phi;
            let v = v_m / self.velocity_scale_m_per_s;
            (v, c.force_velocity.value(v), v_m)
        };
        let mut dphi = if self.pennate { -(v_m / l_m) * sin_phi / cos_phi } else { 0.0 };
        let mut v_m_at = v_m * cos_phi - l_m * sin_phi * dphi;
        let mut v_t = if elastic { path_speed_m_per_s - v_m * cos_phi + l_m * sin_phi * dphi } else { 0.0 };

        // the clamp (§7.4): the fibre sits at l_M,min and would shorten
        let clamped = l_m <= self.min_fiber_length_m && v_m <= 0.0;
        if clamped {
            v_m = 0.0;
            v_norm = 0.0;
            v_m_at = 0.0;
            dphi = 0.0;
            v_t = path_speed_m_per_s;
            f_v = 1.0;
        }

        // forces and stiffnesses (§8.3)
        let (active, passive_elastic, damping, fiber_force, k_m, k_m_at);
        if clamped {
            active = 0.0;
            passive_elastic = 0.0;
            damping = 0.0;
            fiber_force = 0.0;
            k_m = 0.0;
            k_m_at = 0.0;
            k_t = 0.0;
        } else {
            let fa = f_iso * (a_c * f_al * f_v);
            let fpe = f_iso * f_pe;
            let mut fd = f_iso * p.fiber_damping * v_norm;
            let mut fm = fa + (fpe + fd);
            if !elastic && fm < 0.0 {
                // a rigid-tendon fibre never pushes: the damping force saturates
                fm = 0.0;
                fd = -fa - fpe;
            }
            active = fa;
            passive_elastic = fpe;
            damping = fd;
            fiber_force = fm;
            if full {
                k_m = f_iso * (a_c * (df_al * (1.0 / l_opt)) * f_v + df_pe * (1.0 / l_opt));
                let dphi_dl = if self.pennate { self.pennation_derivative(l_m) } else { 0.0 };
                let dfmat_dlm = k_m * cos_phi - fm * sin_phi * dphi_dl;
                k_m_at = dfmat_dlm * (1.0 / (cos_phi - l_m * sin_phi * dphi_dl));
            } else {
                k_m = f64::NAN;
                k_m_at = f64::NAN;
            }
        }
        let passive = passive_elastic + damping;
        let tendon_force = if elastic { f_iso * f_t } else { fiber_force * cos_phi };

        out.activation = a_c;
        out.fiber_length_m = l_m;
        out.fiber_length_along_tendon_m = l_m * cos_phi;
        out.normalized_fiber_length = l_norm;
        out.pennation_angle_rad = pen.angle_rad;
        out.cos_pennation_angle = cos_phi;
        out.sin_pennation_angle = sin_phi;
        out.tendon_length_m = l_t;
        out.tendon_strain = t_norm - 1.0;
        out.normalized_tendon_force = tendon_force / f_iso;
        out.tendon_force_n = tendon_force;
        out.active_force_length_multiplier = f_al;
        out.passive_force_length_multiplier = f_pe;
        out.force_velocity_multiplier = f_v;
        out.active_fiber_force_n = active;
        out.active_fiber_force_along_tendon_n = active * cos_phi;
        out.passive_fiber_force_n = passive;
        out.passive_fiber_force_along_tendon_n = passive * cos_phi;
        out.passive_fiber_elastic_force_n = passive_elastic;
        out.passive_fiber_damping_force_n = damping;
        out.fiber_force_n = fiber_force;
        out.fiber_force_along_tendon_n = fiber_force * cos_phi;
        out.fiber_velocity_m_per_s = v_m;
        out.normalized_fiber_velocity = v_norm;
        out.fiber_velocity_along_tendon_m_per_s = v_m_at;
        out.pennation_angular_velocity_rad_per_s = dphi;
        out.tendon_velocity_m_per_s = v_t;
        out.fiber_active_power_w = -(active + damping) * v_m;
        out.fiber_stiffness_n_per_m = k_m;
        out.fiber_stiffness_along_tendon_n_per_m = k_m_at;
        out.tendon_stiffness_n_per_m = k_t;
        out.fiber_state_clamped = clamped;
        out.activation_derivative_per_s =
            if p.ignore_activation_dynamics { 0.0 } else { self.activation_derivative_clamped(a_c, excitation) };
        out.fiber_length_derivative_m_per_s = if elastic { v_m } else { 0.0 };
    }

    /// Rigid-tendon active fibre force along the tendon (spec §11, OpenSim
    /// calcInextensibleTendonActiveFiberForce), the "optimal force" of static optimisation (N).
    /// As OpenSim does, the pennation angle of the cosine is taken at the *normalised* fibre
    /// length. Passive force is not included.
    pub fn inextensible_tendon_active_fiber_force(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation: f64,
    ) -> f64 {
        let p = &self.p;
        let l_m = self.fiber_length_from_tendon_length(path_length_m, p.tendon_slack_length_m);
        if l_m <= self.min_fiber_length_m {
            return 0.0;
        }
        let pen = self.pennation(l_m);
        let v_norm = path_speed_m_per_s * pen.cos / self.velocity_scale_m_per_s;
        let l_norm = l_m / p.optimal_fiber_length_m;
        let c = &*self.curves;
        let a_c = self.clamp_activation(activation);
        let cos_star = self.pennation(l_norm).cos;
        p.max_isometric_force_n * a_c * c.active_force_length.value(l_norm) * c.force_velocity.value(v_norm) * cos_star
    }

    /// Static fibre equilibrium (spec §10, OpenSim computeInitialFiberEquilibrium) at path
    /// length `path_length_m` and activation `activation` (clamped first): fibre and tendon
    /// velocity 0, f_V = 1. Tolerance max(1e-8 F_iso, 10 SignificantReal) N, at most 200
    /// iterations with step halving. Not converged but at l_M,min: l_M,min is returned with
    /// `at_minimum_fiber_length` set; otherwise an error. With a rigid tendon there is nothing
    /// to solve: the fibre length from the path is returned.
    pub fn equilibrate(&self, path_length_m: f64, activation: f64) -> Result<Equilibrium, EquilibriumError> {
        let p = &self.p;
        let f_iso = p.max_isometric_force_n;
        if p.ignore_tendon_compliance {
            let l_m =
                self.clamp_fiber_length(self.fiber_length_from_tendon_length(path_length_m, p.tendon_slack_length_m));
            return Ok(Equilibrium {
                fiber_length_m: l_m,
                tendon_length_m: p.tendon_slack_length_m,
                force_velocity_multiplier: 1.0,
                ..Default::default()
            });
        }
        let c = &*self.curves;
        let a = self.clamp_activation(activation);
        let tol = self.equilibrium_tolerance_n;
        let l_min = self.min_fiber_length_m;
        let l_opt = p.optimal_fiber_length_m;
        let beta_v = 0.0; // f_iso β ṽ with ṽ = 0
        let f_v = 1.0;

        // position + multipliers + err at l_m
        struct At {
            l_m: f64,
            cos: f64,
            sin: f64,
            l_t: f64,
            df_al: f64,
            f_pe: f64,
            df_pe: f64,
            f_t: f64,
            df_t: f64,
            f_m: f64,
            err: f64,
        }
        let at = |l_m: f64| -> At {
            let pen = self.pennation(l_m);
            let l_t = path_length_m - l_m * pen.cos;
            let l_norm = l_m / l_opt;
            let t_norm = l_t / p.tendon_slack_length_m;
            let (f_al, df_al) = c.active_force_length.eval(l_norm);
            let (f_pe, df_pe) = c.fiber_force_length.eval(l_norm);
            let (f_t, df_t) = c.tendon_force_length.eval(t_norm);
            let f_m = f_iso * (a * f_al * f_v) + (f_iso * f_pe + f_iso * beta_v);
            At {
                l_m,
                cos: pen.cos,
                sin: pen.sin,
                l_t,
                df_al,
                f_pe,
                df_pe,
                f_t,
                df_t,
                f_m,
                err: f_m * pen.cos - f_iso * f_t,
            }
        };
        // partials: dF_M,AT/dl_M - dF_T/dl_M
        let slope = |s: &At| -> f64 {
            let k_m = f_iso * (a * (s.df_al * (1.0 / l_opt)) * f_v + s.df_pe * (1.0 / l_opt));
            let dphi = if self.pennate { self.pennation_derivative(s.l_m) } else { 0.0 };
            let dfmat_dlm = k_m * s.cos - s.f_m * s.sin * dphi;
            let dft_dlt = s.df_t * f_iso / p.tendon_slack_length_m;
            let dft_dlm = dft_dlt * (s.l_m * s.sin * dphi - s.cos);
            dfmat_dlm - dft_dlm
        };

        let mut s = at(self
            .clamp_fiber_length(self.fiber_length_from_tendon_length(path_length_m, 1.01 * p.tendon_slack_length_m)));
        let mut slope_prev = slope(&s);
        let mut err_prev = s.err;
        let mut l_prev = s.l_m;
        let mut iter = 0u32;
        while s.err.abs() > tol && iter < 200 {
            let mut h = 1.0f64;
            // step halving until the residual decreases (runs at least once)
            while s.err.abs() >= err_prev.abs() {
                let delta = -h * err_prev / slope_prev;
                let mut l_m = if delta.abs() > SIGNIFICANT_REAL {
                    l_prev + delta
                } else {
                    h = 0.0;
                    l_prev - sign(delta) * SQRT_EPS
                };
                if l_m < l_min {
                    l_m = l_min;
                }
                s = at(l_m);
                if h <= SQRT_EPS {
                    break;
                }
                h *= 0.5;
            }
            err_prev = s.err;
            l_prev = s.l_m;
            slope_prev = slope(&s);
            iter += 1;
        }
        let mut at_min = false;
        if s.err.abs() < tol {
            // converged
        } else if s.l_m <= l_min {
            s = at(l_min);
            at_min = true;
        } else {
            return Err(EquilibriumError::CannotEquilibrate {
                muscle_model: "Millard2012EquilibriumMuscle",
                path_length_m,
                fiber_length_m: s.l_m,
                residual_n: s.err,
                tolerance_n: tol,
                iterations: iter,
            });
        }
        Ok(Equilibrium {
            fiber_length_m: self.clamp_fiber_length(s.l_m),
            tendon_length_m: s.l_t,
            tendon_force_n: s.f_t * f_iso,
            passive_fiber_force_n: s.f_pe * f_iso,
            force_velocity_multiplier: f_v,
            residual_n: s.err,
            iterations: iter,
            at_minimum_fiber_length: at_min,
        })
    }
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}
