//! arm26 as a [`ModelDocument`] written in Rust: no file needed.
//!
//! The two-degree-of-freedom, six-muscle arm of OpenSim's `arm26.osim`, adapted by the OpenSim
//! team from the upper-extremity model of Holzbaur, Murray & Delp (2005), "A model of the upper
//! extremity for simulating musculoskeletal surgery and analyzing neuromuscular control",
//! Ann Biomed Eng 33:829-840, doi:10.1007/s10439-005-3320-7. Every number is the one in
//! `arm26.osim` (4.6 format; the 3.x copy has the same values), with the Thelen 2003 parameters
//! the file gives and the 4.x defaults for the ones it omits. A test checks that this document
//! equals the one read from `../shared/models/arm26.osim`.

use exo_osim::*;

use super::compile::compile;
use super::types::Model;

const MODEL_PATH: &str = "/OpenSimDocument/Model[@name='arm26']";

fn frame(body: &str, translation: [f64; 3]) -> FrameDoc {
    FrameDoc { body: body.to_string(), translation, orientation: [0.0; 3] }
}

fn point(name: &str, body: &str, location: [f64; 3]) -> PathPointDoc {
    PathPointDoc { name: name.to_string(), frame: FrameDoc::body_frame(body), location, kind: PathPointKindDoc::Fixed }
}

fn quadrant(axis: Option<usize>, sign: i8) -> QuadrantDoc {
    QuadrantDoc { axis, sign }
}

fn wrap(
    name: &str,
    rotation: [f64; 3],
    translation: [f64; 3],
    quadrant: QuadrantDoc,
    shape: WrapShapeDoc,
) -> WrapObjectDoc {
    WrapObjectDoc { name: name.to_string(), xyz_body_rotation: rotation, translation, active: true, quadrant, shape }
}

/// A CustomJoint whose only motion is rotation1 = q about `r1`, with rotation2 = y and
/// rotation3 = `r3` constant 0 and translations along x, y, z constant 0 (both arm26 joints).
fn hinge(
    name: &str,
    parent: FrameDoc,
    child: &str,
    r1: [f64; 3],
    r3: [f64; 3],
    coordinate: (&str, [f64; 2]),
) -> JointDoc {
    let constant = |axis_name: &str, axis: [f64; 3]| TransformAxisDoc {
        name: axis_name.to_string(),
        coordinates: Vec::new(),
        axis,
        function: FunctionDoc::Constant(0.0),
    };
    let rotation1 = TransformAxisDoc {
        name: "rotation1".to_string(),
        coordinates: vec![coordinate.0.to_string()],
        axis: r1,
        function: FunctionDoc::Linear { slope: 1.0, intercept: 0.0 },
    };
    JointDoc {
        name: name.to_string(),
        kind: JointKindDoc::Custom {
            axes: [
                rotation1,
                constant("rotation2", [0.0, 1.0, 0.0]),
                constant("rotation3", r3),
                constant("translation1", [1.0, 0.0, 0.0]),
                constant("translation2", [0.0, 1.0, 0.0]),
                constant("translation3", [0.0, 0.0, 1.0]),
            ],
        },
        parent,
        child: FrameDoc::body_frame(child),
        coordinates: vec![CoordinateDoc {
            name: coordinate.0.to_string(),
            default_value: 0.0,
            default_speed_value: 0.0,
            range: coordinate.1,
            clamped: false,
            locked: false,
            prescribed: false,
            prescribed_function: None,
        }],
        path: format!("{MODEL_PATH}/JointSet[@name='jointset']/objects/CustomJoint[@name='{name}']"),
    }
}

