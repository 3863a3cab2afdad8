//! ForceSet entries: Thelen2003Muscle, PathActuator, CoordinateActuator and GeometryPaths.

use super::Reader;
use super::function::function_prop;
use super::legacy::remove_default_controls;
use super::rotation;
use super::wrap::parse_wrap_method;
use super::xml::{Bound, N, Res, child, child_any, name_attr, set_items, text};
use crate::document::*;

/// OpenSim's contact force classes (Simbody and smooth contact models).
fn is_contact_force(tag: &str) -> bool {
    matches!(
        tag,
        "HuntCrossleyForce"
            | "ElasticFoundationForce"
            | "SmoothSphereHalfSpaceForce"
            | "HuntCrossleyForce_smooth"
            | "MeyerFregly2016Force"
            | "AckermannvandenBogert2010Force"
            | "EspositoMiller2018Force"
    ) || tag.contains("Contact")
}

impl<'a, 'i> Reader<'a, 'i> {
    /// One ForceSet item; `Ok(None)` (with a warning) for unsupported force types.
    pub(crate) fn read_force(&mut self, f: N<'a, 'i>) -> Res<Option<ForceDoc>> {
        let tag = f.tag_name().name();
        match tag {
            "Thelen2003Muscle" => Ok(Some(ForceDoc::Thelen2003Muscle(self.read_thelen(f)?))),
            "Millard2012EquilibriumMuscle" => Ok(Some(ForceDoc::Millard2012EquilibriumMuscle(self.read_millard(f)?))),
            "CoordinateLimitForce" => Ok(Some(ForceDoc::CoordinateLimitForce(self.read_coordinate_limit_force(f)?))),
            "PathSpring" => Ok(Some(ForceDoc::PathSpring(self.read_path_spring(f)?))),
            "TorqueActuator" => Ok(Some(ForceDoc::TorqueActuator(self.read_torque_actuator(f)?))),
            "PointActuator" => Ok(Some(ForceDoc::PointActuator(self.read_point_actuator(f)?))),
            "PathActuator" => {
                let name = self.ctx.required_name(f)?;
                let applies_force = self.applies_force(f)?;
                let path = self.read_path(f, &format!("/forceset/{name}"))?;
                let ctx = &self.ctx;
                Ok(Some(ForceDoc::PathActuator(PathActuatorDoc {
                    name,
                    applies_force,
                    path,
                    optimal_force: ctx.f64_or(f, &["optimal_force"], 1.0, Bound::Finite, "N")?,
                    min_control: ctx.opt_f64(f, &["min_control"])?.map(|v| v.0).unwrap_or(f64::NEG_INFINITY),
                    max_control: ctx.opt_f64(f, &["max_control"])?.map(|v| v.0).unwrap_or(f64::INFINITY),
                })))
            }
            "CoordinateActuator" => {
                let name = self.ctx.required_name(f)?;
                let applies_force = self.applies_force(f)?;
                let (cref, cn) = self
                    .socket(f, "coordinate")
                    .or_else(|| self.ctx.opt_text(f, &["coordinate"]))
                    .ok_or_else(|| self.ctx.missing(f, "coordinate", "the name of the actuated coordinate"))?;
                let coordinate = self.coordinate_ref(&cref, cn)?;
                let ctx = &self.ctx;
                Ok(Some(ForceDoc::CoordinateActuator(CoordinateActuatorDoc {
                    name,
                    applies_force,
                    coordinate,
                    optimal_force: ctx.f64_or(f, &["optimal_force"], 1.0, Bound::Finite, "N m or N")?,
                    min_control: ctx.opt_f64(f, &["min_control"])?.map(|v| v.0).unwrap_or(f64::NEG_INFINITY),
                    max_control: ctx.opt_f64(f, &["max_control"])?.map(|v| v.0).unwrap_or(f64::INFINITY),
                })))
            }
            _ => {
                let what = if tag.contains("Muscle") {
                    "muscle model"
                } else if is_contact_force(tag) {
                    "contact force"
                } else {
                    "force type"
                };
                self.ctx.warn(
                    f,
                    format!("unsupported {what} {tag} '{}' ignored: its force is missing from the model", name_attr(f)),
                );
                Ok(None)
            }
        }
    }

    /// `appliesForce` (4.x), else `!isDisabled` (old files), else true.
    pub(super) fn applies_force(&self, f: N<'a, 'i>) -> Res<bool> {
        if let Some(v) = self.ctx.opt_bool(f, &["appliesForce"])? {
            return Ok(v);
        }
        Ok(!self.ctx.bool_or(f, &["isDisabled"], false)?)
    }

