//! Force elements other than muscles and path/coordinate actuators, as OpenSim 4.6 computes
//! them: CoordinateLimitForce and PathSpring (passive), TorqueActuator and PointActuator
//! (controlled, "body actuators").
//!
//! Stage: dynamics. Each kernel is a pure function of the state and the position/velocity
//! caches; [`crate::workspace::realize_dynamics`] adds them to the applied forces, and
//! [`passive_generalized_forces`] gives the passive ones for inverse dynamics.
//!
//! - CoordinateLimitForce: `f = -K_u (q - q_u) S_u(q) + K_l (q_l - q) S_l(q) - c q̇ (S_u + S_l)`
//!   with SimTK's quintic steps S (`10x³ - 15x⁴ + 6x⁵`) over the transition width beyond each
//!   limit; OpenSim's degree-based units are converted at compile time.
//! - PathSpring: tension `k max(0, L - L0) (1 + d L̇)` along its geometry path (may push when
//!   the path shortens fast).
//! - TorqueActuator: torque `u F_opt â` on body A and `-u F_opt â` on body B, `â` in ground or in A.
//! - PointActuator: force `u F_opt d̂` at a point of a body, point and direction in the body or
//!   in ground.

#![allow(non_snake_case)]

use nalgebra::Vector3;

use crate::ids::{ActuatorId, BodyId, CoordinateId, PathId};
use crate::model::Model;
use crate::multibody::{BodyForce, Kinematics, generalized_forces};

/// The force elements of a model beyond muscles and path/coordinate actuators.
#[derive(Clone, Debug, Default)]
pub struct ForceElements {
    /// CoordinateLimitForces, in ForceSet order.
    pub coordinate_limit_forces: Vec<CoordinateLimitForce>,
    /// PathSprings, in ForceSet order.
    pub path_springs: Vec<PathSpring>,
    /// TorqueActuators and PointActuators, in ForceSet order.
    pub body_actuators: Vec<BodyActuator>,
}

impl ForceElements {
    /// True when there is nothing to apply.
    pub fn is_empty(&self) -> bool {
        self.coordinate_limit_forces.is_empty() && self.path_springs.is_empty() && self.body_actuators.is_empty()
    }
}

/// SimTK `stepUp(x)` = `10x³ - 15x⁴ + 6x⁵` on [0, 1], 0 below, 1 above.
#[inline]
fn step_up(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * x * (10.0 + x * (6.0 * x - 15.0))
    }
}

/// A CoordinateLimitForce in SI units (OpenSim `CoordinateLimitForce`).
#[derive(Clone, Debug, PartialEq)]
pub struct CoordinateLimitForce {
    /// Name.
    pub name: String,
    /// The coordinate it limits.
    pub coordinate: CoordinateId,
    /// Stiffness beyond the upper limit (N m/rad or N/m).
    pub upper_stiffness: f64,
    /// Upper limit (rad or m).
    pub upper_limit: f64,
    /// Stiffness beyond the lower limit (N m/rad or N/m).
    pub lower_stiffness: f64,
    /// Lower limit (rad or m).
    pub lower_limit: f64,
    /// Damping beyond either limit (N m s/rad or N s/m).
    pub damping: f64,
    /// Width over which stiffness and damping ramp in (rad or m), > 0.
    pub transition: f64,
    /// false: no force.
    pub applies_force: bool,
}

impl CoordinateLimitForce {
    /// The generalised force on its coordinate (N m or N) at value `q` and speed `qdot`.
    #[inline]
    pub fn generalized_force(&self, q: f64, qdot: f64) -> f64 {
        let up = step_up((q - self.upper_limit) / self.transition);
        let low = 1.0 - step_up((q - (self.lower_limit - self.transition)) / self.transition);
        -self.upper_stiffness * (q - self.upper_limit) * up + self.lower_stiffness * (self.lower_limit - q) * low
            - self.damping * qdot * (up + low)
    }

