//! Inversion of first-order muscle activation dynamics over one control step.
//!
//! Dynamics (Thelen 2003, J Biomech Eng 125:70, doi:10.1115/1.1531112, as OpenSim's
//! MuscleFirstOrderActivationDynamicModel; spec thelen2003-muscle.md §6):
//! da/dt = (u - a)/τ(a, u), τ = τ_act (0.5 + 1.5 a) if u > a, else τ_deact / (0.5 + 1.5 a).
//! The CMC-style use of this inversion (choose the excitation that realises the activation demanded by the
//! optimiser at the end of the step) follows Thelen, Anderson & Delp 2003 (J Biomech 36:321,
//! doi:10.1016/S0021-9290(02)00432-3).
//!
//! With u constant over the step the ODE is separable and a never crosses u, so the branch is fixed:
//! - rising (a0 < a1 < u): t(a1) = τ_act [(0.5 + 1.5u) ln((u - a0)/(u - a1)) - 1.5 (a1 - a0)];
//! - falling (u < a1 < a0), by partial fractions 1/((u - a)(0.5 + 1.5a)) = [1/(u - a) + 1.5/(0.5 + 1.5a)]/(0.5 + 1.5u):
//!   t(a1) = τ_deact / (0.5 + 1.5u) · [ln((a0 - u)/(a1 - u)) + ln((0.5 + 1.5a1)/(0.5 + 1.5a0))].
//!
//! Both times decrease monotonically in the distance δ = |u - a1|, from +∞ at δ → 0; the root of
//! t(δ) = h is found by Newton in y = ln δ (where t is nearly linear) safeguarded by bisection.

/// Errors in the activation-dynamics parameters or step data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActivationError {
    /// A time constant is not positive and finite.
    #[error("{what}: expected a finite time constant > 0 s, found {value}")]
    TimeConstant {
        /// Which constant.
        what: &'static str,
        /// Value found (s).
        value: f64,
    },
    /// The minimum activation is outside [0, 1).
    #[error("minimum activation: expected 0 <= a_min < 1, found {0}")]
    MinimumActivation(f64),
    /// The step is not positive and finite.
    #[error("step: expected a finite h > 0 s, found {0}")]
    Step(f64),
    /// An activation is not finite.
    #[error("{what}: expected a finite activation, found {value}")]
    Activation {
        /// Which activation.
        what: &'static str,
        /// Value found.
        value: f64,
    },
}

/// First-order activation dynamics parameters (OpenSim Thelen2003Muscle names in brackets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationDynamics {
    /// τ_act [activation_time_constant] (s); arm26: 0.01.
    pub activation_time_constant_s: f64,
    /// τ_deact [deactivation_time_constant] (s); arm26: 0.04.
    pub deactivation_time_constant_s: f64,
    /// a_min [minimum_activation]; activations and excitations are clamped to [a_min, 1]; arm26: 0.01.
    pub minimum_activation: f64,
}

/// Which excitation limit, if any, was hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitationSaturation {
    /// The target is reached exactly (to round-off).
    None,
    /// The target needs u > 1: u = 1 and the step ends below the target.
    Upper,
    /// The target needs u < a_min: u = a_min and the step ends above the target.
    Lower,
}

/// Result of an inversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExcitationCommand {
    /// Excitation u to hold over the step, in [a_min, 1].
    pub excitation: f64,
    /// Saturation flag.
    pub saturation: ExcitationSaturation,
    /// Activation actually reached at t + h with this u (exact dynamics); equals the clamped target
    /// unless saturated (for the Euler inversion it is the exact-dynamics result of the Euler u).
    pub reached_activation: f64,
    /// Root-finding iterations (0 for closed-form cases).
    pub iterations: usize,
}

impl ActivationDynamics {
    /// Arm26 values (τ_act 0.01 s, τ_deact 0.04 s, a_min 0.01).
    pub const ARM26: Self =
        Self { activation_time_constant_s: 0.01, deactivation_time_constant_s: 0.04, minimum_activation: 0.01 };

    /// Validated constructor.
    pub fn new(
        activation_time_constant_s: f64,
        deactivation_time_constant_s: f64,
        minimum_activation: f64,
    ) -> Result<Self, ActivationError> {
        let s = Self { activation_time_constant_s, deactivation_time_constant_s, minimum_activation };
        s.validate()?;
        Ok(s)
    }

