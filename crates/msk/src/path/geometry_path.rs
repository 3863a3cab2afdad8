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

use super::wrap::{WrapCode, WrapMethod, wrap_cylinder, wrap_ellipsoid, wrap_sphere};
use crate::ids::{BodyId, CoordinateId, PathId};
use crate::model::{Model, PathPointKind, WrapObject, WrapShape};
use crate::multibody::{BodyForce, Kinematics};
use crate::spatial::Transform;
use nalgebra::Vector3;
use std::sync::atomic::{AtomicU64, Ordering};

type V3 = Vector3<f64>;

/// SimTK::Eps.
const EPS: f64 = f64::EPSILON;
/// SimTK::SignificantReal = Eps^(7/8).
const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;
/// Tolerance of ConditionalPathPoint ranges.
const CONDITIONAL_RANGE_TOL: f64 = 1e-5;
/// applyWrapObjects stops when the length changes by less than this between passes, m.
const PASS_LENGTH_TOL_M: f64 = 0.0005;
/// Slots of the shared wrap memo per wrap object.
const CACHE_SLOTS: usize = 64;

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
///
/// Besides the results it remembers, between evaluations, what does not need recomputing when
/// the poses it depends on are unchanged (ground locations of fixed points, their locations in
/// each wrap frame, and the wrap result of each segment). Everything reused is bitwise what a
/// fresh computation would give; a `PathWorkspace` belongs to one path of one model.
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
    /// Number of path points (entries `0..n_points` are path points, then two per PathWrap).
    n_points: usize,
    /// The path being built.
    seq: Vec<Entry>,
    /// Per entry: body, body-frame location, ground location (path points: current; wrap
    /// points: the frozen G once `frozen`), whether G is frozen (always for path points),
    /// whether G was computed from the current location, and the wrap object (`NO_OBJECT` for
    /// path points).
    ent_body: Vec<BodyId>,
    ent_loc: Vec<V3>,
    ent_g: Vec<V3>,
    ent_frozen: Vec<bool>,
    ent_fresh: Vec<bool>,
    ent_object: Vec<u32>,
    /// Per path point: active, moving, `dloc/dq`, and the pose stamp its ground location was
    /// computed at (`NEVER` if not reusable).
    pt_active: Vec<bool>,
    pt_moving: Vec<bool>,
    pt_dloc: Vec<V3>,
    pt_stamp: Vec<u64>,
    /// Per PathWrap and path point (`w * n_points + i`): the point's location in the wrap frame
    /// and the pose stamps (point body, wrap body) it was computed at.
    pt_in_wrap: Vec<V3>,
    pt_in_wrap_stamp: Vec<[u64; 2]>,
    order: Vec<usize>,
    result: Vec<WrapCode>,
    /// Remembered segments: per PathWrap and first entry (`w * n_entries + e1`), a bucket of
    /// `SEGMENT_WAYS` slots: the second entry of each (`EMPTY_SEGMENT` if unused) and the slot.
    n_entries: usize,
    seg_e2: Vec<u32>,
    segs: Vec<SegmentSlot>,
    /// Per bucket: the slot the next new segment replaces.
    seg_next: Vec<u8>,
    /// The [`WrapCache::stamp`] the segment memo was filled under.
    memo_stamp: u64,
    /// Per point: its ground location was recomputed in this evaluation.
    pt_recomputed: Vec<bool>,
    /// The entries of `points` and, per position, a stamp that changes whenever that
    /// `PathEntry` changes (from `next_stamp`).
    pub_seq: Vec<Entry>,
    pub_stamp: Vec<u64>,
    next_stamp: u64,
    /// Lengthening-speed memo per final-path position, from the last speed evaluation: the
    /// entry's inputs (entry stamp, body motion stamp; `NEVER` for moving points), its
    /// velocity if computed, and the term of the segment ending there.
    spd_entry: Vec<[u64; 2]>,
    spd_same: Vec<bool>,
    vel_val: Vec<V3>,
    vel_ok: Vec<bool>,
    spd_term: Vec<f64>,
}