    /// Power dissipated by the damping (W, >= 0), OpenSim's `getPowerDissipation`.
    pub fn power_dissipation_w(&self, q: f64, qdot: f64) -> f64 {
        let up = step_up((q - self.upper_limit) / self.transition);
        let low = 1.0 - step_up((q - (self.lower_limit - self.transition)) / self.transition);
        self.damping * qdot * qdot * (up + low)
    }
}

/// A PathSpring (OpenSim `PathSpring`): passive tension along a geometry path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathSpring {
    /// Name.
    pub name: String,
    /// Its path.
    pub path: PathId,
    /// Resting length L0 (m).
    pub resting_length_m: f64,
    /// Stiffness k (N/m).
    pub stiffness_n_per_m: f64,
    /// Dissipation d (s/m).
    pub dissipation_s_per_m: f64,
    /// false: no force.
    pub applies_force: bool,
}

impl PathSpring {
    /// Tension (N) at path length `length_m` and lengthening speed `speed_m_per_s`.
    #[inline]
    pub fn tension_n(&self, length_m: f64, speed_m_per_s: f64) -> f64 {
        let stretch = if length_m > self.resting_length_m { length_m - self.resting_length_m } else { 0.0 };
        self.stiffness_n_per_m * stretch * (1.0 + self.dissipation_s_per_m * speed_m_per_s)
    }
}

/// What a body actuator applies per unit actuation.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyActuatorKind {
    /// OpenSim `TorqueActuator`.
    Torque {
        /// The body the torque acts on.
        body_a: BodyId,
        /// The body the opposite torque acts on.
        body_b: BodyId,
        /// Unit axis, in ground if `axis_in_ground`, else in body A.
        axis: Vector3<f64>,
        /// `torque_is_global`.
        axis_in_ground: bool,
    },
    /// OpenSim `PointActuator`.
    Point {
        /// The body the force acts on.
        body: BodyId,
        /// Point of application, in ground if `point_in_ground`, else in the body (m).
        point_m: Vector3<f64>,
        /// `point_is_global`.
        point_in_ground: bool,
        /// Unit direction, in ground if `direction_in_ground`, else in the body.
        direction: Vector3<f64>,
        /// `force_is_global`.
        direction_in_ground: bool,
    },
}

/// A TorqueActuator or PointActuator: actuation = control × optimal force.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyActuator {
    /// Name.
    pub name: String,
    /// Torque or point force.
    pub kind: BodyActuatorKind,
    /// Actuation per unit control (N m or N).
    pub optimal_force: f64,
    /// Lower control bound.
    pub min_control: f64,
    /// Upper control bound.
    pub max_control: f64,
    /// false: no force.
    pub applies_force: bool,
    /// Its actuator slot.
    pub actuator: ActuatorId,
}

impl BodyActuator {
    /// Adds the body forces of actuation `actuation` (N m or N; control × optimal force) into
    /// `forces` (by body; moments about body origins, in ground). Requires the position stage.
    pub fn apply(&self, kin: &Kinematics, actuation: f64, forces: &mut [BodyForce]) {
        match &self.kind {
            BodyActuatorKind::Torque { body_a, body_b, axis, axis_in_ground } => {
                let a = if *axis_in_ground { *axis } else { kin.X_GB[body_a.index()].R * axis };
                let t = a * actuation;
                forces[body_a.index()].moment += t;
                forces[body_b.index()].moment -= t;
            }
            BodyActuatorKind::Point { body, point_m, point_in_ground, direction, direction_in_ground } => {
                let X = &kin.X_GB[body.index()];
                let d = if *direction_in_ground { *direction } else { X.R * direction };
                let p_G = if *point_in_ground { *point_m } else { X.apply(point_m) };
                forces[body.index()].add_at_point(&(d * actuation), &p_G, &X.p);
            }
        }
    }

