//! arm26 in 4.x (Version 40600) and 3.x (Version 20303) form reads to the same document, and the
//! values match the arm26 facts of osim-format.md.

use exo_osim::*;

fn load(name: &str) -> Option<ModelDocument> {
    let shared = exo_osim::shared_or_skip(module_path!())?;
    let path = shared.join("models").join(name);
    Some(read_model(&path, &ReadOptions { strict: true }).unwrap_or_else(|e| panic!("{e}")))
}

/// Everything with numeric effect: drop source, version, element paths, lines, diagnostics.
fn normalised(mut d: ModelDocument) -> ModelDocument {
    d.source.clear();
    d.version = 0;
    d.diagnostics.clear();
    for j in &mut d.joints {
        j.path.clear();
    }
    for f in &mut d.forces {
        if let ForceDoc::Thelen2003Muscle(m) = f {
            m.element_path.clear();
            m.line = 0;
        }
    }
    d
}

/// Compare two Debug renderings: text must match, numbers must agree to `rel` relative.
fn assert_same_numbers(a: &str, b: &str, rel: f64) {
    // numbers are maximal runs starting with a digit (or -/. before a digit) not inside an identifier
    let tok = |s: &str| -> Vec<String> {
        let b: Vec<char> = s.chars().collect();
        let n = b.len();
        let mut out = Vec::new();
        let mut text = String::new();
        let mut i = 0;
        while i < n {
            let next_digit = i + 1 < n && (b[i + 1].is_ascii_digit() || b[i + 1] == '.');
            let starts = b[i].is_ascii_digit() || ((b[i] == '-' || b[i] == '.') && next_digit);
            if starts && (i == 0 || !(b[i - 1].is_alphanumeric() || b[i - 1] == '_')) {
                out.push(std::mem::take(&mut text));
                let st = i;
                i += 1;
                while i < n
                    && (b[i].is_ascii_digit()
                        || matches!(b[i], '.' | 'e' | 'E')
                        || (matches!(b[i], '-' | '+') && matches!(b[i - 1], 'e' | 'E')))
                {
                    i += 1;
                }
                out.push(b[st..i].iter().collect());
            } else {
                text.push(b[i]);
                i += 1;
            }
        }
        out.push(text);
        out
    };
    let (ta, tb) = (tok(a), tok(b));
    assert_eq!(ta.len(), tb.len(), "different structure:\n{a}\n{b}");
    for (x, y) in ta.iter().zip(tb.iter()) {
        match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(u), Ok(v)) => assert!((u - v).abs() <= rel * u.abs().max(v.abs()), "{u} vs {v}"),
            _ => assert_eq!(x, y),
        }
    }
}

#[test]
fn arm26_v4_and_v3_give_identical_documents() {
    let (Some(v4), Some(v3)) = (load("arm26.osim"), load("arm26_v20303.osim")) else { return };
    assert_eq!(v4.version, 40600);
    assert_eq!(v3.version, 20303);
    assert!(v4.diagnostics.is_empty(), "{:?}", v4.diagnostics);
    assert!(v3.diagnostics.is_empty(), "{:?}", v3.diagnostics);
    let (a, b) = (normalised(v4), normalised(v3));
    // tolerance 1e-15 relative: both files write the same decimal values (4.x with 17 digits)
    assert_same_numbers(&format!("{a:?}"), &format!("{b:?}"), 1e-15);
    assert_eq!(a.bodies, b.bodies);
    assert_eq!(a.joints, b.joints);
    assert_eq!(a.ground_wrap_objects, b.ground_wrap_objects);
}

fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-15 * a.abs().max(b.abs()), "{a} vs {b}");
}

fn close3(a: [f64; 3], b: [f64; 3]) {
    for k in 0..3 {
        close(a[k], b[k]);
    }
}