    fn read_thelen(&mut self, f: N<'a, 'i>) -> Res<MuscleDoc> {
        let name = self.ctx.required_name(f)?;
        let applies_force = self.applies_force(f)?;
        for flag in ["ignore_tendon_compliance", "ignore_activation_dynamics"] {
            if self.ctx.bool_or(f, &[flag], false)? {
                let at = child(f, flag).unwrap_or(f);
                return Err(self.ctx.unsupported(at, format!("{flag} = true (must be false for Thelen2003Muscle)")));
            }
        }
        let path = self.read_path(f, &format!("/forceset/{name}"))?;
        let ctx = &self.ctx;
        let (min_control, max_control) = remove_default_controls(
            ctx.version,
            ctx.opt_f64(f, &["min_control"])?.map(|v| v.0),
            ctx.opt_f64(f, &["max_control"])?.map(|v| v.0),
        );
        let pos = Bound::Positive;
        let pennation_angle_at_optimal =
            ctx.f64_or(f, &["pennation_angle_at_optimal", "pennation_angle"], 0.0, Bound::NonNegative, "rad")?;
        if pennation_angle_at_optimal >= std::f64::consts::FRAC_PI_2 {
            let at = child_any(f, &["pennation_angle_at_optimal", "pennation_angle"]).unwrap_or(f);
            return Err(crate::error::OsimError::NonPhysical {
                file: ctx.file.clone(),
                line: ctx.line(at),
                element: ctx.path(at),
                expected: "an angle in [0, pi/2) rad".into(),
                found: format!("{pennation_angle_at_optimal}"),
            });
        }
        let minimum_activation = ctx.f64_or(f, &["minimum_activation"], 0.01, Bound::Positive, "")?;
        if !(0.01..1.0).contains(&minimum_activation) {
            let at = child(f, "minimum_activation").unwrap_or(f);
            return Err(crate::error::OsimError::NonPhysical {
                file: ctx.file.clone(),
                line: ctx.line(at),
                element: ctx.path(at),
                expected: "a number in [0.01, 1) (Thelen2003Muscle minimum_activation)".into(),
                found: format!("{minimum_activation}"),
            });
        }
        let maximum_pennation_angle = ctx.f64_or(f, &["maximum_pennation_angle"], 0.1f64.acos(), pos, "rad")?;
        let default_fiber_length = match ctx.opt_f64(f, &["default_fiber_length"])? {
            None => None,
            Some((v, c)) => Some(ctx.check(c, v, pos, "m")?),
        };
        Ok(MuscleDoc {
            min_control,
            max_control,
            max_isometric_force: ctx.f64_or(f, &["max_isometric_force"], 1000.0, Bound::NonNegative, "N")?,
            optimal_fiber_length: ctx.f64_or(f, &["optimal_fiber_length"], 0.1, pos, "m")?,
            tendon_slack_length: ctx.f64_or(f, &["tendon_slack_length"], 0.2, pos, "m")?,
            pennation_angle_at_optimal,
            max_contraction_velocity: ctx.f64_or(
                f,
                &["max_contraction_velocity"],
                10.0,
                pos,
                "optimal fibre lengths/s",
            )?,
            activation_time_constant: ctx.f64_or(f, &["activation_time_constant"], 0.015, pos, "s")?,
            deactivation_time_constant: ctx.f64_or(f, &["deactivation_time_constant"], 0.050, pos, "s")?,
            fmax_tendon_strain: ctx.f64_or(f, &["FmaxTendonStrain"], 0.04, pos, "")?,
            fmax_muscle_strain: ctx.f64_or(f, &["FmaxMuscleStrain"], 0.6, pos, "")?,
            kshape_active: ctx.f64_or(f, &["KshapeActive"], 0.45, pos, "")?,
            kshape_passive: ctx.f64_or(f, &["KshapePassive"], 5.0, pos, "")?,
            af: ctx.f64_or(f, &["Af"], 0.25, pos, "")?,
            flen: ctx.f64_or(f, &["Flen"], 1.4, pos, "")?,
            fv_linear_extrap_threshold: ctx.f64_or(f, &["fv_linear_extrap_threshold"], 0.95, pos, "")?,
            maximum_pennation_angle,
            minimum_activation,
            default_activation: ctx.f64_or(f, &["default_activation"], 0.05, Bound::Finite, "")?,
            default_fiber_length,
            optimal_force: ctx.f64_or(f, &["optimal_force"], 1.0, Bound::Finite, "N")?,
            element_path: ctx.path(f),
            line: ctx.line(f),
            name,
            applies_force,
            path,
        })
    }

    /// The GeometryPath of a muscle/actuator (`<= 20301`: MusclePointSet/MuscleWrapSet directly in the muscle).
    pub(super) fn read_path(&mut self, m: N<'a, 'i>, owner: &str) -> Res<GeometryPathDoc> {
        let gp = child(m, "GeometryPath");
        let container = gp.unwrap_or(m);
        let pname = gp.map(name_attr).filter(|s| !s.is_empty()).unwrap_or("path");
        let pown = format!("{owner}/{pname}");
        let pset = child_any(container, &["PathPointSet", "MusclePointSet"])
            .ok_or_else(|| self.ctx.missing(m, "GeometryPath", "a GeometryPath with a PathPointSet"))?;
        let mut points = Vec::new();
        for p in set_items(pset) {
            points.push(self.read_path_point(p, &pown)?);
        }
        if points.len() < 2 {
            return Err(self.ctx.bad(pset, "at least 2 path points", format!("{}", points.len())));
        }
        let mut wraps = Vec::new();
        if let Some(ws) = child_any(container, &["PathWrapSet", "MuscleWrapSet"]) {
            for w in set_items(ws) {
                let tag = w.tag_name().name();
                if tag != "PathWrap" && tag != "MuscleWrap" {
                    return Err(self.ctx.bad(w, "<PathWrap>", format!("<{tag}>")));
                }
                wraps.push(self.read_path_wrap(w)?);
            }
        }
        Ok(GeometryPathDoc { points, wraps })
    }

