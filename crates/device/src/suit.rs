//! The exosuit's physical layout: two straps, two cables, one assisted coordinate.
//!
//! Sambhav et al. 2022 (doi:10.3389/frobt.2022.768841) §2.3 and Table 1, as pinned down by
//! `paper-platform.md` §3: each cable is a straight two-point path actuator (no wrapping) between
//! an anchor on the arm (upper-arm) strap and an anchor on the forearm strap; its tension acts
//! equally and oppositely on the two anchors. The anterior cable is the flexor, the posterior one
//! the extensor.
//!
//! Frames: every anchor is given in its body's frame (arm26: +y proximal along the segment, +x
//! anterior), as an offset from the assisted joint's centre expressed in that body's axes.
//! Kinematic quantities are computed from [`Kinematics`] (body poses and Jacobian columns), so this
//! module does not depend on the engine's path machinery.

use crate::allocation::{CableRole, CableTensions};
use exo_msk::ids::{ActuatorId, BodyId, CoordinateId, PathId};
use exo_msk::model::Model;
use exo_msk::multibody::Kinematics;
use nalgebra::Vector3;

/// The elbow joint centre of arm26 in the `r_humerus` frame, m (the `r_elbow` joint's parent offset).
pub const ARM26_ELBOW_CENTRE_IN_HUMERUS_M: [f64; 3] = [0.0061, -0.2904, -0.0123];

/// Cables shorter than this (m) have no defined direction: zero direction, zero moment arm.
pub const MIN_CABLE_LENGTH_M: f64 = 1e-12;

/// One cable of a design: its actuator name and its two anchors.
#[derive(Clone, Debug, PartialEq)]
pub struct CableDesign {
    /// Name of the path actuator it becomes (must be new to the model).
    pub name: String,
    /// Arm-strap anchor relative to the joint centre, in the arm body's axes, m.
    pub arm_offset_from_joint_centre_m: Vector3<f64>,
    /// Forearm-strap anchor relative to the joint centre, in the forearm body's axes, m.
    pub forearm_offset_from_joint_centre_m: Vector3<f64>,
}

/// Where the exosuit sits on a model, by name (resolved once by [`Exosuit::install`]).
///
/// All lengths in metres. The default ([`ExosuitDesign::arm26`]) is `paper-platform.md` §3.
#[derive(Clone, Debug, PartialEq)]
pub struct ExosuitDesign {
    /// The body carrying the arm (upper-arm) strap, e.g. `r_humerus`.
    pub arm_body: String,
    /// The body carrying the forearm strap, e.g. `r_ulna_radius_hand`.
    pub forearm_body: String,
    /// The coordinate the device assists, e.g. `r_elbow_flex`; it must move the forearm body
    /// relative to the arm body (positive = flexion).
    pub assisted_coordinate: String,
    /// The joint centre in the arm body's frame, m (arm26: (0.0061, -0.2904, -0.0123)).
    pub joint_centre_in_arm_body_m: Vector3<f64>,
    /// The joint centre in the forearm body's frame, m (arm26: the origin).
    pub joint_centre_in_forearm_body_m: Vector3<f64>,
    /// The anterior (flexor) cable, tension T1.
    pub flexor: CableDesign,
    /// The posterior (extensor) cable, tension T2.
    pub extensor: CableDesign,
    /// Optimal force of each path actuator, N per unit control (1 N: control = tension in N).
    pub optimal_force_n: f64,
    /// Below this moment arm (m) a cable gets no tension (allocation status `ArmTooSmall`).
    pub min_moment_arm_m: f64,
}

impl Default for ExosuitDesign {
    fn default() -> Self {
        Self::arm26()
    }
}

impl ExosuitDesign {
    /// The default suit on arm26 (`paper-platform.md` §3, Table 1 of the paper): arm anchors at
    /// the elbow centre + (±0.04, +0.14, 0) in `r_humerus`, forearm anchors at (±0.02, -0.15, 0)
    /// in `r_ulna_radius_hand`, + anterior = flexor (`exo_flexor`), - posterior = extensor
    /// (`exo_extensor`), assisting `r_elbow_flex`, optimal force 1 N, minimum moment arm 1e-4 m.
    pub fn arm26() -> Self {
        Self::from_table1("r_humerus", "r_ulna_radius_hand", "r_elbow_flex", 0.04, 0.14, 0.02, 0.15)
            .with_joint_centres(Vector3::from(ARM26_ELBOW_CENTRE_IN_HUMERUS_M), Vector3::zeros())
    }