// the digits below are the file's, not approximations of pi
#[allow(clippy::approx_constant)]
fn check_facts(d: &ModelDocument) {
    assert_eq!(d.name, "arm26");
    assert_eq!(d.ground_name, "ground");
    close3(d.gravity, [0.0, -9.8066, 0.0]);

    // bodies
    assert_eq!(d.bodies.len(), 2);
    let h = d.body("r_humerus").unwrap();
    close(h.mass, 1.864572);
    close3(h.mass_center, [0.0, -0.180496, 0.0]);
    assert_eq!(h.inertia, [0.01481, 0.004551, 0.013193, 0.0, 0.0, 0.0]);
    let u = d.body("r_ulna_radius_hand").unwrap();
    close(u.mass, 1.534315);
    close3(u.mass_center, [0.0, -0.181479, 0.0]);
    assert_eq!(u.inertia, [0.019281, 0.001571, 0.020062, 0.0, 0.0, 0.0]);

    // joints and frames
    let s = d.joint("r_shoulder").unwrap();
    assert_eq!(
        s.parent,
        FrameDoc { body: "ground".into(), translation: [-0.017545, -0.007, 0.17], orientation: [0.0; 3] }
    );
    assert_eq!(s.child, FrameDoc::body_frame("r_humerus"));
    let e = d.joint("r_elbow").unwrap();
    assert_eq!(
        e.parent,
        FrameDoc { body: "r_humerus".into(), translation: [0.0061, -0.2904, -0.0123], orientation: [0.0; 3] }
    );
    assert_eq!(e.child, FrameDoc::body_frame("r_ulna_radius_hand"));
    let JointKindDoc::Custom { axes } = &s.kind else { panic!("shoulder is a CustomJoint") };
    assert_eq!(axes[0].coordinates, vec!["r_shoulder_elev".to_string()]);
    assert_eq!(axes[0].axis, [-0.05889802, 0.0023, 0.99826136]);
    assert_eq!(axes[0].function, FunctionDoc::Linear { slope: 1.0, intercept: 0.0 });
    assert_eq!(axes[1].axis, [0.0, 1.0, 0.0]);
    assert_eq!(axes[2].axis, [0.99826136, 0.0, 0.05889802]);
    for a in &axes[1..] {
        assert!(a.coordinates.is_empty());
        assert_eq!(a.function, FunctionDoc::Constant(0.0));
    }
    assert_eq!(axes[3].axis, [1.0, 0.0, 0.0]);
    assert_eq!(axes[5].name, "translation3");
    let JointKindDoc::Custom { axes } = &e.kind else { panic!("elbow is a CustomJoint") };
    assert_eq!(axes[0].axis, [0.04940001, 0.03660001, 0.99810825]);
    assert_eq!(axes[2].axis, [0.99810825, 0.0, -0.04940001]);

    // coordinates
    let (_, q1) = d.coordinate("r_shoulder_elev").unwrap();
    assert_eq!(q1.range, [-1.57079633, 3.14159265]);
    assert_eq!(
        (q1.default_value, q1.default_speed_value, q1.clamped, q1.locked, q1.prescribed),
        (0.0, 0.0, false, false, false)
    );
    assert!(q1.prescribed_function.is_none());
    let (_, q2) = d.coordinate("r_elbow_flex").unwrap();
    assert_eq!(q2.range, [0.0, 2.26892803]);

    // wrap objects
    assert_eq!(d.ground_wrap_objects.len(), 1);
    let g = &d.ground_wrap_objects[0];
    assert_eq!(g.name, "TRIlongglen");
    close3(g.xyz_body_rotation, [1.37532, -0.294612, 2.43596]);
    close3(g.translation, [-0.043905, -0.0039, 0.1478]);
    assert_eq!(g.quadrant, QuadrantDoc { axis: Some(0), sign: 1 });
    assert_eq!(g.shape, WrapShapeDoc::Cylinder { radius: 0.003, length: 0.03 });
    let names: Vec<&str> = h.wrap_objects.iter().map(|w| w.name.as_str()).collect();
    assert_eq!(names, ["TRIlonghh", "BIClonghh", "TRI"]);
    assert_eq!(h.wrap_objects[0].quadrant, QuadrantDoc { axis: Some(2), sign: 1 });
    assert_eq!(h.wrap_objects[0].shape, WrapShapeDoc::Ellipsoid { dimensions: [0.035, 0.02, 0.02] });
    close3(h.wrap_objects[0].xyz_body_rotation, [3.00162, -0.853466, 2.57419]);
    assert_eq!(h.wrap_objects[1].quadrant, QuadrantDoc { axis: Some(1), sign: -1 });
    assert_eq!(h.wrap_objects[1].shape, WrapShapeDoc::Ellipsoid { dimensions: [0.025, 0.02, 0.02] });
    close3(h.wrap_objects[1].translation, [0.0033, 0.0073, 0.0003]);
    assert_eq!(h.wrap_objects[2].quadrant, QuadrantDoc { axis: None, sign: 0 });
    assert_eq!(h.wrap_objects[2].shape, WrapShapeDoc::Cylinder { radius: 0.016, length: 0.05 });
    close3(h.wrap_objects[2].translation, [0.0028, -0.2919, -0.0069]);
    assert!(u.wrap_objects.is_empty());

    // muscles, in ForceSet order
    let m: Vec<&MuscleDoc> = d.muscles().collect();
    let names: Vec<&str> = m.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]);
    let fmax = [798.52, 624.3, 624.3, 624.3, 435.56, 987.26];
    let lopt = [0.134, 0.1138, 0.1138, 0.1157, 0.1321, 0.0858];
    let lts = [0.143, 0.098, 0.0908, 0.2723, 0.1923, 0.0535];
    let penn = [0.20943951, 0.15707963, 0.15707963, 0.0, 0.0, 0.0];
    let npts = [5, 5, 5, 9, 6, 2];
    for (k, mu) in m.iter().enumerate() {
        close(mu.max_isometric_force, fmax[k]);
        close(mu.optimal_fiber_length, lopt[k]);
        close(mu.tendon_slack_length, lts[k]);
        close(mu.pennation_angle_at_optimal, penn[k]);
        assert_eq!(mu.max_contraction_velocity, 10.0);
        assert_eq!(mu.activation_time_constant, 0.01);
        assert_eq!(mu.deactivation_time_constant, 0.04);
        assert_eq!(mu.fmax_tendon_strain, 0.033);
        assert_eq!(mu.fmax_muscle_strain, 0.6);
        assert_eq!(mu.kshape_active, 0.5);
        assert_eq!(mu.kshape_passive, 4.0);
        assert_eq!(mu.af, 0.3);
        assert_eq!(mu.flen, 1.8);
        // absent in both files: 4.x defaults
        assert_eq!(mu.fv_linear_extrap_threshold, 0.95);
        assert_eq!(mu.maximum_pennation_angle, 0.1f64.acos());
        assert_eq!(mu.minimum_activation, 0.01);
        assert_eq!(mu.default_activation, 0.05);
        assert_eq!(mu.default_fiber_length, None);
        assert_eq!(mu.optimal_force, 1.0);
        // 3.x min_control 0 / max_control 1 removed by the < 30513 rule; absent in 4.x
        assert_eq!((mu.min_control, mu.max_control), (None, None));
        assert!(mu.applies_force);
        assert_eq!(mu.path.points.len(), npts[k]);
        assert!(mu.path.points.iter().all(|p| p.kind == PathPointKindDoc::Fixed && p.frame.is_identity()));
    }
    let wraps = |k: usize| -> Vec<(&str, WrapMethodDoc, [i32; 2])> {
        m[k].path.wraps.iter().map(|w| (w.wrap_object.as_str(), w.method, w.range)).collect()
    };
    use WrapMethodDoc::Hybrid;
    assert_eq!(
        wraps(0),
        [("TRI", Hybrid, [-1, -1]), ("TRIlonghh", Hybrid, [-1, -1]), ("TRIlongglen", Hybrid, [-1, -1])]
    );
    assert_eq!(wraps(1), [("TRI", Hybrid, [-1, -1])]);
    assert_eq!(wraps(2), [("TRI", Hybrid, [-1, -1])]);
    assert_eq!(wraps(3), [("BIClonghh", Hybrid, [2, 3])]);
    assert!(wraps(4).is_empty());
    assert_eq!(wraps(5), [("TRI", Hybrid, [-1, -1])]);
    // first TRIlong point on ground, last on the forearm
    let p = &m[0].path.points;
    assert_eq!(p[0].name, "TRIlong-P1");
    assert_eq!(p[0].frame.body, "ground");
    close3(p[0].location, [-0.05365, -0.01373, 0.14723]);
    assert_eq!(p[4].frame.body, "r_ulna_radius_hand");
    close3(p[4].location, [-0.0219, 0.01046, -0.00078]);
    assert_eq!(d.markers.len(), 3);
}

#[test]
fn arm26_values_match_the_spec_facts() {
    let (Some(v4), Some(v3)) = (load("arm26.osim"), load("arm26_v20303.osim")) else { return };
    check_facts(&v4);
    check_facts(&v3);
}

#[test]
#[should_panic]
fn number_comparison_detects_differences() {
    assert_same_numbers("A { x: 1.0, y: [2.0] }", "A { x: 1.0, y: [2.0000001] }", 1e-15);
}
