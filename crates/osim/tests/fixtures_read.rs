//! Hand-made fixtures: a 4.x model with chained offset frames, PinJoint, conditional and moving
//! path points, actuators and unsupported components; a 2.0-layout model exercising the legacy
//! conversions (ground body, nested joint, MusclePointSet, pennation_angle, isDisabled, controls).

use std::path::PathBuf;

use exo_osim::*;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join(name)
}

#[test]
fn v4_fixture_reads_with_frames_composed_and_warnings_listed() {
    let d = read_model(&data("two_link_v40000.osim"), &ReadOptions::default()).unwrap();
    assert_eq!(d.version, 40000);
    assert_eq!(d.gravity, [0.0, -9.81, 0.0]);

    // unsupported components are listed by name, nothing else is
    let msgs: Vec<&str> = d.diagnostics.iter().map(|x| x.message.as_str()).collect();
    assert_eq!(msgs.len(), 2, "{msgs:?}");
    assert!(msgs[0].contains("Schutte1993Muscle_Deprecated") && msgs[0].contains("other_muscle"));
    assert!(msgs[1].contains("PrescribedController") && msgs[1].contains("ctrl"));
    assert!(d.diagnostics.iter().all(|x| x.severity == Severity::Warning && x.line > 0));

    // ground wrap
    let w = &d.ground_wrap_objects[0];
    assert_eq!(w.quadrant, QuadrantDoc { axis: Some(2), sign: -1 });
    assert_eq!(w.shape, WrapShapeDoc::Sphere { radius: 0.02 });
    assert!(w.active);

    // pin joint
    let hinge = d.joint("hinge").unwrap();
    assert_eq!(hinge.kind, JointKindDoc::Pin);
    assert_eq!(hinge.parent, FrameDoc { body: "ground".into(), translation: [0.0, 1.0, 0.0], orientation: [0.0; 3] });
    assert_eq!(hinge.child, FrameDoc::body_frame("upper"));
    let q1 = &hinge.coordinates[0];
    assert_eq!((q1.default_value, q1.range, q1.clamped), (0.1, [-1.0, 2.0], true));

    // custom joint on a chained offset (`../upper_mid`), unrotated parent: exact sum
    let knee = d.joint("knee").unwrap();
    assert_eq!(
        knee.parent,
        FrameDoc { body: "upper".into(), translation: [0.0, -0.2, 0.01], orientation: [0.0, 0.0, 0.25] }
    );
    assert_eq!(knee.child, FrameDoc::body_frame("lower"));
    let q2 = &knee.coordinates[0];
    assert_eq!((q2.default_value, q2.range, q2.clamped, q2.locked), (0.0, [-10.0, 10.0], false, false));
    let JointKindDoc::Custom { axes } = &knee.kind else { panic!() };
    assert_eq!(axes[0].function, FunctionDoc::Linear { slope: 1.0, intercept: 0.0 });
    assert_eq!(axes[1].function, FunctionDoc::Constant(0.0));
    assert_eq!(axes[1].axis, [1.0, 0.0, 0.0]);
    assert_eq!(
        axes[3].function,
        FunctionDoc::SimmSpline { x: vec![0.0, 0.5, 1.0, 1.5], y: vec![0.0, 0.001, 0.003, 0.004] }
    );
    assert_eq!(
        axes[4].function,
        FunctionDoc::Multiplier {
            function: Box::new(FunctionDoc::Polynomial { coefficients: vec![0.001, 0.0, 0.0] }),
            scale: 2.0
        }
    );

    // muscle: 4.x keeps min_control 0; defaults filled
    let m = d.muscles().next().unwrap();
    assert_eq!(m.name, "flexor");
    assert_eq!((m.min_control, m.max_control), (Some(0.0), None));
    assert_eq!(m.default_fiber_length, Some(0.09));
    assert_eq!((m.activation_time_constant, m.deactivation_time_constant), (0.015, 0.05));
    assert_eq!((m.fmax_tendon_strain, m.kshape_active, m.kshape_passive, m.af, m.flen), (0.04, 0.45, 5.0, 0.25, 1.4));
    assert!(m.element_path.ends_with("Thelen2003Muscle[@name='flexor']"));
    // conditional point on the rotated offset frame: composed into the body
    let p2 = &m.path.points[1];
    assert_eq!(p2.frame, FrameDoc::body_frame("upper"));
    assert_eq!(p2.kind, PathPointKindDoc::Conditional { coordinate: "q2".into(), range: [0.0, 1.0] });
    let (s, c) = 0.25f64.sin_cos();
    let want = [0.01 * c, -0.2 + 0.01 * s, 0.01];
    for k in 0..3 {
        assert!((p2.location[k] - want[k]).abs() < 1e-16);
    }
    // moving point: x from the spline of q2, y and z constant at the location
    let PathPointKindDoc::Moving { x, y, z } = &m.path.points[2].kind else { panic!() };
    assert_eq!(x.1.as_deref(), Some("q2"));
    assert!(matches!(x.0, FunctionDoc::SimmSpline { .. }));
    assert_eq!(*y, (FunctionDoc::Constant(-0.05), None));
    assert_eq!(*z, (FunctionDoc::Constant(0.0), None));
    let wr: Vec<(&str, WrapMethodDoc, [i32; 2])> =
        m.path.wraps.iter().map(|w| (w.wrap_object.as_str(), w.method, w.range)).collect();
    assert_eq!(wr, [("drum", WrapMethodDoc::Midpoint, [1, 2]), ("ball", WrapMethodDoc::Axial, [-1, -1])]);

    // actuators
    let Some(ForceDoc::CoordinateActuator(ca)) = d.force("q1_motor") else { panic!() };
    assert_eq!(
        (ca.coordinate.as_str(), ca.optimal_force, ca.min_control, ca.max_control),
        ("q1", 50.0, -1.0, f64::INFINITY)
    );
    let Some(ForceDoc::PathActuator(pa)) = d.force("cable") else { panic!() };
    assert!(!pa.applies_force);
    assert_eq!((pa.optimal_force, pa.min_control, pa.path.points.len()), (10.0, f64::NEG_INFINITY, 2));
    let order: Vec<&str> = d.forces.iter().map(|f| f.name()).collect();
    assert_eq!(order, ["flexor", "q1_motor", "cable"]);
}