/// An arm26 Thelen2003Muscle: `[max_isometric_force N, optimal_fiber_length m,
/// tendon_slack_length m, pennation_angle_at_optimal rad]`, path points (name, body, location m)
/// and wraps (wrap object, 1-based point range), all hybrid. The shared constants are arm26's:
/// v_max 10, tau_a 0.01 s, tau_d 0.04 s, FmaxTendonStrain 0.033, FmaxMuscleStrain 0.6,
/// KshapeActive 0.5, KshapePassive 4, Af 0.3, Flen 1.8; the rest are 4.x defaults.
fn thelen(name: &str, p: [f64; 4], points: &[(&str, &str, [f64; 3])], wraps: &[(&str, [i32; 2])]) -> ForceDoc {
    ForceDoc::Thelen2003Muscle(MuscleDoc {
        name: name.to_string(),
        applies_force: true,
        min_control: None,
        max_control: None,
        path: GeometryPathDoc {
            points: points.iter().map(|(n, b, l)| point(n, b, *l)).collect(),
            wraps: wraps
                .iter()
                .map(|(w, r)| PathWrapDoc { wrap_object: w.to_string(), method: WrapMethodDoc::Hybrid, range: *r })
                .collect(),
        },
        max_isometric_force: p[0],
        optimal_fiber_length: p[1],
        tendon_slack_length: p[2],
        pennation_angle_at_optimal: p[3],
        max_contraction_velocity: 10.0,
        activation_time_constant: 0.01,
        deactivation_time_constant: 0.04,
        fmax_tendon_strain: 0.033,
        fmax_muscle_strain: 0.6,
        kshape_active: 0.5,
        kshape_passive: 4.0,
        af: 0.3,
        flen: 1.8,
        fv_linear_extrap_threshold: 0.95,
        maximum_pennation_angle: 0.1f64.acos(),
        minimum_activation: 0.01,
        default_activation: 0.05,
        default_fiber_length: None,
        optimal_force: 1.0,
        element_path: format!("{MODEL_PATH}/ForceSet[@name='forceset']/objects/Thelen2003Muscle[@name='{name}']"),
        line: 0,
    })
}

