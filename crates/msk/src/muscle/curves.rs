//! Thelen 2003 curves (Thelen 2003, J Biomech Eng 125:70, doi:10.1115/1.1531112) as OpenSim
//! evaluates them: Gaussian active force-length, exponential passive force-length, exponential
//! toe + linear tendon, and the inverted force-velocity relation with linear extrapolation
//! (Millard et al. 2013, doi:10.1115/1.4023390).

use super::SIGNIFICANT_REAL;
use super::thelen2003::Thelen2003;

/// Tendon toe shape factor k_toe.
pub(super) const K_TOE: f64 = 3.0;
/// Normalised tendon force at the end of the toe region.
pub(super) const F_TOE: f64 = 0.33;

/// Converged result of [`Thelen2003::calc_fv_inv`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FvInverse {
    /// Force-velocity multiplier f_V = max(0, x / (a f_AL)).
    pub force_velocity_multiplier: f64,
    /// Last velocity residual l̃̇(x) - l̃̇_target (units of v_max).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: u32,
}

/// Non-convergence of the force-velocity inverse (OpenSim throws "failed to converge").
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum FvInverseError {
    /// The Newton iteration hit its limit.
    #[error(
        "Thelen2003 force-velocity inverse: expected |residual| < {tolerance} within {iterations} \
         iterations, found residual {residual} (normalised velocity target {target})"
    )]
    NotConverged {
        /// Target normalised fibre velocity (units of v_max).
        target: f64,
        /// Tolerance on the normalised velocity.
        tolerance: f64,
        /// Iterations performed.
        iterations: u32,
        /// Last residual.
        residual: f64,
        /// f_V of the last iterate, max(0, x / (a f_AL)).
        last_multiplier: f64,
    },
}

impl Thelen2003 {
    /// Active force-length multiplier f_AL(l̃) = exp(-(l̃-1)²/γ).
    #[inline]
    pub fn active_force_length(&self, normalized_fiber_length: f64) -> f64 {
        let d = normalized_fiber_length - 1.0;
        (-(d * d) / self.p.kshape_active).exp()
    }

    /// d f_AL / d l̃ = -2(l̃-1)/γ f_AL.
    pub fn active_force_length_derivative(&self, normalized_fiber_length: f64) -> f64 {
        self.active_force_length_derivative_from(
            normalized_fiber_length,
            self.active_force_length(normalized_fiber_length),
        )
    }

    /// d f_AL / d l̃ reusing an already computed f_AL.
    #[inline]
    pub(super) fn active_force_length_derivative_from(&self, l_norm: f64, f_al: f64) -> f64 {
        -2.0 * (l_norm - 1.0) / self.p.kshape_active * f_al
    }

    /// Passive force-length multiplier f_PE(l̃) = (exp(k_PE(l̃-1)/ε0_M) - 1)/(exp(k_PE) - 1) for
    /// l̃ > 1, else 0.
    #[inline]
    pub fn passive_force_length(&self, normalized_fiber_length: f64) -> f64 {
        if normalized_fiber_length > 1.0 {
            ((self.p.kshape_passive * (normalized_fiber_length - 1.0) / self.p.fmax_muscle_strain).exp() - 1.0)
                / self.passive_denominator
        } else {
            0.0
        }
    }

    /// d f_PE / d l̃ = k_PE/ε0_M exp(k_PE(l̃-1)/ε0_M)/(exp(k_PE)-1) for l̃ > 1, else 0.
    #[inline]
    pub fn passive_force_length_derivative(&self, normalized_fiber_length: f64) -> f64 {
        self.passive_force_length_with_derivative(normalized_fiber_length).1
    }

    /// (f_PE, d f_PE / d l̃) with a single exp.
    #[inline]
    pub fn passive_force_length_with_derivative(&self, normalized_fiber_length: f64) -> (f64, f64) {
        if normalized_fiber_length > 1.0 {
            let k_over_e0 = self.p.kshape_passive / self.p.fmax_muscle_strain;
            let e = (self.p.kshape_passive * (normalized_fiber_length - 1.0) / self.p.fmax_muscle_strain).exp();
            ((e - 1.0) / self.passive_denominator, k_over_e0 * e / self.passive_denominator)
        } else {
            (0.0, 0.0)
        }
    }

    /// Normalised tendon force f_T(ε): linear k_lin(ε - ε_toe) + F_toe above ε_toe,
    /// F_toe/(e³-1)(exp(3ε/ε_toe) - 1) in the toe, 0 for ε <= 0.
    #[inline]
    pub fn tendon_force_length(&self, tendon_strain: f64) -> f64 {
        let x = tendon_strain;
        if x > self.eps_toe {
            self.k_lin * (x - self.eps_toe) + F_TOE
        } else if x > 0.0 {
            self.toe_scale * ((K_TOE * x / self.eps_toe).exp() - 1.0)
        } else {
            0.0
        }
    }

