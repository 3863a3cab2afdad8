//! A Bowden-cable transmission: motor and spool, sheath friction, cable stretch and slack, a
//! tension loop with a stated bandwidth, a control delay, and the motor's electrical power.
//!
//! Per cable (SI units; x = cable reeled in at the spool since the start, m; L = the cable path's
//! length between its anchors, m, from the body):
//! - stretch δ = L - L_free,0 + x, anchor tension `T_a = k max(δ, 0)` (a cable pushes nothing:
//!   slack while δ <= 0), with `L_free,0` set at the start so that `T_a = pretension`;
//! - sheath (capstan / Euler-Eytelwein law with a smooth transition through stiction): the
//!   motor-side tension `T_m = T_a exp(μθ tanh(v / v_s))`, v = ẋ: while the motor reels in (v > 0)
//!   `T_a = T_m e^{-μθ}`, while the cable is pulled out (v < 0) `T_a = T_m e^{+μθ}`, and for
//!   |v| << v_s no loss;
//! - the drive (spool speed control with a proportional tension loop): `v = v_max tanh(K (T* -
//!   T_fb) / v_max)` with `K = 2π f_bw / k`, so that for a still limb and no friction the tension
//!   follows its command T* as a first-order system of bandwidth f_bw (dT/dt = k (L̇ + v));
//!   `T_fb` is the motor-side tension (estimated from the motor current) or, with a load cell,
//!   the anchor tension; T* is the controller's tension clamped to [0, T_max] and delayed by the
//!   control delay;
//! - powers: motor (into the cable) `T_m v`, sheath friction `(T_m - T_a) v >= 0`, at the anchors
//!   (on the body) `-T_a L̇`, elastic energy `k max(δ, 0)² / 2`, so that motor work = anchor work +
//!   friction loss + elastic energy change exactly; electrical (DC motor, no regeneration)
//!   `max(0, i² R + T_m v)` with the motor current `i = T_m r_spool / (N k_t)`.
//!
//! Infinite stiffness and bandwidth give the ideal cable: `T_a = T*` at once, no states.

use serde::{Deserialize, Serialize};

/// Where the tension loop measures the tension.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TensionFeedback {
    /// At the motor (from its current): the sheath's loss is not seen by the loop.
    #[default]
    Motor,
    /// A load cell at the anchor: the loop makes up for the sheath's loss.
    Anchor,
}

/// The transmission's parameters (`[suit.transmission]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransmissionSpec {
    /// Sheath friction coefficient μ (PTFE-lined steel-wire Bowden sheath: 0.1-0.2).
    pub friction_coefficient: f64,
    /// Total wrap angle of the sheath along its route θ, degrees.
    pub wrap_angle_deg: f64,
    /// Cable speed below which the friction fades out smoothly (the stiction transition), m/s.
    pub stiction_speed_m_per_s: f64,
    /// Series stiffness of cable, sheath and strap, N/m (`inf`: inextensible).
    pub stiffness_n_per_m: f64,
    /// Tension at the start, N.
    pub pretension_n: f64,
    /// Bandwidth of the tension loop, Hz (`inf`: ideal).
    pub tension_bandwidth_hz: f64,
    /// Peak tension the drive commands, N.
    pub peak_tension_n: f64,
    /// Largest cable speed at the spool, m/s (the motor's speed limit).
    pub max_cable_speed_m_per_s: f64,
    /// Delay between the controller's command and the drive, s.
    pub delay_s: f64,
    /// Where the loop measures tension.
    pub tension_feedback: TensionFeedback,
    /// Spool radius, m.
    pub spool_radius_m: f64,
    /// Gear ratio between motor and spool.
    pub gear_ratio: f64,
    /// Motor torque constant, N m/A.
    pub torque_constant_n_m_per_a: f64,
    /// Motor winding resistance, Ω.
    pub winding_resistance_ohm: f64,
}

impl Default for TransmissionSpec {
    fn default() -> Self {
        Self::realistic()
    }
}

