//! OpenSim's GeometryPath (spec geometry-path.md §1-§3): the current path through the active path
//! points and the tangent points of the active wraps, its length, lengthening speed, and the body
//! forces of a tension along it.
//!
//! Wrapping follows SIMM/OpenSim (Delp et al. 2007, IEEE TBME 54:1940,
//! doi:10.1109/TBME.2007.901024), an obstacle-set method in the sense of Garner & Pandy 2000
//! (Comput Methods Biomech Biomed Engin 3:1, doi:10.1080/10255840008915251): each wrap object is
//! tried on the segments of its point range and replaces the best one by two tangent points and an
//! arc; with several wraps the passes repeat (up to 8) until the length settles.
//!
//! OpenSim caches a point's ground location the first time it is read during one evaluation of a
//! path and keeps it even when a later pass moves the wrap point (§1, "frozen ground locations");
//! this is reproduced here because it changes the numbers when several wraps interact.
#![allow(non_snake_case)]

use super::wrap::{WrapCode, WrapMethod, WrapResult, wrap_cylinder, wrap_ellipsoid, wrap_sphere};
use crate::ids::{BodyId, CoordinateId, PathId, WrapId};
use crate::model::{Model, PathPointKind, WrapShape};
use crate::multibody::{BodyForce, Kinematics};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// SimTK::Eps.
const EPS: f64 = f64::EPSILON;
/// SimTK::SignificantReal = Eps^(7/8).
const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;
/// Tolerance of ConditionalPathPoint ranges.
const CONDITIONAL_RANGE_TOL: f64 = 1e-5;
/// applyWrapObjects stops when the length changes by less than this between passes, m.
const PASS_LENGTH_TOL_M: f64 = 0.0005;
/// Remembered wrap results per wrap object.
const CACHE_SLOTS: usize = 16;

/// Where an element of the current path comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathEntrySource {
    /// A point of the PathPointSet (index into `GeometryPath::points`).
    Point(usize),
    /// A tangent point of a PathWrap (index into `GeometryPath::wraps`; `end` 0 = joined to the
    /// preceding point, 1 = to the following one).
    Wrap {
        /// PathWrap index.
        wrap: usize,
        /// 0 or 1.
        end: u8,
    },
}

/// One point of the final path of the last evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathEntry {
    /// Where it comes from.
    pub source: PathEntrySource,
    /// The body it moves with (a wrap point moves with its wrap object's body).
    pub body: BodyId,
    /// Current location in the body frame, m.
    pub location_in_body_m: V3,
    /// Current location in ground (`X_GB · location`), m: where forces are applied.
    pub location_in_ground_m: V3,
    /// Frozen ground location G (OpenSim's cached value; spec §1), m: used for lengths and
    /// segment directions.
    pub frozen_in_ground_m: V3,
    /// MovingPathPoint only: `d location_k / d q_k` at the unclamped coordinates, body frame.
    pub dlocation_dq: V3,
}

/// Per-path buffers and results of [`update_path_geometry`] / [`update_path_speed`].
#[derive(Clone, Debug)]
pub struct PathWorkspace {
    /// Path length, m.
    pub length_m: f64,
    /// Lengthening speed, m/s.
    pub speed_m_per_s: f64,
    /// The final path (active points and tangent points in order).
    pub points: Vec<PathEntry>,
    /// Per PathWrap (in PathWrapSet order): whether it is in the final path.
    pub wrap_in_path: Vec<bool>,
    /// Per PathWrap: its arc length on the surface, m (meaningful where `wrap_in_path`).
    pub wrap_length_m: Vec<f64>,
    /// Number of applyWrapObjects passes of the last evaluation.
    pub passes: usize,
    // scratch, sized by `new`
    seq: Vec<Entry>,
    point_active: Vec<bool>,
    point_g: Vec<V3>,
    point_loc: Vec<V3>,
    point_dloc: Vec<V3>,
    wrap_pts: Vec<[WrapPointState; 2]>,
    order: Vec<usize>,
    result: Vec<WrapCode>,
}

/// An element of the path being built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Entry {
    Point(usize),
    Wrap(usize, u8),
}

/// State of one of the two wrap points owned by a PathWrap.
#[derive(Clone, Copy, Debug, Default)]
struct WrapPointState {
    location_in_body: V3,
    frozen_g: Option<V3>,
}

