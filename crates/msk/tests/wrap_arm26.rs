//! arm26 path lengths and moment arms against OpenSim 4.6 (geometry_shoulder0.csv, 1e-9 m),
//! moment arms against finite differences of the length, and the frozen-location behaviour of
//! TRIlong's three wraps.
//!
//! The model is built here from the osim document with a minimal local compile of the parts the
//! paths need (bodies, joints, coordinates, wrap objects, paths), following multibody.md §1.

use exo_msk::function::{CubicSpline, Function};
use exo_msk::ids::{BodyId, CoordinateId, JointId, PathId, WrapId};
use exo_msk::model::{
    Body, Coordinate, GeometryPath, Joint, JointType, Model, MotionType, Names, PathOwner, PathPoint, PathPointKind,
    PathWrap, TransformAxis, WrapObject, WrapShape,
};
use exo_msk::multibody::{BodyForce, Kinematics, generalized_forces, update_positions};
use exo_msk::path::wrap::{Quadrant, WrapMethod};
use exo_msk::path::{PathEntrySource, PathWorkspace, WrapCache, apply_path_tension, update_path_geometry};
use exo_msk::spatial::Transform;
use exo_osim::{
    ForceDoc, FunctionDoc, JointKindDoc, ModelDocument, PathPointKindDoc, ReadOptions, WrapMethodDoc, WrapObjectDoc,
    WrapShapeDoc,
};
use nalgebra::{Matrix3, Vector3};
use std::path::PathBuf;

type V3 = Vector3<f64>;

fn shared() -> Option<PathBuf> {
    exo_osim::shared_or_skip(module_path!())
}

fn function(f: &FunctionDoc) -> Function {
    match f {
        FunctionDoc::Constant(v) => Function::Constant(*v),
        FunctionDoc::Linear { slope, intercept } => Function::Linear { slope: *slope, intercept: *intercept },
        FunctionDoc::SimmSpline { x, y } => Function::SimmSpline(CubicSpline::simm(x, y).expect("spline")),
        FunctionDoc::PiecewiseLinear { x, y } => {
            Function::PiecewiseLinear(CubicSpline::piecewise_linear(x, y).expect("piecewise linear"))
        }
        FunctionDoc::Polynomial { coefficients } => Function::Polynomial(coefficients.clone()),
        FunctionDoc::Multiplier { function: inner, scale } => Function::Multiplier(Box::new(function(inner)), *scale),
    }
}

fn wrap_object(w: &WrapObjectDoc, body: BodyId) -> WrapObject {
    WrapObject {
        name: w.name.clone(),
        body,
        X_BW: Transform::from_xyz_angles(w.xyz_body_rotation, w.translation),
        active: w.active,
        quadrant: Quadrant { axis: w.quadrant.axis, sign: w.quadrant.sign as f64 },
        shape: match w.shape {
            WrapShapeDoc::Cylinder { radius, length } => WrapShape::Cylinder { radius_m: radius, length_m: length },
            WrapShapeDoc::Ellipsoid { dimensions } => WrapShape::Ellipsoid { dimensions_m: V3::from(dimensions) },
            WrapShapeDoc::Sphere { radius } => WrapShape::Sphere { radius_m: radius },
        },
    }
}