/// An element of the path being built: `i` for path point `i`, `n_points + 2 w + end` for end
/// 0/1 of PathWrap `w`.
type Entry = u32;
/// `ent_object` of a path point.
const NO_OBJECT: u32 = u32::MAX;
/// A stamp that matches no pose.
const NEVER: u64 = u64::MAX;

/// What the path needs from one wrapPathSegment: code, validity, arc length and the tangent
/// points in the wrap object's body frame.
#[derive(Clone, Copy, Debug)]
struct SegmentOut {
    code: WrapCode,
    valid: bool,
    wrap_path_length_m: f64,
    r1_in_body: V3,
    r2_in_body: V3,
}

const EMPTY_OUT: SegmentOut = SegmentOut {
    code: WrapCode::NoWrap,
    valid: false,
    wrap_path_length_m: 0.0,
    r1_in_body: V3::new(0.0, 0.0, 0.0),
    r2_in_body: V3::new(0.0, 0.0, 0.0),
};

/// The last result of one segment (pair of consecutive entries) of one PathWrap: its wrap-frame
/// inputs (bits) and, when both ends are fixed path points, the pose stamps (point bodies, wrap
/// body) they were computed at; the same stamps mean the same inputs.
#[derive(Clone, Copy, Debug)]
struct SegmentSlot {
    key: [u64; 6],
    stamps: [u64; 3],
    out: SegmentOut,
}

const EMPTY_SEGMENT: u32 = u32::MAX;
/// Slots per (PathWrap, first entry) bucket of the segment memo.
const SEGMENT_WAYS: usize = 4;
const EMPTY_SLOT: SegmentSlot = SegmentSlot { key: [0; 6], stamps: [NEVER; 3], out: EMPTY_OUT };

/// Bitwise equality of two keys (without a memcmp call).
#[inline(always)]
fn same_key<const N: usize>(a: &[u64; N], b: &[u64; N]) -> bool {
    let mut diff = 0;
    for k in 0..N {
        diff |= a[k] ^ b[k];
    }
    diff == 0
}

impl PathWorkspace {
    /// Buffers for path `path` of `model`.
    pub fn new(model: &Model, path: PathId) -> Self {
        let gp = &model.paths[path.index()];
        let n = gp.points.len();
        let w = gp.wraps.len();
        let z = V3::zeros();
        let ne = n + 2 * w;
        let mut ent_body: Vec<BodyId> = gp.points.iter().map(|p| p.body).collect();
        let mut ent_object = vec![NO_OBJECT; n];
        for ws in &gp.wraps {
            let body = model.wrap_objects.get(ws.wrap.index()).map_or(BodyId::GROUND, |wo| wo.body);
            ent_body.extend([body, body]);
            ent_object.extend([ws.wrap.0, ws.wrap.0]);
        }
        Self {
            length_m: 0.0,
            speed_m_per_s: 0.0,
            points: Vec::with_capacity(ne),
            wrap_in_path: vec![false; w],
            wrap_length_m: vec![0.0; w],
            passes: 0,
            n_points: n,
            seq: Vec::with_capacity(ne),
            ent_body,
            ent_loc: gp.points.iter().map(|p| p.location_in_body_m).chain(std::iter::repeat_n(z, 2 * w)).collect(),
            ent_g: vec![z; ne],
            // a path point's ground location is never stale
            ent_frozen: (0..ne).map(|e| e < n).collect(),
            ent_fresh: vec![false; ne],
            ent_object,
            pt_active: gp.points.iter().map(|p| !matches!(p.kind, PathPointKind::Conditional { .. })).collect(),
            pt_moving: gp.points.iter().map(|p| matches!(p.kind, PathPointKind::Moving { .. })).collect(),
            pt_dloc: vec![z; n],
            pt_stamp: vec![NEVER; n],
            pt_in_wrap: vec![z; w * n],
            pt_in_wrap_stamp: vec![[NEVER; 2]; w * n],
            order: Vec::with_capacity(w),
            result: vec![WrapCode::NoWrap; w],
            n_entries: ne,
            seg_e2: vec![EMPTY_SEGMENT; w * ne * SEGMENT_WAYS],
            segs: vec![EMPTY_SLOT; w * ne * SEGMENT_WAYS],
            seg_next: vec![0; w * ne],
            memo_stamp: 0,
            pt_recomputed: vec![true; n],
            pub_seq: Vec::with_capacity(ne),
            pub_stamp: vec![NEVER; ne],
            next_stamp: 1,
            spd_entry: vec![[NEVER; 2]; ne],
            spd_same: vec![false; ne],
            vel_val: vec![z; ne],
            vel_ok: vec![false; ne],
            spd_term: vec![0.0; ne],
        }
    }