impl PathWorkspace {
    /// Buffers for path `path` of `model`.
    pub fn new(model: &Model, path: PathId) -> Self {
        let gp = &model.paths[path.index()];
        let n = gp.points.len();
        let w = gp.wraps.len();
        let z = V3::zeros();
        Self {
            length_m: 0.0,
            speed_m_per_s: 0.0,
            points: Vec::with_capacity(n + 2 * w),
            wrap_in_path: vec![false; w],
            passes: 0,
            seq: Vec::with_capacity(n + 2 * w),
            point_active: vec![false; n],
            point_g: vec![z; n],
            point_loc: vec![z; n],
            point_dloc: vec![z; n],
            wrap_pts: vec![[WrapPointState::default(); 2]; w],
            wrap_length_m: vec![0.0; w],
            order: Vec::with_capacity(w),
            result: vec![WrapCode::NoWrap; w],
        }
    }
}

/// One remembered wrap computation.
#[derive(Clone, Copy, Debug)]
struct CacheSlot {
    key: [u64; 7],
    result: WrapResult,
    r1_in_body: V3,
    r2_in_body: V3,
}

/// Memo of wrap computations, shared by all paths: a call whose inputs (wrap object, the two
/// points in the wrap frame, single-wrap flag, ellipsoid method) are bitwise identical to one of
/// the last few calls on that object reuses its result. This makes wraps between rigidly
/// connected points (e.g. ground and a humerus whose shoulder is locked) free after the first
/// evaluation, and a wrap shared by several muscles is computed once.
#[derive(Clone, Debug)]
pub struct WrapCache {
    slots: Vec<[Option<CacheSlot>; CACHE_SLOTS]>,
    next: Vec<usize>,
    /// Number of calls answered from the memo.
    pub hits: u64,
    /// Number of calls computed.
    pub misses: u64,
    /// When false every call is computed (for testing).
    pub enabled: bool,
}

impl WrapCache {
    /// An empty memo for the wrap objects of `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.wrap_objects.len();
        Self { slots: vec![[None; CACHE_SLOTS]; n], next: vec![0; n], hits: 0, misses: 0, enabled: true }
    }

    /// Forget everything (e.g. after editing the model's wrap objects).
    pub fn clear(&mut self) {
        for s in &mut self.slots {
            *s = [None; CACHE_SLOTS];
        }
        self.next.iter_mut().for_each(|n| *n = 0);
    }
}

/// Cache key: the bit patterns of the inputs.
#[inline]
fn cache_key(p1: &V3, p2: &V3, single_wrap: bool, method: WrapMethod) -> [u64; 7] {
    let m = match method {
        WrapMethod::Hybrid => 0u64,
        WrapMethod::Midpoint => 1,
        WrapMethod::Axial => 2,
    };
    [
        p1[0].to_bits(),
        p1[1].to_bits(),
        p1[2].to_bits(),
        p2[0].to_bits(),
        p2[1].to_bits(),
        p2[2].to_bits(),
        (single_wrap as u64) | (m << 1),
    ]
}

/// WrapObject::wrapPathSegment: the shape's wrapLine in the wrap frame for two points given in
/// the wrap object's body frame; tangent points returned in the body frame too.
fn wrap_path_segment(
    model: &Model,
    wrap: WrapId,
    p1_B: &V3,
    p2_B: &V3,
    single_wrap: bool,
    method: WrapMethod,
    cache: &mut WrapCache,
) -> (WrapResult, V3, V3) {
    let wo = &model.wrap_objects[wrap.index()];
    let p1 = wo.X_BW.apply_inverse(p1_B);
    let p2 = wo.X_BW.apply_inverse(p2_B);
    let wi = wrap.index();
    let key = cache_key(&p1, &p2, single_wrap, method);
    if cache.enabled && wi < cache.slots.len() {
        for s in cache.slots[wi].iter().flatten() {
            // first word first: most misses differ there, and this avoids a memcmp call
            if s.key[0] == key[0] && s.key[1..] == key[1..] {
                cache.hits += 1;
                return (s.result, s.r1_in_body, s.r2_in_body);
            }
        }
    }
    let res = match wo.shape {
        WrapShape::Cylinder { radius_m, length_m } => {
            wrap_cylinder(&p1, &p2, radius_m, length_m, &wo.quadrant, single_wrap)
        }
        WrapShape::Ellipsoid { dimensions_m } => wrap_ellipsoid(&p1, &p2, &dimensions_m, &wo.quadrant, method),
        WrapShape::Sphere { radius_m } => wrap_sphere(&p1, &p2, radius_m, &wo.quadrant),
    };
    let (r1_B, r2_B) = if res.valid { (wo.X_BW.apply(&res.r1), wo.X_BW.apply(&res.r2)) } else { (res.r1, res.r2) };
    cache.misses += 1;
    if cache.enabled && wi < cache.slots.len() {
        let k = cache.next[wi];
        cache.slots[wi][k] = Some(CacheSlot { key, result: res, r1_in_body: r1_B, r2_in_body: r2_B });
        cache.next[wi] = (k + 1) % CACHE_SLOTS;
    }
    (res, r1_B, r2_B)
}