    /// A symmetric suit from Table 1's parameters: arm anchors at joint centre + (±a1, +b1, 0) in
    /// the arm body's axes, forearm anchors at joint centre + (±a2, -b2, 0) in the forearm body's
    /// axes (a = offset perpendicular to the segment, b = distance along it from the joint, m;
    /// + = anterior = flexor). Joint centres at the body origins until [`Self::with_joint_centres`].
    pub fn from_table1(
        arm_body: &str,
        forearm_body: &str,
        assisted_coordinate: &str,
        a1_m: f64,
        b1_m: f64,
        a2_m: f64,
        b2_m: f64,
    ) -> Self {
        Self {
            arm_body: arm_body.to_string(),
            forearm_body: forearm_body.to_string(),
            assisted_coordinate: assisted_coordinate.to_string(),
            joint_centre_in_arm_body_m: Vector3::zeros(),
            joint_centre_in_forearm_body_m: Vector3::zeros(),
            flexor: CableDesign {
                name: "exo_flexor".to_string(),
                arm_offset_from_joint_centre_m: Vector3::new(a1_m, b1_m, 0.0),
                forearm_offset_from_joint_centre_m: Vector3::new(a2_m, -b2_m, 0.0),
            },
            extensor: CableDesign {
                name: "exo_extensor".to_string(),
                arm_offset_from_joint_centre_m: Vector3::new(-a1_m, b1_m, 0.0),
                forearm_offset_from_joint_centre_m: Vector3::new(-a2_m, -b2_m, 0.0),
            },
            optimal_force_n: 1.0,
            min_moment_arm_m: 1e-4,
        }
    }

    /// The same design with the joint centre at `in_arm_body_m` (arm body frame) and
    /// `in_forearm_body_m` (forearm body frame), m.
    pub fn with_joint_centres(mut self, in_arm_body_m: Vector3<f64>, in_forearm_body_m: Vector3<f64>) -> Self {
        self.joint_centre_in_arm_body_m = in_arm_body_m;
        self.joint_centre_in_forearm_body_m = in_forearm_body_m;
        self
    }

    /// A cable's arm anchor in the arm body frame, m.
    pub fn arm_anchor_in_arm_body_m(&self, cable: &CableDesign) -> Vector3<f64> {
        self.joint_centre_in_arm_body_m + cable.arm_offset_from_joint_centre_m
    }

    /// A cable's forearm anchor in the forearm body frame, m.
    pub fn forearm_anchor_in_forearm_body_m(&self, cable: &CableDesign) -> Vector3<f64> {
        self.joint_centre_in_forearm_body_m + cable.forearm_offset_from_joint_centre_m
    }
}

/// Why a design could not be installed on a model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DeviceError {
    /// A body named by the design is not in the model.
    #[error("exosuit {role} body `{name}` not found; the model has bodies: {available}")]
    MissingBody {
        /// Which body of the design (`arm` or `forearm`).
        role: &'static str,
        /// The name looked for.
        name: String,
        /// The model's body names, comma-separated.
        available: String,
    },
    /// The assisted coordinate is not in the model.
    #[error("exosuit assisted coordinate `{name}` not found; the model has coordinates: {available}")]
    MissingCoordinate {
        /// The name looked for.
        name: String,
        /// The model's coordinate names, comma-separated.
        available: String,
    },
    /// The arm and forearm straps are on the same body.
    #[error("exosuit arm and forearm straps are both on body `{name}`; expected two different bodies")]
    SameBody {
        /// The body.
        name: String,
    },
    /// The assisted coordinate does not rotate the forearm body relative to the arm body.
    #[error(
        "exosuit assisted coordinate `{coordinate}` must move forearm body `{forearm_body}` and not arm body \
         `{arm_body}`; found: moves forearm = {moves_forearm}, moves arm = {moves_arm}"
    )]
    CoordinateDoesNotSpan {
        /// The coordinate.
        coordinate: String,
        /// The arm body.
        arm_body: String,
        /// The forearm body.
        forearm_body: String,
        /// Whether it moves the forearm body.
        moves_forearm: bool,
        /// Whether it moves the arm body.
        moves_arm: bool,
    },
    /// A cable's actuator name is already used by the model (or by the other cable).
    #[error("exosuit cable name `{name}` is already an actuator of the model or of the other cable")]
    DuplicateActuator {
        /// The name.
        name: String,
    },
    /// A number of the design is out of range.
    #[error("exosuit design field `{field}` = {value}: expected {expected}")]
    InvalidDesign {
        /// The field.
        field: &'static str,
        /// The value found.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// The controller failed (an external process that crashed, answered nonsense or not in time).
    #[error("{0}")]
    Controller(String),
    /// A controller asked for a moment that is not a finite number.
    #[error("controller `{controller}` asked for a device moment of {moment_n_m} N m (expected a finite number)")]
    NonFiniteCommand {
        /// The controller's name.
        controller: String,
        /// The moment asked for.
        moment_n_m: f64,
    },
    /// A controls vector is too short for the cables' actuator slots.
    #[error("controls vector has {found} entries; the exosuit cables need at least {expected}")]
    ControlsTooShort {
        /// Entries needed (largest cable actuator index + 1).
        expected: usize,
        /// Entries given.
        found: usize,
    },
}

