//! First-order activation dynamics of Thelen 2003 (Thelen 2003, J Biomech Eng 125:70,
//! doi:10.1115/1.1531112), OpenSim's MuscleFirstOrderActivationDynamicModel.

use super::thelen2003::Thelen2003;

impl Thelen2003 {
    /// Derivative of the raw activation state (1/s) for excitation `excitation` (unclamped):
    /// a_c = clamp(a_min, a, 1); τ = τ_a(0.5 + 1.5 a_c) if u > a_c, else τ_d/(0.5 + 1.5 a_c);
    /// ȧ = (u - a_c)/τ.
    ///
    /// The raw state is not driven back into [a_min, 1]: below a_min with u < a_min the result
    /// is the negative constant (u - a_min)(0.5 + 1.5 a_min)/τ_d, so a stored state keeps
    /// falling (as in OpenSim 4.6). Do not clamp or reset the state.
    #[inline]
    pub fn activation_derivative(&self, activation_state: f64, excitation: f64) -> f64 {
        self.activation_derivative_clamped(self.clamp_activation(activation_state), excitation)
    }

    #[inline]
    pub(super) fn activation_derivative_clamped(&self, a_c: f64, u: f64) -> f64 {
        let k = 0.5 + 1.5 * a_c;
        let tau = if u > a_c { self.p.activation_time_constant_s * k } else { self.p.deactivation_time_constant_s / k };
        (u - a_c) / tau
    }
}
