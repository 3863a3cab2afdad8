//! Legacy-only conversions that are more than a renamed element (osim-format.md §1).
//!
//! The simple version rules live next to the element they touch:
//! - `< 30501` ground Body -> Ground frame; nested `<Joint>` -> JointSet (`mod.rs`, `joint.rs`),
//! - `< 30505` `location_in_parent`/`orientation_in_parent` -> parent offset frame (`joint.rs`),
//! - `< 30507` `<CoordinateSet><objects>` -> `<coordinates>` (`joint.rs`),
//! - `< 30513` muscle `min_control == 0` / `max_control == 1` removed ([`remove_default_controls`]),
//! - `< 30514` `reverse` swaps parent and child (`joint.rs`),
//! - `<= 20301` MusclePointSet/MuscleWrapSet/`pennation_angle` renames (`force.rs`),
//! - any version: `NaturalCubicSpline`/`natCubicSpline` -> SimmSpline (`function.rs`), `isDisabled` -> `appliesForce`.

use super::Reader;
use super::joint::{AXIS_NAMES, DEFAULT_AXES};
use super::xml::{N, Res, set_items};
use crate::document::{FunctionDoc, TransformAxisDoc};

/// `< 30513`: a muscle's `min_control` equal to 0 and `max_control` equal to 1 are deleted so the
/// muscle's own defaults apply.
pub(crate) fn remove_default_controls(version: i32, min: Option<f64>, max: Option<f64>) -> (Option<f64>, Option<f64>) {
    if version < 30513 { (min.filter(|v| *v != 0.0), max.filter(|v| *v != 1.0)) } else { (min, max) }
}

/// Old CustomJoint `<TransformAxisSet>` (axes flagged `is_rotation`) to the six-axis form;
/// missing axes are made independent of the given ones.
pub(crate) fn transform_axis_set<'a, 'i>(r: &Reader<'a, 'i>, ts: N<'a, 'i>) -> Res<[TransformAxisDoc; 6]> {
    let mut rot: Vec<TransformAxisDoc> = Vec::new();
    let mut tra: Vec<TransformAxisDoc> = Vec::new();
    for ta in set_items(ts) {
        if ta.tag_name().name() != "TransformAxis" {
            return Err(r.ctx.bad(ta, "<TransformAxis>", format!("<{}>", ta.tag_name().name())));
        }
        let is_rot = r.ctx.bool_or(ta, &["is_rotation"], false)?;
        let (list, base) = if is_rot { (&mut rot, 0) } else { (&mut tra, 3) };
        if list.len() == 3 {
            return Err(r.ctx.bad(
                ta,
                format!("at most 3 {} axes", if is_rot { "rotation" } else { "translation" }),
                "a fourth",
            ));
        }
        let k = base + list.len();
        list.push(r.read_transform_axis(ta, AXIS_NAMES[k], DEFAULT_AXES[k])?);
    }
    let rot = complete(rot, 0);
    let tra = complete(tra, 3);
    let mut all = rot.into_iter().chain(tra);
    Ok(std::array::from_fn(|_| all.next().expect("complete() returns exactly 3 axes per group")))
}

fn normalise(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 { [v[0] / n, v[1] / n, v[2] / n] } else { v }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Fill a group of 3 axes (rotations at `base` 0, translations at 3) per osim-format.md §3.
fn complete(mut given: Vec<TransformAxisDoc>, base: usize) -> Vec<TransformAxisDoc> {
    let n = given.len();
    let mut axes: Vec<[f64; 3]> = given.iter().map(|a| a.axis).collect();
    for k in n..3 {
        axes.push(DEFAULT_AXES[base + k]);
    }
    match n {
        2 => axes[2] = normalise(cross(axes[0], axes[1])),
        1 => {
            let a1 = normalise(axes[0]);
            let a2 = axes[1];
            if (a1[0] * a2[0] + a1[1] * a2[1] + a1[2] * a2[2]).abs() > 1.0 - 1e-4 {
                axes[1] = axes[2];
            }
            axes[2] = normalise(cross(axes[1], axes[0]));
        }
        _ => {}
    }
    for k in n..3 {
        given.push(TransformAxisDoc {
            name: AXIS_NAMES[base + k].to_string(),
            coordinates: Vec::new(),
            axis: axes[k],
            function: FunctionDoc::Constant(0.0),
        });
    }
    given
}