    /// Entry of end `end` of PathWrap `w`.
    #[inline]
    fn wrap_entry(&self, w: usize, end: usize) -> Entry {
        (self.n_points + 2 * w + end) as Entry
    }

    /// PathWrap and end of a wrap entry.
    #[inline]
    fn wrap_of(&self, e: Entry) -> (usize, usize) {
        let k = e as usize - self.n_points;
        (k / 2, k % 2)
    }
}

/// One remembered wrap computation.
#[derive(Clone, Copy, Debug)]
struct CacheSlot {
    key: [u64; 7],
    out: SegmentOut,
}

/// A slot no key matches (the last word of a real key is < 8).
const EMPTY_CACHE_SLOT: CacheSlot = CacheSlot { key: [u64::MAX; 7], out: EMPTY_OUT };

/// Source of [`WrapCache`] stamps (unique per cache and per clear).
static NEXT_STAMP: AtomicU64 = AtomicU64::new(1);

/// Memo of wrap computations: a call whose inputs (wrap object, the two points in the wrap
/// frame, single-wrap flag, ellipsoid method) are bitwise identical to an earlier one reuses
/// its result, which is therefore exactly what the computation would give.
///
/// Two levels: each path remembers the last result of every segment of each of its PathWraps
/// (in its [`PathWorkspace`]; this makes wraps between rigidly connected points, e.g. ground
/// and a humerus whose shoulder is locked, free after the first evaluation), and this shared
/// table, hashed by the inputs, lets a wrap shared by several paths be computed once.
#[derive(Clone, Debug)]
pub struct WrapCache {
    slots: Vec<[CacheSlot; CACHE_SLOTS]>,
    /// Identifies this cache's contents for the per-path memos (changes on `clear`).
    stamp: u64,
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
        Self {
            slots: vec![[EMPTY_CACHE_SLOT; CACHE_SLOTS]; n],
            stamp: NEXT_STAMP.fetch_add(1, Ordering::Relaxed),
            hits: 0,
            misses: 0,
            enabled: true,
        }
    }

    /// Forget everything (e.g. after editing the model's wrap objects), including what the
    /// paths evaluated with this cache remember.
    pub fn clear(&mut self) {
        for s in &mut self.slots {
            *s = [EMPTY_CACHE_SLOT; CACHE_SLOTS];
        }
        self.stamp = NEXT_STAMP.fetch_add(1, Ordering::Relaxed);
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

/// Slot of a key in the shared table.
#[inline]
fn cache_index(key: &[u64; 7]) -> usize {
    let mut h = 0x9e37_79b9_7f4a_7c15u64;
    for k in key {
        h = (h ^ k).wrapping_mul(0x0100_0000_01b3).rotate_left(29);
    }
    (h.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 58) as usize % CACHE_SLOTS
}

/// WrapObject::wrapPathSegment: the shape's wrapLine in the wrap frame for two points given in
/// the wrap frame; tangent points returned in the wrap object's body frame. Looked up in the
/// shared memo first.
#[inline(never)]
fn wrap_path_segment(
    wo: &WrapObject,
    wi: usize,
    p1: &V3,
    p2: &V3,
    single_wrap: bool,
    method: WrapMethod,
    cache: &mut WrapCache,
) -> SegmentOut {
    let key = cache_key(p1, p2, single_wrap, method);
    let slot = cache_index(&key);
    let use_cache = cache.enabled && wi < cache.slots.len();
    if use_cache {
        let s = &cache.slots[wi][slot];
        if same_key(&s.key, &key) {
            cache.hits += 1;
            return s.out;
        }
    }
    let res = match wo.shape {
        WrapShape::Cylinder { radius_m, length_m } => {
            wrap_cylinder(p1, p2, radius_m, length_m, &wo.quadrant, single_wrap)
        }
        WrapShape::Ellipsoid { dimensions_m } => wrap_ellipsoid(p1, p2, &dimensions_m, &wo.quadrant, method),
        WrapShape::Sphere { radius_m } => wrap_sphere(p1, p2, radius_m, &wo.quadrant),
    };
    let (r1_B, r2_B) = if res.valid { (wo.X_BW.apply(&res.r1), wo.X_BW.apply(&res.r2)) } else { (res.r1, res.r2) };
    let out = SegmentOut {
        code: res.code,
        valid: res.valid,
        wrap_path_length_m: res.wrap_path_length_m,
        r1_in_body: r1_B,
        r2_in_body: r2_B,
    };
    cache.misses += 1;
    if use_cache {
        cache.slots[wi][slot] = CacheSlot { key, out };
    }
    out
}

/// Context of one path evaluation.
struct Eval<'a> {
    model: &'a Model,
    path: &'a crate::model::GeometryPath,
    kin: &'a Kinematics,
}