/// Context of one path evaluation.
struct Eval<'a> {
    model: &'a Model,
    path: &'a crate::model::GeometryPath,
    kin: &'a Kinematics,
}

impl Eval<'_> {
    /// Body of an entry.
    #[inline]
    fn body(&self, e: Entry) -> BodyId {
        match e {
            Entry::Point(i) => self.path.points[i].body,
            Entry::Wrap(w, _) => self.model.wrap_objects[self.path.wraps[w].wrap.index()].body,
        }
    }

    /// Wrap object of an entry (None for path points).
    #[inline]
    fn wrap_object(&self, e: Entry) -> Option<WrapId> {
        match e {
            Entry::Point(_) => None,
            Entry::Wrap(w, _) => Some(self.path.wraps[w].wrap),
        }
    }

    /// Current body-frame location of an entry.
    #[inline]
    fn location(&self, pw: &PathWorkspace, e: Entry) -> V3 {
        match e {
            Entry::Point(i) => pw.point_loc[i],
            Entry::Wrap(w, k) => pw.wrap_pts[w][k as usize].location_in_body,
        }
    }

    /// Current ground location of an entry.
    #[inline]
    fn current_g(&self, pw: &PathWorkspace, e: Entry) -> V3 {
        match e {
            Entry::Point(i) => pw.point_g[i],
            Entry::Wrap(w, k) => {
                self.kin.X_GB[self.body(e).index()].apply(&pw.wrap_pts[w][k as usize].location_in_body)
            }
        }
    }

    /// Frozen ground location G of an entry (freezes it on first read).
    #[inline]
    fn g(&self, pw: &mut PathWorkspace, e: Entry) -> V3 {
        match e {
            Entry::Point(i) => pw.point_g[i],
            Entry::Wrap(w, k) => {
                let body = self.body(e);
                let st = &mut pw.wrap_pts[w][k as usize];
                match st.frozen_g {
                    Some(g) => g,
                    None => {
                        let g = self.kin.X_GB[body.index()].apply(&st.location_in_body);
                        st.frozen_g = Some(g);
                        g
                    }
                }
            }
        }
    }

    /// A point's location expressed in the frame of body `b` (current locations).
    #[inline]
    fn location_in(&self, pw: &PathWorkspace, e: Entry, b: BodyId) -> V3 {
        let own = self.body(e);
        if own == b {
            self.location(pw, e)
        } else {
            let p_G = self.current_g(pw, e);
            self.kin.X_GB[b.index()].apply_inverse(&p_G)
        }
    }

    /// calcLengthAfterPathComputation: Σ segment lengths with G, wrap arcs for tangent-point pairs.
    fn length(&self, pw: &mut PathWorkspace) -> f64 {
        let mut length = 0.0;
        for i in 0..pw.seq.len().saturating_sub(1) {
            let (a, b) = (pw.seq[i], pw.seq[i + 1]);
            match (self.wrap_object(a), self.wrap_object(b)) {
                (Some(wa), Some(wb)) if wa == wb => {
                    // the arc length is held by the second wrap point of a PathWrap
                    if let Entry::Wrap(w, 1) = b {
                        length += pw.wrap_length_m[w];
                    }
                }
                _ => {
                    let ga = self.g(pw, a);
                    let gb = self.g(pw, b);
                    length += (gb - ga).norm();
                }
            }
        }
        length
    }

    /// Removes PathWrap `w`'s two points from the path if present.
    fn remove_wrap_points(pw: &mut PathWorkspace, w: usize) {
        if let Some(j) = pw.seq.iter().position(|e| *e == Entry::Wrap(w, 0)) {
            pw.seq.remove(j);
            if j < pw.seq.len() && pw.seq[j] == Entry::Wrap(w, 1) {
                pw.seq.remove(j);
            }
        }
    }

    /// GeometryPath::applyWrapObjects (spec §3).
    fn apply_wrap_objects(&self, pw: &mut PathWorkspace, cache: &mut WrapCache) {
        let nw = self.path.wraps.len();
        if nw == 0 {
            return;
        }
        let n_points = self.path.points.len() as i64;
        pw.order.clear();
        pw.order.extend(0..nw);
        let max_iter = if nw < 2 { 1 } else { 8 };
        let single_wrap = nw == 1;
        let mut last_length = f64::INFINITY;
        pw.passes = 0;
        for kk in 0..max_iter {
            pw.passes = kk + 1;
            // position (in order) of the last wrap this pass inserted
            let mut last_inserted: Option<usize> = None;
            for i in 0..nw {
                let w = pw.order[i];
                let ws = &self.path.wraps[w];
                let wo = &self.model.wrap_objects[ws.wrap.index()];
                pw.result[i] = WrapCode::NoWrap;
                Self::remove_wrap_points(pw, w);
                if !wo.active {
                    continue;
                }
                // point range, 1-based inclusive in the file
                let wrap_start = if ws.range[0] < 1 { 0 } else { ws.range[0] as i64 - 1 };
                let wrap_end = if ws.range[1] < 1 { n_points - 1 } else { ws.range[1] as i64 - 1 };
                let in_range = |k: i64| k >= 0 && k < n_points;
                let mut smp = None;
                let mut k = wrap_start;
                while k <= wrap_end {
                    if in_range(k) && pw.point_active[k as usize] {
                        smp = Some(k as usize);
                        break;
                    }
                    k += 1;
                }
                let mut emp = None;
                let mut k = wrap_end;
                while k >= wrap_start {
                    if in_range(k) && pw.point_active[k as usize] {
                        emp = Some(k as usize);
                        break;
                    }
                    k -= 1;
                }
                let (Some(smp), Some(emp)) = (smp, emp) else {
                    return;
                };
                let start = pw.seq.iter().position(|e| *e == Entry::Point(smp));
                let end = pw.seq.iter().position(|e| *e == Entry::Point(emp));
                let (Some(start), Some(end)) = (start, end) else {
                    continue;
                };

                // best candidate: (insert index, r1_B, r2_B, arc length)
                let mut best: Option<(usize, V3, V3, f64)> = None;
                let mut min_length_change = f64::INFINITY;
                let X_GB = self.kin.X_GB[wo.body.index()];
                for pt1 in start..end {
                    let pt2 = pt1 + 1;
                    let (e1, e2) = (pw.seq[pt1], pw.seq[pt2]);
                    if let (Some(a), Some(b)) = (self.wrap_object(e1), self.wrap_object(e2)) {
                        if a == b {
                            continue;
                        }
                    }
                    let p1_B = self.location_in(pw, e1, wo.body);
                    let p2_B = self.location_in(pw, e2, wo.body);
                    let (res, r1_B, r2_B) =
                        wrap_path_segment(self.model, ws.wrap, &p1_B, &p2_B, single_wrap, ws.method, cache);
                    pw.result[i] = res.code;
                    let usable = res.valid;
                    match res.code {
                        WrapCode::MandatoryWrap if usable => {
                            best = Some((pt2, r1_B, r2_B, res.wrap_path_length_m));
                            break;
                        }
                        WrapCode::Wrapped if usable => {
                            let g1 = self.g(pw, e1);
                            let g2 = self.g(pw, e2);
                            let r1_G = X_GB.apply(&r1_B);
                            let r2_G = X_GB.apply(&r2_B);
                            let straight = (g2 - g1).norm();
                            let mut wrap_len = (r1_G - g1).norm();
                            wrap_len += res.wrap_path_length_m;
                            wrap_len += (g2 - r2_G).norm();
                            let change = wrap_len - straight;
                            if change < min_length_change {
                                best = Some((pt2, r1_B, r2_B, res.wrap_path_length_m));
                                min_length_change = change;
                            }
                        }
                        _ => {}
                    }
                }
                if let Some((at, r1_B, r2_B, len)) = best {
                    pw.wrap_pts[w][0].location_in_body = r1_B;
                    pw.wrap_pts[w][1].location_in_body = r2_B;
                    pw.wrap_length_m[w] = len;
                    pw.seq.insert(at, Entry::Wrap(w, 0));
                    pw.seq.insert(at + 1, Entry::Wrap(w, 1));
                    last_inserted = Some(i);
                }
            }

            let length = self.length(pw);
            if (length - last_length).abs() < PASS_LENGTH_TOL_M {
                break;
            }
            last_length = length;

            if kk == 0 && nw > 1 && pw.result[0] == WrapCode::NoWrap && pw.result[1] == WrapCode::InsideRadius {
                pw.order[0] = 1;
                pw.order[1] = 0;
                Self::remove_wrap_points(pw, 0);
            } else if kk == 0 && last_inserted.is_none_or(|j| j == 0) {
                // The next pass would repeat this one exactly: every wrap would see the same
                // path (only the first wrap in order, or none, added points, and it removes its
                // own before scanning), so it would give the same points and the same length,
                // and the loop would stop there. Stop now.
                break;
            }
        }
    }
}