    fn read_path_wrap(&self, w: N<'a, 'i>) -> Res<PathWrapDoc> {
        let ctx = &self.ctx;
        let (obj, on) = ctx
            .opt_text(w, &["wrap_object"])
            .ok_or_else(|| ctx.missing(w, "wrap_object", "the name of a wrap object"))?;
        if !self.wraps.contains(&obj) {
            if self.unsupported_wraps.contains(&obj) {
                return Err(ctx.unsupported(on, format!("wrap object '{obj}' is of an unsupported type")));
            }
            let mut known = self.wraps.clone();
            known.sort();
            return Err(ctx.unknown(on, "wrap object", &obj, format!("; known wrap objects: {}", known.join(", "))));
        }
        let method = match child(w, "method") {
            None => WrapMethodDoc::Hybrid,
            Some(mn) => parse_wrap_method(&text(mn)).ok_or_else(|| {
                ctx.bad(
                    mn,
                    "a wrap method: hybrid, midpoint or axial (also Capitalised or UPPERCASE)",
                    format!("'{}'", text(mn)),
                )
            })?,
        };
        let range = match child(w, "range") {
            None => [-1, -1],
            Some(rn) => {
                let v = ctx.numbers_k(rn, 2)?;
                let mut r = [0i32; 2];
                for k in 0..2 {
                    if v[k].fract() != 0.0 || v[k].abs() > 1.0e9 {
                        return Err(ctx.bad(rn, "two integer point indices", text(rn)));
                    }
                    r[k] = v[k] as i32;
                }
                r
            }
        };
        Ok(PathWrapDoc { wrap_object: obj, method, range })
    }

    fn read_path_point(&self, p: N<'a, 'i>, pown: &str) -> Res<PathPointDoc> {
        let ctx = &self.ctx;
        let tag = p.tag_name().name();
        let name = p.attribute("name").unwrap_or("").trim().to_string();
        let own = format!("{pown}/{name}");
        let frame = if let Some((r, rn)) = self.socket(p, "parent_frame") {
            self.resolve_frame(&r, &own, rn)?
        } else if let Some((b, bn)) = ctx.opt_text(p, &["body"]) {
            self.body_by_name(&b, bn)?
        } else {
            return Err(ctx.missing(p, "socket_parent_frame", "the frame of the path point"));
        };
        let location = ctx.vec_or::<3>(p, &["location"], [0.0; 3], Bound::Finite)?;
        let kind = match tag {
            "PathPoint" | "MusclePoint" => PathPointKindDoc::Fixed,
            "ConditionalPathPoint" | "MuscleViaPoint" => {
                let (cref, cn) = self
                    .socket(p, "coordinate")
                    .or_else(|| ctx.opt_text(p, &["coordinate", "coordinates"]))
                    .ok_or_else(|| {
                        ctx.missing(p, "socket_coordinate", "the coordinate of the conditional path point")
                    })?;
                let coordinate = self.coordinate_ref(&cref, cn)?;
                let range = ctx
                    .opt_vec::<2>(p, &["range"], Bound::Finite)?
                    .ok_or_else(|| ctx.missing(p, "range", "the active range (min max)"))?;
                PathPointKindDoc::Conditional { coordinate, range }
            }
            "MovingPathPoint" | "MovingMusclePoint" => {
                let comp = |k: usize, funcs: &[&str], coord: &str| -> Res<(FunctionDoc, Option<String>)> {
                    let f = function_prop(ctx, p, funcs)?.unwrap_or(FunctionDoc::Constant(location[k]));
                    let c = match self.socket(p, coord).or_else(|| ctx.opt_text(p, &[coord])) {
                        Some((r, rn)) if !r.trim().is_empty() => Some(self.coordinate_ref(&r, rn)?),
                        _ => None,
                    };
                    Ok((f, c))
                };
                PathPointKindDoc::Moving {
                    x: comp(0, &["x_location", "XAttachment"], "x_coordinate")?,
                    y: comp(1, &["y_location", "YAttachment"], "y_coordinate")?,
                    z: comp(2, &["z_location", "ZAttachment"], "z_coordinate")?,
                }
            }
            other => return Err(ctx.unsupported(p, format!("path point type {other}"))),
        };
        // fixed and conditional points are expressed in their body directly
        let (frame, location) = match kind {
            PathPointKindDoc::Moving { .. } => (frame, location),
            _ if frame.is_identity() => (frame, location),
            _ => {
                let (loc, _) = rotation::compose(frame.translation, frame.orientation, location, [0.0; 3]);
                (FrameDoc::body_frame(&frame.body), loc)
            }
        };
        Ok(PathPointDoc { name, frame, location, kind })
    }
}
