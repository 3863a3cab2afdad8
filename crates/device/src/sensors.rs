//! What the device's controller measures: the assisted joint's angle and speed through an
//! IMU/encoder model, and optionally the cable tension through a load cell, each with seeded
//! Gaussian noise, a bias and quantisation (`measured = round((true + bias + noise) / q) q`).
//! The ideal sensor (all zero) returns the true value unchanged, bit for bit.

use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// One sensor channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorChannel {
    /// Standard deviation of the white Gaussian noise, in the channel's unit.
    pub noise_sd: f64,
    /// Constant offset, in the channel's unit.
    pub bias: f64,
    /// Quantisation step (0: none), in the channel's unit.
    pub resolution: f64,
}

impl SensorChannel {
    /// True when the channel returns the true value unchanged.
    pub fn is_ideal(&self) -> bool {
        self.noise_sd == 0.0 && self.bias == 0.0 && self.resolution == 0.0
    }

    /// The measured value of `x`.
    pub fn measure(&self, x: f64, rng: &mut Rng) -> f64 {
        if self.is_ideal() {
            return x;
        }
        let noisy = x + self.bias + if self.noise_sd > 0.0 { self.noise_sd * rng.normal() } else { 0.0 };
        if self.resolution > 0.0 { (noisy / self.resolution).round() * self.resolution } else { noisy }
    }

    /// Checks the channel's numbers; `key` names it in the message.
    pub fn validate(&self, key: &str) -> Result<(), String> {
        for (k, v) in [("noise_sd", self.noise_sd), ("resolution", self.resolution)] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!("{key}.{k}: expected a finite value >= 0, found {v}"));
            }
        }
        if !self.bias.is_finite() {
            return Err(format!("{key}.bias: expected a finite value, found {}", self.bias));
        }
        Ok(())
    }
}

/// The sensors of the suit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// Joint angle, rad.
    pub angle: SensorChannel,
    /// Joint speed, rad/s.
    pub speed: SensorChannel,
    /// Cable tension (load cell at the anchor), N: used by the tension loop when
    /// `[suit.transmission] tension_feedback = "anchor"`.
    pub tension: SensorChannel,
    /// Seed of the noise.
    pub seed: u64,
}

impl SensorSpec {
    /// A 12-bit absolute encoder on the joint (resolution 2π/4096 rad) with 0.2° of noise, a
    /// MEMS gyroscope for the speed (0.02 rad/s noise, about the white noise of common
    /// consumer IMUs over a 100 Hz band) and a load cell with 0.5 N noise and 0.1 N resolution:
    /// representative figures, not a particular device.
    pub fn realistic() -> Self {
        Self {
            angle: SensorChannel {
                noise_sd: 0.2f64.to_radians(),
                bias: 0.0,
                resolution: std::f64::consts::TAU / 4096.0,
            },
            speed: SensorChannel { noise_sd: 0.02, bias: 0.0, resolution: 0.0 },
            tension: SensorChannel { noise_sd: 0.5, bias: 0.0, resolution: 0.1 },
            seed: 1,
        }
    }

    /// Checks every channel.
    pub fn validate(&self, key: &str) -> Result<(), String> {
        self.angle.validate(&format!("{key}.angle"))?;
        self.speed.validate(&format!("{key}.speed"))?;
        self.tension.validate(&format!("{key}.tension"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_is_exact_and_noise_is_seeded() {
        let mut rng = Rng::new(3);
        let ideal = SensorChannel::default();
        assert_eq!(ideal.measure(0.123456789, &mut rng).to_bits(), 0.123456789f64.to_bits());
        let q = SensorChannel { noise_sd: 0.0, bias: 0.01, resolution: 0.1 };
        assert!((q.measure(0.26, &mut rng) - 0.3).abs() < 1e-15);
        let n = SensorChannel { noise_sd: 0.5, bias: 0.0, resolution: 0.0 };
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        assert_eq!(n.measure(1.0, &mut a), n.measure(1.0, &mut b));
        assert!(
            SensorChannel { noise_sd: -1.0, ..ideal }.validate("suit.sensors.angle").unwrap_err().contains("noise_sd")
        );
    }
}