impl TransmissionSpec {
    /// The published figures the issue asks for (issue 11; each a representative value, not one
    /// device): sheath friction μ = 0.18 over 220° of total bend (μθ = 0.69, so e^{-μθ} = 50 %:
    /// elbow exosuits lose 40-60 % of the motor's tension in the sheath), stiffness 20 N/mm
    /// (cable, sheath compression and strap), pretension 5 N, a tension loop of 4 Hz bandwidth
    /// (3.7 Hz measured on one elbow exosuit), peak tension 200 N, 20 ms control delay, motor
    /// feedback (no load cell), a 0.5 m/s cable speed limit, and a 70 W-class brushless motor
    /// (k_t 0.0369 N m/A, R 0.6 Ω) through a 35:1 gearbox onto a 15 mm spool.
    pub fn realistic() -> Self {
        Self {
            friction_coefficient: 0.18,
            wrap_angle_deg: 220.0,
            stiction_speed_m_per_s: 0.005,
            stiffness_n_per_m: 20_000.0,
            pretension_n: 5.0,
            tension_bandwidth_hz: 4.0,
            peak_tension_n: 200.0,
            max_cable_speed_m_per_s: 0.5,
            delay_s: 0.02,
            tension_feedback: TensionFeedback::Motor,
            spool_radius_m: 0.015,
            gear_ratio: 35.0,
            torque_constant_n_m_per_a: 0.0369,
            winding_resistance_ohm: 0.6,
        }
    }

    /// Friction 0, infinite stiffness and bandwidth, no delay, no pretension: the ideal cable.
    pub fn ideal() -> Self {
        Self {
            friction_coefficient: 0.0,
            stiffness_n_per_m: f64::INFINITY,
            pretension_n: 0.0,
            tension_bandwidth_hz: f64::INFINITY,
            peak_tension_n: f64::INFINITY,
            max_cable_speed_m_per_s: f64::INFINITY,
            delay_s: 0.0,
            ..Self::realistic()
        }
    }

    /// μθ (θ in radians).
    pub fn mu_theta(&self) -> f64 {
        self.friction_coefficient * self.wrap_angle_deg.to_radians()
    }

    /// True when the cable has no dynamics of its own (infinite stiffness or bandwidth).
    pub fn is_algebraic(&self) -> bool {
        self.stiffness_n_per_m.is_infinite() || self.tension_bandwidth_hz.is_infinite()
    }