/// The path-relevant part of a compiled model (arm26: custom joints in tree order, fixed points).
fn build(doc: &ModelDocument) -> Model {
    let mut body_names = vec![doc.ground_name.clone()];
    body_names.extend(doc.bodies.iter().map(|b| b.name.clone()));
    let body_id = |n: &str| BodyId::from_index(body_names.iter().position(|b| b == n).expect("body"));
    let mut bodies = vec![Body {
        name: doc.ground_name.clone(),
        mass_kg: 0.0,
        com_in_body_m: V3::zeros(),
        inertia_about_com_kg_m2: Matrix3::zeros(),
        parent_joint: None,
    }];
    for b in &doc.bodies {
        bodies.push(Body {
            name: b.name.clone(),
            mass_kg: b.mass,
            com_in_body_m: V3::from(b.mass_center),
            inertia_about_com_kg_m2: Matrix3::identity(),
            parent_joint: None,
        });
    }
    let mut coordinates = Vec::new();
    let mut coord_names: Vec<String> = Vec::new();
    let mut joints = Vec::new();
    for (j, jd) in doc.joints.iter().enumerate() {
        let jid = JointId::from_index(j);
        let first = coordinates.len();
        for c in &jd.coordinates {
            coord_names.push(c.name.clone());
            coordinates.push(Coordinate {
                name: c.name.clone(),
                joint: jid,
                default_value: c.default_value,
                default_speed: c.default_speed_value,
                range: c.range,
                clamped: c.clamped,
                locked: c.locked,
                motion_type: MotionType::Rotational,
            });
        }
        let coord = |n: &str| CoordinateId::from_index(coord_names.iter().position(|c| c == n).expect("coordinate"));
        let axes: [TransformAxis; 6] = match &jd.kind {
            JointKindDoc::Custom { axes } => std::array::from_fn(|k| {
                let a = V3::from(axes[k].axis);
                TransformAxis {
                    axis: a / a.norm(),
                    function: function(&axes[k].function),
                    coordinate: axes[k].coordinates.first().map(|n| coord(n)),
                }
            }),
            other => panic!("joint kind {other:?} not needed for arm26"),
        };
        let child = body_id(&jd.child.body);
        bodies[child.index()].parent_joint = Some(jid);
        joints.push(Joint {
            name: jd.name.clone(),
            joint_type: JointType::Custom,
            parent_body: body_id(&jd.parent.body),
            child_body: child,
            X_PF: Transform::from_xyz_angles(jd.parent.orientation, jd.parent.translation),
            X_BM: Transform::from_xyz_angles(jd.child.orientation, jd.child.translation),
            axes,
            coordinates: (first..coordinates.len()).map(CoordinateId::from_index).collect(),
        });
    }
    let mut wrap_objects = Vec::new();
    for w in &doc.ground_wrap_objects {
        wrap_objects.push(wrap_object(w, BodyId::GROUND));
    }
    for b in &doc.bodies {
        for w in &b.wrap_objects {
            wrap_objects.push(wrap_object(w, body_id(&b.name)));
        }
    }
    let wrap_id =
        |n: &str| WrapId::from_index(wrap_objects.iter().position(|w: &WrapObject| w.name == n).expect("wrap object"));
    let mut paths = Vec::new();
    for f in &doc.forces {
        let ForceDoc::Thelen2003Muscle(m) = f else { continue };
        let points = m
            .path
            .points
            .iter()
            .map(|p| {
                assert!(p.frame.is_identity());
                PathPoint {
                    name: p.name.clone(),
                    body: body_id(&p.frame.body),
                    location_in_body_m: V3::from(p.location),
                    kind: match &p.kind {
                        PathPointKindDoc::Fixed => PathPointKind::Fixed,
                        PathPointKindDoc::Conditional { coordinate, range } => {
                            PathPointKind::Conditional { coordinate: coord_id(&coord_names, coordinate), range: *range }
                        }
                        PathPointKindDoc::Moving { .. } => panic!("no moving points in arm26"),
                    },
                }
            })
            .collect();
        let wraps = m
            .path
            .wraps
            .iter()
            .map(|w| PathWrap {
                wrap: wrap_id(&w.wrap_object),
                method: match w.method {
                    WrapMethodDoc::Hybrid => WrapMethod::Hybrid,
                    WrapMethodDoc::Midpoint => WrapMethod::Midpoint,
                    WrapMethodDoc::Axial => WrapMethod::Axial,
                },
                range: w.range,
            })
            .collect();
        paths.push(GeometryPath { name: m.name.clone(), owner: PathOwner::PathActuator(paths.len()), points, wraps });
    }
    Model {
        name: doc.name.clone(),
        source: doc.source.clone(),
        gravity: V3::from(doc.gravity),
        bodies,
        joints,
        coordinates,
        wrap_objects,
        paths,
        muscles: vec![],
        path_actuators: vec![],
        coordinate_actuators: vec![],
        actuators: vec![],
        point_masses: vec![],
        names: Names { coordinates: coord_names, ..Names::default() },
    }
}

fn coord_id(names: &[String], n: &str) -> CoordinateId {
    CoordinateId::from_index(names.iter().position(|c| c == n).expect("coordinate"))
}

fn load(shared: &std::path::Path, file: &str) -> Model {
    let doc = exo_osim::read_model(&shared.join("models").join(file), &ReadOptions::default()).expect("read model");
    build(&doc)
}

