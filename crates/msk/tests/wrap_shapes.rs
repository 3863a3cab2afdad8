//! Geometric properties of the wrap surfaces (cylinder, ellipsoid, sphere) in their wrap frame.

use exo_msk::path::wrap::{Quadrant, WrapCode, WrapMethod, WrapResult, wrap_cylinder, wrap_ellipsoid, wrap_sphere};
use nalgebra::Vector3;
use std::f64::consts::PI;

type V3 = Vector3<f64>;

/// Signed angle from a to b about +z of the xy projections.
fn angle_about_z(a: &V3, b: &V3) -> f64 {
    (a.x * b.y - a.y * b.x).atan2(a.x * b.x + a.y * b.y)
}

/// Small deterministic pseudo-random generator (no dependency).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn check_cylinder_geometry(p1: &V3, p2: &V3, radius: f64, res: &WrapResult, refined: bool) {
    assert!(res.valid);
    for (p, r) in [(p1, &res.r1), (p2, &res.r2)] {
        // on the surface
        assert!((r.xy().norm() - radius).abs() < 1e-12, "tangent point off the surface: {r}");
        // tangent: the segment is perpendicular to the radius (the cylinder is z-invariant, and
        // the axial adjustment and refinement move r only along z)
        let seg = r - p;
        let radial = V3::new(r.x, r.y, 0.0);
        assert!(seg.dot(&radial).abs() < 1e-12 * seg.norm().max(1e-3), "segment not tangent: {}", seg.dot(&radial));
    }
    if !refined {
        // helix length between the tangent points (short way unless it is a long wrap)
        let theta = angle_about_z(&res.r1, &res.r2);
        let dz = res.r2.z - res.r1.z;
        let short = ((radius * theta).powi(2) + dz * dz).sqrt();
        let long = ((radius * (2.0 * PI - theta)).powi(2) + dz * dz).sqrt();
        assert!(
            (res.wrap_path_length_m - short).abs() < 1e-12 || (res.wrap_path_length_m - long).abs() < 1e-12,
            "length {} is neither helix {} nor {}",
            res.wrap_path_length_m,
            short,
            long
        );
    }
}

#[test]
fn cylinder_codes() {
    let r = 0.016;
    let all = Quadrant::ALL;
    // a point inside the (infinite) cylinder
    let res = wrap_cylinder(&V3::new(0.01, 0.0, 0.3), &V3::new(0.1, 0.0, 0.0), r, 0.05, &all, true);
    assert_eq!(res.code, WrapCode::InsideRadius);
    assert!(!res.valid);
    // segment passing beside the cylinder
    let res = wrap_cylinder(&V3::new(-0.1, 0.03, 0.0), &V3::new(0.1, 0.03, 0.0), r, 0.05, &all, true);
    assert_eq!(res.code, WrapCode::NoWrap);
    // segment through the cylinder
    let p1 = V3::new(-0.1, 0.005, 0.01);
    let p2 = V3::new(0.08, -0.002, -0.004);
    let res = wrap_cylinder(&p1, &p2, r, 0.05, &all, true);
    assert_eq!(res.code, WrapCode::MandatoryWrap);
    check_cylinder_geometry(&p1, &p2, r, &res, false);
    // segment through the infinite cylinder but beyond its end: the segment misses the axis segment
    let res = wrap_cylinder(&V3::new(-0.1, 0.0, 0.2), &V3::new(0.1, 0.0, 0.2), r, 0.05, &all, true);
    assert_eq!(res.code, WrapCode::NoWrap);
}