    /// Checks every number; errors name the key (`key` is the section's, e.g. `suit.transmission`).
    pub fn validate(&self, key: &str) -> Result<(), String> {
        let nonneg = |k: &str, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("{key}.{k}: expected a finite value >= 0, found {v}"))
            }
        };
        let positive_or_inf = |k: &str, v: f64| {
            if v > 0.0 { Ok(()) } else { Err(format!("{key}.{k}: expected a value > 0 (or inf), found {v}")) }
        };
        let positive = |k: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("{key}.{k}: expected a finite value > 0, found {v}"))
            }
        };
        nonneg("friction_coefficient", self.friction_coefficient)?;
        nonneg("wrap_angle_deg", self.wrap_angle_deg)?;
        positive("stiction_speed_m_per_s", self.stiction_speed_m_per_s)?;
        positive_or_inf("stiffness_n_per_m", self.stiffness_n_per_m)?;
        nonneg("pretension_n", self.pretension_n)?;
        positive_or_inf("tension_bandwidth_hz", self.tension_bandwidth_hz)?;
        positive_or_inf("peak_tension_n", self.peak_tension_n)?;
        positive_or_inf("max_cable_speed_m_per_s", self.max_cable_speed_m_per_s)?;
        nonneg("delay_s", self.delay_s)?;
        positive("spool_radius_m", self.spool_radius_m)?;
        positive("gear_ratio", self.gear_ratio)?;
        positive("torque_constant_n_m_per_a", self.torque_constant_n_m_per_a)?;
        nonneg("winding_resistance_ohm", self.winding_resistance_ohm)?;
        if self.pretension_n > self.peak_tension_n {
            return Err(format!(
                "{key}.pretension_n: expected at most peak_tension_n ({}), found {}",
                self.peak_tension_n, self.pretension_n
            ));
        }
        Ok(())
    }

    /// The command the drive acts on: the controller's tension clamped to [0, peak].
    pub fn clamp_command(&self, tension_n: f64) -> f64 {
        tension_n.clamp(0.0, self.peak_tension_n)
    }

    /// The anchor tension for stretch `delta_m` (0 while slack), N.
    pub fn anchor_tension_n(&self, delta_m: f64) -> f64 {
        self.stiffness_n_per_m * delta_m.max(0.0)
    }

    /// The motor-side tension for an anchor tension and spool speed (capstan with the smooth
    /// stiction transition), N.
    pub fn motor_tension_n(&self, anchor_n: f64, spool_speed_m_per_s: f64) -> f64 {
        anchor_n * (self.mu_theta() * (spool_speed_m_per_s / self.stiction_speed_m_per_s).tanh()).exp()
    }

    /// Small-signal gain of the tension loop K = 2π f_bw / k, m/(N s).
    pub fn loop_gain(&self) -> f64 {
        std::f64::consts::TAU * self.tension_bandwidth_hz / self.stiffness_n_per_m
    }

    /// The motor's electrical power for a motor-side tension and spool speed (no regeneration), W.
    pub fn electrical_power_w(&self, motor_tension_n: f64, spool_speed_m_per_s: f64) -> f64 {
        let current_a = motor_tension_n * self.spool_radius_m / (self.gear_ratio * self.torque_constant_n_m_per_a);
        (current_a * current_a * self.winding_resistance_ohm + motor_tension_n * spool_speed_m_per_s).max(0.0)
    }

    /// One cable's rates at stretch `delta_m`, path speed `path_speed_m_per_s` (L̇) and delayed,
    /// clamped command `command_n`.
    pub fn rates(&self, command_n: f64, delta_m: f64, path_speed_m_per_s: f64) -> CableRates {
        let anchor = self.anchor_tension_n(delta_m);
        let k = self.loop_gain();
        let vmax = self.max_cable_speed_m_per_s;
        let speed =
            |fb: f64| if vmax.is_finite() { vmax * (k * (command_n - fb) / vmax).tanh() } else { k * (command_n - fb) };
        let v = if self.tension_feedback == TensionFeedback::Motor && self.mu_theta() > 0.0 && anchor > 0.0 {
            // the loop sees the motor-side tension, which depends on the spool speed through the
            // sheath: v solves v = g(v) = speed(T_m(T_a, v)), g decreasing, so the root is unique
            // and lies in [g(+inf), g(-inf)]; safeguarded Newton on f(v) = v - g(v)
            let mt = self.mu_theta();
            let (mut lo, mut hi) = (speed(anchor * mt.exp()), speed(anchor * (-mt).exp()));
            let mut v = speed(anchor);
            for _ in 0..60 {
                let th = (v / self.stiction_speed_m_per_s).tanh();
                let fb = anchor * (mt * th).exp();
                let arg = k * (command_n - fb);
                let (g, dg_dfb) = if vmax.is_finite() {
                    let t = (arg / vmax).tanh();
                    (vmax * t, -k * (1.0 - t * t))
                } else {
                    (arg, -k)
                };
                let f = v - g;
                if f <= 0.0 {
                    lo = v;
                } else {
                    hi = v;
                }
                let dfb_dv = fb * mt * (1.0 - th * th) / self.stiction_speed_m_per_s;
                let df = 1.0 - dg_dfb * dfb_dv;
                let newton = v - f / df;
                let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
                if (next - v).abs() <= 1e-15 * (1.0 + v.abs()) || hi - lo <= 1e-15 * (1.0 + v.abs()) {
                    v = next;
                    break;
                }
                v = next;
            }
            v
        } else {
            speed(anchor)
        };
        let motor = self.motor_tension_n(anchor, v);
        CableRates {
            spool_speed_m_per_s: v,
            anchor_tension_n: anchor,
            motor_tension_n: motor,
            motor_power_w: motor * v,
            friction_power_w: (motor - anchor) * v,
            anchor_power_w: -anchor * path_speed_m_per_s,
            electrical_power_w: self.electrical_power_w(motor, v),
        }
    }
}