impl Eval<'_> {
    /// Frozen ground location G of an entry (freezes a wrap point on its first read).
    #[inline(always)]
    fn g(&self, pw: &mut PathWorkspace, e: Entry) -> V3 {
        let e = e as usize;
        if !pw.ent_frozen[e] {
            pw.ent_g[e] = self.kin.X_GB[pw.ent_body[e].index()].apply(&pw.ent_loc[e]);
            pw.ent_frozen[e] = true;
            pw.ent_fresh[e] = true;
        }
        pw.ent_g[e]
    }

    /// An entry's current location in the frame of body `b` (posed `X_Gb`).
    #[inline]
    fn location_in(&self, pw: &PathWorkspace, e: usize, b: BodyId, X_Gb: &Transform) -> V3 {
        let own = pw.ent_body[e];
        if own == b {
            pw.ent_loc[e]
        } else if e < pw.n_points {
            X_Gb.apply_inverse(&pw.ent_g[e])
        } else {
            X_Gb.apply_inverse(&self.kin.X_GB[own.index()].apply(&pw.ent_loc[e]))
        }
    }

    /// An entry's location in the wrap frame of PathWrap `w` (object `wo` on body `B` posed
    /// `X_GB`); a fixed point's is remembered for the poses it was computed at.
    #[inline]
    fn location_in_wrap(&self, pw: &mut PathWorkspace, w: usize, wo: &WrapObject, X_GB: &Transform, e: Entry) -> V3 {
        let e = e as usize;
        if e >= pw.n_points || pw.pt_moving[e] {
            return wo.X_BW.apply_inverse(&self.location_in(pw, e, wo.body, X_GB));
        }
        let k = w * pw.n_points + e;
        let stamps = [self.kin.pose_stamp(pw.ent_body[e]), self.kin.pose_stamp(wo.body)];
        if same_key(&pw.pt_in_wrap_stamp[k], &stamps) {
            return pw.pt_in_wrap[k];
        }
        let p = wo.X_BW.apply_inverse(&self.location_in(pw, e, wo.body, X_GB));
        pw.pt_in_wrap[k] = p;
        pw.pt_in_wrap_stamp[k] = stamps;
        p
    }

    /// calcLengthAfterPathComputation: Σ segment lengths with G, wrap arcs for tangent-point pairs.
    fn length(&self, pw: &mut PathWorkspace) -> f64 {
        let mut length = 0.0;
        for i in 1..pw.seq.len() {
            let (a, b) = (pw.seq[i - 1], pw.seq[i]);
            let (oa, ob) = (pw.ent_object[a as usize], pw.ent_object[b as usize]);
            if oa != NO_OBJECT && oa == ob {
                // the arc length is held by the second wrap point of a PathWrap
                let (w, end) = pw.wrap_of(b);
                if end == 1 {
                    length += pw.wrap_length_m[w];
                }
            } else {
                let ga = self.g(pw, a);
                let gb = self.g(pw, b);
                length += (gb - ga).norm();
            }
        }
        length
    }

    /// Removes PathWrap `w`'s two points from the path if present.
    fn remove_wrap_points(pw: &mut PathWorkspace, w: usize) {
        let first = pw.wrap_entry(w, 0);
        let Some(j) = pw.seq.iter().position(|e| *e == first) else { return };
        let n = if j + 1 < pw.seq.len() && pw.seq[j + 1] == first + 1 { 2 } else { 1 };
        let len = pw.seq.len();
        pw.seq.copy_within(j + n..len, j);
        pw.seq.truncate(len - n);
    }

    /// Inserts PathWrap `w`'s two points at `at` and `at + 1`.
    fn insert_wrap_points(pw: &mut PathWorkspace, w: usize, at: usize) {
        let len = pw.seq.len();
        let first = pw.wrap_entry(w, 0);
        pw.seq.extend([first, first + 1]);
        pw.seq.copy_within(at..len, at + 2);
        pw.seq[at] = first;
        pw.seq[at + 1] = first + 1;
    }

    /// The wrap of segment `e1`-`e2` for PathWrap `w` (object `wo`, index `wi`, body posed
    /// `X_GB`): from the path's memo of that segment, else the shared memo, else computed.
    #[allow(clippy::too_many_arguments)]
    fn wrap_segment(
        &self,
        pw: &mut PathWorkspace,
        w: usize,
        wo: &WrapObject,
        X_GB: &Transform,
        e1: Entry,
        e2: Entry,
        single_wrap: bool,
        cache: &mut WrapCache,
    ) -> SegmentOut {
        let ws = &self.path.wraps[w];
        let wi = ws.wrap.index();
        if !cache.enabled {
            let p1 = self.location_in_wrap(pw, w, wo, X_GB, e1);
            let p2 = self.location_in_wrap(pw, w, wo, X_GB, e2);
            return wrap_path_segment(wo, wi, &p1, &p2, single_wrap, ws.method, cache);
        }
        let bucket = w * pw.n_entries + e1 as usize;
        let base = bucket * SEGMENT_WAYS;
        let slots = base..base + SEGMENT_WAYS;
        // both ends fixed path points: the inputs are those of the same poses
        let (i1, i2) = (e1 as usize, e2 as usize);
        let fixed = i1 < pw.n_points && i2 < pw.n_points && !pw.pt_moving[i1] && !pw.pt_moving[i2];
        let stamps = if fixed {
            [self.kin.pose_stamp(pw.ent_body[i1]), self.kin.pose_stamp(pw.ent_body[i2]), self.kin.pose_stamp(wo.body)]
        } else {
            [NEVER; 3]
        };
        if fixed {
            for k in slots.clone() {
                if pw.seg_e2[k] == e2 && same_key(&pw.segs[k].stamps, &stamps) {
                    cache.hits += 1;
                    return pw.segs[k].out;
                }
            }
        }
        let p1 = self.location_in_wrap(pw, w, wo, X_GB, e1);
        let p2 = self.location_in_wrap(pw, w, wo, X_GB, e2);
        let key =
            [p1[0].to_bits(), p1[1].to_bits(), p1[2].to_bits(), p2[0].to_bits(), p2[1].to_bits(), p2[2].to_bits()];
        for k in slots {
            if pw.seg_e2[k] == e2 && same_key(&pw.segs[k].key, &key) {
                pw.segs[k].stamps = stamps;
                cache.hits += 1;
                return pw.segs[k].out;
            }
        }
        let out = wrap_path_segment(wo, wi, &p1, &p2, single_wrap, ws.method, cache);
        let way = pw.seg_next[bucket] as usize % SEGMENT_WAYS;
        pw.seg_next[bucket] = ((way + 1) % SEGMENT_WAYS) as u8;
        pw.seg_e2[base + way] = e2;
        pw.segs[base + way] = SegmentSlot { key, stamps, out };
        out
    }

    /// GeometryPath::applyWrapObjects (spec §3). Returns the length of the last pass when the
    /// path was not changed after it (then it is the reported length).
    fn apply_wrap_objects(&self, pw: &mut PathWorkspace, cache: &mut WrapCache) -> Option<f64> {
        let nw = self.path.wraps.len();
        if nw == 0 {
            return None;
        }
        let n_points = self.path.points.len() as i64;
        pw.order.clear();
        pw.order.extend(0..nw);
        let max_iter = if nw < 2 { 1 } else { 8 };
        let single_wrap = nw == 1;
        let mut last_length = f64::INFINITY;
        let mut final_length = None;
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
                let active = |k: i64| k >= 0 && k < n_points && pw.pt_active[k as usize];
                let mut smp = None;
                let mut k = wrap_start;
                while k <= wrap_end {
                    if active(k) {
                        smp = Some(k as Entry);
                        break;
                    }
                    k += 1;
                }
                let mut emp = None;
                let mut k = wrap_end;
                while k >= wrap_start {
                    if active(k) {
                        emp = Some(k as Entry);
                        break;
                    }
                    k -= 1;
                }
                let (Some(smp), Some(emp)) = (smp, emp) else {
                    return None;
                };
                let start = pw.seq.iter().position(|e| *e == smp);
                let end = pw.seq.iter().position(|e| *e == emp);
                let (Some(start), Some(end)) = (start, end) else {
                    continue;
                };

                // best candidate: (insert index, r1_B, r2_B, arc length)
                let mut best: Option<(usize, V3, V3, f64)> = None;
                let mut min_length_change = f64::INFINITY;
                let X_GB = &self.kin.X_GB[wo.body.index()];
                for pt1 in start..end {
                    let pt2 = pt1 + 1;
                    let (e1, e2) = (pw.seq[pt1], pw.seq[pt2]);
                    let (o1, o2) = (pw.ent_object[e1 as usize], pw.ent_object[e2 as usize]);
                    if o1 != NO_OBJECT && o1 == o2 {
                        continue;
                    }
                    let res = self.wrap_segment(pw, w, wo, X_GB, e1, e2, single_wrap, cache);
                    pw.result[i] = res.code;
                    let usable = res.valid;
                    match res.code {
                        WrapCode::MandatoryWrap if usable => {
                            best = Some((pt2, res.r1_in_body, res.r2_in_body, res.wrap_path_length_m));
                            break;
                        }
                        WrapCode::Wrapped if usable => {
                            let (r1_B, r2_B) = (res.r1_in_body, res.r2_in_body);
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
                    let first = pw.wrap_entry(w, 0) as usize;
                    pw.ent_loc[first] = r1_B;
                    pw.ent_loc[first + 1] = r2_B;
                    pw.ent_fresh[first] = false;
                    pw.ent_fresh[first + 1] = false;
                    pw.wrap_length_m[w] = len;
                    Self::insert_wrap_points(pw, w, at);
                    last_inserted = Some(i);
                }
            }

            let length = self.length(pw);
            final_length = Some(length);
            if (length - last_length).abs() < PASS_LENGTH_TOL_M {
                break;
            }
            last_length = length;

            if kk == 0 && nw > 1 && pw.result[0] == WrapCode::NoWrap && pw.result[1] == WrapCode::InsideRadius {
                pw.order[0] = 1;
                pw.order[1] = 0;
                Self::remove_wrap_points(pw, 0);
                final_length = None;
            } else if kk == 0 && last_inserted.is_none_or(|j| j == 0) {
                // The next pass would repeat this one exactly: every wrap would see the same
                // path (only the first wrap in order, or none, added points, and it removes its
                // own before scanning), so it would give the same points and the same length,
                // and the loop would stop there. Stop now.
                break;
            }
        }
        final_length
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

    // path points: activity, current location, ground location (never stale; a fixed point's
    // is kept while its body's pose is unchanged)
    for (i, pt) in gp.points.iter().enumerate() {
        match &pt.kind {
            PathPointKind::Fixed => {}
            PathPointKind::Conditional { coordinate, range } => {
                let x = q.get(coordinate.index()).copied().unwrap_or(0.0);
                pw.pt_active[i] = range[0] - CONDITIONAL_RANGE_TOL <= x && x <= range[1] + CONDITIONAL_RANGE_TOL;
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
                pw.pt_dloc[i] = dloc;
                pw.pt_recomputed[i] = true;
                pw.ent_loc[i] = loc;
                pw.ent_g[i] = kin.X_GB[pt.body.index()].apply(&loc);
                continue;
            }
        }
        // fixed and conditional points: location constant, ground location kept while the
        // body's pose stamp is unchanged
        let stamp = kin.pose_stamp(pt.body);
        let changed = pw.pt_stamp[i] != stamp;
        pw.pt_recomputed[i] = changed;
        if changed {
            pw.ent_g[i] = kin.X_GB[pt.body.index()].apply(&pt.location_in_body_m);
            pw.pt_stamp[i] = stamp;
        }
    }
    // a new evaluation: no wrap point read yet
    let n = pw.n_points;
    pw.ent_frozen[n..].iter_mut().for_each(|f| *f = false);
    if pw.memo_stamp != cache.stamp {
        pw.seg_e2.iter_mut().for_each(|s| *s = EMPTY_SEGMENT);
        pw.memo_stamp = cache.stamp;
    }

    pw.seq.clear();
    for i in 0..n {
        if pw.pt_active[i] {
            pw.seq.push(i as Entry);
        }
    }
    pw.passes = 0;
    // the reported length is recomputed the same way as the last pass's (same value)
    pw.length_m = match ev.apply_wrap_objects(pw, cache) {
        Some(length) => length,
        None => ev.length(pw),
    };

    // publish the final path (entries that did not change are kept with their stamps)
    pw.wrap_in_path.iter_mut().for_each(|b| *b = false);
    let old_len = pw.points.len().min(pw.pub_seq.len());
    let len = pw.seq.len();
    for j in 0..len {
        let e = pw.seq[j];
        let i = e as usize;
        let same_slot = j < old_len && pw.pub_seq[j] == e;
        if same_slot && i < n && !pw.pt_recomputed[i] && !pw.pt_moving[i] {
            // a fixed point whose pose did not change: the same entry
            continue;
        }
        let frozen = ev.g(pw, e);
        let body = pw.ent_body[i];
        let loc = pw.ent_loc[i];
        let entry = if i < n {
            PathEntry {
                source: PathEntrySource::Point(i),
                body,
                location_in_body_m: loc,
                location_in_ground_m: frozen,
                frozen_in_ground_m: frozen,
                dlocation_dq: if pw.pt_moving[i] { pw.pt_dloc[i] } else { V3::zeros() },
            }
        } else {
            let (w, end) = pw.wrap_of(e);
            pw.wrap_in_path[w] = true;
            let cur = if pw.ent_fresh[i] { frozen } else { kin.X_GB[body.index()].apply(&loc) };
            PathEntry {
                source: PathEntrySource::Wrap { wrap: w, end: end as u8 },
                body,
                location_in_body_m: loc,
                location_in_ground_m: cur,
                frozen_in_ground_m: frozen,
                dlocation_dq: V3::zeros(),
            }
        };
        if j < pw.points.len() {
            if !(same_slot && same_entry_bits(&pw.points[j], &entry)) {
                pw.points[j] = entry;
                pw.pub_stamp[j] = pw.next_stamp;
                pw.next_stamp += 1;
            }
        } else {
            pw.points.push(entry);
            pw.pub_stamp[j] = pw.next_stamp;
            pw.next_stamp += 1;
        }
    }
    pw.points.truncate(len);
    pw.pub_seq.clear();
    pw.pub_seq.extend_from_slice(&pw.seq);
}