/// Recomputes the current path of `path` at the body poses `kin` (position stage at `q`):
/// active points, wraps (spec §3), frozen ground locations, and the length.
pub fn update_path_geometry(
    model: &Model,
    path: PathId,
    q: &[f64],
    kin: &Kinematics,
    pw: &mut PathWorkspace,
    cache: &mut WrapCache,
) {
    let gp = &model.paths[path.index()];
    let ev = Eval { model, path: gp, kin };

    // path points: activity, current location, ground location (never stale)
    for (i, pt) in gp.points.iter().enumerate() {
        let (active, loc, dloc) = match &pt.kind {
            PathPointKind::Fixed => (true, pt.location_in_body_m, V3::zeros()),
            PathPointKind::Conditional { coordinate, range } => {
                let x = q.get(coordinate.index()).copied().unwrap_or(0.0);
                let active = range[0] - CONDITIONAL_RANGE_TOL <= x && x <= range[1] + CONDITIONAL_RANGE_TOL;
                (active, pt.location_in_body_m, V3::zeros())
            }
            PathPointKind::Moving { functions, coordinates } => {
                let mut loc = V3::zeros();
                let mut dloc = V3::zeros();
                for k in 0..3 {
                    let (x, xc) = moving_argument(model, q, coordinates[k]);
                    loc[k] = functions[k].eval(xc)[0];
                    if coordinates[k].is_some() {
                        dloc[k] = functions[k].eval(x)[1];
                    }
                }
                (true, loc, dloc)
            }
        };
        pw.point_active[i] = active;
        pw.point_loc[i] = loc;
        pw.point_dloc[i] = dloc;
        pw.point_g[i] = kin.X_GB[pt.body.index()].apply(&loc);
    }
    // a new evaluation: nothing read yet
    for wp in &mut pw.wrap_pts {
        wp[0].frozen_g = None;
        wp[1].frozen_g = None;
    }

    pw.seq.clear();
    for i in 0..gp.points.len() {
        if pw.point_active[i] {
            pw.seq.push(Entry::Point(i));
        }
    }
    pw.passes = 0;
    ev.apply_wrap_objects(pw, cache);
    pw.length_m = ev.length(pw);

    // publish the final path
    pw.wrap_in_path.iter_mut().for_each(|b| *b = false);
    pw.points.clear();
    for j in 0..pw.seq.len() {
        let e = pw.seq[j];
        let body = ev.body(e);
        let loc = ev.location(pw, e);
        let cur = ev.current_g(pw, e);
        let frozen = ev.g(pw, e);
        let (source, dloc) = match e {
            Entry::Point(i) => (PathEntrySource::Point(i), pw.point_dloc[i]),
            Entry::Wrap(w, end) => {
                pw.wrap_in_path[w] = true;
                (PathEntrySource::Wrap { wrap: w, end }, V3::zeros())
            }
        };
        pw.points.push(PathEntry {
            source,
            body,
            location_in_body_m: loc,
            location_in_ground_m: cur,
            frozen_in_ground_m: frozen,
            dlocation_dq: dloc,
        });
    }
}