/// One installed cable: its ids in the model and its anchors.
#[derive(Clone, Debug, PartialEq)]
pub struct Cable {
    /// Flexor or extensor.
    pub role: CableRole,
    /// Actuator (and path) name.
    pub name: String,
    /// Index into `model.path_actuators`.
    pub path_actuator: usize,
    /// Its geometry path (points: arm anchor, then forearm anchor).
    pub path: PathId,
    /// Its actuator slot (index into the controls vector).
    pub actuator: ActuatorId,
    /// Arm-strap anchor in the arm body frame, m.
    pub arm_anchor_in_arm_body_m: Vector3<f64>,
    /// Forearm-strap anchor in the forearm body frame, m.
    pub forearm_anchor_in_forearm_body_m: Vector3<f64>,
}

/// A cable's geometry at one pose, in ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableGeometry {
    /// Arm anchor in ground, m.
    pub arm_anchor_in_ground_m: Vector3<f64>,
    /// Forearm anchor in ground, m.
    pub forearm_anchor_in_ground_m: Vector3<f64>,
    /// Length (anchor-to-anchor distance), m.
    pub length_m: f64,
    /// Unit vector from the forearm anchor toward the arm anchor, in ground (zero if the cable is
    /// shorter than [`MIN_CABLE_LENGTH_M`]): the direction of the force of unit tension on the
    /// forearm anchor.
    pub unit_forearm_to_arm_in_ground: Vector3<f64>,
}

/// The two cables' moment arms about the assisted coordinate at one pose, m (`r = -dL/dq`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableMomentArms {
    /// Flexor moment arm r1, m (positive for a working flexor).
    pub flexor_m: f64,
    /// Extensor moment arm r2, signed, m (negative for a working extensor).
    pub extensor_m: f64,
}

/// An exosuit installed on a model: names resolved to ids.
#[derive(Clone, Debug, PartialEq)]
pub struct Exosuit {
    /// The design it was installed from.
    pub design: ExosuitDesign,
    /// The arm strap's body.
    pub arm_body: BodyId,
    /// The forearm strap's body.
    pub forearm_body: BodyId,
    /// The assisted coordinate.
    pub coordinate: CoordinateId,
    /// The anterior (flexor) cable, tension T1.
    pub flexor: Cable,
    /// The posterior (extensor) cable, tension T2.
    pub extensor: Cable,
    /// Optimal force of both path actuators, N per unit control.
    pub optimal_force_n: f64,
    /// Minimum usable moment arm, m.
    pub min_moment_arm_m: f64,
}

fn join_names(names: &[String]) -> String {
    if names.is_empty() { "(none)".to_string() } else { names.join(", ") }
}

fn check_finite_vec(field: &'static str, v: &Vector3<f64>) -> Result<(), DeviceError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(DeviceError::InvalidDesign { field, value, expected: "finite coordinates" }),
        None => Ok(()),
    }
}