#[test]
fn cylinder_quadrant_sidedness() {
    let r = 0.016;
    let p1 = V3::new(-0.06, 0.001, 0.004);
    let p2 = V3::new(0.07, 0.001, -0.003);
    // +y: both points on the active side, segment through: mandatory, wrap over +y
    let plus = wrap_cylinder(&p1, &p2, r, 0.05, &Quadrant::constrained(1, true), true);
    assert_eq!(plus.code, WrapCode::MandatoryWrap);
    assert!(plus.r1.y > 0.0 && plus.r2.y > 0.0);
    check_cylinder_geometry(&p1, &p2, r, &plus, false);
    // -y: neither point on the active side, the code stays `wrapped` and the path goes under
    let minus = wrap_cylinder(&p1, &p2, r, 0.05, &Quadrant::constrained(1, false), true);
    assert_eq!(minus.code, WrapCode::Wrapped);
    assert!(minus.r1.y < 0.0 && minus.r2.y < 0.0);
    check_cylinder_geometry(&p1, &p2, r, &minus, false);
    assert!(minus.wrap_path_length_m > plus.wrap_path_length_m);
    // -y with one point on the -y side and the segment passing above the cylinder: the segment
    // never reaches the active side -> wrapped only if the points straddle y = 0 and the closest
    // approach is on the inactive side
    let q1 = V3::new(-0.06, -0.01, 0.0);
    let q2 = V3::new(0.06, 0.05, 0.0);
    let res = wrap_cylinder(&q1, &q2, r, 0.05, &Quadrant::constrained(1, false), true);
    assert_eq!(res.code, WrapCode::Wrapped);
    assert!(res.r1.y < 0.0 && res.r2.y < 0.0);
    // both points on the active side but the segment clear of the cylinder: no wrap
    let res = wrap_cylinder(
        &V3::new(-0.06, 0.03, 0.0),
        &V3::new(0.06, 0.03, 0.0),
        r,
        0.05,
        &Quadrant::constrained(1, true),
        true,
    );
    assert_eq!(res.code, WrapCode::NoWrap);
}

#[test]
fn cylinder_random_geometry_and_refinement() {
    let mut rng = Lcg(7);
    let r = 0.016;
    let len = 0.05;
    let quads = [
        Quadrant::ALL,
        Quadrant::constrained(0, true),
        Quadrant::constrained(0, false),
        Quadrant::constrained(1, true),
        Quadrant::constrained(1, false),
    ];
    let mut n_wrapped = 0;
    let mut n_refined_changed = 0;
    for i in 0..4000 {
        let q = &quads[i % quads.len()];
        let a1 = rng.range(-PI, PI);
        let a2 = a1 + PI + rng.range(-0.8, 0.8);
        let d1 = rng.range(0.02, 0.2);
        let d2 = rng.range(0.02, 0.2);
        let p1 = V3::new(d1 * a1.cos(), d1 * a1.sin(), rng.range(-0.05, 0.05));
        let p2 = V3::new(d2 * a2.cos(), d2 * a2.sin(), rng.range(-0.05, 0.05));
        let res = wrap_cylinder(&p1, &p2, r, len, q, true);
        if !res.wraps() {
            continue;
        }
        n_wrapped += 1;
        check_cylinder_geometry(&p1, &p2, r, &res, false);
        // the same wrap with the multi-wrap tangency refinement
        let refined = wrap_cylinder(&p1, &p2, r, len, q, false);
        assert_eq!(refined.code, res.code);
        check_cylinder_geometry(&p1, &p2, r, &refined, true);
        if refined.r1 != res.r1 || refined.r2 != res.r2 {
            n_refined_changed += 1;
        }
        // the refined tangent points keep the helix angle; only z moves
        assert!((refined.r1.xy() - res.r1.xy()).norm() < 1e-15);
        assert!((refined.r2.xy() - res.r2.xy()).norm() < 1e-15);
    }
    assert!(n_wrapped > 1000, "{n_wrapped}");
    assert!(n_refined_changed > 100, "{n_refined_changed}");
}