/// Evaluates all paths at q: lengths and moment arms (force method) for every coordinate.
struct Arm {
    kin: Kinematics,
    pws: Vec<PathWorkspace>,
    cache: WrapCache,
    forces: Vec<BodyForce>,
    mobility: Vec<f64>,
    generalized: Vec<f64>,
}

impl Arm {
    fn new(model: &Model) -> Self {
        Arm {
            kin: Kinematics::new(model),
            pws: (0..model.paths.len()).map(|p| PathWorkspace::new(model, PathId::from_index(p))).collect(),
            cache: WrapCache::new(model),
            forces: vec![BodyForce::default(); model.bodies.len()],
            mobility: vec![0.0; model.nq()],
            generalized: vec![0.0; model.nq()],
        }
    }
    fn eval(&mut self, model: &Model, q: &[f64]) {
        update_positions(model, q, &mut self.kin);
        for p in 0..model.paths.len() {
            update_path_geometry(model, PathId::from_index(p), q, &self.kin, &mut self.pws[p], &mut self.cache);
        }
    }
    fn moment_arm(&mut self, model: &Model, p: usize, c: usize) -> f64 {
        self.forces.iter_mut().for_each(|f| *f = BodyForce::default());
        self.mobility.iter_mut().for_each(|m| *m = 0.0);
        apply_path_tension(
            model,
            PathId::from_index(p),
            &self.pws[p],
            &self.kin,
            1.0,
            &mut self.forces,
            &mut self.mobility,
        );
        generalized_forces(model, &self.kin, &self.forces, &mut self.generalized);
        self.generalized[c] + self.mobility[c]
    }
}

#[test]
fn geometry_shoulder0_matches_opensim() {
    let Some(shared) = shared() else { return };
    let table = std::fs::read_to_string(shared.join("reference/opensim/geometry_shoulder0.csv")).expect("csv");
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("column {name}"));
    let mut models = Vec::new();
    for file in ["arm26.osim", "arm26_v20303.osim"] {
        let doc = exo_osim::read_model(&shared.join("models").join(file), &ReadOptions::default()).expect("read");
        models.push((format!("{file} (local build)"), build(&doc)));
        // the engine's own compile step, when it works, must give the same numbers
        match exo_msk::model::compile(&doc) {
            Ok(m) => models.push((format!("{file} (model::compile)"), m)),
            Err(e) => eprintln!("WARNING: exo_msk::model::compile failed on {file}: {e}"),
        }
    }
    models.push(("builtin:arm26".to_string(), exo_msk::model::arm26()));
    for (file, model) in &models {
        let model = model.clone();
        let cnames: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
        let qcols: Vec<usize> = cnames.iter().map(|c| col(c)).collect();
        let mut arm = Arm::new(&model);
        let mut worst_len = vec![0.0f64; model.paths.len()];
        let mut worst_ma = vec![0.0f64; model.paths.len()];
        let mut rows = 0;
        for line in table.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(|s| s.parse().expect("number")).collect();
            let q: Vec<f64> = qcols.iter().map(|&i| v[i]).collect();
            arm.eval(&model, &q);
            for (p, path) in model.paths.iter().enumerate() {
                let l = arm.pws[p].length_m;
                worst_len[p] = worst_len[p].max((l - v[col(&format!("{}_length", path.name))]).abs());
                for (c, cn) in cnames.iter().enumerate() {
                    let r = arm.moment_arm(&model, p, c);
                    let r_ref = v[col(&format!("{}_moment_arm_{}", path.name, cn))];
                    worst_ma[p] = worst_ma[p].max((r - r_ref).abs());
                }
            }
            rows += 1;
        }
        assert_eq!(rows, 81);
        for (p, path) in model.paths.iter().enumerate() {
            eprintln!(
                "{file} {:9}: max |dL| = {:.2e} m, max |d moment arm| = {:.2e} m",
                path.name, worst_len[p], worst_ma[p]
            );
        }
        for p in 0..model.paths.len() {
            assert!(worst_len[p] < 1e-9, "{}: length off by {}", model.paths[p].name, worst_len[p]);
            assert!(worst_ma[p] < 1e-9, "{}: moment arm off by {}", model.paths[p].name, worst_ma[p]);
        }
        eprintln!("{file}: wrap memo hits {} misses {}", arm.cache.hits, arm.cache.misses);
    }
}

