//! Joints (CustomJoint, PinJoint, WeldJoint) and their coordinates, in 4.x and legacy forms.

use super::function::function_prop;
use super::legacy;
use super::xml::{Bound, N, Res, child, elements, set_items};
use super::{Reader, last_segment};
use crate::document::*;

/// Axis names of a SpatialTransform in order.
pub(crate) const AXIS_NAMES: [&str; 6] =
    ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"];

/// Default axis directions of the six slots (x, y, z for rotations and for translations).
pub(crate) const DEFAULT_AXES: [[f64; 3]; 6] =
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The function used when an axis gives none: LinearFunction(1, 0) with one coordinate, Constant 0 with none.
pub(crate) fn default_function(n_coords: usize) -> Option<FunctionDoc> {
    match n_coords {
        0 => Some(FunctionDoc::Constant(0.0)),
        1 => Some(FunctionDoc::Linear { slope: 1.0, intercept: 0.0 }),
        _ => None,
    }
}

impl<'a, 'i> Reader<'a, 'i> {
    /// Read one joint. `legacy_child` is the enclosing body of a joint nested in a Body (< 30501).
    pub(crate) fn read_joint(&mut self, j: N<'a, 'i>, legacy_child: Option<&str>) -> Res<JointDoc> {
        let name = self.ctx.required_name(j)?;
        let owner = format!("/jointset/{name}");
        let tag = j.tag_name().name();

        // frames: 4.x sockets, or legacy parent_body + location/orientation pairs (< 30505)
        let (mut parent, mut child_f) = if let Some((pref, pn)) = self.socket(j, "parent_frame") {
            let (cref, cn) = self
                .socket(j, "child_frame")
                .ok_or_else(|| self.ctx.missing(j, "socket_child_frame", "the joint's child frame"))?;
            (self.resolve_frame(&pref, &owner, pn)?, self.resolve_frame(&cref, &owner, cn)?)
        } else if let Some((pb, pbn)) = self.ctx.opt_text(j, &["parent_body"]) {
            let p = self.body_by_name(&pb, pbn)?;
            let c = match legacy_child {
                Some(b) => FrameDoc::body_frame(b),
                None => {
                    let (cb, cbn) = self
                        .ctx
                        .opt_text(j, &["child_body"])
                        .ok_or_else(|| self.ctx.missing(j, "child_body", "the joint's child body"))?;
                    self.body_by_name(&cb, cbn)?
                }
            };
            let ctx = &self.ctx;
            let parent = FrameDoc {
                body: p.body,
                translation: ctx.vec_or::<3>(j, &["location_in_parent"], [0.0; 3], Bound::Finite)?,
                orientation: ctx.vec_or::<3>(j, &["orientation_in_parent"], [0.0; 3], Bound::Finite)?,
            };
            let child_f = FrameDoc {
                body: c.body,
                translation: ctx.vec_or::<3>(j, &["location", "location_in_child"], [0.0; 3], Bound::Finite)?,
                orientation: ctx.vec_or::<3>(j, &["orientation", "orientation_in_child"], [0.0; 3], Bound::Finite)?,
            };
            (parent, child_f)
        } else {
            return Err(self.ctx.missing(j, "socket_parent_frame", "the joint's parent frame"));
        };
        // < 30514: reverse=true swaps parent and child frames
        if self.ctx.version < 30514 && self.ctx.bool_or(j, &["reverse"], false)? {
            std::mem::swap(&mut parent, &mut child_f);
        }

        // coordinates: 4.x <coordinates>, legacy <CoordinateSet><objects> (< 30507)
        let coord_nodes: Vec<N> = if let Some(c) = child(j, "coordinates") {
            elements(c).collect()
        } else if let Some(cs) = child(j, "CoordinateSet") {
            set_items(cs)
        } else {
            Vec::new()
        };
        let mut coordinates = Vec::new();
        for c in coord_nodes {
            if c.tag_name().name() != "Coordinate" {
                return Err(self.ctx.bad(c, "<Coordinate>", format!("<{}>", c.tag_name().name())));
            }
            let cd = self.read_coordinate(c)?;
            if self.coords.contains_key(&cd.name) || coordinates.iter().any(|x: &CoordinateDoc| x.name == cd.name) {
                return Err(self.ctx.bad(c, "a unique coordinate name", format!("'{}' used twice", cd.name)));
            }
            coordinates.push(cd);
        }

        let kind = match tag {
            "CustomJoint" => {
                let axes = if let Some(st) = child(j, "SpatialTransform") {
                    self.read_spatial_transform(st)?
                } else if let Some(ts) = child(j, "TransformAxisSet") {
                    legacy::transform_axis_set(self, ts)?
                } else {
                    self.ctx.warn(j, "CustomJoint without SpatialTransform: all six axes constant 0");
                    std::array::from_fn(|k| TransformAxisDoc {
                        name: AXIS_NAMES[k].to_string(),
                        coordinates: Vec::new(),
                        axis: DEFAULT_AXES[k],
                        function: FunctionDoc::Constant(0.0),
                    })
                };
                coordinates = self.order_coordinates(j, &axes, coordinates)?;
                JointKindDoc::Custom { axes }
            }
            "PinJoint" => {
                if coordinates.len() != 1 {
                    return Err(self.ctx.bad(
                        j,
                        "exactly 1 coordinate for a PinJoint",
                        format!("{}", coordinates.len()),
                    ));
                }
                JointKindDoc::Pin
            }
            "WeldJoint" => {
                if !coordinates.is_empty() {
                    return Err(self.ctx.bad(j, "no coordinates for a WeldJoint", format!("{}", coordinates.len())));
                }
                JointKindDoc::Weld
            }
            other => {
                return Err(self
                    .ctx
                    .unsupported(j, format!("joint type {other} (supported: CustomJoint, PinJoint, WeldJoint)")));
            }
        };
        for c in &coordinates {
            self.coords.insert(c.name.clone(), name.clone());
        }
        Ok(JointDoc { name, kind, parent, child: child_f, coordinates, path: self.ctx.path(j) })
    }