#[test]
fn cylinder_refinement_reaches_tangency() {
    // a strongly slanted path: the unrefined (planar) tangent points kink against the helix
    let r = 0.016;
    let p1 = V3::new(-0.08, 0.004, 0.03);
    let p2 = V3::new(0.07, -0.003, -0.025);
    let single = wrap_cylinder(&p1, &p2, r, 0.1, &Quadrant::ALL, true);
    let multi = wrap_cylinder(&p1, &p2, r, 0.1, &Quadrant::ALL, false);
    assert_eq!(single.code, WrapCode::MandatoryWrap);
    // slope (angle to the axis) of the straight segment and of the helix at r1
    let helix_angle = |res: &WrapResult| {
        let theta = angle_about_z(&res.r1, &res.r2);
        (r * theta.abs()).atan2(res.r2.z - res.r1.z)
    };
    let seg_angle = |p: &V3, q: &V3| {
        let s = q - p;
        s.xy().norm().atan2(s.z)
    };
    let kink_multi = (seg_angle(&p1, &multi.r1) - helix_angle(&multi)).abs();
    let kink_single = (seg_angle(&p1, &single.r1) - helix_angle(&single)).abs();
    assert!(kink_multi < kink_single, "{kink_multi} vs {kink_single}");
    assert!(kink_multi < 0.01, "{kink_multi}");
    // the whole path is shorter with tangency
    let total = |res: &WrapResult| (res.r1 - p1).norm() + res.wrap_path_length_m + (p2 - res.r2).norm();
    assert!(total(&multi) < total(&single));
}

thread_local! {
    static SURFACE_MAX: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

fn on_ellipsoid(r: &V3, a: &V3) -> f64 {
    (r.x / a.x).powi(2) + (r.y / a.y).powi(2) + (r.z / a.z).powi(2) - 1.0
}

fn check_ellipsoid_geometry(p1: &V3, p2: &V3, a: &V3, res: &WrapResult) {
    assert_eq!(res.code, WrapCode::MandatoryWrap);
    assert!(res.valid);
    for (p, r) in [(p1, &res.r1), (p2, &res.r2)] {
        // calcTangentPoint stops at a residual sum of squares of 1e-8 (scaled units), so the
        // surface equation holds to sqrt(1e-8) = 1e-4 at worst (typically far better)
        assert!(on_ellipsoid(r, a).abs() < 1e-4, "off the surface {}", on_ellipsoid(r, a));
        SURFACE_MAX.with(|m| m.set(m.get().max(on_ellipsoid(r, a).abs())));
        // tangent: the surface normal at r is perpendicular to p - r
        let n = V3::new(r.x / (a.x * a.x), r.y / (a.y * a.y), r.z / (a.z * a.z)).normalize();
        let s = (p - r).normalize();
        assert!(n.dot(&s).abs() < 1e-3, "not tangent: {}", n.dot(&s));
    }
    // p1, p2, r1, r2 in one plane
    let n = (p2 - p1).cross(&(res.r1 - p1)).normalize();
    assert!(n.dot(&(res.r2 - p1)).abs() < 1e-5, "{}", n.dot(&(res.r2 - p1)));
    // the arc is at least the straight distance
    assert!(res.wrap_path_length_m >= (res.r2 - res.r1).norm() * (1.0 - 1e-12));
}

#[test]
fn ellipsoid_codes_and_geometry() {
    let a = V3::new(0.03, 0.02, 0.04);
    let all = Quadrant::ALL;
    let res = wrap_ellipsoid(&V3::new(0.01, 0.0, 0.0), &V3::new(0.1, 0.0, 0.0), &a, &all, WrapMethod::Hybrid);
    assert_eq!(res.code, WrapCode::InsideRadius);
    let res = wrap_ellipsoid(&V3::new(-0.1, 0.05, 0.0), &V3::new(0.1, 0.05, 0.0), &a, &all, WrapMethod::Hybrid);
    assert_eq!(res.code, WrapCode::NoWrap);
    // p1, p2 in the same direction from the centre
    let res = wrap_ellipsoid(&V3::new(0.1, 0.05, 0.0), &V3::new(0.2, 0.1, 0.0), &a, &all, WrapMethod::Hybrid);
    assert_eq!(res.code, WrapCode::NoWrap);

    let mut rng = Lcg(11);
    let mut n = 0;
    for method in [WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial] {
        for _ in 0..300 {
            let dir = V3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).normalize();
            let off = V3::new(rng.range(-0.012, 0.012), rng.range(-0.012, 0.012), rng.range(-0.012, 0.012));
            let p1 = off - dir * rng.range(0.06, 0.15);
            let p2 = off + dir * rng.range(0.06, 0.15);
            let res = wrap_ellipsoid(&p1, &p2, &a, &all, method);
            if res.code == WrapCode::MandatoryWrap {
                check_ellipsoid_geometry(&p1, &p2, &a, &res);
                n += 1;
            }
        }
    }
    assert!(n > 500, "{n}");
    let worst = SURFACE_MAX.with(|m| m.get());
    eprintln!("ellipsoid: {n} wraps, worst |(r/a)^2 - 1| = {worst:.3e}");
}