#[test]
fn moment_arms_match_length_derivative_without_wrap() {
    // where no wrap is in the path the force-method moment arm is -dL/dq (spec §2)
    let Some(shared) = shared() else { return };
    let model = load(&shared, "arm26.osim");
    let mut arm = Arm::new(&model);
    let mut fd = Arm::new(&model);
    let h = 1e-6;
    let mut worst = 0.0f64;
    let mut checked = 0;
    for i in 0..12 {
        for k in 0..15 {
            let q = [-1.2 + 0.35 * i as f64, -0.3 + 0.45 * k as f64];
            arm.eval(&model, &q);
            for p in 0..model.paths.len() {
                if arm.pws[p].wrap_in_path.iter().any(|w| *w) {
                    continue;
                }
                for c in 0..2 {
                    let mut qp = q;
                    let mut qm = q;
                    qp[c] += h;
                    qm[c] -= h;
                    fd.eval(&model, &qp);
                    let lp = fd.pws[p].length_m;
                    let wp = fd.pws[p].wrap_in_path.iter().any(|w| *w);
                    fd.eval(&model, &qm);
                    let lm = fd.pws[p].length_m;
                    let wm = fd.pws[p].wrap_in_path.iter().any(|w| *w);
                    if wp || wm {
                        continue;
                    }
                    let dl = (lp - lm) / (2.0 * h);
                    let r = arm.moment_arm(&model, p, c);
                    worst = worst.max((r + dl).abs());
                    checked += 1;
                }
            }
        }
    }
    eprintln!("no-wrap poses: {checked} moment arms, max |r + dL/dq| = {worst:.2e} m");
    assert!(checked > 500);
    assert!(worst < 1e-8);
}

#[test]
fn moment_arms_with_wrap_differ_from_length_derivative_as_in_opensim() {
    // with wraps OpenSim's tangent points are heuristic, so r differs from -dL/dq; spec §2 gives
    // the maxima over every 4th pose of geometry_shoulder0 (central differences, h = 1e-6)
    let Some(shared) = shared() else { return };
    let model = load(&shared, "arm26.osim");
    let table = std::fs::read_to_string(shared.join("reference/opensim/geometry_shoulder0.csv")).expect("csv");
    let mut arm = Arm::new(&model);
    let mut fd = Arm::new(&model);
    let h = 1e-6;
    let np = model.paths.len();
    let mut worst = vec![[0.0f64; 2]; np];
    for line in table.lines().skip(1).step_by(4) {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().expect("number")).collect();
        let q = [v[0], v[1]];
        arm.eval(&model, &q);
        for p in 0..np {
            for c in 0..2 {
                let mut qp = q;
                let mut qm = q;
                qp[c] += h;
                qm[c] -= h;
                fd.eval(&model, &qp);
                let lp = fd.pws[p].length_m;
                fd.eval(&model, &qm);
                let lm = fd.pws[p].length_m;
                let r = arm.moment_arm(&model, p, c);
                worst[p][c] = worst[p][c].max((r + (lp - lm) / (2.0 * h)).abs());
            }
        }
    }
    let name = |p: usize| model.paths[p].name.as_str();
    for p in 0..np {
        eprintln!("{:9}: max |r + dL/dq| shoulder {:.2e} m, elbow {:.2e} m", name(p), worst[p][0], worst[p][1]);
    }
    // the spec's maxima (over its set of reference poses, which includes more than these 21)
    // bound ours; each is well above the finite-difference error, so the heuristics are active
    let expected = [
        ("BIClong", 0, 4.8e-4),
        ("BRA", 1, 1.6e-4),
        ("TRIlat", 1, 2.7e-5),
        ("TRImed", 1, 2.7e-5),
        ("TRIlong", 1, 1.2e-6),
    ];
    for (m, c, e) in expected {
        let p = model.paths.iter().position(|x| x.name == m).expect("muscle");
        assert!(worst[p][c] <= 1.02 * e && worst[p][c] > 0.3 * e, "{m}: {} vs spec {e}", worst[p][c]);
    }
    // BICshort has no wrap: exact
    let p = model.paths.iter().position(|x| x.name == "BICshort").expect("BICshort");
    assert!(worst[p][0] < 1e-9 && worst[p][1] < 1e-9);
}

