//! The integrated state `y = [q, u, (activation, fibre length) per muscle]` and its time.

use crate::ids::MuscleId;
use crate::model::Model;

/// The minimal integrated state of a model, plus time. Layout (OpenSim 4.x state order):
/// coordinates `q` (rad or m), speeds `u`, then for each muscle in ForceSet order its
/// activation and fibre length (m). Locked coordinates keep their value with `u = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// The state vector.
    pub y: Vec<f64>,
}

impl State {
    /// The model's default state at t = 0: coordinate defaults (`default_value`,
    /// `default_speed_value`; speed 0 if locked), each muscle's `default_activation` and
    /// `default_fiber_length` (not yet equilibrated).
    pub fn default_for(model: &Model) -> State {
        let nq = model.nq();
        let mut y = vec![0.0; model.n_states()];
        for (i, c) in model.coordinates.iter().enumerate() {
            y[i] = c.default_value;
            y[nq + i] = if c.locked { 0.0 } else { c.default_speed };
        }
        for (m, muscle) in model.muscles.iter().enumerate() {
            let id = MuscleId::from_index(m);
            y[model.activation_index(id)] = muscle.default_activation;
            y[model.fiber_length_index(id)] = muscle.default_fiber_length_m;
        }
        State { t: 0.0, y }
    }

    /// Generalised coordinates.
    #[inline]
    pub fn q<'a>(&'a self, model: &Model) -> &'a [f64] {
        &self.y[..model.nq()]
    }

    /// Generalised coordinates, mutable.
    #[inline]
    pub fn q_mut<'a>(&'a mut self, model: &Model) -> &'a mut [f64] {
        let n = model.nq();
        &mut self.y[..n]
    }

    /// Generalised speeds.
    #[inline]
    pub fn u<'a>(&'a self, model: &Model) -> &'a [f64] {
        let n = model.nq();
        &self.y[n..2 * n]
    }

    /// Generalised speeds, mutable.
    #[inline]
    pub fn u_mut<'a>(&'a mut self, model: &Model) -> &'a mut [f64] {
        let n = model.nq();
        &mut self.y[n..2 * n]
    }

    /// The raw activation state of muscle `m` (may fall below the minimum activation; the
    /// muscle uses the clamped value).
    #[inline]
    pub fn activation(&self, model: &Model, m: MuscleId) -> f64 {
        self.y[model.activation_index(m)]
    }

    /// Set the activation state of muscle `m`.
    #[inline]
    pub fn set_activation(&mut self, model: &Model, m: MuscleId, a: f64) {
        self.y[model.activation_index(m)] = a;
    }

    /// The fibre-length state of muscle `m`, m.
    #[inline]
    pub fn fiber_length(&self, model: &Model, m: MuscleId) -> f64 {
        self.y[model.fiber_length_index(m)]
    }

    /// Set the fibre-length state of muscle `m`, m.
    #[inline]
    pub fn set_fiber_length(&mut self, model: &Model, m: MuscleId, l: f64) {
        self.y[model.fiber_length_index(m)] = l;
    }
}
