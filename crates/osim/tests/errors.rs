//! Every load error names the file, the line and the element (variant + Display text).

use std::path::PathBuf;

use exo_osim::*;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join(name)
}

fn fixture() -> String {
    std::fs::read_to_string(data("two_link_v40000.osim")).unwrap()
}

/// 1-based line of the first occurrence of `needle`.
fn line_of(text: &str, needle: &str) -> u32 {
    let i = text.find(needle).unwrap_or_else(|| panic!("{needle} not in text"));
    text[..i].matches('\n').count() as u32 + 1
}

/// Parse a variant of the fixture with `from` replaced by `to`; return the error and the line of `to`.
fn variant(from: &str, to: &str) -> (OsimError, u32, String) {
    let text = fixture();
    assert!(text.contains(from), "{from}");
    let t = text.replacen(from, to, 1);
    let line = line_of(&t, to);
    let e = parse_model(&t, "variant.osim", &ReadOptions::default()).unwrap_err();
    let s = e.to_string();
    (e, line, s)
}

#[test]
fn missing_file_is_named() {
    let p = data("no_such_model.osim");
    let e = read_model(&p, &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, OsimError::FileNotFound { .. }), "{e:?}");
    assert!(e.to_string().contains("no_such_model.osim"), "{e}");
}

#[test]
fn malformed_xml_reports_file_line_and_column() {
    let e = read_model(&data("malformed.osim"), &ReadOptions::default()).unwrap_err();
    let OsimError::Xml { line, column, .. } = &e else { panic!("{e:?}") };
    // the stray </BodySet> closes an open <objects> on line 6
    assert_eq!(*line, 6);
    assert!(*column > 0);
    let s = e.to_string();
    assert!(s.contains("malformed.osim:6:"), "{s}");
}

#[test]
fn negative_max_isometric_force() {
    let (e, line, s) = variant("<max_isometric_force>500<", "<max_isometric_force>-500<");
    let OsimError::NonPhysical { line: l, element, found, .. } = &e else { panic!("{e:?}") };
    assert_eq!(*l, line);
    assert_eq!(
        element,
        "/OpenSimDocument/Model[@name='two_link']/ForceSet[@name='forceset']/objects/Thelen2003Muscle[@name='flexor']/max_isometric_force"
    );
    assert_eq!(found, "-500");
    assert!(
        s.starts_with(&format!("variant.osim:{line}: ")) && s.contains(element.as_str()) && s.contains(">= 0"),
        "{s}"
    );
}

#[test]
fn nan_mass() {
    let (e, line, s) = variant("<mass>2</mass>", "<mass>NaN</mass>");
    let OsimError::NonPhysical { line: l, element, .. } = &e else { panic!("{e:?}") };
    assert_eq!(*l, line);
    assert!(element.ends_with("Body[@name='upper']/mass"), "{element}");
    assert!(
        s.contains(&format!("variant.osim:{line}:")) && s.contains("Body[@name='upper']/mass") && s.contains("NaN"),
        "{s}"
    );
}

#[test]
fn negative_time_constant_and_radius() {
    let (e, _, s) = variant(
        "<optimal_fiber_length>0.1<",
        "<activation_time_constant>-0.01</activation_time_constant><optimal_fiber_length>0.1<",
    );
    assert!(matches!(e, OsimError::NonPhysical { .. }) && s.contains("activation_time_constant"), "{s}");
    let (e, _, s) = variant("<radius>0.01</radius>", "<radius>-0.01</radius>");
    assert!(matches!(e, OsimError::NonPhysical { .. }) && s.contains("WrapCylinder[@name='drum']/radius"), "{s}");
}

