//! WrapObjectSet entries (cylinders, ellipsoids, spheres) and PathWrap method parsing.

use super::xml::{Bound, Ctx, N, Res, child, set_items, text};
use crate::document::{QuadrantDoc, WrapMethodDoc, WrapObjectDoc, WrapShapeDoc};

/// Wrap objects of a body or ground node. Unsupported kinds are warned about and their names
/// pushed to `unsupported` so that a PathWrap using one can fail clearly.
pub(crate) fn read_wrap_objects<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    owner: N<'a, 'i>,
    unsupported: &mut Vec<String>,
) -> Res<Vec<WrapObjectDoc>> {
    let mut out = Vec::new();
    let Some(set) = child(owner, "WrapObjectSet") else {
        return Ok(out);
    };
    for w in set_items(set) {
        let tag = w.tag_name().name();
        let shape = match tag {
            "WrapCylinder" => WrapShapeDoc::Cylinder {
                radius: ctx.f64_or(w, &["radius"], 1.0, Bound::Positive, "m")?,
                length: ctx.f64_or(w, &["length"], 1.0, Bound::Positive, "m")?,
            },
            "WrapEllipsoid" => {
                WrapShapeDoc::Ellipsoid { dimensions: ctx.vec_or::<3>(w, &["dimensions"], [0.05; 3], Bound::Positive)? }
            }
            "WrapSphere" => WrapShapeDoc::Sphere { radius: ctx.f64_or(w, &["radius"], 0.05, Bound::Positive, "m")? },
            _ => {
                let name = w.attribute("name").unwrap_or("").to_string();
                ctx.warn(w, format!("unsupported wrap object type {tag} '{name}' ignored"));
                unsupported.push(name);
                continue;
            }
        };
        let name = ctx.required_name(w)?;
        let xyz_body_rotation = ctx.vec_or::<3>(w, &["xyz_body_rotation"], [0.0; 3], Bound::Finite)?;
        let translation = ctx.vec_or::<3>(w, &["translation"], [0.0; 3], Bound::Finite)?;
        let active = ctx.bool_or(w, &["active"], true)?;
        let quadrant = match child(w, "quadrant") {
            None => QuadrantDoc { axis: None, sign: 0 },
            Some(q) => parse_quadrant(&text(q)).ok_or_else(|| {
                ctx.bad(q, "a quadrant: x, +x, -x, y, +y, -y, z, +z, -z (any case) or all", format!("'{}'", text(q)))
            })?,
        };
        out.push(WrapObjectDoc { name, xyz_body_rotation, translation, active, quadrant, shape });
    }
    Ok(out)
}

/// Quadrant string per osim-format.md §5 (`x`, `+X`, `-y`, `all`, ...); `None` if invalid.
pub fn parse_quadrant(s: &str) -> Option<QuadrantDoc> {
    let s = s.trim();
    if matches!(s, "all" | "ALL" | "All") {
        return Some(QuadrantDoc { axis: None, sign: 0 });
    }
    let (sign, rest) = match s.as_bytes().first()? {
        b'-' => (-1, &s[1..]),
        b'+' => (1, &s[1..]),
        _ => (1, s),
    };
    let axis = match rest {
        "x" | "X" => 0,
        "y" | "Y" => 1,
        "z" | "Z" => 2,
        _ => return None,
    };
    Some(QuadrantDoc { axis: Some(axis), sign })
}

/// PathWrap method (`hybrid`, `Hybrid`, `HYBRID`, ...); `None` if invalid.
pub fn parse_wrap_method(s: &str) -> Option<WrapMethodDoc> {
    match s.trim() {
        "hybrid" | "Hybrid" | "HYBRID" => Some(WrapMethodDoc::Hybrid),
        "midpoint" | "Midpoint" | "MIDPOINT" => Some(WrapMethodDoc::Midpoint),
        "axial" | "Axial" | "AXIAL" => Some(WrapMethodDoc::Axial),
        _ => None,
    }
}