/// The unclamped and the range-clamped coordinate value driving a MovingPathPoint component
/// (0 without a coordinate).
#[inline]
fn moving_argument(model: &Model, q: &[f64], c: Option<CoordinateId>) -> (f64, f64) {
    match c {
        Some(c) => {
            let x = q.get(c.index()).copied().unwrap_or(0.0);
            let r = model.coordinates.get(c.index()).map_or([f64::NEG_INFINITY, f64::INFINITY], |co| co.range);
            (x, x.max(r[0]).min(r[1]))
        }
        None => (0.0, 0.0),
    }
}

/// The MovingPathPoint coordinates of a path entry, if it is one.
#[inline]
fn moving_coordinates(model: &Model, path: PathId, e: &PathEntry) -> Option<[Option<CoordinateId>; 3]> {
    match e.source {
        PathEntrySource::Point(i) => match &model.paths[path.index()].points[i].kind {
            PathPointKind::Moving { coordinates, .. } => Some(*coordinates),
            _ => None,
        },
        PathEntrySource::Wrap { .. } => None,
    }
}

/// Velocity in ground of a path entry: body motion plus, for a MovingPathPoint, `R·(f'(q)·q̇)`.
#[inline]
fn entry_velocity(model: &Model, path: PathId, e: &PathEntry, u: &[f64], kin: &Kinematics) -> V3 {
    let mut v = kin.point_velocity(e.body, &e.location_in_ground_m);
    if let Some(coords) = moving_coordinates(model, path, e) {
        let mut rel = V3::zeros();
        for k in 0..3 {
            if let Some(c) = coords[k] {
                rel[k] = e.dlocation_dq[k] * u.get(c.index()).copied().unwrap_or(0.0);
            }
        }
        v += kin.X_GB[e.body.index()].R * rel;
    }
    v
}