    /// The generalised force (by coordinate, N m or N) of a unit actuation, written into `out`
    /// (length nq) using `scratch` (one entry per body, overwritten). Requires the position stage.
    pub fn unit_generalized_force(&self, model: &Model, kin: &Kinematics, scratch: &mut [BodyForce], out: &mut [f64]) {
        scratch.iter_mut().for_each(|f| *f = BodyForce::default());
        self.apply(kin, 1.0, scratch);
        scratch[0] = BodyForce::default();
        generalized_forces(model, kin, scratch, out);
    }
}

/// Adds the passive force elements (CoordinateLimitForces on `mobility`, PathSprings as path
/// tensions times moment arms on `mobility`) at coordinates `q` and speeds `u`, from the
/// workspace's path lengths, speeds and moment arms (position and velocity stages). Inverse
/// dynamics subtracts these like any applied force.
pub fn passive_generalized_forces(model: &Model, q: &[f64], u: &[f64], ws: &crate::Workspace, mobility: &mut [f64]) {
    let nq = model.nq();
    for f in &model.force_elements.coordinate_limit_forces {
        if f.applies_force {
            let c = f.coordinate.index();
            mobility[c] += f.generalized_force(q[c], u[c]);
        }
    }
    for s in &model.force_elements.path_springs {
        if s.applies_force {
            let pw = &ws.paths[s.path.index()];
            let t = s.tension_n(pw.length_m, pw.speed_m_per_s);
            if t != 0.0 {
                for c in 0..nq {
                    mobility[c] += t * ws.moment_arms[s.path.index() * nq + c];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limit() -> CoordinateLimitForce {
        // OpenSim CoordinateLimitForce('q', 10 deg, 5 N m/deg, -90 deg, 2 N m/deg, 0.5, 2 deg)
        let w = std::f64::consts::PI / 180.0;
        CoordinateLimitForce {
            name: "lim".into(),
            coordinate: CoordinateId(0),
            upper_stiffness: 5.0 / w,
            upper_limit: 10.0 * w,
            lower_stiffness: 2.0 / w,
            lower_limit: -90.0 * w,
            damping: 0.5 / w,
            transition: 2.0 * w,
            applies_force: true,
        }
    }

    /// Values printed by OpenSim 4.6's `calcLimitForce` for this force (degrees in, N m out).
    #[test]
    fn coordinate_limit_force_matches_opensim() {
        let f = limit();
        let cases = [
            (-95.0, 0.0, 10.000000000000014),
            (-95.0, 1.0, -18.647889756541147),
            (-91.0, 1.0, -13.323944878270579),
            (-90.5, 0.0, 0.10351562500000429),
            (-90.5, -2.0, 6.034524051159079),
            (-89.0, 1.0, 0.0),
            (10.5, 1.0, -3.224293275579469),
            (11.9, -2.0, 47.740426025933715),
            (15.0, 1.0, -53.64788975654116),
        ];
        for (qd, u, expected) in cases {
            let qd: f64 = qd;
            let got = f.generalized_force(qd.to_radians(), u);
            assert!((got - expected).abs() < 1e-12 * expected.abs().max(1.0), "q {qd} deg, u {u}: {got} vs {expected}");
        }
        assert!((f.power_dissipation_w((-91.0f64).to_radians(), 1.0) - 14.32394487827058).abs() < 1e-12);
    }

    /// OpenSim 4.6's PathSpring('ps', 0.5 m, 100 N/m, 0.3 s/m) tension.
    #[test]
    fn path_spring_matches_opensim() {
        let s = PathSpring {
            name: "ps".into(),
            path: PathId(0),
            resting_length_m: 0.5,
            stiffness_n_per_m: 100.0,
            dissipation_s_per_m: 0.3,
            applies_force: true,
        };
        for (l, v, t) in
            [(0.2, 1.0, 0.0), (0.6, 1.0, 12.999999999999998), (0.6, -5.0, -4.999999999999999), (1.0, -2.0, 20.0)]
        {
            assert!((s.tension_n(l, v) - t).abs() < 1e-12, "{l} {v}");
        }
    }
}