    fn read_coordinate(&self, c: N<'a, 'i>) -> Res<CoordinateDoc> {
        let ctx = &self.ctx;
        let name = ctx.required_name(c)?;
        let range = ctx.vec_or::<2>(c, &["range"], [-10.0, 10.0], Bound::Finite)?;
        if range[0] > range[1] {
            let rn = child(c, "range").unwrap_or(c);
            return Err(ctx.bad(rn, "range min <= max", format!("{} {}", range[0], range[1])));
        }
        Ok(CoordinateDoc {
            name,
            default_value: ctx.f64_or(c, &["default_value"], 0.0, Bound::Finite, "")?,
            default_speed_value: ctx.f64_or(c, &["default_speed_value"], 0.0, Bound::Finite, "")?,
            range,
            clamped: ctx.bool_or(c, &["clamped"], false)?,
            locked: ctx.bool_or(c, &["locked"], false)?,
            prescribed: ctx.bool_or(c, &["prescribed"], false)?,
            prescribed_function: function_prop(ctx, c, &["prescribed_function"])?,
        })
    }

    fn read_spatial_transform(&self, st: N<'a, 'i>) -> Res<[TransformAxisDoc; 6]> {
        let mut slots: [Option<TransformAxisDoc>; 6] = Default::default();
        let items: Vec<N> = if child(st, "objects").is_some() { set_items(st) } else { elements(st).collect() };
        for ta in items {
            if ta.tag_name().name() != "TransformAxis" {
                return Err(self.ctx.bad(ta, "<TransformAxis>", format!("<{}>", ta.tag_name().name())));
            }
            let nm = ta.attribute("name").unwrap_or("");
            let k = AXIS_NAMES.iter().position(|a| *a == nm).ok_or_else(|| {
                self.ctx.bad(ta, format!("a TransformAxis named one of {}", AXIS_NAMES.join(", ")), format!("'{nm}'"))
            })?;
            if slots[k].is_some() {
                return Err(self.ctx.bad(ta, "each TransformAxis name once", format!("'{nm}' twice")));
            }
            slots[k] = Some(self.read_transform_axis(ta, AXIS_NAMES[k], DEFAULT_AXES[k])?);
        }
        Ok(std::array::from_fn(|k| {
            slots[k].take().unwrap_or_else(|| TransformAxisDoc {
                name: AXIS_NAMES[k].to_string(),
                coordinates: Vec::new(),
                axis: DEFAULT_AXES[k],
                function: FunctionDoc::Constant(0.0),
            })
        }))
    }

    /// One TransformAxis (also used by the legacy TransformAxisSet conversion).
    pub(crate) fn read_transform_axis(
        &self,
        ta: N<'a, 'i>,
        name: &str,
        default_axis: [f64; 3],
    ) -> Res<TransformAxisDoc> {
        let coordinates: Vec<String> = match self.ctx.opt_text(ta, &["coordinates", "coordinate"]) {
            Some((t, _)) => t.split_whitespace().map(|s| last_segment(s).to_string()).collect(),
            None => Vec::new(),
        };
        let axis = self.ctx.vec_or::<3>(ta, &["axis"], default_axis, Bound::Finite)?;
        if axis == [0.0; 3] {
            let an = child(ta, "axis").unwrap_or(ta);
            return Err(self.ctx.bad(an, "a nonzero axis", "0 0 0"));
        }
        let function = match function_prop(&self.ctx, ta, &["function"])? {
            Some(f) => f,
            None => default_function(coordinates.len())
                .ok_or_else(|| self.ctx.missing(ta, "function", "a function for an axis of several coordinates"))?,
        };
        Ok(TransformAxisDoc { name: name.to_string(), coordinates, axis, function })
    }

    /// Order coordinates by first appearance in rotation1..translation3; check every axis reference.
    fn order_coordinates(
        &mut self,
        j: N<'a, 'i>,
        axes: &[TransformAxisDoc; 6],
        coords: Vec<CoordinateDoc>,
    ) -> Res<Vec<CoordinateDoc>> {
        let mut order: Vec<&str> = Vec::new();
        for a in axes.iter() {
            for c in &a.coordinates {
                if !coords.iter().any(|x| &x.name == c) {
                    let known: Vec<&str> = coords.iter().map(|x| x.name.as_str()).collect();
                    let at = child(j, "SpatialTransform").unwrap_or(j);
                    return Err(self.ctx.unknown(
                        at,
                        "coordinate",
                        c,
                        format!("; in axis {}; the joint's coordinates: {}", a.name, known.join(", ")),
                    ));
                }
                if !order.contains(&c.as_str()) {
                    order.push(c);
                }
            }
        }
        let mut out: Vec<CoordinateDoc> =
            order.iter().filter_map(|n| coords.iter().find(|c| c.name == *n).cloned()).collect();
        for c in coords.iter() {
            if !order.contains(&c.name.as_str()) {
                self.ctx.warn(j, format!("coordinate '{}' is not used by any TransformAxis", c.name));
                out.push(c.clone());
            }
        }
        Ok(out)
    }
}