    /// d f_T / d ε: k_lin, F_toe/(e³-1)(3/ε_toe) exp(3ε/ε_toe), or 0.
    #[inline]
    pub fn tendon_force_length_derivative(&self, tendon_strain: f64) -> f64 {
        self.tendon_force_length_with_derivative(tendon_strain).1
    }

    /// (f_T, d f_T / d ε) with at most one exp.
    #[inline]
    pub fn tendon_force_length_with_derivative(&self, tendon_strain: f64) -> (f64, f64) {
        let x = tendon_strain;
        if x > self.eps_toe {
            (self.k_lin * (x - self.eps_toe) + F_TOE, self.k_lin)
        } else if x > 0.0 {
            let e = (K_TOE * x / self.eps_toe).exp();
            (self.toe_scale * (e - 1.0), self.toe_scale * (K_TOE / self.eps_toe) * e)
        } else {
            (0.0, 0.0)
        }
    }

    /// Normalised fibre velocity l̃̇(F_m) (units of v_max, negative = shortening) of the
    /// inverted Thelen force-velocity relation, for clamped activation `activation`, active
    /// force-length multiplier `f_al` and normalised active fibre force `f_m` = a f_AL f_V.
    /// Linear extrapolation below 0 and above θ_ext F_len a f_AL.
    #[inline]
    pub fn normalized_fiber_velocity(&self, activation: f64, f_al: f64, f_m: f64) -> f64 {
        self.fiber_velocity_fn(activation, f_al, f_m, false).0
    }

    /// d l̃̇ / d F_m of [`Thelen2003::normalized_fiber_velocity`] (constant slope in the
    /// extrapolation ranges).
    #[inline]
    pub fn normalized_fiber_velocity_derivative(&self, activation: f64, f_al: f64, f_m: f64) -> f64 {
        self.fiber_velocity_fn(activation, f_al, f_m, true).1
    }

    /// (l̃̇, d l̃̇/dF_m); the derivative is computed only when `with_derivative`.
    #[inline]
    pub(super) fn fiber_velocity_fn(&self, a: f64, f_al: f64, f_m: f64, with_derivative: bool) -> (f64, f64) {
        let p = &self.p;
        let afl = a * f_al;
        let c = 0.25 + 0.75 * a;
        let asy_e = afl * p.flen;
        let thresh = asy_e * p.fv_linear_extrap_threshold;
        if f_m > 0.0 && f_m < thresh {
            let (b, db) = if f_m <= afl {
                (afl + f_m / p.af, 1.0 / p.af)
            } else {
                (self.ecc_factor * (afl * p.flen - f_m) / self.flen_minus_one, -self.ecc_factor / self.flen_minus_one)
            };
            let v = c * (f_m - afl) / b;
            let dv = if with_derivative { c / b - (c * (f_m - afl) / (b * b)) * db } else { 0.0 };
            (v, dv)
        } else {
            // linear extrapolation about the end of the normal range
            let f0 = if f_m <= 0.0 { 0.0 } else { thresh };
            let (b, db) = if f0 <= afl {
                (afl + f0 / p.af, 1.0 / p.af)
            } else {
                (self.ecc_factor * (afl * p.flen - f0) / self.flen_minus_one, -self.ecc_factor / self.flen_minus_one)
            };
            let v0 = c * (f0 - afl) / b;
            let slope = c / b - (c * (f0 - afl) / (b * b)) * db;
            (v0 + slope * (f_m - f0), slope)
        }
    }

    /// Force-velocity multiplier f_V that produces the normalised fibre velocity
    /// `normalized_fiber_velocity` (OpenSim calcfvInv): Newton on x = a f_AL f_V from x = a f_AL,
    /// while |l̃̇(x) - target| >= `tolerance` and fewer than `max_iterations` iterations (each
    /// iteration updates x, also the last one). Returns max(0, x/(a f_AL)).
    pub fn calc_fv_inv(
        &self,
        activation: f64,
        f_al: f64,
        normalized_fiber_velocity: f64,
        tolerance: f64,
        max_iterations: u32,
    ) -> Result<FvInverse, FvInverseError> {
        let afl = activation * f_al;
        let mut x = afl;
        let mut err = 1.0f64;
        let mut iter = 0u32;
        while err.abs() >= tolerance && iter < max_iterations {
            let (v, dv) = self.fiber_velocity_fn(activation, f_al, x, true);
            err = v - normalized_fiber_velocity;
            if dv.abs() > SIGNIFICANT_REAL {
                x -= err / dv;
            }
            iter += 1;
        }
        let f_v = (x / afl).max(0.0);
        if err.abs() < tolerance {
            Ok(FvInverse { force_velocity_multiplier: f_v, residual: err, iterations: iter })
        } else {
            Err(FvInverseError::NotConverged {
                target: normalized_fiber_velocity,
                tolerance,
                iterations: iter,
                residual: err,
                last_multiplier: f_v,
            })
        }
    }
}