/// arm26 (Holzbaur, Murray & Delp 2005, doi:10.1007/s10439-005-3320-7) as a document,
/// equal to `read_model("arm26.osim")` except for `source` (`"builtin:arm26"`) and lines (0).
// the range digits are the file's (-1.57079633, 3.14159265), not approximations of pi to fix
#[allow(clippy::approx_constant)]
pub fn arm26_document() -> ModelDocument {
    let cylinder = |radius, length| WrapShapeDoc::Cylinder { radius, length };
    let ellipsoid = |dimensions| WrapShapeDoc::Ellipsoid { dimensions };
    ModelDocument {
        source: "builtin:arm26".to_string(),
        version: 40600,
        name: "arm26".to_string(),
        gravity: [0.0, -9.8066, 0.0],
        ground_name: "ground".to_string(),
        ground_wrap_objects: vec![wrap(
            "TRIlongglen",
            [1.37532, -0.294612, 2.43596],
            [-0.043905, -0.0039, 0.1478],
            quadrant(Some(0), 1),
            cylinder(0.003, 0.03),
        )],
        bodies: vec![
            BodyDoc {
                name: "r_humerus".to_string(),
                mass: 1.864572,
                mass_center: [0.0, -0.180496, 0.0],
                inertia: [0.01481, 0.004551, 0.013193, 0.0, 0.0, 0.0],
                wrap_objects: vec![
                    wrap(
                        "TRIlonghh",
                        [3.00162, -0.853466, 2.57419],
                        [-0.0078, -0.0041, -0.0014],
                        quadrant(Some(2), 1),
                        ellipsoid([0.035, 0.02, 0.02]),
                    ),
                    wrap(
                        "BIClonghh",
                        [-2.00434, -1.00164, 0.975465],
                        [0.0033, 0.0073, 0.0003],
                        quadrant(Some(1), -1),
                        ellipsoid([0.025, 0.02, 0.02]),
                    ),
                    wrap(
                        "TRI",
                        [-0.14015, -0.00628319, 0.154985],
                        [0.0028, -0.2919, -0.0069],
                        quadrant(None, 0),
                        cylinder(0.016, 0.05),
                    ),
                ],
            },
            BodyDoc {
                name: "r_ulna_radius_hand".to_string(),
                mass: 1.534315,
                mass_center: [0.0, -0.181479, 0.0],
                inertia: [0.019281, 0.001571, 0.020062, 0.0, 0.0, 0.0],
                wrap_objects: Vec::new(),
            },
        ],
        joints: vec![
            hinge(
                "r_shoulder",
                frame("ground", [-0.017545, -0.007, 0.17]),
                "r_humerus",
                [-0.05889802, 0.0023, 0.99826136],
                [0.99826136, -0.0, 0.05889802],
                ("r_shoulder_elev", [-1.57079633, 3.14159265]),
            ),
            hinge(
                "r_elbow",
                frame("r_humerus", [0.0061, -0.2904, -0.0123]),
                "r_ulna_radius_hand",
                [0.04940001, 0.03660001, 0.99810825],
                [0.99810825, 0.0, -0.04940001],
                ("r_elbow_flex", [0.0, 2.26892803]),
            ),
        ],
        forces: vec![
            thelen(
                "TRIlong",
                [798.52, 0.134, 0.143, 0.20943951],
                &[
                    ("TRIlong-P1", "ground", [-0.05365, -0.01373, 0.14723]),
                    ("TRIlong-P2", "r_humerus", [-0.02714, -0.11441, -0.00664]),
                    ("TRIlong-P3", "r_humerus", [-0.03184, -0.22637, -0.01217]),
                    ("TRIlong-P4", "r_humerus", [-0.01743, -0.26757, -0.01208]),
                    ("TRIlong-P5", "r_ulna_radius_hand", [-0.0219, 0.01046, -0.00078]),
                ],
                &[("TRI", [-1, -1]), ("TRIlonghh", [-1, -1]), ("TRIlongglen", [-1, -1])],
            ),
            thelen(
                "TRIlat",
                [624.3, 0.1138, 0.098, 0.15707963],
                &[
                    ("TRIlat-P1", "r_humerus", [-0.00599, -0.12646, 0.00428]),
                    ("TRIlat-P2", "r_humerus", [-0.02344, -0.14528, 0.00928]),
                    ("TRIlat-P3", "r_humerus", [-0.03184, -0.22637, -0.01217]),
                    ("TRIlat-P4", "r_humerus", [-0.01743, -0.26757, -0.01208]),
                    ("TRIlat-P5", "r_ulna_radius_hand", [-0.0219, 0.01046, -0.00078]),
                ],
                &[("TRI", [-1, -1])],
            ),
            thelen(
                "TRImed",
                [624.3, 0.1138, 0.0908, 0.15707963],
                &[
                    ("TRImed-P1", "r_humerus", [-0.00838, -0.13695, -0.00906]),
                    ("TRImed-P2", "r_humerus", [-0.02601, -0.15139, -0.0108]),
                    ("TRImed-P3", "r_humerus", [-0.03184, -0.22637, -0.01217]),
                    ("TRImed-P4", "r_humerus", [-0.01743, -0.26757, -0.01208]),
                    ("TRImed-P5", "r_ulna_radius_hand", [-0.0219, 0.01046, -0.00078]),
                ],
                &[("TRI", [-1, -1])],
            ),
            thelen(
                "BIClong",
                [624.3, 0.1157, 0.2723, 0.0],
                &[
                    ("BIClong-P1", "ground", [-0.039235, 0.00347, 0.14795]),
                    ("BIClong-P2", "ground", [-0.028945, 0.01391, 0.15639]),
                    ("BIClong-P3", "r_humerus", [0.02131, 0.01793, 0.01028]),
                    ("BIClong-P4", "r_humerus", [0.02378, -0.00511, 0.01201]),
                    ("BIClong-P5", "r_humerus", [0.01345, -0.02827, 0.00136]),
                    ("BIClong-P6", "r_humerus", [0.01068, -0.07736, -0.00165]),
                    ("BIClong-P7", "r_humerus", [0.01703, -0.12125, 0.00024]),
                    ("BIClong-P8", "r_humerus", [0.0228, -0.1754, -0.0063]),
                    ("BIClong-P9", "r_ulna_radius_hand", [0.00751, -0.04839, 0.02179]),
                ],
                &[("BIClonghh", [2, 3])],
            ),
            thelen(
                "BICshort",
                [435.56, 0.1321, 0.1923, 0.0],
                &[
                    ("BICshort-P1", "ground", [0.004675, -0.01231, 0.13475]),
                    ("BICshort-P2", "ground", [-0.007075, -0.04004, 0.14507]),
                    ("BICshort-P3", "r_humerus", [0.01117, -0.07576, -0.01101]),
                    ("BICshort-P4", "r_humerus", [0.01703, -0.12125, -0.01079]),
                    ("BICshort-P5", "r_humerus", [0.0228, -0.1754, -0.0063]),
                    ("BICshort-P6", "r_ulna_radius_hand", [0.00751, -0.04839, 0.02179]),
                ],
                &[],
            ),
            thelen(
                "BRA",
                [987.26, 0.0858, 0.0535, 0.0],
                &[
                    ("BRA-P1", "r_humerus", [0.0068, -0.1739, -0.0036]),
                    ("BRA-P2", "r_ulna_radius_hand", [-0.0032, -0.0239, 0.0009]),
                ],
                &[("TRI", [-1, -1])],
            ),
        ],
        markers: vec![
            MarkerDoc { name: "r_acromion".to_string(), body: "ground".to_string(), location: [-0.01256, 0.04, 0.17] },
            MarkerDoc {
                name: "r_humerus_epicondyle".to_string(),
                body: "r_humerus".to_string(),
                location: [0.005, -0.2904, 0.03],
            },
            MarkerDoc {
                name: "r_radius_styloid".to_string(),
                body: "r_ulna_radius_hand".to_string(),
                location: [-0.0011, -0.23559, 0.0943],
            },
        ],
        probes: Vec::new(),
        diagnostics: Vec::new(),
    }
}