/// Lengthening speed (spec §2): `Σ ŝ_i·(v_{i+1} - v_i)` with `ŝ_i` from the frozen ground
/// locations, after [`update_path_geometry`] and the velocity stage of `kin`. Also stored in
/// `pw.speed_m_per_s`.
pub fn update_path_speed(model: &Model, path: PathId, u: &[f64], kin: &Kinematics, pw: &mut PathWorkspace) -> f64 {
    let mut speed = 0.0;
    for i in 0..pw.points.len().saturating_sub(1) {
        let (a, b) = (&pw.points[i], &pw.points[i + 1]);
        let d = b.frozen_in_ground_m - a.frozen_in_ground_m;
        let dv = entry_velocity(model, path, b, u, kin) - entry_velocity(model, path, a, u, kin);
        let len = d.norm();
        speed += if len < EPS { dv.norm() } else { (d / len).dot(&dv) };
    }
    pw.speed_m_per_s = speed;
    speed
}

/// Adds the forces of tension `tension_n` (N, >= 0 pulls the points together) along the current
/// path to `body_forces` (by `BodyId`, applied at the points' current locations) and the
/// MovingPathPoint generalised forces to `mobility` (spec §2). Segments within one body are
/// internal and contribute nothing.
pub fn apply_path_tension(
    model: &Model,
    path: PathId,
    pw: &PathWorkspace,
    kin: &Kinematics,
    tension_n: f64,
    body_forces: &mut [BodyForce],
    mobility: &mut [f64],
) {
    for i in 0..pw.points.len().saturating_sub(1) {
        let (a, b) = (&pw.points[i], &pw.points[i + 1]);
        if a.body == b.body {
            continue;
        }
        let d = b.frozen_in_ground_m - a.frozen_in_ground_m;
        let len = d.norm();
        // Simbody's normalisation of a (near-)zero vector gives NaN
        let dir = if len < SIGNIFICANT_REAL { V3::repeat(f64::NAN) } else { d / len };
        let f = dir * tension_n;
        for (e, force) in [(a, f), (b, -f)] {
            let bi = e.body.index();
            if bi != BodyId::GROUND.index() && bi < body_forces.len() {
                body_forces[bi].add_at_point(&force, &e.location_in_ground_m, &kin.X_GB[bi].p);
            }
            if let Some(coords) = moving_coordinates(model, path, e) {
                if let Some(cx) = coords[0] {
                    let dp_G = kin.X_GB[bi].R * e.dlocation_dq;
                    if let Some(m) = mobility.get_mut(cx.index()) {
                        *m += dp_G.dot(&force);
                    }
                }
            }
        }
    }
}