/// What one cable does at an instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CableRates {
    /// Spool speed ẋ (cable reeled in per second), m/s.
    pub spool_speed_m_per_s: f64,
    /// Tension at the anchors, N.
    pub anchor_tension_n: f64,
    /// Tension at the motor, N.
    pub motor_tension_n: f64,
    /// Power the motor puts into the cable, W.
    pub motor_power_w: f64,
    /// Power lost in the sheath, W (>= 0).
    pub friction_power_w: f64,
    /// Power delivered to the body at the anchors, W.
    pub anchor_power_w: f64,
    /// Electrical power drawn by the motor, W (>= 0).
    pub electrical_power_w: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capstan_ratio_is_exact_in_both_directions() {
        let t = TransmissionSpec::realistic();
        let mt = t.mu_theta();
        // fast reeling in: anchor = motor e^{-μθ}; fast paying out: anchor = motor e^{+μθ}
        let fast = 100.0 * t.stiction_speed_m_per_s; // tanh(100) = 1 in f64
        let a = 80.0;
        assert_eq!((a * mt.exp()).to_bits(), t.motor_tension_n(a, fast).to_bits());
        assert_eq!((a * (-mt).exp()).to_bits(), t.motor_tension_n(a, -fast).to_bits());
        assert!((t.motor_tension_n(a, 0.0) - a).abs() == 0.0, "no loss at rest");
        assert!(((-mt).exp() - 0.5).abs() < 0.003, "the default routing's efficiency is 50 %");
        // friction dissipates at every speed
        for v in [-1.0, -0.01, -1e-4, 0.0, 1e-4, 0.01, 1.0] {
            let m = t.motor_tension_n(80.0, v);
            assert!((m - 80.0) * v >= 0.0);
        }
        // the spool speed solves the loop with the motor-side tension it implies
        for (cmd, delta) in [(50.0, 0.004), (200.0, 0.001), (0.0, 0.01), (120.0, 0.006)] {
            let r = t.rates(cmd, delta, 0.0);
            assert!(r.friction_power_w >= 0.0);
            let k = t.loop_gain();
            let g = t.max_cable_speed_m_per_s * (k * (cmd - r.motor_tension_n) / t.max_cable_speed_m_per_s).tanh();
            assert!((r.spool_speed_m_per_s - g).abs() < 1e-14, "{r:?}");
        }
    }

    #[test]
    fn tension_is_never_negative_and_the_loop_has_its_bandwidth() {
        let t = TransmissionSpec {
            friction_coefficient: 0.0,
            max_cable_speed_m_per_s: f64::INFINITY,
            ..TransmissionSpec::realistic()
        };
        for d in [-0.01, -1e-9, 0.0, 1e-6, 0.01] {
            assert!(t.anchor_tension_n(d) >= 0.0);
        }
        // still path, no friction: dT/dt = k v = 2π f (T* - T)
        let r = t.rates(100.0, 0.001, 0.0);
        let dt_dt = t.stiffness_n_per_m * r.spool_speed_m_per_s;
        let expected = std::f64::consts::TAU * 4.0 * (100.0 - 20.0);
        assert!((dt_dt - expected).abs() < 1e-9 * expected, "{dt_dt} vs {expected}");
        assert!(TransmissionSpec::ideal().is_algebraic() && !TransmissionSpec::realistic().is_algebraic());
        assert!(
            TransmissionSpec { pretension_n: 300.0, ..TransmissionSpec::realistic() }
                .validate("suit.transmission")
                .unwrap_err()
                .contains("pretension_n")
        );
        assert!(TransmissionSpec { stiffness_n_per_m: 0.0, ..TransmissionSpec::realistic() }.validate("t").is_err());
    }
}