impl Exosuit {
    /// Resolves `design` on `model` and adds its two cables as path actuators (straight
    /// two-point paths from the arm anchor to the forearm anchor, optimal force
    /// `design.optimal_force_n`). Everything is checked before the model is touched: on error
    /// the model is unchanged.
    pub fn install(model: &mut Model, design: &ExosuitDesign) -> Result<Exosuit, DeviceError> {
        // numbers first: they are the cheapest to check
        check_finite_vec("joint_centre_in_arm_body_m", &design.joint_centre_in_arm_body_m)?;
        check_finite_vec("joint_centre_in_forearm_body_m", &design.joint_centre_in_forearm_body_m)?;
        check_finite_vec("flexor.arm_offset_from_joint_centre_m", &design.flexor.arm_offset_from_joint_centre_m)?;
        check_finite_vec(
            "flexor.forearm_offset_from_joint_centre_m",
            &design.flexor.forearm_offset_from_joint_centre_m,
        )?;
        check_finite_vec("extensor.arm_offset_from_joint_centre_m", &design.extensor.arm_offset_from_joint_centre_m)?;
        check_finite_vec(
            "extensor.forearm_offset_from_joint_centre_m",
            &design.extensor.forearm_offset_from_joint_centre_m,
        )?;
        if !(design.optimal_force_n.is_finite() && design.optimal_force_n > 0.0) {
            return Err(DeviceError::InvalidDesign {
                field: "optimal_force_n",
                value: design.optimal_force_n,
                expected: "a finite force > 0 N",
            });
        }
        if !(design.min_moment_arm_m.is_finite() && design.min_moment_arm_m >= 0.0) {
            return Err(DeviceError::InvalidDesign {
                field: "min_moment_arm_m",
                value: design.min_moment_arm_m,
                expected: "a finite length >= 0 m",
            });
        }

        // names to ids
        let arm_body = model.names.body(&design.arm_body).ok_or_else(|| DeviceError::MissingBody {
            role: "arm",
            name: design.arm_body.clone(),
            available: join_names(&model.names.bodies),
        })?;
        let forearm_body = model.names.body(&design.forearm_body).ok_or_else(|| DeviceError::MissingBody {
            role: "forearm",
            name: design.forearm_body.clone(),
            available: join_names(&model.names.bodies),
        })?;
        if arm_body == forearm_body {
            return Err(DeviceError::SameBody { name: design.arm_body.clone() });
        }
        let coordinate =
            model.names.coordinate(&design.assisted_coordinate).ok_or_else(|| DeviceError::MissingCoordinate {
                name: design.assisted_coordinate.clone(),
                available: join_names(&model.names.coordinates),
            })?;

        // the coordinate must be the joint between the straps (or inboard of the forearm only)
        let kin = Kinematics::new(model);
        let moves_forearm = kin.moves(model, coordinate, forearm_body);
        let moves_arm = kin.moves(model, coordinate, arm_body);
        if !moves_forearm || moves_arm {
            return Err(DeviceError::CoordinateDoesNotSpan {
                coordinate: design.assisted_coordinate.clone(),
                arm_body: design.arm_body.clone(),
                forearm_body: design.forearm_body.clone(),
                moves_forearm,
                moves_arm,
            });
        }

        for name in [&design.flexor.name, &design.extensor.name] {
            if model.names.actuator(name).is_some() {
                return Err(DeviceError::DuplicateActuator { name: name.clone() });
            }
        }
        if design.flexor.name == design.extensor.name {
            return Err(DeviceError::DuplicateActuator { name: design.flexor.name.clone() });
        }

        // all checked: add the cables
        let mut add = |role: CableRole, cd: &CableDesign| -> Cable {
            let arm_anchor = design.arm_anchor_in_arm_body_m(cd);
            let forearm_anchor = design.forearm_anchor_in_forearm_body_m(cd);
            let index = model.add_path_actuator(
                &cd.name,
                &[(arm_body, arm_anchor), (forearm_body, forearm_anchor)],
                design.optimal_force_n,
            );
            let pa = &model.path_actuators[index];
            Cable {
                role,
                name: cd.name.clone(),
                path_actuator: index,
                path: pa.path,
                actuator: pa.actuator,
                arm_anchor_in_arm_body_m: arm_anchor,
                forearm_anchor_in_forearm_body_m: forearm_anchor,
            }
        };
        let flexor = add(CableRole::Flexor, &design.flexor);
        let extensor = add(CableRole::Extensor, &design.extensor);
        Ok(Exosuit {
            design: design.clone(),
            arm_body,
            forearm_body,
            coordinate,
            flexor,
            extensor,
            optimal_force_n: design.optimal_force_n,
            min_moment_arm_m: design.min_moment_arm_m,
        })
    }