#[test]
fn strict_mode_turns_the_first_warning_into_an_error() {
    let path = data("two_link_v40000.osim");
    let e = read_model(&path, &ReadOptions { strict: true }).unwrap_err();
    assert!(matches!(e, OsimError::Strict { .. }), "{e:?}");
    let s = e.to_string();
    assert!(s.contains("two_link_v40000.osim") && s.contains("other_muscle") && s.contains("strict"), "{s}");
}

#[test]
fn legacy_fixture_is_converted() {
    let d = read_model(&data("legacy_v20000.osim"), &ReadOptions { strict: true }).unwrap();
    assert_eq!(d.ground_name, "ground");
    // the Body named ground became the ground frame, keeping its wrap objects
    assert_eq!(d.bodies.len(), 1);
    assert_eq!(d.ground_wrap_objects[0].name, "egg");
    assert_eq!(d.ground_wrap_objects[0].shape, WrapShapeDoc::Ellipsoid { dimensions: [0.03, 0.02, 0.02] });
    let bob = d.body("bob").unwrap();
    assert_eq!(bob.inertia, [0.1, 0.01, 0.1, 0.0, 0.0, 0.0]);
    // nested joint moved out; location/orientation pairs became offset frames
    let j = d.joint("pivot").unwrap();
    assert_eq!(j.kind, JointKindDoc::Pin);
    assert_eq!(
        j.parent,
        FrameDoc { body: "ground".into(), translation: [0.0, 1.0, 0.0], orientation: [0.0, 0.0, 0.5] }
    );
    assert_eq!(j.child, FrameDoc { body: "bob".into(), translation: [0.0, 0.05, 0.0], orientation: [0.0; 3] });
    assert_eq!(j.coordinates[0].default_value, 0.2);
    // muscle renames, isDisabled, control removal (< 30513)
    let m = d.muscles().next().unwrap();
    assert!(!m.applies_force);
    assert_eq!((m.min_control, m.max_control), (None, None));
    assert_eq!(m.pennation_angle_at_optimal, 0.1);
    assert_eq!(m.path.points.len(), 3);
    assert_eq!(m.path.points[1].kind, PathPointKindDoc::Conditional { coordinate: "swing".into(), range: [-1.0, 1.0] });
    assert_eq!(m.path.points[0].frame.body, "ground");
    assert_eq!(m.path.wraps[0].wrap_object, "egg");
}

#[test]
fn massless_body_gets_zero_inertia_and_bad_inertia_is_replaced() {
    let text = std::fs::read_to_string(data("two_link_v40000.osim")).unwrap();
    let t = text.replace("<mass>1</mass>", "<mass>0</mass>");
    let d = parse_model(&t, "massless", &ReadOptions::default()).unwrap();
    assert_eq!(d.body("lower").unwrap().inertia, [0.0; 6]);
    assert!(d.diagnostics.iter().any(|x| x.message.contains("massless")));
    let t = text.replace("<inertia>0.01 0.001 0.01 0 0 0</inertia>", "<inertia>1 0.1 0.1 0 0 0</inertia>");
    let d = parse_model(&t, "badinertia", &ReadOptions::default()).unwrap();
    let i = d.body("lower").unwrap().inertia;
    let want = (1.0f64 + 0.01 + 0.01).sqrt() / 3f64.sqrt();
    assert_eq!(i, [want, want, want, 0.0, 0.0, 0.0]);
    assert!(d.diagnostics.iter().any(|x| x.message.contains("invalid inertia")));
}

#[test]
fn legacy_transform_axis_set_is_completed_with_independent_axes() {
    let text = std::fs::read_to_string(data("legacy_v20000.osim")).unwrap();
    let custom = r#"<CustomJoint name="pivot">
							<TransformAxisSet>
								<objects>
									<TransformAxis name="">
										<is_rotation>true</is_rotation>
										<coordinate>swing</coordinate>
										<axis>0 0 2</axis>
									</TransformAxis>
								</objects>
							</TransformAxisSet>"#;
    let t = text.replace("<PinJoint name=\"pivot\">", custom).replace("</PinJoint>", "</CustomJoint>");
    let d = parse_model(&t, "tas.osim", &ReadOptions { strict: true }).unwrap();
    let JointKindDoc::Custom { axes } = &d.joint("pivot").unwrap().kind else { panic!() };
    let names: Vec<&str> = axes.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"]);
    assert_eq!(axes[0].coordinates, ["swing"]);
    assert_eq!(axes[0].axis, [0.0, 0.0, 2.0]);
    assert_eq!(axes[0].function, FunctionDoc::Linear { slope: 1.0, intercept: 0.0 });
    // one rotation given: a2 = y (not parallel to z), a3 = normalise(a2 x a1) = x
    assert_eq!(axes[1].axis, [0.0, 1.0, 0.0]);
    assert_eq!(axes[2].axis, [1.0, 0.0, 0.0]);
    assert_eq!(axes[2].function, FunctionDoc::Constant(0.0));
    assert_eq!([axes[3].axis, axes[4].axis, axes[5].axis], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
}
