//! Constant-thickness (fixed-width parallelogram) pennation model, OpenSim's
//! MuscleFixedWidthPennationModel (Millard et al. 2013, J Biomech Eng 135:021005,
//! doi:10.1115/1.4023390).

use super::thelen2003::Thelen2003;

/// Pennation angle with its sine and cosine.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pennation {
    /// Pennation angle φ (rad).
    pub angle_rad: f64,
    /// sin φ.
    pub sin: f64,
    /// cos φ.
    pub cos: f64,
}

impl Thelen2003 {
    /// Fibre length clamped from below: max(l_M,min, l) (m).
    #[inline]
    pub fn clamp_fiber_length(&self, fiber_length_m: f64) -> f64 {
        self.min_fiber_length_m.max(fiber_length_m)
    }

    /// Pennation angle of a fibre of length `fiber_length_m`: asin(h / l_M), limited to φ_max
    /// (and φ_max at or below l_M,min); identically 0 when φ_opt <= Eps.
    #[inline]
    pub fn pennation(&self, fiber_length_m: f64) -> Pennation {
        if !self.pennate {
            return Pennation { angle_rad: 0.0, sin: 0.0, cos: 1.0 };
        }
        if fiber_length_m > self.min_fiber_length_m {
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

    /// Pennation angle φ(l_M) (rad); see [`Thelen2003::pennation`].
    pub fn pennation_angle_rad(&self, fiber_length_m: f64) -> f64 {
        self.pennation(fiber_length_m).angle_rad
    }

    /// Tendon length L_MT - l_M cos φ (m).
    #[inline]
    pub fn tendon_length_m(&self, path_length_m: f64, fiber_length_m: f64, cos_pennation: f64) -> f64 {
        path_length_m - fiber_length_m * cos_pennation
    }

    /// Fibre length that leaves `tendon_length_m` of tendon on a path of `path_length_m`:
    /// sqrt(h² + x²) with x = L_MT - l_T, or l_M,min when x < l_M,min cos φ_max (m).
    #[inline]
    pub fn fiber_length_from_tendon_length(&self, path_length_m: f64, tendon_length_m: f64) -> f64 {
        let x = path_length_m - tendon_length_m;
        if x >= self.min_fiber_length_along_tendon_m {
            (self.height_m * self.height_m + x * x).sqrt()
        } else {
            self.min_fiber_length_m
        }
    }

    /// Pennation angular velocity φ̇ = -(l̇_M / l_M) tan φ (rad/s); 0 when φ_opt <= Eps.
    pub fn pennation_angular_velocity_rad_per_s(
        &self,
        fiber_length_m: f64,
        fiber_velocity_m_per_s: f64,
        pennation: &Pennation,
    ) -> f64 {
        self.pennation_angular_velocity_impl(fiber_length_m, fiber_velocity_m_per_s, pennation.sin, pennation.cos)
    }

    #[inline]
    pub(super) fn pennation_angular_velocity_impl(&self, l_m: f64, v_m: f64, sin_phi: f64, cos_phi: f64) -> f64 {
        if self.pennate { -(v_m / l_m) * sin_phi / cos_phi } else { 0.0 }
    }

    /// Fibre velocity along the tendon l̇_M cos φ - l_M sin φ φ̇ (m/s).
    pub fn fiber_velocity_along_tendon_m_per_s(
        &self,
        fiber_length_m: f64,
        fiber_velocity_m_per_s: f64,
        pennation: &Pennation,
        pennation_angular_velocity_rad_per_s: f64,
    ) -> f64 {
        fiber_velocity_m_per_s * pennation.cos - fiber_length_m * pennation.sin * pennation_angular_velocity_rad_per_s
    }

    /// Tendon velocity L̇_MT - l̇_M cos φ + l_M sin φ φ̇ (m/s).
    pub fn tendon_velocity_m_per_s(
        &self,
        path_speed_m_per_s: f64,
        fiber_length_m: f64,
        fiber_velocity_m_per_s: f64,
        pennation: &Pennation,
        pennation_angular_velocity_rad_per_s: f64,
    ) -> f64 {
        path_speed_m_per_s - fiber_velocity_m_per_s * pennation.cos
            + fiber_length_m * pennation.sin * pennation_angular_velocity_rad_per_s
    }

    /// Fibre velocity from path and tendon velocities (L̇_MT - l̇_T) cos φ (m/s).
    pub fn fiber_velocity_from_tendon_velocity_m_per_s(
        &self,
        path_speed_m_per_s: f64,
        tendon_velocity_m_per_s: f64,
        cos_pennation: f64,
    ) -> f64 {
        (path_speed_m_per_s - tendon_velocity_m_per_s) * cos_pennation
    }
}