    /// The cable with this role.
    pub fn cable(&self, role: CableRole) -> &Cable {
        match role {
            CableRole::Flexor => &self.flexor,
            CableRole::Extensor => &self.extensor,
        }
    }

    /// A cable's anchors, length and direction at the pose in `kin` (position stage done).
    pub fn geometry(&self, kin: &Kinematics, cable: &Cable) -> CableGeometry {
        let a = kin.X_GB[self.arm_body.index()].apply(&cable.arm_anchor_in_arm_body_m);
        let b = kin.X_GB[self.forearm_body.index()].apply(&cable.forearm_anchor_in_forearm_body_m);
        let d = a - b;
        let length_m = d.norm();
        let unit = if length_m > MIN_CABLE_LENGTH_M { d / length_m } else { Vector3::zeros() };
        CableGeometry {
            arm_anchor_in_ground_m: a,
            forearm_anchor_in_ground_m: b,
            length_m,
            unit_forearm_to_arm_in_ground: unit,
        }
    }

    /// A cable's length at the pose in `kin`, m.
    pub fn length_m(&self, kin: &Kinematics, cable: &Cable) -> f64 {
        self.geometry(kin, cable).length_m
    }

    /// A cable's moment arm about coordinate `c` at the pose in `kin`, m: `r = -dL/dq_c`, the
    /// generalised force of unit tension, `ŝ · (J_B - J_A)` with ŝ the unit vector from the
    /// forearm anchor B toward the arm anchor A and J the anchors' velocity Jacobian columns of
    /// `c` (zero for an anchor `c` does not move). Positive: the cable shortens as `q_c` grows.
    pub fn moment_arm_about_m(&self, model: &Model, kin: &Kinematics, cable: &Cable, c: CoordinateId) -> f64 {
        let g = self.geometry(kin, cable);
        let column = |body: BodyId, p: &Vector3<f64>| {
            if kin.moves(model, c, body) { kin.point_column(c, p) } else { Vector3::zeros() }
        };
        let j_a = column(self.arm_body, &g.arm_anchor_in_ground_m);
        let j_b = column(self.forearm_body, &g.forearm_anchor_in_ground_m);
        g.unit_forearm_to_arm_in_ground.dot(&(j_b - j_a))
    }

    /// Both cables' moment arms about the assisted coordinate at the pose in `kin`, m.
    pub fn moment_arms(&self, model: &Model, kin: &Kinematics) -> CableMomentArms {
        CableMomentArms {
            flexor_m: self.moment_arm_about_m(model, kin, &self.flexor, self.coordinate),
            extensor_m: self.moment_arm_about_m(model, kin, &self.extensor, self.coordinate),
        }
    }

    /// Writes the cables' controls (tension / optimal force) into their actuator slots of
    /// `controls`; the other slots are left alone.
    pub fn write_controls(&self, tensions: &CableTensions, controls: &mut [f64]) -> Result<(), DeviceError> {
        let (i1, i2) = (self.flexor.actuator.index(), self.extensor.actuator.index());
        let expected = i1.max(i2) + 1;
        if controls.len() < expected {
            return Err(DeviceError::ControlsTooShort { expected, found: controls.len() });
        }
        controls[i1] = tensions.flexor_n / self.optimal_force_n;
        controls[i2] = tensions.extensor_n / self.optimal_force_n;
        Ok(())
    }

    /// The actuator module at the pose in `kin`: the moment arms, then [`crate::allocate`] of
    /// `moment_n_m` (positive = flexion) with this suit's minimum moment arm.
    pub fn allocate(&self, model: &Model, kin: &Kinematics, moment_n_m: f64) -> (CableTensions, CableMomentArms) {
        let arms = self.moment_arms(model, kin);
        let t = crate::allocation::allocate(moment_n_m, arms.flexor_m, arms.extensor_m, self.min_moment_arm_m);
        (t, arms)
    }
}