#[test]
fn unknown_body_in_a_socket() {
    let (e, line, s) = variant(
        "<PathPoint name=\"c2\"><socket_parent_frame>/bodyset/lower</socket_parent_frame>",
        "<PathPoint name=\"c2\"><socket_parent_frame>/bodyset/nowhere</socket_parent_frame>",
    );
    let OsimError::UnknownReference { line: l, kind, name, element, .. } = &e else { panic!("{e:?}") };
    assert_eq!((*l, *kind, name.as_str()), (line, "frame", "/bodyset/nowhere"));
    assert!(element.ends_with("PathPoint[@name='c2']/socket_parent_frame"), "{element}");
    assert!(
        s.contains(&format!("variant.osim:{line}:")) && s.contains("nowhere") && s.contains("PathPoint[@name='c2']"),
        "{s}"
    );
    // legacy <body> form
    let text = std::fs::read_to_string(data("legacy_v20000.osim")).unwrap();
    let t = text.replacen("<body>bob</body>", "<body>rob</body>", 1);
    let e = parse_model(&t, "legacy.osim", &ReadOptions::default()).unwrap_err();
    let line = line_of(&t, "<body>rob</body>");
    assert!(matches!(&e, OsimError::UnknownReference { kind: "body", .. }), "{e:?}");
    let s = e.to_string();
    assert!(
        s.contains(&format!("legacy.osim:{line}:"))
            && s.contains("'rob'")
            && s.contains("MuscleViaPoint[@name='m1-P2']/body"),
        "{s}"
    );
}

#[test]
fn unknown_joint_frame_and_coordinate() {
    let (e, _, s) = variant("<socket_parent_frame>knee_in_upper<", "<socket_parent_frame>knee_in_thigh<");
    assert!(matches!(e, OsimError::UnknownReference { kind: "frame", .. }), "{s}");
    assert!(s.contains("CustomJoint[@name='knee']/socket_parent_frame"), "{s}");
    let (e, line, s) = variant("<coordinate>q1</coordinate>", "<coordinate>q9</coordinate>");
    assert!(matches!(e, OsimError::UnknownReference { kind: "coordinate", .. }), "{s}");
    assert!(s.contains(&format!(":{line}:")) && s.contains("CoordinateActuator[@name='q1_motor']/coordinate"), "{s}");
}

#[test]
fn unknown_wrap_object_in_a_path_wrap() {
    let (e, line, s) = variant("<wrap_object>drum<", "<wrap_object>nodrum<");
    let OsimError::UnknownReference { line: l, kind, name, .. } = &e else { panic!("{e:?}") };
    assert_eq!((*l, *kind, name.as_str()), (line, "wrap object", "nodrum"));
    assert!(
        s.contains(&format!("variant.osim:{line}:"))
            && s.contains("PathWrap[@name='pathwrap']/wrap_object")
            && s.contains("drum"),
        "{s}"
    );
}

#[test]
fn bad_quadrant() {
    let (e, line, s) = variant("<quadrant>+x</quadrant>", "<quadrant>+w</quadrant>");
    let OsimError::BadValue { line: l, element, found, .. } = &e else { panic!("{e:?}") };
    assert_eq!(*l, line);
    assert!(element.ends_with("WrapCylinder[@name='drum']/quadrant"), "{element}");
    assert_eq!(found, "'+w'");
    assert!(s.contains(&format!("variant.osim:{line}:")) && s.contains("quadrant") && s.contains("'+w'"), "{s}");
}

#[test]
fn bad_wrap_method() {
    let (e, line, s) = variant("<method>Midpoint</method>", "<method>middle</method>");
    let OsimError::BadValue { line: l, element, .. } = &e else { panic!("{e:?}") };
    assert_eq!(*l, line);
    assert!(element.ends_with("PathWrap[@name='pathwrap']/method"), "{element}");
    assert!(s.contains(&format!("variant.osim:{line}:")) && s.contains("'middle'") && s.contains("hybrid"), "{s}");
}

#[test]
fn bad_numbers_and_versions() {
    let (e, line, s) = variant("<gravity>0 -9.81 0</gravity>", "<gravity>0 -9.81</gravity>");
    assert!(matches!(e, OsimError::BadValue { .. }), "{s}");
    assert!(s.contains(&format!(":{line}:")) && s.contains("3 numbers") && s.contains("2 numbers"), "{s}");
    let (e, _, s) = variant("<range>-1 2</range>", "<range>-1 abc</range>");
    assert!(
        matches!(e, OsimError::BadValue { .. }) && s.contains("'abc'") && s.contains("Coordinate[@name='q1']/range"),
        "{s}"
    );
    let (e, _, s) = variant("Version=\"40000\"", "Version=\"10600\"");
    assert!(matches!(e, OsimError::Unsupported { .. }) && s.contains("10600"), "{s}");
    let t = fixture().replace("PinJoint", "BallJoint");
    let e = parse_model(&t, "ball.osim", &ReadOptions::default()).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, OsimError::Unsupported { .. }) && s.contains("BallJoint") && s.contains("ball.osim:"), "{s}");
}