/// arm26 compiled (see [`arm26_document`]).
pub fn arm26() -> Model {
    // the builtin document is fixed and covered by the tests below, so it always compiles
    compile(&arm26_document()).expect("builtin arm26 document compiles")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_equals_arm26_osim() {
        let Some(shared) = exo_osim::shared_or_skip(module_path!()) else {
            return;
        };
        let path = shared.join("models").join("arm26.osim");
        let mut read = read_model(&path, &ReadOptions { strict: true }).unwrap();
        let mut builtin = arm26_document();
        assert_eq!(builtin.source, "builtin:arm26");
        read.source.clear();
        builtin.source.clear();
        for f in read.forces.iter_mut() {
            if let ForceDoc::Thelen2003Muscle(m) = f {
                assert!(m.line > 0);
                m.line = 0;
            }
        }
        // field by field first, for a readable failure
        assert_eq!(builtin.bodies, read.bodies);
        assert_eq!(builtin.ground_wrap_objects, read.ground_wrap_objects);
        assert_eq!(builtin.joints, read.joints);
        for (a, b) in builtin.forces.iter().zip(read.forces.iter()) {
            assert_eq!(a, b);
        }
        assert_eq!(builtin, read);
        // and the 3.x copy, which differs only in version and element paths
        let v3 = read_model(&shared.join("models").join("arm26_v20303.osim"), &ReadOptions { strict: true }).unwrap();
        assert_eq!(v3.bodies, builtin.bodies);
        assert_eq!(v3.ground_wrap_objects, builtin.ground_wrap_objects);
        assert_eq!(v3.markers, builtin.markers);
    }

    #[test]
    fn builtin_compiles() {
        let m = arm26();
        assert_eq!(m.source, "builtin:arm26");
        assert_eq!(m.nq(), 2);
        assert_eq!(m.n_muscles(), 6);
        assert_eq!(m.paths[3].points.len(), 9);
    }
}