    fn validate(&self) -> Result<(), ActivationError> {
        for (what, value) in [
            ("activation time constant", self.activation_time_constant_s),
            ("deactivation time constant", self.deactivation_time_constant_s),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(ActivationError::TimeConstant { what, value });
            }
        }
        let a_min = self.minimum_activation;
        if !(0.0..1.0).contains(&a_min) {
            return Err(ActivationError::MinimumActivation(a_min));
        }
        Ok(())
    }

    /// Clamp to [a_min, 1].
    #[inline]
    pub fn clamp(&self, a: f64) -> f64 {
        a.clamp(self.minimum_activation, 1.0)
    }

    /// Time constant τ(a, u) (s) at the clamped activation.
    #[inline]
    pub fn time_constant_s(&self, a: f64, u: f64) -> f64 {
        let a = self.clamp(a);
        if u > a {
            self.activation_time_constant_s * (0.5 + 1.5 * a)
        } else {
            self.deactivation_time_constant_s / (0.5 + 1.5 * a)
        }
    }

    /// da/dt (1/s) = (u - a_c)/τ(a_c, u), a_c the clamped activation (OpenSim form).
    #[inline]
    pub fn derivative(&self, a: f64, u: f64) -> f64 {
        let a = self.clamp(a);
        (u - a) / self.time_constant_s(a, u)
    }

    /// Closed-form time (s) for the exact dynamics to carry `a0` to `a1` under constant `u`
    /// (+∞ if unreachable: a1 not strictly between a0 and u, except a1 = a0 which takes 0).
    pub fn time_to_reach_s(&self, a0: f64, a1: f64, u: f64) -> f64 {
        if a1 == a0 {
            return 0.0;
        }
        if a1 > a0 {
            if u <= a1 {
                return f64::INFINITY;
            }
            self.rise_time(a0, a1, u - a1)
        } else {
            if u >= a1 {
                return f64::INFINITY;
            }
            self.fall_time(a0, a1, a1 - u)
        }
    }

    /// Rising time with δ = u - a1 > 0 (given directly for precision), and its derivative wrt δ.
    fn rise_time(&self, a0: f64, a1: f64, delta: f64) -> f64 {
        let u = a1 + delta;
        let gap = a1 - a0;
        self.activation_time_constant_s * ((0.5 + 1.5 * u) * (gap / delta).ln_1p() - 1.5 * gap)
    }
    fn rise_time_ddelta(&self, a0: f64, a1: f64, delta: f64) -> f64 {
        let u = a1 + delta;
        let gap = a1 - a0;
        let log = (gap / delta).ln_1p();
        // d/dδ [(0.5+1.5u) ln((δ+gap)/δ)] = 1.5 ln(..) + (0.5+1.5u)(1/(δ+gap) - 1/δ)
        self.activation_time_constant_s * (1.5 * log + (0.5 + 1.5 * u) * (1.0 / (delta + gap) - 1.0 / delta))
    }
    /// Falling time with δ = a1 - u > 0.
    fn fall_time(&self, a0: f64, a1: f64, delta: f64) -> f64 {
        let u = a1 - delta;
        let gap = a0 - a1;
        let c = ((0.5 + 1.5 * a1) / (0.5 + 1.5 * a0)).ln();
        self.deactivation_time_constant_s * ((gap / delta).ln_1p() + c) / (0.5 + 1.5 * u)
    }
    fn fall_time_ddelta(&self, a0: f64, a1: f64, delta: f64) -> f64 {
        let u = a1 - delta;
        let gap = a0 - a1;
        let c = ((0.5 + 1.5 * a1) / (0.5 + 1.5 * a0)).ln();
        let l = (gap / delta).ln_1p() + c;
        let dl = 1.0 / (delta + gap) - 1.0 / delta;
        let q = 0.5 + 1.5 * u;
        // du/dδ = -1, so d(1/q)/dδ = +1.5/q²
        self.deactivation_time_constant_s * (dl / q + 1.5 * l / (q * q))
    }

    /// Activation reached after `h_s` seconds from `a0` under constant `u` (exact dynamics;
    /// a0 clamped, u clamped to [a_min, 1]).
    pub fn activation_after(&self, a0: f64, u: f64, h_s: f64) -> Result<f64, ActivationError> {
        self.validate()?;
        check_step(h_s)?;
        check_finite("a0", a0)?;
        check_finite("u", u)?;
        let a0 = self.clamp(a0);
        let u = self.clamp(u);
        if u == a0 {
            return Ok(a0);
        }
        // bisection on the end activation a1 between a0 and u: time_to_reach is monotone in a1
        let (mut lo, mut hi) = if u > a0 { (a0, u) } else { (u, a0) };
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let t = self.time_to_reach_s(a0, mid, u);
            let before = t < h_s; // the trajectory passes mid before t + h
            if (u > a0) == before {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(0.5 * (lo + hi))
    }

    /// Exact inversion: the constant excitation that carries `a0` to `a1_target` in `h_s` seconds.
    /// Both activations are clamped to [a_min, 1]; u is clamped to [a_min, 1] with a saturation flag.
    pub fn invert_exact(&self, a0: f64, a1_target: f64, h_s: f64) -> Result<ExcitationCommand, ActivationError> {
        self.validate()?;
        check_step(h_s)?;
        check_finite("a0", a0)?;
        check_finite("a1", a1_target)?;
        let a0 = self.clamp(a0);
        let a1 = self.clamp(a1_target);
        if a1 == a0 {
            return Ok(ExcitationCommand {
                excitation: a0,
                saturation: ExcitationSaturation::None,
                reached_activation: a0,
                iterations: 0,
            });
        }
        let rising = a1 > a0;
        let delta_max = if rising { 1.0 - a1 } else { a1 - self.minimum_activation };
        let time = |d: f64| {
            if rising { self.rise_time(a0, a1, d) } else { self.fall_time(a0, a1, d) }
        };
        let dtime = |d: f64| {
            if rising { self.rise_time_ddelta(a0, a1, d) } else { self.fall_time_ddelta(a0, a1, d) }
        };
        // even the limiting excitation is too slow: saturate
        if delta_max <= 0.0 || time(delta_max) > h_s {
            let u = if rising { 1.0 } else { self.minimum_activation };
            return Ok(ExcitationCommand {
                excitation: u,
                saturation: if rising { ExcitationSaturation::Upper } else { ExcitationSaturation::Lower },
                reached_activation: self.activation_after(a0, u, h_s)?,
                iterations: 0,
            });
        }
        // root of time(e^y) = h on y in (y_lo, y_hi]; time decreases in y
        let mut y_hi = delta_max.ln();
        let mut y_lo = f64::MIN_POSITIVE.ln();
        if time(y_lo.exp()) <= h_s {
            // the target is reached with u indistinguishable from a1
            let u = a1;
            return Ok(ExcitationCommand {
                excitation: u,
                saturation: ExcitationSaturation::None,
                reached_activation: a1,
                iterations: 0,
            });
        }
        let mut y = y_hi;
        let mut iterations = 0;
        while iterations < 200 {
            iterations += 1;
            let d = y.exp();
            let f = time(d) - h_s;
            if f.abs() <= 1e-15 * h_s {
                break;
            }
            if f > 0.0 {
                y_lo = y;
            } else {
                y_hi = y;
            }
            // d time / dy = d time/dδ · δ
            let slope = dtime(d) * d;
            let newton = if slope < 0.0 { y - f / slope } else { f64::NAN };
            if (newton - y).abs() <= 1e-15 * (1.0 + y.abs()) {
                y = newton;
                break;
            }
            let next = if newton > y_lo && newton < y_hi { newton } else { 0.5 * (y_lo + y_hi) };
            if y_hi - y_lo <= 1e-15 * (1.0 + y.abs()) {
                break;
            }
            y = next;
        }
        let d = y.exp();
        let u = if rising { a1 + d } else { a1 - d };
        Ok(ExcitationCommand {
            excitation: u.clamp(self.minimum_activation, 1.0),
            saturation: ExcitationSaturation::None,
            reached_activation: a1,
            iterations,
        })
    }

    /// One-step forward-Euler inversion u = a + τ(a, a_des)(a_des - a)/h, clamped to [a_min, 1]
    /// (a and a_des clamped first). `reached_activation` is the exact-dynamics result of that u.
    pub fn invert_euler(&self, a0: f64, a1_target: f64, h_s: f64) -> Result<ExcitationCommand, ActivationError> {
        self.validate()?;
        check_step(h_s)?;
        check_finite("a0", a0)?;
        check_finite("a1", a1_target)?;
        let a0 = self.clamp(a0);
        let a1 = self.clamp(a1_target);
        let raw = a0 + self.time_constant_s(a0, a1) * (a1 - a0) / h_s;
        let (u, saturation) = if raw > 1.0 {
            (1.0, ExcitationSaturation::Upper)
        } else if raw < self.minimum_activation {
            (self.minimum_activation, ExcitationSaturation::Lower)
        } else {
            (raw, ExcitationSaturation::None)
        };
        Ok(ExcitationCommand {
            excitation: u,
            saturation,
            reached_activation: self.activation_after(a0, u, h_s)?,
            iterations: 0,
        })
    }
}

fn check_step(h: f64) -> Result<(), ActivationError> {
    if h > 0.0 && h.is_finite() { Ok(()) } else { Err(ActivationError::Step(h)) }
}

fn check_finite(what: &'static str, value: f64) -> Result<(), ActivationError> {
    if value.is_finite() { Ok(()) } else { Err(ActivationError::Activation { what, value }) }
}