#[test]
fn ellipsoid_quadrant_sidedness() {
    let a = V3::new(0.03, 0.02, 0.04);
    let p1 = V3::new(-0.07, 0.004, 0.002);
    let p2 = V3::new(0.06, 0.003, -0.003);
    let plus = wrap_ellipsoid(&p1, &p2, &a, &Quadrant::constrained(1, true), WrapMethod::Hybrid);
    let minus = wrap_ellipsoid(&p1, &p2, &a, &Quadrant::constrained(1, false), WrapMethod::Hybrid);
    check_ellipsoid_geometry(&p1, &p2, &a, &plus);
    check_ellipsoid_geometry(&p1, &p2, &a, &minus);
    assert!(plus.r1.y > 0.0 && plus.r2.y > 0.0);
    assert!(minus.r1.y < 0.0 && minus.r2.y < 0.0);
    assert!(minus.wrap_path_length_m > plus.wrap_path_length_m);
}

#[test]
fn ellipsoid_with_equal_axes_matches_sphere() {
    // on a sphere every plane heuristic gives the great circle through p1, p2
    let radius = 0.03;
    let a = V3::new(radius, radius, radius);
    let mut rng = Lcg(3);
    let mut n = 0;
    for _ in 0..200 {
        let dir = V3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).normalize();
        let off = V3::new(rng.range(-0.01, 0.01), rng.range(-0.01, 0.01), rng.range(-0.01, 0.01));
        let p1 = off - dir * rng.range(0.05, 0.1);
        let p2 = off + dir * rng.range(0.05, 0.1);
        let e = wrap_ellipsoid(&p1, &p2, &a, &Quadrant::ALL, WrapMethod::Hybrid);
        let s = wrap_sphere(&p1, &p2, radius, &Quadrant::ALL);
        if e.code != WrapCode::MandatoryWrap {
            continue;
        }
        assert!(s.wraps());
        n += 1;
        assert!((e.r1 - s.r1).norm() < 1e-5, "{} vs {}", e.r1, s.r1);
        assert!((e.r2 - s.r2).norm() < 1e-5, "{} vs {}", e.r2, s.r2);
        // the ellipsoid arc is a polyline of <= 1 mm chords: shorter by O(dphi^2 / 24)
        let rel = (e.wrap_path_length_m - s.wrap_path_length_m) / s.wrap_path_length_m;
        assert!(rel < 1e-9 && rel > -1e-3, "{rel}");
    }
    assert!(n > 50, "{n}");
}

#[test]
fn sphere_codes_and_tangency() {
    let r = 0.02;
    let all = Quadrant::ALL;
    assert_eq!(wrap_sphere(&V3::new(0.01, 0.0, 0.0), &V3::new(0.1, 0.0, 0.0), r, &all).code, WrapCode::InsideRadius);
    assert_eq!(wrap_sphere(&V3::new(-0.1, 0.03, 0.0), &V3::new(0.1, 0.03, 0.0), r, &all).code, WrapCode::NoWrap);
    let p1 = V3::new(-0.05, 0.004, 0.01);
    let p2 = V3::new(0.06, -0.006, 0.002);
    let res = wrap_sphere(&p1, &p2, r, &all);
    assert!(res.wraps());
    for (p, q) in [(p1, res.r1), (p2, res.r2)] {
        assert!((q.norm() - r).abs() < 1e-14);
        assert!((q - p).dot(&q).abs() < 1e-14);
    }
    let angle = res.r1.normalize().dot(&res.r2.normalize()).acos();
    assert!((res.wrap_path_length_m - r * angle).abs() < 1e-15);
    // constrained to the side away from the segment: the path goes round the far side
    let res = wrap_sphere(&p1, &p2, r, &Quadrant::constrained(1, true));
    assert!(res.wraps());
}