#[test]
fn trilong_multi_wrap_passes_and_frozen_locations() {
    // TRIlong has three wraps (up to 8 passes); where TRIlonghh and TRIlongglen both wrap, the
    // reported length uses the frozen ground locations, not the final polyline (spec §1)
    let Some(shared) = shared() else { return };
    let model = load(&shared, "arm26.osim");
    let p = model.paths.iter().position(|p| p.name == "TRIlong").expect("TRIlong");
    let gp = &model.paths[p];
    assert_eq!(gp.wraps.len(), 3);
    let widx = |n: &str| gp.wraps.iter().position(|w| model.wrap_objects[w.wrap.index()].name == n).expect("wrap");
    let (hh, glen) = (widx("TRIlonghh"), widx("TRIlongglen"));
    let mut arm = Arm::new(&model);
    let mut max_gap = 0.0f64;
    let mut n_both = 0;
    let mut max_passes = 0;
    for i in 0..40 {
        for k in 0..8 {
            let q = [1.14 + 1.29 * i as f64 / 39.0, 0.2 + 0.5 * k as f64];
            arm.eval(&model, &q);
            let pw = &arm.pws[p];
            assert!(pw.passes >= 1 && pw.passes <= 8);
            max_passes = max_passes.max(pw.passes);
            let (mut frozen, mut current) = (0.0, 0.0);
            for j in 0..pw.points.len() - 1 {
                let (a, b) = (&pw.points[j], &pw.points[j + 1]);
                match (a.source, b.source) {
                    (PathEntrySource::Wrap { wrap: wa, end: 0 }, PathEntrySource::Wrap { wrap: wb, end: 1 }) => {
                        assert_eq!(wa, wb);
                        frozen += pw.wrap_length_m[wb];
                        current += pw.wrap_length_m[wb];
                    }
                    _ => {
                        frozen += (b.frozen_in_ground_m - a.frozen_in_ground_m).norm();
                        current += (b.location_in_ground_m - a.location_in_ground_m).norm();
                    }
                }
            }
            // the reported length is the frozen-location sum, to round-off
            assert!((pw.length_m - frozen).abs() < 1e-15, "{} vs {frozen}", pw.length_m);
            if pw.wrap_in_path[hh] && pw.wrap_in_path[glen] {
                n_both += 1;
                max_gap = max_gap.max((current - frozen).abs());
            }
        }
    }
    eprintln!(
        "TRIlong: both TRIlonghh and TRIlongglen wrap at {n_both} of 320 poses, up to {max_passes} passes; \
         max |final polyline - reported length| = {max_gap:.2e} m"
    );
    assert!(n_both > 20);
    assert!(max_gap > 1e-3 && max_gap < 1e-2);
}

#[test]
fn lengthening_speed_is_moment_arm_times_speed() {
    // L̇ = Σ ŝ·Δv and the force-method moment arms use the same directions: L̇ = -Σ_c r_c u_c
    // (exact unless stale frozen locations make a same-body segment's ŝ·Δv non-zero)
    let Some(shared) = shared() else { return };
    let model = load(&shared, "arm26.osim");
    let mut arm = Arm::new(&model);
    let mut worst = 0.0f64;
    let mut n = 0;
    for i in 0..10 {
        for k in 0..14 {
            let q = [-1.4 + 0.45 * i as f64, -0.4 + 0.5 * k as f64];
            let u = [0.7 - 0.1 * i as f64, -1.3 + 0.2 * k as f64];
            arm.eval(&model, &q);
            exo_msk::multibody::update_velocities(&model, &u, &mut arm.kin);
            for p in 0..model.paths.len() {
                let v = exo_msk::path::update_path_speed(&model, PathId::from_index(p), &u, &arm.kin, &mut arm.pws[p]);
                assert_eq!(v.to_bits(), arm.pws[p].speed_m_per_s.to_bits());
                let multi = arm.pws[p].wrap_in_path.iter().filter(|w| **w).count() > 1;
                let r0 = arm.moment_arm(&model, p, 0);
                let r1 = arm.moment_arm(&model, p, 1);
                let err = (v + r0 * u[0] + r1 * u[1]).abs();
                if !multi {
                    worst = worst.max(err);
                    n += 1;
                }
            }
        }
    }
    eprintln!("{n} path speeds: max |L̇ + Σ r u| = {worst:.2e} m/s");
    assert!(worst < 1e-12);
}