/// Bitwise equality of two path entries.
#[inline]
fn same_entry_bits(a: &PathEntry, b: &PathEntry) -> bool {
    let bits = |v: &V3| [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()];
    a.source == b.source
        && a.body == b.body
        && same_key(&bits(&a.location_in_body_m), &bits(&b.location_in_body_m))
        && same_key(&bits(&a.location_in_ground_m), &bits(&b.location_in_ground_m))
        && same_key(&bits(&a.frozen_in_ground_m), &bits(&b.frozen_in_ground_m))
        && same_key(&bits(&a.dlocation_dq), &bits(&b.dlocation_dq))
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

/// The MovingPathPoint coordinates of entry `i` of the final path, if it is one.
#[inline]
fn moving_coordinates(model: &Model, path: PathId, pw: &PathWorkspace, i: usize) -> Option<[Option<CoordinateId>; 3]> {
    match pw.points[i].source {
        PathEntrySource::Point(k) if pw.pt_moving.get(k).copied().unwrap_or(false) => {
            match &model.paths[path.index()].points[k].kind {
                PathPointKind::Moving { coordinates, .. } => Some(*coordinates),
                _ => None,
            }
        }
        _ => None,
    }
}

/// Velocity in ground of entry `i` of the final path: body motion plus, for a MovingPathPoint,
/// `R·(f'(q)·q̇)`.
#[inline]
fn entry_velocity(model: &Model, path: PathId, pw: &PathWorkspace, i: usize, u: &[f64], kin: &Kinematics) -> V3 {
    let e = &pw.points[i];
    let mut v = kin.point_velocity(e.body, &e.location_in_ground_m);
    if let Some(coords) = moving_coordinates(model, path, pw, i) {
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

/// Velocity of entry `j` of the final path, remembered while its inputs are unchanged.
#[inline]
fn cached_velocity(model: &Model, path: PathId, pw: &mut PathWorkspace, j: usize, u: &[f64], kin: &Kinematics) -> V3 {
    if !pw.vel_ok[j] {
        pw.vel_val[j] = entry_velocity(model, path, pw, j, u, kin);
        // a moving point's velocity depends on u directly: never reused
        pw.vel_ok[j] = pw.spd_entry[j][0] != NEVER;
    }
    pw.vel_val[j]
}

/// Lengthening speed (spec §2): `Σ ŝ_i·(v_{i+1} - v_i)` with `ŝ_i` from the frozen ground
/// locations, after [`update_path_geometry`] and the velocity stage of `kin`. Also stored in
/// `pw.speed_m_per_s`. A segment whose two entries and their bodies' motion are bitwise those
/// of the previous evaluation reuses its term (the sum is formed in the same order).
pub fn update_path_speed(model: &Model, path: PathId, u: &[f64], kin: &Kinematics, pw: &mut PathWorkspace) -> f64 {
    let n = pw.points.len().min(pw.spd_entry.len());
    for j in 0..n {
        let e = &pw.points[j];
        let moving = match e.source {
            PathEntrySource::Point(k) => pw.pt_moving[k],
            PathEntrySource::Wrap { .. } => false,
        };
        let key = if moving { [NEVER; 2] } else { [pw.pub_stamp[j], kin.vel_stamp(e.body)] };
        let same = key[0] != NEVER && same_key(&pw.spd_entry[j], &key);
        pw.spd_same[j] = same;
        pw.spd_entry[j] = key;
        if !same {
            pw.vel_ok[j] = false;
        }
    }
    let mut speed = 0.0;
    for i in 1..n {
        let term = if pw.spd_same[i - 1] && pw.spd_same[i] {
            pw.spd_term[i]
        } else {
            let d = pw.points[i].frozen_in_ground_m - pw.points[i - 1].frozen_in_ground_m;
            let v_a = cached_velocity(model, path, pw, i - 1, u, kin);
            let v_b = cached_velocity(model, path, pw, i, u, kin);
            let dv = v_b - v_a;
            let len = d.norm();
            let term = if len < EPS { dv.norm() } else { (d / len).dot(&dv) };
            pw.spd_term[i] = term;
            term
        };
        speed += term;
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
    for i in 1..pw.points.len() {
        let (a, b) = (&pw.points[i - 1], &pw.points[i]);
        if a.body == b.body {
            continue;
        }
        let d = b.frozen_in_ground_m - a.frozen_in_ground_m;
        let len = d.norm();
        // Simbody's normalisation of a (near-)zero vector gives NaN
        let dir = if len < SIGNIFICANT_REAL { V3::repeat(f64::NAN) } else { d / len };
        let f = dir * tension_n;
        for (k, e, force) in [(i - 1, a, f), (i, b, -f)] {
            let bi = e.body.index();
            if bi != BodyId::GROUND.index() && bi < body_forces.len() {
                body_forces[bi].add_at_point(&force, &e.location_in_ground_m, &kin.X_GB[bi].p);
            }
            if let Some(coords) = moving_coordinates(model, path, pw, k) {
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
